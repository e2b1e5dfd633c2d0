"""The fast kurtogram (Antoni 2007): spectral kurtosis over a 1/3-binary tree of band-pass
filters, the band where a record is most impulsive, and that band's complex envelope (Rust
kernel in ``src/signal/kurtogram.rs``, docs/signal.md §15)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError
from ._args import _signal

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Kurtogram", "KurtogramCell", "kurtogram"]


@dataclass(frozen=True, eq=False)
class KurtogramCell:
    """The complex envelope of one kurtogram cell: the record band-passed to
    [``f_low``, ``f_high``] (Hz), shifted to base band and decimated to ``fs`` = fs / 2^level.
    ``values`` is scaled so that a tone of amplitude A at the cell's centre reads about A
    (within 4 %: the filters pass 0.96 at a cell's edges); ``t`` (s) is each value's time in
    the record, the filters' delays removed (the first values, inside the filters' start-up,
    fall before 0)."""

    t: np.ndarray
    values: np.ndarray
    fs: float
    level: float
    f_low: float
    f_high: float

    @property
    def envelope(self) -> np.ndarray:
        """``abs(values)``: the band's amplitude envelope (the signal's unit)."""
        out: np.ndarray = np.abs(self.values)
        return out


@dataclass(frozen=True, eq=False)
class Kurtogram:
    """Spectral kurtosis of a record in every cell of the fast kurtogram.

    Attributes
    ----------
    kurtosis : ndarray, shape (2 levels, 3 2^levels)
        Row r is level ``level[r]``, split into ``2^level[r]`` cells of equal bandwidth
        fs / 2^(level + 1) from 0 to fs/2; each cell's kurtosis E|c|^4 / (E|c|^2)^2 - 2 of its
        complex envelope c (- 3 for the record itself, row 0), clipped at 0, repeated over
        the columns the cell spans.
    level : ndarray, shape (2 levels,)
        0, 1, log2(3) = 1.585, 2, 2.585, ..., ``levels``.
    frequency : ndarray, shape (3 2^levels,)
        Centre of each column (Hz).
    fs : float
        Sampling frequency (Hz).
    levels : int
        The deepest binary level L.
    best : tuple of float
        (centre frequency Hz, bandwidth Hz, level) of the cell of highest kurtosis (the
        lowest row first on a tie).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> fs, n = 20000.0, 2**15
    >>> t = np.arange(n) / fs
    >>> ring = np.exp(-0.02 * 2 * np.pi * 4300.0 * t[:400]) * np.sin(2 * np.pi * 4300.0 * t[:400])
    >>> x = np.cos(2 * np.pi * 1000.0 * t) + 0.1 * np.random.default_rng(0).standard_normal(n)
    >>> for s in range(250, n - 400, 500):
    ...     x[s:s + 400] += ring
    >>> k = gearsim.kurtogram(x, fs)
    >>> fc, bw, level = k.best
    >>> bool(fc - bw / 2 <= 4300.0 <= fc + bw / 2)
    True
    """

    kurtosis: np.ndarray
    level: np.ndarray
    fs: float
    levels: int
    #: the record (read-only copy, mean kept), for :meth:`filtered`
    _x: np.ndarray = field(repr=False)

    @property
    def frequency(self) -> np.ndarray:
        columns = self.kurtosis.shape[1]
        out: np.ndarray = (np.arange(columns) + 0.5) * self.fs / (2 * columns)
        return out

    def _best_cell(self) -> tuple[int, int]:
        row, column = np.unravel_index(int(np.argmax(self.kurtosis)), self.kurtosis.shape)
        return int(row), int(column) * self._cells(int(row)) // self.kurtosis.shape[1]

    def _cells(self, row: int) -> int:
        return int(round(2.0 ** self.level[row]))

    @property
    def best(self) -> tuple[float, float, float]:
        row, cell = self._best_cell()
        bw = self.fs / 2 ** (float(self.level[row]) + 1)
        return (cell + 0.5) * bw, bw, float(self.level[row])

    def filtered(self, level: float | None = None, frequency: float | None = None) -> KurtogramCell:
        """The complex envelope of the best cell, or of the cell of ``level`` (one of
        :attr:`level`) that holds ``frequency`` (Hz).

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> fs = 20000.0
        >>> x = 2.0 * np.cos(2 * np.pi * 4375.0 * np.arange(2**14) / fs)   # the centre of [3750, 5000] Hz
        >>> c = gearsim.kurtogram(x, fs).filtered(level=3, frequency=4375.0)
        >>> c.f_low, c.f_high, c.fs, round(float(np.median(c.envelope)), 2)
        (3750.0, 5000.0, 2500.0, 2.01)
        """
        if level is None and frequency is None:
            row, cell = self._best_cell()
        elif level is None or frequency is None:
            raise ParameterError("level and frequency go together: give both, or neither for the best cell")
        else:
            lv = v.number("level", level)
            f = v.number("frequency", frequency)
            rows = np.flatnonzero(np.abs(self.level - lv) < 1e-3)
            if rows.size != 1:
                shown = ", ".join(f"{x:.3g}" for x in self.level)
                raise ParameterError(f"level = {level!r} is not one of this kurtogram's levels: {shown}")
            row = int(rows[0])
            if not 0.0 <= f <= self.fs / 2:
                raise ParameterError(f"frequency = {f} is out of range: 0 <= frequency <= fs/2 = {self.fs / 2} Hz")
            cell = min(int(f / (self.fs / 2) * self._cells(row)), self._cells(row) - 1)
        values, factor, offset = _core.kurtogram_cell(self._x, self.levels, row, cell)
        bw = self.fs / 2 ** (float(self.level[row]) + 1)
        t = (offset + factor * np.arange(values.size)) / self.fs
        return KurtogramCell(t=t, values=values, fs=self.fs / factor, level=float(self.level[row]),
                             f_low=cell * bw, f_high=(cell + 1) * bw)

    def to_dict(self) -> dict[str, Any]:
        """Arrays and the best cell as plain Python/NumPy objects."""
        fc, bw, level = self.best
        return {"kurtosis": self.kurtosis, "level": self.level, "frequency": self.frequency, "fs": self.fs,
                "levels": self.levels, "best": {"frequency": fc, "bandwidth": bw, "level": level}}

    def to_xarray(self) -> Any:
        """The map as an ``xarray.DataArray`` over ``level`` and ``frequency`` (Hz)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
        fc, bw, level = self.best
        return xr.DataArray(self.kurtosis, dims=("level", "frequency"),
                            coords={"level": self.level, "frequency": self.frequency}, name="kurtosis",
                            attrs={"fs": self.fs, "best_frequency": fc, "best_bandwidth": bw, "best_level": level})

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """The map, level against frequency, with the best cell marked; see
        :func:`gearsim.plot.plot_kurtogram`."""
        from ..plot import plot_kurtogram

        return plot_kurtogram(self, ax=ax)


def kurtogram(x: Any, fs: float, *, levels: int | None = None, clip: bool = True) -> Kurtogram:
    """Fast kurtogram of a record (Antoni 2007): the kurtosis of the complex envelope in every
    band of a 1/3-binary tree of quasi-analytic filters, where a train of impacts (a cracked
    or spalled tooth's shocks exciting a resonance) stands out from steady mesh tones and
    noise.

    Parameters
    ----------
    x : array_like, 1-D
        The record (any unit), finite; its mean is removed.
    fs : float
        Sampling frequency (Hz).
    levels : int, optional
        Deepest binary level L: cells as narrow as fs / 2^(L+1). Default and most
        log2(N) - 7 (each level halves the samples left; 7 for 1 s at 20 kHz).
    clip : bool
        Clip negative kurtosis (a tone reads -1) to 0, as Antoni's code does; default True.

    Returns
    -------
    Kurtogram

    Raises
    ------
    gearsim.errors.ParameterError
        An empty or non-finite record, fewer than 256 samples, ``levels`` outside
        1..log2(N) - 7 (the message says how many samples the level needs).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> k = gearsim.kurtogram(np.random.default_rng(1).standard_normal(2**14), 20000.0, levels=4)
    >>> k.kurtosis.shape, [round(float(x), 3) for x in k.level[:3]]
    ((8, 48), [0.0, 1.0, 1.585])
    """
    x = _signal(x)
    rate = v.positive("fs", fs, "Hz")
    lv = None if levels is None else v.count("levels", levels)
    if not isinstance(clip, bool):
        raise ParameterTypeError(f"clip must be a bool, got {type(clip).__name__} {clip!r}")
    depth, level, kurt = _core.kurtogram(x, lv, clip)
    kept = np.array(x, dtype=float, copy=True)
    kept.setflags(write=False)
    return Kurtogram(kurtosis=kurt, level=level, fs=rate, levels=depth, _x=kept)
