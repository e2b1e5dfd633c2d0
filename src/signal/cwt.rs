//! Continuous wavelet transform with the analytic Morlet (Gabor) wavelet, by FFT
//! (signal spec 4). In the frequency domain the wavelet at scale s is
//! psi^(s w) = 2 exp(-(s w - w0)^2 / 2) for w > 0 and 0 otherwise; the frequency of a row is
//! f = w0 / (2 pi s) exactly (not PyWavelets' 1/16-quantised centre frequency).
//!
//! Normalisation "l1" (default): the peak of psi^ is 2, so a cosine of amplitude A gives
//! |W| = A on its row (MATLAB cwt, ssqueezepy). "l2": W sqrt(s fs) / 2, the convention of
//! pywt.cwt with the equivalent complex Morlet cmor2.0-(w0 / 2 pi) (|W| = A sqrt(s) / 2).
//! The admissibility correction exp(-w0^2 / 2) is below 1.6e-8 for w0 = 6 and is left out.

use super::tfr::check_memory;
use super::{Precision, check_fs, check_signal};
use crate::error::{GearError, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use rustfft::FftPlanner;
use rustfft::num_complex::{Complex, Complex64};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Normalization {
    L1,
    L2,
}

/// Rows of the CWT at `freqs` (Hz), every `hop`-th sample, row-major complex.
#[allow(clippy::too_many_arguments)]
pub fn cwt<P: Precision>(
    x: &[f64],
    fs: f64,
    freqs: &[f64],
    omega0: f64,
    norm: Normalization,
    hop: usize,
    memory_limit: f64,
    cancel: &AtomicBool,
) -> Result<Vec<Complex<P::Real>>> {
    check_signal("x", x)?;
    check_fs(fs)?;
    if !(omega0.is_finite() && omega0 >= 3.0) {
        return Err(GearError::parameter("omega0", omega0, "a finite number >= 3 (the wavelet stays analytic)"));
    }
    if let Some(f) = freqs.iter().find(|f| !(f.is_finite() && **f > 0.0 && **f <= fs / 2.0)) {
        return Err(GearError::parameter("freqs", *f, format!("frequencies in (0, fs/2 = {}] Hz", fs / 2.0)));
    }
    let n = x.len();
    let hop = hop.max(1);
    let cols = n.div_ceil(hop);
    // zero padding to twice the length keeps the circular convolution from wrapping around
    let m = (2 * n).next_power_of_two();
    check_memory(
        "this CWT",
        (freqs.len() * cols * 2 * P::REAL_BYTES) as f64 + m as f64 * 16.0 * (rayon::current_num_threads() as f64 + 1.0),
        memory_limit,
        "use fewer frequencies, raise hop, or dtype=\"float32\"",
    )?;
    let mut planner = FftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(m);
    let inv = planner.plan_fft_inverse(m);
    let mut spec: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).chain(std::iter::repeat_n(Complex64::new(0.0, 0.0), m - n)).collect();
    fwd.process(&mut spec);
    let dw = 2.0 * std::f64::consts::PI * fs / m as f64; // rad/s per bin
    let rows: Vec<Vec<Complex<P::Real>>> = freqs
        .par_iter()
        .map(|&f| {
            if cancel.load(Ordering::Relaxed) {
                return Vec::new();
            }
            let s = omega0 / (2.0 * std::f64::consts::PI * f);
            let gain = match norm {
                Normalization::L1 => 1.0,
                Normalization::L2 => (s * fs).sqrt() / 2.0,
            };
            let mut buf = vec![Complex64::new(0.0, 0.0); m];
            for k in 1..m.div_ceil(2) {
                let arg = s * k as f64 * dw - omega0;
                if arg.abs() < 40.0 {
                    buf[k] = spec[k] * (2.0 * (-0.5 * arg * arg).exp() * gain / m as f64);
                }
            }
            inv.process(&mut buf);
            buf.into_iter().take(n).step_by(hop).map(P::complex).collect()
        })
        .collect();
    if cancel.load(Ordering::Relaxed) {
        return Err(GearError::Cancelled);
    }
    Ok(rows.concat())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_amplitude_and_ridge() {
        let fs = 20000.0;
        let x: Vec<f64> = (0..4000).map(|i| 2.0 * (2.0 * std::f64::consts::PI * 1000.0 * i as f64 / fs).cos()).collect();
        let freqs = [800.0, 1000.0, 1200.0];
        let w = cwt::<crate::signal::Double>(&x, fs, &freqs, 6.0, Normalization::L1, 1, 1e9, &AtomicBool::new(false)).unwrap();
        let mid = |r: usize| w[r * 4000 + 2000].norm();
        assert!((mid(1) - 2.0).abs() < 1e-6, "{}", mid(1));
        assert!(mid(0) < mid(1) && mid(2) < mid(1));
    }
}
