"""The anti-aliased ``output="measured"`` record (docs/integrator.md §8): the folds that point
samples at 5 fs put between the mesh harmonics are cut by the triangle average's response,
the lines in the band are those of ``output="points"`` through the documented response, and
the measured forces meet the pinion's equations of motion."""

import gearsim
import numpy as np
import pytest
from gearsim.dynamics import simulation
from gearsim.dynamics.simulation import OVERSAMPLING, _prepare, antialias_filter

FS = 20_000.0
DT = 1.0 / (OVERSAMPLING * FS)  # spacing of the samples the averages are formed from (s)
# 0.2 s after 0.2 s: the start transient has decayed and the 475 Hz mesh lines and the 25 Hz
# pinion orders fall on the 5 Hz bins
RUN = {"duration": 0.2, "transient": 0.2}
TAPS = antialias_filter()
HALF = (len(TAPS) - 1) // 2


def _system(tip_relief: float) -> gearsim.System:
    """A 19/47-tooth, 3 mm pair at 1500 rpm: its 475 Hz mesh does not divide 5 fs = 100 kHz, so
    what 100 kHz samples fold lands on the 25 Hz grid between the mesh harmonics (at the
    pinion's orders, where a fault would show) instead of on them."""
    def gears(modification):
        return [gearsim.Gear(z, module=3e-3, face_width=0.02, bore_radius=r, modification=modification)
                for z, r in ((19, 0.012), (47, 0.025))]

    pair = gearsim.GearPair(*gears(None))
    if tip_relief:
        pair = gearsim.GearPair(*gears(gearsim.ToothModification.long(pair, tip_relief)))
    return gearsim.System.paper(pair=pair, pinion_rpm=1500.0)


SYSTEMS = {"ideal": _system(0.0), "tip_relief_10um": _system(10e-6)}


def _lines(x: np.ndarray) -> np.ndarray:
    """Single-sided amplitude spectrum (rectangular window; the record is whole periods)."""
    return np.abs(np.fft.rfft(x)) * 2 / len(x)


def _pointwise_chain(system: gearsim.System, n: int) -> np.ndarray:
    """y_p'' through the measured chain without the average: point samples at 5 fs, the same
    FIR, every 5th sample (what ``output="measured"`` gave before it averaged)."""
    p = gearsim.simulate(system, duration=RUN["duration"] + 2 * HALF * DT, transient=RUN["transient"] - HALF * DT,
                         fs=OVERSAMPLING * FS, outputs="y_p_acc")
    assert p.t[0] == pytest.approx(RUN["transient"] - HALF * DT, abs=1e-3 * DT)
    return np.convolve(p.y_p_acc, TAPS, mode="valid")[::OVERSAMPLING][:n]


def _passed_fold(f: np.ndarray) -> np.ndarray:
    """The most of a fold onto f that the triangle average lets through: its response
    sinc^2(pi f' dt) at f' = 5 fs - f, the nearest frequency that folds onto f, is
    (sin(pi f dt) / (pi (1 - f dt)))^2; the folds from m 5 fs +- f are cut more."""
    return (np.sin(np.pi * f * DT) / (np.pi * (1.0 - f * DT))) ** 2


@pytest.mark.parametrize("case", SYSTEMS)
def test_no_folded_lines_between_the_mesh_harmonics(case):
    s = SYSTEMS[case]
    measured = gearsim.simulate(s, **RUN, output="measured", outputs="y_p_acc").y_p_acc
    new, old = _lines(measured), _lines(_pointwise_chain(s, len(measured)))
    f = np.arange(len(new)) * FS / len(measured)
    fm, fr = s.mesh_frequency, s.pinion_rotation_frequency
    mesh, sidebands = (np.round(np.array(x) / f[1]).astype(int) for x in (fm, [fm - fr, fm + fr]))
    # the case is a sensitive one: without the average the pinion-order sidebands are large
    # (5.5 mesh lines with ideal teeth, 3-5 % with the relief, whose pairs take up load
    # without a jump)
    assert np.all(old[sidebands] > 1e-2 * new[mesh])
    # no gear error in the model: a line at mesh +- 25 Hz is a fold, which the average cuts
    # at least to _passed_fold (2e-5 here) ...
    assert np.all(new[sidebands] <= _passed_fold(f[sidebands]) * old[sidebands])
    # ... far below what a fault shows: a 0.5 mm root crack on the paper pair gives 40 Hz
    # sidebands of 6e-4 and 9e-4 of its mesh line
    assert np.all(new[sidebands] <= 1e-4 * new[mesh])
    # everything between the mesh harmonics in the band is folded (on the 25 Hz grid) or
    # leftover transient (off it): the RMS of it is cut at least to what the average lets
    # through at the band's edge, 0.4 fs (7.4e-3)
    harmonic = np.abs(f / fm - np.round(f / fm)) < 1e-9
    between = (f > 0) & (f <= 0.4 * FS) & ~harmonic
    assert np.sqrt(np.sum(new[between] ** 2)) <= _passed_fold(0.4 * FS) * np.sqrt(np.sum(old[between] ** 2))


def _responses(f: np.ndarray) -> dict[str, np.ndarray]:
    """The measured chain's response to the coordinate, its rate and its acceleration at f:
    the FIR's times that of each average over the 5 fs samples (docs/integrator.md §8)."""
    th = 2 * np.pi * f * DT
    fir = np.cos(np.outer(th, np.arange(len(TAPS)) - HALF)) @ TAPS
    return {"coordinate": fir * (10 + 2 * np.cos(th)) / 12,
            "rate": fir * (7 / 6 * np.sinc(th / np.pi) - 1 / 6 * np.sinc(2 * th / np.pi)),
            "acceleration": fir * (2 - 2 * np.cos(th)) / th**2}


@pytest.mark.parametrize("case", SYSTEMS)
def test_lines_in_the_band_are_those_of_the_point_samples_through_the_response(case):
    s = SYSTEMS[case]
    measured = gearsim.simulate(s, **RUN, output="measured", outputs=("y_p", "y_p_vel", "y_p_acc", "mesh_force"))
    points = gearsim.simulate(s, **RUN, outputs="y_p")
    n, fm = len(points.t), s.mesh_frequency
    f = fm * np.arange(1, int(0.4 * FS / fm) + 1)  # every mesh line up to 0.4 fs (7.6 kHz)
    bins = np.round(f * n / FS).astype(int)

    def line(x):
        return np.fft.rfft(x)[bins] * 2 / n

    # a mesh-periodic record's mesh lines in point samples are those of the continuous signal
    # but for what folds onto them, which here is the harmonics from 800 - k on, negligible
    # for the displacement (1/n^3): its lines give the rate's and the acceleration's exactly,
    # times i w and -w^2, and the force's through N = m_p y_p'' + c_b y_p' + k_b y_p
    y, w, h = line(points.y_p), 2 * np.pi * f, _responses(f)
    expected = {
        "y_p": h["coordinate"] * y,
        "y_p_vel": h["rate"] * 1j * w * y,
        "y_p_acc": -h["acceleration"] * w**2 * y,
        "mesh_force": (s.bearing_stiffness * h["coordinate"] + 1j * w * s.bearing_damping * h["rate"]
                       - s.pinion_mass * w**2 * h["acceleration"]) * y,
    }
    droop = 1 - h["acceleration"][-1]
    assert 0.018 < droop < 0.02  # sinc^2 at 7.6 kHz: what the comparison has to resolve
    for name, e in expected.items():
        # amplitude and phase; what is left is integration error and the leftover transient,
        # ~2e-6, and the bound is 1/200 of the droop at the top line
        np.testing.assert_allclose(line(measured.signal(name)), e, rtol=1e-4, err_msg=name)


def test_measured_forces_meet_the_pinion_equations_of_motion():
    s = gearsim.System.paper(friction_coefficient=0.06)
    r = gearsim.simulate(s, duration=0.02, transient=0.01, output="measured")
    for force, z in (("mesh_force", "y_p"), ("friction_force", "x_p")):
        rebuilt = (s.pinion_mass * r.signal(f"{z}_acc") + s.bearing_damping * r.signal(f"{z}_vel")
                   + s.bearing_stiffness * r.signal(z))
        x = r.signal(force)
        assert np.abs(x).max() > 0
        assert np.abs(rebuilt - x).max() <= 1e-12 * np.abs(x).max(), force


def test_the_kernel_records_only_the_coordinates_the_averages_need():
    paper = gearsim.System.paper()
    one = _prepare(paper, 0.01, output="measured", outputs="y_p_acc")
    assert one.outputs.names == ("y_p",) and one.kept.names == ("y_p_acc",)
    some = _prepare(paper, 0.01, output="measured", outputs=("theta_p_vel", "mesh_force", "dte"))
    assert some.outputs.names == ("theta_p", "y_p", "mesh_deflection")
    full = _prepare(paper, 0.01, output="measured")
    assert full.kept is None
    assert full.outputs.names == gearsim.dynamics.COORDINATES + ("mesh_stiffness", "mesh_deflection")
    # points records are what the kernel records
    assert _prepare(paper, 0.01, outputs="y_p_acc").outputs.names == ("y_p_acc",)


def test_filtering_in_chunks_changes_nothing(monkeypatch):
    # from t = 0, where the filter's first inputs are the first average held, over many chunks
    args = {"system": gearsim.System.paper(friction_coefficient=0.06), "duration": 0.01, "output": "measured"}
    whole = gearsim.simulate(**args)
    monkeypatch.setattr(simulation, "_CHUNK", 7)
    chunked = gearsim.simulate(**args)
    for name in ("states", "accelerations", "mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection"):
        a, b = getattr(whole, name), getattr(chunked, name)
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max(), err_msg=name)


@pytest.mark.filterwarnings("ignore:pinion tooth 0 \\(BrokenTooth\\) leaves the mesh:gearsim.errors.ValidityWarning")
def test_the_measured_stiffness_is_the_model_stiffness_at_the_samples():
    # K is a model input, not a transducer signal: unfiltered, it equals the point samples'
    # (a filtered step would ring below 0 where a broken tooth leaves K = 0)
    kw = dict(duration=0.03, transient=0.01, faults=[gearsim.BrokenTooth(0)], outputs=("mesh_stiffness", "y_p_acc"))
    measured = gearsim.simulate(gearsim.System.paper(), output="measured", **kw)
    points = gearsim.simulate(gearsim.System.paper(), output="points", **kw)
    assert np.array_equal(measured.mesh_stiffness, points.mesh_stiffness)
    assert measured.mesh_stiffness.min() == 0.0
