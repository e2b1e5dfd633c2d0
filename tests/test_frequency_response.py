"""gearsim.frequency_response: continuation in speed against single long runs, the paper pair's
resonance, identical branches where the model is linear, hysteresis with backlash and an
imposed transmission error (docs/dynamics.md §19)."""

import math

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError

PAPER = gearsim.System.paper()
# light damping, 20 um of half backlash and a 2.5 um mesh-order transmission error: the teeth
# separate every mesh period near the resonance, and the response has two branches at 25 krpm
JUMPY = gearsim.System.paper(mesh_damping_ratio=0.02, backlash=20e-6, transmission_error=((2.5e-6, 1, 0.0),))


def long_run_dte_rms(system, rpm, spm=64, revolutions=6, transient=0.1):
    """The DTE RMS of one run from the static start, settled 0.1 s (40 time constants of the
    slowest mode: its transient is e^-40 of the start), recorded as the continuation does."""
    fm = 25 * rpm / 60
    transient = math.ceil(transient * fm) / fm
    r = gearsim.simulate(system.replace(pinion_rpm=rpm), duration=(revolutions * 25 * spm + 1) / (spm * fm),
                         fs=spm * fm, transient=transient, outputs=("mesh_deflection",))
    u = r.mesh_deflection[:-1]
    return float(np.sqrt(np.mean((u - u.mean()) ** 2)))


def test_the_paper_resonance():
    rpm = [24000.0, 26000.0, 27500.0, 29000.0, 30000.0, 31500.0, 34000.0, 38000.0]
    fr = gearsim.frequency_response(PAPER, rpm, progress=False)
    # measured reference of the model (um): 3 % allows for the rounding of the published values
    np.testing.assert_allclose(fr.dte_rms * 1e6, [0.93, 1.06, 1.11, 1.10, 1.06, 0.95, 0.74, 0.51], rtol=3e-2)
    assert 27000 <= fr.rpm[np.argmax(fr.dte_rms)] <= 29500
    assert np.all(fr.contact_loss_fraction == 0) and np.all(fr.back_contact_fraction == 0)
    # the largest mesh force peaks with the DTE (2.1 times the static force there)
    assert np.all(fr.dynamic_factor > 1) and 27000 <= fr.rpm[np.argmax(fr.dynamic_factor)] <= 29500
    # the static deflection: mean DTE ~ W / K_mean = 851 N / 3.8e8 N/m
    assert fr.dte_mean == pytest.approx(np.full(8, 851.3 / 3.806e8), rel=0.1)


def test_each_speed_equals_a_long_run_from_the_static_start():
    rpm = [22000.0, 28000.0, 33000.0]
    fr = gearsim.frequency_response(PAPER, rpm, progress=False)
    for n, rms in zip(rpm, fr.dte_rms):
        # the continuation settles 10 time constants (e^-10 = 4.5e-5 of the hand-over
        # difference, itself of the order of the response): 1e-3 is a bound with margin
        assert rms == pytest.approx(long_run_dte_rms(PAPER, n), rel=1e-3)


def test_both_branches_coincide_where_the_model_is_linear():
    # without backlash the teeth never separate: one periodic steady state at each speed
    fr = gearsim.frequency_response(PAPER, np.linspace(24000, 32000, 5), direction="both", progress=False)
    assert fr.dte_rms.shape == (2, 5) and fr.up.direction == "up" and fr.down.direction == "down"
    np.testing.assert_allclose(fr.up.dte_rms, fr.down.dte_rms, rtol=1e-3)
    assert fr.jumps() == []


def test_hysteresis_with_backlash():
    fr = gearsim.frequency_response(JUMPY, np.arange(24000.0, 27001.0, 1000.0), direction="both", progress=False)
    jumps = fr.jumps()
    assert [j["rpm"] for j in jumps] == [25000.0] and jumps[0]["size"] > 0.1
    # the up branch jumps into the upper response between 24 and 25 krpm (down: it falls off)
    assert fr.up.jumps()[0]["rpm"] == (24000.0, 25000.0)
    # the teeth separate in the jump region on both branches
    assert np.all(fr.contact_loss_fraction[:, 1:] > 0.2)
    # outside it the two branches and a long run from the static start agree
    assert fr.up.dte_rms[0] == pytest.approx(fr.down.dte_rms[0], rel=1e-3)
    assert fr.up.dte_rms[-1] == pytest.approx(long_run_dte_rms(JUMPY, 27000.0), rel=1e-3)


def test_a_crack_settles_and_records_whole_hunting_periods():
    fr = gearsim.frequency_response(PAPER, [20000.0, 24000.0], crack=gearsim.Crack(1e-3), progress=False)
    # the forcing repeats every 150 mesh periods = 6 pinion revolutions
    assert fr.record_revolutions == 6 and np.allclose(fr.settle_revolutions % 6, 0)
    healthy = gearsim.frequency_response(PAPER, [20000.0, 24000.0], progress=False)
    assert np.all(fr.dte_peak_to_peak > healthy.dte_peak_to_peak)
    with pytest.raises(ParameterError, match=r"record_revolutions = 4 is out of range: a multiple of 6 revolutions"):
        gearsim.frequency_response(PAPER, [20000.0, 24000.0], crack=gearsim.Crack(1e-3), record_revolutions=4)


def test_exports_and_plot():
    import matplotlib

    matplotlib.use("Agg")
    fr = gearsim.frequency_response(JUMPY, [24000.0, 25000.0], direction="both", progress=False,
                                    settle_revolutions=5, record_revolutions=2)
    ds = fr.to_xarray()
    assert ds["dte_rms"].dims == ("branch", "rpm") and ds["dte_rms"].attrs["units"] == "m"
    assert fr.to_dict()["direction"] == "both" and "both, 2 speeds" in repr(fr)
    ax = fr.plot("contact_loss_fraction")
    assert ax.get_ylabel() == "contact_loss_fraction" and len(ax.get_legend().get_texts()) == 2
    assert fr.up.to_xarray()["dte_rms"].dims == ("rpm",)


@pytest.mark.parametrize(("kwargs", "error", "message"), [
    ({"rpm": [24000.0]}, ParameterError, r"rpm = \[24000.0\] is out of range: at least 2 pinion speeds"),
    ({"rpm": []}, ParameterError, r"rpm = \[\] is out of range: at least 2 pinion speeds"),
    ({"rpm": [3000.0, 2000.0]}, ParameterError, "strictly increasing"),
    ({"rpm": [0.0, 2000.0]}, ParameterError, "finite speeds > 0 rev/min"),
    ({"rpm": "fast"}, ParameterTypeError, "rpm must be a 1-D array of pinion speeds"),
    ({"direction": "sideways"}, ParameterError, "direction"),
    ({"samples_per_mesh": 4}, ParameterError, "samples_per_mesh"),
    ({"settle_revolutions": 0}, ParameterError, "settle_revolutions"),
    ({"record_revolutions": 0}, ParameterError, "record_revolutions"),
    ({"system": PAPER.pair}, ParameterTypeError, "system must be a gearsim.System"),
])
def test_bad_input(kwargs, error, message):
    args = {"system": PAPER, "rpm": [2000.0, 3000.0]} | kwargs
    with pytest.raises(error, match=message):
        gearsim.frequency_response(args.pop("system"), args.pop("rpm"), progress=False, **args)


def test_bad_jump_tolerance_and_quantity():
    fr = gearsim.frequency_response(PAPER, [2000.0, 3000.0], progress=False, settle_revolutions=2, record_revolutions=6)
    with pytest.raises(ParameterError, match="tolerance = 0 is out of range: a relative tolerance > 0"):
        fr.jumps(0)
    with pytest.raises(ParameterError, match="quantity"):
        fr.plot("dte")
