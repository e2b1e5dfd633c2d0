"""Long runs and ``outputs=``: a record too large for the memory limit is refused before
anything is allocated (a MemoryLimitError, not an aborted interpreter), and a run can keep
only the signals it needs, bit for bit those of a full run."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import gearsim
from gearsim import _core
from gearsim.dynamics import SIGNALS
from gearsim.dynamics.simulation import _prepare
from gearsim.errors import MemoryLimitError, ParameterError, ParameterTypeError
from gearsim.timefrequency import temporary_memory_limit

PAPER = gearsim.System.paper()
KEPT = ("y_p_acc", "theta_p_vel", "x_g", "mesh_force", "dte")


@pytest.mark.parametrize("duration", [1e4, 1e7])
def test_long_durations_raise_memory_limit_error(duration):
    with pytest.raises(MemoryLimitError, match=r"would need [0-9.]+ GiB \(limit 2\.000 GiB\).*outputs=.*set_memory_limit"):
        gearsim.simulate(PAPER, duration=duration)
    with pytest.raises(MemoryLimitError, match="at 5 x fs"):
        gearsim.simulate(PAPER, duration=duration, output="measured", outputs="y_p_acc")


@pytest.mark.parametrize("call", [
    "gearsim.simulate(gearsim.System.paper(), duration={d})",
    "gearsim.simulate_many([dict(system=gearsim.System.paper(), duration=0.01), dict(system=gearsim.System.paper(), duration={d})])",
])
@pytest.mark.parametrize("duration", [1e4, 1e7])
def test_long_runs_do_not_kill_the_interpreter(call, duration):
    code = textwrap.dedent(f"""
        import gearsim
        try:
            {call.format(d=duration)}
        except gearsim.errors.MemoryLimitError as e:
            print("refused:", e)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("refused:") and "GiB" in out.stdout


def test_huge_counts_are_refused_not_overflowed():
    with pytest.raises(MemoryLimitError):
        gearsim.simulate(PAPER, duration=1e300)
    with pytest.raises(ParameterError, match="transient \\+ duration"):
        gearsim.simulate(PAPER, duration=0.01, transient=1e300)


def test_simulate_many_refuses_the_long_case_only():
    ok, long = dict(system=PAPER, duration=0.01), dict(system=PAPER, duration=1e4)
    with pytest.raises(MemoryLimitError, match="^case 1: this simulation"):
        gearsim.simulate_many([ok, long])
    # the core returns the error of the refused case and runs the others
    jobs = [_prepare(**ok), dataclasses.replace(_prepare(**ok), memory_limit=1e3)]
    out = _core.simulate_many(jobs)
    assert isinstance(out[0], dict) and out[0]["t"].size == 200
    assert isinstance(out[1], MemoryLimitError)


def test_cli_long_run_exit_status_2_one_line(tmp_path):
    cfg = tmp_path / "long.toml"
    cfg.write_text("[simulate]\nduration = 1e7\n")
    out = subprocess.run([sys.executable, "-m", "gearsim", "simulate", str(cfg), "--out", str(tmp_path / "r.npz")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "[simulate]" in lines[0] and "GiB" in lines[0]
    assert not (tmp_path / "r.npz").exists()


@pytest.mark.parametrize("output", ["points", "measured"])
def test_kept_signals_are_bit_identical_to_a_full_run(output):
    args = dict(system=PAPER, duration=0.02, friction=0.05, crack=gearsim.Crack(1e-3), output=output)
    full = gearsim.simulate(**args)
    part = gearsim.simulate(**args, outputs=KEPT)
    assert part.outputs == ("x_g", "theta_p_vel", "y_p_acc", "mesh_force", "mesh_deflection")  # record order
    np.testing.assert_array_equal(part.t, full.t)
    for name in KEPT:
        np.testing.assert_array_equal(part.signal(name), full.signal(name))
    assert set(part.arrays) == {"states", "accelerations", "mesh_force", "mesh_deflection"}
    assert part.arrays["states"].shape == (400, 2) and part.arrays["accelerations"].shape == (400, 1)


def test_fewer_outputs_let_a_refused_run_pass():
    full, one = _prepare(PAPER, 0.05), _prepare(PAPER, 0.05, outputs="y_p_acc")
    # the estimate counts the time and each column kept (8 bytes a value): the core's
    # record has one column per name of SIGNALS but the alias dte
    assert _core.check_case(full) == 1000 * 8 * len(SIGNALS)
    assert _core.check_case(one) == 1000 * 8 * 2
    measured = _prepare(PAPER, 0.05, output="measured")
    assert _core.check_case(measured) > 5 * _core.check_case(full)
    with temporary_memory_limit(1e5):
        with pytest.raises(MemoryLimitError, match="1000 samples of 28 signals"):
            gearsim.simulate(PAPER, duration=0.05)
        r = gearsim.simulate(PAPER, duration=0.05, outputs="y_p_acc")
    assert r.y_p_acc.size == 1000


def test_a_signal_not_kept_raises_naming_what_was_kept():
    r = gearsim.simulate(PAPER, duration=0.005, outputs=("y_p_acc", "mesh_force"))
    for name in ("y_p", "theta_g_vel", "x_p_acc", "friction_force", "mesh_stiffness", "dte"):
        with pytest.raises(ParameterError, match=rf"^{name} was not kept: .*outputs=\('y_p_acc', 'mesh_force'\)"):
            r.signal(name)
    with pytest.raises(ParameterError, match="states .* was not kept whole"):
        r.states
    with pytest.raises(ParameterError, match="accelerations .* was not kept whole"):
        r.accelerations
    with pytest.raises(AttributeError):
        r.no_such_signal
    # naming every signal is an ordinary, full record
    assert gearsim.simulate(PAPER, duration=0.005, outputs=SIGNALS).outputs is None


def test_save_load_and_rerun_keep_the_outputs(tmp_path):
    r = gearsim.simulate(PAPER, duration=0.01, friction=0.03, outputs=KEPT)
    back = gearsim.load(r.save(tmp_path / "r"))
    assert back.outputs == r.outputs and set(back.arrays) == set(r.arrays)
    for name in KEPT:
        np.testing.assert_array_equal(back.signal(name), r.signal(name))
    again = gearsim.simulate(**back.rerun_arguments())
    assert again.outputs == r.outputs
    np.testing.assert_array_equal(again.y_p_acc, r.y_p_acc)
    full = gearsim.load(gearsim.simulate(PAPER, duration=0.01).save(tmp_path / "full"))
    assert full.outputs is None and full.states.shape == (200, 16)


@pytest.mark.parametrize("bad, error, match", [
    (("y_p_acc", "y_p_jerk"), ParameterError, "outputs = 'y_p_jerk' is not one of 'theta_m', .*'mesh_deflection', 'dte'"),
    ((), ParameterError, r"outputs = \(\) is out of range: at least one signal name"),
    ([], ParameterError, "at least one signal name"),
    (42, ParameterTypeError, "outputs must be None, a signal name or a sequence of them, got int"),
    (b"y_p_acc", ParameterTypeError, "got bytes"),
    ({"y_p_acc": 1}, ParameterTypeError, "got dict"),
    ((1, 2), ParameterError, "outputs = 1 is not one of"),
])
def test_bad_outputs_are_refused(bad, error, match):
    with pytest.raises(error, match=match):
        gearsim.simulate(PAPER, duration=0.005, outputs=bad)
    with pytest.raises(error, match="^case 0: "):
        gearsim.simulate_many([dict(system=PAPER, duration=0.005, outputs=bad)])


def test_bad_outputs_message_lists_every_signal():
    with pytest.raises(ParameterError) as e:
        gearsim.simulate(PAPER, duration=0.005, outputs="acc")
    assert all(repr(name) in str(e.value) for name in SIGNALS)


def test_simulate_many_passes_outputs_through():
    cases = [dict(system=PAPER, duration=0.01, outputs="y_p_acc"), dict(system=PAPER, duration=0.01)]
    part, full = gearsim.simulate_many(cases, n_threads=2)
    assert part.outputs == ("y_p_acc",) and full.outputs is None
    np.testing.assert_array_equal(part.y_p_acc, full.y_p_acc)


def test_sweep_passes_outputs_through():
    features = gearsim.Features(indicators=("rms", "kurtosis"))
    grid = {"motor_torque": [10.0, 20.0], "duration": 0.03}
    full = gearsim.sweep(PAPER, grid, features=features, progress=False)
    part = gearsim.sweep(PAPER, {**grid, "outputs": "y_p_acc, mesh_force"}, features=features, progress=False)
    np.testing.assert_array_equal(part.rms.values, full.rms.values)
    np.testing.assert_array_equal(part.kurtosis.values, full.kurtosis.values)
    with pytest.raises(ParameterError, match="does not keep 'y_p_acc', the signal the features are computed from"):
        gearsim.sweep(PAPER, {**grid, "outputs": "mesh_force"}, features=features, progress=False)
    with pytest.raises(ParameterError, match="outputs = 'y_p_jerk' is not one of"):
        gearsim.sweep(PAPER, {**grid, "outputs": "y_p_jerk"}, features=features, progress=False)


def test_config_outputs(tmp_path):
    from gearsim.cli import main

    cfg = tmp_path / "run.toml"
    cfg.write_text('[simulate]\nduration = 0.01\noutputs = ["y_p_acc"]\n')
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "r.npz")]) == 0
    assert gearsim.load(tmp_path / "r.npz").outputs == ("y_p_acc",)
    cfg.write_text('[simulate]\nduration = 0.01\noutputs = "y_p_acc"\n')
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "r.npz")]) == 2
    cfg.write_text('[simulate]\nduration = 0.01\noutputs = ["y_p_jerk"]\n')
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "r.npz")]) == 2


def test_hasattr_tells_whether_a_record_holds_a_signal():
    # the not-kept error is also an AttributeError: hasattr/getattr with a default work
    r = gearsim.simulate(PAPER, duration=0.005, outputs="y_p_acc")
    assert hasattr(r, "y_p_acc") and not hasattr(r, "x_p") and not hasattr(r, "mesh_force")
    assert getattr(r, "dte", None) is None and not hasattr(r, "states")
    with pytest.raises(gearsim.errors.SignalNotKeptError, match=r"outputs=\('y_p_acc',\)"):
        r.x_p
    full = gearsim.simulate(PAPER, duration=0.005)
    assert hasattr(full, "x_p") and hasattr(full, "states")


# ---- the memory available, and large records that fit ----------------------------------------

GIB = 1024**3
# 300 s of every signal at 20 kHz: 6e6 samples of 232 bytes, 1.296 GiB, under the 2 GiB limit
LONG = dict(system=PAPER, duration=300.0)


@pytest.fixture
def no_run(monkeypatch):
    """Nothing may start: every check runs before the kernel allocates the record."""
    def refuse(*args, **kwargs):
        raise AssertionError("the kernel was called")

    monkeypatch.setattr(_core, "simulate", refuse)
    monkeypatch.setattr(_core, "simulate_many", refuse)
    return monkeypatch


def test_a_record_larger_than_the_memory_available_is_refused_before_anything_runs(no_run):
    no_run.setattr(gearsim._memory, "available_memory", lambda: 1.0 * GIB)
    with pytest.raises(MemoryLimitError, match=r"^this simulation \(6000000 samples of 28 signals\) would need 1\.296 GiB, "
                       r"more than the 1\.000 GiB of memory available now: shorten the duration, lower fs .*outputs="):
        gearsim.simulate(**LONG)
    with pytest.raises(MemoryLimitError, match=r"^case 1: this simulation \(6000000 samples"):
        gearsim.simulate_many([dict(system=PAPER, duration=0.01), LONG])
    with pytest.raises(MemoryLimitError, match=r"^case 1 \(duration=300\.0\): this simulation"):
        gearsim.sweep(PAPER, [{"duration": 0.03}, {"duration": 300.0}], features=gearsim.Features(indicators=("rms",)))
    _prepare(**LONG, outputs="y_p_acc")  # one signal, 16 bytes a sample: 0.09 GiB fits


def test_a_record_above_half_the_limit_warns_with_its_size(no_run):
    from gearsim.errors import ValidityWarning

    no_run.setattr(gearsim._memory, "available_memory", lambda: 64.0 * GIB)
    with pytest.warns(ValidityWarning, match=r"^this simulation \(6000000 samples of 28 signals\) will need 1\.296 GiB, more "
                      r"than half the memory limit \(2\.000 GiB\): shorten the duration, lower fs .*outputs=") as w:
        with pytest.raises(AssertionError, match="the kernel was called"):
            gearsim.simulate(**LONG)
    assert w[0].filename == __file__  # at the line that asked for it
    # below half the limit, with the limit raised, or the memory available unknown: silent
    # (pytest turns any warning into an error)
    _prepare(**LONG, outputs="y_p_acc")
    with temporary_memory_limit(4 * GIB):
        _prepare(**LONG)
        with pytest.warns(ValidityWarning, match=r"will need 2\.593 GiB, more than half the memory limit \(4\.000 GiB\)"):
            _prepare(PAPER, duration=600.0)
    no_run.setattr(gearsim._memory, "available_memory", lambda: None)  # unknown: the limit alone
    with pytest.raises(MemoryLimitError, match=r"would need 2\.593 GiB \(limit 2\.000 GiB\)"):
        _prepare(PAPER, duration=600.0)


def test_the_memory_available_is_read_from_the_system(tmp_path):
    from gearsim._memory import _read_bytes, available_memory

    if sys.platform.startswith("linux"):
        a = available_memory()
        assert a is not None and 0 < a < 2**60
    (tmp_path / "max").write_text("max\n")
    (tmp_path / "current").write_text("123456\n")
    assert _read_bytes(str(tmp_path / "max")) is None and _read_bytes(str(tmp_path / "current")) == 123456.0
    assert _read_bytes(str(tmp_path / "missing")) is None
