"""Loaded static transmission error (docs/real_gears.md §7) against an independent
quasi-static solution written here: bisection on sum k_i max(delta - e_i, 0) = F at each
position, with k(s) from gearsim.pair_stiffness and the separations written from
docs/real_gears.md §3-4 (the kernel sorts the separations; this does not)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

UM = 1e-6
PAPER = gearsim.GearPair.paper()


# ---- the independent reference ----------------------------------------------------------


def ramp(x: np.ndarray, n: int) -> np.ndarray:
    return np.clip(x, 0.0, 1.0) ** n


def relief(pair: gearsim.GearPair, s: np.ndarray) -> np.ndarray:
    """docs/real_gears.md §3: tip relief at each gear's tip, root relief at its start of
    active profile (the pinion's tip is at s_D, the wheel's at s_A)."""
    s_a, s_d = pair.contact_start, pair.contact_end
    out = np.zeros_like(s)
    for gear, tip_x, root_x in ((pair.pinion, lambda L: (s - s_d + L) / L, lambda L: (s_a + L - s) / L),
                                (pair.wheel, lambda L: (s_a + L - s) / L, lambda L: (s - s_d + L) / L)):
        m = gear.modification
        if m is None:
            continue
        n = {"linear": 1, "parabolic": 2}[m.shape]
        if m.tip_relief:
            out += m.tip_relief * ramp(tip_x(m.tip_relief_length), n)
        if m.root_relief:
            out += m.root_relief * ramp(root_x(m.root_relief_length), n)
    return out


def deviations(pair: gearsim.GearPair, s: np.ndarray, tp: np.ndarray, tw: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """docs/real_gears.md §4: profile (plus material closes the gap), pitch projected with
    cos alpha_0, runout of both gears."""
    s_a, s_d = pair.contact_start, pair.contact_end
    path = s_d - s_a
    out = np.zeros_like(s)
    rolls = {"pinion": ((s - s_a) / path, (pair.pitch_point - s_a) / path, tp, theta),
             "wheel": ((s_d - s) / path, (s_d - pair.pitch_point) / path, tw, theta * pair.pinion.teeth / pair.wheel.teeth)}
    cos_a = math.cos(pair.pinion.pressure_angle)
    for name, (roll, pivot, tooth, angle) in rolls.items():
        t = getattr(pair, name).error_table
        if t is None:
            continue
        slope, form, phase = (np.asarray(a, float)[tooth] for a in (t.profile_slope, t.profile_form, t.form_phase))
        out -= slope * (roll - pivot) + 0.5 * form * np.sin(2 * np.pi * t.form_cycles * roll + phase)
        out += t.runout * np.sin(angle + t.runout_phase)
        out += (1.0 if name == "pinion" else -1.0) * cos_a * np.asarray(t.pitch_position, float)[tooth]
    return out


def reference(pair: gearsim.GearPair, torque: float, points_per_mesh: int, periods: int = 1,
              crack: gearsim.Crack | None = None) -> tuple[np.ndarray, np.ndarray]:
    """TE (m, per position) and load shares (positions, slots) on kernel's grid."""
    z1, z2 = pair.pinion.teeth, pair.wheel.teeth
    n = points_per_mesh * periods
    i = np.arange(n)
    theta = i * (2 * np.pi / z1 / points_per_mesh)
    tau = pair.pinion.base_radius * (i % points_per_mesh) * (2 * np.pi / z1 / points_per_mesh)
    slots = int(math.floor(pair.contact_ratio)) + 1
    k = np.zeros((n, slots))
    e = np.zeros((n, slots))
    for j in range(slots):
        s = pair.contact_start + tau + j * pair.base_pitch
        inside = s <= pair.contact_end + 1e-9 * pair.base_pitch
        count = i // points_per_mesh - j
        tp, tw = count % z1, count % z2
        s_in = np.minimum(s[inside], pair.contact_end)
        k[inside, j] = gearsim.pair_stiffness(pair, s_in).total
        if crack is not None:
            tooth = tp if crack.gear == "pinion" else tw
            hit = inside & (tooth == crack.tooth)
            k[hit, j] = gearsim.pair_stiffness(pair, np.minimum(s[hit], pair.contact_end), crack=crack).total
        e[inside, j] = relief(pair, s_in) + deviations(pair, s_in, tp[inside], tw[inside], theta[inside])
    force = torque / pair.pinion.base_radius
    big = np.where(k > 0, e, np.inf)
    lo = big.min(axis=1)
    hi = np.where(k > 0, e, -np.inf).max(axis=1) + force / k.sum(axis=1)
    for _ in range(200):  # halves the bracket past the resolution of a double
        mid = 0.5 * (lo + hi)
        load = (k * np.maximum(mid[:, None] - e, 0.0)).sum(axis=1)
        low = load < force
        lo, hi = np.where(low, mid, lo), np.where(low, hi, mid)
    delta = 0.5 * (lo + hi)
    share = k * np.maximum(delta[:, None] - e, 0.0) / force if force > 0 else np.full_like(k, np.nan)
    return delta, share


def relieved(pair: gearsim.GearPair, modification: gearsim.ToothModification | None) -> gearsim.GearPair:
    return gearsim.GearPair(dataclasses.replace(pair.pinion, modification=modification),
                            dataclasses.replace(pair.wheel, modification=modification))


def with_errors(pair: gearsim.GearPair, pinion: dict | None = None, wheel: dict | None = None) -> gearsim.GearPair:
    """The one place that builds deviations (gearsim.ToothErrors with per-tooth arrays); the
    reference reads back what the gear resolved (Gear.error_table), whatever the drawing."""
    def build(gear: gearsim.Gear, kw: dict | None) -> gearsim.Gear:
        if kw is None:
            return gear
        return dataclasses.replace(gear, errors=gearsim.ToothErrors(**kw))
    return gearsim.GearPair(build(pair.pinion, pinion), build(pair.wheel, wheel))


def close(a: float, b: float, rel: float) -> bool:
    return abs(a - b) <= rel * abs(b)


def assert_matches_reference(te: gearsim.TransmissionError, pair: gearsim.GearPair, crack=None) -> None:
    delta, share = reference(pair, te.torque, te.points_per_mesh, te.mesh_periods, crack=crack)
    # the same PE engine at positions that differ by round-off: ~1e-15 relative pointwise;
    # at no load the bisection ends within 1e-60 m of a zero separation
    np.testing.assert_allclose(te.te, delta, rtol=1e-9, atol=1e-20)
    assert close(te.peak_to_peak, float(np.ptp(delta)), 1e-6)
    assert close(te.mean, float(delta.mean()), 1e-6)
    if te.torque > 0:
        np.testing.assert_allclose(te.load_share, share, atol=1e-9)


# ---- against the reference --------------------------------------------------------------


@pytest.mark.parametrize("points_per_mesh", [100, 200])
def test_unmodified_pair_matches_the_reference_and_the_spec(points_per_mesh):
    te = gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=points_per_mesh)
    assert_matches_reference(te, PAPER)
    # docs/real_gears.md §7: 1.454 / 1.4577 um p-p and 2.389 / 2.3957 um mean on these grids
    # (the grid mean depends on where samples fall on the stiffness jump: 0.5 % bands)
    assert 1.454 * UM * 0.995 <= te.peak_to_peak <= 1.458 * UM * 1.005
    assert 2.389 * UM * 0.995 <= te.mean <= 2.396 * UM * 1.005
    assert not te.unloaded.any() and te.te.shape == (points_per_mesh,) and te.load_share.shape == (points_per_mesh, 2)


@pytest.mark.parametrize("make, shape", [
    (gearsim.ToothModification.long, "linear"),
    (gearsim.ToothModification.long, "parabolic"),
    (gearsim.ToothModification.short, "linear"),
])
@pytest.mark.parametrize("amount", [3 * UM, 10 * UM])
def test_relieved_pairs_match_the_reference(make, shape, amount):
    pair = relieved(PAPER, make(PAPER, amount, shape))
    te = gearsim.static_transmission_error(pair, 20.0)
    assert_matches_reference(te, pair)
    if amount == 10 * UM and make is gearsim.ToothModification.long and shape == "linear":
        # docs/real_gears.md §7: each pair carries alone for part of its double zone
        alone = (te.load_share == 0.0) & (te.pinion_tooth >= 0)
        assert alone.any()


def test_root_relief_and_mixed_gears_match_the_reference():
    p = gearsim.ToothModification(tip_relief=4 * UM, tip_relief_length=2e-3, root_relief=2 * UM, root_relief_length=1e-3)
    w = gearsim.ToothModification(tip_relief=1 * UM, tip_relief_length=3e-3, shape="parabolic")
    pair = gearsim.GearPair(dataclasses.replace(PAPER.pinion, modification=p), dataclasses.replace(PAPER.wheel, modification=w))
    for torque in (0.0, 5.0, 20.0):
        assert_matches_reference(gearsim.static_transmission_error(pair, torque, points_per_mesh=150), pair)


def test_long_linear_relief_reference_numbers():
    pair = relieved(PAPER, gearsim.ToothModification.long(PAPER, 3 * UM))
    te = gearsim.static_transmission_error(pair, 20.0)
    # docs/real_gears.md §7: 0.173 um (independent) to 0.1768 um (this grid), +-5 %
    assert 0.173 * UM * 0.95 <= te.peak_to_peak <= 0.177 * UM * 1.05
    assert 3.293 * UM * 0.995 <= te.mean <= 3.293 * UM * 1.005


def test_load_share_at_entry():
    s = np.array([PAPER.contact_start, PAPER.contact_start + PAPER.base_pitch])
    k0, k1 = gearsim.pair_stiffness(PAPER, s).total
    te = gearsim.static_transmission_error(PAPER, 20.0)
    assert close(te.load_share[0, 0], k0 / (k0 + k1), 1e-12)
    assert abs(te.load_share[0, 0] - 0.4133) < 5e-4  # docs/real_gears.md §7
    # 3 um long relief: the entering pair stands open by C_a, its partner (at the highest
    # point of single contact) by 0; F / k1 = 3.313 um > C_a, so both carry, with
    # delta = (F + k0 C_a) / (k0 + k1). The spec's 0.0666 is k0 (F/k1 - C_a) / F, the share
    # at the single-pair deflection, which carries F + 57 N, not F: the solution is 0.0391.
    c_a = 3 * UM
    r = gearsim.static_transmission_error(relieved(PAPER, gearsim.ToothModification.long(PAPER, c_a)), 20.0)
    delta = (r.force + k0 * c_a) / (k0 + k1)
    assert close(r.te[0], delta, 1e-12)
    assert close(r.load_share[0, 0], k0 * (delta - c_a) / r.force, 1e-9)
    assert abs(r.load_share[0, 0] - 0.0391) < 5e-4
    assert close(k1 * delta + k0 * (delta - c_a), r.force, 1e-12)


@pytest.mark.parametrize("shape, fraction", [("linear", 0.5), ("parabolic", 0.25)])
def test_zero_load_with_symmetric_long_relief(shape, fraction):
    c_a = 3 * UM
    m = gearsim.ToothModification.long(PAPER, c_a, shape)
    te = gearsim.static_transmission_error(relieved(PAPER, m), 0.0)
    # no load: the smallest separation, 0 in the single zone and peaking at C_a/2 (linear) or
    # C_a/4 (parabolic) mid double zone, where each pair's relief changes at C_a / L_a per m;
    # the grid, a base pitch / 200 apart, misses the peak by at most one step at that slope
    assert te.min == 0.0
    miss = c_a / m.tip_relief_length * PAPER.base_pitch / 200
    assert fraction * c_a - miss <= te.peak_to_peak <= fraction * c_a * (1 + 1e-12)
    assert np.allclose(te.load_share.sum(axis=1), 1.0, atol=1e-12)  # the limit F -> 0+


def test_unmodified_te_is_linear_in_torque_and_force_over_stiffness():
    a = gearsim.static_transmission_error(PAPER, 20.0)
    b = gearsim.static_transmission_error(PAPER, 45.0)
    np.testing.assert_allclose(b.te, a.te * 45.0 / 20.0, rtol=1e-13)
    k = gearsim.mesh_stiffness(PAPER, points_per_mesh=200)
    np.testing.assert_allclose(a.te, a.force / k.total, rtol=1e-13)
    assert close(a.force, 20.0 / PAPER.pinion.base_radius, 1e-15)
    assert np.array_equal(a.pinion_tooth, k.pinion_tooth.T) and np.allclose(a.position, k.contact_position[0], rtol=1e-15)


def test_crack_over_a_revolution_matches_the_reference():
    crack = gearsim.Crack(1.5e-3, tooth=4)
    te = gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=40, revolution=True, crack=crack)
    assert te.angle.size == 25 * 40
    assert_matches_reference(te, PAPER, crack=crack)
    healthy = gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=40)
    holds = (te.pinion_tooth == 4).any(axis=1)
    assert np.all(te.te[holds] > np.tile(healthy.te, 25)[holds])
    assert np.array_equal(te.te[~holds], np.tile(healthy.te, 25)[~holds])


# ---- deviations ---------------------------------------------------------------------------


def test_runout_is_a_uniform_shift_with_unchanged_shares():
    # exact runouts (F_r, phase): eccentricities 2 and 1 um
    pair = with_errors(PAPER, pinion=dict(runout=(4 * UM, 0.3)), wheel=dict(runout=(2 * UM, 1.1)))
    tp, tw = pair.pinion.error_table, pair.wheel.error_table
    # runout only: every other deviation is zero
    assert not any(np.any(np.asarray(a) != 0) for t in (tp, tw) for a in (t.profile_slope, t.profile_form, t.pitch_position))
    te = gearsim.static_transmission_error(pair, 20.0)  # runout on both gears: the hunting period
    assert te.mesh_periods == 150
    ideal = gearsim.static_transmission_error(PAPER, 20.0, revolution="hunting")
    shift = tp.runout * np.sin(te.angle + tp.runout_phase) + tw.runout * np.sin(te.angle * 25 / 30 + tw.runout_phase)
    assert np.abs(shift).max() > 1 * UM
    # the shift adds to a 3 um deflection: round-off of a few ulps of 1e-5 m
    np.testing.assert_allclose(te.te - ideal.te, shift, rtol=0, atol=1e-19)
    np.testing.assert_allclose(te.load_share, ideal.load_share, rtol=0, atol=1e-10)


def test_profile_and_pitch_deviations_match_the_reference():
    rng = np.random.default_rng(11)
    pinion = dict(profile_slope=rng.normal(0, 2 * UM, 25), profile_form=rng.uniform(0, 3 * UM, 25),
                  single_pitch=rng.normal(0, 2 * UM, 25), runout=3 * UM)
    wheel = dict(profile_slope=rng.normal(0, 2 * UM, 30), single_pitch=rng.normal(0, 2 * UM, 30))
    pair = relieved(PAPER, gearsim.ToothModification.long(PAPER, 3 * UM))
    pair = with_errors(pair, pinion=pinion, wheel=wheel)
    # a pinion revolution does not meet every wheel tooth with every pinion tooth: it warns
    with pytest.warns(ValidityWarning, match=r"^revolution = True covers 25 mesh periods, but with the pinion's tooth "
                      r"errors and the wheel's tooth errors the mesh repeats only after 150"):
        te = gearsim.static_transmission_error(pair, 20.0, points_per_mesh=50, revolution=True)
    assert_matches_reference(te, pair)
    assert (te.load_share == 0).any()  # pitch steps of a few um open pairs at 20 N m
    # the hunting period meets every wheel tooth with every pinion tooth that it can
    hunt = gearsim.static_transmission_error(pair, 20.0, points_per_mesh=10, revolution="hunting")
    assert hunt.angle.size == math.lcm(25, 30) * 10
    assert_matches_reference(hunt, pair)


# ---- design and the Harris map ------------------------------------------------------------


def test_designed_relief_flattens_the_te_at_its_torque():
    m = gearsim.design_tip_relief(PAPER, 20.0)
    assert m.shape == "linear" and m.root_relief == 0.0
    path = PAPER.contact_end - PAPER.contact_start
    assert 0.1 * path <= m.tip_relief_length <= path and m.tip_relief > 0
    h = gearsim.harris_map(PAPER, [20.0], [gearsim.ToothModification.long(PAPER, 3 * UM), m])
    assert h.peak_to_peak[1, 0] < 0.25 * UM  # the target; spec ~0.128 um
    assert h.peak_to_peak[1, 0] < h.peak_to_peak[0, 0]
    # a relief designed at 20 N m is worse away from it (Harris 1958)
    away = gearsim.harris_map(PAPER, [10.0, 30.0], [m]).peak_to_peak[0]
    assert np.all(away > h.peak_to_peak[1, 0])


def test_harris_map_equals_single_solutions():
    torques = [0.0, 10.0, 20.0]
    mods = [None, gearsim.ToothModification.long(PAPER, 3 * UM, "parabolic")]
    h = gearsim.harris_map(PAPER, torques, mods, points_per_mesh=80)
    assert h.peak_to_peak.shape == (2, 3) and h.labels[0] == "unmodified"
    for i, m in enumerate(mods):
        for j, t in enumerate(torques):
            te = gearsim.static_transmission_error(relieved(PAPER, m), t, points_per_mesh=80)
            assert h.peak_to_peak[i, j] == pytest.approx(te.peak_to_peak, rel=1e-12, abs=1e-21)
            assert h.mean[i, j] == pytest.approx(te.mean, rel=1e-12)


def test_results_convert_and_plot():
    import matplotlib

    matplotlib.use("Agg")
    te = gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=30, revolution=True)
    d = te.to_dict()
    assert d["peak_to_peak"] == te.peak_to_peak and d["pair"] == PAPER.to_dict() and d["load_share"].shape == (750, 2)
    ds = te.to_xarray()
    assert dict(ds.sizes) == {"angle": 750, "pair": 2} and ds.attrs["torque"] == 20.0
    assert np.array_equal(ds["te"].values, te.te)
    ax = te.plot(x="mesh_periods")
    assert ax.lines[0].get_xdata()[-1] == pytest.approx(25 - 1 / 30)
    # a second curve on the same axes: each labelled with its torque and p-p, the span kept
    other = gearsim.static_transmission_error(PAPER, 5.0, points_per_mesh=30)
    other.plot(ax, x="mesh_periods")
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        f"20 N m: {te.peak_to_peak * 1e6:.3g} um p-p", f"5 N m: {other.peak_to_peak * 1e6:.3g} um p-p"]
    assert ax.get_xlim() == (0.0, pytest.approx(25 - 1 / 30))
    h = gearsim.harris_map(PAPER, [5.0, 20.0], [None, gearsim.ToothModification.short(PAPER, 3 * UM)], points_per_mesh=30)
    hx = h.to_xarray()
    assert dict(hx.sizes) == {"modification": 2, "torque": 2} and list(hx["modification"].values) == h.labels
    assert h.to_dict()["modifications"][1]["tip_relief"] == 3 * UM
    assert len(h.plot().lines) == 2
    assert "mesh periods" in repr(te)


# ---- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize("call, error, match", [
    (lambda: gearsim.static_transmission_error(PAPER, -1.0), ParameterError, r"^torque = -1\.0 is out of range"),
    (lambda: gearsim.static_transmission_error(PAPER, math.nan), ParameterError, r"^torque = nan is out of range"),
    (lambda: gearsim.static_transmission_error(PAPER, "20"), ParameterTypeError, "torque must be a real number"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=1), ParameterError, r"^points_per_mesh = 1 is out"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=-3), ParameterError, r"^points_per_mesh = -3 is"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=10**6), ParameterError, "points_per_mesh = 1000000"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=100_000, revolution="hunting"), ParameterError,
     r"points_per_mesh = 100000 is out of range: at most 66666 over 150 mesh periods"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=2.0), ParameterTypeError, "points_per_mesh must be an int"),
    (lambda: gearsim.static_transmission_error(PAPER.pinion, 20.0), ParameterTypeError, "pair must be a gearsim.GearPair"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, faults=[object()]), ParameterTypeError, r"^faults\[0\] must be a"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, faults="spall"), ParameterTypeError, "faults must be a list"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, revolution="yes"), ParameterError,
     r"^revolution = 'yes' is out of range: one of None, False, True, 'hunting'$"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, revolution=1), ParameterTypeError,
     r"^revolution must be None, a bool or 'hunting', got int 1$"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, root_model="fillet"), ParameterError, r"^root_model = 'fillet'"),
    (lambda: gearsim.static_transmission_error(PAPER, 20.0, crack=gearsim.Crack(1e-3, tooth=30)), ParameterError, "tooth = 30"),
    (lambda: gearsim.design_tip_relief(PAPER, 20.0, shape="cubic"), ParameterError, r"^shape = 'cubic' is not one of"),
    (lambda: gearsim.design_tip_relief(PAPER, 0.0), ParameterError, r"^torque = 0\.0 is out of range: a finite number > 0"),
    (lambda: gearsim.design_tip_relief(PAPER, -5.0), ParameterError, r"^torque = -5\.0 is out of range"),
    (lambda: gearsim.design_tip_relief("paper", 20.0), ParameterTypeError, "pair must be a gearsim.GearPair"),
    (lambda: gearsim.harris_map(PAPER, [10.0, -1.0], [None]), ParameterError, r"^torque = -1\.0 is out of range"),
    (lambda: gearsim.harris_map(PAPER, "10", [None]), ParameterTypeError, "torques must be a 1-D sequence"),
    (lambda: gearsim.harris_map(PAPER, [10.0], gearsim.ToothModification()), ParameterTypeError, "modifications must be a sequence"),
    (lambda: gearsim.harris_map(PAPER, [10.0], [3e-6]), ParameterTypeError, r"modifications\[0\] must be"),
    (lambda: gearsim.harris_map(PAPER, [10.0], [gearsim.ToothModification(1e-6, 0.02)]), ParameterError,
     r"^tip_relief_length = 0\.02 is out of range: at most the path of contact g_alpha = 0\.00963"),
])
def test_bad_input_is_named(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_option_hints_are_the_kernel_names():
    import inspect
    import typing

    from gearsim._validate import OPTIONS
    from gearsim.stiffness import crack, modification

    # the hints are hand-written Literal aliases (strings under postponed annotations)
    hints = {"shape": (gearsim.design_tip_relief, "ReliefShape", modification.ReliefShape),
             "root_model": (gearsim.static_transmission_error, "RootModel", crack.RootModel)}
    for name, (func, written, alias) in hints.items():
        assert inspect.signature(func).parameters[name].annotation == written
        assert typing.get_args(alias) == OPTIONS[name]
