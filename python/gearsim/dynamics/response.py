"""The result of a simulation: :class:`Response`, its signal names and units, and the
``.npz`` record it saves and :func:`load` reads back."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..stiffness.crack import Crack
from .system import System

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Response", "load", "COORDINATES", "SIGNALS", "STATE_SCALE"]

#: The eight coordinates, in the order of ``Response.states`` (then their rates).
COORDINATES = ("theta_m", "theta_p", "theta_g", "theta_l", "x_p", "y_p", "x_g", "y_g")
#: Every name :meth:`Response.signal` accepts: the coordinates, their ``_vel`` and ``_acc``,
#: and the mesh quantities.
SIGNALS = (COORDINATES + tuple(f"{c}_{k}" for c in COORDINATES for k in ("vel", "acc"))
           + ("mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection", "dte"))
_UNITS = {"theta": "rad", "x": "m", "y": "m"}

#: Typical magnitudes of the 16 states; the default absolute tolerance is rtol times these
#: (rad, m, rad/s, m/s), which gives the dynamics spec's reference set at rtol = 1e-10.
STATE_SCALE = np.array([1e-3] * 4 + [1e-5] * 4 + [1.0] * 4 + [1e-2] * 4)


@dataclass(frozen=True, eq=False)
class Response:
    """A simulated record, sampled at t_k = k / fs.

    Angles are perturbations: theta = Omega t + theta_*, each positive in its own direction of
    rotation; x is off the line of action (the friction direction), y along it. For every
    coordinate ``c`` in :data:`COORDINATES` there are ``c`` (rad or m), ``c_vel`` (rad/s or
    m/s) and ``c_acc`` (rad/s^2 or m/s^2), the accelerations from the right-hand side at the
    samples (not finite differences).

    Attributes
    ----------
    t : ndarray
        Sample times (s), absolute (the transient is before ``t[0]``).
    states : ndarray, shape (n, 16)
        The 8 coordinates then their rates.
    accelerations : ndarray, shape (n, 8)
    dte, mesh_deflection : ndarray
        Dynamic transmission error along the line of action: the mesh deflection
        u = R_bp theta_p - R_bg theta_g - (y_p - y_g) (m).
    mesh_force, friction_force : ndarray
        Normal mesh force N and total friction force on the pinion along x (N).
    mesh_stiffness : ndarray
        K_t at the samples (N/m).
    system, crack, fs, method, rtol, atol
        The inputs (``system`` with the ``friction`` and ``backlash`` overrides applied).
    initial_state : ndarray, shape (16,)
        The static-equilibrium start at t = 0.
    load_torque, mean_mesh_stiffness, mesh_damping_coefficient : float
        Model inputs derived from ``system``: the load torque (N m), the healthy mean mesh
        stiffness K_mean (N/m) and c_m = 2 zeta sqrt(K_mean m_e) (N s/m).
    contact_lost, back_contact : bool
        Whether the teeth separated, and touched on the back flanks, at some instant.
    stats : dict
        Solver work: right-hand-side evaluations, accepted and rejected steps, segments.
    """

    t: np.ndarray
    states: np.ndarray
    accelerations: np.ndarray
    mesh_force: np.ndarray
    friction_force: np.ndarray
    mesh_stiffness: np.ndarray
    mesh_deflection: np.ndarray
    system: System = field(repr=False)
    crack: Crack | None
    fs: float
    method: str
    rtol: float
    atol: np.ndarray = field(repr=False)
    initial_state: np.ndarray = field(repr=False)
    load_torque: float
    mean_mesh_stiffness: float
    mesh_damping_coefficient: float
    stiffness_ratio: float
    contact_lost: bool
    back_contact: bool
    stats: dict[str, int] = field(repr=False)

    def __getattr__(self, name: str) -> np.ndarray:
        base, _, kind = name.rpartition("_")
        if kind in ("vel", "acc") and base in COORDINATES:
            i = COORDINATES.index(base)
            return self.states[:, 8 + i] if kind == "vel" else self.accelerations[:, i]
        if name in COORDINATES:
            return self.states[:, COORDINATES.index(name)]
        raise AttributeError(f"Response has no attribute {name!r}")

    @property
    def dte(self) -> np.ndarray:
        """Dynamic transmission error along the line of action (m): the mesh deflection
        u = R_bp theta_p - R_bg theta_g - (y_p - y_g), the quantity the dead zone acts on
        (about 2.5 um at 20 N m for the paper pair: T_m / (R_bp K_mean))."""
        return self.mesh_deflection

    def signal(self, name: str) -> np.ndarray:
        """A named signal: a coordinate, ``*_vel``, ``*_acc``, or a mesh quantity."""
        return getattr(self, name)

    def to_dict(self) -> dict[str, Any]:
        """Arrays, inputs and solver statistics as plain objects (``crack`` as a dict)."""
        out = {k: getattr(self, k) for k in (
            "t", "states", "accelerations", "mesh_force", "friction_force", "mesh_stiffness",
            "mesh_deflection", "fs", "method", "rtol", "atol", "initial_state", "load_torque",
            "mean_mesh_stiffness", "mesh_damping_coefficient", "stiffness_ratio", "contact_lost", "back_contact",
            "stats")}
        out["system"] = self.system.to_dict()
        out["crack"] = None if self.crack is None else _crack_dict(self.crack)
        return out

    def save(self, path: str | Path) -> Path:
        """Write an ``.npz`` with every array and every parameter; :func:`gearsim.load`
        reads it back, and ``gearsim.simulate(**load(path).rerun_arguments())`` re-runs it."""
        from .._npz import save_npz

        content = self.to_dict()
        content["duration"] = len(self.t) / self.fs
        content["transient"] = float(self.t[0]) if len(self.t) else 0.0
        return save_npz(path, content)

    def rerun_arguments(self) -> dict[str, Any]:
        """Keyword arguments of :func:`simulate` that reproduce this record."""
        return dict(
            system=self.system,
            duration=len(self.t) / self.fs,
            fs=self.fs,
            crack=self.crack,
            rtol=self.rtol,
            atol=self.atol,
            transient=float(self.t[0]) if len(self.t) else 0.0,
            initial_state=self.initial_state,
            method=self.method,
        )

    def plot(self, signal: str = "y_p_acc", ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """One signal against time; see :func:`gearsim.plot.plot_response`."""
        from ..plot import plot_response

        return plot_response(self, signal, ax=ax)


def _crack_dict(c: Crack) -> dict[str, Any]:
    return {"depth": c.depth, "angle": c.angle, "tooth": c.tooth, "gear": c.gear, "measured_from": c.measured_from}


def load(path: str | Path) -> Response:
    """Read a record written by :meth:`Response.save`."""
    import json

    with np.load(Path(path), allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        arrays = {k: z[k] for k in z.files if k != "meta"}
    crack = None if meta["crack"] is None else Crack(**meta["crack"])
    return Response(
        system=System.from_dict(meta["system"]),
        crack=crack,
        fs=meta["fs"],
        method=meta["method"],
        rtol=meta["rtol"],
        load_torque=meta["load_torque"],
        mean_mesh_stiffness=meta["mean_mesh_stiffness"],
        mesh_damping_coefficient=meta["mesh_damping_coefficient"],
        stiffness_ratio=meta["stiffness_ratio"],
        contact_lost=meta["contact_lost"],
        back_contact=meta["back_contact"],
        stats=meta["stats"],
        **arrays,
    )
