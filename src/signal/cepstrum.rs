//! Real cepstrum and cepstral prewhitening (docs/signal.md §14; Randall, Sawalhi & Coats
//! 2011; Sawalhi & Randall 2011).

use super::check_signal;
use crate::error::{GearError, Result};
use realfft::RealFftPlanner;
use rustfft::num_complex::Complex64;

/// Relative floor of |X| in the cepstrum's log: bins below `f64::EPSILON * max|X|` are FFT
/// round-off of the largest line, and log 0 would make every quefrency infinite.
pub const LOG_FLOOR: f64 = f64::EPSILON;

// Real-to-complex transforms keep the spectrum exactly Hermitian, so that even round-off
// bins (a phase of noise) come back as a real signal and keep their unit magnitude.
fn spectrum(x: &[f64], planner: &mut RealFftPlanner<f64>) -> Result<Vec<Complex64>> {
    let fft = planner.plan_fft_forward(x.len());
    let (mut input, mut out) = (x.to_vec(), fft.make_output_vec());
    fft.process(&mut input, &mut out).map_err(|e| GearError::Geometry(format!("FFT failed: {e}")))?;
    Ok(out)
}

fn inverse(mut half: Vec<Complex64>, n: usize, planner: &mut RealFftPlanner<f64>) -> Result<Vec<f64>> {
    let ifft = planner.plan_fft_inverse(n);
    // bins 0 and N/2 of a real signal are real; what is left there is round-off
    half[0].im = 0.0;
    if n % 2 == 0 {
        half[n / 2].im = 0.0;
    }
    let mut out = ifft.make_output_vec();
    ifft.process(&mut half, &mut out).map_err(|e| GearError::Geometry(format!("inverse FFT failed: {e}")))?;
    Ok(out.iter().map(|v| v / n as f64).collect())
}

/// c[n] = Re IFFT(log max(|X[k]|, LOG_FLOOR max|X|)), n = 0..N-1.
pub fn real_cepstrum(x: &[f64]) -> Result<Vec<f64>> {
    check_signal("x", x)?;
    let mut planner = RealFftPlanner::<f64>::new();
    let spec = spectrum(x, &mut planner)?;
    let peak = spec.iter().map(|c| c.norm()).fold(0.0, f64::max);
    if peak == 0.0 {
        return Err(GearError::count("x", "all zeros", "a signal with a non-zero spectrum (log|X| of zeros is -inf)"));
    }
    let floor = LOG_FLOOR * peak;
    let logs = spec.iter().map(|c| Complex64::new(c.norm().max(floor).ln(), 0.0)).collect();
    inverse(logs, x.len(), &mut planner)
}

/// Re IFFT(X/|X|) with the bins |X| <= eps max|X| zeroed (their phase is round-off).
pub fn prewhiten(x: &[f64], eps: f64) -> Result<Vec<f64>> {
    check_signal("x", x)?;
    if !(eps.is_finite() && (0.0..1.0).contains(&eps)) {
        return Err(GearError::parameter("eps", eps, "0 <= eps < 1 (a fraction of the largest |X|)"));
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let spec = spectrum(x, &mut planner)?;
    let limit = eps * spec.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let white = spec
        .iter()
        .map(|c| {
            let a = c.norm();
            if a <= limit || a == 0.0 { Complex64::new(0.0, 0.0) } else { c / a }
        })
        .collect();
    inverse(white, x.len(), &mut planner)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_echo_gives_its_rahmonics() {
        // x = s + a s(n - D) (circular): log|1 + a e^{-iwD}| puts (-1)^{k+1} a^k / (2k) at k D,
        // and at -k D mod N: N = 40 D leaves the aliased a^39 / 78 below round-off
        let n = 4000;
        // a 64-bit LCG (Knuth's MMIX constants): a broadband s, no bin near the log floor
        let mut state: u64 = 1;
        let s: Vec<f64> = (0..n)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let d = 100;
        let x: Vec<f64> = (0..n).map(|i| s[i] + 0.5 * s[(i + n - d) % n]).collect();
        let (cx, cs) = (real_cepstrum(&x).unwrap(), real_cepstrum(&s).unwrap());
        for k in 1..5 {
            let want = (-1f64).powi(k as i32 + 1) * 0.5f64.powi(k as i32) / (2.0 * k as f64);
            assert!((cx[k * d] - cs[k * d] - want).abs() < 1e-12, "{k}: {}", cx[k * d] - cs[k * d]);
        }
    }

    #[test]
    fn prewhitened_spectrum_is_flat_and_eps_is_checked() {
        let x: Vec<f64> = (0..64).map(|i| (i as f64 * 0.37).sin() + 0.1 * i as f64).collect();
        let y = prewhiten(&x, 1e-10).unwrap();
        let mut planner = RealFftPlanner::<f64>::new();
        assert!(spectrum(&y, &mut planner).unwrap().iter().all(|c| (c.norm() - 1.0).abs() < 1e-12));
        assert_eq!(prewhiten(&x, 1.0).unwrap_err().to_string(), "eps = 1.0 is out of range: 0 <= eps < 1 (a fraction of the largest |X|)");
        assert!(real_cepstrum(&[0.0; 8]).unwrap_err().to_string().starts_with("x = all zeros is out of range"));
    }
}
