"""Labelled, reproducible data sets of simulated gearbox vibration for fault classifiers."""

from __future__ import annotations

import numbers
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from . import _validate as v
from .dynamics.system import System
from .errors import ParameterError, ParameterTypeError
from .features import Features
from .stiffness.tooth_errors import ToothErrors
from .sweep import sweep

__all__ = ["crack_severity"]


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


def crack_severity(
    n_cases: int = 64,
    *,
    seed: int = 0,
    depths: Sequence[float] = (0.0, 0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3),
    motor_torque: Sequence[float] = (10.0, 30.0),
    pinion_rpm: Sequence[float] = (1500.0, 3000.0),
    friction: Sequence[float] = (0.0, 0.08),
    noise_level: Sequence[float] = (0.0, 0.3),
    transfer_frequency: Sequence[float] = (2500.0, 6000.0),
    transfer_damping: Sequence[float] = (0.02, 0.1),
    iso_grade: Sequence[int] | int | None = 6,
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

    Parameters
    ----------
    n_cases : int
        Number of records.
    seed : int
        Seed of every random draw.
    depths : sequence of float
        Crack depth of each severity class (m, along the crack from the root; 0 is healthy).
    motor_torque, pinion_rpm, friction : (low, high) or float
        Ranges of the motor torque (N m), pinion speed (rev/min) and friction coefficient; one number fixes the condition.
    noise_level : (low, high) or float
        Range of the noise RMS over the RMS of the filtered signal.
    transfer_frequency, transfer_damping : (low, high) or float
        Ranges of the transfer-path resonance (Hz, below fs/2) and its damping ratio.
    iso_grade : int, (low, high) or None
        ISO 1328-1:2013 tolerance class of both gears (1 finest to 11), default 6 (ground
        gears of general machinery), or an inclusive range of classes drawn uniformly per
        case; each case draws its errors with its own ``error_seed``. At class 6 the pitch
        deviations (f_pT 8.5 um on the paper's gears) exceed the mesh deflection at these
        loads, so teeth separate once per revolution (``contact_lost``). None: the gears of
        ``base_system`` as they are (ideal teeth for :meth:`System.paper`), the data set of
        gearsim before manufacturing errors, record for record.
    duration, fs : float
        Record length (s; at least one pinion revolution at the lowest speed) and sampling
        frequency (Hz).
    base_system : System, optional
        Everything not drawn; default :meth:`System.paper`. Its gears' tip and root relief
        are kept; their errors are replaced by the drawn ones unless ``iso_grade`` is None.
        With drawn errors give it a backlash (``System.paper(backlash=50e-6)``): without one
        the pairs that a pitch deviation lifts off run on their back flanks, and the runs
        warn (docs/real_gears.md §2.3).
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
          absent when None), ``features``, ``base_system`` (JSON).

    Examples
    --------
    >>> import gearsim
    >>> ds = gearsim.datasets.crack_severity(4, seed=1, depths=(0.0, 1e-3), pinion_rpm=(2400, 3000),
    ...                                      duration=0.03, features=gearsim.Features(indicators=("rms",)),
    ...                                      base_system=gearsim.System.paper(backlash=50e-6))
    >>> sorted(ds.severity.values.tolist()), ds.signal.shape
    ([0, 0, 1, 1], (4, 600))
    >>> ds.iso_grade.values.tolist(), len(set(ds.error_seed.values.tolist()))  # four different gear pairs
    ([6, 6, 6, 6], 4)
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
    ranges = {
        "motor_torque": _range("motor_torque", motor_torque, "N m"),
        "pinion_rpm": _range("pinion_rpm", pinion_rpm, "rev/min"),
        "friction_coefficient": _range("friction", friction, "dimensionless"),
        "transfer_frequency": _range("transfer_frequency", transfer_frequency, "Hz"),
        "transfer_damping": _range("transfer_damping", transfer_damping, "dimensionless"),
        "noise_level": _range("noise_level", noise_level, "dimensionless"),
    }
    grades = _grades(iso_grade)
    # balanced classes: each severity n / k times (the first n % k classes once more), shuffled
    severity = rng.permutation(np.arange(n) % len(depth_list))
    draws = {name: rng.uniform(lo, hi, size=n) for name, (lo, hi) in ranges.items()}
    noise_seeds = rng.integers(0, 2**62, size=n)
    # drawn after everything else: with iso_grade=None the draws above are those of before
    if grades is not None:
        case_grades = rng.integers(grades[0], grades[1] + 1, size=n)
        error_seeds = rng.integers(0, 2**62, size=n)
    cases = []
    for i in range(n):
        case: dict[str, Any] = {name: float(d[i]) for name, d in draws.items()}
        case.update(crack_depth=depth_list[severity[i]], noise_seed=int(noise_seeds[i]), duration=duration, fs=fs)
        if grades is not None:
            case.update(iso_grade=int(case_grades[i]), error_seed=int(error_seeds[i]))
        cases.append(case)
    base = System.paper() if base_system is None else base_system
    ds = sweep(base, cases, features=features, keep_signals=keep_signals, client=client, map=map, store=store,
               batch_size=batch_size, progress=progress)
    ds = ds.assign_coords(severity=("case", severity[ds.case.values].astype(np.int64)))
    ds.attrs.update(depths=list(depth_list), seed=int(seed))
    if grades is not None:
        ds.attrs["iso_grade"] = list(grades)
    return ds
