"""Draws docs/fig_nonlinear.png (docs/dynamics.md §18-19) with gearsim's own plot code: the
Campbell diagram of the paper pair (mesh harmonics against the modes of the linearised model)
and the up-and-down frequency response of a lightly damped pair with backlash and a
transmission error, whose branches part near 25 krpm.

    python docs/make_fig_nonlinear.py
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend, on purpose)
import numpy as np  # noqa: E402

import gearsim  # noqa: E402

OUT = Path(__file__).with_name("fig_nonlinear.png")


def main() -> None:
    campbell = gearsim.campbell(gearsim.System.paper(), np.linspace(0.0, 40000.0, 201), harmonics=(1, 2, 3))
    jumpy = gearsim.System.paper(mesh_damping_ratio=0.02, backlash=20e-6, transmission_error=((2.5e-6, 1, 0.0),))
    fr = gearsim.frequency_response(jumpy, np.linspace(20000.0, 32000.0, 49), direction="both", progress=False)
    fig, (left, right) = plt.subplots(1, 2, figsize=(12.0, 4.2), layout="constrained")
    campbell.plot(ax=left)
    left.set_title("Campbell diagram of the paper pair (red: critical speeds)", fontsize="medium")
    fr.plot(ax=right)
    right.set_title("backlash + 2.5 um TE, zeta 0.02: the sweeps part at 25 krpm", fontsize="medium")
    fig.savefig(OUT, dpi=100)
    jumps = fr.jumps()
    print(f"wrote {OUT}; critical speeds {[round(s['rpm']) for s in campbell.critical_speeds()]} rpm; "
          f"branches differ at {[j['rpm'] for j in jumps]} rpm")


if __name__ == "__main__":
    main()
