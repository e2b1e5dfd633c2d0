"""gearsim.simulate_many: bit for bit one-by-one simulate(), any thread count, errors naming the case."""

import _thread
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import gearsim
from gearsim.errors import GeometryError, ParameterError, ParameterTypeError, SolverError

PAPER = gearsim.System.paper()
LIGHT = PAPER.replace(motor_torque=2.0)
# The static start plus a pinion velocity kick along the line of action (m/s): the teeth
# separate a few times in the backlash.
KICKED = gearsim.simulate(LIGHT, duration=0.001, backlash=5e-6).initial_state + 0.2 * (np.arange(16) == 13)
ARRAYS = ("t", "states", "accelerations", "mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection",
          "initial_state", "atol")

# Cases that take different paths through the kernel: crack, friction, backlash events,
# the measured (oversampled, filtered) output, Radau, a given start state, a transient.
CASES = [
    dict(system=PAPER, duration=0.02),
    dict(system=PAPER, duration=0.02, friction=0.06, crack=gearsim.Crack(1e-3)),
    dict(system=LIGHT, duration=0.02, backlash=5e-6, initial_state=KICKED),
    dict(system=PAPER, duration=0.01, output="measured", transient=0.002),
    dict(system=PAPER, duration=0.01, method="radau", rtol=1e-6),
    dict(system=gearsim.System.paper(pinion_rpm=1800), duration=0.015, initial_state=np.full(16, 1e-7)),
    dict(system=PAPER, duration=0.01, crack=gearsim.Crack.stage2(0.5e-3, tooth=3)),
]


def assert_same(a: gearsim.Response, b: gearsim.Response) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and np.array_equal(x, y), name  # bit for bit, not allclose
    for name in ("method", "mean_mesh_stiffness", "load_torque", "stiffness_ratio", "contact_lost", "stats"):
        assert getattr(a, name) == getattr(b, name), name


@pytest.fixture(scope="module")
def one_by_one() -> list[gearsim.Response]:
    return [gearsim.simulate(**c) for c in CASES]


@pytest.mark.parametrize("n_threads", [1, 2, 3, None])
def test_batch_equals_one_by_one_bit_for_bit(one_by_one, n_threads):
    many = gearsim.simulate_many(CASES, n_threads=n_threads)
    assert len(many) == len(CASES)
    for a, b in zip(many, one_by_one):
        assert_same(a, b)
    assert many[2].contact_lost and many[4].method == "radau" and many[3].t.size == 200


def test_rayon_num_threads_one_gives_the_same_records(one_by_one):
    code = (
        "import gearsim, numpy as np, sys\n"
        "r = gearsim.simulate_many([dict(system=gearsim.System.paper(), duration=0.02, friction=0.06,"
        " crack=gearsim.Crack(1e-3))])[0]\n"
        "sys.stdout.write(r.states.tobytes().hex())\n"
    )
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert bytes.fromhex(out.stdout) == one_by_one[1].states.tobytes()


def test_empty_batch_and_a_generator_of_cases():
    assert gearsim.simulate_many([]) == []
    rs = gearsim.simulate_many(dict(system=PAPER, duration=0.005, friction=mu) for mu in (0.0, 0.1))
    assert [r.system.friction_coefficient for r in rs] == [0.0, 0.1]


def test_an_invalid_case_is_named_before_anything_runs():
    with pytest.raises(ParameterError, match=r"^case 2: duration = -1.0 is out of range"):
        gearsim.simulate_many([CASES[0], CASES[0], dict(system=PAPER, duration=-1.0)])
    with pytest.raises(ParameterError, match=r"case 1: 'frictoin' is not an argument of simulate\(\)"):
        gearsim.simulate_many([CASES[0], dict(system=PAPER, duration=0.01, frictoin=0.1)])
    with pytest.raises(ParameterTypeError, match="case 0: must be a dict"):
        gearsim.simulate_many([PAPER])
    with pytest.raises(ParameterTypeError, match="cases must be a sequence"):
        gearsim.simulate_many(CASES[0])
    with pytest.raises(ParameterError, match="n_threads = 0"):
        gearsim.simulate_many(CASES[:1], n_threads=0)


def test_kernel_failures_name_the_case_and_keep_their_class():
    with pytest.raises(SolverError, match=r"^case 1: step limit") as info:
        gearsim.simulate_many([CASES[0], dict(system=PAPER, duration=0.01, max_steps=50)])
    assert 0 < info.value.time < 0.01
    # a crack through the whole tooth: its geometry, resolved before any case runs, knows
    with pytest.raises(ParameterError, match=r"^case 1: crack depth = 0.02 is out of range"):
        gearsim.simulate_many([CASES[0], dict(system=PAPER, duration=0.01, crack=gearsim.Crack(20e-3))])
    assert issubclass(GeometryError, ParameterError)


def test_ctrl_c_stops_a_long_batch():
    cases = [dict(system=PAPER, duration=30.0)] * 4  # ~20 s each if not interrupted
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gearsim.simulate_many(cases, n_threads=2)
    finally:
        timer.cancel()
    # Without cancellation the interrupt would only land after the whole batch (> 40 s):
    # this bound is what makes the test able to fail.
    assert time.perf_counter() - start < 10.0


def test_batches_from_python_threads_match(one_by_one):
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as ex:
        batches = list(ex.map(lambda c: gearsim.simulate_many(c, n_threads=1), [CASES[:3], CASES[3:]]))
    for a, b in zip(batches[0] + batches[1], one_by_one):
        assert_same(a, b)
