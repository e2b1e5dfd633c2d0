"""Parameter sweeps: many simulations reduced to features in the workers, run locally on the
Rust thread pool, through any map-like callable, or on a Dask cluster, optionally stored in a
resumable Zarr directory, and returned as an ``xarray.Dataset`` along ``case``."""

from __future__ import annotations

import hashlib
import inspect
import itertools
import json
import math
import os
from pathlib import Path
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from . import _validate as v
from .batch import _run, _with_case
from .crack import Crack
from .dynamics import _prepare, simulate
from .errors import GearsimError, ParameterError, ParameterTypeError, SweepError
from .features import Features, measure
from .system import System

__all__ = ["sweep", "open_sweep", "PARAMETERS"]

_SYSTEM = tuple(f.name for f in fields(System) if f.name != "pair")
_CRACK = {"crack_depth": "depth", "crack_angle": "angle", "crack_tooth": "tooth", "crack_gear": "gear",
          "crack_measured_from": "measured_from"}
_SIMULATE = ("duration", "fs", "transient", "rtol", "atol", "method", "output", "max_steps")
_MEASURE = {"transfer_frequency": None, "transfer_damping": 0.05, "noise_level": 0.0, "noise_seed": None}
#: Every name a sweep case may set.
PARAMETERS = _SYSTEM + ("pinion_rpm",) + tuple(_CRACK) + _SIMULATE + tuple(_MEASURE)
_SIM_DEFAULTS = {k: p.default for k, p in inspect.signature(simulate).parameters.items() if k in _SIMULATE}
_SIM_DEFAULTS["duration"] = 0.1


def _xarray() -> Any:
    try:
        import xarray
    except ImportError:
        raise ImportError('gearsim.sweep needs xarray (and dask, zarr for clusters and stores): pip install "gearsim[dask]"') from None
    return xarray


@dataclass(frozen=True)
class _Case:
    """One resolved case: what to simulate and measure, and the key of its result."""

    index: int
    parameters: dict[str, Any]
    simulate: dict[str, Any]
    measure: dict[str, Any]
    key: str

    def value(self, name: str) -> Any:
        """The value ``name`` has in this case, given or default."""
        if name in self.parameters:
            return self.parameters[name]
        system, crack = self.simulate["system"], self.simulate["crack"]
        if name in _SYSTEM:
            return getattr(system, name)
        if name == "pinion_rpm":
            return system.pinion_rpm
        if name in _CRACK:
            return (0.0 if name == "crack_depth" else math.nan) if crack is None else getattr(crack, _CRACK[name])
        if name in _SIMULATE:
            return self.simulate.get(name, _SIM_DEFAULTS[name])
        return self.measure[name]


def _scalar(name: str, value: Any) -> Any:
    if isinstance(value, np.generic):
        value = value.item()
    if not isinstance(value, (bool, int, float, str)):
        raise ParameterTypeError(f"{name} must be a number or a string, got {type(value).__name__} {value!r}")
    return value


def _cases_of(grid_or_cases: Any) -> list[dict[str, Any]]:
    """A grid (name -> values, Cartesian product; a scalar is one value) or a sequence of
    dicts, as a list of parameter dicts."""
    if isinstance(grid_or_cases, Mapping):
        if not grid_or_cases:
            raise ParameterError("grid_or_cases = {} is empty: give at least one parameter")
        axes = {}
        for name, values in grid_or_cases.items():
            seq = [values] if isinstance(values, (str, bytes)) or np.ndim(values) == 0 else list(np.asarray(values, dtype=object).ravel())
            if not seq:
                raise ParameterError(f"grid_or_cases[{name!r}] = {values!r} is empty: give at least one value")
            axes[name] = [_scalar(name, x) for x in seq]
        return [dict(zip(axes, combo)) for combo in itertools.product(*axes.values())]
    if isinstance(grid_or_cases, (str, bytes)) or not isinstance(grid_or_cases, Iterable):
        raise ParameterTypeError(f"grid_or_cases must be a dict of values or a sequence of dicts, got {type(grid_or_cases).__name__}")
    cases = []
    for i, c in enumerate(grid_or_cases):
        if not isinstance(c, Mapping):
            raise ParameterTypeError(f"case {i}: must be a dict of parameters, got {type(c).__name__}")
        cases.append({k: _scalar(f"case {i}: {k}", x) for k, x in c.items()})
    if not cases:
        raise ParameterError("grid_or_cases = [] is empty: give at least one case")
    return cases


def _resolve(base: System, index: int, params: dict[str, Any], features: Features, keep_signals: bool) -> _Case:
    unknown = [k for k in params if k not in PARAMETERS]
    if unknown:
        raise ParameterError(f"{unknown[0]!r} is not a sweep parameter; valid: {', '.join(PARAMETERS)}")
    changes = {k: x for k, x in params.items() if k in _SYSTEM}
    if "pinion_rpm" in params:
        if "pinion_speed" in params:
            raise ParameterError("pinion_rpm and pinion_speed are both given: give one")
        changes["pinion_speed"] = v.positive("pinion_rpm", params["pinion_rpm"], "rev/min") * math.pi / 30
    system = base.replace(**changes) if changes else base  # one validation per case
    crack = None
    depth = params.get("crack_depth", 0.0)
    if v.real("crack_depth", depth, "a crack length >= 0 (m)") != 0:
        crack = Crack(**{_CRACK[k]: x for k, x in params.items() if k in _CRACK})
    sim = {k: params[k] for k in _SIMULATE if k in params}
    sim.setdefault("duration", _SIM_DEFAULTS["duration"])
    job = _prepare(system, crack=crack, **sim)  # validates every simulate() argument now
    features.check(job.system, job.fs, job.count)
    meas = {k: params.get(k, d) for k, d in _MEASURE.items()}
    for name in ("transfer_frequency", "transfer_damping"):
        if meas[name] is not None:
            meas[name] = v.positive(name, meas[name], "Hz" if name == "transfer_frequency" else "dimensionless")
    if meas["transfer_frequency"] is not None and meas["transfer_frequency"] >= job.fs / 2:
        raise ParameterError(f"transfer_frequency = {meas['transfer_frequency']} is out of range: below fs/2 = {job.fs / 2} Hz")
    if v.real("noise_level", meas["noise_level"], "a number >= 0") < 0:
        raise ParameterError(f"noise_level = {meas['noise_level']} is out of range: a number >= 0")
    if meas["noise_seed"] is not None:
        v.integer("noise_seed", meas["noise_seed"], 0)
    sim_args = {"system": system, "crack": crack, **sim}
    from . import __version__

    spec = {
        "system": system.to_dict(),
        "crack": None if crack is None else {f.name: getattr(crack, f.name) for f in fields(crack)},
        "simulate": {k: sim.get(k, _SIM_DEFAULTS[k]) for k in _SIMULATE},
        "measure": meas,
        "features": features.to_dict(),
        "keep_signals": keep_signals,
        "gearsim": __version__,
    }
    key = hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()
    if meas["noise_seed"] is None:  # reproducible noise without a seed: one from the case itself
        meas["noise_seed"] = int(key[:15], 16)
    return _Case(index, params, sim_args, meas, key)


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
    prepared, records = [], []
    for c in job.cases:
        prepared.append(_prepare(**c.simulate))
    responses = _run(prepared, job.n_threads)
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
    """A tqdm bar when tqdm is installed (shown on a terminal only), else a stand-in."""

    class _Silent:
        def update(self, n: int) -> None:
            pass

        def close(self) -> None:
            pass

    if not enabled:
        return _Silent()
    try:
        from tqdm import tqdm
    except ImportError:
        return _Silent()
    return tqdm(total=total, initial=initial, unit="case", desc="gearsim sweep", disable=None)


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


def _cost(case: _Case) -> float:
    """Relative cost of a case: the mesh periods it integrates (steps scale with them)."""
    sim = case.simulate
    span = sim.get("duration", _SIM_DEFAULTS["duration"]) + sim.get("transient", _SIM_DEFAULTS["transient"])
    return float(span * sim["system"].mesh_frequency)


def _label(case: _Case) -> str:
    shown = ", ".join(f"{k}={x!r}" for k, x in case.parameters.items())
    return f"case {case.index} ({shown})" if shown else f"case {case.index}"


def sweep(
    base_system: System,
    grid_or_cases: Mapping[str, Any] | Sequence[Mapping[str, Any]],
    *,
    features: Features | None = None,
    keep_signals: bool = False,
    client: Any = None,
    map: Callable[..., Iterable[Any]] | None = None,
    store: str | None = None,
    batch_size: int = 16,
    n_threads: int | None = None,
    progress: bool = True,
) -> Any:
    """Simulate every case of a grid or list and keep their features, in parallel.

    Each case changes some parameters of ``base_system`` (names in :data:`PARAMETERS`):

    - any :class:`gearsim.System` field (``motor_torque`` N m, ``friction_coefficient``,
      ``backlash`` m, ...) or ``pinion_rpm`` (rev/min);
    - the crack: ``crack_depth`` (m; 0, the default, is a healthy pair), ``crack_angle``
      (rad), ``crack_tooth``, ``crack_gear``, ``crack_measured_from`` (see
      :class:`gearsim.Crack`);
    - the run: ``duration`` (s, default 0.1), ``fs`` (Hz), ``transient`` (s), ``rtol``,
      ``method``, ``output``, ``max_steps`` (see :func:`gearsim.simulate`);
    - the measurement (see :func:`gearsim.features.measure`): ``transfer_frequency`` (Hz),
      ``transfer_damping``, ``noise_level`` (noise RMS over signal RMS) and ``noise_seed``
      (default: derived from the case, so reruns draw the same noise).

    Cases are validated first, then run in batches of ``batch_size``: each batch is one
    :func:`gearsim.simulate_many` call followed by :class:`Features` on each record, all in
    the worker, so only features (and signals, if asked) travel back. Locally the batches
    run on threads (the Rust kernels release the GIL). Every result is bit for bit the same
    whichever way the sweep runs.

    Parameters
    ----------
    base_system : System
    grid_or_cases : dict or sequence of dict
        A grid ``{name: values}`` (the Cartesian product of the values, in order; a scalar
        is a single value) or one dict of parameters per case.
    features : Features, optional
        What to compute; default ``Features()`` (every indicator of ``y_p_acc``).
    keep_signals : bool
        Also return the measured signal of every case as ``signal`` (case, time).
    client : dask.distributed.Client, optional
        Run the batches on this cluster (``client.map``), one thread per batch.
    map : callable, optional
        A map-like callable, ``map(func, iterable)``, such as ``Executor.map`` or
        ``multiprocessing.Pool.imap``; one thread per batch.
    store : path, optional
        A Zarr directory (created when missing) where each finished batch is written
        atomically; cases already stored there are not run again, so an interrupted sweep
        resumes where it stopped.
    batch_size : int
        Cases per task (Dask costs about a millisecond per task; a case of 0.1 s costs about
        10 ms).
    n_threads : int, optional
        Locally: batches run at once, each on one thread (default ``RAYON_NUM_THREADS``, else
        one per core; a single batch runs its cases on that many rayon threads instead).
        With ``client`` or ``map``: rayon threads per batch, default 1, since the workers
        already run in parallel.
    progress : bool
        Show progress: with a ``client`` in Jupyter, Dask's progress widget over the batch
        tasks; otherwise a tqdm bar (on a terminal, when tqdm is installed) counting cases
        as their batches are stored.

    Notes
    -----
    With ``multiprocessing``, pass the map of a ``multiprocessing.get_context("spawn")``
    pool: a process forked after the Rust thread pool has started can deadlock. Dask's
    worker processes are spawned.

    Returns
    -------
    xarray.Dataset
        Along ``case`` (the case index): one variable per feature (``band_energy`` along
        ``band``, ``line_amplitude`` along ``line``, ``mesh_harmonic_amplitude`` along
        ``harmonic``), ``solver`` (the integrator that ran), ``contact_lost``, ``back_contact`` and, with
        ``keep_signals``, ``signal`` along ``time`` (s); every parameter set by a case, its
        ``case_key`` and the label ``cracked`` as coordinates.

    Raises
    ------
    gearsim.errors.ParameterError, ParameterTypeError
        Before anything runs: an empty grid, an unknown parameter or an invalid value, the
        message naming the case and its parameters.
    gearsim.errors.SweepError
        After every other case has finished (and been stored): the kernel or the integrator
        failed on some cases; ``.result`` holds the finished ones.

    Examples
    --------
    >>> import gearsim
    >>> ds = gearsim.sweep(gearsim.System.paper(), {"motor_torque": [10.0, 20.0], "duration": 0.03},
    ...                    features=gearsim.Features(indicators=("rms",)))
    >>> ds.sizes["case"], ds.motor_torque.values.tolist()
    (2, [10.0, 20.0])
    >>> bool(ds.rms[1] > ds.rms[0])  # the larger load excites more
    True
    """
    xr = _xarray()
    if not isinstance(base_system, System):
        raise ParameterTypeError(f"base_system must be a gearsim.System, got {type(base_system).__name__}")
    features = Features() if features is None else features
    if not isinstance(features, Features):
        raise ParameterTypeError(f"features must be a gearsim.Features, got {type(features).__name__}")
    batch_size = v.integer("batch_size", batch_size, 1)
    if client is not None and map is not None:
        raise ParameterError("client and map are both given: give one")
    if map is not None and not callable(map):
        raise ParameterTypeError(f"map must be a map-like callable, got {type(map).__name__}")
    threads = None if n_threads is None else v.integer("n_threads", n_threads, 1)
    if client is not None or map is not None:
        threads = 1 if threads is None else threads
    cases = []
    for i, params in enumerate(_cases_of(grid_or_cases)):
        try:
            cases.append(_resolve(base_system, i, params, features, bool(keep_signals)))
        except (GearsimError, TypeError, ValueError) as e:
            shown = ", ".join(f"{k}={x!r}" for k, x in params.items())
            raise _with_case(e, i, f" ({shown})" if shown else "") from e
    if keep_signals:
        shapes = {(c.value("duration"), c.value("fs"), c.value("transient")) for c in cases}
        if len(shapes) > 1:
            raise ParameterError("keep_signals needs one duration, fs and transient for every case: "
                                 f"got {len(shapes)} combinations")
    from ._store import Store

    st = Store(store) if store is not None else None
    records = st.read(c.key for c in cases) if st is not None else {}
    todo = list({c.key: c for c in cases if c.key not in records}.values())  # identical cases run once
    # Longest first: batches of similar cost, the cheapest last, so the workers finish together
    # instead of one waiting on a late expensive batch. Results are assembled in case order.
    todo.sort(key=_cost, reverse=True)
    jobs = [_BatchJob(tuple(todo[i : i + batch_size]), features, bool(keep_signals), threads)
            for i in range(0, len(todo), batch_size)]
    failed: dict[str, str] = {}
    # With a client in Jupyter, Dask's own progress widget; elsewhere tqdm, counting cases as
    # batches are stored (Dask's text bar would block the loop that stores them).
    widget = bool(progress) and client is not None and _in_kernel()
    bar = _progress(progress and not widget, len(cases), len(cases) - len(todo))

    def finished(batch: list[dict[str, Any]]) -> None:
        good = [r for r in batch if r["error"] is None]
        if st is not None:
            st.write(good)
        records.update((r["key"], r) for r in good)
        failed.update((r["key"], r["error"]) for r in batch if r["error"] is not None)
        bar.update(len(batch))

    try:
        if client is not None:
            _on_dask(client, jobs, finished, widget=widget)
        elif map is not None:
            for out in map(_run_batch, jobs):
                finished(out)
        else:
            _locally(jobs, threads, finished)
    finally:
        bar.close()
    result = _assemble(xr, [c for c in cases if c.key in records], records, features, keep_signals, base_system)
    bad = [c for c in cases if c.key in failed]
    if bad:
        first = bad[0]
        raise SweepError(
            f"{_label(first)} failed: {failed[first.key]} ({len(bad)} of {len(cases)} cases failed; the "
            f"{result.sizes['case']} finished are in the error's .result" + (" and the store)" if st else ")"),
            first.index, first.parameters, [(c.index, c.parameters, failed[c.key]) for c in bad], result,
        )
    return result


def _assemble(xr: Any, cases: Sequence[_Case], records: Mapping[str, dict[str, Any]], features: Features | None,
              keep_signals: bool, base: System | None) -> Any:
    """The Dataset of the finished ``cases`` (in their order)."""
    names: list[str] = []
    for c in cases:
        names += [k for k in c.parameters if k not in names]
    coords: dict[str, Any] = {"case": np.array([c.index for c in cases], dtype=np.int64)}
    for name in names:
        coords[name] = ("case", np.array([c.value(name) for c in cases]))
    coords["case_key"] = ("case", np.array([c.key for c in cases], dtype=str))
    coords["cracked"] = ("case", np.array([c.value("crack_depth") > 0 for c in cases], dtype=bool))
    recs = [records[c.key] for c in cases]
    data: dict[str, Any] = {}
    axes = {"band_energy": "band", "line_amplitude": "line", "mesh_harmonic_amplitude": "harmonic"}
    # the union over the records: a shared store may hold sweeps with different features
    feature_names: list[str] = []
    for r in recs:
        feature_names += [k for k in r["features"] if k not in feature_names]
    for name in feature_names:
        shape = next(np.shape(r["features"][name]) for r in recs if name in r["features"])
        values = np.array([r["features"].get(name, np.full(shape, np.nan)) for r in recs], dtype=float)
        data[name] = (("case",) if values.ndim == 1 else ("case", axes.get(name, f"{name}_index")), values)
    if features is not None:
        if features.bands and "band_energy" in data:
            coords["band_lo"] = ("band", np.array([b[0] for b in features.bands]))
            coords["band_hi"] = ("band", np.array([b[1] for b in features.bands]))
        if features.lines and "line_amplitude" in data:
            coords["line"] = ("line", np.array(features.lines))
        if features.mesh_harmonics and "mesh_harmonic_amplitude" in data:
            coords["harmonic"] = ("harmonic", np.arange(1, features.mesh_harmonics + 1))
    # "solver", not "method": a sweep may vary simulate()'s method, which is then a coordinate
    data["solver"] = ("case", np.array([r["info"]["method"] for r in recs], dtype=str))
    for name in ("contact_lost", "back_contact"):
        data[name] = ("case", np.array([r["info"][name] for r in recs], dtype=bool))
    if keep_signals and recs and all(r["signal"] is not None for r in recs):
        data["signal"] = (("case", "time"), np.stack([r["signal"] for r in recs]))
        coords["time"] = ("time", np.asarray(recs[0]["time"]))
    attrs = {}
    if features is not None:
        attrs["features"] = json.dumps(features.to_dict())
        attrs["signal"] = features.signal
    if base is not None:
        attrs["base_system"] = json.dumps(base.to_dict())
    return xr.Dataset(data, coords=coords, attrs=attrs)


def open_sweep(store: str) -> Any:
    """Every case stored in a sweep store, as the Dataset :func:`sweep` returns (the cases
    numbered in the order they are listed; parameters as coordinates, missing ones NaN).

    Examples
    --------
    >>> import gearsim, tempfile
    >>> d = tempfile.mkdtemp()
    >>> _ = gearsim.sweep(gearsim.System.paper(), {"friction_coefficient": [0.0, 0.05], "duration": 0.03},
    ...                   features=gearsim.Features(indicators=("kurtosis",)), store=d)
    >>> gearsim.open_sweep(d).sizes["case"]
    2
    """
    xr = _xarray()
    from ._store import Store

    if not (Path(store) / "zarr.json").is_file():
        raise ParameterError(f"store = {str(store)!r} is not a gearsim sweep store (no zarr.json there)")
    recs = Store(store).all_records()
    names: list[str] = []
    for r in recs:
        names += [k for k in r["parameters"] if k not in names]

    @dataclass(frozen=True)
    class _Stored(_Case):
        def value(self, name: str) -> Any:
            return self.parameters.get(name, math.nan if name != "crack_depth" else 0.0)

    cases = [_Stored(i, r["parameters"], {}, {}, r["key"]) for i, r in enumerate(recs)]
    keep = bool(recs) and all(r["signal"] is not None for r in recs)
    return _assemble(xr, cases, {r["key"]: r for r in recs}, None, keep, None)

