"""The package layout: python/gearsim mirrors src/ (stiffness, dynamics, signal), the layers
above sit on top, nothing below imports from above, and no module-level import cycle exists.

Module-level imports are read from the source (imports inside functions, the lazy ``.plot()``
imports of the plotting module, and ``if TYPE_CHECKING:`` blocks do not count); then every
module is imported on its own in a fresh interpreter.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import gearsim

PACKAGE = Path(gearsim.__file__).parent

# Layer of each top-level module or subpackage: a module may import only from its own layer
# (within its own subpackage, or among the base modules) or from a lower one. The plotting
# module draws only: it imports the result classes for type checking and nothing at run time.
BASE = ("_core", "errors", "_validate", "_npz", "_memory", "_progress")
LAYERS = {
    **dict.fromkeys(BASE, 0),
    "stiffness": 1, "signal": 1,
    "dynamics": 2, "timefrequency": 2,
    "features": 3, "config": 3, "plot": 3,
    "sweep": 4,
    "datasets": 5,
    # the studies run sweeps and reuse the data sets' condition draws; the paper runs studies
    "studies": 6,
    "paper": 7,
    "cli": 8, "__init__": 9, "__main__": 9,
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        if parts[-1] == "__init__" and len(parts) > 1:
            parts = parts[:-1]
        out[".".join(("gearsim",) + parts)] = path
    return out


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _top_level_imports(name: str, path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found: set[str] = set()
    body = list(tree.body)
    while body:
        node = body.pop(0)
        if isinstance(node, ast.If) and not _is_type_checking(node):
            body.extend(node.body + node.orelse)
        elif isinstance(node, ast.Try):
            body.extend(node.body)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("gearsim"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("gearsim"):
                continue
            for a in node.names:  # "from . import x" may name a submodule
                found.add(f"{mod}.{a.name}" if f"{mod}.{a.name}" in MODULES else mod)
    return {m for m in found if m in MODULES and m != name}


MODULES = _modules()
GRAPH = {name: _top_level_imports(name, path) for name, path in MODULES.items()}


def _layer(module: str) -> tuple[int, str]:
    parts = module.split(".")
    top = parts[1] if len(parts) > 1 else "__init__"
    assert top in LAYERS, f"{module}: not in the layer table of tests/test_layout.py"
    return LAYERS[top], "base" if top in BASE else top


def test_subpackages_mirror_the_rust_domains():
    for domain in ("stiffness", "dynamics", "signal"):
        assert (PACKAGE / domain / "__init__.py").is_file()
        assert (PACKAGE.parents[1] / "src" / domain).is_dir()
    for module in ("stiffness.geometry", "stiffness.crack", "stiffness.mesh", "stiffness.iso6336", "stiffness.tooth_errors",
                   "dynamics.system", "dynamics.curve", "dynamics.simulation", "dynamics.response", "dynamics.batch",
                   "signal.spectral", "signal.synchronous", "signal.condition", "signal.timefrequency", "signal.wavelet",
                   "signal.peaks", "signal.measurement", "sweep.cases", "sweep.backends", "sweep.store",
                   "paper.claims", "paper.figures", "paper.report"):
        assert f"gearsim.{module}" in MODULES, module


def test_nothing_below_imports_from_above():
    bad = []
    for module, imports in GRAPH.items():
        (rank, top) = _layer(module)
        for target in imports:
            (trank, ttop) = _layer(target)
            if trank > rank or (trank == rank and ttop != top):
                bad.append(f"{module} -> {target}")
    assert not bad, bad


def test_no_import_cycle():
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(GRAPH[m]):
            if state.get(n) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(n):] + [n]))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


def test_the_layout_check_sees_a_cycle():
    # The checker itself must fail on a cycle (so a green run means something).
    saved = dict(GRAPH)
    try:
        GRAPH["gearsim.errors"] = {"gearsim._validate"}
        GRAPH["gearsim._validate"] = set(GRAPH["gearsim._validate"]) | {"gearsim.errors"}
        with pytest.raises(AssertionError, match="import cycle"):
            test_no_import_cycle()
    finally:
        GRAPH.clear()
        GRAPH.update(saved)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if not m.endswith("__main__")))
def test_every_module_imports_on_its_own(module):
    out = subprocess.run([sys.executable, "-c", f"import {module}"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr


def test_no_submodule_is_hidden_by_a_function_of_its_name():
    # gearsim.signal.spectrum must not be both a module and the function that hides it; the
    # one exception is the issue's own: gearsim.sweep is the function, sweep/ its package
    import importlib

    hidden = []
    for name in MODULES:
        if name in ("gearsim", "gearsim.sweep", "gearsim.__main__"):  # __main__ runs the CLI
            continue
        parent, _, leaf = name.rpartition(".")
        module = importlib.import_module(name)  # binds it on its parent unless a name hides it
        if getattr(importlib.import_module(parent), leaf) is not module:
            hidden.append(name)
    assert not hidden, hidden


def test_documented_module_names_keep_working():
    import gearsim.config
    import gearsim.datasets
    import gearsim.errors
    import gearsim.features
    import gearsim.plot
    import gearsim.studies
    import gearsim.timefrequency as tf

    assert tf.cwt is gearsim.cwt and tf.spwvd is gearsim.spwvd and tf.max_component is gearsim.max_component
    assert callable(gearsim.features.measure) and callable(gearsim.features.band_energies)
    assert callable(gearsim.sweep) and callable(gearsim.simulate) and callable(gearsim.mesh_stiffness)
    assert gearsim.config.load_config is not None and gearsim.datasets.crack_severity is not None
