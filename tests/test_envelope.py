"""Envelope spectrum and spectral kurtosis against independent NumPy/SciPy implementations and
analytic values (docs/signal.md §12-13)."""

import numpy as np
import pytest
import scipy.signal

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

FS = 20000.0


def np_window(name, n):
    return scipy.signal.get_window("boxcar" if name == "rectangular" else name, n, fftbins=True)


def reference_envelope_spectrum(x, fs, band, kind, window):
    """Band-pass by a symmetric FFT mask, scipy's Hilbert transform, then the amplitude spectrum."""
    if band is None:
        xb = x
    else:
        f = np.abs(np.fft.fftfreq(x.size, 1 / fs))
        xb = np.fft.ifft(np.fft.fft(x) * ((f >= band[0]) & (f <= band[1]))).real
    z = scipy.signal.hilbert(xb)
    e = np.abs(z) ** 2 if kind == "squared" else np.abs(z)
    w = np_window(window, x.size)
    a = np.abs(np.fft.rfft((e - e.mean()) * w)) / w.sum()
    a[1:] *= 2
    if x.size % 2 == 0:
        a[-1] /= 2
    return a


@pytest.mark.parametrize("n", [4000, 4001, 12345])
@pytest.mark.parametrize("kind", ["squared", "plain"])
@pytest.mark.parametrize("band", [None, (2150.3, 4870.9), (100.0, 9900.0), (0.0, 3000.0), (5000.0, 10000.0)])
@pytest.mark.parametrize("window", ["hann", "rectangular"])
def test_envelope_spectrum_against_scipy_band_pass_and_hilbert(n, kind, band, window):
    rng = np.random.default_rng(n)
    x = rng.standard_normal(n) + 0.4
    s = gearsim.envelope_spectrum(x, FS, band=band, kind=kind, window=window)
    want = reference_envelope_spectrum(x, FS, band, kind, window)
    assert isinstance(s, gearsim.Spectrum) and s.window == window and s.fs == FS
    np.testing.assert_allclose(s.frequency, np.fft.rfftfreq(n, 1 / FS), rtol=1e-15)
    assert np.abs(s.amplitude - want).max() <= 1e-9 * want.max()


def test_am_tone_reads_its_modulation():
    # A = 2, m = 0.5, fc = 3 kHz, 40 Hz: plain m A = 1, squared 2 m A^2 = 4 at 40 Hz, m^2 A^2 / 2 = 0.5 at 80 Hz
    t = np.arange(20000) / FS
    x = 2.0 * (1 + 0.5 * np.cos(2 * np.pi * 40 * t)) * np.cos(2 * np.pi * 3000 * t)
    plain = gearsim.envelope_spectrum(x, FS, band=(2500, 3500), kind="plain", window="rectangular")
    ses = gearsim.envelope_spectrum(x, FS, band=(2500.0, 3500.0), window="rectangular")
    assert plain.amplitude[40] == pytest.approx(1.0, abs=1e-12)
    assert ses.amplitude[40] == pytest.approx(4.0, abs=1e-12) and ses.amplitude[80] == pytest.approx(0.5, abs=1e-12)
    # every other bin is round-off (2.6e-13 here; the FFT's rounding varies with its SIMD path)
    assert np.delete(ses.amplitude, [40, 80]).max() < 1e-12
    assert np.delete(plain.amplitude, [40]).max() < 1e-12


BAND_RANGE = r"is out of range: \(f1, f2\) Hz with 0 <= f1 < f2 <= fs/2 = 10000.0 Hz and f2 - f1 >= 2 fs/N = 20 Hz \(N = 2000 samples\)$"


@pytest.mark.parametrize("band, shown", [((-0.5, 100.0), "(-0.5, 100.0)"), ((-5, 100), "(-5.0, 100.0)"),
                                         ((100.0, 10000.5), "(100.0, 10000.5)"), ((3000.0, 2000.0), "(3000.0, 2000.0)"),
                                         ((100.0, 119.0), "(100.0, 119.0)"), ((np.nan, 200.0), "(nan, 200.0)"),
                                         ((100.0, np.inf), "(100.0, inf)")])
def test_bad_band(band, shown):
    x = np.random.default_rng(1).standard_normal(2000)
    with pytest.raises(ParameterError, match=r"^band = " + shown.replace("(", r"\(").replace(")", r"\)") + " " + BAND_RANGE):
        gearsim.envelope_spectrum(x, FS, band=band)
    assert gearsim.envelope_spectrum(x, FS, band=(100.0, 120.0)).amplitude.size == 1001  # two bins: enough


@pytest.mark.parametrize("band", ["2500-3500", (1.0, 2.0, 3.0), 3000.0, ("a", 3000.0)])
def test_band_of_the_wrong_type(band):
    with pytest.raises(ParameterTypeError, match="band"):
        gearsim.envelope_spectrum(np.ones(100), FS, band=band)


def test_bad_kind_window_signal_and_fs():
    x = np.random.default_rng(2).standard_normal(500)
    with pytest.raises(ParameterError, match=r"^kind = 'cubic' is not one of 'squared', 'plain'$"):
        gearsim.envelope_spectrum(x, FS, kind="cubic")
    with pytest.raises(ParameterTypeError, match=r"^kind must be a str"):
        gearsim.envelope_spectrum(x, FS, kind=2)
    with pytest.raises(ParameterError, match=r"^window = 'hanning' is not one of 'hann', 'hamming', 'flattop', 'rectangular'$"):
        gearsim.envelope_spectrum(x, FS, window="hanning")
    with pytest.raises(ParameterError, match=r"^x = \[\] is out of range"):
        gearsim.envelope_spectrum([], FS)
    with pytest.raises(ParameterError, match=r"^x\[3\] = nan is out of range: finite numbers"):
        gearsim.envelope_spectrum(np.where(np.arange(500) == 3, np.nan, x), FS)
    with pytest.raises(ParameterError, match=r"^fs = 0.0 is out of range: a finite frequency > 0 \(Hz\)$"):
        gearsim.envelope_spectrum(x, 0.0)


# ---------------------------------------------------------------- spectral kurtosis


def reference_sk(x, nperseg, hop, window):
    """The STFT estimator written directly: segments as a strided view, NumPy's rfft."""
    w = np_window(window, nperseg)
    k = 1 + (x.size - nperseg) // hop
    segs = np.stack([x[j * hop:j * hop + nperseg] for j in range(k)]) * w
    p = np.abs(np.fft.rfft(segs, axis=1)) ** 2
    return (p**2).mean(axis=0) / p.mean(axis=0) ** 2 - 2, k


def impulse_train(p=500, nperseg=256, hop=4):
    x = np.zeros(400 * p + nperseg - hop)
    x[::p] = 1.0
    return x


@pytest.mark.parametrize("window, want", [("hann", 1.797743), ("rectangular", -0.046875)])
@pytest.mark.parametrize("hop", [1, 4])
def test_impulse_train_is_flat_at_its_analytic_value(window, want, hop):
    sk = gearsim.spectral_kurtosis(impulse_train(hop=hop), FS, nperseg=256, hop=hop, window=window)
    w = np_window(window, 256)
    exact = 500 * np.sum(w**4) / np.sum(w**2) ** 2 - 2
    assert exact == pytest.approx(want, abs=5e-7)
    assert np.abs(sk.kurtosis[1:128] - exact).max() < 1e-9
    assert np.isnan(sk.kurtosis[[0, 128]]).all()
    assert sk.segments == (400 * 500) // hop and sk.hop == hop and sk.frequency[1] == FS / 256


@pytest.mark.parametrize("nperseg, hop", [(256, None), (100, 7), (64, 64), (33, 10)])
@pytest.mark.parametrize("window", ["hann", "hamming", "flattop", "rectangular"])
def test_against_an_independent_numpy_estimator(nperseg, hop, window):
    x = np.random.default_rng(nperseg).standard_normal(5003) ** 3  # heavy-tailed: SK well away from 0
    sk = gearsim.spectral_kurtosis(x, FS, nperseg=nperseg, hop=hop, window=window)
    want, k = reference_sk(x, nperseg, hop or nperseg // 4, window)
    assert sk.segments == k
    inner = slice(1, (nperseg + 1) // 2)  # bins 0 and nperseg/2 are NaN without the correction
    assert np.abs(sk.kurtosis[inner] - want[inner]).max() < 1e-9
    corrected = gearsim.spectral_kurtosis(x, FS, nperseg=nperseg, hop=hop, window=window, correct_bias=True)
    w2 = np.fft.fft(np_window(window, nperseg) ** 2)
    bias = np.abs(w2[(2 * np.arange(want.size)) % nperseg]) ** 2 / np.abs(w2[0]) ** 2
    assert np.abs(corrected.kurtosis - (want - bias)).max() < 1e-9


def k_eff(window, nperseg, hop, k):
    w = np_window(window, nperseg)
    rho = [np.dot(w[lag * hop:], w[:nperseg - lag * hop]) / np.dot(w, w) for lag in range(1, -(-nperseg // hop))]
    return k / (1 + 2 * sum((1 - lag / k) * r**4 for lag, r in enumerate(rho, start=1)))


def test_gaussian_noise_is_zero_within_its_standard_error():
    # Var SK = 4 / K_eff per bin (delta method; K_eff counts overlap as |rho_l|^4), mean -2/K.
    # Neighbouring bins of a Hann window correlate as |rho|^4, rho = -2/3 (one bin apart) and
    # 1/6 (two), which sets the standard error of a mean over bins.
    rng = np.random.default_rng(12)
    records = [gearsim.spectral_kurtosis(rng.standard_normal(2**18), FS, nperseg=256) for _ in range(8)]
    sk = records[0]
    assert sk.effective_segments == pytest.approx(k_eff("hann", 256, 64, sk.segments), rel=1e-12)
    assert sk.segments / sk.effective_segments == pytest.approx(1.38, abs=0.01)
    inner = np.stack([r.kurtosis[1:128] for r in records])
    per_bin = 4 / sk.effective_segments
    se = np.sqrt(per_bin / inner.size * (1 + 2 * ((2 / 3) ** 4 + (1 / 6) ** 4)))
    assert abs(inner.mean() + 2 / sk.segments) < 3 * se, (inner.mean(), se)  # measured: 1.2 se
    assert abs(inner.mean()) < 3 * se
    # the spread across bins is the derived variance: 8 x 127 bins give it to about 5 %
    assert inner.var(axis=1).mean() == pytest.approx(per_bin, rel=0.2)
    assert sk.threshold(0.01) == pytest.approx(2.3263478740 * 2 / np.sqrt(sk.effective_segments), rel=1e-9)
    assert 0.01 < np.mean(inner > sk.threshold(0.05)) < 0.1


def test_result_object():
    sk = gearsim.spectral_kurtosis(impulse_train(), FS, nperseg=256, hop=4)
    d = sk.to_dict()
    assert d["nperseg"] == 256 and d["window"] == "hann" and d["correct_bias"] is False
    da = sk.to_xarray()
    assert da.dims == ("frequency",) and da["frequency"].attrs["units"] == "Hz"
    np.testing.assert_array_equal(da.values, sk.kurtosis)
    assert da.attrs["segments"] == sk.segments
    import matplotlib

    matplotlib.use("Agg")
    ax = sk.plot(p=None)
    assert ax.get_ylabel() == "spectral kurtosis"


def test_bad_spectral_kurtosis_inputs():
    x = np.random.default_rng(3).standard_normal(1000)
    for nperseg in (3, 1001, -1, 0):
        with pytest.raises(ParameterError, match=rf"^nperseg = {nperseg} is out of range: 4 <= nperseg <= len\(x\) = 1000 samples$"):
            gearsim.spectral_kurtosis(x, FS, nperseg=nperseg)
    for hop in (0, 65, -4):
        with pytest.raises(ParameterError, match=rf"^hop = {hop} is out of range: 1 <= hop <= nperseg = 64 samples$"):
            gearsim.spectral_kurtosis(x, FS, nperseg=64, hop=hop)
    with pytest.raises(ParameterTypeError, match=r"^nperseg must be an int, got float 256.0; pass 256"):
        gearsim.spectral_kurtosis(x, FS, nperseg=256.0)
    with pytest.raises(ParameterTypeError, match=r"^hop must be an int"):
        gearsim.spectral_kurtosis(x, FS, nperseg=64, hop="4")
    with pytest.raises(ParameterTypeError, match=r"^correct_bias must be a bool"):
        gearsim.spectral_kurtosis(x, FS, nperseg=64, correct_bias=1)
    with pytest.raises(ParameterError, match=r"^window = 'kaiser' is not one of"):
        gearsim.spectral_kurtosis(x, FS, nperseg=64, window="kaiser")
    with pytest.raises(ParameterError, match=r"^x\[0\] = inf is out of range"):
        gearsim.spectral_kurtosis(np.r_[np.inf, x], FS, nperseg=64)
    with pytest.raises(ParameterError, match=r"^x = \[\] is out of range"):
        gearsim.spectral_kurtosis([], FS, nperseg=64)
    sk = gearsim.spectral_kurtosis(x, FS, nperseg=64)
    for p in (0.0, 1.0, -0.5, np.nan):
        with pytest.raises(ParameterError, match=r"^p = .* is out of range: a false-alarm probability 0 < p < 1$"):
            sk.threshold(p)
