"""`gearsim paper --quick` end to end: every figure, summary.json and report.html, and each
of the paper's statements asserted with the number the run measured."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

FIGURES = [
    "fig03_tvms_healthy.png", "fig04_tvms_cracked.png", "fig05_pinion_y.png", "fig06_pinion_y_spectrum.png",
    "fig07_pinion_x.png", "fig08_pinion_x_spectrum.png", "fig09_spectrum_vs_friction.png",
    "fig10_spectrum_vs_backlash.png", "fig11_cracked_response.png", "fig12_residual.png",
    "fig13_backlash_cracked.png", "fig14_backlash_zoom.png", "fig15_cwt.png", "fig16_spwvd.png",
    "fig17_stransform.png", "fig18_max_components.png", "fig19_indicators_vs_crack.png",
    "fig20_backlash_real_teeth.png", "fig21_backlash_frequency_response.png",
]


@pytest.fixture(scope="module")
def paper(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict, str]:
    out = tmp_path_factory.mktemp("paper")
    run = subprocess.run([sys.executable, "-m", "gearsim", "paper", "--quick", "--out", str(out)],
                         capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"}, timeout=600)
    assert run.returncode == 0, run.stderr
    summary = json.loads((out / "summary.json").read_text())
    return out, {c["id"]: c for c in summary["claims"]}, run.stdout


def test_every_figure_is_a_nonempty_image(paper):
    import matplotlib.image

    out, claims, _ = paper
    for name in FIGURES:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        image = matplotlib.image.imread(out / name)
        assert image.shape[0] > 200 and image.shape[1] > 400, name
        assert image[..., :3].std() > 0.05, f"{name} is blank"
    shown = {f for c in claims.values() for f in c["figures"]}
    assert shown == set(FIGURES)


def test_report_sets_each_claim_beside_its_figures(paper):
    out, claims, stdout = paper
    page = (out / "report.html").read_text()
    for cid, c in claims.items():
        assert f'id="{cid}"' in page
        for f in c["figures"]:
            assert f'src="{f}"' in page
    assert "[12/12] report" in stdout  # progress is shown


def test_mesh_line_and_harmonics(paper):
    m = paper[1]["healthy_mesh_harmonics"]["measured"]
    assert m["strongest_line_below_1900_hz"] == 1000.0
    # every one of the first five harmonics stands at least 1e6 above the off-line floor
    assert min(m["harmonic_amplitudes_m_s2"]) > 1e6 * m["spectral_floor_m_s2"]
    assert m["energy_share_on_harmonics"] > 0.999999


def test_sidebands_only_with_the_crack(paper):
    c = paper[1]["crack_sidebands"]
    m = c["measured"]
    assert c["reproduced"]
    assert m["sidebands_healthy_m_s2"] < 1e-9 * m["sidebands_cracked_m_s2"]
    assert m["sidebands_cracked_m_s2"] > 1.0  # m/s^2: a visible line, not round-off
    assert m["share_of_800_1200_hz_energy_on_40_hz_lines"] > 0.999
    assert all(f % 40.0 == 0.0 for f in m["four_strongest_lines_800_1200_hz"])


def test_residual_shocks_every_pinion_revolution(paper):
    m = paper[1]["residual_shocks"]["measured"]
    assert len(m["periods_s"]) >= 5  # 0.15 s record: six shocks
    np.testing.assert_allclose(m["periods_s"], 0.025, atol=1e-9)  # on the sample grid exactly


def test_time_frequency_maxima_every_revolution(paper):
    m = paper[1]["tfr_detect_shocks"]["measured"]
    for kind in ("cwt", "spwvd", "stransform"):
        np.testing.assert_allclose(m["periods_s"][kind], 0.025, atol=5e-4)


def test_x_is_zero_without_friction_and_grows_with_mu(paper):
    claims = paper[1]
    assert claims["friction_x_response"]["measured"]["max_abs_x_p_at_mu0_m"] == 0.0
    m = claims["friction_grows_with_mu"]["measured"]
    h1 = np.array(m["x_acc_at_1000_hz_m_s2"])
    assert h1[0] == 0.0 and np.all(np.diff(h1) > 0)
    # nearly linear: the 1000 Hz line per unit mu varies by less than 1 % over mu = 0.02-0.1
    per = np.array(m["per_unit_mu_at_1000_hz"])
    assert per.max() / per.min() < 1.01


def test_backlash_leaves_the_spectrum_unchanged_without_separation(paper):
    # The paper's Figs. 10, 13-14 claim that the spectrum, and the sidebands, grow with b. With
    # the dead zone on the full mesh deflection the teeth never separate at the paper's
    # operating point, so b does not enter the dynamics; gearsim reports the claim as not
    # reproduced and this test holds that measurement (it fails if separation ever appears
    # or if b starts to leak into a contact-locked run).
    for cid in ("backlash_changes_spectrum", "backlash_grows_sidebands"):
        c = paper[1][cid]
        assert not c["reproduced"]
        assert not any(c["measured"]["contact_lost"])
        assert c["measured"]["max_relative_change"] < 1e-5


def test_cracked_tvms_decreases_with_q2(paper):
    m = paper[1]["tvms_cracked_decreases"]["measured"]
    assert m["q2_m"] == [0.02e-3, 0.4e-3, 0.8e-3, 1.2e-3, 1.6e-3]
    assert np.all(np.diff(m["min_N_per_m"]) < 0) and np.all(np.diff(m["mean_N_per_m"]) < 0)
    assert paper[1]["tvms_healthy"]["measured"]["contact_ratio"] == pytest.approx(1.632583, abs=1e-6)


def test_indicators_grow_with_the_crack(paper):
    m = paper[1]["indicators_track_crack"]["measured"]
    assert np.all(np.diff(m["sidebands_m_s2"]) > 0)
    assert np.all(np.diff(m["sideband_energy_ratio"]) > 0)
    assert m["fm4"][-1] > 2 * m["fm4"][0]


def test_backlash_matters_once_real_teeth_separate(paper):
    # With grade-6 errors single pairs open at the paper's operating point: the dead zone acts.
    # b = 0 (an opened pair meets its back flank at once) differs from every b > 0 by far more
    # than round-off, and among b > 0 the flanks never reach the back side, so those spectra
    # agree to the integration tolerance (rtol 1e-8 on a signal of ~1e3 m/s^2).
    c = paper[1]["backlash_matters_with_real_teeth"]
    m = c["measured"]
    assert c["reproduced"] and all(m["contact_lost"])
    assert min(m["max_relative_change_vs_b0"][1:]) > 0.01
    assert m["max_relative_change_among_b_gt_0"] < 1e-5


def test_backlash_changes_the_response_where_the_teeth_separate(paper):
    # A transmission error larger than the static deflection separates the teeth near the mesh
    # resonance: there, and only where all pairs leave contact, the sweeps up and down part;
    # without backlash the model is linear and they coincide
    c = paper[1]["backlash_changes_response_where_teeth_separate"]
    m = c["measured"]
    assert c["reproduced"] and m["branches_differ_at_rpm"] and not m["branches_differ_without_backlash_at_rpm"]
    lost = dict(zip(m["rpm"], m["contact_loss_fraction_up"]))
    assert all(lost[r] > 0 for r in m["branches_differ_at_rpm"])
    assert any(f == 0 for f in m["contact_loss_fraction_up"]) and m["max_relative_change_vs_no_backlash"] > 0.01
