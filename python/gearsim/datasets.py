"""Labelled, reproducible data sets of simulated gearbox vibration for fault classifiers."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from . import _validate as v
from .errors import ParameterError, ParameterTypeError
from .features import Features
from .sweep import sweep
from .dynamics.system import System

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
    """A labelled crack-severity data set: random operating points, transfer paths and noise.

    Each case draws, from ``numpy.random.default_rng(seed)``, a severity class (the classes
    appear equally often, in random order), then uniformly within the given ranges the
    motor torque, the pinion speed, the friction coefficient, the resonance frequency and
    damping ratio of a transfer path (:func:`gearsim.features.transfer_path`) and a noise
    level, and the seed of its noise. The pinion's tooth 0 carries a root crack of the
    class's depth (none for depth 0). The same arguments give the same data set, bit for
    bit, on any machine, thread count or cluster; with ``store=`` an interrupted build
    resumes (see :func:`gearsim.sweep`).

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
    duration, fs : float
        Record length (s; at least one pinion revolution at the lowest speed) and sampling
        frequency (Hz).
    base_system : System, optional
        Everything not drawn; default :meth:`System.paper`.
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
          ``noise_level``, ``noise_seed``; also ``duration`` (s), ``fs`` (Hz), ``case_key``;
        - ``signal`` (case, time): the measured pinion acceleration along the line of
          action (m/s^2), with ``time`` (s), when ``keep_signals``;
        - one variable per feature (see :class:`gearsim.Features`), ``solver``,
          ``contact_lost``, ``back_contact``;
        - attributes: ``depths`` (m), ``seed``, ``features``, ``base_system`` (JSON).

    Examples
    --------
    >>> import gearsim
    >>> ds = gearsim.datasets.crack_severity(4, seed=1, depths=(0.0, 1e-3), pinion_rpm=(2400, 3000),
    ...                                      duration=0.03, features=gearsim.Features(indicators=("rms",)))
    >>> sorted(ds.severity.values.tolist()), ds.signal.shape
    ([0, 0, 1, 1], (4, 600))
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
    # balanced classes: each severity n / k times (the first n % k classes once more), shuffled
    severity = rng.permutation(np.arange(n) % len(depth_list))
    draws = {name: rng.uniform(lo, hi, size=n) for name, (lo, hi) in ranges.items()}
    noise_seeds = rng.integers(0, 2**62, size=n)
    cases = []
    for i in range(n):
        case: dict[str, Any] = {name: float(d[i]) for name, d in draws.items()}
        case.update(crack_depth=depth_list[severity[i]], noise_seed=int(noise_seeds[i]), duration=duration, fs=fs)
        cases.append(case)
    base = System.paper() if base_system is None else base_system
    ds = sweep(base, cases, features=features, keep_signals=keep_signals, client=client, map=map, store=store,
               batch_size=batch_size, progress=progress)
    ds = ds.assign_coords(severity=("case", severity[ds.case.values].astype(np.int64)))
    ds.attrs.update(depths=list(depth_list), seed=int(seed))
    return ds
