"""The wheel and sdist an analyst installs: build them, look inside, install the wheel into a
fresh virtual environment (no access to this source tree) and run the README's quick start
from it, so a wheel that lacks a file or a dependency fails here."""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
import tarfile
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _profile() -> str:
    # Build with the profile the test run's own extension was built with (CI: "ci", set through
    # MATURIN_PEP517_ARGS), so the build reuses the compiled crate instead of starting over.
    args = shlex.split(os.environ.get("MATURIN_PEP517_ARGS", ""))
    return args[args.index("--profile") + 1] if "--profile" in args else "release"


@pytest.fixture(scope="module")
def dist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    maturin = [sys.executable, "-m", "maturin"]
    subprocess.run([*maturin, "build", "--profile", _profile(), "--out", str(out)], cwd=ROOT, check=True,
                   capture_output=True, timeout=1800)
    subprocess.run([*maturin, "sdist", "--out", str(out)], cwd=ROOT, check=True, capture_output=True, timeout=600)
    return out


def test_wheel_is_abi3_and_holds_the_package(dist):
    (wheel,) = dist.glob("*.whl")
    assert "-cp311-abi3-" in wheel.name
    names = zipfile.ZipFile(wheel).namelist()
    modules = {f"gearsim/{p.name}" for p in (ROOT / "python" / "gearsim").glob("*.py")}
    assert modules <= set(names), modules - set(names)
    for required in ("gearsim/_core.pyi", "gearsim/py.typed"):
        assert required in names
    cores = [n for n in names if n.startswith("gearsim/_core") and not n.endswith(".pyi")]
    assert len(cores) == 1, cores
    meta = next(n for n in names if n.endswith(".dist-info/METADATA"))
    text = zipfile.ZipFile(wheel).read(meta).decode()
    assert "Requires-Dist: numpy" in text and "Provides-Extra: plot" in text
    entry = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    assert "gearsim=gearsim.cli:main" in zipfile.ZipFile(wheel).read(entry).decode().replace(" ", "")


def test_sdist_holds_what_a_source_build_needs(dist):
    (sdist,) = dist.glob("*.tar.gz")
    names = {n.split("/", 1)[1] for n in tarfile.open(sdist).getnames() if "/" in n}
    for required in ("Cargo.toml", "Cargo.lock", "pyproject.toml", "README.md", "src/lib.rs",
                     "src/python/mod.rs", "src/dynamics/simulate.rs", "python/gearsim/__init__.py",
                     "python/gearsim/_core.pyi", "python/gearsim/py.typed"):
        assert required in names, required
    assert not any(n.endswith((".so", ".pyd")) for n in names)


def test_quick_start_from_the_wheel_in_a_fresh_venv(dist, tmp_path):
    (wheel,) = dist.glob("*.whl")
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    subprocess.run([str(py), "-m", "pip", "install", "-q", f"{wheel}[plot]"], check=True, capture_output=True,
                   timeout=1200, env=clean)
    where = subprocess.run([str(py), "-c", "import gearsim; print(gearsim.__file__)"], cwd=tmp_path, check=True,
                           capture_output=True, text=True, env=clean).stdout
    assert str(env_dir) in where  # the installed copy, not this source tree
    run = subprocess.run([str(env_dir / "bin" / "gearsim"), "paper", "--quick", "--out", "results"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600, env={**clean, "MPLBACKEND": "Agg"})
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "results" / "summary.json").read_text())
    figures = {f for c in summary["claims"] for f in c["figures"]}
    assert len(figures) == 19 and all((tmp_path / "results" / f).stat().st_size > 10_000 for f in figures)
    assert (tmp_path / "results" / "report.html").exists()
