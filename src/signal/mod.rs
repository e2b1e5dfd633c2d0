//! Signal processing for crack detection, independent of the gear model (any 1-D signal):
//! spectra, the analytic signal, time-synchronous averaging, the residual and difference
//! signals and the gear condition indicators (docs/signal.md §2-5).
pub mod analytic;
pub mod cwt;
pub mod indicators;
pub mod spectrum;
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
