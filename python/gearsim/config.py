"""TOML run configurations for ``gearsim simulate`` and ``gearsim stiffness``.

The format (SI units; every section and key optional; a missing gear is the paper's)::

    [pinion]            # gearsim.Gear fields
    teeth = 25
    module = 2e-3           # m
    face_width = 0.02       # m
    bore_radius = 0.01      # m
    pressure_angle_deg = 20 # or pressure_angle in rad
    youngs_modulus = 2.0e11 # Pa
    poisson_ratio = 0.3
    # addendum_coefficient, dedendum_coefficient, tip_radius_coefficient

    [pinion.modification]   # tip and root relief of the pinion's teeth: gearsim.ToothModification
    tip_relief = 3e-6       # m at the tip, along the line of action
    tip_relief_length = 3.7e-3  # m along the line of action
    shape = "linear"        # or "parabolic"; root_relief, root_relief_length (m) likewise

    [pinion.errors]     # manufacturing errors of the pinion's teeth: gearsim.ToothErrors
    iso1328 = 6             # ISO 1328-1:2013 class 1-11, drawn from seed (rounded = true)
    seed = 0
    # or explicit, instead of iso1328 (m): profile_slope, profile_form, single_pitch = a
    # tolerance (3e-6) or one value per tooth ([...]), runout = 10e-6 or [10e-6, 0.3] (F_r m,
    # phase rad); seed draws what is not given per tooth

    [wheel]             # as [pinion]; teeth = 30 for the paper's wheel; [wheel.modification]
                        # and [wheel.errors] as the pinion's. Without geometry keys the
                        # paper's gear takes the modification and errors

    [system]            # gearsim.System fields (the pair comes from [pinion] and [wheel])
    pinion_rpm = 2400       # or pinion_speed in rad/s
    density = 7850.0        # kg/m^3 of the gear bodies: masses and inertias are derived
                            # from the gears, except for the paper's pair in steel, which
                            # keeps the paper's (see gearsim.System, docs/dynamics.md §11)
    # pinion_mass = 0.49    # kg; wheel_mass, pinion_inertia, wheel_inertia (kg m^2): override
    motor_torque = 20.0     # N m
    friction_coefficient = 0.06
    backlash = 0.0          # half gap, m
    # mesh_damping = "proportional", mesh_damping_ratio = 0.07, ... (see gearsim.System)
    # torque_fluctuation = [[2.0, 40.0, 0.0]]  # motor torque ripple: [amplitude N m,
    #                                          # frequency Hz, phase rad] per line
    # transmission_error = [[1e-6, 1, 0.0]]    # imposed TE: [amplitude m, harmonic, phase rad]

    [crack]             # a root crack (omit the section for a healthy pair)
    depth = 2e-3            # m from the root (q1 + q2), or q2 = 0.8e-3 for a stage-2 depth
    angle_deg = 45          # or angle in rad
    tooth = 0
    gear = "pinion"

    [[fault]]           # one table per fault (repeat it): gearsim.Spall, ChippedTooth, BrokenTooth
    kind = "spall"          # "spall" (the keys below), "chipped_tooth" (height, m) or "broken_tooth"
    position = 7.5e-3       # m from N1 along the line of action (MeshStiffness.contact_position)
    length = 1e-3           # m along the line of action
    width = 5e-3            # m of face width
    depth = 20e-6           # m
    tooth = 0
    gear = "pinion"

    [speed]             # a varying nominal pinion speed (replaces pinion_rpm): gearsim.SpeedProfile
    kind = "ramp"           # constant (rpm), ramp (start_rpm, end_rpm, duration),
    start_rpm = 1200        # sinusoidal (mean_rpm, amplitude_rpm, frequency Hz) or
    end_rpm = 2400          # table (times, rpm: lists); speeds in rev/min
    duration = 0.25         # s from t = 0, the transient included

    [simulate]          # gearsim.simulate keywords
    duration = 0.15         # s
    fs = 20000.0            # Hz
    transient = 0.1         # s
    rtol = 1e-8
    output = "points"       # or "measured"
    method = "auto"
    # outputs = ["y_p_acc"]  # keep only these signals (default: every signal)

    [stiffness]         # gearsim.mesh_stiffness keywords
    points_per_mesh = 500
    root_model = "block"

Each table goes to the constructor named beside it, which checks the values (the ranges and
their messages are the kernel's). Every error is a :class:`gearsim.errors.ConfigError` whose
message is one line naming the file and the key (an unknown key is refused, with the valid
ones); the command line turns it into exit status 2.

Examples
--------
>>> import pathlib, tempfile, gearsim.config as gc
>>> p = pathlib.Path(tempfile.mkdtemp()) / "run.toml"
>>> _ = p.write_text('[system]\\nmotor_torque = 10.0\\n[simulate]\\nduration = 0.01\\n')
>>> cfg = gc.load_config(p)
>>> cfg.system.motor_torque, cfg.system.pair.pinion.teeth, cfg.simulate["duration"]
(10.0, 25, 0.01)
>>> _ = p.write_text('[[fault]]\\nkind = "broken_tooth"\\ntooth = 3\\n[speed]\\nkind = "constant"\\nrpm = 1200\\n')
>>> cfg = gc.load_config(p)
>>> cfg.faults, cfg.speed.rpm
((BrokenTooth(tooth=3, gear='pinion'),), (1200.0,))
>>> _ = p.write_text('[pinion]\\nteth = 25\\n')
>>> gc.load_config(p)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
gearsim.errors.ConfigError: ...run.toml: unknown key [pinion] teth; valid keys: teeth, module, ...
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import tomllib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args, get_origin

from . import _validate as v
from ._validate import OPTIONS
from .dynamics.speed import _KINDS as _SPEED_KINDS
from .dynamics.speed import SpeedProfile
from .dynamics.system import _TRIPLES, System
from .errors import ConfigError, GearsimError
from .stiffness.crack import Crack
from .stiffness.faults import BrokenTooth, ChippedTooth, Fault, Spall
from .stiffness.geometry import Gear, GearPair
from .stiffness.modification import ToothModification
from .stiffness.tooth_errors import ToothErrors

__all__ = ["RunConfig", "load_config", "read_pair", "read_system", "read_toml"]

_SIMULATE = {"duration": float, "fs": float, "transient": float, "rtol": float, "atol": float,
             "output": ("points", "measured"), "method": OPTIONS["method"], "max_steps": int,
             "outputs": list}
_STIFFNESS = {"points_per_mesh": int, "root_model": OPTIONS["root_model"]}
_CRACK = {"depth": float, "q2": float, "angle": float, "angle_deg": float, "tooth": int,
          "gear": OPTIONS["gear"]}
#: A value whose type the constructor it goes to checks (a tolerance or one value per tooth,
#: a list of triples, a speed table).
_GIVEN = object()


def _schema(cls: type, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    out: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if not f.init or f.name in skip or f.name.startswith("_"):
            continue
        t = hints[f.name]
        # the kernel's names for its options (the Literal hints are tested against them)
        out[f.name] = OPTIONS.get(f.name, get_args(t)) if get_origin(t) is Literal else t
    return out


# a gear's modification and errors are sub-tables ([pinion.modification], [pinion.errors])
_GEAR = {**_schema(Gear), "pressure_angle_deg": float, "modification": dict, "errors": dict}
_SYSTEM = {**_schema(System, skip=("pair",)), "pinion_rpm": float, **dict.fromkeys(_TRIPLES, _GIVEN)}
_SECTIONS = {"pinion": _GEAR, "wheel": _GEAR, "system": _SYSTEM, "crack": _CRACK, "simulate": _SIMULATE,
             "stiffness": _STIFFNESS}
_MODIFICATION = _schema(ToothModification)
_ERRORS = {"iso1328": int, "seed": int, "rounded": bool, "profile_slope": _GIVEN, "profile_form": _GIVEN,
           "single_pitch": _GIVEN, "runout": _GIVEN}
#: Each fault's kind (its class's own name for it) and class; a crack has its own [crack].
_FAULTS: dict[str, type[Fault]] = {c.kind: c for c in (Spall, ChippedTooth, BrokenTooth)}
#: Each speed profile's constructor keywords (a table's are lists).
_SPEED = {kind: {p: (_GIVEN if kind == "table" else float) for p in inspect.signature(getattr(SpeedProfile, kind)).parameters}
          for kind in _SPEED_KINDS}


@dataclass(frozen=True)
class RunConfig:
    """A parsed configuration: the :class:`~gearsim.System` (its ``pair`` from [pinion] and
    [wheel], with their modifications and errors), an optional :class:`~gearsim.Crack`, the
    other faults, an optional :class:`~gearsim.SpeedProfile`, and the keyword arguments of
    :func:`gearsim.simulate` and :func:`gearsim.mesh_stiffness`."""

    system: System
    crack: Crack | None
    simulate: dict[str, Any] = field(default_factory=dict)
    stiffness: dict[str, Any] = field(default_factory=dict)
    source: str = ""
    #: The [[fault]] tables, for ``faults=`` of :func:`gearsim.simulate` and
    #: :func:`gearsim.mesh_stiffness`.
    faults: tuple[Fault, ...] = ()
    #: The [speed] table, for ``speed=`` of :func:`gearsim.simulate`.
    speed: SpeedProfile | None = None


def _check_type(where: str, key: str, value: Any, expected: Any) -> Any:
    if expected is _GIVEN:
        return value
    if expected is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where} {key} must be a table ({where.rsplit('[', 1)[-1][:-1]}.{key}), got {value!r}")
        return value
    if isinstance(expected, tuple):
        if not isinstance(value, str) or value not in expected:
            raise ConfigError(f"{where} {key} = {value!r} is not one of {', '.join(map(repr, expected))}")
        return value
    if expected is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} {key} must be true or false, got {value!r}")
        return value
    if expected is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} {key} must be an integer, got {value!r}")
        return value
    if expected is list:  # of strings (the names themselves are checked by the function they go to)
        if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
            raise ConfigError(f"{where} {key} must be a list of strings, got {value!r}")
        return tuple(value)
    if expected is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where} {key} must be a number, got {value!r}")
        return float(value)
    raise ConfigError(f"{where} {key}: unsupported type")  # pragma: no cover - schema is fixed


def _at(path: str) -> str:
    # Messages start with the file; the sweep's reader leaves it to its caller.
    return f"{path}: " if path else ""


def _table(path: str, label: str, table: Any, schema: dict[str, Any]) -> dict[str, Any]:
    """The keys of the table ``label`` (as the file writes it: ``[pinion]``), each known and of
    its type."""
    out = {}
    for key, value in table.items():
        if key not in schema:
            raise ConfigError(f"{_at(path)}unknown key {label} {key}; valid keys: {', '.join(schema)}")
        out[key] = _check_type(f"{_at(path)}{label}", key, value, schema[key])
    return out


def _section(path: str, name: str, table: Any, schema: dict[str, Any] | None = None) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise ConfigError(f"{_at(path)}{name} must be a table ([{name}]), got {table!r}")
    return _table(path, f"[{name}]", table, _SECTIONS[name] if schema is None else schema)


def _build(path: str, name: str, make: Any, values: dict[str, Any]) -> Any:
    label = name if name.startswith("[") else f"[{name}]"
    try:
        return make(**values)
    except GearsimError as e:
        raise ConfigError(f"{_at(path)}{label} {e}") from None
    except TypeError as e:  # a required key is missing
        raise ConfigError(f"{_at(path)}{label} {e}") from None


def _named(make: Any, names: dict[str, str]) -> Any:
    """``make`` with its errors' parameters under the file's names ({kernel's: file's})."""
    def call(**kwargs: Any) -> Any:
        with v.named(names):
            return make(**kwargs)

    return call


def _teeth(path: str, name: str, values: dict[str, Any]) -> dict[str, Any]:
    """The gear's [name.modification] and [name.errors] sub-tables as Gear keywords."""
    out: dict[str, Any] = {}
    if "modification" in values:
        label = f"{name}.modification"
        out["modification"] = _build(path, label, ToothModification,
                                     _section(path, label, values.pop("modification"), _MODIFICATION))
    if "errors" in values:
        label = f"{name}.errors"
        errors = _section(path, label, values.pop("errors"), _ERRORS)
        if "iso1328" in errors:  # ToothErrors.iso1328: the amplitudes from the class
            errors["grade"] = errors.pop("iso1328")
        out["errors"] = _build(path, label, _named(ToothErrors, {"grade": "iso1328"}), errors)
    return out


def _gear(path: str, name: str, values: dict[str, Any], default: Gear) -> Gear:
    teeth = _teeth(path, name, values)
    if not values:
        return _build(path, name, lambda **kw: dataclasses.replace(default, **kw), teeth) if teeth else default
    values.update(teeth)
    if "pressure_angle_deg" in values:
        if "pressure_angle" in values:
            raise ConfigError(f"{_at(path)}[{name}] give pressure_angle (rad) or pressure_angle_deg, not both")
        values["pressure_angle"] = math.radians(values.pop("pressure_angle_deg"))
    for key in ("teeth", "module", "face_width", "bore_radius"):
        if key not in values:
            raise ConfigError(f"{_at(path)}[{name}] missing key {key} (a gear needs teeth, module, face_width and "
                              f"bore_radius)")
    return _build(path, name, Gear, values)


def read_pair(tables: dict[str, Any], source: str = "") -> GearPair:
    """The gear pair of a configuration's ``[pinion]`` and ``[wheel]`` tables (keys in the
    module docstring; the paper's gear where a table is absent): the one reader of
    ``gearsim simulate``, ``gearsim stiffness`` and ``gearsim sweep``.

    Parameters
    ----------
    tables : dict
        The parsed TOML file (other tables are ignored).
    source : str
        The file, put in front of error messages (none when empty).

    Raises
    ------
    gearsim.errors.ConfigError
        Unknown key, wrong type, missing key, or gears that are invalid or do not mesh.

    Examples
    --------
    >>> from gearsim.config import read_pair
    >>> pair = read_pair({"pinion": {"teeth": 20, "module": 3e-3, "face_width": 0.025, "bore_radius": 0.01},
    ...                   "wheel": {"teeth": 40, "module": 3e-3, "face_width": 0.025, "bore_radius": 0.02}})
    >>> pair.pinion.teeth, pair.wheel.teeth, pair.wheel.pitch_radius
    (20, 40, 0.06)
    >>> read_pair({"pinion": {"teth": 20}}, "gears.toml")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gearsim.errors.ConfigError: gears.toml: unknown key [pinion] teth; valid keys: teeth, module, ...
    """
    paper = GearPair.paper()
    gears = {name: _gear(source, name, _section(source, name, tables.get(name, {})), default)
             for name, default in (("pinion", paper.pinion), ("wheel", paper.wheel))}
    return _build(source, "pinion/wheel", GearPair, gears)


def read_system(tables: dict[str, Any], pair: GearPair, source: str = "") -> System:
    """The :class:`~gearsim.System` of a configuration's ``[system]`` table on ``pair``: the one
    reader of ``gearsim simulate``, ``gearsim stiffness`` and ``gearsim sweep``, so that a bad
    value gets the same message under every command. ``pinion_rpm`` goes to
    :meth:`System.paper`, which owns its conversion.

    Parameters
    ----------
    tables : dict
        The parsed TOML file (other tables are ignored).
    pair : GearPair
        The gears, from :func:`read_pair`.
    source : str
        The file, put in front of error messages (none when empty).

    Raises
    ------
    gearsim.errors.ConfigError
        Unknown key, wrong type, or a value out of range, named as written in the file.

    Examples
    --------
    >>> from gearsim.config import read_pair, read_system
    >>> tables = {"system": {"pinion_rpm": 3000, "motor_torque": 10.0}}
    >>> read_system(tables, read_pair(tables)).mesh_frequency
    1250.0
    >>> read_system({"system": {"pinion_rpm": float("inf")}}, read_pair({}), "run.toml")
    Traceback (most recent call last):
    ...
    gearsim.errors.ConfigError: run.toml: [system] pinion_rpm = inf is out of range: a finite number > 0 (rev/min)
    """
    table = tables.get("system", {})
    if isinstance(table, dict) and "pair" in table:
        raise ConfigError(f"{_at(source)}[system] pair: give the gears as [pinion] and [wheel] tables")
    return _build(source, "system", System.paper, {"pair": pair, **_section(source, "system", table)})


def read_toml(path: str | Path) -> dict[str, Any]:
    """The tables of a TOML file; :class:`~gearsim.errors.ConfigError` (without the file name,
    which callers put in front) when it is missing, unreadable or not TOML.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from gearsim.config import read_toml
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.toml"
    >>> _ = p.write_text("[system]\\nmotor_torque = 10.0\\n")
    >>> read_toml(p)
    {'system': {'motor_torque': 10.0}}
    >>> read_toml(p.with_name("missing.toml"))
    Traceback (most recent call last):
    ...
    gearsim.errors.ConfigError: config file not found
    """
    try:
        return tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError("config file not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"cannot read the config file ({e})") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"not valid TOML ({e})") from None


def _faults(path: str, tables: dict[str, Any], pair: GearPair) -> tuple[Fault, ...]:
    """The [[fault]] tables as faults, each checked on ``pair``."""
    items = tables.get("fault", [])
    if not isinstance(items, list) or not all(isinstance(t, dict) for t in items):
        raise ConfigError(f"{_at(path)}fault must be an array of tables ([[fault]] per fault), got {items!r}")
    out = []
    for i, table in enumerate(items):
        label = f"[[fault]] {i}"  # the i-th [[fault]] of the file, from 0
        kind = table.get("kind")
        if kind not in _FAULTS:
            got = "missing key kind (one of" if kind is None else f"kind = {kind!r} is not one of"
            raise ConfigError(f"{_at(path)}{label} {got} {', '.join(map(repr, _FAULTS))}"
                              f"{')' if kind is None else ''}; a crack goes in [crack]")
        cls = _FAULTS[kind]
        values = _table(path, label, table, {"kind": tuple(_FAULTS), **_schema(cls)})
        del values["kind"]
        sizes = [f.name for f in dataclasses.fields(cls) if f.default is dataclasses.MISSING]
        missing = [k for k in sizes if k not in values]
        if missing:
            raise ConfigError(f"{_at(path)}{label} kind = {kind!r} needs {', '.join(sizes)} (m): missing {', '.join(missing)}")
        # the kernel names a size after its class ("Spall depth"): the file calls it depth
        names = {f"{cls.__name__} {k}": k for k in sizes}
        fault = _build(path, label, _named(cls, names), values)
        _build(path, label, _named(fault.check_on, names), {"pair": pair})
        out.append(fault)
    return tuple(out)


def _speed(path: str, tables: dict[str, Any]) -> SpeedProfile | None:
    """The [speed] table as the :class:`~gearsim.SpeedProfile` its ``kind`` constructor builds."""
    if "speed" not in tables:
        return None
    table = tables["speed"]
    if not isinstance(table, dict):
        raise ConfigError(f"{_at(path)}speed must be a table ([speed]), got {table!r}")
    kind = table.get("kind")
    if kind not in _SPEED:
        choices = ", ".join(map(repr, _SPEED))
        got = f"missing key kind (one of {choices})" if kind is None else f"kind = {kind!r} is not one of {choices}"
        raise ConfigError(f"{_at(path)}[speed] {got}")
    values = _table(path, "[speed]", table, {"kind": tuple(_SPEED), **_SPEED[kind]})
    del values["kind"]
    missing = [k for k in _SPEED[kind] if k not in values]
    if missing:
        raise ConfigError(f"{_at(path)}[speed] kind = {kind!r} needs {', '.join(_SPEED[kind])}: missing {', '.join(missing)}")
    return _build(path, "speed", getattr(SpeedProfile, kind), values)


def load_config(path: str | Path) -> RunConfig:
    """Read and validate a TOML run configuration (format in the module docstring).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    RunConfig

    Raises
    ------
    gearsim.errors.ConfigError
        Missing or unreadable file, TOML syntax error, unknown section or key, wrong type,
        value out of range; the message is one line naming the key.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from gearsim.config import load_config
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "run.toml"
    >>> _ = p.write_text('[crack]\\nq2 = 0.8e-3\\n[simulate]\\nduration = 0.1\\noutput = "measured"\\n')
    >>> cfg = load_config(p)
    >>> round(cfg.crack.q2(cfg.system.pair), 6), cfg.simulate["output"]
    (0.0008, 'measured')
    """
    p = Path(path)
    where = str(p)
    try:
        data = read_toml(p)
    except ConfigError as e:
        raise ConfigError(f"{where}: {e}") from None
    sections = (*_SECTIONS, "fault", "speed")
    for name in data:
        if name not in sections:
            raise ConfigError(f"{where}: unknown section [{name}]; valid sections: {', '.join(sections)}")
    pair = read_pair(data, where)
    sec = {name: _section(where, name, data.get(name, {})) for name in _SECTIONS}
    system = read_system(data, pair, where)
    crack = None
    if "crack" in data:
        c = sec["crack"]
        if ("depth" in c) == ("q2" in c):
            raise ConfigError(f"{where}: [crack] give exactly one of depth (m from the root) or q2 (stage-2 depth, m)")
        if "angle_deg" in c:
            if "angle" in c:
                raise ConfigError(f"{where}: [crack] give angle (rad) or angle_deg, not both")
            c["angle"] = math.radians(c.pop("angle_deg"))
        if "q2" in c:
            crack = _build(where, "crack", Crack.stage2, c)
        else:
            crack = _build(where, "crack", Crack, c)
        try:
            crack.resolve(pair)
        except GearsimError as e:
            raise ConfigError(f"{where}: [crack] {e}") from None
    return RunConfig(system=system, crack=crack, simulate=sec["simulate"], stiffness=sec["stiffness"], source=where,
                     faults=_faults(where, data, pair), speed=_speed(where, data))
