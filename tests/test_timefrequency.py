"""SPWVD against a NumPy port of MATLAB tfrspwv, the tftb port's lag offset documented, and
the S-transform against the PyPI stockwell package (docs/signal.md §7, §9)."""

import warnings

import numpy as np
import pytest
import scipy.signal

import gearsim
from gearsim.errors import MemoryLimitError, ParameterError

RNG = np.random.default_rng(7)


def tfrspwv_port(z, n_freqs, g, h):
    """MATLAB Time-Frequency Toolbox tfrspwv.m, transcribed loop by loop (its published loops; docs/signal.md §7)
    (1-based indices kept in the comments): the reference, deliberately slow and literal."""
    z = np.asarray(z, dtype=complex)
    xrow = z.size
    lg, lh = (g.size - 1) // 2, (h.size - 1) // 2
    h = h / h[lh]
    tfr = np.zeros((n_freqs, xrow), dtype=complex)
    for icol in range(xrow):
        ti = icol + 1  # MATLAB time index
        taumax = min(ti + lg - 1, xrow - ti + lg, round(n_freqs / 2) - 1, lh)
        p = np.arange(-min(lg, xrow - ti), min(lg, ti - 1) + 1)
        g2 = g[lg + p] / g[lg + p].sum()
        tfr[0, icol] = np.sum(g2 * z[ti - p - 1] * np.conj(z[ti - p - 1]))
        for tau in range(1, taumax + 1):
            p = np.arange(-min(lg, xrow - ti - tau), min(lg, ti - tau - 1) + 1)
            g2 = g[lg + p] / g[lg + p].sum()
            rp = np.sum(g2 * z[ti + tau - p - 1] * np.conj(z[ti - tau - p - 1]))
            rm = np.sum(g2 * z[ti - tau - p - 1] * np.conj(z[ti + tau - p - 1]))
            tfr[tau, icol] = h[lh + tau] * rp
            tfr[n_freqs - tau, icol] = h[lh - tau] * rm
        tau = round(n_freqs / 2)
        if ti <= xrow - tau and ti >= tau + 1 and tau <= lh:
            p = np.arange(-min(lg, xrow - ti - tau), min(lg, ti - tau - 1) + 1)
            g2 = g[lg + p] / g[lg + p].sum()
            rp = np.sum(g2 * z[ti + tau - p - 1] * np.conj(z[ti - tau - p - 1]))
            rm = np.sum(g2 * z[ti - tau - p - 1] * np.conj(z[ti + tau - p - 1]))
            tfr[tau, icol] = 0.5 * (h[lh + tau] * rp + h[lh - tau] * rm)
    return np.real(np.fft.fft(tfr, axis=0))


@pytest.mark.parametrize("n, n_freqs, lg_len, lh_len", [
    (64, 64, 7, 17), (80, 32, 11, 21), (50, 16, 5, 41), (33, 64, 1, 1),
    (300, 128, 101, 63),  # long time window: the FFT-convolution smoothing path
])
def test_spwvd_matches_the_tfrspwv_port(n, n_freqs, lg_len, lh_len):
    x = RNG.normal(size=n)
    g, h = np.hamming(lg_len), np.hamming(lh_len)
    ours = gearsim.spwvd(x, 1.0, n_freqs=n_freqs, time_window=g, freq_window=h)
    ref = tfrspwv_port(scipy.signal.hilbert(x), n_freqs, g, h)
    assert ours.values.shape == (n_freqs, n)
    err = np.abs(ours.values - ref).max() / np.abs(ref).max()
    assert err <= 1e-9, err  # the bound; measured ~1e-15
    np.testing.assert_allclose(ours.f, np.arange(n_freqs) / (2 * n_freqs))


def test_spwvd_band_and_hop_select_rows_and_columns():
    x = RNG.normal(size=200)
    full = gearsim.spwvd(x, 1000.0, n_freqs=100, time_window=9, freq_window=31)
    part = gearsim.spwvd(x, 1000.0, n_freqs=100, time_window=9, freq_window=31, fmin=100.0, fmax=300.0, hop=4)
    rows = (full.f >= 100) & (full.f <= 300)
    np.testing.assert_allclose(part.values, full.values[rows][:, ::4], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(part.t, full.t[::4])


def test_spwvd_tone_properties():
    # docs/signal.md §7: analytic tone f0 = 0.15, N = 64, g = Hamming(7), h = Hamming(17)
    n = 64
    z_real = np.cos(2 * np.pi * 0.15 * np.arange(n))
    w = gearsim.spwvd(z_real, 1.0, n_freqs=64, time_window=7, freq_window=17)
    interior = w.values[:, 20:44]
    assert np.all(np.argmax(interior, axis=0) == 19)  # 2 f0 N_f = 19.2
    # time marginal = g-smoothed |z|^2 = 1 for a unit analytic tone (interior)
    np.testing.assert_allclose(interior.sum(axis=0) / 64, 1.0, rtol=0.02)


def test_tftb_port_is_off_by_one_lag():
    # The Python tftb 0.2 port stores the lag-tau product in the row of lag tau + 1 (signal
    # docs/signal.md §7): on the same tone its peak sits at bin 15 instead of tfrspwv's 19 and it has
    # large negative lobes. gearsim follows tfrspwv.
    # tftb pins numpy<2 though its SPWVD runs on numpy 2, so it is not in the [test] extra:
    # .ci/run installs it with --no-deps (README: "pip install --no-deps tftb==0.2.0")
    from tftb.processing import smoothed_pseudo_wigner_ville

    n = 64
    z = np.exp(2j * np.pi * 0.15 * np.arange(n))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        port = smoothed_pseudo_wigner_ville(z, timestamps=np.arange(1, n + 1), freq_bins=n,
                                            twindow=np.hamming(7), fwindow=np.hamming(17))
    ours = gearsim.spwvd(z.real, 1.0, n_freqs=n, time_window=7, freq_window=17)
    ref = tfrspwv_port(z, n, np.hamming(7), np.hamming(17))
    assert np.argmax(ref[:, 32]) == 19 and np.argmax(ours.values[:, 32]) == 19
    assert np.argmax(port[:, 32]) != 19
    interior = slice(16, 48)  # a window length away from the ends
    assert port[:, interior].min() < -0.5 * port[:, interior].max()  # the negative lobes of the shifted lags
    assert ref[:, interior].min() > -0.05 * ref[:, interior].max()


@pytest.mark.parametrize("n", [128, 129, 500])
def test_stransform_matches_the_stockwell_package(n):
    from stockwell import st

    x = RNG.normal(size=n)
    ours = gearsim.stransform(x, 1.0).values
    ref = st.st(x)
    assert ours.shape == ref.shape
    err = np.abs(ours - ref).max() / np.abs(ref).max()
    assert err <= 1e-9, err
    lo, hi = 5, 30
    band = gearsim.stransform(x, float(n), fmin=lo, fmax=hi).values
    ref_band = st.st(x, lo, hi)
    assert np.abs(band - ref_band).max() <= 1e-9 * np.abs(ref_band).max()


def test_stransform_amplitude_round_trip_and_hop():
    n = 256
    x = 2.5 * np.cos(2 * np.pi * 20 * np.arange(n) / n)
    s = gearsim.stransform(x, float(n))
    np.testing.assert_allclose(np.abs(s.values[20]), 2.5, rtol=1e-9)  # |S| = A (analytic convention)
    y = RNG.normal(size=n)
    back = gearsim.istransform(gearsim.stransform(y, 1.0))
    assert np.abs(back - y).max() < 1e-10
    sub = gearsim.stransform(y, 1.0, hop=4)
    np.testing.assert_allclose(sub.values, gearsim.stransform(y, 1.0).values[:, ::4], rtol=1e-12, atol=1e-14)
    with pytest.raises(ParameterError, match="full band"):
        gearsim.istransform(sub)


def test_crack_shocks_in_the_max_component():
    # paper Fig. 18: the maximum over frequency of each transform of the residual peaks once
    # per pinion revolution (0.025 s) with a cracked tooth
    s = gearsim.System.paper()
    r = gearsim.simulate(s, duration=0.1, transient=0.1, crack=gearsim.Crack(2.0e-3), output="measured")
    res = gearsim.residual(r.y_p_acc, r.fs, 1000.0, 40.0).residual
    for tfr in (gearsim.stransform(res, r.fs, fmin=500.0, fmax=8000.0, hop=4),
                gearsim.spwvd(res, r.fs, n_freqs=256, time_window=41, freq_window=127, hop=4)):
        m = gearsim.max_component(tfr)
        assert m.peaks.size >= 3, tfr.kind
        np.testing.assert_allclose(m.periods(), 0.025, atol=0.0015)


def test_memory_limit_and_bad_input():
    x = np.zeros(20_000)
    with pytest.raises(MemoryLimitError, match=r"this S-transform would need 2\.98\d GiB \(limit 2\.000 GiB\): narrow the band"):
        gearsim.stransform(x, 20_000.0)
    with pytest.raises(MemoryLimitError, match="SPWVD would need"):
        gearsim.spwvd(x, 20_000.0, time_window=11, freq_window=101)
    assert issubclass(MemoryLimitError, ValueError)
    small = gearsim.stransform(x, 20_000.0, fmax=1000.0, hop=10, memory_limit=1e8)
    assert small.values.shape == (1001, 2000)
    with pytest.raises(ParameterError, match=r"fmax = 15000.0 is out of range: 0 < fmax <= fs/2"):
        gearsim.stransform(x[:100], 20_000.0, fmax=15_000.0)
    with pytest.raises(ParameterError, match="holds no frequency bin"):
        gearsim.stransform(x[:100], 20_000.0, fmin=1010.0, fmax=1020.0)
    with pytest.raises(ParameterError, match="time_window = 8 is out of range: an odd length"):
        gearsim.spwvd(x[:100], 1.0, time_window=8)
    with pytest.raises(ParameterError, match="freq_window = 301 is out of range: a window no longer"):
        gearsim.spwvd(x[:100], 1.0, freq_window=301)
    with pytest.raises(ParameterError, match=r"x\[0\] = nan"):
        gearsim.stransform(np.r_[np.nan, x[:10]], 1.0)
    with pytest.raises(ParameterError, match="fs = -1.0"):
        gearsim.spwvd(x[:100], -1.0)


def test_cwt_tone_amplitude_and_ridge():
    fs, n = 20_000.0, 4000
    x = 1.7 * np.cos(2 * np.pi * 1000.0 * np.arange(n) / fs)
    freqs = np.linspace(500.0, 2000.0, 61)
    w = gearsim.cwt(x, fs, freqs)
    interior = slice(1000, 3000)
    mag = np.abs(w.values[:, interior])
    assert np.all(freqs[np.argmax(mag, axis=0)] == 1000.0)
    np.testing.assert_allclose(mag[freqs == 1000.0], 1.7, rtol=1e-9)  # L1: |W| = A on its row
    assert w.kind == "cwt" and w.values.shape == (61, n)


def test_cwt_tracks_a_chirp():
    fs, n = 20_000.0, 8000
    t = np.arange(n) / fs
    f0, f1 = 500.0, 3000.0
    x = np.cos(2 * np.pi * (f0 * t + (f1 - f0) * t**2 / (2 * t[-1])))
    freqs = np.linspace(300.0, 3500.0, 161)  # 20 Hz apart
    w = gearsim.cwt(x, fs, freqs, omega0=12.0)
    inst = f0 + (f1 - f0) * t / t[-1]
    ridge = freqs[np.argmax(np.abs(w.values), axis=0)]
    interior = slice(1500, n - 1500)
    # within 2 % of the instantaneous frequency (the wavelet's own bandwidth is ~ f / omega0)
    assert np.max(np.abs(ridge[interior] / inst[interior] - 1)) < 0.02


@pytest.mark.parametrize("f", [500.0, 1000.0, 2000.0, 3000.0])
def test_cwt_l2_matches_pywavelets(f):
    import pywt
    fs, n, w0 = 20_000.0, 4000, 6.0
    x = 1.5 * np.cos(2 * np.pi * f * np.arange(n) / fs)
    scale = w0 * fs / (2 * np.pi * f)  # samples
    ours = gearsim.cwt(x, fs, [f], normalization="l2").values[0]
    theirs, _ = pywt.cwt(x, [scale], f"cmor2.0-{w0 / (2 * np.pi)}", method="fft")
    omega = 2 * np.pi * f / fs
    # pywt differences its integrated wavelet: a factor sin(w/2)/(w/2) (docs/signal.md §8)
    sinc = np.sin(omega / 2) / (omega / 2)
    mid = slice(1000, 3000)
    # on average to 0.2 %; sample by sample pywt's resampled filter adds a ripple of up to
    # 0.4 % at 2 kHz (its integrated wavelet is sampled at k / s on a 2^12 grid), hence 1 %
    assert np.median(np.abs(theirs[0, mid])) == pytest.approx(sinc * np.median(np.abs(ours[mid])), rel=2e-3)
    np.testing.assert_allclose(np.abs(theirs[0, mid]), sinc * np.abs(ours[mid]), rtol=1e-2)
    np.testing.assert_allclose(np.abs(ours[mid]), 1.5 * np.sqrt(scale) / 2, rtol=1e-9)


def test_cwt_impulse_cone_and_threads():
    fs, n = 20_000.0, 4000
    x = np.zeros(n)
    x[2000] = 1.0
    freqs = np.array([500.0, 1000.0, 4000.0])
    w = gearsim.cwt(x, fs, freqs)
    assert np.all(np.argmax(np.abs(w.values), axis=1) == 2000)
    widths = [(np.abs(row) > 0.5 * np.abs(row).max()).sum() for row in w.values]
    assert widths[0] > widths[1] > widths[2]  # spread proportional to the scale
    one = gearsim.cwt(x, fs, freqs, n_threads=1).values
    np.testing.assert_array_equal(one, w.values)


def test_cwt_bad_input():
    x = np.zeros(100)
    with pytest.raises(ParameterError, match=r"freqs = 12000.0 is out of range: 0 < f <= fs/2"):
        gearsim.cwt(x, 20_000.0, [1000.0, 12_000.0])
    with pytest.raises(ParameterError, match="omega0 = 1.0 is out of range"):
        gearsim.cwt(x, 20_000.0, [1000.0], omega0=1.0)
    with pytest.raises(ParameterError, match="normalization = 'l3'"):
        gearsim.cwt(x, 20_000.0, [1000.0], normalization="l3")
    with pytest.raises(MemoryLimitError, match="this CWT would need"):
        gearsim.cwt(np.zeros(20_000), 20_000.0, np.linspace(10, 10_000, 1000), memory_limit=1e8)


def morse_profile(f0, f, beta, gamma):
    """|psi^(s w0)| / 2 of the generalised Morse wavelet on row f for a tone at f0:
    exp((beta / gamma) (ln q - q + 1)) with q = (f0 / f)^gamma (peak 1 at f = f0)."""
    q = (f0 / f) ** gamma
    return np.exp(beta / gamma * (np.log(q) - q + 1))


@pytest.mark.parametrize("beta, gamma", [(20.0, 3.0), (5.0, 2.0), (60.0, 3.0), (8.0, 1.5)])
def test_cwt_morse_amplitude_peak_and_profile(beta, gamma):
    fs, n, f0, amp = 20_000.0, 4000, 1000.0, 1.3
    x = amp * np.sin(2 * np.pi * f0 * np.arange(n) / fs)
    freqs = np.linspace(700.0, 1400.0, 141)  # 5 Hz apart, f0 on the grid
    w = gearsim.cwt(x, fs, freqs, wavelet="morse", beta=beta, gamma=gamma)
    mag = np.abs(w.values[:, 1000:3000])
    # peak frequency w_p = (beta / gamma)^(1 / gamma): the ridge sits on the tone's row
    assert np.all(freqs[np.argmax(mag, axis=0)] == f0)
    # L1: |W| = A on the tone's row, and the analytic profile across rows (edges excluded)
    np.testing.assert_allclose(mag[freqs == f0], amp, rtol=1e-9)
    profile = np.broadcast_to(amp * morse_profile(f0, freqs, beta, gamma)[:, None], mag.shape)
    # measured: 6e-12 relative; atol for beta = 60, whose outer rows are 6e-8 of the peak and
    # carry the FFT's absolute round-off (1.5e-14)
    np.testing.assert_allclose(mag, profile, rtol=1e-8, atol=1e-12)
    assert w.params["peak_omega"] == pytest.approx((beta / gamma) ** (1 / gamma), rel=1e-15)
    # L2: |W| = A sqrt(s fs) / 2 with s = w_p / (2 pi f)
    l2 = gearsim.cwt(x, fs, [f0], wavelet="morse", beta=beta, gamma=gamma, normalization="l2")
    s = (beta / gamma) ** (1 / gamma) / (2 * np.pi * f0)
    np.testing.assert_allclose(np.abs(l2.values[0, 1000:3000]), amp * np.sqrt(s * fs) / 2, rtol=1e-9)


def test_cwt_morse_defaults_and_bad_input():
    x = np.cos(2 * np.pi * 0.05 * np.arange(400))
    w = gearsim.cwt(x, 1.0, [0.05], wavelet="morse")
    assert (w.params["beta"], w.params["gamma"]) == (20.0, 3.0)
    assert abs(np.abs(w.values[0, 200]) - 1.0) < 1e-9
    with pytest.raises(ParameterError, match="beta = 0.0 is out of range: a finite number > 0"):
        gearsim.cwt(x, 1.0, [0.05], wavelet="morse", beta=0.0)
    with pytest.raises(ParameterError, match="gamma = -1.0 is out of range: a finite number > 0"):
        gearsim.cwt(x, 1.0, [0.05], wavelet="morse", gamma=-1.0)
    with pytest.raises(ParameterError, match="omega0 = 6.0 is a Morlet wavelet parameter"):
        gearsim.cwt(x, 1.0, [0.05], wavelet="morse", omega0=6.0)
    with pytest.raises(ParameterError, match="beta = 20.0 is a Morse wavelet parameter"):
        gearsim.cwt(x, 1.0, [0.05], beta=20.0)
    with pytest.raises(ParameterError, match="wavelet = 'mexh' is not one of 'morlet', 'morse'"):
        gearsim.cwt(x, 1.0, [0.05], wavelet="mexh")
    with pytest.raises(gearsim.errors.ParameterTypeError, match="gamma must be a real number"):
        gearsim.cwt(x, 1.0, [0.05], wavelet="morse", gamma="3")


def test_float32_output_halves_the_memory():
    x = RNG.normal(size=512)
    for transform in (lambda **k: gearsim.stransform(x, 1.0, **k), lambda **k: gearsim.cwt(x, 1.0, [0.05, 0.1, 0.2], **k)):
        full = transform().values
        half = transform(dtype="float32").values
        assert full.dtype == np.complex128 and half.dtype == np.complex64
        assert half.nbytes * 2 == full.nbytes
        np.testing.assert_allclose(half, full, rtol=0, atol=1e-6 * np.abs(full).max())
    big = np.zeros(20_000)
    with pytest.raises(MemoryLimitError):
        gearsim.stransform(big, 20_000.0, fmax=5000.0, memory_limit=2**30)  # 1.6 GB > 1 GiB
    ok = gearsim.stransform(big, 20_000.0, fmax=5000.0, hop=20, dtype="float32", memory_limit=2**30)  # 40 MB
    assert ok.values.dtype == np.complex64


@pytest.mark.parametrize("time_window", [41, 301])  # direct and FFT-convolution smoothing
def test_spwvd_float32_follows_float64(time_window):
    # a gear-like record: mesh harmonics, a shaft modulation and noise
    fs, n = 20_000.0, 2000
    t = np.arange(n) / fs
    x = sum(np.cos(2 * np.pi * 1000.0 * k * t) / k for k in (1, 2, 3)) * (1 + 0.3 * np.cos(2 * np.pi * 40.0 * t))
    x = x + 0.1 * RNG.normal(size=n)
    kw = dict(n_freqs=512, time_window=time_window, freq_window=127, hop=2, fmax=6000.0)
    full = gearsim.spwvd(x, fs, **kw)
    half = gearsim.spwvd(x, fs, dtype="float32", **kw)
    assert full.values.dtype == np.float64 and half.values.dtype == np.float32
    assert half.values.nbytes * 2 == full.values.nbytes
    np.testing.assert_array_equal(half.f, full.f)
    np.testing.assert_array_equal(half.t, full.t)
    err = np.abs(half.values - full.values).max() / np.abs(full.values).max()
    # float32 lag table and column FFTs: measured 1.2e-7 (direct) and 1.5e-7 (FFT path), i.e.
    # about one float32 epsilon of the peak; 1e-6 leaves room for other FFT plans
    assert err < 1e-6, err


def test_spwvd_float32_memory_check_counts_four_and_eight_bytes():
    x = RNG.normal(size=1000)
    rows, cols, nf = 129, 500, 256      # fmax = fs/4 keeps rows 0..128; hop 2
    need32 = rows * cols * 4 + nf * cols * 8
    kw = dict(n_freqs=nf, time_window=21, freq_window=101, hop=2, fmax=0.25)
    with pytest.raises(MemoryLimitError, match=r"SPWVD would need .*or use dtype=\"float32\""):
        gearsim.spwvd(x, 1.0, memory_limit=need32 * 1.5, **kw)  # float64 needs 2 * need32
    w = gearsim.spwvd(x, 1.0, memory_limit=need32 * 1.001, dtype="float32", **kw)
    assert w.values.shape == (rows, cols)
    with pytest.raises(MemoryLimitError):
        gearsim.spwvd(x, 1.0, memory_limit=need32 * 0.999, dtype="float32", **kw)
    with pytest.raises(ParameterError, match="dtype = 'float16' is not one of 'float64', 'float32'"):
        gearsim.spwvd(x, 1.0, dtype="float16")


def test_module_wide_memory_limit():
    from gearsim import timefrequency as tf

    x = np.zeros(2000)  # a full S-transform: 1001 x 2000 complex128 = 32 MB
    assert tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT == 2 * 1024**3
    previous = tf.set_memory_limit(1e6)
    try:
        assert previous == tf.DEFAULT_MEMORY_LIMIT and tf.get_memory_limit() == 1e6
        for call in (lambda **k: gearsim.stransform(x, 1.0, **k), lambda **k: gearsim.spwvd(x, 1.0, **k),
                     lambda **k: gearsim.cwt(x, 1.0, np.linspace(0.01, 0.5, 100), **k)):
            with pytest.raises(MemoryLimitError, match=r"limit 0\.001 GiB"):
                call()
            call(memory_limit=1e9)  # a call's own limit wins over the module-wide one
        assert tf.set_memory_limit(None) == 1e6  # None: back to the default
        assert tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT
    finally:
        tf.set_memory_limit(previous)
    with tf.temporary_memory_limit(5e5) as limit:
        assert limit == 5e5 == tf.get_memory_limit()
        with pytest.raises(MemoryLimitError, match=r"limit 0\.000 GiB"):
            gearsim.stransform(x, 1.0)
    assert tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT
    with pytest.raises(KeyError), tf.temporary_memory_limit(1e3):
        raise KeyError("restored on the way out")
    assert tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT
    for bad, err, msg in ((0, ParameterError, r"{} = 0\.0 is out of range: a finite number > 0 \(bytes\)"),
                          (-5.0, ParameterError, r"{} = -5\.0 is out of range"),
                          (float("inf"), ParameterError, r"{} = inf is out of range"),
                          ("1GB", gearsim.errors.ParameterTypeError, "{} must be a real number")):
        with pytest.raises(err, match="^" + msg.format("limit")):
            tf.set_memory_limit(bad)
        with pytest.raises(err, match="^" + msg.format("memory_limit")):
            gearsim.stransform(x, 1.0, memory_limit=bad)
    assert tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT  # a refused value changes nothing


def test_ctrl_c_interrupts_a_long_transform():
    import _thread
    import threading
    import time

    # 2000 rows of 200 000-point inverse FFTs: seconds of work, 64 MB of output
    x = RNG.normal(size=200_000)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gearsim.stransform(x, 20_000.0, fmax=200.0, hop=100)
    finally:
        timer.cancel()
    assert time.perf_counter() - start < 2.0
