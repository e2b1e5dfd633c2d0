"""Draws docs/fig_harris_map.png (docs/real_gears.md §7.5) with gearsim's own plot code:
the LSTE of the paper pair at 20 N m over one mesh period, and the Harris map.

    python docs/make_fig_harris_map.py
"""
import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend, on purpose)
import numpy as np  # noqa: E402

import gearsim  # noqa: E402

OUT = Path(__file__).with_name("fig_harris_map.png")


def main() -> None:
    pair = gearsim.GearPair.paper()
    designed = gearsim.design_tip_relief(pair, 20.0)
    mods = [None, gearsim.ToothModification.long(pair, 3e-6), gearsim.ToothModification.short(pair, 3e-6),
            gearsim.ToothModification.long(pair, 3e-6, "parabolic"), designed]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.0), layout="constrained")
    for m, label in zip((None, mods[1], designed), ("unmodified", "linear 3 um long", "designed for 20 N m")):
        p = gearsim.GearPair(dataclasses.replace(pair.pinion, modification=m), dataclasses.replace(pair.wheel, modification=m))
        gearsim.static_transmission_error(p, 20.0).plot(left, x="mesh_periods", label=label)
    left.set_title("LSTE at 20 N m (paper pair)")
    left.legend(fontsize="small")
    h = gearsim.harris_map(pair, np.arange(0.0, 60.1, 2.5), mods)
    h.plot(right)
    right.set_title("Harris map: peak-to-peak LSTE")
    right.get_legend().get_texts()[-1].set_text(f"designed: {h.labels[-1]}")
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}; designed relief {designed}")


if __name__ == "__main__":
    main()
