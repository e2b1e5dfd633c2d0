"""Mesh stiffness with spalls, chipped and broken teeth (docs/faults.md §1-5) against an
independent construction written here from the model's equations: the healthy record of
gearsim.mesh_stiffness, tiled to the faults' period, with each faulty tooth's pairs scaled by
the part of the face width that touches at no load (1 - w/L over a pit, 0 where a chipped
tip no longer reaches the contact point or the tooth is gone). The kernel resolves each fault
once (FaultSet) and evaluates it per pair slot; this works on the whole arrays with masks."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearsim

PAIR = gearsim.GearPair.paper()
MM, UM = 1e-3, 1e-6
L = min(PAIR.pinion.face_width, PAIR.wheel.face_width)


def reaches(gear: str, s: np.ndarray, height: float) -> np.ndarray:
    """Whether the flank point that meets the mate at s (m from N1) lies inside the chipped
    tip circle r_a - height: the pinion's has roll length s, the wheel's N1N2 - s, and a
    flank point of roll length u sits at radius sqrt(r_b^2 + u^2)."""
    g = getattr(PAIR, gear)
    roll = s if gear == "pinion" else PAIR.line_of_action_length - s
    return np.hypot(g.base_radius, roll) <= g.tip_radius - height


def expected(faults: list, points_per_mesh: int) -> tuple[np.ndarray, np.ndarray, gearsim.MeshStiffness]:
    """(per_pair, in_contact, healthy record) for ``faults`` over their period."""
    zs = {"pinion": PAIR.pinion.teeth, "wheel": PAIR.wheel.teeth}
    periods = math.lcm(*{zs[f.gear] for f in faults})
    healthy = gearsim.mesh_stiffness(PAIR, points_per_mesh=points_per_mesh).tile(periods)
    s = healthy.contact_position
    intact = np.where(healthy.in_contact, 1.0, 0.0)
    for f in faults:
        on = (healthy.pinion_tooth if f.gear == "pinion" else healthy.wheel_tooth) == f.tooth
        if isinstance(f, gearsim.BrokenTooth):
            intact[on] = 0.0
        elif isinstance(f, gearsim.ChippedTooth):
            intact[on & ~reaches(f.gear, s, f.height)] = 0.0
        else:
            intact[on & (s >= f.position) & (s <= f.position + f.length)] *= 1.0 - f.width / L
    return healthy.per_pair * intact, intact > 0, healthy


@pytest.mark.parametrize("faults", [
    [gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 50 * UM, tooth=3)],
    [gearsim.Spall(4.0 * MM, 3 * MM, 20 * MM, 20 * UM, tooth=29, gear="wheel")],
    [gearsim.ChippedTooth(0.5 * MM, tooth=7)],
    [gearsim.ChippedTooth(1.0 * MM, tooth=2, gear="wheel")],
    [gearsim.BrokenTooth(24)],
    [gearsim.BrokenTooth(0, gear="wheel"), gearsim.Spall(9 * MM, 2 * MM, 5 * MM, 10 * UM, tooth=4),
     gearsim.ChippedTooth(0.8 * MM, tooth=4)],
])
def test_faulty_mesh_stiffness_matches_the_construction(faults):
    k = gearsim.mesh_stiffness(PAIR, faults=faults, points_per_mesh=200)
    per_pair, touching, healthy = expected(faults, 200)
    assert k.mesh_periods == healthy.mesh_periods and k.faults == tuple(faults)
    # the same k at the same grid positions times the same fraction: one rounding each, so
    # the two agree to the last bit
    np.testing.assert_array_equal(k.per_pair, per_pair)
    np.testing.assert_array_equal(k.in_contact, touching)
    np.testing.assert_allclose(k.total, per_pair.sum(axis=0), rtol=1e-15, atol=0)
    # positions and teeth stay those of the mesh, touching or not
    np.testing.assert_array_equal(k.contact_position, healthy.contact_position)
    np.testing.assert_array_equal(k.pinion_tooth, healthy.pinion_tooth)


@pytest.mark.parametrize("fault", [gearsim.Spall(7.5 * MM, 1 * MM, 10 * MM, 50 * UM, tooth=3),
                                   gearsim.ChippedTooth(0.5 * MM, tooth=7), gearsim.BrokenTooth(11)])
def test_stiffness_loss_is_confined_to_the_faulty_tooth(fault):
    k = gearsim.mesh_stiffness(PAIR, faults=[fault], points_per_mesh=200)
    healthy = gearsim.mesh_stiffness(PAIR, points_per_mesh=200).tile(25)
    holds = (k.pinion_tooth == fault.tooth).any(axis=0)
    assert holds.any() and not holds.all()
    np.testing.assert_array_equal(k.total[~holds], healthy.total[~holds])
    assert np.all(k.total[holds] <= healthy.total[holds])
    lost = k.total < healthy.total
    assert lost.any() and not (lost & ~holds).any()
    if isinstance(fault, gearsim.Spall):
        # only over the pit, and by exactly w/L of the pitted pair
        s = np.where(k.pinion_tooth == fault.tooth, k.contact_position, np.nan)
        pit = ((s >= fault.position) & (s <= fault.position + fault.length)).any(axis=0)
        np.testing.assert_array_equal(lost, pit)
    if isinstance(fault, gearsim.ChippedTooth):
        end = math.sqrt((PAIR.pinion.tip_radius - fault.height) ** 2 - PAIR.pinion.base_radius ** 2)
        s = np.where(k.pinion_tooth == fault.tooth, k.contact_position, np.nan)
        np.testing.assert_array_equal(lost, (s > end).any(axis=0))


def test_broken_tooth_is_exactly_zero_where_it_alone_would_carry():
    k = gearsim.mesh_stiffness(PAIR, faults=[gearsim.BrokenTooth(5)], points_per_mesh=200)
    healthy = gearsim.mesh_stiffness(PAIR, points_per_mesh=200).tile(25)
    broken = k.pinion_tooth == 5
    assert np.all(k.per_pair[broken] == 0.0) and not k.in_contact[broken].any()
    alone = broken.any(axis=0) & (healthy.in_contact.sum(axis=0) == 1)
    assert np.all(k.total[alone] == 0.0)
    assert np.array_equal(k.total == 0.0, alone)
    # its pair is alone for (2 - eps) of its mesh period, 0.3674 p_b: 73.5 of 200 points
    eps = PAIR.contact_ratio
    assert round(2 - eps, 4) == 0.3674
    assert abs(int(alone.sum()) - (2 - eps) * 200) <= 1
    assert int(alone.sum()) == 73  # docs/faults.md §8


@pytest.mark.parametrize("height, end_mm", [(0.5 * MM, 12.2622), (1.0 * MM, 11.1405)])
def test_chip_ends_the_contact_on_the_reduced_tip_circle(height, end_mm):
    end = math.sqrt((PAIR.pinion.tip_radius - height) ** 2 - PAIR.pinion.base_radius ** 2)
    assert abs(end / MM - end_mm) < 1e-4  # docs/faults.md §8
    k = gearsim.mesh_stiffness(PAIR, faults=[gearsim.ChippedTooth(height, tooth=0)], points_per_mesh=1000)
    touching = np.where((k.pinion_tooth == 0) & k.in_contact, k.contact_position, -np.inf)
    # the last touching grid point lies within one grid step (r_b1 times the angle step) of it
    step = PAIR.base_pitch / 1000
    assert end - step < touching.max() <= end


def test_the_wheel_chip_starts_the_contact_later():
    h = 0.5 * MM
    k = gearsim.mesh_stiffness(PAIR, faults=[gearsim.ChippedTooth(h, tooth=6, gear="wheel")], points_per_mesh=1000)
    start = PAIR.line_of_action_length - math.sqrt((PAIR.wheel.tip_radius - h) ** 2 - PAIR.wheel.base_radius ** 2)
    touching = np.where((k.wheel_tooth == 6) & k.in_contact, k.contact_position, np.inf)
    assert PAIR.contact_start < start <= touching.min() < start + PAIR.base_pitch / 1000
    assert k.mesh_periods == 30


def test_the_record_covers_every_fault_and_the_crack():
    chip = gearsim.ChippedTooth(0.5 * MM, tooth=1, gear="wheel")
    assert gearsim.mesh_stiffness(PAIR, faults=[chip], points_per_mesh=10).mesh_periods == 30
    both = gearsim.mesh_stiffness(PAIR, faults=[chip, gearsim.BrokenTooth(2)], points_per_mesh=10)
    assert both.mesh_periods == 150  # the hunting period lcm(25, 30)
    crack = gearsim.Crack(1e-3, tooth=3)
    # a crack in faults acts as crack=: the same record as giving it there
    a = gearsim.mesh_stiffness(PAIR, faults=[crack, chip], points_per_mesh=10)
    b = gearsim.mesh_stiffness(PAIR, crack=crack, faults=[chip], points_per_mesh=10)
    assert a.mesh_periods == 150 and a.crack == crack and a.faults == (chip,)
    np.testing.assert_array_equal(a.per_pair, b.per_pair)
    # on its own a crack in faults is the crack record, bit for bit
    c = gearsim.mesh_stiffness(PAIR, faults=[crack], points_per_mesh=10)
    np.testing.assert_array_equal(c.per_pair, gearsim.mesh_stiffness(PAIR, crack=crack, points_per_mesh=10).per_pair)
    # the cracked pairs keep the cracked curve, the chipped pairs lose their ends
    pp = a.per_pair
    cracked_only = (a.pinion_tooth == 3) & (a.wheel_tooth != 1)
    np.testing.assert_array_equal(pp[cracked_only], np.tile(c.per_pair, 6)[cracked_only])


def test_faulty_records_save_tile_and_plot(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    faults = (gearsim.Spall(8 * MM, 1 * MM, 10 * MM, 50 * UM, tooth=2, gear="wheel"), gearsim.BrokenTooth(4))
    k = gearsim.mesh_stiffness(PAIR, faults=list(faults), crack=gearsim.Crack(5e-4, tooth=9), points_per_mesh=20)
    back = gearsim.load(k.save(tmp_path / "k"))
    assert back.faults == faults and back.crack == k.crack
    np.testing.assert_array_equal(back.per_pair, k.per_pair)
    assert k.to_dict()["faults"][0]["fault"] == "Spall"
    t = k.tile(2)
    assert t.faults == faults and t.mesh_periods == 300
    assert "faults=" in repr(k)
    assert len(k.plot().lines) == 1 + k.per_pair.shape[0]
