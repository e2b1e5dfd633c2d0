//! Bindings of the dynamics kernel. The Python `System` dataclass has validated every field;
//! here they are read by attribute, the simulation runs with the GIL released, and Ctrl-C
//! is polled every few thousand steps (a batch: polled by the calling thread, which cancels
//! the rayon workers through an AtomicBool).
use super::errors::to_py;
use super::stiffness::{PyCrack, PyGear};
use crate::dynamics::curve::StiffnessCurve;
use crate::dynamics::params::DynamicsParams;
use super::signal::{interruptible, pool};
use crate::dynamics::batch::{self, Case, CaseError, MethodChoice, Outcome};
use crate::dynamics::simulate::{self as kernel, Method, STATE_SCALE, Sampling, Tvms};
use crate::error::GearError;
use crate::ode::OdeError;
use nalgebra::SVector;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::cell::{Cell, RefCell};

#[derive(FromPyObject)]
pub struct PySystem {
    #[pyo3(attribute)]
    pinion_mass: f64,
    #[pyo3(attribute)]
    wheel_mass: f64,
    #[pyo3(attribute)]
    pinion_inertia: f64,
    #[pyo3(attribute)]
    wheel_inertia: f64,
    #[pyo3(attribute)]
    motor_inertia: f64,
    #[pyo3(attribute)]
    load_inertia: f64,
    #[pyo3(attribute)]
    bearing_stiffness: f64,
    #[pyo3(attribute)]
    bearing_damping: f64,
    #[pyo3(attribute)]
    motor_coupling_stiffness: f64,
    #[pyo3(attribute)]
    load_coupling_stiffness: f64,
    #[pyo3(attribute)]
    motor_coupling_damping: f64,
    #[pyo3(attribute)]
    load_coupling_damping: f64,
    #[pyo3(attribute)]
    motor_torque: f64,
    #[pyo3(attribute)]
    pinion_speed: f64,
    #[pyo3(attribute)]
    mesh_damping: String,
    #[pyo3(attribute)]
    mesh_damping_ratio: f64,
    #[pyo3(attribute)]
    friction_coefficient: f64,
    #[pyo3(attribute)]
    friction_split: String,
    #[pyo3(attribute)]
    backlash: f64,
    #[pyo3(attribute)]
    contact_gated_damping: bool,
    #[pyo3(attribute)]
    deadzone_on: String,
    #[pyo3(attribute)]
    radius: String,
    #[pyo3(attribute)]
    load: String,
    #[pyo3(attribute)]
    tvms: String,
    #[pyo3(attribute)]
    rectangular_pair_stiffness: f64,
    #[pyo3(attribute)]
    root_model: String,
}

impl PySystem {
    /// The kernel's parameters; the option strings are parsed by their enums, which name the
    /// valid choices when one is not.
    pub(super) fn params(&self) -> Result<(DynamicsParams, Tvms), GearError> {
        let p = DynamicsParams {
            pinion_mass: self.pinion_mass,
            wheel_mass: self.wheel_mass,
            pinion_inertia: self.pinion_inertia,
            wheel_inertia: self.wheel_inertia,
            motor_inertia: self.motor_inertia,
            load_inertia: self.load_inertia,
            bearing_stiffness: self.bearing_stiffness,
            bearing_damping: self.bearing_damping,
            motor_coupling_stiffness: self.motor_coupling_stiffness,
            load_coupling_stiffness: self.load_coupling_stiffness,
            motor_coupling_damping: self.motor_coupling_damping,
            load_coupling_damping: self.load_coupling_damping,
            motor_torque: self.motor_torque,
            pinion_speed: self.pinion_speed,
            mesh_damping: self.mesh_damping.parse()?,
            mesh_damping_ratio: self.mesh_damping_ratio,
            friction_coefficient: self.friction_coefficient,
            friction_split: self.friction_split.parse()?,
            backlash: self.backlash,
            contact_gated_damping: self.contact_gated_damping,
            deadzone: self.deadzone_on.parse()?,
            radius: self.radius.parse()?,
            load: self.load.parse()?,
        };
        let tvms = Tvms::new(self.tvms.parse()?, self.root_model.parse()?, self.rectangular_pair_stiffness)?;
        Ok((p, tvms))
    }
}

fn ode_message(e: &OdeError) -> String {
    match e {
        OdeError::StepSizeUnderflow { t, h } => format!("step size underflow (h = {h:.3e} s) at t = {t:.9} s"),
        OdeError::TooManySteps { t, steps } => format!("step limit of {steps} steps reached at t = {t:.9} s"),
        OdeError::NotFinite { t } => format!("the state became NaN or infinite at t = {t:.9} s"),
        OdeError::Cancelled { t } => format!("cancelled at t = {t:.9} s"),
    }
}

fn solver_error(py: Python<'_>, msg: String, t: f64) -> PyErr {
    match py.import("gearsim.errors").and_then(|m| m.getattr("SolverError")).and_then(|c| c.call1((msg.clone(), t))) {
        Ok(inst) => PyErr::from_value(inst),
        Err(_) => PyRuntimeError::new_err(msg),
    }
}

/// Reads one case's arguments into the kernel's `Case` (the Python layer has validated them).
#[allow(clippy::too_many_arguments)]
fn case_of(
    pinion: &PyGear,
    wheel: &PyGear,
    system: &PySystem,
    crack: Option<&PyCrack>,
    fs: f64,
    first: u64,
    count: usize,
    rtol: f64,
    atol: Option<&[f64]>,
    max_steps: u64,
    initial_state: Option<&[f64]>,
    method: &str,
) -> Result<Case, GearError> {
    let (params, tvms) = system.params()?;
    let crack = crack.map(|c| c.spec()).transpose()?;
    let atol: SVector<f64, 16> = match atol {
        Some(v) if v.len() != 16 => return Err(GearError::count("atol", v.len(), "a scalar or 16 values (one per state)")),
        Some(v) => SVector::<f64, 16>::from_iterator(v.iter().copied()),
        None => SVector::<f64, 16>::from_iterator(STATE_SCALE.iter().map(|s| s * rtol)),
    };
    let initial_state = match initial_state {
        None => None,
        Some(v) if v.len() != 16 || !v.iter().all(|x| x.is_finite()) => {
            return Err(GearError::count("initial_state", v.len(), "16 finite values"));
        }
        Some(v) => Some(SVector::<f64, 16>::from_iterator(v.iter().copied())),
    };
    let method: MethodChoice = method.parse()?;
    Ok(Case {
        pinion: pinion.spec(),
        wheel: wheel.spec(),
        params,
        tvms,
        crack,
        sampling: Sampling { fs, first, count, rtol, atol, max_steps },
        initial_state,
        method,
    })
}

fn case_error(py: Python<'_>, e: CaseError) -> PyErr {
    match e {
        CaseError::Model(g) => to_py(py, g),
        CaseError::Solver(s) => solver_error(py, ode_message(&s.error), s.time()),
    }
}

/// Runs one simulation; returns the record and the model summary as a dict.
#[pyfunction]
#[pyo3(signature = (pinion, wheel, system, crack, fs, first, count, rtol, atol=None, max_steps=100_000_000, initial_state=None, method="auto"))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    system: PySystem,
    crack: Option<PyCrack>,
    fs: f64,
    first: u64,
    count: usize,
    rtol: f64,
    atol: Option<PyReadonlyArray1<'py, f64>>,
    max_steps: u64,
    initial_state: Option<PyReadonlyArray1<'py, f64>>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let atol = atol.map(|a| a.as_array().to_vec());
    let z0 = initial_state.map(|a| a.as_array().to_vec());
    let case = case_of(&pinion, &wheel, &system, crack.as_ref(), fs, first, count, rtol, atol.as_deref(), max_steps, z0.as_deref(), method)
        .map_err(|e| to_py(py, e))?;
    let (result, interrupt) = py.detach(|| {
        let calls = Cell::new(0u32);
        let interrupt: RefCell<Option<PyErr>> = RefCell::new(None);
        let cancel = || {
            calls.set(calls.get().wrapping_add(1));
            if calls.get() % 2048 != 0 {
                return false;
            }
            match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(e) => {
                    *interrupt.borrow_mut() = Some(e);
                    true
                }
            }
        };
        let r = batch::run_case(&case, &cancel);
        (r, interrupt.into_inner())
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let outcome = result.map_err(|e| case_error(py, e))?;
    outcome_dict(py, outcome)
}

/// The arguments of `simulate` for one case, as a tuple.
#[derive(FromPyObject)]
pub struct PyCase(
    PyGear,
    PyGear,
    PySystem,
    Option<PyCrack>,
    f64,
    u64,
    usize,
    f64,
    Option<Vec<f64>>,
    u64,
    Option<Vec<f64>>,
    String,
);

/// Runs many simulations on rayon (all of RAYON_NUM_THREADS or the cores, or `n_threads`)
/// with the GIL released; Ctrl-C stops them. Each case is a tuple of `simulate`'s
/// arguments; the result holds, in order, a dict per finished case or the exception
/// (not raised) of a failed one.
#[pyfunction]
#[pyo3(signature = (cases, n_threads=None))]
pub fn simulate_many<'py>(py: Python<'py>, cases: Vec<PyCase>, n_threads: Option<usize>) -> PyResult<Bound<'py, PyList>> {
    let mut prepared = Vec::with_capacity(cases.len());
    let mut invalid = Vec::with_capacity(cases.len());
    for PyCase(pinion, wheel, system, crack, fs, first, count, rtol, atol, max_steps, z0, method) in &cases {
        match case_of(pinion, wheel, system, crack.as_ref(), *fs, *first, *count, *rtol, atol.as_deref(), *max_steps, z0.as_deref(), method) {
            Ok(c) => {
                prepared.push(c);
                invalid.push(None);
            }
            Err(e) => invalid.push(Some(e)),
        }
    }
    let p = pool(n_threads)?;
    let mut results = interruptible(py, &p, |cancel| Ok(batch::simulate_many(&prepared, cancel)))?.into_iter();
    let out = PyList::empty(py);
    for bad in invalid {
        let item = match bad {
            Some(e) => to_py(py, e).into_value(py).into_any().into_bound(py),
            None => match results.next() {
                Some(Ok(o)) => outcome_dict(py, o)?.into_any(),
                Some(Err(e)) => case_error(py, e).into_value(py).into_any().into_bound(py),
                None => return Err(PyRuntimeError::new_err("gearsim internal error: a batch lost a case")),
            },
        };
        out.append(item)?;
    }
    Ok(out)
}

fn outcome_dict(py: Python<'_>, o: Outcome) -> PyResult<Bound<'_, PyDict>> {
    let (rec, method) = (o.record, o.method);
    let n = rec.t.len();
    let d = PyDict::new(py);
    d.set_item("t", rec.t.into_pyarray(py))?;
    d.set_item("states", rows((n, 16), rec.states)?.into_pyarray(py))?;
    d.set_item("accelerations", rows((n, 8), rec.accelerations)?.into_pyarray(py))?;
    d.set_item("mesh_force", rec.mesh_force.into_pyarray(py))?;
    d.set_item("friction_force", rec.friction_force.into_pyarray(py))?;
    d.set_item("mesh_stiffness", rec.mesh_stiffness.into_pyarray(py))?;
    d.set_item("mesh_deflection", rec.mesh_deflection.into_pyarray(py))?;
    d.set_item("initial_state", o.initial_state.iter().copied().collect::<Vec<f64>>().into_pyarray(py))?;
    d.set_item("mean_mesh_stiffness", o.mean_stiffness)?;
    d.set_item("load_torque", o.load_torque)?;
    d.set_item("mesh_damping_coefficient", o.mesh_damping_coefficient)?;
    d.set_item("contact_lost", rec.contact_lost)?;
    d.set_item("method", if method == Method::Radau { "radau" } else { "dop853" })?;
    d.set_item("stiffness_ratio", o.stiffness_ratio)?;
    d.set_item("back_contact", rec.back_contact)?;
    let stats = PyDict::new(py);
    stats.set_item("rhs_evaluations", rec.stats.rhs_evaluations)?;
    stats.set_item("accepted_steps", rec.stats.accepted_steps)?;
    stats.set_item("rejected_steps", rec.stats.rejected_steps)?;
    stats.set_item("segments", rec.segments)?;
    stats.set_item("events", rec.events)?;
    d.set_item("stats", stats)?;
    Ok(d)
}

fn rows(shape: (usize, usize), v: Vec<f64>) -> PyResult<Array2<f64>> {
    Array2::from_shape_vec(shape, v).map_err(|e| PyRuntimeError::new_err(format!("gearsim internal error: {e}")))
}

/// The single-pair stiffness curve the dynamics uses, as Chebyshev pieces
/// [(lo, hi, coefficients), ...] on the contact position (m from N1), or a constant.
#[pyfunction]
#[pyo3(signature = (pinion, wheel, system, crack=None))]
pub fn pair_stiffness_curve<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    system: PySystem,
    crack: Option<PyCrack>,
) -> PyResult<Bound<'py, PyList>> {
    let (params, tvms) = system.params().map_err(|e| to_py(py, e))?;
    let crack = crack.map(|c| c.spec()).transpose().map_err(|e| to_py(py, e))?;
    let cracked = crack.is_some();
    let model = py
        .detach(|| kernel::build_model(pinion.spec(), wheel.spec(), params, tvms, crack))
        .map_err(|e| to_py(py, e))?;
    let curve: &StiffnessCurve = match (&model.crack, cracked) {
        (Some((_, _, c)), true) => c,
        _ => &model.healthy,
    };
    let out = PyList::empty(py);
    match curve {
        StiffnessCurve::Constant { value, lo, hi } => out.append((*lo, *hi, vec![*value].into_pyarray(py)))?,
        StiffnessCurve::Pieces(p) => {
            for q in p.iter().flat_map(|u| u.pieces.iter()) {
                out.append((q.lo, q.hi, q.coefficients.clone().into_pyarray(py)))?;
            }
        }
    }
    Ok(out)
}
