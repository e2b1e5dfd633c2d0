"""The cases of a sweep: the parameters a grid may vary, and each case resolved once into the
system, crack and simulate arguments it runs with, its key in a store and its cost."""

from __future__ import annotations

import hashlib
import inspect
import itertools
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .. import _validate as v
from ..stiffness.crack import Crack
from ..dynamics.simulation import _prepare, simulate
from ..errors import ParameterError, ParameterTypeError
from ..features import Features
from ..dynamics.system import System, _with_pinion_rpm

__all__ = ["PARAMETERS"]

_SYSTEM = tuple(f.name for f in fields(System) if f.init and f.name != "pair")
_CRACK = {"crack_depth": "depth", "crack_angle": "angle", "crack_tooth": "tooth", "crack_gear": "gear",
          "crack_measured_from": "measured_from"}
_SIMULATE = ("duration", "fs", "transient", "rtol", "atol", "method", "output", "max_steps", "outputs")
_MEASURE = {"transfer_frequency": None, "transfer_damping": 0.05, "noise_level": 0.0, "noise_seed": None}
#: Every name a sweep case may set.
PARAMETERS = _SYSTEM + ("pinion_rpm",) + tuple(_CRACK) + _SIMULATE + tuple(_MEASURE)
_SIM_DEFAULTS = {k: p.default for k, p in inspect.signature(simulate).parameters.items() if k in _SIMULATE}
_SIM_DEFAULTS["duration"] = 0.1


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
        if name in _SIMULATE:
            return self.simulate.get(name, _SIM_DEFAULTS[name])
        return self.measure[name]


def _scalar(name: str, value: Any) -> Any:
    if isinstance(value, np.generic):
        value = value.item()
    if not isinstance(value, (bool, int, float, str)):
        raise ParameterTypeError(f"{name} must be a number or a string, got {type(value).__name__} {value!r}")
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
            axes[name] = [_scalar(name, x) for x in seq]
        return [dict(zip(axes, combo)) for combo in itertools.product(*axes.values())]
    if isinstance(grid_or_cases, (str, bytes)) or not isinstance(grid_or_cases, Iterable):
        raise ParameterTypeError(f"grid_or_cases must be a dict of values or a sequence of dicts, got {type(grid_or_cases).__name__}")
    cases = []
    for i, c in enumerate(grid_or_cases):
        if not isinstance(c, Mapping):
            raise ParameterTypeError(f"case {i}: must be a dict of parameters, got {type(c).__name__}")
        cases.append({k: _scalar(f"case {i}: {k}", x) for k, x in c.items()})
    if not cases:
        raise ParameterError("grid_or_cases = [] is empty: give at least one case")
    return cases


def _resolve(base: System, index: int, params: dict[str, Any], features: Features, keep_signals: bool) -> _Case:
    unknown = [k for k in params if k not in PARAMETERS]
    if unknown:
        raise ParameterError(f"{unknown[0]!r} is not a sweep parameter; valid: {', '.join(PARAMETERS)}")
    changes = _with_pinion_rpm(params.get("pinion_rpm"), {k: x for k, x in params.items() if k in _SYSTEM})
    system = base.replace(**changes) if changes else base  # one validation per case
    crack = None
    depth = params.get("crack_depth", 0.0)
    if v.real("crack_depth", depth, "a crack length >= 0 (m)") != 0:
        crack = Crack(**{_CRACK[k]: x for k, x in params.items() if k in _CRACK})
    sim = {k: params[k] for k in _SIMULATE if k in params}
    sim.setdefault("duration", _SIM_DEFAULTS["duration"])
    if isinstance(sim.get("outputs"), str):  # a case's value is a scalar: names separated by commas
        sim["outputs"] = tuple(n.strip() for n in sim["outputs"].split(","))
    job = _prepare(system, crack=crack, **sim)  # validates every simulate() argument now
    features.check(job.system, job.fs, job.count)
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
    sim_args = {"system": system, "crack": crack, **sim}
    from .. import __version__

    spec = {
        "system": system.to_dict(),
        "crack": None if crack is None else {f.name: getattr(crack, f.name) for f in fields(crack)},
        "simulate": {k: sim.get(k, _SIM_DEFAULTS[k]) for k in _SIMULATE},
        "measure": meas,
        "features": features.to_dict(),
        "keep_signals": keep_signals,
        "gearsim": __version__,
    }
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
