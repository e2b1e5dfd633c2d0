"""Labelled, reproducible data sets of simulated gearbox vibration for fault classifiers."""

from __future__ import annotations

import json
import warnings
import numbers
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from . import _validate as v
from .dynamics.system import System
from .errors import ParameterError, ParameterTypeError, ValidityWarning
from .features import Features
from .stiffness.tooth_errors import ToothErrors
from .sweep import sweep

__all__ = ["crack_severity", "fault_kinds", "to_frame", "SEVERITY_DEPTHS", "LOADED_TORQUE_SCALE"]


def _range(name: str, value: Sequence[float] | float, unit: str, lo: float = 0.0) -> tuple[float, float]:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = (value, value)  # a fixed condition
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise ParameterTypeError(f"{name} must be a number or a (low, high) pair ({unit}), got {value!r}")
    if len(value) != 2:
        raise ParameterError(f"{name} = {value!r} is out of range: a (low, high) pair ({unit})")
    a, b = (v.real(name, x, f"a number >= {lo} ({unit})") for x in value)
    if not lo <= a <= b:
        raise ParameterError(f"{name} = {value!r} is out of range: {lo} <= low <= high ({unit})")
    return a, b


def _grades(value: Sequence[int] | int | None) -> tuple[int, int] | None:
    """``iso_grade`` as an inclusive (low, high) pair of classes, or None; the classes' range
    is the kernel's, checked on both ends here (a class may never be drawn)."""
    if value is None:
        return None
    pair: Sequence[Any]
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        pair = (value, value)  # one class for every case
    elif isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise ParameterTypeError(f"iso_grade must be an ISO 1328 class (int), a (low, high) pair of classes or None, "
                                 f"got {value!r}")
    else:
        pair = value
    if len(pair) != 2:
        raise ParameterError(f"iso_grade = {value!r} is out of range: a (low, high) pair of ISO 1328 classes")
    a, b = (v.count("iso_grade", x) for x in pair)
    for grade in (a, b):
        with v.named({"grade": "iso_grade"}):
            ToothErrors.iso1328(grade)
    if a > b:
        raise ParameterError(f"iso_grade = {tuple(pair)!r} is out of range: low <= high")
    return a, b


#: The ``output=`` of :func:`gearsim.simulate`.
_OUTPUTS = ("points", "measured")
#: The drawn motor torque of a data set, as multiples of the base system's when not given.
TORQUE_SCALE = (0.5, 1.5)
#: The drawn motor torque of :func:`crack_severity` (and the detection benchmark), as multiples
#: of the base system's: 50-150 N m on the paper's 20 N m, tangential loads of 100-300 N per mm
#: of face width, those of an industrial ground pair of this size. At the paper's 10-30 N m the
#: ISO 1328 grade-6 pitch deviations exceed the mesh deflection, the teeth separate every
#: revolution, and that impact hides any crack below half the tooth (docs/detection.md §6).
LOADED_TORQUE_SCALE = (2.5, 7.5)


def _base(base_system: System | None, grades: tuple[int, int] | None) -> System:
    """The base system; with drawn errors and no backlash, the ISO/TR 10064-2 minimum one.

    Without clearance a pair that a pitch deviation lifts off its drive flank runs on its
    back flank (a jammed mesh, docs/real_gears.md §2.3): no real gearbox does, so the records
    would not be those of healthy gears.
    """
    if base_system is None:
        base_system = System.paper()
    if not isinstance(base_system, System):
        raise ParameterTypeError(f"base_system must be a gearsim.System or None, got {type(base_system).__name__}")
    if grades is not None and base_system.backlash == 0.0:
        return base_system.replace(backlash=0.5 * base_system.pair.minimum_backlash)
    return base_system


def _ranges(base: System, motor_torque: Any, pinion_rpm: Any, friction: Any, noise_level: Any,
            transfer_frequency: Any, transfer_damping: Any,
            scale: tuple[float, float] = TORQUE_SCALE) -> dict[str, tuple[float, float]]:
    """The (low, high) range of each drawn condition, in the order they are drawn; the torque,
    when not given, ``scale`` times the base system's."""
    if motor_torque is None:
        motor_torque = (scale[0] * base.motor_torque, scale[1] * base.motor_torque)
    return {
        "motor_torque": _range("motor_torque", motor_torque, "N m"),
        "pinion_rpm": _range("pinion_rpm", pinion_rpm, "rev/min"),
        "friction_coefficient": _range("friction", friction, "dimensionless"),
        "transfer_frequency": _range("transfer_frequency", transfer_frequency, "Hz"),
        "transfer_damping": _range("transfer_damping", transfer_damping, "dimensionless"),
        "noise_level": _range("noise_level", noise_level, "dimensionless"),
    }


def _draw_conditions(rng: np.random.Generator, n: int, ranges: dict[str, tuple[float, float]],
                     grades: tuple[int, int] | None, output: str, duration: float, fs: float,
                     labels: Sequence[dict[str, Any]] | None = None) -> list[dict[str, Any]]:
    """One sweep case per record: the conditions drawn uniformly in ``ranges``, a noise seed,
    and unless ``grades`` is None an ISO 1328 class and error seed, with ``labels[i]`` after
    the conditions (the order the cases of earlier versions had, so their stores match)."""
    draws = {name: rng.uniform(lo, hi, size=n) for name, (lo, hi) in ranges.items()}
    noise_seeds = rng.integers(0, 2**62, size=n)
    # drawn after everything else: with iso_grade=None the draws above are those of before
    if grades is not None:
        case_grades = rng.integers(grades[0], grades[1] + 1, size=n)
        error_seeds = rng.integers(0, 2**62, size=n)
    cases = []
    for i in range(n):
        case: dict[str, Any] = {name: float(d[i]) for name, d in draws.items()}
        if labels is not None:
            case.update(labels[i])
        case.update(noise_seed=int(noise_seeds[i]), duration=duration, fs=fs)
        if grades is not None:
            case.update(iso_grade=int(case_grades[i]), error_seed=int(error_seeds[i]))
        if output != "points":  # the default is left out: a stored case keeps its key and parameters
            case["output"] = output
        cases.append(case)
    return cases


def _finish(ds: Any, output: str, base: System) -> Any:
    """``output`` as an attribute of the whole data set rather than a coordinate of each case,
    and the half backlash every run had (m, the base system's or the ISO minimum's)."""
    ds = ds.drop_vars("output", errors="ignore")
    ds.attrs.update(output=output, backlash=base.backlash)
    return ds


#: The severity classes of :func:`crack_severity` (m): healthy, then 3 to 4.5 mm of the 5.16 mm a
#: 45 deg crack may run on the paper's pinion before it crosses the tooth.
SEVERITY_DEPTHS = (0.0, 3.0e-3, 3.5e-3, 4.0e-3, 4.5e-3)


def crack_severity(
    n_cases: int = 64,
    *,
    seed: int = 0,
    depths: Sequence[float] = SEVERITY_DEPTHS,
    motor_torque: Sequence[float] | float | None = None,
    pinion_rpm: Sequence[float] = (1500.0, 3000.0),
    friction: Sequence[float] = (0.0, 0.08),
    noise_level: Sequence[float] = (0.0, 0.3),
    transfer_frequency: Sequence[float] = (2500.0, 6000.0),
    transfer_damping: Sequence[float] = (0.02, 0.1),
    iso_grade: Sequence[int] | int | None = 5,
    output: str = "measured",
    duration: float = 0.1,
    fs: float = 20000.0,
    base_system: System | None = None,
    features: Features | None = None,
    keep_signals: bool = True,
    client: Any = None,
    map: Callable[..., Iterable[Any]] | None = None,
    store: str | None = None,
    batch_size: int = 16,
    progress: bool = True,
) -> Any:
    """A labelled crack-severity data set: random operating points, manufacturing errors,
    transfer paths and noise.

    Each case draws, from ``numpy.random.default_rng(seed)``, a severity class (the classes
    appear equally often, in random order), then uniformly within the given ranges the
    motor torque, the pinion speed, the friction coefficient, the resonance frequency and
    damping ratio of a transfer path (:func:`gearsim.features.transfer_path`) and a noise
    level, the seed of its noise, and the manufacturing errors of both gears: an ISO 1328
    class and the seed of its draw (:meth:`gearsim.ToothErrors.iso1328`), so no two gear
    pairs are alike and a healthy record is not an ideal one. The pinion's tooth 0 carries a
    root crack of the class's depth (none for depth 0). The same arguments give the same
    data set, bit for bit, on any machine, thread count or cluster; with ``store=`` an
    interrupted build resumes (see :func:`gearsim.sweep`).

    The defaults give classes that a classifier can tell apart under this variation: a random
    forest (scikit-learn, 200 trees, ``random_state=0``) on the default indicators, 5-fold
    stratified cross-validation, scores 0.96 +- 0.04 on cracked vs healthy (always guessing
    "cracked" scores 0.80) and 0.86 +- 0.06 on the five classes (chance 0.20) at 100 cases,
    seed 0 (tests/test_detection.py checks a smaller set). The defaults of gearsim 0.x (the
    paper's 10-30 N m, ISO grade 6, 0.5-2 mm cracks, point samples) scored 0.78 and 0.18, no
    better than guessing, because (docs/detection.md §6):

    - at 10-30 N m the grade-6 pitch deviations (8.5 um) exceed the mesh deflection, the teeth
      separate every revolution on healthy and cracked pairs alike, and that impact rules every
      indicator; at 50-150 N m (100-300 N per mm of face width) they separate in ~15 % of the
      records and at grade 5 almost never;
    - cracks of 0.5-2 mm, below half of the 5.16 mm a crack may run through the tooth, change
      the mesh stiffness less than the manufacturing errors do: even one at a time, with the
      other conditions varying, FM4 reads an AUC of 0.5-0.6 for them against healthy pairs;
      3-4.5 mm cracks read 0.8-1.0;
    - point samples fold the mesh harmonics above fs/2 into the band (``output="measured"``
      anti-aliases).

    Parameters
    ----------
    n_cases : int
        Number of records.
    seed : int
        Seed of every random draw.
    depths : sequence of float
        Crack depth of each severity class (m, along the crack from the root; 0 is healthy);
        default :data:`SEVERITY_DEPTHS`, 0, 3, 3.5, 4 and 4.5 mm.
    motor_torque : (low, high), float or None
        Range of the motor torque (N m); default None: 2.5 to 7.5 times
        ``base_system.motor_torque`` (50-150 N m for the paper's 20 N m,
        :data:`LOADED_TORQUE_SCALE`), so that a heavily loaded base system keeps its load.
    pinion_rpm, friction : (low, high) or float
        Ranges of the pinion speed (rev/min, default 1500-3000 whatever ``base_system``'s
        speed) and friction coefficient; one number fixes the condition.
    noise_level : (low, high) or float
        Range of the noise RMS over the RMS of the filtered signal.
    transfer_frequency, transfer_damping : (low, high) or float
        Ranges of the transfer-path resonance (Hz, below fs/2) and its damping ratio.
    iso_grade : int, (low, high) or None
        ISO 1328-1:2013 tolerance class of both gears (1 finest to 11), default 5 (precision
        ground gears), or an inclusive range of classes drawn uniformly per case; each case
        draws its errors with its own ``error_seed``. At class 6 the pitch deviations (f_pT
        8.5 um on the paper's gears) exceed the mesh deflection at the paper's 20 N m, so teeth
        separate once per revolution (``contact_lost``). None: the gears of ``base_system`` as
        they are (ideal teeth for :meth:`System.paper`).
    output : {"measured", "points"}
        How the records are sampled (``output=`` of :func:`gearsim.simulate`); default
        ``"measured"``: point samples fold the mesh harmonics above fs/2 into the band, onto
        the shaft-order sidebands when fs / f_pinion is a whole number. ``"points"`` with
        ``iso_grade=6``, ``depths=(0, 0.5e-3, 1e-3, 1.5e-3, 2e-3)`` and
        ``motor_torque=(10, 30)`` gives the data sets of earlier versions bit for bit.
    duration, fs : float
        Record length (s; at least one pinion revolution at the lowest speed) and sampling
        frequency (Hz).
    base_system : System, optional
        Everything not drawn; default :meth:`System.paper`. Its gears' tip and root relief
        are kept; their errors are replaced by the drawn ones unless ``iso_grade`` is None.
        With drawn errors and a backlash of 0 (the paper's) the runs take the ISO/TR 10064-2
        minimum half gap, ``pair.minimum_backlash / 2`` (49 um on the paper pair): without
        clearance the pairs that a pitch deviation lifts off would run on their back flanks
        (docs/real_gears.md §2.3). A base system's own backlash is kept.
    features : Features, optional
        Features of the measured pinion acceleration; default every indicator.
    keep_signals : bool
        Keep the measured records (``signal``), default True.
    client, map, store, batch_size, progress
        As in :func:`gearsim.sweep`.

    Returns
    -------
    xarray.Dataset
        Schema, all along ``case`` (0 .. n_cases-1):

        - labels (coordinates): ``severity`` (int, index into ``depths``), ``crack_depth``
          (m), ``cracked`` (bool);
        - drawn conditions (coordinates): ``motor_torque`` (N m), ``pinion_rpm`` (rev/min),
          ``friction_coefficient``, ``transfer_frequency`` (Hz), ``transfer_damping``,
          ``noise_level``, ``noise_seed``, and unless ``iso_grade`` is None ``iso_grade`` and
          ``error_seed`` (int); also ``duration`` (s), ``fs`` (Hz), ``case_key``;
        - ``signal`` (case, time): the measured pinion acceleration along the line of
          action (m/s^2), with ``time`` (s), when ``keep_signals``;
        - one variable per feature (see :class:`gearsim.Features`), ``solver``,
          ``contact_lost``, ``back_contact``;
        - attributes: ``depths`` (m), ``seed``, ``iso_grade`` (the (low, high) classes,
          absent when None), ``output``, ``backlash`` (the half gap every run had, m),
          ``features``, ``base_system`` (JSON).

    Examples
    --------
    >>> import gearsim
    >>> ds = gearsim.datasets.crack_severity(4, seed=1, depths=(0.0, 1e-3), pinion_rpm=(2400, 3000),
    ...                                      duration=0.03, features=gearsim.Features(indicators=("rms",)),
    ...                                      base_system=gearsim.System.paper(backlash=50e-6))
    >>> sorted(ds.severity.values.tolist()), ds.signal.shape
    ([0, 0, 1, 1], (4, 600))
    >>> ds.iso_grade.values.tolist(), len(set(ds.error_seed.values.tolist()))  # four different gear pairs
    ([5, 5, 5, 5], 4)
    """
    n = v.integer("n_cases", n_cases, 1)
    rng = np.random.default_rng(v.integer("seed", seed, 0))
    if isinstance(depths, (int, float)) and not isinstance(depths, bool):
        depths = (depths,)
    if isinstance(depths, (str, bytes)) or not isinstance(depths, Sequence):
        raise ParameterTypeError(f"depths must be a sequence of crack depths (m), got {depths!r}")
    depth_list = [v.real("depths", d, "crack depths >= 0 (m)") for d in depths]
    if not depth_list or min(depth_list) < 0:
        raise ParameterError(f"depths = {list(depths)!r} is out of range: one or more crack depths >= 0 (m)")
    grades = _grades(iso_grade)
    base = _base(base_system, grades)
    ranges = _ranges(base, motor_torque, pinion_rpm, friction, noise_level, transfer_frequency, transfer_damping,
                     LOADED_TORQUE_SCALE)
    v.choice("output", output, _OUTPUTS)
    # balanced classes: each severity n / k times (the first n % k classes once more), shuffled
    severity = rng.permutation(np.arange(n) % len(depth_list))
    cases = _draw_conditions(rng, n, ranges, grades, output, duration, fs,
                             [{"crack_depth": depth_list[k]} for k in severity])
    ds = sweep(base, cases, features=features, keep_signals=keep_signals, client=client, map=map, store=store,
               batch_size=batch_size, progress=progress)
    ds = _finish(ds, output, base)
    ds = ds.assign_coords(severity=("case", severity[ds.case.values].astype(np.int64)))
    ds.attrs.update(depths=list(depth_list), seed=int(seed))
    if grades is not None:
        ds.attrs["iso_grade"] = list(grades)
    return ds


#: The classes of :func:`fault_kinds`, in label order.
KINDS = ("healthy", "crack", "spall", "chipped_tooth", "broken_tooth")
#: The fault sizes :func:`fault_kinds` draws, uniformly in (low, high) times the pinion's
#: module (``spall_width``: times the face width in contact).
FAULT_SIZES = {
    "crack_depth": (0.25, 1.0),
    "spall_length": (0.2, 0.75),
    "spall_width": (0.2, 0.6),
    "spall_depth": (0.005, 0.025),
    "chip_height": (0.1, 0.5),
}
#: The sweep parameters each class sets besides its tooth (crack_depth and the crack's tooth
#: for a crack, the fault's kind and sizes for the others).
_KIND_SIZES = {"healthy": (), "crack": ("crack_depth",),
               "spall": ("spall_position", "spall_length", "spall_width", "spall_depth"),
               "chipped_tooth": ("chip_height",), "broken_tooth": ()}


def _kinds(kinds: Any) -> tuple[str, ...]:
    if isinstance(kinds, str):
        kinds = (kinds,)
    if isinstance(kinds, (bytes, dict)) or not isinstance(kinds, Sequence):
        raise ParameterTypeError(f"kinds must be a sequence of fault classes from {', '.join(KINDS)}, got {kinds!r}")
    out = tuple(v.choice("kinds", k, KINDS) for k in kinds)
    if not out or len(set(out)) != len(out):
        raise ParameterError(f"kinds = {list(kinds)!r} is out of range: one or more of {', '.join(KINDS)}, each once")
    return out


def fault_kinds(
    n_cases: int = 64,
    *,
    seed: int = 0,
    kinds: Sequence[str] = KINDS,
    motor_torque: Sequence[float] | float | None = None,
    pinion_rpm: Sequence[float] | float = (1500.0, 3000.0),
    friction: Sequence[float] | float = (0.0, 0.08),
    noise_level: Sequence[float] | float = (0.0, 0.3),
    transfer_frequency: Sequence[float] | float = (2500.0, 6000.0),
    transfer_damping: Sequence[float] | float = (0.02, 0.1),
    iso_grade: Sequence[int] | int | None = 6,
    output: str = "measured",
    duration: float = 0.1,
    fs: float = 20000.0,
    base_system: System | None = None,
    features: Features | None = None,
    keep_signals: bool = True,
    client: Any = None,
    map: Callable[..., Iterable[Any]] | None = None,
    store: str | None = None,
    batch_size: int = 16,
    progress: bool = True,
) -> Any:
    """A labelled fault-classification data set: healthy pairs and pairs with a root crack, a
    spall, a chipped or a broken tooth, at random operating points, manufacturing errors,
    transfer paths and noise.

    Each case draws, from ``numpy.random.default_rng(seed)``, its class (the classes appear
    equally often, in random order), then the conditions exactly as
    :func:`crack_severity` does (motor torque, pinion speed, friction coefficient, transfer
    path, noise level and seed, ISO 1328 class and error seed: no two gear pairs are alike
    and a healthy record is not an ideal one), then the pinion tooth that carries the fault,
    uniformly among its teeth, and the fault's size, uniformly within :data:`FAULT_SIZES`
    scaled to the base pair (m is the pinion's module, L the face width in contact):

    - ``crack``: a root crack (:class:`gearsim.Crack`, 45 deg) of depth 0.25-1.0 m (0.5-2 mm
      on the paper's 2 mm teeth, the range of :func:`crack_severity`);
    - ``spall``: a pit (:class:`gearsim.Spall`) 0.2-0.75 m long along the line of action,
      0.2-0.6 L wide and 0.005-0.025 m deep (10-50 um on 2 mm teeth), placed uniformly
      on the tooth's path of contact;
    - ``chipped_tooth``: the tip broken off 0.1-0.5 m down (:class:`gearsim.ChippedTooth`);
    - ``broken_tooth``: the whole tooth (:class:`gearsim.BrokenTooth`), no size. Its
      records' impacts are upper bounds: the model lets the next pair strike only from the
      start of active contact (docs/faults.md §4; ``simulate`` warns of it, the data set does
      not repeat it for every record).

    The same arguments give the same data set, bit for bit; with ``store=`` an interrupted
    build resumes (see :func:`gearsim.sweep`).

    Parameters
    ----------
    n_cases : int
        Number of records.
    seed : int
        Seed of every random draw.
    kinds : sequence of str
        The classes, a subset of :data:`KINDS` (``"healthy"``, ``"crack"``, ``"spall"``,
        ``"chipped_tooth"``, ``"broken_tooth"``), each once; ``label`` indexes this sequence.
    motor_torque : (low, high), float or None
        Range of the motor torque (N m); default 0.5 to 1.5 times ``base_system.motor_torque``.
    pinion_rpm, friction : (low, high) or float
        Ranges of the pinion speed (rev/min, default 1500-3000 whatever ``base_system``'s
        speed) and friction coefficient; one number fixes the condition.
    noise_level : (low, high) or float
        Range of the noise RMS over the RMS of the filtered signal.
    transfer_frequency, transfer_damping : (low, high) or float
        Ranges of the transfer-path resonance (Hz, below fs/2) and its damping ratio.
    iso_grade : int, (low, high) or None
        ISO 1328-1:2013 class of both gears, default 6, or a range drawn per case; None: the
        gears of ``base_system`` as they are (see :func:`crack_severity`).
    output : {"measured", "points"}
        How the records are sampled (``output=`` of :func:`gearsim.simulate`); default
        ``"measured"``: point samples fold the mesh harmonics above fs/2 into the band, onto
        the shaft-order sidebands a fault shows when fs / f_pinion is a whole number.
    duration, fs : float
        Record length (s; at least one pinion revolution at the lowest speed) and sampling
        frequency (Hz).
    base_system : System, optional
        Everything not drawn; default :meth:`System.paper`. The fault sizes scale with its
        pinion's module and its face width. With drawn errors and a backlash of 0 the runs
        take the ISO/TR 10064-2 minimum half gap (see :func:`crack_severity`).
    features : Features, optional
        Features of the measured pinion acceleration; default every indicator.
    keep_signals : bool
        Keep the measured records (``signal``), default True.
    client, map, store, batch_size, progress
        As in :func:`gearsim.sweep`.

    Returns
    -------
    xarray.Dataset
        Schema, all along ``case`` (0 .. n_cases-1):

        - labels (coordinates): ``kind`` (str, one of ``kinds``), ``label`` (int, index into
          ``kinds``), ``faulty`` (bool), ``tooth`` (int, the pinion tooth at fault; -1 for a
          healthy record);
        - fault sizes (coordinates, m; NaN where the class has none): ``crack_depth`` (0
          without a crack), ``spall_position`` (start of the pit, m from N1 along the line of
          action), ``spall_length``, ``spall_width``, ``spall_depth``, ``chip_height``; also
          ``fault`` and ``cracked`` as :func:`gearsim.sweep` sets them;
        - drawn conditions, ``signal``, features, ``solver``, ``contact_lost``,
          ``back_contact``: as in :func:`crack_severity`;
        - attributes: ``kinds``, ``fault_sizes`` (each size's (low, high) in m for this pair,
          JSON), ``seed``, ``iso_grade`` (absent when None), ``output``, ``backlash`` (the
          half gap every run had, m), ``features``, ``base_system`` (JSON).

    Raises
    ------
    gearsim.errors.ParameterError, ParameterTypeError
        Before anything runs: a bad count, seed, class, range or option.

    Examples
    --------
    >>> import gearsim
    >>> ds = gearsim.datasets.fault_kinds(5, seed=1, pinion_rpm=(2400, 3000), duration=0.03,
    ...                                   features=gearsim.Features(indicators=("rms",)), progress=False)
    >>> sorted(ds.kind.values.tolist())
    ['broken_tooth', 'chipped_tooth', 'crack', 'healthy', 'spall']
    >>> ds.signal.shape, ds.attrs["output"]
    ((5, 600), 'measured')
    """
    n = v.integer("n_cases", n_cases, 1)
    rng = np.random.default_rng(v.integer("seed", seed, 0))
    classes = _kinds(kinds)
    grades = _grades(iso_grade)
    base = _base(base_system, grades)
    ranges = _ranges(base, motor_torque, pinion_rpm, friction, noise_level, transfer_frequency, transfer_damping)
    v.choice("output", output, _OUTPUTS)
    pair = base.pair
    module = pair.pinion.module
    contact_width = min(pair.pinion.face_width, pair.wheel.face_width)
    sizes = {name: (lo * (contact_width if name == "spall_width" else module),
                    hi * (contact_width if name == "spall_width" else module)) for name, (lo, hi) in FAULT_SIZES.items()}
    # balanced classes, as the severities of crack_severity
    label = rng.permutation(np.arange(n) % len(classes))
    cases = _draw_conditions(rng, n, ranges, grades, output, duration, fs)
    # the faults after every condition, all drawn for every case (whatever its class), so a
    # case's tooth and sizes do not depend on the classes of the others
    teeth = rng.integers(0, pair.pinion.teeth, size=n)
    drawn = {name: rng.uniform(lo, hi, size=n) for name, (lo, hi) in sizes.items()}
    place = rng.uniform(0.0, 1.0, size=n)
    # the pit lies on the path of contact, a nanometre short of its end against round-off
    start, end = pair.contact_start, pair.contact_end
    position = start + place * (end - start - drawn["spall_length"] - 1e-9)
    for i, case in enumerate(cases):
        kind = classes[label[i]]
        if kind == "crack":
            case.update(crack_depth=float(drawn["crack_depth"][i]), crack_tooth=int(teeth[i]))
        elif kind != "healthy":
            case.update(fault=kind, fault_tooth=int(teeth[i]))
            if kind == "spall":
                case.update(spall_position=float(position[i]),
                            **{k: float(drawn[k][i]) for k in ("spall_length", "spall_width", "spall_depth")})
            elif kind == "chipped_tooth":
                case["chip_height"] = float(drawn["chip_height"][i])
    with warnings.catch_warnings():
        # every broken-tooth record would repeat that its re-contact impact is an upper bound
        # (docs/faults.md §4): the docstring says it once
        warnings.filterwarnings("ignore", message=r".*\((BrokenTooth|ChippedTooth)\) leaves the mesh", category=ValidityWarning)
        ds = sweep(base, cases, features=features, keep_signals=keep_signals, client=client, map=map, store=store,
                   batch_size=batch_size, progress=progress)
    ds = _finish(ds, output, base)
    done = label[ds.case.values]
    kind_of = np.array(classes, dtype=str)[done]
    tooth = np.where(kind_of == "healthy", -1, teeth[ds.case.values]).astype(np.int64)
    # one tooth label for every class (the sweep's fault_tooth reads 0 on a healthy case)
    ds = ds.drop_vars(["fault_tooth", "crack_tooth"], errors="ignore")
    for name in ("crack_depth",) + _KIND_SIZES["spall"] + _KIND_SIZES["chipped_tooth"]:
        if name not in ds.coords:  # a class left out of kinds: its sizes are NaN (0 for no crack)
            ds = ds.assign_coords({name: ("case", np.full(ds.sizes["case"], 0.0 if name == "crack_depth" else np.nan))})
    if "fault" not in ds.coords:
        ds = ds.assign_coords(fault=("case", np.full(ds.sizes["case"], "none")))
    ds = ds.assign_coords(kind=("case", kind_of), label=("case", done.astype(np.int64)),
                          faulty=("case", kind_of != "healthy"), tooth=("case", tooth))
    ds.attrs.update(kinds=list(classes), seed=int(seed),
                    fault_sizes=json.dumps({k: list(r) for k, r in sizes.items()}))
    if grades is not None:
        ds.attrs["iso_grade"] = list(grades)
    return ds


#: Data variables of a data set that are not features: the record itself and facts of the
#: simulation that no accelerometer measures (which integrator ran, whether the teeth separated).
NOT_FEATURES = ("signal", "solver", "contact_lost", "back_contact")


def to_frame(ds: Any) -> tuple[Any, Any]:
    """A data set as the feature table a classifier takes and the table of its labels.

    Every feature variable (one column per scalar feature; ``band_energy``, ``line_amplitude``
    and ``mesh_harmonic_amplitude`` one column per band, line or harmonic, e.g.
    ``band_energy[2]``) goes into the features; no coordinate does, so no label
    (``severity``, ``crack_depth``, ``cracked``, ``kind``, ``label``, ``faulty``, ``tooth``,
    the fault sizes), no drawn condition and no ``case_key`` leaks into them, and neither do
    :data:`NOT_FEATURES` (``signal``, ``solver``, ``contact_lost``, ``back_contact``).

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`crack_severity`, :func:`fault_kinds`, :func:`gearsim.sweep` or
        :func:`gearsim.open_sweep`.

    Returns
    -------
    features : pandas.DataFrame
        Float columns, indexed by ``case``.
    labels : pandas.DataFrame
        Every coordinate along ``case`` (labels and drawn conditions), same index.

    Raises
    ------
    gearsim.errors.ParameterTypeError, ParameterError
        Not a Dataset, no ``case`` dimension, no feature variable.

    Examples
    --------
    >>> import gearsim
    >>> ds = gearsim.datasets.crack_severity(4, seed=1, depths=(0.0, 1e-3), pinion_rpm=(2400, 3000), duration=0.03,
    ...                                      features=gearsim.Features(indicators=("rms", "fm4")), progress=False)
    >>> X, y = gearsim.datasets.to_frame(ds)
    >>> list(X.columns), y["severity"].tolist() == ds.severity.values.tolist()
    (['rms', 'fm4'], True)
    """
    import pandas as pd

    if not all(hasattr(ds, a) for a in ("data_vars", "coords", "sizes")):
        raise ParameterTypeError(f"ds must be an xarray.Dataset of a gearsim data set or sweep, got {type(ds).__name__}")
    if "case" not in ds.sizes:
        raise ParameterError(f"ds has dimensions {tuple(ds.sizes)}: a data set along 'case'")
    index = pd.Index(ds["case"].values, name="case")
    columns: dict[str, np.ndarray] = {}
    for name, var in ds.data_vars.items():
        if name in NOT_FEATURES or var.dims[:1] != ("case",) or var.dtype.kind not in "fiub":
            continue
        values = np.asarray(var.values, dtype=float)
        if values.ndim == 1:
            columns[str(name)] = values
        elif values.ndim == 2:
            for k in range(values.shape[1]):
                columns[f"{name}[{k}]"] = values[:, k]
    if not columns:
        raise ParameterError("ds holds no feature variable along 'case' (was it built with features=Features(...)?)")
    labels = {str(n): c.values for n, c in ds.coords.items() if c.dims == ("case",) and n != "case"}
    return pd.DataFrame(columns, index=index), pd.DataFrame(labels, index=index)
