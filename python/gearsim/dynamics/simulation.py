"""Simulation of the 8-DOF gear-pair model and its result object."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from .. import _core, _memory
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError, ValidityWarning
from ..stiffness.crack import Crack
from ..stiffness.faults import BrokenTooth, ChippedTooth, Spall, split_faults
from ..stiffness.geometry import Gear
from .intervals import ContactIntervals
from .response import (
    _ACCELERATIONS,
    _MESH,
    _RECORD,
    _STATES,
    ARRAYS,
    STATE_SCALE,
    Outputs,
    Response,
    outputs_of,
)
from .speed import SpeedProfile
from .system import System

__all__ = ["simulate"]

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
    outputs: str | tuple[str, ...] | None = None,
    speed: SpeedProfile | None = None,
    faults: tuple[Crack | Spall | ChippedTooth | BrokenTooth, ...] | list[Any] = (),
) -> Response:
    """Simulate the 8-DOF gear pair and sample it at t_k = k / fs.

    The model (docs/dynamics.md): perturbation coordinates; mesh deflection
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
        compare). ``"measured"``: what an anti-aliased data-acquisition system records. The
        solution is sampled at 5 fs, each signal averaged about each of those samples with
        the triangle weight (1 - |s| / dt) / dt, |s| < dt = 1 / (5 fs), then low-pass
        filtered by a linear-phase FIR (Kaiser window, 251 taps, flat to 0.4 fs within
        1.1e-4, -79 dB from 0.5 fs) and decimated by 5. The average is the analog
        anti-alias filter: the accelerations and the mesh and friction forces jump where a
        tooth pair enters or leaves contact (or passes the pitch point), so their harmonics
        decay only as 1/n, and point samples at 5 fs would fold those above 2.5 fs into the
        band before the FIR could remove them (a 475 Hz mesh at 20 kHz showed lines of 5.5
        times its mesh line at mesh +- 25 Hz, where a pinion fault would show). The
        triangle's response sinc^2(pi f dt) has double zeros at the multiples of 5 fs, so a
        component folding onto a frequency f of the band keeps about (f dt)^2 of itself
        (2e-5 at that mesh line). An acceleration is exactly this average of itself, the
        second difference of its coordinate; the mesh force and the friction force are
        m_p z'' + c_b z' + k_b z of the averages of y_p and x_p (the pinion's equations of
        motion, which the record therefore meets exactly). The rates, from first
        differences of the coordinates, keep about f dt of their folds; the coordinates and
        the mesh deflection, with no integral in the record, keep them all (little, as they
        are smooth). The mesh stiffness, a model input rather than a measured signal, is
        K at the sample times, unfiltered (as with "points"). Every signal has the same response in the band: the FIR's times
        sinc^2(pi f dt), a droop of 3.3e-4 at 0.05 fs and 2.1 % at 0.4 fs (the rates and
        the others match it to 1e-3 and 3e-4 there). The filter needs 1.25 ms of solution
        before the first sample; a record that starts earlier holds the first average
        there. docs/integrator.md §8.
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
        State at t = 0 (perturbation coordinates, SI units), used as given; default the
        frictionless static equilibrium at the mean mesh stiffness, with a
        ``system.torque_fluctuation`` plus the rigid-body angle and rate that keep the drive
        line on the nominal rotation on average (docs/dynamics.md §17).
    outputs : str or tuple of str, optional
        The signals to keep, names from :data:`gearsim.dynamics.SIGNALS` (``"y_p_acc"``,
        ``"mesh_force"``, ...); default None, every signal. The kernel then stores only
        these (a long run of one signal takes about 1/14 of the memory of a full record, whose
        28 signals and time take 232 bytes a sample); the values are bit for bit those of
        a full run.
    speed : SpeedProfile, optional
        A varying nominal pinion speed (it replaces ``system.pinion_speed``): the model is
        integrated about the nominal angle Theta(t), the mesh position follows it, the
        nominal acceleration enters the equations and the motor supplies the torque that
        accelerates the drive line (docs/dynamics.md §16), a ``system.torque_fluctuation`` on
        top (§17). ``fs`` must then be at least twice
        the highest mesh frequency. None (default), or a constant profile at the system's
        speed, gives bit for bit the constant-speed record. The run does not use
        ``system.pinion_speed``: the model's constant speed (its period averages, its start
        state) is the profile's speed at t = 0, and the returned ``Response.system`` carries
        that speed (``pinion_rpm`` = ``speed.initial_rpm``), so that its ``mesh_frequency``
        and rotation frequencies are those at the start of the run. A profile whose
        steepest change of speed asks the wheel side for more torque than the motor gives,
        rho^2 (J_g + J_l) max|dOmega/dt| > ``motor_torque`` (rho = Z1 / Z2, the wheel and
        load inertias referred to the pinion), gets a
        :class:`~gearsim.errors.ValidityWarning`: the nominal mesh force
        (T_m + rho^2 (J_g + J_l) dOmega/dt) / R_bp then reverses while the speed falls and
        more than doubles while it rises (docs/dynamics.md §16).
    faults : sequence of Crack, Spall, ChippedTooth or BrokenTooth, default ()
        Faults on single teeth of either gear (docs/faults.md), combined with ``crack``
        (several faults on different teeth combine). A crack or a chip changes the mesh
        stiffness; a spall gives its pair a pit strip of its own and runs the per-pair
        contact; a broken tooth leaves the mesh without a carrying pair wherever that tooth
        alone should carry, and the run goes through the free flight and the impact that
        ends it (warned about: the impact is an upper bound). Each is checked on its gear
        (a tooth that exists, a size on the flank) before the run.

    Returns
    -------
    Response

    Raises
    ------
    gearsim.errors.MemoryLimitError
        The record (for ``output="measured"`` with its 5x oversampled solution and the
        filtering's working copies) would exceed the memory limit of
        :func:`gearsim.timefrequency.set_memory_limit` (default 2 GiB); checked before
        anything is allocated, as is a record larger than the memory available now (Linux's
        MemAvailable, or a container's limit). Shorten ``duration``, lower ``fs``, keep
        fewer signals with ``outputs=`` or raise the limit.

    Warns
    -----
    gearsim.errors.ValidityWarning
        A record that fits but needs more than half the memory limit (1 GiB at the default
        2 GiB: 300 s of every signal at 20 kHz takes 1.3 GiB), naming its size and how to
        make it smaller; the warnings of the system and the faults.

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
                   initial_state, outputs, speed, faults)
    return job.finish(_core.simulate(job), at_start_speed=True)


def _at_start_speed(system: System, speed: SpeedProfile | None) -> System:
    """``system`` at the profile's speed at t = 0, the speed the run used (itself without a
    profile, or when it has that speed already)."""
    if speed is None or system.pinion_speed == speed.initial_rpm * 2.0 * math.pi / 60.0:
        return system
    with warnings.catch_warnings():
        # the system was warned about when it was built; the profile's speeds are the run's
        warnings.simplefilter("ignore", ValidityWarning)
        return system.replace(pinion_rpm=speed.initial_rpm)


@dataclass(frozen=True)
class _Sampling:
    """The samples the kernel computes: t_k = k / fs for k in [first, first + count)."""

    fs: float
    first: int
    count: int


@dataclass(frozen=True, eq=False)
class _Job:
    """One validated simulation, handed to the Rust core as it is (read there by attribute,
    ``PyCase`` in src/python/dynamics.rs), and what turns the core's output into a
    :class:`Response`: shared by :func:`simulate` and :func:`gearsim.simulate_many`, so both
    run exactly the same computation.

    ``fs``, ``first`` and ``count`` describe the record returned and ``kept`` the signals it
    keeps (None: every one); ``sampling`` and ``outputs`` what the kernel integrates and
    records for it. For ``output="points"`` that is the record itself; for
    ``output="measured"`` it is ``decimation`` times the rate, from before the record's
    start for the filter, and the columns the interval averages are formed from (mostly
    states: see :func:`_recorded`)."""

    system: System
    crack: Crack | None
    fs: float
    first: int
    count: int
    rtol: float
    atol: np.ndarray
    max_steps: int
    initial_state: np.ndarray | None
    method: str
    output: str
    kept: Outputs | None
    outputs: Outputs | None
    memory_limit: float
    sampling: _Sampling
    decimation: int
    speed: SpeedProfile | None = None
    faults: tuple[Spall | ChippedTooth | BrokenTooth, ...] = ()

    @property
    def pinion(self) -> Gear:
        return self.system.pair.pinion

    @property
    def wheel(self) -> Gear:
        return self.system.pair.wheel

    def finish(self, out: dict[str, Any], at_start_speed: bool = False) -> Response:
        """The Response of the core's output ``out``; ``at_start_speed``: its ``system`` at
        the speed profile's starting speed (what :func:`simulate` returns), else the job's
        system as it is (a sweep's, whose features use the speed it was given)."""
        if self.output == "measured":
            out = _decimate(out, self)
        arrays = {k: out.pop(k) for k in ARRAYS if k in out}
        out["open_intervals"] = ContactIntervals.from_dict(out["open_intervals"])
        if self.output == "measured":
            # the kernel ran from before the record for the filter, and past its end
            out["open_intervals"] = out["open_intervals"].clipped(self.first / self.fs, (self.first + self.count) / self.fs)
        system = _at_start_speed(self.system, self.speed) if at_start_speed else self.system
        return Response(system=system, crack=self.crack, fs=self.fs, rtol=self.rtol, atol=self.atol,
                        outputs=None if self.kept is None else self.kept.names, output=self.output,
                        arrays=arrays, speed=self.speed, faults=self.faults, **out)


#: Sample counts are clamped here (about 6e13 s at 20 kHz): far above any memory limit, so
#: the core refuses such a run by its size, and small enough for its integer arithmetic.
_MAX_SAMPLES = 2**60


def _samples(x: float) -> int:
    return int(round(x)) if x < _MAX_SAMPLES else _MAX_SAMPLES


def _prepare(system, duration, fs=20000.0, crack=None, friction=None, backlash=None, rtol=1e-8, atol=None,
             output="points", transient=0.0, method="auto", max_steps=100_000_000, initial_state=None,
             outputs=None, speed=None, faults=()) -> _Job:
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
    if crack is not None and not isinstance(crack, Crack):
        raise ParameterTypeError(f"crack must be a gearsim.Crack or None, got {type(crack).__name__}")
    crack, others = split_faults(faults, crack, system.pair)
    if crack is not None:
        crack.check_tooth(system.pair)
    if crack is not None or others:
        # the kernel's check (the one the stiffness curve and the run itself use): only the
        # potential-energy TVMS has a crack model, a spall needs the per-pair contact; the
        # system's warnings were given when it was built
        _core.check_system(system, system.pair.pinion, system.pair.wheel, crack, list(others))
    if crack is not None:
        # its depth against the tooth (a ligament must remain): the kernel would find it only
        # when it builds the stiffness, after the other cases of a batch had run
        crack.resolve(system.pair, system.root_model)
    duration = v.positive("duration", duration, "s")
    fs = v.positive("fs", fs, "Hz")
    if speed is not None and not isinstance(speed, SpeedProfile):
        raise ParameterTypeError(f"speed must be a gearsim.SpeedProfile or None, got {type(speed).__name__}")
    # the fastest mesh of the run sets the sampling it needs
    f_mesh = system.mesh_frequency if speed is None else system.pair.mesh_frequency(speed.max_rpm)
    if fs < 2 * f_mesh:
        raise ParameterError(f"fs = {fs} is out of range: fs >= 2 x mesh frequency = {2 * f_mesh} Hz")
    transient = v.real("transient", transient, "a time >= 0 (s)")
    if transient < 0:
        raise ParameterError(f"transient = {transient} is out of range: a time >= 0 (s)")
    rtol = v.real("rtol", rtol, "1e-13 <= rtol <= 1e-3")
    if not 1e-13 <= rtol <= 1e-3:
        raise ParameterError(f"rtol = {rtol} is out of range: 1e-13 <= rtol <= 1e-3")
    v.choice("output", output, ("points", "measured"))
    v.option("method", method)
    steps = v.integer("max_steps", max_steps, 1)
    if atol is None:
        atol_arr = rtol * STATE_SCALE
    else:
        atol_arr = np.broadcast_to(np.asarray(atol, dtype=float), (16,)).copy() if np.ndim(atol) == 0 else np.asarray(atol, dtype=float)
        if atol_arr.shape != (16,) or not np.all(np.isfinite(atol_arr)) or np.any(atol_arr <= 0):
            raise ParameterError(f"atol = {atol!r} is out of range: a positive scalar or 16 positive values")
    count = _samples(duration * fs)
    if count < 1:
        raise ParameterError(f"duration = {duration} is out of range: at least one sample (>= {1 / fs} s)")
    first = int(math.ceil(transient * fs - 1e-9)) if transient * fs < _MAX_SAMPLES else _MAX_SAMPLES
    kept = outputs_of(outputs)
    z0 = None
    if initial_state is not None:
        z0 = v.finite_array("initial_state", initial_state)
        if z0.shape != (16,):
            raise ParameterError(f"initial_state has shape {z0.shape}: expected 16 values")
    if output == "points":
        q, sampling, recorded = 1, _Sampling(fs, first, count), kept
    else:
        # Integrated at OVERSAMPLING * fs from far enough before the record for the filter,
        # and _STENCIL samples more at each end for the averages that the filter is fed.
        q = OVERSAMPLING
        half = (len(antialias_filter(q)) - 1) // 2
        start = max(q * first - half - _STENCIL, 0)
        sampling = _Sampling(q * fs, start, q * (first + count - 1) + half + _STENCIL + 1 - start)
        recorded = _recorded(kept)
    job = _Job(system, crack, fs, first, count, rtol, atol_arr, steps, z0, method, output, kept, recorded,
               _memory.get_memory_limit(), sampling, q, speed, others)
    need = _core.check_case(job)  # the core's own checks (the memory the record needs) before anything runs
    signals = len(_RECORD if kept is None else kept.names)
    _memory.check_output(f"this simulation ({count} samples of {signals} signals)",
                         need, job.memory_limit,
                         'shorten the duration, lower fs (the samples kept per second, at least 2 x the mesh frequency) '
                         'or keep only the signals needed with outputs=("y_p_acc", ...)')
    # the model limits this run meets (no backlash on pitch deviations, a broken tooth's free
    # flight, a profile steeper than the motor torque can follow)
    v.warn_validity(_core.case_notes(job))
    return job


#: Oversampling of ``output="measured"``.
OVERSAMPLING = 5
#: Samples at OVERSAMPLING * fs either side of a sample that its average uses (_average).
_STENCIL = 2
#: The forces formed from a pinion coordinate z through its equation of motion,
#: m_p z'' = force - k_b z - c_b z' (docs/dynamics.md §7): N with y_p, F_x with x_p.
_FORCES = {"mesh_force": "y_p", "friction_force": "x_p"}


def antialias_filter(oversampling: int = OVERSAMPLING, taps: int = 251) -> np.ndarray:
    """Linear-phase low-pass FIR for decimation by ``oversampling``: a Kaiser-windowed sinc
    (beta 7.86 for 80 dB) with its cut-off at 0.45 of the output rate, unit gain at 0 Hz."""
    n = np.arange(taps) - (taps - 1) / 2
    cutoff = 0.45 / oversampling  # cycles per input sample
    h = 2 * cutoff * np.sinc(2 * cutoff * n) * np.kaiser(taps, 7.86)
    return h / h.sum()


def _source(name: str) -> str:
    """The column of the kernel's record that measured signal ``name`` is formed from: a
    rate, an acceleration and the forces of :data:`_FORCES` from their coordinate, the
    other signals from themselves (:func:`_average`)."""
    if name in _FORCES:
        return _FORCES[name]
    if name.endswith(("_vel", "_acc")):
        return name[:-4]
    return name


def _recorded(kept: Outputs | None) -> Outputs:
    """What the kernel records for a measured record keeping ``kept`` (None: every signal):
    the source of each signal kept. For a full record that is the 8 coordinates, the
    stiffness and the deflection; no acceleration, force or rate."""
    needed = {_source(n) for n in (_RECORD if kept is None else kept.names)}
    return Outputs(tuple(n for n in _RECORD if n in needed))


def _triangle(x: np.ndarray, order: int, dt: float) -> np.ndarray:
    """Averages of the ``order``-th derivative of x (0, 1 or 2) over [t - dt, t + dt], weighted
    by the triangle w(s) = (1 - |s| / dt) / dt, at the samples of x (spacing dt) that have
    :data:`_STENCIL` samples either side.

    Order 2 is exact: the second difference of x is that average of x''. Order 1 is exact
    for another weight, 7/6 of the average over +-dt less 1/6 of that over +-2 dt (two first
    differences), chosen so that its response agrees with the triangle's to (2 pi f dt)^4 / 65.
    Order 0 is Simpson-like quadrature, the triangle's response to (2 pi f dt)^4 / 240."""
    n = len(x) - 2 * _STENCIL
    m2, m1, c, p1, p2 = (x[j:j + n] for j in range(2 * _STENCIL + 1))
    # in place: one array of the chunk's length, not one per operation
    y = np.empty(n)
    if order == 2:
        np.subtract(p1, c, out=y)
        y -= c
        y += m1
        y /= dt * dt
    elif order == 1:
        np.subtract(p1, m1, out=y)
        y *= 14.0
        y -= p2
        y += m2
        y /= 24.0 * dt
    else:
        np.multiply(c, 10.0, out=y)
        y += m1
        y += p1
        y /= 12.0
    return y


def _average(name: str, x: np.ndarray, system: System, dt: float) -> np.ndarray:
    """Measured signal ``name`` before the low-pass filter: its triangle-weighted average
    about each sample (:func:`_triangle`), from ``x``, its source column sampled every ``dt``
    (:func:`_source`).

    The triangle's response is sinc^2(pi f dt), with double zeros at the multiples of
    1 / dt: a component near the m-th of them, which the samples would fold onto a
    frequency f of the band, is cut to about (f dt / m)^2 of itself. An acceleration is
    exactly that average, the second difference of its coordinate; a rate is cut only to
    about f dt / m (a coordinate gives it no more than first differences); the others are not
    cut at all, which matters little for the coordinates and the deflection (continuous, with
    continuous rates, so their components up there are small) and leaves the stiffness, which
    jumps, folded as in point samples. The forces are m_p z'' + c_b z' + k_b z of their
    coordinate z's averages, so that the record meets the pinion's equations of motion
    exactly."""
    if name in _FORCES:
        force = _triangle(x, 2, dt)
        force *= system.pinion_mass
        force += system.bearing_damping * _triangle(x, 1, dt)
        force += system.bearing_stiffness * _triangle(x, 0, dt)
        return force
    return _triangle(x, 2 if name.endswith("_acc") else 1 if name.endswith("_vel") else 0, dt)


#: Output samples filtered at a time: the working memory of :func:`_decimate` is a few
#: arrays of q times this many samples, whatever the length of the record.
_CHUNK = 1 << 16


def _decimate(out: dict[str, Any], job: _Job) -> dict[str, Any]:
    """The measured record from the kernel's, integrated at q fs from sample
    ``job.sampling.first``: each kept signal averaged about each sample (:func:`_average`),
    low-pass filtered and every q-th sample kept, the ``job.count`` samples from
    ``job.first`` at ``job.fs``.

    One signal and one chunk of samples at a time, so that the memory it needs beyond the
    two records stays far below the core's estimate (two copies of the widest matrix at
    q fs), and each signal's bits do not depend on which others are kept."""
    q, fs, first, count = job.decimation, job.fs, job.first, job.count
    taps = antialias_filter(q)
    half = (len(taps) - 1) // 2
    recorded = job.outputs
    assert recorded is not None
    states = [n for n in _STATES if n in recorded.names]
    # average i is about the kernel's sample i + _STENCIL; output sample j filters averages
    # lo + q j - half ... lo + q j + half, with lo < half when the record starts within
    # 1.25 ms of t = 0: the first average is held there
    lo = q * first - (job.sampling.first + _STENCIL)
    dt = 1.0 / (q * fs)

    def measured(name: str, dest: np.ndarray) -> None:
        source = _source(name)
        x = np.asarray(out["states"])[:, states.index(source)] if source in states else np.asarray(out[source])
        if name == "mesh_stiffness":
            # a model quantity no transducer records: K at the sample times; filtered, its
            # steps would ring (below 0 where a broken tooth leaves K = 0) and arrive early
            dest[:] = x[q * (first + np.arange(count)) - job.sampling.first]
            return
        for j0 in range(0, count, _CHUNK):
            j1 = min(j0 + _CHUNK, count)
            a0, a1 = lo + q * j0 - half, lo + q * (j1 - 1) + half + 1
            b0 = max(a0, 0)
            avg = _average(name, x[b0:a1 + 2 * _STENCIL], job.system, dt)
            if b0 > a0:
                avg = np.concatenate([np.full(b0 - a0, avg[0]), avg])
            dest[j0:j1] = np.convolve(avg, taps, mode="valid")[::q]

    kept = _RECORD if job.kept is None else job.kept.names
    result = {k: val for k, val in out.items() if k not in ARRAYS}
    for matrix, names in (("states", _STATES), ("accelerations", _ACCELERATIONS)):
        cols = [n for n in names if n in kept]
        if cols:
            result[matrix] = np.empty((count, len(cols)))
            for i, name in enumerate(cols):
                measured(name, result[matrix][:, i])
    for name in _MESH:
        if name in kept:
            result[name] = np.empty(count)
            measured(name, result[name])
    result["t"] = (first + np.arange(count)) / fs
    return result
