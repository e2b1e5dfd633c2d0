"""Time-frequency distributions for crack detection: the SPWVD (MATLAB ``tfrspwv``
semantics) and the S-transform (PyPI ``stockwell`` convention), each limited to a band and a
time decimation, with a memory check before anything is allocated.

Both work on the analytic signal of a real input (docs/signal.md §2): a real input's mirror image
at fs/2 - f would otherwise overlay the mesh harmonics.

Every transform takes ``memory_limit`` (bytes); left at None it uses the module-wide limit of
:func:`set_memory_limit` / :func:`temporary_memory_limit` (default 2 GiB).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from .._memory import limit_of as _limit
from ..errors import ParameterError, ParameterTypeError

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["TimeFrequency", "spwvd", "stransform", "istransform"]


@dataclass(frozen=True, eq=False)
class TimeFrequency:
    """A time-frequency representation: ``values[i, j]`` at frequency ``f[i]`` (Hz) and time
    ``t[j]`` (s). Real for the SPWVD, complex for the S-transform (``magnitude`` is |values|).

    Attributes
    ----------
    t, f, values
    kind : str
        "spwvd", "stransform" or "cwt".
    fs : float
        Sampling frequency of the input (Hz).
    params : dict
        The windows and options used.
    """

    t: np.ndarray
    f: np.ndarray
    values: np.ndarray
    kind: str
    fs: float
    params: dict[str, Any] = field(default_factory=dict)

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.values)

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "f": self.f, "values": self.values, "kind": self.kind, "fs": self.fs, **self.params}

    def plot(self, ax: matplotlib.axes.Axes | None = None, *, vmin: float | None = None,
             vmax: float | None = None, cmap: str = "viridis") -> matplotlib.axes.Axes:
        """Image of the magnitude against time and frequency (pass ``vmin``/``vmax`` to share a
        colour scale between transforms)."""
        from ..plot import _axes

        ax = _axes(ax)
        m = self.magnitude
        mesh = ax.pcolormesh(self.t, self.f, m, shading="nearest", cmap=cmap, vmin=vmin, vmax=vmax)
        ax.figure.colorbar(mesh, ax=ax, label="|TFR|")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("frequency (Hz)")
        ax.set_title(self.kind)
        return ax


def _signal(x: object) -> np.ndarray:
    return v.signal("x", x, min_size=2)


def _threads(n_threads: object) -> int | None:
    return None if n_threads is None else v.integer("n_threads", n_threads, 1)


def _odd_window(name: str, window: object, default_length: int, n: int) -> np.ndarray:
    if window is None:
        length = default_length + 1 - default_length % 2
        return np.hamming(length)
    if isinstance(window, (int, np.integer)) and not isinstance(window, bool):
        length = int(window)
        if length < 1 or length % 2 == 0:
            raise ParameterError(f"{name} = {length} is out of range: an odd length >= 1")
        if length > 2 * n + 1:
            raise ParameterError(f"{name} = {length} is out of range: a window no longer than 2 len(x) + 1 = {2 * n + 1}")
        return np.hamming(length)
    w = v.finite_array(name, window)
    if w.ndim != 1 or w.size % 2 == 0:
        raise ParameterError(f"{name} has {w.size} values: an odd-length 1-D window")
    if w.size > 2 * n + 1:
        raise ParameterError(f"{name} has {w.size} values: a window no longer than 2 len(x) + 1 = {2 * n + 1}")
    return np.ascontiguousarray(w)


def _band(fs: float, fmin: object, fmax: object, top: float, step: float, name: str = "fmax") -> tuple[int, int]:
    fmin = v.real("fmin", fmin, f"0 <= fmin < fmax <= {top} Hz")
    fmax = top if fmax is None else v.real("fmax", fmax, f"0 < fmax <= {top} Hz")
    if not 0 <= fmin:
        raise ParameterError(f"fmin = {fmin} is out of range: fmin >= 0 Hz")
    if not 0 < fmax <= top * (1 + 1e-12):
        raise ParameterError(f"fmax = {fmax} is out of range: 0 < fmax <= fs/2 = {top} Hz")
    lo, hi = int(math.ceil(fmin / step - 1e-9)), int(math.floor(fmax / step + 1e-9))
    if hi < lo:
        raise ParameterError(f"the band fmin = {fmin} .. fmax = {fmax} Hz holds no frequency bin (bin width {step:g} Hz)")
    return lo, hi


def spwvd(
    x: np.ndarray,
    fs: float,
    *,
    time_window: int | np.ndarray | None = None,
    freq_window: int | np.ndarray | None = None,
    n_freqs: int | None = None,
    hop: int = 1,
    fmin: float = 0.0,
    fmax: float | None = None,
    memory_limit: float | None = None,
    n_threads: int | None = None,
    dtype: str = "float64",
) -> TimeFrequency:
    """Smoothed pseudo Wigner-Ville distribution of the analytic signal of ``x``.

    MATLAB Time-Frequency Toolbox ``tfrspwv`` semantics (docs/signal.md §7): the lag window h is
    normalised to 1 at its centre, the time window g is renormalised over the samples inside
    the record, and row k is f = k fs / (2 n_freqs). The Python ``tftb`` port differs (it is
    off by one lag; tests/test_timefrequency.py documents it).

    Parameters
    ----------
    x : array_like
        Real signal.
    fs : float
        Sampling frequency (Hz).
    time_window, freq_window : int or array, optional
        Odd length of a Hamming window, or the window itself (odd length). Defaults as
        ``tfrspwv``: Hamming of length odd(n_freqs / 10) and odd(n_freqs / 4). A time window
        longer than ~20 samples at 20 kHz suppresses the cross-terms between mesh harmonics.
    n_freqs : int, optional
        Frequency bins N_f (default len(x)); the rows span 0 .. fs/2.
    hop : int
        Keep every hop-th time sample.
    fmin, fmax : float
        Band returned (Hz); only those rows are stored.
    memory_limit : float, optional
        Bytes; a larger output raises :class:`~gearsim.errors.MemoryLimitError` before
        allocating. None (default): :func:`get_memory_limit` (2 GiB unless set).
    n_threads : int, optional
        Threads (default: ``RAYON_NUM_THREADS``, else every core). The GIL is released.
    dtype : {"float64", "float32"}
        Precision of the output and of the (n_freqs x columns) lag table with its FFTs,
        the transform's largest buffer (the lag products are smoothed in float64 either
        way). "float32" halves the memory and the limit check counts 4 + 8 bytes per output
        value and table entry; it agrees with float64 to ~1.5e-7 of the peak (measured).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = np.cos(2 * np.pi * 1500.0 * np.arange(256) / 20000.0)
    >>> w = gearsim.spwvd(x, 20000.0, n_freqs=128, time_window=15, freq_window=63)
    >>> w.values.shape, float(w.f[np.argmax(w.values[:, 128])])
    ((128, 256), 1484.375)
    >>> w32 = gearsim.spwvd(x, 20000.0, n_freqs=128, time_window=15, freq_window=63, dtype="float32")
    >>> w32.values.dtype, bool(np.abs(w32.values - w.values).max() < 1e-5 * np.abs(w.values).max())
    (dtype('float32'), True)
    """
    x = _signal(x)
    fs = v.positive("fs", fs, "Hz")
    nf = x.size if n_freqs is None else v.integer("n_freqs", n_freqs, 2)
    g = _odd_window("time_window", time_window, nf // 10, x.size)
    h = _odd_window("freq_window", freq_window, nf // 4, x.size)
    hop = v.integer("hop", hop, 1)
    limit = _limit(memory_limit)
    lo, hi = _band(fs, fmin, fmax, fs / 2, fs / (2 * nf))
    hi = min(hi, nf - 1)
    if hi < lo:
        raise ParameterError(f"fmin = {fmin} is out of range: below the last SPWVD row, {hi * fs / (2 * nf)} Hz")
    single = v.choice("dtype", dtype, ("float64", "float32")) == "float32"
    values, f, cols = _core.spwvd(x, fs, g, h, nf, hop, lo, hi, limit, _threads(n_threads), single)
    return TimeFrequency(t=cols / fs, f=f, values=values, kind="spwvd", fs=fs,
                         params={"time_window": g, "freq_window": h, "n_freqs": nf, "hop": hop, "dtype": dtype})


def stransform(
    x: np.ndarray,
    fs: float,
    *,
    fmin: float = 0.0,
    fmax: float | None = None,
    gamma: float = 1.0,
    hop: int = 1,
    memory_limit: float | None = None,
    n_threads: int | None = None,
    dtype: str = "float64",
) -> TimeFrequency:
    """S-transform (Stockwell, Mansinha & Lowe 1996) by the frequency-domain algorithm, in the
    PyPI ``stockwell`` v1.2 convention (docs/signal.md §9): analytic spectrum,
    Gaussian windows exp(-2 pi^2 m^2 gamma^2 / k^2), row k at f = k fs / N, row 0 the mean, and
    |S| = A on the row of a cosine of amplitude A; Stockwell's 1996 phase.

    Parameters
    ----------
    x : array_like
    fs : float
        Hz.
    fmin, fmax : float
        Band (Hz); rows outside it are not computed.
    gamma : float
        Window width: gamma periods within one standard deviation (larger: finer frequency
        resolution).
    hop : int
        Keep every hop-th time sample.
    memory_limit : float, optional
        Bytes (the full transform of 1 s at 20 kHz is 3.2 GB); None (default):
        :func:`get_memory_limit`.
    n_threads : int, optional
        Threads over the rows (default: ``RAYON_NUM_THREADS``, else every core).
    dtype : {"float64", "float32"}
        Precision of the stored output (complex128 or complex64; computed in float64 either
        way): float32 halves the memory and the limit check counts 8 bytes per value.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = 3.0 * np.cos(2 * np.pi * 10 * np.arange(128) / 128)
    >>> s = gearsim.stransform(x, 128.0)
    >>> round(float(np.abs(s.values[10]).min()), 9)
    3.0
    """
    x = _signal(x)
    fs = v.positive("fs", fs, "Hz")
    gamma = v.positive("gamma", gamma, "dimensionless")
    hop = v.integer("hop", hop, 1)
    limit = _limit(memory_limit)
    lo, hi = _band(fs, fmin, fmax, fs / 2, fs / x.size)
    hi = min(hi, x.size // 2)
    single = v.choice("dtype", dtype, ("float64", "float32")) == "float32"
    values = _core.stransform(x, lo, hi, gamma, hop, limit, _threads(n_threads), single)
    return TimeFrequency(t=np.arange(0, x.size, hop) / fs, f=np.arange(lo, hi + 1) * fs / x.size, values=values,
                         kind="stransform", fs=fs, params={"gamma": gamma, "hop": hop, "n": x.size})


def istransform(tfr: TimeFrequency) -> np.ndarray:
    """Inverse S-transform, exact for a full-band (0 .. fs/2), hop-1 transform.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = np.random.default_rng(0).normal(size=128)
    >>> bool(np.allclose(gearsim.istransform(gearsim.stransform(x, 1.0)), x, atol=1e-12))
    True
    """
    if not isinstance(tfr, TimeFrequency) or tfr.kind != "stransform":
        raise ParameterTypeError("istransform needs the TimeFrequency returned by gearsim.stransform")
    n = tfr.params["n"]
    if tfr.params["hop"] != 1 or tfr.values.shape[0] != n // 2 + 1:
        raise ParameterError("istransform needs the full band (fmin=0, fmax=fs/2) at hop=1")
    return _core.istransform(np.ascontiguousarray(tfr.values), n)
