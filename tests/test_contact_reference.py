"""gearsim's per-pair tooth contact against the independent SciPy reference
(tests/reference_contact.py, written from docs/real_gears.md, dynamics.md and integrator.md).

* ``test_refcheck_*``: checks of the reference alone (separation formulas, its vectorised
  twins, the quasi-static deflection, and the per-pair reference with no separation against
  the aggregate reference of tests/reference_dynamics.py).
* ``test_contact_*``: gearsim.simulate (output="points", rtol 1e-10) against the reference
  at every sample: max |gearsim - reference| <= 1e-6 of the reference's range per state,
  acceleration and mesh signal (a column with zero range must be exactly 0 in both), plus the
  contact flags, the event and segment counts and the documented start state (§2.5).
* ``test_invariant_*``: properties that need no reference.

Runs are short (3-6 mesh periods at 2400 rpm, 50 kHz; the 460 Hz start transient is still
running, which is fine for a comparison): the reference costs 0.2-0.6 s of CPU per mesh
period, so the whole file takes ~30 s of CPU.
"""
import dataclasses
import math

import numpy as np
import pytest

import gearsim
import reference_contact as rc
import reference_dynamics as rd
from gearsets import with_gears
from reference_compare import MESH, cached_run, compare, compare_run

# the cases without backlash on pitch deviations check the jammed mesh on purpose (both flanks
# at once); simulate's warning about it is tested in test_real_gears_inputs.py
pytestmark = pytest.mark.filterwarnings("ignore:backlash = 0.0 with pitch deviations:gearsim.errors.ValidityWarning")

TOL = 1e-6
FS = 50000.0


# ============================================================================ construction helpers
def tooth_errors(gear, *, single_pitch=0.0, profile_slope=0.0, profile_form=0.0, runout=0.0,
                 form_phase=None, form_cycles=None, runout_phase=None):
    """Manufacturing deviations for ``gear`` given per tooth (arrays of Z or scalars; m, rad).

    The ONE place that builds gear errors; the reference reads nothing but
    ``gear.error_table``. Given form phases, form cycles or a runout phase override the drawn
    ones through a subclass, so that those conventions are tested with chosen values.
    """
    from gearsim.stiffness.tooth_errors import ToothErrors
    kw = {"single_pitch": single_pitch, "profile_slope": profile_slope, "profile_form": profile_form,
          "runout": runout}
    over = {k: v for k, v in (("form_phase", form_phase), ("form_cycles", form_cycles),
                              ("runout_phase", runout_phase)) if v is not None}
    if not over:
        return ToothErrors(**kw)
    if "form_phase" in over:
        over["form_phase"] = np.broadcast_to(np.asarray(form_phase, float), (gear.teeth,)).copy()

    class _Given(ToothErrors):
        def table(self, g, gear_index=0):
            return dataclasses.replace(super().table(g, gear_index), **over)
    return _Given(**kw)


def _paper(**changes):
    return dataclasses.replace(gearsim.System.paper(), **changes)


def _long(amount, shape="linear"):
    return gearsim.ToothModification.long(gearsim.GearPair.paper(), amount, shape=shape)


def _both(mod, system=None, **changes):
    return with_gears(system, pinion={"modification": mod}, wheel={"modification": mod}, **changes)


def _pitch_errors(system=None, amplitude=1.5e-6, **changes):
    """Zero-mean random single pitch deviations of +-amplitude on both gears."""
    pair = (system or gearsim.System.paper()).pair
    rng = np.random.default_rng(11)
    fp = rng.uniform(-amplitude, amplitude, pair.pinion.teeth)
    fw = rng.uniform(-amplitude, amplitude, pair.wheel.teeth)
    fp, fw = fp - fp.mean(), fw - fw.mean()
    return with_gears(system, pinion={"errors": tooth_errors(pair.pinion, single_pitch=fp)},
                       wheel={"errors": tooth_errors(pair.wheel, single_pitch=fw)}, **changes)


def _profile_runout(system=None, seed=0, **changes):
    """Profile slope and form deviations (random form phases), a little pitch and runout with
    phases on both gears."""
    pair = (system or gearsim.System.paper()).pair
    rng = np.random.default_rng(seed)
    Z1, Z2 = pair.pinion.teeth, pair.wheel.teeth
    ep = tooth_errors(pair.pinion, profile_slope=rng.uniform(-2e-6, 2e-6, Z1),
                      profile_form=rng.uniform(0.0, 2e-6, Z1), single_pitch=rng.uniform(-1e-6, 1e-6, Z1),
                      runout=4e-6, form_phase=rng.uniform(0.0, 2 * np.pi, Z1), form_cycles=3.0,
                      runout_phase=0.7)
    ew = tooth_errors(pair.wheel, profile_slope=rng.uniform(-2e-6, 2e-6, Z2),
                      profile_form=rng.uniform(0.0, 2e-6, Z2), runout=3e-6,
                      form_phase=rng.uniform(0.0, 2 * np.pi, Z2), form_cycles=1.5, runout_phase=-1.2)
    return with_gears(system, pinion={"errors": ep}, wheel={"errors": ew}, **changes)


def _mixed_relief(system=None, **changes):
    """Parabolic tip + root relief on the pinion, linear long tip relief on the wheel, large
    enough that pairs open: relief starts off the pair entry and exit, so §2.4 adds
    breakpoints."""
    pair = gearsim.GearPair.paper()
    La = (pair.contact_ratio - 1.0) * pair.base_pitch
    mp = gearsim.ToothModification(tip_relief=12e-6, tip_relief_length=0.7 * La, root_relief=3e-6,
                                   root_relief_length=1e-3, shape="parabolic")
    mw = gearsim.ToothModification(tip_relief=8e-6, tip_relief_length=La)
    return with_gears(system, pinion={"modification": mp}, wheel={"modification": mw}, **changes)


CASES = {
    # (a) imposed TE only: a common separation, every pair closed
    "a_te": lambda: (_paper(transmission_error=((0.5e-6, 1, 0.3), (0.2e-6, 2, 1.0))), {}, 0.006),
    # (b) 3 um long linear tip relief on both gears
    "b_relief3": lambda: (_both(_long(3e-6)), {}, 0.006),
    # (c) 10 um: the entering pair stands open while the other carries the load
    "c_relief10": lambda: (_both(_long(10e-6)), {}, 0.006),
    # (d) single pitch deviations of +-3 um, b = 0: a pair whose drive flank opens has an open
    # zone of no width and passes into back contact at once
    "d_pitch": lambda: (_pitch_errors(amplitude=3e-6), {}, 0.006),
    # (d, b > 0) +-2.5 um with a 2 um half backlash: pairs open on the drive side
    "d_pitch_backlash": lambda: (_pitch_errors(amplitude=2.5e-6), {"backlash": 2e-6}, 0.006),
    # (d') profile slope and form deviations, a little pitch, runout on both gears; 3 um half
    # backlash, so that the plus material (up to ~5 um) never exceeds 2 b + relief and the
    # open zone of every pair keeps a width (see test_contact_overlapping_zones)
    "d_profile_runout": lambda: (_profile_runout(), {"backlash": 3e-6}, 0.005),
    # (e) 20 um half backlash, 2 um TE at the 12th mesh harmonic (near the mesh mode): every
    # pair has the same boundaries, so they lose and regain contact simultaneously
    "e_backlash": lambda: (_paper(transmission_error=((2e-6, 12, 0.0),)), {"backlash": 20e-6}, 0.003),
    # (e) the same with 3 um long relief: the pairs' boundaries differ; contact is lost
    "e_backlash_relief": lambda: (_both(_long(3e-6), transmission_error=((2e-6, 12, 0.0),)),
                                  {"backlash": 20e-6}, 0.005),
    # (e') 5 um half backlash, 5 um TE, 3 um relief: back flank contact at events
    "e_back_contact_relief": lambda: (_both(_long(3e-6), transmission_error=((5e-6, 12, 0.0),)),
                                      {"backlash": 5e-6}, 0.005),
    # (f) friction, parabolic tip + root relief with breakpoints of their own, pairs open:
    # each pair's friction from its own N_i, none on an open pair
    "f_friction_relief": lambda: (_mixed_relief(), {"friction": 0.05}, 0.006),
    # damping split c_i = C(K_d) k_i / K_d for a law that is not proportional, ungated
    "g_constant_damping_ungated": lambda: (_both(_long(10e-6), mesh_damping="constant",
                                                 contact_gated_damping=False), {}, 0.005),
    # the sqrt law (gated), friction shared equally on |N|, viscous load
    "h_sqrt_equal_viscous": lambda: (_both(_long(10e-6), mesh_damping="sqrt", friction_split="equal",
                                           load="viscous"), {"friction": 0.05}, 0.005),
}

_cache = {}


def _run(case):
    """(Response, reference, gearsim seconds), once per case."""
    return cached_run(_cache, case, CASES, rc.reference_contact, fs=FS)


@pytest.mark.parametrize("case", list(CASES))
def test_contact_matches_reference(case):
    r, ref, t_gs = _run(case)
    np.testing.assert_array_equal(r.t, np.arange(r.t.size) / r.fs)
    ratios = compare_run(r, ref)
    worst = max(ratios, key=ratios.get)
    print(f"\n{case}: gearsim {t_gs:.2f} s, reference {ref.elapsed:.1f} s, {ref.n_segments} segments, "
          f"{len(ref.events)} events (gearsim {r.stats['events']}), {ref.n_grazes} grazes, "
          f"open-while-loaded samples {ref.open_while_loaded}; worst {worst} {ratios[worst]:.2e}; "
          + ", ".join(f"{k} {v:.1e}" for k, v in ratios.items() if k in MESH or k in ("y_p", "dphi_p")))
    bad = {k: v for k, v in ratios.items() if not v <= TOL}
    assert not bad, f"{case}: above {TOL:g} of the range: {bad}"


@pytest.mark.parametrize("case", list(CASES))
def test_contact_flags_and_counts(case):
    """contact_lost / back_contact, the event count and the segment count (§2.3, §2.4)."""
    r, ref, _ = _run(case)
    assert r.contact_lost == ref.contact_lost
    assert r.back_contact == ref.back_contact
    assert r.stats["events"] == len(ref.events)
    assert r.stats["segments"] == ref.n_segments
    if case in ("a_te", "b_relief3"):
        assert not ref.events and ref.open_while_loaded == 0
    if case in ("c_relief10", "f_friction_relief", "g_constant_damping_ungated", "h_sqrt_equal_viscous"):
        assert ref.open_while_loaded > 0 and r.stats["events"] > 0
    if case == "d_pitch":
        assert ref.back_contact and not ref.contact_lost
    if case == "d_pitch_backlash":
        assert ref.open_while_loaded > 0 and not ref.back_contact
    if case == "d_profile_runout":
        assert ref.open_while_loaded > 0 and ref.min_open_width > 0
    if case in ("e_backlash", "e_backlash_relief"):
        assert r.contact_lost and not r.back_contact
    if case == "e_back_contact_relief":
        assert r.contact_lost and r.back_contact


@pytest.mark.parametrize("case", ["a_te", "b_relief3", "c_relief10", "d_pitch_backlash",
                                  "d_profile_runout", "e_backlash_relief", "f_friction_relief"])
def test_contact_start_state(case):
    """Response.initial_state = dynamics.md §10's shifted by delta(0) - N0/K(0) (§2.5, §6)."""
    r, _, _ = _run(case)
    z0, du = rc.contact_static_state(r.system, r.mean_mesh_stiffness, r.load_torque)
    scale = np.r_[[1e-3] * 4, [1e-5] * 4, [1.0] * 8]
    assert np.max(np.abs(np.asarray(r.initial_state) - z0) / scale) < 1e-12, (du, r.initial_state - z0)
    assert abs(du) > 1e-8                          # the shift is really exercised


def state_violations(r, tol=1e-11):
    """Samples where gearsim's own record contradicts the state table of real_gears.md §2.1.

    Reference-free: the set of closed pairs is read off ``mesh_stiffness`` (the subset of the
    pairs in their window whose k(s) sums to it), the boundaries from gearsim's states and the
    documented separations (rc.Separations, no integration). An open pair must have
    u - e_i - b <= 0 <= u - e_c - r_i + p^c_i + b; a closed one must be past one of its
    boundaries. Returns [(t, n_i, "open"/"closed", drive boundary, back boundary)].
    """
    sysm = r.system
    p = rd._params(sysm, r.load_torque, r.mean_mesh_stiffness)
    sep = rc.Separations(sysm, p)
    curve = rc.pair_curve(sysm, p)
    K = np.asarray(r.mesh_stiffness)
    Z = np.asarray(r.states)
    bad = []
    for k, tk in enumerate(r.t):
        slots = rc.slots_at(tk + 1e-12 * p.Tmesh, p, sep, (curve, curve, None))
        ks = [curve(min(max(sl.offset + p.V * tk, p.sA), p.sD)) for sl in slots]
        subsets = [m for m in range(1 << len(slots))
                   if abs(sum(ks[j] for j in range(len(slots)) if m >> j & 1) - K[k]) <= 1e-9 * max(K[k], 1.0)]
        assert len(subsets) == 1, (tk, K[k], ks)
        for j, sl in enumerate(slots):
            gd, gb = rc.boundaries(p, sep, sl, tk, Z[k])
            closed = bool(subsets[0] >> j & 1)
            if closed and not (gd >= -tol or gb <= tol):
                bad.append((float(tk), sl.n, "closed", gd, gb))
            if not closed and not (gd <= tol and gb >= -tol):
                bad.append((float(tk), sl.n, "open", gd, gb))
    return bad


@pytest.mark.parametrize("case", list(CASES))
def test_contact_states_consistent_in_gearsim_record(case):
    r, _, _ = _run(case)
    assert not state_violations(r)


def reference_intervals(r, ref):
    """The open and back-contact intervals of docs/real_gears.md §2.6 rebuilt from the
    reference's events: per pair (mesh count n, in its window [n T, (n + eps) T] within the
    run), the state before its first event (or at its samples, without one), then each
    event's new state. Returns [(t_open, t_close, n, back, still_open)]."""
    pair = r.system.pair
    T = pair.base_pitch / (pair.pinion.base_radius * r.system.pinion_speed)
    t_stop = r.t.size / r.fs
    sampled = {n: st for entry in ref.pair_states for n, st, *_ in entry}
    out = []
    for n in sorted(set(sampled) | {e[1] for e in ref.events}):
        events = [(t, old, new) for t, m, old, new in ref.events if m == n]
        state = events[0][1] if events else sampled[n]
        start, end = max(n * T, 0.0), min((n + pair.contact_ratio) * T, t_stop)
        for t, _, new in events:
            if state != rc.DRIVE and t > start:
                out.append((start, t, n, state == rc.BACK, False))
            state, start = new, t
        if state != rc.DRIVE and end > start:
            out.append((start, end, n, state == rc.BACK, end == t_stop))
    return out


@pytest.mark.parametrize("case", list(CASES))
def test_contact_intervals_match_the_reference(case):
    """Response.open_intervals against the intervals of the reference's events: the same
    ones, each to 1e-8 s (the events are located to about that at rtol 1e-10)."""
    r, ref, _ = _run(case)
    want = reference_intervals(r, ref)
    iv = r.open_intervals
    Z1, Z2 = r.system.pair.pinion.teeth, r.system.pair.wheel.teeth
    assert len(iv) == len(want), (len(iv), want)
    used = set()
    for t0, t1, n, back, still in want:
        match = [i for i in range(len(iv)) if i not in used and iv.pinion_tooth[i] == n % Z1
                 and iv.wheel_tooth[i] == n % Z2 and abs(iv.t_open[i] - t0) < 1e-8]
        assert len(match) == 1, (t0, t1, n, back)
        i = match[0]
        used.add(i)
        assert abs(iv.t_close[i] - t1) < 1e-8 and iv.back[i] == back and iv.still_open[i] == still, (i, t0, t1, n)
    assert not iv.pit.any()
    if case in ("a_te", "b_relief3"):
        assert not want
    if case in ("c_relief10", "d_pitch", "e_back_contact_relief"):
        assert want


def test_contact_stiffness_drops_while_a_pair_is_open():
    """Case (c): while the reference has a pair open and one closed, gearsim's mesh_stiffness
    is the closed pair's k(s) alone (from the pair curve), not the sum over the window."""
    r, ref, _ = _run("c_relief10")
    curve = r.system.pair_stiffness_curve()
    K = np.asarray(r.mesh_stiffness)
    ev = np.array([e[0] for e in ref.events])
    checked = 0
    for k, log in enumerate(ref.pair_states):
        if ev.size and np.min(np.abs(ev - r.t[k])) < 1e-7:
            continue                                   # an event next to the sample
        closed = [s for _, st, s, _, _ in log if st != rc.OPEN]
        opened = [s for _, st, s, _, _ in log if st == rc.OPEN]
        if closed and opened:
            expect = float(np.sum(curve(np.array(closed))))
            total = float(np.sum(curve(np.clip(np.array(closed + opened), r.system.pair.contact_start,
                                               r.system.pair.contact_end))))
            assert K[k] == pytest.approx(expect, rel=1e-9)
            assert K[k] < total * (1 - 1e-3)
            checked += 1
    assert checked > 20


def _window_stiffness(system, t):
    """Sum of k(s_j) over the pairs in their window at the nominal mesh phase (dynamics.md §8)."""
    pair = system.pair
    tau = (pair.pinion.base_radius * system.pinion_speed * t) % pair.base_pitch
    curve = system.pair_stiffness_curve()
    K = np.zeros_like(t)
    j = 0
    while True:
        s = pair.contact_start + tau + j * pair.base_pitch
        inside = s <= pair.contact_end
        if not np.any(inside):
            return K
        K += np.where(inside, curve(np.minimum(s, pair.contact_end)), 0.0)
        j += 1


@pytest.mark.parametrize("backlash", [0.0, 20e-6])
def test_contact_common_separation_moves_all_pairs_together(backlash):
    """Minimal reproduction, no reference needed. An imposed TE only: every pair has the same
    drive boundary u - e_c - b and back boundary u - e_c + b (§2.1), so all pairs are in the
    same state at every instant and K is 0 or the whole window's. With b = 0 the two
    boundaries are one function: a pair is always in drive or back contact (the aggregate
    model with b = 0, excited by e_c), contact is never lost and u < e_c is back contact.

    gearsim (bcc3afe) at t = 80 us, in double contact, has K = 2.52e8 N/m (one pair) and
    N = -177 N for both b: one pair switched at the simultaneous crossing, the other stayed in
    drive contact in tension."""
    sysm = gearsim.System.paper(transmission_error=((2e-6, 12, 0.0),))
    r = gearsim.simulate(sysm, duration=0.002, fs=FS, rtol=1e-10, backlash=backlash)
    t = r.t
    window = _window_stiffness(sysm, t)
    K = np.asarray(r.mesh_stiffness)
    e_c = sum(a * np.sin(k * sysm.pair.pinion.teeth * sysm.pinion_speed * t + ph)
              for a, k, ph in sysm.transmission_error)
    g = np.asarray(r.mesh_deflection) - e_c - backlash
    assert np.any(g < -1e-7)                               # the drive flanks do open
    if backlash == 0.0:
        assert not r.contact_lost and r.back_contact
        np.testing.assert_allclose(K, window, rtol=1e-9)
    else:
        assert r.contact_lost
        together = np.isclose(K, window, rtol=1e-9) | (K == 0.0)
        assert np.all(together), t[~together][:5]


def test_contact_back_contact_flag_at_entry():
    """Minimal reproduction. Pinion tooth 2 lags by 8 um (cumulative pitch), b = 1 um: the pair
    holding it enters at t = 2 ms with the back boundary u - r + b < 0, so it touches on its
    back flank until 2.64 ms (§2.3: "back_contact when any pair touches on its back flank").
    gearsim's motion has that contact (it matches the reference to 1e-9, the pair's negative
    force included), but its back_contact flag is False."""
    P = gearsim.System.paper()
    fp = np.zeros(P.pair.pinion.teeth)
    fp[2], fp[3] = 8e-6, -8e-6                         # pitch_position[2] = 8 um, others 0
    sysm = with_gears(P, pinion={"errors": tooth_errors(P.pair.pinion, single_pitch=fp)})
    assert sysm.pair.pinion.error_table.pitch_position[2] == 8e-6
    r = gearsim.simulate(sysm, duration=0.0025, fs=FS, rtol=1e-10, backlash=1e-6)
    p = rd._params(sysm, r.load_torque, r.mean_mesh_stiffness)
    sep = rc.Separations(sysm, p)
    curve = rc.pair_curve(sysm, p)
    i = np.flatnonzero((r.t > 2.0e-3) & (r.t < 2.5e-3))
    for k in i:
        sl = next(s for s in rc.slots_at(r.t[k], p, sep, (curve, curve, None)) if s.n == 2)
        _, gb = rc.boundaries(p, sep, sl, r.t[k], np.asarray(r.states)[k])
        assert gb < -1e-7                                # back flanks overlap ...
    np.testing.assert_allclose(np.asarray(r.mesh_stiffness)[i], _window_stiffness(sysm, r.t[i]),
                               rtol=1e-9)               # ... and the pair is in contact
    assert r.back_contact


def test_contact_overlapping_zones():
    """Minimal reproduction, reference-free. Plus material beyond 2 b + relief (b = 0 here,
    profile deviations of a few um) makes a pair's open zone negative: the back boundary
    u - e_c - r_i + p^c_i + b lies below the drive boundary u - e_i - b, so when the back
    boundary rises through 0 the drive boundary is already positive and the pair's boundaries
    give drive contact at that instant. gearsim (bcc3afe) leaves the pair open with its drive
    flanks overlapping (0.17 um at 0.4 ms, 1.4 um at 0.5 ms, K without the pair); over 5 ms the
    record departs from the reference by 7 times its range (DTE range 45 um against 6.8 um)."""
    r = gearsim.simulate(_profile_runout(), duration=0.001, fs=FS, rtol=1e-10)
    bad = state_violations(r)
    assert not bad, bad[:3]


# ============================================================================ invariants
def test_invariant_zero_relief_is_bit_identical():
    """A modification with amount 0 (or all defaults) runs the aggregate code: identical bits."""
    base = gearsim.simulate(_paper(), duration=0.005, fs=FS, rtol=1e-10)
    for mod in (_long(0.0), gearsim.ToothModification()):
        r = gearsim.simulate(_both(mod), duration=0.005, fs=FS, rtol=1e-10)
        assert r.system.pinion_mass == base.system.pinion_mass
        for name in ("states", "accelerations", "mesh_force", "mesh_stiffness", "mesh_deflection"):
            assert np.array_equal(getattr(r, name), getattr(base, name)), name
        assert r.stats == base.stats


@pytest.mark.parametrize("kind", ["zero_errors", "zero_te"])
def test_invariant_zero_separation_per_pair_matches_aggregate(kind):
    """Zero deviations (errors given, all zero) or a zero-amplitude TE: whichever code runs,
    the records agree with ideal teeth to the integration tolerance (docs/real_gears.md §2.2)."""
    base = gearsim.simulate(_paper(), duration=0.005, fs=FS, rtol=1e-10)
    if kind == "zero_errors":
        pair = gearsim.GearPair.paper()
        sysm = with_gears(pinion={"errors": tooth_errors(pair.pinion)},
                           wheel={"errors": tooth_errors(pair.wheel)})
    else:
        sysm = _paper(transmission_error=((0.0, 1.0, 0.0),))
    r = gearsim.simulate(sysm, duration=0.005, fs=FS, rtol=1e-10)
    ratios = compare(np.asarray(r.states), np.asarray(base.states), rc.STATE_NAMES)
    assert max(ratios.values()) < 1e-8, ratios
    assert not r.contact_lost and r.stats["events"] == 0


# ============================================================================ reference self-checks
def _sep(system):
    p = rd._params(system, 24.0, 3.8e8)
    return rc.Separations(system, p), p


def test_refcheck_long_relief_shares_the_amount():
    """§3: symmetric linear long relief gives e1 + e2 = C_a in the double zone, 0 in the single
    zone, C_a at both ends of the path; relief starts coincide with entry and exit."""
    Ca = 10e-6
    sep, p = _sep(_both(_long(Ca)))
    s_dbl = np.linspace(p.sA, p.sD - p.pb, 50)
    tot = np.array([sep.flank(s, 0, 0)[0] + sep.flank(s + p.pb, 0, 0)[0] for s in s_dbl])
    np.testing.assert_allclose(tot, Ca, rtol=1e-12)
    for s in np.linspace(p.sD - p.pb, p.sA + p.pb, 20):
        assert sep.flank(s, 0, 0)[0] == pytest.approx(0.0, abs=1e-20)
    assert sep.flank(p.sA, 0, 0)[0] == pytest.approx(Ca, rel=1e-12)
    assert sep.flank(p.sD, 0, 0)[0] == pytest.approx(Ca, rel=1e-12)
    assert rc.breakpoint_fractions(p, sep) == rd.breakpoint_fractions(p)


def test_refcheck_mixed_relief_and_profile_forms():
    """Relief terms of §3 (pinion tip at s_D, root at s_A; wheel the reverse), derivative vs
    finite differences, vectorised twins vs the scalar forms, extra breakpoints."""
    sysm = _profile_runout(_mixed_relief())
    sep, p = _sep(sysm)
    mp, mw = sysm.pair.pinion.modification, sysm.pair.wheel.modification
    r_sD = sep.relief(p.sD)[0]
    r_sA = sep.relief(p.sA)[0]
    assert r_sD == pytest.approx(mp.tip_relief + 0.0, rel=1e-12)            # wheel root: none
    assert r_sA == pytest.approx(mp.root_relief + mw.tip_relief, rel=1e-12)
    x = 0.5                                                                   # parabolic
    s = p.sD - mp.tip_relief_length * (1 - x)
    assert sep.relief(s)[0] == pytest.approx(mp.tip_relief * x ** 2, rel=1e-12)
    s = np.linspace(p.sA, p.sD, 301)
    h = 1e-9
    for tp, tw in ((0, 0), (7, 13), (24, 29)):
        pv, dv, pc, _ = zip(*(sep.flank(v, tp, tw) for v in s))
        fd = [(sep.flank(v + h, tp, tw)[0] - sep.flank(v - h, tp, tw)[0]) / (2 * h) for v in s]
        kinks = list(sep.relief_starts)
        away = np.array([min(abs(v - k) for k in kinks + [p.sA, p.sD]) > 3 * h for v in s])
        np.testing.assert_allclose(np.array(dv)[away], np.array(fd)[away], rtol=1e-5, atol=1e-6)
        pv2, pc2 = sep.flank_v(s, tp, tw)
        np.testing.assert_allclose(pv2, pv, rtol=0, atol=1e-20)
        np.testing.assert_allclose(pc2, pc, rtol=0, atol=1e-20)
    t = np.linspace(0.0, 0.01, 101)
    ec = np.array([sep.common(v)[0] for v in t])
    np.testing.assert_allclose(sep.common_v(t), ec, rtol=0, atol=1e-20)
    # pinion tip and root relief start off the entry/exit; the wheel's long relief starts at
    # the lowest point of single contact, i.e. at the exit of the other pair (merged)
    assert len(sep.relief_starts) == 3
    assert len(rc.breakpoint_fractions(p, sep)) == len(rd.breakpoint_fractions(p)) + 2
    assert len(sep.runouts) == 2 and len(sep.profiles) == 2


def test_refcheck_quasi_static_deflection():
    """§6: g(delta) = F at the root, unique; F = 0 gives min e; one pair open when its gap is
    above the others' deflection."""
    ks, es = [2e8, 3e8, 1e8], [1e-6, -0.5e-6, 4e-6]
    for F in (0.0, 100.0, 851.3, 1e4):
        d = rc.quasi_static_deflection(ks, es, F)
        g = sum(k * max(d - e, 0.0) for k, e in zip(ks, es))
        assert g == pytest.approx(F, rel=1e-12, abs=1e-9)
    assert rc.quasi_static_deflection(ks, es, 0.0) == min(es)
    assert rc.quasi_static_deflection([0.0], [0.0], 10.0) == math.inf


def test_refcheck_no_separation_equals_aggregate_reference():
    """With ideal teeth the per-pair reference (per-pair sums, events on each pair's drive
    boundary) equals the aggregate reference of tests/reference_dynamics.py."""
    sysm = rd.standin_system()
    resp = rd.standin_response(sysm, duration=0.003, fs=FS)
    a = rd.reference_simulate(resp)
    b = rc.reference_contact(resp)
    assert not b.events and not b.contact_lost
    ratios = compare(b.states, a.states, rc.STATE_NAMES)
    ratios.update(compare(b.accelerations, a.accelerations, rc.ACC_NAMES))
    assert max(ratios.values()) < 1e-9, ratios
    np.testing.assert_allclose(b.mesh_stiffness, a.mesh_stiffness, rtol=1e-13)


def test_refcheck_zero_backlash_has_no_open_zone():
    """b = 0, imposed TE only: the reference passes each pair straight from drive to back
    contact (two events at one instant), never has a pair open, and K is the window's sum."""
    sysm = rd.standin_system()
    sysm.transmission_error = ((2e-6, 12, 0.0),)
    resp = rd.standin_response(sysm, duration=0.002, fs=FS)
    ref = rc.reference_contact(resp)
    assert ref.events and ref.back_contact and not ref.contact_lost
    assert all(st != rc.OPEN for log in ref.pair_states for _, st, *_ in log)
    window = np.array([sum(k for *_, k, _ in log) for log in ref.pair_states])
    np.testing.assert_allclose(ref.mesh_stiffness, window, rtol=1e-14)
    p = ref.params
    w = 12 * p.Z1 * p.Omega_p
    z = ref.states
    u_rate = p.Rbp * z[:, 9] - p.Rbg * z[:, 10] - z[:, 13] + z[:, 15]
    e, e_rate = 2e-6 * np.sin(w * ref.t), 2e-6 * w * np.cos(w * ref.t)
    N = ref.mesh_stiffness * ((ref.mesh_deflection - e) + p.cm / p.Kbar * (u_rate - e_rate))
    np.testing.assert_allclose(ref.mesh_force, N, rtol=0, atol=1e-9 * np.ptp(N))
