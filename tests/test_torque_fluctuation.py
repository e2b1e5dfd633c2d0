"""Motor torque fluctuation (docs/dynamics.md §17): T_m = T_0 + sum A sin(2 pi f t + phi) with
the rigid-body start that keeps the drive line on the nominal rotation, the rigid response
against its closed form, the empty tuple bit for bit today's run, bad input and the warnings.

The closed forms below are written from the equations of §17, not from the kernel."""
import math
import warnings

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

PAPER = gearsim.System.paper()
FS = 20000.0
A, F = 2.0, 40.0  # N m, Hz
W = 2 * math.pi * F
PERIOD = round(FS / F)  # samples in one period of the fluctuation (500)


def total_inertia(s):
    """I_tot,p = I_m + I_p + rho^2 (I_g + I_l), referred to the pinion shaft (docs/dynamics.md §16)."""
    rho = s.pair.pinion.teeth / s.pair.wheel.teeth
    return s.motor_inertia + s.pinion_inertia + rho**2 * (s.wheel_inertia + s.load_inertia)


def rigid_angle(r):
    """The inertia-weighted angle q = [I_m phi_m + I_p phi_p + rho (I_g phi_g + I_l phi_l)] / I_tot,p,
    on which the couplings and the mesh force cancel (§17)."""
    s = r.system
    rho = s.pair.pinion.teeth / s.pair.wheel.teeth
    q = (s.motor_inertia * r.theta_m + s.pinion_inertia * r.theta_p
         + rho * (s.wheel_inertia * r.theta_g + s.load_inertia * r.theta_l))
    return q / total_inertia(s)


def period_mean_rates(angle):
    """The mean rate over each whole period of the fluctuation, from the angle: (phi(t_k + T) -
    phi(t_k)) / T is the time average of the rate. (The mean of the sampled rate is not: the
    stiffness jumps give the rate content at every mesh harmonic, and the 20th, at 20 kHz,
    folds onto 0 Hz at fs = 20 kHz, a bias of 0.044 rad/s in the paper system.)"""
    return np.diff(angle[::PERIOD]) * FS / PERIOD


def period_means(x):
    """Means of the samples of x over each whole period of the fluctuation."""
    n = x.size // PERIOD
    return x[: n * PERIOD].reshape(n, PERIOD).mean(axis=1)


def line(x, t, phase=0.0):
    """Least-squares (sin, cos) coefficients of the fluctuation's line in x (with a constant)."""
    basis = np.column_stack([np.sin(W * t + phase), np.cos(W * t + phase), np.ones_like(t)])
    (s, c, _), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return s, c


@pytest.fixture(scope="module")
def runs():
    ripple = PAPER.replace(torque_fluctuation=((A, F, 0.0),))
    base = gearsim.simulate(PAPER, duration=0.3, fs=FS)
    fixed = gearsim.simulate(ripple, duration=0.3, fs=FS)
    # the static start of the constant torque, given explicitly: used as given, so the rigid
    # mode starts from rest and drifts
    rest = gearsim.simulate(ripple, duration=0.3, fs=FS, initial_state=base.initial_state)
    return base, fixed, rest


def test_the_paper_numbers():
    i_tot = total_inertia(PAPER)
    assert i_tot == pytest.approx(7.660e-3, abs=5e-7)
    assert A / (i_tot * W) == pytest.approx(1.039, abs=5e-4)  # rad/s, the mean rate from rest
    assert 0.3 * A / (i_tot * W) == pytest.approx(0.31, abs=0.005)  # rad of drift after 0.3 s
    assert A / (i_tot * W**2) == pytest.approx(4.13e-3, abs=5e-6)  # rad, the angle amplitude


def test_the_mean_pinion_rate_over_whole_periods_is_zero(runs):
    base, fixed, _ = runs
    amplitude = A / (total_inertia(PAPER) * W)  # of the rigid rate oscillation, 1.039 rad/s
    # the oscillation is there (the mesh vibration, the same in both runs, taken out)...
    s, c = line(fixed.theta_p_vel - base.theta_p_vel, fixed.t)
    assert math.hypot(s, c) == pytest.approx(amplitude, rel=0.01) and c == pytest.approx(-amplitude, rel=0.01)
    # ...and has no mean. Over whole periods the rigid part of phi_p(t1) - phi_p(t0) is zero;
    # what is left is the change of the pinion's elastic deviation from the rigid motion,
    # at most about twice the coupling twist A (1 - I_m / I_tot) / k_c1 = 2e-5 rad (§17):
    # 4e-5 rad / 25 ms = 1.6e-3 rad/s, 0.15 % of the amplitude. The bound, 0.5 %, leaves room
    # for the load coupling's share; starting from rest gives 100 %.
    assert np.all(np.abs(period_mean_rates(fixed.theta_p)) < 0.005 * amplitude), period_mean_rates(fixed.theta_p)
    np.testing.assert_allclose(period_means(fixed.theta_p_vel - base.theta_p_vel), 0.0, atol=0.005 * amplitude)
    # the pinion angle does not drift: after each period it is where it started, but for the
    # settling of the static start that the constant-torque run has too (1.7e-5 rad)
    drift = fixed.theta_p[::PERIOD] - fixed.theta_p[0]
    assert np.all(np.abs(drift) < 1e-4), drift
    assert np.all(np.abs(drift - (base.theta_p[::PERIOD] - base.theta_p[0])) < 1e-6)


def test_starting_from_rest_drifts_as_the_closed_form_says(runs):
    base, fixed, rest = runs
    assert np.array_equal(rest.initial_state, base.initial_state)  # used as given
    mean_rate = A * math.cos(0.0) / (total_inertia(PAPER) * W)  # 1.039 rad/s
    np.testing.assert_allclose(period_mean_rates(rest.theta_p), mean_rate, rtol=0.005)
    # 0.31 rad ahead of the nominal angle after 0.3 s
    drift = rest.theta_p[::PERIOD] - rest.theta_p[0]
    np.testing.assert_allclose(drift[1:], mean_rate * rest.t[::PERIOD][1:], rtol=0.005)
    assert rest.theta_p[-1] - rest.theta_p[0] == pytest.approx(0.31, abs=0.005)
    # the default start differs from rest by the rigid rate only (phi = 0: no angle offset)
    rho = PAPER.pair.pinion.teeth / PAPER.pair.wheel.teeth
    delta = fixed.initial_state - base.initial_state
    np.testing.assert_allclose(delta[8:12], -mean_rate * np.array([1, 1, rho, rho]), rtol=1e-12)
    assert np.all(delta[:8] == 0) and np.all(delta[12:] == 0)


@pytest.mark.parametrize("phase", [0.0, 0.7, -2.5])
def test_the_rigid_response_is_the_closed_form(phase):
    # Below the first torsional mode (461 Hz, §12) the rigid coordinate q carries the whole
    # fluctuation: I_tot q'' = A sin(w t + phi) exactly (mu = 0, balanced load), so with the
    # rigid start q - q_static = -A sin(w t + phi) / (I_tot w^2), amplitude 4.13e-3 rad. The
    # couplings and the mesh cancel from q, so it holds to round-off (1e-14 measured).
    ripple = PAPER.replace(torque_fluctuation=((A, F, phase),))
    base = gearsim.simulate(PAPER, duration=0.05, fs=FS)
    r = gearsim.simulate(ripple, duration=0.05, fs=FS)
    amplitude = A / (total_inertia(PAPER) * W**2)
    expected = -amplitude * np.sin(W * r.t + phase)
    got = rigid_angle(r) - rigid_angle(base)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8 * amplitude)
    # the pinion alone follows it but for its elastic twist against q, of order
    # (f / 461 Hz)^2 = 0.8 % of the amplitude at most: fit the 40 Hz line over two periods
    s, c = line(r.theta_p - base.theta_p, r.t, phase)
    assert math.hypot(s, c) == pytest.approx(amplitude, rel=0.01)
    assert s == pytest.approx(-amplitude, rel=0.01) and abs(c) < 0.01 * amplitude


def test_two_harmonics_superpose():
    tf = ((A, F, 0.3), (0.5, 3 * F, 1.1))
    r = gearsim.simulate(PAPER.replace(torque_fluctuation=tf), duration=0.05, fs=FS)
    base = gearsim.simulate(PAPER, duration=0.05, fs=FS)
    i_tot = total_inertia(PAPER)
    expected = -sum(a * np.sin(2 * np.pi * f * r.t + p) / (i_tot * (2 * np.pi * f) ** 2) for a, f, p in tf)
    np.testing.assert_allclose(rigid_angle(r) - rigid_angle(base), expected, rtol=0, atol=1e-8)


def test_it_rides_on_a_speed_profile():
    # the feed-forward I_tot Omega' keeps the rigid mode on Theta(t); the fluctuation adds to it
    ramp = gearsim.SpeedProfile.ramp(1800, 2400, 0.05)
    ripple = PAPER.replace(torque_fluctuation=((A, F, 0.4),))
    base = gearsim.simulate(PAPER, duration=0.05, fs=FS, speed=ramp)
    r = gearsim.simulate(ripple, duration=0.05, fs=FS, speed=ramp)
    amplitude = A / (total_inertia(PAPER) * W**2)
    expected = -amplitude * np.sin(W * r.t + 0.4)
    np.testing.assert_allclose(rigid_angle(r) - rigid_angle(base), expected, rtol=0, atol=1e-6 * amplitude)
    # no drift on top of the run-up: the rate's mean over each period is ~0
    amplitude_rate = A / (total_inertia(PAPER) * W)
    assert np.all(np.abs(period_mean_rates(r.theta_p - base.theta_p)) < 0.005 * amplitude_rate)


@pytest.mark.parametrize("changes, kwargs", [
    ({}, {}),
    ({"friction_coefficient": 0.05, "backlash": 10e-6}, {}),
    ({"transmission_error": ((0.5e-6, 1, 0.3),)}, {}),  # the per-pair contact path
    ({}, {"speed": gearsim.SpeedProfile.ramp(1200, 2400, 0.05)}),  # 0.01 s would ask 2 x the motor torque
])
def test_no_fluctuation_is_todays_run_bit_for_bit(changes, kwargs):
    s = PAPER.replace(**changes)
    today = gearsim.simulate(s, duration=0.01, fs=FS, **kwargs)
    for tf in [(), [], ((0.0, F, 1.0),)]:
        r = gearsim.simulate(s.replace(torque_fluctuation=tf), duration=0.01, fs=FS, **kwargs)
        for name in ("states", "accelerations", "mesh_force", "initial_state"):
            assert np.array_equal(getattr(r, name), getattr(today, name)), (tf, name)
        assert r.stats == today.stats


def test_the_field_converts_round_trips_and_compares():
    s = PAPER.replace(torque_fluctuation=[[2, 40, 0], (np.float64(0.5), 80.0, -1.0)])
    assert s.torque_fluctuation == ((2.0, 40.0, 0.0), (0.5, 80.0, -1.0))
    assert all(type(x) is float for h in s.torque_fluctuation for x in h)
    back = gearsim.System.from_dict(s.to_dict())
    assert back == s and back.torque_fluctuation == s.torque_fluctuation
    assert s.to_dict()["torque_fluctuation"] == [[2.0, 40.0, 0.0], [0.5, 80.0, -1.0]]
    assert gearsim.System.paper().torque_fluctuation == ()
    assert s != PAPER
    # the explicit initial_state of a rerun is the start it had
    r = gearsim.simulate(s, duration=0.005)
    again = gearsim.simulate(s, duration=0.005, initial_state=r.initial_state)
    assert np.array_equal(again.states, r.states)


@pytest.mark.parametrize("tf, exc, match", [
    (((-1.0, 40.0, 0.0),), ParameterError,
     r"^torque_fluctuation amplitude = -1.0 is out of range: a finite number >= 0 \(N m; the phase gives the sign\)$"),
    (((math.nan, 40.0, 0.0),), ParameterError, "^torque_fluctuation amplitude = nan is out of range"),
    (((math.inf, 40.0, 0.0),), ParameterError, "^torque_fluctuation amplitude = inf is out of range"),
    (((2.0, 0.0, 0.0),), ParameterError, r"^torque_fluctuation frequency = 0.0 is out of range: a finite number > 0 \(Hz\)$"),
    (((2.0, -40.0, 0.0),), ParameterError, "^torque_fluctuation frequency = -40.0 is out of range"),
    (((2.0, math.inf, 0.0),), ParameterError, "^torque_fluctuation frequency = inf is out of range"),
    (((2.0, 40.0, math.nan),), ParameterError, r"^torque_fluctuation phase = nan is out of range: a finite number \(rad\)$"),
    (((2.0, 40.0, -math.inf),), ParameterError, "^torque_fluctuation phase = -inf is out of range"),
    (((2.0, 40.0, 0.0), (1.0, 2.0, 0.0), (1.0, -2.0, 0.0)), ParameterError, "^torque_fluctuation frequency = -2.0"),
    (((2.0, 40.0),), ParameterTypeError,
     r"^torque_fluctuation\[0\] must be an \(amplitude_Nm, frequency_Hz, phase_rad\) triple, got \(2.0, 40.0\)$"),
    (((2.0, 40.0, 0.0, 1.0),), ParameterTypeError, r"^torque_fluctuation\[0\] must be an \(amplitude_Nm, frequency_Hz"),
    (((2.0, 40.0, 0.0), 2.0), ParameterTypeError, r"^torque_fluctuation\[1\] must be an \(amplitude_Nm"),
    (("abc",), ParameterTypeError, r"^torque_fluctuation\[0\] must be an \(amplitude_Nm"),
    ((("2", 40.0, 0.0),), ParameterTypeError, r"^torque_fluctuation\[0\] amplitude must be a real number, got str"),
    (((2.0, None, 0.0),), ParameterTypeError, r"^torque_fluctuation\[0\] frequency must be a real number, got NoneType"),
    (((2.0, 40.0, True),), ParameterTypeError, r"^torque_fluctuation\[0\] phase must be a real number, got bool"),
    ((2.0, 40.0, 0.0), ParameterTypeError, r"^torque_fluctuation\[0\] must be an \(amplitude_Nm"),  # one triple, unwrapped
    (2.0, ParameterTypeError,
     r"^torque_fluctuation must be a sequence of \(amplitude_Nm, frequency_Hz, phase_rad\) triples, got float$"),
    ("2 N m", ParameterTypeError, "^torque_fluctuation must be a sequence"),
    (None, ParameterTypeError, "^torque_fluctuation must be a sequence"),
])
def test_bad_input_names_the_field(tf, exc, match):
    with pytest.raises(exc, match=match):
        gearsim.System.paper(torque_fluctuation=tf)
    assert issubclass(exc, ValueError if exc is ParameterError else TypeError)


def test_the_warnings_name_the_likely_slip():
    with pytest.warns(ValidityWarning) as w:
        gearsim.System.paper(torque_fluctuation=((2000.0, 40.0, 0.0),))  # 2 N m written in N mm
    # at the line that builds the system; such a ripple also swings the mesh position (below)
    assert [x.filename for x in w] == [__file__] * 2
    assert str(w[0].message).startswith("torque_fluctuation amplitude = 2000.0 N m is more than motor_torque = 20.0 N m: "
                                        "the motor torque reverses")
    assert str(w[1].message).startswith("torque_fluctuation swings the pinion by up to 4.13 rad")
    with pytest.warns(ValidityWarning, match=r"amplitudes add up to 24 N m, more than motor_torque = 20.0 N m"), \
            pytest.warns(ValidityWarning, match="swings the pinion"):
        gearsim.System.paper(torque_fluctuation=((12.0, 40.0, 0.0), (12.0, 80.0, 0.0)))
    # 40 Hz given in rad/s is 251 "Hz", fine; a 1000 Hz ripple written in rev/min is 60000 Hz
    with pytest.warns(ValidityWarning, match=r"torque_fluctuation frequency = 60000.0 Hz is more than 10 times the "
                                             r"mesh frequency \(1000 Hz\)"):
        gearsim.System.paper(torque_fluctuation=((2.0, 60000.0, 0.0),))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.System.paper(torque_fluctuation=((20.0, 400.0, 0.0), (0.0, 9990.0, 0.0)))  # within the bounds
        gearsim.System.paper(motor_torque=5.0, torque_fluctuation=((2.0, 2 * math.pi * 40.0, 0.0),))


def test_a_ripple_that_swings_the_mesh_position_warns():
    # a 23/61 pair (m = 3 mm, face 30 mm) at 150 N m and 1500 rpm: 15 N m at 25 Hz swings the
    # pinion by A / (I_tot,p w^2) = 0.0669 rad, 24.5 % of its mesh angle 2 pi / 23 = 0.2732 rad
    # (0.134 rad peak to peak measured in the run); the mesh would be frequency modulated
    body = dict(module=3e-3, face_width=30e-3)
    pair = gearsim.GearPair(gearsim.Gear(23, bore_radius=15e-3, **body), gearsim.Gear(61, bore_radius=30e-3, **body))
    s = gearsim.System.paper(pair=pair, pinion_rpm=1500.0).replace(motor_torque=150.0)
    i_tot = total_inertia(s)
    swing = 15.0 / (i_tot * (2 * math.pi * 25.0) ** 2)
    assert swing == pytest.approx(0.0669, abs=5e-5) and swing / (2 * math.pi / 23) == pytest.approx(0.245, abs=5e-4)
    # the speed profile that the mesh follows: the rigid rate ripple A / (I w), in rev/min
    rpm = 15.0 / (i_tot * 2 * math.pi * 25.0) * 30 / math.pi
    assert rpm == pytest.approx(100.3, abs=0.05)
    with pytest.warns(ValidityWarning, match=r"^torque_fluctuation swings the pinion by up to 0\.0669 rad about its "
                                             r"nominal rotation, 24\.5 % of the mesh angle 2 pi / 23 = 0\.2732 rad .*"
                                             r"the mesh position follows the nominal angle, not the actual one.*"
                                             r"pass speed=SpeedProfile\.sinusoidal\(1500, 100, 25\)") as w:
        ripple = s.replace(torque_fluctuation=((15.0, 25.0, 0.0),))
    assert len(w) == 1 and w[0].filename == __file__
    assert gearsim.SpeedProfile.sinusoidal(1500, 100, 25).kind == "sinusoidal"  # the suggestion is valid
    # the limit is 5 % of the mesh angle, on the sum of the harmonics' swings
    limit = 0.05 * (2 * math.pi / 23) * i_tot * (2 * math.pi * 25.0) ** 2  # 3.06 N m at 25 Hz
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.replace(torque_fluctuation=((0.999 * limit, 25.0, 0.0),))
        s.replace(torque_fluctuation=((0.5 * limit, 25.0, 0.0), (0.49 * limit * 4, 50.0, 1.0)))
        ripple.replace(torque_fluctuation=((15.0, 250.0, 0.0),))  # ten times the frequency: 0.245 %
    with pytest.warns(ValidityWarning, match=r"swings the pinion by up to 0\.0137 rad about its nominal rotation, 5\.01 %"):
        s.replace(torque_fluctuation=((1.002 * limit, 25.0, 0.0),))
    with pytest.warns(ValidityWarning, match=r"5\.01 %"):
        s.replace(torque_fluctuation=((0.5 * limit, 25.0, 0.0), (0.502 * limit * 4, 50.0, 1.0)))
