//! Maps kernel errors onto the exception classes of `gearsim.errors`, so that Python users
//! see one hierarchy whether the Python layer or the kernel caught the problem.
use crate::dynamics::intervals::Chatter;
use crate::error::GearError;
use crate::ode::OdeError;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pub fn to_py(py: Python<'_>, e: GearError) -> PyErr {
    let class = match e {
        GearError::Parameter { .. } | GearError::Choice { .. } | GearError::Unsupported { .. } | GearError::Faults(_) => {
            "ParameterError"
        }
        GearError::Geometry(_) => "GeometryError",
        GearError::Memory(_) => "MemoryLimitError",
        GearError::Cancelled => return pyo3::exceptions::PyKeyboardInterrupt::new_err("cancelled"),
    };
    let msg = e.to_string();
    match py.import("gearsim.errors").and_then(|m| m.getattr(class)) {
        Ok(cls) => PyErr::from_type(cls.cast_into().map_or_else(|_| py.get_type::<PyValueError>(), |t| t), msg),
        Err(_) => PyValueError::new_err(msg),
    }
}

/// `gearsim.errors.SolverError(message, time)` for an integration that stopped.
pub fn solver_error(py: Python<'_>, e: &OdeError) -> PyErr {
    let msg = e.to_string();
    match py.import("gearsim.errors").and_then(|m| m.getattr("SolverError")).and_then(|c| c.call1((msg.clone(), e.time()))) {
        Ok(inst) => PyErr::from_value(inst),
        Err(_) => PyRuntimeError::new_err(msg),
    }
}

/// `gearsim.errors.ContactChatter(message, time, pinion_tooth, wheel_tooth, pit, events)` for
/// a per-pair run stopped by the chatter cap.
pub fn chatter_error(py: Python<'_>, c: &Chatter) -> PyErr {
    let msg = c.to_string();
    let args = (msg.clone(), c.t, c.pinion_tooth, c.wheel_tooth, c.pit, c.events);
    match py.import("gearsim.errors").and_then(|m| m.getattr("ContactChatter")).and_then(|cls| cls.call1(args)) {
        Ok(inst) => PyErr::from_value(inst),
        Err(_) => PyRuntimeError::new_err(msg),
    }
}
