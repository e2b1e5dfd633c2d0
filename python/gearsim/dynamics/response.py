"""The result of a simulation: :class:`Response`, its signal names and units, and the
``.npz`` record it saves and :func:`load` reads back."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import FileFormatError, ParameterError, ParameterTypeError, SignalNotKeptError, ValidityWarning
from ..stiffness.crack import Crack
from ..stiffness.faults import BrokenTooth, ChippedTooth, Spall, fault_from_dict
from ..stiffness.mesh import MeshStiffness
from .intervals import FIELDS as _INTERVAL_FIELDS
from .intervals import ContactIntervals
from .speed import SpeedProfile
from .system import System

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Response", "load", "COORDINATES", "SIGNALS", "STATE_SCALE", "ARRAYS", "Outputs", "outputs_of"]

#: The eight coordinates, in the order of ``Response.states`` (then their rates).
COORDINATES = ("theta_m", "theta_p", "theta_g", "theta_l", "x_p", "y_p", "x_g", "y_g")
#: Every name :meth:`Response.signal` accepts: the coordinates, their ``_vel`` and ``_acc``,
#: and the mesh quantities.
SIGNALS = (COORDINATES + tuple(f"{c}_{k}" for c in COORDINATES for k in ("vel", "acc"))
           + ("mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection", "dte"))
#: The record's columns: the states (coordinates, then rates), the accelerations, the mesh
#: quantities; ``outputs=`` keeps a subset, in this order.
_STATES = COORDINATES + tuple(f"{c}_vel" for c in COORDINATES)
_ACCELERATIONS = tuple(f"{c}_acc" for c in COORDINATES)
_MESH = ("mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection")
_RECORD = _STATES + _ACCELERATIONS + _MESH
#: The record's arrays: a matrix of the states, one of the accelerations, one per mesh quantity.
ARRAYS = ("states", "accelerations") + _MESH


@dataclass(frozen=True)
class Outputs:
    """The signals a record keeps (``outputs=`` of :func:`gearsim.simulate`): their names in
    record order, and the columns of the kernel's record they are (read by attribute by the
    Rust core)."""

    names: tuple[str, ...]

    @property
    def states(self) -> tuple[int, ...]:
        return tuple(i for i, n in enumerate(_STATES) if n in self.names)

    @property
    def accelerations(self) -> tuple[int, ...]:
        return tuple(i for i, n in enumerate(_ACCELERATIONS) if n in self.names)

    @property
    def mesh(self) -> tuple[int, ...]:
        return tuple(i for i, n in enumerate(_MESH) if n in self.names)


def outputs_of(value: object) -> Outputs | None:
    """``outputs=`` as the signals to keep: None (every signal), one name or a sequence of
    names from :data:`SIGNALS` (``"dte"`` is ``"mesh_deflection"``). None when every signal
    is named, so that such a record is an ordinary one."""
    if value is None:
        return None
    names = (value,) if isinstance(value, str) else value
    if isinstance(names, (bytes, dict)) or not isinstance(names, (tuple, list)):
        raise ParameterTypeError(f"outputs must be None, a signal name or a sequence of them, got {type(value).__name__} {value!r}")
    if not names:
        raise ParameterError("outputs = () is out of range: at least one signal name (None keeps every signal)")
    kept = {"mesh_deflection" if n == "dte" else n for n in (v.choice("outputs", n, SIGNALS) for n in names)}
    ordered = tuple(n for n in _RECORD if n in kept)
    return None if ordered == _RECORD else Outputs(ordered)

#: Typical magnitudes of the 16 states; the default absolute tolerance is rtol times these
#: (rad, m, rad/s, m/s), which gives the reference set of docs/integrator.md §9 at rtol = 1e-10.
STATE_SCALE = np.array([1e-3] * 4 + [1e-5] * 4 + [1.0] * 4 + [1e-2] * 4)


@dataclass(frozen=True, eq=False)
class Response:
    """A simulated record, sampled at t_k = k / fs.

    Angles are perturbations: theta = Omega t + theta_*, each positive in its own direction of
    rotation; x is off the line of action (the friction direction), y along it. For every
    coordinate ``c`` in :data:`COORDINATES` there are ``c`` (rad or m), ``c_vel`` (rad/s or
    m/s) and ``c_acc`` (rad/s^2 or m/s^2). In a ``"points"`` record the accelerations are
    the right-hand side at the samples (not finite differences); a ``"measured"`` record
    forms every signal from averages over the 5 fs samples' intervals (``output`` of
    :func:`gearsim.simulate`).

    A record simulated with ``outputs=`` holds only the signals named there (``outputs``
    says which): reading another one, or the ``states`` or ``accelerations`` matrix when
    some of its columns were left out, raises :class:`~gearsim.errors.ParameterError`.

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
        Normal mesh force N = K f(u) + C u' (N; see :attr:`mesh_force`: it can be negative)
        and total friction force on the pinion along x (N).
    mesh_stiffness : ndarray
        The mesh stiffness at the samples (N/m); see :attr:`mesh_stiffness`.
    system, crack, fs, method, rtol, atol
        The inputs: ``system`` with the ``friction`` and ``backlash`` overrides applied and,
        for a run with a ``speed`` profile, the profile's speed at t = 0 as its
        ``pinion_speed`` (the run ignores the system's own; docs/dynamics.md §16).
    initial_state : ndarray, shape (16,)
        The state at t = 0: the static-equilibrium start (docs/dynamics.md §10), with a
        ``torque_fluctuation`` plus its rigid-body start (§17), or the ``initial_state`` given.
    load_torque, mean_mesh_stiffness, mesh_damping_coefficient : float
        Model inputs derived from ``system``: the load torque (N m), the healthy mean mesh
        stiffness K_mean (N/m) and c_m = 2 zeta sqrt(K_mean m_e) (N s/m).
    contact_lost, back_contact : bool
        Whether the teeth separated, and touched on the back flanks, at some instant: from the
        contact events, over the whole run (the transient included). With ``backlash = 0``
        on the aggregate path (ideal teeth, no spall: there is no gap, so no event), the mesh
        force K u + C u' stays linear through u = 0 and turns tensile for u < 0, where the
        back flanks carry; ``back_contact`` is then True when u < 0 at one of the kernel's
        samples (the record's, at 5 fs for ``output="measured"``), so a back contact
        between samples or in the transient is not seen. ``contact_lost`` stays False there.
    open_intervals : ContactIntervals
        Per-pair contact only (docs/real_gears.md §2.6): when each tooth pair (or strip of
        a spalled pair) stood open or on its back flank, within the record's span; empty
        on the aggregate path (ideal teeth), which reports only ``contact_lost``.
    stats : dict
        Solver work: right-hand-side evaluations, accepted and rejected steps, segments.
    outputs : tuple of str or None
        The signals kept (record order, ``dte`` as ``mesh_deflection``); None: every signal.
    output : {"points", "measured"}
        How the record was sampled (``output=`` of :func:`gearsim.simulate`).
    arrays : dict
        The record's arrays (:data:`ARRAYS`) as kept: a matrix holds the kept columns only.
    faults : tuple
        The spalls, chipped and broken teeth of the run (``faults=`` of
        :func:`gearsim.simulate`, the crack apart, in ``crack``).
    speed : SpeedProfile or None
        The nominal speed profile of the run (``speed=`` of :func:`gearsim.simulate`); None:
        constant ``system.pinion_speed``. :attr:`pinion_angle` and :meth:`tachometer` give
        the nominal rotation the perturbation angles are measured from.
    """

    t: np.ndarray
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
    outputs: tuple[str, ...] | None = None
    output: str = "points"
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    speed: SpeedProfile | None = None
    faults: tuple[Spall | ChippedTooth | BrokenTooth, ...] = ()
    open_intervals: ContactIntervals = field(default_factory=ContactIntervals.empty, repr=False)

    def _not_kept(self, name: str) -> SignalNotKeptError:
        kept = tuple(self.outputs or ())
        if name in ("states", "accelerations"):
            what = "every coordinate and rate" if name == "states" else "every acceleration"
            return SignalNotKeptError(f"{name} ({what}) was not kept whole: this record was simulated with "
                                      f"outputs={kept!r}; read its signals by name, or simulate with outputs=None")
        return SignalNotKeptError(f"{name} was not kept: this record was simulated with outputs={kept!r}; "
                                  f"simulate with outputs=None (every signal) or add {name!r}")

    def _array(self, name: str) -> np.ndarray:
        a = self.arrays.get(name)
        if a is None or (self.outputs is not None and name in ("states", "accelerations")
                         and a.shape[1] != (16 if name == "states" else 8)):
            raise self._not_kept(name)
        return a

    @property
    def states(self) -> np.ndarray:
        """The 8 coordinates then their rates, shape (n, 16)."""
        return self._array("states")

    @property
    def accelerations(self) -> np.ndarray:
        """Second derivatives of the 8 coordinates, shape (n, 8)."""
        return self._array("accelerations")

    @property
    def mesh_force(self) -> np.ndarray:
        """Normal mesh force N = K(t) f(u) + C(t) u' H (N), along +y on the pinion
        (docs/dynamics.md §4).

        Positive while the drive flanks carry the load, negative in back-flank contact
        (u < -b; with ``backlash=0`` any u < 0). It is the force of a spring and a dashpot in
        parallel, not clipped at 0: while the drive flanks open (u falls towards b), the
        damping part C u' is negative and can outweigh the elastic part K (u - b), which
        goes to 0, so the total force is tensile (negative) just before the teeth separate;
        the damping is switched off once they are apart (``contact_gated_damping``).
        """
        return self._array("mesh_force")

    @property
    def friction_force(self) -> np.ndarray:
        """Total friction force on the pinion along x (N)."""
        return self._array("friction_force")

    @property
    def mesh_stiffness(self) -> np.ndarray:
        """The mesh stiffness at the samples (N/m).

        With ideal teeth (no relief, manufacturing errors, imposed transmission error or
        spall: the aggregate model, docs/dynamics.md §8) it is K(t), the sum over the pairs
        in their contact windows, which :func:`gearsim.mesh_stiffness` gives at the same
        pinion angles; a crack, a chipped or a broken tooth scale it there. With per-pair
        contact (docs/real_gears.md §2) it is the stiffness of the pairs, or strips of a
        pitted pair, in contact at that instant: it drops below K(t) while a pair stands
        open, and is 0 while every pair is open, so a zero there is no sign of a fault by
        itself."""
        return self._array("mesh_stiffness")

    @property
    def mesh_deflection(self) -> np.ndarray:
        """The mesh deflection u = R_bp theta_p - R_bg theta_g - (y_p - y_g) (m)."""
        return self._array("mesh_deflection")

    def __getattr__(self, name: str) -> np.ndarray:
        # the coordinate names: a column of a matrix, found among the columns kept
        if name in _STATES:
            matrix, names = "states", _STATES
        elif name in _ACCELERATIONS:
            matrix, names = "accelerations", _ACCELERATIONS
        elif name in ARRAYS or name == "dte":  # a property whose array was not kept lands here
            raise self._not_kept(name)
        else:
            raise AttributeError(f"Response has no attribute {name!r}")
        kept = names if self.outputs is None else tuple(n for n in names if n in self.outputs)
        if name not in kept:
            raise self._not_kept(name)
        return self.arrays[matrix][:, kept.index(name)]

    @property
    def dte(self) -> np.ndarray:
        """Dynamic transmission error along the line of action (m): the mesh deflection
        u = R_bp theta_p - R_bg theta_g - (y_p - y_g), the quantity the dead zone acts on
        (about 2.5 um at 20 N m for the paper pair: T_m / (R_bp K_mean))."""
        if "mesh_deflection" not in self.arrays:
            raise self._not_kept("dte")
        return self.mesh_deflection

    @property
    def pinion_angle(self) -> np.ndarray:
        """Nominal pinion angle Theta(t_k) at the samples (rad): the integral of the speed
        profile from t = 0, Omega t at constant speed. The pinion's angle is this plus
        ``theta_p``."""
        return _core.speed_profile_at(self.speed, self.system.pinion_speed, np.asarray(self.t, dtype=float))[0]

    def tachometer(self, pulses_per_revolution: int = 1, shaft: str = "pinion") -> np.ndarray:
        """Times (s) of a tachometer's pulses within the record, ``t[0] <= t <= t[-1]``.

        Pulse j is at the exact root of Theta(t) = 2 pi j / ppr (``shaft="wheel"``:
        rho Theta(t) = 2 pi j / ppr, rho = Z1 / Z2), found by the closed-form inverse of the
        nominal angle (safeguarded Newton for a sinusoidal profile), not interpolated from
        samples; j = 0 is the pulse at t = 0. The nominal rotation is used, not the
        perturbed one (theta_p is ~1e-4 rad).

        Examples
        --------
        >>> import gearsim
        >>> r = gearsim.simulate(gearsim.System.paper(), duration=0.1)
        >>> r.tachometer(2)[:3]  # 2400 rev/min: a pulse every 12.5 ms
        array([0.    , 0.0125, 0.025 ])
        """
        ppr = v.integer("pulses_per_revolution", pulses_per_revolution, 1)
        v.choice("shaft", shaft, ("pinion", "wheel"))
        if len(self.t) == 0:
            return np.empty(0)
        pair = self.system.pair
        per_pulse = 2.0 * np.pi / ppr
        if shaft == "wheel":  # Theta = 2 pi j Z2 / (ppr Z1)
            per_pulse = per_pulse * pair.wheel.teeth / pair.pinion.teeth
        ends = _core.speed_profile_at(self.speed, self.system.pinion_speed, np.array([self.t[0], self.t[-1]], dtype=float))[0]
        # each target from its own j, never accumulated
        j = np.arange(math.ceil(ends[0] / per_pulse - 1e-12), math.floor(ends[1] / per_pulse + 1e-12) + 1)
        times = _core.speed_time_at(self.speed, self.system.pinion_speed, j * per_pulse)
        return times[(times >= self.t[0] - 1e-12 * max(abs(self.t[0]), 1e-300)) & (times <= self.t[-1] * (1 + 1e-15))]

    def signal(self, name: str) -> np.ndarray:
        """A named signal: a coordinate, ``*_vel``, ``*_acc``, or a mesh quantity."""
        return getattr(self, name)

    def to_dict(self) -> dict[str, Any]:
        """Arrays, inputs and solver statistics as plain objects (``crack`` as a dict,
        ``open_intervals`` as a dict of its arrays)."""
        out = {k: getattr(self, k) for k in (
            "t", "fs", "output", "method", "rtol", "atol", "initial_state", "load_torque",
            "mean_mesh_stiffness", "mesh_damping_coefficient", "stiffness_ratio", "contact_lost", "back_contact",
            "stats")}
        out.update(self.arrays)
        out["outputs"] = None if self.outputs is None else list(self.outputs)
        out["system"] = self.system.to_dict()
        out["crack"] = None if self.crack is None else self.crack.to_dict()
        out["speed"] = None if self.speed is None else self.speed.to_dict()
        out["faults"] = [f.to_dict() for f in self.faults]
        out["open_intervals"] = self.open_intervals.to_dict()
        return out

    def save(self, path: str | Path) -> Path:
        """Write an ``.npz`` with every array and every parameter; :func:`gearsim.load`
        reads it back, and ``gearsim.simulate(**load(path).rerun_arguments())`` re-runs it."""
        from .._npz import save_npz

        content = self.to_dict()
        run = self.rerun_arguments()
        content["duration"], content["transient"] = run["duration"], run["transient"]
        return save_npz(path, content, kind="response")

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
            outputs=self.outputs,
            output=self.output,
            speed=self.speed,
            faults=self.faults,
        )

    def plot(self, signal: str = "y_p_acc", ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """One signal against time; see :func:`gearsim.plot.plot_response`."""
        from ..plot import plot_response

        return plot_response(self, signal, ax=ax)



def load(path: str | Path) -> Response | MeshStiffness:
    """Read a file written by :meth:`Response.save` or ``gearsim simulate`` (returns a
    :class:`Response`), or by :meth:`gearsim.MeshStiffness.save` or ``gearsim stiffness``
    (returns a :class:`~gearsim.MeshStiffness`); the file's ``kind`` marker says which (files
    written before the marker existed are recognised by their content).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    gearsim.errors.FileFormatError
        The file is damaged or truncated, is not a gearsim ``.npz`` (a text file, an ``.npz``
        without gearsim's metadata), or was written by a newer gearsim.

    Examples
    --------
    >>> import tempfile, pathlib, gearsim
    >>> out = pathlib.Path(tempfile.mkdtemp())
    >>> k = gearsim.mesh_stiffness(gearsim.GearPair.paper(), points_per_mesh=50)
    >>> back = gearsim.load(k.save(out / "k.npz"))
    >>> type(back).__name__, bool((back.total == k.total).all())
    ('MeshStiffness', True)
    >>> r = gearsim.simulate(gearsim.System.paper(), duration=0.002)
    >>> type(gearsim.load(r.save(out / "run.npz"))).__name__
    'Response'
    """
    from .._npz import read_npz

    rec = read_npz(path)
    with warnings.catch_warnings():
        # the file's gears and system were warned about when they were built
        warnings.simplefilter("ignore", ValidityWarning)
        return _from_record(rec)


def _from_record(rec: Any) -> Response | MeshStiffness:
    kind = rec.kind
    if kind is None:  # written before the kind marker: tell the two layouts by their content
        kind = "response" if "system" in rec.meta else "mesh_stiffness" if "pair" in rec.meta else None
    if kind == "mesh_stiffness":
        return MeshStiffness._from_record(rec)
    if kind != "response":
        raise FileFormatError(f"{rec.path}: an .npz with JSON metadata but neither a simulated record nor a mesh "
                              f"stiffness (metadata keys {', '.join(sorted(rec.meta)[:6]) or 'none'}); expected a "
                              f"file written by Response.save or MeshStiffness.save")
    meta, arrays = rec.meta, rec.arrays
    try:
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
            t=arrays["t"],
            atol=arrays["atol"],
            initial_state=arrays["initial_state"],
            outputs=None if meta.get("outputs") is None else tuple(meta["outputs"]),  # absent before outputs=
            output=meta.get("output", "points"),  # absent from older files, which were point samples or unmarked
            arrays={k: arrays[k] for k in ARRAYS if k in arrays},
            speed=None if meta.get("speed") is None else SpeedProfile.from_dict(meta["speed"]),  # absent before speed=
            faults=tuple(fault_from_dict(f) for f in meta.get("faults", ())),  # absent before faults=
            open_intervals=_intervals_of(arrays),
        )
    except KeyError as e:
        raise rec.fail(f"it lacks the entry {e.args[0]!r}") from None
    except (TypeError, ValueError) as e:  # a parameter the current classes refuse
        raise rec.fail(f"its parameters do not build a Response ({e})") from None



def _intervals_of(arrays: dict[str, np.ndarray]) -> ContactIntervals:
    """The saved ``open_intervals``; none in files written before they were recorded."""
    if "open_intervals.t_open" not in arrays:
        return ContactIntervals.empty()
    return ContactIntervals.from_dict({k: arrays[f"open_intervals.{k}"] for k in _INTERVAL_FIELDS})
