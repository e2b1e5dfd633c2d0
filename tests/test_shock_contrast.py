"""shock_contrast of a time-frequency map and na4_history over a run of records."""

import math

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

FS, FR = 2000.0, 10.0  # 200 columns per revolution


def _map(a: float, revolutions: int = 5, kind: str = "cwt", rows: int = 4, gains=None) -> gearsim.TimeFrequency:
    """P~ = 1 everywhere but one angle bin (of 50) at 1 + a every revolution, as an energy map:
    amplitudes sqrt(P) for the CWT/ST, the energy itself for the SPWVD."""
    n = int(revolutions * FS / FR)
    p = np.ones((rows, n))
    col = np.arange(n) % 200
    p[:, (col // 4) == 17] = 1 + a
    if gains is not None:
        p = p * gains[:, None]
    values = p if kind == "spwvd" else np.sqrt(p)
    return gearsim.TimeFrequency(t=np.arange(n) / FS, f=np.linspace(200, 800, rows), values=values, kind=kind, fs=FS)


@pytest.mark.parametrize("kind", ["cwt", "stransform", "spwvd"])
def test_one_raised_bin_reads_ten_log_one_plus_a(kind):
    # the one bin holds 1 + a, the 49 others 1: max/median = 1 + a, exactly
    assert gearsim.shock_contrast(_map(9.0, kind=kind), rotation_frequency=FR) == pytest.approx(10.0, abs=1e-12)
    assert gearsim.shock_contrast(_map(3.0, kind=kind), rotation_frequency=FR) == pytest.approx(10 * math.log10(4.0),
                                                                                               abs=1e-12)
    assert gearsim.shock_contrast(_map(0.0, kind=kind), rotation_frequency=FR) == 0.0


def test_invariant_to_a_row_gain_and_a_shift_of_whole_revolutions():
    rng = np.random.default_rng(2)
    n = int(6 * FS / FR)
    values = rng.normal(size=(5, n)) + 1j * rng.normal(size=(5, n))
    values[:, (np.arange(n) % 200) < 6] *= 4.0  # a shock each revolution, over noise
    f = np.linspace(100, 900, 5)
    base = gearsim.TimeFrequency(t=np.arange(n) / FS, f=f, values=values, kind="stransform", fs=FS)
    sc = gearsim.shock_contrast(base, rotation_frequency=FR)
    assert sc > 5.0
    # W -> g(f) W with g > 0: each row's median normalisation takes g out (to round-off)
    gain = gearsim.TimeFrequency(t=base.t, f=f, values=values * rng.uniform(0.01, 100, size=(5, 1)),
                                 kind="stransform", fs=FS)
    assert gearsim.shock_contrast(gain, rotation_frequency=FR) == pytest.approx(sc, abs=1e-12)
    # a circular shift by two whole revolutions: the same columns fall in the same bins
    shift = gearsim.TimeFrequency(t=base.t, f=f, values=np.roll(values, 400, axis=1), kind="stransform", fs=FS)
    assert gearsim.shock_contrast(shift, rotation_frequency=FR) == pytest.approx(sc, abs=1e-12)
    # a shift by a fraction of a revolution moves the shock to other bins, not its contrast
    # (up to the bins' edges): the angle, not the start, defines the bins
    assert gearsim.shock_contrast(gearsim.TimeFrequency(t=base.t, f=f, values=np.roll(values, 100, axis=1),
                                                        kind="stransform", fs=FS), rotation_frequency=FR) > 5.0


def test_angle_equals_rotation_frequency_and_partial_revolutions_are_cut():
    tfr = _map(9.0, revolutions=5)
    angle = 2 * math.pi * FR * tfr.t
    assert gearsim.shock_contrast(tfr, angle=angle) == pytest.approx(gearsim.shock_contrast(tfr, rotation_frequency=FR),
                                                                     abs=1e-12)
    # 5.5 revolutions: the half revolution at the end is dropped, the result unchanged
    n = int(5.5 * FS / FR)
    long = _map(9.0, revolutions=6)
    cut = gearsim.TimeFrequency(t=long.t[:n], f=long.f, values=long.values[:, :n], kind="cwt", fs=FS)
    assert gearsim.shock_contrast(cut, rotation_frequency=FR) == pytest.approx(10.0, abs=1e-12)


def test_band_and_mean_reduce():
    # rows at 200 .. 800 Hz; gains are divided out, so a band of the upper rows reads the same
    tfr = _map(9.0, rows=4, gains=np.array([1.0, 2.0, 3.0, 4.0]))
    assert gearsim.shock_contrast(tfr, rotation_frequency=FR, band=(500, 900)) == pytest.approx(10.0, abs=1e-12)
    assert gearsim.shock_contrast(tfr, rotation_frequency=FR, reduce="mean") == pytest.approx(10.0, abs=1e-12)


def test_real_transforms_of_a_shock_train():
    # a once-per-revolution decaying 3 kHz burst in noise: every transform's contrast is well
    # above that of noise alone (about 1 dB here: the largest of 50 bin means of the rows'
    # maximum, each mean over 8 revolutions x 2 columns of the noise's normalised energy)
    fs, fr = 20000.0, 40.0
    t = np.arange(4000) / fs
    rng = np.random.default_rng(0)
    burst = np.zeros_like(t)
    for k in range(8):
        tau = t - k / fr - 0.004
        burst += np.where(tau >= 0, np.exp(-tau / 3e-4), 0.0) * np.sin(2 * np.pi * 3000 * tau)
    for x, lo, hi in ((burst * 5 + rng.normal(size=t.size), 3.0, None), (rng.normal(size=t.size), None, 2.0)):
        maps = [gearsim.cwt(x, fs, np.geomspace(500, 9000, 32), hop=4),
                gearsim.stransform(x, fs, fmin=500, fmax=9000, hop=4),
                gearsim.spwvd(x, fs, n_freqs=256, hop=4, fmin=500, fmax=9000)]
        for m in maps:
            sc = gearsim.shock_contrast(m, rotation_frequency=fr)
            assert (lo is None or sc > lo) and (hi is None or sc < hi), (m.kind, sc)


@pytest.mark.parametrize("kwargs, error, match", [
    ({}, ParameterError, "give exactly one of rotation_frequency"),
    ({"rotation_frequency": FR, "angle": np.zeros(1000)}, ParameterError, "give exactly one of rotation_frequency"),
    ({"rotation_frequency": -1.0}, ParameterError, "rotation_frequency = -1.0 is out of range"),
    ({"angle": np.zeros(7)}, ParameterError, r"angle has shape \(7,\): one shaft angle"),
    ({"angle": -np.arange(1000.0)}, ParameterError, "angle is out of range: strictly increasing"),
    ({"rotation_frequency": FR, "bins": 1}, ParameterError, "bins = 1 is out of range"),
    ({"rotation_frequency": FR, "bins": 400}, ParameterError, "bins = 400 is out of range: at most the map's 200 columns"),
    ({"rotation_frequency": FR, "reduce": "sum"}, ParameterError, "reduce"),
    ({"rotation_frequency": FR, "band": (900.0, 1000.0)}, ParameterError, r"band = \(900.0, 1000.0\) is out of range: it holds no row"),
    ({"rotation_frequency": FR, "band": (800.0, 200.0)}, ParameterError, r"band = \(800.0, 200.0\) is out of range: lo < hi"),
    ({"rotation_frequency": FR, "band": "low"}, ParameterTypeError, "band must be a"),
    ({"rotation_frequency": 1.0}, ParameterError, r"tfr spans 0.4995 revolutions: at least one whole revolution"),
])
def test_bad_input(kwargs, error, match):
    with pytest.raises(error, match=match):
        gearsim.shock_contrast(_map(1.0), **kwargs)


def test_not_a_map():
    with pytest.raises(ParameterTypeError, match="tfr must be a gearsim.TimeFrequency"):
        gearsim.shock_contrast(np.ones((3, 100)), rotation_frequency=FR)
    zero = gearsim.TimeFrequency(t=np.arange(1000) / FS, f=np.array([1.0, 2.0]), values=np.zeros((2, 1000)), kind="cwt", fs=FS)
    with pytest.raises(ParameterError, match="no row of non-zero median energy"):
        gearsim.shock_contrast(zero, rotation_frequency=FR)


# --- NA4 over a history ---

def test_na4_history_vector():
    r1 = np.array([1.0, -1.0, 1.0, -1.0])
    # variances 1, 4, 1 and fourth moments 1, 16, 1: running baselines 1, 2.5, 2
    np.testing.assert_allclose(gearsim.na4_history([r1, 2 * r1, r1]), [1.0, 2.56, 0.25], rtol=1e-15)
    np.testing.assert_allclose(gearsim.na4_history(np.stack([r1, 2 * r1, r1]), baseline=1), [1.0, 16.0, 1.0], rtol=1e-15)
    for r in (r1, 2 * r1):  # each record alone is its own baseline
        assert gearsim.na4_history([r])[0] == pytest.approx(1.0, abs=1e-15)


def test_one_record_is_the_indicators_na4():
    # the same residual as gearsim.indicators: NA4 of one record agrees to round-off, whole or
    # resampled revolutions alike
    rng = np.random.default_rng(4)
    for fs, fm, fr, n in ((20000.0, 1000.0, 40.0, 4000), (20000.0, 975.0, 39.0, 4100)):
        x = rng.normal(size=n) + np.sin(2 * np.pi * fm * np.arange(n) / fs)
        r = gearsim.tsa_residual(x, fs, fm, fr)
        assert gearsim.na4_history([r])[0] == pytest.approx(gearsim.indicators(x, fs, fm, fr).na4, rel=1e-12)


def test_na4_history_on_zeros_warns_and_is_nan():
    z = np.zeros(8)
    with pytest.warns(ValidityWarning, match="baseline variance is 0 up to record 1"):
        out = gearsim.na4_history([z, z, np.r_[1.0, -1.0, 0, 0, 0, 0, 0, 0]])
    assert np.isnan(out[:2]).all() and np.isfinite(out[2])


@pytest.mark.parametrize("residuals, kwargs, error, match", [
    ([], {}, ParameterError, "residuals is empty"),
    ([[1.0, 2.0, 3.0], [1.0, 2.0]], {}, ParameterError, r"residuals have lengths \[2, 3\]: one length"),
    ("abc", {}, ParameterTypeError, "residuals must be a sequence"),
    ([[1.0, -1.0]], {"baseline": "frozen"}, ParameterError, "baseline"),
    ([[1.0, -1.0]], {"baseline": 2}, ParameterError, r"baseline = 2 is out of range: 1 .. 1 records"),
    ([[1.0, -1.0]], {"baseline": 0}, ParameterError, "baseline = 0 is out of range"),
    ([[1.0, np.nan]], {}, ParameterError, r"residuals\[0\]"),
])
def test_na4_history_bad_input(residuals, kwargs, error, match):
    with pytest.raises(error, match=match):
        gearsim.na4_history(residuals, **kwargs)
