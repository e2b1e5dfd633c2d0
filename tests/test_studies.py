"""gearsim.studies and the plots of issue 5: each study against runs made by hand, the
physics each one should show, tidy records, bad input, and the plot functions."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import gearsim
from gearsim import studies

SHORT = {"duration": 0.05, "transient": 0.03}  # two pinion revolutions: 960/1000/1040 Hz on bins


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_study_rows_equal_single_runs():
    s = studies.friction([0.0, 0.05], keep_responses=True, **SHORT)
    for mu, row, r in zip(s.values, s.amplitude, s.responses):
        direct = gearsim.simulate(gearsim.System.paper(), friction=mu, **SHORT)
        np.testing.assert_array_equal(r.x_p_acc, direct.x_p_acc)
        np.testing.assert_array_equal(row, gearsim.spectrum(direct.x_p_acc, direct.fs, window="rectangular").amplitude)
    assert s.amplitude.shape == (2, s.frequency.size)


def test_friction_x_zero_then_linear_in_mu():
    s = studies.friction([0.0, 0.01, 0.02], **SHORT)
    h = s.mesh_harmonics(3)
    assert np.all(h[0] == 0.0)
    # small-mu linearity (docs/dynamics.md §14): doubling mu doubles each harmonic to 1 %
    np.testing.assert_allclose(h[2] / h[1], 2.0, rtol=0.01)


def test_backlash_without_separation_changes_nothing():
    s = studies.backlash([0.0, 20e-6, 80e-6], **SHORT)
    assert not s.contact_lost.any()
    # b enters only through the dead zone, closed throughout: the spectra agree to the
    # integration tolerance (rtol 1e-8 on states of ~1e-6 m)
    np.testing.assert_allclose(s.amplitude[1:], np.broadcast_to(s.amplitude[0], s.amplitude[1:].shape),
                               rtol=1e-5, atol=1e-6 * s.amplitude.max())


def test_crack_growth_sidebands_and_records():
    s = studies.crack_growth([0.0, 1e-3, 2e-3, 3e-3], **SHORT)
    sb = s.sidebands()
    assert sb[0] < 1e-4 * sb[1]
    assert np.all(np.diff(sb) > 0)
    rows = s.records()
    assert [r["crack_length"] for r in rows] == [0.0, 1e-3, 2e-3, 3e-3]
    assert {"mesh_harmonic_1", "sidebands", "fm4", "sideband_energy_ratio", "contact_lost"} <= set(rows[0])
    assert rows[2]["sidebands"] == pytest.approx(sb[2])
    d = s.to_dict()
    assert d["amplitude"].shape == (4, d["frequency"].size) and d["parameter"] == "crack_length"


def test_default_crack_growth_is_healthy_then_the_fig4_family():
    pair = gearsim.GearPair.paper()
    q1max = gearsim.Crack.stage2(0.0).q1(pair)
    s = studies.crack_growth(duration=0.025, transient=0.01)
    np.testing.assert_allclose(s.values, [0.0, *(q1max + q2 for q2 in studies.FIG4_Q2)], rtol=1e-12)


@pytest.mark.parametrize("call, match", [
    (lambda: studies.friction([]), "values is empty"),
    (lambda: studies.backlash([0.0, -1e-6], **SHORT), "backlash"),
    (lambda: studies.friction([0.1], system="paper"), "system must be a gearsim.System"),
    (lambda: studies.crack_growth([-1e-3]), r"lengths\[0\] = -0.001 is out of range"),
    (lambda: studies.friction([0.1], signal=3), "signal must be a str"),
])
def test_bad_study_input(call, match):
    with pytest.raises(gearsim.errors.GearsimError, match=match):
        call()


def test_waterfall_rows_and_labels():
    s = studies.friction([0.0, 0.02, 0.04], **SHORT)
    ax = s.plot(fmax=4000.0)
    assert [t.get_text() for t in ax.get_yticklabels()] == ["mu = 0", "mu = 0.02", "mu = 0.04"]
    assert len(ax.lines) >= 3 and ax.get_xlim() == (0.0, 4000.0)
    # rows are offset: the lowest point of each row is at or above the previous row's base
    bases = [line.get_ydata().min() for line in ax.lines[:3]]
    assert bases[1] - bases[0] > 0 and bases[2] - bases[1] > 0


def test_time_frequency_grid_shares_one_scale_and_max_components():
    x = np.zeros(2000)
    x[[250, 750, 1250, 1750]] = 1.0
    tfrs = [gearsim.cwt(x, 20000.0, np.linspace(500.0, 5000.0, 20), hop=5),
            gearsim.spwvd(x, 20000.0, hop=5), gearsim.stransform(x, 20000.0, fmax=5000.0, hop=5)]
    fig = gearsim.plot.plot_time_frequency(tfrs, fmax=5000.0)
    from matplotlib.collections import QuadMesh

    images = [c for ax in fig.axes[:3] for c in ax.collections if isinstance(c, QuadMesh)]  # then 3 colour bars
    assert len(images) == 3
    for im in images:
        assert im.get_clim() == (0.0, 1.0) and np.max(im.get_array()) == pytest.approx(1.0)
    comps = [gearsim.max_component(t) for t in tfrs]
    fig = gearsim.plot.plot_max_components(comps, expected_period=0.025)
    dotted = [line for line in fig.axes[0].lines if line.get_linestyle() == ":"]
    assert len(dotted) == 4  # one per expected shock from the first peak
    fig, axes = plt.subplots(2, 1)
    with pytest.raises(gearsim.errors.ParameterError, match="axes has 2 Axes; this plot needs exactly 3"):
        gearsim.plot.plot_time_frequency(tfrs, axes=axes)


def test_residual_plot_and_spectrum_markers():
    r = gearsim.simulate(gearsim.System.paper(), crack=gearsim.Crack(2e-3), **SHORT)
    d = gearsim.residual(r.y_p_acc, r.fs, 1000.0, 40.0)
    fig = gearsim.plot.plot_residual(d, rotation_frequency=40.0, unit="m/s$^2$")
    assert fig.axes[0].get_ylabel() == "residual (m/s$^2$)" and fig.axes[1].get_xlabel() == "frequency (Hz)"
    ax = gearsim.plot.plot_spectrum(r.y_p_acc, r.fs, mesh_frequency=1000.0, sideband_spacing=40.0, fmax=3500.0)
    assert len([line for line in ax.lines if line.get_linestyle() == ":"]) == 9  # 3 harmonics x (line + 2 sidebands)


def test_wheel_crack_growth_reads_the_wheel_sidebands():
    # the wheel turns at 33.3 Hz: its crack puts sidebands at k f_mesh +- 33.3 Hz; a 0.06 s
    # record (two wheel revolutions) puts them on bins
    s = studies.crack_growth([0.0, 2e-3], gear="wheel", duration=0.06, transient=0.03)
    assert s.rotation_frequency == pytest.approx(40.0 * 25 / 30)
    sb = s.sidebands()
    assert sb[0] < 1e-4 * sb[1] and sb[1] > 0.1


def test_signal_checked_before_running_and_values_any_iterable():
    with pytest.raises(gearsim.errors.ParameterError, match="signal = 'zz' is not one of"):
        studies.friction([0.0], signal="zz")
    s = studies.friction(iter([0.0, 0.01]), **SHORT)
    assert s.values.tolist() == [0.0, 0.01]
