"""Benchmark gearsim's loaded static transmission error (LSTE) and relief design.

Times, on the paper gear set (``gearsim.GearPair.paper()``, 20 N m, block root):

* ``static_transmission_error`` over one pinion revolution, 25 x 200 positions, unmodified
  and with 3 um of long linear tip relief on both gears (target: under 10 ms, issue 11);
* one mesh period, 200 positions;
* ``design_tip_relief`` (linear), whose 51 x 17 grid (lengths up to the long relief), fine
  grids and Nelder-Mead runs solve about 3000 LSTEs (reported, no target).

gearsim runs single-threaded (``RAYON_NUM_THREADS=1``, set before anything is imported). It
prints the median times, the targets and the p-p/mean of each case. It reports; it never
fails on timing.

Usage
-----
::

    python benchmarks/bench_transmission_error.py [--quick] [--json PATH]
"""
import argparse
import dataclasses
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

# Before numpy and gearsim start thread pools: the target is for one core.
for _var in ("RAYON_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # noqa: E402  (after the thread settings on purpose)

REPO = Path(__file__).resolve().parents[1]
TORQUE = 20.0                   # N m on the pinion
POINTS_PER_MESH = 200
RELIEF = 3e-6                   # m, long linear tip relief on both gears
TARGETS = {"revolution_ms": 10.0}


def time_call(fn, repeats):
    """Return (median seconds, all times, last result) of ``repeats`` calls of ``fn``."""
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times, out


def fmt_time(s):
    """Seconds as us, ms or s."""
    if s < 1e-3:
        return f"{s * 1e6:8.1f} us"
    return f"{s * 1e3:8.3f} ms" if s < 1 else f"{s:8.3f} s "


def main(argv=None):
    """Run the benchmark; see the module docstring for the options."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats (smoke run)")
    parser.add_argument("--json", type=Path, metavar="PATH", help="write the results here")
    args = parser.parse_args(argv)
    repeats, design_repeats = (10, 1) if args.quick else (100, 3)
    try:
        import gearsim
    except ImportError as exc:
        print(f"gearsim is not importable ({exc}); install it with `pip install {REPO}`.")
        return 1
    profile = gearsim._core.build_profile()
    if profile == "debug":
        print("WARNING: gearsim has debug assertions on ('ci' profile or `maturin develop`);"
              " use a release build (`pip install .`) for the numbers.")
    pair = gearsim.GearPair.paper()
    m = gearsim.ToothModification.long(pair, RELIEF)
    relieved = gearsim.GearPair(dataclasses.replace(pair.pinion, modification=m),
                                dataclasses.replace(pair.wheel, modification=m))
    import scipy.optimize  # noqa: F401  (imported once here, not inside the first design's time)

    cases = {
        "revolution, unmodified": (lambda: gearsim.static_transmission_error(
            pair, TORQUE, points_per_mesh=POINTS_PER_MESH, revolution=True), repeats, "revolution_ms"),
        "revolution, 3 um long relief": (lambda: gearsim.static_transmission_error(
            relieved, TORQUE, points_per_mesh=POINTS_PER_MESH, revolution=True), repeats, "revolution_ms"),
        "mesh period, unmodified": (lambda: gearsim.static_transmission_error(
            pair, TORQUE, points_per_mesh=POINTS_PER_MESH), repeats, None),
        "design_tip_relief (linear)": (lambda: gearsim.design_tip_relief(pair, TORQUE), design_repeats, None),
    }
    print(f"\nLSTE, paper pair at {TORQUE:g} N m (median; gearsim {gearsim.__version__}, {profile} build, one thread)")
    print(f"{'case':<32}{'points':>8}{'repeats':>8}{'median':>13}   {'result':<34}target")
    results = {}
    for name, (fn, reps, target) in cases.items():
        fn()  # warm-up: first-call costs stay out
        med, times, out = time_call(fn, reps)
        if isinstance(out, gearsim.TransmissionError):
            points, what = out.angle.size, f"p-p {out.peak_to_peak * 1e6:.4f} um, mean {out.mean * 1e6:.4f} um"
        else:
            p = gearsim.harris_map(pair, [TORQUE], [out]).peak_to_peak[0, 0]
            points, what = "-", f"C_a {out.tip_relief * 1e6:.3f} um, L_a {out.tip_relief_length * 1e3:.3f} mm, p-p {p * 1e6:.4f}"
        verdict = ""
        if target:
            ok = med * 1e3 < TARGETS[target]
            verdict = f"< {TARGETS[target]:g} ms: {'met' if ok else 'NOT met'}"
        print(f"{name:<32}{points!s:>8}{reps:>8}{fmt_time(med):>13}   {what:<34}{verdict}")
        results[name] = {"median_s": med, "times_s": times, "result": what}
    if args.json:
        summary = {"cases": results, "targets": TARGETS,
                   "meta": {"python": sys.version.split()[0], "platform": platform.platform(), "numpy": np.__version__,
                            "build_profile": profile, "quick": args.quick,
                            "RAYON_NUM_THREADS": os.environ["RAYON_NUM_THREADS"]}}
        args.json.write_text(json.dumps(summary, indent=2))
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
