"""Sweep cases with real teeth and varying speed: ``iso_grade``/``error_seed``, tip relief and
speed profiles resolve into the gears and the profile a plain simulate() would take, enter
the case key, round-trip through the store (None included) and are refused when wrong."""

import json
import math

import gearsim
import numpy as np
import pytest
import xarray as xr
from gearsim.errors import ParameterError, ParameterTypeError
from gearsim.sweep.cases import _resolve

# the sweeps draw ISO errors on the paper system, which has no backlash, and break teeth: the
# runs' warnings about them (tested in test_real_gears_inputs.py and test_fault_dynamics.py)
# are expected here
pytestmark = [
    pytest.mark.filterwarnings("ignore:backlash = 0.0 with pitch deviations:gearsim.errors.ValidityWarning"),
    pytest.mark.filterwarnings("ignore:.* leaves the mesh with no tooth pair in contact:gearsim.errors.ValidityWarning"),
]

BASE = gearsim.System.paper()
F = gearsim.Features(indicators=("rms", "kurtosis"))
BODY = {"module": 2e-3, "face_width": 20e-3, "bore_radius": 10e-3}


def case(params, base=BASE):
    return _resolve(base, 0, {"duration": 0.03, **params}, F, False)


def pair_with(**gear):
    return gearsim.GearPair(gearsim.Gear(25, **gear, **BODY), gearsim.Gear(30, **gear, **BODY))


def features_of(system, **kw):
    r = gearsim.simulate(system, duration=0.03, **kw)
    return F.compute(r)


def test_iso_grade_draws_independent_errors_on_both_gears():
    c = case({"iso_grade": 6, "error_seed": 3})
    pair = c.simulate["system"].pair
    errors = gearsim.ToothErrors.iso1328(6, seed=3)
    assert pair.pinion.errors == pair.wheel.errors == errors
    # the wheel draws as gear 1: not the pinion's variates on 30 teeth
    assert np.array_equal(pair.wheel.error_table.single_pitch, errors.table(pair.wheel, 1).single_pitch)
    assert not np.array_equal(pair.wheel.error_table.single_pitch, errors.table(pair.wheel, 0).single_pitch)
    assert c.simulate["system"].mass_source == "paper"  # errors do not change the blanks
    ds = gearsim.sweep(BASE, [{"iso_grade": 6, "error_seed": 3, "duration": 0.03}], features=F, progress=False)
    want = features_of(BASE.replace(pair=pair_with(errors=errors)))
    assert ds.rms.values[0] == want["rms"] and ds.kurtosis.values[0] == want["kurtosis"]
    assert ds.iso_grade.values.tolist() == [6] and ds.error_seed.values.tolist() == [3]
    assert bool(ds.contact_lost[0])  # grade 6 pitch errors exceed the mesh deflection at 20 N m
    # error_seed defaults to 0; another seed is another pair of gears
    assert case({"iso_grade": 6}).simulate["system"].pair.pinion.errors.seed == 0
    assert case({"iso_grade": 6, "error_seed": 4}).key != c.key


def test_iso_grade_none_and_error_seed_against_a_base_with_errors():
    base = BASE.replace(pair=pair_with(errors=gearsim.ToothErrors.iso1328(5, seed=1)))
    ideal = case({"iso_grade": None}, base).simulate["system"]
    assert ideal.pair.pinion.errors is None and ideal.pair.wheel.errors is None
    assert case({"iso_grade": None}, base).key == case({}).key  # ideal teeth: the key of the plain case
    reseeded = case({"error_seed": 9}, base)
    assert reseeded.simulate["system"].pair.wheel.errors == gearsim.ToothErrors.iso1328(5, seed=9)
    # not set by the case: the base gears' values, read on the pinion
    assert (case({}, base).value("iso_grade"), case({}, base).value("error_seed")) == (5, 1)
    assert (case({}).value("iso_grade"), case({}).value("tip_relief")) == (None, 0.0)


def test_tip_relief_on_both_gears_keeps_their_root_relief():
    root = gearsim.ToothModification(root_relief=1e-6, root_relief_length=1e-3)
    base = BASE.replace(pair=pair_with(modification=root))
    c = case({"tip_relief": 4e-6, "tip_relief_length": 3e-3, "relief_shape": "parabolic"}, base)
    want = gearsim.ToothModification(4e-6, 3e-3, 1e-6, 1e-3, "parabolic")
    pair = c.simulate["system"].pair
    assert pair.pinion.modification == pair.wheel.modification == want
    ds = gearsim.sweep(base, [{"tip_relief": 4e-6, "tip_relief_length": 3e-3, "relief_shape": "parabolic",
                               "duration": 0.03}], features=F, progress=False)
    assert ds.rms.values[0] == features_of(BASE.replace(pair=pair_with(modification=want)))["rms"]
    assert ds.relief_shape.values.tolist() == ["parabolic"]


def test_a_ramp_runs_through_the_record_from_start_to_end_rpm():
    c = case({"speed_profile": "ramp", "start_rpm": 2000.0, "end_rpm": 3000.0})
    assert c.simulate["speed"] == gearsim.SpeedProfile.ramp(2000.0, 3000.0, 0.03)
    # the features' orders at the record's mean speed
    assert math.isclose(c.simulate["system"].pinion_rpm, 2500.0, rel_tol=1e-12)
    assert c.value("pinion_rpm") == c.simulate["system"].pinion_rpm
    # with a transient the same line runs back over it: the record still starts at start_rpm
    t = case({"speed_profile": "ramp", "start_rpm": 2000.0, "end_rpm": 3000.0, "transient": 0.015})
    speed = t.simulate["speed"]
    rpm = np.asarray(speed.omega(np.array([0.0, 0.015, 0.045]))) * 30 / np.pi
    np.testing.assert_allclose(rpm, [1500.0, 2000.0, 3000.0], rtol=1e-12)
    ds = gearsim.sweep(BASE, [{"speed_profile": "ramp", "start_rpm": 2000.0, "end_rpm": 3000.0, "duration": 0.03}],
                       features=F, progress=False)
    want = features_of(gearsim.System.paper(pinion_rpm=2500.0), speed=gearsim.SpeedProfile.ramp(2000, 3000, 0.03))
    assert ds.rms.values[0] == want["rms"]
    assert ds.speed_profile.values.tolist() == ["ramp"] and ds.end_rpm.values.tolist() == [3000.0]


def test_a_sinusoidal_speed_swings_about_pinion_rpm_and_enters_the_key():
    c = case({"speed_profile": "sinusoidal", "pinion_rpm": 3000.0, "speed_amplitude_rpm": 100.0,
              "speed_frequency": 40.0})
    assert c.simulate["speed"] == gearsim.SpeedProfile.sinusoidal(3000.0, 100.0, 40.0)
    assert c.key != case({"pinion_rpm": 3000.0}).key
    # a constant profile is the case without one, key and all
    assert case({"speed_profile": "constant"}).key == case({}).key and case({}).simulate["speed"] is None
    assert math.isnan(case({}).value("speed_frequency")) and case({}).value("speed_profile") == "constant"


CASES = [
    {"duration": 0.03},
    {"iso_grade": None, "tip_relief": 3e-6, "tip_relief_length": 3e-3, "duration": 0.03},
    {"iso_grade": 5, "error_seed": 2**63 + 5, "duration": 0.03},
    {"speed_profile": "ramp", "start_rpm": 2400.0, "end_rpm": 2800.0, "duration": 0.03},
    {"speed_profile": "sinusoidal", "speed_amplitude_rpm": 50.0, "speed_frequency": 35.0, "duration": 0.03},
]


def interrupted_after(n):
    def m(func, jobs):
        for i, job in enumerate(jobs):
            if i == n:
                raise KeyboardInterrupt
            yield func(job)
    return m


def test_the_store_records_the_new_parameters_and_resumes(tmp_path):
    store = tmp_path / "s"
    reference = gearsim.sweep(BASE, CASES, features=F, batch_size=2, progress=False)
    assert reference.iso_grade.dtype == float and reference.iso_grade.values[2] == 5
    assert np.isnan(reference.iso_grade.values[[0, 1, 3, 4]]).all()
    # NaN would round the seed: objects, None for the ideal gears
    assert reference.error_seed.values.tolist() == [None, None, 2**63 + 5, None, None]
    assert np.isnan(reference.start_rpm.values[[0, 1, 2, 4]]).all() and reference.start_rpm.values[3] == 2400.0
    assert reference.speed_profile.values.tolist() == ["constant", "constant", "constant", "ramp", "sinusoidal"]
    with pytest.raises(KeyboardInterrupt):
        gearsim.sweep(BASE, CASES, features=F, batch_size=2, store=store, map=interrupted_after(1), progress=False)
    ran = []

    def counting(func, jobs):
        for job in jobs:
            ran.extend(c.index for c in job.cases)
            yield func(job)

    xr.testing.assert_identical(gearsim.sweep(BASE, CASES, features=F, batch_size=2, store=store, map=counting,
                                              progress=False), reference)
    assert len(ran) == 3  # the first batch of two was kept
    # the parameters are stored as given: None as null, the seed above 2**63 exactly
    stored = [c["parameters"] for g in store.glob("batch-*")
              for c in json.loads(json.loads((g / "zarr.json").read_text())["attributes"]["cases"])]
    assert sorted(stored, key=json.dumps) == sorted(CASES, key=json.dumps)
    opened = gearsim.open_sweep(store).sortby("case_key")
    want = reference.sortby("case_key")
    assert opened.error_seed.values.tolist() == want.error_seed.values.tolist()  # an exact int, not a float
    assert np.array_equal(opened.rms.values, want.rms.values)


def test_none_is_nan_among_numbers_in_the_dataset():
    ds = gearsim.sweep(BASE, {"iso_grade": [None, 6], "duration": 0.03}, features=F, progress=False)
    assert ds.iso_grade.dtype == float and np.isnan(ds.iso_grade.values[0]) and ds.iso_grade.values[1] == 6


@pytest.mark.parametrize("params, error, message", [
    ({"iso_grad": 6}, ParameterError, (r"'iso_grad' is not a sweep parameter; valid: .*iso_grade, error_seed, "
                                      r"tip_relief, tip_relief_length, relief_shape, .*speed_profile, start_rpm")),
    ({"iso_grade": 6.0}, ParameterTypeError, r"iso_grade must be an int, got float 6.0; pass 6"),
    ({"iso_grade": "6"}, ParameterTypeError, r"iso_grade must be an int, got str '6'"),
    ({"iso_grade": 12}, ParameterError, r"iso_grade = 12 is out of range: an integer 1 <= iso_grade <= 11"),
    ({"iso_grade": 0}, ParameterError, r"iso_grade = 0 is out of range"),
    ({"iso_grade": 6, "error_seed": -1}, ParameterError, r"error_seed = -1 is out of range: an integer 0 <= error_seed"),
    ({"iso_grade": 6, "error_seed": 1.5}, ParameterTypeError, r"error_seed must be an int, got float 1.5"),
    ({"iso_grade": None, "error_seed": 3}, ParameterError, r"error_seed = 3 does not apply to this case: iso_grade = None"),
    ({"error_seed": 3}, ParameterError, r"error_seed = 3 does not apply to this case: the base system's gears are ideal"),
    ({"tip_relief": "4e-6", "tip_relief_length": 3e-3}, ParameterTypeError, r"tip_relief must be a real number, got str"),
    ({"tip_relief": -1e-6, "tip_relief_length": 3e-3}, ParameterError, (r"tip_relief = -1e-06 is out of range: a finite "
                                                                      r"number >= 0 \(m\)")),
    ({"tip_relief": 4e-6}, ParameterError, r"tip_relief_length = 0.0 is out of range: > 0 \(m\) when the relief"),
    ({"tip_relief": 4e-6, "tip_relief_length": 0.1}, ParameterError, (r"tip_relief_length = 0.1 "
                                                                     r"is out of range: at most the path of contact")),
    ({"tip_relief": 4e-6, "tip_relief_length": 3e-3, "relief_shape": "cubic"}, ParameterError,
     r"relief_shape = 'cubic' is not one of 'linear', 'parabolic'"),
    ({"relief_shape": 2}, ParameterTypeError, r"relief_shape must be a str"),
    ({"speed_profile": "rampp"}, ParameterError, r"speed_profile = 'rampp' is not one of 'constant', 'ramp', 'sinusoidal'"),
    ({"start_rpm": 1000.0}, ParameterError, (r"start_rpm = 1000.0 does not apply to this case: a parameter of "
                                            r"speed_profile = 'ramp', not 'constant'")),
    ({"speed_profile": "ramp", "start_rpm": 1000.0, "end_rpm": 2000.0, "speed_frequency": 3.0}, ParameterError,
     r"speed_frequency = 3.0 does not apply to this case: a parameter of speed_profile = 'sinusoidal', not 'ramp'"),
    ({"speed_profile": "ramp", "start_rpm": 1000.0}, ParameterError,
     r"speed_profile = 'ramp' needs start_rpm and end_rpm: end_rpm not given"),
    ({"speed_profile": "ramp", "start_rpm": 2000.0, "end_rpm": 3000.0, "pinion_rpm": 2400.0}, ParameterError,
     r"pinion_rpm = 2400.0 does not apply to this case: a ramp runs from start_rpm to end_rpm"),
    ({"speed_profile": "ramp", "start_rpm": -1.0, "end_rpm": 3000.0}, ParameterError,
     r"start_rpm = -1.0 is out of range: a finite number > 0 \(rev/min\)"),
    ({"speed_profile": "ramp", "start_rpm": "fast", "end_rpm": 3000.0}, ParameterTypeError,
     r"start_rpm must be a real number, got str"),
    ({"speed_profile": "ramp", "start_rpm": 1000.0, "end_rpm": 3000.0, "transient": 0.05}, ParameterError,
     (r"start_rpm = 1000.0, end_rpm = 3000.0 and transient = 0.05 are out of range: the ramp extended back over the "
     r"transient starts at -2333.33 rev/min")),
    ({"speed_profile": "sinusoidal", "speed_amplitude_rpm": 2400.0, "speed_frequency": 5.0}, ParameterError,
     r"speed_amplitude_rpm = 2400.0 is out of range: 0 <= speed_amplitude_rpm < pinion_rpm = 2400.0"),
    ({"speed_profile": "sinusoidal", "speed_amplitude_rpm": 100.0, "speed_frequency": 0.0}, ParameterError,
     r"speed_frequency = 0.0 is out of range: a finite number > 0 \(Hz\)"),
    ({"speed_profile": "sinusoidal", "speed_amplitude_rpm": 100.0, "speed_frequency": True}, ParameterTypeError,
     r"speed_frequency must be a real number, got bool"),
    ({"motor_torque": None}, ParameterTypeError, r"motor_torque must be a number or a string, got NoneType None"),
])
def test_bad_values_are_named_before_anything_runs(params, error, message, tmp_path):
    with pytest.raises(error, match=r"^case 0( \(.*\))?: " + message):
        gearsim.sweep(BASE, [{"duration": 0.03, **params}], features=F, store=tmp_path / "s", progress=False)
    assert not (tmp_path / "s").exists()


def test_a_toml_sweep_takes_the_new_keys(tmp_path):
    from gearsim.cli import main

    cfg = tmp_path / "real.toml"
    cfg.write_text('[grid]\niso_grade = [5, 6]\nerror_seed = 1\nspeed_profile = "sinusoidal"\n'
                   'speed_amplitude_rpm = 60.0\nspeed_frequency = 20.0\nduration = 0.03\n'
                   '[features]\nindicators = ["rms"]\n')
    assert main(["sweep", str(cfg), "--store", str(tmp_path / "s")]) == 0
    ds = gearsim.open_sweep(tmp_path / "s")
    assert sorted(ds.iso_grade.values.tolist()) == [5, 6] and set(ds.speed_profile.values.tolist()) == {"sinusoidal"}


def test_fault_keys_resolve_into_the_faults_simulate_takes():
    spall = case({"fault": "spall", "spall_position": 7.5e-3, "spall_length": 1e-3, "spall_width": 10e-3,
                  "spall_depth": 50e-6, "fault_tooth": 3})
    assert spall.simulate["faults"] == (gearsim.Spall(7.5e-3, 1e-3, 10e-3, 50e-6, tooth=3),)
    chip = case({"fault": "chipped_tooth", "chip_height": 1e-3, "fault_gear": "wheel", "crack_depth": 1e-3})
    assert chip.simulate["faults"] == (gearsim.ChippedTooth(1e-3, gear="wheel"),) and chip.simulate["crack"] is not None
    broken = case({"fault": "broken_tooth"})
    assert broken.simulate["faults"] == (gearsim.BrokenTooth(),)
    healthy = case({})
    assert healthy.simulate["faults"] == () and case({"fault": "none"}).key == healthy.key
    assert len({spall.key, chip.key, broken.key, healthy.key}) == 4
    assert (spall.value("fault"), healthy.value("fault"), math.isnan(healthy.value("chip_height"))) == ("spall", "none", True)
    # the features of a swept broken tooth are those of a plain simulate() of it
    ds = gearsim.sweep(BASE, [{"fault": "broken_tooth", "duration": 0.03}], features=F, progress=False)
    want = features_of(BASE, faults=[gearsim.BrokenTooth()])
    assert float(ds["kurtosis"][0]) == want["kurtosis"]


@pytest.mark.parametrize("params, error, message", [
    ({"fault": "pit"}, ParameterError, r"fault = 'pit' is not one of 'none', 'spall'"),
    ({"fault": "spall", "spall_position": 7.5e-3}, ParameterError, r"needs spall_length, spall_width, spall_depth"),
    ({"fault": "broken_tooth", "chip_height": 1e-3}, ParameterError, r"chip_height = 0\.001 does not apply"),
    ({"spall_depth": 1e-5}, ParameterError, r"spall_depth = 1e-05 does not apply to this case: fault = 'none'"),
    ({"fault_tooth": 2}, ParameterError, r"fault_tooth = 2 does not apply"),
    ({"fault": "broken_tooth", "fault_tooth": 25}, ParameterError, r"^fault_tooth = 25 is out of range: 0 <= fault_tooth < 25"),
    ({"fault": "chipped_tooth", "chip_height": 5e-3}, ParameterError, r"^chip_height = 0\.005 .*BrokenTooth"),
    ({"fault": "broken_tooth", "fault_gear": "shaft"}, ParameterError, r"fault_gear = 'shaft' is not one of"),
    ({"fault": "chipped_tooth", "chip_height": "1"}, ParameterTypeError, r"^chip_height must be a real number"),
    # a spall in mm, checked on the pair when the case is resolved
    ({"fault": "spall", "spall_position": 7.5, "spall_length": 1e-3, "spall_width": 5e-3, "spall_depth": 2e-5},
     ParameterError, r"^spall_position = 7\.5 is out of range: on the path of contact"),
    ({"fault": "spall", "spall_position": 7.5e-3, "spall_length": 1e-3, "spall_width": 5.0, "spall_depth": 2e-5},
     ParameterError, r"^spall_width = 5\.0 is out of range: 0 < width <= 0\.02 m"),
    ({"crack_depth": 2.0}, ParameterError,
     r"^crack_depth = 2\.0 is out of range: < 5\.16\d*e-3 m \(the crack would run through the tooth: q1max = .* at this angle\)$"),
    ({"crack_depth": 1e-3, "crack_tooth": 40}, ParameterError, r"^crack_tooth = 40 is out of range: 0 <= crack_tooth < 25"),
    ({"crack_depth": 1e-3, "crack_angle": 2.0}, ParameterError, r"^crack_angle = 2\.0 is out of range: 0 < angle < pi/2"),
    ({"crack_depth": 1e-3, "crack_gear": "shaft"}, ParameterError, r"^crack_gear = 'shaft' is not one of 'pinion', 'wheel'"),
])
def test_bad_fault_keys_are_named(params, error, message):
    with pytest.raises(error, match=message):
        case(params)


def test_indicators_of_the_synchronous_average_are_refused_at_varying_speed():
    ramp = {"speed_profile": "ramp", "start_rpm": 1200.0, "end_rpm": 2400.0, "duration": 0.05}
    with pytest.raises(ParameterError, match=r"indicators = \['fm4'\] come from the time-synchronous average"):
        _resolve(BASE, 0, ramp, gearsim.Features(indicators=("rms", "fm4")), False)
    _resolve(BASE, 0, ramp, F, False)  # the record's own statistics are fine
    _resolve(BASE, 0, {"duration": 0.05}, gearsim.Features(indicators=("fm4",)), False)


def test_a_grid_multiplies_each_fault_kind_and_profile_by_its_own_parameters():
    from gearsim.sweep.cases import _cases_of

    cases = _cases_of({"fault": ["none", "chipped_tooth", "broken_tooth"], "chip_height": [0.5e-3, 1e-3],
                       "fault_tooth": [0, 3], "motor_torque": 20.0})
    assert cases == [{"fault": "none", "motor_torque": 20.0},
                     {"fault": "chipped_tooth", "chip_height": 0.5e-3, "fault_tooth": 0, "motor_torque": 20.0},
                     {"fault": "chipped_tooth", "chip_height": 0.5e-3, "fault_tooth": 3, "motor_torque": 20.0},
                     {"fault": "chipped_tooth", "chip_height": 1e-3, "fault_tooth": 0, "motor_torque": 20.0},
                     {"fault": "chipped_tooth", "chip_height": 1e-3, "fault_tooth": 3, "motor_torque": 20.0},
                     {"fault": "broken_tooth", "fault_tooth": 0, "motor_torque": 20.0},
                     {"fault": "broken_tooth", "fault_tooth": 3, "motor_torque": 20.0}]
    speeds = _cases_of({"speed_profile": ["constant", "ramp"], "pinion_rpm": [1200.0, 2400.0],
                        "start_rpm": 1200.0, "end_rpm": [2400.0, 3000.0]})
    assert speeds == [{"speed_profile": "constant", "pinion_rpm": 1200.0},
                      {"speed_profile": "constant", "pinion_rpm": 2400.0},
                      {"speed_profile": "ramp", "start_rpm": 1200.0, "end_rpm": 2400.0},
                      {"speed_profile": "ramp", "start_rpm": 1200.0, "end_rpm": 3000.0}]
    # without a speed_profile axis pinion_rpm is an ordinary axis
    assert len(_cases_of({"pinion_rpm": [1200.0, 2400.0], "chip_height": 1e-3})) == 2


def test_a_grid_axis_that_applies_to_no_case_is_refused():
    with pytest.raises(ParameterError, match=r"chip_height = 0\.001 does not apply to this case: fault = 'spall'"):
        gearsim.sweep(BASE, {"fault": "spall", "chip_height": 1e-3, "spall_position": 7.5e-3, "spall_length": 1e-3,
                             "spall_width": 5e-3, "spall_depth": 2e-5}, features=F, progress=False)
    with pytest.raises(ParameterError, match=r"start_rpm = 1000\.0 does not apply to this case"):
        gearsim.sweep(BASE, {"start_rpm": 1000.0, "motor_torque": [10.0, 20.0]}, features=F, progress=False)


def test_a_mixed_fault_grid_runs_and_leaves_the_healthy_cases_tooth_empty():
    ds = gearsim.sweep(BASE, {"fault": ["none", "broken_tooth"], "fault_tooth": 2, "duration": 0.03},
                       features=F, progress=False)
    assert ds.fault.values.tolist() == ["none", "broken_tooth"]
    assert math.isnan(ds.fault_tooth.values[0]) and ds.fault_tooth.values[1] == 2
    assert ds.faulty.values.tolist() == [False, True] and ds.cracked.values.tolist() == [False, False]
    assert float(ds["kurtosis"][1]) == features_of(BASE, faults=[gearsim.BrokenTooth(tooth=2)])["kurtosis"]
    assert float(ds["kurtosis"][0]) == features_of(BASE)["kurtosis"]


def test_a_warning_of_the_cases_comes_once_naming_them():
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gearsim.sweep(BASE, {"fault": ["none", "broken_tooth"], "fault_tooth": [1, 4], "duration": 0.03},
                      features=F, progress=False)
    notes = [str(w.message) for w in caught if "leaves the mesh with no tooth pair" in str(w.message)]
    # one note per tooth (its text names the tooth), each naming its case of the three
    assert len(notes) == 2 and notes[0].startswith("pinion tooth 1 (BrokenTooth)"), notes
    assert notes[0].endswith("[case 1 of the sweep]") and notes[1].endswith("[case 2 of the sweep]"), notes
