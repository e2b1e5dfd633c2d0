"""One owner per rule: the string options, the ranges and their messages, the crack/TVMS
check and the plausibility warnings all come from the Rust kernel; Python checks types."""

import dataclasses
import importlib
import inspect
import math
import re
import typing
import warnings

import numpy as np
import pytest

import gearsim
import gearsim.config as gc
from gearsim import _core
from gearsim._validate import OPTIONS
from gearsim.dynamics import system as system_module
from gearsim.errors import GeometryError, ParameterError, ParameterTypeError, ValidityWarning
from gearsim.stiffness import crack as crack_module

MM = 1e-3


def literal_args(annotation):
    """The names of a Literal annotation (a string under ``from __future__ import annotations``)."""
    if isinstance(annotation, str):
        if not annotation.startswith(("Literal[", "RootModel")):
            return None
        annotation = eval(annotation, {"Literal": typing.Literal, "RootModel": crack_module.RootModel})
    return typing.get_args(annotation) if typing.get_origin(annotation) is typing.Literal else None


def field_literals(cls):
    return {f.name: literal_args(f.type) for f in dataclasses.fields(cls) if literal_args(f.type) is not None}


def parameter_literals(func):
    out = {}
    for name, p in inspect.signature(func).parameters.items():
        args = literal_args(p.annotation)
        if args is not None:
            out[name] = args
    return out


def test_the_kernel_table_lists_every_option():
    assert OPTIONS == _core.options()
    assert set(OPTIONS) == {"mesh_damping", "friction_split", "deadzone_on", "radius", "load", "tvms", "root_model",
                            "method", "gear", "measured_from", "window", "wavelet", "normalization", "shape",
                            "kind", "domain"}
    assert all(isinstance(names, tuple) and names and all(isinstance(n, str) for n in names) for names in OPTIONS.values())


@pytest.mark.parametrize("where, literals", [
    ("System", lambda: field_literals(gearsim.System)),
    ("Crack", lambda: field_literals(gearsim.Crack)),
    ("Features", lambda: field_literals(gearsim.features.Features)),
    ("simulate", lambda: parameter_literals(gearsim.simulate)),
    ("mesh_stiffness", lambda: parameter_literals(gearsim.mesh_stiffness)),
    ("pair_stiffness", lambda: parameter_literals(gearsim.pair_stiffness)),
    ("Crack.stage2", lambda: parameter_literals(gearsim.Crack.stage2)),
    ("Crack.resolve", lambda: parameter_literals(gearsim.Crack.resolve)),
    ("studies.crack_growth", lambda: parameter_literals(gearsim.studies.crack_growth)),
    ("spectrum", lambda: parameter_literals(gearsim.spectrum)),
    ("cwt", lambda: parameter_literals(gearsim.cwt)),
    ("envelope_spectrum", lambda: parameter_literals(gearsim.envelope_spectrum)),
    ("spectral_kurtosis", lambda: parameter_literals(gearsim.spectral_kurtosis)),
])
def test_literal_hints_match_the_kernel(where, literals):
    # the Literal hints are hand-written for type checkers; they must not drift from the kernel
    found = {name: args for name, args in literals().items() if name in OPTIONS}
    for name, args in found.items():
        assert args == OPTIONS[name], f"{where}: {name}: Literal{list(args)} != kernel {OPTIONS[name]}"
    if where in ("System", "Crack", "simulate", "mesh_stiffness"):
        assert found, where


def test_python_tables_come_from_the_kernel():
    assert crack_module.RootModel.__args__ == OPTIONS["root_model"] == crack_module.ROOT_MODELS
    assert importlib.import_module("gearsim.signal.spectral").WINDOWS == OPTIONS["window"]
    assert system_module._CHOICES == {k: OPTIONS[k] for k in system_module._CHOICES}
    assert gc._STIFFNESS["root_model"] == OPTIONS["root_model"]
    assert gc._SIMULATE["method"] == OPTIONS["method"] and gc._CRACK["gear"] == OPTIONS["gear"]
    assert all(gc._SYSTEM[k] == OPTIONS[k] for k in system_module._CHOICES)


def choices(name):
    return ", ".join(repr(c) for c in OPTIONS[name])


@pytest.mark.parametrize("name", sorted(system_module._CHOICES))
def test_a_bad_system_option_names_the_parameter_the_value_and_the_choices(name):
    with pytest.raises(ParameterError, match=rf"^{name} = 'bogus' is not one of {choices(name)}$"):
        gearsim.System(**{name: "bogus"})
    with pytest.raises(ParameterTypeError, match=rf"^{name} must be a str \(one of {choices(name)}\), got float nan"):
        gearsim.System(**{name: math.nan})


def test_a_bad_option_elsewhere_names_the_choices(paper_pair):
    x = np.sin(np.arange(2000.0))
    cases = [
        ("method", lambda: gearsim.simulate(gearsim.System.paper(), duration=0.01, method="rk4")),
        ("root_model", lambda: gearsim.mesh_stiffness(paper_pair, root_model="fillet")),
        ("root_model", lambda: gearsim.Crack(1e-3).resolve(paper_pair, "fillet")),
        ("gear", lambda: gearsim.Crack(1e-3, gear="gear")),
        ("measured_from", lambda: gearsim.Crack(1e-3, measured_from="tip")),
        ("window", lambda: gearsim.spectrum(x, 20000.0, window="hanning")),
        ("wavelet", lambda: gearsim.cwt(x, 20000.0, [1000.0], wavelet="mexican_hat")),
        ("normalization", lambda: gearsim.cwt(x, 20000.0, [1000.0], normalization="l3")),
        ("kind", lambda: gearsim.envelope_spectrum(x, 20000.0, kind="square")),
    ]
    for name, call in cases:
        with pytest.raises(ParameterError, match=rf"^{name} = '\w+' is not one of {choices(name)}$"):
            call()
    with pytest.raises(ParameterTypeError, match="gear must be a str"):
        gearsim.Crack(1e-3, gear=0)
    with pytest.raises(ParameterTypeError, match="method must be a str"):
        gearsim.simulate(gearsim.System.paper(), duration=0.01, method=1)


def test_check_option_refuses_an_unknown_option_and_a_bad_name():
    _core.check_option("load", "viscous")
    with pytest.raises(ParameterError, match=r"^load = 'heavy' is not one of 'balanced', 'viscous'$"):
        _core.check_option("load", "heavy")
    with pytest.raises(KeyError, match="no option named"):
        _core.check_option("colour", "red")
    with pytest.raises(TypeError):
        _core.check_option("load", 3)


POSITIVE = {"pinion_mass": "kg", "wheel_inertia": "kg m^2", "bearing_stiffness": "N/m", "load_coupling_stiffness": "N m/rad",
            "motor_torque": "N m", "pinion_speed": "rad/s", "rectangular_pair_stiffness": "N/m"}
NON_NEGATIVE = {"bearing_damping": "N s/m", "motor_coupling_damping": "N m s/rad", "mesh_damping_ratio": "dimensionless",
                "friction_coefficient": "dimensionless", "backlash": "m"}


@pytest.mark.parametrize("name, unit", POSITIVE.items())
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_system_positive_ranges_come_from_the_kernel(name, unit, value):
    if value == 0.0 and name in NON_NEGATIVE:
        return
    with pytest.raises(ParameterError, match=rf"^{name} = {value} is out of range: a finite number > 0 \({re.escape(unit)}\)$"):
        gearsim.System(**{name: value})


@pytest.mark.parametrize("name, unit", NON_NEGATIVE.items())
@pytest.mark.parametrize("value", [-1e-5, math.nan, -math.inf])
def test_system_non_negative_ranges_come_from_the_kernel(name, unit, value):
    with pytest.raises(ParameterError, match=rf"^{name} = {value} is out of range: a finite number >= 0 \({re.escape(unit)}\)$"):
        gearsim.System(**{name: value})


def test_system_types_are_checked_in_python():
    with pytest.raises(ParameterTypeError, match="pinion_mass must be a real number, got str '1'"):
        gearsim.System(pinion_mass="1")
    with pytest.raises(ParameterTypeError, match="backlash must be a real number, got bool"):
        gearsim.System(backlash=True)
    assert type(gearsim.System(motor_torque=20).motor_torque) is float  # converted


def test_gear_and_crack_ranges_come_from_the_kernel():
    with pytest.raises(ParameterError, match=r"^module = -0\.002 is out of range: a finite number > 0 \(m\)$"):
        gearsim.Gear(25, -2e-3, 0.02, bore_radius=0.01)
    with pytest.raises(ParameterError, match=r"^youngs_modulus = 0\.0 is out of range: a finite number > 0 \(Pa\)$"):
        gearsim.Gear(25, 2e-3, 0.02, bore_radius=0.01, youngs_modulus=0)
    with pytest.raises(ParameterError, match=r"^teeth = -25 is out of range: an integer >= 6$"):
        gearsim.Gear(-25, 2e-3, 0.02, bore_radius=0.01)
    with pytest.raises(ParameterError, match=r"^teeth = 5000000000 is out of range: an integer >= 6$"):
        gearsim.Gear(5_000_000_000, 2e-3, 0.02, bore_radius=0.01)
    with pytest.raises(ParameterError, match=r"^wheel\.module = 0\.003 is out of range: must equal pinion\.module = 0\.002 \(m\)"):
        gearsim.GearPair(gearsim.Gear(25, 2e-3, 0.02, bore_radius=0.01), gearsim.Gear(30, 3e-3, 0.02, bore_radius=0.01))
    with pytest.raises(ParameterError, match=r"^crack depth = -0\.0001 is out of range: a finite length >= 0 \(m\)$"):
        gearsim.Crack(-1e-4)
    with pytest.raises(ParameterError, match=r"^q2 = nan is out of range: a finite length >= 0 \(m\)$"):
        gearsim.Crack.stage2(math.nan)
    with pytest.raises(ParameterError, match=r"^crack angle = 2\.0 is out of range: 0 < angle < pi/2 rad \(90 deg\)$"):
        gearsim.Crack(1e-3, 2.0)
    with pytest.raises(ParameterError, match=r"^tooth = -1 is out of range: an integer >= 0"):
        gearsim.Crack(1e-3, tooth=-1)
    with pytest.raises(ParameterTypeError, match="depth must be a real number"):
        gearsim.Crack("1 mm")


def test_check_functions_refuse_foreign_objects(paper_pair):
    with pytest.raises((TypeError, AttributeError)):
        _core.check_gear(object())
    with pytest.raises((TypeError, AttributeError)):
        _core.check_crack(object())
    with pytest.raises((TypeError, AttributeError)):
        _core.check_system(object(), paper_pair.pinion, paper_pair.wheel)
    assert _core.check_gear(paper_pair.pinion) == []
    assert _core.check_crack(gearsim.Crack(1e-3), paper_pair.pinion, paper_pair.wheel) is None
    with pytest.raises(ParameterError, match=r"^tooth = 30 is out of range: 0 <= tooth < 30 \(the wheel's teeth\)$"):
        _core.check_crack(gearsim.Crack(1e-3, tooth=30, gear="wheel"), paper_pair.pinion, paper_pair.wheel)


def test_signal_frequencies_come_from_the_kernel():
    x = np.sin(np.arange(4000.0))
    for kw, match in [
        (dict(fs=0.0), r"^fs = 0\.0 is out of range: a finite frequency > 0 \(Hz\)$"),
        (dict(fs=math.nan), r"^fs = nan is out of range"),
        (dict(rotation_frequency=-40.0), r"^rotation_frequency = -40\.0 is out of range: a frequency > 0 and below fs/2 = 10000\.0 Hz$"),
        (dict(mesh_frequency=1e4), r"^mesh_frequency = 10000\.0 is out of range: a frequency > 0 and below fs/2 = 10000\.0 Hz$"),
    ]:
        args = dict(fs=20000.0, mesh_frequency=1000.0, rotation_frequency=40.0) | kw
        with pytest.raises(ParameterError, match=match):
            gearsim.indicators(x, args["fs"], args["mesh_frequency"], args["rotation_frequency"])
    with pytest.raises(ParameterTypeError, match="fs must be a real number"):
        gearsim.indicators(x, "20 kHz", 1000.0, 40.0)
    with pytest.raises(TypeError):
        _core.check_frequencies("20 kHz")
    _core.check_frequencies(20000.0, 1000.0, 40.0)


# ---- a crack on a stiffness model without a crack model ---------------------------------


@pytest.mark.parametrize("tvms", ["rectangular", "constant"])
def test_a_crack_on_a_model_without_one_is_one_error_from_every_path(tvms):
    system = gearsim.System.paper(tvms=tvms)
    crack = gearsim.Crack(1e-3)
    want = rf"^(case 0: )?tvms = '{tvms}' has no crack model: a crack needs tvms = 'potential_energy'$"
    errors = []
    for call in (
        lambda: gearsim.simulate(system, duration=0.01, crack=crack),
        lambda: system.pair_stiffness_curve(crack),
        lambda: gearsim.simulate_many([dict(system=system, duration=0.01, crack=crack)]),
        lambda: _core.pair_stiffness_curve(system.pair.pinion, system.pair.wheel, system, crack),
    ):
        with pytest.raises(ParameterError, match=want) as e:
            call()
        errors.append(e.value)
    assert {type(e) for e in errors} == {ParameterError}  # not GeometryError on one path
    assert len({str(e).removeprefix("case 0: ") for e in errors}) == 1
    assert not isinstance(errors[0], GeometryError)
    gearsim.simulate(system, duration=0.002)  # without a crack the model runs


# ---- implausible values: a warning at the caller's line, naming the likely unit slip -----


def record(build):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        build()
    return [x for x in w if issubclass(x.category, ValidityWarning)]


def assert_at_this_file(ws):
    assert ws and all(w.filename == __file__ for w in ws), [(w.filename, w.lineno) for w in ws]


def test_a_gear_in_mm_warns_for_each_length():
    ws = record(lambda: gearsim.Gear(20, module=3, face_width=25, bore_radius=15))
    assert_at_this_file(ws)
    text = [str(w.message) for w in ws]
    assert text[0] == "module = 3.0 m is above 0.1 m (no machined gear is that coarse): is it in mm? pass 0.003"
    assert text[1] == "face_width = 25.0 m is above 2 m: is it in mm? pass 0.025"
    assert text[2] == "bore_radius = 15.0 m is above 2 m: is it in mm? pass 0.015"


def test_a_unit_slip_is_the_only_warning():
    # the module in mm beside a bore in m puts the fillet fit out of range; the fit's advice
    # (a bore radius of metres) would follow the slip, so only the slip is reported
    ws = record(lambda: gearsim.Gear(21, module=2.5, face_width=25e-3, bore_radius=10e-3))
    assert [str(w.message) for w in ws] == [
        "module = 2.5 m is above 0.1 m (no machined gear is that coarse): is it in mm? pass 0.0025"]
    # with plausible sizes the extrapolated fit still warns
    ws = record(lambda: gearsim.Gear(21, module=2.5e-3, face_width=25e-3, bore_radius=21e-3))
    assert any("fillet-foundation fit" in str(w.message) for w in ws), [str(w.message) for w in ws]


@pytest.mark.parametrize("kw, match", [
    (dict(module=5e-5, face_width=1e-3, bore_radius=2e-4), r"module = 5e-05 m is below 0\.0001 m"),
    (dict(module=2e-3, face_width=0.2, bore_radius=0.01), r"face_width = 0\.2 m is 100 modules wide \(more than 50\)"),
    (dict(module=2e-3, face_width=0.02, bore_radius=0.01, youngs_modulus=2.1e5),
     r"youngs_modulus = 210000\.0 Pa is below 1e\+08 Pa .*N/mm\^2 \(MPa\): pass 2\.1e\+11"),
    (dict(module=2e-3, face_width=0.02, bore_radius=0.01, youngs_modulus=210), r"it looks like GPa: pass 2\.1e\+11"),
    (dict(module=2e-3, face_width=0.02, bore_radius=0.01, youngs_modulus=5e12), "stiffer than diamond"),
])
def test_implausible_gear_values_warn(kw, match):
    ws = record(lambda: gearsim.Gear(25, **kw))
    assert_at_this_file(ws)
    assert any(re.search(match, str(w.message)) for w in ws), [str(w.message) for w in ws]


def test_plausible_gears_do_not_warn():
    for build in (gearsim.GearPair.paper, lambda: gearsim.Gear(25, 2e-3, 0.02, bore_radius=0.01, youngs_modulus=2.5e9),
                  lambda: gearsim.Gear(40, 50e-3, 1.0, bore_radius=0.3), lambda: gearsim.Gear(60, 0.2e-3, 3e-3, bore_radius=2e-3)):
        assert record(build) == []


@pytest.mark.parametrize("kw, match", [
    (dict(backlash=0.05), r"^backlash = 0\.05 m is more than 1 module \(0\.002 m\): is it in mm\? pass 5e-05$"),
    (dict(motor_torque=20e3), r"^motor_torque = 20000\.0 N m loads the teeth with 4\.26e\+07 N/m .*is it in N mm\? pass 20$"),
    (dict(pinion_speed=1e5 * math.pi / 30), r"^pinion_speed = 10471\.97\d+ rad/s \(100000 rev/min\) runs the pitch line at 262 m/s"),
])
def test_implausible_system_values_warn(kw, match):
    ws = record(lambda: gearsim.System(**kw))
    assert_at_this_file(ws)
    assert len(ws) == 1 and re.search(match, str(ws[0].message)), [str(w.message) for w in ws]
    # the same warning at this line when the value comes through replace or simulate's override
    assert_at_this_file(record(lambda: gearsim.System().replace(**kw)))
    if "backlash" in kw:
        assert_at_this_file(record(lambda: gearsim.simulate(gearsim.System(), duration=0.001, backlash=0.05)))


def test_plausible_systems_do_not_warn():
    assert record(lambda: gearsim.System.paper(pinion_rpm=15000, backlash=50e-6, motor_torque=200)) == []


# ---- Sainsot's fillet-foundation fit --------------------------------------------------


def test_sainsot_warning_points_at_the_caller_and_names_the_bore_radii_that_fix_it():
    ws = record(lambda: gearsim.Gear(100, 5e-3, 50e-3, bore_radius=1e-3))
    assert_at_this_file(ws)
    assert len(ws) == 1
    message = str(ws[0].message)
    assert "100-tooth gear: the fillet-foundation fit of Sainsot et al. (2004) is extrapolated" in message
    spans = re.findall(r"bore_radius between ([\d.e+-]+) and ([\d.e+-]+) m", message)
    assert spans and message.endswith("keeps the fit in range")
    for lo, hi in spans:
        lo, hi = float(lo), float(hi)
        assert 0 < lo < hi
        # inside the span the fit holds; just outside its ends it is extrapolated again
        assert record(lambda: gearsim.Gear(100, 5e-3, 50e-3, bore_radius=math.sqrt(lo * hi))) == []
        assert len(record(lambda: gearsim.Gear(100, 5e-3, 50e-3, bore_radius=lo * 0.99))) == 1
        assert len(record(lambda: gearsim.Gear(100, 5e-3, 50e-3, bore_radius=hi * 1.01))) == 1
    # built inside a GearPair: still this file's line
    assert_at_this_file(record(lambda: gearsim.GearPair(gearsim.Gear(100, 5e-3, 50e-3, bore_radius=1e-3),
                                                        gearsim.Gear(100, 5e-3, 50e-3, bore_radius=0.1))))
