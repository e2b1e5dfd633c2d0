"""The cases of a sweep: the parameters a grid may vary, and each case resolved once into the
system (its gears' manufacturing errors and relief included), crack, speed profile and simulate
arguments it runs with, its key in a store and its cost."""

from __future__ import annotations

import hashlib
import inspect
import itertools
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from .. import _validate as v
from ..dynamics.simulation import _prepare, simulate
from ..dynamics.speed import SpeedProfile
from ..dynamics.system import System, _with_pinion_rpm
from ..errors import ParameterError, ParameterTypeError
from ..features import Features
from ..stiffness.crack import Crack
from ..stiffness.faults import BrokenTooth, ChippedTooth, Spall
from ..stiffness.geometry import GearPair
from ..stiffness.modification import ToothModification
from ..stiffness.tooth_errors import ToothErrors

__all__ = ["PARAMETERS"]

_SYSTEM = tuple(f.name for f in fields(System) if f.init and f.name != "pair")
_CRACK = {"crack_depth": "depth", "crack_angle": "angle", "crack_tooth": "tooth", "crack_gear": "gear",
          "crack_measured_from": "measured_from"}
_SIMULATE = ("duration", "fs", "transient", "rtol", "atol", "method", "output", "max_steps", "outputs")
_MEASURE = {"transfer_frequency": None, "transfer_damping": 0.05, "noise_level": 0.0, "noise_seed": None}
#: The teeth of both gears: ISO 1328 errors and tip relief (case name -> ToothModification field).
_ERRORS = ("iso_grade", "error_seed")
_RELIEF = {"tip_relief": "tip_relief", "tip_relief_length": "tip_relief_length", "relief_shape": "shape"}
#: The nominal speed: each profile and the parameters it takes (all of them, none optional).
_SPEEDS = {"constant": (), "ramp": ("start_rpm", "end_rpm"), "sinusoidal": ("speed_amplitude_rpm", "speed_frequency")}
_SPEED = ("speed_profile",) + tuple(n for names in _SPEEDS.values() for n in names)
#: The other faults: ``fault`` names the kind, each kind takes its sizes (case name -> field).
_FAULTS = {"none": {}, "spall": {"spall_position": "position", "spall_length": "length", "spall_width": "width",
                                 "spall_depth": "depth"},
           "chipped_tooth": {"chip_height": "height"}, "broken_tooth": {}}
_FAULT = ("fault", "fault_tooth", "fault_gear") + tuple(n for sizes in _FAULTS.values() for n in sizes)
#: The kernel's names in the messages of a crack's and a fault's checks -> the case's names.
_CRACK_NAMES = {"crack depth": "crack_depth", "crack angle": "crack_angle", "gear": "crack_gear",
                "measured_from": "crack_measured_from"}
_FAULT_NAMES = {"Spall position": "spall_position", "Spall length": "spall_length", "Spall width": "spall_width",
                "Spall depth": "spall_depth", "ChippedTooth height": "chip_height", "tooth": "fault_tooth",
                "gear": "fault_gear"}
#: Every name a sweep case may set.
PARAMETERS = (_SYSTEM + ("pinion_rpm",) + _ERRORS + tuple(_RELIEF) + tuple(_CRACK) + _FAULT + _SPEED + _SIMULATE
              + tuple(_MEASURE))
_SIM_DEFAULTS = {k: p.default for k, p in inspect.signature(simulate).parameters.items() if k in _SIMULATE}
_SIM_DEFAULTS["duration"] = 0.1
#: The names whose value may be None: ideal teeth, and the defaults that are None.
_NONE_ALLOWED = ("iso_grade",) + tuple(k for k, d in {**_SIM_DEFAULTS, **_MEASURE}.items() if d is None)


@dataclass(frozen=True)
class _Case:
    """One resolved case: what to simulate and measure, and the key of its result."""

    index: int
    parameters: dict[str, Any]
    simulate: dict[str, Any]
    measure: dict[str, Any]
    key: str
    #: The validated simulation (a picklable ``_Job``), prepared once here in the caller's
    #: process: the workers run it as it is, so the kernel checks run once per case and the
    #: caller's memory limit (read when the job is prepared) holds on any worker.
    job: Any = None

    def value(self, name: str) -> Any:
        """The value ``name`` has in this case, given or default."""
        if name in self.parameters:
            return self.parameters[name]
        system, crack = self.simulate["system"], self.simulate["crack"]
        if name in _SYSTEM:
            return getattr(system, name)
        if name == "pinion_rpm":
            return system.pinion_rpm
        if name in _CRACK:
            return (0.0 if name == "crack_depth" else math.nan) if crack is None else getattr(crack, _CRACK[name])
        if name in _ERRORS or name in _RELIEF:  # not set by the case: the base system's, read on the pinion
            pinion = system.pair.pinion
            if name in _ERRORS:
                return None if pinion.errors is None else getattr(pinion.errors, "grade" if name == "iso_grade" else "seed")
            return getattr(pinion.modification or ToothModification(), _RELIEF[name])
        if name in _FAULT:  # a fault's sizes are set by every case that has one; no fault, no tooth
            if name == "fault":
                return "none"
            if name in ("fault_tooth", "fault_gear") and self.parameters.get("fault", "none") != "none":
                return 0 if name == "fault_tooth" else "pinion"
            return math.nan
        if name in _SPEED:  # a profile's parameters are set by every case that has one
            return "constant" if name == "speed_profile" else math.nan
        if name in _SIMULATE:
            return self.simulate.get(name, _SIM_DEFAULTS[name])
        return self.measure[name]


def _scalar(label: str, name: Any, value: Any) -> Any:
    if isinstance(value, np.generic):
        value = value.item()
    if value is None and name in _NONE_ALLOWED:
        return value
    if not isinstance(value, (bool, int, float, str)):
        raise ParameterTypeError(f"{label} must be a number or a string, got {type(value).__name__} {value!r}")
    return value


def _cases_of(grid_or_cases: Any) -> list[dict[str, Any]]:
    """A grid (name -> values, Cartesian product; a scalar is one value) or a sequence of
    dicts, as a list of parameter dicts."""
    if isinstance(grid_or_cases, Mapping):
        if not grid_or_cases:
            raise ParameterError("grid_or_cases = {} is empty: give at least one parameter")
        axes = {}
        for name, values in grid_or_cases.items():
            seq = [values] if isinstance(values, (str, bytes)) or np.ndim(values) == 0 else list(np.asarray(values, dtype=object).ravel())
            if not seq:
                raise ParameterError(f"grid_or_cases[{name!r}] = {values!r} is empty: give at least one value")
            axes[name] = [_scalar(name, name, x) for x in seq]
        return _grid_cases(axes)
    if isinstance(grid_or_cases, (str, bytes)) or not isinstance(grid_or_cases, Iterable):
        raise ParameterTypeError(f"grid_or_cases must be a dict of values or a sequence of dicts, got {type(grid_or_cases).__name__}")
    cases = []
    for i, c in enumerate(grid_or_cases):
        if not isinstance(c, Mapping):
            raise ParameterTypeError(f"case {i}: must be a dict of parameters, got {type(c).__name__}")
        cases.append({k: _scalar(f"case {i}: {k}", k, x) for k, x in c.items()})
    if not cases:
        raise ParameterError("grid_or_cases = [] is empty: give at least one case")
    return cases


def _applies(name: str, case: Mapping[str, Any]) -> bool | None:
    """Whether the grid axis ``name`` applies to ``case`` given its fault kind and speed
    profile; None for an axis that applies to every case (pinion_rpm: to all but a ramp)."""
    fault, profile = case.get("fault", "none"), case.get("speed_profile", "constant")
    if name in ("fault_tooth", "fault_gear"):
        return fault != "none"
    if name in _FAULT[3:]:
        return name in _FAULTS.get(fault, {})
    if name in _SPEED[1:]:
        return name in _SPEEDS.get(profile, ())
    return None if name != "pinion_rpm" else profile != "ramp"


def _grid_cases(axes: dict[str, list[Any]]) -> list[dict[str, Any]]:
    """The Cartesian product of a grid's axes, where a fault's sizes multiply only the cases of
    that kind and a speed profile's parameters only the cases of that profile: a grid of
    ``fault = ["none", "chipped_tooth"]`` and two ``chip_height`` is three cases. An axis that
    applies to none of the cases stays on all of them, so the case check refuses it by name."""
    # pinion_rpm is a ramp's mean, not a parameter: it multiplies only the other profiles
    base = {k: x for k, x in axes.items()
            if _applies(k, {}) is None or (k == "pinion_rpm" and "speed_profile" not in axes)}
    conditional = {k: x for k, x in axes.items() if k not in base}
    cases: list[dict[str, Any]] = []
    for combo in itertools.product(*base.values()):
        case = dict(zip(base, combo))
        own = {k: x for k, x in conditional.items() if _applies(k, case)}
        cases.extend({**case, **dict(zip(own, c))} for c in itertools.product(*own.values()))
    used = {k for c in cases for k in c}
    stray = {k: x for k, x in conditional.items() if k not in used}
    if stray:
        cases = [{**c, **dict(zip(stray, x))} for c in cases for x in itertools.product(*stray.values())]
    return [{k: c[k] for k in axes if k in c} for c in cases]


def _not_for(name: str, value: Any, why: str) -> ParameterError:
    return ParameterError(f"{name} = {value!r} does not apply to this case: {why}")


def _speed_profile(params: dict[str, Any]) -> tuple[str, SpeedProfile | None]:
    """The case's profile name and, for a ramp, the ramp through the record (validated:
    start_rpm, end_rpm and duration named as the case gives them)."""
    kind = v.choice("speed_profile", params.get("speed_profile", "constant"), tuple(_SPEEDS))
    for other, names in _SPEEDS.items():
        for name in names:
            if name in params and other != kind:
                raise _not_for(name, params[name], f"a parameter of speed_profile = {other!r}, not {kind!r}")
    missing = [n for n in _SPEEDS[kind] if n not in params]
    if missing:
        raise ParameterError(f"speed_profile = {kind!r} needs {' and '.join(_SPEEDS[kind])}: {', '.join(missing)} not given")
    if kind != "ramp":
        return kind, None
    for name in ("pinion_rpm", "pinion_speed"):
        if name in params:
            raise _not_for(name, params[name], "a ramp runs from start_rpm to end_rpm (rev/min)")
    duration = params.get("duration", _SIM_DEFAULTS["duration"])
    return kind, SpeedProfile.ramp(params["start_rpm"], params["end_rpm"], duration)


def _run_speed(kind: str, record_ramp: SpeedProfile | None, params: dict[str, Any], system: System,
               transient: Any) -> SpeedProfile | None:
    """The profile the run integrates, from t = 0: a ramp through the record extended back over
    the transient (so the record starts at start_rpm and the step in acceleration at t = 0
    settles in the transient), or the sinusoid about the case's pinion_rpm."""
    if kind == "sinusoidal":
        with v.named({"mean_rpm": "pinion_rpm", "amplitude_rpm": "speed_amplitude_rpm", "frequency": "speed_frequency"}):
            return SpeedProfile.sinusoidal(system.pinion_rpm, params["speed_amplitude_rpm"], params["speed_frequency"])
    if record_ramp is None:
        return None
    # a bad transient is left to simulate()'s check, which names it
    if isinstance(transient, bool) or not isinstance(transient, (int, float)) or not 0 < transient < math.inf:
        return record_ramp
    (start, end), (duration,) = record_ramp.rpm, record_ramp.times
    initial = start - (end - start) * transient / duration
    if not initial > 0:
        raise ParameterError(f"start_rpm = {start}, end_rpm = {end} and transient = {transient} are out of range: the "
                             f"ramp extended back over the transient starts at {initial:.6g} rev/min at t = 0, and must "
                             f"start above 0 (shorten the transient)")
    return SpeedProfile.ramp(initial, end, transient + duration)


def _with_teeth(system: System, params: dict[str, Any]) -> System:
    """``system`` with the case's ISO 1328 errors and tip relief on both gears (what the
    case does not set stays as on the base system's gears)."""
    if not any(k in params for k in (*_ERRORS, *_RELIEF)):
        return system
    gears = [system.pair.pinion, system.pair.wheel]
    changes: list[dict[str, Any]] = [{}, {}]
    seed = params.get("error_seed")
    if "iso_grade" in params and params["iso_grade"] is None:
        if "error_seed" in params:
            raise _not_for("error_seed", seed, "iso_grade = None is ideal teeth")
        changes = [{"errors": None}, {"errors": None}]
    elif "iso_grade" in params:
        with v.named({"grade": "iso_grade", "seed": "error_seed"}):
            # one ToothErrors on both gears: the pair draws the wheel's as gear 1, independently
            errors = ToothErrors.iso1328(params["iso_grade"], 0 if seed is None else seed)
        changes = [{"errors": errors}, {"errors": errors}]
    elif "error_seed" in params:
        if all(g.errors is None for g in gears):
            raise _not_for("error_seed", seed, "the base system's gears are ideal: give iso_grade")
        with v.named({"seed": "error_seed"}):
            changes = [{} if g.errors is None else {"errors": replace(g.errors, seed=seed)} for g in gears]
    relief = {field: params[k] for k, field in _RELIEF.items() if k in params}
    if relief:
        with v.named({"shape": "relief_shape"}):
            for g, c in zip(gears, changes):
                c["modification"] = replace(g.modification or ToothModification(), **relief)
    return system.replace(pair=GearPair(*(replace(g, **c) for g, c in zip(gears, changes))))


def _crack(params: dict[str, Any], system: System) -> Crack:
    """The case's crack, checked on its tooth here (a depth that leaves no ligament, such as
    2.0 for 2 mm, would otherwise fail only when its case runs, after others have)."""
    with v.named({**_CRACK_NAMES, "tooth": "crack_tooth"}):
        crack = Crack(**{_CRACK[k]: x for k, x in params.items() if k in _CRACK})
        crack.check_tooth(system.pair)
    with v.named(_CRACK_NAMES):  # not "tooth": the depth's message says the crack would run through it
        crack.resolve(system.pair, system.root_model)
    return crack


def _fault(params: dict[str, Any], pair: GearPair) -> tuple[Any, ...]:
    """The case's fault besides the crack, as ``faults=`` of :func:`simulate` takes it, checked
    on the pair."""
    kind = params.get("fault", "none")
    v.choice("fault", kind, tuple(_FAULTS))
    sizes = _FAULTS[kind]
    for name in _FAULT[1:]:
        if name in params and name not in sizes and (kind == "none" or name not in ("fault_tooth", "fault_gear")):
            raise _not_for(name, params[name], f"fault = {kind!r}" + (f" takes {', '.join(sizes)}" if sizes else ""))
    if kind == "none":
        return ()
    missing = [n for n in sizes if n not in params]
    if missing:
        raise ParameterError(f"fault = {kind!r} needs {', '.join(missing)} (m)")
    cls = {"spall": Spall, "chipped_tooth": ChippedTooth, "broken_tooth": BrokenTooth}[kind]
    where = {"tooth": params.get("fault_tooth", 0), "gear": params.get("fault_gear", "pinion")}
    with v.named(_FAULT_NAMES):
        fault = cls(**{field: params[n] for n, field in sizes.items()}, **where)
        fault.check_on(pair)
    return (fault,)


def _resolve(base: System, index: int, params: dict[str, Any], features: Features, keep_signals: bool) -> _Case:
    unknown = [k for k in params if k not in PARAMETERS]
    if unknown:
        raise ParameterError(f"{unknown[0]!r} is not a sweep parameter; valid: {', '.join(PARAMETERS)}")
    kind, record_ramp = _speed_profile(params)
    pinion_rpm = params.get("pinion_rpm")
    if record_ramp is not None:  # the features' mesh and shaft orders: the record's mean speed
        pinion_rpm = 0.5 * (record_ramp.rpm[0] + record_ramp.rpm[1])
    changes = _with_pinion_rpm(pinion_rpm, {k: x for k, x in params.items() if k in _SYSTEM})
    system = base.replace(**changes) if changes else base  # one validation per case
    system = _with_teeth(system, params)
    crack = None
    depth = params.get("crack_depth", 0.0)
    if v.real("crack_depth", depth, "a crack length >= 0 (m)") != 0:
        crack = _crack(params, system)
    faults = _fault(params, system.pair)
    sim = {k: params[k] for k in _SIMULATE if k in params}
    sim.setdefault("duration", _SIM_DEFAULTS["duration"])
    if isinstance(sim.get("outputs"), str):  # a case's value is a scalar: names separated by commas
        sim["outputs"] = tuple(n.strip() for n in sim["outputs"].split(","))
    speed = _run_speed(kind, record_ramp, params, system, sim.get("transient", _SIM_DEFAULTS["transient"]))
    job = _prepare(system, crack=crack, speed=speed, faults=faults, **sim)  # validates every simulate() argument now
    features.check(job.system, job.fs, job.count, varying_speed=speed is not None)
    if job.kept is not None and ("mesh_deflection" if features.signal == "dte" else features.signal) not in job.kept.names:
        raise ParameterError(f"outputs = {params['outputs']!r} does not keep {features.signal!r}, the signal the features are "
                             "computed from")
    meas = {k: params.get(k, d) for k, d in _MEASURE.items()}
    for name in ("transfer_frequency", "transfer_damping"):
        if meas[name] is not None:
            meas[name] = v.positive(name, meas[name], "Hz" if name == "transfer_frequency" else "dimensionless")
    if meas["transfer_frequency"] is not None and meas["transfer_frequency"] >= job.fs / 2:
        raise ParameterError(f"transfer_frequency = {meas['transfer_frequency']} is out of range: below fs/2 = {job.fs / 2} Hz")
    if v.real("noise_level", meas["noise_level"], "a number >= 0") < 0:
        raise ParameterError(f"noise_level = {meas['noise_level']} is out of range: a number >= 0")
    if meas["noise_seed"] is not None:
        v.integer("noise_seed", meas["noise_seed"], 0)
    sim_args = {"system": system, "crack": crack, "speed": speed, "faults": faults, **sim}
    from .. import __version__

    spec: dict[str, Any] = {
        "system": system.to_dict(),
        "crack": None if crack is None else {f.name: getattr(crack, f.name) for f in fields(crack)},
        "simulate": {k: sim.get(k, _SIM_DEFAULTS[k]) for k in _SIMULATE},
        "measure": meas,
        "features": features.to_dict(),
        "keep_signals": keep_signals,
        "gearsim": __version__,
    }
    if speed is not None:  # only then: the keys of constant-speed cases stay those stored before profiles
        spec["speed"] = speed.to_dict()
    if faults:  # likewise for the cases without faults
        spec["faults"] = [f.to_dict() for f in faults]
    key = hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()
    if meas["noise_seed"] is None:  # reproducible noise without a seed: one from the case itself
        meas["noise_seed"] = int(key[:15], 16)
    return _Case(index, params, sim_args, meas, key, job)


def _cost(case: _Case) -> float:
    """Relative cost of a case: the mesh periods it integrates (steps scale with them)."""
    sim = case.simulate
    span = sim.get("duration", _SIM_DEFAULTS["duration"]) + sim.get("transient", _SIM_DEFAULTS["transient"])
    return float(span * sim["system"].mesh_frequency)


def _label(case: _Case) -> str:
    shown = ", ".join(f"{k}={x!r}" for k, x in case.parameters.items())
    return f"case {case.index} ({shown})" if shown else f"case {case.index}"
