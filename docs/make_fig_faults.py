"""Draws docs/fig_faults_tvms.png and docs/fig_faults_lste.png (docs/faults.md §9) with
gearsim's own plot code: the mesh stiffness and the loaded static transmission error of the
paper pair over a pinion revolution, healthy and with each fault on pinion tooth 12.

    python docs/make_fig_faults.py
"""
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend, on purpose)

import gearsim  # noqa: E402
from gearsim.errors import ValidityWarning  # noqa: E402

HERE = Path(__file__).parent
MM, UM = 1e-3, 1e-6
TOOTH = 12
FAULTS = {
    "spall 10 of 20 mm wide, 7.5-8.5 mm, 100 um deep": gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 100 * UM, tooth=TOOTH),
    "chipped tip, 1 mm": gearsim.ChippedTooth(1 * MM, tooth=TOOTH),
    "broken tooth": gearsim.BrokenTooth(TOOTH),
}


def tvms(pair: gearsim.GearPair) -> None:
    healthy = gearsim.mesh_stiffness(pair, points_per_mesh=200).tile(pair.pinion.teeth)
    fig, axes = plt.subplots(len(FAULTS), 1, figsize=(10.0, 7.5), sharex=True, layout="constrained")
    for ax, (label, fault) in zip(axes, FAULTS.items()):
        k = gearsim.mesh_stiffness(pair, faults=[fault], points_per_mesh=200)
        healthy.plot(ax, per_pair=False, x="mesh_periods", label="healthy", color="0.6", lw=1.0)
        k.plot(ax, per_pair=False, x="mesh_periods", label=label, color="C3", lw=1.1)
        ax.legend(fontsize="small", loc="lower left")
    for ax in axes[:-1]:
        ax.set_xlabel("")
    axes[0].set_title(f"Mesh stiffness at no load over a pinion revolution, paper pair, faults on pinion tooth {TOOTH}")
    out = HERE / "fig_faults_tvms.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


def lste(pair: gearsim.GearPair) -> None:
    healthy = gearsim.static_transmission_error(pair, 20.0, revolution=True)
    full = gearsim.Spall(7.5 * MM, 1 * MM, 20 * MM, 20 * UM, tooth=TOOTH)
    panels = [list(FAULTS.items())[:2], [("full-width spall, 7.5-8.5 mm, 20 um deep", full)],
              [("broken tooth (no pair in contact over (2 - eps) p_b: gaps)", FAULTS["broken tooth"])]]
    fig, axes = plt.subplots(len(panels), 1, figsize=(10.0, 8.0), sharex=True, layout="constrained")
    for ax, cases in zip(axes, panels):
        healthy.plot(ax, x="mesh_periods", label="healthy", color="0.6", lw=1.0)
        for c, (name, fault) in zip(("C3", "C0"), cases):
            with warnings.catch_warnings():
                # the broken tooth leaves 73 positions where nothing touches: the gaps drawn
                warnings.simplefilter("ignore", ValidityWarning)
                te = gearsim.static_transmission_error(pair, 20.0, faults=[fault])
            te.plot(ax, x="mesh_periods", label=f"{name}: max {te.max / UM:.3f} um", color=c, lw=1.1)
        ax.legend(fontsize="small", loc="upper left")
    for ax in axes[:-1]:
        ax.set_xlabel("")
    axes[0].set_title(f"Loaded static transmission error at 20 N m over a pinion revolution, paper pair, faults on "
                      f"pinion tooth {TOOTH}")
    out = HERE / "fig_faults_lste.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


def main() -> None:
    pair = gearsim.GearPair.paper()
    tvms(pair)
    lste(pair)


if __name__ == "__main__":
    main()
