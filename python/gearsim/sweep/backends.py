"""Where a sweep's batches run: locally on threads (each batch one ``simulate_many`` call),
on any map-like callable, or on a Dask client; and the progress bar."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from .._progress import bar as _bar
from ..dynamics.batch import _run
from ..features import Features, measure
from .cases import _Case


@dataclass(frozen=True)
class _BatchJob:
    """What one worker task runs: plain, picklable data."""

    cases: tuple[_Case, ...]
    features: Features
    keep_signals: bool
    n_threads: int | None


def _run_batch(job: _BatchJob) -> list[dict[str, Any]]:
    """Simulate a batch (one Rust call) and reduce each case to its features; a failed case
    gives a record with its error instead. Module-level so that Dask and multiprocessing
    can pickle it."""
    records = []
    # The jobs were prepared (and checked) by the caller, under its memory limit: not again here.
    responses = _run([c.job for c in job.cases], job.n_threads)
    for c, r in zip(job.cases, responses):
        rec: dict[str, Any] = {"key": c.key, "parameters": c.parameters, "error": None, "signal": None, "time": None}
        try:
            if isinstance(r, BaseException):
                raise r
            x = measure(r.signal(job.features.signal), r.fs, **c.measure)
            rec["features"] = job.features.compute(r, x)
            rec["info"] = {"method": r.method, "contact_lost": bool(r.contact_lost), "back_contact": bool(r.back_contact)}
            if job.keep_signals:
                rec["signal"], rec["time"] = x, r.t
        except Exception as e:  # noqa: BLE001 - a user feature may raise anything; the case records it, SweepError reports it
            rec["error"] = f"{type(e).__name__}: {e}"
        records.append(rec)
    return records


def _progress(enabled: bool, total: int, initial: int) -> Any:
    """A tqdm bar counting cases when tqdm is installed (shown on a terminal only), else a stand-in."""
    return _bar(enabled, total, initial=initial, desc="gearsim sweep", unit="case")


def _in_kernel() -> bool:
    """Whether this runs in a Jupyter kernel (where Dask's progress bar is a widget)."""
    try:
        from distributed.utils import is_kernel
    except ImportError:
        return False
    return bool(is_kernel())


def _on_dask(client: Any, jobs: list[_BatchJob], finished: Callable[[list[dict[str, Any]]], None],
             widget: bool = False) -> None:
    from distributed import as_completed

    futures = client.map(_run_batch, jobs, pure=False)
    if widget:
        from distributed import progress

        progress(futures, notebook=True)  # Dask's widget: displayed, and returns at once
    try:
        for future in as_completed(futures):
            finished(future.result())
    except BaseException:
        client.cancel(futures)  # a Ctrl-C or a failed task: stop what is still queued
        raise


def _locally(jobs: list[_BatchJob], threads: int | None, finished: Callable[[list[dict[str, Any]]], None]) -> None:
    """Batches on ``threads`` Python threads (default ``RAYON_NUM_THREADS`` or one per core),
    each batch one simulate_many call on one Rust thread: the kernels release the GIL, and
    the features of one batch are computed while the others simulate."""
    from concurrent.futures import ThreadPoolExecutor, as_completed

    env = os.environ.get("RAYON_NUM_THREADS", "")
    k = threads or (int(env) if env.isdigit() and int(env) > 0 else os.cpu_count() or 1)
    if k == 1 or len(jobs) <= 1:
        for job in jobs:  # one batch: its cases run in parallel on rayon instead
            finished(_run_batch(replace(job, n_threads=1 if k == 1 else threads)))
        return
    ex = ThreadPoolExecutor(max_workers=min(k, len(jobs)))
    futures = [ex.submit(_run_batch, replace(job, n_threads=1)) for job in jobs]
    done: set[Any] = set()
    try:
        for future in as_completed(futures):  # store each batch as soon as it is finished
            done.add(future)
            finished(future.result())
    except BaseException:
        # Ctrl-C (or a failure): drop the batches not started, let the running ones finish
        # (one batch each) and keep every finished batch before re-raising
        for future in futures:
            future.cancel()
        ex.shutdown(wait=True)
        for future in futures:
            if future not in done and future.done() and not future.cancelled() and future.exception() is None:
                finished(future.result())
        raise
    ex.shutdown(wait=True)
