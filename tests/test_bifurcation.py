"""Poincaré sections and bifurcation diagrams (docs/dynamics.md §20): exact section samples,
period 1 where the model is linear, the period-doubling window of a lightly damped pair with
backlash and a transmission error."""

import math

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

PAPER = gearsim.System.paper()
# zeta = 0.01, 20 um of half backlash, a 5 um mesh-order transmission error: period 2 from 42
# to 50 krpm (measured on a 1 krpm grid; 41 krpm does not settle in 600 mesh periods)
DOUBLING = gearsim.System.paper(mesh_damping_ratio=0.01, backlash=20e-6, transmission_error=((5e-6, 1, 0.0),))


def test_the_section_takes_the_samples_at_whole_mesh_periods():
    fm = PAPER.pair.mesh_frequency(2400.0)
    r = gearsim.simulate(PAPER, duration=0.02, fs=16 * fm, transient=0.03)
    p = gearsim.poincare(r)
    # t = k / f_m exactly (the transient is 30 mesh periods), every 16th sample
    np.testing.assert_allclose(p.t * fm, np.round(p.t * fm), atol=1e-9)
    np.testing.assert_array_equal(p.dte, r.dte[::16])
    rp, rg = PAPER.pair.pinion.base_radius, PAPER.pair.wheel.base_radius
    rate = rp * r.theta_p_vel - rg * r.theta_g_vel - r.y_p_vel + r.y_g_vel
    np.testing.assert_array_equal(p.dte_rate, rate[::16])
    assert p.detected_period() == 1
    # a pinion revolution: every 25th mesh period
    with pytest.raises(ParameterError, match="holds no whole section period"):
        gearsim.poincare(r, "revolution")   # 0.03-0.05 s: the next revolution starts at 0.05 s
    r = gearsim.simulate(PAPER, duration=0.05, fs=16 * fm, transient=0.05)
    rev = gearsim.poincare(r, "revolution")
    assert rev.period == 25 and np.array_equal(rev.dte, r.dte[::400]) and rev.dte.size == 2


def test_homogeneous_in_the_torque_where_the_teeth_touch():
    b = gearsim.bifurcation(PAPER, "motor_torque", [10.0, 20.0, 40.0], record=8, settle=200)
    assert b.detected_periods() == [1, 1, 1]
    # forces, the balanced load and the deflection all scale with the torque (docs/dynamics.md §19)
    np.testing.assert_allclose(b.points[:, 0] / b.points[1, 0], [0.5, 1.0, 2.0], rtol=1e-6)


def test_period_doubling_window():
    b = gearsim.bifurcation(DOUBLING, "pinion_rpm", [38000.0, 45000.0, 55000.0], record=32, settle=600)
    assert b.detected_periods(1e-8) == [1, 2, 1]
    # the two points of the period-2 orbit are 2.8 um apart
    p2 = b.points[1]
    assert abs(p2[0] - p2[1]) > 1e-6 and np.allclose(p2[::2], p2[0], rtol=1e-4, atol=0)
    # continuing the state along the grid settles onto the same orbits here
    s = gearsim.bifurcation(DOUBLING, "pinion_rpm", [38000.0, 45000.0, 55000.0], record=32, settle=600,
                            mode="sweep", progress=False)
    assert s.detected_periods(1e-8) == [1, 2, 1]
    assert {round(x * 1e6, 2) for x in s.points[1]} == {round(x * 1e6, 2) for x in p2}


def test_exports():
    b = gearsim.bifurcation(PAPER, "mesh_damping_ratio", [0.05, 0.07], record=4, settle=100)
    da = b.to_xarray()
    assert da.dims == ("mesh_damping_ratio", "section") and da.attrs["units"] == "m"
    assert b.to_dict()["parameter"] == "mesh_damping_ratio"
    fm = PAPER.pair.mesh_frequency(2400.0)
    p = gearsim.poincare(gearsim.simulate(PAPER, duration=0.01, fs=8 * fm))
    assert set(p.to_dict()) == {"t", "dte", "dte_rate", "period"}


def test_bad_input():
    fm = PAPER.pair.mesh_frequency(2400.0)
    r = gearsim.simulate(PAPER, duration=0.01, fs=20500.0)
    with pytest.raises(ParameterError, match=r"fs = 20500.0 Hz is not a whole multiple of the section frequency 1000.0 Hz"):
        gearsim.poincare(r)
    with pytest.raises(ParameterTypeError, match="response must be a gearsim.Response"):
        gearsim.poincare(r.dte)
    ok = gearsim.simulate(PAPER, duration=0.01, fs=8 * fm)
    with pytest.raises(ParameterError, match="period = 'hunting' is out of range"):
        gearsim.poincare(ok, "hunting")
    with pytest.raises(ParameterError, match="period"):
        gearsim.poincare(ok, 0)
    ramp = gearsim.simulate(PAPER, duration=0.01, fs=8 * fm, speed=gearsim.SpeedProfile.ramp(2400.0, 2600.0, 0.01))
    with pytest.raises(ParameterError, match="a constant-speed record"):
        gearsim.poincare(ramp)
    with pytest.raises(ParameterError, match="parameter"):
        gearsim.bifurcation(PAPER, "stiffness", [1.0])
    with pytest.raises(ParameterError, match="values = .* is out of range: a 1-D array of at least one finite value"):
        gearsim.bifurcation(PAPER, "motor_torque", [])
    with pytest.raises(ParameterError, match="mode"):
        gearsim.bifurcation(PAPER, "motor_torque", [10.0], mode="both")
    for name in ("settle", "record", "samples_per_mesh"):
        with pytest.raises(ParameterError, match=name):
            gearsim.bifurcation(PAPER, "motor_torque", [10.0], **{name: 0})
    with pytest.raises(ParameterError, match=r"tolerance = 0.0 is out of range: a tolerance > 0 \(m\)"):
        gearsim.poincare(ok).detected_period(0.0)
    assert math.isfinite(gearsim.poincare(ok).dte[0])
