"""Benchmark gearsim's 8-DOF dynamics against scipy and numbalsoda.

Simulates 1 s of the paper gear model (``gearsim.System.paper()``: potential-energy TVMS,
no friction, no backlash, 20 kHz output) at the default tolerance, rtol = 1e-8 and
atol = rtol * [1e-3]*4 + [1e-5]*4 + [1]*4 + [1e-2]*4 (rad, m, rad/s, m/s), with

* gearsim (Rust DOP853, one thread: ``RAYON_NUM_THREADS=1``);
* scipy ``solve_ivp(method="DOP853")`` with a Python right-hand side, segment by segment
  between the same breakpoints: the independent reference of the tests
  (``tests/reference_dynamics.py``);
* numbalsoda (LSODA with a numba ``cfunc`` right-hand side), also segment by segment.

Every tool starts from gearsim's ``initial_state`` and uses its ``load_torque``, mean mesh
stiffness and pair stiffness curve, so differences come from the integrators alone. The
script prints the times, the ratios peer/gearsim, gearsim's right-hand-side evaluations,
the targets (printed, never asserted) and the agreement: max |peer - gearsim| / ptp(gearsim)
of y_p, theta_p and the y_p acceleration after the first 10 ms.

Usage
-----
::

    python benchmarks/bench_dynamics.py [--quick] [--json PATH] [--reference PATH]

``--quick`` simulates 0.1 s with the peers (gearsim still runs 1 s) and scales their times
by 10 to 1 simulated second; the output says so.
"""
import argparse
import importlib.util
import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from types import SimpleNamespace

# Before numpy, scipy and gearsim start thread pools: the targets are for one core.
for _var in ("RAYON_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # after the thread settings, on purpose

REPO = Path(__file__).resolve().parents[1]
DURATION, RTOL, SKIP = 1.0, 1e-8, 0.010     # s, -, s (start-up excluded from agreement)
SCALE = np.r_[[1e-3] * 4, [1e-5] * 4, [1.0] * 4, [1e-2] * 4]   # atol = RTOL * SCALE
TARGETS = {"scipy_speedup": 300.0, "numbalsoda_speedup": 1.0, "gearsim_s": 0.05, "real_gears_ratio": 1.5}
SIGNALS = {"y_p": ("states", 5), "theta_p": ("states", 1), "y_p_acc": ("accelerations", 5)}


def run_gearsim(repeats):
    """Median time of ``repeats`` 1-s runs and the last Response."""
    import gearsim
    profile = getattr(gearsim._core, "build_profile", lambda: "unknown")()
    if profile == "debug":
        print("WARNING: gearsim has debug assertions on ('ci' profile or `maturin develop`);"
              " use a release build (`pip install .`) for the numbers.")
    system = gearsim.System.paper()
    gearsim.simulate(system, duration=0.01, rtol=RTOL)   # warm-up: lazy set-up stays out
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = gearsim.simulate(system, duration=DURATION, rtol=RTOL)
        times.append(time.perf_counter() - t0)
    return {"version": gearsim.__version__, "build_profile": profile, "times_s": times,
            "time_s": statistics.median(times), "method": r.method, "stats": dict(r.stats)}, r


def run_real_gears(repeats, ideal_s):
    """Per-pair contact against the ideal pair, per simulated second: tip relief, ISO 1328
    grade 6 deviations on both gears with tip relief (the issue's target: at most 1.5 x the
    ideal pair's time), an imposed transmission error."""
    import gearsim
    pair = gearsim.GearPair.paper()
    relief = gearsim.ToothModification.long(pair, 3e-6)
    body = dict(module=2e-3, face_width=20e-3, bore_radius=10e-3)

    def pair_with(**kw):
        return gearsim.GearPair(gearsim.Gear(25, **body, **kw), gearsim.Gear(30, **body, **kw))
    cases = {"3 um long tip relief": gearsim.System.paper(pair=pair_with(modification=relief))}
    if hasattr(gearsim, "ToothErrors"):
        errors = gearsim.ToothErrors.iso1328(6, seed=0)
        # with the ISO/TR 10064-2 minimum backlash: pitch deviations without clearance jam the
        # mesh on the back flanks (simulate warns), which no real gearbox runs
        graded = pair_with(modification=relief, errors=errors)
        backlash = 0.5 * graded.minimum_backlash if hasattr(graded, "minimum_backlash") else 0.0
        cases["ISO 1328 grade 6 + relief"] = gearsim.System.paper(pair=graded, backlash=backlash)
    cases["imposed TE 0.5 um"] = gearsim.System.paper(transmission_error=((0.5e-6, 1, 0.0),))
    out = {}
    print(f"\nReal gears (per-pair contact), {DURATION:g} simulated s, rtol {RTOL:g}")
    print(f"{'case':<30}{'time per sim. s':>16}{'x ideal':>9}{'events':>9}")
    for name, system in cases.items():
        gearsim.simulate(system, duration=0.01, rtol=RTOL)
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = gearsim.simulate(system, duration=DURATION, rtol=RTOL)
            times.append(time.perf_counter() - t0)
        t = statistics.median(times)
        out[name] = {"time_s": t, "ratio_to_ideal": t / ideal_s, "stats": r.stats}
        print(f"{name:<30}{t:>14.4f} s{t / ideal_s:>8.2f}x{r.stats['events']:>9}")
    return out


def curve_table(system):
    """(his, los, coefficient rows) of the piecewise-Chebyshev pair stiffness k(s)."""
    pieces = system.pair_stiffness_curve().pieces
    deg = max(c.size for _, _, c in pieces)
    coef = np.zeros((len(pieces), deg))
    for i, (_, _, c) in enumerate(pieces):
        coef[i, :c.size] = c
    return (np.array([p[1] for p in pieces]), np.array([p[0] for p in pieces]), coef)


def run_scipy(r, n, path):
    """The tests' solve_ivp reference over the first ``n`` samples; None if missing."""
    if not path.is_file():
        print(f"scipy reference {path} not found; skipping solve_ivp.")
        return None
    # Imported by path: tests/ is not a package and must not need to be one. The reference
    # imports its sibling modules (reference_eom, reference_curves) by name.
    if str(path.parent) not in sys.path:
        sys.path.insert(0, str(path.parent))
    spec = importlib.util.spec_from_file_location("reference_dynamics", path)
    ref = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = ref          # its dataclasses look their module up there
    spec.loader.exec_module(ref)
    # The reference reads the inputs off a Response; hand it the first n samples only.
    # (It evaluates gearsim's vectorised curve once and re-fits it as a scalar-fast
    # piecewise Chebyshev, as a careful Python RHS would: no numpy per RHS call for k(s).)
    resp = SimpleNamespace(system=r.system, crack=None, t=r.t[:n], initial_state=r.initial_state,
                           load_torque=r.load_torque, mean_mesh_stiffness=r.mean_mesh_stiffness)
    t0 = time.perf_counter()
    out = ref.reference_simulate(resp, rtol=RTOL, atol=RTOL * SCALE)
    elapsed = time.perf_counter() - t0
    return {"time_s": elapsed, "rhs_evaluations": int(out.nfev), "segments": out.n_segments,
            "states": out.states, "accelerations": out.accelerations}


def segments(p, t):
    """Segment edges (k + {0, eps-1, f_P}) T_mesh between t[0] and t[-1], snapped to samples.

    A breakpoint that is a sample time up to round-off is moved onto it, so the sample
    takes the right-hand limit (it starts the next segment), as gearsim and the reference do.
    """
    fr = sorted({0.0, p["eps"] % 1.0, p["fP"] % 1.0})
    T = p["Tmesh"]
    edges = [t[0]]
    for k in range(int(t[-1] / T) + 2):
        for f in fr:
            tb = (k + f) * T
            for j in np.searchsorted(t, tb) + np.array([-1, 0]):   # the two neighbours
                if 0 <= j < t.size and abs(t[j] - tb) <= 1e-9 * T:
                    tb = t[j]
            if edges[-1] < tb < t[-1]:
                edges.append(tb)
    return np.array(edges + [t[-1]])


def run_numbalsoda(r, n):
    """LSODA (numbalsoda) with a numba cfunc RHS, segment by segment; None if missing."""
    try:
        import numba as nb
        from numbalsoda import lsoda, lsoda_sig
    except ImportError as exc:
        print(f"numbalsoda is not usable ({exc}); skipping it "
              "(`pip install numbalsoda numba`; building it needs a Fortran compiler).")
        return None
    s, pair = r.system, r.system.pair
    if s.friction_coefficient != 0 or s.backlash != 0:
        raise SystemExit("the numba RHS implements mu = 0 and b = 0 only")
    Rbp, Rbg = pair.pinion.base_radius, pair.wheel.base_radius
    pb, sA, sD = pair.base_pitch, pair.contact_start, pair.contact_end
    V = Rbp * s.pinion_speed                                # contact travel speed, m/s
    p = {"Tmesh": pb / V, "eps": (sD - sA) / pb, "fP": (pair.pitch_point - sA) / pb}
    Im, Ip, Ig, Il, mp, mg = (s.motor_inertia, s.pinion_inertia, s.wheel_inertia,
                              s.load_inertia, s.pinion_mass, s.wheel_mass)
    kb, cb, kc1, kc2, cc1, cc2 = (s.bearing_stiffness, s.bearing_damping,
                                  s.motor_coupling_stiffness, s.load_coupling_stiffness,
                                  s.motor_coupling_damping, s.load_coupling_damping)
    Tm, TL = s.motor_torque, r.load_torque
    cK = r.mesh_damping_coefficient / r.mean_mesh_stiffness   # C = (c_m / Kbar) K
    his, los, coef = curve_table(s)
    scale = SCALE.copy()

    @nb.njit
    def stiffness(x):
        x = min(max(x, los[0]), his[-1])                       # clamp to the path
        i = min(np.searchsorted(his, x), his.size - 1)
        y = (2.0 * x - los[i] - his[i]) / (his[i] - los[i])
        b1 = b2 = 0.0
        for j in range(coef.shape[1] - 1, 0, -1):
            b1, b2 = coef[i, j] + 2.0 * y * b1 - b2, b1
        return coef[i, 0] + y * b1 - b2

    # The numba curve must be gearsim's curve, or the comparison tests the curve, not the solver.
    grid = np.linspace(los[0], his[-1], 2001)
    k_ref = s.pair_stiffness_curve()(grid)
    k_nb = np.array([stiffness(x) for x in grid])
    if np.max(np.abs(k_nb - k_ref)) > 1e-12 * np.max(k_ref):
        raise SystemExit("the numba stiffness curve does not reproduce pair_stiffness_curve()")

    @nb.njit
    def rhs(t, w, dw, mode, sc):
        """dw = f(t, w * sc) / sc: sc rescales states in place, no array allocation."""
        # mode = [number of pairs, their offsets o_j (s_j = o_j + V t), evaluation counter]
        K = 0.0
        for j in range(int(mode[0])):
            K += stiffness(mode[1 + j] + V * t)
        pm, pp, pg, pl, xp, yp, xg, yg = (w[0] * sc[0], w[1] * sc[1], w[2] * sc[2],
                                          w[3] * sc[3], w[4] * sc[4], w[5] * sc[5],
                                          w[6] * sc[6], w[7] * sc[7])
        vm, vp, vg, vl, vxp, vyp, vxg, vyg = (w[8] * sc[8], w[9] * sc[9], w[10] * sc[10],
                                              w[11] * sc[11], w[12] * sc[12], w[13] * sc[13],
                                              w[14] * sc[14], w[15] * sc[15])
        u = Rbp * pp - Rbg * pg - yp + yg
        ud = Rbp * vp - Rbg * vg - vyp + vyg
        N = K * u + cK * K * ud
        Tc1 = kc1 * (pm - pp) + cc1 * (vm - vp)
        Tc2 = kc2 * (pg - pl) + cc2 * (vg - vl)
        for j in range(8):
            dw[j] = w[8 + j] * sc[8 + j] / sc[j]
        dw[8] = (Tm - Tc1) / Im / sc[8]
        dw[9] = (Tc1 - Rbp * N) / Ip / sc[9]
        dw[10] = (Rbg * N - Tc2) / Ig / sc[10]
        dw[11] = (Tc2 - TL) / Il / sc[11]
        dw[12] = (-kb * xp - cb * vxp) / mp / sc[12]
        dw[13] = (N - kb * yp - cb * vyp) / mp / sc[13]
        dw[14] = (-kb * xg - cb * vxg) / mg / sc[14]
        dw[15] = (-N - kb * yg - cb * vyg) / mg / sc[15]

    # numbalsoda's LSODA takes one scalar atol: integrate w = z / SCALE with atol = rtol,
    # which is exactly the per-state atol = rtol * SCALE on z (rtol is scale-free).
    @nb.cfunc(lsoda_sig)
    def rhs_scaled(t, w_, dw_, data_):
        mode = nb.carray(data_, (5,))
        rhs(t, nb.carray(w_, (16,)), nb.carray(dw_, (16,)), mode, scale)
        mode[4] += 1.0

    @nb.njit
    def mode_at(t):
        """Locked mode of the segment around t: pairs with s_j(t) in [s_A, s_D]."""
        m = np.zeros(5)
        n_mesh = math.floor(V * t / pb)
        while m[0] < 3 and sA - (n_mesh - m[0]) * pb + V * t <= sD:
            m[1 + int(m[0])] = sA - (n_mesh - m[0]) * pb
            m[0] += 1
        return m

    @nb.njit
    def integrate(fp, z0, t, edges, rtol):
        """LSODA per segment; the samples in [ta, tb) come from segment (ta, tb)."""
        Z, A = np.empty((t.size, 16)), np.empty((t.size, 8))
        w, i, nfev, ok, one, acc = z0 / scale, 0, 0.0, True, np.ones(16), np.empty(16)
        for k in range(edges.size - 1):
            ta, tb = edges[k], edges[k + 1]
            mode = mode_at(0.5 * (ta + tb))
            last = k == edges.size - 2
            j = t.size if last else np.searchsorted(t, tb)
            i0 = i + 1 if i < j and t[i] == ta else i   # a sample at ta is the start state
            # LSODA cannot take a zero-length first step: t_eval = ta, samples, tb (once).
            m = j - i0 + (1 if last and j > i0 and t[j - 1] == tb else 2)
            te = np.empty(m)
            te[0] = ta
            te[1:1 + j - i0] = t[i0:j]
            te[-1] = tb
            us, success = lsoda(fp, w, te, data=mode, rtol=rtol, atol=rtol, mxstep=1000000)
            ok = ok and success
            if i0 > i:
                Z[i] = w * scale
            for q in range(i0, j):
                Z[q] = us[1 + q - i0] * scale
            for q in range(i, j):
                rhs(t[q], Z[q], acc, mode, one)          # accelerations from the RHS
                A[q] = acc[8:]
            w, i, nfev = us[-1].copy(), j, nfev + mode[4]
        return Z, A, nfev, ok

    t, z0 = np.ascontiguousarray(r.t[:n]), np.asarray(r.initial_state, float)
    edges = segments(p, t)
    t0 = time.perf_counter()
    integrate(rhs_scaled.address, z0, t[:40], segments(p, t[:40]), RTOL)   # JIT compile
    compile_s = time.perf_counter() - t0
    times = []
    for _ in range(3):                   # cheap enough for a median of 3
        t0 = time.perf_counter()
        Z, A, nfev, ok = integrate(rhs_scaled.address, z0, t, edges, RTOL)
        times.append(time.perf_counter() - t0)
    if not ok:
        print("WARNING: numbalsoda reported a failed segment.")
    import numbalsoda
    return {"version": getattr(numbalsoda, "__version__", "?"), "numba": nb.__version__,
            "time_s": statistics.median(times), "times_s": times, "compile_s": compile_s, "rhs_evaluations": int(nfev),
            "segments": edges.size - 1, "success": bool(ok), "states": Z, "accelerations": A}


def agreement(r, peer, n):
    """max |peer - gearsim| / ptp(gearsim) per signal, over samples with t >= SKIP."""
    m = r.t[:n] >= SKIP
    out = {}
    for name, (kind, col) in SIGNALS.items():
        g = getattr(r, kind)[:n, col][m]
        out[name] = float(np.max(np.abs(peer[kind][m, col] - g)) / np.ptp(g))
    return out


def main(argv=None):
    """Run the benchmark; see the module docstring for the options."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="peers simulate 0.1 s, times scaled to 1 s")
    ap.add_argument("--json", type=Path, metavar="PATH", help="write the results here")
    ap.add_argument("--reference", type=Path, default=REPO / "tests" / "reference_dynamics.py",
                    metavar="PATH", help="the solve_ivp reference (default: %(default)s)")
    args = ap.parse_args(argv)
    peer_duration = 0.1 if args.quick else DURATION
    factor = DURATION / peer_duration        # peers' times are scaled by this to 1 s

    gs, r = run_gearsim(3 if args.quick else 7)
    n = round(peer_duration * r.fs)
    peers = {"numbalsoda LSODA": run_numbalsoda(r, n),
             "scipy solve_ivp DOP853": run_scipy(r, n, args.reference)}
    peers = {k: v for k, v in peers.items() if v is not None}

    tg = gs["time_s"]
    nfev = gs["stats"]["rhs_evaluations"]
    print(f"\n8-DOF paper model, {DURATION:g} simulated s, rtol {RTOL:g}, atol rtol*SCALE, "
          f"20 kHz, {len(r.t)} samples")
    if args.quick:
        print(f"--quick: the peers simulated {peer_duration:g} s; their times and RHS counts"
              f" are x{factor:g} (per 1 simulated s)")
    print(f"{'tool':<26}{'time per sim. s':>16}{'RHS evals':>12}{'ns/eval':>9}"
          f"{'peer/gearsim':>14}")
    print(f"{'gearsim ' + gs['version']:<26}{tg:>14.4f} s{nfev:>12}{tg / nfev * 1e9:>9.0f}"
          f"{'1':>14}")
    for name, res in peers.items():
        t1 = res["time_s"] * factor
        res["time_per_simulated_s"], res["ratio_to_gearsim"] = t1, t1 / tg
        ev = res["rhs_evaluations"] * factor
        print(f"{name:<26}{t1:>14.3f} s{ev:>12.0f}{t1 / ev * 1e9:>9.0f}{t1 / tg:>13.1f}x")
    print(f"gearsim ({gs['method']}): median of {len(gs['times_s'])} runs "
          f"(min {min(gs['times_s']):.4f} s), "
          f"{gs['stats']}\nns/eval = time / RHS evaluations (whole run: solver and output "
          f"included); numbalsoda: median of 3, scipy: one run")
    if "numbalsoda LSODA" in peers:
        print(f"numbalsoda: numba compile {peers['numbalsoda LSODA']['compile_s']:.1f} s "
              f"(not timed)")

    checks = [("gearsim 1 simulated s", f"< {TARGETS['gearsim_s']:g} s",
               tg < TARGETS["gearsim_s"])]
    for key, name in (("scipy_speedup", "scipy solve_ivp DOP853"),
                      ("numbalsoda_speedup", "numbalsoda LSODA")):
        if name in peers:
            checks.append((f"vs {name}", f">= {TARGETS[key]:g}x faster",
                           peers[name]["ratio_to_gearsim"] >= TARGETS[key]))
    real = run_real_gears(3 if args.quick else 5, tg)
    grade = real.get("ISO 1328 grade 6 + relief")
    if grade is not None:
        checks.append(("ISO grade 6 + relief vs ideal", f"<= {TARGETS['real_gears_ratio']:g}x",
                       grade["ratio_to_ideal"] <= TARGETS["real_gears_ratio"]))
    print("\nTargets (one core; printed, not asserted)")
    for what, target, ok in checks:
        print(f"  {what:<34}{target:<16}{'met' if ok else 'NOT met'}")

    print(f"\nAgreement with gearsim: max |peer - gearsim| / ptp(gearsim), "
          f"t in [{SKIP:g}, {r.t[n - 1]:.5f}] s")
    print(f"{'peer':<26}" + "".join(f"{s:>12}" for s in SIGNALS))
    for name, res in peers.items():
        res["agreement"] = a = agreement(r, res, n)
        print(f"{name:<26}" + "".join(f"{a[s]:>12.2e}" for s in SIGNALS))
    build = gs["build_profile"] == "debug"
    if build:
        print("(gearsim debug build: times are not representative)")

    if args.json:
        summary = {"gearsim": gs, "real_gears": real, "targets": TARGETS, "peer_duration_s": peer_duration,
                   "peers": {k: {q: v for q, v in res.items()
                                 if q not in ("states", "accelerations")}
                             for k, res in peers.items()},
                   "meta": {"python": sys.version.split()[0], "platform": platform.platform(),
                            "numpy": np.__version__, "quick": args.quick, "debug_build": build,
                            "RAYON_NUM_THREADS": os.environ["RAYON_NUM_THREADS"]}}
        args.json.write_text(json.dumps(summary, indent=2))
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
