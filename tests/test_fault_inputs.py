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


def test_a_spall_in_mm_is_warned_about_and_one_deeper_than_the_module_refused():
    # above a quarter of the 2 mm module: possible, but likely um given as mm
    with pytest.warns(ValidityWarning, match=r"Spall depth = 0\.001 m .*quarter of the module"):
        gearsim.Spall(8e-3, 1e-3, 1e-2, 1e-3).check_on(PAIR)
    # deeper than the module: no pit, a unit slip (30 mm given as m)
    for depth in (0.05, 30.0, 2.0001e-3):
        with pytest.raises(ParameterError, match=rf"^Spall depth = {depth} is out of range: 0 < depth <= 0\.002 m "
                                                 r"\(the module"):
            gearsim.Spall(8e-3, 1e-3, 1e-2, depth).check_on(PAIR)
    with pytest.warns(ValidityWarning, match="quarter of the module"):
        gearsim.Spall(8e-3, 1e-3, 1e-2, 2e-3).check_on(PAIR)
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


# ---- the functions that take faults ---------------------------------------------------------

def _mesh(faults, **kw):
    return gearsim.mesh_stiffness(PAIR, faults=faults, points_per_mesh=kw.pop("points_per_mesh", 20), **kw)


def _lste(faults, **kw):
    return gearsim.static_transmission_error(PAIR, 20.0, faults=faults, points_per_mesh=kw.pop("points_per_mesh", 20), **kw)


def _harris(faults, **kw):
    return gearsim.harris_map(PAIR, [20.0], [None], faults=faults, points_per_mesh=20, **kw)


@pytest.mark.parametrize("run", [_mesh, _lste, _harris])
@pytest.mark.parametrize("faults, error, pattern", [
    # a spall off the flank, past the end of the path of contact, wider than the face
    ([gearsim.Spall(20e-3, 1e-3, 1e-2, 1e-5)], ParameterError, r"^Spall position = 0\.02 is out of range: on the path"),
    ([gearsim.Spall(1e-3, 1e-3, 1e-2, 1e-5, gear="wheel")], ParameterError, r"^Spall position = 0\.001 is out"),
    ([gearsim.Spall(13e-3, 1e-3, 1e-2, 1e-5)], ParameterError, r"^Spall length = 0\.001 is out of range: 0 < length <= 0\.000"),
    ([gearsim.Spall(8e-3, 1e-3, 0.021, 1e-5)], ParameterError, r"^Spall width = 0\.021 .*<= 0\.02 m"),
    # teeth the gears do not have
    ([gearsim.BrokenTooth(25)], ParameterError, r"^tooth = 25 is out of range: .*< 25 \(the pinion's teeth\)"),
    ([gearsim.ChippedTooth(5e-4, tooth=30, gear="wheel")], ParameterError, r"^tooth = 30 .*< 30 \(the wheel's teeth\)"),
    ([gearsim.Crack(1e-3, tooth=26)], ParameterError, r"tooth = 26"),
    # a chip below the start of the active profile
    ([gearsim.ChippedTooth(3.3e-3)], ParameterError, r"^ChippedTooth height = 0\.0033 .*< 0\.00322.*BrokenTooth"),
    ([gearsim.ChippedTooth(3.5e-3, gear="wheel")], ParameterError, r"^ChippedTooth height = 0\.0035 .*BrokenTooth"),
    # wrong types
    ("spall", ParameterTypeError, r"^faults must be a list or tuple of gearsim faults .*got str"),
    (gearsim.BrokenTooth(1), ParameterTypeError, r"^faults must be a list or tuple .*got BrokenTooth"),
    ({"fault": "BrokenTooth"}, ParameterTypeError, r"^faults must be a list or tuple .*got dict"),
    ([gearsim.BrokenTooth(1), 3], ParameterTypeError, r"^faults\[1\] must be a gearsim\.Crack, Spall, .*got int"),
    ([gearsim.BrokenTooth(1).to_dict()], ParameterTypeError, r"^faults\[0\] must be .*got dict"),
    ([gearsim.Crack(1e-3), gearsim.Crack(1e-3, tooth=4)], ParameterError, r"^faults hold 2 cracks"),
    # a pit deeper than the module
    ([gearsim.Spall(8e-3, 1e-3, 1e-2, 30.0)], ParameterError, r"^Spall depth = 30\.0 is out of range: 0 < depth <= 0\.002"),
    # the same fault twice, or contradicting faults on one tooth
    ([gearsim.BrokenTooth(5), gearsim.BrokenTooth(5)], ParameterError,
     r"^faults hold 2 BrokenTooth on pinion tooth 5: a tooth breaks once$"),
    ([gearsim.ChippedTooth(5e-4, 3), gearsim.ChippedTooth(1e-3, 3)], ParameterError,
     r"^faults hold 2 ChippedTooth on pinion tooth 3: a tooth has one tip"),
    ([gearsim.Spall(8e-3, 1e-3, 1e-2, 1e-5, tooth=2)] * 2, ParameterError, r"^faults hold the same Spall twice on pinion tooth 2"),
    ([gearsim.BrokenTooth(5), gearsim.Spall(8e-3, 1e-3, 1e-2, 1e-5, tooth=5)], ParameterError,
     r"^faults hold a Spall on pinion tooth 5, which is broken \(BrokenTooth\): a broken tooth has no flank left"),
    ([gearsim.ChippedTooth(5e-4, 7, gear="wheel"), gearsim.BrokenTooth(7, gear="wheel")], ParameterError,
     r"^faults hold a ChippedTooth on wheel tooth 7, which is broken"),
    ([gearsim.Crack(1e-3, tooth=5), gearsim.BrokenTooth(5)], ParameterError,
     r"^faults hold a BrokenTooth on pinion tooth 5, the cracked tooth: a broken tooth has no root left to crack"),
    # a pit on the part a chip took: a 1 mm chip ends the pinion's flank at 11.1405 mm
    ([gearsim.ChippedTooth(1e-3, 2), gearsim.Spall(10.5e-3, 1.5e-3, 1e-2, 1e-5, tooth=2)], ParameterError,
     r"^Spall length = 0\.0015 is out of range: 0 < length <= 0\.000640517 m on pinion tooth 2: its ChippedTooth ends the "
     r"flank at 0\.0111405 m from N1; the chipped part has no flank to pit"),
    ([gearsim.Spall(11.5e-3, 1e-3, 1e-2, 1e-5, tooth=2), gearsim.ChippedTooth(1e-3, 2)], ParameterError,
     r"^Spall position = 0\.0115 is out of range: position < 0\.0111405 m on pinion tooth 2"),
    # no pair in contact for more than a base pitch: (3 - eps) p_b for two adjacent broken teeth
    ([gearsim.BrokenTooth(3), gearsim.BrokenTooth(4)], ParameterError,
     r"^faults leave the mesh with no tooth pair in contact over 1\.37 base pitches \(.*contact ratio 1\.633\) at "
     r"pinion tooth 3 \(BrokenTooth\), pinion tooth 4 \(BrokenTooth\): .*at most one base pitch"),
    ([gearsim.BrokenTooth(0), gearsim.BrokenTooth(1, gear="wheel")], ParameterError,
     r"^faults leave the mesh with no tooth pair in contact over 1\.37 base pitches"),
    ([gearsim.ChippedTooth(2e-3, 8), gearsim.BrokenTooth(9)], ParameterError,
     r"over 1\.17 base pitches .* at pinion tooth 8 \(ChippedTooth\), pinion tooth 9 \(BrokenTooth\)"),
    ([gearsim.BrokenTooth(i) for i in range(25)], ParameterError,
     r"^faults leave no tooth pair that can carry: every pair of the mesh holds a broken tooth"),
])
def test_bad_faults_are_refused_by_every_function(run, faults, error, pattern):
    with pytest.raises(error, match=pattern):
        run(faults)


@pytest.mark.parametrize("run", [_mesh, _lste])
def test_a_crack_in_faults_and_as_crack_is_two_cracks(run):
    with pytest.raises(ParameterError, match="2 cracks"):
        run([gearsim.Crack(1e-3)], crack=gearsim.Crack(1e-3, tooth=2))
    with pytest.raises(ParameterTypeError, match="crack must be a gearsim.Crack"):
        run([], crack=gearsim.BrokenTooth(2))


@pytest.mark.parametrize("run", [_mesh, _lste])
def test_the_faults_period_bounds_the_grid(run):
    # faults on both gears: the hunting period, 150 mesh periods, and 10 million points at most
    both = [gearsim.BrokenTooth(0), gearsim.BrokenTooth(0, gear="wheel")]
    with pytest.raises(ParameterError, match=r"^points_per_mesh = 100000 is out of range: at most 66666 over 150 mesh"):
        run(both, points_per_mesh=100_000)


def test_a_faulty_record_with_nothing_touching_warns_and_a_deep_spall_warns():
    with pytest.warns(ValidityWarning, match=r"undefined at 7 of 500 positions"):
        _lste([gearsim.BrokenTooth(3)])
    with pytest.warns(ValidityWarning, match=r"Spall depth = 0\.001 m"):
        _mesh([gearsim.Spall(8e-3, 1e-3, 1e-2, 1e-3)])


@pytest.mark.parametrize("faults", [
    # pits that overlap without being the same combine (docs/faults.md §7)
    [gearsim.Spall(8e-3, 1e-3, 1e-2, 1e-5, tooth=2), gearsim.Spall(8.5e-3, 1e-3, 5e-3, 2e-5, tooth=2)],
    # a pit on the flank a chip left, and on the mate of a broken tooth
    [gearsim.ChippedTooth(1e-3, 2), gearsim.Spall(9e-3, 2e-3, 1e-2, 1e-5, tooth=2)],
    [gearsim.BrokenTooth(4), gearsim.Spall(8e-3, 1e-3, 1e-2, 1e-5, tooth=4, gear="wheel")],
    # broken teeth that are not adjacent, or never in adjacent pairs (gcd(25, 30) = 5)
    [gearsim.BrokenTooth(3), gearsim.BrokenTooth(5)],
    [gearsim.BrokenTooth(0), gearsim.BrokenTooth(0, gear="wheel")],
    # a shallow chip before a broken tooth: the chipped pair still meets the next but one
    [gearsim.ChippedTooth(1e-3, 8), gearsim.BrokenTooth(9)],
])
def test_fault_sets_the_model_represents_pass(faults):
    for run in (_mesh, _lste):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)  # the LSTE's undefined positions
            run(faults)
