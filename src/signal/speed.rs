//! Shaft speed without a tachometer (docs/signal.md §20): the ridge of a known order in the
//! STFT, found by dynamic programming (log power minus a quadratic penalty on bin jumps, as
//! MATLAB `tfridge`), then two demodulation passes: the analytic signal shifted by the phase of
//! the current estimate, a zero-phase Kaiser low-pass, and the instantaneous frequency of
//! what is left added back.

use super::analytic::analytic_signal;
use super::envelope::check_open_band;
use super::order::bessel_i0;
use super::spline::Spline;
use super::spectrum::Window;
use super::tfr::check_memory;
use super::{check_fs, check_signal};
use crate::error::{GearError, Result, general, real};
use realfft::RealFftPlanner;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Penalty on a ridge jump of d bins: PENALTY d^2 (natural log of power per bin^2).
pub const PENALTY: f64 = 1.0;
/// Low-pass cut-off as a fraction of the slowest shaft frequency (rejects +-1 shaft-order sidebands).
pub const LOWPASS_FACTOR: f64 = 0.4;
/// Low-pass length: TAPS_FACTOR fs / f_lp taps, Kaiser beta LOWPASS_BETA.
pub const TAPS_FACTOR: f64 = 8.0;
pub const LOWPASS_BETA: f64 = 8.0;
/// STFT length when the speed range is unknown.
pub const DEFAULT_NPERSEG: usize = 2048;

/// What the caller knows about the speed.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hints {
    pub band: Option<(f64, f64)>,
    pub initial_rpm: Option<f64>,
    pub rpm_range: Option<(f64, f64)>,
}

#[derive(Debug, Clone)]
pub struct SpeedEstimate {
    /// Speed at every sample (rpm).
    pub rpm: Vec<f64>,
    /// False within half the low-pass length of each end.
    pub valid: Vec<bool>,
    /// The coarse STFT ridge: frame centres (s) and speeds (rpm).
    pub ridge_time: Vec<f64>,
    pub ridge_rpm: Vec<f64>,
    /// The band searched (Hz), the STFT length and the low-pass length (samples).
    pub band: (f64, f64),
    pub nperseg: usize,
    pub taps: usize,
}

fn check_range(name: &'static str, r: (f64, f64)) -> Result<()> {
    if r.0.is_finite() && r.1.is_finite() && r.0 > 0.0 && r.1 > r.0 {
        Ok(())
    } else {
        Err(GearError::count(name, format!("({}, {})", real(r.0), real(r.1)), "(low, high) rpm with 0 < low < high"))
    }
}

/// The search band (Hz) and the slowest shaft frequency (Hz) if known.
fn resolve(n: usize, fs: f64, order: f64, hints: &Hints) -> Result<((f64, f64), Option<f64>)> {
    if !(order.is_finite() && order > 0.0) {
        return Err(GearError::parameter("order", order, "a finite order > 0 (cycles per revolution of the shaft whose speed is returned)"));
    }
    if let Some(r) = hints.initial_rpm
        && !(r.is_finite() && r > 0.0)
    {
        return Err(GearError::parameter("initial_rpm", r, "a finite speed > 0 rpm"));
    }
    if let Some(b) = hints.band {
        check_open_band(b, fs, n)?;
        return Ok((b, Some(b.0 / order)));
    }
    let range = match (hints.rpm_range, hints.initial_rpm) {
        (Some(r), _) => {
            check_range("rpm_range", r)?;
            r
        }
        (None, Some(r)) => (0.5 * r, 1.5 * r),
        (None, None) => return Ok(((0.0, fs / 2.0), None)),
    };
    let band = (0.9 * order * range.0 / 60.0, 1.1 * order * range.1 / 60.0);
    if band.1 >= fs / 2.0 {
        return Err(GearError::parameter(
            "order",
            order,
            format!(
                "an order whose band at the highest speed, 1.1 order rpm_high / 60 = {} Hz, stays below fs/2 = {} Hz (rpm_high = {} rpm)",
                general(band.1, 6),
                real(fs / 2.0),
                real(range.1)
            ),
        ));
    }
    Ok((band, Some(range.0 / 60.0)))
}

/// max over q of f[q] - lambda (b - q)^2 for every b, and the q that attains it (the
/// lower envelope of parabolas, Felzenszwalb & Huttenlocher 2012): O(bins).
fn max_convolution(f: &[f64], lambda: f64, out: &mut [f64], arg: &mut [u32], v: &mut Vec<usize>, z: &mut Vec<f64>) {
    let n = f.len();
    v.clear();
    z.clear();
    v.push(0);
    z.push(f64::NEG_INFINITY);
    z.push(f64::INFINITY);
    let g = |q: usize| -f[q] + lambda * (q * q) as f64;
    for q in 1..n {
        loop {
            let r = v[v.len() - 1];
            let s = (g(q) - g(r)) / (2.0 * lambda * (q - r) as f64);
            if s <= z[v.len() - 1] && v.len() > 1 {
                v.pop();
                z.pop();
                continue;
            }
            v.push(q);
            let last = z.len() - 1;
            z[last] = s;
            z.push(f64::INFINITY);
            break;
        }
    }
    let mut k = 0;
    for b in 0..n {
        while z[k + 1] < b as f64 {
            k += 1;
        }
        let q = v[k];
        let d = b as f64 - q as f64;
        out[b] = f[q] - lambda * d * d;
        arg[b] = q as u32;
    }
}

/// Zero-phase Kaiser-windowed-sinc low-pass of a complex signal (FFT convolution, unit DC gain).
fn lowpass(z: &[Complex64], taps: usize, cutoff: f64, fs: f64) -> Vec<Complex64> {
    let half = taps / 2;
    let norm = bessel_i0(LOWPASS_BETA);
    let a = 2.0 * cutoff / fs;
    let mut h: Vec<f64> = (0..taps)
        .map(|i| {
            let d = i as f64 - half as f64;
            let u = d / half as f64;
            let s = if d == 0.0 { a } else { (PI * a * d).sin() / (PI * d) };
            s * bessel_i0(LOWPASS_BETA * (1.0 - u * u).max(0.0).sqrt()) / norm
        })
        .collect();
    let sum: f64 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= sum);
    let n = z.len();
    let size = (n + taps).next_power_of_two();
    let mut planner = FftPlanner::<f64>::new();
    let (fwd, inv) = (planner.plan_fft_forward(size), planner.plan_fft_inverse(size));
    let mut a_buf = vec![Complex64::new(0.0, 0.0); size];
    a_buf[..n].copy_from_slice(z);
    let mut h_buf = vec![Complex64::new(0.0, 0.0); size];
    for (dst, v) in h_buf.iter_mut().zip(&h) {
        *dst = Complex64::new(*v, 0.0);
    }
    fwd.process(&mut a_buf);
    fwd.process(&mut h_buf);
    for (x, y) in a_buf.iter_mut().zip(&h_buf) {
        *x *= y / size as f64;
    }
    inv.process(&mut a_buf);
    a_buf[half..half + n].to_vec()
}

/// One demodulation pass: the instantaneous frequency (Hz) of the component near `fc` (Hz per sample).
fn demodulate(z: &[Complex64], fc: &[f64], taps: usize, cutoff: f64, fs: f64) -> Vec<f64> {
    let n = z.len();
    let mut phase = 0.0;
    let mut shifted = Vec::with_capacity(n);
    for i in 0..n {
        if i > 0 {
            phase += PI * (fc[i - 1] + fc[i]) / fs;
        }
        shifted.push(z[i] * Complex64::from_polar(1.0, -phase));
    }
    let b = lowpass(&shifted, taps, cutoff, fs);
    (0..n)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dphi = (b[hi] * b[lo].conj()).arg();
            // the shift's own phase over the same step, trapezoid as above
            let shift: f64 = (lo..hi).map(|j| PI * (fc[j] + fc[j + 1]) / fs).sum();
            (dphi + shift) * fs / (2.0 * PI * (hi - lo) as f64)
        })
        .collect()
}

/// Speed (rpm) of the shaft on which `order` is a known order of `x`.
pub fn estimate_speed(x: &[f64], fs: f64, order: f64, hints: &Hints, memory_limit: f64, cancel: &dyn Fn() -> bool) -> Result<SpeedEstimate> {
    check_signal("x", x)?;
    check_fs(fs)?;
    let n = x.len();
    let (band, fmin_known) = resolve(n, fs, order, hints)?;
    let nperseg = match fmin_known {
        Some(f) => 1usize << ((2.0 * fs / f).log2().floor().clamp(4.0, 30.0) as u32),
        None => DEFAULT_NPERSEG,
    };
    if n < 2 * nperseg {
        return Err(GearError::count(
            "x",
            format!("{n} samples"),
            format!("a record of at least two STFT frames, 2 x {nperseg} samples (nperseg = 2^floor(log2(2 fs / f_r,min)))"),
        ));
    }
    let hop = nperseg / 4;
    let frames = 1 + (n - nperseg) / hop;
    let lo = ((band.0 * nperseg as f64 / fs).ceil() as usize).max(1);
    let hi = ((band.1 * nperseg as f64 / fs).floor() as usize).min(nperseg / 2 - 1);
    if hi < lo {
        return Err(GearError::count("band", format!("({}, {})", real(band.0), real(band.1)), format!("a band holding at least one STFT bin (fs / nperseg = {} Hz)", general(fs / nperseg as f64, 6))));
    }
    let bins = hi + 1 - lo;
    check_memory("the speed ridge's STFT map", (frames * bins) as f64 * 12.0 + n as f64 * 64.0, memory_limit, "pass a narrower band or a shorter record")?;
    // log power map of the band
    let w = Window::Hann.coefficients(nperseg);
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nperseg);
    let (mut input, mut spec) = (fft.make_input_vec(), fft.make_output_vec());
    let mut power = vec![0.0; frames * bins];
    for j in 0..frames {
        if j % 256 == 0 && cancel() {
            return Err(GearError::Cancelled);
        }
        for ((dst, v), wi) in input.iter_mut().zip(&x[j * hop..j * hop + nperseg]).zip(&w) {
            *dst = v * wi;
        }
        fft.process(&mut input, &mut spec).map_err(|e| GearError::Geometry(format!("FFT failed: {e}")))?;
        for (dst, c) in power[j * bins..(j + 1) * bins].iter_mut().zip(&spec[lo..=hi]) {
            *dst = c.norm_sqr();
        }
    }
    let floor = power.iter().copied().fold(0.0, f64::max) * 1e-30 + f64::MIN_POSITIVE;
    power.iter_mut().for_each(|p| *p = (*p + floor).ln());
    // dynamic programming over the frames
    let mut score: Vec<f64> = power[..bins].to_vec();
    if let Some(r) = hints.initial_rpm {
        let b0 = order * r / 60.0 * nperseg as f64 / fs - lo as f64;
        for (b, s) in score.iter_mut().enumerate() {
            *s -= PENALTY * (b as f64 - b0).powi(2);
        }
    }
    let mut back = vec![0u32; frames * bins];
    let (mut best, mut v, mut z) = (vec![0.0; bins], Vec::new(), Vec::new());
    for j in 1..frames {
        max_convolution(&score, PENALTY, &mut best, &mut back[j * bins..(j + 1) * bins], &mut v, &mut z);
        for (b, s) in score.iter_mut().enumerate() {
            *s = best[b] + power[j * bins + b];
        }
    }
    let mut b = score.iter().enumerate().fold(0, |acc, (i, s)| if *s > score[acc] { i } else { acc });
    let mut ridge = vec![0usize; frames];
    for j in (0..frames).rev() {
        ridge[j] = b;
        if j > 0 {
            b = back[j * bins + b] as usize;
        }
    }
    let ridge_time: Vec<f64> = (0..frames).map(|j| (j * hop) as f64 / fs + (nperseg - 1) as f64 / (2.0 * fs)).collect();
    let ridge_f: Vec<f64> = (0..frames)
        .map(|j| {
            let b = ridge[j];
            let row = &power[j * bins..(j + 1) * bins];
            let delta = if b > 0 && b + 1 < bins {
                let (l, c, r) = (row[b - 1], row[b], row[b + 1]);
                let den = l - 2.0 * c + r;
                if den < 0.0 { (0.5 * (l - r) / den).clamp(-0.5, 0.5) } else { 0.0 }
            } else {
                0.0
            };
            (lo as f64 + b as f64 + delta) * fs / nperseg as f64
        })
        .collect();
    let fmin = fmin_known.unwrap_or_else(|| ridge_f.iter().copied().fold(f64::INFINITY, f64::min) / order);
    let cutoff = LOWPASS_FACTOR * fmin;
    let taps = ((TAPS_FACTOR * fs / cutoff).ceil() as usize) | 1;
    if n <= taps {
        return Err(GearError::count(
            "x",
            format!("{n} samples"),
            format!(
                "a record longer than the low-pass filter, {taps} taps = 8 fs / f_lp with f_lp = 0.4 f_r,min = {} Hz ({} s)",
                general(cutoff, 6),
                general(taps as f64 / fs, 6)
            ),
        ));
    }
    let spline = Spline::not_a_knot(&ridge_time, &ridge_f);
    let (t0, t1) = (ridge_time[0], ridge_time[frames - 1]);
    let mut seg = 0;
    let mut fc: Vec<f64> = (0..n).map(|i| spline.eval((i as f64 / fs).clamp(t0, t1), &mut seg).0).collect();
    if cancel() {
        return Err(GearError::Cancelled);
    }
    let za = analytic_signal(x)?;
    for _ in 0..2 {
        fc = demodulate(&za, &fc, taps, cutoff, fs);
        if cancel() {
            return Err(GearError::Cancelled);
        }
    }
    let half = taps / 2;
    Ok(SpeedEstimate {
        rpm: fc.iter().map(|f| 60.0 * f / order).collect(),
        valid: (0..n).map(|i| i >= half && i + half < n).collect(),
        ridge_time,
        ridge_rpm: ridge_f.iter().map(|f| 60.0 * f / order).collect(),
        band,
        nperseg,
        taps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_of_parabolas_matches_brute_force() {
        let f: Vec<f64> = (0..37).map(|i| ((i * 7919) % 23) as f64 * 0.9 - (i as f64 * 0.3).sin() * 5.0).collect();
        let (mut out, mut arg) = (vec![0.0; f.len()], vec![0u32; f.len()]);
        max_convolution(&f, 1.0, &mut out, &mut arg, &mut Vec::new(), &mut Vec::new());
        for b in 0..f.len() {
            let want = (0..f.len()).map(|q| f[q] - (b as f64 - q as f64).powi(2)).fold(f64::NEG_INFINITY, f64::max);
            assert!((out[b] - want).abs() < 1e-12, "{b}");
            assert!((f[arg[b] as usize] - (b as f64 - arg[b] as f64).powi(2) - want).abs() < 1e-12);
        }
    }

    #[test]
    fn a_ramp_is_followed_within_its_tolerance() {
        // 1200 -> 2400 rpm over 4 s, order 25 and harmonics; error bound 0.5 % (away from the ends)
        let fs = 20000.0;
        let n = 80000;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let th = 20.0 * t + 2.5 * t * t;
                (1..=3).map(|h| [1.0, 0.5, 0.3][h - 1] * (2.0 * PI * 25.0 * h as f64 * th).cos()).sum::<f64>()
            })
            .collect();
        let hints = Hints { rpm_range: Some((1100.0, 2500.0)), ..Default::default() };
        let e = estimate_speed(&x, fs, 25.0, &hints, 1e10, &|| false).unwrap();
        let worst = (0..n)
            .filter(|i| e.valid[*i])
            .map(|i| (e.rpm[i] / (60.0 * (20.0 + 5.0 * i as f64 / fs)) - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "{worst}");
        let bad = estimate_speed(&x[..1000], fs, 25.0, &hints, 1e10, &|| false).unwrap_err().to_string();
        assert!(bad.starts_with("x = 1000 samples is out of range"), "{bad}");
        let bad = estimate_speed(&x, fs, 300.0, &hints, 1e10, &|| false).unwrap_err().to_string();
        assert!(bad.starts_with("order = 300.0 is out of range"), "{bad}");
    }
}
