"""gearsim.fault_bands and FaultBands.metrics: MATLAB's documented rows, the band power
against a NumPy periodogram, and the sideband energy ratio taking its bands from it."""

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError


def test_matlab_documented_example():
    # gearMeshFaultBands(20, 8, 42): FB and info as MathWorks documents them (4 decimals)
    b = gearsim.fault_bands(20.0, 8, 42)
    assert b.bands.round(4).tolist() == [[19.0, 21.0], [2.8095, 4.8095], [79.0, 81.0], [159.0, 161.0], [159.0, 161.0]]
    assert b.labels == ("1Fi", "1Fo", "1Fa", "1Fm", "1Fm")
    assert b.groups.tolist() == [1, 2, 3, 4, 5]
    np.testing.assert_allclose(b.centers, [20.0, 20.0 * 8 / 42, 80.0, 160.0, 160.0], rtol=1e-15)
    s = gearsim.fault_bands(20.0, 8, 42, sidebands=range(1, 4))
    assert len(s) == 15
    assert s.bands[3].tolist() == [99.0, 101.0] and s.bands[8].tolist() == [219.0, 221.0]
    assert s.bands[9].round(2).tolist() == [147.57, 149.57]


def test_harmonics_orders_and_the_gearsim_pair():
    b = gearsim.fault_bands(40.0, 25, 30, harmonics=(1, 2), sidebands=(0, 1), domain="order")
    centre = dict(zip(b.labels, b.centers))
    assert centre["1Fa"] == pytest.approx(5.0, rel=1e-15)  # F_m / gcd(25, 30) = 200 Hz = 5 orders
    assert centre["2Fo"] == pytest.approx(2 * 25 / 30, rel=1e-15)
    assert centre["2Fm+1Fi"] == pytest.approx(51.0, rel=1e-15)
    assert centre["1Fm-1Fo"] == pytest.approx(25 - 25 / 30, rel=1e-15)
    # width is in Hz: 4 Hz at 40 Hz is 0.1 order
    assert np.allclose(b.bands[:, 1] - b.bands[:, 0], 0.1)
    hz = gearsim.fault_bands(40.0, 25, 30, harmonics=(1, 2), sidebands=(0, 1))
    np.testing.assert_allclose(hz.centers, 40.0 * b.centers, rtol=1e-15)
    # a band that would start below 0 Hz starts at 0
    assert gearsim.fault_bands(1.0, 2, 100, width=0.5).bands[1, 0] == 0.0


def test_band_power_against_a_numpy_periodogram():
    fs, n = 20000.0, 20000
    rng = np.random.default_rng(1)
    t = np.arange(n) / fs
    x = 2.0 * np.cos(2 * np.pi * 1000 * t) + 0.3 * np.cos(2 * np.pi * 1040 * t + 1.0) + 0.05 * rng.standard_normal(n)
    # 12 Hz bands hold the flat-top's whole main lobe (+-5 bins of 1 Hz)
    b = gearsim.fault_bands(40.0, 25, 30, sidebands=range(3), width=12.0)
    for window in ("hann", "hamming", "flattop", "rectangular"):
        m = b.metrics(gearsim.spectrum(x, fs, window=window))
        # reference: the windowed periodogram's one-sided mean square in each band
        w = {"hann": np.hanning(n + 1)[:-1], "rectangular": np.ones(n)}.get(window)
        if w is None:
            from scipy.signal import get_window

            w = get_window(window, n)
        X = np.fft.rfft((x - x.mean()) * w)
        ms = 2 * np.abs(X) ** 2 / np.sum(w**2) / n  # mean square per bin, one-sided
        ms[0] /= 2
        f = np.fft.rfftfreq(n, 1 / fs)
        for (lo, hi), p in zip(b.bands, m.power):
            assert p == pytest.approx(ms[(f >= lo) & (f <= hi)].sum(), rel=1e-9, abs=1e-15)
        mesh = b.labels.index("1Fm")
        # without the noise, the mesh line's power is its mean square A^2/2 to round-off
        clean = b.metrics(gearsim.spectrum(2.0 * np.cos(2 * np.pi * 1000 * t), fs, window=window))
        assert clean.power[mesh] == pytest.approx(2.0**2 / 2, rel=1e-12)
        assert m.peak_frequency[mesh] == 1000.0
        assert m.peak_amplitude[b.labels.index("1Fm+1Fi")] == pytest.approx(0.3, rel=2e-2 if window != "flattop" else 1e-2)
    # each bin once in the total: the two 1Fm rows share their bins
    assert m.total_power < m.power.sum()


def test_the_sideband_energy_ratio_reads_the_fault_bands():
    fs, fr, z = 20000.0, 40.0, 25
    rng = np.random.default_rng(2)
    t = np.arange(20000) / fs
    a = rng.uniform(0.01, 0.2, 13)
    x = sum(a[k + 6] * np.cos(2 * np.pi * (z + k) * fr * t + k) for k in range(-6, 7))
    x = x + 0.01 * rng.standard_normal(t.size)
    ser = gearsim.indicators(x, fs, z * fr, fr).sideband_energy_ratio
    # the TSA's order spectrum (one revolution, rectangular window) read in the F_i sideband group
    avg = gearsim.tsa(x, fs, fr).average
    order_spectrum = gearsim.spectrum(avg, avg.size, window="rectangular", detrend=False)
    b = gearsim.fault_bands(1.0, z, 30, sidebands=range(1, 7), domain="order", width=0.5)
    b = b[(b.groups == 4) & (b.sidebands != 0)]
    assert b.labels[0] == "1Fm-6Fi" and len(b) == 12
    m = b.metrics(type("OrderSpectrum", (), {"order": order_spectrum.frequency, "amplitude": order_spectrum.amplitude,
                                             "fs": avg.size, "window": "rectangular"})())
    assert ser == pytest.approx(m.peak_amplitude.sum() / order_spectrum.at(z), rel=1e-12)


def test_results_export_and_plot():
    import matplotlib

    matplotlib.use("Agg")
    b = gearsim.fault_bands(40.0, 25, 30, sidebands=range(3))
    ds = b.to_xarray()
    assert ds.sizes["band"] == len(b) == 13 and list(ds["label"].values) == list(b.labels)
    s = gearsim.spectrum(np.cos(2 * np.pi * 1000 * np.arange(4000) / 20000.0), 20000.0)
    m = b.metrics(s)
    assert m.to_xarray()["power"].shape == (13,) and "13 bands" in repr(m) and "13 bands" in repr(b)
    assert b.to_dict()["labels"][0] == "1Fi" and m.to_dict()["domain"] == "frequency"
    ax = b.plot(s)
    assert ax.get_xlabel() == "frequency (Hz)" and len(ax.lines) == 1


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"rotation_frequency": 0.0}, "rotation_frequency = 0.0 is out of range: a finite frequency > 0 (Hz)"),
    ({"rotation_frequency": float("nan")}, "rotation_frequency = nan is out of range"),
    ({"teeth_in": 0}, "teeth_in = 0 is out of range: a tooth count >= 1"),
    ({"teeth_out": -3}, "teeth_out = -3 is out of range: a tooth count >= 1"),
    ({"harmonics": (0, 1)}, "harmonics = [0, 1] is out of range: harmonics >= 1 (0 given)"),
    ({"harmonics": ()}, "harmonics = [] is out of range: at least one harmonic"),
    ({"sidebands": (-1,)}, "sidebands = [-1] is out of range: sideband orders >= 0"),
    ({"sidebands": range(26)}, "sideband orders below 25 = lowest harmonic x fewer teeth"),
    ({"width": 0.0}, "width = 0.0 is out of range: a finite band width > 0 (Hz)"),
    ({"domain": "time"}, "domain = 'time' is not one of 'frequency', 'order'"),
])
def test_bad_input_names_the_parameter(kwargs, message):
    args = {"rotation_frequency": 40.0, "teeth_in": 25, "teeth_out": 30} | kwargs
    rf, zi, zo = args.pop("rotation_frequency"), args.pop("teeth_in"), args.pop("teeth_out")
    with pytest.raises(ParameterError, match=None) as e:
        gearsim.fault_bands(rf, zi, zo, **args)
    assert message in str(e.value)


def test_bad_types_and_spectra():
    with pytest.raises(ParameterTypeError, match="teeth_in must be an int"):
        gearsim.fault_bands(40.0, 25.5, 30)
    with pytest.raises(ParameterTypeError, match="sidebands must be an int or a sequence of ints"):
        gearsim.fault_bands(40.0, 25, 30, sidebands="1")
    with pytest.raises(ParameterTypeError, match="rotation_frequency must be a real number"):
        gearsim.fault_bands("40", 25, 30)
    b = gearsim.fault_bands(40.0, 25, 30, width=0.5)
    short = gearsim.spectrum(np.ones(200) + np.arange(200), 20000.0)  # 100 Hz bins
    with pytest.raises(ParameterError, match=r"width = 0\.5 \(band \[39\.75, 40\.25\]\) is out of range: a band wide "
                                             r"enough to hold a spectrum bin, >= the resolution 100\.0"):
        b.metrics(short)
    low = gearsim.spectrum(np.arange(64.0), 1000.0)  # up to 500 Hz: the mesh band is outside
    with pytest.raises(ParameterError, match=r"bands = \[998\.0, 1002\.0\] is out of range: bands inside the spectrum"):
        gearsim.fault_bands(40.0, 25, 30).metrics(gearsim.spectrum(np.arange(2000.0), 1000.0))
    with pytest.raises(ParameterTypeError, match="spectrum must have order and amplitude arrays"):
        gearsim.fault_bands(40.0, 25, 30, domain="order").metrics(low)
