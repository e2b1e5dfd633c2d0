//! gearsim core: pure Rust kernels (no pyo3 types) plus the thin pyo3 bindings in `python`.
pub mod dynamics;
pub mod error;
pub mod ode;
pub mod options;
pub mod stiffness;
mod python;
pub mod signal;
pub mod simd;
pub mod trig;
