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


def test_replace_takes_pinion_rpm_like_paper():
    s = gearsim.System.paper()
    faster = s.replace(pinion_rpm=3000)
    assert faster == gearsim.System.paper(pinion_rpm=3000)
    assert faster.pinion_rpm == pytest.approx(3000.0, rel=1e-15) and faster.mesh_frequency == pytest.approx(1250.0)
    assert s.replace(pinion_rpm=3000, motor_torque=10.0).motor_torque == 10.0
    with pytest.raises(ParameterError, match=r"pinion_rpm = 3000 and pinion_speed = 100.0 are both given"):
        s.replace(pinion_rpm=3000, pinion_speed=100.0)
    with pytest.raises(ParameterError, match=r"^pinion_rpm = -5.0 is out of range: a finite number > 0 \(rev/min\)"):
        s.replace(pinion_rpm=-5.0)
    assert s.replace() == s


def test_a_static_transmission_error_torque_in_n_mm_warns(paper_pair):
    # 20 N m written as 20000 (N mm) ran silently; the dynamics' motor_torque already warned
    with pytest.warns(ValidityWarning, match=r"^torque = 20000.0 N m loads the teeth with 4.26e\+07 N/m of face width, "
                                             r"above 1e\+07 N/m .*is it in N mm\? pass 20$") as w:
        gearsim.static_transmission_error(paper_pair, 20000.0, points_per_mesh=20)
    assert len(w) == 1 and w[0].filename == __file__
    with pytest.warns(ValidityWarning, match=r"^max\(torques\) = 20000.0 N m loads the teeth"):
        gearsim.harris_map(paper_pair, [10000.0, 20000.0], [None], points_per_mesh=20)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.static_transmission_error(paper_pair, 20.0, points_per_mesh=20)
        gearsim.harris_map(paper_pair, [0.0, 20.0, 400.0], [None], points_per_mesh=20)


@pytest.mark.parametrize("torques, modifications, name", [
    ([], [None], r"torques = \[\] is out of range: at least one torque \(N m\)"),
    (np.array([]), [None], r"torques = \[\] is out of range"),
    ([20.0], [], r"modifications = \[\] is out of range: at least one modification \(None for unmodified teeth\)"),
    ([], [], r"torques = \[\] is out of range"),
])
def test_an_empty_harris_map_is_refused_by_name(paper_pair, torques, modifications, name):
    # an empty map came back as arrays of shape (n, 0) without a word
    with pytest.raises(ParameterError, match=f"^{name}"):
        gearsim.harris_map(paper_pair, torques, modifications, points_per_mesh=20)


@pytest.mark.parametrize("lengths, name, value", [
    ((1.2, 0.0), "tip_relief_length", r"0\.0115\d*"),
    ((0.0, 1.2), "root_relief_length", r"0\.0115\d*"),
    ((0.7, 0.4), r"tip_relief_length \+ root_relief_length", r"0\.0067\d* \+ 0\.0038\d* = 0\.0106\d*"),
])
def test_a_relief_too_long_for_the_pair_names_the_length_and_the_path(paper_pair, lengths, name, value):
    path = paper_pair.contact_end - paper_pair.contact_start  # 9.64 mm
    tip, root = (x * path for x in lengths)
    m = gearsim.ToothModification(tip_relief=1e-6 if tip else 0.0, tip_relief_length=tip,
                                  root_relief=1e-6 if root else 0.0, root_relief_length=root)
    pinion = gearsim.Gear(25, modification=m, module=2e-3, face_width=0.02, bore_radius=0.01)
    with pytest.raises(ParameterError, match=rf"^{name} = {value} is out of range: at most the path of contact "
                                             rf"g_alpha = {path!r} m of this pair \(pinion: relief lengths"):
        gearsim.GearPair(pinion, paper_pair.wheel)
    with pytest.raises(ParameterError, match=rf"^{name} = {value} is out of range"):
        gearsim.harris_map(paper_pair, [20.0], [m], points_per_mesh=20)


def test_the_mesh_force_is_tensile_just_before_the_teeth_separate():
    # the docstring said "normal mesh force" only; the spring-dashpot contact pulls while the
    # flanks open: every run of negative samples ends where the teeth separate (force 0)
    s = gearsim.System.paper(transmission_error=((2e-6, 12, 0.0),))  # separates at 2400 rpm
    r = gearsim.simulate(s, duration=0.001, backlash=20e-6, fs=2e6)
    assert r.contact_lost and not r.back_contact
    negative = np.flatnonzero(r.mesh_force < 0)
    assert negative.size > 0
    ends = negative[np.r_[np.diff(negative) > 1, True]]
    assert np.all(r.mesh_force[ends + 1] == 0.0) and np.all(r.mesh_stiffness[ends + 1] == 0.0)
    doc = " ".join(gearsim.Response.mesh_force.__doc__.split())
    assert "tensile (negative) just before the teeth separate" in doc and "damping part" in doc
