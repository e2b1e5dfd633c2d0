"""gearsim's tooth faults (Spall, ChippedTooth, BrokenTooth) against the independent SciPy
reference of tests/reference_faults.py (written from the fault model on top of
tests/reference_contact.py and tests/reference_dynamics.py).

* ``test_fault_matches_reference``: gearsim.simulate(faults=..., output="points", rtol 1e-10)
  against the reference at every sample: max |gearsim - reference| <= 1e-6 of the reference's
  range per state, acceleration and mesh signal (a column of zero range must be exactly 0 in
  both). Both start from ``Response.initial_state``; the start state is checked on its own
  against the documented rule (``test_fault_start_state``).
* ``test_fault_flags_and_counts``: contact_lost, back_contact, the event and segment counts,
  and what each case is meant to exercise (free flight, pit strip events, ...).
* ``test_refcheck_*``: checks of the reference alone.
* Two rules this reference found broken, held since they were mended: the start state of
  the per-pair path keeps a pair that a fault removes in K(0), and the "equal" and "single"
  friction splits share among the pairs that carry, the same on both paths.

Runs are 1.2-3.5 mesh periods at 2400 rpm, 50 kHz (the start transient still runs, which is
fine for a comparison); the faulty teeth are pinion/wheel tooth 0-2, which mesh in the run
(pair n enters at t = n ms, holds pinion tooth n mod 25 and wheel tooth n mod 30; it is alone
in the mesh for t - n ms in [0.633, 1)). The reference costs ~0.5 s of CPU per mesh period, the
file ~25 s of CPU.
"""
import dataclasses
import math

import numpy as np
import pytest

import gearsim
import reference_contact as rc
import reference_dynamics as rd
import reference_faults as rf
from gearsets import with_gears
from reference_compare import MESH, cached_run, compare, compare_run

# the free flight of a broken tooth or a deep chip is what these cases compare: simulate's note
# that its impact is an upper bound (tested in test_fault_dynamics.py) is expected here
pytestmark = pytest.mark.filterwarnings("ignore:.* leaves the mesh with no tooth pair in contact:gearsim.errors.ValidityWarning")

TOL = 1e-6
FS = 50000.0
PAIR = gearsim.GearPair.paper()
FACE = PAIR.pinion.face_width                     # 20 mm


# ============================================================================ construction helpers
def _paper(**changes):
    return dataclasses.replace(gearsim.System.paper(), **changes)


def _long_relief(amount):
    mod = gearsim.ToothModification.long(PAIR, amount)
    return with_gears(pinion={"modification": mod}, wheel={"modification": mod})


def _iso(grade, seeds):
    return with_gears(pinion={"errors": gearsim.ToothErrors.iso1328(grade, seed=seeds[0])},
                       wheel={"errors": gearsim.ToothErrors.iso1328(grade, seed=seeds[1])})


Spall, Chip, Broken = gearsim.Spall, gearsim.ChippedTooth, gearsim.BrokenTooth

# name: () -> (system, simulate keywords, duration)
CASES = {
    # (a) pinion tooth 1 broken: K = 0 while pair 1 alone should carry (1.633-2 ms), free
    # flight, the impact of pair 2 at its entry; aggregate path, no events with b = 0
    "a_broken": lambda: (_paper(), {"faults": [Broken(1)]}, 0.003),
    # the same with 5 um half backlash: the impact bounces the teeth apart (events on u -+ b)
    "a_broken_backlash": lambda: (_paper(), {"faults": [Broken(1)], "backlash": 5e-6}, 0.003),
    # (b) chipped 1 mm: pair 1's window ends at 11.14 mm, inside its double contact
    "b_chip1": lambda: (_paper(), {"faults": [Chip(1e-3, tooth=1)]}, 0.003),
    # chipped 2 mm (down to the pitch circle): the window ends at the pitch point, 8.55 mm, in
    # single contact: K = 0 until pair 2 enters (a window end merged with the pitch crossing)
    "b_chip2": lambda: (_paper(), {"faults": [Chip(2e-3, tooth=1)]}, 0.003),
    # (c) half-width pit 50 um deep in single contact: the pit strip never closes
    "c_deep_half": lambda: (_paper(), {"faults": [Spall(7.8e-3, 1e-3, FACE / 2, 50e-6, tooth=1)]}, 0.003),
    # (d) full-width pit 20 um deep, 0.3 mm long, in single contact: contact lost over the pit,
    # the teeth strike its far edge and rebound through back contact (b = 0)
    "d_full_edge": lambda: (_paper(), {"faults": [Spall(7.8e-3, 0.3e-3, FACE, 20e-6, tooth=1)]}, 0.003),
    # the same 1 mm long: the free flight reaches the pit bottom (pit strip event) first
    "d_full_bottom": lambda: (_paper(), {"faults": [Spall(7.8e-3, 1e-3, FACE, 20e-6, tooth=1)]}, 0.003),
    # (e) half-width pit 2 um deep in double contact: the pit strip enters open and closes
    # under load
    "e_shallow": lambda: (_paper(), {"faults": [Spall(5e-3, 1.5e-3, FACE / 2, 2e-6, tooth=1)]}, 0.003),
    # 3 um deep across the pitch point with friction: each strip's friction from its own N_i,
    # the sign flip inside the pit
    "e_shallow_friction": lambda: (_paper(), {"faults": [Spall(8e-3, 1e-3, FACE / 2, 3e-6, tooth=1)],
                                              "friction": 0.05}, 0.003),
    # a half-width 2 um pit over exactly the single-contact zone [s_D - p_b, s_A + p_b]: both
    # pit edges fall on pair-set breakpoints (merged)
    "e_pit_on_single_zone": lambda: (_paper(), {"faults": [Spall(PAIR.contact_end - PAIR.base_pitch,
                                                                 2 * PAIR.base_pitch - (PAIR.contact_end - PAIR.contact_start),
                                                                 FACE / 2, 2e-6, tooth=1)]}, 0.003),
    # (f) a pit on a tooth with 3 um long tip relief (relief and pit edges as breakpoints)
    "f_relief_spall": lambda: (_long_relief(3e-6), {"faults": [Spall(6.5e-3, 2e-3, FACE / 2, 3e-6, tooth=1)]}, 0.003),
    # ISO 1328 grade 4 deviations on both gears, 3 um half backlash, a shallow pit
    "f_iso_spall": lambda: (_iso(4, (3, 4)), {"faults": [Spall(7e-3, 1.5e-3, FACE / 2, 3e-6, tooth=1)],
                                              "backlash": 3e-6}, 0.003),
    # a chip with relief and no pit: the per-pair path with a cut window
    "f_relief_chip": lambda: (_long_relief(3e-6), {"faults": [Chip(1e-3, tooth=1)]}, 0.003),
    # (g) wheel tooth 1 chipped 2 mm: its pair's window starts at the pitch point, K = 0 from
    # the exit of pair 0 (1.633 ms) to 1.827 ms; aggregate path
    "g_wheel_chip2": lambda: (_paper(), {"faults": [Chip(2e-3, tooth=1, gear="wheel")]}, 0.003),
    # a shallow pit on wheel tooth 1 (12 of 20 mm): pit strip events
    "g_wheel_spall": lambda: (_paper(), {"faults": [Spall(9e-3, 1.5e-3, 12e-3, 3e-6, tooth=1, gear="wheel")]},
                              0.003),
    # wheel tooth 2 broken with a pinion pit elsewhere: the per-pair path with no strip while
    # pair 2 is alone (2.633-3 ms), the impact of pair 3 and its rebound through back contact
    "g_wheel_broken_pinion_spall": lambda: (_paper(), {"faults": [Broken(2, gear="wheel"),
                                                                  Spall(6e-3, 1e-3, FACE / 2, 2e-6, tooth=1)]},
                                            0.0035),
    # (h) constant mesh damping, ungated: the damping acts on the open pit strip too
    "h_constant_ungated": lambda: (_paper(mesh_damping="constant", contact_gated_damping=False),
                                   {"faults": [Spall(7.8e-3, 0.3e-3, FACE, 20e-6, tooth=1)]}, 0.003),
    # 2 um half backlash, full-width 5 um pit: open zone 2 b + d, the pit strip closes
    "h_backlash_pit": lambda: (_paper(), {"faults": [Spall(7.8e-3, 0.5e-3, FACE, 5e-6, tooth=1)],
                                          "backlash": 2e-6}, 0.003),
    # an imposed TE (3 um at the 12th mesh harmonic) drives every strip through drive and back
    # contact together: simultaneous crossings, the deep pit strip in back contact
    "h_te_simultaneous": lambda: (_paper(transmission_error=((3e-6, 12, 0.0),)),
                                  {"faults": [Spall(4.5e-3, 2.5e-3, FACE / 2, 50e-6, tooth=0)]}, 0.0012),
}

AGGREGATE = {"a_broken", "a_broken_backlash", "b_chip1", "b_chip2", "g_wheel_chip2"}

_cache = {}


def _run(case):
    """(Response, reference, gearsim seconds), once per case."""
    return cached_run(_cache, case, CASES, rf.reference_faults, fs=FS)


# ============================================================================ gearsim vs reference
@pytest.mark.parametrize("case", list(CASES))
def test_fault_matches_reference(case):
    r, ref, t_gs = _run(case)
    np.testing.assert_array_equal(r.t, np.arange(r.t.size) / r.fs)
    ratios = compare_run(r, ref)
    worst = max(ratios, key=ratios.get)
    print(f"\n{case}: {ref.path}, gearsim {t_gs:.3f} s, reference {ref.elapsed:.1f} s, {ref.n_segments} segments, "
          f"{len(ref.events)} events (gearsim {r.stats['events']}), {ref.n_grazes} grazes; worst {worst} "
          f"{ratios[worst]:.2e}; " + ", ".join(f"{k} {ratios[k]:.1e}" for k in MESH))
    bad = {k: v for k, v in ratios.items() if not v <= TOL}
    assert not bad, f"{case}: above {TOL:g} of the range: {bad}"


def _pit_events(ref):
    return [e for e in ref.events if e[1] is not None and e[1][1] == rf.PIT]


@pytest.mark.parametrize("case", list(CASES))
def test_fault_intervals_agree_with_the_reference(case):
    """Response.open_intervals (docs/real_gears.md §2.6) against the reference strips: every
    state change of the reference's events is an interval end or start of that strip (pit
    flag included) to 1e-8 s, and at every sample each strip is inside one of its intervals,
    of the right kind, exactly when the reference has it open or on its back flank."""
    r, ref, _ = _run(case)
    iv = r.open_intervals
    if case in AGGREGATE:
        assert len(iv) == 0
        return

    def mine(key):
        n, kind = key
        return (iv.pinion_tooth == n % PAIR.pinion.teeth) & (iv.wheel_tooth == n % PAIR.wheel.teeth) & (iv.pit == (kind == rf.PIT))

    tol = 1e-8
    changes = [(t, key) for t, key, old, new in ref.events if key is not None and old != new]
    for t, key in changes:
        edges = np.r_[iv.t_open[mine(key)], iv.t_close[mine(key)]]
        assert np.min(np.abs(edges - t), initial=np.inf) < tol, (t, key)
    near = np.array([t for t, _ in changes])
    for tk, entry in zip(r.t, ref.pair_states):
        if near.size and np.min(np.abs(near - tk)) < tol:
            continue
        for key, state, *_ in entry:
            # a sample on a breakpoint takes the right-hand limit
            inside = mine(key) & (iv.t_open <= tk) & (tk < iv.t_close)
            assert inside.sum() == (state != rc.DRIVE), (tk, key, state)
            if state != rc.DRIVE:
                assert iv.back[inside][0] == (state == rc.BACK), (tk, key, state)
    if case in ("c_deep_half", "e_shallow", "h_te_simultaneous"):
        assert iv.pit.any()


@pytest.mark.parametrize("case", list(CASES))
def test_fault_flags_and_counts(case):
    """contact_lost / back_contact, the event and segment counts, and what each case is for."""
    r, ref, _ = _run(case)
    assert r.contact_lost == ref.contact_lost
    assert r.back_contact == ref.back_contact
    assert r.stats["events"] == len(ref.events)
    assert r.stats["segments"] == ref.n_segments
    assert ref.path == ("aggregate" if case in AGGREGATE else "strips")
    K = ref.mesh_stiffness
    lost = case in ("a_broken", "a_broken_backlash", "b_chip2", "d_full_edge", "d_full_bottom",
                    "g_wheel_chip2", "g_wheel_broken_pinion_spall", "h_constant_ungated", "h_backlash_pit")
    assert ref.contact_lost == lost
    if case in ("a_broken", "b_chip2", "g_wheel_chip2"):
        assert not ref.events and np.any(K == 0.0)          # free flight between breakpoints
    if case == "a_broken_backlash":
        assert ref.events and {new for *_, new in ref.events} <= {0, 1}
    if case == "b_chip1":
        assert not ref.events and np.all(K > 0.0)
    if case == "c_deep_half":
        assert not ref.events and ref.min_pit_margin > 30e-6    # the pit strip stays far open
    if case == "d_full_edge":
        # no pit strip event: the far edge is struck (a breakpoint), then the rebound
        assert ref.events and not _pit_events(ref) and ref.back_contact
    if case in ("d_full_bottom", "e_shallow", "e_shallow_friction", "f_relief_spall", "f_iso_spall",
                "g_wheel_spall", "h_backlash_pit", "g_wheel_broken_pinion_spall", "h_te_simultaneous"):
        assert _pit_events(ref)
    if case == "h_te_simultaneous":
        assert any(new == rf.BACK for e in _pit_events(ref) for new in [e[3]])
    if case == "e_pit_on_single_zone":
        assert ref.n_segments == 9 and len(rf.fault_fractions(ref.params, ref.separations, ref.table)) == 3
    if case in ("e_shallow", "e_shallow_friction", "f_relief_spall", "g_wheel_spall"):
        # the pit strip is open while the intact strips carry, and closes under load
        assert not ref.contact_lost and (rf.OPEN, rf.DRIVE) in [(e[2], e[3]) for e in _pit_events(ref)]


@pytest.mark.parametrize("case", list(CASES))
def test_fault_start_state(case):
    """Response.initial_state = the documented start (real_gears.md §2.5 with the strips and
    windows at t = 0; see rf.fault_static_state)."""
    r, _, _ = _run(case)
    z0, du = rf.fault_static_state(r.system, r.faults, r.mean_mesh_stiffness, r.load_torque)
    scale = np.r_[[1e-3] * 4, [1e-5] * 4, [1.0] * 8]
    assert np.max(np.abs(np.asarray(r.initial_state) - z0) / scale) < 1e-12, (du, r.initial_state - z0)


@pytest.mark.parametrize("faults", [
    pytest.param([Broken(0)], id="broken-aggregate"),
    pytest.param([Spall(PAIR.contact_start, 1e-3, FACE / 2, 1e-6, tooth=0)], id="pit-at-entry"),
    pytest.param([Chip(1.5e-3, tooth=0, gear="wheel")], id="wheel-chip-aggregate"),
])
def test_fault_start_state_with_a_fault_at_t0(faults):
    """The faulty pair is in the mesh at t = 0, so the documented shift is not 0."""
    r = gearsim.simulate(_paper(), duration=2e-4, fs=FS, faults=faults)
    z0, du = rf.fault_static_state(r.system, faults, r.mean_mesh_stiffness, r.load_torque)
    scale = np.r_[[1e-3] * 4, [1e-5] * 4, [1.0] * 8]
    assert abs(du) > 1e-7
    assert np.max(np.abs(np.asarray(r.initial_state) - z0) / scale) < 1e-12, (du, r.initial_state - z0)


@pytest.mark.parametrize("faults", [
    pytest.param([Broken(0), Spall(7.8e-3, 1e-3, FACE / 2, 50e-6, tooth=3)], id="broken"),
    pytest.param([Chip(1.5e-3, tooth=0, gear="wheel"), Spall(7.8e-3, 1e-3, FACE / 2, 50e-6, tooth=3)], id="wheel-chip"),
])
def test_fault_start_state_per_pair_path_keeps_ideal_K0(faults):
    """Minimal reproduction. Pinion tooth 0 broken (or wheel tooth 0 chipped 1.5 mm, whose
    pairs' window then starts at 7.17 mm) sits at s_A at t = 0 and carries nothing; a pit on
    tooth 3 (not in the mesh before 3 ms) only switches the run to the per-pair path.
    real_gears.md §2.5: u_0 gains delta(0) - N0/K(0) with K(0) the stiffness of ideal teeth,
    k(s_A) + k(s_A + p_b) = 1.810e8 + 2.570e8 N/m, and delta(0) = N0/2.570e8: +1.369 um, which
    the aggregate path applies to the same fault without the pit
    (test_fault_start_state_with_a_fault_at_t0). The per-pair branch of static_offset
    (src/dynamics/simulate.rs) adds to ``total`` only the pairs that have strips, so
    K(0) = 2.570e8 and the shift is 0: the run starts 1.37 um short of its static deflection,
    a start transient the aggregate run of the same gear does not have. Fix: sum kp[j] over
    every pair j of the mode, as the aggregate branch does."""
    r = gearsim.simulate(_paper(), duration=2e-4, fs=FS, faults=faults)
    _, du = rf.fault_static_state(r.system, faults, r.mean_mesh_stiffness, r.load_torque)
    assert du == pytest.approx(1.3693e-6, rel=1e-3)
    healthy = gearsim.simulate(_paper(), duration=2e-4, fs=FS)
    shift = -(r.initial_state[2] - healthy.initial_state[2]) * PAIR.wheel.base_radius
    assert shift == pytest.approx(du, rel=1e-9)             # gearsim: 0.0


@pytest.mark.parametrize("split", ["stiffness", "equal", "single"])
def test_fault_friction_split_same_on_both_paths(split):
    """Minimal reproduction, no reference needed. Pinion tooth 1 broken, mu = 0.05; the second
    run adds a pit on tooth 10, which does not mesh before 10 ms, so both runs are the same
    gear over 3 ms, one on the aggregate path and one on the per-pair path. With
    friction_split "stiffness" they agree to the integration tolerance. With "equal" and
    "single" the pair of the broken tooth, which carries nothing, is treated differently:
    the aggregate path (model.rs GearModel::friction) gives it its share |N|/n_pairs ("equal")
    or the whole |N| when it is the newest pair ("single") at its own sliding sign and arm; the
    per-pair path (contact.rs mesh_per_pair) gives it nothing but still divides by
    mode.pairs, which counts it. At t = 2 ms (pair 2 entering, the broken pair 1 in its
    window): F_x = 0 on the aggregate path, mu |N| / 2 = 225 N on the per-pair path (the
    carrying pair alone, at half its share); the states then differ by 62 % ("equal") and 18 %
    ("single") of their range. Neither is mu |N| from the pair that carries (real_gears.md
    §2.1 and dynamics.md §6 do not say what "equal" and "single" do with a pair that a fault
    removes)."""
    sysm = _paper(friction_split=split)
    kw = {"duration": 0.003, "fs": FS, "rtol": 1e-10, "friction": 0.05}
    a = gearsim.simulate(sysm, faults=[Broken(1)], **kw)
    b = gearsim.simulate(sysm, faults=[Broken(1), Spall(7.8e-3, 1e-3, FACE / 2, 50e-6, tooth=10)], **kw)
    ratios = compare(np.asarray(a.states), np.asarray(b.states), rf.STATE_NAMES)
    ratios.update(compare(np.asarray(a.friction_force)[:, None], np.asarray(b.friction_force)[:, None], ["F_x"]))
    assert max(ratios.values()) < 1e-6, ratios


# ============================================================================ reference self-checks
def test_refcheck_fault_table_geometry():
    """Chip windows from the geometry: the flank point at the window end lies on the reduced
    tip circle r_a - h (pinion radius sqrt(r_b^2 + s^2), wheel sqrt(r_bw^2 + (L - s)^2)), and
    h -> 0 gives back the path of contact (s_D is where the pinion's tip circle meets the line
    of action, s_A the wheel's). Broken: no strip; a pit: strips of width fractions summing
    to 1 inside it, the pit strip at depth d; fault edges inside the path only."""
    sysm = _paper()
    p = rd._params(sysm, 24.0, 3.8e8)
    g1, g2 = PAIR.pinion, PAIR.wheel
    for h in (0.5e-3, 1e-3, 2e-3):
        t = rf.FaultTable(sysm, [Chip(h, tooth=3), Chip(h, tooth=7, gear="wheel")])
        lo, hi = t.window(3, 3)
        assert lo == p.sA and math.hypot(g1.base_radius, hi) == pytest.approx(g1.tip_radius - h, rel=1e-14)
        lo, hi = t.window(7, 7)
        assert hi == p.sD and math.hypot(g2.base_radius, p.L - lo) == pytest.approx(g2.tip_radius - h, rel=1e-14)
        assert t.window(3, 7)[0] == lo and t.window(3, 7)[1] < p.sD       # both teeth of one pair
        assert t.window(4, 4) == (p.sA, p.sD)
        assert t.edges == sorted(t.edges) and len(t.edges) == 2
    t = rf.FaultTable(sysm, [Chip(1e-12, tooth=0), Chip(1e-12, tooth=0, gear="wheel")])
    assert t.window(0, 0) == (pytest.approx(p.sA, rel=1e-8), pytest.approx(p.sD, rel=1e-8))
    assert rf.FaultTable(sysm, [Chip(2e-3, tooth=0)]).window(0, 1)[1] == pytest.approx(p.sP, rel=1e-12)
    t = rf.FaultTable(sysm, [Broken(2, gear="wheel"), Spall(7e-3, 1e-3, 5e-3, 20e-6, tooth=4)])
    assert t.strips(0, 2, 8e-3) == [] and t.strips(4, 5, 8e-3) == [(rf.INTACT, 0.75, 0.0), (rf.PIT, 0.25, 20e-6)]
    assert t.strips(4, 5, 8.01e-3) == [(rf.INTACT, 1.0, 0.0)] and t.strips(4, 2, 7.5e-3) == []
    assert t.edges == [7e-3, 8e-3] and t.fractions(p.pb) == pytest.approx([(s - p.sA) / p.pb for s in (7e-3, 8e-3)])
    t = rf.FaultTable(sysm, [Spall(7e-3, 1e-3, FACE, 20e-6, tooth=4)])
    assert t.strips(4, 4, 7.5e-3) == [(rf.PIT, 1.0, 20e-6)]


def test_refcheck_static_state():
    """fault_static_state: no fault gives dynamics.md §10's start; the strips' quasi-static
    deflection solves sum_i k_i max(delta - e_i, 0) = N0."""
    sysm = _paper()
    Kbar, TL = 3.806e8, 24.0
    z, du = rf.fault_static_state(sysm, [], Kbar, TL)
    assert du == 0.0 and np.array_equal(z, rd.static_state(sysm, Kbar, TL))
    spall = Spall(PAIR.contact_start, 1e-3, FACE / 2, 1e-6, tooth=0)
    z, du = rf.fault_static_state(sysm, [spall], Kbar, TL)
    p = rd._params(sysm, TL, Kbar)
    curve = rc.pair_curve(sysm, p)
    k0, k1 = curve(p.sA), curve(p.sA + p.pb)
    N0 = p.Tm / p.Rbp
    delta = du + N0 / (k0 + k1)
    g = 0.5 * k0 * max(delta, 0) + 0.5 * k0 * max(delta - 1e-6, 0) + k1 * max(delta, 0)
    assert g == pytest.approx(N0, rel=1e-12) and delta > 1e-6        # the pit strip carries
    u0 = rd.mesh_deflection(p, z)
    assert u0 == pytest.approx(N0 / Kbar + du, rel=1e-12)


def test_refcheck_strip_and_aggregate_paths_agree():
    """A broken tooth on the reference's two paths (the aggregate K(t) f(u), and strips: one per
    pair, none for the broken pair, b = 0 passing drive <-> back through a zone of no width)
    gives the same motion: the paths are two codings of one model. Stand-in system, no
    gearsim dynamics."""
    sysm = rd.standin_system()
    resp = rd.standin_response(sysm, duration=0.0022, fs=FS)
    kw = {"system": sysm, "faults": [Broken(1)], "t": resp.t, "initial_state": resp.initial_state,
          "load_torque": resp.load_torque, "mean_mesh_stiffness": resp.mean_mesh_stiffness}
    a = rf.reference_faults_inputs(path="aggregate", **kw)
    b = rf.reference_faults_inputs(path="strips", **kw)
    assert a.contact_lost and b.contact_lost and not a.events
    ratios = compare(b.states, a.states, rf.STATE_NAMES)
    ratios.update(compare(b.accelerations, a.accelerations, rf.ACC_NAMES))
    assert max(ratios.values()) < 1e-8, ratios
    np.testing.assert_allclose(b.mesh_stiffness, a.mesh_stiffness, rtol=1e-13)
    assert np.any(a.mesh_stiffness == 0.0)
