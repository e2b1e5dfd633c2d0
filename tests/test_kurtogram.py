"""The fast kurtogram against an independent implementation of Antoni's published algorithm
(Antoni 2007, MSSP 21(1):108-124, and his Fast_Kurtogram.m: firwin prototypes, causal
filtering with scipy.signal.lfilter, decimation, the (-1)^j flip of the high band, start-up
samples dropped, mean-removed kurtosis), on every cell; its best cell on an impulse train
in noise with a mesh tone; the envelope of a cell; bad input."""

import math

import numpy as np
import pytest
from scipy.signal import firwin, lfilter

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

FS = 20000.0


def reference_kurtogram(x, levels):
    """The kurtogram as Antoni's code computes it, row by row in the same layout."""
    n16 = 16
    h = firwin(n16 + 1, 0.4) * np.exp(2j * np.pi * np.arange(n16 + 1) * 0.125)
    m = np.arange(n16)
    g = h[15 - m] * (-1.0) ** (m + 1)
    n24 = 24
    h1 = firwin(n24 + 1, 0.4 * 2 / 3) * np.exp(2j * np.pi * np.arange(n24 + 1) * 0.25 / 3)
    h2 = h1 * np.exp(2j * np.pi * np.arange(n24 + 1) / 6)
    h3 = h1 * np.exp(2j * np.pi * np.arange(n24 + 1) / 3)

    def kurt(c, real=False):
        c = c - c.mean()
        e = np.mean(np.abs(c) ** 2)
        if e < np.finfo(float).eps:
            return 0.0
        return np.mean(np.abs(c) ** 4) / e**2 - (3.0 if real else 2.0)

    def split2(s):
        a = lfilter(h, 1, s)[1::2]
        d = lfilter(g, 1, s)[1::2]
        d = d * (-1.0) ** np.arange(1, d.size + 1)
        return a, d

    def thirds(s):
        return [lfilter(f, 1, s)[2::3] for f in (h1, h2, h3)]

    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    cols = 3 * 2**levels
    out = np.zeros((2 * levels, cols))
    out[0, :] = kurt(x, real=True)
    nodes = [x.astype(complex)]
    for k in range(1, levels + 1):
        if k < levels:
            cells = [kurt(c[16:]) for s in nodes for c in thirds(s)]
            out[2 * k] = np.repeat(cells, cols // len(cells))
        children = []
        for s in nodes:
            a, d = split2(s)
            children += [a, d]
        cells = [kurt(c[16:]) if i % 2 == 0 else kurt(c[15:]) for i, c in enumerate(children)]
        out[2 * k - 1] = np.repeat(cells, cols // len(cells))
        nodes = children
    return np.maximum(out, 0.0)


def impulse_train(noise=0.2, seed=0, n=65536):
    """Decaying 4300 Hz ringing every 500 samples, a 1000 Hz tone and white noise."""
    t = np.arange(400) / FS
    wn, zeta = 2 * np.pi * 4300.0, 0.02
    ring = np.exp(-zeta * wn * t) * np.sin(wn * np.sqrt(1 - zeta**2) * t)
    x = np.cos(2 * np.pi * 1000.0 * np.arange(n) / FS)
    for s in range(250, n - 400 + 1, 500):
        x[s:s + 400] += ring
    return x + noise * np.random.default_rng(seed).standard_normal(n)


def test_every_cell_matches_the_published_algorithm():
    x = impulse_train()
    k = gearsim.kurtogram(x, FS, levels=7)
    ref = reference_kurtogram(x, 7)
    assert k.kurtosis.shape == ref.shape == (14, 384)
    # the same sums in another order (lfilter against the kernel's loop): round-off, far below 1e-9
    assert np.max(np.abs(k.kurtosis - ref)) < 1e-9
    # noise alone and a short record with the deepest level it allows
    y = np.random.default_rng(4).standard_normal(3000)
    assert np.max(np.abs(gearsim.kurtogram(y, FS).kurtosis - reference_kurtogram(y, 4))) < 1e-9


def test_the_best_cell_holds_the_resonance_not_the_tone():
    k = gearsim.kurtogram(impulse_train(), FS, levels=7)
    fc, bw, level = k.best
    # level 3, cell 3: [3750, 5000] Hz, which holds the 4300 Hz ringing
    assert (fc, bw, level) == (4375.0, 1250.0, 3.0)
    assert k.kurtosis[0].max() == 0.0  # the whole record: the tone's kurtosis is negative, clipped
    assert 4.5 < k.kurtosis.max() < 6.0
    # more noise moves the best cell deeper, still around the resonance
    for seed in (0, 1, 2):
        fc, bw, _ = gearsim.kurtogram(impulse_train(noise=0.5, seed=seed), FS, levels=7).best
        assert fc - bw / 2 <= 4300.0 <= fc + bw / 2


def test_the_best_band_envelope_shows_the_impacts_at_their_times():
    x = impulse_train()
    cell = gearsim.kurtogram(x, FS, levels=7).filtered()
    assert (cell.f_low, cell.f_high, cell.fs, cell.level) == (3750.0, 5000.0, 2500.0, 3.0)
    assert cell.t.size == cell.values.size
    # envelope peaks every 500 samples (25 ms), just after each ringing starts (250 + 500 m)
    env = cell.envelope
    starts = (np.arange(250, x.size - 400, 500) + 0.0) / FS
    for s in starts[2:-2]:
        window = (cell.t >= s) & (cell.t < s + 0.01)
        t_peak = cell.t[window][np.argmax(env[window])]
        assert s <= t_peak < s + 2e-3
    # the delays: an impulse comes out where it went in, to the cell's sample period
    y = np.zeros(65536)
    y[30001] = 1.0
    c = gearsim.kurtogram(y, FS, levels=7).filtered(level=3, frequency=4375.0)
    assert abs(c.t[np.argmax(c.envelope)] * FS - 30001) <= 8


def test_a_tone_at_a_cell_centre_reads_its_amplitude():
    x = 2.0 * np.cos(2 * np.pi * 4375.0 * np.arange(2**14) / FS)
    c = gearsim.kurtogram(x, FS).filtered(level=3, frequency=4375.0)
    # the cell's filters pass 1.004 of the tone at its centre: 2 * 1.004 away from the start-up
    assert abs(np.median(c.envelope) - 2.008) < 2e-3


def test_layout_levels_and_frequencies():
    k = gearsim.kurtogram(np.random.default_rng(1).standard_normal(2**14), FS)
    assert k.levels == 7 and k.kurtosis.shape == (14, 384)
    want = [0, 1, math.log2(3), 2, 1 + math.log2(3), 3, 2 + math.log2(3), 4, 3 + math.log2(3), 5, 4 + math.log2(3),
            6, 5 + math.log2(3), 7]
    assert np.allclose(k.level, want, rtol=0, atol=1e-15)
    assert k.frequency[0] == FS / 2 / 384 / 2 and k.frequency[-1] == FS / 2 - FS / 2 / 384 / 2
    d = k.to_dict()
    assert d["best"]["level"] == k.best[2] and d["kurtosis"] is k.kurtosis
    da = k.to_xarray()
    assert da.dims == ("level", "frequency") and da.attrs["best_frequency"] == k.best[0]


def test_the_plot_marks_the_best_cell():
    import matplotlib

    matplotlib.use("Agg")
    k = gearsim.kurtogram(impulse_train(), FS, levels=5)
    ax = k.plot()
    (box,) = ax.patches
    fc, bw, _ = k.best
    assert box.get_x() == pytest.approx(fc - bw / 2) and box.get_width() == pytest.approx(bw)


def test_the_input_is_not_changed_and_its_mean_does_not_count():
    x = impulse_train(n=8192)
    before = x.copy()
    k = gearsim.kurtogram(x, FS)
    assert np.array_equal(x, before)
    # the mean is removed first: an offset changes the cells by round-off only
    assert np.max(np.abs(gearsim.kurtogram(x + 5.0, FS).kurtosis - k.kurtosis)) < 1e-9


@pytest.mark.parametrize("call, error, message", [
    (lambda: gearsim.kurtogram(np.zeros(200), FS), ParameterError,
     r"^x = 200 is out of range: at least 256 samples for a kurtogram \(200 given\)$"),
    (lambda: gearsim.kurtogram(np.ones(4096), FS, levels=6), ParameterError,
     r"^levels = 6 is out of range: 1 <= levels <= log2\(N\) - 7 = 5 for N = 4096 samples: 8192 samples are needed"),
    (lambda: gearsim.kurtogram(np.ones(4096), FS, levels=0), ParameterError, r"^levels = 0 is out of range"),
    (lambda: gearsim.kurtogram(np.ones(4096), FS, levels=2.5), ParameterTypeError, r"^levels must be an int"),
    (lambda: gearsim.kurtogram(np.ones(4096), FS, clip=1), ParameterTypeError, r"^clip must be a bool"),
    (lambda: gearsim.kurtogram(np.ones(4096), -1.0), ParameterError, r"^fs = -1\.0 is out of range"),
    (lambda: gearsim.kurtogram(np.r_[np.ones(4095), np.nan], FS), ParameterError, r"^x"),
    (lambda: gearsim.kurtogram(np.ones((64, 64)), FS), ParameterError, r"^x"),
    (lambda: gearsim.kurtogram(np.ones(4096), FS).filtered(level=2.2, frequency=100.0), ParameterError,
     r"^level = 2\.2 is not one of this kurtogram's levels: 0, 1, 1\.58, 2"),
    (lambda: gearsim.kurtogram(np.ones(4096), FS).filtered(level=2), ParameterError, r"^level and frequency go together"),
    (lambda: gearsim.kurtogram(np.ones(4096), FS).filtered(level=2, frequency=12000.0), ParameterError,
     r"^frequency = 12000\.0 is out of range: 0 <= frequency <= fs/2 = 10000\.0 Hz"),
])
def test_bad_input_is_named(call, error, message):
    with pytest.raises(error, match=message):
        call()
