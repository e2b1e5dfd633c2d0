"""Poincaré sections of a response once per mesh period (or per pinion revolution, or per N mesh
periods) and bifurcation diagrams of the section against a parameter (docs/dynamics.md §20)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _progress
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError
from .batch import simulate_many
from .response import _STATES, Response
from .modal import lever_radii
from .simulation import simulate
from .system import System

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["PoincareSection", "poincare", "Bifurcation", "bifurcation"]

_MODES = ("independent", "sweep")


def section_period(period: Any, teeth: int) -> int:
    """The section's period in mesh periods: "mesh" (1), "revolution" (Z1) or a count."""
    if period == "mesh":
        return 1
    if period == "revolution":
        return teeth
    if isinstance(period, str):
        raise ParameterError(f"period = {period!r} is out of range: \"mesh\", \"revolution\" or a number of mesh periods >= 1")
    return v.integer("period", period, 1)


def _dte_rate(r: Response) -> np.ndarray:
    rp, rg = lever_radii(r.system)
    rate: np.ndarray = rp * r.theta_p_vel - rg * r.theta_g_vel - r.y_p_vel + r.y_g_vel
    return rate


@dataclass(frozen=True, eq=False)
class PoincareSection:
    """The state once per ``period`` mesh periods: ``t`` (s), the dynamic transmission error
    ``dte`` (m) and its rate ``dte_rate`` (m/s) at t = k period T_m."""

    t: np.ndarray
    dte: np.ndarray
    dte_rate: np.ndarray
    period: int

    def detected_period(self, tolerance: float = 1e-9) -> int | None:
        """The smallest p <= 16 with |dte[k + p] - dte[k]| <= ``tolerance`` (m; default 1 nm,
        about 1e-3 of a mesh deflection) for every k: the motion repeats every p sections; or
        None (quasi-periodic, chaotic, or not settled)."""
        tol = v.real("tolerance", tolerance, "a tolerance > 0 (m)")
        if not tol > 0:
            raise ParameterError(f"tolerance = {tolerance} is out of range: a tolerance > 0 (m)")
        for p in range(1, min(16, self.dte.size - 1) + 1):
            if np.all(np.abs(self.dte[p:] - self.dte[:-p]) <= tol):
                return p
        return None

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "dte": self.dte, "dte_rate": self.dte_rate, "period": self.period}

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """The section points in the (DTE, DTE rate) plane (um, m/s).

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import gearsim
        >>> fs = 64 * gearsim.System.paper().pair.mesh_frequency(2400.0)
        >>> r = gearsim.simulate(gearsim.System.paper(), duration=0.05, fs=fs, transient=0.05)
        >>> gearsim.poincare(r).plot().get_xlabel()
        'DTE (um)'
        """
        from ..plot import _axes

        ax = _axes(ax)
        ax.plot(self.dte * 1e6, self.dte_rate, ".", ms=4)
        ax.set_xlabel("DTE (um)")
        ax.set_ylabel("DTE rate (m/s)")
        return ax


def poincare(response: Response, period: int | str = "mesh") -> PoincareSection:
    """The Poincaré section of a constant-speed response: its DTE and DTE rate at every
    multiple of ``period`` mesh periods from t = 0 (mesh phase 0, where a pair enters).

    The record's sampling rate must be a whole multiple of the section frequency (simulate
    with ``fs = N * pair.mesh_frequency(rpm)``), so the section takes exact samples.

    Parameters
    ----------
    response : Response
        From :func:`gearsim.simulate` at constant speed, with the states kept.
    period : "mesh", "revolution" or int
        One mesh period, one pinion revolution (Z1 mesh periods), or that many mesh periods.

    Examples
    --------
    >>> import gearsim
    >>> system = gearsim.System.paper()
    >>> fs = 64 * system.pair.mesh_frequency(2400.0)           # 64 samples a mesh period
    >>> r = gearsim.simulate(system, duration=0.05, fs=fs, transient=0.05)
    >>> p = gearsim.poincare(r)
    >>> p.dte.size, p.detected_period()                       # a period-1 orbit
    (50, 1)
    """
    if not isinstance(response, Response):
        raise ParameterTypeError(f"response must be a gearsim.Response, got {type(response).__name__}")
    if getattr(response, "speed", None) is not None:
        raise ParameterError("response is out of range: a constant-speed record (a speed profile has no fixed period)")
    n = section_period(period, response.system.pair.pinion.teeth)
    fm = response.system.pair.mesh_frequency(response.system.pinion_speed * 60.0 / (2 * math.pi))
    per = response.fs / (fm / n)
    step = round(per)
    if abs(per - step) > 1e-6 * per:
        raise ParameterError(f"response is out of range: fs = {response.fs} Hz is not a whole multiple of the section "
                             f"frequency {fm / n} Hz (simulate with fs = N x {fm / n} Hz)")
    first = math.ceil(response.t[0] * fm / n - 1e-9)
    k0 = round((first * n / fm - response.t[0]) * response.fs)
    idx = np.arange(k0, response.t.size, step)
    if idx.size == 0:
        raise ParameterError(f"response is out of range: its record ({response.t[0]:.6g} to {response.t[-1]:.6g} s) holds "
                             f"no whole section period of {n / fm:.6g} s (a longer duration)")
    u, du = response.mesh_deflection[idx], _dte_rate(response)[idx]
    return PoincareSection(response.t[idx], u, du, n)


@dataclass(frozen=True, eq=False)
class Bifurcation:
    """Section points against a parameter: ``points[i]`` are the DTE values (m) of the
    Poincaré section after settling at ``values[i]`` of ``parameter``."""

    parameter: str
    values: np.ndarray
    points: np.ndarray
    period: int

    def detected_periods(self, tolerance: float = 1e-9) -> list[int | None]:
        """The period of the motion at each value (see :meth:`PoincareSection.detected_period`)."""
        return [PoincareSection(np.zeros(p.size), p, np.zeros(p.size), self.period).detected_period(tolerance)
                for p in self.points]

    def to_dict(self) -> dict[str, Any]:
        return {"parameter": self.parameter, "values": self.values, "points": self.points, "period": self.period}

    def to_xarray(self) -> Any:
        """The points as an ``xarray.DataArray`` (value x section)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
        return xr.DataArray(self.points, dims=(self.parameter, "section"),
                            coords={self.parameter: self.values, "section": np.arange(self.points.shape[1])},
                            name="dte", attrs={"units": "m", "period_mesh_periods": self.period})

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """The bifurcation diagram: every section point (DTE, um) over its parameter value.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import gearsim
        >>> b = gearsim.bifurcation(gearsim.System.paper(), "motor_torque", [10.0, 20.0], record=8)
        >>> b.plot().get_xlabel()
        'motor_torque'
        """
        from ..plot import _axes

        ax = _axes(ax)
        x = np.repeat(self.values, self.points.shape[1])
        ax.plot(x, self.points.ravel() * 1e6, ",k" if self.points.size > 5000 else ".k", ms=2)
        ax.set_xlabel(self.parameter)
        ax.set_ylabel("DTE at the section (um)")
        return ax


_PARAMETERS = tuple(f.name for f in fields(System) if f.init) + ("pinion_rpm",)


def bifurcation(system: System, parameter: str, values: Any, *, period: int | str = "mesh", settle: int = 400,
                record: int = 64, samples_per_mesh: int = 32, mode: str = "independent", n_threads: int | None = None,
                progress: bool = True) -> Bifurcation:
    """Poincaré section points of the settled response at each value of one parameter.

    Parameters
    ----------
    system : System
    parameter : str
        A :class:`System` field (``"motor_torque"``, ``"mesh_damping_ratio"``, ``"backlash"``,
        ...) or ``"pinion_rpm"``.
    values : array_like
        Its values, in the field's SI unit (rev/min for ``pinion_rpm``).
    period : "mesh", "revolution" or int
        The section's period (see :func:`poincare`).
    settle, record : int
        Section periods discarded, then kept, at each value (>= 1).
    samples_per_mesh : int
        Samples per mesh period of the runs (>= 4).
    mode : {"independent", "sweep"}
        Every value from the static start, in parallel (:func:`gearsim.simulate_many`); or
        in order, each from the previous value's end state (the rates scaled by the speed
        ratio when the parameter is the speed), which follows one branch through hysteresis.
    n_threads : int, optional
        Threads for ``"independent"`` (default one per core).

    Examples
    --------
    >>> import gearsim
    >>> b = gearsim.bifurcation(gearsim.System.paper(), "motor_torque", [10.0, 20.0], record=8)
    >>> b.points.shape, b.detected_periods()
    ((2, 8), [1, 1])
    """
    if not isinstance(system, System):
        raise ParameterTypeError(f"system must be a gearsim.System, got {type(system).__name__}")
    v.choice("parameter", parameter, _PARAMETERS)
    v.choice("mode", mode, _MODES)
    vals = np.asarray(values, dtype=float) if not isinstance(values, (str, bytes)) else np.array([])
    if vals.ndim != 1 or vals.size < 1 or not np.all(np.isfinite(vals)):
        raise ParameterError(f"values = {values!r} is out of range: a 1-D array of at least one finite value")
    n = section_period(period, system.pair.pinion.teeth)
    n_settle, n_record = v.integer("settle", settle, 1), v.integer("record", record, 1)
    spm = v.integer("samples_per_mesh", samples_per_mesh, 4)
    systems = [system.replace(**{parameter: float(x)}) for x in vals]

    def case(s: System, state: np.ndarray | None) -> dict[str, Any]:
        fm = s.pair.mesh_frequency(s.pinion_speed * 60.0 / (2 * math.pi))
        fs = spm * fm
        return {"system": s, "fs": fs, "transient": n_settle * n / fm, "duration": (n_record * n * spm + 1) / fs,
                "initial_state": state, "outputs": _STATES + ("mesh_deflection",)}

    points = np.empty((vals.size, n_record))
    if mode == "independent":
        runs = simulate_many([case(s, None) for s in systems], n_threads=n_threads)
        for i, r in enumerate(runs):
            points[i] = poincare(r, n).dte[:n_record]
    else:
        bar = _progress.bar(progress, vals.size, desc="bifurcation", unit="value", delay=1.0)
        state, previous = None, systems[0].pinion_speed
        try:
            for i, s in enumerate(systems):
                if state is not None:
                    state = state.copy()
                    state[8:] *= s.pinion_speed / previous
                r = simulate(**case(s, state))
                points[i] = poincare(r, n).dte[:n_record]
                state, previous = r.states[-1], s.pinion_speed
                bar.update(1)
        finally:
            bar.close()
    return Bifurcation(parameter, vals, points, n)
