"""Order tracking, the order spectrum, TSA from tachometer pulses and the speed without a
tachometer, against references written here from the equations (docs/signal.md §19-20).

The error bounds come from the interpolation kernel's stated accuracy: a Kaiser window with
beta = 10 has a stop-band attenuation A_s = beta / 0.1102 + 8.7 = 99.4 dB and a pass-band
ripple of the same size, delta = 10^(-A_s / 20) = 1.07e-5 (Kaiser's design rule), so a line
inside the pass band is reproduced to delta and a line in the stop band leaks at most delta.
"""

import numpy as np
import pytest

import gearsim
from gearsim.errors import MemoryLimitError, ParameterError, ParameterTypeError

FS = 20000.0
BETA = 10.0
DELTA = 10 ** (-(BETA / 0.1102 + 8.7) / 20)  # the kernel's ripple and leakage, 1.07e-5


def run_up(duration=4.0, f0=20.0, f1=40.0):
    """theta(t) = f0 t + (f1 - f0) t^2 / (2 duration) rev, its speed (rpm) and the sample times."""
    t = np.arange(int(duration * FS)) / FS
    a = (f1 - f0) / duration
    return t, f0 * t + a * t**2 / 2, 60 * (f0 + a * t)


def pulse_times(f0, a, revolutions):
    """Exact 1-ppr pulses of theta = f0 t + a t^2 / 2: t_j = 2 j / (f0 + sqrt(f0^2 + 2 a j)), the
    root without cancellation."""
    j = np.arange(revolutions)
    return 2 * j / (f0 + np.sqrt(f0**2 + 2 * a * j))


def two_orders(theta):
    return np.cos(2 * np.pi * 25 * theta) + 0.5 * np.cos(2 * np.pi * 50 * theta + 0.3)


def test_run_up_order_25_holds_the_energy_of_orders_20_to_30():
    # 4 s, shaft 20 -> 40 Hz, the exact speed, 256 samples per revolution (spec'd case): the
    # issue asks > 90 % of the energy of orders 20-30 within 24.5-25.5 and the peak within 0.05
    t, theta, rpm = run_up()
    tracked = gearsim.order_track(two_orders(theta), FS, speed=rpm, samples_per_revolution=256)
    s = gearsim.order_spectrum(tracked)
    e = s.amplitude**2
    band = (s.order >= 20) & (s.order <= 30)
    near = (s.order >= 24.5) & (s.order <= 25.5)
    assert e[near].sum() / e[band].sum() > 0.9
    assert abs(s.order[band][np.argmax(e[band])] - 25.0) < 0.05
    assert s.revolutions == tracked.whole_revolutions().shape[0] and s.order[1] == pytest.approx(1 / s.revolutions)
    # whole revolutions on exact orders: the Hann window reads the line's amplitude
    assert s.at(25.0) == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("spr", [None, 512])
def test_interpolation_error_against_the_exact_angle_samples(spr):
    # None: the default spr = ceil(fs / 20 Hz) = 1000, cut-off 0.45 fs everywhere (polyphase
    # table); 512: a cut-off 256 f_r - 995 Hz that follows the speed, whose pass band (up to
    # 256 f_r - 1990 Hz) still holds order 50 at every speed. Both lines are in the pass band,
    # so the relative RMS error is bounded by the kernel's ripple DELTA.
    t, theta, rpm = run_up()
    tr = gearsim.order_track(two_orders(theta), FS, speed=rpm, samples_per_revolution=spr)
    assert tr.samples_per_revolution == (1000 if spr is None else 512)
    exact = two_orders(tr.angle / (2 * np.pi))
    rel = np.sqrt(np.mean((tr.values - exact) ** 2) / np.mean(exact**2))
    assert rel < DELTA, rel
    # the time of each step is the inverse of the angle model: t = (-f0 + sqrt(f0^2 + 2 a theta)) / a
    theta_k = tr.angle / (2 * np.pi)
    np.testing.assert_allclose(tr.time, 2 * theta_k / (20 + np.sqrt(400 + 10 * theta_k)), rtol=0, atol=1e-12)
    # the grid starts from angle 0: each step an exact multiple of 2 pi / spr
    assert tr.first >= 1 and np.all(np.diff(tr.angle) > 0)
    assert tr.min_cutoff == pytest.approx(0.45 * FS if spr is None else 256 * 20.0 - 995.3, rel=1e-3)


def test_the_cut_off_keeps_aliases_below_the_stop_band():
    # 20 Hz shaft, 256 samples/rev (Nyquist order 128 = 2560 Hz), a 3000 Hz tone that would alias
    # onto order 256 - 150 = 106: the cut-off 2560 - 995 Hz puts 3000 Hz in the stop band, so it
    # leaks at most DELTA of its amplitude 0.5; order 25 stays in the pass band (to DELTA).
    t = np.arange(int(3.0 * FS)) / FS
    x = np.cos(2 * np.pi * 25 * 20 * t) + 0.5 * np.cos(2 * np.pi * 3000 * t)
    s = gearsim.order_spectrum(gearsim.order_track(x, FS, speed=np.full(t.size, 1200.0), samples_per_revolution=256),
                               window="rectangular")
    assert s.at(106.0) < 0.5 * DELTA
    assert s.at(25.0) == pytest.approx(1.0, abs=DELTA)


def test_pulses_give_the_angle_of_the_speed_array():
    # the not-a-knot spline through exact pulses reproduces a constant acceleration exactly
    t, theta, rpm = run_up()
    pulses = pulse_times(20.0, 5.0, 118)
    a = gearsim.order_track(two_orders(theta), FS, speed=rpm)
    b = gearsim.order_track(two_orders(theta), FS, tacho=pulses)
    common = np.intersect1d(a.angle, b.angle, return_indices=True)
    assert common[0].size > 0.9 * b.values.size
    np.testing.assert_allclose(a.time[common[1]], b.time[common[2]], rtol=0, atol=1e-12)
    # two pulses per revolution: the same angles
    j = np.arange(235)
    half = j / (20 + np.sqrt(400 + 5 * j))  # theta = j / 2 rev
    c = gearsim.order_track(two_orders(theta), FS, tacho=half, pulses_per_revolution=2)
    assert c.samples_per_revolution == b.samples_per_revolution == 1000
    common = np.intersect1d(c.angle, b.angle, return_indices=True)
    np.testing.assert_allclose(c.time[common[1]], b.time[common[2]], rtol=0, atol=1e-12)


def tsa_signal(theta):
    """Orders 1-75 (amplitude 1 at 25, 50, 75, 0.02 elsewhere, random phases) and a narrow
    once-per-revolution pulse at 0.3 rev."""
    phases = np.random.default_rng(3).uniform(0, 2 * np.pi, 75)
    amp = np.full(75, 0.02)
    amp[[24, 49, 74]] = 1.0
    x = sum(amp[h - 1] * np.cos(2 * np.pi * h * theta + phases[h - 1]) for h in range(1, 76))
    return x + 0.5 * np.exp(-0.5 * ((np.mod(theta, 1.0) - 0.3) / 0.004) ** 2)


def test_tsa_from_pulses_at_varying_speed_equals_tsa_at_constant_speed():
    # constant 2400 rpm: 500 samples per revolution, no interpolation (the reference TSA);
    # 1200 -> 2400 rpm over 4 s with exact pulses, order-tracked onto 500 points per revolution:
    # equal to 1 % RMS (the bound; the expected error is the pass-band ripple on the
    # lines plus the part of the pulse's spectrum cut by the kernel at 20 Hz, about 1e-4)
    t = np.arange(int(4.0 * FS)) / FS
    constant = gearsim.tsa(tsa_signal(40.0 * t), FS, 40.0)
    assert not constant.resampled and constant.average.size == 500
    _, theta, _ = run_up()
    varying = gearsim.tsa(tsa_signal(theta), FS, tacho=pulse_times(20.0, 5.0, 121), samples_per_revolution=500)
    assert varying.resampled and varying.average.size == 500 and varying.revolutions >= 115
    diff = varying.average - constant.average
    assert np.sqrt(np.mean(diff**2) / np.mean(constant.average**2)) < 0.01
    # the constant-speed TSA is the signal's own round-off: cos of up to 2 pi 75 x 160 rev
    # rad carries 2.2e-16 x 7.5e4 = 1.7e-11
    exact = tsa_signal(np.arange(500) / 500)
    assert np.sqrt(np.mean((constant.average - exact) ** 2) / np.mean(exact**2)) < 2e-11
    # the mean shaft frequency of the revolutions averaged: 20 -> 40 Hz
    assert 29.0 < varying.rotation_frequency < 31.0


def test_estimate_speed_follows_a_noisy_ramp():
    # 1200 -> 2400 rpm over 4 s; orders 25, 50, 75 (1, 0.5, 0.3) modulated 30 % once per
    # revolution, white noise sigma = 1 (the fundamental 6.6 dB below the noise's power in the
    # band): within 0.5 % of the true speed over 20-80 % of the record (the bound; the
    # noise model of docs/signal.md §20 predicts about 1.5e-3)
    t, theta, rpm = run_up(f0=20.0, f1=40.0)
    x = sum(a * (1 + 0.3 * np.cos(2 * np.pi * theta)) * np.cos(2 * np.pi * 25 * h * theta)
            for h, a in ((1, 1.0), (2, 0.5), (3, 0.3)))
    x = x + np.random.default_rng(7).standard_normal(t.size)
    e = gearsim.estimate_speed(x, FS, order=25, rpm_range=(1100, 2500))
    inner = (t > 0.2 * t[-1]) & (t < 0.8 * t[-1])
    assert np.max(np.abs(e.rpm[inner] / rpm[inner] - 1)) < 0.005
    assert e.valid[inner].all() and not e.valid[0] and not e.valid[-1]
    assert np.count_nonzero(~e.valid) == 2 * (e.taps // 2)
    np.testing.assert_array_equal(e.t, t)
    # the coarse ridge alone is within half a bin
    true_ridge = 60 * (20 + 5 * e.ridge_time)
    assert np.max(np.abs(e.ridge_rpm - true_ridge)) < 60 * FS / e.nperseg / 25
    # from the initial speed only: searched within 0.5-1.5 x 1200 rpm, band up to
    # 1.1 x 1800 rpm, reached at 2.6 s; the slowest speed 600 rpm sets a 2 s low-pass
    m = int(2.4 * FS)
    first = gearsim.estimate_speed(x[:m], FS, order=25, initial_rpm=1200)
    assert first.taps == 40001 and first.valid.sum() == m - 40000
    assert np.max(np.abs(first.rpm[first.valid] / rpm[:m][first.valid] - 1)) < 0.005


@pytest.fixture(scope="module")
def simulated_run_up():
    profile = gearsim.SpeedProfile.ramp(2100, 2400, 1.2)
    r = gearsim.simulate(gearsim.System.paper(), duration=1.2, output="measured", speed=profile, outputs=("y_p_acc",))
    return profile, r


def test_estimate_speed_on_a_simulated_run_up(simulated_run_up):
    # the pinion's mesh order 25 in the simulated y_p acceleration; the nominal speed is the
    # profile's (the dynamic speed fluctuation is far below 0.5 %)
    profile, r = simulated_run_up
    e = gearsim.estimate_speed(np.asarray(r.y_p_acc), r.fs, order=25, rpm_range=(2000, 2500))
    true = np.asarray(profile.omega(r.t)) * 30 / np.pi
    assert e.valid.sum() > 0.2 * e.valid.size
    assert np.max(np.abs(e.rpm[e.valid] / true[e.valid] - 1)) < 0.005


def test_order_tracking_a_simulated_run_up_from_its_tachometer(simulated_run_up):
    # the mesh harmonics (orders 25, 50, 75) are the three strongest lines between orders 5 and
    # 80: exact orders once tracked, though the mesh frequency swept 875 -> 1000 Hz
    _, r = simulated_run_up
    tracked = gearsim.order_track(np.asarray(r.y_p_acc), r.fs, tacho=r.tachometer())
    s = gearsim.order_spectrum(tracked)
    band = (s.order > 5) & (s.order < 80)
    strongest = np.sort(s.order[band][np.argsort(s.amplitude[band])[-3:]])
    np.testing.assert_allclose(strongest, [25.0, 50.0, 75.0], rtol=0, atol=0.5 / s.revolutions)


def test_results_convert_and_plot():
    import matplotlib

    matplotlib.use("Agg")
    t, theta, rpm = run_up(duration=1.0, f0=20.0, f1=25.0)
    tr = gearsim.order_track(np.cos(2 * np.pi * 25 * theta), FS, speed=rpm)
    d = tr.to_dict()
    assert set(d) >= {"angle", "values", "time", "samples_per_revolution"}
    da = tr.to_xarray()
    assert da.dims == ("angle",) and da["angle"].attrs["units"] == "rad" and da.attrs["samples_per_revolution"] == 1000
    s = gearsim.order_spectrum(tr, window="flattop")
    assert s.to_xarray().dims == ("order",) and s.to_dict()["window"] == "flattop"
    for ax in (tr.plot(), s.plot(max_order=60)):
        ax.figure.canvas.draw()


def test_bad_speed_and_pulses_name_the_parameter_and_the_range():
    x = np.zeros(4000)
    with pytest.raises(ParameterError, match=r"^speed = an array of 3999 values is out of range: one speed \(rpm\) per sample of x: 4000 values$"):
        gearsim.order_track(x, FS, speed=np.full(3999, 1200.0))
    for bad in (0.0, -5.0, np.nan):
        speed = np.full(4000, 1200.0)
        speed[17] = bad
        with pytest.raises(ParameterError, match=r"^speed = .* is out of range: finite speeds > 0 rpm \(sample 17"):
            gearsim.order_track(x, FS, speed=speed)
    with pytest.raises(ParameterError, match=r"^tacho = 2 pulse times is out of range: at least 3 pulse times \(s\)$"):
        gearsim.order_track(x, FS, tacho=[0.0, 0.05])
    with pytest.raises(ParameterError, match=r"strictly increasing pulse times \(s\) \(pulses 1 and 2 are not\)"):
        gearsim.order_track(x, FS, tacho=[0.0, 0.05, 0.05, 0.1])
    with pytest.raises(ParameterError, match=r"^pulses_per_revolution = 0 is out of range: an integer >= 1$"):
        gearsim.order_track(x, FS, tacho=[0.0, 0.05, 0.1], pulses_per_revolution=0)
    with pytest.raises(ParameterError, match=r"^speed = None is out of range: .*pass speed or tacho"):
        gearsim.order_track(x, FS)
    with pytest.raises(ParameterError, match=r"^tacho = an array is out of range: None when speed is given"):
        gearsim.order_track(x, FS, speed=np.full(4000, 1200.0), tacho=[0.0, 0.05, 0.1])
    with pytest.raises(ParameterTypeError, match="speed must be an array of real numbers"):
        gearsim.order_track(x, FS, speed="fast")
    with pytest.raises(ParameterTypeError, match="samples_per_revolution must be an int"):
        gearsim.order_track(x, FS, speed=np.full(4000, 1200.0), samples_per_revolution=256.5)


def test_bad_grid_orders_and_records():
    x = np.zeros(4000)
    rpm = np.full(4000, 1200.0)
    # the cut-off (spr/2) 20 Hz - 995 Hz must stay above 0: spr > 1990 Hz / 20 Hz = 99.5
    with pytest.raises(ParameterError, match=r"^samples_per_revolution = 64 is out of range: an integer > 99\.5"):
        gearsim.order_track(x, FS, speed=rpm, samples_per_revolution=64)
    with pytest.raises(MemoryLimitError, match="order-tracked record would need"):
        gearsim.order_track(x, FS, speed=rpm, samples_per_revolution=10**12)
    with pytest.raises(ParameterError, match=r"^x = 50 samples is out of range: a record of at least 2H \+ 1 = 65 samples"):
        gearsim.order_track(x[:50], FS, speed=rpm[:50])
    s = gearsim.order_spectrum(gearsim.order_track(x, FS, speed=rpm, samples_per_revolution=256))
    # the Nyquist order is spr / 2 = 128
    for bad in (128.0, 300.0, 0.0, -1.0):
        with pytest.raises(ParameterError, match=r"^order = .* is out of range: an order > 0 below the Nyquist order samples_per_revolution / 2 = 128\.0$"):
            s.at(bad)
    with pytest.raises(ParameterError, match="at least one whole revolution"):
        gearsim.order_spectrum(gearsim.order_track(x[:600], FS, speed=rpm[:600]))
    with pytest.raises(ParameterTypeError, match="tracked must be an OrderTracked"):
        gearsim.order_spectrum(x)


def test_bad_tsa_arguments():
    x = np.zeros(8000)
    with pytest.raises(ParameterError, match=r"^rotation_frequency = 40\.0 is out of range: None when tacho is given"):
        gearsim.tsa(x, FS, 40.0, tacho=[0.0, 0.025, 0.05])
    with pytest.raises(ParameterError, match=r"^rotation_frequency = None is out of range"):
        gearsim.tsa(x, FS)
    with pytest.raises(ParameterError, match=r"^samples_per_revolution = 256 is out of range: None at constant speed"):
        gearsim.tsa(x, FS, 40.0, samples_per_revolution=256)
    with pytest.raises(ParameterError, match=r"^method = 'cycle' is not one of 'angle'$"):
        gearsim.tsa(x, FS, tacho=[0.0, 0.025, 0.05], method="cycle")
    with pytest.raises(ParameterError, match="at least one whole revolution"):
        gearsim.tsa(x, FS, tacho=[0.0, 0.01, 0.02, 0.03], pulses_per_revolution=8)


def test_bad_speed_estimation_arguments():
    t = np.arange(80000) / FS
    x = np.cos(2 * np.pi * 1000 * t)
    for band in ((0.0, 100.0), (100.0, 10000.0), (900.0, 800.0), (-5.0, 100.0)):
        with pytest.raises(ParameterError, match=r"^band = \(.*\) is out of range: \(f1, f2\) Hz with 0 < f1 < f2 < fs/2 = 10000\.0 Hz"):
            gearsim.estimate_speed(x, FS, order=25, band=band)
    # order x 1.1 x 2500 rpm / 60 must stay below fs/2 = 10 kHz
    with pytest.raises(ParameterError, match=r"^order = 250\.0 is out of range: an order whose band at the highest speed"):
        gearsim.estimate_speed(x, FS, order=250, rpm_range=(1100, 2500))
    for order in (0.0, -25.0, np.inf):
        with pytest.raises(ParameterError, match=r"^order = .* is out of range: a finite order > 0"):
            gearsim.estimate_speed(x, FS, order=order, rpm_range=(1100, 2500))
    with pytest.raises(ParameterError, match=r"^rpm_range = \(2500\.0, 1100\.0\) is out of range: \(low, high\) rpm with 0 < low < high$"):
        gearsim.estimate_speed(x, FS, order=25, rpm_range=(2500, 1100))
    with pytest.raises(ParameterError, match=r"^initial_rpm = -1200\.0 is out of range: a finite speed > 0 rpm$"):
        gearsim.estimate_speed(x, FS, order=25, initial_rpm=-1200)
    # the low-pass is 8 fs / (0.4 x 1100 rpm / 60) = 21819 taps long
    with pytest.raises(ParameterError, match=r"^x = 20000 samples is out of range: a record longer than the low-pass filter, 21819 taps"):
        gearsim.estimate_speed(x[:20000], FS, order=25, rpm_range=(1100, 2500))
    with pytest.raises(ParameterError, match=r"^x = 3000 samples is out of range: a record of at least two STFT frames"):
        gearsim.estimate_speed(x[:3000], FS, order=25, rpm_range=(1100, 2500))
    with pytest.raises(ParameterTypeError, match="band must be None or a pair"):
        gearsim.estimate_speed(x, FS, order=25, band=1000.0)
    with pytest.raises(ParameterTypeError, match="order must be a real number"):
        gearsim.estimate_speed(x, FS, order="25")
