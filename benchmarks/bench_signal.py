"""Benchmark gearsim's transforms, kurtogram and order tracking: tftb, stockwell, PyWavelets, PySDKit, openconmo, SciPy.

One 0.1 s record at 20 kHz (N = 2000) of a synthetic gear signal (harmonics at 1-5 kHz
plus white noise) goes through three cases:

1. SPWVD, 512 frequencies, Hamming windows of 41 (time) and 127 (frequency) samples,
   every sample: ``gearsim.spwvd`` against
   ``tftb.processing.smoothed_pseudo_wigner_ville`` on the analytic signal
   (``scipy.signal.hilbert``, included in the peer's time). The two differ by design
   (tftb is off by one lag), so the agreement max |gearsim - tftb| / max |gearsim| is
   only printed.
2. S-transform, full band: ``gearsim.stransform`` against ``stockwell.st.st``
   (same convention; agreement max |difference| / max |stockwell|, about 1e-12 or less).
3. CWT, 128 log-spaced frequencies 200..8000 Hz: ``gearsim.cwt(normalization="l2")``
   against ``pywt.cwt(method="fft")`` with the wavelet ``cmor2.0-{omega0/2pi}`` and
   scales ``omega0 fs / (2 pi f)``; agreement is the median of |pywt| / |gearsim|
   (close to, not exactly, 1: pywt discretises the wavelet differently).
4. Fast kurtogram, N = 2^16 (3.3 s at 20 kHz: 1000 Hz mesh tone, 4300 Hz ringing every
   25 ms, noise), 7 levels: ``gearsim.kurtogram`` against the two ports of Antoni's code on
   the package index, ``pysdkit.utils.fast_kurtogram`` and
   ``openconmo.kurtogram.fast_kurtogram`` (each on a copy: openconmo changes its input).
   Agreement is max |difference| over the map. PySDKit follows the published algorithm
   (round-off); openconmo subtracts means in place on views of its branches, so its map
   differs by about 1e-5 (same best cell).
5. Order tracking, 10 s at 20 kHz of a run-up 1200 -> 2400 rpm (shaft 20 -> 40 Hz, orders 25,
   50 and 75 plus noise), from the exact speed array onto the default 1000 samples per
   revolution (300k angle steps): ``gearsim.order_track`` against SciPy on the same grid,
   ``scipy.interpolate.CubicSpline`` through the samples, and the classical computed order
   tracking, ``scipy.signal.resample_poly`` to 8 fs (its Kaiser anti-alias FIR) and linear
   interpolation (``np.interp``) at the same step times. Agreement is each peer's max
   |difference| from gearsim and every tool's RMS error against the exact angle samples
   (relative to the signal's RMS).

gearsim runs on one core (``RAYON_NUM_THREADS=1`` and the BLAS/OpenMP thread counts are
set before anything is imported) and again with ``n_threads=2``. Each time is the median
of the repeats. Timings are printed, never asserted.

Usage
-----
::

    python benchmarks/bench_signal.py [--quick] [--json PATH]

``--quick`` uses fewer repeats. If one tftb run on the full record would take more than
60 s, tftb is timed on a shorter record and its time scaled to N (the output says so).
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time

# Before numpy, scipy and gearsim start thread pools: the one-core rows are for one core.
for _var in ("RAYON_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import numpy as np  # after the thread settings, on purpose

FS, N = 20_000.0, 2000
SPWVD = {"n_freqs": 512, "time_window": 41, "freq_window": 127}
CWT_FREQS = np.geomspace(200.0, 8000.0, 128)
OMEGA0 = 6.0
TFTB_LIMIT_S = 60.0


def gear_signal(n=N, fs=FS, seed=0):
    """Sum of 1-5 kHz mesh harmonics (decaying amplitudes, some phase) plus noise."""
    t = np.arange(n) / fs
    rng = np.random.default_rng(seed)
    x = sum(np.cos(2 * np.pi * k * 1000.0 * t + 0.7 * k) / k for k in range(1, 6))
    return x * (1 + 0.2 * np.sin(2 * np.pi * 50.0 * t)) + 0.1 * rng.standard_normal(n)


def timed(fn, repeats):
    """(median seconds, all times, last result) of ``repeats`` calls after one warm-up."""
    out = fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times, out


def row(case, tool, time_s, times_s, **extra):
    """One table row as a dict (also what goes into the JSON)."""
    return {"case": case, "tool": tool, "time_s": time_s, "times_s": times_s, **extra}


def optional(name):
    """Import a peer, or say it is missing and return None."""
    try:
        return __import__(name, fromlist=["_"])
    except ImportError as exc:
        print(f"({name} not available: {exc}; skipped)")
        return None


def case_spwvd(gs, x, reps, peer_reps):
    rows = []
    for nt in (1, 2):
        med, ts, tf = timed(lambda nt=nt: gs.spwvd(x, FS, hop=1, n_threads=nt, **SPWVD), reps)
        rows.append(row(case="SPWVD", tool=f"gearsim ({nt} thr)", time_s=med, times_s=ts))
        ref = tf.values
    proc = optional("tftb.processing")
    if proc is None:
        return rows
    from scipy.signal import hilbert
    h, g = np.hamming(SPWVD["freq_window"]), np.hamming(SPWVD["time_window"])

    def run(n):
        z = hilbert(x[:n])
        return np.real(proc.smoothed_pseudo_wigner_ville(
            z, timestamps=np.arange(1, n + 1), freq_bins=SPWVD["n_freqs"],
            twindow=g, fwindow=h))

    t0 = time.perf_counter()
    run(N // 10)
    estimate = (time.perf_counter() - t0) * 10
    n = N if estimate <= TFTB_LIMIT_S else max(200, int(N * TFTB_LIMIT_S / estimate / 2))
    med, ts, r = timed(lambda: run(n), peer_reps) if n == N else (None, [], None)
    note = ""
    if n < N:    # time the short record, no warm-up, scale linearly in N
        t0 = time.perf_counter()
        r = run(n)
        ts = [(time.perf_counter() - t0) * N / n]
        med = ts[0]
        ref = gs.spwvd(x[:n], FS, hop=1, **SPWVD).values
        note = f" (timed on N={n}, scaled x{N / n:.1f})"
    diff = float(np.abs(ref - r).max() / np.abs(ref).max())
    rows.append(row(case="SPWVD", tool="tftb 0.2" + note, time_s=med, times_s=ts,
                     agreement=f"max|d|/max = {diff:.3g} (differs by design)",
                     agreement_value=diff, record=n))
    return rows


def case_stransform(gs, x, reps, peer_reps):
    rows = []
    for nt in (1, 2):
        med, ts, tf = timed(lambda nt=nt: gs.stransform(x, FS, n_threads=nt), reps)
        rows.append(row(case="S-transform", tool=f"gearsim ({nt} thr)", time_s=med, times_s=ts))
    st = optional("stockwell.st")
    if st is not None:
        med, ts, v = timed(lambda: st.st(x), peer_reps)
        diff = float(np.abs(tf.values - v).max() / np.abs(v).max())
        rows.append(row(case="S-transform", tool="stockwell", time_s=med, times_s=ts,
                         agreement=f"max rel diff = {diff:.3g}", agreement_value=diff))
    return rows


def case_cwt(gs, x, reps, peer_reps):
    rows = []
    for nt in (1, 2):
        med, ts, tf = timed(lambda nt=nt: gs.cwt(x, FS, CWT_FREQS, omega0=OMEGA0,
                                                 normalization="l2", n_threads=nt), reps)
        rows.append(row(case="CWT", tool=f"gearsim ({nt} thr)", time_s=med, times_s=ts))
    pywt = optional("pywt")
    if pywt is not None:
        scales = OMEGA0 * FS / (2 * np.pi * CWT_FREQS)
        wavelet = f"cmor2.0-{OMEGA0 / (2 * np.pi)}"
        med, ts, (c, _) = timed(lambda: pywt.cwt(x, scales, wavelet, method="fft"), peer_reps)
        ratio = float(np.median(np.abs(c) / np.abs(tf.values)))
        rows.append(row(case="CWT", tool=f"pywt {pywt.__version__}", time_s=med, times_s=ts,
                         agreement=f"median |pywt|/|gearsim| = {ratio:.4f}",
                         agreement_value=ratio))
    return rows


KURTOGRAM_N, KURTOGRAM_LEVELS = 2**16, 7


def impulsive_signal(n=KURTOGRAM_N, fs=FS, seed=0):
    """A 1000 Hz tone, decaying 4300 Hz ringing every 500 samples and 0.2 RMS noise."""
    t = np.arange(400) / fs
    wn, zeta = 2 * np.pi * 4300.0, 0.02
    ring = np.exp(-zeta * wn * t) * np.sin(wn * np.sqrt(1 - zeta**2) * t)
    x = np.cos(2 * np.pi * 1000.0 * np.arange(n) / fs)
    for s in range(250, n - 400 + 1, 500):
        x[s:s + 400] += ring
    return x + 0.2 * np.random.default_rng(seed).standard_normal(n)


def case_kurtogram(gs, reps, peer_reps):
    x = impulsive_signal()
    med, ts, k = timed(lambda: gs.kurtogram(x, FS, levels=KURTOGRAM_LEVELS), reps)
    rows = [row(case="kurtogram", tool="gearsim (1 thr)", time_s=med, times_s=ts)]
    peers = {"pysdkit": ("pysdkit.utils", lambda m: m.fast_kurtogram(x.copy(), KURTOGRAM_LEVELS, FS)[0]),
             "openconmo": ("openconmo.kurtogram", lambda m: m.fast_kurtogram(x.copy(), FS, KURTOGRAM_LEVELS)[0])}
    for name, (module, call) in peers.items():
        m = optional(module)
        if m is None:
            continue
        med, ts, kw = timed(lambda m=m, call=call: call(m), peer_reps)
        diff = float(np.abs(np.asarray(kw) - k.kurtosis).max())
        rows.append(row(case="kurtogram", tool=name, time_s=med, times_s=ts,
                         agreement=f"max |diff| = {diff:.3g}", agreement_value=diff))
    return rows


ORDER_DURATION = 10.0


def run_up_signal(duration=ORDER_DURATION, fs=FS):
    """theta = 20 t + t^2 rev (20 -> 40 Hz over 10 s): orders 25, 50, 75; returns
    the record, the speed (rpm) and the noise-free signal as a function of theta (rev)."""
    t = np.arange(int(duration * fs)) / fs
    clean = lambda th: sum(a * np.cos(2 * np.pi * h * th + 0.4 * h) for h, a in ((25, 1.0), (50, 0.5), (75, 0.3)))
    theta = 20 * t + t**2
    x = clean(theta)
    return x, 60 * (20 + 2 * t), clean


def case_order_track(gs, reps, peer_reps):
    from scipy.interpolate import CubicSpline
    from scipy.signal import resample_poly

    x, rpm, clean = run_up_signal()
    t = np.arange(x.size) / FS
    med, ts, tr = timed(lambda: gs.order_track(x, FS, speed=rpm), reps)
    exact = clean(tr.angle / (2 * np.pi))
    scale = float(np.sqrt(np.mean(exact**2)))

    def error(y):
        return float(np.sqrt(np.mean((y - exact) ** 2))) / scale

    rows = [row(case="order_track", tool="gearsim (1 thr)", time_s=med, times_s=ts,
                agreement=f"RMS error {error(tr.values):.2g} ({tr.values.size} steps)", rms_error=error(tr.values))]
    peers = {"scipy CubicSpline": lambda: CubicSpline(t, x)(tr.time),
             "scipy resample_poly 8x + np.interp": lambda: np.interp(tr.time, np.arange(8 * x.size) / (8 * FS),
                                                                     resample_poly(x, 8, 1))}
    for name, call in peers.items():
        med, ts, y = timed(call, peer_reps)
        diff = float(np.abs(y - tr.values).max())
        rows.append(row(case="order_track", tool=name, time_s=med, times_s=ts,
                        agreement=f"max |diff| = {diff:.2g}, RMS error {error(y):.2g}", agreement_value=diff,
                        rms_error=error(y)))
    return rows


def print_table(rows):
    base = {}
    print(f"\n{'case':<12} {'tool':<40} {'median time':>12} {'peer/gearsim':>17}  agreement")
    print("-" * 114)
    for r in rows:
        if r["tool"].startswith("gearsim (1"):
            base[r["case"]] = r["time_s"]
        ratio = "" if r["tool"].startswith("gearsim") else f"{r['time_s'] / base[r['case']]:.1f}x"
        if r["tool"].startswith("gearsim (2"):
            ratio = f"({base[r['case']] / r['time_s']:.2f}x speed-up)"
        r["ratio_to_gearsim_1thr"] = r["time_s"] / base[r["case"]]
        print(f"{r['case']:<12} {r['tool']:<40} {r['time_s'] * 1e3:>9.2f} ms {ratio:>17}  "
              f"{r.get('agreement', '')}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--json", metavar="PATH", help="write the results as JSON")
    args = ap.parse_args(argv)
    import gearsim
    profile = getattr(gearsim._core, "build_profile", lambda: "unknown")()
    if profile == "debug":
        print("WARNING: gearsim has debug assertions on ('ci' profile or `maturin develop`);"
              " use a release build (`pip install .`) for the numbers.")
    reps, fast_peer, slow_peer = (5, 3, 1) if args.quick else (21, 7, 3)
    x = gear_signal()
    print(f"gearsim {gearsim.__version__} ({profile}), numpy {np.__version__}, "
          f"Python {platform.python_version()}; N = {N} at {FS:g} Hz; "
          f"repeats: gearsim {reps}, stockwell/pywt {fast_peer}, tftb {slow_peer}")
    rows = (case_spwvd(gearsim, x, reps, slow_peer)
            + case_stransform(gearsim, x, reps, fast_peer)
            + case_cwt(gearsim, x, reps, fast_peer)
            + case_kurtogram(gearsim, reps, fast_peer)
            + case_order_track(gearsim, reps, fast_peer))
    print_table(rows)
    if args.json:
        meta = {"gearsim": gearsim.__version__, "build_profile": profile,
                "numpy": np.__version__, "python": platform.python_version(),
                "quick": args.quick, "fs": FS, "n": N, "spwvd": SPWVD,
                "cwt_freqs_hz": [200.0, 8000.0, len(CWT_FREQS)], "omega0": OMEGA0}
        with open(args.json, "w") as fh:
            json.dump({"meta": meta, "rows": rows}, fh, indent=2)
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
