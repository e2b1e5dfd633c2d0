"""Peak picking: the maximum component of a time-frequency map (the paper's Fig. 18) and the
times of the shocks of a signal, by one rule (local maxima above half-way between the median
and the maximum, at least ``min_separation`` apart)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .. import _validate as v
from ..errors import ParameterTypeError
from .timefrequency import TimeFrequency

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["MaxComponent", "max_component", "peak_times", "shock_times"]


def peak_times(m: np.ndarray, t: np.ndarray, min_separation: float) -> np.ndarray:
    """Times t[i] (s, ascending) of the local maxima of ``m`` that stand above half-way between
    its median and its maximum, picked strongest first at least ``min_separation`` (s) apart.

    Examples
    --------
    >>> import numpy as np
    >>> from gearsim.signal.peaks import peak_times
    >>> m = np.array([0, 3, 0, 0, 1, 0, 4, 0.0])
    >>> peak_times(m, np.arange(8) / 10, 0.15).tolist()
    [0.1, 0.6]
    """
    sep = v.positive("min_separation", min_separation, "s")
    threshold = np.median(m) + 0.5 * (m.max() - np.median(m))
    candidates = [i for i in range(m.size) if m[i] >= threshold
                  and (i == 0 or m[i] >= m[i - 1]) and (i == m.size - 1 or m[i] >= m[i + 1])]
    peaks: list[int] = []
    for i in sorted(candidates, key=lambda i: -m[i]):
        if all(abs(t[i] - t[j]) >= sep for j in peaks):
            peaks.append(i)
    return np.sort(t[peaks])


@dataclass(frozen=True, eq=False)
class MaxComponent:
    """The maximum over frequency at each time of |TFR| (the paper's Fig. 18) and its peaks.

    ``peaks`` are the times (s) of local maxima that stand above half-way between the median
    and the maximum, at least ``min_separation`` apart."""

    t: np.ndarray
    values: np.ndarray
    peaks: np.ndarray
    kind: str

    def periods(self) -> np.ndarray:
        """Intervals between successive peaks (s): 0.025 s for a cracked pinion at 2400 rpm."""
        return np.diff(self.peaks)

    def plot(self, ax: matplotlib.axes.Axes | None = None, *, expected_period: float | None = None) -> matplotlib.axes.Axes:
        from ..plot import _axes

        ax = _axes(ax)
        ax.plot(self.t, self.values, lw=0.8, label=self.kind)
        ax.plot(self.peaks, np.interp(self.peaks, self.t, self.values), "v", color="C3", ms=4)
        if expected_period and self.peaks.size:
            for k in range(int((self.t[-1] - self.peaks[0]) / expected_period) + 1):
                ax.axvline(self.peaks[0] + k * expected_period, color="0.6", lw=0.6, ls=":")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("max over frequency of |TFR|")
        ax.grid(alpha=0.3)
        return ax


def max_component(tfr: TimeFrequency, *, min_separation: float = 0.005) -> MaxComponent:
    """m(t) = max over f of |TFR(t, f)| with its peak times (see :class:`MaxComponent`).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = np.zeros(2000); x[[250, 750, 1250, 1750]] = 1.0
    >>> m = gearsim.max_component(gearsim.stransform(x, 20000.0, fmin=500.0, fmax=5000.0, hop=5))
    >>> m.periods().round(4).tolist()
    [0.025, 0.025, 0.025]
    """
    if not isinstance(tfr, TimeFrequency):
        raise ParameterTypeError(f"tfr must be a gearsim.TimeFrequency, got {type(tfr).__name__}")
    m = tfr.magnitude.max(axis=0)
    return MaxComponent(t=tfr.t, values=m, peaks=peak_times(m, tfr.t, min_separation), kind=tfr.kind)


def shock_times(x: np.ndarray, fs: float, *, min_separation: float = 0.01) -> np.ndarray:
    """Times (s) of the shocks of a signal such as a residual: the peaks of |x| picked by the
    rule of :func:`peak_times`, ``min_separation`` (s) apart.

    Examples
    --------
    >>> import numpy as np
    >>> from gearsim.signal.peaks import shock_times
    >>> x = np.zeros(2000); x[[100, 600, 1100, 1600]] = 1.0
    >>> shock_times(x, 20000.0).tolist()
    [0.005, 0.03, 0.055, 0.08]
    """
    x = v.signal("x", x)
    fs = v.positive("fs", fs, "Hz")
    return peak_times(np.abs(x), np.arange(x.size) / fs, min_separation)
