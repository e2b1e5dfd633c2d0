"""The ``gearsim`` command line (also ``python -m gearsim``).

Examples
--------
Regenerate the paper's figures that are implemented so far::

    gearsim paper --out results

Run a parameter sweep described by a TOML file (see :mod:`gearsim.sweep_config`)::

    gearsim sweep sweep.toml --store results/sweep.zarr
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gearsim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="reproduce the paper's figures and write summary.json")
    paper.add_argument("--out", type=Path, default=Path("results"), help="output directory (default: results)")
    paper.add_argument("--quick", action="store_true", help="coarser grids, finishes in seconds")
    from .sweep_config import register as register_sweep

    register_sweep(sub)  # gearsim sweep CONFIG.toml --store DIR [--scheduler ADDRESS]
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is not None:
        return args.func(args)
    if args.command == "paper":
        from .paper import reproduce

        try:
            reproduce(args.out, quick=args.quick)
        except ImportError as e:
            print(f"gearsim: {e}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
