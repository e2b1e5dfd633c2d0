"""Simulation of the 8-DOF gear-pair model and its result object."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from .. import _core
from .. import _memory
from .. import _validate as v
from ..stiffness.crack import Crack
from ..stiffness.geometry import Gear
from ..errors import ParameterError, ParameterTypeError
from .speed import SpeedProfile
from .system import System
from .response import ARRAYS, STATE_SCALE, Outputs, Response, outputs_of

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
        compare). ``"measured"``: what an anti-aliased data-acquisition system records:
        integrated and sampled at 5 fs, low-pass filtered by a linear-phase FIR (Kaiser
        window, 251 taps, flat to 0.4 fs, -80 dB from 0.5 fs) and decimated by 5, so the
        ~13 kHz mesh mode and the mesh harmonics between fs/2 and 2.5 fs do not alias into
        the record. Harmonics above 2.5 fs still fold in through the 5 fs samples: the
        accelerations and mesh force jump where a tooth pair enters or leaves contact, so
        their harmonics decay only as 1/n and the folded ones are not small (for the paper
        pair at 20 kHz the 1000 Hz line of ``y_p_acc`` reads 16.6 m/s^2, against 2.2-2.3 from
        point samples at 1-2 MHz; see docs/integrator.md §8). The displacements and the DTE,
        which are continuous, are not affected that way.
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
        speed, gives bit for bit the constant-speed record.

    Returns
    -------
    Response

    Raises
    ------
    gearsim.errors.MemoryLimitError
        The record (for ``output="measured"`` with its 5x oversampled solution and the
        filtering's working copies) would exceed the memory limit of
        :func:`gearsim.timefrequency.set_memory_limit` (default 2 GiB); checked before
        anything is allocated. Shorten ``duration``, keep fewer signals with ``outputs=``
        or raise the limit.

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
                   initial_state, outputs, speed)
    return job.finish(_core.simulate(job))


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

    ``fs``, ``first`` and ``count`` describe the record returned; ``sampling`` what the
    kernel integrates and samples for it (for ``output="measured"``, ``decimation`` times
    the rate, from before the record's start for the filter)."""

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
    outputs: Outputs | None
    memory_limit: float
    sampling: _Sampling
    decimation: int
    speed: SpeedProfile | None = None

    @property
    def pinion(self) -> Gear:
        return self.system.pair.pinion

    @property
    def wheel(self) -> Gear:
        return self.system.pair.wheel

    def finish(self, out: dict[str, Any]) -> Response:
        if self.output == "measured":
            out = _decimate(out, self.first, self.count, self.fs, self.sampling.first, self.decimation)
        arrays = {k: out.pop(k) for k in ARRAYS if k in out}
        return Response(system=self.system, crack=self.crack, fs=self.fs, rtol=self.rtol, atol=self.atol,
                        outputs=None if self.outputs is None else self.outputs.names, output=self.output,
                        arrays=arrays, speed=self.speed, **out)


#: Sample counts are clamped here (about 6e13 s at 20 kHz): far above any memory limit, so
#: the core refuses such a run by its size, and small enough for its integer arithmetic.
_MAX_SAMPLES = 2**60


def _samples(x: float) -> int:
    return int(round(x)) if x < _MAX_SAMPLES else _MAX_SAMPLES


def _prepare(system, duration, fs=20000.0, crack=None, friction=None, backlash=None, rtol=1e-8, atol=None,
             output="points", transient=0.0, method="auto", max_steps=100_000_000, initial_state=None,
             outputs=None, speed=None) -> _Job:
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
        # the kernel's check (the one the stiffness curve and the run itself use): only the
        # potential-energy TVMS has a crack model; its warnings were given when system was built
        _core.check_system(system, system.pair.pinion, system.pair.wheel, crack)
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
        q, sampling = 1, _Sampling(fs, first, count)
    else:
        # Integrated at OVERSAMPLING * fs from far enough before the record for the filter.
        q = OVERSAMPLING
        half = (len(antialias_filter(q)) - 1) // 2
        start = max(q * first - half, 0)
        sampling = _Sampling(q * fs, start, q * (first + count - 1) + half + 1 - start)
    job = _Job(system, crack, fs, first, count, rtol, atol_arr, steps, z0, method, output, kept,
               _memory.get_memory_limit(), sampling, q, speed)
    _core.check_case(job)  # the core's own checks (the memory the record needs) before anything runs
    return job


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


def _decimate(out: dict[str, Any], first: int, count: int, fs: float, start: int, q: int) -> dict[str, Any]:
    """Low-pass filters the record integrated at q fs from sample ``start`` and keeps every
    q-th sample: the ``count`` samples from ``first`` at ``fs``."""
    taps = antialias_filter(q)
    half = (len(taps) - 1) // 2
    lo = q * first - half
    result = dict(out)
    for name in _FILTERED:
        if name not in out:  # left out by outputs=
            continue
        x = np.asarray(out[name])
        if start > lo:  # not enough solution before the record: hold the first value
            x = np.concatenate([np.repeat(x[:1], start - lo, axis=0), x])
        y = np.apply_along_axis(lambda c: np.convolve(c, taps, mode="valid"), 0, x)
        result[name] = np.ascontiguousarray(y[::q])
    result["t"] = (first + np.arange(count)) / fs
    return result
