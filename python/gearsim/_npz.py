"""One ``.npz`` layout for every saved result: the arrays by name, everything else as JSON in
``meta`` (read back with ``json.loads(str(npz["meta"]))``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np


def save_npz(path: str | Path, content: dict[str, Any]) -> Path:
    """Write ``content`` to ``path`` (``.npz`` appended when missing); return the file written.

    Examples
    --------
    >>> import json, tempfile, numpy as np
    >>> from gearsim._npz import save_npz
    >>> p = save_npz(tempfile.mkdtemp() + "/r", {"x": np.arange(3), "unit": "m"})
    >>> with np.load(p) as f:
    ...     f["x"].tolist(), json.loads(str(f["meta"]))
    ([0, 1, 2], {'unit': 'm'})
    """
    path = Path(path)
    arrays: dict[str, Any] = {k: v for k, v in content.items() if isinstance(v, np.ndarray)}
    meta = {k: v for k, v in content.items() if not isinstance(v, np.ndarray)}
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
    return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")
