"""Bad input and round trips of the real-gear parameters: ToothModification,
Gear(modification=...), System(transmission_error=...) (docs/real_gears.md)."""
import math
import warnings

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

PAIR = gearsim.GearPair.paper()
COMMON = dict(module=2e-3, face_width=20e-3, bore_radius=10e-3)


def _pair(m_pinion=None, m_wheel=None):
    return gearsim.GearPair(gearsim.Gear(25, modification=m_pinion, **COMMON),
                            gearsim.Gear(30, modification=m_wheel, **COMMON))


@pytest.mark.parametrize("field, value, match", [
    ("tip_relief", -1e-6, "tip_relief = -1e-06 is out of range: a finite number >= 0"),
    ("tip_relief", math.nan, "tip_relief = nan"),
    ("root_relief_length", -1e-3, "root_relief_length = -0.001"),
    ("root_relief_length", math.inf, "root_relief_length = inf"),
])
def test_modification_ranges_are_named(field, value, match):
    kw = {"tip_relief": 1e-6, "tip_relief_length": 1e-3, field: value}
    with pytest.raises(ParameterError, match=match):
        gearsim.ToothModification(**kw)


def test_an_amount_needs_a_length():
    with pytest.raises(ParameterError, match="tip_relief_length = 0.0 is out of range: > 0"):
        gearsim.ToothModification(tip_relief=2e-6)
    with pytest.raises(ParameterError, match="root_relief_length = 0.0"):
        gearsim.ToothModification(root_relief=2e-6)
    # a length without an amount is harmless
    assert gearsim.ToothModification(tip_relief_length=1e-3).is_none


def test_shape_is_one_of_the_kernels_names():
    with pytest.raises(ParameterError, match="shape = 'cubic' is not one of 'linear', 'parabolic'"):
        gearsim.ToothModification(tip_relief=1e-6, tip_relief_length=1e-3, shape="cubic")
    with pytest.raises(ParameterTypeError, match="shape must be a str"):
        gearsim.ToothModification(tip_relief=1e-6, tip_relief_length=1e-3, shape=2)
    with pytest.raises(ParameterTypeError, match="tip_relief must be a real number"):
        gearsim.ToothModification(tip_relief="3 um", tip_relief_length=1e-3)


def test_relief_longer_than_the_contact_path_is_refused_by_the_pair():
    path = PAIR.contact_end - PAIR.contact_start
    long = gearsim.ToothModification(tip_relief=1e-6, tip_relief_length=0.7 * path,
                                     root_relief=1e-6, root_relief_length=0.4 * path)
    gear = gearsim.Gear(25, modification=long, **COMMON)  # the gear alone cannot tell
    with pytest.raises(ParameterError, match=r"tip_relief_length \+ root_relief_length = .* at most the path of "
                                             r"contact g_alpha = 0.00963"):
        gearsim.GearPair(gear, gearsim.Gear(30, **COMMON))
    # exactly the path is allowed
    whole = gearsim.ToothModification(tip_relief=1e-6, tip_relief_length=path)
    gearsim.GearPair(gearsim.Gear(25, modification=whole, **COMMON), gearsim.Gear(30, **COMMON))


def test_relief_in_mm_is_warned():
    m = gearsim.ToothModification(tip_relief=0.003, tip_relief_length=3e-3)
    with pytest.warns(ValidityWarning, match=r"tip_relief = 0.003 m is more than 5 % of the module.*mm"):
        gearsim.Gear(25, modification=m, **COMMON)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.Gear(25, modification=gearsim.ToothModification.long(PAIR, 30e-6), **COMMON)


def test_gear_refuses_other_types_and_round_trips_a_modification():
    with pytest.raises(ParameterTypeError, match="modification must be a gearsim.ToothModification, got float"):
        gearsim.Gear(25, modification=3e-6, **COMMON)
    m = gearsim.ToothModification.long(PAIR, 3e-6, "parabolic")
    g = gearsim.Gear(25, modification=m, **COMMON)
    d = g.to_dict()
    assert d["modification"] == m.to_dict() and d["errors"] is None
    assert gearsim.Gear(**d) == g
    pair = _pair(m, m)
    assert gearsim.GearPair.from_dict(pair.to_dict()) == pair


def test_long_and_short_relief_lengths():
    long = gearsim.ToothModification.long(PAIR, 3e-6)
    assert long.tip_relief_length == pytest.approx((PAIR.contact_ratio - 1) * PAIR.base_pitch, rel=1e-15)
    assert gearsim.ToothModification.short(PAIR, 3e-6).tip_relief_length == pytest.approx(
        0.5 * long.tip_relief_length, rel=1e-15)


@pytest.mark.parametrize("te, exc, match", [
    (((1e-6, 0.0, 0.0),), ParameterError, "transmission_error harmonic = 0.0 is out of range: a finite number > 0"),
    (((1e-6, -1.0, 0.0),), ParameterError, "transmission_error harmonic = -1.0"),
    (((math.nan, 1.0, 0.0),), ParameterError, "transmission_error amplitude = nan"),
    (((1e-6, 1.0, math.inf),), ParameterError, "transmission_error phase = inf"),
    (((1e-6, 1.0),), ParameterTypeError, r"transmission_error\[0\] must be an \(amplitude_m, harmonic, phase_rad\)"),
    ((("a", 1.0, 0.0),), ParameterTypeError, r"transmission_error\[0\] amplitude must be a real number"),
    (1e-6, ParameterTypeError, "transmission_error must be a sequence"),
])
def test_transmission_error_bad_input(te, exc, match):
    with pytest.raises(exc, match=match):
        gearsim.System.paper(transmission_error=te)


def test_transmission_error_round_trips_and_refuses_the_torsional_dead_zone():
    s = gearsim.System.paper(transmission_error=[[1e-6, 1, 0.5], (2e-7, 2.0, 0.0)])
    assert s.transmission_error == ((1e-6, 1.0, 0.5), (2e-7, 2.0, 0.0))
    assert gearsim.System.from_dict(s.to_dict()) == s
    with pytest.raises(ParameterError, match="deadzone_on = 'torsional' is the paper's aggregate form"):
        s.replace(deadzone_on="torsional")
    # an ideal pair keeps the torsional dead zone
    gearsim.System.paper(deadzone_on="torsional")


def test_paper_pair_with_relief_keeps_the_paper_masses():
    m = gearsim.ToothModification.long(PAIR, 3e-6)
    s = gearsim.System.paper(pair=_pair(m, m))
    assert (s.pinion_mass, s.wheel_mass, s.mass_source) == (0.3083, 0.4439, "paper")


def test_zero_amount_and_zero_te_are_the_ideal_path_bit_for_bit():
    base = gearsim.simulate(gearsim.System.paper(), duration=0.004)
    zero = gearsim.ToothModification(tip_relief=0.0, tip_relief_length=1e-3)
    for system in (gearsim.System.paper(pair=_pair(zero, zero)),
                   gearsim.System.paper(transmission_error=((0.0, 1.0, 0.0),))):
        r = gearsim.simulate(system, duration=0.004)
        assert np.array_equal(np.asarray(r.states), np.asarray(base.states))
        assert r.stats == base.stats


def test_imposed_te_at_constant_speed_is_a_mesh_harmonic():
    """A TE on stiff, lightly loaded teeth: the mesh deflection follows e(t) at k f_mesh."""
    a = 1e-6
    s = gearsim.System.paper(transmission_error=((a, 2.0, 0.0),), tvms="constant")
    r = gearsim.simulate(s, duration=0.1, transient=0.1)
    u = np.asarray(r.dte) - np.mean(r.dte)
    spec = np.abs(np.fft.rfft(u)) * 2 / u.size
    f = np.fft.rfftfreq(u.size, 1 / r.fs)
    line = spec[np.argmin(abs(f - 2 * s.mesh_frequency))]
    # the teeth follow the imposed error to within the dynamic amplification at 2 kHz, far
    # below the first mesh mode (~5 kHz): between 0.5 a and 2 a, and nothing at 1 kHz
    assert 0.5 * a < line < 2.0 * a
    assert spec[np.argmin(abs(f - s.mesh_frequency))] < 1e-3 * line


def test_tooth_errors_in_mm_are_warned():
    with pytest.warns(ValidityWarning, match=r"pitch_position reaches .* more than 50 % of the module.*mm or um"):
        gearsim.Gear(25, errors=gearsim.ToothErrors(single_pitch=0.013, seed=1), **COMMON)  # 13 mm
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.Gear(25, errors=gearsim.ToothErrors.iso1328(11, seed=1), **COMMON)


def test_transmission_error_unit_slips_are_warned():
    with pytest.warns(ValidityWarning, match=r"transmission_error amplitude = 0.005 m is more than 5 % of the module"):
        gearsim.System.paper(transmission_error=((5e-3, 1.0, 0.0),))
    with pytest.warns(ValidityWarning, match=r"transmission_error harmonic = 475.0 is the multiple of the mesh frequency"):
        gearsim.System.paper(transmission_error=((1e-6, 475.0, 0.0),))


def test_modification_dict_with_unknown_fields_is_named():
    with pytest.raises(ParameterTypeError, match=r"modification has unknown fields \['tip'\]"):
        gearsim.Gear(25, modification={"tip": 1e-6}, **COMMON)


def _graded(grade, seed=0):
    e = gearsim.ToothErrors.iso1328(grade, seed=seed)
    return gearsim.System.paper(pair=gearsim.GearPair(gearsim.Gear(25, errors=e, **COMMON),
                                                      gearsim.Gear(30, errors=e, **COMMON)))


# measured as the pairs run without backlash (jammed at the higher grades, which the warning says)
@pytest.mark.filterwarnings("ignore:backlash = 0.0 with pitch deviations:gearsim.errors.ValidityWarning")
def test_tsa_residual_rises_with_the_iso_grade_and_a_seed_is_reproducible():
    """One seed draws the same standard variates at every grade, scaled by the tolerances
    (docs/manufacturing_errors.md), so the healthy pair's non-mesh vibration grows with the
    grade. Measured 225, 322, 460, 646, 919, 1281 m/s^2 for grades 4-9: each step is 30-45 %,
    far above any platform difference of a bit-reproducible integration."""
    rms = []
    for grade in range(4, 10):
        s = _graded(grade)
        r = gearsim.simulate(s, duration=0.15, transient=0.05)
        a = gearsim.tsa(np.asarray(r.y_p_acc), r.fs, s.pinion_rotation_frequency)
        d = gearsim.residual(a.average, r.fs, s.mesh_frequency, s.pinion_rotation_frequency)
        rms.append(float(np.sqrt(np.mean(np.asarray(d.residual) ** 2))))
    assert all(b > 1.1 * a for a, b in zip(rms, rms[1:])), rms
    again = gearsim.simulate(_graded(6), duration=0.02)
    first = gearsim.simulate(_graded(6), duration=0.02)
    other = gearsim.simulate(_graded(6, seed=1), duration=0.02)
    assert np.array_equal(np.asarray(again.states), np.asarray(first.states))
    assert not np.array_equal(np.asarray(other.states), np.asarray(first.states))


def test_no_backlash_on_pitch_deviations_warns_and_names_the_iso_backlash():
    # without clearance a pair whose pitch deviation lifts its drive flank off is pressed onto
    # its back flank: at grade 7 the mesh runs jammed, with tensile mesh forces
    jammed = r"^backlash = 0\.0 with pitch deviations on the teeth: without clearance .* runs jammed"
    iso = (r"ISO/TR 10064-2 gives a minimum normal backlash of \(2/3\)\(0\.06 mm \+ 0\.0005 a \+ 0\.03 m\) = 9\.83e-05 m "
           r"for this pair \(a = 0\.055 m, m = 0\.002 m\): pass backlash = 4\.9e-05 \(the half gap, m\)$")
    with pytest.warns(ValidityWarning, match=jammed + ".*" + iso) as w:
        r = gearsim.simulate(_graded(7), duration=0.05)
    assert len(w) == 1 and w[0].filename == __file__
    assert r.back_contact and r.mesh_force.min() < 0
    with pytest.warns(ValidityWarning, match=jammed):
        gearsim.simulate_many([dict(system=_graded(7), duration=0.001)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # the suggested half gap: no back contact, the force never tensile
        r = gearsim.simulate(_graded(7), duration=0.05, backlash=4.9e-5)
        assert not r.back_contact and r.mesh_force.min() >= 0
        # profile deviations and runout open the drive flank alone or move every pair alike:
        # no pair is clamped, no warning at b = 0
        e = gearsim.ToothErrors(profile_slope=5e-6, profile_form=3e-6, runout=10e-6)
        s = gearsim.System.paper(pair=gearsim.GearPair(gearsim.Gear(25, errors=e, **COMMON),
                                                       gearsim.Gear(30, errors=e, **COMMON)))
        assert not gearsim.simulate(s, duration=0.02).back_contact
        relief = gearsim.ToothModification(tip_relief=10e-6, tip_relief_length=1e-3)
        gearsim.simulate(gearsim.System.paper(pair=_pair(relief, relief)), duration=0.002)
        gearsim.simulate(gearsim.System.paper(transmission_error=((1e-6, 1, 0.0),)), duration=0.002)
