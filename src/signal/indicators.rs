//! Gear condition indicators (docs/signal.md §5; Samuel & Pines 2005; Lebold et al. 2000;
//! Stewart 1977; Martin 1989; Zakrajsek, Townsend & Decker 1993). Kurtosis-type indicators
//! use the Pearson convention: 3 for Gaussian noise.

use super::analytic::analytic_signal;
use super::bands::sideband_centres;
use super::tsa::{Orders, decompose, keep_bins, mesh_order, tsa};
use super::{check_fs, check_signal};
use crate::error::Result;
use realfft::RealFftPlanner;

/// The indicators of one record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indicators {
    pub rms: f64,
    /// max |x|.
    pub peak: f64,
    pub peak_to_peak: f64,
    /// peak / rms (peak = max |x|).
    pub crest_factor: f64,
    /// Pearson kurtosis of x.
    pub kurtosis: f64,
    /// Peak-to-peak of the TSA over the sum of its mesh-harmonic amplitudes.
    pub fm0: f64,
    /// Kurtosis of the difference signal.
    pub fm4: f64,
    /// Sixth normalised moment of the difference signal.
    pub m6a: f64,
    /// Eighth normalised moment of the difference signal.
    pub m8a: f64,
    /// Kurtosis of the residual signal, normalised by the baseline variance when given.
    pub na4: f64,
    /// Kurtosis of the envelope of the TSA band-passed around the mesh frequency.
    pub nb4: f64,
    /// RMS of the difference signal over RMS of the regular signal.
    pub energy_ratio: f64,
    /// Sum of the first six shaft sidebands on each side of the mesh frequency over the mesh
    /// line (amplitudes of the TSA spectrum).
    pub sideband_energy_ratio: f64,
    pub revolutions: usize,
}

/// m-th central moment normalised by the variance^(m/2): N^(m/2-1) sum d^m / (sum d^2)^(m/2).
pub fn normalised_moment(x: &[f64], m: i32) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var: f64 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let mm: f64 = x.iter().map(|v| (v - mean).powi(m)).sum::<f64>() / n;
    mm / var.powi(m / 2)
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Amplitudes of the one-revolution spectrum at integer shaft orders (no window: the TSA holds
/// exactly one revolution).
fn order_amplitudes(rev: &[f64]) -> Result<Vec<f64>> {
    let n = rev.len();
    let plan = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut input = rev.to_vec();
    let mut out = plan.make_output_vec();
    plan.process(&mut input, &mut out).map_err(|e| crate::error::GearError::Geometry(format!("FFT failed: {e}")))?;
    let nyquist = if n % 2 == 0 { n / 2 } else { usize::MAX };
    Ok(out.iter().enumerate().map(|(k, c)| c.norm() * if k == 0 || k == nyquist { 1.0 } else { 2.0 } / n as f64).collect())
}

/// All indicators of `x`, sampled at `fs`, for the gear turning at `rotation_frequency` with
/// mesh frequency `mesh_frequency`. `baseline_variance` (of the residual, e.g. the healthy
/// run's) turns NA4 into the trended form; None uses the record's own variance.
pub fn indicators(
    x: &[f64],
    fs: f64,
    mesh_frequency: f64,
    rotation_frequency: f64,
    sidebands: usize,
    baseline_variance: Option<f64>,
) -> Result<Indicators> {
    check_signal("x", x)?;
    check_fs(fs)?;
    let z = mesh_order(mesh_frequency, rotation_frequency)?;
    let avg = tsa(x, fs, rotation_frequency)?;
    let rev = &avg.average;
    let parts = decompose(rev, 1, Orders { mesh_order: z, mesh_harmonics: 0, shaft_harmonics: 3, sidebands: sidebands.max(1) })?;
    let amps = order_amplitudes(rev)?;
    let mesh_sum: f64 = (1..).map(|h| h * z).take_while(|&k| k < amps.len()).map(|k| amps[k]).sum();
    let (max, min) = rev.iter().fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), &v| (a.max(v), b.min(v)));
    let d = &parts.difference;
    let r = &parts.residual;
    let n = r.len() as f64;
    let r_mean = r.iter().sum::<f64>() / n;
    let r_var = r.iter().map(|v| (v - r_mean).powi(2)).sum::<f64>() / n;
    let r_m4 = r.iter().map(|v| (v - r_mean).powi(4)).sum::<f64>() / n;
    let na4 = r_m4 / baseline_variance.unwrap_or(r_var).powi(2);
    // band-pass the TSA around the mesh frequency (orders z/2 .. 3z/2, the mesh line and its
    // sidebands) and take the kurtosis of its envelope
    let half = (z / 2).max(1);
    let band = keep_bins(rev, |k| k + half >= z && k <= z + half)?;
    let envelope: Vec<f64> = analytic_signal(&band)?.iter().map(|c| c.norm()).collect();
    let ser = if z < amps.len() && amps[z] > 0.0 {
        // the first six shaft-order sidebands of the mesh line (orders z - 6 .. z + 6)
        sideband_centres(z as f64, 1.0, &[1, 2, 3, 4, 5, 6])
            .into_iter()
            .map(|(_, order)| order.round())
            .filter(|&k| k > 0.0 && (k as usize) < amps.len())
            .map(|k| amps[k as usize])
            .sum::<f64>()
            / amps[z]
    } else {
        f64::NAN
    };
    let peak = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let x_rms = rms(x);
    let (xmax, xmin) = x.iter().fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), &v| (a.max(v), b.min(v)));
    let reg_ac: Vec<f64> = {
        let mean = parts.regular.iter().sum::<f64>() / n;
        parts.regular.iter().map(|v| v - mean).collect()
    };
    Ok(Indicators {
        rms: x_rms,
        peak,
        peak_to_peak: xmax - xmin,
        crest_factor: peak / x_rms,
        kurtosis: normalised_moment(x, 4),
        fm0: (max - min) / mesh_sum,
        fm4: normalised_moment(d, 4),
        m6a: normalised_moment(d, 6),
        m8a: normalised_moment(d, 8),
        na4,
        nb4: normalised_moment(&envelope, 4),
        energy_ratio: rms(d) / rms(&reg_ac),
        sideband_energy_ratio: ser,
        revolutions: avg.revolutions,
    })
}
