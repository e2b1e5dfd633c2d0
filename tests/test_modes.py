"""gearsim.modes and gearsim.campbell against an eigen-analysis written here from the equations
of motion (docs/dynamics.md §7, §18): scipy.linalg.eigh of M and K built from the System's
parameters, and the damped eigenvalues of the first-order system."""

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

PAPER = gearsim.System.paper()


def reference_matrices(system, k_mesh):
    """M, C, K of q = (phi_m, phi_p, phi_g, phi_l, x_p, y_p, x_g, y_g) with the mesh spring k_mesh
    along u = r_bp phi_p - r_bg phi_g - y_p + y_g and the proportional damping law at k_mesh."""
    s = system
    pin, wh = s.pair.pinion, s.pair.wheel
    rp = pin.module * pin.teeth * math.cos(pin.pressure_angle) / 2
    rg = wh.module * wh.teeth * math.cos(wh.pressure_angle) / 2
    M = np.diag([s.motor_inertia, s.pinion_inertia, s.wheel_inertia, s.load_inertia,
                 s.pinion_mass, s.pinion_mass, s.wheel_mass, s.wheel_mass])
    K = np.zeros((8, 8))
    C = np.zeros((8, 8))
    for A, (a, b, k) in ((K, (0, 1, s.motor_coupling_stiffness)), (K, (2, 3, s.load_coupling_stiffness)),
                         (C, (0, 1, s.motor_coupling_damping)), (C, (2, 3, s.load_coupling_damping))):
        A[a, a] += k
        A[b, b] += k
        A[a, b] -= k
        A[b, a] -= k
    for i in range(4, 8):
        K[i, i] += s.bearing_stiffness
        C[i, i] += s.bearing_damping
    g = np.array([0, rp, -rg, 0, 0, -1, 0, 1.0])
    m_e = s.pinion_inertia * s.wheel_inertia / (s.pinion_inertia * rg**2 + s.wheel_inertia * rp**2)
    K += k_mesh * np.outer(g, g)
    C += 2 * s.mesh_damping_ratio * math.sqrt(k_mesh * m_e) * np.outer(g, g)
    return M, C, K, g


def test_frequencies_and_shapes_against_scipy_eigh():
    k = 3.806e8
    m = gearsim.modes(PAPER, mesh_stiffness=k)
    M, C, K, g = reference_matrices(PAPER, k)
    w2, phi = scipy.linalg.eigh(K, M)
    f = np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)
    # eigh's relative accuracy on the elastic modes is ~ cond * eps; 1e-9 leaves 1e4 of margin
    np.testing.assert_allclose(m.frequencies[1:], f[1:], rtol=1e-9)
    assert m.frequencies[0] == 0.0 or m.frequencies[0] < 1e-3 * f[1]
    # mass-orthonormal shapes, the same up to sign
    np.testing.assert_allclose(m.shapes.T @ M @ m.shapes, np.eye(8), atol=1e-9)
    for i in range(1, 8):
        assert abs(abs(phi[:, i] @ M @ m.shapes[:, i]) - 1.0) < 1e-8
    # mesh strain-energy share and the three shares sum to 1
    share = k * (g @ phi[:, 1:]) ** 2 / w2[1:]
    np.testing.assert_allclose(m.mesh_energy[1:], share, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose((m.mesh_energy + m.coupling_energy + m.bearing_energy)[1:], 1.0, rtol=1e-12)
    # the rigid mode: the drive line turning as one, rates in the gear ratio
    rigid = m.shapes[:, 0] / m.shapes[1, 0]
    rho = PAPER.pair.pinion.teeth / PAPER.pair.wheel.teeth
    np.testing.assert_allclose(rigid, [1, 1, rho, rho, 0, 0, 0, 0], atol=1e-6)


def test_published_reference_numbers_of_the_paper_pair():
    # the frequencies recomputed from the paper's parameters at K = 3.806e8 N/m
    # (0, 461.1, 2839.7, 5385.0, 6118.3, 6793.6, 7341.5, 13120.5 Hz; mesh share of the top mode
    # 0.835): 1e-3 covers the rounding of K and of the inertias
    m = gearsim.modes(PAPER, mesh_stiffness=3.806e8)
    np.testing.assert_allclose(m.frequencies[1:], [461.1, 2839.7, 5385.0, 6118.3, 6793.6, 7341.5, 13120.5], rtol=1e-3)
    assert m.mesh_mode == 7 and m.mesh_energy[7] == pytest.approx(0.835, abs=2e-3)


def test_the_mean_mesh_stiffness_is_the_tvms_mean():
    # K_mean = (1 / p_b) * the integral of one pair's stiffness over its path of contact
    m = gearsim.modes(PAPER)
    pair = PAPER.pair
    k, _ = scipy.integrate.quad(lambda s: float(gearsim.pair_stiffness(pair, np.array([s])).total[0]),
                                pair.contact_start, pair.contact_end, epsabs=0, epsrel=1e-12, limit=200)
    # the dynamics integrates its Chebyshev fit of the curve, which is ~1e-10 of it
    assert m.mesh_stiffness == pytest.approx(k / pair.base_pitch, rel=1e-9)
    assert m.mesh_damping == pytest.approx(2 * PAPER.mesh_damping_ratio * math.sqrt(m.mesh_stiffness * 0.1030), rel=2e-3)


def test_damped_eigenvalues_against_the_first_order_system():
    # the "sqrt" law is 2 zeta sqrt(k m_e) at any k; the paper's "proportional" law equals it at the mean
    k, system = 3.806e8, PAPER.replace(mesh_damping="sqrt")
    m = gearsim.modes(system, mesh_stiffness=k)
    M, C, K, _ = reference_matrices(system, k)
    A = np.block([[np.zeros((8, 8)), np.eye(8)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    ref = np.sort_complex(scipy.linalg.eigvals(A))
    got = np.sort_complex(m.eigenvalues)
    elastic = np.abs(ref) > 1.0  # the rigid body's double zero is round-off on both sides
    np.testing.assert_allclose(got[np.abs(got) > 1.0], ref[elastic], rtol=1e-9)
    # damping ratios of the complex pairs, and the overdamped coupling mode
    for i, zeta in enumerate(m.damping_ratios):
        own = m.eigenvalues[m.owner == i]
        if i == 0:
            assert math.isnan(zeta) and np.all(np.abs(own) < 1.0)
        elif np.all(own.imag != 0):
            assert zeta == pytest.approx(-own[0].real / abs(own[0]), rel=1e-12) and 0 < zeta < 1
            assert abs(own[0]) / (2 * np.pi) == pytest.approx(m.frequencies[i], rel=0.1)
        else:
            assert zeta > 1
    # the mesh mode: -1.681e4 +- 7.687e4i, zeta 0.214
    assert m.damping_ratios[7] == pytest.approx(0.214, abs=1e-3)


def test_undamped_limit_and_the_isolated_mesh_oscillator():
    # without couplings and bearings stiffening it the mesh mode is sqrt(K / m_e)
    stiff = PAPER.replace(bearing_stiffness=1e15, motor_coupling_stiffness=1e-6, load_coupling_stiffness=1e-6)
    m = gearsim.modes(stiff, mesh_stiffness=3.806e8)
    pin, wh = PAPER.pair.pinion, PAPER.pair.wheel
    rp = pin.module * pin.teeth * math.cos(pin.pressure_angle) / 2
    rg = wh.module * wh.teeth * math.cos(wh.pressure_angle) / 2
    m_e = PAPER.pinion_inertia * PAPER.wheel_inertia / (PAPER.pinion_inertia * rg**2 + PAPER.wheel_inertia * rp**2)
    f_mesh = math.sqrt(3.806e8 / m_e) / (2 * math.pi)
    assert m.frequencies[m.mesh_mode] == pytest.approx(f_mesh, rel=1e-5)  # bearings 1e15: x/y shifts ~ K/kb
    assert m.mesh_energy[m.mesh_mode] == pytest.approx(1.0, abs=1e-5)


def test_campbell_critical_speeds():
    c = gearsim.campbell(PAPER, np.linspace(0, 40000, 81), mesh_stiffness=3.806e8)
    speeds = c.critical_speeds(harmonics=(1, 2, 3), min_mesh_energy=0.1)
    assert [s["harmonic"] for s in speeds] == [3, 2, 1] and all(s["mode"] == 7 for s in speeds)
    for s in speeds:
        assert s["rpm"] == pytest.approx(60 * c.modes.frequencies[7] / (25 * s["harmonic"]), rel=1e-14)
    assert speeds[-1]["rpm"] == pytest.approx(31490, rel=1e-3)
    low = c.critical_speeds(harmonics=1, min_mesh_energy=0.05)
    assert {s["mode"] for s in low} == {1, 3, 7}
    np.testing.assert_allclose(c.lines()[1], 2 * 25 * c.rpm / 60, rtol=1e-15)


def test_exports_and_plots():
    import matplotlib

    matplotlib.use("Agg")
    m = gearsim.modes(PAPER)
    ds = m.to_xarray()
    assert ds["shape"].dims == ("dof", "mode") and ds["frequency"].attrs["units"] == "Hz"
    assert "13121" in repr(m).replace(".", "") or "1312" in repr(m)
    assert set(m.to_dict()) >= {"frequencies", "shapes", "damping_ratios", "mesh_energy"}
    c = gearsim.campbell(PAPER, [0.0, 20000.0, 40000.0])
    assert c.to_xarray().dims == ("harmonic", "rpm") and c.to_dict()["lines"].shape == (5, 3)
    assert c.plot().get_ylabel() == "frequency (Hz)" and m.plot().get_ylabel() == "shape (normalised per mode)"


@pytest.mark.parametrize(("value", "error", "message"), [
    (-1.0, ParameterError, "mesh_stiffness = -1.0 is out of range: \"mean\" or a finite stiffness > 0 (N/m)"),
    (float("nan"), ParameterError, "mesh_stiffness = nan is out of range"),
    ("median", ParameterError, "mesh_stiffness = 'median' is out of range: \"mean\" or a finite stiffness > 0 (N/m)"),
    (True, ParameterTypeError, "mesh_stiffness must be \"mean\" or a number (N/m), got bool True"),
    ([1e8], ParameterTypeError, "mesh_stiffness must be \"mean\" or a number"),
])
def test_bad_mesh_stiffness(value, error, message):
    with pytest.raises(error) as e:
        gearsim.modes(PAPER, mesh_stiffness=value)
    assert message in str(e.value)


def test_bad_campbell_input():
    with pytest.raises(ParameterTypeError, match="system must be a gearsim.System"):
        gearsim.modes(PAPER.pair)
    with pytest.raises(ParameterError, match=r"rpm = \[0.0, 2000.0, 1000.0\] is out of range: finite speeds >= 0 rev/min, increasing"):
        gearsim.campbell(PAPER, [0.0, 2000.0, 1000.0])
    with pytest.raises(ParameterError, match="rpm = .* is out of range"):
        gearsim.campbell(PAPER, [-10.0, 100.0])
    with pytest.raises(ParameterTypeError, match="rpm must be a 1-D array of at least 2 pinion speeds"):
        gearsim.campbell(PAPER, 3000.0)
    with pytest.raises(ParameterError, match="harmonics"):
        gearsim.campbell(PAPER, [0.0, 100.0], harmonics=(0,))
    c = gearsim.campbell(PAPER, [0.0, 100.0])
    with pytest.raises(ParameterError, match="min_mesh_energy = 2 is out of range: a share between 0 and 1"):
        c.critical_speeds(min_mesh_energy=2)
