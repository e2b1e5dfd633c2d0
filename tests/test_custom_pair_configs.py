"""Configs with their own gears: `gearsim simulate/stiffness` and `gearsim sweep` read
``[pinion]``/``[wheel]`` with one reader (gearsim.config.read_pair) and ``density`` in
``[system]``; the masses and inertias are derived from those gears."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import gearsim
from gearsim.cli import main
from gearsim.config import load_config
from gearsim.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CUSTOM = EXAMPLES / "custom_pair.toml"
GEARS = """
[pinion]
teeth = 20
module = 3e-3
face_width = 0.025
bore_radius = 0.01

[wheel]
teeth = 40
module = 3e-3
face_width = 0.025
bore_radius = 0.02
"""


def disc(teeth: int, bore: float, rho: float = 7850.0) -> tuple[float, float]:
    r = 3e-3 * teeth / 2
    m = rho * math.pi * (r**2 - bore**2) * 0.025
    return m, m * (r**2 + bore**2) / 2


def test_the_custom_pair_example_has_its_own_gears_and_masses():
    cfg = load_config(CUSTOM)
    s = cfg.system
    assert (s.pair.pinion.teeth, s.pair.wheel.teeth) == (20, 40)
    assert (s.pair.pinion.module, s.pair.pinion.face_width) == (3e-3, 0.025)
    assert s.density == 7850.0 and s.mass_source == "derived"
    (mp, jp), (mg, jg) = disc(20, 0.01), disc(40, 0.02)
    assert s.pinion_mass == pytest.approx(mp, rel=1e-12) and s.wheel_mass == pytest.approx(mg, rel=1e-12)
    assert s.pinion_inertia == pytest.approx(jp, rel=1e-12) and s.wheel_inertia == pytest.approx(jg, rel=1e-12)
    assert s.mesh_frequency == pytest.approx(800.0)


def test_the_custom_pair_example_runs_from_the_command_line(tmp_path):
    assert main(["simulate", str(CUSTOM), "--out", str(tmp_path / "run.npz")]) == 0
    r = gearsim.load(tmp_path / "run.npz")
    assert r.system == load_config(CUSTOM).system and r.system.mass_source == "derived"
    assert len(r.t) == 2000 and r.t[0] == pytest.approx(0.1)
    assert main(["stiffness", str(CUSTOM), "--out", str(tmp_path / "k.npz")]) == 0
    with np.load(tmp_path / "k.npz") as k:
        np.testing.assert_array_equal(k["total"], gearsim.mesh_stiffness(load_config(CUSTOM).system.pair).total)


def test_density_and_explicit_masses_in_system(tmp_path):
    p = tmp_path / "run.toml"
    p.write_text(GEARS + "[system]\ndensity = 2700\npinion_mass = 0.2\n")
    s = load_config(p).system
    assert s.density == 2700.0 and s.pinion_mass == 0.2
    assert s.wheel_mass == pytest.approx(disc(40, 0.02, 2700.0)[0], rel=1e-12)
    assert s.mass_sources == {"pinion_mass": "given", "wheel_mass": "derived", "pinion_inertia": "derived",
                              "wheel_inertia": "derived"}
    p.write_text("[system]\nmotor_torque = 10.0\n")  # no gears: the paper's, with its masses
    assert load_config(p).system.mass_source == "paper"


@pytest.mark.parametrize("text, expected", [
    (GEARS + "[system]\ndensity = -1.0\n", "[system] density = -1.0 is out of range: a finite number > 0 (kg/m^3)"),
    (GEARS + '[system]\ndensity = "steel"\n', "[system] density must be a number, got 'steel'"),
    (GEARS + "[system]\nmass_source = 'given'\n", "unknown key [system] mass_source"),
    ("[pinion]\nteth = 20\n", "unknown key [pinion] teth; valid keys: teeth, module"),
    (GEARS.replace("bore_radius = 0.02", "bore = 0.02"), "unknown key [wheel] bore"),
])
@pytest.mark.parametrize("command", ["simulate", "stiffness"])
def test_bad_gears_or_density_one_line_exit_2(tmp_path, capsys, text, expected, command):
    path = tmp_path / "bad.toml"
    path.write_text(text + "[simulate]\nduration = 0.01\n")
    assert main([command, str(path), "--out", str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"gearsim: error: {path}: ") and expected in err, err
    assert not (tmp_path / "x.npz").exists()


def test_implausible_density_in_a_config_warns(tmp_path):
    p = tmp_path / "run.toml"
    p.write_text(GEARS + "[system]\ndensity = 7.85\n")
    with pytest.warns(gearsim.errors.ValidityWarning, match="a density in g/cm"):
        assert load_config(p).system.density == 7.85


SWEEP = GEARS + """
[system]
motor_torque = 40.0
density = 7850.0

[grid]
friction_coefficient = [0.0, 0.05]
duration = 0.05

[features]
indicators = ["rms"]
"""


def test_a_sweep_over_a_custom_pair_runs_with_derived_masses(tmp_path, capsys):
    from gearsim.cli.sweep import load_config as load_sweep

    cfg = tmp_path / "sweep.toml"
    cfg.write_text(SWEEP)
    kwargs = load_sweep(cfg)
    base = kwargs["base_system"]
    assert base.pair.wheel.teeth == 40 and base.mass_source == "derived" and base.motor_torque == 40.0
    assert base.wheel_mass == pytest.approx(disc(40, 0.02)[0], rel=1e-12)
    store = tmp_path / "out.zarr"
    assert main(["sweep", str(cfg), "--store", str(store)]) == 0
    assert "2 cases in" in capsys.readouterr().out
    ds = gearsim.open_sweep(store)
    direct = gearsim.sweep(base, {"friction_coefficient": [0.0, 0.05], "duration": 0.05},
                           features=gearsim.Features(indicators=("rms",)))
    np.testing.assert_array_equal(ds.sortby("case_key").rms.values, direct.sortby("case_key").rms.values)
    stored = json.loads(direct.attrs["base_system"])
    assert stored["pair"]["pinion"]["teeth"] == 20 and stored["mass_sources"]["wheel_mass"] == "derived"
    # the same cases with the paper's masses would give other numbers: the masses reached the kernel
    paper_masses = gearsim.sweep(base.replace(pinion_mass=0.3083, wheel_mass=0.4439, pinion_inertia=0.963e-4,
                                              wheel_inertia=1.998e-4),
                                 {"friction_coefficient": [0.0, 0.05], "duration": 0.05},
                                 features=gearsim.Features(indicators=("rms",)))
    assert not np.allclose(paper_masses.rms.values, direct.rms.values, rtol=1e-3)


def test_a_sweep_can_vary_the_density(tmp_path):
    from gearsim.cli.sweep import load_config as load_sweep

    cfg = tmp_path / "sweep.toml"
    cfg.write_text(GEARS + '[grid]\ndensity = [7850.0, 2700.0]\nduration = 0.05\n[features]\nindicators = ["rms"]\n')
    ds = gearsim.sweep(**load_sweep(cfg))
    assert sorted(ds.density.values.tolist()) == [2700.0, 7850.0]
    assert ds.rms.values[0] != ds.rms.values[1]


@pytest.mark.parametrize("text, message", [
    ("[pinion]\nteth = 20\n[grid]\nduration = 0.05\n", "unknown key [pinion] teth; valid keys: teeth, module"),
    ("[wheel]\nteeth = 40\n[grid]\nduration = 0.05\n", "[wheel] missing key module"),
    ('[pinion]\nteeth = "20"\n[grid]\nduration = 0.05\n', "[pinion] teeth must be an integer, got '20'"),
    ("pinion = 3\n[grid]\nduration = 0.05\n", "pinion must be a table ([pinion])"),
    (GEARS.replace("module = 3e-3\nface_width = 0.025\nbore_radius = 0.02", "module = 2e-3\nface_width = 0.025\n"
                   "bore_radius = 0.015") + "[grid]\nduration = 0.05\n", "[pinion/wheel] wheel.module = 0.002"),
    (GEARS + "[system]\ndensity = 0.0\n[grid]\nduration = 0.05\n", "[system] density = 0.0 is out of range"),
    (GEARS + "[system]\npair = 1\n[grid]\nduration = 0.05\n", "[system] pair: give the gears as [pinion] and [wheel]"),
])
def test_bad_sweep_gears_one_line_naming_file_and_key_exit_2(tmp_path, capsys, text, message):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["sweep", str(cfg), "--store", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"gearsim sweep: {cfg}: ") and message in err, err
    assert not (tmp_path / "s").exists()


def test_one_gear_reader():
    from gearsim.config import read_pair

    with pytest.raises(ConfigError, match=r"^unknown key \[pinion\] teth"):
        read_pair({"pinion": {"teth": 20}})
    assert read_pair({}) == gearsim.GearPair.paper()
    import inspect

    from gearsim.cli import sweep as sweep_cli

    assert "read_pair" in inspect.getsource(sweep_cli.load_config)
