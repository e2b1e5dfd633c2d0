"""ISO 1328-1:2013 tolerances (docs/manufacturing_errors.md §2): the tolerances of
the paper gears, the published unit-test vector, clause 5.2.3's rounding (half up on the decimal
value), the exact step factor, the scope, and an exact-decimal reference over a grid."""

import itertools
import math

import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError
from reference_tooth_errors import iso_tolerances, metres

MM = 1e-3
U = 2.0**-53  # unit round-off
FIELDS = ("single_pitch", "total_pitch", "profile_slope", "profile_form", "total_profile", "runout")

# ISO 1328-1:2013 formulas (5)-(9) evaluated and rounded by hand (docs/manufacturing_errors.md §2), um: f_pT / F_pT / f_HalphaT / f_falphaT / F_alphaT / F_rT
PAPER = {
    4: ("4.1 12 3.4 4.3 5.5 11", "4.1 13 3.4 4.3 5.5 11"),
    5: ("6 17 4.9 6 8 16", "6 18 4.9 6 8 16"),
    6: ("8.5 25 7 8.5 11 22", "8.5 25 7 8.5 11 23"),
    7: ("12 35 9.5 12 16 31", "12 36 9.5 12 16 32"),
    8: ("17 49 14 17 22 44", "17 50 14 17 22 45"),
    9: ("23 70 19 24 31 63", "23 71 19 24 31 64"),
}


def iso(teeth, grade, module=2 * MM, face_width=20 * MM, **kw):
    return gearsim.iso1328_tolerances(teeth, module, face_width, grade, **kw)


@pytest.mark.parametrize("grade", sorted(PAPER))
@pytest.mark.parametrize("gear, teeth", [(0, 25), (1, 30)])
def test_paper_gears_match_the_spec_table(grade, gear, teeth):
    t = iso(teeth, grade)
    assert t.reference_diameter == pytest.approx(teeth * 2 * MM, rel=U)
    for name, um in zip(FIELDS, PAPER[grade][gear].split()):
        # a rounded tolerance is a count of steps divided once: the double nearest its decimal
        assert getattr(t, name) == float(f"{um}e-6"), (name, getattr(t, name), um)


def test_paper_pinion_unrounded_class_5():
    t = iso(25, 5, rounded=False)
    assert not t.rounded
    for name, um in zip(FIELDS, (5.850, 17.389, 4.850, 6.100, 7.793, 15.650)):
        assert abs(getattr(t, name) * 1e6 - um) <= 5e-4, name  # the spec prints 3 decimals
    assert t.single_pitch == pytest.approx(5.85e-6, rel=4 * U)
    assert t.profile_form == pytest.approx(6.1e-6, rel=4 * U)


def test_published_vector():
    # m_n = 3 mm, z = 40, b = 30 mm, class 6: f_pT 8.94 -> 9.0, F_pT 28.80 -> 29, F_alphaT 12
    exact = gearsim.iso1328_tolerances(40, 3 * MM, 30 * MM, 6, rounded=False)
    assert round(exact.single_pitch * 1e6, 2) == 8.94 and round(exact.total_pitch * 1e6, 2) == 28.80
    t = gearsim.iso1328_tolerances(40, 3 * MM, 30 * MM, 6)
    assert (t.single_pitch, t.total_pitch, t.total_profile) == (9e-6, 29e-6, 12e-6)


def test_half_up_on_the_decimal_value():
    # the paper pinion's class-5 f_HalphaT is 0.4 * 2 + 0.001 * 50 + 4 = 4.85 um exactly; its
    # double lies below 4.85, and Python's round is half-even anyway: both give 4.8
    exact = iso(25, 5, rounded=False).profile_slope * 1e6
    assert exact == pytest.approx(4.85, rel=4 * U)
    assert round(exact * 10) / 10 == 4.8
    assert iso(25, 5).profile_slope == 4.9e-6


def test_the_step_factor_is_exact():
    base = iso(25, 5, rounded=False)
    for grade in (1, 3, 7, 9, 11):  # A - 5 even: a power of two, so the ratio is exact
        t = iso(25, grade, rounded=False)
        for name in FIELDS:
            assert getattr(t, name) == getattr(base, name) * 2.0 ** ((grade - 5) // 2), (grade, name)
    assert math.sqrt(2) ** -4 != 0.25  # why the kernel does not take powers of sqrt(2)
    for grade in (2, 4, 6, 8, 10):  # one rounding of sqrt(2), then the product and the unit change
        t = iso(25, grade, rounded=False)
        for name in FIELDS:
            want = getattr(base, name) * 2.0 ** ((grade - 6) // 2) * math.sqrt(2)
            assert getattr(t, name) == pytest.approx(want, rel=4 * U), (grade, name)


@pytest.mark.parametrize("teeth, module_mm, width_mm", [(25, "2", "20"), (30, "2", "20"), (40, "3", "30"), (5, "1", "4"),
                                                      (17, "0.5", "5"), (101, "4.5", "60"), (1000, "15", "1200"),
                                                      (333, "45", "800"), (60, "70", "1000")])
def test_against_an_exact_decimal_reference(teeth, module_mm, width_mm):
    for grade, rounded in itertools.product(range(1, 12), (True, False)):
        t = gearsim.iso1328_tolerances(teeth, float(module_mm) * MM, float(width_mm) * MM, grade, rounded=rounded)
        ref = iso_tolerances(teeth, module_mm, width_mm, grade, rounded)
        for name, um in ref.items():
            got = getattr(t, name)
            if rounded:
                assert got == metres(um), (grade, name, got, um)
            else:  # about ten roundings in the kernel's double arithmetic
                assert got == pytest.approx(metres(um), rel=16 * U), (grade, name)


def test_helix_tolerances_follow_their_formulas():
    t = iso(25, 5, rounded=False)
    d, b = 50.0, 20.0
    assert t.helix_slope == pytest.approx((0.05 * math.sqrt(d) + 0.35 * math.sqrt(b) + 4) * 1e-6, rel=8 * U)
    assert t.helix_form == pytest.approx((0.07 * math.sqrt(d) + 0.45 * math.sqrt(b) + 4) * 1e-6, rel=8 * U)
    helical = gearsim.iso1328_tolerances(25, 2 * MM, 20 * MM, 6, helix_angle=math.radians(30))
    assert helical.reference_diameter == pytest.approx(50 * MM / math.cos(math.radians(30)), rel=4 * U)


def test_result_round_trips_and_is_frozen():
    t = iso(25, 6)
    assert gearsim.Iso1328Tolerances(**t.to_dict()) == t
    assert t.to_dict()["grade"] == 6
    with pytest.raises(AttributeError):
        t.grade = 7


@pytest.mark.parametrize("kw, match", [
    (dict(grade=0), r"^grade = 0 is out of range: an integer 1 <= grade <= 11 \(the ISO 1328-1:2013 tolerance classes\)$"),
    (dict(grade=12), r"^grade = 12 is out of range: an integer 1 <= grade <= 11"),
    (dict(teeth=4), r"^teeth = 4 is out of range: 5 <= teeth <= 1000 \(the ISO 1328-1:2013 scope\)$"),
    (dict(teeth=1001), r"^teeth = 1001 is out of range"),
    (dict(module=0.4 * MM), r"^module = 0\.0004 is out of range: 0\.0005 <= module <= 0\.07 m \(the ISO 1328-1:2013 scope: 0\.5 to 70 mm\)$"),
    (dict(module=80 * MM), r"^module = 0\.08 is out of range"),
    (dict(module=math.nan), r"^module = nan is out of range"),
    (dict(module=2.0), r"^module = 2\.0 is out of range"),  # mm given as m
    (dict(face_width=3 * MM), r"^face_width = 0\.003 is out of range: 0\.004 <= face_width <= 1\.2 m"),
    (dict(face_width=math.inf), r"^face_width = inf is out of range"),
    (dict(helix_angle=math.radians(50)), r"^helix_angle = 0\.87\d+ is out of range: \|helix_angle\| <= pi/4 rad \(45 deg"),
    (dict(teeth=5, module=0.5 * MM), r"^reference_diameter = 0\.0025 is out of range: 0\.005 <= module teeth / cos\(helix_angle\) <= 15 m"),
    (dict(teeth=1000, module=20 * MM), r"^reference_diameter = 20\.0 is out of range"),
])
def test_out_of_scope_names_the_parameter(kw, match):
    args = dict(teeth=25, module=2 * MM, face_width=20 * MM, grade=6) | kw
    with pytest.raises(ParameterError, match=match):
        gearsim.iso1328_tolerances(**args)


def test_the_scope_bounds_are_in_scope():
    assert gearsim.iso1328_tolerances(5, 1 * MM, 4 * MM, 1).reference_diameter == pytest.approx(5 * MM)
    assert gearsim.iso1328_tolerances(1000, 15 * MM, 1.2, 11).reference_diameter == pytest.approx(15.0)
    assert gearsim.iso1328_tolerances(25, 0.5 * MM, 4 * MM, 6, helix_angle=math.pi / 4).grade == 6


@pytest.mark.parametrize("kw, match", [
    (dict(grade=2.5), r"^grade must be an int, got float 2\.5$"),
    (dict(grade=6.0), r"^grade must be an int, got float 6\.0; pass 6$"),
    (dict(grade="6"), r"^grade must be an int"),
    (dict(teeth=25.0), r"^teeth must be an int"),
    (dict(module="2 mm"), r"^module must be a real number"),
    (dict(rounded="yes"), r"^rounded must be a bool"),
])
def test_bad_types_name_the_parameter(kw, match):
    args = dict(teeth=25, module=2 * MM, face_width=20 * MM, grade=6) | kw
    with pytest.raises(ParameterTypeError, match=match):
        gearsim.iso1328_tolerances(**args)
