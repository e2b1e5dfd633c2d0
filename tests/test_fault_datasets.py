"""gearsim.datasets.fault_kinds, and crack_severity's torque range and output= that it shares."""

import json

import numpy as np
import pytest
import xarray as xr

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

QUICK = dict(pinion_rpm=(2400.0, 3000.0), duration=0.03, features=gearsim.Features(indicators=("rms",)),
             progress=False)
PAIR = gearsim.GearPair.paper()


@pytest.fixture(scope="module")
def dataset():
    return gearsim.datasets.fault_kinds(10, seed=3, **QUICK)


def test_labels_are_balanced_and_the_sizes_lie_in_their_ranges(dataset):
    ds = dataset
    assert ds.sizes["case"] == 10 and ds.signal.shape == (10, 600)
    assert np.bincount(ds.label.values).tolist() == [2] * 5
    kinds = np.array(gearsim.datasets.KINDS)
    assert ds.attrs["kinds"] == list(kinds) and np.array_equal(ds.kind.values, kinds[ds.label.values])
    healthy = ds.kind.values == "healthy"
    assert np.array_equal(ds.faulty.values, ~healthy)
    assert np.all(ds.tooth.values[healthy] == -1)
    teeth = ds.tooth.values[~healthy]
    assert np.all((0 <= teeth) & (teeth < 25)) and len(set(teeth.tolist())) > 3  # a random tooth, not tooth 0
    m, b = 2e-3, 20e-3
    expected = {"crack_depth": (0.25 * m, 1.0 * m), "spall_length": (0.2 * m, 0.75 * m), "spall_width": (0.2 * b, 0.6 * b),
                "spall_depth": (0.005 * m, 0.025 * m), "chip_height": (0.1 * m, 0.5 * m)}
    sizes = json.loads(ds.attrs["fault_sizes"])
    assert sorted(sizes) == sorted(expected)
    for name, r in expected.items():
        assert sizes[name] == pytest.approx(list(r), rel=1e-15), name
    owner = {"crack_depth": "crack", "spall_length": "spall", "spall_width": "spall", "spall_depth": "spall",
             "spall_position": "spall", "chip_height": "chipped_tooth"}
    for name, kind in owner.items():
        mine = ds.kind.values == kind
        values = ds[name].values
        if name in expected:
            lo, hi = expected[name]
            assert np.all((lo <= values[mine]) & (values[mine] <= hi)), name
        # the others carry none: NaN, or 0 for no crack as in a sweep
        assert np.all(values[~mine] == 0.0) if name == "crack_depth" else np.all(np.isnan(values[~mine])), name
    spall = ds.kind.values == "spall"
    start, end = ds.spall_position.values[spall], ds.spall_position.values[spall] + ds.spall_length.values[spall]
    assert np.all((PAIR.contact_start <= start) & (end <= PAIR.contact_end))
    want_fault = np.where(np.isin(ds.kind.values, ["healthy", "crack"]), "none", ds.kind.values)
    assert np.array_equal(ds.fault.values, want_fault)
    assert np.array_equal(ds.cracked.values, ds.kind.values == "crack")
    # healthy records are not ideal: grade 6 errors, a pair of its own in every case
    assert ds.iso_grade.values.tolist() == [6] * 10 and len(set(ds.error_seed.values.tolist())) == 10
    assert ds.attrs["output"] == "measured" and "output" not in ds.coords
    assert "fault_tooth" not in ds.coords and "crack_tooth" not in ds.coords
    for name in ("motor_torque", "pinion_rpm"):
        lo, hi = (10.0, 30.0) if name == "motor_torque" else (2400.0, 3000.0)
        assert np.all((lo <= ds[name].values) & (ds[name].values <= hi)), name


@pytest.mark.parametrize("kind", ["spall", "crack", "healthy"])
def test_a_record_is_its_labelled_case(dataset, kind):
    ds = dataset
    i = int(np.flatnonzero(ds.kind.values == kind)[0])
    errors = gearsim.ToothErrors.iso1328(6, seed=int(ds.error_seed[i]))
    body = {"module": 2e-3, "face_width": 20e-3, "bore_radius": 10e-3}
    pair = gearsim.GearPair(gearsim.Gear(25, errors=errors, **body), gearsim.Gear(30, errors=errors, **body))
    tooth = int(ds.tooth[i])
    faults = {"healthy": lambda: [], "crack": lambda: [gearsim.Crack(float(ds.crack_depth[i]), tooth=tooth)],
              "spall": lambda: [gearsim.Spall(float(ds.spall_position[i]), float(ds.spall_length[i]),
                                              float(ds.spall_width[i]), float(ds.spall_depth[i]), tooth=tooth)]}[kind]()
    r = gearsim.simulate(gearsim.System.paper(pair=pair, backlash=gearsim.GearPair.paper().minimum_backlash / 2, pinion_rpm=float(ds.pinion_rpm[i]),
                                              motor_torque=float(ds.motor_torque[i]),
                                              friction_coefficient=float(ds.friction_coefficient[i])),
                         duration=0.03, output="measured", faults=faults)
    x = gearsim.features.measure(r.y_p_acc, r.fs, transfer_frequency=float(ds.transfer_frequency[i]),
                                 transfer_damping=float(ds.transfer_damping[i]), noise_level=float(ds.noise_level[i]),
                                 noise_seed=int(ds.noise_seed[i]))
    assert np.array_equal(ds.signal.values[i], x)


def test_the_same_seed_gives_the_same_data_set(dataset):
    xr.testing.assert_identical(gearsim.datasets.fault_kinds(10, seed=3, batch_size=3, **QUICK), dataset)
    other = gearsim.datasets.fault_kinds(5, seed=4, keep_signals=False, **QUICK)
    assert not np.array_equal(other.motor_torque.values, dataset.motor_torque.values[:5])


def test_a_subset_of_classes_and_a_larger_pair():
    g = dict(module=3e-3, face_width=30e-3)
    pair = gearsim.GearPair(gearsim.Gear(23, bore_radius=15e-3, **g), gearsim.Gear(61, bore_radius=30e-3, **g))
    base = gearsim.System.paper(pair=pair, motor_torque=60.0)
    ds = gearsim.datasets.fault_kinds(4, seed=0, kinds=("broken_tooth", "healthy"), base_system=base,
                                      keep_signals=False, **QUICK)
    assert ds.attrs["kinds"] == ["broken_tooth", "healthy"] and sorted(ds.label.values.tolist()) == [0, 0, 1, 1]
    assert np.array_equal(ds.kind.values == "broken_tooth", ds.label.values == 0)
    teeth = ds.tooth.values[ds.kind.values == "broken_tooth"]
    assert np.all((0 <= teeth) & (teeth < 23))
    # the sizes scale with the module and the face width; the torque with the base system's
    sizes = json.loads(ds.attrs["fault_sizes"])
    assert sizes["crack_depth"] == pytest.approx([0.75e-3, 3e-3]) and sizes["spall_width"] == pytest.approx([6e-3, 18e-3])
    assert np.all((30.0 <= ds.motor_torque.values) & (ds.motor_torque.values <= 90.0))
    assert np.all(np.isnan(ds.spall_depth.values)) and np.all(ds.crack_depth.values == 0.0)


def test_crack_severity_draws_the_torque_about_the_base_system_s():
    base = gearsim.System.paper(motor_torque=60.0)
    ds = gearsim.datasets.crack_severity(4, seed=1, depths=(0.0, 1e-3), base_system=base, keep_signals=False, **QUICK)
    # 2.5 to 7.5 times the base system's torque (datasets.LOADED_TORQUE_SCALE)
    assert np.all((150.0 <= ds.motor_torque.values) & (ds.motor_torque.values <= 450.0))
    # the paper's 20 N m gives 50-150 N m, draw for draw as that range given; a given range is used as it is
    paper = gearsim.datasets.crack_severity(4, seed=1, depths=(0.0, 1e-3), keep_signals=False, **QUICK)
    given = gearsim.datasets.crack_severity(4, seed=1, depths=(0.0, 1e-3), motor_torque=(50.0, 150.0),
                                            keep_signals=False, **QUICK)
    assert np.array_equal(paper.motor_torque.values, given.motor_torque.values)
    np.testing.assert_allclose(ds.motor_torque.values, paper.motor_torque.values * 3, rtol=1e-14)


def test_crack_severity_output_measured():
    kw = dict(depths=(1e-3,), keep_signals=True, iso_grade=6, **QUICK)
    points = gearsim.datasets.crack_severity(2, seed=2, output="points", **kw)
    measured = gearsim.datasets.crack_severity(2, seed=2, output="measured", **kw)
    assert points.attrs["output"] == "points" and measured.attrs["output"] == "measured"
    assert np.array_equal(points.motor_torque.values, measured.motor_torque.values)
    errors = gearsim.ToothErrors.iso1328(6, seed=int(measured.error_seed[0]))
    body = {"module": 2e-3, "face_width": 20e-3, "bore_radius": 10e-3}
    pair = gearsim.GearPair(gearsim.Gear(25, errors=errors, **body), gearsim.Gear(30, errors=errors, **body))
    r = gearsim.simulate(gearsim.System.paper(pair=pair, backlash=gearsim.GearPair.paper().minimum_backlash / 2, pinion_rpm=float(measured.pinion_rpm[0]),
                                              motor_torque=float(measured.motor_torque[0]),
                                              friction_coefficient=float(measured.friction_coefficient[0])),
                         duration=0.03, output="measured", crack=gearsim.Crack(1e-3))
    x = gearsim.features.measure(r.y_p_acc, r.fs, transfer_frequency=float(measured.transfer_frequency[0]),
                                 transfer_damping=float(measured.transfer_damping[0]),
                                 noise_level=float(measured.noise_level[0]), noise_seed=int(measured.noise_seed[0]))
    assert np.array_equal(measured.signal.values[0], x) and not np.array_equal(points.signal.values[0], x)


@pytest.mark.parametrize("kwargs, error, message", [
    ({"kinds": ()}, ParameterError, r"^kinds = \[\] is out of range: one or more of healthy, crack"),
    ({"kinds": ("healthy", "spall", "healthy")}, ParameterError, r"^kinds = \['healthy', 'spall', 'healthy'\] is out of range"),
    ({"kinds": ("healthy", "pitting")}, ParameterError, r"^kinds = 'pitting' is not one of 'healthy', 'crack'"),
    ({"kinds": 5}, ParameterTypeError, r"^kinds must be a sequence of fault classes"),
    ({"kinds": ("healthy", 1)}, ParameterError, r"^kinds = 1 is not one of"),
    ({"output": "sampled"}, ParameterError, r"^output = 'sampled' is not one of 'points', 'measured'"),
    ({"n_cases": 0}, ParameterError, r"^n_cases = 0 is out of range"),
    ({"seed": -1}, ParameterError, r"^seed = -1 is out of range"),
    ({"motor_torque": (30.0, 10.0)}, ParameterError, r"^motor_torque = \(30.0, 10.0\) is out of range"),
    ({"motor_torque": "high"}, ParameterTypeError, r"^motor_torque must be a number or a \(low, high\) pair"),
    ({"iso_grade": 12}, ParameterError, r"^iso_grade = 12 is out of range"),
    ({"base_system": "paper"}, ParameterTypeError, r"^base_system must be a gearsim.System or None, got str"),
])
def test_bad_input_names_the_parameter(kwargs, error, message):
    with pytest.raises(error, match=message):
        gearsim.datasets.fault_kinds(**{"n_cases": 5, **kwargs})


@pytest.mark.parametrize("kwargs, error, message", [
    ({"output": "sampled"}, ParameterError, r"^output = 'sampled' is not one of 'points', 'measured'"),
    ({"output": None}, ParameterError, r"^output = None is not one of"),
    ({"motor_torque": (-1.0, 10.0)}, ParameterError, r"^motor_torque = \(-1.0, 10.0\) is out of range"),
    ({"base_system": 1}, ParameterTypeError, r"^base_system must be a gearsim.System or None, got int"),
])
def test_crack_severity_bad_new_input(kwargs, error, message):
    with pytest.raises(error, match=message):
        gearsim.datasets.crack_severity(2, **kwargs)


def test_drawn_errors_run_with_the_iso_minimum_backlash():
    # ISO/TR 10064-2: j_bn,min = (2/3)(0.06 mm + 0.0005 a + 0.03 m); a = 55 mm, m = 2 mm
    j = 2.0 / 3.0 * (0.06e-3 + 0.0005 * PAIR.centre_distance + 0.03 * 2e-3)
    assert PAIR.minimum_backlash == pytest.approx(j, rel=1e-15)
    kw = dict(depths=(0.0,), **QUICK)
    drawn = gearsim.datasets.crack_severity(1, seed=0, **kw)
    assert json.loads(drawn.attrs["base_system"])["backlash"] == pytest.approx(j / 2, rel=1e-15)
    own = gearsim.datasets.crack_severity(1, seed=0, base_system=gearsim.System.paper(backlash=30e-6), **kw)
    assert json.loads(own.attrs["base_system"])["backlash"] == 30e-6
    ideal = gearsim.datasets.crack_severity(1, seed=0, iso_grade=None, **kw)   # ideal teeth: no clearance needed
    assert json.loads(ideal.attrs["base_system"])["backlash"] == 0.0
    # the half gap the runs had is also an attribute of its own
    assert [d.attrs["backlash"] for d in (drawn, own, ideal)] == [json.loads(d.attrs["base_system"])["backlash"]
                                                                  for d in (drawn, own, ideal)]
