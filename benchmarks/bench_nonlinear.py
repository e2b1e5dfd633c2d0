"""Benchmark gearsim's nonlinear-analysis layer (docs/dynamics.md §18-21).

* a 60-speed up-and-down frequency response of the paper pair (20-40 krpm; one revolution,
  25 mesh periods, settled and one recorded at each speed);
* a 40-value bifurcation diagram in speed of the period-doubling pair of §20 (400 mesh periods
  settled, 64 recorded, ``simulate_many`` on every core);
* 20 shooting solves (``periodic_orbit``) at 20 speeds off resonance from the settled start,
  with their Newton steps.

Each is printed with its time and the time per simulated mesh period, beside the time per mesh
period of one plain ``simulate`` run of the same pair (the floor the layer runs on). The goals
of issue 13 are printed, never asserted: the frequency response under 10 s on 2 cores, at
most 8 Newton steps a solve.

Usage::

    python benchmarks/bench_nonlinear.py [--json PATH]
"""
import argparse
import json
import time

import numpy as np

import gearsim

PAPER = gearsim.System.paper()
DOUBLING = gearsim.System.paper(mesh_damping_ratio=0.01, backlash=20e-6, transmission_error=((5e-6, 1, 0.0),))


def timed(f):
    t = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", help="write the numbers to this file")
    args = parser.parse_args()
    rows = {}

    fs = 64 * 1000.0
    _, t_sim = timed(lambda: gearsim.simulate(PAPER, duration=0.5, fs=fs, outputs=("mesh_deflection",)))
    per_period = t_sim / 500
    rows["simulate_s_per_mesh_period"] = per_period
    print(f"simulate, 2400 rpm, 500 mesh periods at 64 samples each: {t_sim:.3f} s ({per_period * 1e6:.1f} us a mesh period)")

    grid = np.linspace(20000.0, 40000.0, 60)
    fr, t_fr = timed(lambda: gearsim.frequency_response(PAPER, grid, direction="both", settle_revolutions=1,
                                                        record_revolutions=1, progress=False))
    periods = float(np.sum(fr.settle_revolutions) * 25 + 2 * 60 * 25)
    rows["frequency_response_s"] = t_fr
    print(f"frequency_response, 60 speeds up and down: {t_fr:.2f} s (goal < 10 s), {periods:.0f} mesh periods, "
          f"{t_fr / periods * 1e6:.1f} us a mesh period; peak DTE RMS {fr.up.dte_rms.max() * 1e6:.3f} um at "
          f"{grid[np.argmax(fr.up.dte_rms)]:.0f} rpm")

    b, t_b = timed(lambda: gearsim.bifurcation(DOUBLING, "pinion_rpm", np.linspace(35000.0, 55000.0, 40), record=64,
                                               settle=400, progress=False))
    periods = 40 * (400 + 64)
    rows["bifurcation_s"] = t_b
    doubled = [int(v) for v, p in zip(b.values, b.detected_periods(1e-8)) if p == 2]
    print(f"bifurcation, 40 speeds: {t_b:.2f} s, {t_b / periods * 1e6:.1f} us a mesh period; period 2 from "
          f"{min(doubled) if doubled else '-'} to {max(doubled) if doubled else '-'} rpm")

    speeds = np.linspace(2000.0, 12000.0, 20)
    steps = []
    t0 = time.perf_counter()
    for n in speeds:
        steps.append(gearsim.periodic_orbit(PAPER, rpm=float(n)).iterations)
    t_po = time.perf_counter() - t0
    rows["periodic_orbit_s"] = t_po
    rows["newton_steps_max"] = max(steps)
    print(f"periodic_orbit, 20 solves 2-12 krpm: {t_po:.2f} s ({t_po / 20 * 1e3:.0f} ms a solve), Newton steps "
          f"{min(steps)}-{max(steps)} (goal <= 8)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
