"""Computed order tracking at varying speed and the order spectrum (Fyfe & Munck 1997; Rust
kernel in ``src/signal/order.rs``, docs/signal.md §19)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import _core
from .. import _validate as v
from .._memory import limit_of
from ..errors import ParameterError, ParameterTypeError
from ._args import _frequencies, _signal

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["OrderTracked", "OrderSpectrum", "order_track", "order_spectrum"]


def _xarray() -> Any:
    try:
        import xarray as xr
    except ImportError:
        raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
    return xr


@dataclass(frozen=True, eq=False)
class OrderTracked:
    """A record resampled at constant shaft-angle steps.

    Attributes
    ----------
    values : ndarray
        The signal at each angle step (the record's unit).
    time : ndarray
        Time of each step in the record (s, from sample 0).
    samples_per_revolution : int
        Angle steps per shaft revolution; the step is 2 pi / samples_per_revolution rad.
    first : int
        Index of the first step: ``values[0]`` is at angle 2 pi first / samples_per_revolution
        (steps whose interpolation kernel would reach outside the record are dropped).
    fs : float
        Sampling frequency of the record (Hz).
    min_cutoff : float
        The lowest anti-alias cut-off used (Hz).
    """

    values: np.ndarray
    time: np.ndarray
    samples_per_revolution: int
    first: int
    fs: float
    min_cutoff: float

    @property
    def angle(self) -> np.ndarray:
        """Shaft angle of each step (rad), from angle 0 (sample 0 for ``speed=``, the first
        pulse for ``tacho=``)."""
        out: np.ndarray = 2 * np.pi * (self.first + np.arange(self.values.size)) / self.samples_per_revolution
        return out

    @property
    def revolutions(self) -> np.ndarray:
        """Shaft angle of each step in revolutions (``angle / 2 pi``)."""
        out: np.ndarray = (self.first + np.arange(self.values.size)) / self.samples_per_revolution
        return out

    def whole_revolutions(self) -> np.ndarray:
        """The complete revolutions, one per row (revolutions, samples_per_revolution): row r
        starts at the first whole revolution after the record's first step.

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> fs = 20000.0
        >>> tr = gearsim.order_track(np.zeros(20000), fs, speed=np.full(20000, 2400.0))
        >>> tr.whole_revolutions().shape
        (38, 500)
        """
        spr = self.samples_per_revolution
        start = -self.first % spr
        rows = (self.values.size - start) // spr
        out: np.ndarray = self.values[start:start + rows * spr].reshape(rows, spr)
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"angle": self.angle, "values": self.values, "time": self.time,
                "samples_per_revolution": self.samples_per_revolution, "first": self.first, "fs": self.fs,
                "min_cutoff": self.min_cutoff}

    def to_xarray(self) -> Any:
        """``values`` as an ``xarray.DataArray`` along ``angle`` (rad), with ``time`` (s) as a
        second coordinate and the settings in attrs."""
        xr = _xarray()
        da = xr.DataArray(self.values, coords={"angle": self.angle, "time": ("angle", self.time)}, dims="angle",
                          name="values", attrs={"samples_per_revolution": self.samples_per_revolution,
                                                "first": self.first, "fs": self.fs, "min_cutoff": self.min_cutoff})
        da["angle"].attrs["units"] = "rad"
        da["time"].attrs["units"] = "s"
        return da

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """The values against the shaft angle in revolutions.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> tr = gearsim.order_track(np.zeros(4000), 20000.0, speed=np.full(4000, 2400.0))
        >>> tr.plot().get_xlabel()
        'shaft angle (rev)'
        """
        from ..plot import _axes

        ax = _axes(ax)
        ax.plot(self.revolutions, self.values, lw=0.8)
        ax.set_xlabel("shaft angle (rev)")
        ax.set_ylabel("signal")
        return ax


def _array(name: str, value: object) -> np.ndarray:
    if isinstance(value, (str, bytes)):
        raise ParameterTypeError(f"{name} must be an array of real numbers, got {type(value).__name__}")
    try:
        a = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ParameterTypeError(f"{name} must be an array of real numbers: {e}") from None
    if a.ndim != 1:
        raise ParameterError(f"{name} has shape {a.shape}: expected a 1-D array")
    return a


def order_track(x: np.ndarray, fs: float, *, speed: np.ndarray | None = None, tacho: np.ndarray | None = None,
                pulses_per_revolution: int = 1, samples_per_revolution: int | None = None) -> OrderTracked:
    """Computed order tracking: resample a record at constant shaft-angle steps (Fyfe & Munck
    1997; docs/signal.md §19).

    The shaft angle comes from ``speed`` (the trapezoid rule, exact for a linear ramp) or
    from ``tacho`` (a not-a-knot cubic spline through the pulse angles, exact for a constant
    acceleration). Each step is interpolated by a Kaiser-windowed sinc (half-width 32 samples,
    beta 10) whose cut-off min(0.45 fs, (samples_per_revolution / 2) f_r(t) - 0.0497 fs)
    follows the shaft frequency f_r(t) (Hz; 0.0497 fs is half the kernel's transition width,
    995 Hz at 20 kHz): the kernel is also the anti-alias filter of the angle domain, its stop
    band below the angle-domain Nyquist frequency at every speed.

    Parameters
    ----------
    x : array_like
        Record (any unit), sample 0 at t = 0.
    fs : float
        Sampling frequency (Hz).
    speed : array_like, optional
        Shaft speed at every sample of ``x`` (rev/min, as MATLAB's ``rpm``; > 0).
    tacho : array_like, optional
        Tachometer pulse times (s from sample 0, strictly increasing, at least 3; sub-sample
        precision matters: rounded pulse times cost about 2 % in a TSA). Angle 0 is the first
        pulse; nothing is returned before the first or after the last pulse.
    pulses_per_revolution : int
        Pulses per shaft revolution of ``tacho`` (>= 1).
    samples_per_revolution : int, optional
        Angle steps per revolution; default ceil(fs / f_r,min) (f_r,min the slowest shaft
        frequency, Hz), which keeps the whole band up to 0.45 fs at every speed. A smaller
        value low-passes the record at (spr/2) f_r(t) minus half the kernel's transition width
        (about 0.1 fs); it must exceed 0.1 fs / f_r,min.

    Returns
    -------
    OrderTracked
        ``.values``, ``.angle`` (rad), ``.time`` (s), ``.samples_per_revolution``.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> fs = 20000.0
    >>> t = np.arange(40000) / fs
    >>> theta = 20 * t + 2.5 * t**2                      # rev: a 20 -> 30 Hz run-up
    >>> x = np.cos(2 * np.pi * 25 * theta)               # order 25
    >>> tr = gearsim.order_track(x, fs, speed=60 * (20 + 5 * t))
    >>> tr.samples_per_revolution
    1000
    >>> bool(np.max(np.abs(tr.values - np.cos(25 * tr.angle))) < 1e-4)
    True
    """
    x = _signal(x)
    fs, _ = _frequencies(fs)
    s = None if speed is None else _array("speed", speed)
    p = None if tacho is None else _array("tacho", tacho)
    ppr = v.count("pulses_per_revolution", pulses_per_revolution)
    spr = None if samples_per_revolution is None else v.count("samples_per_revolution", samples_per_revolution)
    values, time, first, n, cutoff = _core.order_track(x, fs, s, p, ppr, spr, limit_of(None))
    return OrderTracked(values=values, time=time, samples_per_revolution=n, first=first, fs=fs, min_cutoff=cutoff)


@dataclass(frozen=True, eq=False)
class OrderSpectrum:
    """Single-sided amplitude spectrum against shaft order (cycles per revolution):
    ``amplitude[k]`` at ``order[k]`` = k / revolutions, amplitude-corrected (a line of
    amplitude A on an exact order reads A, in the record's unit)."""

    order: np.ndarray
    amplitude: np.ndarray
    revolutions: int
    samples_per_revolution: int
    window: str

    def at(self, order: float) -> float:
        """Amplitude of the line nearest to ``order`` (below the Nyquist order
        samples_per_revolution / 2)."""
        o = v.number("order", order)
        _core.check_order(o, self.samples_per_revolution)
        return float(self.amplitude[int(np.argmin(np.abs(self.order - o)))])

    def to_dict(self) -> dict[str, Any]:
        return {"order": self.order, "amplitude": self.amplitude, "revolutions": self.revolutions,
                "samples_per_revolution": self.samples_per_revolution, "window": self.window}

    def to_xarray(self) -> Any:
        """The amplitude as an ``xarray.DataArray`` along ``order``, the settings in attrs."""
        xr = _xarray()
        return xr.DataArray(self.amplitude, coords={"order": self.order}, dims="order", name="amplitude",
                            attrs={"revolutions": self.revolutions,
                                   "samples_per_revolution": self.samples_per_revolution, "window": self.window})

    def plot(self, ax: matplotlib.axes.Axes | None = None, max_order: float | None = None) -> matplotlib.axes.Axes:
        """Amplitude against order, up to ``max_order`` (default: all).

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> tr = gearsim.order_track(np.ones(4000), 20000.0, speed=np.full(4000, 2400.0))
        >>> gearsim.order_spectrum(tr).plot(max_order=100).get_xlabel()
        'order (cycles per revolution)'
        """
        from ..plot import _axes

        ax = _axes(ax)
        ax.plot(self.order, self.amplitude, lw=0.8)
        if max_order is not None:
            ax.set_xlim(0.0, v.number("max_order", max_order))
        ax.set_xlabel("order (cycles per revolution)")
        ax.set_ylabel("amplitude")
        return ax


def order_spectrum(tracked: OrderTracked, *,
                   window: Literal["hann", "hamming", "flattop", "rectangular"] = "hann") -> OrderSpectrum:
    """Order spectrum of the whole revolutions of an order-tracked record
    (:func:`gearsim.spectrum` in the angle domain; MATLAB ``orderspectrum`` uses a flat-top
    window and RMS amplitudes, this one peak amplitudes).

    Parameters
    ----------
    tracked : OrderTracked
        From :func:`order_track`.
    window : {"hann", "hamming", "flattop", "rectangular"}
        Periodic window over the revolutions, amplitude-corrected; "flattop" reads a line
        between two orders within 0.2 %.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> fs = 20000.0
    >>> t = np.arange(40000) / fs
    >>> x = 2.0 * np.cos(2 * np.pi * 25 * (20 * t + 2.5 * t**2))
    >>> s = gearsim.order_spectrum(gearsim.order_track(x, fs, speed=60 * (20 + 5 * t)))
    >>> round(s.at(25.0), 4), s.revolutions
    (2.0, 48)
    """
    if not isinstance(tracked, OrderTracked):
        raise ParameterTypeError(f"tracked must be an OrderTracked (from gearsim.order_track), got {type(tracked).__name__}")
    v.option("window", window)
    rows = tracked.whole_revolutions()
    if rows.shape[0] < 1:
        raise ParameterError(f"tracked holds {tracked.values.size} angle steps: at least one whole revolution "
                             f"({tracked.samples_per_revolution} steps) is needed")
    spr = tracked.samples_per_revolution
    f, a = _core.amplitude_spectrum(np.ascontiguousarray(rows.ravel()), float(spr), window, True)
    return OrderSpectrum(order=f, amplitude=a, revolutions=rows.shape[0], samples_per_revolution=spr, window=window)
