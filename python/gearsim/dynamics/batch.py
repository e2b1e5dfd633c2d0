"""Many simulations in one call to the Rust core, in parallel on its rayon thread pool."""

from __future__ import annotations

import inspect
from collections.abc import Iterable, Mapping
from typing import Any

from .. import _core
from .. import _validate as v
from .response import Response
from .simulation import _prepare, simulate
from ..errors import ContactChatter, GearsimError, ParameterError, ParameterTypeError, SolverError

__all__ = ["simulate_many"]

_KEYWORDS = tuple(p for p in inspect.signature(simulate).parameters)


def _with_case(e: BaseException, index: int, label: str = "") -> BaseException:
    """The same error class with the case index (and ``label``) in front of its message."""
    msg = f"case {index}{label}: {e}"
    if isinstance(e, ContactChatter):
        out: BaseException = ContactChatter(msg, e.time, e.pinion_tooth, e.wheel_tooth, e.pit, e.events)
    elif isinstance(e, SolverError):
        out = SolverError(msg, e.time)
    elif isinstance(e, GearsimError):
        out = type(e)(msg)
    else:
        out = ParameterTypeError(msg)
    return out


def _jobs(cases: Iterable[Mapping[str, Any]]) -> list[Any]:
    if isinstance(cases, Mapping) or not isinstance(cases, Iterable):
        raise ParameterTypeError(f"cases must be a sequence of dicts of simulate() arguments, got {type(cases).__name__}")
    jobs = []
    for i, case in enumerate(cases):
        if not isinstance(case, Mapping):
            raise ParameterTypeError(f"case {i}: must be a dict of simulate() arguments, got {type(case).__name__}")
        unknown = sorted(set(case) - set(_KEYWORDS))
        if unknown:
            raise ParameterError(f"case {i}: {unknown[0]!r} is not an argument of simulate(); valid: {', '.join(_KEYWORDS)}")
        if "system" not in case or "duration" not in case:
            raise ParameterError(f"case {i}: 'system' and 'duration' are required")
        try:
            jobs.append(_prepare(**case))
        except (GearsimError, TypeError, ValueError) as e:
            raise _with_case(e, i) from e
    return jobs


def _run(jobs: list[Any], n_threads: int | None, at_start_speed: bool = False) -> list[Response | BaseException]:
    """Responses in case order, or the exception of each failed case (not raised);
    ``at_start_speed`` as for ``_Job.finish``."""
    if not jobs:
        return []
    raw = _core.simulate_many(jobs, n_threads)
    return [r if isinstance(r, BaseException) else j.finish(r, at_start_speed) for j, r in zip(jobs, raw)]


def simulate_many(cases: Iterable[Mapping[str, Any]], *, n_threads: int | None = None) -> list[Response]:
    """Run many simulations in one call, in parallel in the Rust core.

    Each case is a dict of :func:`gearsim.simulate` keyword arguments (``system`` and
    ``duration`` required). All cases are validated first; then they run on a rayon thread
    pool with the GIL released, one case per task, and Ctrl-C stops them. Every record is
    bit for bit the one :func:`gearsim.simulate` gives for the same arguments: each case is
    integrated on one thread by the same code, whatever the number of threads.

    Parameters
    ----------
    cases : iterable of dict
        Keyword arguments of :func:`gearsim.simulate`, one dict per simulation.
    n_threads : int, optional
        Threads to use; default rayon's global pool: ``RAYON_NUM_THREADS`` if set, else one
        per core. Inside a Dask or multiprocessing worker pass 1, so that the workers do not
        oversubscribe the cores.

    Returns
    -------
    list of Response
        In the order of ``cases``.

    Raises
    ------
    gearsim.errors.ParameterError, ParameterTypeError, GeometryError, SolverError, ContactChatter
        The first failing case's error, its message starting with ``case <index>:``.

    Examples
    --------
    >>> import gearsim, numpy as np
    >>> s = gearsim.System.paper()
    >>> cases = [dict(system=s, duration=0.005, friction=mu) for mu in (0.0, 0.06)]
    >>> rs = gearsim.simulate_many(cases, n_threads=2)
    >>> [r.t.size for r in rs]
    [100, 100]
    >>> bool(np.array_equal(rs[1].states, gearsim.simulate(**cases[1]).states))
    True
    """
    threads = None if n_threads is None else v.integer("n_threads", n_threads, 1)
    out = _run(_jobs(cases), threads, at_start_speed=True)
    for i, r in enumerate(out):
        if isinstance(r, BaseException):
            raise _with_case(r, i) from r
    return out  # type: ignore[return-value]
