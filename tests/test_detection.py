"""The detection benchmark (gearsim.studies.detection): its controls, reproducibility, result
API and bad input; datasets.to_frame into scikit-learn."""

import math

import matplotlib
import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

matplotlib.use("Agg")

# Small and quick: indicators only (the time-frequency features are covered once below),
# records of one hunting period (0.15 s at 2400 rev/min).
INDICATORS = ["fm4", "na4", "rms", "kurtosis", "sideband_energy_ratio", "energy_ratio"]
QUICK = dict(duration=0.02, transient=0.05, features=INDICATORS, progress=False)


@pytest.fixture(scope="module")
def ideal():
    # ideal teeth, so a crack is what differs: FM4 tells 2 mm apart (docs/detection.md §6)
    return gearsim.studies.detection([1e-3, 2e-3], n_per_class=16, seed=1, errors_grade=None, **QUICK)


@pytest.fixture(scope="module")
def realistic():
    return gearsim.studies.detection([1e-3, 3e-3], n_per_class=12, seed=2, **QUICK)


def test_healthy_against_the_healthy_control_is_chance(ideal, realistic):
    # the control set is drawn from the same distribution as the healthy records, independently:
    # its AUC is 0.5 with the null SD0 = sqrt((n0 + n1 + 1) / (12 n0 n1)) (0.10 at n = 16); a
    # 4 SD0 bound fails with probability 6e-5 per feature, where 2.4 SD0 (0.5 +- 0.1 at n = 100)
    # would fail 1.6 % of the time per feature
    for d in (ideal, realistic):
        n = d.healthy.shape[0]
        sd0 = math.sqrt((2 * n + 1) / (12 * n * n))
        for name, a in d.control_auc().items():
            assert abs(a - 0.5) <= 4 * sd0, (name, a)
            assert d.roc(name, "control").null_sd == pytest.approx(sd0)


def test_auc_grows_with_the_crack_for_fm4_and_ser(ideal, realistic):
    # non-decreasing within the CIs: each step may fall by at most 1.96 sqrt(Var_k + Var_k+1)
    # (DeLong variances; the paired records' positive covariance only narrows the true band)
    for d in (ideal, realistic):
        for name in ("fm4", "sideband_energy_ratio"):
            rocs = [d.roc(name, float(x)) for x in d.depths]
            for a, b in zip(rocs, rocs[1:]):
                assert b.auc >= a.auc - 1.96 * math.sqrt(a.variance + b.variance), (name, a, b)
    fm4 = ideal.auc()["fm4"]
    assert fm4[2e-3] > 0.9 and fm4[2e-3] >= fm4[1e-3] > 0.5
    assert ideal.minimum_detectable(0.9)["fm4"] <= 2e-3


def test_reproducible_and_independent_of_the_depths_asked_and_of_the_workers():
    kw = dict(n_per_class=4, seed=1, **QUICK)
    both = gearsim.studies.detection([1e-3, 2e-3], n_threads=1, batch_size=3, **kw)
    again = gearsim.studies.detection([2e-3], n_threads=2, batch_size=5, **kw)
    # the same seed: the same operating points, healthy and control records bit for bit, and the
    # 2 mm records whatever other depths were asked for, on 2 workers as on 1
    np.testing.assert_array_equal(again.healthy, both.healthy)
    np.testing.assert_array_equal(again.control, both.control)
    np.testing.assert_array_equal(again.cracked[0], both.cracked[1])
    for name, values in both.conditions.items():
        np.testing.assert_array_equal(again.conditions[name], values)
    other = gearsim.studies.detection([2e-3], **{**kw, "seed": 3})
    assert not np.array_equal(other.healthy, both.healthy)


def test_paired_design_and_whole_records(realistic):
    d = realistic
    c = d.conditions
    # speeds moved onto whole samples per revolution, records of whole hunting periods (6 revolutions)
    spr = 60 * 20000.0 / c["pinion_rpm"]
    np.testing.assert_allclose(spr, np.round(spr), rtol=0, atol=1e-9)
    np.testing.assert_allclose(c["duration"] * c["pinion_rpm"] / 60 / 6, np.round(c["duration"] * c["pinion_rpm"] / 360),
                               atol=1e-9)
    assert np.all((1500 * 0.998 <= c["pinion_rpm"]) & (c["pinion_rpm"] <= 3000 * 1.002))
    assert set(c["iso_grade"].tolist()) == {6} and len(set(c["error_seed"].tolist())) == 12
    # the control set has points of its own
    assert not np.intersect1d(d.control_conditions["error_seed"], c["error_seed"]).size
    assert d.attrs["seed"] == 2 and d.attrs["hunting_revolutions"] == 6


def test_every_feature_on_a_few_records():
    d = gearsim.studies.detection([2e-3], n_per_class=3, seed=0, duration=0.02, transient=0.05, speed=2400.0,
                                  errors_grade=None, progress=False)
    assert d.features == gearsim.studies.FEATURES and d.cracked.shape == (1, 3, len(d.features))
    assert np.isfinite(d.healthy).all() and np.isfinite(d.cracked).all()
    sc = [d.features.index(f) for f in ("sc_cwt", "sc_stransform", "sc_spwvd")]
    # the 2 mm crack's shock stands out of every map of the residual, far above the healthy maps
    assert (d.cracked[0][:, sc].min(axis=0) > d.healthy[:, sc].max(axis=0)).all()


def test_result_api(ideal):
    d = ideal
    a = d.auc()
    assert set(a) == set(INDICATORS) and list(a["fm4"]) == [1e-3, 2e-3]
    r = d.roc("fm4", 1e-3)
    assert r.auc == a["fm4"][1e-3] and r.healthy.size == 16
    ds = d.to_xarray()
    assert ds.auc.dims == ("feature", "depth") and ds.cracked.shape == (2, 16, len(INDICATORS))
    assert float(ds.auc.sel(feature="fm4", depth=1e-3)) == a["fm4"][1e-3]
    assert ds.depth.attrs["units"] == "m" and ds.attrs["seed"] == 1
    out = d.to_dict()
    assert out["auc"] == a and out["minimum_detectable"] == d.minimum_detectable()
    text = repr(d)
    assert text.startswith("Detection(n_per_class=16") and "fm4" in text and "d_min(0.9)" in text
    ax = d.plot(features=["fm4", "rms"])
    assert ax.get_xlabel() == "crack depth (mm)" and len(ax.lines) == 3


def test_compare_is_the_paired_test_of_the_features_rocs(ideal):
    out = ideal.compare("fm4", "rms", 2e-3)
    assert out["auc_a"] == ideal.auc()["fm4"][2e-3] and out["auc_b"] == ideal.auc()["rms"][2e-3]
    same = ideal.compare("fm4", "fm4", 2e-3)
    assert same["difference"] == 0 and same["p"] == 1.0
    with pytest.raises(ParameterError, match="feature = 'fm5' is not one of"):
        ideal.compare("fm4", "fm5", 2e-3)


def test_minimum_detectable_rule():
    # AUC rows chosen by hand: the tail rule, interpolation, "at most d1", "not reached"
    depths = np.array([1e-3, 2e-3, 3e-3])
    n = 4
    healthy = np.zeros((n, 1))

    def bench(scores):
        cracked = np.array([np.full((n, 1), s) for s in scores], dtype=float)
        return gearsim.studies.Detection(depths=depths, features=("fm4",), healthy=healthy, control=healthy,
                                         cracked=cracked, conditions={}, control_conditions={},
                                         contact_lost=np.zeros((5, n), dtype=bool))

    # scores equal to the healthy ones: AUC 0.5; above: 1.0
    assert bench([0, 1, 1]).minimum_detectable(0.9)["fm4"] == pytest.approx(1e-3 + (0.9 - 0.5) / 0.5 * 1e-3)
    assert bench([1, 1, 1]).minimum_detectable(0.9)["fm4"] == 1e-3
    assert bench([1, 0, 0]).minimum_detectable(0.9)["fm4"] == math.inf
    assert bench([1, 0, 1]).minimum_detectable(0.9)["fm4"] == pytest.approx(2e-3 + 0.8e-3)
    with pytest.raises(ParameterError, match=r"auc = 0.4 is out of range: an AUC target in \(0.5, 1\]"):
        bench([1, 1, 1]).minimum_detectable(0.4)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"depths": []}, ParameterError, r"depths = \[\] is out of range: one or more crack depths > 0 \(m\), increasing"),
    ({"depths": [2e-3, 1e-3]}, ParameterError, r"depths = \[0.002, 0.001\] is out of range"),
    ({"depths": [0.0, 1e-3]}, ParameterError, r"depths = \[0.0, 0.001\] is out of range"),
    ({"depths": "deep"}, ParameterTypeError, "depths must be a sequence of crack depths"),
    ({"n_per_class": 1}, ParameterError, "n_per_class = 1 is out of range"),
    ({"seed": -1}, ParameterError, "seed = -1 is out of range"),
    ({"duration": 0.0}, ParameterError, "duration = 0.0 is out of range"),
    ({"transient": -0.1}, ParameterError, r"transient = -0.1 is out of range: a time >= 0 \(s\)"),
    ({"noise_level": (0.3, 0.1)}, ParameterError, r"noise_level = \(0.3, 0.1\) is out of range"),
    ({"transfer_frequency": (2000.0, 12000.0)}, ParameterError,
     r"transfer_frequency = \(2000.0, 12000.0\) is out of range: 0 < f < fs/2 = 10000.0 Hz"),
    ({"speed": (3000.0, 1500.0)}, ParameterError, r"speed = \(3000.0, 1500.0\) is out of range"),
    ({"speed": 0.0}, ParameterError, r"speed = 0.0 is out of range: pinion speeds > 0"),
    ({"speed": "fast"}, ParameterTypeError, "speed must be a number or a"),
    ({"errors_grade": 12}, ParameterError, "errors_grade = 12 is out of range"),
    ({"features": ["fm4", "fm5"]}, ParameterError, "features = 'fm5' is not one of"),
    ({"features": []}, ParameterError, r"features = \[\] is out of range"),
    ({"features": "fm4"}, ParameterTypeError, "features must be a sequence of feature names"),
    ({"output": "sampled"}, ParameterError, "output = 'sampled' is not one of"),
])
def test_bad_input(kwargs, error, match):
    with pytest.raises(error, match=match):
        gearsim.studies.detection(**{"depths": [1e-3], "n_per_class": 2, "progress": False, **kwargs})


def test_bad_queries(ideal):
    with pytest.raises(ParameterError, match=r"depth = 0.003 is out of range: one of the benchmark's depths"):
        ideal.roc("fm4", 3e-3)
    with pytest.raises(ParameterError, match="depth = 'healthy' is not one of 'control'"):
        ideal.roc("fm4", "healthy")
    with pytest.raises(ParameterError, match="feature = 'm6a' is not one of"):
        ideal.roc("m6a", 1e-3)


# --- datasets.to_frame and the crack_severity baseline ---

def test_to_frame_leaks_no_label_and_fits_a_classifier():
    from sklearn.ensemble import RandomForestClassifier

    ds = gearsim.datasets.crack_severity(8, seed=1, depths=(0.0, 2e-3), pinion_rpm=(2400.0, 3000.0), duration=0.05,
                                         features=gearsim.Features(indicators=("rms", "fm4"), bands=[(0, 2000), (2000, 5000)]),
                                         progress=False)
    X, y = gearsim.datasets.to_frame(ds)
    assert list(X.columns) == ["rms", "fm4", "band_energy[0]", "band_energy[1]"]
    assert all(X[c].dtype == float for c in X.columns)
    labels = {"severity", "crack_depth", "cracked", "case_key", "faulty", "pinion_rpm", "noise_seed"}
    assert labels <= set(y.columns) and not labels & set(X.columns)
    assert y["severity"].tolist() == ds.severity.values.tolist() and X.index.equals(y.index)
    RandomForestClassifier(n_estimators=5, random_state=0).fit(X, y["cracked"]).predict(X)


def test_to_frame_bad_input():
    with pytest.raises(ParameterTypeError, match="ds must be an xarray.Dataset"):
        gearsim.datasets.to_frame({"rms": [1.0]})
    import xarray as xr

    with pytest.raises(ParameterError, match=r"ds has dimensions \('time',\): a data set along 'case'"):
        gearsim.datasets.to_frame(xr.Dataset({"x": ("time", [1.0, 2.0])}))
    with pytest.raises(ParameterError, match="ds holds no feature variable"):
        gearsim.datasets.to_frame(xr.Dataset({"signal": (("case", "time"), np.zeros((2, 3)))}))


def test_crack_severity_defaults_give_separable_classes():
    # A random forest on the default indicators, 4-fold stratified cross-validation, 40 cases
    # (seed 0). Measured: 0.95 on cracked vs healthy (always "cracked": 0.80) and 0.78 on the
    # five classes (chance 0.20); at the default 64 cases 0.95-0.97 and 0.61-0.80 over seeds
    # 0-2. The bounds are the measured values less 3 binomial SDs of an accuracy over 40
    # predictions, sqrt(p (1 - p) / 40): 0.034 and 0.066.
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.model_selection import StratifiedKFold, cross_val_score

    ds = gearsim.datasets.crack_severity(40, seed=0, keep_signals=False, progress=False)
    X, y = gearsim.datasets.to_frame(ds)
    assert list(X.columns) == list(gearsim.features.INDICATORS)

    def score(label):
        cv = StratifiedKFold(4, shuffle=True, random_state=0)
        return cross_val_score(RandomForestClassifier(100, random_state=0), X, y[label], cv=cv).mean()

    assert score("cracked") >= 0.95 - 3 * math.sqrt(0.95 * 0.05 / 40)
    assert score("severity") >= 0.78 - 3 * math.sqrt(0.78 * 0.22 / 40)
