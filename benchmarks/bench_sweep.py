"""Benchmark sweeps: simulate_many thread scaling, Dask overhead per case, cases per second.

Cases: the paper system at loads 10-30 N m and speeds 1800-3000 rpm, healthy and cracked,
``duration`` s each (default 0.1 s at 20 kHz, rtol 1e-8). Measured, best of ``--repeat``:

* ``simulate_many`` on 1 and on 2 threads (target: at least 1.8x on 2 cores);
* ``sweep`` locally (2 threads) and on a Dask ``LocalCluster`` (2 workers x 1 thread,
  in-process, batch size 16), without features (the machinery alone: the Dask overhead
  over ``simulate_many``, target at most 5 %) and with every indicator of each record;
  also (Dask - local) / local and the difference per case;
* cases per second of each.

The targets are printed, never asserted. Timings on a shared machine are noisy: run it
alone when the numbers matter.

Usage
-----
::

    python benchmarks/bench_sweep.py [--cases 64] [--duration 0.1] [--repeat 3] [--json PATH]
"""

import argparse
import json
import math
import os
import sys
import time

import gearsim


def cases(n: int, duration: float) -> list[dict]:
    out = []
    for i in range(n):
        torque = 10.0 + 20.0 * ((i * 7) % n) / n
        rpm = 1800.0 + 1200.0 * ((i * 13) % n) / n
        out.append({"motor_torque": torque, "pinion_rpm": rpm, "crack_depth": 1e-3 * (i % 2), "duration": duration})
    return out


def as_simulate(c: dict) -> dict:
    s = gearsim.System.paper(pinion_rpm=c["pinion_rpm"], motor_torque=c["motor_torque"])
    crack = gearsim.Crack(c["crack_depth"]) if c["crack_depth"] else None
    return {"system": s, "duration": c["duration"], "crack": crack}


def timed(f) -> float:
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=64)
    ap.add_argument("--duration", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", help="write the numbers here")
    a = ap.parse_args()
    if gearsim._core.build_profile() == "debug":
        print("warning: a debug build (debug assertions on); times are not representative", file=sys.stderr)
    grid = cases(a.cases, a.duration)
    sims = [as_simulate(c) for c in grid]
    base = gearsim.System.paper()
    print(f"{a.cases} cases of {a.duration} s; {os.cpu_count()} cores; best of {a.repeat} interleaved repeats")
    gearsim.simulate_many(sims[:2])  # warm up (thread pool, page faults)

    from distributed import Client, LocalCluster

    bare = gearsim.Features(indicators=())  # no features: the sweep machinery alone
    full = gearsim.Features()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        gearsim.sweep(base, grid[:2], client=client, progress=False)  # warm up the workers
        variants = {
            "many_1": lambda: gearsim.simulate_many(sims, n_threads=1),
            "many_2": lambda: gearsim.simulate_many(sims, n_threads=2),
            "local_bare": lambda: gearsim.sweep(base, grid, features=bare, n_threads=2, progress=False),
            "dask_bare": lambda: gearsim.sweep(base, grid, features=bare, client=client, progress=False),
            "local_full": lambda: gearsim.sweep(base, grid, features=full, n_threads=2, progress=False),
            "dask_full": lambda: gearsim.sweep(base, grid, features=full, client=client, progress=False),
        }
        # interleaved repeats, best of each: a load that drifts during the run hits all alike
        times = {k: math.inf for k in variants}
        for _ in range(a.repeat):
            for k, f in variants.items():
                times[k] = min(times[k], timed(f))
    t1, t2 = times["many_1"], times["many_2"]
    print(f"simulate_many 1 thread : {t1:.3f} s  {a.cases / t1:7.1f} cases/s")
    print(f"simulate_many 2 threads: {t2:.3f} s  {a.cases / t2:7.1f} cases/s  scaling {t1 / t2:.2f}x (target >= 1.8x)")
    out = {}
    for label, key in (("no features", "bare"), ("all indicators", "full")):
        local, dask = times[f"local_{key}"], times[f"dask_{key}"]
        out[label] = {"local": local, "dask": dask}
        print(f"sweep, {label}: local (2 threads) {local:.3f} s {a.cases / local:6.1f} cases/s; "
              f"Dask (2 workers x 1 thread, batch 16) {dask:.3f} s {a.cases / dask:6.1f} cases/s")
        print(f"  Dask over the local sweep {100 * (dask - local) / local:+.1f} % "
              f"({1e3 * (dask - local) / a.cases:+.2f} ms per case); over simulate_many on 2 threads "
              f"{100 * (dask - t2) / t2:+.1f} % (target <= 5 %)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"cases": a.cases, "duration": a.duration, "simulate_many_1": t1, "simulate_many_2": t2,
                       "scaling": t1 / t2, "sweeps": out}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
