//! Continuous wavelet transform with an analytic wavelet, by FFT (docs/signal.md §8). In the
//! frequency domain the wavelet at scale s is psi^(s w) for w > 0 and 0 otherwise:
//!
//! - Morlet (Gabor): psi^(w) = 2 exp(-(w - w0)^2 / 2), peak at w_p = w0. The admissibility
//!   correction exp(-w0^2 / 2) is below 1.6e-8 for w0 = 6 and is left out.
//! - generalised Morse (Olhede & Walden 2002, Lilly & Olhede 2009):
//!   psi^(w) = 2 (w / w_p)^beta exp(-(w^gamma - w_p^gamma)), peak at w_p = (beta / gamma)^(1 / gamma);
//!   written as 2 exp((beta / gamma) (ln q - q + 1)) with q = (w / w_p)^gamma. gamma = 3
//!   (Airy) is the usual choice; beta sets the time-bandwidth product sqrt(beta gamma).
//!
//! The frequency of a row is f = w_p / (2 pi s) exactly (not PyWavelets' 1/16-quantised
//! centre frequency). Normalisation "l1" (default): the peak of psi^ is 2, so a cosine of
//! amplitude A gives |W| = A on its row (MATLAB cwt, ssqueezepy). "l2": W sqrt(s fs) / 2, the
//! convention of pywt.cwt with the equivalent complex Morlet cmor2.0-(w0 / 2 pi)
//! (|W| = A sqrt(s fs) / 2); the Morse wavelet is scaled the same way.

use super::tfr::check_memory;
use super::{Precision, check_fs, check_signal};
use crate::error::{GearError, Result};
use crate::options::options;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use rustfft::FftPlanner;
use rustfft::num_complex::{Complex, Complex64};

options! {
    /// Normalisation of the wavelet: unit L1 norm (a sine of amplitude A reads A) or unit
    /// energy.
    pub enum Normalization as "normalization" {
        L1 = "l1",
        L2 = "l2",
    }
}

options! {
    /// The family of the mother wavelet (its parameters are in `Wavelet`).
    pub enum WaveletFamily as "wavelet" {
        Morlet = "morlet",
        Morse = "morse",
    }
}

/// The mother wavelet (module docs for the formulas).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Wavelet {
    Morlet { omega0: f64 },
    Morse { beta: f64, gamma: f64 },
}

/// Below exp(-MORSE_CUT) (~4e-44 of the peak) a Morse wavelet's bins are left at zero.
const MORSE_CUT: f64 = 100.0;

impl Wavelet {
    fn check(&self) -> Result<()> {
        match *self {
            Wavelet::Morlet { omega0 } if !(omega0.is_finite() && omega0 >= 3.0) => {
                Err(GearError::parameter("omega0", omega0, "a finite number >= 3 (the wavelet stays analytic)"))
            }
            Wavelet::Morse { beta, .. } if !(beta.is_finite() && beta > 0.0) => Err(GearError::parameter("beta", beta, "a finite number > 0")),
            Wavelet::Morse { gamma, .. } if !(gamma.is_finite() && gamma > 0.0) => Err(GearError::parameter("gamma", gamma, "a finite number > 0")),
            _ => Ok(()),
        }
    }

    /// Angular frequency of the peak of psi^ (rad per unit of s w).
    pub fn peak(&self) -> f64 {
        match *self {
            Wavelet::Morlet { omega0 } => omega0,
            Wavelet::Morse { beta, gamma } => (beta / gamma).powf(1.0 / gamma),
        }
    }

    /// Fills buf[k] = spec[k] psi^(s k dw) gain / m for the positive-frequency bins 1 .. m/2 - 1
    /// (m = buf.len(), the inverse FFT's scaling).
    fn apply(&self, spec: &[Complex64], buf: &mut [Complex64], s: f64, dw: f64, gain: f64) {
        let m = buf.len();
        match *self {
            Wavelet::Morlet { omega0 } => {
                for k in 1..m.div_ceil(2) {
                    let arg = s * k as f64 * dw - omega0;
                    if arg.abs() < 40.0 {
                        buf[k] = spec[k] * (2.0 * (-0.5 * arg * arg).exp() * gain / m as f64);
                    }
                }
            }
            Wavelet::Morse { beta, gamma } => {
                // e = (beta / gamma) (ln q - q + 1) <= -MORSE_CUT outside q_lo < q < q_hi, as
                // ln q - q + 1 <= ln q + 1 and <= 1 - q / 2: only the bins inside are computed
                let bg = beta / gamma;
                let q_lo = (-MORSE_CUT / bg - 1.0).exp();
                let q_hi = 2.0 * (1.0 + MORSE_CUT / bg);
                let wp = self.peak();
                let per_bin = s * dw / wp; // w / w_p of bin 1
                let k_lo = ((q_lo.powf(1.0 / gamma) / per_bin).floor() as usize).max(1);
                let k_hi = ((q_hi.powf(1.0 / gamma) / per_bin).ceil() as usize).min(m.div_ceil(2) - 1);
                for k in k_lo..=k_hi {
                    let ln_q = gamma * (per_bin * k as f64).ln();
                    let e = bg * (ln_q - ln_q.exp() + 1.0);
                    if e > -MORSE_CUT {
                        buf[k] = spec[k] * (2.0 * e.exp() * gain / m as f64);
                    }
                }
            }
        }
    }
}

/// Rows of the CWT at `freqs` (Hz), every `hop`-th sample, row-major complex.
#[allow(clippy::too_many_arguments)]
pub fn cwt<P: Precision>(
    x: &[f64],
    fs: f64,
    freqs: &[f64],
    wavelet: Wavelet,
    norm: Normalization,
    hop: usize,
    memory_limit: f64,
    cancel: &AtomicBool,
) -> Result<Vec<Complex<P::Real>>> {
    check_signal("x", x)?;
    check_fs(fs)?;
    wavelet.check()?;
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
            let s = wavelet.peak() / (2.0 * std::f64::consts::PI * f);
            let gain = match norm {
                Normalization::L1 => 1.0,
                Normalization::L2 => (s * fs).sqrt() / 2.0,
            };
            let mut buf = vec![Complex64::new(0.0, 0.0); m];
            wavelet.apply(&spec, &mut buf, s, dw, gain);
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
        let w = cwt::<crate::signal::Double>(&x, fs, &freqs, Wavelet::Morlet { omega0: 6.0 }, Normalization::L1, 1, 1e9, &AtomicBool::new(false)).unwrap();
        let mid = |r: usize| w[r * 4000 + 2000].norm();
        assert!((mid(1) - 2.0).abs() < 1e-6, "{}", mid(1));
        assert!(mid(0) < mid(1) && mid(2) < mid(1));
    }

    #[test]
    fn morse_peaks_at_its_row_with_the_analytic_profile() {
        let fs = 20000.0;
        let x: Vec<f64> = (0..4000).map(|i| 1.5 * (2.0 * std::f64::consts::PI * 1000.0 * i as f64 / fs).cos()).collect();
        let (beta, gamma) = (20.0, 3.0);
        let freqs = [800.0, 1000.0, 1250.0];
        let w = cwt::<crate::signal::Double>(&x, fs, &freqs, Wavelet::Morse { beta, gamma }, Normalization::L1, 1, 1e9, &AtomicBool::new(false)).unwrap();
        for (r, f) in freqs.iter().enumerate() {
            // |W| = A psi^(s w) / 2 with s w / w_p = f0 / f
            let q = (1000.0 / *f).powf(gamma);
            let expected = 1.5 * ((beta / gamma) * (q.ln() - q + 1.0)).exp();
            assert!((w[r * 4000 + 2000].norm() / expected - 1.0).abs() < 1e-9, "{f}: {} vs {expected}", w[r * 4000 + 2000].norm());
        }
        let bad = cwt::<crate::signal::Double>(&x, fs, &freqs, Wavelet::Morse { beta: 0.0, gamma }, Normalization::L1, 1, 1e9, &AtomicBool::new(false));
        assert!(matches!(bad, Err(GearError::Parameter { .. })));
    }
}
