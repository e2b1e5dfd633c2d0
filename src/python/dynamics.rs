//! Bindings of the dynamics kernel. The `System` dataclass calls `check_system` when it is
//! built; here its fields are read by attribute (`args`), and a simulation (one or a batch on rayon) runs on the
//! shared interruptible runner: the GIL released, Ctrl-C polled by the calling thread,
//! which cancels the kernel through an AtomicBool it polls once per step.
use super::args::{PyCrack, PyFault, PyGear, PySystem};
use super::errors::{chatter_error, solver_error, to_py};
use super::runtime::{array2, internal, interruptible, pool, rows};
use crate::dynamics::batch::{self, Case, CaseError, Decimation, MethodChoice, Outcome};
use crate::dynamics::contact;
use crate::dynamics::curve::StiffnessCurve;
use crate::dynamics::record::Outputs;
use crate::dynamics::simulate::{self as kernel, Method, Sampling};
use crate::dynamics::speed::SpeedProfile;
use crate::dynamics::torque;
use crate::stiffness::geometry::PairGeometry;
use crate::error::GearError;
use nalgebra::SVector;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::atomic::Ordering;

/// The samples the kernel computes: t_k = k / fs for k in [first, first + count).
#[derive(FromPyObject)]
struct PySampling {
    #[pyo3(attribute)]
    fs: f64,
    #[pyo3(attribute)]
    first: u64,
    #[pyo3(attribute)]
    count: usize,
}

/// The columns a record keeps (the Python layer maps signal names onto them).
#[derive(FromPyObject)]
struct PyOutputs {
    #[pyo3(attribute)]
    states: Vec<usize>,
    #[pyo3(attribute)]
    accelerations: Vec<usize>,
    #[pyo3(attribute)]
    mesh: Vec<usize>,
}

/// One simulation as the Python layer prepared it (`_Job` in gearsim/dynamics/simulation.py),
/// read by attribute: `sampling` is what the kernel integrates and samples, `count` and
/// `decimation` the record the caller keeps from it.
#[derive(FromPyObject)]
pub struct PyCase {
    #[pyo3(attribute)]
    pinion: PyGear,
    #[pyo3(attribute)]
    wheel: PyGear,
    #[pyo3(attribute)]
    system: PySystem,
    #[pyo3(attribute)]
    crack: Option<PyCrack>,
    /// Spalls, chipped and broken teeth.
    #[pyo3(attribute)]
    faults: Vec<PyFault>,
    #[pyo3(attribute)]
    sampling: PySampling,
    #[pyo3(attribute)]
    count: usize,
    #[pyo3(attribute)]
    decimation: usize,
    #[pyo3(attribute)]
    rtol: f64,
    #[pyo3(attribute)]
    atol: Vec<f64>,
    #[pyo3(attribute)]
    max_steps: u64,
    #[pyo3(attribute)]
    initial_state: Option<Vec<f64>>,
    #[pyo3(attribute)]
    method: String,
    #[pyo3(attribute)]
    outputs: Option<PyOutputs>,
    #[pyo3(attribute)]
    memory_limit: f64,
    #[pyo3(attribute)]
    speed: Option<PySpeed>,
}

/// `gearsim.SpeedProfile`, read by attribute: its kind and its parameters in the public
/// units (rev/min, s, Hz); the kernel checks their ranges and converts to rad/s.
#[derive(FromPyObject)]
pub struct PySpeed {
    #[pyo3(attribute)]
    kind: String,
    #[pyo3(attribute)]
    rpm: Vec<f64>,
    #[pyo3(attribute)]
    times: Vec<f64>,
    #[pyo3(attribute)]
    frequency: f64,
}

impl PySpeed {
    fn profile(&self) -> Result<SpeedProfile, GearError> {
        SpeedProfile::from_rpm(&self.kind, &self.rpm, &self.times, self.frequency)
    }
}

/// The profile, or a constant `pinion_speed` (rad/s) for None.
fn profile_or(py: Python<'_>, speed: Option<PySpeed>, pinion_speed: f64) -> PyResult<SpeedProfile> {
    match speed {
        Some(s) => s.profile().map_err(|e| to_py(py, e)),
        None if pinion_speed.is_finite() && pinion_speed > 0.0 => Ok(SpeedProfile::Constant(pinion_speed)),
        None => Err(to_py(py, GearError::parameter("pinion_speed", pinion_speed, "a finite number > 0 (rad/s)"))),
    }
}

/// Checks a speed profile's ranges (the dataclass calls it when built).
#[pyfunction]
pub fn check_speed(py: Python<'_>, speed: PySpeed) -> PyResult<()> {
    speed.profile().map(|_| ()).map_err(|e| to_py(py, e))
}

/// Nominal pinion angle Theta(t) (rad) and speed Omega(t) (rad/s) at the times `t` (s) of
/// `speed`, or of a constant `pinion_speed` for None.
#[pyfunction]
#[pyo3(signature = (speed, pinion_speed, t))]
pub fn speed_profile_at<'py>(
    py: Python<'py>,
    speed: Option<PySpeed>,
    pinion_speed: f64,
    t: Vec<f64>,
) -> PyResult<(Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>)> {
    let p = profile_or(py, speed, pinion_speed)?;
    let angle: Vec<f64> = t.iter().map(|&x| p.theta(x)).collect();
    let omega: Vec<f64> = t.iter().map(|&x| p.omega(x)).collect();
    Ok((angle.into_pyarray(py), omega.into_pyarray(py)))
}

/// The times (s) at which the nominal pinion angle reaches each of `angles` (rad): the
/// exact inverse of Theta (closed-form roots, or safeguarded Newton for the sinusoid).
#[pyfunction]
#[pyo3(signature = (speed, pinion_speed, angles))]
pub fn speed_time_at<'py>(py: Python<'py>, speed: Option<PySpeed>, pinion_speed: f64, angles: Vec<f64>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let p = profile_or(py, speed, pinion_speed)?;
    Ok(angles.iter().map(|&a| p.time_at(a)).collect::<Vec<f64>>().into_pyarray(py))
}

/// Reads one case into the kernel's `Case` and checks what can be checked before running
/// it: the options, the sample range and the memory it needs.
fn case_of(c: &PyCase) -> Result<Case, GearError> {
    let (params, tvms) = c.system.params()?;
    let crack = c.crack.as_ref().map(|c| c.spec()).transpose()?;
    let vector = |name: &'static str, v: &[f64]| {
        if v.len() != 16 || !v.iter().all(|x| x.is_finite()) {
            return Err(GearError::count(name, v.len(), "16 finite values (one per state)"));
        }
        Ok(SVector::<f64, 16>::from_iterator(v.iter().copied()))
    };
    let atol = vector("atol", &c.atol)?;
    let initial_state = c.initial_state.as_deref().map(|v| vector("initial_state", v)).transpose()?;
    let method: MethodChoice = c.method.parse()?;
    let outputs = match &c.outputs {
        None => Outputs::ALL,
        Some(o) => Outputs::select(&o.states, &o.accelerations, &o.mesh)?,
    };
    let decimation = match c.decimation {
        0 => return Err(GearError::count("decimation", 0, "a factor >= 1")),
        1 => None,
        factor => Some(Decimation { factor, samples: c.count }),
    };
    let contact = c.system.contact(&c.pinion, &c.wheel, &c.faults)?;
    let speed = c.speed.as_ref().map(PySpeed::profile).transpose()?;
    let torque_fluctuation = c.system.torque_fluctuation()?;
    let s = &c.sampling;
    let case = Case {
        pinion: c.pinion.spec(),
        wheel: c.wheel.spec(),
        params,
        tvms,
        crack,
        contact,
        sampling: Sampling { fs: s.fs, first: s.first, count: s.count, rtol: c.rtol, atol, max_steps: c.max_steps, outputs },
        initial_state,
        method,
        memory_limit: c.memory_limit,
        decimation,
        speed,
        torque_fluctuation,
    };
    batch::check_memory(&case)?;
    case.sampling.end()?;
    Ok(case)
}

fn case_error(py: Python<'_>, e: CaseError) -> PyErr {
    match e {
        CaseError::Model(g) => to_py(py, g),
        CaseError::Solver(s) => solver_error(py, &s.error),
        CaseError::Chatter(c) => chatter_error(py, &c),
    }
}

/// Checks one case as `simulate` would, without running it; returns the bytes it needs
/// (its record and, for the measured chain, the filtering's working copies).
#[pyfunction]
pub fn check_case(py: Python<'_>, case: PyCase) -> PyResult<f64> {
    let case = case_of(&case).map_err(|e| to_py(py, e))?;
    Ok(batch::memory_needed(&case))
}

/// The notes on the model's limits that this run meets (docs/dynamics.md §10, faults.md §4),
/// as warning texts: no backlash on teeth with pitch deviations, the free flight of a broken
/// tooth, a speed profile steeper than the motor torque can follow. Checks the case as
/// `check_case` does.
#[pyfunction]
pub fn case_notes(py: Python<'_>, case: PyCase) -> PyResult<Vec<String>> {
    let case = case_of(&case).map_err(|e| to_py(py, e))?;
    crate::dynamics::notes::case_notes(&case).map_err(|e| to_py(py, e))
}

/// Runs one simulation; returns the record and the model summary as a dict.
#[pyfunction]
pub fn simulate<'py>(py: Python<'py>, case: PyCase) -> PyResult<Bound<'py, PyDict>> {
    let case = case_of(&case).map_err(|e| to_py(py, e))?;
    let outcome = interruptible(py, &None, |cancel| batch::run_case(&case, &|| cancel.load(Ordering::Relaxed)))?;
    outcome_dict(py, outcome.map_err(|e| case_error(py, e))?)
}

/// Runs many simulations on rayon (all of RAYON_NUM_THREADS or the cores, or `n_threads`)
/// with the GIL released; Ctrl-C stops them. Each case is read as `simulate` reads it; the
/// result holds, in order, a dict per finished case or the exception (not raised) of a
/// failed one, a case refused before running (its memory, say) included.
#[pyfunction]
#[pyo3(signature = (cases, n_threads=None))]
pub fn simulate_many<'py>(py: Python<'py>, cases: Vec<PyCase>, n_threads: Option<usize>) -> PyResult<Bound<'py, PyList>> {
    let mut prepared = Vec::new();
    let mut invalid = Vec::new();
    for case in &cases {
        match case_of(case) {
            Ok(c) => {
                prepared.push(c);
                invalid.push(None);
            }
            Err(e) => invalid.push(Some(e)),
        }
    }
    let p = pool(n_threads)?;
    let mut results = interruptible(py, &p, |cancel| batch::simulate_many(&prepared, cancel))?.into_iter();
    let out = PyList::empty(py);
    for bad in invalid {
        let item = match bad {
            Some(e) => to_py(py, e).into_value(py).into_any().into_bound(py),
            None => match results.next() {
                Some(Ok(o)) => outcome_dict(py, o)?.into_any(),
                Some(Err(e)) => case_error(py, e).into_value(py).into_any().into_bound(py),
                None => return Err(internal("a batch lost a case")),
            },
        };
        out.append(item)?;
    }
    Ok(out)
}

/// The record as arrays (each buffer moved, not copied) and the model summary. A record
/// that keeps some signals only has their columns, and no entry for a matrix or a mesh
/// quantity of which it keeps nothing.
fn outcome_dict(py: Python<'_>, o: Outcome) -> PyResult<Bound<'_, PyDict>> {
    let (rec, method) = (o.record, o.method);
    let n = rec.t.len();
    let kept = rec.outputs;
    let d = PyDict::new(py);
    d.set_item("t", rec.t.into_pyarray(py))?;
    if kept.state_columns() > 0 {
        d.set_item("states", rows((n, kept.state_columns()), rec.states)?.into_pyarray(py))?;
    }
    if kept.acceleration_columns() > 0 {
        d.set_item("accelerations", rows((n, kept.acceleration_columns()), rec.accelerations)?.into_pyarray(py))?;
    }
    for (i, (name, v)) in [
        ("mesh_force", rec.mesh_force),
        ("friction_force", rec.friction_force),
        ("mesh_stiffness", rec.mesh_stiffness),
        ("mesh_deflection", rec.mesh_deflection),
    ]
    .into_iter()
    .enumerate()
    {
        if kept.keeps_mesh(i) {
            d.set_item(name, v.into_pyarray(py))?;
        }
    }
    d.set_item("initial_state", o.initial_state.iter().copied().collect::<Vec<f64>>().into_pyarray(py))?;
    d.set_item("mean_mesh_stiffness", o.mean_stiffness)?;
    d.set_item("load_torque", o.load_torque)?;
    d.set_item("mesh_damping_coefficient", o.mesh_damping_coefficient)?;
    d.set_item("contact_lost", rec.contact_lost)?;
    d.set_item("method", if method == Method::Radau { "radau" } else { "dop853" })?;
    d.set_item("stiffness_ratio", o.stiffness_ratio)?;
    d.set_item("back_contact", rec.back_contact)?;
    let iv = rec.intervals;
    let intervals = PyDict::new(py);
    intervals.set_item("t_open", iv.t_open.into_pyarray(py))?;
    intervals.set_item("t_close", iv.t_close.into_pyarray(py))?;
    intervals.set_item("pinion_tooth", iv.pinion_tooth.into_pyarray(py))?;
    intervals.set_item("wheel_tooth", iv.wheel_tooth.into_pyarray(py))?;
    intervals.set_item("pit", iv.pit.into_pyarray(py))?;
    intervals.set_item("back", iv.back.into_pyarray(py))?;
    intervals.set_item("still_open", iv.still_open.into_pyarray(py))?;
    d.set_item("open_intervals", intervals)?;
    let stats = PyDict::new(py);
    stats.set_item("rhs_evaluations", rec.stats.rhs_evaluations)?;
    stats.set_item("accepted_steps", rec.stats.accepted_steps)?;
    stats.set_item("rejected_steps", rec.stats.rejected_steps)?;
    stats.set_item("segments", rec.segments)?;
    stats.set_item("events", rec.events)?;
    d.set_item("stats", stats)?;
    Ok(d)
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

/// Checks a system's options and ranges on its gear pair, and, given a crack, that the
/// stiffness model has a crack model, and the faults on the pair; returns the warnings for
/// likely unit slips.
#[pyfunction]
#[pyo3(signature = (system, pinion, wheel, crack=None, faults=Vec::new()))]
pub fn check_system(
    py: Python<'_>,
    system: PySystem,
    pinion: PyGear,
    wheel: PyGear,
    crack: Option<PyCrack>,
    faults: Vec<PyFault>,
) -> PyResult<Vec<String>> {
    let run = || -> Result<Vec<String>, GearError> {
        let (params, tvms) = system.params()?;
        params.validate()?;
        let crack = crack.as_ref().map(PyCrack::spec).transpose()?;
        tvms.check_crack(crack.as_ref())?;
        let pair = PairGeometry::new(pinion.spec(), wheel.spec())?;
        let input = system.contact(&pinion, &wheel, &faults)?;
        let fluctuation = system.torque_fluctuation()?;
        let mut warnings = params.implausible(&pair);
        warnings.extend(contact::implausible(&input.transmission_error, pair.pinion.spec.module));
        let mesh_frequency = pair.pinion.spec.teeth as f64 * params.pinion_speed / (2.0 * std::f64::consts::PI);
        warnings.extend(torque::implausible(&fluctuation, params.motor_torque, mesh_frequency));
        let (z1, z2) = (pair.pinion.spec.teeth, pair.wheel.spec.teeth);
        let inertia = params.drive_line_inertia(z1 as f64 / z2 as f64);
        warnings.extend(torque::mesh_swing(&fluctuation, inertia, z1, params.pinion_speed));
        let (_, faults) = contact::resolve(&params, &pair, input)?;
        if let (Some(f), Some(c)) = (&faults, &crack) {
            f.check_crack(c.gear, c.tooth as usize)?;
        }
        Ok(warnings)
    };
    run().map_err(|e| to_py(py, e))
}

/// The model linearised with the teeth in contact (docs/dynamics.md §18): a dict of the 8 x 8
/// mass, damping and stiffness matrices (mesh, couplings, bearings), the mesh direction g and
/// the mesh stiffness and damping used.
#[pyfunction]
#[pyo3(signature = (pinion, wheel, system, mesh_stiffness=None))]
pub fn linear_model<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    system: PySystem,
    mesh_stiffness: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (params, tvms) = system.params().map_err(|e| to_py(py, e))?;
    let lin = py
        .detach(|| -> Result<_, GearError> {
            let model = kernel::build_model(pinion.spec(), wheel.spec(), params, tvms, None)?;
            crate::dynamics::modal::linearise(&model, mesh_stiffness)
        })
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    // nalgebra stores columns first; the matrices are symmetric, so rows read the same
    let square = |m: &crate::dynamics::modal::Matrix8| array2(py, (8, 8), m.as_slice().to_vec());
    d.set_item("mass", square(&lin.mass)?)?;
    d.set_item("damping", square(&lin.damping)?)?;
    d.set_item("mesh", square(&lin.mesh_stiffness_matrix)?)?;
    d.set_item("coupling", square(&lin.coupling_stiffness)?)?;
    d.set_item("bearing", square(&lin.bearing_stiffness)?)?;
    d.set_item("mesh_direction", lin.mesh_direction.as_slice().to_vec().into_pyarray(py))?;
    d.set_item("mesh_stiffness", lin.mesh_stiffness)?;
    d.set_item("mesh_damping", lin.mesh_damping)?;
    Ok(d)
}
