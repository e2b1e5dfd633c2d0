"""Time-synchronous average and the regular, residual and difference signals of a record
(Lebold et al. 2000; MATLAB ``tsa``, ``tsaregular``, ``tsaresidual``, ``tsadifference``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError
from ._args import _frequencies, _one_revolution, _signal
from .order import order_track
from .spectral import Spectrum, spectrum

if TYPE_CHECKING:
    import matplotlib.figure

__all__ = ["TimeSynchronousAverage", "tsa", "Decomposition", "residual"]


@dataclass(frozen=True, eq=False)
class TimeSynchronousAverage:
    """One revolution averaged over ``revolutions`` complete revolutions.

    ``angle`` is the shaft angle of each point (rad); ``resampled`` says whether the record had
    to be interpolated (fs / rotation frequency not a whole number of samples)."""

    average: np.ndarray
    revolutions: int
    resampled: bool
    rotation_frequency: float

    @property
    def angle(self) -> np.ndarray:
        return 2 * np.pi * np.arange(self.average.size) / self.average.size

    @property
    def t(self) -> np.ndarray:
        """Time within the revolution (s)."""
        return self.angle / (2 * np.pi * self.rotation_frequency)


def tsa(x: np.ndarray, fs: float, rotation_frequency: float | None = None, *, tacho: np.ndarray | None = None,
        pulses_per_revolution: int = 1, samples_per_revolution: int | None = None,
        method: Literal["angle"] = "angle") -> TimeSynchronousAverage:
    """Time-synchronous average over the complete revolutions of a record, at constant speed
    (``rotation_frequency``) or at varying speed (``tacho``).

    At constant speed, when a revolution is not a whole number of samples, every revolution
    is resampled onto ceil(fs / rotation_frequency) points by cubic (Catmull-Rom)
    interpolation. With ``tacho``, the record is order-tracked (:func:`gearsim.order_track`:
    the spline angle through the pulses, windowed-sinc interpolation at constant angle steps
    from the first pulse), cut into its whole revolutions and averaged (``method="angle"``,
    docs/signal.md §19). MATLAB's ``tsa``, which resamples each cycle uniformly in time
    between its pulses (``method="cycle"``), assumes a constant speed within each cycle: its
    phase error at order h is 2 pi h alpha T_r^2 / 8 (alpha in rev/s^2, T_r the revolution
    period in s), 14 degrees at order 25 early in a 1200 -> 2400 rpm run-up over 4 s. It is
    not provided.

    Parameters
    ----------
    x : array_like
        Record (any unit), sample 0 at t = 0.
    fs : float
        Sampling frequency (Hz).
    rotation_frequency : float, optional
        Constant shaft frequency (Hz, below fs/4); None with ``tacho``.
    tacho : array_like, optional
        Tachometer pulse times (s, strictly increasing, at least 3), for a varying speed.
    pulses_per_revolution : int
        Pulses per revolution of ``tacho`` (>= 1).
    samples_per_revolution : int, optional
        Points per revolution with ``tacho``; default ceil(fs / f_r,min) (f_r,min the slowest
        shaft frequency, Hz).
    method : {"angle"}
        How the revolutions are resampled with ``tacho`` (order tracking).

    Returns
    -------
    TimeSynchronousAverage
        With ``tacho``, ``rotation_frequency`` is the mean shaft frequency over the
        revolutions averaged (Hz) and ``resampled`` is True.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = np.sin(2 * np.pi * 40.0 * np.arange(20000) / 20000.0) + np.random.default_rng(0).normal(size=20000)
    >>> a = gearsim.tsa(x, 20000.0, 40.0)
    >>> a.average.shape, a.revolutions
    ((500,), 40)

    From the pulses of a run-up, 20 -> 30 Hz:

    >>> t = np.arange(40000) / 20000.0
    >>> theta = 20 * t + 2.5 * t**2                                  # rev
    >>> pulses = 2 * np.arange(50) / (20 + np.sqrt(400 + 10 * np.arange(50)))  # theta = 0, 1, 2, ... rev
    >>> a = gearsim.tsa(np.cos(2 * np.pi * 25 * theta), 20000.0, tacho=pulses, samples_per_revolution=500)
    >>> a.revolutions, bool(np.max(np.abs(a.average - np.cos(25 * a.angle))) < 1e-4)
    (48, True)
    """
    v.choice("method", method, ("angle",))
    if tacho is not None:
        if rotation_frequency is not None:
            raise ParameterError(f"rotation_frequency = {rotation_frequency!r} is out of range: None when tacho is "
                                 "given (pass rotation_frequency for a constant speed or tacho, not both)")
        tracked = order_track(x, fs, tacho=tacho, pulses_per_revolution=pulses_per_revolution,
                              samples_per_revolution=samples_per_revolution)
        rows = tracked.whole_revolutions()
        if rows.shape[0] < 1:
            raise ParameterError(f"tacho spans {tracked.values.size / tracked.samples_per_revolution:.3g} "
                                 "revolutions inside the record: at least one whole revolution is needed")
        spr = tracked.samples_per_revolution
        start = -tracked.first % spr
        span = tracked.time[start + rows.size - 1] - tracked.time[start] + 1.0 / fs
        mean_rate = rows.shape[0] / span
        return TimeSynchronousAverage(np.ascontiguousarray(rows.mean(axis=0)), int(rows.shape[0]), True, float(mean_rate))
    if rotation_frequency is None:
        raise ParameterError("rotation_frequency = None is out of range: a shaft frequency (Hz) when tacho is None "
                             "(pass rotation_frequency for a constant speed or tacho pulse times)")
    if samples_per_revolution is not None:
        raise ParameterError(f"samples_per_revolution = {samples_per_revolution!r} is out of range: None at "
                             "constant speed (fs / rotation_frequency points per revolution); use it with tacho")
    x = _signal(x)
    fs, f = _frequencies(fs, rotation_frequency=rotation_frequency)
    if f["rotation_frequency"] >= fs / 4:
        raise ParameterError(f"rotation_frequency = {rotation_frequency} is out of range: below fs/4 = {fs / 4} Hz")
    _one_revolution(x, fs, f["rotation_frequency"])
    avg, m, resampled = _core.tsa(x, fs, f["rotation_frequency"])
    return TimeSynchronousAverage(avg, m, resampled, f["rotation_frequency"])


@dataclass(frozen=True, eq=False)
class Decomposition:
    """Regular, residual and difference signals of the whole revolutions of a record.

    regular
        Mean, the first ``shaft_harmonics`` shaft orders and the mesh harmonics.
    residual
        x - regular: the paper's residual (Fig. 12), where a cracked tooth's once-per-revolution
        shock stands out.
    difference
        residual minus the first ``sidebands`` shaft-order sidebands of every mesh harmonic: the
        input of FM4, M6A and M8A.
    """

    regular: np.ndarray
    residual: np.ndarray
    difference: np.ndarray
    revolutions: int
    fs: float

    @property
    def t(self) -> np.ndarray:
        """Sample times from the start of the record (s)."""
        return np.arange(self.residual.size) / self.fs

    def spectrum(self, signal: str = "residual", *, window: str = "hann") -> Spectrum:
        """The amplitude spectrum (:func:`gearsim.spectrum`) of ``signal``: "regular",
        "residual" or "difference" (in the record's unit).

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> t = np.arange(2000) / 20000.0
        >>> x = np.sin(2 * np.pi * 1000 * t) + 0.01 * np.sin(2 * np.pi * 3520 * t)
        >>> s = gearsim.residual(x, 20000.0, 1000.0, 40.0).spectrum(window="rectangular")
        >>> round(s.at(3520.0), 6), round(s.at(1000.0), 6)
        (0.01, 0.0)
        """
        v.choice("signal", signal, ("regular", "residual", "difference"))
        return spectrum(getattr(self, signal), self.fs, window=window)

    def to_dict(self) -> dict[str, Any]:
        return {"regular": self.regular, "residual": self.residual, "difference": self.difference,
                "revolutions": self.revolutions, "fs": self.fs}

    def plot(self, **kwargs: Any) -> matplotlib.figure.Figure:
        """The residual in time and frequency; see :func:`gearsim.plot.plot_residual`."""
        from ..plot import plot_residual

        return plot_residual(self, **kwargs)


def residual(
    x: np.ndarray,
    fs: float,
    mesh_frequency: float,
    rotation_frequency: float,
    *,
    harmonics: int | None = None,
    shaft_harmonics: int = 3,
    sidebands: int = 1,
) -> Decomposition:
    """Split a record into regular, residual and difference signals (Lebold et al. 2000).

    Works on the complete revolutions at the start of ``x`` (fs / rotation_frequency must be a
    whole number of samples: 500 for gearsim's pinion at 40 Hz and 20 kHz), so every removed
    line sits exactly on an FFT bin.

    Parameters
    ----------
    x : array_like
        Signal.
    fs, mesh_frequency, rotation_frequency : float
        Hz; the mesh frequency must be a whole multiple of the rotation frequency (the tooth
        count of the gear under test).
    harmonics : int, optional
        Mesh harmonics removed; default every one below fs/2.
    shaft_harmonics : int
        Shaft orders removed with the regular signal (default 3).
    sidebands : int
        Sideband orders on each side of each mesh harmonic removed from the difference signal.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> t = np.arange(2000) / 20000.0
    >>> x = np.sin(2 * np.pi * 1000 * t) + 0.1 * np.sin(2 * np.pi * 1040 * t) + 0.01 * np.sin(2 * np.pi * 3520 * t)
    >>> d = gearsim.residual(x, 20000.0, 1000.0, 40.0)
    >>> round(float(np.abs(d.difference).max()), 4)  # only the 3520 Hz line is left
    0.01
    """
    x = _signal(x)
    fs, f = _frequencies(fs, mesh_frequency=mesh_frequency, rotation_frequency=rotation_frequency)
    _one_revolution(x, fs, f["rotation_frequency"])
    h = 0 if harmonics is None else v.integer("harmonics", harmonics, 1)
    out = _core.decompose(x, fs, f["mesh_frequency"], f["rotation_frequency"], h,
                          v.integer("shaft_harmonics", shaft_harmonics, 0), v.integer("sidebands", sidebands, 0))
    return Decomposition(fs=fs, **out)
