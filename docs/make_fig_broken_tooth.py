"""Draws docs/fig_broken_tooth.png (docs/faults.md) with gearsim's own plot code: the
pinion acceleration of the paper pair over two revolutions, healthy and with pinion tooth 0
broken, and the mesh stiffness of the broken run.

    python docs/make_fig_broken_tooth.py
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend, on purpose)

import gearsim  # noqa: E402

OUT = Path(__file__).with_name("fig_broken_tooth.png")


def main() -> None:
    system = gearsim.System.paper()
    run = dict(duration=0.05, transient=0.1)
    healthy = gearsim.simulate(system, **run)
    broken = gearsim.simulate(system, faults=[gearsim.BrokenTooth(0)], **run)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10.0, 5.5), sharex=True, layout="constrained")
    broken.plot("y_p_acc", ax=top)
    healthy.plot("y_p_acc", ax=top)
    top.lines[0].set_label("pinion tooth 0 broken")
    top.lines[1].set_label("healthy")
    top.legend(fontsize="small", loc="upper right")
    top.set_title("Paper pair, 20 N m, 2400 rpm: free flight and impact once per pinion revolution")
    broken.plot("mesh_stiffness", ax=bottom)
    bottom.set_title("Mesh stiffness of the broken run: exactly 0 where tooth 0 alone should carry")
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}; peak |y_p_acc| {abs(healthy.y_p_acc).max():.0f} healthy, {abs(broken.y_p_acc).max():.0f} broken m/s^2")


if __name__ == "__main__":
    main()
