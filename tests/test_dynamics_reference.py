"""gearsim's 8-DOF dynamics against the independent SciPy reference (tests/reference_dynamics.py).

Two groups:

* ``test_refcheck_*``: REFERENCE SELF-CHECKS. They exercise only reference_dynamics.py (with
  duck-typed stand-ins for gearsim.System / Response and gearsim's stiffness API), so they run
  without gearsim's dynamics: mode logic, x = 0 without friction, energy conservation,
  static rest, backlash shift, right-hand limit at breakpoints, tolerance convergence, friction
  scaling and power (docs/dynamics.md §14).
* ``test_gearsim_*``: gearsim.simulate against the reference at sample level over 0.2 s:
  max |gearsim - reference| <= 1e-6 * ptp(reference) per state and acceleration column
  (columns with zero range must be exactly 0 in gearsim).
"""
import dataclasses
import math
import time

import numpy as np
import pytest

import gearsim
import reference_dynamics as rd
from reference_compare import compare


RPM = 2.0 * math.pi / 60.0
TOL = 1e-6            # max sample error / signal range
DURATION = 0.2


# ============================================================================ reference self-checks
def _energy(sysm, K, load_torque, z):
    """E_phi of docs/dynamics.md §14 (2) for constant K, frictionless, undamped; z is (n, 16)."""
    pair = sysm.pair
    Rbp, Rbg, b = pair.pinion.base_radius, pair.wheel.base_radius, sysm.backlash
    pm, pp, pg, pl, xp, yp, xg, yg = z[:, :8].T
    v = z[:, 8:]
    I = np.array([sysm.motor_inertia, sysm.pinion_inertia, sysm.wheel_inertia, sysm.load_inertia])
    m = np.array([sysm.pinion_mass] * 2 + [sysm.wheel_mass] * 2)
    u = Rbp * pp - Rbg * pg - yp + yg
    f = np.where(u > b, u - b, np.where(u < -b, u + b, 0.0))
    kinetic = 0.5 * (v[:, :4] ** 2 @ I) + 0.5 * (v[:, 4:] ** 2 @ m)
    potential = (0.5 * sysm.bearing_stiffness * (xp ** 2 + yp ** 2 + xg ** 2 + yg ** 2)
                 + 0.5 * sysm.motor_coupling_stiffness * (pm - pp) ** 2
                 + 0.5 * sysm.load_coupling_stiffness * (pg - pl) ** 2 + 0.5 * K * f ** 2)
    work = -sysm.motor_torque * pm + load_torque * pl
    return kinetic + potential + work, kinetic


def test_refcheck_mode_logic(paper_pair):
    """Breakpoint fractions, slots, tooth numbers and friction signs for the paper pair."""
    sysm = rd.standin_system(tvms="rectangular")
    p = rd._params(sysm, 24.0, 3.8e8)
    fr = rd.breakpoint_fractions(p)
    assert fr[0] == 0.0
    np.testing.assert_allclose(fr[1:], [0.6326, 0.8268], atol=1e-4)
    assert p.Tmesh == pytest.approx(1e-3, rel=1e-12)
    h = object()
    curves = (h, "cracked", gearsim.Crack(1.5e-3, tooth=3))
    T = p.Tmesh
    double = rd.mode_at(0.3 * T, p, curves)
    assert [sl[3] for sl in double] == [0, 24] and [sl[4] for sl in double] == [0, 29]
    assert [sl[2] for sl in double] == [-1.0, 1.0]          # new pair in approach, old in recess
    assert [sl[2] for sl in rd.mode_at(0.7 * T, p, curves)] == [-1.0]
    assert [sl[2] for sl in rd.mode_at(0.9 * T, p, curves)] == [1.0]
    m3 = rd.mode_at(3.3 * T, p, curves)
    assert [sl[3] for sl in m3] == [3, 2] and m3[0][1] == "cracked" and m3[1][1] is h
    m28 = rd.mode_at(28.3 * T, p, curves)                    # pinion tooth 3 again, 25 later
    assert m28[0][3] == 3 and m28[0][1] == "cracked"
    wheel = (h, "cracked", gearsim.Crack(1.5e-3, tooth=3, gear="wheel"))
    assert rd.mode_at(28.3 * T, p, wheel)[0][1] is h         # wheel tooth 28 % 30 = 28
    assert rd.mode_at(33.3 * T, p, wheel)[0][1] == "cracked"  # wheel tooth 33 % 30 = 3
    bps = rd.breakpoints(p, 0.0, 0.0021, samples=np.arange(43) / 20000.0)
    assert bps[0] == pytest.approx(0.6326e-3, rel=1e-3) and 1e-3 in bps and 2e-3 in bps
    # s_j continuous and inside [s_A, s_D] over the segment
    for off, *_ in double:
        s0, s1 = off + p.V * 0.0, off + p.V * fr[1] * T
        assert paper_pair.contact_start - 1e-15 <= min(s0, s1)
        assert max(s0, s1) <= paper_pair.contact_end + 1e-15


def test_refcheck_x_zero_without_friction():
    sysm = rd.standin_system()
    r = rd.standin_response(sysm, duration=0.01)
    ref = rd.reference_simulate(r)
    for j in (4, 6, 12, 14):
        assert np.all(ref.states[:, j] == 0.0)
    assert np.all(ref.accelerations[:, [4, 6]] == 0.0)
    assert np.ptp(ref.states[:, 5]) > 1e-8           # y does move (TVMS excitation)


@pytest.mark.parametrize("backlash", [0.0, 1e-6])
def test_refcheck_energy_conserved(backlash):
    """docs/dynamics.md §14 (2): undamped, frictionless, constant K, balanced torques conserve E_phi.

    With b = 1e-6 m and a low torque the kick makes the teeth separate (events), and E still
    holds because the dead-zone potential is C1.
    """
    pair = gearsim.GearPair.paper()
    K = 3.8e8
    Tm = 20.0 if backlash == 0.0 else 2.0
    sysm = rd.standin_system(bearing_damping=0.0, motor_coupling_damping=0.0,
                             load_coupling_damping=0.0, mesh_damping_ratio=0.0,
                             curve=rd.constant_total_curve(pair, K), motor_torque=Tm,
                             backlash=backlash)
    TL = Tm * pair.wheel.base_radius / pair.pinion.base_radius
    z0 = rd.static_state(sysm, K, TL)
    z0[9] += 1.5                                     # pinion speed kick (rad/s)
    z0[13] += 1e-3                                   # y_p velocity kick (m/s)
    z0[4] += 1e-7                                    # x_p offset (m)
    r = rd.standin_response(sysm, duration=0.01, fs=100000.0, initial_state=z0,
                            mean_mesh_stiffness=K, load_torque=TL)
    ref = rd.reference_simulate(r, rtol=1e-12)     # drift is tolerance-limited: 6e-8 at 1e-10
    E, kin = _energy(sysm, K, TL, ref.states)
    drift = np.max(np.abs(E - E[0])) / np.max(kin)
    print(f"energy drift / max kinetic = {drift:.2e}, events = {len(ref.events)}")
    assert drift < 1e-9
    if backlash > 0.0:
        assert ref.separated and len(ref.events) >= 2
        assert np.any(np.abs(ref.mesh_deflection) <= backlash)


@pytest.mark.parametrize("backlash", [0.0, 10e-6])
def test_refcheck_static_start_stays_at_rest(backlash):
    """docs/dynamics.md §14 (4): constant K, Kbar = K, balanced load, static start => no motion."""
    pair = gearsim.GearPair.paper()
    K = 3.8e8
    sysm = rd.standin_system(curve=rd.constant_total_curve(pair, K), backlash=backlash)
    TL = sysm.motor_torque * pair.wheel.base_radius / pair.pinion.base_radius
    r = rd.standin_response(sysm, duration=0.01, mean_mesh_stiffness=K, load_torque=TL)
    ref = rd.reference_simulate(r)
    z0 = r.initial_state
    dev = np.max(np.abs(ref.states - z0), axis=0)
    # At rest the only motion is integration error: the controller grows the step until
    # round-off is amplified (explicit-stability limit) and caught by the error test. Each
    # accepted step's local error in component i is at most sqrt(16) tol_i (the RMS error
    # norm over 16 states is <= 1), tol_i = atol_i + rtol |z_i|, and the damped flow does not
    # amplify it, so the deviation is at most steps * 4 tol_i. DOP853 costs at least 11 fresh
    # right-hand sides per step, so nfev / 11 bounds the steps (rejected ones included). The
    # bound follows the step count, which differs between CPUs with the round-off; a drift
    # that is not integration error (a wrong static state, a force at rest) is orders larger.
    rtol = 1e-10
    tol = rtol * rd.ATOL_SCALE + rtol * np.abs(z0)
    steps = ref.nfev / 11
    bound = steps * 4.0 * tol
    assert np.all(dev <= bound), dev / bound
    # and far below the size of a real motion: one static deflection of the mesh
    assert np.max(dev[4:8]) < 1e-3 * sysm.motor_torque / pair.pinion.base_radius / K
    assert not ref.events


def test_refcheck_backlash_without_separation_shifts_dte():
    """docs/dynamics.md §14 (6): b > 0 without separation => u(b) = u(0) + b, other states identical."""
    s0 = rd.standin_system()
    sb = rd.standin_system(backlash=10e-6)
    r0 = rd.standin_response(s0, duration=0.01)
    rb = rd.standin_response(sb, duration=0.01, mean_mesh_stiffness=r0.mean_mesh_stiffness,
                             load_torque=r0.load_torque)
    a, b = rd.reference_simulate(r0), rd.reference_simulate(rb)
    assert not b.events and b.min_gap_margin > 0
    shift = np.zeros(16)
    Rbg = s0.pair.wheel.base_radius
    shift[2] = shift[3] = -10e-6 / Rbg
    err = np.max(np.abs(b.states - shift - a.states), axis=0) / np.ptp(a.states, axis=0).clip(1e-300)
    err[[4, 6, 12, 14]] = 0.0
    assert np.max(err) < 1e-8, err
    np.testing.assert_allclose(b.mesh_deflection - a.mesh_deflection, 10e-6, rtol=0, atol=1e-15)


@pytest.mark.parametrize("gated", [True, False])
def test_refcheck_backlash_events_match_brute_force(gated):
    """Separating backlash: locked regions + events == dead zone from u in every RHS call.

    The brute-force run (no events, kinks and, when gated, force jumps inside steps) at
    rtol 1e-12 is an independent check of the event logic (~110 events in 5 ms).
    """
    sysm = rd.standin_system(tvms="rectangular", mesh_damping_ratio=0.02,
                             pinion_speed=28000 * RPM, backlash=10e-6,
                             contact_gated_damping=gated)
    r = rd.standin_response(sysm, duration=0.005, fs=50000.0)
    a = rd.reference_simulate(r)
    b = rd.reference_simulate(r, rtol=1e-12, backlash_mode="continuous")
    assert a.separated and len(a.events) > 50 and not b.events
    rng = np.ptp(a.states, axis=0)
    err = np.max(np.abs(a.states - b.states)[:, rng > 0] / rng[rng > 0])
    print(f"gated={gated}: events vs brute force {err:.2e}, {len(a.events)} events")
    assert err < 1e-8


def test_refcheck_breakpoint_sample_takes_right_hand_limit():
    """A sample at t = T_mesh (pair entry) uses the double-contact stiffness."""
    sysm = rd.standin_system(tvms="rectangular")
    k = sysm.rectangular_pair_stiffness
    r = rd.standin_response(sysm, duration=0.002)
    ref = rd.reference_simulate(r)
    i = 20
    assert r.t[i] == 1e-3
    z = ref.states[i]
    p = ref.params
    u = p.Rbp * z[1] - p.Rbg * z[2] - z[5] + z[7]
    ud = p.Rbp * z[9] - p.Rbg * z[10] - z[13] + z[15]

    def a_yp(K):
        N = K * u + p.cm / p.Kbar * K * ud
        return (N - p.kb * z[5] - p.cb * z[13]) / p.mp
    assert ref.mesh_stiffness[i] == pytest.approx(2 * k, rel=1e-14)
    assert ref.mesh_stiffness[i - 1] == pytest.approx(k, rel=1e-14)
    assert ref.accelerations[i, 5] == pytest.approx(a_yp(2 * k), rel=1e-12)
    assert abs(a_yp(2 * k) - a_yp(k)) > 1e3 * abs(a_yp(2 * k)) * 1e-12


def test_refcheck_tolerance_convergence():
    """rtol 1e-10 vs 1e-12 (friction + crack): the reference is far inside the 1e-6 criterion."""
    sysm = rd.standin_system(friction_coefficient=0.06)
    crack = gearsim.Crack(1.5e-3)
    r = rd.standin_response(sysm, duration=0.01, crack=crack)
    a = rd.reference_simulate(r, rtol=1e-10)
    b = rd.reference_simulate(r, rtol=1e-12)
    es = np.max(np.abs(a.states - b.states), axis=0) / np.ptp(b.states, axis=0)
    ea = np.max(np.abs(a.accelerations - b.accelerations), axis=0) / np.ptp(b.accelerations, axis=0)
    print(f"rtol 1e-10 vs 1e-12: states {es.max():.2e}, accelerations {ea.max():.2e}")
    assert es.max() < 1e-8 and ea.max() < 1e-8


def test_refcheck_friction_linear_in_mu_and_dissipative():
    """docs/dynamics.md §14 (3), (5): x amplitude ~ mu at small mu; mean friction power >= 0."""
    out = {}
    for mu in (0.01, 0.02):
        sysm = rd.standin_system(friction_coefficient=mu)
        r = rd.standin_response(sysm, duration=0.01, fs=100000.0)
        out[mu] = rd.reference_simulate(r)
    x1, x2 = (np.ptp(out[m].states[:, 4]) for m in (0.01, 0.02))
    assert x1 > 0 and x2 / x1 == pytest.approx(2.0, rel=2e-2)
    ref = out[0.02]
    assert np.mean(ref.friction_power) > 0
    # away from the pitch crossings the nominal sign is the true sliding direction
    p = ref.params
    phase = (p.V * ref.t / p.pb) % 1.0
    away = np.abs(phase - p.fP % 1.0) > 0.02
    assert np.all(ref.friction_power[away] >= 0.0)
    # friction moments: the inertia-weighted speed decelerates at Delta T_f / I_tot (docs/dynamics.md §9)
    # unless the load is balanced, T_l = (T_m - Delta T_f) R_bg / R_bp
    sysm = ref.params
    I_tot = sysm.Im + sysm.Ip + (sysm.Ig + sysm.Il) * (sysm.Rbp / sysm.Rbg) ** 2
    s2 = rd.standin_system(friction_coefficient=0.02)
    decel = rd.friction_torque_loss(s2) / I_tot
    unbalanced = rd.reference_simulate(rd.standin_response(
        s2, duration=0.01, fs=100000.0, load_torque=s2.motor_torque / (sysm.Rbp / sysm.Rbg)))

    def slope(res):
        z = res.states
        w = (sysm.Im * z[:, 8] + sysm.Ip * z[:, 9]
             + (sysm.Ig * z[:, 10] + sysm.Il * z[:, 11]) * sysm.Rbp / sysm.Rbg) / I_tot
        return np.polyfit(res.t, w, 1)[0]
    print(f"closed-form deceleration {decel:.3f} rad/s^2, unbalanced {slope(unbalanced):.3f}, "
          f"balanced {slope(ref):.3f}")
    assert slope(unbalanced) == pytest.approx(-decel, rel=0.05)
    assert abs(slope(ref)) < 0.05 * decel


# ============================================================================ gearsim vs reference
def _paper():
    return gearsim.System.paper()


CASES = {
    "healthy": lambda: (_paper(), {}),
    "cracked_pinion": lambda: (_paper(), {"crack": gearsim.Crack(1.5e-3)}),
    "friction": lambda: (_paper(), {"friction": 0.06}),
    "rectangular": lambda: (dataclasses.replace(_paper(), tvms="rectangular"), {}),
    # b > 0 at the paper operating point: the teeth never separate (docs/dynamics.md §4, §14 (6))
    "backlash_no_separation": lambda: (_paper(), {"backlash": 10e-6}),
    # Separation needs a resonance: the model is positively homogeneous in the torque (states,
    # initial state and load all scale with T_m), so a low torque alone never separates. Near the
    # mesh mode (f_m = 11.7 kHz) with light mesh damping the rectangular TVMS opens the mesh
    # ~12 times per ms, from t = 0.29 ms on (4660 events in 0.2 s; deepest excursion 0.36 um
    # into the 10 um gap: no back-flank impacts).
    "backlash_separating": lambda: (dataclasses.replace(
        _paper(), tvms="rectangular", mesh_damping_ratio=0.02, pinion_speed=28000 * RPM),
        {"backlash": 10e-6, "fs": 50000.0}),                  # fs >= 2 f_mesh
}
SLOW_CASES = {
    # Paper TVMS near the mesh resonance: the first contact loss (t = 0.45 ms) is a graze, u - b
    # dips below 0 and back within one step; a step-end sign test misses it (the reference
    # scans the dense output inside every step). 4823 events in 0.2 s.
    "backlash_grazing_pe": lambda: (dataclasses.replace(
        _paper(), mesh_damping_ratio=0.005, pinion_speed=29000 * RPM),
        {"backlash": 10e-6, "fs": 50000.0}),
}


_cache = {}


def _run(case):
    """(gearsim Response, reference result, gearsim seconds), computed once per case."""
    if case not in _cache:
        system, kw = {**CASES, **SLOW_CASES}[case]()
        t0 = time.perf_counter()
        try:
            # max_steps: a normal 0.2 s run takes ~3e4 steps; fail fast (~4 s) if it loops
            r = gearsim.simulate(system, duration=DURATION, rtol=1e-10, transient=0.0,
                                 max_steps=2_000_000, **kw)
        except Exception as exc:                      # cache the failure too
            _cache[case] = exc
        else:
            t_gs = time.perf_counter() - t0
            _cache[case] = (r, rd.reference_simulate(r), t_gs)
    if isinstance(_cache[case], Exception):
        raise _cache[case]
    return _cache[case]


def _check_case(case):
    r, ref, t_gs = _run(case)
    assert r.t.size == int(round(DURATION * r.fs)) or r.t.size == int(round(DURATION * r.fs)) + 1
    np.testing.assert_array_equal(r.t, np.arange(r.t.size) / r.fs)
    assert r.states.shape == (r.t.size, 16) and r.accelerations.shape == (r.t.size, 8)
    rs = compare(np.asarray(r.states), ref.states, rd.STATE_NAMES)
    ra = compare(np.asarray(r.accelerations), ref.accelerations, rd.ACC_NAMES)
    lines = [f"{case}: gearsim {t_gs:.2f} s, reference {ref.elapsed:.1f} s "
             f"({ref.n_segments} segments, {ref.nfev} RHS evaluations, "
             f"{len(ref.events)} backlash events, {ref.n_grazes} grazes)"]
    lines.append("  states: " + ", ".join(f"{n} {v:.1e}" for n, v in rs.items()))
    lines.append("  accel.: " + ", ".join(f"{n} {v:.1e}" for n, v in ra.items()))
    worst = max(max(rs.values()), max(ra.values()))
    lines.append(f"  worst error / range = {worst:.2e} (limit {TOL:g})")
    print("\n".join(lines))
    bad = {n: v for n, v in {**rs, **ra}.items() if not v <= TOL}
    assert not bad, f"{case}: columns above {TOL:g} of their range: {bad}"
    return r, ref


@pytest.mark.parametrize("case", list(CASES))
def test_gearsim_matches_reference(case):
    r, ref = _check_case(case)
    if case == "backlash_no_separation":
        assert not ref.events and ref.min_gap_margin > 0
    if case == "backlash_separating":
        assert ref.separated and len(ref.events) > 100
        b = r.system.backlash
        assert b == 10e-6 and np.any(np.abs(ref.mesh_deflection) <= b)
    if case == "friction":
        assert r.system.friction_coefficient == 0.06
        assert np.ptp(ref.states[:, 4]) > 0
    else:
        assert np.all(np.asarray(r.states)[:, [4, 6, 12, 14]] == 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("case", list(SLOW_CASES))
def test_gearsim_matches_reference_slow(case):
    _, ref = _check_case(case)
    assert ref.separated


@pytest.mark.parametrize("case", ["healthy", "cracked_pinion", "friction", "backlash_separating"])
def test_gearsim_mesh_signals_match_reference(case):
    """N, F_x, u (mesh_deflection and dte) and K at the samples, same 1e-6-of-range criterion.

    K at a sample on a breakpoint checks the right-hand-limit convention (exact jumps).
    """
    r, ref, _ = _run(case)
    a = np.column_stack([r.mesh_force, r.friction_force, r.mesh_deflection, r.dte,
                         r.mesh_stiffness]).astype(float)
    b = np.column_stack([ref.mesh_force, ref.friction_force, ref.mesh_deflection,
                         ref.mesh_deflection, ref.mesh_stiffness])
    ratios = compare(a, b, ("mesh_force", "friction_force", "mesh_deflection", "dte", "mesh_stiffness"))
    print(f"{case}: " + ", ".join(f"{n} {v:.1e}" for n, v in ratios.items()))
    assert all(v <= TOL for v in ratios.values()), ratios


@pytest.mark.parametrize("case", ["healthy", "friction", "backlash_separating"])
def test_gearsim_inputs_consistent_with_spec(case):
    """Kbar, balanced load torque and static initial state against docs/dynamics.md §5-6, §10."""
    r, _, _ = _run(case)
    sysm = r.system
    kbar = rd.mean_pair_stiffness(sysm)
    assert r.mean_mesh_stiffness == pytest.approx(kbar, rel=1e-6)
    if sysm.load == "balanced":
        assert r.load_torque == pytest.approx(rd.balanced_load_torque(sysm), rel=1e-6)
    z0 = rd.static_state(sysm, r.mean_mesh_stiffness, r.load_torque)
    np.testing.assert_allclose(r.initial_state, z0, rtol=1e-12, atol=1e-22)
