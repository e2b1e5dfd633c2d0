"""The real-gear inputs of a TOML run configuration (gearsim.config): tooth modifications and
errors per gear, [[fault]] tables, a [speed] profile and a torque fluctuation, each read into
the constructor it names, and refused, naming the key, when a key or a value is bad."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import gearsim
from gearsim.cli import main
from gearsim.config import load_config, read_pair
from gearsim.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PAPER = gearsim.GearPair.paper()


def load(tmp_path: Path, text: str):
    path = tmp_path / "run.toml"
    path.write_text(text)
    return load_config(path)


def test_the_real_gears_example_is_the_api_and_runs_as_it(tmp_path):
    cfg = load_config(EXAMPLES / "real_gears.toml")
    relief = gearsim.ToothModification(tip_relief=3e-6, tip_relief_length=3.7e-3)
    errors = gearsim.ToothErrors.iso1328(6, seed=3)
    pair = gearsim.GearPair(replace(PAPER.pinion, modification=relief, errors=errors),
                            replace(PAPER.wheel, modification=relief, errors=errors))
    system = gearsim.System.paper(pair=pair, motor_torque=20.0, backlash=49e-6, torque_fluctuation=[(2.0, 40.0, 0.0)])
    assert cfg.system == system
    assert cfg.faults == (gearsim.Spall(7.5e-3, 1e-3, 5e-3, 20e-6, tooth=3),)
    assert cfg.speed == gearsim.SpeedProfile.ramp(1200.0, 2400.0, 0.06) and cfg.crack is None
    # the command line runs what the file says, bit for bit
    assert main(["simulate", str(EXAMPLES / "real_gears.toml"), "--out", str(tmp_path / "r.npz")]) == 0
    r = gearsim.load(tmp_path / "r.npz")
    want = gearsim.simulate(system, faults=cfg.faults, speed=cfg.speed, duration=0.05, transient=0.01)
    np.testing.assert_array_equal(r.y_p_acc, want.y_p_acc)
    # and the stiffness command takes the faults
    assert main(["stiffness", str(EXAMPLES / "real_gears.toml"), "--out", str(tmp_path / "k.npz")]) == 0
    k = gearsim.load(tmp_path / "k.npz")
    assert k.mesh_periods == 25 and k.faults == cfg.faults


@pytest.mark.parametrize("text, check", [
    ("[wheel.modification]\nroot_relief = 2e-6\nroot_relief_length = 1e-3\nshape = 'parabolic'\n",
     lambda c: c.system.pair.wheel.modification == gearsim.ToothModification(root_relief=2e-6, root_relief_length=1e-3,
                                                                             shape="parabolic")
     and c.system.pair.pinion.modification is None),
    ("[pinion.errors]\nsingle_pitch = 3e-6\nrunout = [10e-6, 0.3]\nseed = 2\n",
     lambda c: c.system.pair.pinion.errors == gearsim.ToothErrors(single_pitch=3e-6, runout=(10e-6, 0.3), seed=2)),
    ("[pinion.errors]\nprofile_slope = [" + ", ".join(["1e-6"] * 25) + "]\n",
     lambda c: c.system.pair.pinion.errors.profile_slope == (1e-6,) * 25),
    ("[pinion]\nteeth = 25\nmodule = 2e-3\nface_width = 0.02\nbore_radius = 0.01\n[pinion.errors]\niso1328 = 5\n"
     "rounded = false\n", lambda c: c.system.pair.pinion.errors == gearsim.ToothErrors.iso1328(5, rounded=False)),
    ("[[fault]]\nkind = 'broken_tooth'\ntooth = 4\ngear = 'wheel'\n[[fault]]\nkind = 'chipped_tooth'\nheight = 0.5e-3\n",
     lambda c: c.faults == (gearsim.BrokenTooth(4, gear="wheel"), gearsim.ChippedTooth(0.5e-3))),
    ("[speed]\nkind = 'sinusoidal'\nmean_rpm = 2400\namplitude_rpm = 100\nfrequency = 5\n",
     lambda c: c.speed == gearsim.SpeedProfile.sinusoidal(2400.0, 100.0, 5.0)),
    ("[speed]\nkind = 'table'\ntimes = [0, 0.1]\nrpm = [1200, 2400]\n",
     lambda c: c.speed == gearsim.SpeedProfile.table([0.0, 0.1], [1200.0, 2400.0])),
    ("[speed]\nkind = 'constant'\nrpm = 2400\n", lambda c: c.speed == gearsim.SpeedProfile.constant(2400.0)),
    ("[system]\ntorque_fluctuation = [[1.0, 40.0, 0.5], [0.5, 80.0, 0.0]]\ntransmission_error = [[1e-6, 1, 0.0]]\n",
     lambda c: c.system.torque_fluctuation == ((1.0, 40.0, 0.5), (0.5, 80.0, 0.0))
     and c.system.transmission_error == ((1e-6, 1.0, 0.0),)),
    ("[system]\nmotor_torque = 10.0\n", lambda c: c.faults == () and c.speed is None),
])
def test_each_input_reads_into_its_constructor(tmp_path, text, check):
    assert check(load(tmp_path, text))


def test_the_sweep_gears_take_the_modification_and_errors_too():
    pair = read_pair({"pinion": {"modification": {"tip_relief": 3e-6, "tip_relief_length": 3e-3}},
                      "wheel": {"errors": {"iso1328": 7}}})
    assert pair.pinion.teeth == 25 and pair.pinion.modification.tip_relief == 3e-6
    assert pair.wheel.errors == gearsim.ToothErrors.iso1328(7) and pair.pinion.errors is None


SPALL = "[[fault]]\nkind = 'spall'\nposition = 7.5e-3\nlength = 1e-3\nwidth = 5e-3\ndepth = 2e-5\n"
BAD = {
    "modification key": ("[pinion.modification]\ntip_relif = 3e-6\n",
                         "unknown key [pinion.modification] tip_relif; valid keys: tip_relief, tip_relief_length,"),
    "modification type": ("[pinion.modification]\ntip_relief = 'x'\n", "[pinion.modification] tip_relief must be a number"),
    "modification shape": ("[wheel.modification]\ntip_relief = 3e-6\ntip_relief_length = 3e-3\nshape = 'cubic'\n",
                           "[wheel.modification] shape = 'cubic' is not one of 'linear', 'parabolic'"),
    "modification too long": ("[pinion.modification]\ntip_relief = 3e-6\ntip_relief_length = 3.7\n",
                              "tip_relief_length = 3.7 is out of range: at most the path of contact"),
    "modification not a table": ("[pinion]\nmodification = 3\n", "[pinion] modification must be a table (pinion.modification)"),
    "errors key": ("[pinion.errors]\ngrade = 6\n", "unknown key [pinion.errors] grade; valid keys: iso1328, seed,"),
    "errors class": ("[wheel.errors]\niso1328 = 12\n",
                     "[wheel.errors] iso1328 = 12 is out of range: an integer 1 <= iso1328 <= 11"),
    "errors class and amplitude": ("[pinion.errors]\niso1328 = 6\nsingle_pitch = 3e-6\n",
                                   "[pinion.errors] single_pitch = 3e-06 is out of range: 0 when iso1328 = 6 is given"),
    "errors per tooth": ("[pinion.errors]\nsingle_pitch = [1e-6, 2e-6]\n", "single_pitch = 2 values is out of range: one "
                         "value per tooth, 25"),
    "errors runout": ("[pinion.errors]\nrunout = [1e-6, 2e-6, 3]\n", "[pinion.errors] runout must be a tolerance F_r"),
    "errors seed type": ("[pinion.errors]\niso1328 = 6\nseed = 1.5\n", "[pinion.errors] seed must be an integer"),
    "fault kind": ("[[fault]]\nkind = 'pit'\n", "[[fault]] 0 kind = 'pit' is not one of 'spall', 'chipped_tooth', "
                   "'broken_tooth'; a crack goes in [crack]"),
    "fault without kind": ("[[fault]]\ntooth = 2\n", "[[fault]] 0 missing key kind (one of 'spall'"),
    "fault key": (SPALL + "widht = 3e-3\n", "unknown key [[fault]] 0 widht; valid keys: kind, position, length, width, "
                  "depth, tooth, gear"),
    "second fault key": (SPALL + "[[fault]]\nkind = 'broken_tooth'\nheight = 1e-3\n",
                         "unknown key [[fault]] 1 height; valid keys: kind, tooth, gear"),
    "fault size missing": ("[[fault]]\nkind = 'spall'\nposition = 7.5e-3\n",
                           "[[fault]] 0 kind = 'spall' needs position, length, width, depth (m): missing length, width, depth"),
    "fault in mm": ("[[fault]]\nkind = 'chipped_tooth'\nheight = 0.5\n", "[[fault]] 0 height = 0.5 is out of range: 0 < height < "),
    "fault off the flank": (SPALL.replace("7.5e-3", "7.5"), "[[fault]] 0 position = 7.5 is out of range: on the path of contact"),
    "fault tooth": ("[[fault]]\nkind = 'broken_tooth'\ntooth = 40\n", "[[fault]] 0 tooth = 40 is out of range: 0 <= tooth < 25"),
    "fault not an array": ("[fault]\nkind = 'broken_tooth'\n", "fault must be an array of tables ([[fault]] per fault)"),
    "speed kind": ("[speed]\nkind = 'step'\n", "[speed] kind = 'step' is not one of 'constant', 'ramp', 'sinusoidal', 'table'"),
    "speed without kind": ("[speed]\nrpm = 2400\n", "[speed] missing key kind (one of 'constant', 'ramp', 'sinusoidal', 'table')"),
    "speed key of another kind": ("[speed]\nkind = 'constant'\nrpm = 2400\nduration = 1.0\n",
                                  "unknown key [speed] duration; valid keys: kind, rpm"),
    "speed missing key": ("[speed]\nkind = 'ramp'\nstart_rpm = 1200\n",
                          "[speed] kind = 'ramp' needs start_rpm, end_rpm, duration: missing end_rpm, duration"),
    "speed out of range": ("[speed]\nkind = 'ramp'\nstart_rpm = -1\nend_rpm = 2400\nduration = 1.0\n",
                           "[speed] start_rpm = -1.0 is out of range: a finite number > 0 (rev/min)"),
    "speed table entry": ("[speed]\nkind = 'table'\ntimes = [0, 1]\nrpm = [1000, 'x']\n", "[speed] rpm must be a real number"),
    "torque fluctuation pair": ("[system]\ntorque_fluctuation = [[1.0, 2.0]]\n",
                                "[system] torque_fluctuation[0] must be an (amplitude_Nm, frequency_Hz, phase_rad) triple"),
    "torque fluctuation scalar": ("[system]\ntorque_fluctuation = 3\n", "[system] torque_fluctuation must be a sequence of"),
    "torque fluctuation range": ("[system]\ntorque_fluctuation = [[1.0, -2.0, 0.0]]\n",
                                 "[system] torque_fluctuation frequency = -2.0 is out of range: a finite number > 0 (Hz)"),
    "section": ("[speeds]\nkind = 'ramp'\n", "unknown section [speeds]; valid sections: pinion, wheel, system, crack, "
                "simulate, stiffness, fault, speed"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_input_is_one_line_naming_the_key(tmp_path, capsys, case):
    text, expected = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(text + "[simulate]\nduration = 0.01\n")
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert str(info.value).startswith(f"{path}: ") and expected in str(info.value)
    assert main(["simulate", str(path), "--out", str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err and not (tmp_path / "x.npz").exists()
