"""``gearsim.sweep``: run a grid of cases, compute their features in the workers, assemble an
``xarray.Dataset``, and resume from a Zarr store."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as v
from ..dynamics.batch import _with_case
from ..errors import GearsimError, ParameterError, ParameterTypeError, SweepError
from ..features import Features
from ..dynamics.system import System

from .backends import _BatchJob, _in_kernel, _locally, _on_dask, _progress, _run_batch
from .cases import PARAMETERS, _Case, _cases_of, _cost, _label, _resolve

__all__ = ["sweep", "open_sweep", "PARAMETERS"]


def _xarray() -> Any:
    try:
        import xarray
    except ImportError:
        raise ImportError('gearsim.sweep needs xarray (and dask, zarr for clusters and stores): pip install "gearsim[dask]"') from None
    return xarray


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
    - the teeth of both gears (not set: as on the base system's gears): ``iso_grade``, an
      ISO 1328-1:2013 tolerance class 1 (finest) to 11 whose profile, pitch and runout errors
      are drawn with ``error_seed`` (int, default 0) by :meth:`gearsim.ToothErrors.iso1328`,
      independently on the two gears, or None for ideal teeth (``error_seed`` alone redraws
      the base gears' errors); ``tip_relief`` (m), ``tip_relief_length`` (m along the line of
      action) and ``relief_shape`` (``"linear"`` or ``"parabolic"``) of their
      :class:`gearsim.ToothModification` (root relief kept);
    - the crack: ``crack_depth`` (m; 0, the default, is a healthy pair), ``crack_angle``
      (rad), ``crack_tooth``, ``crack_gear``, ``crack_measured_from`` (see
      :class:`gearsim.Crack`);
    - another fault on one tooth (docs/faults.md), which combines with the crack:
      ``fault`` ``"none"`` (the default), ``"spall"`` with ``spall_position`` (m from N1
      along the line of action), ``spall_length``, ``spall_width`` and ``spall_depth`` (m),
      ``"chipped_tooth"`` with ``chip_height`` (m) or ``"broken_tooth"``, on ``fault_tooth``
      (default 0) of ``fault_gear`` (default ``"pinion"``); see :class:`gearsim.Spall`,
      :class:`gearsim.ChippedTooth`, :class:`gearsim.BrokenTooth`;
    - the nominal speed (:class:`gearsim.SpeedProfile`): ``speed_profile`` ``"constant"``
      (the default: ``pinion_rpm``), ``"ramp"`` with ``start_rpm`` and ``end_rpm`` (rev/min,
      linear from the start of the record to its end, the same line extended back over the
      ``transient``; ``pinion_rpm`` is then the mean, which the features' mesh and shaft
      orders use, and cannot be given; a ``SpeedProfile.ramp`` given to
      :func:`gearsim.simulate` instead starts at t = 0 of the run, so its first
      ``transient`` seconds fall before the record) or ``"sinusoidal"`` with ``speed_amplitude_rpm``
      (rev/min) and ``speed_frequency`` (Hz): pinion_rpm + amplitude sin(2 pi f t), t from
      the start of the run;
    - the run: ``duration`` (s, default 0.1), ``fs`` (Hz), ``transient`` (s), ``rtol``,
      ``method``, ``output``, ``max_steps`` (see :func:`gearsim.simulate`), and ``outputs``,
      the signals the kernel keeps, as one string of names separated by commas (a case's
      value is a scalar), which must include the features' signal;
    - the measurement (see :func:`gearsim.features.measure`): ``transfer_frequency`` (Hz),
      ``transfer_damping``, ``noise_level`` (noise RMS over signal RMS) and ``noise_seed``
      (default: derived from the case, so reruns draw the same noise).

    In a grid, a fault's sizes (and ``fault_tooth``, ``fault_gear``) multiply only the cases of
    their kind, and a profile's parameters only the cases of that profile (``pinion_rpm`` all
    but the ramps): ``{"fault": ["none", "chipped_tooth"], "chip_height": [0.5e-3, 1e-3]}`` is
    three cases. Otherwise a parameter that does not apply to its case (``start_rpm`` without
    a ramp, ``error_seed`` with ideal teeth) is refused rather than ignored; a healthy case's
    ``fault_tooth`` and ``fault_gear`` are NaN in the results, as a healthy case's crack's are. None is a value for ``iso_grade`` and for
    the parameters whose default is None (``noise_seed``, ``transfer_frequency``, ``atol``,
    ``outputs``).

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
        ``keep_signals``, ``signal`` along ``time`` (s); every parameter set by a case (None as
        NaN among numbers), its ``case_key`` and the labels ``cracked`` (a crack) and
        ``faulty`` (a crack or another fault) as coordinates.

    Raises
    ------
    gearsim.errors.ParameterError, ParameterTypeError
        Before anything runs: an empty grid, an unknown parameter or an invalid value, the
        message naming the case index, its parameters and the key at fault. Every case is
        resolved first, with its crack and fault checked on its gears (a ``crack_depth`` of
        2.0 for 2 mm runs through the tooth), so a bad last case stops the sweep at once.
    gearsim.errors.SweepError
        After every other case has finished (and been stored): the integrator failed on
        some cases (a step limit, a NaN); ``.result`` holds the finished ones.

    Examples
    --------
    >>> import gearsim
    >>> ds = gearsim.sweep(gearsim.System.paper(), {"motor_torque": [10.0, 20.0], "duration": 0.03},
    ...                    features=gearsim.Features(indicators=("rms",)))
    >>> ds.sizes["case"], ds.motor_torque.values.tolist()
    (2, [10.0, 20.0])
    >>> bool(ds.rms[1] > ds.rms[0])  # the larger load excites more
    True
    >>> real = gearsim.sweep(gearsim.System.paper(backlash=50e-6), {"iso_grade": [None, 6], "duration": 0.03},
    ...                      features=gearsim.Features(indicators=("rms",)))
    >>> real.iso_grade.values.tolist(), real.contact_lost.values.tolist()  # grade 6 opens the mesh
    ([nan, 6.0], [False, True])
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
    noted: dict[tuple[type[Warning], str], list[int]] = {}  # each warning once, with the cases it is about
    for i, params in enumerate(_cases_of(grid_or_cases)):
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                cases.append(_resolve(base_system, i, params, features, bool(keep_signals)))
        except (GearsimError, TypeError, ValueError) as e:
            shown = ", ".join(f"{k}={x!r}" for k, x in params.items())
            raise _with_case(e, i, f" ({shown})" if shown else "") from e
        for w in caught:
            noted.setdefault((w.category, str(w.message)), []).append(i)
    _warn_cases(noted, len(cases))
    if keep_signals:
        shapes = {(c.value("duration"), c.value("fs"), c.value("transient")) for c in cases}
        if len(shapes) > 1:
            raise ParameterError("keep_signals needs one duration, fs and transient for every case: "
                                 f"got {len(shapes)} combinations")
    from .store import Store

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
        coords[name] = ("case", _column([c.value(name) for c in cases]))
    coords["case_key"] = ("case", np.array([c.key for c in cases], dtype=str))
    coords["cracked"] = ("case", np.array([c.value("crack_depth") > 0 for c in cases], dtype=bool))
    coords["faulty"] = ("case", np.array([c.value("crack_depth") > 0 or c.value("fault") != "none" for c in cases],
                                         dtype=bool))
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


def _warn_cases(noted: dict[tuple[type[Warning], str], list[int]], n: int) -> None:
    """The warnings the cases raised when they were resolved, each once, its cases named at
    the end (so filters on the message's start still match)."""
    level = v._caller_stacklevel()
    for (category, message), which in noted.items():
        shown = ", ".join(map(str, which[:8])) + (f", ... ({len(which)} cases)" if len(which) > 8 else "")
        where = "every case" if len(which) == n > 1 else f"case{'s' * (len(which) > 1)} {shown}"
        warnings.warn(f"{message} [{where} of the sweep]", category, stacklevel=level)


def _column(values: list[Any]) -> np.ndarray:
    """A parameter's values along ``case``. None (ideal teeth, a default) is NaN among numbers,
    as a parameter missing from a stored case is; an array of objects only where NaN would
    round a large integer (a seed) or sit among strings."""
    if all(x is not None for x in values):
        return np.array(values)
    given = [x for x in values if x is not None]
    if all(isinstance(x, float) or (isinstance(x, int) and not isinstance(x, bool) and abs(x) <= 2**53) for x in given):
        return np.array([math.nan if x is None else x for x in values], dtype=float)
    return np.array(values, dtype=object)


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
    from .store import Store

    if not (Path(store) / "zarr.json").is_file():
        raise ParameterError(f"store = {str(store)!r} is not a gearsim sweep store (no zarr.json there)")
    recs = Store(store).all_records()
    names: list[str] = []
    for r in recs:
        names += [k for k in r["parameters"] if k not in names]

    @dataclass(frozen=True)
    class _Stored(_Case):
        def value(self, name: str) -> Any:
            # missing: None, NaN among numbers (_column), exact where NaN would round a seed
            return self.parameters.get(name, None if name != "crack_depth" else 0.0)

    cases = [_Stored(i, r["parameters"], {}, {}, r["key"]) for i, r in enumerate(recs)]
    keep = bool(recs) and all(r["signal"] is not None for r in recs)
    return _assemble(xr, cases, {r["key"]: r for r in recs}, None, keep, None)
