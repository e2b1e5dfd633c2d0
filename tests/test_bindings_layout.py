"""The pyo3 bindings keep one file per domain that imports no other domain's file: what
several domains share lives in src/python/{args,errors,runtime}.rs."""

from __future__ import annotations

import re
from pathlib import Path

BINDINGS = Path(__file__).resolve().parents[1] / "src" / "python"
DOMAINS = ("dynamics", "signal", "stiffness")
SHARED = ("args", "errors", "runtime")


def test_one_file_per_domain_plus_the_shared_ones():
    assert sorted(p.stem for p in BINDINGS.glob("*.rs")) == sorted(DOMAINS + SHARED + ("mod",))


def test_no_binding_file_imports_another_domain():
    for domain in DOMAINS:
        text = (BINDINGS / f"{domain}.rs").read_text()
        used = set(re.findall(r"\bsuper::(\w+)", text))
        assert used <= set(SHARED), f"{domain}.rs uses {sorted(used - set(SHARED))}"


def test_one_interruptible_runner_and_one_pool_builder():
    for name in ("fn interruptible", "ThreadPoolBuilder", "Array2::from_shape_vec", "is_x86_feature_detected"):
        owners = [p.name for p in BINDINGS.glob("*.rs") if name in p.read_text()]
        assert owners in ([], ["runtime.rs"]), f"{name!r} in {owners}"
    kernels = Path(__file__).resolve().parents[1] / "src"
    detecting = [str(p.relative_to(kernels)) for p in kernels.rglob("*.rs") if "is_x86_feature_detected!(\"avx2\")" in p.read_text()]
    assert detecting == ["simd.rs"], detecting
