"""The module-wide memory limit: the largest output a kernel allocates (a time-frequency
transform, a simulation record) when the call does not give its own ``memory_limit``; and the
memory the machine has available now, which a simulation record must also fit in."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

from . import _validate as v
from .errors import MemoryLimitError

__all__ = ["DEFAULT_MEMORY_LIMIT", "set_memory_limit", "get_memory_limit", "temporary_memory_limit", "limit_of",
           "available_memory", "check_output"]

_GIB = 1024**3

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


def _read_bytes(path: str) -> float | None:
    try:
        text = Path(path).read_text().strip()
    except (OSError, ValueError):
        return None
    return float(text) if text.isdigit() else None  # "max": no cgroup limit


def available_memory() -> float | None:
    """Memory the process can allocate now (bytes): Linux's ``MemAvailable`` (free memory plus
    the caches the kernel can drop), bounded by the memory left under a cgroup (container)
    limit; None where neither is known (other systems), and then only the memory limit holds.

    Examples
    --------
    >>> from gearsim._memory import available_memory
    >>> a = available_memory()
    >>> a is None or a > 0
    True
    """
    found = []
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                found.append(float(line.split()[1]) * 1024)  # kB
                break
    except (OSError, ValueError, IndexError):
        pass
    for limit, used in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                        ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        cap, current = _read_bytes(limit), _read_bytes(used)
        if cap is not None and current is not None:
            found.append(max(cap - current, 0.0))
            break
    return min(found) if found else None


def check_output(what: str, need: float, limit: float, remedy: str) -> None:
    """Refuses an output of ``need`` bytes that the memory available now cannot hold
    (:class:`~gearsim.errors.MemoryLimitError`), and warns
    (:class:`~gearsim.errors.ValidityWarning`) about one above half the memory limit
    ``limit`` (1 GiB at the default 2 GiB) that fits: a duration given in ms as s, say.
    ``what`` names the output, ``remedy`` says how to make it smaller.

    Examples
    --------
    >>> import warnings
    >>> from gearsim._memory import check_output
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     check_output("this record", 1.5 * 1024**3, 2 * 1024**3, "shorten it")
    >>> str(w[0].message)
    'this record will need 1.500 GiB, more than half the memory limit (2.000 GiB): shorten it'
    """
    available = available_memory()
    if available is not None and need > available:
        raise MemoryLimitError(f"{what} would need {need / _GIB:.3f} GiB, more than the {available / _GIB:.3f} GiB of "
                               f"memory available now: {remedy}")
    if need > 0.5 * limit:
        v.warn_validity([(f"{what} will need {need / _GIB:.3f} GiB, more than half the memory limit "
                          f"({limit / _GIB:.3f} GiB): {remedy}")])
