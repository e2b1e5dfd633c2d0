"""Loaded static transmission error with spalls, chipped and broken teeth (docs/faults.md §6)
against an independent quasi-static solution written here: at each grid position the pairs
in contact, k(s) from gearsim.pair_stiffness, each faulty pair split into its strips from the
fault definitions (intact width at the pair's separation e, a pit's width at e + depth,
nothing where a chipped tip no longer reaches or the tooth is gone), and scipy's brentq on
sum_i k_i max(delta - e_i, 0) - F. The kernel sorts the strips by separation; this brackets
the root and bisects."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import gearsim
from gearsim.errors import ValidityWarning

PAIR = gearsim.GearPair.paper()
MM, UM = 1e-3, 1e-6
L = min(PAIR.pinion.face_width, PAIR.wheel.face_width)


def tip_relief(pair: gearsim.GearPair, s: np.ndarray) -> np.ndarray:
    """docs/real_gears.md §3, linear tip relief: the pinion's tip meets the wheel at s_D,
    the wheel's at s_A."""
    out = np.zeros_like(s)
    for gear, into in ((pair.pinion, s - pair.contact_end), (pair.wheel, pair.contact_start - s)):
        m = gear.modification
        if m is not None and m.tip_relief:
            assert m.shape == "linear" and not m.root_relief
            out += m.tip_relief * np.clip((into + m.tip_relief_length) / m.tip_relief_length, 0.0, 1.0)
    return out


def strips(f_list: list, tp: int, tw: int, s: float) -> list[tuple[float, float]]:
    """(fraction of k, extra separation) of the strips of the pair (tp, tw) at s."""
    intact, depth = 1.0, math.inf
    for f in f_list:
        if (tp if f.gear == "pinion" else tw) != f.tooth:
            continue
        if isinstance(f, gearsim.BrokenTooth):
            return []
        if isinstance(f, gearsim.ChippedTooth):
            g = getattr(PAIR, f.gear)
            roll = s if f.gear == "pinion" else PAIR.line_of_action_length - s
            if math.hypot(g.base_radius, roll) > g.tip_radius - f.height:
                return []
        elif f.position <= s <= f.position + f.length:
            # two pits over one point: the intact parts multiply, the rest touches first
            # where the shallower pit lets it
            intact *= 1.0 - f.width / L
            depth = min(depth, f.depth)
    return [(intact, 0.0)] + ([(1.0 - intact, depth)] if depth < math.inf else [])


def reference(pair: gearsim.GearPair, torque: float, n: int, periods: int, faults: list):
    """TE (m; NaN where nothing touches) and per-slot shares on the kernel's grid."""
    z1, z2 = pair.pinion.teeth, pair.wheel.teeth
    step = 2 * math.pi / z1 / n
    last = int(math.floor(pair.contact_angle / step * (1 + 1e-12)))
    s_local = np.minimum(pair.contact_start + pair.pinion.base_radius * step * np.arange(last + 1), pair.contact_end)
    k_local = gearsim.pair_stiffness(pair, s_local).total
    e_local = tip_relief(pair, s_local)
    slots = last // n + 1
    force = torque / pair.pinion.base_radius
    te = np.empty(n * periods)
    share = np.zeros((n * periods, slots))
    for i in range(n * periods):
        springs = []  # (slot, k, e)
        for j in range(slots):
            local = i % n + j * n
            if local > last:
                break
            count = i // n - j
            for fraction, extra in strips(faults, count % z1, count % z2, s_local[local]):
                if fraction > 0:
                    springs.append((j, fraction * k_local[local], e_local[local] + extra))
        if not springs:
            te[i] = math.nan
            continue
        k = np.array([x[1] for x in springs])
        e = np.array([x[2] for x in springs])

        def load(d: float) -> float:
            return float((k * np.maximum(d - e, 0.0)).sum()) - force

        # at e_max + F / K every strip is closed and carries at least F; twice that, past round-off
        lo, hi = e.min(), e.max() + 2 * force / k.sum()
        if force == 0:
            te[i] = lo  # no load: the smallest separation of a strip
            continue
        te[i] = brentq(load, lo, hi, xtol=1e-22, rtol=4 * np.finfo(float).eps)
        for (j, kj, ej) in springs:
            share[i, j] += kj * max(te[i] - ej, 0.0) / force
    return te, share


def solve(faults: list, pair: gearsim.GearPair = PAIR, **kw) -> gearsim.TransmissionError:
    return gearsim.static_transmission_error(pair, 20.0, faults=faults, **kw)


LONG = gearsim.ToothModification.long(PAIR, 3 * UM)
RELIEVED = gearsim.GearPair(dataclasses.replace(PAIR.pinion, modification=LONG),
                            dataclasses.replace(PAIR.wheel, modification=LONG))


@pytest.mark.parametrize("pair, faults", [
    (PAIR, [gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 100 * UM, tooth=0)]),       # never closes
    (PAIR, [gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 2 * UM, tooth=0)]),         # closes under 20 N m
    (PAIR, [gearsim.Spall(7.5 * MM, 1 * MM, 20 * MM, 20 * UM, tooth=0)]),        # full width
    (PAIR, [gearsim.Spall(3.8 * MM, 2 * MM, 15 * MM, 1 * UM, tooth=5, gear="wheel")]),  # in the double zone
    (PAIR, [gearsim.Spall(7.0 * MM, 2 * MM, 10 * MM, 3 * UM, tooth=0),
            gearsim.Spall(8.0 * MM, 2 * MM, 5 * MM, 1 * UM, tooth=0, gear="wheel")]),  # two pits on one pair
    (PAIR, [gearsim.ChippedTooth(0.5 * MM, tooth=0)]),
    (PAIR, [gearsim.ChippedTooth(1.0 * MM, tooth=3, gear="wheel")]),
    (RELIEVED, [gearsim.Spall(4.0 * MM, 1 * MM, 10 * MM, 1 * UM, tooth=0), gearsim.ChippedTooth(0.8 * MM, tooth=1)]),
])
def test_faulty_lste_matches_the_bisection(pair, faults):
    te = solve(faults, pair, points_per_mesh=50)
    delta, share = reference(pair, 20.0, 50, te.mesh_periods, faults)
    # the kernel is exact to round-off, brentq to 4 eps relative; k at positions that differ
    # by a few ulps: ~1e-14 relative; 1e-12 bounds all three
    np.testing.assert_allclose(te.te, delta, rtol=1e-12, atol=0)
    np.testing.assert_allclose(te.load_share, share, rtol=0, atol=1e-12)
    assert np.allclose(te.load_share.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert not te.unloaded.any()


def test_broken_tooth_matches_the_bisection_and_warns_where_nothing_touches():
    with pytest.warns(ValidityWarning, match=r"undefined at 18 of 1250 positions .*te is NaN"):
        te = solve([gearsim.BrokenTooth(2)], points_per_mesh=50)
    delta, share = reference(PAIR, 20.0, 50, 25, [gearsim.BrokenTooth(2)])
    np.testing.assert_array_equal(np.isnan(te.te), np.isnan(delta))
    np.testing.assert_array_equal(te.unloaded, np.isnan(delta))
    np.testing.assert_allclose(te.te[~te.unloaded], delta[~te.unloaded], rtol=1e-12, atol=0)
    np.testing.assert_allclose(te.load_share, share, rtol=0, atol=1e-12)
    # the broken pair carries nothing, anywhere
    assert np.all(te.load_share[te.pinion_tooth == 2] == 0.0)
    assert np.all(te.load_share[te.unloaded] == 0.0)
    assert math.isfinite(te.peak_to_peak) and te.max == np.nanmax(te.te)


def test_positions_without_the_faulty_tooth_are_the_healthy_bits():
    healthy = gearsim.static_transmission_error(PAIR, 20.0, revolution=True)
    for f in (gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 5 * UM, tooth=8), gearsim.ChippedTooth(1.2 * MM, tooth=8)):
        te = solve([f])
        holds = (te.pinion_tooth == 8).any(axis=1)
        np.testing.assert_array_equal(te.te[~holds], healthy.te[~holds])
        np.testing.assert_array_equal(te.load_share[~holds], healthy.load_share[~holds])
        assert np.all(te.te[holds] >= healthy.te[holds]) and np.any(te.te[holds] > healthy.te[holds])


def test_reference_numbers_of_the_paper_pair():
    # docs/faults.md §8: 20 N m, block root, 200 points per mesh, one pinion revolution
    healthy = gearsim.static_transmission_error(PAIR, 20.0, revolution=True)
    band = 5e-5  # the numbers are quoted to 5 digits
    for h, end_mm, ptp, top in ((0.5, 12.2622, 1.6285, 3.4890), (1.0, 11.1405, 1.9651, 3.8256)):
        te = solve([gearsim.ChippedTooth(h * MM)])
        end = math.sqrt((PAIR.pinion.tip_radius - h * MM) ** 2 - PAIR.pinion.base_radius ** 2)
        assert abs(end / MM - end_mm) < band
        assert te.angle.size == 5000 and not te.unloaded.any()
        assert abs(te.peak_to_peak / UM - ptp) < band and abs(te.max / UM - top) < band
    # a pinion chip leaves the contact continuous while the reduced tip circle still reaches
    # s_A + p_b, where the next pair enters: h <= r_a - sqrt(r_b^2 + (s_A + p_b)^2)
    h_max = PAIR.pinion.tip_radius - math.hypot(PAIR.pinion.base_radius, PAIR.contact_start + PAIR.base_pitch)
    assert abs(h_max / MM - 1.632) < 5e-4
    assert not solve([gearsim.ChippedTooth(h_max - 1e-9)], points_per_mesh=2000).unloaded.any()
    with pytest.warns(ValidityWarning, match="undefined at 34 of 5000 positions"):
        deep = solve([gearsim.ChippedTooth(2 * MM)])
    # the gap is s_A + p_b minus the chipped pair's last point, on a grid p_b / 200 apart
    gap = PAIR.contact_start + PAIR.base_pitch - math.sqrt((PAIR.pinion.tip_radius - 2 * MM) ** 2
                                                           - PAIR.pinion.base_radius ** 2)
    assert abs(int(deep.unloaded.sum()) - gap / PAIR.base_pitch * 200) <= 1
    with pytest.warns(ValidityWarning, match="undefined at 73 of 5000 positions"):
        broken = solve([gearsim.BrokenTooth(0)])
    assert abs(broken.max / UM - 4.706) < 5e-4
    # spall in the single-contact zone, where the pair alone carries: half the width and too
    # deep to close doubles F / k there, a full-width pit adds its depth to it. The TE peaks
    # on the first grid point in the pit (k rises along this part of the path), 3.309 um
    # healthy against the 3.318 um maximum just after the lowest point of single contact
    assert abs(healthy.max / UM - 3.3182) < band
    half = solve([gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 100 * UM)])
    full = solve([gearsim.Spall(7.5 * MM, 1 * MM, 20 * MM, 20 * UM)])
    i = int(np.argmax(half.te))
    assert int(np.argmax(full.te)) == i
    assert 7.5 * MM <= half.contact_position[i, half.pinion_tooth[i] == 0][0] < 7.5 * MM + PAIR.base_pitch / 200
    assert abs(healthy.te[i] / UM - 3.309) < 5e-4
    # one pair, one strip: delta = F / (k / 2) and delta = F / k + d, to round-off
    assert abs(half.max - 2 * healthy.te[i]) < 1e-14 * half.max and abs(half.max / UM - 6.618) < 5e-4
    assert abs(full.max - (healthy.te[i] + 20 * UM)) < 1e-14 * full.max and abs(full.max / UM - 23.309) < 5e-4


@pytest.mark.parametrize("revolution, periods", [(None, 30), (False, 30), (True, 150), ("hunting", 150)])
def test_the_record_covers_the_faults_period(revolution, periods):
    te = solve([gearsim.ChippedTooth(0.5 * MM, tooth=4, gear="wheel")], points_per_mesh=10, revolution=revolution)
    assert te.mesh_periods == periods and te.revolution == revolution
    assert (te.wheel_tooth == 4).any()


def test_zero_torque_gives_the_smallest_separation_of_a_strip():
    # a full-width pit's pair stands open by its depth: where it is alone, the no-load TE
    faults = [gearsim.Spall(7.5 * MM, 1 * MM, 20 * MM, 20 * UM)]
    te = gearsim.static_transmission_error(PAIR, 0.0, faults=faults)
    delta, _ = reference(PAIR, 0.0, 200, 25, faults)
    # k e / k: an ulp off e at most
    np.testing.assert_allclose(te.te, delta, rtol=2.3e-16, atol=0)
    assert te.max == pytest.approx(20 * UM, rel=2.3e-16) and te.min == 0.0
    assert np.allclose(te.load_share.sum(axis=1), 1.0, rtol=0, atol=1e-12)  # the limit F -> 0+


def test_harris_map_takes_faults():
    faults = [gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 2 * UM, tooth=3), gearsim.Crack(5e-4, tooth=9)]
    h = gearsim.harris_map(RELIEVED, [5.0, 20.0], [None, LONG], faults=faults, points_per_mesh=40)
    assert h.crack == faults[1] and h.faults == (faults[0],) and h.to_dict()["faults"][0]["fault"] == "Spall"
    te = gearsim.static_transmission_error(RELIEVED, 20.0, faults=faults, points_per_mesh=40)
    assert h.peak_to_peak[1, 1] == pytest.approx(te.peak_to_peak, rel=1e-12)
    assert h.mean[1, 1] == pytest.approx(te.mean, rel=1e-12)


def test_faulty_results_convert():
    faults = [gearsim.BrokenTooth(1, gear="wheel")]
    with pytest.warns(ValidityWarning):
        te = solve(faults, points_per_mesh=20)
    assert te.to_dict()["faults"] == [faults[0].to_dict()] and "faults=" in repr(te)
    ds = te.to_xarray()
    assert ds.attrs["faults"].startswith('[{"fault": "BrokenTooth"')
    assert np.isnan(ds["te"].values).sum() == te.unloaded.sum() > 0
