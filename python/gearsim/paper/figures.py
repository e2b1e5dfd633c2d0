"""The figures of :mod:`gearsim.paper` and the claim each one checks.

Every function draws one or more of the paper's figures into the run's output directory and
appends the :class:`~gearsim.paper.Claim` it tests, with the numbers measured on the data it
drew. A claim's ``reproduced`` flag is computed from those numbers, never set by hand.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..plot import (
    plot_crack_family,
    plot_max_components,
    plot_mesh_stiffness,
    plot_residual,
    plot_response,
    plot_spectrum,
    plot_time_frequency,
    plot_waterfall,
)
from ..signal.peaks import max_component, shock_times
from ..signal.spectral import Spectrum, spectrum
from .claims import (DETECTION_Q2, FIG4_Q2, FRICTION, LINE_OVER_FLOOR, MATERIAL, PERIOD_TOLERANCE, Claim, _increasing,
                     _on_lines, _Run, harmonic_share, spectral_floor)

if TYPE_CHECKING:
    from ..dynamics.continuation import FrequencyResponse
    from ..dynamics.response import Response
    from ..dynamics.system import System
    from ..signal.timefrequency import TimeFrequency
    from ..signal.synchronous import Decomposition
    from ..stiffness.geometry import GearPair
    from ..stiffness.iso6336 import Iso6336Stiffness
    from ..stiffness.mesh import MeshStiffness
    from ..studies import Study


#: Amplitude scale of Fig. 11's spectrum: dB re the strongest line shown, over 60 dB. The 40 Hz sidebands
#: stand 18-27 dB below the mesh lines, thin slivers on a linear axis; the bins between them are round-off.
FIG11_SCALE, FIG11_RANGE_DB = "db", 60.0


def _fig(rows: int = 1, height: float = 3.2) -> tuple[Any, Any]:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, 1, figsize=(7.0, height * rows), layout="constrained", squeeze=False)
    return fig, axes[:, 0]


def stiffness(run: _Run, pair: GearPair, healthy: MeshStiffness, family: list[MeshStiffness],
              iso: Iso6336Stiffness) -> None:
    ax = plot_mesh_stiffness(healthy, x="mesh_periods")
    ax.set_title("Fig. 3: healthy TVMS over one mesh period")
    f3 = run.save(ax.figure, "fig03_tvms_healthy.png")
    ax = plot_crack_family(family, [f"q2 = {q2 * 1e3:g} mm" for q2 in FIG4_Q2], x="mesh_periods")
    ax.set_title("Fig. 4: TVMS of one pinion revolution, cracked tooth (45 deg), q2 from 0.02 to 1.6 mm")
    f4 = run.save(ax.figure, "fig04_tvms_cracked.png")
    double = float(healthy.in_contact[1].mean()) if healthy.in_contact.shape[0] > 1 else 0.0
    run.claims.append(Claim(
        "tvms_healthy", [f3], "The TVMS of a healthy gear is a periodic function (Fig. 3).",
        {"contact_ratio": pair.contact_ratio, "min_N_per_m": healthy.min, "max_N_per_m": healthy.max,
         "mean_N_per_m": healthy.mean, "double_contact_share": double,
         "iso6336_c_gamma_alpha_b_N_per_m": iso.mesh, "mean_over_iso6336": healthy.mean / iso.mesh},
        reproduced=bool(abs(healthy.mean / iso.mesh - 1) < 0.15 and abs(double - (pair.contact_ratio - 1)) < 0.01),
        note="Periodic with the mesh period by construction; checked against ISO 6336-1 method B (mean within "
             "15 %) and the double-contact share against contact ratio - 1."))
    mins = np.array([k.min for k in family])
    means = np.array([k.mean for k in family])
    run.claims.append(Claim(
        "tvms_cracked_decreases", [f4], "As the crack grows (q2 from 0.02 to 1.6 mm) the TVMS decreases (Fig. 4).",
        {"q2_m": list(FIG4_Q2), "min_N_per_m": mins, "mean_N_per_m": means,
         "min_drop_vs_healthy": 1 - mins / healthy.min},
        reproduced=bool(_increasing(-mins) and _increasing(-means)),
        note="Stage-2 crack on pinion tooth 0 at 45 deg; the limit line pivots at the tip (gearsim.Crack)."))


def _time_panels(run: _Run, r: Response, coordinate: str, title: str, name: str) -> str:
    fig, axes = _fig(2, 2.6)
    plot_response(r, coordinate, ax=axes[0])
    plot_response(r, f"{coordinate}_vel", ax=axes[1])
    for ax in axes:
        ax.set_xlim(r.t[0], r.t[0] + 0.01)
    fig.suptitle(title)
    return run.save(fig, name)


def _spectrum_figure(run: _Run, s: Spectrum, mesh: float, title: str, name: str) -> str:
    """Draw the Spectrum the claim measures (figure and numbers from the same object)."""
    fig, axes = _fig(1)
    plot_spectrum(s, ax=axes[0], mesh_frequency=mesh, unit="m/s$^2$")
    axes[0].set_title(title)
    return run.save(fig, name)


def healthy_response(run: _Run, r: Response, system: System) -> None:
    mesh = system.mesh_frequency
    f5 = _time_panels(run, r, "y_p", "Fig. 5: pinion y displacement and velocity (healthy)", "fig05_pinion_y.png")
    s = spectrum(r.y_p_acc, r.fs, window="rectangular")
    f6 = _spectrum_figure(run, s, mesh, "Fig. 6: pinion y acceleration spectrum (healthy)", "fig06_pinion_y_spectrum.png")
    band = (s.frequency > 100) & (s.frequency < 1.9 * mesh)
    harmonics = [s.at(k * mesh) for k in range(1, 6)]
    fp = system.pinion_speed / (2 * np.pi)
    floor = spectral_floor(s, (fp, fp * system.pair.pinion.teeth / system.pair.wheel.teeth))
    share = harmonic_share(s, mesh)
    run.claims.append(Claim(
        "healthy_mesh_harmonics", [f5, f6],
        "The healthy pinion response is composed of the meshing frequency (1000 Hz) and its harmonics (Figs. 5-6).",
        {"strongest_line_below_1900_hz": float(s.frequency[band][np.argmax(s.amplitude[band])]),
         "harmonic_amplitudes_m_s2": harmonics, "spectral_floor_m_s2": floor, "energy_share_on_harmonics": share,
         "mean_mesh_deflection_m": float(r.dte.mean()), "y_p_acc_rms_m_s2": float(np.sqrt(np.mean(r.y_p_acc**2)))},
        reproduced=bool(abs(s.frequency[band][np.argmax(s.amplitude[band])] - mesh) < 1e-6 and share > 0.99
                        and min(harmonics) > LINE_OVER_FLOOR * floor),
        note="Energy share on the k x 1000 Hz bins of a whole-hunting-period record; floor = median of the bins "
             "off the 40 Hz and 33.3 Hz shaft orders."))


def friction(run: _Run, study: Study, system: System) -> None:
    mesh = system.mesh_frequency
    i = int(np.argmin(np.abs(study.values - FRICTION)))
    r = study.responses[i]
    f7 = _time_panels(run, r, "x_p", f"Fig. 7: pinion x displacement and velocity (mu = {FRICTION})",
                      "fig07_pinion_x.png")
    s = spectrum(r.x_p_acc, r.fs, window="rectangular")
    f8 = _spectrum_figure(run, s, mesh, f"Fig. 8: pinion x acceleration spectrum (mu = {FRICTION})",
                          "fig08_pinion_x_spectrum.png")
    ax = plot_waterfall(study, fmax=6000.0)
    ax.set_title("Fig. 9: pinion x acceleration spectrum against the friction coefficient")
    f9 = run.save(ax.figure, "fig09_spectrum_vs_friction.png")
    x0 = float(np.max(np.abs(study.responses[0].x_p))) if study.values[0] == 0 else float("nan")
    run.claims.append(Claim(
        "friction_x_response", [f7, f8],
        "With mu = 0 there is no x vibration; with friction the x response is composed of the meshing frequency "
        "and its harmonics (Figs. 7-8).",
        {"max_abs_x_p_at_mu0_m": x0, "mu": float(study.values[i]), "x_p_rms_m": float(np.sqrt(np.mean(r.x_p**2))),
         "energy_share_on_harmonics": harmonic_share(s, mesh)},
        reproduced=bool(x0 == 0.0 and harmonic_share(s, mesh) > 0.9),
        note="x is driven only by friction, so it is exactly zero at mu = 0 (no tolerance)."))
    h1 = study.line(mesh)
    total = study.mesh_harmonics(5).sum(axis=1)
    nz = study.values > 0
    run.claims.append(Claim(
        "friction_grows_with_mu", [f9],
        "As the friction coefficient increases, the meshing-frequency amplitudes of x increase (Fig. 9).",
        {"mu": study.values, "x_acc_at_1000_hz_m_s2": h1, "x_acc_sum_5_harmonics_m_s2": total,
         "per_unit_mu_at_1000_hz": h1[nz] / study.values[nz]},
        reproduced=bool(_increasing(h1) and _increasing(total)),
        note="per_unit_mu shows how close to linear in mu the growth is (docs/dynamics.md §14)."))


def backlash_healthy(run: _Run, study: Study) -> None:
    ax = plot_waterfall(study, fmax=6000.0)
    ax.set_title("Fig. 10: pinion y acceleration spectrum against the backlash half gap b (healthy)")
    f10 = run.save(ax.figure, "fig10_spectrum_vs_backlash.png")
    h = study.mesh_harmonics(3)
    change = float(np.max(np.abs(h - h[0]) / h[0]))
    run.claims.append(Claim(
        "backlash_changes_spectrum", [f10],
        "The meshing-frequency amplitudes vary with the backlash b, because the teeth pass through the dead zone "
        "and impact (Fig. 10).",
        {"b_m": study.values, "y_acc_harmonics_1_3_m_s2": h, "max_relative_change": change,
         "contact_lost": study.contact_lost},
        reproduced=bool(change > MATERIAL),
        note=("Reproduced: the spectrum changes with b." if change > MATERIAL else
              "Not reproduced by gearsim's corrected model: with the dead zone on the full mesh deflection "
              "(docs/dynamics.md §4) the teeth never separate at 20 N m and 2400 rpm (the dynamic deflection stays "
              "above 1.4 um of 2.4 um mean, also at speeds up to 15000 rpm), so b only shifts the mean "
              "deflection and the spectrum is unchanged. The paper's impacts need a separation the corrected "
              "equations do not produce here.")))


def cracked_response(run: _Run, r: Response, healthy: Response, growth: Study, index: int, system: System) -> None:
    mesh = system.mesh_frequency
    fig, axes = _fig(2, 3.0)
    plot_response(r, "y_p_acc", ax=axes[0])
    axes[0].set_xlim(r.t[0], r.t[0] + 0.1)
    s = spectrum(r.y_p_acc, r.fs, window="rectangular")
    plot_spectrum(s, ax=axes[1], mesh_frequency=mesh, sideband_spacing=40.0, fmax=3500.0, unit="m/s$^2$",
                  scale=FIG11_SCALE, dynamic_range=FIG11_RANGE_DB)
    fig.suptitle(f"Fig. 11: cracked pinion (q2 = {DETECTION_Q2 * 1e3:g} mm): y acceleration and spectrum")
    f11 = run.save(fig, "fig11_cracked_response.png")
    sb = growth.sidebands(3)
    near = (np.abs(s.frequency - mesh) <= 200.0) & (np.abs(s.frequency - mesh) > 1.0)
    power = s.amplitude[near] ** 2
    share_40 = float(power[_on_lines(s, 40.0)[near]].sum() / power.sum())
    strongest = np.sort(s.frequency[near][np.argsort(s.amplitude[near])[-4:]])
    run.claims.append(Claim(
        "crack_sidebands", [f11],
        "A cracked pinion tooth makes sidebands appear around the meshing frequency and its harmonics (Fig. 11).",
        {"sidebands_healthy_m_s2": float(sb[0]), "sidebands_cracked_m_s2": float(sb[index]),
         "sideband_ratio_cracked_over_healthy": float(sb[index] / sb[0]) if sb[0] > 0 else None,
         "share_of_800_1200_hz_energy_on_40_hz_lines": share_40,
         "four_strongest_lines_800_1200_hz": strongest},
        reproduced=bool(sb[index] > LINE_OVER_FLOOR * sb[0] and share_40 > 0.99),
        note="Sidebands = sum of the +-40 Hz lines of the first three mesh harmonics. In the healthy run both gears "
             "are uniform, so the response repeats every mesh period and these bins hold only the decaying "
             "transient. The once-per-revolution shock spreads over many sideband orders (the strongest are not "
             "the first), all on the 40 Hz grid."))


def residual_signal(run: _Run, d: Decomposition) -> None:
    fig = plot_residual(d, rotation_frequency=40.0, fmax=10000.0, unit="m/s$^2$")
    fig.suptitle("Fig. 12: residual of the cracked pinion's y acceleration")
    f12 = run.save(fig, "fig12_residual.png")
    peaks = shock_times(d.residual, d.fs)
    periods = np.diff(peaks)
    run.claims.append(Claim(
        "residual_shocks", [f12],
        "The residual signal shows a periodic shock with the pinion's rotation period, 0.025 s (Fig. 12).",
        {"shock_times_s": peaks, "periods_s": periods,
         "median_period_s": float(np.median(periods)) if periods.size else None},
        reproduced=bool(periods.size >= 2 and np.all(np.abs(periods - 0.025) < PERIOD_TOLERANCE)),
        note="Peaks of |residual| above half-way between its median and maximum, at least 10 ms apart."))


def backlash_cracked(run: _Run, study: Study) -> None:
    ax = plot_waterfall(study, fmax=4000.0)
    ax.set_title("Fig. 13: cracked pinion, y acceleration spectrum against b")
    f13 = run.save(ax.figure, "fig13_backlash_cracked.png")
    ax = plot_waterfall(study, fmin=800.0, fmax=1200.0)
    ax.set_title("Fig. 14: zoom of Fig. 13 around the mesh frequency")
    f14 = run.save(ax.figure, "fig14_backlash_zoom.png")
    sb = study.sidebands(3)
    grows = _increasing(sb) and sb[-1] > (1 + MATERIAL) * sb[0]  # a rise, not round-off
    run.claims.append(Claim(
        "backlash_grows_sidebands", [f13, f14],
        "The sideband magnitude increases with backlash (Figs. 13-14).",
        {"b_m": study.values, "sidebands_m_s2": sb, "max_relative_change": float(np.max(np.abs(sb - sb[0]) / sb[0])),
         "contact_lost": study.contact_lost},
        reproduced=bool(grows),
        note=("Reproduced: the sidebands grow with b." if grows else
              "Not reproduced, for the reason of Fig. 10: without tooth separation b does not enter the dynamics, "
              "and the sidebands are equal for every b (to the integration tolerance).")))


def time_frequency(run: _Run, tfrs: list[TimeFrequency], raw: TimeFrequency) -> None:
    names = {"cwt": ("fig15_cwt.png", "Fig. 15: CWT (analytic Morlet)"),
             "spwvd": ("fig16_spwvd.png", "Fig. 16: SPWVD"),
             "stransform": ("fig17_stransform.png", "Fig. 17: S-transform")}
    files = []
    for tfr in tfrs:
        fig = plot_time_frequency([tfr], fmax=9000.0)
        name, title = names[tfr.kind]
        fig.axes[0].set_title(f"{title} of the cracked pinion's residual")
        files.append(run.save(fig, name))
    comps = [max_component(t) for t in tfrs]
    fig = plot_max_components(comps, expected_period=0.025)
    fig.suptitle("Fig. 18: maximum of the extracted components")
    f18 = run.save(fig, "fig18_max_components.png")
    periods = {m.kind: m.periods() for m in comps}
    contrast = {m.kind: float(np.mean(np.interp(m.peaks, m.t, m.values)) / np.median(m.values)) for m in comps}
    ok = all(p.size >= 2 and np.all(np.abs(p - 0.025) < PERIOD_TOLERANCE) for p in periods.values())
    run.claims.append(Claim(
        "tfr_detect_shocks", files,
        "CWT, SPWVD and the S-transform show the shocks of the cracked tooth in the time-frequency plane (Figs. 15-17).",
        {"periods_s": periods, "median_period_s": {k: float(np.median(p)) if p.size else None
                                                   for k, p in periods.items()}},
        reproduced=bool(ok),
        note="Each transform of the residual; peaks of the maximum over frequency every 25 ms +- 0.5 ms."))
    mean_raw = raw.magnitude.mean(axis=1)
    peak_f = float(raw.f[int(np.argmax(mean_raw))])
    harmonics = {f"{k}000_hz": float(np.interp(k * 1000.0, raw.f, mean_raw)) for k in range(1, 9)}
    run.claims.append(Claim(
        "tfr_peak_2000_hz", [files[2]],
        "The time-frequency maps show the spectrum's maximum peak at 2000 Hz and the resonance around it.",
        {"strongest_frequency_hz": peak_f, "time_mean_abs_st_at_harmonics_m_s2": harmonics},
        reproduced=bool(abs(peak_f - 2000.0) <= 50.0),
        note="Time average of |S-transform| of the raw cracked signal (not the residual), 250-9000 Hz. "
             + ("" if abs(peak_f - 2000.0) <= 50.0 else
                "Not reproduced: which mesh harmonic is strongest depends on where the model's modes sit (dynamics "
                "docs/dynamics.md §12: 5.4, 6.1-7.3 kHz); with the paper's parameters as corrected, the harmonics near those "
                "modes dominate, not 2000 Hz.")))
    sharper = {k: bool(contrast[k] > (1 + MATERIAL) * contrast["cwt"]) for k in ("spwvd", "stransform")}
    run.claims.append(Claim(
        "spwvd_st_extract_more", [f18],
        "SPWVD and ST extract the shocks more sharply than the CWT (Fig. 18).",
        {"peak_over_median": contrast},
        reproduced=bool(sharper["spwvd"] and sharper["stransform"]),
        note=f"Contrast = mean height of the detected peaks over the median of the maximum-component curve; "
             f"sharper means at least {100 * MATERIAL:g} % above the CWT's. Sharper than the CWT: "
             + ", ".join(f"{k} {'yes' if ok else 'no'}" for k, ok in sharper.items()) + "."))


def crack_growth(run: _Run, study: Study) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.6), layout="constrained")
    lengths = study.values * 1e3
    rec = study.records()
    for key, label in (("fm4", "FM4"), ("na4", "NA4"), ("kurtosis", "kurtosis")):
        axes[0].plot(lengths, [row[key] for row in rec], "o-", label=label)
    axes[0].set_xlabel("crack length from the root (mm)")
    axes[0].set_ylabel("indicator (-)")
    axes[0].legend()
    axes[0].grid(alpha=0.3)
    axes[1].semilogy(lengths, [row["sideband_energy_ratio"] for row in rec], "o-", label="SER")
    axes[1].semilogy(lengths, study.sidebands(3), "s--", label="sidebands (m/s$^2$)")
    axes[1].set_xlabel("crack length from the root (mm)")
    axes[1].legend()
    axes[1].grid(alpha=0.3)
    fig.suptitle("Beyond the paper: condition indicators as the crack grows (healthy, then Fig. 4's family)")
    name = run.save(fig, "fig19_indicators_vs_crack.png")
    fm4 = np.array([row["fm4"] for row in rec])
    ser = np.array([row["sideband_energy_ratio"] for row in rec])
    run.claims.append(Claim(
        "indicators_track_crack", [name],
        "(Beyond the paper) Condition indicators grow with the crack (Mohammed et al. 2015; docs/dynamics.md §16).",
        {"crack_length_m": study.values, "fm4": fm4, "sideband_energy_ratio": ser,
         "sidebands_m_s2": study.sidebands(3)},
        reproduced=bool(_increasing(study.sidebands(3)) and _increasing(ser)),
        note="Records of the y acceleration; FM4 on the difference signal, SER on the TSA."))


def backlash_real_teeth(run: _Run, study: Study, grade: int, seed: int) -> None:
    ax = plot_waterfall(study, fmax=6000.0)
    ax.set_title(f"Beyond the paper: spectrum against b with ISO 1328 grade {grade} errors (seed {seed})")
    name = run.save(ax.figure, "fig20_backlash_real_teeth.png")
    h = study.mesh_harmonics(3)
    change = np.max(np.abs(h - h[0]) / h[0], axis=1)
    beyond = float(np.max(np.abs(h[1:] - h[1]) / h[1])) if len(h) > 1 else 0.0
    run.claims.append(Claim(
        "backlash_matters_with_real_teeth", [name],
        f"(Beyond the paper) With manufacturing errors (ISO 1328 grade {grade}) single tooth pairs open at the "
        "paper's operating point, so the dead zone acts and the spectrum depends on the backlash "
        "(docs/real_gears.md).",
        {"b_m": study.values, "y_acc_harmonics_1_3_m_s2": h, "max_relative_change_vs_b0": change,
         "max_relative_change_among_b_gt_0": beyond, "contact_lost": study.contact_lost},
        reproduced=bool(np.all(study.contact_lost) and change.max() > MATERIAL),
        note=("Every record loses contact somewhere (pitch deviations of a few um exceed the 2.4 um mean "
              "deflection). The spectrum changes between b = 0, where an opened pair at once meets its back "
              "flank, and b > 0; among b > 0 the pairs open but never reach the back flanks, and the spectra "
              f"agree to {beyond:.1e}: the half gap matters only while back-flank contact happens.")))



def backlash_frequency_response(run: _Run, gap: FrequencyResponse, no_gap: FrequencyResponse) -> None:
    fig, (ax,) = _fig(height=4.0)
    no_gap.plot(ax=ax)
    gap.plot(ax=ax)
    curves = [line for line in ax.lines if line.get_label().startswith("sweep")]
    for line, label in zip(curves, ("b = 0, up", "b = 0, down", "b = 20 um, up", "b = 20 um, down")):
        line.set_label(label)
    ax.legend(fontsize="small")
    ax.set_title("Beyond the paper: sweeps with and without backlash (2.5 um TE, zeta 0.02)", fontsize="medium")
    name = run.save(ax.figure, "fig21_backlash_frequency_response.png")
    assert gap.up is not None and gap.down is not None and no_gap.up is not None
    apart = np.any(gap.contact_loss_fraction > 0, axis=0)
    jumps = gap.jumps()
    at = [j["rpm"] for j in jumps]
    where = bool(jumps) and all(apart[list(gap.rpm).index(r)] for r in at)
    change = np.abs(gap.up.dte_rms - no_gap.up.dte_rms) / no_gap.up.dte_rms
    run.claims.append(Claim(
        "backlash_changes_response_where_teeth_separate", [name],
        "(Beyond the paper) Backlash changes the response where the teeth separate: with a transmission error "
        "larger than the static deflection and light damping, all pairs leave contact over part of each mesh period "
        "near the mesh resonance, and there the response has two branches, the up and down sweeps part; without "
        "backlash the back flanks catch the teeth at once, the model stays linear and the sweeps coincide "
        "(docs/dynamics.md §19).",
        {"rpm": gap.rpm, "contact_loss_fraction_up": gap.up.contact_loss_fraction,
         "dte_rms_up_m": gap.up.dte_rms, "dte_rms_down_m": gap.down.dte_rms,
         "dte_rms_without_backlash_m": no_gap.up.dte_rms, "branches_differ_at_rpm": at,
         "branches_differ_without_backlash_at_rpm": [j["rpm"] for j in no_gap.jumps()],
         "max_relative_change_vs_no_backlash": float(change.max())},
        reproduced=bool(where and not no_gap.jumps()),
        note=("The paper's operating point never separates the teeth (Figs. 10, 13-14), so backlash does not enter; "
              "this sweep goes where it does. Contact loss here is the mesh-level share of samples with |u| <= b; "
              "single pairs open and close at every speed of the sweep.")))
