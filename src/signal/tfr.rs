//! Time-frequency distributions: the smoothed pseudo Wigner-Ville distribution with MATLAB
//! `tfrspwv` semantics (docs/signal.md §7, computed by per-lag time smoothing) and the
//! S-transform in the PyPI `stockwell` convention (5.2). Both compute only the requested
//! band of rows and every `hop`-th column, and check the output size against a memory limit
//! before allocating.

use super::analytic::analytic_signal;
use super::{Precision, check_fs, check_signal};
use crate::error::{GearError, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use rustfft::FftPlanner;
use rustfft::num_complex::{Complex, Complex64};

/// Bytes a transform would allocate, checked against `limit` before any allocation.
pub fn check_memory(what: &str, bytes: f64, limit: f64, advice: &str) -> Result<()> {
    if bytes > limit {
        return Err(GearError::Memory(format!(
            "{what} would need {:.3} GiB (limit {:.3} GiB): {advice}",
            bytes / 1073741824.0,
            limit / 1073741824.0
        )));
    }
    Ok(())
}

/// Smoothing windows and grid of an SPWVD.
#[derive(Debug, Clone)]
pub struct SpwvdOptions {
    /// Time-smoothing window g (odd length).
    pub g: Vec<f64>,
    /// Lag (frequency-smoothing) window h (odd length); normalised to 1 at its centre.
    pub h: Vec<f64>,
    /// Frequency bins N_f: row k is f = k fs / (2 N_f).
    pub n_freqs: usize,
    pub hop: usize,
    /// Rows [first_row, last_row] are returned.
    pub first_row: usize,
    pub last_row: usize,
    pub memory_limit: f64,
}

/// Time smoothing of one lag product by g, renormalised over the part of g that meets valid
/// samples (MATLAB's edge renormalisation): sum_p g[Lg+p] K[n-p] / sum_p g[Lg+p] valid[n-p].
/// The numerator is a direct sum at the output columns for short windows and an FFT
/// convolution over the whole record for long ones (docs/signal.md §7); the denominator comes
/// from prefix sums of g.
struct Smoother {
    g: Vec<f64>,
    /// prefix[i] = g[0] + ... + g[i-1]
    prefix: Vec<f64>,
    fft: Option<(usize, std::sync::Arc<dyn rustfft::Fft<f64>>, std::sync::Arc<dyn rustfft::Fft<f64>>, Vec<Complex64>)>,
}

impl Smoother {
    fn new(g: &[f64], n: usize, cols: usize) -> Self {
        let mut prefix = vec![0.0; g.len() + 1];
        for (i, w) in g.iter().enumerate() {
            prefix[i + 1] = prefix[i] + w;
        }
        let len = (n + g.len()).next_power_of_two();
        let direct_cost = (cols * g.len()) as f64;
        let fft_cost = 4.0 * len as f64 * (len as f64).log2();
        let fft = (direct_cost > fft_cost).then(|| {
            let mut planner = FftPlanner::<f64>::new();
            let fwd = planner.plan_fft_forward(len);
            let inv = planner.plan_fft_inverse(len);
            let mut gs: Vec<Complex64> = g.iter().map(|&w| Complex64::new(w / len as f64, 0.0)).collect();
            gs.resize(len, Complex64::new(0.0, 0.0));
            fwd.process(&mut gs);
            (len, fwd, inv, gs)
        });
        Smoother { g: g.to_vec(), prefix, fft }
    }

    /// K valid on lo..=hi (zero elsewhere); results at `cols` into `out`.
    fn smooth(&self, k: &[Complex64], lo: usize, hi: usize, cols: &[usize], out: &mut [Complex64]) {
        let lg = (self.g.len() - 1) as isize / 2;
        let den = |n: usize| {
            let p_min = (n as isize - hi as isize).max(-lg);
            let p_max = (n as isize - lo as isize).min(lg);
            if p_max < p_min { 0.0 } else { self.prefix[(p_max + lg + 1) as usize] - self.prefix[(p_min + lg) as usize] }
        };
        match &self.fft {
            None => {
                for (c, &n) in cols.iter().enumerate() {
                    let p_min = (n as isize - hi as isize).max(-lg);
                    let p_max = (n as isize - lo as isize).min(lg);
                    let mut num = Complex64::new(0.0, 0.0);
                    for p in p_min..=p_max {
                        num += k[(n as isize - p) as usize] * self.g[(lg + p) as usize];
                    }
                    let d = den(n);
                    out[c] = if d != 0.0 { num / d } else { Complex64::new(0.0, 0.0) };
                }
            }
            Some((len, fwd, inv, gs)) => {
                let mut buf = vec![Complex64::new(0.0, 0.0); *len];
                buf[lo..=hi].copy_from_slice(&k[lo..=hi]);
                fwd.process(&mut buf);
                for (b, w) in buf.iter_mut().zip(gs) {
                    *b *= w;
                }
                inv.process(&mut buf);
                for (c, &n) in cols.iter().enumerate() {
                    let d = den(n);
                    // full linear convolution: the value for sample n sits at n + Lg
                    out[c] = if d != 0.0 { buf[n + lg as usize] / d } else { Complex64::new(0.0, 0.0) };
                }
            }
        }
    }
}

/// Sample indices of the SPWVD columns (every `hop`-th sample of a length-n record) and the
/// frequencies of rows first_row..=last_row (Hz).
pub fn spwvd_axes(n: usize, fs: f64, o: &SpwvdOptions) -> (Vec<usize>, Vec<f64>) {
    let cols = (0..n).step_by(o.hop.max(1)).collect();
    let freqs = (o.first_row..=o.last_row).map(|k| k as f64 * fs / (2.0 * o.n_freqs as f64)).collect();
    (cols, freqs)
}

/// SPWVD of the analytic signal of x: row-major (rows, columns), columns at
/// `spwvd_axes(..).0`. The lag products are smoothed in f64 (O(N) memory); the
/// (N_f x columns) lag table, its column FFTs and the output are in `P::Real`.
pub fn spwvd<P: Precision>(x: &[f64], fs: f64, o: &SpwvdOptions, cancel: &AtomicBool) -> Result<Vec<P::Real>> {
    check_signal("x", x)?;
    check_fs(fs)?;
    let n = x.len();
    for (name, w) in [("time_window", &o.g), ("freq_window", &o.h)] {
        if w.len() % 2 == 0 || w.is_empty() {
            return Err(GearError::count(name, w.len(), "an odd length"));
        }
        if w.len() > 2 * n + 1 {
            return Err(GearError::count(name, w.len(), format!("a length <= 2 len(x) + 1 = {}", 2 * n + 1)));
        }
    }
    let nf = o.n_freqs;
    let (cols, _) = spwvd_axes(n, fs, o);
    let rows = o.last_row + 1 - o.first_row;
    // the output (rows x cols reals) and the lag table (N_f x cols complex) live together
    // while the table's columns are copied out
    let b = P::REAL_BYTES as f64;
    check_memory(
        "this SPWVD",
        (rows * cols.len()) as f64 * b + (nf * cols.len()) as f64 * 2.0 * b,
        o.memory_limit,
        "narrow the band (fmin, fmax), raise hop, lower n_freqs, or use dtype=\"float32\"",
    )?;
    let z = analytic_signal(x)?;
    let lh = (o.h.len() - 1) / 2;
    let hc = o.h[lh];
    if hc == 0.0 {
        return Err(GearError::parameter("freq_window", 0.0, "a non-zero centre value"));
    }
    let h: Vec<f64> = o.h.iter().map(|v| v / hc).collect();
    let half = (nf as f64 / 2.0).round() as usize;
    let m_max = lh.min(half.saturating_sub(1));
    let smoother = Smoother::new(&o.g, n, cols.len());
    let zero = P::complex(Complex64::new(0.0, 0.0));
    let mut r = vec![zero; nf * cols.len()];
    let mut prod = vec![Complex64::new(0.0, 0.0); n];
    let mut sm = vec![Complex64::new(0.0, 0.0); cols.len()];
    let lag = |m: usize, prod: &mut Vec<Complex64>, sm: &mut Vec<Complex64>| -> bool {
        if 2 * m >= n {
            return false;
        }
        for i in m..n - m {
            prod[i] = z[i + m] * z[i - m].conj();
        }
        smoother.smooth(prod, m, n - 1 - m, &cols, sm);
        true
    };
    for m in 0..=m_max {
        if cancel.load(Ordering::Relaxed) {
            return Err(GearError::Cancelled);
        }
        if !lag(m, &mut prod, &mut sm) {
            break;
        }
        for (c, v) in sm.iter().enumerate() {
            let col = &mut r[c * nf..(c + 1) * nf];
            if m == 0 {
                col[0] = P::complex(*v);
            } else {
                col[m] = P::complex(*v * h[lh + m]);
                col[nf - m] = P::complex(v.conj() * h[lh - m]);
            }
        }
    }
    // fold-over row (tfrspwv step 4), only when the lag window reaches N_f / 2
    if half >= 1 && half <= lh && lag(half, &mut prod, &mut sm) {
        for (c, v) in sm.iter().enumerate() {
            let t = cols[c];
            if t + half < n && t >= half {
                r[c * nf + half] = P::complex(0.5 * (*v * h[lh + half] + v.conj() * h[lh - half]));
            }
        }
    }
    let fft = FftPlanner::<P::Real>::new().plan_fft_forward(nf);
    r.par_chunks_mut(nf).for_each(|col| fft.process(col));
    let mut out = vec![P::real(0.0); rows * cols.len()];
    for (c, col) in r.chunks(nf).enumerate() {
        for k in o.first_row..=o.last_row {
            out[(k - o.first_row) * cols.len() + c] = col[k].re;
        }
    }
    Ok(out)
}

/// S-transform rows `lo..=hi` (FFT bins, f = k fs / N) at every `hop`-th sample, row-major,
/// with Gaussian windows exp(-2 pi^2 m^2 gamma^2 / k^2) on the analytic spectrum; row 0 is the
/// mean (PyPI `stockwell` v1.2 convention: |S| = A on the row of a cosine of amplitude A).
pub fn stransform<P: Precision>(x: &[f64], lo: usize, hi: usize, gamma: f64, hop: usize, memory_limit: f64, cancel: &AtomicBool) -> Result<Vec<Complex<P::Real>>> {
    check_signal("x", x)?;
    let n = x.len();
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(GearError::parameter("gamma", gamma, "a finite number > 0"));
    }
    let cols = n.div_ceil(hop.max(1));
    check_memory(
        "this S-transform",
        ((hi + 1 - lo) * cols * 2 * P::REAL_BYTES) as f64 + n as f64 * 32.0,
        memory_limit,
        "narrow the band (fmin, fmax), raise hop, or use dtype=\"float32\"",
    )?;
    let mut planner = FftPlanner::<f64>::new();
    let mut spec: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    planner.plan_fft_forward(n).process(&mut spec);
    for (k, v) in spec.iter_mut().enumerate() {
        if k >= 1 && k < n.div_ceil(2) {
            *v *= 2.0;
        } else if k > n / 2 {
            *v = Complex64::new(0.0, 0.0);
        }
    }
    let ifft = planner.plan_fft_inverse(n);
    let mean = x.iter().sum::<f64>() / n as f64;
    let hop = hop.max(1);
    // rows are independent: one IFFT each, in parallel
    let rows: Vec<Vec<Complex<P::Real>>> = (lo..=hi)
        .into_par_iter()
        .map(|k| {
            if cancel.load(Ordering::Relaxed) {
                return Vec::new();
            }
            if k == 0 {
                return vec![P::complex(Complex64::new(mean, 0.0)); cols];
            }
            let kf = k as f64;
            // Gaussian g[m] = exp(-a m^2) by the recurrence g[m+1] = g[m] e^(-a) e^(-2am)
            // (two exp() per row instead of N), zero once it underflows; g[N-m] = g[m].
            let a = 2.0 * std::f64::consts::PI.powi(2) * gamma * gamma / (kf * kf);
            let mut g = vec![0.0; n / 2 + 1];
            let (ea, e2a) = ((-a).exp(), (-2.0 * a).exp());
            let (mut gm, mut step) = (1.0f64, ea);
            for v in g.iter_mut() {
                if gm < 1e-300 {
                    break;
                }
                *v = gm;
                gm *= step;
                step *= e2a;
            }
            let mut buf = vec![Complex64::new(0.0, 0.0); n];
            for (i, b) in buf.iter_mut().enumerate() {
                let w = g[i.min(n - i)];
                if w != 0.0 {
                    let j = k + i;
                    *b = spec[if j >= n { j - n } else { j }] * w;
                }
            }
            ifft.process(&mut buf);
            buf.iter().step_by(hop).map(|v| P::complex(v / n as f64)).collect()
        })
        .collect();
    if cancel.load(Ordering::Relaxed) {
        return Err(GearError::Cancelled);
    }
    let out = rows.concat();
    Ok(out)
}

/// Inverse of the full-band, full-rate S-transform (rows 0..=N/2, every sample).
pub fn istransform(s: &[Complex64], n: usize) -> Result<Vec<f64>> {
    let rows = n / 2 + 1;
    if s.len() != rows * n {
        return Err(GearError::count("values", s.len(), format!("a full S-transform of {rows} x {n} values")));
    }
    let mut spec = vec![Complex64::new(0.0, 0.0); n];
    for k in 0..rows {
        let sum: Complex64 = s[k * n..(k + 1) * n].iter().sum();
        spec[k] = if k >= 1 && k < n.div_ceil(2) { sum * 0.5 } else { sum };
    }
    for k in 1..n.div_ceil(2) {
        spec[n - k] = spec[k].conj();
    }
    FftPlanner::<f64>::new().plan_fft_inverse(n).process(&mut spec);
    Ok(spec.iter().map(|v| v.re / n as f64).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::{Double, Single};

    #[test]
    fn stransform_of_a_cosine_reads_its_amplitude_and_inverts() {
        let n = 128;
        let x: Vec<f64> = (0..n).map(|i| 3.0 * (2.0 * std::f64::consts::PI * 10.0 * i as f64 / n as f64).cos() + 0.5).collect();
        let s = stransform::<Double>(&x, 0, n / 2, 1.0, 1, 1e9, &AtomicBool::new(false)).unwrap();
        for j in 0..n {
            // the k = 10 Gaussian reaches the mean (10 bins away) with weight exp(-2 pi^2) ~ 3e-9
            assert!((s[10 * n + j].norm() - 3.0).abs() < 1e-8);
            assert!((s[j].re - 0.5).abs() < 1e-12);
        }
        let back = istransform(&s, n).unwrap();
        for (a, b) in back.iter().zip(&x) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn memory_limit_is_checked_before_allocating() {
        let x = vec![0.0; 20000];
        assert!(matches!(stransform::<Double>(&x, 0, 10000, 1.0, 1, 2.0 * 1073741824.0, &AtomicBool::new(false)), Err(GearError::Memory(_))));
    }

    #[test]
    fn spwvd_in_single_precision_follows_double() {
        let n = 512;
        let x: Vec<f64> = (0..n).map(|i| (0.3 * i as f64 + 2e-4 * (i * i) as f64).cos() + 0.2 * (1.1 * i as f64).sin()).collect();
        let o = SpwvdOptions { g: vec![0.5, 1.0, 0.5], h: vec![1.0; 63], n_freqs: 128, hop: 3, first_row: 4, last_row: 100, memory_limit: 1e9 };
        let cancel = AtomicBool::new(false);
        let d = spwvd::<Double>(&x, 1.0, &o, &cancel).unwrap();
        let s = spwvd::<Single>(&x, 1.0, &o, &cancel).unwrap();
        let peak = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = d.iter().zip(&s).map(|(a, b)| (a - *b as f64).abs()).fold(0.0, f64::max);
        // f32 storage of the lag table and an f32 FFT of 128 points: a few f32 epsilons
        assert!(worst < 1e-6 * peak, "{worst:e} of {peak}");
        // the memory check counts 4 + 8 bytes per column and row in single precision
        let tight = SpwvdOptions { memory_limit: (97 * 171 * 4 + 128 * 171 * 8) as f64, ..o };
        assert!(spwvd::<Single>(&x, 1.0, &tight, &cancel).is_ok());
        assert!(matches!(spwvd::<Double>(&x, 1.0, &tight, &cancel), Err(GearError::Memory(_))));
    }
}
