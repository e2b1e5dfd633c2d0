"""The ``gearsim`` command line (also ``python -m gearsim``).

Examples
--------
Reproduce the paper (Figs. 3-18, ``summary.json``, ``report.html``)::

    gearsim paper --out results          # add --quick for the fast check

Simulate or compute the mesh stiffness of your own gears from a TOML file (format:
:mod:`gearsim.config`; examples in ``examples/``)::

    gearsim simulate examples/cracked_pinion.toml --out run.npz
    gearsim stiffness examples/paper_pair.toml --out k.npz

Run a parameter sweep described by a TOML file (see :mod:`gearsim.cli.sweep`)::

    gearsim sweep sweep.toml --store results/sweep.zarr

Exit status: 0 on success, 2 on a bad command line or configuration (one-line message on
stderr naming the key), 1 when a run fails, 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gearsim", description="Spur gear vibration and crack detection.")
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="reproduce the paper: Figs. 3-18, summary.json and report.html")
    paper.add_argument("--out", type=Path, default=Path("results"), help="output directory (default: results)")
    paper.add_argument("--quick", action="store_true", help="shorter records, coarser grids (under a minute)")
    simulate = sub.add_parser("simulate", help="simulate the gear pair of a TOML config, write an .npz")
    simulate.add_argument("config", type=Path, help="TOML file (see gearsim.config)")
    simulate.add_argument("--out", type=Path, required=True, help="output .npz (read back with gearsim.load)")
    stiffness = sub.add_parser("stiffness", help="mesh stiffness of the gear pair of a TOML config, write an .npz")
    stiffness.add_argument("config", type=Path, help="TOML file (see gearsim.config)")
    stiffness.add_argument("--out", type=Path, required=True, help="output .npz (read back with gearsim.load)")
    from .sweep import register as register_sweep

    register_sweep(sub)  # gearsim sweep CONFIG.toml --store DIR [--scheduler ADDRESS]
    return parser


def _simulate(args: argparse.Namespace) -> None:
    from ..config import load_config
    from ..dynamics.simulation import simulate
    from ..errors import ConfigError, MemoryLimitError, ParameterError, ParameterTypeError

    cfg = load_config(args.config)
    if "duration" not in cfg.simulate:
        raise ConfigError(f"{cfg.source}: missing key [simulate] duration (s)")
    try:
        r = simulate(cfg.system, crack=cfg.crack, faults=cfg.faults, speed=cfg.speed, **cfg.simulate)
    except (ParameterError, ParameterTypeError, MemoryLimitError) as e:  # a run the file asks for that cannot be done
        raise ConfigError(f"{cfg.source}: [simulate] {e}") from None
    path = r.save(args.out)
    print(f"{path}: {len(r.t)} samples at {r.fs:g} Hz from t = {r.t[0]:g} s, method {r.method}, "
          f"contact lost: {r.contact_lost}")


def _stiffness(args: argparse.Namespace) -> None:
    from ..config import load_config
    from ..errors import ConfigError, ParameterError, ParameterTypeError
    from ..stiffness.mesh import mesh_stiffness

    cfg = load_config(args.config)
    try:
        k = mesh_stiffness(cfg.system.pair, crack=cfg.crack, faults=cfg.faults, **cfg.stiffness)
    except (ParameterError, ParameterTypeError) as e:
        raise ConfigError(f"{cfg.source}: [stiffness] {e}") from None
    out = k.save(args.out)
    print(f"{out}: {k.total.size} points, min/mean/max {k.min:.4e}/{k.mean:.4e}/{k.max:.4e} N/m")


def _one_line_warning(message: Warning | str, category: type[Warning], *_: object, **__: object) -> None:
    print(f"gearsim: {category.__name__}: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    with warnings.catch_warnings():
        # one line per warning about the user's values: the code location would be gearsim's
        warnings.showwarning = _one_line_warning
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from ..errors import ConfigError, GearsimError

    try:
        if getattr(args, "func", None) is not None:
            return int(args.func(args))  # gearsim sweep: its own error handling and exit status
        if args.command == "paper":
            from ..paper import reproduce

            reproduce(args.out, quick=args.quick)
        elif args.command == "simulate":
            _simulate(args)
        elif args.command == "stiffness":
            _stiffness(args)
    except ConfigError as e:
        print(f"gearsim: error: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"gearsim: {e}", file=sys.stderr)
        return 2
    except GearsimError as e:
        print(f"gearsim: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # e.g. --out in a directory that does not exist
        print(f"gearsim: error: {e.strerror or e}: {e.filename or ''}".rstrip(": "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C stops the Rust kernels; no traceback for the user
        print("gearsim: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
