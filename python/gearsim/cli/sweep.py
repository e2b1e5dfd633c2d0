"""``gearsim sweep CONFIG.toml --store DIR [--scheduler ADDRESS]``: a sweep described by a
TOML file, run locally or on a Dask scheduler, into a resumable store.

The file (every table but one of ``[grid]`` / ``[[cases]]`` optional)::

    [pinion]              # the gears, as in gearsim.config (the paper's gear where absent)
    teeth = 20
    module = 3e-3           # m
    face_width = 0.025      # m
    bore_radius = 0.01      # m

    [wheel]
    teeth = 40
    module = 3e-3
    face_width = 0.025
    bore_radius = 0.02

    [system]              # fields of System.paper() to change (and pinion_rpm)
    motor_torque = 20.0
    density = 7850.0        # kg/m^3: masses and inertias derived from the gears (gearsim.System)

    [grid]                # name = value or [values]: the Cartesian product (gearsim.sweep)
    crack_depth = [0.0, 1.0e-3]
    pinion_rpm = [1800.0, 2400.0]
    iso_grade = [5, 7]      # ISO 1328 errors on both gears (leave it out for the gears as given)
    duration = 0.1

    # or, instead of [grid], one table per case:
    # [[cases]]
    # crack_depth = 1.0e-3

    [features]            # fields of gearsim.Features
    indicators = ["rms", "kurtosis", "fm4"]
    bands = [[0.0, 1500.0], [1500.0, 5000.0]]

    [sweep]
    batch_size = 16
    keep_signals = false

A bad file stops with a one-line message naming the key and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .. import _validate as v
from ..errors import ConfigError, GearsimError, ParameterTypeError, SweepError

_TABLES = ("pinion", "wheel", "system", "grid", "cases", "features", "sweep")
_SWEEP_KEYS = ("batch_size", "keep_signals", "n_threads")


def register(sub: Any) -> None:
    """Add the ``sweep`` subcommand to the ``gearsim`` parser's subparsers."""
    p = sub.add_parser("sweep", help="run a parameter sweep described by a TOML file into a resumable store")
    p.add_argument("config", type=Path, help="the sweep's TOML file")
    p.add_argument("--store", type=Path, required=True, help="Zarr directory of the results (resumed when it exists)")
    p.add_argument("--scheduler", help="address of a Dask scheduler, e.g. tcp://host:8786 (default: this machine)")
    p.set_defaults(func=main_sweep)


def _table(config: dict[str, Any], name: str) -> dict[str, Any]:
    value = config.get(name, {})
    if not isinstance(value, dict):
        raise ConfigError(f"{name}: must be a table ([{name}])")
    return value


def load_config(path: Path) -> dict[str, Any]:
    """The keyword arguments of :func:`gearsim.sweep` described by the TOML file ``path``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from gearsim.cli.sweep import load_config
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "sweep.toml"
    >>> _ = p.write_text("[grid]\\ncrack_depth = [0.0, 1e-3]\\nduration = 0.05\\n[sweep]\\nbatch_size = 4\\n")
    >>> kwargs = load_config(p)
    >>> kwargs["grid_or_cases"], kwargs["batch_size"]
    ({'crack_depth': [0.0, 0.001], 'duration': 0.05}, 4)
    """
    from ..features import Features

    from ..config import read_pair, read_system, read_toml

    config = read_toml(path)
    for key in config:
        if key not in _TABLES:
            raise ConfigError(f"{key}: unknown table; valid: {', '.join(_TABLES)}")
    if ("grid" in config) == ("cases" in config):
        raise ConfigError("grid: give exactly one of [grid] and [[cases]]")
    # the readers of gearsim.config (those of `gearsim simulate`); the caller names the file
    base = read_system(config, read_pair(config))
    if "grid" in config:
        cases: Any = _table(config, "grid")
    else:
        cases = config["cases"]
        if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
            raise ConfigError("cases: must be an array of tables ([[cases]])")
    feats = dict(_table(config, "features"))
    for name in ("indicators", "lines"):
        if name in feats:
            feats[name] = tuple(feats[name]) if isinstance(feats[name], list) else feats[name]
    if "bands" in feats and isinstance(feats["bands"], list):
        feats["bands"] = tuple(tuple(b) if isinstance(b, list) else b for b in feats["bands"])
    if "custom" in feats:
        raise ConfigError("features.custom: a Python function, not available from a file")
    try:
        features = Features(**feats)
    except (GearsimError, ValueError) as e:  # before TypeError: ParameterTypeError is both
        raise ConfigError(f"features: {e}") from None
    except TypeError as e:
        bad = str(e).rsplit(" ", 1)[-1].strip("'")
        raise ConfigError(f"features.{bad}: not a Features field") from None
    options = _table(config, "sweep")
    for key, value in options.items():
        if key not in _SWEEP_KEYS:
            raise ConfigError(f"sweep.{key}: unknown key; valid: {', '.join(_SWEEP_KEYS)}")
        try:
            if key == "keep_signals" and not isinstance(value, bool):
                raise ParameterTypeError(f"keep_signals must be true or false, got {value!r}")
            if key != "keep_signals":
                v.integer(key, value, 1)
        except GearsimError as e:
            raise ConfigError(f"sweep.{key}: {e}") from None
    return {"base_system": base, "grid_or_cases": cases, "features": features, **options}


def main_sweep(args: argparse.Namespace) -> int:
    """Run ``gearsim sweep``; returns the exit status (0 done, 1 some cases failed, 2 bad
    input)."""
    from ..sweep.store import Store
    from ..sweep import sweep

    def fail(msg: str) -> int:
        print(f"gearsim sweep: {args.config}: {msg}", file=sys.stderr)
        return 2

    try:
        kwargs = load_config(args.config)
    except ConfigError as e:
        return fail(str(e))
    client = None
    try:
        if args.scheduler:
            try:
                from distributed import Client
            except ImportError:
                return fail('--scheduler needs dask.distributed: pip install "gearsim[dask]"')
            try:
                client = Client(args.scheduler)
            except (OSError, TimeoutError) as e:
                return fail(f"--scheduler {args.scheduler}: cannot connect ({e})")
        try:
            before = len(Store(args.store)) if (Path(args.store) / "zarr.json").exists() else 0
        except (GearsimError, OSError, ValueError) as e:
            return fail(f"--store {args.store}: {e}")
        ds = sweep(store=str(args.store), client=client, **kwargs)
    except SweepError as e:
        print(f"gearsim sweep: {e}", file=sys.stderr)
        return 1
    except ImportError as e:
        return fail(str(e))
    except (GearsimError, TypeError, ValueError) as e:
        # load_config gave either a grid (a dict) or cases (a list): no need to read the file again
        return fail(f"{'grid' if isinstance(kwargs['grid_or_cases'], dict) else 'cases'}: {e}")
    finally:
        if client is not None:
            client.close()
    new = len(Store(args.store)) - before
    n = ds.sizes["case"]
    print(f"gearsim sweep: {n} cases in {args.store} ({new} new); read them with gearsim.open_sweep({str(args.store)!r})")
    return 0
