//! Computed order tracking (Fyfe & Munck 1997; docs/signal.md §19): a smooth shaft-angle model
//! (the trapezoid of a speed array, or a not-a-knot cubic spline through tachometer pulses),
//! a grid of constant angle steps from angle 0, and Kaiser-windowed-sinc interpolation whose
//! cut-off follows the speed, so that it is also the anti-alias filter of the angle domain.

use super::check_fs;
use super::spline::Spline;
use super::tfr::check_memory;
use crate::error::{GearError, Result, general, real};
use std::f64::consts::PI;

/// Half-width H of the interpolation kernel (samples): 2H multiply-adds per output.
pub const HALF_WIDTH: usize = 32;
/// Kaiser shape factor of the kernel; A_s = BETA / 0.1102 + 8.7 = 99.4 dB stop-band attenuation.
pub const BETA: f64 = 10.0;
/// Largest cut-off, as a fraction of fs.
pub const MAX_CUTOFF: f64 = 0.45;

/// The kernel's transition width (Hz) at `fs`: Kaiser's (A_s - 8) fs / (2.285 2 pi 2H).
pub fn transition_width(fs: f64) -> f64 {
    let attenuation = BETA / 0.1102 + 8.7;
    (attenuation - 8.0) * fs / (2.285 * 2.0 * std::f64::consts::PI * (2 * HALF_WIDTH) as f64)
}

/// The shaft angle on the sample grid: `theta[i]` (rev) and `omega[i]` (rev/s) at sample
/// `first + i`; theta increases strictly and is 0 at the model's origin (sample 0 for a speed
/// array, the first pulse for a tachometer).
#[derive(Debug, Clone)]
pub struct AngleModel {
    pub first: usize,
    pub theta: Vec<f64>,
    pub omega: Vec<f64>,
}

/// Angle from a speed array (rpm, one per sample): theta[n] = theta[n-1] + (w[n-1] + w[n]) / (2 fs),
/// w = rpm / 60, exact for a linear ramp.
pub fn angle_from_speed(rpm: &[f64], n: usize, fs: f64) -> Result<AngleModel> {
    check_fs(fs)?;
    if rpm.len() != n {
        return Err(GearError::count("speed", format!("an array of {} values", rpm.len()), format!("one speed (rpm) per sample of x: {n} values")));
    }
    if let Some(i) = rpm.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(GearError::parameter("speed", rpm[i], format!("finite speeds > 0 rpm (sample {i} is not; reverse rotation is not supported)")));
    }
    let omega: Vec<f64> = rpm.iter().map(|r| r / 60.0).collect();
    let mut theta = Vec::with_capacity(n);
    let mut acc = 0.0;
    for i in 0..n {
        if i > 0 {
            acc += (omega[i - 1] + omega[i]) / (2.0 * fs);
        }
        theta.push(acc);
    }
    Ok(AngleModel { first: 0, theta, omega })
}

/// Checks pulse times (s): finite, strictly increasing, at least 3.
pub fn check_pulses(times: &[f64]) -> Result<()> {
    if times.len() < 3 {
        return Err(GearError::count("tacho", format!("{} pulse times", times.len()), "at least 3 pulse times (s)"));
    }
    if let Some(i) = times.iter().position(|v| !v.is_finite()) {
        return Err(GearError::parameter("tacho", times[i], format!("finite pulse times (s) (pulse {i} is not)")));
    }
    if let Some(i) = times.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(GearError::count(
            "tacho",
            format!("[..., {}, {}, ...]", real(times[i]), real(times[i + 1])),
            format!("strictly increasing pulse times (s) (pulses {i} and {} are not)", i + 1),
        ));
    }
    Ok(())
}

/// Angle from tachometer pulse times (s, from sample 0 at t = 0): pulse j at j / ppr rev, the
/// not-a-knot cubic spline through them; only samples between the first and the last pulse.
pub fn angle_from_pulses(times: &[f64], pulses_per_revolution: i64, n: usize, fs: f64) -> Result<AngleModel> {
    check_fs(fs)?;
    check_pulses(times)?;
    if pulses_per_revolution < 1 {
        return Err(GearError::count("pulses_per_revolution", pulses_per_revolution, "an integer >= 1"));
    }
    let ppr = pulses_per_revolution as f64;
    let record = (n as f64 - 1.0) / fs;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let first = (t0 * fs).ceil().max(0.0);
    let last = (t1 * fs).floor().min(n as f64 - 1.0);
    if !(last >= first + 1.0) {
        return Err(GearError::count(
            "tacho",
            format!("pulses from {} s to {} s", real(t0), real(t1)),
            format!("pulses spanning at least two samples of the record (0 to {} s)", real(record)),
        ));
    }
    let y: Vec<f64> = (0..times.len()).map(|j| j as f64 / ppr).collect();
    let spline = Spline::not_a_knot(times, &y);
    let (first, last) = (first as usize, last as usize);
    let mut seg = 0;
    let (mut theta, mut omega) = (Vec::with_capacity(last + 1 - first), Vec::with_capacity(last + 1 - first));
    for i in first..=last {
        let (th, om) = spline.eval(i as f64 / fs, &mut seg);
        if !(om > 0.0) || theta.last().is_some_and(|p| th <= *p) {
            return Err(GearError::count(
                "tacho",
                format!("pulses from {} s to {} s", real(t0), real(t1)),
                format!("pulses whose spline angle increases everywhere (its speed is {} rev/s at t = {} s; reverse rotation is not supported)", general(om, 6), general(i as f64 / fs, 6)),
            ));
        }
        theta.push(th);
        omega.push(om);
    }
    Ok(AngleModel { first, theta, omega })
}

/// The angle model of exactly one of a speed array (rpm per sample) and pulse times (s).
pub fn angle_model(speed: Option<&[f64]>, tacho: Option<&[f64]>, pulses_per_revolution: i64, n: usize, fs: f64) -> Result<AngleModel> {
    match (speed, tacho) {
        (Some(s), None) => angle_from_speed(s, n, fs),
        (None, Some(t)) => angle_from_pulses(t, pulses_per_revolution, n, fs),
        (None, None) => Err(GearError::count("speed", "None", "a speed array (rpm per sample) when tacho is None: pass speed or tacho (pulse times, s)")),
        (Some(_), Some(_)) => Err(GearError::count("tacho", "an array", "None when speed is given: pass speed or tacho, not both")),
    }
}

/// An order-tracked record: `values[k]` at angle `(first + k) / samples_per_revolution` rev,
/// sampled at `time[k]` (s).
#[derive(Debug, Clone)]
pub struct Tracked {
    pub values: Vec<f64>,
    pub time: Vec<f64>,
    pub first: usize,
    pub samples_per_revolution: usize,
    /// Lowest cut-off used (Hz).
    pub min_cutoff: f64,
}

/// The default samples per revolution, ceil(fs / f_r,min), and checks a given one: at least
/// 2 and large enough that the cut-off (spr/2) f_r,min - transition/2 stays above 0.
pub fn samples_per_revolution(model: &AngleModel, fs: f64, spr: Option<i64>) -> Result<usize> {
    let fmin = model.omega.iter().copied().fold(f64::INFINITY, f64::min);
    let need = transition_width(fs) / fmin;
    match spr {
        // a relative 1e-12 below, so that a spline's round-off on a whole fs / f_r,min adds no step
        None => Ok((fs / fmin * (1.0 - 1e-12)).ceil().max(2.0) as usize),
        Some(s) if s >= 2 && s as f64 > need => Ok(s as usize),
        Some(s) => Err(GearError::count(
            "samples_per_revolution",
            s,
            format!(
                "an integer > {} (the kernel's transition width {} Hz over the slowest shaft frequency {} Hz), so that the anti-alias cut-off (spr/2) f_r - {} Hz stays above 0",
                general(need, 6),
                general(transition_width(fs), 6),
                general(fmin, 6),
                general(transition_width(fs) / 2.0, 6)
            ),
        )),
    }
}

/// Precomputed Kaiser window w(d) = I0(beta sqrt(1 - (d/H)^2)) / I0(beta), |d| <= H, at
/// WINDOW_STEPS points per sample (linear interpolation: error below 1e-9).
const WINDOW_STEPS: usize = 256;
/// Phases per sample of the fixed-cut-off polyphase table (linear interpolation between phases).
const PHASES: usize = 512;

pub(crate) fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term, q) = (1.0, 1.0, x * x / 4.0);
    let mut k = 1.0;
    while term > 1e-17 * sum {
        term *= q / (k * k);
        sum += term;
        k += 1.0;
    }
    sum
}

/// The Kaiser table, computed once per process (it depends only on the constants).
fn kaiser_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(compute_kaiser_table)
}

fn compute_kaiser_table() -> Vec<f64> {
    let h = HALF_WIDTH as f64;
    let norm = bessel_i0(BETA);
    (0..=HALF_WIDTH * WINDOW_STEPS + 1)
        .map(|i| {
            let u = (i as f64 / WINDOW_STEPS as f64 / h).min(1.0);
            bessel_i0(BETA * (1.0 - u * u).max(0.0).sqrt()) / norm
        })
        .collect()
}

#[inline]
fn window(table: &[f64], d: f64) -> f64 {
    let p = d.abs() * WINDOW_STEPS as f64;
    let i = p as usize;
    if i >= HALF_WIDTH * WINDOW_STEPS {
        return 0.0;
    }
    let a = p - i as f64;
    table[i] + a * (table[i + 1] - table[i])
}

/// kappa(d) = a sinc(a d) w(d), a = 2 f_c / fs.
fn kernel(table: &[f64], a: f64, d: f64) -> f64 {
    let arg = std::f64::consts::PI * d;
    let s = if d.abs() < 1e-12 { a } else { (arg * a).sin() / arg };
    s * window(table, d)
}

/// Inverse of the cubic Hermite angle on one sample interval: s in [0, 1] with theta(s) = target
/// (w0, w1 in rev per sample). Two simplified-Newton steps with the chord slope th1 - th0: the
/// slope changes by |w1 - w0| / w0 across a sample (5e-5 on a 1200 -> 2400 rpm run-up over 1 s), so
/// each step shrinks the error by that factor, from a first guess already within it.
#[inline]
fn invert(th0: f64, th1: f64, w0: f64, w1: f64, target: f64) -> f64 {
    let r = 1.0 / (th1 - th0);
    let mut s = ((target - th0) * r).clamp(0.0, 1.0);
    for _ in 0..2 {
        let s2 = s * s;
        let s3 = s2 * s;
        // theta(s) - th0 in the Hermite basis: (3 s^2 - 2 s^3) (th1 - th0) + (s^3 - 2 s^2 + s) w0 + (s^3 - s^2) w1
        let f = (3.0 * s2 - 2.0 * s3) * (th1 - th0) + (s3 - 2.0 * s2 + s) * w0 + (s3 - s2) * w1 - (target - th0);
        s = (s - f * r).clamp(0.0, 1.0);
    }
    s
}

/// Order tracking of `x` (sampled at `fs`) on `model`: outputs at theta_k = k / spr rev for
/// every k whose 2H-sample kernel lies inside the record.
pub fn order_track(x: &[f64], fs: f64, model: &AngleModel, spr: Option<i64>, memory_limit: f64, cancel: &dyn Fn() -> bool) -> Result<Tracked> {
    super::check_signal("x", x)?;
    check_fs(fs)?;
    let n = x.len();
    let spr = samples_per_revolution(model, fs, spr)?;
    let h = HALF_WIDTH;
    let need = 2 * h + 1;
    if n < need {
        return Err(GearError::count("x", format!("{n} samples"), format!("a record of at least 2H + 1 = {need} samples (the interpolation kernel's length)")));
    }
    let (theta, omega) = (&model.theta, &model.omega);
    let span = theta[theta.len() - 1] - theta[0];
    let outputs = span * spr as f64 + 2.0;
    check_memory("the order-tracked record", outputs * 16.0, memory_limit, "pass a smaller samples_per_revolution or a shorter record")?;
    let half_transition = transition_width(fs) / 2.0;
    let fmin = omega.iter().copied().fold(f64::INFINITY, f64::min);
    let fixed = 0.5 * spr as f64 * fmin - half_transition >= MAX_CUTOFF * fs;
    // pass 1: the sample position u_k of every angle step whose kernel lies inside the record,
    // and (varying cut-off) the shaft frequency there
    let mut time = Vec::with_capacity(outputs as usize);
    let mut rate = Vec::with_capacity(if fixed { 0 } else { outputs as usize });
    let mut first_k = None;
    let mut i = 0; // model interval holding the current angle
    let k_start = (theta[0] * spr as f64).ceil().max(0.0) as usize;
    let last = theta[theta.len() - 1];
    let dt = 1.0 / fs;
    let inv_spr = 1.0 / spr as f64;
    for k in k_start.. {
        if (k - k_start) % 65536 == 0 && cancel() {
            return Err(GearError::Cancelled);
        }
        let target = k as f64 * inv_spr;
        if target > last {
            break;
        }
        while i + 2 < theta.len() && theta[i + 1] <= target {
            i += 1;
        }
        let s = if i + 1 < theta.len() { invert(theta[i], theta[i + 1], omega[i] * dt, omega[i + 1] * dt, target) } else { 0.0 };
        let u = (model.first + i) as f64 + s;
        let base = u as usize;
        if base + 1 < h {
            continue;
        }
        if base + h > n - 1 {
            break;
        }
        first_k.get_or_insert(k);
        time.push(u);
        if !fixed {
            rate.push(omega[i] + s * (omega[(i + 1).min(omega.len() - 1)] - omega[i]));
        }
    }
    let Some(first) = first_k else {
        return Err(GearError::count(
            "x",
            format!("{n} samples"),
            format!("a record whose angle model spans at least one output with its 2H = {}-sample kernel inside the record", 2 * h),
        ));
    };
    if cancel() {
        return Err(GearError::Cancelled);
    }
    // pass 2: the interpolation, in chunks between which Ctrl-C is seen
    const CHUNK: usize = 1 << 16;
    let mut values = Vec::with_capacity(time.len());
    let min_cutoff = if fixed {
        for chunk in time.chunks(CHUNK) {
            values.extend(dispatch_fixed(x, chunk, polyphase()));
            if cancel() {
                return Err(GearError::Cancelled);
            }
        }
        MAX_CUTOFF * fs
    } else {
        let rows = window_rows();
        let cutoff = |f_r: f64| (0.5 * spr as f64 * f_r - half_transition).min(MAX_CUTOFF * fs);
        for (chunk, rates) in time.chunks(CHUNK).zip(rate.chunks(CHUNK)) {
            values.extend(chunk.iter().zip(rates).map(|(u, f_r)| varying(x, rows, *u, 2.0 * cutoff(*f_r) / fs)));
            if cancel() {
                return Err(GearError::Cancelled);
            }
        }
        cutoff(rate.iter().copied().fold(f64::INFINITY, f64::min))
    };
    time.iter_mut().for_each(|u| *u /= fs);
    Ok(Tracked { values, time, first, samples_per_revolution: spr, min_cutoff })
}

/// The fixed-cut-off (0.45 fs) polyphase table: row p = 0..=PHASES holds kappa(p / PHASES + H - 1 - j),
/// j = 0..2H (linear interpolation between adjacent rows), computed once per process.
fn polyphase() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let (h, taps) = (HALF_WIDTH, 2 * HALF_WIDTH);
        let (table, a) = (kaiser_table(), 2.0 * MAX_CUTOFF);
        (0..=PHASES).flat_map(|p| (0..taps).map(move |j| kernel(table, a, p as f64 / PHASES as f64 + (h - 1) as f64 - j as f64))).collect()
    })
}

fn dispatch_fixed(x: &[f64], positions: &[f64], poly: &[f64]) -> Vec<f64> {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::use_avx2() {
        // SAFETY: use_avx2 is true only on a CPU with AVX2.
        return unsafe { fixed_avx2(x, positions, poly) };
    }
    fixed_baseline(x, positions, poly)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn fixed_avx2(x: &[f64], positions: &[f64], poly: &[f64]) -> Vec<f64> {
    fixed_body(x, positions, poly)
}

fn fixed_baseline(x: &[f64], positions: &[f64], poly: &[f64]) -> Vec<f64> {
    fixed_body(x, positions, poly)
}

/// y_k = sum_j x[floor(u_k) - H + 1 + j] ((1 - alpha) c_p[j] + alpha c_p+1[j]), p + alpha = PHASES frac(u_k).
/// A plain loop (no closure), so that the AVX2 copy's target feature reaches the inner loop;
/// the rows of the output two steps ahead are prefetched (the table's rows are visited in no
/// order, and a miss costs more than the 2H multiply-adds).
#[inline(always)]
fn fixed_body(x: &[f64], positions: &[f64], poly: &[f64]) -> Vec<f64> {
    const TAPS: usize = 2 * HALF_WIDTH;
    let phase = |u: f64| {
        let base = u as usize;
        let pf = (u - base as f64) * PHASES as f64;
        let p = (pf as usize).min(PHASES - 1);
        (base, p, pf - p as f64)
    };
    let mut out = Vec::with_capacity(positions.len());
    for (k, &u) in positions.iter().enumerate() {
        #[cfg(target_arch = "x86_64")]
        if let Some(&ahead) = positions.get(k + 2) {
            let (_, p, _) = phase(ahead);
            let row = &poly[p * TAPS..(p + 2) * TAPS];
            for line in row.chunks(8) {
                // SAFETY: a prefetch is a hint on a valid address; it reads nothing.
                unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(line.as_ptr().cast()) };
            }
        }
        let (base, p, alpha) = phase(u);
        let seg: &[f64; TAPS] = x[base + 1 - HALF_WIDTH..base + 1 + HALF_WIDTH].try_into().expect("2H samples");
        let rows: &[f64; 2 * TAPS] = poly[p * TAPS..(p + 2) * TAPS].try_into().expect("two rows");
        let beta = 1.0 - alpha;
        let mut acc = [0.0f64; 8];
        for c in 0..TAPS / 8 {
            for l in 0..8 {
                let j = c * 8 + l;
                acc[l] += seg[j] * (beta * rows[j] + alpha * rows[TAPS + j]);
            }
        }
        out.push(((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])));
    }
    out
}

/// The Kaiser window alone at the polyphase grid: row p = 0..=PHASES holds w(p / PHASES + H - 1 - j),
/// j = 0..2H, computed once per process (the varying cut-off's kernel is sinc times this row).
fn window_rows() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let (h, taps, table) = (HALF_WIDTH, 2 * HALF_WIDTH, kaiser_table());
        (0..=PHASES).flat_map(|p| (0..taps).map(move |j| window(table, p as f64 / PHASES as f64 + (h - 1) as f64 - j as f64))).collect()
    })
}

/// One output of the varying cut-off a = 2 f_c / fs: sin(pi a d_j) / (pi d_j) times the window
/// row of the output's phase. The sines come from four interleaved rotations by 4 pi a (one
/// sin/cos per output, no serial chain through all 2H taps); the centre tap d = 0 reads a.
fn varying(x: &[f64], rows: &[f64], u: f64, a: f64) -> f64 {
    const TAPS: usize = 2 * HALF_WIDTH;
    let h = HALF_WIDTH;
    let base = u as usize;
    let frac = u - base as f64;
    let d0 = frac + (h - 1) as f64;
    let pf = frac * PHASES as f64;
    let p = (pf as usize).min(PHASES - 1);
    let (alpha, beta) = (pf - p as f64, 1.0 - (pf - p as f64));
    let w: &[f64; 2 * TAPS] = rows[p * TAPS..(p + 2) * TAPS].try_into().expect("two rows");
    let seg: &[f64; TAPS] = x[base + 1 - h..base + 1 + h].try_into().expect("2H samples");
    let (sd, cd) = (PI * a).sin_cos();
    let (mut sn, mut cs) = ([0.0f64; 4], [0.0f64; 4]);
    (sn[0], cs[0]) = (PI * a * d0).sin_cos();
    for l in 1..4 {
        // sin/cos of pi a (d0 - l): one step back from lane l - 1
        sn[l] = sn[l - 1] * cd - cs[l - 1] * sd;
        cs[l] = cs[l - 1] * cd + sn[l - 1] * sd;
    }
    let (s4, c4) = (4.0 * PI * a).sin_cos();
    let mut acc = [0.0f64; 4];
    for c in 0..TAPS / 4 {
        for l in 0..4 {
            let j = 4 * c + l;
            let d = d0 - j as f64;
            let centre = d.abs() < 1e-12;
            let num = if centre { a } else { sn[l] };
            let den = if centre { 1.0 } else { PI * d };
            acc[l] += seg[j] * (num / den) * (beta * w[j] + alpha * w[TAPS + j]);
            let ns = sn[l] * c4 - cs[l] * s4;
            cs[l] = cs[l] * c4 + sn[l] * s4;
            sn[l] = ns;
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Checks an order (cycles per revolution) against the Nyquist order spr / 2.
pub fn check_order(order: f64, spr: usize) -> Result<()> {
    let nyquist = spr as f64 / 2.0;
    if order.is_finite() && order > 0.0 && order < nyquist {
        Ok(())
    } else {
        Err(GearError::parameter("order", order, format!("an order > 0 below the Nyquist order samples_per_revolution / 2 = {}", real(nyquist))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FS: f64 = 20000.0;

    fn ramp(n: usize) -> (Vec<f64>, Vec<f64>) {
        // theta = 20 t + 2.5 t^2 rev: 20 -> 40 Hz over 4 s
        let t: Vec<f64> = (0..n).map(|i| i as f64 / FS).collect();
        let rpm = t.iter().map(|t| 60.0 * (20.0 + 5.0 * t)).collect();
        let x = t.iter().map(|t| (2.0 * PI * 25.0 * (20.0 * t + 2.5 * t * t)).cos()).collect();
        (rpm, x)
    }

    #[test]
    fn trapezoid_angle_is_exact_for_a_ramp() {
        let (rpm, _) = ramp(8000);
        let m = angle_from_speed(&rpm, 8000, FS).unwrap();
        let t = 7999.0 / FS;
        assert!((m.theta[7999] - (20.0 * t + 2.5 * t * t)).abs() < 1e-10);
    }

    #[test]
    fn run_up_matches_the_exact_angle_samples() {
        let (rpm, x) = ramp(40000);
        let m = angle_from_speed(&rpm, x.len(), FS).unwrap();
        for spr in [None, Some(512)] {
            let tr = order_track(&x, FS, &m, spr, 1e9, &|| false).unwrap();
            let s = tr.samples_per_revolution as f64;
            let err: f64 = tr.values.iter().enumerate().map(|(k, y)| (y - (2.0 * PI * 25.0 * (tr.first + k) as f64 / s).cos()).powi(2)).sum::<f64>();
            let rel = (err / tr.values.len() as f64 / 0.5).sqrt();
            assert!(rel < 2e-5, "{spr:?}: {rel}");
        }
    }

    #[test]
    fn bad_inputs_name_the_parameter() {
        let e = angle_from_speed(&[1.0, 2.0], 3, FS).unwrap_err().to_string();
        assert!(e.starts_with("speed = an array of 2 values is out of range: one speed (rpm) per sample of x: 3 values"), "{e}");
        let e = angle_from_speed(&[1.0, 0.0, 1.0], 3, FS).unwrap_err().to_string();
        assert!(e.starts_with("speed = 0.0 is out of range: finite speeds > 0 rpm (sample 1"), "{e}");
        let e = check_pulses(&[0.1, 0.2]).unwrap_err().to_string();
        assert_eq!(e, "tacho = 2 pulse times is out of range: at least 3 pulse times (s)");
        let e = check_pulses(&[0.1, 0.3, 0.2]).unwrap_err().to_string();
        assert!(e.contains("strictly increasing pulse times (s) (pulses 1 and 2 are not)"), "{e}");
        let (rpm, x) = ramp(4000);
        let m = angle_from_speed(&rpm, x.len(), FS).unwrap();
        let e = order_track(&x, FS, &m, Some(64), 1e9, &|| false).unwrap_err().to_string();
        assert!(e.starts_with("samples_per_revolution = 64 is out of range: an integer > 99.5"), "{e}");
        assert!(matches!(order_track(&x, FS, &m, Some(1 << 40), 1e9, &|| false), Err(GearError::Memory(_))));
        assert!(check_order(128.0, 256).is_err() && check_order(127.5, 256).is_ok());
    }

    #[test]
    #[ignore]
    fn timing() {
        let n = 200000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / FS).collect();
        let rpm: Vec<f64> = t.iter().map(|t| 60.0 * (20.0 + 2.0 * t)).collect();
        let x: Vec<f64> = t.iter().map(|t| (2.0 * PI * 25.0 * (20.0 * t + t * t)).cos()).collect();
        let m = angle_from_speed(&rpm, n, FS).unwrap();
        for spr in [None, Some(512)] {
            let best = (0..10)
                .map(|_| {
                    let t0 = std::time::Instant::now();
                    let _ = order_track(&x, FS, &m, spr, 1e10, &|| false).unwrap();
                    t0.elapsed()
                })
                .min();
            eprintln!("{spr:?}: total {best:?}");
        }
        let tr = order_track(&x, FS, &m, None, 1e10, &|| false).unwrap();
        let pos: Vec<f64> = tr.time.iter().map(|t| t * FS).collect();
        let best = (0..10)
            .map(|_| {
                let t0 = std::time::Instant::now();
                let _ = dispatch_fixed(&x, &pos, polyphase());
                t0.elapsed()
            })
            .min();
        eprintln!("pass 2 of {} outputs: {best:?}", pos.len());
        let best = (0..10)
            .map(|_| {
                let t0 = std::time::Instant::now();
                let _ = angle_from_speed(&rpm, n, FS).unwrap();
                t0.elapsed()
            })
            .min();
        eprintln!("angle model: {best:?}");
    }

    #[test]
    fn pulses_give_the_same_angle_as_the_speed() {
        let (rpm, x) = ramp(40000);
        // pulses at theta = j rev: t = (-20 + sqrt(400 + 10 j)) / 5
        let pulses: Vec<f64> = (0..45).map(|j| 2.0 * j as f64 / (20.0 + (400.0 + 10.0 * j as f64).sqrt())).collect();
        let m = angle_from_pulses(&pulses, 1, x.len(), FS).unwrap();
        let t = (m.first + 1000) as f64 / FS;
        assert!((m.theta[1000] - (20.0 * t + 2.5 * t * t)).abs() < 1e-10);
        let _ = rpm;
    }
}
