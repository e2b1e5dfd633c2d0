//! Signal processing for crack detection, independent of the gear model (any 1-D signal):
//! spectra, the analytic signal, time-synchronous averaging, the residual and difference
//! signals, the gear condition indicators, the envelope spectrum, spectral kurtosis and the
//! cepstrum, the fast kurtogram, the fault bands, order tracking at varying speed and the speed
//! without a tachometer (docs/signal.md §2-5, §12-20).
pub mod analytic;
pub mod bands;
pub mod cepstrum;
pub mod cwt;
pub mod envelope;
pub mod indicators;
pub mod kurtogram;
pub mod kurtosis;
pub mod order;
pub mod spectrum;
pub mod spline;
pub mod speed;
pub mod tfr;
pub mod tsa;

use crate::error::{GearError, Result};
use rustfft::num_complex::{Complex, Complex64};

/// Rejects empty input and NaN or infinite samples, naming the first bad index.
pub fn check_signal(name: &'static str, x: &[f64]) -> Result<()> {
    if x.is_empty() {
        return Err(GearError::count(name, 0, "a non-empty signal (length 0 given)"));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(GearError::parameter(name, x[i], format!("finite samples (sample {i} is not)")));
    }
    Ok(())
}

/// Rejects a sampling frequency that is not finite and positive.
pub fn check_fs(fs: f64) -> Result<()> {
    if fs.is_finite() && fs > 0.0 { Ok(()) } else { Err(GearError::parameter("fs", fs, "a finite frequency > 0 (Hz)")) }
}

/// Rejects a signal frequency (a mesh or shaft frequency) that is not finite, positive and
/// below the Nyquist frequency fs/2 of a record sampled at `fs` (already checked).
pub fn check_frequency(name: &'static str, f: f64, fs: f64) -> Result<()> {
    if f.is_finite() && f > 0.0 && f < fs / 2.0 {
        Ok(())
    } else {
        Err(GearError::parameter(name, f, format!("a frequency > 0 and below fs/2 = {} Hz", crate::error::real(fs / 2.0))))
    }
}

/// Precision of a transform's stored output (Python `dtype="float64"` or `"float32"`).
/// The S-transform and the CWT compute each row in f64 and store it as `Complex<Real>` as
/// soon as it is done; the SPWVD also keeps its (N_f x columns) lag table in `Complex<Real>`
/// and runs the column FFTs in `Real`, since that table is its largest allocation. Float32
/// therefore halves the memory that stays allocated, and the memory checks count
/// `REAL_BYTES` per real value.
pub trait Precision: Send + Sync + 'static {
    type Real: rustfft::FftNum + rustfft::num_traits::Float;
    const REAL_BYTES: usize;
    fn real(v: f64) -> Self::Real;
    fn complex(v: Complex64) -> Complex<Self::Real>;
}

/// float64 / complex128.
pub struct Double;
/// float32 / complex64.
pub struct Single;

impl Precision for Double {
    type Real = f64;
    const REAL_BYTES: usize = 8;
    fn real(v: f64) -> f64 {
        v
    }
    fn complex(v: Complex64) -> Complex64 {
        v
    }
}

impl Precision for Single {
    type Real = f32;
    const REAL_BYTES: usize = 4;
    fn real(v: f64) -> f32 {
        v as f32
    }
    fn complex(v: Complex64) -> Complex<f32> {
        Complex::new(v.re as f32, v.im as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequencies_are_positive_and_below_nyquist() {
        assert_eq!(check_frequency("mesh_frequency", 1000.0, 20000.0), Ok(()));
        for bad in [0.0, -5.0, 10000.0, f64::NAN] {
            let e = check_frequency("mesh_frequency", bad, 20000.0).unwrap_err().to_string();
            assert!(e.ends_with("is out of range: a frequency > 0 and below fs/2 = 10000.0 Hz"), "{e}");
        }
        assert_eq!(check_fs(0.0).unwrap_err().to_string(), "fs = 0.0 is out of range: a finite frequency > 0 (Hz)");
    }
}
