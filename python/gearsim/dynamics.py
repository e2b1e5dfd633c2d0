"""Simulation of the 8-DOF gear-pair model and its result object."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from . import _core
from . import _validate as v
from .crack import Crack
from .errors import ParameterError, ParameterTypeError
from .system import System

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["simulate", "Response", "load", "COORDINATES", "SIGNALS"]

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
        from ._npz import save_npz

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
        from .plot import plot_response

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


def simulate(
    system: System,
    *,
    duration: float,
    fs: float = 20000.0,
    crack: Crack | None = None,
    friction: float | None = None,
    backlash: float | None = None,
    rtol: float = 1e-8,
    atol: float | np.ndarray | None = None,
    output: Literal["points", "measured"] = "points",
    transient: float = 0.0,
    method: Literal["auto", "dop853", "radau"] = "auto",
    max_steps: int = 100_000_000,
    initial_state: np.ndarray | None = None,
) -> Response:
    """Simulate the 8-DOF gear pair and sample it at t_k = k / fs.

    The model (dynamics spec): perturbation coordinates; mesh deflection
    u = R_bp theta_p - R_bg theta_g - y_p + y_g; mesh force N = K(t) f(u) + C(t) u' with the
    backlash dead zone f; per-pair sliding friction reversing at the pitch point. It starts
    from the frictionless static equilibrium at the mean mesh stiffness and is integrated by
    an adaptive DOP853 (order 8, 7th-order dense output) in Rust, segment by segment: every
    stiffness jump (pair entry and exit) and friction reversal is a hard breakpoint with the
    contact state locked inside the segment, and backlash separation and re-contact are
    located as events on the dense output. The GIL is released; Ctrl-C stops the run. On
    x86-64 CPUs with AVX2 the integrator runs a build that uses the wider registers; its
    results are bit for bit those of the baseline build (set ``GEARSIM_BASELINE_SIMD=1`` to
    force the baseline).

    Parameters
    ----------
    system : System
    duration : float
        Length of the returned record (s); ``round(duration * fs)`` samples.
    fs : float
        Sampling frequency (Hz), at least twice the mesh frequency.
    crack : Crack, optional
        A cracked tooth; the stiffness record then repeats once per revolution of that gear.
    friction, backlash : float, optional
        Override ``system.friction_coefficient`` and ``system.backlash`` (half gap, m).
    rtol : float
        Relative tolerance, in [1e-13, 1e-3].
    atol : float or array of 16, optional
        Absolute tolerance per state (SI units); default ``rtol * STATE_SCALE``.
    output : {"points", "measured"}
        ``"points"``: point samples of the continuous solution (what the reference tests
        compare). ``"measured"``: what an anti-aliased data-acquisition system records:
        integrated and sampled at 5 fs, low-pass filtered by a linear-phase FIR (Kaiser
        window, 251 taps, flat to 0.4 fs, -80 dB from 0.5 fs) and decimated by 5, so the
        ~13 kHz mesh mode and the mesh harmonics above fs/2 do not alias into the record.
        The filter needs 1.25 ms of solution before the first sample; a record that starts
        earlier holds the first sample's value there.
    transient : float
        Simulated time discarded before the record starts (s); the slowest transient is the
        ~440 Hz motor/load mode, so 0.05-0.15 s suits statistics.
    method : {"auto", "dop853", "radau"}
        The integrator: explicit DOP853 (order 8), or implicit Radau IIA (order 5) for stiff
        settings such as the coupling damping read as 5e5 N m s/rad. ``"auto"`` linearises the
        model at the start and picks Radau when its fastest decay rate exceeds 6 times its
        fastest oscillation (DOP853 would then be held back by stability, not accuracy).
        ``Response.method`` says which ran and ``Response.stiffness_ratio`` gives the ratio.
    max_steps : int
        Step budget; exceeding it raises :class:`~gearsim.errors.SolverError`.
    initial_state : array of 16, optional
        State at t = 0 (perturbation coordinates, SI units); default the frictionless static
        equilibrium at the mean mesh stiffness.

    Returns
    -------
    Response

    Examples
    --------
    >>> import gearsim, numpy as np
    >>> r = gearsim.simulate(gearsim.System.paper(), duration=0.01)
    >>> r.t.shape, r.states.shape, r.method
    ((200,), (200, 16), 'dop853')
    >>> bool(np.all(r.x_p == 0))  # no friction: no off-line-of-action motion
    True
    """
    job = _prepare(system, duration, fs, crack, friction, backlash, rtol, atol, output, transient, method, max_steps,
                   initial_state)
    return job.finish(_core.simulate(*job.arguments))


@dataclass(frozen=True, eq=False)
class _Job:
    """One validated simulation: the arguments of ``_core.simulate`` and what turns its
    output into a :class:`Response` (shared by :func:`simulate` and
    :func:`gearsim.simulate_many`, so both run exactly the same computation)."""

    arguments: tuple[Any, ...]
    system: System
    crack: Crack | None
    fs: float
    rtol: float
    atol: np.ndarray
    output: str
    first: int
    count: int

    def finish(self, out: dict[str, Any]) -> Response:
        if self.output == "measured":
            out = _decimate(out, self.first, self.count, self.fs, self.arguments[5])
        return Response(system=self.system, crack=self.crack, fs=self.fs, rtol=self.rtol, atol=self.atol, **out)


def _prepare(system, duration, fs=20000.0, crack=None, friction=None, backlash=None, rtol=1e-8, atol=None,
             output="points", transient=0.0, method="auto", max_steps=100_000_000, initial_state=None) -> _Job:
    """Validates :func:`simulate`'s arguments (same defaults) into a :class:`_Job`."""
    if not isinstance(system, System):
        raise ParameterTypeError(f"system must be a gearsim.System, got {type(system).__name__}")
    changes: dict[str, float] = {}
    if friction is not None:
        changes["friction_coefficient"] = friction
    if backlash is not None:
        changes["backlash"] = backlash
    if changes:
        system = system.replace(**changes)
    if crack is not None:
        if not isinstance(crack, Crack):
            raise ParameterTypeError(f"crack must be a gearsim.Crack or None, got {type(crack).__name__}")
        crack.check_tooth(system.pair)
        if system.tvms != "potential_energy":
            raise ParameterError(f"tvms = {system.tvms!r} has no crack model: use tvms='potential_energy'")
    duration = v.positive("duration", duration, "s")
    fs = v.positive("fs", fs, "Hz")
    f_mesh = system.mesh_frequency
    if fs < 2 * f_mesh:
        raise ParameterError(f"fs = {fs} is out of range: fs >= 2 x mesh frequency = {2 * f_mesh} Hz")
    transient = v.real("transient", transient, "a time >= 0 (s)")
    if transient < 0:
        raise ParameterError(f"transient = {transient} is out of range: a time >= 0 (s)")
    rtol = v.real("rtol", rtol, "1e-13 <= rtol <= 1e-3")
    if not 1e-13 <= rtol <= 1e-3:
        raise ParameterError(f"rtol = {rtol} is out of range: 1e-13 <= rtol <= 1e-3")
    v.choice("output", output, ("points", "measured"))
    v.choice("method", method, ("auto", "dop853", "radau"))
    steps = v.integer("max_steps", max_steps, 1)
    if atol is None:
        atol_arr = rtol * STATE_SCALE
    else:
        atol_arr = np.broadcast_to(np.asarray(atol, dtype=float), (16,)).copy() if np.ndim(atol) == 0 else np.asarray(atol, dtype=float)
        if atol_arr.shape != (16,) or not np.all(np.isfinite(atol_arr)) or np.any(atol_arr <= 0):
            raise ParameterError(f"atol = {atol!r} is out of range: a positive scalar or 16 positive values")
    count = int(round(duration * fs))
    if count < 1:
        raise ParameterError(f"duration = {duration} is out of range: at least one sample (>= {1 / fs} s)")
    first = int(math.ceil(transient * fs - 1e-9))
    z0 = None
    if initial_state is not None:
        z0 = v.finite_array("initial_state", initial_state)
        if z0.shape != (16,):
            raise ParameterError(f"initial_state has shape {z0.shape}: expected 16 values")
    if output == "points":
        args = (system.pair.pinion, system.pair.wheel, system, crack, fs, first, count, rtol, atol_arr, steps, z0, method)
    else:
        # Integrated at OVERSAMPLING * fs from far enough before the record for the filter.
        q = OVERSAMPLING
        half = (len(antialias_filter(q)) - 1) // 2
        start = max(q * first - half, 0)
        n_hi = q * (first + count - 1) + half + 1 - start
        args = (system.pair.pinion, system.pair.wheel, system, crack, q * fs, start, n_hi, rtol, atol_arr, steps, z0, method)
    return _Job(args, system, crack, fs, rtol, atol_arr, output, first, count)


#: Oversampling of ``output="measured"``.
OVERSAMPLING = 5
_FILTERED = ("states", "accelerations", "mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection")


def antialias_filter(oversampling: int = OVERSAMPLING, taps: int = 251) -> np.ndarray:
    """Linear-phase low-pass FIR for decimation by ``oversampling``: a Kaiser-windowed sinc
    (beta 7.86 for 80 dB) with its cut-off at 0.45 of the output rate, unit gain at 0 Hz."""
    n = np.arange(taps) - (taps - 1) / 2
    cutoff = 0.45 / oversampling  # cycles per input sample
    h = 2 * cutoff * np.sinc(2 * cutoff * n) * np.kaiser(taps, 7.86)
    return h / h.sum()


def _decimate(out: dict[str, Any], first: int, count: int, fs: float, start: int) -> dict[str, Any]:
    """Low-pass filters the record integrated at OVERSAMPLING * fs from sample ``start`` and
    keeps every OVERSAMPLING-th sample: the ``count`` samples from ``first`` at ``fs``."""
    q = OVERSAMPLING
    taps = antialias_filter(q)
    half = (len(taps) - 1) // 2
    lo = q * first - half
    result = dict(out)
    for name in _FILTERED:
        x = np.asarray(out[name])
        if start > lo:  # not enough solution before the record: hold the first value
            x = np.concatenate([np.repeat(x[:1], start - lo, axis=0), x])
        y = np.apply_along_axis(lambda c: np.convolve(c, taps, mode="valid"), 0, x)
        result[name] = np.ascontiguousarray(y[::q])
    result["t"] = (first + np.arange(count)) / fs
    return result
