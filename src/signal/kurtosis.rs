//! Spectral kurtosis by the STFT estimator (docs/signal.md §13; Antoni 2006):
//! SK(f) = <|X_j(f)|^4> / <|X_j(f)|^2>^2 - 2 over the K windowed segments j.

use super::spectrum::Window;
use super::{check_fs, check_signal};
use crate::error::{GearError, Result};
use realfft::RealFftPlanner;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

pub struct SpectralKurtosis {
    pub frequency: Vec<f64>,
    pub kurtosis: Vec<f64>,
    pub segments: usize,
    /// K_eff = K / (1 + 2 sum_l (1 - l/K) rho_l^4), rho_l the window's overlap correlation at
    /// lag l hops: the number of independent segments the estimator's variance 4/K_eff sees.
    pub effective_segments: f64,
}

/// Checks nperseg and hop (signed, as Python passes them) for a record of `n` samples;
/// returns them, the hop defaulting to nperseg/4 (Antoni's 75 % overlap).
pub fn check_segments(n: usize, nperseg: i64, hop: Option<i64>) -> Result<(usize, usize)> {
    if nperseg < 4 || nperseg as u64 > n as u64 {
        return Err(GearError::count("nperseg", nperseg, format!("4 <= nperseg <= len(x) = {n} samples")));
    }
    let hop = hop.unwrap_or(nperseg / 4);
    if hop < 1 || hop > nperseg {
        return Err(GearError::count("hop", hop, format!("1 <= hop <= nperseg = {nperseg} samples")));
    }
    Ok((nperseg as usize, hop as usize))
}

pub fn spectral_kurtosis(x: &[f64], fs: f64, nperseg: i64, hop: Option<i64>, window: Window, correct_bias: bool) -> Result<SpectralKurtosis> {
    check_signal("x", x)?;
    check_fs(fs)?;
    let (nperseg, hop) = check_segments(x.len(), nperseg, hop)?;
    let w = window.coefficients(nperseg);
    let k = 1 + (x.len() - nperseg) / hop;
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nperseg);
    let (mut input, mut out) = (fft.make_input_vec(), fft.make_output_vec());
    let bins = out.len();
    let (mut m2, mut m4) = (vec![0.0; bins], vec![0.0; bins]);
    for j in 0..k {
        let seg = &x[j * hop..j * hop + nperseg];
        for ((dst, v), wi) in input.iter_mut().zip(seg).zip(&w) {
            *dst = v * wi;
        }
        fft.process(&mut input, &mut out).map_err(|e| GearError::Geometry(format!("FFT failed: {e}")))?;
        for (b, c) in out.iter().enumerate() {
            let p = c.norm_sqr();
            m2[b] += p;
            m4[b] += p * p;
        }
    }
    let bias = if correct_bias { Some(bias_correction(&w, bins)) } else { None };
    let kurtosis = (0..bins)
        .map(|b| {
            let mean2 = m2[b] / k as f64;
            let sk = (m4[b] / k as f64) / (mean2 * mean2) - 2.0;
            match &bias {
                Some(c) => sk - c[b],
                // a real input's bins 0 and N/2 are real Gaussian, not circular: SK ~ +1 there
                None if b == 0 || (nperseg % 2 == 0 && b == nperseg / 2) => f64::NAN,
                None => sk,
            }
        })
        .collect();
    Ok(SpectralKurtosis {
        frequency: (0..bins).map(|b| b as f64 * fs / nperseg as f64).collect(),
        kurtosis,
        segments: k,
        effective_segments: effective_segments(&w, hop, k),
    })
}

/// Antoni's correction |W2(2f)|^2 / |W2(0)|^2, W2 the DFT of w^2 (his `SK_W` code): the
/// excess kurtosis of a real Gaussian's bins near 0 and N/2, where X(f) and X(-f) overlap.
fn bias_correction(w: &[f64], bins: usize) -> Vec<f64> {
    let n = w.len();
    let mut w2: Vec<Complex64> = w.iter().map(|v| Complex64::new(v * v, 0.0)).collect();
    FftPlanner::<f64>::new().plan_fft_forward(n).process(&mut w2);
    let zero = w2[0].norm_sqr();
    (0..bins).map(|b| w2[(2 * b) % n].norm_sqr() / zero).collect()
}

fn effective_segments(w: &[f64], hop: usize, k: usize) -> f64 {
    let energy: f64 = w.iter().map(|v| v * v).sum();
    let mut sum = 0.0;
    let mut lag = 1;
    while lag < k && lag * hop < w.len() {
        let rho: f64 = w[lag * hop..].iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / energy;
        sum += (1.0 - lag as f64 / k as f64) * rho.powi(4);
        lag += 1;
    }
    k as f64 / (1.0 + 2.0 * sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impulse_train_is_flat_at_its_analytic_value() {
        // unit impulses every P samples: |X_j| = w[n0] at every f, SK = P sum w^4 / (sum w^2)^2 - 2
        let (p, nperseg, hop) = (500, 256, 4);
        let n = 400 * p + nperseg - hop;
        let x: Vec<f64> = (0..n).map(|i| if i % p == 0 { 1.0 } else { 0.0 }).collect();
        for (window, want) in [(Window::Hann, 1.797743), (Window::Rectangular, -0.046875)] {
            let sk = spectral_kurtosis(&x, 20000.0, nperseg, Some(hop), window, false).unwrap();
            assert!(sk.kurtosis[1..128].iter().all(|v| (v - want).abs() < 5e-7), "{window:?}: {}", sk.kurtosis[1]);
        }
    }

    #[test]
    fn segment_counts_are_checked() {
        let x = vec![0.5; 100];
        let e = |r: Result<(usize, usize)>| r.unwrap_err().to_string();
        assert_eq!(e(check_segments(100, 3, None)), "nperseg = 3 is out of range: 4 <= nperseg <= len(x) = 100 samples");
        assert_eq!(e(check_segments(100, 101, None)), "nperseg = 101 is out of range: 4 <= nperseg <= len(x) = 100 samples");
        assert_eq!(e(check_segments(100, 64, Some(65))), "hop = 65 is out of range: 1 <= hop <= nperseg = 64 samples");
        assert_eq!(e(check_segments(100, 64, Some(0))), "hop = 0 is out of range: 1 <= hop <= nperseg = 64 samples");
        assert_eq!(spectral_kurtosis(&x, 1.0, 64, None, Window::Hann, false).unwrap().segments, 3);
    }
}
