"""Spectrum, analytic signal, TSA, residual/difference and indicators against numpy/scipy
and hand computations (docs/signal.md §2-6)."""

import numpy as np
import pytest
import scipy.signal
import scipy.stats

import gearsim
from gearsim.errors import ParameterError

FS, FM, FR = 20000.0, 1000.0, 40.0  # gearsim's paper numbers: 500 samples per revolution
RNG = np.random.default_rng(2026)


@pytest.mark.parametrize("window", ["hann", "hamming", "flattop", "rectangular"])
@pytest.mark.parametrize("n", [1000, 1001])
def test_spectrum_against_numpy(window, n):
    x = RNG.normal(size=n) + 0.3
    s = gearsim.spectrum(x, FS, window=window)
    w = scipy.signal.get_window("boxcar" if window == "rectangular" else window, n, fftbins=True)
    a = np.abs(np.fft.rfft((x - x.mean()) * w)) / w.sum()
    a[1:] *= 2
    if n % 2 == 0:
        a[-1] /= 2
    np.testing.assert_allclose(s.amplitude, a, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(s.frequency, np.fft.rfftfreq(n, 1 / FS), rtol=1e-15)


def test_sine_amplitude_and_flattop_off_bin():
    t = np.arange(4000) / FS
    assert gearsim.spectrum(2.0 * np.cos(2 * np.pi * 1000 * t), FS).at(1000) == pytest.approx(2.0, rel=1e-12)
    off = gearsim.spectrum(2.0 * np.cos(2 * np.pi * 1002.5 * t), FS, window="flattop")
    assert off.amplitude.max() == pytest.approx(2.0, rel=2e-3)  # flat top: within 0.01 dB between bins


@pytest.mark.parametrize("n", [10, 11, 512, 999])
def test_analytic_signal_against_scipy(n):
    x = RNG.normal(size=n)
    np.testing.assert_allclose(gearsim.analytic_signal(x), scipy.signal.hilbert(x), rtol=1e-12, atol=1e-12)


def test_analytic_signal_published_vector():
    # claudiodsf/stockwell tests/test_stockwell.py::test_hilbert_basic
    z = gearsim.analytic_signal(np.arange(10.0))
    np.testing.assert_allclose(z.imag[:4], [5.50552768, -0.64983939, -0.64983939, -2.10292445], atol=1e-8)


def test_tsa_whole_revolutions_is_the_reshape_mean():
    x = RNG.normal(size=10_250)
    a = gearsim.tsa(x, FS, FR)
    assert (a.revolutions, a.resampled) == (20, False)
    np.testing.assert_allclose(a.average, x[:10_000].reshape(20, 500).mean(axis=0), rtol=1e-13)
    assert a.t[-1] == pytest.approx(499 / FS)


def test_tsa_resampled_and_noise_reduction():
    fs, fr = 20000.0, 37.3  # 536.19 samples per revolution
    n = 200_000
    t = np.arange(n) / fs
    sync = np.cos(2 * np.pi * 3 * fr * t) + 0.5 * np.sin(2 * np.pi * 25 * fr * t)
    noise = RNG.normal(size=n)
    a = gearsim.tsa(sync + noise, fs, fr)
    assert a.resampled and a.average.size == 537
    phase = a.angle
    want = np.cos(3 * phase) + 0.5 * np.sin(25 * phase)
    # interpolation error of Catmull-Rom at ~21 samples per cycle plus noise / sqrt(372 revolutions)
    assert np.abs(a.average - want).max() < 0.25
    assert np.std(a.average - want) < 2.5 / np.sqrt(a.revolutions)


def synthetic_gear(n_rev=8, impulse=0.0):
    """Mesh harmonics with shaft sidebands plus an optional once-per-revolution impulse."""
    n = n_rev * 500
    t = np.arange(n) / FS
    x = sum(np.cos(2 * np.pi * k * FM * t + k) / k for k in (1, 2, 3))
    x += 0.2 * np.cos(2 * np.pi * (FM + FR) * t) + 0.2 * np.cos(2 * np.pi * (FM - FR) * t)
    x += 0.05 * np.cos(2 * np.pi * FR * t)
    pulse = np.zeros(n)
    pulse[100::500] = impulse
    return x + pulse, pulse


def test_residual_keeps_the_impulse_and_removes_the_mesh_lines():
    x, pulse = synthetic_gear(impulse=1.0)
    d = gearsim.residual(x, FS, FM, FR)
    assert d.revolutions == 8
    # the impulse train survives: its peaks stay at the impulse positions, once per revolution
    peaks = np.flatnonzero(d.difference > 0.5)
    np.testing.assert_array_equal(peaks, np.arange(100, 4000, 500))
    res = gearsim.spectrum(d.residual, FS, window="rectangular")
    for k in (1, 2, 3):
        assert res.at(k * FM) < 1e-12
    assert res.at(FM + FR) > 0.19  # sidebands stay in the residual ...
    assert gearsim.spectrum(d.difference, FS, window="rectangular").at(FM + FR) < 0.01  # ... not in the difference
    np.testing.assert_allclose(d.regular + d.residual, x, atol=1e-12)


def test_indicators_against_hand_computations():
    x, _ = synthetic_gear(n_rev=20, impulse=0.5)
    ci = gearsim.indicators(x, FS, FM, FR)
    assert ci.rms == pytest.approx(np.sqrt(np.mean(x**2)), rel=1e-12)
    assert ci.peak == pytest.approx(np.abs(x).max()) and ci.crest_factor == pytest.approx(ci.peak / ci.rms)
    assert ci.kurtosis == pytest.approx(scipy.stats.kurtosis(x, fisher=False), rel=1e-10)
    avg = x.reshape(20, 500).mean(axis=0)
    a = np.abs(np.fft.rfft(avg)) * 2 / 500
    a[-1] /= 2  # the Nyquist bin (the 10th mesh harmonic) is not doubled
    assert ci.fm0 == pytest.approx(np.ptp(avg) / a[25::25].sum(), rel=1e-10)
    assert ci.sideband_energy_ratio == pytest.approx(sum(a[25 - i] + a[25 + i] for i in range(1, 7)) / a[25], rel=1e-10)
    d = gearsim.residual(avg, FS, FM, FR).difference
    assert ci.fm4 == pytest.approx(scipy.stats.kurtosis(d, fisher=False), rel=1e-9)
    assert ci.m6a == pytest.approx(np.mean((d - d.mean()) ** 6) / np.var(d) ** 3, rel=1e-9)
    assert ci.revolutions == 20


def test_gaussian_values():
    # Pearson moments of Gaussian noise: kurtosis 3, M6A 15, M8A 105 (docs/signal.md §5)
    x = RNG.normal(size=2_000_000)
    ci = gearsim.indicators(x, FS, FM, FR)
    assert ci.kurtosis == pytest.approx(3.0, abs=0.02)
    # the TSA of 4000 revolutions is still Gaussian; 500 points give +-0.2 on the 4th moment
    assert ci.fm4 == pytest.approx(3.0, abs=0.45) and ci.na4 == pytest.approx(3.0, abs=0.45)
    assert ci.m6a == pytest.approx(15.0, rel=0.5) and ci.m8a == pytest.approx(105.0, rel=0.8)


def test_crack_raises_the_indicators_of_a_simulated_gear():
    s = gearsim.System.paper()
    healthy = gearsim.simulate(s, duration=0.3, transient=0.1, output="measured")
    cracked = gearsim.simulate(s, duration=0.3, transient=0.1, output="measured", crack=gearsim.Crack(2.0e-3))
    h = gearsim.indicators(healthy.y_p_acc, healthy.fs, 1000.0, 40.0)
    c = gearsim.indicators(cracked.y_p_acc, cracked.fs, 1000.0, 40.0)
    assert c.fm4 > h.fm4 and c.sideband_energy_ratio > 10 * h.sideband_energy_ratio


def _measured(crack, seed, transfer_frequency):
    r = gearsim.simulate(gearsim.System.paper(), duration=0.15, transient=0.1, output="measured", crack=crack)
    x = gearsim.features.measure(r.y_p_acc, r.fs, transfer_frequency=transfer_frequency, noise_level=0.1,
                                 noise_seed=seed)
    return gearsim.indicators(x, r.fs, FM, FR)


@pytest.mark.parametrize("transfer_frequency", [None, 5000.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_healthy_indicators_of_a_measured_record_are_those_of_noise(seed, transfer_frequency):
    # The difference and residual signals of a healthy record through the measurement chain are
    # averaged Gaussian noise: FM4 and NA4 are the sample kurtosis of n = 500 points (one
    # revolution), mean 3(n-1)/(n+1), standard deviation ~sqrt(24/n) = 0.22 (docs/signal.md
    # §6). Five of them either side: a false failure once in 10^5 runs or so (the upper
    # tail of the kurtosis is heavier, hence not four).
    n = int(FS / FR)
    band = 5 * np.sqrt(24 / n)
    h = _measured(None, seed, transfer_frequency)
    assert abs(h.fm4 - 3.0) < band and abs(h.na4 - 3.0) < band
    c = _measured(gearsim.Crack.stage2(0.8e-3), seed, transfer_frequency)
    assert c.fm4 > 3.0 + 20 * np.sqrt(24 / n) and c.na4 > 3.0 + 20 * np.sqrt(24 / n)


def test_noise_free_healthy_indicators_are_kurtosis_of_round_off():
    # why the chain is needed: without noise the healthy difference signal is FFT round-off,
    # whose kurtosis is not that of noise: FM4 and NA4 fall outside the band a record with
    # noise falls in (the test above; 4.6 and 5.0 here, 12.0 and 13.9 in point samples, whose
    # folded mesh mode makes the signal, and so its round-off, impulsive)
    r = gearsim.simulate(gearsim.System.paper(), duration=0.15, transient=0.1, output="measured")
    d = gearsim.residual(r.y_p_acc, r.fs, FM, FR).difference
    assert np.std(d) < 1e-9 * np.std(r.y_p_acc)
    ci = gearsim.indicators(r.y_p_acc, r.fs, FM, FR)
    assert ci.fm4 > 3.0 + 5 * np.sqrt(24 / 500) and ci.na4 > 3.0 + 5 * np.sqrt(24 / 500)


def test_transfer_path_starts_in_the_periodic_steady_state():
    # no ring-up: the record filtered alone equals its last copy after nine earlier repeats
    t = np.arange(3000) / FS
    x = np.sin(2 * np.pi * 1000.0 * t) + 0.3 * np.sin(2 * np.pi * 3040.0 * t)
    y = gearsim.features.transfer_path(x, FS, 3000.0)
    warm = gearsim.features.transfer_path(np.tile(x, 10), FS, 3000.0)[-3000:]
    np.testing.assert_allclose(y, warm, rtol=0, atol=1e-12 * np.abs(y).max())
    # and the steady-state amplitude at the resonance is the input's (unit gain) from the start
    y = gearsim.features.transfer_path(np.sin(2 * np.pi * 3000.0 * t), FS, 3000.0)
    assert np.abs(y[:20]).max() == pytest.approx(1.0, abs=0.02)


def test_bad_input():
    good = RNG.normal(size=1000)
    with pytest.raises(ParameterError, match=r"x = \[\]"):
        gearsim.spectrum([], FS)
    with pytest.raises(ParameterError, match=r"x\[3\] = nan"):
        gearsim.spectrum(np.r_[good[:3], np.nan], FS)
    with pytest.raises(ParameterError, match="fs = 0.0 is out of range"):
        gearsim.tsa(good, 0.0, 40.0)
    with pytest.raises(ParameterError, match=r"mesh_frequency = 12000.0 is out of range: a frequency > 0 and below fs/2 = 10000\.0 Hz"):
        gearsim.residual(good, FS, 12000.0, 40.0)
    with pytest.raises(ParameterError, match=r"mesh_frequency = 1010(\.0)? is out of range: a whole multiple"):
        gearsim.residual(good, FS, 1010.0, 40.0)
    with pytest.raises(ParameterError, match="rotation_frequency = 37.3 is out of range: fs / rotation_frequency a whole"):
        gearsim.residual(np.zeros(20000), FS, 37.3 * 25, 37.3)
    with pytest.raises(ParameterError, match=r"x has 100 samples: at least one revolution \(500 samples\)"):
        gearsim.tsa(good[:100], FS, 40.0)
    with pytest.raises(ParameterError, match="window = 'blackman' is not one of"):
        gearsim.spectrum(good, FS, window="blackman")
    with pytest.raises(ParameterError, match="shape"):
        gearsim.analytic_signal(np.zeros((3, 3)))
