"""The result of :func:`gearsim.studies.detection`: the scores of every record and the ROC
statistics drawn from them (docs/detection.md §3, §5)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _validate as v
from ..errors import GearsimError, ParameterError, ValidityWarning
from ..features import INDICATORS
from ..signal.discrimination import ROC, compare_aucs, roc
from ._detection_features import NAMES as _TRANSFORM_FEATURES

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Detection", "ORIENTATION"]

#: The sign each feature is scored with, fixed before any data: +1, "larger = damaged", for
#: every one: a crack's once-per-revolution shock raises the moments of the record, of the
#: difference and residual signals (FM4, M6A, M8A, NA4) and of the mesh-band envelope (NB4),
#: the TSA's peak-to-peak (FM0), the energy off the mesh lines (energy ratio, SER, the fault
#: bands' sideband-to-mesh power), the impulsive
#: band's kurtosis and its envelope's shaft-order lines, and the shock contrast of every map. A
#: feature expected to fall would carry -1.
ORIENTATION = {name: 1 for name in tuple(INDICATORS) + _TRANSFORM_FEATURES}


@dataclass(frozen=True, eq=False)
class Detection:
    """Scores of the detection benchmark and their ROC statistics.

    Attributes
    ----------
    depths : ndarray
        Crack depths (m), increasing.
    features : tuple of str
        Feature names, the last axis of the score arrays.
    healthy, control : ndarray, shape (n, features)
        Scores of the healthy records at the paired operating points, and of the independent
        healthy control set (NaN where a feature could not be computed).
    cracked : ndarray, shape (depths, n, features)
        Scores of the cracked records; ``cracked[k, i]`` shares its operating point with
        ``healthy[i]``.
    conditions, control_conditions : dict of ndarray
        The drawn conditions of each paired point and of each control record: motor torque
        (N m), pinion speed (rev/min), friction coefficient, transfer frequency (Hz) and damping,
        noise level, record duration (s), ISO 1328 class and error seed.
    contact_lost : ndarray of bool, shape (depths + 2, n)
        Whether the teeth separated: healthy, control, then each depth.
    attrs : dict
        The design: seed, sizes, ranges, settling time, the transforms' fixed parameters.

    Examples
    --------
    >>> import gearsim
    >>> d = gearsim.studies.detection([1e-3, 2e-3], n_per_class=4, duration=0.02, transient=0.02,
    ...                               speed=2400.0, errors_grade=None, features=["fm4"], progress=False)
    >>> d.cracked.shape, d.roc("fm4", 2e-3).auc
    ((2, 4, 1), 1.0)
    """

    depths: np.ndarray
    features: tuple[str, ...]
    healthy: np.ndarray
    control: np.ndarray
    cracked: np.ndarray
    conditions: dict[str, np.ndarray] = field(repr=False)
    control_conditions: dict[str, np.ndarray] = field(repr=False)
    contact_lost: np.ndarray = field(repr=False)
    attrs: dict[str, Any] = field(default_factory=dict, repr=False)

    def _column(self, feature: str) -> int:
        v.choice("feature", feature, self.features)
        return self.features.index(feature)

    def _depth(self, depth: float) -> int:
        d = v.real("depth", depth, "one of the benchmark's depths (m)")
        hit = np.flatnonzero(np.isclose(self.depths, d, rtol=1e-9, atol=0.0))
        if hit.size == 0:
            raise ParameterError(f"depth = {depth} is out of range: one of the benchmark's depths "
                                 f"{[float(x) for x in self.depths]} (m)")
        return int(hit[0])

    def roc(self, feature: str, depth: float | str) -> ROC:
        """The ROC of ``feature`` (oriented by :data:`ORIENTATION`) for the healthy records
        against the cracks of ``depth`` (m, one of :attr:`depths`), or against the healthy
        control set with ``depth="control"`` (an AUC of 0.5 within its null SD expected)."""
        j = self._column(feature)
        sign = ORIENTATION[feature]
        if isinstance(depth, str):
            v.choice("depth", depth, ("control",))
            other = self.control[:, j]
        else:
            other = self.cracked[self._depth(depth), :, j]
        return roc(sign * self.healthy[:, j], sign * other)

    def compare(self, feature_a: str, feature_b: str, depth: float) -> dict[str, float]:
        """DeLong's paired test of two features' AUCs at ``depth`` (m) on the same records
        (:func:`gearsim.compare_aucs`): ``difference`` = AUC_a - AUC_b, its ``se``, ``z`` and
        two-sided ``p``; e.g. ``compare("sc_spwvd", "sc_cwt", 3e-3)`` for the paper's claim."""
        a, b = self._column(feature_a), self._column(feature_b)
        k = self._depth(depth)
        sa, sb = ORIENTATION[feature_a], ORIENTATION[feature_b]
        h = np.column_stack([sa * self.healthy[:, a], sb * self.healthy[:, b]])
        c = np.column_stack([sa * self.cracked[k, :, a], sb * self.cracked[k, :, b]])
        return compare_aucs(h, c)

    def _table(self, level: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """AUC, CI bounds and dropped records (features x depths), and the control AUC."""
        nf, nd = len(self.features), self.depths.size
        auc, lo, hi, dropped = (np.full((nf, nd), math.nan) for _ in range(4))
        control = np.full(nf, math.nan)
        failed = []
        for j, name in enumerate(self.features):
            for k, d in enumerate(self.depths):
                try:
                    r = self.roc(name, float(d))
                except GearsimError:
                    failed.append(f"{name} at {d * 1e3:g} mm")
                    continue
                auc[j, k], dropped[j, k] = r.auc, r.dropped
                lo[j, k], hi[j, k] = r.ci(level)
            try:
                control[j] = self.roc(name, "control").auc
            except GearsimError:
                failed.append(f"{name} (control)")
        if failed:
            warnings.warn(f"fewer than 2 finite scores in a class: no AUC (NaN) for {', '.join(failed)}",
                          ValidityWarning, stacklevel=v._caller_stacklevel())
        return auc, lo, hi, dropped, control

    def auc(self) -> dict[str, dict[float, float]]:
        """{feature: {depth (m): AUC of healthy against that depth}}."""
        a = self._table()[0]
        return {name: {float(d): float(a[j, k]) for k, d in enumerate(self.depths)} for j, name in enumerate(self.features)}

    def control_auc(self) -> dict[str, float]:
        """{feature: AUC of the healthy records against the healthy control set}: chance, 0.5
        +- the null SD sqrt((2n + 1) / (12 n^2)), when the benchmark is sound."""
        c = self._table()[4]
        return {name: float(c[j]) for j, name in enumerate(self.features)}

    def minimum_detectable(self, auc: float = 0.9, *, conservative: bool = False) -> dict[str, float]:
        """The smallest crack depth (m) each feature detects at ``auc``.

        With k* the first depth from which the AUC stays >= ``auc`` at every larger depth, the
        result interpolates linearly in AUC between depths k*-1 and k*. It is the first depth
        when k* is the first ("at most d_1": the benchmark does not resolve below), and inf
        when the AUC never stays above the target ("not reached"). ``conservative`` uses the
        lower bound of the 95 % CI in place of the AUC.
        """
        target = v.real("auc", auc, "an AUC in (0.5, 1]")
        if not 0.5 < target <= 1.0:
            raise ParameterError(f"auc = {auc} is out of range: an AUC target in (0.5, 1]")
        a, lo, _, _, _ = self._table()
        a = lo if conservative else a
        out = {}
        for j, name in enumerate(self.features):
            row = a[j]
            ok = np.isfinite(row) & (row >= target)
            tail = 0
            while tail < row.size and ok[row.size - 1 - tail]:
                tail += 1
            if tail == 0:
                out[name] = math.inf
                continue
            k = row.size - tail
            if k == 0 or not np.isfinite(row[k - 1]):
                out[name] = float(self.depths[k])
                continue
            d0, d1, a0, a1 = self.depths[k - 1], self.depths[k], row[k - 1], row[k]
            out[name] = float(d0 + (target - a0) / (a1 - a0) * (d1 - d0))
        return out

    def to_xarray(self) -> Any:
        """Scores and ROC statistics as an ``xarray.Dataset``: ``healthy``, ``control`` (case,
        feature), ``cracked`` (depth, case, feature), ``auc``, ``auc_lo``, ``auc_hi``,
        ``dropped`` (feature, depth), ``control_auc`` (feature) and ``minimum_detectable``
        (feature, m; inf: not reached); depths in m, the design in the attributes."""
        import json

        import xarray as xr

        auc, lo, hi, dropped, control = self._table()
        dmin = self.minimum_detectable()
        coords: dict[str, Any] = {"feature": list(self.features), "depth": self.depths, "case": np.arange(self.healthy.shape[0])}
        for name, values in self.conditions.items():
            coords[name] = ("case", values)
        data = {
            "healthy": (("case", "feature"), self.healthy), "control": (("case", "feature"), self.control),
            "cracked": (("depth", "case", "feature"), self.cracked),
            "auc": (("feature", "depth"), auc), "auc_lo": (("feature", "depth"), lo), "auc_hi": (("feature", "depth"), hi),
            "dropped": (("feature", "depth"), dropped), "control_auc": ("feature", control),
            "minimum_detectable": ("feature", np.array([dmin[f] for f in self.features])),
            "orientation": ("feature", np.array([ORIENTATION[f] for f in self.features])),
        }
        ds = xr.Dataset(data, coords=coords, attrs={k: (json.dumps(x) if isinstance(x, dict) else x)
                                                    for k, x in self.attrs.items() if x is not None})
        ds["depth"].attrs["units"] = "m"
        return ds

    def to_dict(self) -> dict[str, Any]:
        return {"depths": self.depths, "features": list(self.features), "healthy": self.healthy, "control": self.control,
                "cracked": self.cracked, "conditions": self.conditions, "control_conditions": self.control_conditions,
                "contact_lost": self.contact_lost, "auc": self.auc(), "control_auc": self.control_auc(),
                "minimum_detectable": self.minimum_detectable(), "attrs": self.attrs}

    def plot(self, ax: matplotlib.axes.Axes | None = None, *, features: Any = None,
             target: float = 0.9) -> matplotlib.axes.Axes:
        """AUC against crack depth (mm) for ``features`` (default all), with chance (0.5), the
        control set's 4-sigma band about it and the ``target`` line."""
        from ..plot import _axes

        ax = _axes(ax)
        names = self.features if features is None else [self.features[self._column(f)] for f in features]
        auc = self._table()[0]
        mm = self.depths * 1e3
        for name in names:
            ax.plot(mm, auc[self.features.index(name)], marker="o", ms=3, label=name)
        n = self.healthy.shape[0]
        sd0 = math.sqrt((2 * n + 1) / (12.0 * n * n))
        ax.axhspan(0.5 - 4 * sd0, 0.5 + 4 * sd0, color="0.9", zorder=0, label="chance +- 4 SD0")
        ax.axhline(target, color="0.4", ls="--", lw=0.8)
        ax.set_xlabel("crack depth (mm)")
        ax.set_ylabel("ROC AUC, healthy vs cracked")
        ax.set_ylim(0.0, 1.02)
        ax.legend(fontsize="small", ncol=2)
        return ax

    def __repr__(self) -> str:
        auc, _, _, _, control = self._table()
        dmin = self.minimum_detectable()
        head = ["feature".ljust(22)] + [f"{d * 1e3:>7.3g}mm" for d in self.depths] + ["  control", "  d_min(0.9)"]
        lines = [f"Detection(n_per_class={self.healthy.shape[0]}, seed={self.attrs.get('seed')}, AUC healthy vs depth:",
                 " ".join(head)]
        for j, name in enumerate(self.features):
            d = dmin[name]
            shown = "not reached" if math.isinf(d) else (f"<= {d * 1e3:.3g} mm" if d == self.depths[0] else f"{d * 1e3:.3g} mm")
            lines.append(" ".join([name.ljust(22)] + [f"{x:9.3f}" for x in auc[j]] + [f"{control[j]:9.3f}", f"  {shown}"]))
        return "\n".join(lines) + ")"
