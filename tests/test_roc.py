"""ROC statistics of a detection score (gearsim.roc): the Mann-Whitney AUC with mid-ranks
against scikit-learn, DeLong's variance on a hand-computed vector, the logit CI, bad input."""

import math

import numpy as np
import pytest
from sklearn.metrics import roc_auc_score, roc_curve

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError


def test_auc_and_curve_equal_scikit_learn_with_ties():
    rng = np.random.default_rng(3)
    for trial in range(20):
        n0, n1 = rng.integers(2, 40, size=2)
        # integer scores: many ties, which both count one half
        x0 = rng.integers(0, 8, size=n0).astype(float)
        x1 = rng.integers(1, 9, size=n1).astype(float)
        r = gearsim.roc(x0, x1)
        y = np.r_[np.zeros(n0), np.ones(n1)]
        s = np.r_[x0, x1]
        assert r.auc == pytest.approx(roc_auc_score(y, s), abs=1e-15)
        fpr, tpr, thr = roc_curve(y, s, drop_intermediate=False)
        np.testing.assert_array_equal(r.fpr, fpr)
        np.testing.assert_array_equal(r.tpr, tpr)
        np.testing.assert_array_equal(r.thresholds[1:], thr[1:])  # both start above every score


def test_delong_hand_vector():
    # healthy (1, 2, 3, 3), cracked (3, 4, 5): V10 = (0.75, 1, 1), V01 = (1, 1, 5/6, 5/6),
    # Var = s^2(V10)/3 + s^2(V01)/4 = 0.0208333/3 + 0.0092593/4
    r = gearsim.roc([1, 2, 3, 3], [3, 4, 5])
    assert r.auc == pytest.approx(11 / 12, abs=1e-15)
    assert r.variance == pytest.approx(np.var([0.75, 1, 1], ddof=1) / 3 + np.var([1, 1, 5 / 6, 5 / 6], ddof=1) / 4,
                                       abs=1e-15)
    assert r.variance == pytest.approx(0.0092593, abs=5e-8)


def test_delong_variance_is_the_brute_force_one():
    rng = np.random.default_rng(7)
    x0, x1 = rng.normal(size=17).round(1), rng.normal(0.7, size=11).round(1)
    psi = (x1[:, None] > x0[None, :]) + 0.5 * (x1[:, None] == x0[None, :])
    v10, v01 = psi.mean(axis=1), psi.mean(axis=0)
    r = gearsim.roc(x0, x1)
    assert r.auc == pytest.approx(psi.mean(), abs=1e-15)
    assert r.variance == pytest.approx(v10.var(ddof=1) / 11 + v01.var(ddof=1) / 17, rel=1e-12)


def test_logit_interval_stays_inside_and_brackets():
    r = gearsim.roc([1, 2, 3, 3], [3, 4, 5])
    lo, hi = r.ci(0.95)
    z = 1.959963984540054
    se = math.sqrt(r.variance) / (r.auc * (1 - r.auc))
    logit = math.log(r.auc / (1 - r.auc))
    assert lo == pytest.approx(1 / (1 + math.exp(-(logit - z * se))), rel=1e-12)
    assert 0 < lo < r.auc < hi < 1  # the Wald interval 0.917 +- 0.189 would pass 1
    assert r.ci(0.5)[0] > lo and r.ci(0.5)[1] < hi
    # perfect separation: the binomial bound of n successes in n, n the smaller class
    p = gearsim.roc([0, 1, 2], [5, 6, 7, 8])
    assert p.auc == 1.0 and p.ci(0.95) == pytest.approx((0.025 ** (1 / 3), 1.0))
    assert gearsim.roc([5, 6, 7], [0, 1, 2]).ci(0.95) == pytest.approx((0.0, 1 - 0.025 ** (1 / 3)))


def test_nan_scores_are_dropped_and_counted():
    r = gearsim.roc([1.0, np.nan, 2.0, 3.0], [2.5, 4.0, np.nan])
    assert r.dropped == 2 and r.healthy.size == 3 and r.damaged.size == 2
    assert r.auc == pytest.approx(roc_auc_score([0, 0, 0, 1, 1], [1, 2, 3, 2.5, 4]))


def test_null_sd():
    r = gearsim.roc(np.arange(50.0), np.arange(50.0) + 0.5)
    assert r.null_sd == pytest.approx(math.sqrt(101 / (12 * 2500)))


def test_result_api():
    import matplotlib

    matplotlib.use("Agg")
    r = gearsim.roc([1, 2, 3, 3], [3, 4, 5])
    assert "auc=0.9167" in repr(r)
    d = r.to_dict()
    assert d["auc"] == r.auc and len(d["ci95"]) == 2
    x = r.to_xarray()
    assert x.attrs["auc"] == r.auc and x.sizes["threshold"] == r.fpr.size
    ax = r.plot()
    assert ax.get_xlabel().startswith("false positive")


@pytest.mark.parametrize("healthy, damaged, error, match", [
    ([1.0], [2.0, 3.0], ParameterError, "healthy has 1 finite scores: at least 2"),
    ([1.0, np.nan, np.nan], [2.0, 3.0], ParameterError, "healthy has 1 finite scores"),
    ([1.0, 2.0], [[2.0, 3.0]], ParameterError, r"damaged has shape \(1, 2\): a 1-D array"),
    ([1.0, np.inf], [2.0, 3.0], ParameterError, "healthy holds an infinite score"),
    ("abc", [2.0, 3.0], ParameterTypeError, "healthy must be an array of scores"),
    ([1.0, 2.0], [object(), 3.0], ParameterTypeError, "damaged must be an array of real scores"),
])
def test_bad_scores(healthy, damaged, error, match):
    with pytest.raises(error, match=match):
        gearsim.roc(healthy, damaged)


@pytest.mark.parametrize("level", [0.0, 1.0, -0.5, 1.5])
def test_bad_level(level):
    with pytest.raises(ParameterError, match=rf"level = {level} is out of range: a probability in \(0, 1\)"):
        gearsim.roc([1, 2], [3, 4]).ci(level)


def test_compare_aucs_is_delong_s_paired_test():
    rng = np.random.default_rng(11)
    h = rng.normal(size=(25, 2)).round(1)
    d = rng.normal(0.8, size=(18, 2)).round(1)
    d[:, 1] += 0.5 * d[:, 0]  # correlated scores on the same records

    def psi(x1, x0):
        return (x1[:, None] > x0[None, :]) + 0.5 * (x1[:, None] == x0[None, :])

    pa, pb = psi(d[:, 0], h[:, 0]), psi(d[:, 1], h[:, 1])
    v10 = np.vstack([pa.mean(axis=1), pb.mean(axis=1)])
    v01 = np.vstack([pa.mean(axis=0), pb.mean(axis=0)])
    c10, c01 = np.cov(v10), np.cov(v01)
    var = (c10[0, 0] + c10[1, 1] - 2 * c10[0, 1]) / 18 + (c01[0, 0] + c01[1, 1] - 2 * c01[0, 1]) / 25
    out = gearsim.compare_aucs(h, d)
    assert out["difference"] == pytest.approx(pa.mean() - pb.mean(), abs=1e-15)
    assert out["se"] == pytest.approx(math.sqrt(var), rel=1e-12)
    assert out["p"] == pytest.approx(2 * (1 - 0.5 * (1 + math.erf(abs(out["z"]) / math.sqrt(2)))), rel=1e-12)
    same = gearsim.compare_aucs(np.column_stack([h[:, 0]] * 2), np.column_stack([d[:, 0]] * 2))
    assert same["difference"] == 0 and same["se"] == 0 and same["p"] == 1.0
    with pytest.raises(ParameterError, match=r"healthy has shape \(25,\): \(records, 2\)"):
        gearsim.compare_aucs(h[:, 0], d)
    with pytest.raises(ParameterError, match="damaged has 1 records with both scores finite"):
        gearsim.compare_aucs(h, d[:1])
