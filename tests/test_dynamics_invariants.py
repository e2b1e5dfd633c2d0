"""Invariants of the 8-DOF model that hold whatever the integrator (docs/dynamics.md §14)."""

import numpy as np
import pytest

import gearsim

PAPER = gearsim.System.paper()
HUNT = 0.15  # s: one hunting period, 3000 samples at 20 kHz, every kinematic line on a bin


def amplitude_spectrum(x, fs):
    """Single-sided amplitude of a record of whole periods (no window: exact bins)."""
    a = np.abs(np.fft.rfft(x)) * 2 / len(x)
    return np.fft.rfftfreq(len(x), 1 / fs), a


def energy(r, s):
    """E = kinetic + bearing + coupling + mesh potential - work of the constant torques
    (docs/dynamics.md §14 item 2), valid without damping and friction at constant stiffness."""
    z = r.states
    inertia = np.array([s.motor_inertia, s.pinion_inertia, s.wheel_inertia, s.load_inertia,
                        s.pinion_mass, s.pinion_mass, s.wheel_mass, s.wheel_mass])
    kinetic = 0.5 * (inertia * z[:, 8:] ** 2).sum(axis=1)
    bearings = 0.5 * s.bearing_stiffness * (z[:, 4:8] ** 2).sum(axis=1)
    couplings = 0.5 * (s.motor_coupling_stiffness * (z[:, 0] - z[:, 1]) ** 2
                       + s.load_coupling_stiffness * (z[:, 2] - z[:, 3]) ** 2)
    mesh = 0.5 * r.mesh_stiffness * r.mesh_deflection**2
    work = -s.motor_torque * z[:, 0] + r.load_torque * z[:, 3]
    return kinetic + bearings + couplings + mesh + work


def test_no_friction_no_off_line_motion():
    r = gearsim.simulate(PAPER, duration=0.05, crack=gearsim.Crack(1e-3))
    assert np.all(r.x_p == 0) and np.all(r.x_g == 0) and np.all(r.x_p_acc == 0)
    assert np.all(r.friction_force == 0)


def test_static_start_at_constant_stiffness_stays_at_rest():
    s = PAPER.replace(tvms="constant")
    r = gearsim.simulate(s, duration=0.05)
    drift = np.abs(r.states[:, :8] - r.initial_state[:8]).max(axis=0)
    scale = np.abs(r.initial_state[:8]).max()
    # integration noise only: 1e-7 of the largest static displacement at rtol 1e-8
    assert drift.max() < 1e-7 * scale, drift
    # the 13 kHz mesh mode rings at the tolerance level (u error ~1e-12 m at rtol 1e-8)
    np.testing.assert_allclose(r.mesh_force, 20.0 / PAPER.pair.pinion.base_radius, rtol=1e-6)


def test_energy_is_conserved_without_damping_at_constant_stiffness():
    s = PAPER.replace(tvms="constant", mesh_damping_ratio=0.0, bearing_damping=0.0,
                      motor_coupling_damping=0.0, load_coupling_damping=0.0)
    z0 = gearsim.simulate(s, duration=1e-3).initial_state.copy()
    z0[9] += 0.5  # pinion speed kick (rad/s): sets every mode ringing
    z0[13] += 0.01  # y_p velocity (m/s)
    r = gearsim.simulate(s, duration=0.05, initial_state=z0, rtol=1e-10)
    e = energy(r, s)
    kinetic0 = 0.5 * (s.pinion_inertia * 0.5**2 + s.pinion_mass * 0.01**2)
    # the energy swings between the forms; its total stays put to 1e-7 of the injected energy
    assert np.ptp(e) < 1e-7 * kinetic0, np.ptp(e) / kinetic0


def test_backlash_without_separation_only_shifts_the_dte():
    b = 20e-6
    r0 = gearsim.simulate(PAPER, duration=0.03)
    rb = gearsim.simulate(PAPER, duration=0.03, backlash=b)
    assert not rb.contact_lost
    np.testing.assert_allclose(rb.dte, r0.dte + b, rtol=0, atol=1e-6 * np.ptp(r0.dte))
    for name in ("y_p", "y_g", "y_p_acc", "theta_m"):
        np.testing.assert_allclose(rb.signal(name), r0.signal(name), rtol=0, atol=1e-6 * np.ptp(r0.signal(name)))


def test_without_backlash_the_aggregate_path_reports_back_contact_where_u_is_negative():
    # no gap at b = 0: no events; the force K u + C u' turns tensile for u < 0 (the back flanks
    # carry), which back_contact reports at the samples (Response docstring)
    healthy = gearsim.simulate(PAPER, duration=0.05)
    assert healthy.dte.min() > 0 and not healthy.back_contact and not healthy.contact_lost
    with pytest.warns(gearsim.errors.ValidityWarning, match="the motor torque reverses"):
        reversing = PAPER.replace(torque_fluctuation=((30.0, 400.0, 0.0),))  # 30 N m on a 20 N m mean
    r = gearsim.simulate(reversing, duration=0.05)
    assert r.dte.min() < 0 and r.mesh_force.min() < 0
    assert r.back_contact and not r.contact_lost and r.stats["events"] == 0
    # the flag needs no kept deflection
    assert gearsim.simulate(reversing, duration=0.05, outputs=("y_p_acc",)).back_contact
    # the same run with a gap locates the back contact as events
    with pytest.warns(gearsim.errors.ValidityWarning, match="the motor torque reverses"):
        gap = gearsim.simulate(reversing, duration=0.05, backlash=1e-7)
    assert gap.back_contact and gap.contact_lost and gap.stats["events"] > 0


def test_mesh_line_at_exactly_1000_hz_and_sidebands_only_with_a_crack():
    # one hunting period after a 0.1 s transient: 1000 Hz is bin 150, 960/1040 Hz bins 144/156
    healthy = gearsim.simulate(PAPER, duration=HUNT, transient=0.1)
    cracked = gearsim.simulate(PAPER, duration=HUNT, transient=0.1, crack=gearsim.Crack(2.0e-3))
    f, ah = amplitude_spectrum(healthy.y_p_acc, healthy.fs)
    _, ac = amplitude_spectrum(cracked.y_p_acc, cracked.fs)
    assert f[150] == 1000.0 and f[144] == 960.0 and f[156] == 1040.0
    band = (f > 500) & (f < 1500)
    assert f[band][np.argmax(ah[band])] == 1000.0
    # healthy: the spectrum lives on mesh harmonics (multiples of 1000 Hz) only
    shaft_lines = [144, 156, 6, 294, 306]
    assert max(ah[i] for i in shaft_lines) < 1e-3 * ah[150]
    # cracked: 40 Hz family and sidebands stand far above that floor
    for i in shaft_lines:
        assert ac[i] > 30 * max(ah[i], 1e-9 * ah[150]), (f[i], ac[i], ah[i])


def test_friction_gives_off_line_motion_proportional_to_mu():
    amps = []
    for mu in (0.01, 0.02, 0.04):
        r = gearsim.simulate(PAPER, duration=HUNT, transient=0.1, friction=mu)
        f, a = amplitude_spectrum(r.x_p_acc, r.fs)
        amps.append(a[[150, 300, 450]])
    amps = np.array(amps)
    assert np.all(amps[0] > 0)
    # linear at small mu: doubling mu doubles the mesh-harmonic amplitudes (to 2 %)
    np.testing.assert_allclose(amps[1] / amps[0], 2.0, rtol=0.02)
    np.testing.assert_allclose(amps[2] / amps[0], 4.0, rtol=0.04)


def test_friction_power_is_dissipative():
    mu = 0.06
    r = gearsim.simulate(PAPER, duration=0.05, transient=0.05, friction=mu)
    s = r.system
    pair = s.pair
    # sliding speed at each pair (nominal) and the power the friction forces take out
    omega_p = s.pinion_speed + r.theta_p_vel
    omega_g = s.pinion_speed * pair.pinion.base_radius / pair.wheel.base_radius + r.theta_g_vel
    travel = pair.pinion.base_radius * s.pinion_speed * r.t
    n = np.floor(travel / pair.base_pitch)
    loss = np.zeros_like(r.t)
    for j in range(2):
        pos = pair.contact_start + travel - (n - j) * pair.base_pitch
        inside = pos <= pair.contact_end
        sliding = omega_p * pos - omega_g * (pair.line_of_action_length - pos)
        k = s.pair_stiffness_curve()(pos)
        share = np.where(inside, k, 0.0)
        total = sum(np.where(pair.contact_start + travel - (n - i) * pair.base_pitch <= pair.contact_end,
                             s.pair_stiffness_curve()(pair.contact_start + travel - (n - i) * pair.base_pitch), 0.0)
                    for i in range(2))
        force = -mu * np.abs(r.mesh_force) * share / total * np.sign(pos - pair.pitch_point)
        loss += -force * sliding
    assert loss.mean() > 0
    # away from the pitch crossings (nominal-phase sign vs true sliding) every sample dissipates
    pitch_t = (pair.pitch_point - pair.contact_start) / pair.base_pitch
    phase = (travel / pair.base_pitch) % 1.0
    away = np.abs(phase - pitch_t) > 0.01
    assert np.all(loss[away] >= 0)
    # and the balanced load removed the mean loss: the speed does not drift
    assert abs(r.theta_p_vel.mean()) < 0.05


def test_tvms_at_samples_matches_the_stiffness_engine():
    # K(t) seen by the dynamics = the mesh_stiffness record at the same pinion angle
    r = gearsim.simulate(PAPER, duration=0.01)
    k = gearsim.mesh_stiffness(PAPER.pair, points_per_mesh=1000)
    angle = (PAPER.pinion_speed * r.t) % PAPER.pair.mesh_angle
    idx = np.round(angle / PAPER.pair.mesh_angle * 1000).astype(int) % 1000
    exact = np.isclose(angle / PAPER.pair.mesh_angle * 1000, np.round(angle / PAPER.pair.mesh_angle * 1000), atol=1e-6)
    np.testing.assert_allclose(r.mesh_stiffness[exact], k.total[idx[exact]], rtol=1e-9)
    assert exact.sum() >= 10


@pytest.mark.parametrize("mu, anchors", [
    (0.0, dict(rms=613.3, kurtosis=15.2, a1=230.3, a2=239.4, a3=212.6, x_rms=0.0)),
    (0.06, dict(rms=608.6, kurtosis=15.1, a1=224.0, a2=235.0, a3=208.6, x_rms=129.4, ax1=7.5, ax2=13.5, ax3=16.6)),
])
def test_regression_anchors_of_the_rectangular_model(mu, anchors):
    # docs/dynamics.md §16: rectangular TVMS (2.3e8 N/m per pair), 20 N m, balanced load,
    # window 0.05-0.20 s, computed there with fixed-step RK4 (h = 1 us), which steps over the
    # stiffness jumps with O(h) error; 2.5 % covers that, a wrong sign or arm fails by far.
    s = PAPER.replace(tvms="rectangular", friction_coefficient=mu)
    r = gearsim.simulate(s, duration=HUNT, transient=0.05)
    y = r.y_p_acc
    _, a = amplitude_spectrum(y, r.fs)
    kurt = np.mean((y - y.mean()) ** 4) / np.var(y) ** 2
    assert np.sqrt(np.mean(y**2)) == pytest.approx(anchors["rms"], rel=0.025)
    assert kurt == pytest.approx(anchors["kurtosis"], rel=0.025)
    assert a[[150, 300, 450]] == pytest.approx([anchors["a1"], anchors["a2"], anchors["a3"]], rel=0.025)
    x_rms = np.sqrt(np.mean(r.x_p_acc**2))
    if mu == 0:
        assert x_rms == 0
    else:
        _, ax = amplitude_spectrum(r.x_p_acc, r.fs)
        assert x_rms == pytest.approx(anchors["x_rms"], rel=0.025)
        assert ax[[150, 300, 450]] == pytest.approx([anchors["ax1"], anchors["ax2"], anchors["ax3"]], rel=0.03)


def test_static_transmission_error_level():
    # docs/dynamics.md §16: mean deflection W <1/K> ~ 2.5 um at 20 N m for the rectangular model
    r = gearsim.simulate(PAPER.replace(tvms="rectangular"), duration=HUNT, transient=0.05)
    assert r.dte.mean() == pytest.approx(2.50e-6, rel=0.02)
    assert np.ptp(r.dte) == pytest.approx(1.94e-6, rel=0.05)


def test_samples_on_breakpoints_take_the_right_hand_limit():
    # 20 samples per 1 ms mesh period: every 20th sample sits on a pair entry. The record
    # must be periodic sample by sample, accelerations included (no left/right mix-up).
    r = gearsim.simulate(PAPER, duration=0.05, transient=0.3)
    d = r.accelerations[20:] - r.accelerations[:-20]
    assert np.abs(d).max() < 1e-6 * np.ptp(r.accelerations, axis=0).max()


def test_damping_laws_coincide_at_constant_stiffness():
    # with K(t) = K_mean: (c_m/K_mean) K = c_m = 2 zeta sqrt(K m_e), so all three laws agree
    z0 = gearsim.simulate(PAPER.replace(tvms="constant"), duration=1e-3).initial_state.copy()
    z0[9] += 0.5
    runs = [gearsim.simulate(PAPER.replace(tvms="constant", mesh_damping=law), duration=0.01, initial_state=z0)
            for law in ("proportional", "constant", "sqrt")]
    for r in runs[1:]:
        np.testing.assert_allclose(r.states, runs[0].states, rtol=0, atol=1e-9 * np.abs(runs[0].states).max())
    # and with the real TVMS they differ
    a = gearsim.simulate(PAPER, duration=0.01)
    b = gearsim.simulate(PAPER.replace(mesh_damping="constant"), duration=0.01)
    assert np.abs(a.y_p - b.y_p).max() > 1e-3 * np.ptp(a.y_p)


@pytest.mark.parametrize("split", ["stiffness", "equal", "single"])
def test_friction_split_definitions(split):
    mu = 0.05
    r = gearsim.simulate(PAPER.replace(friction_split=split), duration=0.01, friction=mu)
    limit = mu * np.abs(r.mesh_force)
    assert np.all(np.abs(r.friction_force) <= limit * (1 + 1e-12))
    pair = PAPER.pair
    phase = (pair.pinion.base_radius * PAPER.pinion_speed * r.t / pair.base_pitch) % 1.0
    single = phase > pair.contact_ratio - 1 + 1e-6
    # one pair in contact: every split puts the whole load on it
    np.testing.assert_allclose(np.abs(r.friction_force[single]), limit[single], rtol=1e-12)
    double = phase < pair.contact_ratio - 1 - 1e-6
    if split == "single":
        np.testing.assert_allclose(np.abs(r.friction_force[double]), limit[double], rtol=1e-12)
    else:
        # one pair approaching, one receding: their friction forces partly cancel
        assert np.all(np.abs(r.friction_force[double]) < 0.9 * limit[double])


def test_viscous_load_settles_slow_by_the_friction_loss():
    mu = 0.06
    balanced = gearsim.simulate(PAPER, duration=0.001, friction=mu)
    loss = PAPER.motor_torque - balanced.load_torque * PAPER.pair.pinion.teeth / PAPER.pair.wheel.teeth
    assert loss == pytest.approx(0.193, rel=0.05)  # docs/dynamics.md §9: 0.193 N m for the rectangular model
    r = gearsim.simulate(PAPER.replace(load="viscous"), duration=0.1, transient=0.6, friction=mu)
    omega_g = PAPER.pinion_speed * PAPER.pair.pinion.teeth / PAPER.pair.wheel.teeth
    # equilibrium of T_l0 (1 + phi_l'/Omega_g) = (T_m - Delta T_f) Z2/Z1
    assert r.theta_l_vel.mean() == pytest.approx(-loss / PAPER.motor_torque * omega_g, rel=0.05)
