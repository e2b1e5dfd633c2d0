//! Single-sided amplitude spectrum: a sine of amplitude A on an exact bin reads A.

use super::{check_fs, check_signal};
use crate::error::{GearError, Result};
use crate::options::options;
use realfft::RealFftPlanner;

options! {
    /// Spectral windows (periodic forms, as for spectral analysis).
    pub enum Window as "window" {
        Hann = "hann",
        Hamming = "hamming",
        FlatTop = "flattop",
        Rectangular = "rectangular",
    }
}

impl Window {
    /// The periodic window of length n.
    pub fn coefficients(&self, n: usize) -> Vec<f64> {
        let tau = 2.0 * std::f64::consts::PI / n as f64;
        (0..n)
            .map(|i| {
                let p = tau * i as f64;
                match self {
                    Window::Rectangular => 1.0,
                    Window::Hann => 0.5 - 0.5 * p.cos(),
                    Window::Hamming => 0.54 - 0.46 * p.cos(),
                    // SciPy's flat-top coefficients (D'Antona & Ferrero)
                    Window::FlatTop => {
                        0.21557895 - 0.41663158 * p.cos() + 0.277263158 * (2.0 * p).cos() - 0.083578947 * (3.0 * p).cos()
                            + 0.006947368 * (4.0 * p).cos()
                    }
                }
            })
            .collect()
    }

    /// Equivalent noise bandwidth of the length-n window in bins, n sum(w^2) / (sum w)^2: the
    /// factor by which summing a spectrum's squared bins overcounts a line's power.
    pub fn noise_bandwidth(&self, n: usize) -> f64 {
        let w = self.coefficients(n);
        let (s1, s2) = w.iter().fold((0.0, 0.0), |(a, b), v| (a + v, b + v * v));
        n as f64 * s2 / (s1 * s1)
    }
}

/// Frequencies (Hz) and amplitudes of the single-sided spectrum of `x`.
pub fn amplitude_spectrum(x: &[f64], fs: f64, window: Window, detrend: bool) -> Result<(Vec<f64>, Vec<f64>)> {
    check_signal("x", x)?;
    check_fs(fs)?;
    let n = x.len();
    let w = window.coefficients(n);
    let mean = if detrend { x.iter().sum::<f64>() / n as f64 } else { 0.0 };
    let mut input: Vec<f64> = x.iter().zip(&w).map(|(v, wi)| (v - mean) * wi).collect();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut out = fft.make_output_vec();
    fft.process(&mut input, &mut out).map_err(|e| GearError::Geometry(format!("FFT failed: {e}")))?;
    let gain: f64 = w.iter().sum();
    let amplitude = out
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let one_sided = if k == 0 || (n % 2 == 0 && k == n / 2) { 1.0 } else { 2.0 };
            c.norm() * one_sided / gain
        })
        .collect();
    let freqs = (0..out.len()).map(|k| k as f64 * fs / n as f64).collect();
    Ok((freqs, amplitude))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_on_a_bin_reads_its_amplitude() {
        let fs = 1000.0;
        let x: Vec<f64> = (0..1000).map(|i| 0.7 + 2.5 * (2.0 * std::f64::consts::PI * 50.0 * i as f64 / fs).sin()).collect();
        for w in [Window::Rectangular, Window::Hann, Window::Hamming, Window::FlatTop] {
            let (f, a) = amplitude_spectrum(&x, fs, w, true).unwrap();
            assert_eq!(f[50], 50.0);
            assert!((a[50] - 2.5).abs() < 1e-9, "{w:?}: {}", a[50]);
            assert!(a[0].abs() < 1e-9);
        }
    }
}
