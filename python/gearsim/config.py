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

    [wheel]             # as [pinion]; teeth = 30 for the paper's wheel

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

    [crack]             # a root crack (omit the section for a healthy pair)
    depth = 2e-3            # m from the root (q1 + q2), or q2 = 0.8e-3 for a stage-2 depth
    angle_deg = 45          # or angle in rad
    tooth = 0
    gear = "pinion"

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

Every error is a :class:`gearsim.errors.ConfigError` whose message is one line naming the file
and the key; the command line turns it into exit status 2.

Examples
--------
>>> import pathlib, tempfile, gearsim.config as gc
>>> p = pathlib.Path(tempfile.mkdtemp()) / "run.toml"
>>> _ = p.write_text('[system]\\nmotor_torque = 10.0\\n[simulate]\\nduration = 0.01\\n')
>>> cfg = gc.load_config(p)
>>> cfg.system.motor_torque, cfg.system.pair.pinion.teeth, cfg.simulate["duration"]
(10.0, 25, 0.01)
>>> _ = p.write_text('[pinion]\\nteth = 25\\n')
>>> gc.load_config(p)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
gearsim.errors.ConfigError: ...run.toml: unknown key [pinion] teth; valid keys: teeth, module, ...
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args, get_origin

from .stiffness.crack import Crack
from ._validate import OPTIONS
from .errors import ConfigError, GearsimError
from .stiffness.geometry import Gear, GearPair
from .dynamics.system import System

__all__ = ["RunConfig", "load_config", "read_pair", "read_system", "read_toml"]

_SIMULATE = {"duration": float, "fs": float, "transient": float, "rtol": float, "atol": float,
             "output": ("points", "measured"), "method": OPTIONS["method"], "max_steps": int,
             "outputs": list}
_STIFFNESS = {"points_per_mesh": int, "root_model": OPTIONS["root_model"]}
_CRACK = {"depth": float, "q2": float, "angle": float, "angle_deg": float, "tooth": int,
          "gear": OPTIONS["gear"]}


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


_GEAR = {**_schema(Gear), "pressure_angle_deg": float}
_SYSTEM = {**_schema(System, skip=("pair",)), "pinion_rpm": float}
_SECTIONS = {"pinion": _GEAR, "wheel": _GEAR, "system": _SYSTEM, "crack": _CRACK, "simulate": _SIMULATE,
             "stiffness": _STIFFNESS}


@dataclass(frozen=True)
class RunConfig:
    """A parsed configuration: the :class:`~gearsim.System` (its ``pair`` from [pinion] and
    [wheel]), an optional :class:`~gearsim.Crack`, and the keyword arguments of
    :func:`gearsim.simulate` and :func:`gearsim.mesh_stiffness`."""

    system: System
    crack: Crack | None
    simulate: dict[str, Any] = field(default_factory=dict)
    stiffness: dict[str, Any] = field(default_factory=dict)
    source: str = ""


def _check_type(where: str, key: str, value: Any, expected: Any) -> Any:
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


def _section(path: str, name: str, table: Any) -> dict[str, Any]:
    where = f"{_at(path)}[{name}]"
    if not isinstance(table, dict):
        raise ConfigError(f"{_at(path)}{name} must be a table ([{name}]), got {table!r}")
    schema = _SECTIONS[name]
    out = {}
    for key, value in table.items():
        if key not in schema:
            raise ConfigError(f"{_at(path)}unknown key [{name}] {key}; valid keys: {', '.join(schema)}")
        out[key] = _check_type(where, key, value, schema[key])
    return out


def _build(path: str, name: str, make: Any, values: dict[str, Any]) -> Any:
    try:
        return make(**values)
    except GearsimError as e:
        raise ConfigError(f"{_at(path)}[{name}] {e}") from None
    except TypeError as e:  # a required key is missing
        raise ConfigError(f"{_at(path)}[{name}] {e}") from None


def _gear(path: str, name: str, values: dict[str, Any], default: Gear) -> Gear:
    if not values:
        return default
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
    for name in data:
        if name not in _SECTIONS:
            raise ConfigError(f"{where}: unknown section [{name}]; valid sections: {', '.join(_SECTIONS)}")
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
    return RunConfig(system=system, crack=crack, simulate=sec["simulate"], stiffness=sec["stiffness"], source=where)
