"""Gear and pair geometry against closed-form textbook values."""

import math

import numpy as np
import pytest
from gearsets import gear_sets

import gearsim


def textbook_contact_ratio(z1, z2, m, alpha, ha=1.0):
    """eps = [sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a sin(alpha)] / (pi m cos(alpha))."""
    r1, r2 = m * z1 / 2, m * z2 / 2
    rb1, rb2 = r1 * math.cos(alpha), r2 * math.cos(alpha)
    ra1, ra2 = r1 + ha * m, r2 + ha * m
    path = math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - (r1 + r2) * math.sin(alpha)
    return path / (math.pi * m * math.cos(alpha))


def test_paper_contact_ratio(paper_pair):
    # docs/geometry.md §4: 1.6326 (the paper prints 1.63)
    assert paper_pair.contact_ratio == pytest.approx(1.6326, abs=1e-4)


def test_ross_regression_contact_ratio():
    # petrobras/ross test_gear_element.py: contact_ratio 1.7897798668 for two 62-tooth gears
    pair = gear_sets()["ross_62_62"]
    assert pair.contact_ratio == pytest.approx(1.7897798668, rel=1e-9)


@pytest.mark.parametrize("name", list(gear_sets()))
def test_contact_ratio_and_path_match_textbook(name):
    pair = gear_sets()[name]
    p = pair.pinion
    want = textbook_contact_ratio(p.teeth, pair.wheel.teeth, p.module, p.pressure_angle)
    assert pair.contact_ratio == pytest.approx(want, rel=1e-12)
    assert pair.contact_end - pair.contact_start == pytest.approx(pair.contact_ratio * pair.base_pitch, rel=1e-12)
    assert pair.contact_start < pair.pitch_point < pair.contact_end
    b, d = pair.single_contact_zone
    assert pair.contact_start < b < d < pair.contact_end


def test_paper_radii(paper_pair):
    p, w = paper_pair.pinion, paper_pair.wheel
    assert (p.pitch_radius, p.tip_radius, p.root_radius) == pytest.approx((25e-3, 27e-3, 22.5e-3), rel=1e-12)
    assert p.base_radius == pytest.approx(25e-3 * math.cos(math.radians(20)), rel=1e-12)
    # alpha2 = pi/(2Z) + inv(20 deg): docs/geometry.md §5 gives 0.077736 and 0.067264 rad
    assert p.half_base_angle == pytest.approx(0.077736, abs=1e-6)
    assert w.half_base_angle == pytest.approx(0.067264, abs=1e-6)
    assert paper_pair.centre_distance == pytest.approx(55e-3, rel=1e-12)


def test_mesh_frequency(paper_pair):
    # 2400 rpm x 25 / 60 = 1000 Hz (paper)
    assert paper_pair.mesh_frequency(2400.0) == pytest.approx(1000.0)


def test_double_contact_share_is_contact_ratio_minus_one(paper_pair):
    k = gearsim.mesh_stiffness(paper_pair, points_per_mesh=20_000)
    share = (k.in_contact.sum(axis=0) >= 2).mean()
    # grid resolution 1/20000 of a mesh period
    assert share == pytest.approx(paper_pair.contact_ratio - 1.0, abs=1e-4)


def test_contact_positions_advance_with_base_radius(paper_pair):
    k = gearsim.mesh_stiffness(paper_pair, points_per_mesh=100)
    s = k.contact_position[0]
    # rigid kinematics: ds = r_b1 d(theta)
    assert np.allclose(np.diff(s), paper_pair.pinion.base_radius * np.diff(k.angle), rtol=1e-10)
    assert s[0] == pytest.approx(paper_pair.contact_start)
