"""Speed profiles (docs/dynamics.md §16): the nominal angle against independent closed forms,
its exact inverse, constant speed bit for bit today's record, a run-up whose mesh line
follows the speed, the feed-forward, the tachometer, and bad input."""
import math
import re
import warnings

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

W = 2 * math.pi / 60  # rad/s per rev/min
PAPER = gearsim.System.paper()


# --- independent closed forms (docs/dynamics.md §16), written from the formulas -----------

def ramp_theta(t, n0, n1, T):
    w0, w1 = n0 * W, n1 * W
    t = np.asarray(t, dtype=float)
    inside = w0 * t + (w1 - w0) * t**2 / (2 * T)
    after = (w0 + w1) * T / 2 + w1 * (t - T)
    return np.where(t <= T, inside, after)


def sine_theta(t, n, dn, f):
    t = np.asarray(t, dtype=float)
    return n * W * t + dn * W * (1 - np.cos(2 * np.pi * f * t)) / (2 * np.pi * f)


def test_spec_test_vectors():
    ramp = gearsim.SpeedProfile.ramp(600, 2400, 1.0)
    assert abs(ramp.angle(1.0) - 50 * math.pi) <= 1e-12 * 50 * math.pi
    sine = gearsim.SpeedProfile.sinusoidal(2400, 240, 2.0)
    # 62.832 + 4.000 rad: 80 pi x 0.25 s plus 8 pi (1 - cos pi) / (4 pi)
    assert abs(sine.angle(0.25) - (20 * math.pi + 4.0)) <= 1e-12 * 66.832
    assert round(20 * math.pi, 3) == 62.832


@pytest.mark.parametrize("profile, theta", [
    (gearsim.SpeedProfile.ramp(600, 2400, 1.0), lambda t: ramp_theta(t, 600, 2400, 1.0)),
    (gearsim.SpeedProfile.ramp(3000, 1000, 0.3), lambda t: ramp_theta(t, 3000, 1000, 0.3)),
    (gearsim.SpeedProfile.sinusoidal(2400, 240, 2.0), lambda t: sine_theta(t, 2400, 240, 2.0)),
    (gearsim.SpeedProfile.sinusoidal(1000, 900, 13.0), lambda t: sine_theta(t, 1000, 900, 13.0)),
    (gearsim.SpeedProfile.table([0, 1.0, 2.0], [600, 2400, 2400]), lambda t: ramp_theta(t, 600, 2400, 1.0)),
    (gearsim.SpeedProfile.constant(2400), lambda t: 2400 * W * np.asarray(t)),
])
def test_angle_matches_the_closed_form_and_inverts(profile, theta):
    t = np.linspace(1e-3, 2.5, 2001)
    got, want = profile.angle(t), theta(t)
    # both sides are a few roundings of O(1) terms: 1e-12 relative is 4500 ulps of slack
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=0)
    # the inverse: targets k (2 pi / 25), each from k
    x = np.arange(1, 5000) * (2 * np.pi / 25)
    x = x[x <= want[-1]]
    back = profile.angle(profile.time_at(x))
    np.testing.assert_allclose(back, x, rtol=1e-12, atol=0)


def test_table_between_knots_is_quadratic_and_holds_the_last_speed():
    p = gearsim.SpeedProfile.table(np.array([0.0, 0.5, 1.5]), [1000, 2000, 500])
    w = np.array([1000, 2000, 500]) * W
    theta_knots = [0.0, 0.25 * (w[0] + w[1]), 0.25 * (w[0] + w[1]) + 0.5 * (w[1] + w[2])]
    np.testing.assert_allclose(p.angle([0.0, 0.5, 1.5]), theta_knots, rtol=1e-14)
    assert p.omega(3.0) == pytest.approx(500 * W, rel=1e-15)
    assert p.angle(2.5) == pytest.approx(theta_knots[2] + w[2], rel=1e-14)
    assert p.max_rpm == 2000 and p.initial_rpm == pytest.approx(1000, rel=1e-15)


def _same_record(a, b):
    for name in ("t", "states", "accelerations", "mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.stats == b.stats


@pytest.mark.parametrize("system, kw", [
    (PAPER, {}),
    (PAPER, {"friction": 0.06, "backlash": 5e-6}),
    # per-pair contact path (contact.rs boundaries)
    (PAPER.replace(transmission_error=((0.5e-6, 1, 0.3),)), {}),
])
def test_constant_speed_is_todays_record_bit_for_bit(system, kw):
    base = gearsim.simulate(system, duration=0.01, **kw)
    none = gearsim.simulate(system, duration=0.01, speed=None, **kw)
    const = gearsim.simulate(system, duration=0.01, speed=gearsim.SpeedProfile.constant(system.pinion_rpm), **kw)
    _same_record(base, none)
    _same_record(base, const)
    # the nominal angle of a constant-speed record is Omega t
    assert np.array_equal(base.pinion_angle, system.pinion_speed * base.t)


@pytest.fixture(scope="module")
def run_up():
    profile = gearsim.SpeedProfile.ramp(1200, 2400, 0.2)
    r = gearsim.simulate(PAPER, duration=0.25, fs=40000.0, speed=profile)
    return profile, r


def test_run_up_mesh_line_follows_the_speed(run_up):
    """STFT ridge of the y_p acceleration through the run-up: Hann windows of 40 ms (hop
    10 ms), zero-padded 64x, the peak within +-15 % of the expected mesh frequency refined by a
    parabola through the log magnitudes. Within a window the chirp is linear to first order
    and a symmetric window centres its peak on the window-centre frequency, so the ridge reads
    Z1 Omega(t_c) / 2 pi; windows straddling the ramp's end (a kink) and the first 20 ms (start
    transient) are left out.

    The acceleration is taken as the y_p velocity's increment over each sample period times
    fs, the acceleration averaged over the period (an integrating sensor): point samples of
    y_p'' alias the mesh harmonics above fs/2 into the band, since y_p'' jumps at every pair
    change and its harmonics decay only as 1/n (docs/integrator.md §8); at constant speed the
    aliases land on mesh harmonics, but during a ramp they sweep across the mesh line (with
    point samples the ridge is off by up to 9 % even at fs = 1 MHz). The period average
    decays as 1/n^2 and leaves the mesh line on top.

    Measured: at most 0.19 % off during the ramp, 0.01 % on the hold; the remaining error is
    the interference of the start transient's torsional lines."""
    profile, r = run_up
    fs = r.fs
    x = np.diff(r.y_p_vel) * fs
    t = r.t[:-1] + 0.5 / fs
    n = int(0.040 * fs)
    win = np.hanning(n)
    nfft = 64 * n
    freqs = np.fft.rfftfreq(nfft, 1 / fs)
    errors = []
    for start in range(int(0.02 * fs), len(x) - n, n // 4):
        if t[start] < 0.2 < t[start + n - 1]:
            continue
        seg = x[start:start + n]
        spec = np.abs(np.fft.rfft((seg - seg.mean()) * win, nfft))
        tc = t[start] + (n - 1) / (2 * fs)
        expected = 25 * profile.omega(tc) / (2 * np.pi)
        band = np.flatnonzero(np.abs(freqs - expected) < 0.15 * expected)
        i = band[np.argmax(spec[band])]
        a, b, c = np.log(spec[i - 1:i + 2])
        peak = freqs[i] + 0.5 * (a - c) / (a - 2 * b + c) * (freqs[1] - freqs[0])
        errors.append(abs(peak / expected - 1))
    errors = np.array(errors)
    assert len(errors) >= 16
    assert errors.max() < 0.005, errors.max()
    # a constant-speed mesh line would be off by up to 50 % here: the test can fail
    assert 25 * profile.omega(0.2) / (2 * np.pi) == pytest.approx(1000.0)


def test_feed_forward_keeps_the_rigid_mode_on_the_nominal_rotation(run_up):
    """With the motor's feed-forward I_tot,p Omega' the rigid mode has no net torque: phi_p
    stays bounded and its mean rate over whole mesh periods is its elastic change over the
    window divided by the window. The elastic part is of the order of the static mesh
    deflection over the base radius, N / (K R_bp) = 940 N / (3.8e8 N/m x 23.5 mm) ~ 1e-4 rad
    (the ramp adds 3-9 % to N), so over the 0.2 s ramp the mean rate is below
    2 x 1e-4 rad / 0.2 s = 1e-3 rad/s (measured 3e-5 rad/s, phi_p within 5e-5 rad). Without
    the feed-forward the pinion would lag by Omega' t^2 / 2, a mean rate of -Omega' T / 2 =
    -63 rad/s."""
    profile, r = run_up
    acc = (profile.omega(0.1) - profile.omega(0.0)) / 0.1
    assert acc == pytest.approx(1200 * W / 0.2, rel=1e-12)
    theta = r.pinion_angle
    mesh_angle = 2 * np.pi / 25
    # whole mesh periods within the ramp, from the first sample to the last before 0.2 s
    k = np.floor(theta / mesh_angle)
    inside = r.t <= 0.2
    i0 = 0
    i1 = np.flatnonzero(inside & (k < k[inside].max()))[-1]
    mean_rate = np.mean(r.theta_p_vel[i0:i1 + 1])
    assert abs(mean_rate) < 1e-3, mean_rate
    assert np.ptp(r.theta_p) < 2e-4
    assert acc * 0.2 / 2 > 6e4 * 1e-3  # the bound is 6e4 times below the drift it guards against


@pytest.mark.parametrize("system", [PAPER, PAPER.replace(transmission_error=((0.3e-6, 1, 0.0),))])
def test_stiffness_jumps_at_the_inverse_of_the_nominal_angle(system):
    """Pairs enter at Theta = k 2 pi / Z1 and leave at (k + frac(eps)) 2 pi / Z1 (docs/integrator.md
    §5): every jump of the sampled K lies between the two samples around a predicted time, and
    every predicted time in the record has its jump (aggregate and per-pair paths)."""
    profile = gearsim.SpeedProfile.sinusoidal(1800, 900, 15.0)
    # a steep swing on purpose (many jumps at unevenly spaced times): 1.4 x the motor torque
    with pytest.warns(ValidityWarning, match="nominal mesh force reverses"):
        r = gearsim.simulate(system, duration=0.05, fs=40000.0, speed=profile, outputs=("mesh_stiffness",))
    eps = system.pair.contact_ratio
    mesh = 2 * np.pi / 25
    last = profile.angle(r.t[-1]) / mesh
    k = np.arange(0, int(last) + 1)
    predicted = np.sort(np.concatenate([profile.time_at(k * mesh), profile.time_at((k + eps % 1) * mesh)]))
    predicted = predicted[(predicted > r.t[0]) & (predicted <= r.t[-1])]
    dk = np.abs(np.diff(r.mesh_stiffness))
    jumps = np.flatnonzero(dk > 0.2 * dk.max())
    # the interval (t_i, t_i+1] of each jump holds exactly one predicted time
    slot = np.searchsorted(r.t, predicted, side="left") - 1
    assert np.array_equal(np.unique(slot), jumps)
    assert len(jumps) == len(predicted) > 50


def test_tachometer_pulses_are_exact_roots(run_up):
    profile, r = run_up
    for ppr, shaft, per in [(1, "pinion", 2 * np.pi), (60, "pinion", 2 * np.pi / 60), (4, "wheel", 2 * np.pi / 4)]:
        pulses = r.tachometer(ppr, shaft=shaft)
        rho = 25 / 30 if shaft == "wheel" else 1.0
        j = np.arange(len(pulses))
        np.testing.assert_allclose(rho * profile.angle(pulses), j * per, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(rho * ramp_theta(pulses, 1200, 2400, 0.2), j * per, rtol=1e-12, atol=1e-12)
        assert pulses[0] == 0.0 and pulses[-1] <= r.t[-1]
        # the next pulse would lie beyond the record
        assert rho * profile.angle(r.t[-1]) < (len(pulses)) * per
    # 0.2 s ramp 20 -> 40 rev/s: 6 revolutions, then 40 rev/s: pulses at 0.2 s and 0.225 s; the
    # one at 0.25 s is a sample period past the record's last sample
    assert len(r.tachometer()) == 8 and r.tachometer()[-1] == pytest.approx(0.225, rel=1e-14)
    np.testing.assert_allclose(r.pinion_angle, ramp_theta(r.t, 1200, 2400, 0.2), rtol=1e-12, atol=1e-15)


def test_constant_speed_tachometer_and_round_trip(tmp_path):
    sine = gearsim.SpeedProfile.sinusoidal(2400, 240, 20.0)
    r = gearsim.simulate(PAPER, duration=0.03, speed=sine, outputs=("y_p_acc",))
    back = gearsim.load(r.save(tmp_path / "run.npz"))
    assert back.speed == sine
    assert back.rerun_arguments()["speed"] == sine
    assert r.to_dict()["speed"] == sine.to_dict()
    again = gearsim.simulate(**back.rerun_arguments())
    assert np.array_equal(again.y_p_acc, r.y_p_acc)
    pulses = r.tachometer(100)
    np.testing.assert_allclose(sine_theta(pulses, 2400, 240, 20.0), np.arange(len(pulses)) * 2 * np.pi / 100,
                               rtol=1e-12, atol=1e-12)
    plain = gearsim.simulate(PAPER, duration=0.1)
    assert plain.speed is None and plain.to_dict()["speed"] is None
    np.testing.assert_allclose(plain.tachometer(2), [0, 0.0125, 0.025, 0.0375, 0.05, 0.0625, 0.075, 0.0875],
                               rtol=1e-14, atol=0)


@pytest.mark.parametrize("build, name", [
    (lambda: gearsim.SpeedProfile.constant(0), "rpm = 0.0"),
    (lambda: gearsim.SpeedProfile.constant(-100), "rpm = -100.0"),
    (lambda: gearsim.SpeedProfile.constant(math.nan), "rpm = nan"),
    (lambda: gearsim.SpeedProfile.ramp(600, 0, 1.0), "end_rpm = 0.0"),
    (lambda: gearsim.SpeedProfile.ramp(-1, 600, 1.0), "start_rpm = -1.0"),
    (lambda: gearsim.SpeedProfile.ramp(600, 1200, 0.0), "duration = 0.0"),
    (lambda: gearsim.SpeedProfile.ramp(600, 1200, math.inf), "duration = inf"),
    (lambda: gearsim.SpeedProfile.sinusoidal(2400, 2400, 2.0), "amplitude_rpm = 2400.0"),
    (lambda: gearsim.SpeedProfile.sinusoidal(2400, -1, 2.0), "amplitude_rpm = -1.0"),
    (lambda: gearsim.SpeedProfile.sinusoidal(0, 0, 2.0), "mean_rpm = 0.0"),
    (lambda: gearsim.SpeedProfile.sinusoidal(2400, 100, 0.0), "frequency = 0.0"),
    (lambda: gearsim.SpeedProfile.sinusoidal(2400, 100, math.nan), "frequency = nan"),
    (lambda: gearsim.SpeedProfile.table([0, 0.1, 0.1], [600, 900, 1200]), "times = 0.1"),
    (lambda: gearsim.SpeedProfile.table([0, 0.2, 0.1], [600, 900, 1200]), "times = 0.1"),
    (lambda: gearsim.SpeedProfile.table([0.1, 0.2], [600, 900]), "times = 0.1"),
    (lambda: gearsim.SpeedProfile.table([0, 0.1], [600, 0]), "rpm = 0.0"),
    (lambda: gearsim.SpeedProfile.table([0, 0.1], [600, -5]), "rpm = -5.0"),
    (lambda: gearsim.SpeedProfile.table([0, math.nan], [600, 900]), "times = nan"),
    (lambda: gearsim.SpeedProfile.table([0, 0.1, 0.2], [600, 900]), "times = 3"),
])
def test_bad_profiles_name_the_parameter(build, name):
    with pytest.raises(ParameterError, match=f"^{name}.* is out of range" if "=" in name else name):
        build()


@pytest.mark.parametrize("build, name", [
    (lambda: gearsim.SpeedProfile.constant("2400"), "rpm"),
    (lambda: gearsim.SpeedProfile.ramp(600, None, 1.0), "end_rpm"),
    (lambda: gearsim.SpeedProfile.ramp(600, 900, True), "duration"),
    (lambda: gearsim.SpeedProfile.sinusoidal(2400, 10, "2"), "frequency"),
    (lambda: gearsim.SpeedProfile.table("0 1", [600, 900]), "times"),
    (lambda: gearsim.SpeedProfile.table([0, 1], 600), "rpm"),
    (lambda: gearsim.SpeedProfile.table([0, 1], [600, "900"]), "rpm"),
    (lambda: gearsim.simulate(PAPER, duration=0.001, speed=2400), "speed"),
])
def test_wrong_types_name_the_parameter(build, name):
    with pytest.raises(ParameterTypeError, match=f"^{name} must be"):
        build()


def test_unknown_kind_and_sampling_of_the_fastest_mesh():
    with pytest.raises(ParameterError, match="kind = 'spiral'"):
        gearsim.SpeedProfile("spiral", (100.0,))
    # a run-up to 6000 rev/min meshes at 2500 Hz: 4 kHz sampling is too slow
    with pytest.raises(ParameterError, match="fs = 4000.0 is out of range"):
        gearsim.simulate(PAPER, duration=0.01, fs=4000.0, speed=gearsim.SpeedProfile.ramp(600, 6000, 1.0))


# --- the Response's system at the profile's speed, and the inertial-torque warning ---------

def test_the_response_system_carries_the_profile_start_speed(tmp_path):
    """The run ignores system.pinion_speed under a profile; Response.system reports the speed
    at t = 0 (mesh frequency, rotation frequencies), and the record reruns bit for bit."""
    s = PAPER.replace(pinion_rpm=1500.0)
    ramp = gearsim.SpeedProfile.ramp(600, 3000, 2.0)
    r = gearsim.simulate(s, duration=0.02, speed=ramp)
    assert r.system.pinion_speed == 600 * W and r.system.mesh_frequency == pytest.approx(250.0, rel=1e-14)
    assert r.system.replace(pinion_rpm=1500.0) == s  # nothing else changed
    at_600 = gearsim.simulate(PAPER.replace(pinion_rpm=600.0), duration=0.02, speed=ramp)
    assert np.array_equal(r.states, at_600.states) and r.system == at_600.system
    back = gearsim.load(r.save(tmp_path / "ramp.npz"))
    assert back.system == r.system and np.array_equal(back.states, r.states)
    again = gearsim.simulate(**back.rerun_arguments())
    assert np.array_equal(again.states, r.states) and np.array_equal(again.mesh_force, r.mesh_force)
    # a constant profile at another speed is that speed: the system says so
    c = gearsim.simulate(s, duration=0.02, speed=gearsim.SpeedProfile.constant(3000))
    plain = gearsim.simulate(PAPER.replace(pinion_rpm=3000.0), duration=0.02)
    assert c.system == plain.system and c.system.mesh_frequency == 1250.0
    assert np.array_equal(c.states, plain.states)
    # simulate_many returns the same records and systems; without a profile the system is the input
    (many,) = gearsim.simulate_many([dict(system=s, duration=0.02, speed=ramp)])
    assert many.system == r.system and np.array_equal(many.states, r.states)
    assert gearsim.simulate(s, duration=0.002).system is s


def steepest(profile):
    """|dOmega/dt| at its largest (rad/s^2), from the speed on a fine grid."""
    t = np.linspace(0.0, 0.2, 200001)
    return float(np.max(np.abs(np.diff(profile.omega(t)) / np.diff(t))))


WHEEL_SIDE = (25 / 30) ** 2 * (PAPER.wheel_inertia + PAPER.load_inertia)  # kg m^2 at the pinion


@pytest.mark.parametrize("profile", [
    gearsim.SpeedProfile.ramp(600, 3000, 0.05),
    gearsim.SpeedProfile.sinusoidal(2400, 600, 10.0),
    gearsim.SpeedProfile.table([0, 0.01, 0.05], [2400, 2500, 900]),
])
def test_the_steepest_rate_is_the_profile_s(profile):
    # at a motor torque of 1e-6 N m every profile warns, naming the steepest rate (4 digits)
    with pytest.warns(ValidityWarning, match="mesh force reverses") as record:
        gearsim.simulate(PAPER.replace(motor_torque=1e-6), duration=0.002, fs=40000.0, speed=profile, outputs=("y_p",))
    (rate,) = [float(re.search(r"at up to (\S+) rad/s\^2", str(w.message)).group(1)) for w in record
               if "mesh force reverses" in str(w.message)]
    # 4 significant digits printed: within 5e-4 relative of the closed form; the finite
    # differences on the 1 us grid agree with it to about 1e-6
    assert rate == pytest.approx(steepest(profile), rel=6e-4)


def test_a_profile_asking_more_torque_than_the_motor_warns_naming_the_numbers():
    # the trial's sinusoid: 1.316e5 rad/s^2, 430 N m on the wheel side, 21.5 x the 20 N m
    sine = gearsim.SpeedProfile.sinusoidal(1500, 200, 1000.0)
    torque = WHEEL_SIDE * 2 * np.pi * 1000 * 200 * W
    with pytest.warns(ValidityWarning) as record:
        gearsim.simulate(PAPER, duration=0.002, fs=100000.0, speed=sine, outputs=("y_p",))
    (message,) = [str(w.message) for w in record]
    assert message.startswith("speed (the SpeedProfile) changes the speed at up to 1.316e+05 rad/s^2")
    assert f"{torque:.4g} N m" in message and f"{torque / 20:.3g} times motor_torque = 20.0 N m" in message
    assert "mesh force reverses" in message and "1008 N m" in message  # the motor's feed-forward, I_tot x rate
    # simulate_many (and the sweep, through the same preparation) meets the same check
    with pytest.warns(ValidityWarning, match="mesh force reverses"):
        gearsim.simulate_many([dict(system=PAPER, duration=0.002, fs=100000.0, speed=sine, outputs=("y_p",))])


@pytest.mark.parametrize("factor, warns", [(0.99, False), (1.01, True)])
def test_the_warning_starts_at_the_motor_torque(factor, warns):
    # a ramp whose wheel side needs factor x the motor torque; a heavier motor torque moves the bound
    rate = factor * PAPER.motor_torque / WHEEL_SIDE
    ramp = gearsim.SpeedProfile.ramp(1200, 1200 + rate * 0.05 / W, 0.05)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        gearsim.simulate(PAPER, duration=0.002, fs=40000.0, speed=ramp, outputs=("y_p",))
        gearsim.simulate(PAPER.replace(motor_torque=2 * PAPER.motor_torque), duration=0.002, fs=40000.0, speed=ramp,
                         outputs=("y_p",))
    assert [issubclass(w.category, ValidityWarning) for w in record] == ([True] if warns else [])
    # falling at the same rate is as implausible as rising
    down = gearsim.SpeedProfile.ramp(ramp.rpm[1], 1200, 0.05)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        gearsim.simulate(PAPER, duration=0.002, fs=40000.0, speed=down, outputs=("y_p",))
    assert len(record) == int(warns)
