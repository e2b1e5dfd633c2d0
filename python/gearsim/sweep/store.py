"""Resumable sweep storage: a Zarr directory holding one group per finished batch.

Layout::

    STORE/zarr.json           the root group (attribute ``gearsim_sweep`` = format version)
    STORE/batch-<hash>/       one finished batch: its features and signals along ``case``
    STORE/manifest.json       case key -> batch group, an index rebuilt from the groups
    STORE/.tmp-<uuid>/        a batch being written (ignored when reading)

A batch is written under a temporary name and renamed into place, and a rename within one
directory is atomic, so a group is either complete or absent: an interrupted sweep (Ctrl-C,
a killed process) loses at most the batches not finished yet. The manifest is replaced
atomically after each rename; a batch renamed but not yet in the manifest is found by
listing the groups. A case key is a hash of everything that determines the case's result,
so a store can be shared by different sweeps and a rerun computes only the missing cases.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError

FORMAT = 1
MANIFEST = "manifest.json"


def _modules() -> tuple[Any, Any]:
    try:
        import xarray
        import zarr
    except ImportError as e:
        raise ImportError(f'sweep storage needs xarray and zarr ({e.name} is missing): pip install "gearsim[dask]"') from None
    return xarray, zarr


class Store:
    """A sweep store at ``path`` (created when missing)."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        xr, zarr = _modules()
        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            raise ParameterError(f"store = {str(self.path)!r} is not a directory")
        if self.path.is_dir() and any(self.path.iterdir()) and not (self.path / "zarr.json").exists():
            raise ParameterError(f"store = {str(self.path)!r} is a non-empty directory that is not a gearsim sweep store")
        if not (self.path / "zarr.json").exists():
            zarr.open_group(str(self.path), mode="a", attributes={"gearsim_sweep": FORMAT})
        self.manifest: dict[str, str] = {}
        if (self.path / MANIFEST).exists():
            self.manifest = json.loads((self.path / MANIFEST).read_text())
        # groups renamed into place by a run that stopped before updating the manifest
        known = set(self.manifest.values())
        for group in sorted(self.path.glob("batch-*")):
            if group.name not in known:
                for key in self._keys(group):
                    self.manifest[key] = group.name
        self.manifest = {k: g for k, g in self.manifest.items() if (self.path / g).is_dir()}

    def _keys(self, group: Path) -> list[str]:
        meta = json.loads((group / "zarr.json").read_text())
        return [c["key"] for c in json.loads(meta["attributes"]["cases"])]

    def __contains__(self, key: str) -> bool:
        return key in self.manifest

    def __len__(self) -> int:
        return len(self.manifest)

    def write(self, records: list[dict[str, Any]]) -> None:
        """Store the finished records of one batch atomically."""
        if not records:
            return
        xr, _ = _modules()
        ds = _to_dataset(xr, records)
        import hashlib

        name = "batch-" + hashlib.sha256("".join(r["key"] for r in records).encode()).hexdigest()[:20]
        tmp = self.path / f".tmp-{uuid.uuid4().hex}"
        ds.to_zarr(str(tmp), mode="w", consolidated=False)
        try:
            os.rename(tmp, self.path / name)
        except OSError:  # the same batch is already stored (a concurrent or repeated run)
            shutil.rmtree(tmp, ignore_errors=True)
        for r in records:
            self.manifest[r["key"]] = name
        part = self.path / f".{MANIFEST}.{uuid.uuid4().hex}"
        part.write_text(json.dumps(self.manifest))
        os.replace(part, self.path / MANIFEST)

    def read(self, keys: Iterable[str]) -> dict[str, dict[str, Any]]:
        """The stored records of ``keys`` (those present), by key."""
        xr, _ = _modules()
        wanted: dict[str, list[str]] = {}
        for k in keys:
            if k in self.manifest:
                wanted.setdefault(self.manifest[k], []).append(k)
        out: dict[str, dict[str, Any]] = {}
        for group, ks in wanted.items():
            with xr.open_dataset(str(self.path / group), engine="zarr", consolidated=False, chunks=None) as ds:
                records = _from_dataset(ds.load())
            want = set(ks)
            out.update({r["key"]: r for r in records if r["key"] in want})
        return out

    def all_records(self) -> list[dict[str, Any]]:
        """Every stored record, in the order the batches were listed."""
        return list(self.read(list(self.manifest)).values())


def _to_dataset(xr: Any, records: list[dict[str, Any]]) -> Any:
    """One batch as a Dataset along ``case``: numbers only in arrays (Zarr 3 has no stable
    string type), the keys, parameters and string results in the ``cases`` attribute."""
    data: dict[str, Any] = {}
    for name in records[0]["features"]:
        values = np.array([r["features"][name] for r in records], dtype=float)
        dims = ("case",) if values.ndim == 1 else ("case", f"{name}_index")
        data[name] = (dims, values)
    for name in ("contact_lost", "back_contact"):
        data[f"info_{name}"] = ("case", np.array([r["info"][name] for r in records], dtype=bool))
    if records[0]["signal"] is not None:
        data["signal"] = (("case", "time"), np.stack([r["signal"] for r in records]))
        data["time"] = ("time", records[0]["time"])
    meta = [{"key": r["key"], "parameters": r["parameters"], "method": r["info"]["method"]} for r in records]
    return xr.Dataset(data, attrs={"cases": json.dumps(meta), "gearsim_sweep": FORMAT})


def _from_dataset(ds: Any) -> list[dict[str, Any]]:
    meta = json.loads(ds.attrs["cases"])
    features = [n for n in ds.data_vars if not n.startswith("info_") and n not in ("signal", "time")]
    out = []
    for i, m in enumerate(meta):
        feats = {}
        for n in features:
            value = ds[n].values[i]
            feats[n] = float(value) if np.ndim(value) == 0 else np.asarray(value)
        out.append({
            "key": m["key"],
            "parameters": m["parameters"],
            "features": feats,
            "info": {
                "method": m["method"],
                "contact_lost": bool(ds["info_contact_lost"].values[i]),
                "back_contact": bool(ds["info_back_contact"].values[i]),
            },
            "signal": ds["signal"].values[i] if "signal" in ds else None,
            "time": ds["time"].values if "signal" in ds else None,
            "error": None,
        })
    return out
