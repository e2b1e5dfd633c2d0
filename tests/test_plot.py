"""gearsim.plot draws only: the spectrum plotted is gearsim.spectrum's, its axis follows the
band shown, the dB scale, the crack family on one angle range, and the paper's spectrum
figures drawn from the Spectrum objects their claims measure."""

from __future__ import annotations

import numpy as np
import pytest

import gearsim
from gearsim import studies
from gearsim.errors import ParameterError, ParameterTypeError

FS = 20000.0


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture(scope="module")
def cracked():
    return gearsim.simulate(gearsim.System.paper(), duration=0.15, transient=0.1, output="measured",
                            crack=gearsim.Crack.stage2(0.8e-3))


def test_plotted_line_is_gearsim_spectrum_exactly(cracked):
    x = cracked.y_p_acc
    expected = gearsim.spectrum(x, FS)  # periodic Hann: the one implementation
    ax = gearsim.plot.plot_spectrum(x, FS, mesh_frequency=1000.0)
    line = ax.lines[0]
    assert np.array_equal(line.get_xdata(), expected.frequency)
    assert np.array_equal(line.get_ydata(), expected.amplitude)
    # not the symmetric np.hanning window the plot used to compute on its own
    w = np.hanning(len(x))
    symmetric = np.abs(np.fft.rfft((x - x.mean()) * w)) * 2.0 / w.sum()
    assert not np.allclose(line.get_ydata(), symmetric, rtol=1e-6, atol=0)


def test_a_spectrum_object_is_drawn_as_it_is(cracked):
    s = gearsim.spectrum(cracked.y_p_acc, FS, window="rectangular")
    for ax in (gearsim.plot.plot_spectrum(s), s.plot()):
        assert np.array_equal(ax.lines[0].get_ydata(), s.amplitude)
        assert np.array_equal(ax.lines[0].get_xdata(), s.frequency)


def test_y_limit_follows_the_band_shown(cracked):
    s = gearsim.spectrum(cracked.y_p_acc, FS, window="rectangular")
    in_band = s.amplitude[s.frequency <= 3500.0].max()
    assert in_band < 0.5 * s.amplitude.max()  # the 7 kHz harmonic dominates the whole spectrum
    ax = gearsim.plot.plot_spectrum(s, fmax=3500.0)
    assert ax.get_ylim() == pytest.approx((0.0, 1.05 * in_band))
    assert ax.get_xlim() == (0.0, 3500.0)
    zoom = (s.frequency >= 900.0) & (s.frequency <= 1100.0)
    ax = gearsim.plot.plot_spectrum(s, fmin=900.0, fmax=1100.0)
    assert ax.get_ylim() == pytest.approx((0.0, 1.05 * s.amplitude[zoom].max()))
    assert ax.get_xlim() == (900.0, 1100.0)
    ax = gearsim.plot.plot_spectrum(s)
    assert ax.get_ylim() == pytest.approx((0.0, 1.05 * s.amplitude.max()))


def test_markers_only_inside_the_band(cracked):
    ax = gearsim.plot.plot_spectrum(cracked.y_p_acc, FS, mesh_frequency=1000.0, sideband_spacing=40.0, fmin=1500.0,
                                    fmax=3500.0)
    dotted = sorted(float(line.get_xdata()[0]) for line in ax.lines if line.get_linestyle() == ":")
    assert dotted == [1960.0, 2000.0, 2040.0, 2960.0, 3000.0, 3040.0]


def test_db_scale_re_band_maximum_and_re_a_unit(cracked):
    s = gearsim.spectrum(cracked.y_p_acc, FS, window="rectangular")
    band = s.frequency <= 3500.0
    ax = gearsim.plot.plot_spectrum(s, fmax=3500.0, scale="db", unit="m/s$^2$")
    with np.errstate(divide="ignore"):
        np.testing.assert_array_equal(ax.lines[0].get_ydata(), 20 * np.log10(s.amplitude / s.amplitude[band].max()))
    assert ax.get_ylim() == pytest.approx((-100.0, 5.0))
    assert ax.get_ylabel() == "amplitude (dB re band maximum)"
    ax = gearsim.plot.plot_spectrum(s, fmax=3500.0, scale="db", reference=1.0, dynamic_range=60.0, unit="m/s$^2$")
    with np.errstate(divide="ignore"):
        np.testing.assert_array_equal(ax.lines[0].get_ydata(), 20 * np.log10(s.amplitude))
    top = 20 * np.log10(s.amplitude[band].max())
    assert ax.get_ylim() == pytest.approx((top - 60.0, top + 5.0))
    assert ax.get_ylabel() == "amplitude (dB re 1 m/s$^2$)"


def test_db_makes_the_sidebands_visible(cracked):
    # the 1040 Hz sideband is a sliver of a linear axis but well inside a 60 dB one
    s = gearsim.spectrum(cracked.y_p_acc, FS, window="rectangular")
    lo, hi = gearsim.plot.plot_spectrum(s, fmax=3500.0).get_ylim()
    assert (s.at(1040.0) - lo) / (hi - lo) < 0.1
    lo, hi = gearsim.plot.plot_spectrum(s, fmax=3500.0, scale="db", dynamic_range=60.0).get_ylim()
    db = 20 * np.log10(s.at(1040.0) / s.amplitude[s.frequency <= 3500.0].max())
    assert (db - lo) / (hi - lo) > 0.3


def test_spectrum_db():
    s = gearsim.spectrum(np.r_[np.zeros(10), np.sin(np.arange(190.0))], FS, window="rectangular")
    with np.errstate(divide="ignore"):
        np.testing.assert_array_equal(s.db(), 20 * np.log10(s.amplitude / s.amplitude.max()))
        np.testing.assert_array_equal(s.db(2.0), 20 * np.log10(s.amplitude / 2.0))
    assert np.max(s.db()) == 0.0
    for bad, error in ((0.0, ParameterError), (-1.0, ParameterError), (float("nan"), ParameterError),
                       ("1", ParameterTypeError)):
        with pytest.raises(error, match="reference"):
            s.db(bad)
    with pytest.raises(ParameterError, match="the spectrum holds only zeros"):
        gearsim.spectrum(np.zeros(100), FS).db()
    assert np.all(np.isneginf(gearsim.spectrum(np.zeros(100), FS).db(1.0)))


@pytest.mark.parametrize("scale", ["dB", "log", "", None, 1])
def test_bad_scale_names_the_choices(scale):
    with pytest.raises(ParameterError, match=r"scale = .* is not one of 'linear', 'db'"):
        gearsim.plot.plot_spectrum(np.ones(100), FS, scale=scale)


@pytest.mark.parametrize("kwargs, error, message", [
    ({"reference": 0.0}, ParameterError, r"reference = 0.0 is out of range: a finite number > 0"),
    ({"reference": -1.0}, ParameterError, r"reference = -1.0 is out of range"),
    ({"reference": float("nan")}, ParameterError, r"reference = nan is out of range"),
    ({"reference": "1"}, ParameterTypeError, r"reference must be a real number"),
    ({"dynamic_range": 0.0}, ParameterError, r"dynamic_range = 0.0 is out of range: a finite number > 0 \(dB\)"),
    ({"dynamic_range": float("inf")}, ParameterError, r"dynamic_range = inf is out of range"),
])
def test_bad_db_options(kwargs, error, message):
    x = np.sin(np.arange(200.0))
    with pytest.raises(error, match=message):
        gearsim.plot.plot_spectrum(x, FS, scale="db", **kwargs)


def test_db_of_an_all_zero_band_needs_a_reference():
    with pytest.raises(ParameterError, match="needs a positive reference: the band holds only zeros"):
        gearsim.plot.plot_spectrum(np.zeros(200), FS, scale="db")
    ax = gearsim.plot.plot_spectrum(np.zeros(200), FS, scale="db", reference=1.0)
    assert np.all(np.isneginf(ax.lines[0].get_ydata()))


@pytest.mark.parametrize("kwargs, message", [
    ({"fmin": -1.0}, r"fmin = -1.0 is out of range: 0 <= fmin < fmax = 10000.0 Hz"),
    ({"fmin": 3000.0, "fmax": 2000.0}, r"fmin = 3000.0 is out of range: 0 <= fmin < fmax = 2000.0 Hz"),
    ({"fmax": 0.0}, r"fmax = 0.0 is out of range: a finite number > 0 \(Hz\)"),
    ({"fmin": float("nan")}, r"fmin = nan is out of range"),
])
def test_bad_band(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        gearsim.plot.plot_spectrum(np.sin(np.arange(200.0)), FS, **kwargs)


def test_fs_goes_with_a_raw_signal_only():
    s = gearsim.spectrum(np.sin(np.arange(200.0)), FS)
    with pytest.raises(ParameterError, match=r"fs = 20000.0 is not accepted with a Spectrum: it has its own"):
        gearsim.plot.plot_spectrum(s, FS)
    with pytest.raises(ParameterError, match="fs is missing: a raw signal needs its sampling frequency"):
        gearsim.plot.plot_spectrum(np.sin(np.arange(200.0)))
    with pytest.raises(ParameterError, match=r"fs = -1.0 is out of range"):
        gearsim.plot.plot_spectrum(np.sin(np.arange(200.0)), -1.0)


def test_residual_plot_draws_the_decomposition_spectrum(cracked):
    d = gearsim.residual(cracked.y_p_acc, cracked.fs, 1000.0, 40.0)
    fig = d.plot(rotation_frequency=40.0, fmax=9000.0)
    s = d.spectrum("residual")
    assert np.array_equal(fig.axes[1].lines[0].get_ydata(), s.amplitude)
    assert np.array_equal(fig.axes[0].lines[0].get_xdata(), d.t)
    assert np.array_equal(d.spectrum("difference", window="rectangular").amplitude,
                          gearsim.spectrum(d.difference, d.fs, window="rectangular").amplitude)
    with pytest.raises(ParameterError, match=r"signal = 'raw' is not one of 'regular', 'residual', 'difference'"):
        d.spectrum("raw")


# --- the crack family -------------------------------------------------------------------

def test_crack_family_tiles_the_healthy_curve_over_the_revolution():
    pair = gearsim.GearPair.paper()
    healthy = gearsim.mesh_stiffness(pair, points_per_mesh=40)
    cracked = gearsim.mesh_stiffness(pair, crack=gearsim.Crack(1e-3), points_per_mesh=40)
    for x, span in (("angle", 2 * np.pi), ("mesh_periods", 25.0)):
        ax = gearsim.plot.plot_crack_family([healthy, cracked], ["healthy", "cracked"], x=x)
        h, c = ax.lines
        np.testing.assert_allclose(h.get_xdata(), c.get_xdata(), rtol=0, atol=1e-12)
        assert np.array_equal(h.get_ydata(), np.tile(healthy.total, 25))
        assert np.array_equal(c.get_ydata(), cracked.total)
        assert ax.get_xlim() == pytest.approx((0.0, span))
    # order does not matter, and the healthy curve is the cracked one off the cracked pair
    ax = gearsim.plot.plot_crack_family([cracked, healthy], ["cracked", "healthy"])
    c, h = ax.lines
    off = np.ones(cracked.total.size, dtype=bool)
    off[: 2 * 40] = False  # the cracked tooth meshes in the first two mesh periods
    np.testing.assert_allclose(h.get_ydata()[off], c.get_ydata()[off], rtol=1e-12)


def test_crack_family_of_pinion_and_wheel_cracks_spans_the_longest():
    pair = gearsim.GearPair.paper()
    pinion = gearsim.mesh_stiffness(pair, crack=gearsim.Crack(1e-3), points_per_mesh=10)
    wheel = gearsim.mesh_stiffness(pair, crack=gearsim.Crack(1e-3, gear="wheel"), points_per_mesh=10)
    ax = gearsim.plot.plot_crack_family([pinion, wheel], ["pinion", "wheel"], x="mesh_periods")
    assert ax.get_xlim() == pytest.approx((0.0, 30.0))  # the wheel's 30 teeth
    assert ax.lines[0].get_xdata()[-1] >= 30.0 - 0.1  # the pinion's revolution repeated past it


def test_crack_family_needs_one_label_per_record():
    k = gearsim.mesh_stiffness(gearsim.GearPair.paper(), points_per_mesh=10)
    with pytest.raises(ParameterError, match="labels has 1 entries for 2 records"):
        gearsim.plot.plot_crack_family([k, k], ["one"])


def test_tile_advances_the_teeth_like_a_cracked_record():
    pair = gearsim.GearPair.paper()
    healthy = gearsim.mesh_stiffness(pair, points_per_mesh=16)
    cracked = gearsim.mesh_stiffness(pair, crack=gearsim.Crack(1e-3), points_per_mesh=16)
    t = healthy.tile(25)
    assert (healthy.mesh_periods, cracked.mesh_periods, t.mesh_periods) == (1, 25, 25)
    np.testing.assert_allclose(t.angle, cracked.angle, rtol=0, atol=1e-12)
    for name in ("pinion_tooth", "wheel_tooth", "in_contact", "contact_position"):
        assert np.array_equal(getattr(t, name), getattr(cracked, name)), name
    assert t.crack is None and t.points_per_mesh == 16


@pytest.mark.parametrize("repeats, error", [(0, ParameterError), (-2, ParameterError), (2.0, ParameterTypeError),
                                            ("3", ParameterTypeError), (10**9, ParameterError)])
def test_tile_bad_repeats(repeats, error):
    k = gearsim.mesh_stiffness(gearsim.GearPair.paper(), points_per_mesh=10)
    with pytest.raises(error, match="repeats"):
        k.tile(repeats)


# --- the paper's figures draw the Spectrum their claims measure --------------------------

class _Capture:
    """A paper run that keeps the figures instead of writing them."""

    def __new__(cls, tmp_path):
        from gearsim.paper.claims import _Run

        class Run(_Run):
            def save(self, fig, name):
                self.figures[name] = fig
                return name

        run = Run(out=tmp_path, quick=True, log=lambda message: None)
        run.figures = {}
        return run


def test_paper_spectrum_figures_draw_the_claims_spectra(tmp_path):
    from gearsim.paper import figures
    from gearsim.paper.claims import DETECTION_Q2

    system = gearsim.System.paper()
    q1max = gearsim.Crack.stage2(0.0).q1(system.pair)
    growth = studies.crack_growth([0.0, q1max + DETECTION_Q2], duration=0.15, transient=0.1, output="measured",
                                  keep_responses=True)
    healthy, cracked = growth.responses
    run = _Capture(tmp_path)
    figures.healthy_response(run, healthy, system)
    figures.cracked_response(run, cracked, healthy, growth, 1, system)
    measured = {c.id: c.measured for c in run.claims}

    line = run.figures["fig06_pinion_y_spectrum.png"].axes[0].lines[0]
    f, a = line.get_xdata(), line.get_ydata()
    assert [float(a[np.argmin(np.abs(f - k * 1000.0))]) for k in range(1, 6)] == \
        measured["healthy_mesh_harmonics"]["harmonic_amplitudes_m_s2"]

    ax = run.figures["fig11_cracked_response.png"].axes[1]
    assert ax.get_ylabel().startswith("amplitude (dB re")  # Fig. 11 on the dB scale: sidebands visible
    f, db = ax.lines[0].get_xdata(), ax.lines[0].get_ydata()
    near = (np.abs(f - 1000.0) <= 200.0) & (np.abs(f - 1000.0) > 1.0)
    strongest = np.sort(f[near][np.argsort(db[near])[-4:]])
    assert strongest.tolist() == list(measured["crack_sidebands"]["four_strongest_lines_800_1200_hz"])
    lo, hi = ax.get_ylim()
    assert lo < db[np.argmin(np.abs(f - 1040.0))] < hi


def test_response_plots_label_each_signal_with_its_unit():
    r = gearsim.simulate(gearsim.System.paper(), duration=0.002)
    labels = {name: r.plot(name).get_ylabel() for name in ("mesh_stiffness", "mesh_force", "dte", "y_p_acc", "theta_p_vel")}
    assert labels == {"mesh_stiffness": "mesh stiffness (N/m)", "mesh_force": "mesh force (N)", "dte": "dte (m)",
                      "y_p_acc": "y_p acceleration (m/s$^2$)", "theta_p_vel": "theta_p velocity (rad/s)"}
