"""The span of a loaded static transmission error record (docs/real_gears.md §7.1): by default
the period after which the mesh repeats, so a crack, a fault or tooth errors are met; an
explicit span too short for them warns."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

PAPER = gearsim.GearPair.paper()
Z1, Z2 = PAPER.pinion.teeth, PAPER.wheel.teeth
ERRORS = gearsim.ToothErrors.iso1328(6, seed=4)


def with_errors(pinion: bool, wheel: bool) -> gearsim.GearPair:
    def gear(g: gearsim.Gear, on: bool) -> gearsim.Gear:
        return dataclasses.replace(g, errors=ERRORS) if on else g

    return gearsim.GearPair(gear(PAPER.pinion, pinion), gear(PAPER.wheel, wheel))


def quiet(**kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=40, **kw)


@pytest.mark.parametrize("tooth", [0, 12])
def test_the_default_record_holds_the_cracked_tooth_and_its_stiffness_loss(tooth):
    healthy = quiet()
    assert healthy.mesh_periods == 1
    cracked = quiet(crack=gearsim.Crack(1.5e-3, tooth=tooth))
    assert cracked.mesh_periods == Z1 and cracked.revolution is None
    holds = (cracked.pinion_tooth == tooth).any(axis=1)
    # every position without the cracked tooth is the healthy one, bit for bit; those with it
    # deflect more, so the peak-to-peak grows (the p-p of one mesh period missed it for tooth 12)
    base = np.tile(healthy.te, Z1)
    assert np.array_equal(cracked.te[~holds], base[~holds]) and np.all(cracked.te[holds] > base[holds])
    assert cracked.peak_to_peak > healthy.peak_to_peak and cracked.max > healthy.max


def test_a_crack_with_revolution_false_warns_and_misses_a_later_tooth():
    crack = gearsim.Crack(1.5e-3, tooth=12)
    with pytest.warns(ValidityWarning, match=r"^revolution = False covers 1 mesh period, but with the Crack on pinion "
                      r"tooth 12 the mesh repeats only after 25 \(a pinion revolution\): the result may miss"):
        short = gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=40, revolution=False, crack=crack)
    assert short.mesh_periods == 1 and short.peak_to_peak == quiet().peak_to_peak  # the miss it warns about
    with pytest.warns(ValidityWarning, match="the Crack on wheel tooth 3 the mesh repeats only after 30 "
                      r"\(a wheel revolution\)"):
        gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=40, faults=[gearsim.Crack(1e-3, tooth=3, gear="wheel")],
                                          revolution=True)


@pytest.mark.parametrize("faults, periods", [
    ([gearsim.Crack(1e-3, tooth=3, gear="wheel")], Z2),
    ([gearsim.Spall(7.5e-3, 1e-3, 5e-3, 20e-6, tooth=2)], Z1),
    ([gearsim.BrokenTooth(4, gear="wheel")], Z2),
    ([gearsim.Crack(1e-3, tooth=3), gearsim.ChippedTooth(0.5e-3, tooth=7, gear="wheel")], math.lcm(Z1, Z2)),
])
def test_the_default_span_is_the_faults_period(faults, periods):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)  # the broken tooth leaves positions unloaded
        te = gearsim.static_transmission_error(PAPER, 20.0, points_per_mesh=10, faults=faults)
    assert te.mesh_periods == periods
    for f in faults:
        assert ((te.pinion_tooth if f.gear == "pinion" else te.wheel_tooth) == f.tooth).any()


@pytest.mark.parametrize("pinion, wheel, periods", [
    (False, False, 1), (True, False, Z1), (False, True, Z2), (True, True, math.lcm(Z1, Z2)),
])
def test_the_default_span_of_tooth_errors(pinion, wheel, periods):
    pair = with_errors(pinion, wheel)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        te = gearsim.static_transmission_error(pair, 20.0, points_per_mesh=10)
        h = gearsim.harris_map(pair, [20.0], [None], points_per_mesh=10)
    assert te.mesh_periods == periods
    # the map over the default span (revolution None) is what design_tip_relief evaluates
    assert h.peak_to_peak[0, 0] == pytest.approx(te.peak_to_peak, rel=1e-12)


def test_explicit_spans_that_cover_the_faults_do_not_warn():
    chip = [gearsim.ChippedTooth(0.5e-3, tooth=4, gear="wheel")]
    # the kernel stretches False and True to the chip's period (30) and the hunting period
    assert quiet(faults=chip, revolution=False).mesh_periods == Z2
    assert quiet(faults=chip, revolution=True).mesh_periods == math.lcm(Z1, Z2)
    assert quiet(crack=gearsim.Crack(1e-3, tooth=5), revolution="hunting").mesh_periods == math.lcm(Z1, Z2)
    with pytest.warns(ValidityWarning, match=r"^revolution = True covers 25 mesh periods, but with the wheel's tooth errors"):
        gearsim.static_transmission_error(with_errors(False, True), 20.0, points_per_mesh=10, revolution=True)


def test_harris_map_takes_the_same_span():
    crack = gearsim.Crack(1.5e-3, tooth=12)
    te = quiet(crack=crack)
    h = gearsim.harris_map(PAPER, [20.0], [None], points_per_mesh=40, faults=[crack])
    assert h.revolution is None and h.peak_to_peak[0, 0] == pytest.approx(te.peak_to_peak, rel=1e-12)
    with pytest.warns(ValidityWarning, match=r"^revolution = False covers 1 mesh period, but with the Crack on pinion tooth 12"):
        short = gearsim.harris_map(PAPER, [20.0], [None], points_per_mesh=40, faults=[crack], revolution=False)
    assert short.peak_to_peak[0, 0] < te.peak_to_peak


@pytest.mark.parametrize("value, error, match", [
    (1, ParameterTypeError, r"^revolution must be None, a bool or 'hunting', got int 1$"),
    (0.0, ParameterTypeError, r"^revolution must be None, a bool or 'hunting', got float 0\.0$"),
    ([True], ParameterTypeError, r"^revolution must be None, a bool or 'hunting', got list \[True\]$"),
    ("Hunting", ParameterError, r"^revolution = 'Hunting' is out of range: one of None, False, True, 'hunting'$"),
    ("auto", ParameterError, r"^revolution = 'auto' is out of range: one of None, False, True, 'hunting'$"),
])
def test_a_bad_revolution_is_refused(value, error, match):
    with pytest.raises(error, match=match):
        gearsim.static_transmission_error(PAPER, 20.0, revolution=value)
    with pytest.raises(error, match=match):
        gearsim.harris_map(PAPER, [20.0], [None], revolution=value)
