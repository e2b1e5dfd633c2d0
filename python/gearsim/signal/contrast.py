"""How clearly the once-per-revolution shocks stand out of a time-frequency map: one scalar per
map, so that transforms can be compared on the same records by a number rather than a picture
(docs/signal.md §17)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError
from .timefrequency import TimeFrequency

__all__ = ["shock_contrast"]


def _energy(tfr: TimeFrequency) -> np.ndarray:
    """The map as an energy density: |W|^2 for the CWT and the S-transform (amplitude maps),
    the SPWVD clipped at 0 (already an energy; its negative interference values carry none).
    Comparing |W| with the SPWVD would double the SPWVD's contrast in dB."""
    if tfr.kind == "spwvd":
        return np.maximum(np.asarray(tfr.values, dtype=float), 0.0)
    return np.abs(tfr.values).astype(float) ** 2


def shock_contrast(tfr: TimeFrequency, *, rotation_frequency: float | None = None, angle: Any = None,
                   band: tuple[float, float] | None = None, bins: int = 50, reduce: str = "max") -> float:
    """Contrast (dB) of the once-per-revolution shocks in a time-frequency map.

    1. P(f, t) is the map's energy: |W|^2 for :func:`gearsim.cwt` and
       :func:`gearsim.stransform`, max(W, 0) for :func:`gearsim.spwvd`.
    2. Each row is divided by its median over time, P~ = P / median_t P (rows of median 0
       dropped): the result does not depend on any gain g(f) of the rows (L1 or L2 wavelet
       normalisation, the S-transform's analytic factor, window sums), so maps of different
       transforms compare.
    3. m(t) = max over the rows in ``band`` of P~ (the paper's "maximum of the extracted
       components", its Fig. 18), or with ``reduce="mean"`` their mean weighted by the row
       spacing.
    4. The shaft angle theta (revolutions: f_r t, or ``angle`` / 2 pi) is cut to whole
       revolutions from the first column, and m is averaged in ``bins`` equal angle bins:
       p_b, the revolution-averaged profile.
    5. SC = 10 log10(max_b p_b / median_b p_b): 0 dB when nothing repeats once per revolution,
       10 log10(1 + a) when one bin of P~ rises to 1 + a every revolution.

    Parameters
    ----------
    tfr : TimeFrequency
        A map from :func:`gearsim.cwt`, :func:`gearsim.stransform` or :func:`gearsim.spwvd`,
        at least one revolution long; for gear diagnosis the map of the residual signal
        (:func:`gearsim.residual`), where the mesh lines no longer hide the shocks.
    rotation_frequency : float, optional
        Shaft frequency of the gear under test (Hz), for a constant speed: theta = f_r t.
    angle : array_like, optional
        The shaft angle at each column of the map (rad, increasing; e.g. of an order-tracked
        record or a tachometer), instead of ``rotation_frequency``. Give exactly one of the two.
    band : (float, float), optional
        Frequencies (Hz) of the rows used, lo <= f <= hi; default every row of the map.
    bins : int
        Angle bins per revolution (>= 2), at most the map's columns per revolution.
    reduce : {"max", "mean"}
        How the rows of a column combine into m(t).

    Returns
    -------
    float
        SC in dB (>= 0).

    Raises
    ------
    gearsim.errors.ParameterError, ParameterTypeError
        Not a TimeFrequency, both or neither of ``rotation_frequency`` and ``angle``, a band
        holding no row with a non-zero median, less than one revolution, more bins than
        columns per revolution.

    Examples
    --------
    A unit map with one angle bin raised to 1 + a = 10 every revolution reads 10 dB:

    >>> import numpy as np, gearsim
    >>> fs, fr = 1000.0, 10.0   # 100 columns per revolution, 4 revolutions
    >>> p = np.ones((3, 400)); p[:, (np.arange(400) % 100) // 2 == 7] = 10.0
    >>> tfr = gearsim.TimeFrequency(t=np.arange(400) / fs, f=np.array([100.0, 200.0, 300.0]),
    ...                             values=np.sqrt(p), kind="cwt", fs=fs)
    >>> round(gearsim.shock_contrast(tfr, rotation_frequency=fr), 9)
    10.0
    """
    if not isinstance(tfr, TimeFrequency):
        raise ParameterTypeError(f"tfr must be a gearsim.TimeFrequency (from cwt, stransform or spwvd), "
                                 f"got {type(tfr).__name__}")
    bins = v.integer("bins", bins, 2)
    v.choice("reduce", reduce, ("max", "mean"))
    t = np.asarray(tfr.t, dtype=float)
    f = np.asarray(tfr.f, dtype=float)
    if (rotation_frequency is None) == (angle is None):
        raise ParameterError("give exactly one of rotation_frequency (Hz, a constant speed) and angle (rad, per column)")
    if angle is None:
        fr = v.positive("rotation_frequency", rotation_frequency, "Hz")
        theta = fr * t
    else:
        a = v.finite_array("angle", angle)
        if a.shape != t.shape:
            raise ParameterError(f"angle has shape {a.shape}: one shaft angle (rad) per column of the map, {t.shape}")
        if t.size > 1 and not np.all(np.diff(a) > 0):
            raise ParameterError("angle is out of range: strictly increasing shaft angles (rad)")
        theta = a / (2 * math.pi)
    rows = np.ones(f.size, dtype=bool)
    if band is not None:
        if isinstance(band, (str, bytes)) or not hasattr(band, "__len__") or len(band) != 2:
            raise ParameterTypeError(f"band must be a (lo, hi) pair of frequencies (Hz) or None, got {band!r}")
        lo, hi = (v.real("band", b, "a frequency (Hz)") for b in band)
        if not lo < hi:
            raise ParameterError(f"band = {tuple(band)!r} is out of range: lo < hi (Hz)")
        rows = (f >= lo) & (f <= hi)
        if not rows.any():
            raise ParameterError(f"band = {tuple(band)!r} is out of range: it holds no row of the map "
                                 f"({f.min():g} .. {f.max():g} Hz)")
    rel = theta - theta[0]
    revolutions = int(math.floor(rel[-1] + (rel[1] - rel[0] if t.size > 1 else 0.0) + 1e-9)) if t.size else 0
    if revolutions < 1:
        raise ParameterError(f"tfr spans {rel[-1] if t.size else 0:.4g} revolutions: at least one whole revolution")
    keep = rel < revolutions - 1e-9
    per_rev = keep.sum() / revolutions
    if bins > per_rev + 1e-9:
        raise ParameterError(f"bins = {bins} is out of range: at most the map's {per_rev:.4g} columns per revolution")
    p = _energy(tfr)[rows][:, keep]
    med = np.median(p, axis=1)
    good = med > 0
    if not good.any():
        raise ParameterError("tfr has no row of non-zero median energy in the band: nothing to normalise")
    pn = p[good] / med[good, None]
    if reduce == "max":
        m = pn.max(axis=0)
    else:
        fg = f[rows][good]
        w = np.gradient(fg) if fg.size > 1 else np.ones(1)
        m = (w[:, None] * pn).sum(axis=0) / w.sum()
    # bin of each column: floor(bins theta) mod bins, a column on a bin edge (to round-off) in the upper bin
    b = np.mod(np.floor(bins * theta[keep] + 1e-9).astype(np.int64), bins)
    counts = np.bincount(b, minlength=bins)
    if (counts == 0).any():
        raise ParameterError(f"bins = {bins} is out of range: some angle bins hold no column of the map "
                             f"({per_rev:.4g} columns per revolution)")
    profile = np.bincount(b, weights=m, minlength=bins) / counts
    return float(10.0 * math.log10(profile.max() / np.median(profile)))
