"""Shaft speed without a tachometer, from a known order of the record (Rust kernel in
``src/signal/speed.rs``, docs/signal.md §20)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from .._memory import limit_of
from ._args import _frequencies, _signal

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["SpeedEstimate", "estimate_speed"]


@dataclass(frozen=True, eq=False)
class SpeedEstimate:
    """The speed of a shaft at every sample of a record.

    Attributes
    ----------
    t : ndarray
        Sample times (s, from sample 0).
    rpm : ndarray
        Shaft speed (rev/min, as MATLAB ``rpmtrack``; rad/s = rpm pi / 30).
    valid : ndarray of bool
        False within half the low-pass filter's length of each end, where its start-up
        transient biases ``rpm``.
    ridge_time, ridge_rpm : ndarray
        The coarse STFT ridge the estimate started from: frame centres (s) and speeds (rpm).
    order : float
        The order followed (cycles per revolution of the shaft).
    band : (float, float)
        The band searched for the ridge (Hz).
    nperseg, taps : int
        STFT frame length and low-pass length (samples).
    fs : float
        Sampling frequency (Hz).
    """

    t: np.ndarray
    rpm: np.ndarray
    valid: np.ndarray
    ridge_time: np.ndarray
    ridge_rpm: np.ndarray
    order: float
    band: tuple[float, float]
    nperseg: int
    taps: int
    fs: float

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "rpm": self.rpm, "valid": self.valid, "ridge_time": self.ridge_time,
                "ridge_rpm": self.ridge_rpm, "order": self.order, "band": self.band, "nperseg": self.nperseg,
                "taps": self.taps, "fs": self.fs}

    def to_xarray(self) -> Any:
        """``rpm`` as an ``xarray.DataArray`` along ``t`` (s), ``valid`` as a coordinate."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
        da = xr.DataArray(self.rpm, coords={"t": self.t, "valid": ("t", self.valid)}, dims="t", name="rpm",
                          attrs={"units": "rpm", "order": self.order, "band": list(self.band),
                                 "nperseg": self.nperseg, "taps": self.taps, "fs": self.fs})
        da["t"].attrs["units"] = "s"
        return da

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """Speed against time: the estimate (dotted where not valid) and the coarse ridge.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> t = np.arange(40000) / 20000.0
        >>> e = gearsim.estimate_speed(np.cos(2 * np.pi * 1000 * t), 20000.0, order=25, initial_rpm=2400)
        >>> e.plot().get_ylabel()
        'speed (rpm)'
        """
        from ..plot import _axes

        ax = _axes(ax)
        ax.plot(self.t, np.where(self.valid, self.rpm, np.nan), lw=1.0, label="estimate")
        ax.plot(self.t, np.where(self.valid, np.nan, self.rpm), lw=1.0, ls=":", color="0.5")
        ax.plot(self.ridge_time, self.ridge_rpm, ".", ms=2, color="k", label="STFT ridge")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("speed (rpm)")
        ax.legend(loc="best")
        return ax


def _pair(name: str, value: object) -> tuple[float, float] | None:
    if value is None:
        return None
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)) or len(value) != 2:
        raise v.ParameterTypeError(f"{name} must be None or a pair (low, high), got {value!r}")
    return v.number(f"{name}[0]", value[0]), v.number(f"{name}[1]", value[1])


def estimate_speed(x: np.ndarray, fs: float, *, order: float, band: tuple[float, float] | None = None,
                   initial_rpm: float | None = None, rpm_range: tuple[float, float] | None = None) -> SpeedEstimate:
    """Shaft speed from a record without a tachometer, by following a known order (the mesh
    order, i.e. the shaft's number of teeth, say) (docs/signal.md §20).

    The order's ridge in an STFT (Hann, nperseg = 2^floor(log2(2 fs / f_r,min)), hop
    nperseg/4) is found by dynamic programming: the path that maximises the sum of log power
    minus the squared jumps in bins (MATLAB ``tfridge``'s penalty, weight 1). Two
    demodulation passes then refine it: the analytic signal times exp(-i phase of the
    current estimate), a zero-phase Kaiser low-pass (8 fs / f_lp taps, beta 8) at
    f_lp = 0.4 f_r,min, which rejects the +-1 shaft-order sidebands, and the instantaneous
    frequency of what is left added back.

    Parameters
    ----------
    x : array_like
        Record (any unit).
    fs : float
        Sampling frequency (Hz).
    order : float
        The order followed, in cycles per revolution of the shaft whose speed is returned
        (25 for the mesh of a 25-tooth pinion).
    band : (float, float), optional
        Band (Hz) where the order's line stays, inside (0, fs/2); default
        order x rpm_range / 60 widened by 10 %.
    initial_rpm : float, optional
        Speed at the start (rpm); the ridge starts near it. Without ``rpm_range`` the speed
        is searched within 0.5 to 1.5 times it.
    rpm_range : (float, float), optional
        (lowest, highest) speed (rpm). With none of band, initial_rpm and rpm_range the whole
        spectrum is searched, with 2048-sample frames.

    Returns
    -------
    SpeedEstimate
        ``.t`` (s), ``.rpm`` (rev/min), ``.valid``.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> fs = 20000.0
    >>> t = np.arange(80000) / fs
    >>> x = np.cos(2 * np.pi * 25 * (20 * t + 2.5 * t**2))       # order 25, 1200 -> 2400 rpm
    >>> e = gearsim.estimate_speed(x, fs, order=25, rpm_range=(1100, 2500))
    >>> true = 60 * (20 + 5 * t)
    >>> bool(np.max(np.abs(e.rpm[e.valid] / true[e.valid] - 1)) < 1e-3)
    True
    """
    x = _signal(x)
    fs, _ = _frequencies(fs)
    o = v.number("order", order)
    b = _pair("band", band)
    r0 = None if initial_rpm is None else v.number("initial_rpm", initial_rpm)
    rr = _pair("rpm_range", rpm_range)
    d = _core.estimate_speed(x, fs, o, b, r0, rr, limit_of(None))
    return SpeedEstimate(t=np.arange(x.size) / fs, rpm=d["rpm"], valid=d["valid"], ridge_time=d["ridge_time"],
                         ridge_rpm=d["ridge_rpm"], order=o, band=tuple(d["band"]), nperseg=d["nperseg"],
                         taps=d["taps"], fs=fs)
