"""Real cepstrum and cepstral prewhitening against NumPy and exact identities
(docs/signal.md §14)."""

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

FS = 20000.0


@pytest.mark.parametrize("n", [16, 999, 4096, 20000])
def test_cepstrum_against_numpy(n):
    x = np.random.default_rng(n).standard_normal(n) + 0.1
    c = gearsim.cepstrum(x, FS)
    want = np.fft.ifft(np.log(np.abs(np.fft.fft(x)))).real
    assert np.abs(c.cepstrum - want).max() < 1e-12
    np.testing.assert_array_equal(c.quefrency, np.arange(n) / FS)


def test_echo_rahmonics_at_25_ms():
    # x = s + a s(n - D) circularly: log|1 + a e^{-iwD}| adds (-1)^{k+1} a^k / (2k) at q = k D / fs
    s = np.random.default_rng(7).standard_normal(20000)
    a, d = 0.5, 500  # 25 ms: the pinion's rahmonic at 40 Hz
    x = s + a * np.roll(s, d)
    diff = gearsim.cepstrum(x, FS).cepstrum - gearsim.cepstrum(s, FS).cepstrum
    for k in range(1, 6):
        assert diff[k * d] == pytest.approx((-1) ** (k + 1) * a**k / (2 * k), abs=1e-12)
    off = np.ones(diff.size, bool)
    off[::d] = False
    assert np.abs(diff[off]).max() < 1e-12
    assert gearsim.cepstrum(x, FS).quefrency[d] == pytest.approx(0.025, abs=1e-15)


def test_periodic_transients_show_rahmonics_of_the_shaft():
    # a decaying 3 kHz resonance struck every 25 ms in noise: the log spectrum is a 40 Hz comb,
    # so the largest cepstral peaks past 5 ms are its rahmonics, 25 ms apart, far above the rest
    n = 20000
    t = np.arange(400) / FS
    ring = np.exp(-300 * t) * np.sin(2 * np.pi * 3000 * t)
    x = 0.05 * np.random.default_rng(5).standard_normal(n)
    for start in range(0, n - 400, 500):
        x[start:start + 400] += ring
    c = gearsim.cepstrum(x, FS)
    half = c.cepstrum[100:n // 2]
    top = 100 + np.argsort(half)[::-1][:12]
    assert (top % 500 == 0).all(), sorted(top)
    rahmonics = np.arange(500, n // 2, 500)
    rest = np.delete(c.cepstrum[100:n // 2], rahmonics - 100)
    assert c.cepstrum[rahmonics[:5]].min() > 5 * rest.std()


def test_zero_bins_are_floored_not_infinite():
    x = np.zeros(64)
    x[[0, 32]] = 1.0  # X[k] = 1 + (-1)^k: every odd bin is exactly zero
    c = gearsim.cepstrum(x, FS).cepstrum
    assert np.isfinite(c).all()
    spec = np.abs(np.fft.fft(x))
    want = np.fft.ifft(np.log(np.maximum(spec, np.finfo(float).eps * spec.max()))).real
    assert np.abs(c - want).max() < 1e-12


def test_cepstrum_result():
    c = gearsim.cepstrum(np.random.default_rng(0).standard_normal(1000), FS)
    assert set(c.to_dict()) == {"quefrency", "cepstrum", "fs"}
    da = c.to_xarray()
    assert da.dims == ("quefrency",) and da["quefrency"].attrs["units"] == "s"
    import matplotlib

    matplotlib.use("Agg")
    ax = c.plot()
    q = ax.lines[0].get_xdata()
    assert q.min() == pytest.approx(1 / FS) and q.max() <= 0.025


def test_bad_cepstrum_inputs():
    with pytest.raises(ParameterError, match=r"^x = all zeros is out of range: a signal with a non-zero spectrum"):
        gearsim.cepstrum(np.zeros(64), FS)
    with pytest.raises(ParameterError, match=r"^x = \[\] is out of range"):
        gearsim.cepstrum([], FS)
    with pytest.raises(ParameterError, match=r"^x\[1\] = nan is out of range"):
        gearsim.cepstrum([1.0, np.nan], FS)
    with pytest.raises(ParameterError, match=r"^fs = -1.0 is out of range"):
        gearsim.cepstrum(np.ones(8), -1.0)


@pytest.mark.parametrize("n", [100, 101, 4096])
def test_prewhitened_spectrum_has_unit_magnitude_and_keeps_the_phase(n):
    x = np.random.default_rng(n).standard_normal(n) + np.sin(2 * np.pi * 0.05 * np.arange(n)) * 10
    y = gearsim.prewhiten(x)
    X, Y = np.fft.fft(x), np.fft.fft(y)
    assert np.abs(np.abs(Y) - 1).max() < 1e-12
    assert np.abs(Y - X / np.abs(X)).max() < 1e-12
    np.testing.assert_allclose(gearsim.prewhiten(y), y, atol=1e-12)  # idempotent


def test_prewhiten_zeroes_the_round_off_bins():
    x = np.cos(2 * np.pi * 100 * np.arange(2000) / FS) + 0.5  # three bins, the rest round-off
    y = gearsim.prewhiten(x)
    Y = np.abs(np.fft.fft(y))
    kept = Y > 0.5
    assert np.flatnonzero(kept).tolist() == [0, 10, 1990]
    assert np.abs(Y[kept] - 1).max() < 1e-12 and Y[~kept].max() < 1e-12
    np.testing.assert_allclose(gearsim.prewhiten(y), y, atol=1e-12)
    # eps = 0 keeps every bin that is not exactly zero, round-off included, at unit magnitude
    Z = np.abs(np.fft.fft(gearsim.prewhiten(x, eps=0.0)))
    assert (Z > 0.5).sum() > 1000 and np.abs(Z[Z > 0.5] - 1).max() < 1e-12
    assert not gearsim.prewhiten(np.zeros(16)).any()


def test_bad_prewhiten_inputs():
    for eps in (-0.1, 1.0, np.nan, np.inf):
        with pytest.raises(ParameterError, match=r"^eps = .* is out of range: 0 <= eps < 1 \(a fraction of the largest \|X\|\)$"):
            gearsim.prewhiten(np.ones(8), eps=eps)
    with pytest.raises(ParameterTypeError, match=r"^eps must be a real number"):
        gearsim.prewhiten(np.ones(8), eps="small")
    with pytest.raises(ParameterError, match=r"^x = \[\] is out of range"):
        gearsim.prewhiten([])
