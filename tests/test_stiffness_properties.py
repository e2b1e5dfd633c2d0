"""Physical properties of the TVMS that hold whatever the quadrature: positivity,
periodicity, the crack's reach, monotonicity, continuity across q1max, and ISO 6336."""

import numpy as np
import pytest
from gearsets import gear_sets, path_points

import gearsim

DEG45 = np.deg2rad(45.0)


@pytest.mark.parametrize("name", list(gear_sets()))
def test_healthy_stiffness_positive_and_periodic(name):
    pair = gear_sets()[name]
    k = gearsim.mesh_stiffness(pair, points_per_mesh=400)
    assert np.all(k.total > 0) and np.all(np.isfinite(k.total))
    # per-pair rows add up to the total
    assert np.allclose(k.per_pair.sum(axis=0), k.total, rtol=1e-14)
    # periodic over one mesh period: a grid twice as fine, shifted by one period, agrees
    fine = gearsim.mesh_stiffness(pair, points_per_mesh=800)
    assert np.allclose(fine.total[::2], k.total, rtol=1e-12)
    # the newest pair at angle 0 sits at the start of contact; the path is integrated
    # cumulatively there and in one pass here, so they agree to quadrature round-off
    pair_curve = gearsim.pair_stiffness(pair, path_points(pair, 5)).total
    assert k.per_pair[0, 0] == pytest.approx(pair_curve[0], rel=1e-10)


def test_paper_pair_against_iso6336(paper_pair):
    # docs/stiffness.md §9 acceptance band: mean within 10 % of c_gamma_alpha b, the maximum
    # single-pair stiffness within 10 % of c' b. The potential-energy model lands at +5.8 %
    # and +7.0 %; a missing spring (e.g. without kf: +131 %) or a unit slip fails by far.
    iso = gearsim.iso6336_stiffness(paper_pair)
    k = gearsim.mesh_stiffness(paper_pair, points_per_mesh=1000)
    assert iso.mesh == pytest.approx(3.599e8, rel=1e-3)  # docs/stiffness.md §9, E = 200 GPa
    assert iso.single_pair == pytest.approx(2.441e8, rel=1e-3)
    assert abs(k.mean / iso.mesh - 1) < 0.10
    assert abs(k.per_pair.max() / iso.single_pair - 1) < 0.10


def test_paper_reference_numbers(paper_pair):
    # docs/stiffness.md §8 (computed with the model's equations): min 2.565e8, max 4.576e8,
    # mean 3.808e8 N/m; Tian's base-circle clamp gives mean 4.518e8. Printed to 4 digits.
    k = gearsim.mesh_stiffness(paper_pair, points_per_mesh=2000)
    assert (k.min, k.max, k.mean) == pytest.approx((2.565e8, 4.576e8, 3.808e8), rel=1e-3)
    tian = gearsim.mesh_stiffness(paper_pair, points_per_mesh=2000, root_model="tian")
    assert tian.mean == pytest.approx(4.518e8, rel=1e-3)


@pytest.mark.parametrize("name", ["paper_25_30", "wu_19_48", "fine_40_50"])
def test_tian_clamp_is_stiffer_than_the_root_block(name):
    # Z < 42: the block adds the compliance of the tooth below the base circle, so Tian's
    # base-circle clamp is stiffer. Z >= 42 (the root circle above the base circle): "tian"
    # integrates the flank down to the base circle, below the root, so it is softer there.
    pair = gear_sets()[name]
    s = path_points(pair, 30)
    block = gearsim.pair_stiffness(pair, s)
    tian = gearsim.pair_stiffness(pair, s, root_model="tian")
    for side in ("pinion", "wheel"):
        gear = getattr(pair, side)
        stiffer = gear.root_radius < gear.base_radius
        assert stiffer == (gear.teeth < 42)
        for spring in ("kb", "ks"):
            ratio = tian[f"{spring}_{side}"] / block[f"{spring}_{side}"]
            assert np.all(ratio > 1) if stiffer else np.all(ratio < 1), (side, spring)
    if pair.wheel.teeth < 42:
        assert np.all(tian.total > block.total)


def test_crack_lowers_only_the_cracked_pair_once_per_revolution(paper_pair):
    n = 200
    healthy = gearsim.mesh_stiffness(paper_pair, points_per_mesh=n)
    crack = gearsim.Crack(1.2e-3, DEG45, tooth=7)
    k = gearsim.mesh_stiffness(paper_pair, crack=crack, points_per_mesh=n)
    assert k.angle.shape == (25 * n,)
    assert k.angle[1] - k.angle[0] == pytest.approx(2 * np.pi / 25 / n)
    holds = (k.pinion_tooth == 7).any(axis=0)
    tiled = np.tile(healthy.total, 25)
    assert np.array_equal(k.total[~holds], tiled[~holds])
    assert np.all(k.total[holds] < tiled[holds])
    # the cracked pair's whole contact, once: contact angle / step points (+1 for the end)
    assert holds.sum() == pytest.approx(paper_pair.contact_angle / (k.angle[1] - k.angle[0]), abs=1.01)
    start = np.flatnonzero(holds)[0]
    assert k.angle[start] == pytest.approx(7 * 2 * np.pi / 25)


def test_wheel_crack_spans_one_wheel_revolution(paper_pair):
    k = gearsim.mesh_stiffness(paper_pair, crack=gearsim.Crack(1e-3, gear="wheel", tooth=29), points_per_mesh=50)
    assert k.angle.shape == (30 * 50,)
    holds = (k.wheel_tooth == 29).any(axis=0)
    # tooth 29 enters at the last mesh period and its contact wraps around to angle 0
    assert holds[0] and holds[-1]
    healthy = gearsim.mesh_stiffness(paper_pair, points_per_mesh=50)
    assert np.all(k.total[holds] < np.tile(healthy.total, 30)[holds])


def test_kh_and_kf_unchanged_by_the_crack(paper_pair):
    s = path_points(paper_pair, 40)
    h = gearsim.pair_stiffness(paper_pair, s)
    for crack in (gearsim.Crack(1.5e-3), gearsim.Crack.stage2(1e-3), gearsim.Crack(1e-3, gear="wheel")):
        c = gearsim.pair_stiffness(paper_pair, s, crack=crack)
        for name in ("kh", "kf_pinion", "kf_wheel"):
            assert np.array_equal(c[name], h[name]), name
        other = "wheel" if crack.gear == "pinion" else "pinion"
        for spring in ("kb", "ks", "ka"):
            assert np.array_equal(c[f"{spring}_{other}"], h[f"{spring}_{other}"])
        assert np.all(c[f"kb_{crack.gear}"] < h[f"kb_{crack.gear}"])
        assert np.all(c.total < h.total)


def test_stiffness_falls_monotonically_and_continuously_with_depth(paper_pair):
    s = path_points(paper_pair, 25)
    q1max = gearsim.Crack(0.0).resolve(paper_pair).q1_max
    depths = np.linspace(0.0, 1.9 * q1max, 60)
    totals = np.array([gearsim.pair_stiffness(paper_pair, s, crack=gearsim.Crack(d)).total for d in depths])
    assert np.all(np.diff(totals, axis=0) < 0), "stiffness must fall with depth at every contact position"
    # continuity across q1max: the two sides of the stage switch agree to 1e-9 relative
    eps = 1e-14  # m: moves the ligament by ~1e-11 of the thinnest section
    below = gearsim.pair_stiffness(paper_pair, s, crack=gearsim.Crack(q1max - eps)).total
    above = gearsim.pair_stiffness(paper_pair, s, crack=gearsim.Crack.stage2(eps)).total
    np.testing.assert_allclose(above, below, rtol=1e-9)
    # and the largest step between neighbouring depths is not at the switch
    steps = np.abs(np.diff(totals, axis=0)).max(axis=1)
    switch = np.searchsorted(depths, q1max)
    assert steps[switch - 1] < 1.5 * np.median(steps[switch - 5 : switch + 5])


def test_stage2_covers_the_papers_range(paper_pair):
    # Fig. 4 needs q2 up to 1.6 mm; the stiffness stays finite and positive and falls with q2
    mins = [gearsim.mesh_stiffness(paper_pair, crack=gearsim.Crack.stage2(q), points_per_mesh=100).min
            for q in (0.02e-3, 0.4e-3, 0.8e-3, 1.2e-3, 1.6e-3)]
    assert np.all(np.diff(mins) < 0) and mins[-1] > 0


def test_crack_geometry_of_the_paper_pinion(paper_pair):
    # docs/crack.md §1: h_c = r_b sin(alpha2) = 1.8244 mm; q1max = 2.580 mm at 45 deg, 1.941 mm at 70 deg
    g = gearsim.Crack(1e-3).resolve(paper_pair)
    assert g.h_c == pytest.approx(1.8244e-3, abs=1e-7)
    assert g.q1_max == pytest.approx(2.580e-3, abs=1e-6)
    assert gearsim.Crack(1e-3, np.deg2rad(70)).resolve(paper_pair).q1_max == pytest.approx(1.941e-3, abs=1e-6)
    assert g.h_q == pytest.approx(1.8244e-3 - 1e-3 * np.sin(DEG45), abs=1e-7)
    assert g.stage == 1
    g2 = gearsim.Crack(g.q1_max + 0.5e-3).resolve(paper_pair)
    assert (g2.stage, g2.q1, g2.q2) == (2, pytest.approx(g.q1_max), pytest.approx(0.5e-3))
    assert gearsim.Crack.stage2(0.5e-3).resolve(paper_pair) == g2


def test_zero_depth_crack_is_nearly_healthy(paper_pair):
    # In the limit-line model a zero-depth crack still trims the slight bulge of the flank
    # above the crack mouth (h_x peaks 0.1 % above h_c): the effect must stay below 1e-4.
    s = path_points(paper_pair, 20)
    h = gearsim.pair_stiffness(paper_pair, s).total
    z = gearsim.pair_stiffness(paper_pair, s, crack=gearsim.Crack(0.0)).total
    assert np.all(z <= h) and np.max(1 - z / h) < 1e-4


@pytest.mark.parametrize(
    "q1_mm, entry, mid, exit_",
    [(0.5, -0.7, -2.7, -7.1), (1.0, -1.7, -6.5, -17.8), (1.5, -2.9, -11.6, -31.2), (2.5, -7.5, -28.6, -62.6)],
)
def test_stage1_drops_match_the_spec_table(paper_pair, q1_mm, entry, mid, exit_):
    # docs/crack.md §7 (v = 45 deg), printed to 0.1 %: covers Case A (entry, mid) and Case B (exit)
    s = [paper_pair.contact_start, 0.5 * (paper_pair.contact_start + paper_pair.contact_end), paper_pair.contact_end]
    h = gearsim.pair_stiffness(paper_pair, s).total
    c = gearsim.pair_stiffness(paper_pair, s, crack=gearsim.Crack(q1_mm * 1e-3)).total
    np.testing.assert_allclose(100 * (c / h - 1), [entry, mid, exit_], atol=0.06)
