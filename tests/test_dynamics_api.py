"""The dynamics contract: System, simulate, Response, save/load, errors, Ctrl-C."""

import _thread
import dataclasses
import math
import signal
import threading
import time

import matplotlib
import numpy as np
import pytest

import gearsim
from gearsim.dynamics.simulation import antialias_filter
from gearsim.errors import ParameterError, ParameterTypeError, SolverError

matplotlib.use("Agg")
PAPER = gearsim.System.paper()


def test_paper_defaults_and_their_units():
    s = PAPER
    assert (s.pinion_mass, s.wheel_mass) == (0.3083, 0.4439)
    assert (s.pinion_inertia, s.wheel_inertia) == (0.963e-4, 1.998e-4)
    assert (s.motor_inertia, s.load_inertia) == (0.0043, 0.0045)
    assert (s.bearing_stiffness, s.bearing_damping) == (6.56e8, 1.8e3)
    assert (s.motor_coupling_stiffness, s.motor_coupling_damping) == (4.4e4, 5.0)
    assert s.motor_torque == 20.0 and s.pinion_rpm == pytest.approx(2400.0)
    assert s.mesh_frequency == pytest.approx(1000.0)
    assert s.wheel_rotation_frequency == pytest.approx(100 / 3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.motor_torque = 30.0
    assert gearsim.System.from_dict(s.to_dict()) == s


def test_response_names_and_shapes():
    r = gearsim.simulate(PAPER, duration=0.01, fs=40_000.0)
    assert r.t.shape == (400,) and r.states.shape == (400, 16) and r.accelerations.shape == (400, 8)
    np.testing.assert_array_equal(r.t, np.arange(400) / 40_000.0)
    np.testing.assert_array_equal(r.y_p, r.states[:, 5])
    np.testing.assert_array_equal(r.y_p_vel, r.states[:, 13])
    np.testing.assert_array_equal(r.theta_g_acc, r.accelerations[:, 2])
    assert r.method == "dop853" and r.stats["rhs_evaluations"] > 0
    assert r.load_torque == pytest.approx(24.0)  # T_m Z2/Z1 without friction
    with pytest.raises(AttributeError):
        r.z_p
    d = r.to_dict()
    assert d["system"]["motor_torque"] == 20.0 and d["crack"] is None


def test_transient_is_discarded_on_the_same_time_grid():
    full = gearsim.simulate(PAPER, duration=0.03)
    late = gearsim.simulate(PAPER, duration=0.01, transient=0.02)
    assert late.t[0] == pytest.approx(0.02)
    # sampling does not steer the step sequence, so the later record is the same numbers
    np.testing.assert_array_equal(late.states, full.states[400:])


def test_accelerations_are_the_derivative_of_the_velocities():
    r = gearsim.simulate(PAPER, duration=0.004, fs=2_000_000.0)
    # central differences of the sampled velocity, away from the stiffness jumps
    dv = (r.states[2:, 8:] - r.states[:-2, 8:]) * r.fs / 2
    a = r.accelerations[1:-1]
    err = np.median(np.abs(dv - a), axis=0)
    assert np.all(err <= 1e-3 * np.abs(a).max(axis=0) + 1e-12)


def test_save_load_round_trip_and_rerun(tmp_path):
    r = gearsim.simulate(PAPER, duration=0.005, crack=gearsim.Crack(1e-3, tooth=3), friction=0.03)
    path = r.save(tmp_path / "run.npz")
    back = gearsim.load(path)
    np.testing.assert_array_equal(back.states, r.states)
    assert back.system == r.system and back.crack == r.crack and back.system.friction_coefficient == 0.03
    again = gearsim.simulate(**back.rerun_arguments())
    np.testing.assert_array_equal(again.states, r.states)  # deterministic: bit for bit


def test_plot_response():
    r = gearsim.simulate(PAPER, duration=0.005)
    ax = r.plot("y_p")
    assert ax.get_ylabel() == "y_p displacement (m)" and ax.get_xlabel() == "time (s)"
    ax = gearsim.plot.plot_spectrum(r.y_p_acc, r.fs, mesh_frequency=1000.0, sideband_spacing=40.0)
    assert ax.get_xlabel() == "frequency (Hz)"
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.mark.parametrize("name", ["pinion_mass", "wheel_mass", "pinion_inertia", "motor_inertia", "load_inertia",
                                  "bearing_stiffness", "motor_coupling_stiffness", "motor_torque", "pinion_speed"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_non_positive_parameters(name, value):
    with pytest.raises(ParameterError, match=rf"{name} = {value} is out of range: a finite number > 0"):
        PAPER.replace(**{name: value})


@pytest.mark.parametrize("name", ["bearing_damping", "mesh_damping_ratio", "friction_coefficient", "backlash"])
def test_negative_parameters(name):
    with pytest.raises(ParameterError, match=rf"{name} = -1.0 is out of range: a finite number >= 0"):
        PAPER.replace(**{name: -1.0})


def test_option_names():
    with pytest.raises(ParameterError, match="mesh_damping = 'viscous' is not one of"):
        PAPER.replace(mesh_damping="viscous")
    with pytest.raises(ParameterTypeError, match="pair must be a gearsim.GearPair"):
        gearsim.System(pair=None)
    with pytest.raises(ParameterError, match="pinion_rpm = 0.0"):
        gearsim.System.paper(pinion_rpm=0.0)


def test_simulate_arguments():
    with pytest.raises(ParameterError, match="duration = 0.0 is out of range"):
        gearsim.simulate(PAPER, duration=0.0)
    with pytest.raises(ParameterError, match="duration = -1.0"):
        gearsim.simulate(PAPER, duration=-1.0)
    with pytest.raises(ParameterError, match=r"fs = 1500.0 is out of range: fs >= 2 x mesh frequency = 2000.0 Hz"):
        gearsim.simulate(PAPER, duration=0.01, fs=1500.0)
    with pytest.raises(ParameterError, match="fs = nan"):
        gearsim.simulate(PAPER, duration=0.01, fs=math.nan)
    with pytest.raises(ParameterError, match="rtol = 0.1 is out of range"):
        gearsim.simulate(PAPER, duration=0.01, rtol=0.1)
    with pytest.raises(ParameterError, match="friction_coefficient = -0.1"):
        gearsim.simulate(PAPER, duration=0.01, friction=-0.1)
    with pytest.raises(ParameterError, match="atol"):
        gearsim.simulate(PAPER, duration=0.01, atol=np.ones(3))
    with pytest.raises(ParameterError, match="transient = -0.1"):
        gearsim.simulate(PAPER, duration=0.01, transient=-0.1)
    with pytest.raises(ParameterError, match="tvms = 'rectangular' has no crack model"):
        gearsim.simulate(PAPER.replace(tvms="rectangular"), duration=0.01, crack=gearsim.Crack(1e-3))
    with pytest.raises(ParameterError, match="tooth = 40"):
        gearsim.simulate(PAPER, duration=0.01, crack=gearsim.Crack(1e-3, tooth=40))
    with pytest.raises(ParameterError, match="initial_state"):
        gearsim.simulate(PAPER, duration=0.01, initial_state=np.zeros(15))


def test_solver_failure_raises_with_the_time_reached():
    with pytest.raises(SolverError, match=r"step limit .* at t = ") as info:
        gearsim.simulate(PAPER, duration=0.01, max_steps=50)
    assert 0 < info.value.time < 0.01
    assert isinstance(info.value, RuntimeError) and isinstance(info.value, gearsim.GearsimError)


def test_ctrl_c_interrupts_a_long_simulation():
    # Python's own SIGINT handler for the duration: interrupt_main() does nothing when the
    # handler is not a Python one, and something earlier in a full session can leave another
    # (the full suite met it twice, no subset of the files before this one does). Ctrl-C is
    # pressed every 0.3 s until the call returns: a KeyboardInterrupt that lands in a
    # finalizer the garbage collector runs at that moment is swallowed by Python.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    stop = threading.Event()

    def press():
        while not stop.wait(0.3):
            _thread.interrupt_main()

    presser = threading.Thread(target=press, daemon=True)
    start = time.perf_counter()
    presser.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gearsim.simulate(PAPER, duration=60.0)  # ~10 s of work if not interrupted
    finally:
        stop.set()
        presser.join()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - start < 2.0


def test_threads_run_concurrently_and_match_serial():
    from concurrent.futures import ThreadPoolExecutor

    cases = [dict(friction=mu) for mu in (0.0, 0.02, 0.04, 0.06)]
    serial = [gearsim.simulate(PAPER, duration=0.02, **c).states for c in cases]
    with ThreadPoolExecutor(2) as ex:
        threaded = list(ex.map(lambda c: gearsim.simulate(PAPER, duration=0.02, **c).states, cases))
    for a, b in zip(serial, threaded):
        np.testing.assert_array_equal(a, b)


def test_radau_agrees_with_dop853_and_auto_picks_by_stiffness():
    a = gearsim.simulate(PAPER, duration=0.02, method="dop853", rtol=1e-10)
    b = gearsim.simulate(PAPER, duration=0.02, method="radau", rtol=1e-10)
    assert a.method == "dop853" and b.method == "radau"
    for i in range(16):
        ptp = np.ptp(a.states[:, i])
        if ptp > 0:
            # two independent integrators at rtol 1e-10: 1e-6 of each signal's range
            assert np.abs(a.states[:, i] - b.states[:, i]).max() <= 1e-6 * ptp, i
    assert gearsim.simulate(PAPER, duration=0.005).method == "dop853"
    assert a.stiffness_ratio < 6
    # the stiff reading of the paper's coupling damping (5e5 N m s/rad): lambda ~ -5e9 1/s
    stiff = PAPER.replace(motor_coupling_damping=5e5, load_coupling_damping=5e5)
    r = gearsim.simulate(stiff, duration=0.01)
    assert r.method == "radau" and r.stiffness_ratio > 1e3
    with pytest.raises(SolverError):
        gearsim.simulate(stiff, duration=0.01, method="dop853", max_steps=200_000)


def test_measured_output_removes_aliasing():
    # the truth: y_p'' has the lines of y_p times -w^2, and the displacement's harmonics fall
    # off as 1/n^3, so point samples of it at 400 kHz fold nothing that matters onto them
    true = gearsim.simulate(PAPER, duration=0.15, transient=0.1, fs=400_000.0, outputs=("y_p", "dte"))
    points = gearsim.simulate(PAPER, duration=0.15, transient=0.1)
    measured = gearsim.simulate(PAPER, duration=0.15, transient=0.1, output="measured")
    np.testing.assert_allclose(measured.t, points.t)

    def lines(x, ks):  # 0.15 s at any rate: 6.67 Hz bins, the k-th mesh line in bin 150 k
        return (np.abs(np.fft.rfft(x)) * 2 / len(x))[[150 * k for k in ks]]

    ks = np.arange(1, 8)  # 1-7 kHz: inside the filter's flat passband (0.4 fs = 8 kHz)
    f, dt = 1000.0 * ks, 1 / (5 * 20_000.0)
    # the chain's response: the FIR's (1e-4 from 1 here) times the triangle average's
    response = (np.cos(np.outer(2 * np.pi * f * dt, np.arange(251) - 125)) @ antialias_filter()) * np.sinc(f * dt) ** 2
    truth = (2 * np.pi * f) ** 2 * lines(true.y_p, ks)
    # 5 fs = 100 f_mesh: the folds the average leaves, (f dt)^2 = 1e-4 to 5e-3 of folds of 1 to
    # 8 times the lines, land on the lines themselves
    np.testing.assert_allclose(lines(measured.y_p_acc, ks) / response, truth, rtol=1e-2)
    # point samples at 20 kHz fold the 13 kHz mesh mode onto the mesh lines
    assert lines(points.y_p_acc, [1])[0] > 5 * truth[0]
    # the coordinates keep their folds; for the displacement those are small: the 100th
    # mesh harmonic, which 100 kHz folds onto DC, is 2e-5 of the mean deflection
    assert measured.dte.mean() == pytest.approx(true.dte.mean(), rel=1e-4)


def test_simd_dispatch_is_bit_for_bit():
    # the AVX2 build of the integrator widens element-wise arithmetic only (no FMA, no
    # re-association): a data set must not depend on the analyst's CPU
    import os
    import subprocess
    import sys

    code = ("import gearsim, hashlib; r = gearsim.simulate(gearsim.System.paper(), duration=0.02, friction=0.05,"
            " crack=gearsim.Crack(1e-3)); print(hashlib.sha256(r.states.tobytes() + r.accelerations.tobytes()).hexdigest())")
    env = dict(os.environ)
    fast = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout
    env["GEARSIM_BASELINE_SIMD"] = "1"
    base = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout
    assert fast == base and len(fast.strip()) == 64


def test_a_measured_record_reruns_as_measured(tmp_path):
    # rerun_arguments carried no output=, so a measured record re-ran as point samples
    r = gearsim.simulate(PAPER, duration=0.005, output="measured")
    back = gearsim.load(r.save(tmp_path / "measured.npz"))
    assert back.output == "measured" and back.rerun_arguments()["output"] == "measured"
    again = gearsim.simulate(**back.rerun_arguments())
    np.testing.assert_array_equal(again.y_p_acc, r.y_p_acc)
    points = gearsim.simulate(PAPER, duration=0.005)
    assert points.output == "points" and not np.array_equal(points.y_p_acc, r.y_p_acc)
