"""Holes a new user fell into when trying gearsim on their own gears (a 21/47 pair, 2.5 mm)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gearsim
from gearsim.cli import main
from gearsim.errors import ParameterError, ValidityWarning

G = dict(module=2.5e-3, face_width=30e-3)


def _pair(bore=(12e-3, 22e-3)):
    return gearsim.GearPair(gearsim.Gear(21, bore_radius=bore[0], **G), gearsim.Gear(47, bore_radius=bore[1], **G))


def test_a_friction_coefficient_far_above_dry_steel_warns():
    # friction = 5 ran to 1e26 N without a word
    pair = _pair(bore=(6e-3, 10e-3))
    with pytest.warns(ValidityWarning, match=r"friction_coefficient = 5\.0 is above 0\.3"):
        gearsim.System(pair, friction_coefficient=5.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.System(pair, friction_coefficient=0.1)  # lubricated to dry: no warning


def test_a_pressure_angle_in_degrees_gets_the_radians_to_pass():
    with pytest.raises(ParameterError, match=r"pressure_angle = 20\.0 is out of range: .*in degrees\? pass 0\.349066 rad"):
        gearsim.Gear(21, bore_radius=6e-3, pressure_angle=20.0, **G)
    with pytest.raises(ParameterError, match=r"pressure_angle = 0\.9 .*\(45 deg\)$"):
        gearsim.Gear(21, bore_radius=6e-3, pressure_angle=0.9, **G)


def test_a_mesh_stiffness_repr_is_a_summary():
    k = gearsim.mesh_stiffness(_pair(bore=(6e-3, 10e-3)))
    text = repr(k)
    assert len(text) < 300 and text.startswith("MeshStiffness(500 points over 1 mesh periods")
    assert f"mean {k.mean:.4g}" in text


def test_load_does_not_warn_again_about_the_files_gears(tmp_path):
    with pytest.warns(ValidityWarning, match="keeps the fit in range"):
        pair = _pair()  # 12 mm bore: Sainsot's fit is extrapolated
    k = gearsim.mesh_stiffness(pair, points_per_mesh=50)
    path = k.save(tmp_path / "k.npz")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = gearsim.load(path)
    np.testing.assert_array_equal(back.total, k.total)


def test_the_command_line_prints_warnings_as_one_line(tmp_path, capsys):
    config = tmp_path / "slip.toml"
    config.write_text("[pinion]\nteeth = 21\nmodule = 2.5e-3\nface_width = 30e-3\nbore_radius = 6e-3\n"
                      "[wheel]\nteeth = 47\nmodule = 2.5e-3\nface_width = 30e-3\nbore_radius = 10e-3\n"
                      "[system]\nbacklash = 0.05\n[simulate]\nduration = 0.002\n")
    with warnings.catch_warnings():
        warnings.simplefilter("default", ValidityWarning)  # the test suite turns warnings into errors
        assert main(["simulate", str(config), "--out", str(tmp_path / "r.npz")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [line for line in err if line.startswith("gearsim: ValidityWarning: backlash = 0.05 m")], err
    assert len(err) == 1 and math.isfinite(float(err[0].split("backlash = ")[1].split()[0]))
