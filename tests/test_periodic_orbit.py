"""gearsim.periodic_orbit: shooting against a long settled run, the Floquet multipliers of a
time-invariant model against exp(lambda T) of its eigenvalues, and the flip of the period-1
orbit where the bifurcation diagram doubles (docs/dynamics.md §21)."""

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, SolverError

PAPER = gearsim.System.paper()
DOUBLING = gearsim.System.paper(mesh_damping_ratio=0.01, backlash=20e-6, transmission_error=((5e-6, 1, 0.0),))


def test_the_orbit_is_the_steady_state_of_a_long_run():
    orbit = gearsim.periodic_orbit(PAPER)
    assert orbit.stable and orbit.instability is None and orbit.mesh_periods == 1
    assert orbit.period == pytest.approx(1e-3, rel=1e-12)
    # 0.2 s = 80 time constants of the slowest mode, at the same integration tolerance
    fs = 64 * 1000.0
    long = gearsim.simulate(PAPER, duration=65 / fs, fs=fs, transient=0.2, rtol=1e-10)
    assert np.abs(orbit.response.dte - long.dte[:-1]).max() < 1e-8 * np.ptp(orbit.response.dte)
    # the largest multiplier (a complex pair) is about the slowest mode's decay over a period,
    # exp(-407.6 s^-1 x 1 ms) = 0.665 with the mean stiffness; the varying stiffness moves it
    # little, as the mode holds 7 % of its strain energy in the mesh
    assert abs(orbit.floquet_multipliers[0]) == pytest.approx(np.exp(-407.6e-3), rel=1e-2)


def test_multipliers_of_a_time_invariant_model():
    # constant mesh stiffness: the monodromy matrix is exp(A T) on the relative coordinates
    system = gearsim.System.paper(tvms="constant")
    orbit = gearsim.periodic_orbit(system)
    lam = gearsim.modes(system).eigenvalues
    expected = np.exp(lam[np.abs(lam) > 1.0] * orbit.period)
    assert orbit.floquet_multipliers.size == expected.size == 14
    # central differences (step rtol^(1/3) of a map computed to rtol = 1e-10) carry an error of
    # about rtol^(2/3) = 2e-7 per um of state (the coupling twist is 11 um): 1e-5 bounds it
    nearest = np.abs(orbit.floquet_multipliers[:, None] - expected[None, :]).min(axis=1)
    assert nearest.max() < 1e-5


def test_the_period_one_orbit_flips_where_the_diagram_doubles():
    before = gearsim.periodic_orbit(DOUBLING, rpm=41000.0)
    after = gearsim.periodic_orbit(DOUBLING, rpm=42000.0)
    assert before.stable and -1 < before.floquet_multipliers[0].real < -0.95
    assert not after.stable and after.instability == "period_doubling"
    assert after.floquet_multipliers[0].real < -1 and abs(after.floquet_multipliers[0].imag) < 1e-9
    # the doubled orbit itself, two mesh periods long, is stable at 45 krpm
    # seeded by the settled motion at mesh phase 0 (1000 mesh periods in): the period-2 orbit;
    # the unstable period-1 orbit, run twice, would have the multiplier (-1.107)^2 > 1
    fm = 18750.0
    seed = gearsim.simulate(DOUBLING.replace(pinion_rpm=45000.0), duration=1e-4, transient=1000 / fm, fs=64 * fm)
    doubled = gearsim.periodic_orbit(DOUBLING, rpm=45000.0, period=2, initial=seed.states[0])
    assert doubled.stable and doubled.mesh_periods == 2
    u = gearsim.poincare(doubled.response).dte
    assert abs(u[0] - u[1]) > 1e-6   # the two section points of the period-2 orbit


def test_no_convergence_is_an_error_with_the_residual():
    with pytest.raises(SolverError, match=r"did not converge in 1 Newton steps at 42000 rpm: residual .* um"):
        gearsim.periodic_orbit(DOUBLING, rpm=42000.0, max_iterations=1, tol=1e-13)


def test_exports():
    orbit = gearsim.periodic_orbit(PAPER)
    assert "stable" in repr(orbit) and orbit.to_dict()["monodromy"].shape == (14, 14)
    assert orbit.state.shape == (16,) and orbit.response.t.size == 64


@pytest.mark.parametrize(("kwargs", "error", "message"), [
    ({"period": "hunting"}, ParameterError, "period = 'hunting' is out of range"),
    ({"period": 0}, ParameterError, "period"),
    ({"rpm": -100.0}, ParameterError, "rpm"),
    ({"tol": 0.0}, ParameterError, "tol"),
    ({"max_iterations": 0}, ParameterError, "max_iterations"),
    ({"initial": np.zeros(15)}, ParameterError, r"initial has shape \(15,\): expected 16 values"),
    ({"system": PAPER.pair}, ParameterTypeError, "system must be a gearsim.System"),
])
def test_bad_input(kwargs, error, message):
    args = {"system": PAPER} | kwargs
    with pytest.raises(error, match=message):
        gearsim.periodic_orbit(args.pop("system"), **args)
