"""Masses and inertias follow the gears (docs/dynamics.md §11): derived for a pair other than
the paper's, the paper's values for its pair, explicit values win; ``density`` is checked;
``System.paper`` takes any field, ``pinion_speed`` included."""

from __future__ import annotations

import dataclasses
import math
import re
import warnings

import numpy as np
import pytest

import gearsim
from gearsim.dynamics.masses import PAPER_MASSES
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

STEEL = 7850.0
_G = dict(module=3e-3, face_width=25e-3)
# The new user's pair of issue 10: 20/40 teeth, 3 mm module, 25 mm face width.
CUSTOM = gearsim.GearPair(gearsim.Gear(20, bore_radius=10e-3, **_G), gearsim.Gear(40, bore_radius=20e-3, **_G))


def closed_form(teeth: int, bore: float, rho: float = STEEL) -> tuple[float, float]:
    """Disc of the pitch radius m Z / 2 with the bore, written out independently of the code."""
    r = 3e-3 * teeth / 2
    mass = rho * math.pi * (r**2 - bore**2) * 25e-3
    return mass, mass * (r**2 + bore**2) / 2


def test_a_custom_pair_gets_the_masses_of_its_gears():
    (mp, jp), (mg, jg) = closed_form(20, 10e-3), closed_form(40, 20e-3)
    for s in (gearsim.System(pair=CUSTOM), gearsim.System.paper(pair=CUSTOM)):
        assert s.pinion_mass == pytest.approx(mp, rel=1e-12, abs=0)
        assert s.wheel_mass == pytest.approx(mg, rel=1e-12, abs=0)
        assert s.pinion_inertia == pytest.approx(jp, rel=1e-12, abs=0)
        assert s.wheel_inertia == pytest.approx(jg, rel=1e-12, abs=0)
        assert abs(s.pinion_mass - mp) < 1e-12 and abs(s.wheel_mass - mg) < 1e-12
        assert s.mass_source == "derived" and "mass_source='derived'" in repr(s)
    # the hole: 0.3083 / 0.4439 kg for gears 1.6 and 4.4 times as heavy
    assert s.pinion_mass / PAPER_MASSES["pinion_mass"] > 1.5 and s.wheel_mass / PAPER_MASSES["wheel_mass"] > 4


def test_the_derived_masses_change_the_response():
    s = gearsim.System(pair=CUSTOM, motor_torque=40.0)
    with_paper_masses = s.replace(**PAPER_MASSES)
    a = gearsim.simulate(s, duration=0.01, transient=0.02).y_p
    b = gearsim.simulate(with_paper_masses, duration=0.01, transient=0.02).y_p
    # static deflection of the bearings is the same; the dynamics about it is not
    assert np.max(np.abs(a - b)) > 0.05 * np.ptp(a)


def test_explicit_values_override_the_derived_ones():
    (_, jp), (mg, _) = closed_form(20, 10e-3), closed_form(40, 20e-3)
    s = gearsim.System(pair=CUSTOM, pinion_mass=0.5, wheel_inertia=4e-3)
    assert (s.pinion_mass, s.wheel_inertia) == (0.5, 4e-3)
    assert s.wheel_mass == pytest.approx(mg, rel=1e-12) and s.pinion_inertia == pytest.approx(jp, rel=1e-12)
    assert s.mass_sources == {"pinion_mass": "given", "wheel_mass": "derived", "pinion_inertia": "derived",
                              "wheel_inertia": "given"}
    assert s.mass_source == "pinion_mass, wheel_inertia given; wheel_mass, pinion_inertia derived"
    assert "mass_source='pinion_mass, wheel_inertia given; wheel_mass, pinion_inertia derived'" in repr(s)
    every = gearsim.System.paper(pinion_mass=1.0, wheel_mass=2.0, pinion_inertia=3e-4, wheel_inertia=4e-4)
    assert every.mass_source == "given" and every.wheel_mass == 2.0
    # a given value is still checked like any other
    with pytest.raises(ParameterError, match=r"wheel_mass = -1.0 is out of range: a finite number > 0 \(kg\)"):
        gearsim.System(pair=CUSTOM, wheel_mass=-1.0)
    with pytest.raises(ParameterTypeError, match="pinion_inertia must be a real number, got str"):
        gearsim.System(pair=CUSTOM, pinion_inertia="1e-4")


def test_the_paper_pair_keeps_the_paper_values_exactly():
    for s in (gearsim.System(), gearsim.System.paper(), gearsim.System(pair=gearsim.GearPair.paper()),
              gearsim.System(pair=CUSTOM).replace(pair=gearsim.GearPair.paper())):
        assert (s.pinion_mass, s.wheel_mass, s.pinion_inertia, s.wheel_inertia) == (0.3083, 0.4439, 0.963e-4, 1.998e-4)
        assert s.density == 7850.0 and s.mass_source == "paper"
    given = gearsim.System.paper(**PAPER_MASSES)
    assert given == gearsim.System.paper() and given.mass_source == "given"
    a = gearsim.simulate(gearsim.System.paper(), duration=0.01, crack=gearsim.Crack(1e-3), friction=0.05)
    b = gearsim.simulate(given, duration=0.01, crack=gearsim.Crack(1e-3), friction=0.05)
    np.testing.assert_array_equal(a.states, b.states)  # bit for bit


def test_density_scales_the_derived_masses():
    steel = gearsim.System(pair=CUSTOM)
    alu = gearsim.System(pair=CUSTOM, density=2700.0)
    assert alu.pinion_mass == pytest.approx(closed_form(20, 10e-3, 2700.0)[0], rel=1e-12)
    assert alu.wheel_inertia == pytest.approx(steel.wheel_inertia * 2700.0 / 7850.0, rel=1e-12)
    # another material for the paper's pair: its Table 2 values are steel, so derive
    paper_alu = gearsim.System.paper(density=2700.0)
    assert paper_alu.mass_source == "derived"
    r, rb, b = 25e-3, 10e-3, 20e-3
    assert paper_alu.pinion_mass == pytest.approx(2700.0 * math.pi * (r**2 - rb**2) * b, rel=1e-12)
    assert steel.replace(density=2700.0) == alu  # replace derives again
    assert steel.replace(density=2700.0, pinion_mass=0.5).pinion_mass == 0.5


@pytest.mark.parametrize("value", [0.0, -7850.0, math.nan, math.inf, -math.inf])
def test_bad_density_is_an_error_naming_it(value):
    with pytest.raises(ParameterError, match=rf"density = {value} is out of range: a finite number > 0 \(kg/m\^3\)"):
        gearsim.System(pair=CUSTOM, density=value)
    with pytest.raises(ParameterError, match=rf"density = {value} is out of range"):
        gearsim.System.paper(density=value)  # checked for the paper's pair too


@pytest.mark.parametrize("value", ["7850", True, None, [7850.0]])
def test_density_of_the_wrong_type(value):
    with pytest.raises(ParameterTypeError, match="density must be a real number, got"):
        gearsim.System(pair=CUSTOM, density=value)


@pytest.mark.parametrize("value, hint", [(7.85, "a density in g/cm\\^3\\? 7.85 g/cm\\^3 = 7850 kg/m\\^3"),
                                         (7.85e6, "expected 800 to 23000 kg/m\\^3")])
def test_implausible_density_warns_at_the_callers_line(value, hint):
    message = re.escape(f"density = {value:g} kg/m^3 is implausible for a gear") + ".*" + hint
    with pytest.warns(ValidityWarning, match=message) as w:
        s = gearsim.System(pair=CUSTOM, density=value)
    assert len(w) == 1 and w[0].filename == __file__
    assert s.pinion_mass == pytest.approx(closed_form(20, 10e-3, value)[0], rel=1e-12)  # warned, not refused
    with pytest.warns(ValidityWarning) as w:
        gearsim.System.paper().replace(density=value)
    assert w[0].filename == __file__
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.System(pair=CUSTOM, density=1140.0)  # nylon gears are plausible
        gearsim.System(pair=CUSTOM, density=19300.0)  # and tungsten


def test_replace_derives_again_what_was_not_given():
    s = gearsim.System.paper().replace(pair=CUSTOM)
    assert s.mass_source == "derived" and s.pinion_mass == pytest.approx(closed_form(20, 10e-3)[0], rel=1e-12)
    given = gearsim.System.paper(pinion_mass=0.3).replace(pair=CUSTOM)
    assert given.pinion_mass == 0.3 and given.mass_sources["pinion_mass"] == "given"
    assert given.mass_sources["wheel_mass"] == "derived"
    # dataclasses.replace cannot tell: it passes the values on, and says so
    assert dataclasses.replace(s, motor_torque=10.0).mass_source == "given"


def test_to_dict_and_from_dict_keep_values_and_sources():
    s = gearsim.System(pair=CUSTOM, wheel_mass=2.0, density=7800.0)
    d = s.to_dict()
    assert d["density"] == 7800.0 and d["pinion_mass"] == s.pinion_mass
    assert d["mass_sources"]["wheel_mass"] == "given" and d["mass_sources"]["pinion_mass"] == "derived"
    assert "mass_source" not in d and "_mass_sources" not in d
    back = gearsim.System.from_dict(d)
    assert back == s and back.mass_sources == s.mass_sources and repr(back) == repr(s)
    assert gearsim.System.from_dict(gearsim.System.paper().to_dict()).mass_source == "paper"
    old = {k: x for k, x in d.items() if k not in ("mass_sources", "density")}  # a file from before
    assert gearsim.System.from_dict(old).mass_source == "given"
    assert gearsim.System.from_dict(old).pinion_mass == s.pinion_mass
    with pytest.raises(ParameterError, match="mass_sources = .* is out of range: a dict of pinion_mass"):
        gearsim.System.from_dict({**d, "mass_sources": {"pinion_mass": "guessed"}})


def test_save_load_rerun_of_a_custom_pair(tmp_path):
    s = gearsim.System(pair=CUSTOM, motor_torque=40.0, pinion_inertia=3e-4)
    r = gearsim.simulate(s, duration=0.005, crack=gearsim.Crack(1e-3, tooth=2))
    back = gearsim.load(r.save(tmp_path / "run.npz"))
    assert back.system == s and back.system.mass_sources == s.mass_sources
    again = gearsim.simulate(**back.rerun_arguments())
    np.testing.assert_array_equal(again.states, r.states)


def test_sweep_cases_over_density_and_masses_have_their_own_keys():
    from gearsim.sweep.cases import PARAMETERS, _resolve

    assert "density" in PARAMETERS and "mass_source" not in PARAMETERS and "_mass_sources" not in PARAMETERS
    base = gearsim.System(pair=CUSTOM)
    features = gearsim.Features(indicators=("rms",))
    steel, alu, given = (_resolve(base, i, p, features, False) for i, p in
                         enumerate([{"density": 7850.0}, {"density": 2700.0}, {"pinion_mass": 0.5}]))
    assert steel.key == _resolve(base, 0, {"density": 7850.0}, features, False).key  # deterministic
    assert len({steel.key, alu.key, given.key}) == 3
    assert alu.simulate["system"].pinion_mass == pytest.approx(closed_form(20, 10e-3, 2700.0)[0], rel=1e-12)
    assert alu.value("pinion_mass") == alu.simulate["system"].pinion_mass
    assert given.simulate["system"].mass_sources["pinion_mass"] == "given"


def test_paper_takes_pinion_speed_and_any_field():
    s = gearsim.System.paper(pair=CUSTOM, pinion_speed=100.0)  # a TypeError before (issue 10)
    assert s.pinion_speed == 100.0 and s.pair == CUSTOM and s.mass_source == "derived"
    assert gearsim.System.paper(pinion_rpm=3000).pinion_speed == pytest.approx(100 * math.pi)
    assert gearsim.System.paper().pinion_rpm == pytest.approx(2400.0)
    assert gearsim.System.paper(pinion_rpm=1200, motor_torque=5.0).mesh_frequency == pytest.approx(500.0)
    with pytest.raises(ParameterError, match="pinion_rpm = 3000 and pinion_speed = 100.0 are both given: give one"):
        gearsim.System.paper(pinion_rpm=3000, pinion_speed=100.0)
    with pytest.raises(ParameterError, match="pinion_speed = -1.0 is out of range"):
        gearsim.System.paper(pinion_speed=-1.0)
    with pytest.raises(ParameterTypeError, match="pinion_rpm must be a real number"):
        gearsim.System.paper(pinion_rpm="2400")
    with pytest.raises(TypeError, match="mass_source"):
        gearsim.System.paper(mass_source="given")  # not a parameter


def test_gear_body_checks_its_arguments():
    from gearsim.dynamics.masses import gear_body

    assert gear_body(CUSTOM.wheel) == pytest.approx(closed_form(40, 20e-3), rel=1e-12)
    with pytest.raises(ParameterTypeError, match="gear must be a gearsim.Gear, got GearPair"):
        gear_body(CUSTOM)
    with pytest.raises(ParameterError, match=r"density = -1.0 is out of range: a finite number > 0 \(kg/m\^3\)"):
        gear_body(CUSTOM.pinion, density=-1.0)
