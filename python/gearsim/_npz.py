"""One ``.npz`` layout for every saved result: the arrays by name (a dict of arrays, such as
a result's ``open_intervals``, as ``name.key``), everything else as JSON in
``meta`` (read back with ``json.loads(str(npz["meta"]))``), with a format marker there:
``kind`` (what the file holds: ``"response"``, ``"mesh_stiffness"``), ``format_version``
and ``written_by`` (the gearsim version). :func:`read_npz` is the one reader: it turns a
damaged, truncated, foreign or newer file into :class:`~gearsim.errors.FileFormatError`."""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import FileFormatError

__all__ = ["FORMAT_VERSION", "KINDS", "NpzRecord", "save_npz", "read_npz"]

#: Version of the layout written by :func:`save_npz`; a file with a larger one was written by
#: a newer gearsim and is refused rather than misread. Files written before the marker existed
#: read as version 0.
FORMAT_VERSION = 1
#: What a gearsim ``.npz`` can hold, and what :func:`gearsim.load` returns for it.
KINDS = {"response": "a simulated record (gearsim.Response.save, gearsim simulate)",
         "mesh_stiffness": "a mesh stiffness (gearsim.MeshStiffness.save, gearsim stiffness)"}
_MARKERS = ("kind", "format_version", "written_by")
_EXPECTED = "a gearsim .npz (written by Response.save, MeshStiffness.save, gearsim simulate or gearsim stiffness)"


@dataclass(frozen=True)
class NpzRecord:
    """The content of a gearsim ``.npz``: ``kind`` (None in files written before the marker
    existed), ``format_version`` (0 for those), the JSON metadata without the markers and the
    arrays by name."""

    path: Path
    kind: str | None
    format_version: int
    meta: dict[str, Any]
    arrays: dict[str, np.ndarray]

    def fail(self, what: str) -> FileFormatError:
        """The error for a file of a known kind whose content is incomplete or inconsistent."""
        return FileFormatError(f"{self.path}: a gearsim {self.kind or 'result'} file, but {what}; "
                               f"the file is damaged or was not written by gearsim")


def save_npz(path: str | Path, content: dict[str, Any], kind: str) -> Path:
    """Write ``content`` to ``path`` (``.npz`` appended when missing) as a ``kind`` file;
    return the file written.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from gearsim._npz import read_npz, save_npz
    >>> p = save_npz(tempfile.mkdtemp() + "/r", {"x": np.arange(3), "unit": "m"}, kind="response")
    >>> rec = read_npz(p)
    >>> rec.kind, rec.format_version, rec.arrays["x"].tolist(), rec.meta
    ('response', 1, [0, 1, 2], {'unit': 'm'})
    """
    from ._core import __version__

    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r} is not one of {', '.join(map(repr, KINDS))}")  # a programming error
    clash = [k for k in _MARKERS if k in content]
    if clash:
        raise ValueError(f"content uses the reserved metadata key {clash[0]!r}")
    path = Path(path)
    arrays: dict[str, Any] = {k: v for k, v in content.items() if isinstance(v, np.ndarray)}
    # a dict of arrays (a result's parallel arrays) is stored array by array, not as JSON
    groups = {k for k, v in content.items()
              if isinstance(v, dict) and v and all(isinstance(x, np.ndarray) for x in v.values())}
    for k in groups:
        arrays.update({f"{k}.{sub}": x for sub, x in content[k].items()})
    meta = {"kind": kind, "format_version": FORMAT_VERSION, "written_by": f"gearsim {__version__}",
            **{k: v for k, v in content.items() if not isinstance(v, np.ndarray) and k not in groups}}
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
    return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")


def read_npz(path: str | Path) -> NpzRecord:
    """Read a gearsim ``.npz``; raise :class:`~gearsim.errors.FileFormatError` for anything
    else (``FileNotFoundError`` when it does not exist).

    Examples
    --------
    >>> import tempfile, pathlib, gearsim
    >>> from gearsim._npz import read_npz
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "notes.npz"
    >>> _ = p.write_text("not an archive")
    >>> try:
    ...     read_npz(p)
    ... except gearsim.errors.FileFormatError as e:
    ...     print(str(e).split(": ", 1)[1])
    not a NumPy .npz archive (a text or other file); expected a gearsim .npz (written by Response.save, MeshStiffness.save, gearsim simulate or gearsim stiffness)
    """
    path = Path(path)
    # open() errors (missing file, a directory, no permission) stay OSErrors; the file is
    # opened here, not by np.load, which leaves it open when the archive is refused
    with open(path, "rb") as fh:
        head = fh.read(4)
        if head[:2] != b"PK":
            what = "an empty file" if not head else (
                "a single-array .npy file" if head == b"\x93NUM" else "not a NumPy .npz archive (a text or other file)")
            raise FileFormatError(f"{path}: {what}; expected {_EXPECTED}")
        fh.seek(0)
        return _read_archive(path, fh)


def _read_archive(path: Path, fh: Any) -> NpzRecord:
    try:
        with np.load(fh, allow_pickle=False) as z:
            names = list(z.files)
            if "meta" not in names:
                raise FileFormatError(f"{path}: an .npz archive without gearsim's metadata (arrays "
                                      f"{', '.join(names[:6]) or 'none'}{', ...' if len(names) > 6 else ''}); "
                                      f"expected {_EXPECTED}")
            raw = z["meta"]
            arrays = {k: z[k] for k in names if k != "meta"}
    except FileFormatError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, ValueError, KeyError, OSError) as e:
        # a cut or corrupted archive: zipfile, zlib and numpy's .npy reader each report it their own way
        raise FileFormatError(f"{path}: a damaged or truncated .npz archive ({type(e).__name__}: {e}); "
                              f"expected {_EXPECTED}") from e
    try:
        meta = json.loads(str(raw)) if raw.ndim == 0 else None
    except ValueError:
        meta = None
    if not isinstance(meta, dict):
        raise FileFormatError(f"{path}: an .npz archive whose 'meta' entry is not gearsim's JSON metadata; "
                              f"expected {_EXPECTED}")
    kind = meta.pop("kind", None)
    version = meta.pop("format_version", 0)
    meta.pop("written_by", None)
    if not isinstance(version, int) or version < 0:
        raise FileFormatError(f"{path}: format_version = {version!r} is not a gearsim format version; expected {_EXPECTED}")
    if version > FORMAT_VERSION:
        raise FileFormatError(f"{path}: written in gearsim file format {version} (by a newer gearsim); this "
                              f"gearsim reads formats up to {FORMAT_VERSION}: upgrade gearsim to read it")
    if kind is not None and kind not in KINDS:
        raise FileFormatError(f"{path}: a gearsim file of kind {kind!r}, which this gearsim does not know; "
                              f"expected one of {', '.join(map(repr, KINDS))}")
    return NpzRecord(path=path, kind=kind, format_version=version, meta=meta, arrays=arrays)
