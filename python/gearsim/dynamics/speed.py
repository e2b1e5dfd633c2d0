"""Nominal pinion speed against time: :class:`SpeedProfile` (docs/dynamics.md §16)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterTypeError

__all__ = ["SpeedProfile"]

_KINDS = ("constant", "ramp", "sinusoidal", "table")


@dataclass(frozen=True)
class SpeedProfile:
    """The nominal pinion speed Omega(t) of a run, for ``gearsim.simulate(..., speed=...)``.

    Build it with :meth:`constant`, :meth:`ramp`, :meth:`sinusoidal` or :meth:`table`
    (speeds in rev/min, times in s from the start of the run, frequency in Hz). The
    simulation integrates about the nominal angle Theta(t) = integral of Omega from 0 to t,
    known in closed form: the mesh position follows Theta(t), the nominal acceleration
    Omega'(t) enters the equations and the motor supplies the torque that accelerates the
    drive line (docs/dynamics.md §16). Internally the speed is in rad/s. The speed must stay
    above 0 everywhere.

    Attributes
    ----------
    kind : {"constant", "ramp", "sinusoidal", "table"}
    rpm : tuple of float
        The speeds (rev/min): (n,), (start, end), (mean, amplitude) or the table's values.
    times : tuple of float
        The times (s): (), (duration,), () or the table's times (from 0, increasing).
    frequency : float
        The sinusoid's frequency (Hz), 0 for the other kinds.

    Examples
    --------
    >>> import gearsim, numpy as np
    >>> ramp = gearsim.SpeedProfile.ramp(600, 2400, 1.0)
    >>> bool(np.isclose(ramp.angle(1.0), 50 * np.pi))  # 25 revolutions
    True
    >>> round(float(ramp.omega(0.5)) * 30 / np.pi, 9)  # rev/min half-way
    1500.0
    >>> gearsim.SpeedProfile.from_dict(ramp.to_dict()) == ramp
    True
    """

    kind: str
    rpm: tuple[float, ...]
    times: tuple[float, ...] = ()
    frequency: float = 0.0

    def __post_init__(self) -> None:
        v.choice("kind", self.kind, _KINDS)
        object.__setattr__(self, "rpm", _reals("rpm", self.rpm))
        object.__setattr__(self, "times", _reals("times", self.times))
        object.__setattr__(self, "frequency", v.number("frequency", self.frequency))
        _core.check_speed(self)  # the kernel owns the ranges and their messages

    @classmethod
    def constant(cls, rpm: float) -> SpeedProfile:
        """A constant speed (rev/min); with ``rpm`` equal to the system's pinion speed the
        run is bit for bit the one without a profile."""
        return cls("constant", (v.number("rpm", rpm),))

    @classmethod
    def ramp(cls, start_rpm: float, end_rpm: float, duration: float) -> SpeedProfile:
        """Linear from ``start_rpm`` to ``end_rpm`` (rev/min) over ``duration`` (s), then
        ``end_rpm`` held.

        The ramp starts at t = 0, the start of the run, not of the record: with
        ``simulate(..., transient=T)`` its first T seconds (and the start transient) are
        discarded, so the record begins above ``start_rpm`` and, unless ``duration`` covers
        ``T`` plus the record, ends at ``end_rpm`` held. This differs from a sweep case's
        ``speed_profile="ramp"``, which runs from ``start_rpm`` at the first sample of the
        record to ``end_rpm`` at its last, the same line extended back over the transient
        (:func:`gearsim.sweep`).

        Examples
        --------
        >>> import gearsim
        >>> ramp = gearsim.SpeedProfile.ramp(600, 2400, 1.0)
        >>> [round(float(ramp.omega(t)) * 30 / 3.141592653589793, 6) for t in (0.0, 0.5, 2.0)]  # rev/min
        [600.0, 1500.0, 2400.0]
        """
        return cls("ramp", (v.number("start_rpm", start_rpm), v.number("end_rpm", end_rpm)),
                   (v.number("duration", duration),))

    @classmethod
    def sinusoidal(cls, mean_rpm: float, amplitude_rpm: float, frequency: float) -> SpeedProfile:
        """Omega = mean + amplitude sin(2 pi frequency t) (rev/min, rev/min, Hz), with
        0 <= amplitude < mean."""
        return cls("sinusoidal", (v.number("mean_rpm", mean_rpm), v.number("amplitude_rpm", amplitude_rpm)),
                   (), v.number("frequency", frequency))

    @classmethod
    def table(cls, times: Any, rpm: Any) -> SpeedProfile:
        """Linear in speed between the points (``times`` in s from 0, strictly increasing;
        ``rpm`` in rev/min, all > 0), the last value held after the last time."""
        return cls("table", _reals("rpm", rpm), _reals("times", times))

    @property
    def initial_rpm(self) -> float:
        """The speed at t = 0 (rev/min): the first of :attr:`rpm` for every kind (the
        sinusoid starts at its mean), exactly as given."""
        return self.rpm[0]

    @property
    def max_rpm(self) -> float:
        """The highest speed of the profile (rev/min)."""
        if self.kind == "sinusoidal":
            return self.rpm[0] + self.rpm[1]
        return max(self.rpm)

    def angle(self, t: Any) -> Any:
        """The nominal pinion angle Theta(t) = integral of Omega from 0 to t (rad), closed
        form; ``t`` in s, a scalar or an array."""
        return self._at(t)[0]

    def omega(self, t: Any) -> Any:
        """The nominal speed Omega(t) (rad/s); ``t`` in s, a scalar or an array."""
        return self._at(t)[1]

    def time_at(self, angle: Any) -> Any:
        """The exact time (s) at which Theta reaches ``angle`` (rad): the inverse of
        :meth:`angle` (closed-form roots; safeguarded Newton to 1e-15 for the sinusoid)."""
        a = np.asarray(angle, dtype=float)
        out = _core.speed_time_at(self, 0.0, a.ravel()).reshape(a.shape)
        return float(out) if out.ndim == 0 else out

    def _at(self, t: Any) -> tuple[Any, Any]:
        x = np.asarray(t, dtype=float)
        theta, omega = _core.speed_profile_at(self, 0.0, x.ravel())
        if x.ndim == 0:
            return float(theta[0]), float(omega[0])
        return theta.reshape(x.shape), omega.reshape(x.shape)

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain objects (rev/min, s, Hz)."""
        return {"kind": self.kind, "rpm": list(self.rpm), "times": list(self.times), "frequency": self.frequency}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SpeedProfile:
        """Inverse of :meth:`to_dict`."""
        return cls(d["kind"], tuple(d["rpm"]), tuple(d.get("times", ())), d.get("frequency", 0.0))


def _reals(name: str, values: Any) -> tuple[float, ...]:
    """A sequence of real numbers as a tuple of floats (types only: the kernel checks ranges)."""
    if isinstance(values, (str, bytes, dict)) or np.ndim(values) != 1:
        raise ParameterTypeError(f"{name} must be a sequence of real numbers, got {type(values).__name__} {values!r}")
    return tuple(v.number(name, x) for x in (values.tolist() if isinstance(values, np.ndarray) else values))
