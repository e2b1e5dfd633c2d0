//! Construction-time checks for the Python dataclasses: `Gear`, `Crack` and `System` call
//! these from `__post_init__`, so a bad value is refused where it is written, with the
//! kernel's own message (Python checks only the types). Each returns the warnings for valid
//! but implausible values, which Python emits as `ValidityWarning`s at the caller's line.
use super::args::{PyCrack, PyGear, PySystem};
use super::errors::to_py;
use crate::error::GearError;
use crate::stiffness::fillet;
use crate::stiffness::geometry::{GearGeometry, PairGeometry};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// Checks a gear's ranges and geometry (bore below the root, no pointed teeth); returns the
/// warnings: likely unit slips and an extrapolated fillet-foundation fit.
#[pyfunction]
pub fn check_gear(py: Python<'_>, gear: PyGear) -> PyResult<Vec<String>> {
    let run = || -> Result<Vec<String>, GearError> {
        let spec = gear.checked_spec()?;
        let mut warnings = spec.implausible();
        let g = GearGeometry::new(spec)?;
        warnings.extend(fillet::fit_warning(&g));
        Ok(warnings)
    };
    run().map_err(|e| to_py(py, e))
}

/// Checks a crack's options and ranges; with the pair's gears, also that its tooth exists.
#[pyfunction]
#[pyo3(signature = (crack, pinion=None, wheel=None))]
pub fn check_crack(py: Python<'_>, crack: PyCrack, pinion: Option<PyGear>, wheel: Option<PyGear>) -> PyResult<()> {
    let teeth = match (&pinion, &wheel) {
        (Some(p), Some(w)) => Some((p.spec().teeth, w.spec().teeth)),
        _ => None,
    };
    crack.spec_on(teeth).and_then(|c| c.validate()).map_err(|e| to_py(py, e))
}

/// Checks a system's options and ranges on its gear pair, and, given a crack, that the
/// stiffness model has a crack model; returns the warnings for likely unit slips.
#[pyfunction]
#[pyo3(signature = (system, pinion, wheel, crack=None))]
pub fn check_system(py: Python<'_>, system: PySystem, pinion: PyGear, wheel: PyGear, crack: Option<PyCrack>) -> PyResult<Vec<String>> {
    let run = || -> Result<Vec<String>, GearError> {
        let (params, tvms) = system.params()?;
        params.validate()?;
        let crack = crack.as_ref().map(PyCrack::spec).transpose()?;
        tvms.check_crack(crack.as_ref())?;
        let pair = PairGeometry::new(pinion.spec(), wheel.spec())?;
        Ok(params.implausible(&pair))
    };
    run().map_err(|e| to_py(py, e))
}

/// Checks that `value` is one of the names of the option `name` (a key of `options()`):
/// the options that Python checks before it calls the kernel (before a batch starts, say).
#[pyfunction]
pub fn check_option(py: Python<'_>, name: &str, value: &str) -> PyResult<()> {
    match crate::options::TABLE.iter().find(|(n, _)| *n == name) {
        Some((_, names)) if names.contains(&value) => Ok(()),
        Some((n, names)) => Err(to_py(py, GearError::choice(n, value, names))),
        None => Err(PyKeyError::new_err(format!("gearsim internal error: no option named {name:?}"))),
    }
}

/// Checks a sampling frequency and the mesh and shaft frequencies of a signal function.
#[pyfunction]
#[pyo3(signature = (fs, mesh_frequency=None, rotation_frequency=None))]
pub fn check_frequencies(py: Python<'_>, fs: f64, mesh_frequency: Option<f64>, rotation_frequency: Option<f64>) -> PyResult<()> {
    let run = || -> Result<(), GearError> {
        crate::signal::check_fs(fs)?;
        for (name, f) in [("mesh_frequency", mesh_frequency), ("rotation_frequency", rotation_frequency)] {
            if let Some(f) = f {
                crate::signal::check_frequency(name, f, fs)?;
            }
        }
        Ok(())
    };
    run().map_err(|e| to_py(py, e))
}

/// Every string option: {parameter: (valid names, ...)}.
#[pyfunction]
pub fn options(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (name, choices) in crate::options::TABLE {
        d.set_item(*name, PyTuple::new(py, choices.iter())?)?;
    }
    Ok(d)
}
