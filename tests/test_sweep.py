"""gearsim.sweep: local, map-like and Dask runs agree exactly; the store resumes; bad grids."""

import json
import math
import os
import shutil
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import xarray as xr
from distributed import Client, LocalCluster

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, SweepError
from gearsim.features import band_energies, measure

BASE = gearsim.System.paper()
FEATURES = gearsim.Features(indicators=("rms", "kurtosis", "fm4"), bands=[(0.0, 1500.0), (1500.0, 10001.0)],
                            lines=[1000.0], mesh_harmonics=2)
# 8 cases: two loads x healthy/cracked x two friction values, a transfer path and noise
GRID = {"motor_torque": [10.0, 20.0], "crack_depth": [0.0, 1.5e-3], "friction_coefficient": [0.0, 0.05],
        "duration": 0.03, "transfer_frequency": 4000.0, "noise_level": 0.05}


def run(**kw):
    return gearsim.sweep(BASE, GRID, features=FEATURES, **{"batch_size": 3, **kw})


@pytest.fixture(scope="module")
def reference():
    return run()


def test_the_result_holds_every_case_with_its_parameters(reference):
    ds = reference
    assert ds.sizes == {"case": 8, "band": 2, "line": 1, "harmonic": 2}
    assert ds.case.values.tolist() == list(range(8))
    assert ds.motor_torque.values.tolist() == [10.0] * 4 + [20.0] * 4
    assert ds.cracked.values.tolist() == [False, False, True, True] * 2
    assert len(set(ds.case_key.values.tolist())) == 8
    # the features are those of the measured signal of a plain simulate() of the case
    r = gearsim.simulate(BASE.replace(motor_torque=20.0, friction_coefficient=0.05), duration=0.03,
                         crack=gearsim.Crack(1.5e-3))
    i = 7
    x = measure(r.y_p_acc, r.fs, transfer_frequency=4000.0, noise_level=0.05, noise_seed=int(ds.case_key.values[i][:15], 16))
    ci = gearsim.indicators(x, r.fs, BASE.mesh_frequency, BASE.pinion_rotation_frequency)
    assert ds.rms.values[i] == ci.rms and ds.kurtosis.values[i] == ci.kurtosis and ds.fm4.values[i] == ci.fm4
    assert np.array_equal(ds.band_energy.values[i], band_energies(x, r.fs, FEATURES.bands))
    assert ds.line_amplitude.values[i, 0] == gearsim.spectrum(x, r.fs).at(1000.0)
    assert ds.mesh_harmonic_amplitude.values[i, 1] == gearsim.spectrum(x, r.fs).at(2000.0)
    # Parseval: the two bands cover 0..fs/2, so together they give the variance
    assert np.isclose(ds.band_energy.values[i].sum(), np.var(x), rtol=1e-12)


def test_serial_threads_and_rayon_agree_exactly(reference):
    xr.testing.assert_identical(run(map=map), reference)  # serial, one thread per batch
    with ThreadPoolExecutor(2) as ex:
        xr.testing.assert_identical(run(map=ex.map), reference)
    xr.testing.assert_identical(run(n_threads=1, batch_size=16), reference)


# The scheduler serves HTTP (health, metrics) even without the dashboard, by default on 8787:
# a random port keeps two clusters in one process from warning about the port.
@pytest.fixture(scope="module")
def thread_client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        yield client


def test_dask_threads_agree_exactly(reference, thread_client):
    xr.testing.assert_identical(run(client=thread_client), reference)


def test_dask_processes_agree_exactly(reference, tmp_path):
    # worker processes: the batch function, the cases and the features are pickled
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        xr.testing.assert_identical(run(client=client, store=tmp_path / "s"), reference)


def interrupting_map(after: int):
    """A map-like callable that delivers `after` batches, then Ctrl-C."""

    def m(func, jobs):
        for i, job in enumerate(jobs):
            if i == after:
                raise KeyboardInterrupt
            yield func(job)

    return m


def counting_map(ran: list):
    def m(func, jobs):
        for job in jobs:
            ran.extend(c.index for c in job.cases)
            yield func(job)

    return m


def test_an_interrupted_sweep_resumes_with_only_the_missing_cases(reference, tmp_path):
    store = tmp_path / "sweep.zarr"
    with pytest.raises(KeyboardInterrupt):
        run(store=store, map=interrupting_map(2))
    assert len(json.loads((store / "manifest.json").read_text())) == 6  # two batches of 3
    ran: list[int] = []
    ds = run(store=store, map=counting_map(ran))
    assert ran == [6, 7]
    xr.testing.assert_identical(ds, reference)
    ran.clear()
    xr.testing.assert_identical(run(store=store, map=counting_map(ran)), reference)
    assert ran == []  # everything stored: nothing runs
    xr.testing.assert_identical(run(store=store, client=None), reference)


def test_a_dask_sweep_resumes_from_a_local_one(reference, tmp_path, thread_client):
    store = tmp_path / "s"
    with pytest.raises(KeyboardInterrupt):
        run(store=store, map=interrupting_map(1))
    xr.testing.assert_identical(run(store=store, client=thread_client), reference)


def test_the_store_survives_a_killed_writer(reference, tmp_path):
    store = tmp_path / "s"
    run(store=store)
    # a batch half-written by a killed process, and a manifest lost before its update
    (store / ".tmp-deadbeef").mkdir()
    (store / ".tmp-deadbeef" / "zarr.json").write_text("{")
    (store / "manifest.json").unlink()
    ran: list[int] = []
    xr.testing.assert_identical(run(store=store, map=counting_map(ran)), reference)
    assert ran == []
    # a finished batch removed: only its cases run again
    group = sorted(p for p in store.iterdir() if p.name.startswith("batch-"))[0]
    keys = [c["key"] for c in json.loads(json.loads((group / "zarr.json").read_text())["attributes"]["cases"])]
    shutil.rmtree(group)
    ds = run(store=store, map=counting_map(ran))
    assert sorted(ds.case_key.values[ran].tolist()) == sorted(keys)
    xr.testing.assert_identical(ds, reference)
    opened = gearsim.open_sweep(store)
    assert sorted(opened.case_key.values.tolist()) == sorted(reference.case_key.values.tolist())


def test_a_store_is_not_an_arbitrary_directory(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ParameterError, match="not a gearsim sweep store"):
        run(store=tmp_path)


def test_bad_grids_are_named_before_anything_runs(tmp_path):
    store = tmp_path / "s"
    with pytest.raises(ParameterError, match=r"case 0 \(.*\): 'frictoin' is not a sweep parameter"):
        gearsim.sweep(BASE, {"frictoin": [0.1]}, store=store)
    with pytest.raises(ParameterError, match="is empty"):
        gearsim.sweep(BASE, {})
    with pytest.raises(ParameterError, match="is empty"):
        gearsim.sweep(BASE, [])
    with pytest.raises(ParameterError, match=r"grid_or_cases\['motor_torque'\] = \[\] is empty"):
        gearsim.sweep(BASE, {"motor_torque": []})
    cases = [{"duration": 0.03}, {"duration": 0.03}, {"duration": 0.03, "friction_coefficient": -1.0}]
    with pytest.raises(ParameterError,
                       match=r"^case 2 \(duration=0.03, friction_coefficient=-1.0\): friction_coefficient = -1.0 is out"):
        gearsim.sweep(BASE, cases, store=store)
    with pytest.raises(ParameterError, match="case 0 .*the indicators need one pinion revolution"):
        gearsim.sweep(BASE, {"duration": 0.01})
    with pytest.raises(ParameterTypeError, match="case 0: motor_torque must be a number"):
        gearsim.sweep(BASE, [{"motor_torque": [1.0]}])
    with pytest.raises(ParameterError, match="client and map"):
        gearsim.sweep(BASE, {"duration": 0.03}, client=object(), map=map)
    assert not store.exists()  # nothing ran, nothing was created


def test_a_failing_case_is_named_and_the_others_are_kept(tmp_path):
    store = tmp_path / "s"
    # the integrators of cases 1 and 3 run out of steps, which only running them shows
    cases = [{"crack_depth": d, "duration": 0.03} for d in (0.0, 2e-3, 1e-3)] + [{"duration": 0.03, "max_steps": 50}]
    cases[1]["max_steps"] = 40
    with pytest.raises(SweepError, match=r"^case 1 \(crack_depth=0.002, duration=0.03, max_steps=40\) failed: SolverError: "
                                         r"step limit.*2 of 4 cases failed") as info:
        gearsim.sweep(BASE, cases, store=store, batch_size=2)
    e = info.value
    assert isinstance(e, ValueError) and e.case == 1 and e.parameters == cases[1]
    assert [f[0] for f in e.failures] == [1, 3] and "SolverError: step limit" in e.failures[1][2]
    assert e.result.case.values.tolist() == [0, 2]
    assert len(json.loads((store / "manifest.json").read_text())) == 2
    # fixed, the sweep runs only the two cases that failed
    cases[1]["max_steps"] = cases[3]["max_steps"] = 10_000_000
    ran: list[int] = []
    ds = gearsim.sweep(BASE, cases, store=store, batch_size=2, map=counting_map(ran))
    assert ran == [1, 3] and ds.cracked.values.tolist() == [False, True, True, False]
    xr.testing.assert_identical(ds.sel(case=[0, 2]), e.result.assign_coords(max_steps=ds.max_steps.sel(case=[0, 2])))


@pytest.mark.parametrize("grid, message", [
    # a crack depth in mm: the crack would run through the tooth, which its geometry shows
    ({"crack_depth": [0.0, 1e-3, 2.0], "duration": 0.03},
     (r"^case 2 \(crack_depth=2\.0, duration=0\.03\): crack_depth = 2\.0 is out of range: < 5\.16\d*e-3 m \(the crack would "
      r"run through the tooth")),
    ([{"duration": 0.03}, {"fault": "chipped_tooth", "chip_height": 1.0, "fault_gear": "wheel", "duration": 0.03}],
     (r"^case 1 \(fault='chipped_tooth', chip_height=1\.0, fault_gear='wheel', duration=0\.03\): chip_height = 1\.0 is out "
      r"of range: 0 < height < ")),
])
def test_every_case_is_checked_before_any_runs(tmp_path, grid, message):
    ran: list[int] = []
    with pytest.raises(ParameterError, match=message):
        gearsim.sweep(BASE, grid, store=tmp_path / "s", map=counting_map(ran), progress=False)
    assert ran == [] and not (tmp_path / "s").exists()


def test_kept_signals_are_the_measured_records():
    ds = gearsim.sweep(BASE, {"noise_level": [0.0, 0.1], "duration": 0.03}, keep_signals=True,
                       features=gearsim.Features(indicators=()))
    r = gearsim.simulate(BASE, duration=0.03)
    assert np.array_equal(ds.signal.values[0], r.y_p_acc) and np.array_equal(ds.time.values, r.t)
    noise = ds.signal.values[1] - r.y_p_acc
    assert 0.05 < np.std(noise) / np.sqrt(np.mean(r.y_p_acc**2)) < 0.15
    again = gearsim.sweep(BASE, {"noise_level": [0.0, 0.1], "duration": 0.03}, keep_signals=True,
                          features=gearsim.Features(indicators=()))
    xr.testing.assert_identical(ds, again)  # the noise is drawn from a seed of the case
    with pytest.raises(ParameterError, match="keep_signals needs one duration"):
        gearsim.sweep(BASE, {"duration": [0.03, 0.04]}, keep_signals=True)


def test_features_validate_their_arguments():
    with pytest.raises(ParameterError, match="signal = 'y_q_acc' is not one of"):
        gearsim.Features(signal="y_q_acc")
    with pytest.raises(ParameterError, match="indicators = 'rmss' is not one of"):
        gearsim.Features(indicators=("rmss",))
    with pytest.raises(ParameterError, match=r"bands = \(5.0, 1.0\) is out of range"):
        gearsim.Features(bands=[(5.0, 1.0)])
    with pytest.raises(ParameterError, match="lines = 15000.0 is out of range: below fs/2"):
        gearsim.sweep(BASE, {"duration": 0.03}, features=gearsim.Features(lines=[15000.0]))


def custom_feature(x, response):
    return {"abs_mean": float(np.mean(np.abs(x))), "peak_index": int(np.argmax(x))}


def test_custom_features_travel_to_process_workers(tmp_path):
    f = gearsim.Features(indicators=(), custom=custom_feature)
    ds = gearsim.sweep(BASE, {"motor_torque": [10.0, 20.0], "duration": 0.03}, features=f, store=tmp_path / "s")
    r = gearsim.simulate(BASE.replace(motor_torque=20.0), duration=0.03)
    assert ds.abs_mean.values[1] == np.mean(np.abs(r.y_p_acc)) and ds.peak_index.values[1] == np.argmax(r.y_p_acc)
    opened = gearsim.open_sweep(tmp_path / "s")
    assert opened.abs_mean.values.tolist() == ds.abs_mean.values.tolist()
    assert opened.motor_torque.values.tolist() == [10.0, 20.0]


def test_missing_extras_say_what_to_install(monkeypatch, tmp_path):
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "xarray", None)
        with pytest.raises(ImportError, match=r'pip install "gearsim\[dask\]"'):
            gearsim.sweep(BASE, {"duration": 0.03})
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "zarr", None)
        with pytest.raises(ImportError, match=r'zarr is missing\): pip install "gearsim\[dask\]"'):
            gearsim.sweep(BASE, {"duration": 0.03}, store=tmp_path / "s")
    assert not os.path.exists(tmp_path / "s")


def test_ctrl_c_stops_a_local_sweep_and_keeps_its_finished_batches(tmp_path):
    import _thread
    import threading

    store = tmp_path / "s"
    # 16 cases of 2 s: about 0.1 s each, 0.8 s on two threads at the least
    grid = {"motor_torque": list(np.linspace(10.0, 30.0, 16)), "duration": 2.0}
    f = gearsim.Features(indicators=("rms",))
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gearsim.sweep(BASE, grid, features=f, store=store, batch_size=1, n_threads=2)
    finally:
        timer.cancel()
    stored = len(json.loads((store / "manifest.json").read_text())) if (store / "manifest.json").exists() else 0
    # stopped early, and the batches running at the interrupt finished and were kept
    assert 0 < stored < 16
    ran: list[int] = []
    ds = gearsim.sweep(BASE, grid, features=f, store=store, batch_size=1, map=counting_map(ran))
    assert len(ran) == 16 - stored
    xr.testing.assert_identical(ds, gearsim.sweep(BASE, grid, features=f))


def test_progress_counts_cases_and_needs_no_tqdm(monkeypatch, tmp_path):
    import types

    bars = []

    class FakeBar:
        def __init__(self, total, initial, **kw):
            self.total, self.n, self.closed = total, initial, False
            self.initial = initial
            bars.append(self)

        def update(self, n):
            self.n += n

        def close(self):
            self.closed = True

    grid = {"motor_torque": [10.0, 20.0, 30.0], "duration": 0.03}
    f = gearsim.Features(indicators=("rms",))
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "tqdm", types.SimpleNamespace(tqdm=FakeBar))
        gearsim.sweep(BASE, {**grid, "motor_torque": [10.0]}, features=f, store=tmp_path / "s")
        gearsim.sweep(BASE, grid, features=f, store=tmp_path / "s", batch_size=1)
        gearsim.sweep(BASE, grid, features=f, progress=False)
    assert [(b.total, b.initial, b.n, b.closed) for b in bars] == [(1, 0, 1, True), (3, 1, 3, True)]
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "tqdm", None)  # not installed: silently no bar
        assert gearsim.sweep(BASE, grid, features=f).sizes["case"] == 3


def test_dask_progress_widget_in_jupyter(monkeypatch, reference, thread_client):
    # in a Jupyter kernel a sweep on a client shows Dask's own progress widget over its tasks
    import distributed
    import distributed.utils

    shown = []
    monkeypatch.setattr(distributed.utils, "is_kernel", lambda: True)
    monkeypatch.setattr(distributed, "progress", lambda futures, notebook: shown.append((len(futures), notebook)))
    xr.testing.assert_identical(run(client=thread_client, progress=True), reference)
    assert shown and shown[0][1] is True and shown[0][0] >= 1


def test_review_regressions(tmp_path):
    # the integrator can be swept (its name is a coordinate; the solver that ran a variable)
    ds = gearsim.sweep(BASE, {"method": ["dop853", "radau"], "duration": 0.03},
                       features=gearsim.Features(indicators=("rms",)), progress=False)
    assert ds.method.values.tolist() == ["dop853", "radau"] and ds.solver.values.tolist() == ["dop853", "radau"]
    # an edited custom feature under the same name is not served from the store
    store = tmp_path / "s"
    for value in (1.0, 2.0):
        f = gearsim.Features(indicators=(), custom=lambda x, r, value=value: {"a": value})
        out = gearsim.sweep(BASE, {"duration": 0.03}, features=f, store=store, progress=False)
        assert out.a.values.tolist() == [value]
    # a shared store with different features reopens, missing values NaN
    ds = gearsim.open_sweep(store)
    assert ds.sizes["case"] == 2 and sorted(ds.a.values.tolist()) == [1.0, 2.0]
    with pytest.raises(gearsim.errors.ParameterError, match="is not a gearsim sweep store"):
        gearsim.open_sweep(tmp_path / "typo")
    assert not (tmp_path / "typo").exists()


def test_each_case_is_prepared_once_in_the_caller(monkeypatch):
    # the kernel checks of a case run once, when the sweep resolves it, not again in the worker
    from gearsim import _core

    calls = {"check_case": 0, "check_system": 0}
    for name in calls:
        original = getattr(_core, name)

        def counted(*args, _name=name, _original=original):
            calls[_name] += 1
            return _original(*args)

        monkeypatch.setattr(_core, name, counted)
    grid = {"motor_torque": [10.0, 20.0], "crack_depth": [0.0, 1.0e-3], "duration": 0.03}
    ds = gearsim.sweep(BASE, grid, features=gearsim.Features(indicators=("rms",)), batch_size=2, progress=False)
    assert ds.sizes["case"] == 4
    # check_case once per case; check_system once per case with a crack (in _prepare), and once
    # more per case for the System the case builds (its own construction check)
    assert calls["check_case"] == 4
    assert calls["check_system"] == 2 + 4


def test_the_callers_memory_limit_holds_on_spawned_workers():
    # the job a worker runs is prepared, and pickled, with the caller's memory limit: a worker
    # whose own limit is tiny (1 byte) still runs the case, and the result is the local one
    import multiprocessing
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    from gearsim.sweep.cases import _resolve
    from gearsim.timefrequency import get_memory_limit, temporary_memory_limit

    f = gearsim.Features(indicators=("rms",))
    with temporary_memory_limit(3.0e9):
        case = _resolve(BASE, 0, {"duration": 0.03}, f, False)
    assert case.job.memory_limit == 3.0e9 != get_memory_limit()
    assert pickle.loads(pickle.dumps(case)).job.memory_limit == 3.0e9
    grid = {"motor_torque": [10.0, 20.0], "duration": 0.03}
    local = gearsim.sweep(BASE, grid, features=f, progress=False)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=ctx, initializer=gearsim.timefrequency.set_memory_limit,
                             initargs=(1.0,)) as ex:
        xr.testing.assert_identical(gearsim.sweep(BASE, grid, features=f, map=ex.map, progress=False), local)


def test_a_sweep_case_converts_pinion_rpm_as_system_paper_does():
    f = gearsim.Features(indicators=("rms",))
    from gearsim.sweep.cases import _resolve

    case = _resolve(BASE, 0, {"pinion_rpm": 3000.0, "duration": 0.03}, f, False)
    assert case.simulate["system"].pinion_speed == gearsim.System.paper(pinion_rpm=3000.0).pinion_speed
    for bad, message in ((math.inf, r"pinion_rpm = inf is out of range: a finite number > 0 \(rev/min\)"),
                         (-1.0, r"pinion_rpm = -1.0 is out of range")):
        with pytest.raises(ParameterError, match=r"^case 0 \(pinion_rpm=.*\): " + message):
            gearsim.sweep(BASE, {"pinion_rpm": bad, "duration": 0.03}, features=f)
    with pytest.raises(ParameterError, match="pinion_rpm = 3000.0 and pinion_speed = 100.0 are both given"):
        gearsim.sweep(BASE, {"pinion_rpm": 3000.0, "pinion_speed": 100.0, "duration": 0.03}, features=f)
