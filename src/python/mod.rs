//! pyo3 bindings: the only place that knows about Python. One file per domain (dynamics,
//! signal, stiffness), none importing another; what they share lives in `args` (inputs read
//! by several domains), `errors` (the mapping onto `gearsim.errors`) and `runtime` (thread
//! pool, interruptible runner, array helpers, the option table).
use pyo3::prelude::*;

mod args;
mod dynamics;
mod errors;
mod runtime;
mod signal;
mod stiffness;

#[pymodule]
mod _core {
    use pyo3::prelude::*;

    #[pymodule_export]
    use super::signal::{amplitude_spectrum, analytic_signal, check_frequencies, cwt, decompose, indicators, istransform, spwvd, stransform, tsa};
    // envelope, spectral kurtosis, cepstrum (docs/signal.md §12-14)
    #[pymodule_export]
    use super::signal::{cepstrum, envelope_spectrum, prewhiten, spectral_kurtosis};
    // the fast kurtogram (docs/signal.md §15)
    #[pymodule_export]
    use super::signal::{kurtogram, kurtogram_cell};
    // the fault bands of a mesh and their metrics (docs/signal.md §16)
    #[pymodule_export]
    use super::signal::{band_metrics, fault_bands};
    // order tracking and tacho-less speed (docs/signal.md §19-20)
    #[pymodule_export]
    use super::signal::{check_order, estimate_speed, order_track};
    #[pymodule_export]
    use super::runtime::{check_option, options};
    #[pymodule_export]
    use super::dynamics::{case_notes, check_case, check_speed, check_system, pair_stiffness_curve, simulate, simulate_many, speed_profile_at, speed_time_at};
    // the linearised model for modes (docs/dynamics.md §18)
    #[pymodule_export]
    use super::dynamics::linear_model;
    #[pymodule_export]
    use super::stiffness::{check_crack, check_fault, check_gear, check_modification, check_tooth_errors, crack_geometry, gear_geometry, iso1328, iso6336, mesh_stiffness, pair_geometry, pair_stiffness, tooth_error_table};

    #[allow(non_upper_case_globals)]
    #[pymodule_export]
    const __version__: &str = env!("CARGO_PKG_VERSION");

    /// "release" or "debug" (debug assertions on, as in the CI profile).
    #[pyfunction]
    fn build_profile() -> &'static str {
        if cfg!(debug_assertions) { "debug" } else { "release" }
    }

    // the loaded static transmission error (docs/real_gears.md §7)
    #[pymodule_export]
    use super::stiffness::{
        check_design_torque, check_torque, iso_minimum_backlash, relief_design_bounds, static_transmission_error,
        transmission_error_map,
    };
}
