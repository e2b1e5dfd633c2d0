"""The detection benchmark: how well each indicator and transform tells a cracked pinion from a
healthy one under random operating conditions, as ROC AUCs against the crack depth
(docs/detection.md).

The design is paired: n operating points are drawn once (load, speed, friction, ISO 1328
errors, transfer path, noise level), the healthy pair and every crack depth are simulated at
each of them with independent noise, and an independent healthy control set is drawn at n new
points, so that AUC(healthy vs control) measures the chance level the benchmark reads.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from .. import _validate as v
from ..datasets import _OUTPUTS, LOADED_TORQUE_SCALE, _base, _draw_conditions, _grades, _ranges
from ..dynamics.system import System
from ..errors import ParameterError, ParameterTypeError
from ..features import INDICATORS, Features
from ..sweep import sweep
from . import _detection_features as tf
from ._detection_result import ORIENTATION, Detection

__all__ = ["detection", "Detection", "FEATURES", "ORIENTATION", "DEPTHS", "TORQUE_SCALE"]

#: Every feature the benchmark can score: the indicators of :class:`gearsim.Indicators`, the
#: sideband-to-mesh power of the fault bands (:func:`gearsim.fault_bands`), the kurtogram's
#: largest kurtosis, the squared-envelope lines at shaft orders 1-3, and the shock contrast of
#: the CWT, S-transform and SPWVD maps of the residual.
FEATURES = tuple(INDICATORS) + tf.NAMES
#: Default crack depths (m, along the crack from the root of pinion tooth 0): up to 4 mm of the
#: 5.16 mm a 45 deg crack may run on the paper's pinion before it crosses the tooth.
DEPTHS = (0.5e-3, 1.0e-3, 2.0e-3, 3.0e-3, 4.0e-3)
#: Default motor torque, as multiples of the base system's (50-150 N m on the paper's 20 N m).
TORQUE_SCALE = LOADED_TORQUE_SCALE
#: spawn_key roles of ``numpy.random.SeedSequence(seed, spawn_key=(role, index, ...))``.
ROLES = {"conditions": 0, "healthy": 1, "control": 2, "cracked": 3}


def _seed(seed: int, *key: int) -> int:
    """A noise seed (< 2**62) from the record's own SeedSequence: independent of the other
    records, of the order they run in and of the depths asked for."""
    words = np.random.SeedSequence(seed, spawn_key=key).generate_state(2, np.uint32)
    return (int(words[0]) << 30) ^ int(words[1])


def _features(features: Sequence[str] | None) -> tuple[str, ...]:
    if features is None:
        return FEATURES
    if isinstance(features, str) or not isinstance(features, Iterable):
        raise ParameterTypeError(f"features must be a sequence of feature names or None, got {features!r}")
    names = tuple(v.choice("features", f, FEATURES) for f in features)
    if not names or len(set(names)) != len(names):
        raise ParameterError(f"features = {list(features)!r} is out of range: one or more of {', '.join(FEATURES)}, "
                             "each once")
    return names


def _depths(depths: Any) -> tuple[float, ...]:
    if isinstance(depths, (int, float)) and not isinstance(depths, bool):
        depths = (depths,)
    if isinstance(depths, (str, bytes)) or not isinstance(depths, Sequence):
        raise ParameterTypeError(f"depths must be a sequence of crack depths (m), got {depths!r}")
    out = tuple(v.real("depths", d, "crack depths > 0 (m)") for d in depths)
    if not out or min(out) <= 0 or any(b <= a for a, b in zip(out, out[1:])):
        raise ParameterError(f"depths = {list(depths)!r} is out of range: one or more crack depths > 0 (m), increasing")
    return out


def _record(case: dict[str, Any], hunting: int, duration: float, transient: float) -> dict[str, Any]:
    """The drawn case made a whole record: the speed moved to the nearest whole number of samples
    per revolution and the record cut to whole hunting periods (at least ``duration``), so every
    shaft and mesh line sits on a bin, the residual is of whole revolutions and the record is
    periodic, as the transfer path's steady state assumes; the start-up settles in ``transient``."""
    fs = case["fs"]
    spr = max(4, round(60.0 * fs / case["pinion_rpm"]))
    case["pinion_rpm"] = 60.0 * fs / spr
    period = hunting * spr / fs
    case["duration"] = math.ceil(duration / period - 1e-9) * period
    case["transient"] = transient
    return case


def detection(
    depths: Sequence[float] = DEPTHS,
    *,
    n_per_class: int = 30,
    seed: int = 0,
    duration: float = 0.1,
    noise_level: Sequence[float] | float = (0.05, 0.2),
    transfer_frequency: Sequence[float] | float = (2500.0, 6000.0),
    speed: Sequence[float] | float = (1500.0, 3000.0),
    errors_grade: Sequence[int] | int | None = 6,
    features: Sequence[str] | None = None,
    motor_torque: Sequence[float] | float | None = None,
    friction: Sequence[float] | float = (0.0, 0.08),
    transfer_damping: Sequence[float] | float = (0.02, 0.1),
    transient: float = 0.1,
    output: str = "measured",
    fs: float = 20000.0,
    base_system: System | None = None,
    client: Any = None,
    map: Callable[..., Iterable[Any]] | None = None,
    store: str | None = None,
    n_threads: int | None = None,
    batch_size: int = 16,
    progress: bool = True,
) -> Detection:
    """ROC AUC of every feature for healthy against cracked pinions, per crack depth, under
    random operating conditions (docs/detection.md).

    Design (paired): ``n_per_class`` operating points c_i are drawn as
    :func:`gearsim.datasets.crack_severity` draws its cases (motor torque, pinion speed,
    friction, transfer-path resonance and damping, noise level, an ISO 1328 class and the seed
    of both gears' errors), each from its own ``numpy.random.SeedSequence(seed,
    spawn_key=(0, i))``. At each c_i the healthy pair and a root crack of every depth on pinion
    tooth 0 are simulated, each with its own noise, seeded by ``spawn_key=(1, i)`` (healthy)
    and ``(3, i, depth in nm)`` (cracked); an independent healthy control set is drawn at
    ``n_per_class`` new points, ``spawn_key=(2, j)``. No record depends on the worker count,
    on the order of the runs or on the other depths asked for.

    Each record: the speed moved to a whole number of samples per revolution (at most 0.2 %
    at 3000 rev/min and 20 kHz), ``transient`` seconds of start-up dropped, then whole hunting
    periods of the pair (6 pinion revolutions for 25/30 teeth) and at least ``duration``
    seconds kept, measured (transfer path and noise, :func:`gearsim.features.measure`), and
    scored by every feature, blind and with fixed parameters. Orientation is fixed a priori:
    every feature is expected to grow with the crack (:data:`ORIENTATION`, +1 for all); an
    AUC below 0.5 is reported as it is.

    Parameters
    ----------
    depths : sequence of float
        Crack depths (m, along the crack from the root), increasing, > 0.
    n_per_class : int
        Records per class (>= 2): healthy, control and each depth.
    seed : int
        Seed (>= 0) of every draw.
    duration : float
        Shortest record (s, > 0), rounded up to whole hunting periods.
    noise_level : (low, high) or float
        Noise RMS over the RMS of the filtered signal (dimensionless).
    transfer_frequency : (low, high) or float
        Transfer-path resonance (Hz, below fs/2).
    speed : (low, high) or float
        Pinion speed (rev/min).
    errors_grade : int, (low, high) or None
        ISO 1328-1:2013 class of both gears (1..11), a range drawn per point, or None for
        the base system's teeth (ideal on :meth:`System.paper`).
    features : sequence of str, optional
        Names from :data:`FEATURES`; default all of them.
    motor_torque, friction, transfer_damping : (low, high), float or None
        Ranges of the motor torque (N m), the friction coefficient and the transfer-path
        damping ratio (dimensionless). The torque defaults to 2.5-7.5 times the base system's,
        50-150 N m on the paper's pair: tangential loads of 100-300 N per mm of face width,
        those of an industrial ground gear pair of this size. At the paper's 20 N m (40 N/mm)
        grade-6 pitch deviations exceed the mesh deflection, the teeth separate every
        revolution and that impact, not the crack, rules every indicator (docs/detection.md §6).
    transient : float
        Settling time dropped before each record (s, >= 0); after 0.1 s the paper's system
        repeats each hunting period to round-off (docs/detection.md §1).
    output : {"measured", "points"}
        Sampling of :func:`gearsim.simulate`; "measured" (anti-aliased) by default.
    fs : float
        Sampling frequency (Hz).
    base_system : System, optional
        Everything not drawn; default :meth:`System.paper` (with drawn errors and no
        backlash, the ISO minimum backlash, as in :func:`gearsim.datasets.crack_severity`).
    client, map, store, n_threads, batch_size, progress
        As in :func:`gearsim.sweep` (a Dask client, a map, a resumable Zarr store, ...).

    Returns
    -------
    Detection

    Raises
    ------
    gearsim.errors.ParameterError, ParameterTypeError
        Before anything runs: a bad depth, count, seed, range, class or feature name.

    Examples
    --------
    >>> import gearsim
    >>> d = gearsim.studies.detection([2e-3], n_per_class=4, duration=0.02, transient=0.02, speed=2400.0,
    ...                               errors_grade=None, features=["fm4", "rms"], progress=False)
    >>> d.auc()["fm4"][2e-3]   # four healthy and four 2 mm cracks, ideal teeth at 2400 rev/min: all apart
    1.0
    >>> sorted(d.minimum_detectable(0.9))
    ['fm4', 'rms']
    """
    depth_list = _depths(depths)
    n = v.integer("n_per_class", n_per_class, 2)
    seed = v.integer("seed", seed, 0)
    duration = v.positive("duration", duration, "s")
    transient = v.real("transient", transient, "a time >= 0 (s)")
    if transient < 0:
        raise ParameterError(f"transient = {transient} is out of range: a time >= 0 (s)")
    fs = v.positive("fs", fs, "Hz")
    names = _features(features)
    v.choice("output", output, _OUTPUTS)
    with v.named({"iso_grade": "errors_grade"}):
        grades = _grades(errors_grade)
    base = _base(base_system, grades)
    with v.named({"pinion_rpm": "speed"}):
        ranges = _ranges(base, motor_torque, speed, friction, noise_level, transfer_frequency, transfer_damping,
                         TORQUE_SCALE)
    if ranges["pinion_rpm"][0] <= 0:
        raise ParameterError(f"speed = {speed!r} is out of range: pinion speeds > 0 (rev/min)")
    if ranges["transfer_frequency"][1] >= fs / 2 or ranges["transfer_frequency"][0] <= 0:
        raise ParameterError(f"transfer_frequency = {transfer_frequency!r} is out of range: 0 < f < fs/2 = {fs / 2} Hz")
    z1, z2 = base.pair.pinion.teeth, base.pair.wheel.teeth
    hunting = z2 // math.gcd(z1, z2)  # pinion revolutions in a hunting period

    def draw(role: str, i: int) -> dict[str, Any]:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(ROLES[role], i)))
        return _record(_draw_conditions(rng, 1, ranges, grades, output, duration, fs)[0], hunting, duration, transient)

    points = [draw("conditions", i) for i in range(n)]
    cases: list[dict[str, Any]] = [{**c, "noise_seed": _seed(seed, ROLES["healthy"], i)} for i, c in enumerate(points)]
    cases += [draw("control", j) for j in range(n)]  # its own noise seed, from the same draw
    for d in depth_list:
        nm = int(round(d * 1e9))
        cases += [{**c, "crack_depth": d, "noise_seed": _seed(seed, ROLES["cracked"], i, nm)} for i, c in enumerate(points)]
    indicators = tuple(f for f in names if f in INDICATORS)
    extra = tuple(f for f in names if f in tf.NAMES)
    spec = Features(indicators=indicators, custom=tf.TransformFeatures(extra) if extra else None)
    ds = sweep(base, cases, features=spec, client=client, map=map, store=store, n_threads=n_threads,
               batch_size=batch_size, progress=progress)
    values = np.column_stack([ds[f].values for f in names])  # (cases, features), in case order
    k = len(depth_list)
    conditions = {c: np.array([p[c] for p in points]) for c in
                  ("motor_torque", "pinion_rpm", "friction_coefficient", "transfer_frequency", "transfer_damping",
                   "noise_level", "duration") + (("iso_grade", "error_seed") if grades is not None else ())}
    control = {c: np.array([cases[n + j][c] for j in range(n)]) for c in conditions}
    attrs = {"seed": seed, "n_per_class": n, "duration": duration, "transient": transient, "fs": fs,
             "output": output, "hunting_revolutions": hunting, "ranges": {k_: list(r) for k_, r in ranges.items()},
             "iso_grade": None if grades is None else list(grades), "backlash": base.backlash,
             "transform_parameters": tf.describe(), "roles": dict(ROLES),
             "seeds": "numpy.random.SeedSequence(seed, spawn_key=(role, index[, depth in nm]))"}
    return Detection(depths=np.array(depth_list), features=names, healthy=values[:n], control=values[n:2 * n],
                     cracked=values[2 * n:].reshape(k, n, len(names)), conditions=conditions,
                     control_conditions=control, contact_lost=np.asarray(ds.contact_lost.values).reshape(k + 2, n),
                     attrs=attrs)
