"""The module-wide memory limit: the largest output a kernel allocates (a time-frequency
transform, a simulation record) when the call does not give its own ``memory_limit``."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from . import _validate as v

__all__ = ["DEFAULT_MEMORY_LIMIT", "set_memory_limit", "get_memory_limit", "temporary_memory_limit", "limit_of"]

#: Largest output a transform allocates when neither the call nor :func:`set_memory_limit`
#: says otherwise (bytes).
DEFAULT_MEMORY_LIMIT = 2 * 1024**3

# Process-wide (shared by all threads), like numpy's print options.
_memory_limit: float = float(DEFAULT_MEMORY_LIMIT)


def _check_limit(limit: object, name: str = "memory_limit") -> float:
    return v.positive(name, limit, "bytes")


def set_memory_limit(limit: float | None) -> float:
    """Set the memory limit used by every transform called with ``memory_limit=None``.

    The setting is process-wide (all threads see it); :func:`temporary_memory_limit` sets it
    for a ``with`` block only.

    Parameters
    ----------
    limit : float or None
        Bytes, a finite number > 0; None restores :data:`DEFAULT_MEMORY_LIMIT` (2 GiB).

    Returns
    -------
    float
        The previous limit (bytes).

    Raises
    ------
    gearsim.errors.ParameterError
        ``limit`` is not finite or not > 0.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> from gearsim.timefrequency import set_memory_limit, get_memory_limit
    >>> previous = set_memory_limit(1e6)          # 1 MB for every transform from now on
    >>> try:
    ...     gearsim.stransform(np.zeros(2000), 20000.0)   # 1001 x 2000 complex128 = 32 MB
    ... except gearsim.errors.MemoryLimitError as e:
    ...     print(str(e)[:44])
    this S-transform would need 0.030 GiB (limit
    >>> set_memory_limit(previous) == 1e6, get_memory_limit() == 2 * 1024**3
    (True, True)
    """
    global _memory_limit
    new = float(DEFAULT_MEMORY_LIMIT) if limit is None else _check_limit(limit, "limit")
    previous, _memory_limit = _memory_limit, new
    return previous


def get_memory_limit() -> float:
    """The limit (bytes) that transforms called with ``memory_limit=None`` use.

    Examples
    --------
    >>> import gearsim.timefrequency as tf
    >>> tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT
    True
    """
    return _memory_limit


@contextlib.contextmanager
def temporary_memory_limit(limit: float | None) -> Iterator[float]:
    """Context manager: :func:`set_memory_limit` for the ``with`` block, then the previous
    limit again (also on an exception). Process-wide while it lasts, so threads that run
    transforms meanwhile see it too.

    Parameters
    ----------
    limit : float or None
        Bytes, a finite number > 0 (None: :data:`DEFAULT_MEMORY_LIMIT`).

    Yields
    ------
    float
        The limit in force inside the block (bytes).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> from gearsim.timefrequency import temporary_memory_limit, get_memory_limit
    >>> with temporary_memory_limit(1e6):     # 1 MB inside the block only
    ...     gearsim.stransform(np.zeros(2000), 20000.0)   # 32 MB
    Traceback (most recent call last):
    gearsim.errors.MemoryLimitError: this S-transform would need 0.030 GiB (limit 0.001 GiB): ...
    >>> get_memory_limit() / 1024**3
    2.0
    """
    previous = set_memory_limit(limit)
    try:
        yield _memory_limit
    finally:
        set_memory_limit(previous)


def limit_of(memory_limit: object) -> float:
    """The limit of one call: its own, else the module-wide one."""
    return _memory_limit if memory_limit is None else _check_limit(memory_limit)
