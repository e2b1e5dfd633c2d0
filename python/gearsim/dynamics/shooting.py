"""Periodic steady states of the 8-DOF model by shooting, and their Floquet multipliers
(docs/dynamics.md §21): Newton on the period map of the 14 relative coordinates, the monodromy
matrix by central differences of that map, all perturbed runs in one parallel batch."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError, SolverError
from .batch import simulate_many
from .response import _STATES, Response
from .modal import lever_radii, modes
from .section import section_period
from .simulation import simulate
from .system import System

__all__ = ["PeriodicOrbit", "periodic_orbit"]


@dataclass(frozen=True, eq=False)
class PeriodicOrbit:
    """A periodic steady state of the model at constant speed.

    state
        The full state (16, SI units) at the start of the period, mesh phase 0, with no
        rigid-body part (its mass-weighted rigid angle and rate are 0).
    period, mesh_periods
        The orbit's period (s) and in mesh periods.
    floquet_multipliers
        The 14 eigenvalues of the monodromy matrix of the relative coordinates (the rigid
        rotation's double multiplier 1 removed), largest modulus first.
    stable
        Every multiplier inside the unit circle (|mu| < 1 - 1e-6).
    instability
        None when stable, else how the largest multiplier leaves the circle: "fold" (real,
        > 1), "period_doubling" (real, < -1) or "neimark_sacker" (a complex pair).
    monodromy
        The 14 x 14 matrix, in the scaled relative coordinates (um, um per mesh period).
    response
        The orbit over one period (every signal, 64 samples a mesh period).
    iterations, residual
        Newton steps taken, and the final residual (scaled max-norm, um).
    """

    state: np.ndarray
    period: float
    mesh_periods: int
    floquet_multipliers: np.ndarray
    stable: bool
    instability: str | None
    monodromy: np.ndarray
    response: Response
    iterations: int
    residual: float

    def __repr__(self) -> str:
        mu = self.floquet_multipliers[0]
        return (f"PeriodicOrbit(period {self.mesh_periods} mesh period(s), {'stable' if self.stable else self.instability}, "
                f"largest |mu| {abs(mu):.4f}, {self.iterations} Newton steps, residual {self.residual:.1e} um)")

    def to_dict(self) -> dict[str, Any]:
        return {"state": self.state, "period": self.period, "mesh_periods": self.mesh_periods,
                "floquet_multipliers": self.floquet_multipliers, "stable": self.stable,
                "instability": self.instability, "monodromy": self.monodromy, "iterations": self.iterations,
                "residual": self.residual}

    def plot(self, signal: str = "dte", ax: Any = None) -> Any:
        """``signal`` over the period (see :meth:`gearsim.Response.plot`)."""
        return self.response.plot(signal, ax=ax)


class _Coordinates:
    """The map between the full state z (16) and the scaled relative state w (14): the motor
    and load twists, the mesh's angle difference along the line r_p phi_p - r_g phi_g, the four
    positions, their rates; the rigid angle and rate (mass-weighted) set to 0."""

    def __init__(self, system: System, fm: float) -> None:
        rp, rg = lever_radii(system)
        inertia = np.array([system.motor_inertia, system.pinion_inertia, system.wheel_inertia, system.load_inertia])
        rigid = np.array([1.0, 1.0, rp / rg, rp / rg])
        rows = np.array([[1.0, -1.0, 0.0, 0.0], [0.0, rp, -rg, 0.0], [0.0, 0.0, 1.0, -1.0], rigid * inertia])
        angles = np.zeros((8, 8))
        angles[:4, :4] = rows
        angles[4:, 4:] = np.eye(4)
        self.to_relative = angles  # q -> (relative coordinates, rigid coordinate)
        self.to_full = np.linalg.inv(angles)
        # um for lengths (the twists as arcs at the pinion's lever), um per mesh period for rates
        length = np.array([1.0 / rp, 1.0, 1.0 / rp, 1.0, 1.0, 1.0, 1.0]) * 1e-6
        self.scale = np.concatenate([length, length * fm])

    def reduce(self, z: np.ndarray) -> np.ndarray:
        q, dq = self.to_relative @ z[:8], self.to_relative @ z[8:]
        w = np.concatenate([np.delete(q, 3), np.delete(dq, 3)])
        return w / self.scale

    def embed(self, w: np.ndarray) -> np.ndarray:
        w = w * self.scale
        q = np.insert(w[:7], 3, 0.0)
        dq = np.insert(w[7:], 3, 0.0)
        return np.concatenate([self.to_full @ q, self.to_full @ dq])


def _run_cases(system: System, states: list[np.ndarray], duration: float, fs: float, rtol: float, kwargs: dict[str, Any]
               ) -> list[np.ndarray]:
    cases = [{"system": system, "duration": duration, "fs": fs, "initial_state": z, "rtol": rtol,
              "outputs": _STATES, **kwargs} for z in states]
    return [r.states[-1] for r in simulate_many(cases)]


def periodic_orbit(system: System, *, rpm: float | None = None, period: int | str = "mesh", initial: Any = None,
                   tol: float = 1e-8, rtol: float = 1e-10, max_iterations: int = 25, crack: Any = None,
                   faults: Any = ()) -> PeriodicOrbit:
    """The periodic steady state at constant speed, found by shooting, and its stability.

    Newton iterations on the period map w -> P phi_T(E w) - w of the 14 relative coordinates
    (docs/dynamics.md §21), with a backtracking line search; the Jacobian is the monodromy
    matrix minus the identity, by central differences (28 runs of one period, in parallel), so
    the same matrix gives the Floquet multipliers of the converged orbit.

    Parameters
    ----------
    system : System
    rpm : float, optional
        Pinion speed (rev/min); default the system's.
    period : "mesh", "revolution" or int
        The orbit's period: one mesh period, one pinion revolution (needed with a crack or
        a fault on the pinion), or that many mesh periods (2 for a period-doubled orbit).
    initial : array of 16, optional
        A start state (a settled state of :func:`gearsim.simulate`); default the state after
        settling from the static equilibrium for ten time constants of the slowest mode.
    tol : float
        Convergence: residual and step below ``tol`` (scaled max-norm: um, um per mesh period).
    rtol : float
        The integration's relative tolerance; two orders below ``tol`` in effect.
    max_iterations : int
        Newton steps before giving up with :class:`~gearsim.errors.SolverError`.
    crack, faults
        As for :func:`gearsim.simulate`.

    Examples
    --------
    >>> import gearsim
    >>> orbit = gearsim.periodic_orbit(gearsim.System.paper())
    >>> orbit.stable, orbit.iterations <= 3
    (True, True)
    >>> round(float(abs(orbit.floquet_multipliers[0])), 3)     # the slowest mode decays by this a period
    0.668
    """
    if not isinstance(system, System):
        raise ParameterTypeError(f"system must be a gearsim.System, got {type(system).__name__}")
    if rpm is not None:
        system = system.replace(pinion_rpm=v.positive("rpm", rpm, "rev/min"))
    n = section_period(period, system.pair.pinion.teeth)
    tolerance = v.positive("tol", tol, "um, scaled")
    steps = v.integer("max_iterations", max_iterations, 1)
    fm = system.pair.mesh_frequency(system.pinion_speed * 60.0 / (2 * math.pi))
    spm = 64
    fs = spm * fm
    duration = (n * spm + 1) / fs
    extra = {"crack": crack, "faults": tuple(faults)}
    coords = _Coordinates(system, fm)
    if initial is None:
        settle = math.ceil(modes(system).settling_time * fm / n) * n / fm
        start = simulate(system, duration=duration, fs=fs, transient=settle, rtol=rtol, outputs=_STATES, **extra)
        z0 = start.states[-1]
    else:
        z0 = v.finite_array("initial", initial)
        if z0.shape != (16,):
            raise ParameterError(f"initial has shape {z0.shape}: expected 16 values")
    w = coords.reduce(z0)
    h = np.maximum(np.abs(w), 1.0) * rtol ** (1.0 / 3.0)

    def residual_and_monodromy(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = [coords.embed(w)]
        for j in range(14):
            for sign in (1.0, -1.0):
                p = w.copy()
                p[j] += sign * h[j]
                states.append(coords.embed(p))
        ends = [coords.reduce(z) for z in _run_cases(system, states, duration, fs, rtol, extra)]
        m = np.column_stack([(ends[1 + 2 * j] - ends[2 + 2 * j]) / (2 * h[j]) for j in range(14)])
        return ends[0] - w, m

    r, mono = residual_and_monodromy(w)
    iterations = 0
    while True:
        norm = float(np.abs(r).max())
        if norm < tolerance:
            break
        if iterations >= steps:
            raise SolverError(f"periodic_orbit did not converge in {steps} Newton steps at {system.pinion_speed * 30 / math.pi:.6g} "
                              f"rpm: residual {norm:.3g} um (scaled max-norm) against tol = {tolerance}; try "
                              f"another initial state, period, or a looser tol", 0.0)
        step = np.linalg.solve(mono - np.eye(14), -r)
        alpha, base = 1.0, float(np.linalg.norm(r))
        while True:
            trial = w + alpha * step
            r_new, mono_new = residual_and_monodromy(trial)
            if float(np.linalg.norm(r_new)) <= (1 - 1e-4 * alpha) * base or alpha < 1.0 / 64:
                break
            alpha /= 2
        w, r, mono = trial, r_new, mono_new
        iterations += 1
        if float(np.abs(alpha * step).max()) < tolerance and float(np.abs(r).max()) < tolerance:
            break
    mu = np.linalg.eigvals(mono)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    stable = bool(np.abs(mu[0]) < 1 - 1e-6)
    instability = None
    if not stable:
        lead = mu[0]
        if abs(lead.imag) > 1e-9 * abs(lead):
            instability = "neimark_sacker"
        else:
            instability = "fold" if lead.real > 0 else "period_doubling"
    z = coords.embed(w)
    orbit = simulate(system, duration=n / fm, fs=fs, initial_state=z, rtol=rtol, **extra)
    return PeriodicOrbit(state=z, period=n / fm, mesh_periods=n, floquet_multipliers=mu, stable=stable,
                         instability=instability, monodromy=mono, response=orbit, iterations=iterations,
                         residual=float(np.abs(r).max()))
