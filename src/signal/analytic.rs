//! Analytic signal in the scipy.signal.hilbert / MATLAB hilbert convention (docs/signal.md §2):
//! X = FFT(x); keep bin 0 (and N/2 for even N), double bins 1..N/2, zero the negative ones.

use super::check_signal;
use crate::error::Result;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

pub fn analytic_signal(x: &[f64]) -> Result<Vec<Complex64>> {
    check_signal("x", x)?;
    let n = x.len();
    let mut planner = FftPlanner::<f64>::new();
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    planner.plan_fft_forward(n).process(&mut buf);
    let half = n / 2;
    for (k, v) in buf.iter_mut().enumerate() {
        let w = if k == 0 || (n % 2 == 0 && k == half) {
            1.0
        } else if k < n.div_ceil(2) {
            2.0
        } else {
            0.0
        };
        *v *= w / n as f64;
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_test_vector() {
        // claudiodsf/stockwell tests/test_stockwell.py::test_hilbert_basic (docs/signal.md §2)
        let z = analytic_signal(&(0..10).map(f64::from).collect::<Vec<_>>()).unwrap();
        let im = [5.50552768, -0.64983939, -0.64983939, -2.10292445];
        for (k, want) in im.iter().enumerate() {
            assert!((z[k].re - k as f64).abs() < 1e-12 && (z[k].im - want).abs() < 1e-8, "{k}: {}", z[k]);
        }
    }
}
