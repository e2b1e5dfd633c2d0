"""Bad input for the fault classes: each raises a gearsim.errors class naming the parameter,
its value and the valid range (the kernel owns the ranges, Python the types)."""

import warnings

import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning
from gearsim.stiffness.faults import fault_from_dict, split_faults

PAIR = gearsim.GearPair.paper()


@pytest.mark.parametrize("make, pattern", [
    (lambda: gearsim.Spall(7.5, 1e-3, 1e-2, 1e-5), r"Spall position = 7\.5 .*0\.00366.*<= position < 0\.01330"),
    (lambda: gearsim.Spall(12e-3, 2e-3, 1e-2, 1e-5), r"Spall length = 0\.002 .*<= 0\.00130"),
    (lambda: gearsim.Spall(8e-3, 1e-3, 0.03, 1e-5), r"Spall width = 0\.03 .*<= 0\.02 m"),
    (lambda: gearsim.Spall(8e-3, 1e-3, 1e-2, -1e-5), r"Spall depth = -1e-05 .*> 0"),
    (lambda: gearsim.Spall(8e-3, 0.0, 1e-2, 1e-5), r"Spall length = 0\.0 .*> 0"),
    (lambda: gearsim.Spall(float("nan"), 1e-3, 1e-2, 1e-5), r"Spall position = nan"),
    (lambda: gearsim.ChippedTooth(-1e-3), r"ChippedTooth height = -0\.001 .*> 0"),
    (lambda: gearsim.ChippedTooth(4e-3), r"ChippedTooth height = 0\.004 .*< 0\.00322.*BrokenTooth"),
    (lambda: gearsim.BrokenTooth(25), r"tooth = 25 .*0 <= tooth < 25 \(the pinion's teeth\)"),
    (lambda: gearsim.BrokenTooth(30, gear="wheel"), r"tooth = 30 .*< 30 \(the wheel's teeth\)"),
    (lambda: gearsim.BrokenTooth(-1), r"tooth = -1"),
    (lambda: gearsim.BrokenTooth(gear="gear"), r"gear = 'gear' is not one of 'pinion', 'wheel'"),
])
def test_bad_faults_name_the_parameter_and_the_range(make, pattern):
    with pytest.raises(ParameterError, match=pattern):
        make().check_on(PAIR)


@pytest.mark.parametrize("make", [
    lambda: gearsim.Spall("7e-3", 1e-3, 1e-2, 1e-5),
    lambda: gearsim.ChippedTooth(None),
    lambda: gearsim.BrokenTooth(1.0),
    lambda: gearsim.BrokenTooth(True),
    lambda: gearsim.BrokenTooth(gear=1),
])
def test_wrong_types_are_type_errors(make):
    with pytest.raises(ParameterTypeError):
        make()


def test_a_spall_in_mm_is_warned_about():
    with pytest.warns(ValidityWarning, match=r"Spall depth = 0\.05 m .*quarter of the module"):
        gearsim.Spall(8e-3, 1e-3, 1e-2, 0.05).check_on(PAIR)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.Spall(8e-3, 1e-3, 1e-2, 50e-6).check_on(PAIR)


def test_faults_round_trip_through_dicts():
    for f in (gearsim.Spall(8e-3, 1e-3, 1e-2, 5e-5, tooth=3, gear="wheel"), gearsim.ChippedTooth(5e-4, 2),
              gearsim.BrokenTooth(4)):
        assert fault_from_dict(f.to_dict()) == f
    with pytest.raises(ParameterError, match="fault"):
        fault_from_dict({"fault": "Pit"})


def test_split_faults_takes_one_crack_and_checks_the_rest():
    crack = gearsim.Crack(1e-3)
    assert split_faults([crack, gearsim.BrokenTooth(2)], None, PAIR) == (crack, (gearsim.BrokenTooth(2),))
    assert split_faults(None, crack, PAIR) == (crack, ())
    with pytest.raises(ParameterError, match="2 cracks"):
        split_faults([crack], gearsim.Crack(2e-3, tooth=3), PAIR)
    with pytest.raises(ParameterTypeError, match=r"faults\[1\] must be"):
        split_faults([crack, "spall"], None, PAIR)
    with pytest.raises(ParameterTypeError, match="faults must be a list"):
        split_faults(gearsim.BrokenTooth(1), None, PAIR)
    with pytest.raises(ParameterError, match="tooth = 40"):
        split_faults([gearsim.BrokenTooth(40, gear="wheel")], None, PAIR)
