//! Time-synchronous averaging and the regular / residual / difference decomposition
//! (docs/signal.md §3-4; McFadden 1987; Lebold et al. 2000; MATLAB tsa, tsaregular, tsaresidual,
//! tsadifference).

use super::bands::sideband_centres;
use super::{check_fs, check_signal};
use crate::error::{GearError, Result};
use realfft::RealFftPlanner;
use rustfft::num_complex::Complex64;

/// Average of `revolutions` revolutions, `samples_per_revolution` points each.
#[derive(Debug, Clone, PartialEq)]
pub struct Tsa {
    pub average: Vec<f64>,
    pub revolutions: usize,
    /// Whether the record had to be resampled (fs / rotation frequency not a whole number).
    pub resampled: bool,
}

/// Samples per revolution, fs / f_rot, and whether it is a whole number.
fn per_revolution(fs: f64, rotation_frequency: f64) -> Result<(f64, bool)> {
    check_fs(fs)?;
    if !(rotation_frequency.is_finite() && rotation_frequency > 0.0 && rotation_frequency < fs / 4.0) {
        return Err(GearError::parameter("rotation_frequency", rotation_frequency, format!("0 < rotation_frequency < fs/4 = {} Hz", fs / 4.0)));
    }
    let spr = fs / rotation_frequency;
    Ok((spr, (spr - spr.round()).abs() < 1e-9 * spr))
}

/// Catmull-Rom cubic interpolation of x at fractional index u (clamped at the ends).
fn cubic(x: &[f64], u: f64) -> f64 {
    let n = x.len() as isize;
    let i = u.floor() as isize;
    let t = u - i as f64;
    let at = |k: isize| x[k.clamp(0, n - 1) as usize];
    let (p0, p1, p2, p3) = (at(i - 1), at(i), at(i + 1), at(i + 2));
    p1 + 0.5 * t * (p2 - p0 + t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)))
}

/// The time-synchronous average of x over its complete revolutions. When a revolution is not
/// a whole number of samples, each revolution is resampled onto ceil(fs / f_rot) points by
/// cubic (Catmull-Rom) interpolation.
pub fn tsa(x: &[f64], fs: f64, rotation_frequency: f64) -> Result<Tsa> {
    check_signal("x", x)?;
    let (spr, whole) = per_revolution(fs, rotation_frequency)?;
    let revolutions = (x.len() as f64 / spr + 1e-9).floor() as usize;
    if revolutions == 0 {
        return Err(GearError::count("x", x.len(), format!("at least one revolution: {spr:.1} samples")));
    }
    let n = if whole { spr.round() as usize } else { spr.ceil() as usize };
    let mut average = vec![0.0; n];
    for m in 0..revolutions {
        for (j, a) in average.iter_mut().enumerate() {
            *a += if whole { x[m * n + j] } else { cubic(x, (m as f64 + j as f64 / n as f64) * spr) };
        }
    }
    average.iter_mut().for_each(|a| *a /= revolutions as f64);
    Ok(Tsa { average, revolutions, resampled: !whole })
}

/// Regular, residual and difference signals of a record of whole revolutions.
#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    /// Mean, shaft harmonics and mesh harmonics.
    pub regular: Vec<f64>,
    /// x - regular.
    pub residual: Vec<f64>,
    /// residual - the shaft-order sidebands of the mesh harmonics.
    pub difference: Vec<f64>,
}

/// What to remove.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orders {
    /// Teeth of the gear under test: the mesh frequency in shaft orders.
    pub mesh_order: usize,
    /// Mesh harmonics removed (0: every one below Nyquist).
    pub mesh_harmonics: usize,
    /// Shaft harmonics removed with the regular signal.
    pub shaft_harmonics: usize,
    /// Sideband orders on each side of each mesh harmonic removed in the difference signal.
    pub sidebands: usize,
}

/// Mesh order (teeth of the gear under test) from the two frequencies; must be whole.
pub fn mesh_order(mesh_frequency: f64, rotation_frequency: f64) -> Result<usize> {
    let z = mesh_frequency / rotation_frequency;
    if !(mesh_frequency.is_finite() && mesh_frequency > 0.0) {
        return Err(GearError::parameter("mesh_frequency", mesh_frequency, "a finite frequency > 0 (Hz)"));
    }
    if (z - z.round()).abs() > 1e-6 * z || z.round() < 1.0 {
        return Err(GearError::parameter(
            "mesh_frequency",
            mesh_frequency,
            format!("a whole multiple of rotation_frequency = {rotation_frequency} Hz (the tooth count); ratio {z}"),
        ));
    }
    Ok(z.round() as usize)
}

/// The real FFT of x.
fn real_spectrum(x: &[f64]) -> Result<Vec<Complex64>> {
    let plan = RealFftPlanner::<f64>::new().plan_fft_forward(x.len());
    let mut input = x.to_vec();
    let mut spec = plan.make_output_vec();
    plan.process(&mut input, &mut spec).map_err(|e| GearError::Geometry(format!("FFT failed: {e}")))?;
    Ok(spec)
}

/// The signal made of the bins of `spec` (the real FFT of a length-n signal) that `keep`
/// selects.
fn from_bins(spec: &[Complex64], n: usize, keep: impl Fn(usize) -> bool) -> Result<Vec<f64>> {
    let plan = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
    let mut s: Vec<Complex64> =
        spec.iter().enumerate().map(|(k, c)| if keep(k) { *c / n as f64 } else { Complex64::new(0.0, 0.0) }).collect();
    // the inverse real FFT needs real DC (and Nyquist) bins
    s[0].im = 0.0;
    if n % 2 == 0 {
        let last = s.len() - 1;
        s[last].im = 0.0;
    }
    let mut out = plan.make_output_vec();
    plan.process(&mut s, &mut out).map_err(|e| GearError::Geometry(format!("FFT failed: {e}")))?;
    Ok(out)
}

/// x restricted to the FFT bins (shaft orders of a one-revolution record) `keep` selects.
pub fn keep_bins(x: &[f64], keep: impl Fn(usize) -> bool) -> Result<Vec<f64>> {
    from_bins(&real_spectrum(x)?, x.len(), keep)
}

/// Splits `x` (exactly `revolutions` revolutions) in the frequency domain: bin k is shaft
/// order k / revolutions.
pub fn decompose(x: &[f64], revolutions: usize, orders: Orders) -> Result<Decomposition> {
    check_signal("x", x)?;
    let n = x.len();
    let m = revolutions;
    let spec = real_spectrum(x)?;
    let bins = spec.len();
    let mut regular = vec![false; bins];
    let mut sideband = vec![false; bins];
    regular[0] = true;
    for s in 1..=orders.shaft_harmonics {
        if s * m < bins {
            regular[s * m] = true;
        }
    }
    let z = orders.mesh_order;
    let max_h = if orders.mesh_harmonics == 0 { usize::MAX } else { orders.mesh_harmonics };
    let mut h = 1;
    while h <= max_h && h * z * m < bins {
        regular[h * z * m] = true;
        let orders_removed: Vec<usize> = (1..=orders.sidebands).collect();
        for (_, order) in sideband_centres((h * z) as f64, 1.0, &orders_removed) {
            let k = order.round() as i64 * m as i64;
            if k > 0 && (k as usize) < bins {
                sideband[k as usize] = true;
            }
        }
        h += 1;
    }
    let reg = from_bins(&spec, n, |k| regular[k])?;
    let residual: Vec<f64> = x.iter().zip(&reg).map(|(a, b)| a - b).collect();
    let side = from_bins(&spec, n, |k| sideband[k] && !regular[k])?;
    let difference = residual.iter().zip(&side).map(|(a, b)| a - b).collect();
    Ok(Decomposition { regular: reg, residual, difference })
}

/// The revolutions of x that fit whole (fs / f_rot must be a whole number of samples).
pub fn whole_revolutions(x: &[f64], fs: f64, rotation_frequency: f64) -> Result<(usize, usize)> {
    let (spr, whole) = per_revolution(fs, rotation_frequency)?;
    if !whole {
        return Err(GearError::parameter(
            "rotation_frequency",
            rotation_frequency,
            format!("fs / rotation_frequency a whole number of samples (it is {spr:.6}); use tsa() or resample"),
        ));
    }
    let n = spr.round() as usize;
    let m = x.len() / n;
    if m == 0 {
        return Err(GearError::count("x", x.len(), format!("at least one revolution: {n} samples")));
    }
    Ok((m, n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn tsa_keeps_synchronous_lines_and_resampling_is_accurate() {
        // 3 Hz shaft at fs = 100 (33.33 samples per revolution): resampled
        let fs = 100.0;
        let fr = 3.0;
        let x: Vec<f64> = (0..2000).map(|i| (2.0 * PI * 2.0 * fr * i as f64 / fs).cos()).collect();
        let t = tsa(&x, fs, fr).unwrap();
        assert!(t.resampled && t.average.len() == 34 && t.revolutions == 60);
        for (j, a) in t.average.iter().enumerate() {
            let want = (2.0 * PI * 2.0 * j as f64 / 34.0).cos();
            assert!((a - want).abs() < 2e-3, "{j}: {a} vs {want}");
        }
    }

    #[test]
    fn decomposition_removes_exactly_the_chosen_orders() {
        let n = 100;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let p = 2.0 * PI * i as f64 / n as f64;
                1.0 + (p).cos() + (10.0 * p).cos() + 0.5 * (11.0 * p).sin() + 0.25 * (23.0 * p).cos()
            })
            .collect();
        let d = decompose(&x, 1, Orders { mesh_order: 10, mesh_harmonics: 0, shaft_harmonics: 1, sidebands: 1 }).unwrap();
        for (i, v) in d.difference.iter().enumerate() {
            let p = 2.0 * PI * i as f64 / n as f64;
            assert!((v - 0.25 * (23.0 * p).cos()).abs() < 1e-12);
            assert!((d.residual[i] - 0.5 * (11.0 * p).sin() - 0.25 * (23.0 * p).cos()).abs() < 1e-12);
        }
    }
}
