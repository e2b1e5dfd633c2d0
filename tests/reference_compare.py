"""Comparison helpers of the tests that hold gearsim against the SciPy references
(test_dynamics_reference.py, test_contact_reference.py, test_fault_reference.py)."""
import time

import numpy as np

import gearsim
from reference_eom import ACC_NAMES, STATE_NAMES

MESH = ("mesh_force", "friction_force", "mesh_deflection", "mesh_stiffness")


def compare(a, b, names):
    """{name: max |a - b| / ptp(b)} per column of the (n, m) arrays a and b. A column of zero
    range has no scale to be relative to, so it must be exactly 0 in both."""
    out = {}
    for j, name in enumerate(names):
        rng = np.ptp(b[:, j])
        if rng == 0.0:
            assert np.all(a[:, j] == 0.0) and np.all(b[:, j] == 0.0), f"{name} not exactly 0"
            out[name] = 0.0
        else:
            out[name] = float(np.max(np.abs(a[:, j] - b[:, j])) / rng)
    return out


def compare_run(r, ref):
    """compare() of a Response against a reference result: states, accelerations, MESH."""
    ratios = compare(np.asarray(r.states), ref.states, STATE_NAMES)
    ratios.update(compare(np.asarray(r.accelerations), ref.accelerations, ACC_NAMES))
    a = np.column_stack([np.asarray(getattr(r, m), float) for m in MESH])
    b = np.column_stack([getattr(ref, m) for m in MESH])
    ratios.update(compare(a, b, MESH))
    return ratios


def cached_run(cache, case, cases, reference, *, fs):
    """(Response, reference result, gearsim seconds) of ``cases[case]()`` = (system, simulate
    keywords, duration), computed once per case: the reference run costs seconds and several
    tests read it. ``reference(response, t_final=duration)``. A failure is cached as well and
    raised again for every test of the case."""
    if case not in cache:
        system, kw, duration = cases[case]()
        t0 = time.perf_counter()
        try:
            r = gearsim.simulate(system, duration=duration, fs=fs, rtol=1e-10, transient=0.0,
                                 max_steps=2_000_000, **kw)
            t_gs = time.perf_counter() - t0
            cache[case] = (r, reference(r, t_final=duration), t_gs)
        except Exception as exc:  # noqa: BLE001 - cached, re-raised for every test of the case
            cache[case] = exc
    if isinstance(cache[case], Exception):
        raise cache[case]
    return cache[case]
