"""Receiver operating characteristic of a detection score: the Mann-Whitney AUC with mid-ranks,
the ROC curve, DeLong's variance and a logit-scale confidence interval (docs/detection.md §3).

The AUC is the probability that a damaged record scores above a healthy one, ties counting
one half: AUC = (1/(n0 n1)) sum_i sum_j psi(x1_i, x0_j), psi = 1, 1/2, 0 for >, =, <, i.e. the
Mann-Whitney U statistic over n0 n1, which equals the trapezoidal area under the empirical ROC
curve (scikit-learn's ``roc_auc_score``). The variance is DeLong, DeLong & Clarke-Pearson
(1988), computed from mid-ranks in O(n log n) (Sun & Xu 2014).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["ROC", "roc", "compare_aucs"]


def _midranks(x: np.ndarray) -> np.ndarray:
    """Ranks 1..n of ``x``, tied values sharing the mean of their ranks."""
    order = np.argsort(x, kind="mergesort")
    xs = x[order]
    # start of each run of equal values, and its end (exclusive)
    starts = np.flatnonzero(np.r_[True, xs[1:] != xs[:-1]])
    ends = np.r_[starts[1:], xs.size]
    ranks_sorted = np.repeat((starts + 1 + ends) / 2.0, ends - starts)
    out = np.empty(x.size)
    out[order] = ranks_sorted
    return out


def _components(x0: np.ndarray, x1: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """AUC and DeLong's structural components V10 (one per damaged record: the fraction of
    healthy records it beats, ties one half) and V01 (one per healthy record: the fraction of
    damaged records that beat it)."""
    n0, n1 = x0.size, x1.size
    both = _midranks(np.concatenate([x0, x1]))
    r0, r1 = both[:n0], both[n0:]
    v10 = (r1 - _midranks(x1)) / n0
    v01 = 1.0 - (r0 - _midranks(x0)) / n1
    auc = float((r1.sum() - n1 * (n1 + 1) / 2.0) / (n0 * n1))
    return auc, v10, v01


def _scores(name: str, x: Any) -> np.ndarray:
    if isinstance(x, (str, bytes)):
        raise ParameterTypeError(f"{name} must be an array of scores, got {x!r}")
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterTypeError(f"{name} must be an array of real scores, got {type(x).__name__}") from None
    if a.ndim != 1:
        raise ParameterError(f"{name} has shape {a.shape}: a 1-D array of scores")
    if np.isinf(a).any():
        raise ParameterError(f"{name} holds an infinite score: finite scores (NaN marks a missing one)")
    return a


@dataclass(frozen=True, eq=False)
class ROC:
    """The ROC of a score that should be larger on damaged records.

    Attributes
    ----------
    healthy, damaged : ndarray
        The finite scores of the two classes (records whose score is NaN dropped).
    auc : float
        Mann-Whitney AUC with mid-ranks (ties count 1/2), in [0, 1]; 0.5 is chance. Below 0.5
        the score falls with damage; it is reported as it is, never flipped.
    variance : float
        DeLong's variance of the AUC.
    dropped : int
        Records dropped for a NaN score (both classes together).
    fpr, tpr, thresholds : ndarray
        The empirical ROC curve: for each threshold (the distinct scores, descending, after
        +inf), the fraction of healthy (fpr) and damaged (tpr) records scoring >= it; as
        scikit-learn's ``roc_curve(..., drop_intermediate=False)``.

    Examples
    --------
    >>> import gearsim
    >>> r = gearsim.roc([1, 2, 3, 3], [3, 4, 5])
    >>> round(r.auc, 6), round(r.variance, 7)
    (0.916667, 0.0092593)
    >>> lo, hi = r.ci(0.95); bool(lo < r.auc < hi <= 1)
    True
    """

    healthy: np.ndarray
    damaged: np.ndarray
    auc: float
    variance: float
    dropped: int
    fpr: np.ndarray
    tpr: np.ndarray
    thresholds: np.ndarray

    @property
    def null_sd(self) -> float:
        """Standard deviation of the AUC when both classes come from one distribution (no
        ties): sqrt((n0 + n1 + 1) / (12 n0 n1)) (the Mann-Whitney null variance over (n0 n1)^2)."""
        n0, n1 = self.healthy.size, self.damaged.size
        return math.sqrt((n0 + n1 + 1) / (12.0 * n0 * n1))

    def ci(self, level: float = 0.95) -> tuple[float, float]:
        """Confidence interval of the AUC at ``level`` (in (0, 1)).

        DeLong's standard error carried to the logit scale, SE / (AUC (1 - AUC)), and the
        interval logit(AUC) -+ z SE transformed back: it stays inside (0, 1), where the Wald
        interval exceeds 1 near perfect separation. At AUC = 1 (0) the logit is infinite and
        DeLong's variance 0; the interval is then [(alpha/2)^(1/n), 1] ([0, 1 - (alpha/2)^(1/n)]),
        n the smaller class: the exact binomial bound of n out of n successes, a conservative
        stand-in.
        """
        level = v.real("level", level, "a probability in (0, 1)")
        if not 0.0 < level < 1.0:
            raise ParameterError(f"level = {level} is out of range: a probability in (0, 1)")
        alpha = 1.0 - level
        a = self.auc
        if a <= 0.0 or a >= 1.0:
            bound = (alpha / 2.0) ** (1.0 / min(self.healthy.size, self.damaged.size))
            return (bound, 1.0) if a >= 1.0 else (0.0, 1.0 - bound)
        z = NormalDist().inv_cdf(1.0 - alpha / 2.0)
        logit = math.log(a / (1.0 - a))
        se = math.sqrt(self.variance) / (a * (1.0 - a))
        return (1.0 / (1.0 + math.exp(-(logit - z * se))), 1.0 / (1.0 + math.exp(-(logit + z * se))))

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.ci()
        return {"auc": self.auc, "variance": self.variance, "ci95": [lo, hi], "dropped": self.dropped,
                "healthy": self.healthy, "damaged": self.damaged, "fpr": self.fpr, "tpr": self.tpr,
                "thresholds": self.thresholds}

    def to_xarray(self) -> Any:
        """The curve as an ``xarray.Dataset`` along ``threshold``, the AUC and its CI as attributes."""
        import xarray as xr

        lo, hi = self.ci()
        return xr.Dataset({"fpr": ("threshold", self.fpr), "tpr": ("threshold", self.tpr)},
                          coords={"threshold": self.thresholds},
                          attrs={"auc": self.auc, "variance": self.variance, "ci95": [lo, hi], "dropped": self.dropped,
                                 "n_healthy": self.healthy.size, "n_damaged": self.damaged.size})

    def plot(self, ax: matplotlib.axes.Axes | None = None, *, label: str | None = None) -> matplotlib.axes.Axes:
        """The ROC curve (true against false positive rate) with the chance diagonal."""
        from ..plot import _axes

        ax = _axes(ax)
        lo, hi = self.ci()
        ax.plot(self.fpr, self.tpr, drawstyle="default",
                label=label or f"AUC {self.auc:.3f} [{lo:.3f}, {hi:.3f}]")
        ax.plot([0, 1], [0, 1], color="0.6", lw=0.8, ls="--")
        ax.set_xlabel("false positive rate (healthy flagged)")
        ax.set_ylabel("true positive rate (damaged flagged)")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1.01)
        ax.legend(loc="lower right")
        return ax

    def __repr__(self) -> str:
        lo, hi = self.ci()
        return (f"ROC(auc={self.auc:.4f}, ci95=[{lo:.4f}, {hi:.4f}], n_healthy={self.healthy.size}, "
                f"n_damaged={self.damaged.size}, dropped={self.dropped})")


def roc(healthy: Any, damaged: Any) -> ROC:
    """The ROC of a score between healthy and damaged records (larger = damaged).

    Parameters
    ----------
    healthy, damaged : array_like
        Scores (any unit) of the healthy and damaged records, 1-D; NaN marks a record whose
        score could not be computed: it is dropped and counted in ``ROC.dropped``. Each class
        needs two finite scores (DeLong's variance has ddof 1).

    Returns
    -------
    ROC

    Raises
    ------
    gearsim.errors.ParameterError
        A class with fewer than two finite scores, an infinite score, a non 1-D array.

    Examples
    --------
    >>> import gearsim
    >>> r = gearsim.roc([0.1, 0.4, 0.35, 0.8, 0.5], [0.9, 0.5, 0.45, 0.2])  # the tie at 0.5 counts one half
    >>> round(r.auc, 4), r.fpr.tolist()[:3], r.tpr.tolist()[:3]
    (0.625, [0.0, 0.0, 0.2], [0.0, 0.25, 0.25])
    """
    x0, x1 = _scores("healthy", healthy), _scores("damaged", damaged)
    keep0, keep1 = np.isfinite(x0), np.isfinite(x1)
    dropped = int((~keep0).sum() + (~keep1).sum())
    x0, x1 = x0[keep0], x1[keep1]
    for name, a in (("healthy", x0), ("damaged", x1)):
        if a.size < 2:
            raise ParameterError(f"{name} has {a.size} finite scores: at least 2 per class for the AUC and its variance")
    auc, v10, v01 = _components(x0, x1)
    var = float(v10.var(ddof=1) / x1.size + v01.var(ddof=1) / x0.size)
    thresholds = np.r_[np.inf, np.unique(np.concatenate([x0, x1]))[::-1]]
    # fraction of each class scoring >= each threshold, by sorting (searchsorted on the ascending scores)
    s0, s1 = np.sort(x0), np.sort(x1)
    fpr = (x0.size - np.searchsorted(s0, thresholds, side="left")) / x0.size
    tpr = (x1.size - np.searchsorted(s1, thresholds, side="left")) / x1.size
    return ROC(healthy=x0, damaged=x1, auc=auc, variance=var, dropped=dropped, fpr=fpr.astype(float),
               tpr=tpr.astype(float), thresholds=thresholds)


def compare_aucs(healthy: Any, damaged: Any) -> dict[str, float]:
    """DeLong's test of two scores' AUCs on the same records (DeLong et al. 1988).

    Parameters
    ----------
    healthy, damaged : array_like, shape (n0, 2) and (n1, 2)
        The two scores (columns a and b) of each healthy and damaged record; a record with a
        NaN in either column is dropped from both.

    Returns
    -------
    dict
        ``auc_a``, ``auc_b``, ``difference`` (a - b), ``se`` (from the covariance of the two
        scores' structural components: the records are shared, so the AUCs are correlated),
        ``z`` and the two-sided ``p`` of the normal approximation, ``dropped``.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> h = np.array([[1, 1], [2, 3], [3, 2], [3, 3]]); d = np.array([[3, 4], [4, 5], [5, 6]])
    >>> out = gearsim.compare_aucs(h, d)
    >>> round(out["auc_a"], 4), out["auc_b"], round(out["difference"], 4)
    (0.9167, 1.0, -0.0833)
    """
    h, d = np.asarray(healthy, dtype=float), np.asarray(damaged, dtype=float)
    for name, a in (("healthy", h), ("damaged", d)):
        if a.ndim != 2 or a.shape[1] != 2:
            raise ParameterError(f"{name} has shape {a.shape}: (records, 2), the two scores of each record")
    keep0, keep1 = np.isfinite(h).all(axis=1), np.isfinite(d).all(axis=1)
    h, d = h[keep0], d[keep1]
    for name, a in (("healthy", h), ("damaged", d)):
        if a.shape[0] < 2:
            raise ParameterError(f"{name} has {a.shape[0]} records with both scores finite: at least 2")
    auc_a, v10a, v01a = _components(h[:, 0], d[:, 0])
    auc_b, v10b, v01b = _components(h[:, 1], d[:, 1])
    n0, n1 = h.shape[0], d.shape[0]
    s10 = np.cov(np.vstack([v10a, v10b]), ddof=1)
    s01 = np.cov(np.vstack([v01a, v01b]), ddof=1)
    var = (s10[0, 0] + s10[1, 1] - 2 * s10[0, 1]) / n1 + (s01[0, 0] + s01[1, 1] - 2 * s01[0, 1]) / n0
    diff = auc_a - auc_b
    se = math.sqrt(max(float(var), 0.0))
    z = diff / se if se > 0 else (0.0 if diff == 0 else math.copysign(math.inf, diff))
    p = 2.0 * (1.0 - NormalDist().cdf(abs(z))) if math.isfinite(z) else 0.0
    return {"auc_a": auc_a, "auc_b": auc_b, "difference": diff, "se": se, "z": z, "p": p,
            "dropped": int((~keep0).sum() + (~keep1).sum())}
