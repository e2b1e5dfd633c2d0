"""Time-frequency distributions for crack detection: the SPWVD (MATLAB ``tfrspwv``
semantics) and the S-transform (PyPI ``stockwell`` convention), each limited to a band and a
time decimation, with a memory check before anything is allocated.

Both work on the analytic signal of a real input (signal spec 2): a real input's mirror image
at fs/2 - f would otherwise overlay the mesh harmonics.

Every transform takes ``memory_limit`` (bytes); left at None it uses the module-wide limit of
:func:`set_memory_limit` / :func:`temporary_memory_limit` (default 2 GiB).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core
from . import _validate as v
from .errors import ParameterError, ParameterTypeError

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["TimeFrequency", "MaxComponent", "spwvd", "stransform", "istransform", "cwt", "max_component",
           "DEFAULT_MEMORY_LIMIT", "set_memory_limit", "get_memory_limit", "temporary_memory_limit"]

#: Largest output a transform allocates when neither the call nor :func:`set_memory_limit`
#: says otherwise (bytes).
DEFAULT_MEMORY_LIMIT = 2 * 1024**3

# Process-wide (shared by all threads), like numpy's print options.
_memory_limit: float = float(DEFAULT_MEMORY_LIMIT)


def _check_limit(limit: object, name: str = "memory_limit") -> float:
    return v.positive(name, limit, "bytes")


def set_memory_limit(limit: float | None) -> float:
    """Set the memory limit used by every transform called with ``memory_limit=None``.

    The setting is process-wide (all threads see it); :func:`temporary_memory_limit` sets it
    for a ``with`` block only.

    Parameters
    ----------
    limit : float or None
        Bytes, a finite number > 0; None restores :data:`DEFAULT_MEMORY_LIMIT` (2 GiB).

    Returns
    -------
    float
        The previous limit (bytes).

    Raises
    ------
    gearsim.errors.ParameterError
        ``limit`` is not finite or not > 0.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> from gearsim.timefrequency import set_memory_limit, get_memory_limit
    >>> previous = set_memory_limit(1e6)          # 1 MB for every transform from now on
    >>> try:
    ...     gearsim.stransform(np.zeros(2000), 20000.0)   # 1001 x 2000 complex128 = 32 MB
    ... except gearsim.errors.MemoryLimitError as e:
    ...     print(str(e)[:44])
    this S-transform would need 0.030 GiB (limit
    >>> set_memory_limit(previous) == 1e6, get_memory_limit() == 2 * 1024**3
    (True, True)
    """
    global _memory_limit
    new = float(DEFAULT_MEMORY_LIMIT) if limit is None else _check_limit(limit, "limit")
    previous, _memory_limit = _memory_limit, new
    return previous


def get_memory_limit() -> float:
    """The limit (bytes) that transforms called with ``memory_limit=None`` use.

    Examples
    --------
    >>> import gearsim.timefrequency as tf
    >>> tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT
    True
    """
    return _memory_limit


@contextlib.contextmanager
def temporary_memory_limit(limit: float | None) -> Iterator[float]:
    """Context manager: :func:`set_memory_limit` for the ``with`` block, then the previous
    limit again (also on an exception). Process-wide while it lasts, so threads that run
    transforms meanwhile see it too.

    Parameters
    ----------
    limit : float or None
        Bytes, a finite number > 0 (None: :data:`DEFAULT_MEMORY_LIMIT`).

    Yields
    ------
    float
        The limit in force inside the block (bytes).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> from gearsim.timefrequency import temporary_memory_limit, get_memory_limit
    >>> with temporary_memory_limit(1e6):     # 1 MB inside the block only
    ...     gearsim.stransform(np.zeros(2000), 20000.0)   # 32 MB
    Traceback (most recent call last):
    gearsim.errors.MemoryLimitError: this S-transform would need 0.030 GiB (limit 0.001 GiB): ...
    >>> get_memory_limit() / 1024**3
    2.0
    """
    previous = set_memory_limit(limit)
    try:
        yield _memory_limit
    finally:
        set_memory_limit(previous)


def _limit(memory_limit: object) -> float:
    """The limit of one call: its own, else the module-wide one."""
    return _memory_limit if memory_limit is None else _check_limit(memory_limit)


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
        from .plot import _axes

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

    MATLAB Time-Frequency Toolbox ``tfrspwv`` semantics (signal spec 3.2): the lag window h is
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
    PyPI ``stockwell`` v1.2 convention (signal spec 5.2, decision 12.1-2): analytic spectrum,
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


def cwt(
    x: np.ndarray,
    fs: float,
    freqs: np.ndarray,
    *,
    wavelet: str = "morlet",
    omega0: float | None = None,
    beta: float | None = None,
    gamma: float | None = None,
    normalization: str = "l1",
    hop: int = 1,
    memory_limit: float | None = None,
    n_threads: int | None = None,
    dtype: str = "float64",
) -> TimeFrequency:
    """Continuous wavelet transform with an analytic wavelet (Morlet or generalised Morse),
    computed by FFT.

    Row i uses the scale s = w_p / (2 pi freqs[i]) exactly, w_p being the wavelet's peak
    angular frequency (PyWavelets quantises the centre frequency to 1/16). The record is
    zero-padded to twice its length, so the ends see zeros (cone of influence ~ 3 s).

    Parameters
    ----------
    x : array_like
    fs : float
        Hz.
    freqs : array_like
        Row frequencies (Hz), in (0, fs/2].
    wavelet : {"morlet", "morse"}
        "morlet": psi^(s w) = 2 exp(-(s w - omega0)^2 / 2) for w > 0, w_p = omega0.
        "morse": the generalised Morse wavelet (Olhede & Walden 2002; Lilly & Olhede 2009),
        psi^(s w) = 2 (s w / w_p)^beta exp(-((s w)^gamma - w_p^gamma)) for w > 0, with its
        peak at w_p = (beta / gamma)^(1 / gamma).
    omega0 : float, optional
        Morlet only: centre angular frequency of the mother wavelet (>= 3; default 6).
    beta, gamma : float, optional
        Morse only (dimensionless, > 0): gamma sets the shape (3, the default, is the Airy
        wavelet, nearly symmetric in time and frequency) and beta the decay, with the
        time-bandwidth product sqrt(beta gamma) (beta = 20 by default, MATLAB cwt's
        TimeBandwidth 60). A larger beta narrows the band.
    normalization : {"l1", "l2"}
        "l1": the peak of psi^ is 2, so a cosine of amplitude A gives |W| = A on its row
        (MATLAB cwt, ssqueezepy), for either wavelet.
        "l2": |W| = A sqrt(s fs) / 2, the convention of ``pywt.cwt`` with the equivalent
        complex Morlet ``cmor2.0-<omega0 / 2 pi>`` at scale s fs (samples); the Morse
        wavelet is scaled the same way.
    hop, memory_limit, n_threads, dtype
        As for :func:`stransform`.

    Raises
    ------
    gearsim.errors.ParameterError
        A parameter out of range, or a parameter of the other wavelet (omega0 with
        "morse", beta or gamma with "morlet").

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = 2.0 * np.cos(2 * np.pi * 1000.0 * np.arange(4000) / 20000.0)
    >>> w = gearsim.cwt(x, 20000.0, [500.0, 1000.0, 2000.0])
    >>> round(float(np.abs(w.values[1, 2000])), 6)
    2.0
    >>> m = gearsim.cwt(x, 20000.0, [800.0, 1000.0, 1250.0], wavelet="morse", beta=20.0, gamma=3.0)
    >>> np.abs(m.values[:, 2000]).round(6).tolist()   # 2 exp(20/3 (ln q - q + 1)), q = (1000/f)^3
    [0.301752, 2.0, 0.59667]
    """
    x = _signal(x)
    fs = v.positive("fs", fs, "Hz")
    kind = v.choice("wavelet", wavelet, ("morlet", "morse"))
    v.choice("normalization", normalization, ("l1", "l2"))
    morse: tuple[float, float] | None = None
    if kind == "morlet":
        for name, value in (("beta", beta), ("gamma", gamma)):
            if value is not None:
                raise ParameterError(f"{name} = {value!r} is a Morse wavelet parameter: pass wavelet=\"morse\" (the Morlet wavelet takes omega0)")
        omega0 = 6.0 if omega0 is None else v.real("omega0", omega0, "omega0 >= 3")
        if omega0 < 3:
            raise ParameterError(f"omega0 = {omega0} is out of range: omega0 >= 3 (the wavelet stays analytic)")
        params: dict[str, Any] = {"wavelet": kind, "omega0": omega0}
    else:
        if omega0 is not None:
            raise ParameterError(f"omega0 = {omega0!r} is a Morlet wavelet parameter: the Morse wavelet takes beta and gamma")
        beta = 20.0 if beta is None else v.positive("beta", beta, "dimensionless")
        gamma = 3.0 if gamma is None else v.positive("gamma", gamma, "dimensionless")
        morse = (beta, gamma)
        omega0 = float((beta / gamma) ** (1.0 / gamma))   # only reported: the peak w_p
        params = {"wavelet": kind, "beta": beta, "gamma": gamma, "peak_omega": omega0}
    f = v.finite_array("freqs", freqs)
    f = np.atleast_1d(f)
    if f.ndim != 1 or f.size == 0:
        raise ParameterError(f"freqs has shape {f.shape}: expected a non-empty 1-D array of frequencies (Hz)")
    bad = (f <= 0) | (f > fs / 2)
    if bad.any():
        raise ParameterError(f"freqs = {f[bad][0]} is out of range: 0 < f <= fs/2 = {fs / 2} Hz")
    hop = v.integer("hop", hop, 1)
    limit = _limit(memory_limit)
    single = v.choice("dtype", dtype, ("float64", "float32")) == "float32"
    values = _core.cwt(x, fs, np.ascontiguousarray(f), omega0, normalization, hop, limit, _threads(n_threads), single, morse)
    return TimeFrequency(t=np.arange(0, x.size, hop) / fs, f=f.copy(), values=values, kind="cwt", fs=fs,
                         params={**params, "normalization": normalization, "hop": hop})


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
        from .plot import _axes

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
    sep = v.positive("min_separation", min_separation, "s")
    m = tfr.magnitude.max(axis=0)
    threshold = np.median(m) + 0.5 * (m.max() - np.median(m))
    candidates = [i for i in range(m.size) if m[i] >= threshold
                  and (i == 0 or m[i] >= m[i - 1]) and (i == m.size - 1 or m[i] >= m[i + 1])]
    peaks: list[int] = []
    for i in sorted(candidates, key=lambda i: -m[i]):
        if all(abs(tfr.t[i] - tfr.t[j]) >= sep for j in peaks):
            peaks.append(i)
    return MaxComponent(t=tfr.t, values=m, peaks=np.sort(tfr.t[peaks]), kind=tfr.kind)
