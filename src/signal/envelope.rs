//! Envelope spectrum (docs/signal.md §12; Randall & Antoni 2011): the amplitude spectrum of
//! the mean-removed squared (or plain) envelope of the band-passed analytic signal.

use super::spectrum::{Window, amplitude_spectrum};
use super::{check_fs, check_signal};
use crate::error::{GearError, Result, real};
use crate::options::options;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

options! {
    /// Which envelope is analysed: |z|^2 (squared, Randall & Antoni's preference: its
    /// spectrum is the autocorrelation of the band's spectrum, free of the square-root's
    /// harmonics) or |z| (plain).
    pub enum EnvelopeKind as "kind" {
        Squared = "squared",
        Plain = "plain",
    }
}

/// Checks a band (Hz) for a record of `n` samples at `fs`: inside [0, fs/2] and at least two
/// bins wide, so that the mask keeps at least two lines and the envelope has a spectrum. The
/// edges are allowed, so a kurtogram cell touching 0 Hz or fs/2 can be passed as it is.
pub fn check_band(band: (f64, f64), fs: f64, n: usize) -> Result<()> {
    band_within(band, fs, n, true)
}

/// As `check_band`, the edges excluded: 0 < f1 < f2 < fs/2 (a band that follows a line of
/// nonzero frequency).
pub fn check_open_band(band: (f64, f64), fs: f64, n: usize) -> Result<()> {
    band_within(band, fs, n, false)
}

fn band_within(band: (f64, f64), fs: f64, n: usize, edges: bool) -> Result<()> {
    let (f1, f2) = band;
    let nyquist = fs / 2.0;
    let min_width = 2.0 * fs / n as f64;
    let inside = if edges { f1 >= 0.0 && f2 <= nyquist } else { f1 > 0.0 && f2 < nyquist };
    let ok = f1.is_finite() && f2.is_finite() && inside && f2 - f1 >= min_width;
    if ok {
        return Ok(());
    }
    let le = if edges { "<=" } else { "<" };
    Err(GearError::count(
        "band",
        format!("({}, {})", real(f1), real(f2)),
        format!(
            "(f1, f2) Hz with 0 {le} f1 < f2 {le} fs/2 = {} Hz and f2 - f1 >= 2 fs/N = {} Hz (N = {n} samples)",
            real(nyquist),
            crate::error::general(min_width, 6)
        ),
    ))
}

/// Analytic signal of `x` band-passed by a brick-wall FFT mask over [f1, f2] (inclusive):
/// z = IFFT(2 X mask), negative bins zeroed; without a band, the analytic signal of `x`.
pub fn band_analytic(x: &[f64], fs: f64, band: Option<(f64, f64)>) -> Result<Vec<Complex64>> {
    check_signal("x", x)?;
    check_fs(fs)?;
    let Some((f1, f2)) = band else {
        return super::analytic::analytic_signal(x);
    };
    let n = x.len();
    check_band((f1, f2), fs, n)?;
    let mut planner = FftPlanner::<f64>::new();
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    planner.plan_fft_forward(n).process(&mut buf);
    let df = fs / n as f64;
    for (k, v) in buf.iter_mut().enumerate() {
        let f = k as f64 * df;
        // the analytic signal doubles the positive bins and keeps 0 Hz and fs/2 as they are
        let keep = 2 * k <= n && f >= f1 && f <= f2;
        let gain = if k == 0 || 2 * k == n { 1.0 } else { 2.0 };
        *v = if keep { *v * (gain / n as f64) } else { Complex64::new(0.0, 0.0) };
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    Ok(buf)
}

/// Frequencies (Hz) and amplitudes of the envelope spectrum.
pub fn envelope_spectrum(x: &[f64], fs: f64, band: Option<(f64, f64)>, kind: EnvelopeKind, window: Window) -> Result<(Vec<f64>, Vec<f64>)> {
    let z = band_analytic(x, fs, band)?;
    let e: Vec<f64> = match kind {
        EnvelopeKind::Squared => z.iter().map(|c| c.norm_sqr()).collect(),
        EnvelopeKind::Plain => z.iter().map(|c| c.norm()).collect(),
    };
    amplitude_spectrum(&e, fs, window, true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn am(n: usize) -> Vec<f64> {
        let fs = 20000.0;
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                2.0 * (1.0 + 0.5 * (2.0 * PI * 40.0 * t).cos()) * (2.0 * PI * 3000.0 * t).cos()
            })
            .collect()
    }

    #[test]
    fn am_tone_reads_m_a_and_2_m_a_squared() {
        // A = 2, m = 0.5: plain envelope line m A = 1, squared 2 m A^2 = 4 and m^2 A^2 / 2 = 0.5 at 2 alpha
        let x = am(20000);
        let band = Some((2500.0, 3500.0));
        let (_, plain) = envelope_spectrum(&x, 20000.0, band, EnvelopeKind::Plain, Window::Rectangular).unwrap();
        let (_, sq) = envelope_spectrum(&x, 20000.0, band, EnvelopeKind::Squared, Window::Rectangular).unwrap();
        assert!((plain[40] - 1.0).abs() < 1e-12, "{}", plain[40]);
        assert!((sq[40] - 4.0).abs() < 1e-12 && (sq[80] - 0.5).abs() < 1e-12, "{} {}", sq[40], sq[80]);
        assert!(sq.iter().enumerate().all(|(k, a)| k == 40 || k == 80 || *a < 1e-12));
    }

    #[test]
    fn bands_outside_the_record_are_refused() {
        let x = am(1000);
        for band in [(-1.0, 100.0), (100.0, 10000.5), (3000.0, 2000.0), (100.0, 130.0), (f64::NAN, 200.0)] {
            let e = band_analytic(&x, 20000.0, Some(band)).unwrap_err().to_string();
            assert!(e.starts_with("band = (") && e.contains("fs/2 = 10000.0 Hz and f2 - f1 >= 2 fs/N = 40 Hz"), "{e}");
        }
        assert!(band_analytic(&x, 20000.0, Some((100.0, 140.0))).is_ok());
        // the whole band [0, fs/2] is the analytic signal itself
        let whole = band_analytic(&x, 20000.0, Some((0.0, 10000.0))).unwrap();
        let z = super::super::analytic::analytic_signal(&x).unwrap();
        assert!(whole.iter().zip(&z).all(|(a, b)| (a - b).norm() < 1e-12));
    }
}
