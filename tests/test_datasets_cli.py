"""gearsim.datasets.crack_severity and the ``gearsim sweep`` command."""

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

import gearsim
from gearsim.cli import main
from gearsim.errors import ParameterError, ParameterTypeError

# the data sets draw ISO errors on the paper system, which has no backlash: the runs' warning
# about it (tested in test_real_gears_inputs.py) is expected here
pytestmark = pytest.mark.filterwarnings("ignore:backlash = 0.0 with pitch deviations:gearsim.errors.ValidityWarning")

# grade 6 and point samples, so the records are rebuilt below with simulate's defaults
SMALL = dict(depths=(0.0, 1e-3, 2e-3), pinion_rpm=(2400.0, 3000.0), duration=0.03, iso_grade=6, output="points",
             features=gearsim.Features(indicators=("rms", "fm4")))


@pytest.fixture(scope="module")
def dataset():
    return gearsim.datasets.crack_severity(7, seed=3, **SMALL)


def test_crack_severity_schema_labels_and_ranges(dataset):
    ds = dataset
    assert ds.sizes["case"] == 7 and ds.signal.shape == (7, 600)
    assert np.bincount(ds.severity.values).tolist() == [3, 2, 2]  # balanced classes
    assert np.array_equal(ds.crack_depth.values, np.array([0.0, 1e-3, 2e-3])[ds.severity.values])
    assert np.array_equal(ds.cracked.values, ds.severity.values > 0)
    for name, (lo, hi) in {"motor_torque": (50, 150), "pinion_rpm": (2400, 3000), "friction_coefficient": (0, 0.08),
                           "noise_level": (0, 0.3), "transfer_frequency": (2500, 6000),
                           "transfer_damping": (0.02, 0.1)}.items():
        values = ds[name].values
        assert np.all((lo <= values) & (values <= hi)) and len(set(values.tolist())) == 7, name
    assert {"rms", "fm4", "solver", "contact_lost", "noise_seed", "iso_grade", "error_seed"} <= set(ds.variables)
    assert ds.attrs["seed"] == 3 and ds.attrs["depths"] == [0.0, 1e-3, 2e-3] and ds.attrs["iso_grade"] == [6, 6]
    # every case its own gear pair: grade 6 as asked, one error seed per case
    assert ds.iso_grade.values.tolist() == [6] * 7 and len(set(ds.error_seed.values.tolist())) == 7
    # a record is the measured signal of its case: its gears' errors, transfer path and seeded noise
    i = 4
    errors = gearsim.ToothErrors.iso1328(6, seed=int(ds.error_seed[i]))
    body = {"module": 2e-3, "face_width": 20e-3, "bore_radius": 10e-3}
    pair = gearsim.GearPair(gearsim.Gear(25, errors=errors, **body), gearsim.Gear(30, errors=errors, **body))
    r = gearsim.simulate(gearsim.System.paper(pair=pair, backlash=gearsim.GearPair.paper().minimum_backlash / 2, pinion_rpm=float(ds.pinion_rpm[i]),
                                              motor_torque=float(ds.motor_torque[i]),
                                              friction_coefficient=float(ds.friction_coefficient[i])),
                         duration=0.03, crack=gearsim.Crack(float(ds.crack_depth[i])) if ds.cracked[i] else None)
    x = gearsim.features.measure(r.y_p_acc, r.fs, transfer_frequency=float(ds.transfer_frequency[i]),
                                 transfer_damping=float(ds.transfer_damping[i]), noise_level=float(ds.noise_level[i]),
                                 noise_seed=int(ds.noise_seed[i]))
    assert np.array_equal(ds.signal.values[i], x)


def test_crack_severity_is_reproducible_from_its_seed(dataset, tmp_path):
    xr.testing.assert_identical(gearsim.datasets.crack_severity(7, seed=3, store=tmp_path / "s", batch_size=2, **SMALL),
                                dataset)
    other = gearsim.datasets.crack_severity(7, seed=4, **SMALL)
    assert not np.array_equal(other.motor_torque.values, dataset.motor_torque.values)
    with pytest.raises(ParameterError, match=r"motor_torque = \(30, 10\) is out of range"):
        gearsim.datasets.crack_severity(2, motor_torque=(30, 10))


CONFIG = """
[system]
motor_torque = 15.0

[grid]
crack_depth = [0.0, 1.0e-3]
friction_coefficient = [0.0, 0.05]
duration = 0.03

[features]
indicators = ["rms", "kurtosis"]
bands = [[0.0, 2000.0]]

[sweep]
batch_size = 3
"""


def test_sweep_command_runs_and_resumes(tmp_path, capsys):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(CONFIG)
    store = tmp_path / "out.zarr"
    assert main(["sweep", str(cfg), "--store", str(store)]) == 0
    out = capsys.readouterr().out
    assert "4 cases in" in out and "(4 new)" in out
    assert main(["sweep", str(cfg), "--store", str(store)]) == 0
    assert "(0 new)" in capsys.readouterr().out
    ds = gearsim.open_sweep(store)
    expected = gearsim.sweep(gearsim.System.paper(motor_torque=15.0),
                             {"crack_depth": [0.0, 1.0e-3], "friction_coefficient": [0.0, 0.05], "duration": 0.03},
                             features=gearsim.Features(indicators=("rms", "kurtosis"), bands=[(0.0, 2000.0)]))
    got = ds.sortby("case_key")
    want = expected.sortby("case_key")
    assert np.array_equal(got.rms.values, want.rms.values)
    assert np.array_equal(got.band_energy.values, want.band_energy.values)


@pytest.mark.parametrize("text, message", [
    ("[grid]\nfrictoin = [0.1]\n", "grid: case 0 (frictoin=0.1): 'frictoin' is not a sweep parameter"),
    ("[system]\nmotor_torqe = 1.0\n[grid]\nduration = 0.03\n", "unknown key [system] motor_torqe; valid keys: "),
    ("[system]\nmotor_torque = -1.0\n[grid]\nduration = 0.03\n", "[system] motor_torque = -1.0 is out of range"),
    ("[grid]\nduration = 0.03\n[sweep]\nbatch = 3\n", "sweep.batch: unknown key"),
    ("[grid]\nduration = 0.03\n[features]\nbandz = []\n", "features.bandz: not a Features field"),
    ("[grid]\nduration = 0.03\n[output]\nx = 1\n", "output: unknown table"),
    ("[system]\nmotor_torque = 1.0\n", "grid: give exactly one of [grid] and [[cases]]"),
    ("[grid\n", "not valid TOML"),
    ("[grid]\nduration = 0.03\n[sweep]\nbatch_size = 0\n", "sweep.batch_size: batch_size = 0 is out of range"),
])
def test_bad_config_is_one_line_naming_the_key_and_exit_2(tmp_path, capsys, text, message):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["sweep", str(cfg), "--store", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"gearsim sweep: {cfg}: ") and message in err, err


def test_sweep_command_through_the_console_script(tmp_path):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text("[grid]\nfrictoin = 0.1\n")
    out = subprocess.run([sys.executable, "-m", "gearsim", "sweep", str(cfg), "--store", str(tmp_path / "s")],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "'frictoin' is not a sweep parameter" in out.stderr


# the paper's load and point samples (the defaults of before), so the teeth separate at grade 6
TINY = {"depths": (0.0, 1e-3), "pinion_rpm": (2400.0, 3000.0), "duration": 0.03, "motor_torque": (10.0, 30.0),
        "output": "points", "features": gearsim.Features(indicators=("rms",)), "progress": False}


def test_iso_grade_none_is_the_data_set_of_ideal_gears():
    real = gearsim.datasets.crack_severity(4, seed=5, iso_grade=6, **TINY)
    ideal = gearsim.datasets.crack_severity(4, seed=5, iso_grade=None, **TINY)
    # the errors are drawn after every other condition: those are the same with or without
    for name in ("severity", "motor_torque", "pinion_rpm", "friction_coefficient", "noise_seed", "transfer_frequency"):
        assert np.array_equal(real[name].values, ideal[name].values), name
    assert "iso_grade" not in ideal.coords and "error_seed" not in ideal.coords and "iso_grade" not in ideal.attrs
    i = 1
    r = gearsim.simulate(gearsim.System.paper(pinion_rpm=float(ideal.pinion_rpm[i]), motor_torque=float(ideal.motor_torque[i]),
                                              friction_coefficient=float(ideal.friction_coefficient[i])),
                         duration=0.03, crack=gearsim.Crack(1e-3) if ideal.cracked[i] else None)
    x = gearsim.features.measure(r.y_p_acc, r.fs, transfer_frequency=float(ideal.transfer_frequency[i]),
                                 transfer_damping=float(ideal.transfer_damping[i]), noise_level=float(ideal.noise_level[i]),
                                 noise_seed=int(ideal.noise_seed[i]))
    assert np.array_equal(ideal.signal.values[i], x)  # ideal teeth, as before manufacturing errors
    assert not np.array_equal(real.signal.values[i], x)
    assert real.contact_lost.values.all() and not ideal.contact_lost.values.any()


def test_iso_grade_range_is_drawn_per_case_reproducibly():
    ds = gearsim.datasets.crack_severity(6, seed=2, iso_grade=(4, 7), keep_signals=False, **TINY)
    grades = ds.iso_grade.values
    assert grades.dtype == np.int64 and np.all((4 <= grades) & (grades <= 7)) and len(set(grades.tolist())) > 1
    assert ds.attrs["iso_grade"] == [4, 7] and len(set(ds.error_seed.values.tolist())) == 6
    again = gearsim.datasets.crack_severity(6, seed=2, iso_grade=(4, 7), keep_signals=False, **TINY)
    xr.testing.assert_identical(ds, again)
    # a base system's relief is kept under the drawn errors
    relief = gearsim.ToothModification(tip_relief=3e-6, tip_relief_length=3e-3)
    body = {"module": 2e-3, "face_width": 20e-3, "bore_radius": 10e-3}
    base = gearsim.System.paper(pair=gearsim.GearPair(gearsim.Gear(25, modification=relief, **body),
                                                      gearsim.Gear(30, modification=relief, **body)))
    relieved = gearsim.datasets.crack_severity(6, seed=2, iso_grade=(4, 7), keep_signals=False, base_system=base, **TINY)
    assert np.array_equal(relieved.error_seed.values, ds.error_seed.values)
    assert not np.array_equal(relieved.rms.values, ds.rms.values)


@pytest.mark.parametrize("value, error, message", [
    (0, ParameterError, r"^iso_grade = 0 is out of range: an integer 1 <= iso_grade <= 11"),
    ((5, 12), ParameterError, r"^iso_grade = 12 is out of range"),
    ((7, 5), ParameterError, r"^iso_grade = \(7, 5\) is out of range: low <= high"),
    ((5, 6, 7), ParameterError, r"^iso_grade = \(5, 6, 7\) is out of range: a \(low, high\) pair"),
    (6.0, ParameterTypeError, r"^iso_grade must be an ISO 1328 class \(int\), a \(low, high\) pair of classes or None"),
    ("6", ParameterTypeError, r"^iso_grade must be an ISO 1328 class"),
    ((5.0, 6), ParameterTypeError, r"^iso_grade must be an int, got float 5.0; pass 5"),
    (True, ParameterTypeError, r"^iso_grade must be an ISO 1328 class"),
])
def test_bad_iso_grades(value, error, message):
    with pytest.raises(error, match=message):
        gearsim.datasets.crack_severity(2, iso_grade=value, **TINY)


def test_a_fixed_condition_and_a_bad_range():
    d = gearsim.datasets.crack_severity(4, motor_torque=20.0, depths=1e-3, duration=0.05)
    assert np.all(d.motor_torque.values == 20.0) and np.all(d.crack_depth.values == 1e-3)
    with pytest.raises(gearsim.errors.ParameterTypeError, match="motor_torque must be a number or a"):
        gearsim.datasets.crack_severity(4, motor_torque="x")


@pytest.mark.parametrize("value, message", [
    ("inf", "[system] pinion_rpm = inf is out of range: a finite number > 0 (rev/min)"),
    ("-1", "[system] pinion_rpm = -1.0 is out of range: a finite number > 0 (rev/min)"),
    ('"x"', "[system] pinion_rpm must be a number, got 'x'"),
    ("3000\npinion_speed = 100.0", "[system] pinion_rpm = 3000.0 and pinion_speed = 100.0 are both given"),
])
def test_one_system_reader_for_simulate_and_sweep(tmp_path, capsys, value, message):
    # `gearsim simulate` and `gearsim sweep` read [system] with the same reader: the same
    # message, naming pinion_rpm as written (not the pinion_speed it is converted to)
    messages = []
    for command, rest in (("simulate", "[simulate]\nduration = 0.01\n"), ("sweep", "[grid]\nduration = 0.01\n")):
        cfg = tmp_path / f"{command}.toml"
        cfg.write_text(f"[system]\npinion_rpm = {value}\n{rest}")
        out = "--out" if command == "simulate" else "--store"
        assert main([command, str(cfg), out, str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"{cfg}: " in err, err
        messages.append(err.split(f"{cfg}: ", 1)[1])
        assert "pinion_speed = inf" not in err and not (tmp_path / "out").exists()
    assert messages[0] == messages[1] and messages[0].startswith(message), messages


def test_a_failing_sweep_does_not_read_its_config_again(tmp_path, capsys, monkeypatch):
    # the "grid"/"cases" in front of a sweep's error comes from the parsed config
    import tomllib

    parsed = []
    loads = tomllib.loads
    monkeypatch.setattr(tomllib, "loads", lambda text: parsed.append(text) or loads(text))
    for text, where in (("[grid]\nfrictoin = [0.1]\n", "grid: "), ("[[cases]]\nfrictoin = 0.1\n", "cases: ")):
        cfg = tmp_path / "bad.toml"
        cfg.write_text(text)
        parsed.clear()
        assert main(["sweep", str(cfg), "--store", str(tmp_path / "s")]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"gearsim sweep: {cfg}: {where}case 0 (frictoin=0.1): 'frictoin'"), err
        assert len(parsed) == 1
