//! Bindings of the stiffness kernels. Inputs are read from the attributes of the Python
//! `Gear` and `Crack` dataclasses (`args`), which call `check_gear` and `check_crack` when
//! they are built, so a bad value is refused where it is written with the kernel's own message
//! (Python checks only the types; valid but implausible values come back as warnings that
//! Python emits as `ValidityWarning`s at the caller's line); the kernels check again when they
//! run, and their errors map onto `gearsim.errors`.
use super::args::{PyCrack, PyFault, PyGear, PyModification, fault_specs};
use super::errors::to_py;
use super::runtime::{internal, rows};
use crate::error::GearError;
use crate::stiffness::faults::FaultSet;
use crate::stiffness::fillet::{self, FilletFoundation};
use crate::stiffness::geometry::{GearGeometry, PairGeometry};
use crate::stiffness::iso6336 as iso;
use crate::stiffness::mesh::{self, PairModel};
use crate::stiffness::separation::Separation;
use crate::stiffness::tooth::RootModel;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn root_model(name: &str) -> Result<RootModel, GearError> {
    name.parse()
}

fn build(pinion: &PyGear, wheel: &PyGear, root: &str, crack: Option<&PyCrack>, faults: &[PyFault]) -> Result<PairModel, GearError> {
    let crack = crack.map(PyCrack::spec).transpose()?;
    let faults = fault_specs(faults)?;
    PairModel::new(pinion.spec(), wheel.spec(), root_model(root)?, crack)?.with_faults(&faults)
}

/// A transmission error record's span as Python gives it (types checked there): None,
/// False, True or a name.
#[derive(FromPyObject)]
pub enum PyRevolution {
    Flag(bool),
    Name(String),
}

fn revolution_of(r: &Option<PyRevolution>) -> Result<Revolution, GearError> {
    match r {
        None => Ok(Revolution::Auto),
        Some(PyRevolution::Flag(false)) => Ok(Revolution::Mesh),
        Some(PyRevolution::Flag(true)) => Ok(Revolution::Pinion),
        Some(PyRevolution::Name(n)) => Revolution::from_name(n),
    }
}

fn gear_dict<'py>(py: Python<'py>, g: &GearGeometry) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pitch_radius", g.pitch_radius)?;
    d.set_item("base_radius", g.base_radius)?;
    d.set_item("tip_radius", g.tip_radius)?;
    d.set_item("root_radius", g.root_radius)?;
    d.set_item("half_base_angle", g.half_base_angle)?;
    d.set_item("fillet_angle", g.fillet_angle)?;
    d.set_item("tip_half_thickness", g.half_thickness_at_radius(g.tip_radius))?;
    d.set_item("fillet_coefficients", FilletFoundation::new(g, g.spec.face_width).lmpq.to_vec())?;
    Ok(d)
}

/// Derived geometry of one gear as a dict of floats (SI units).
#[pyfunction]
pub fn gear_geometry<'py>(py: Python<'py>, gear: PyGear) -> PyResult<Bound<'py, PyDict>> {
    let g = GearGeometry::new(gear.spec()).map_err(|e| to_py(py, e))?;
    gear_dict(py, &g)
}

/// Derived geometry of a gear pair as a dict of floats (SI units); the gears' own
/// geometry under "pinion" and "wheel".
#[pyfunction]
pub fn pair_geometry<'py>(py: Python<'py>, pinion: PyGear, wheel: PyGear) -> PyResult<Bound<'py, PyDict>> {
    let g = PairGeometry::new(pinion.spec(), wheel.spec()).map_err(|e| to_py(py, e))?;
    // relief lengths against this pair's path of contact
    pinion
        .surface()
        .and_then(|p| Ok((p, wheel.surface()?)))
        .and_then(|(p, w)| Separation::new(&g, p, w))
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    d.set_item("pinion", gear_dict(py, &g.pinion)?)?;
    d.set_item("wheel", gear_dict(py, &g.wheel)?)?;
    d.set_item("centre_distance", g.centre_distance)?;
    d.set_item("working_pressure_angle", g.working_pressure_angle)?;
    d.set_item("line_of_action_length", g.line_of_action_length)?;
    d.set_item("contact_start", g.contact_start)?;
    d.set_item("contact_end", g.contact_end)?;
    d.set_item("pitch_point", g.pitch_point())?;
    d.set_item("base_pitch", g.base_pitch)?;
    d.set_item("contact_ratio", g.contact_ratio)?;
    d.set_item("contact_angle", g.contact_angle())?;
    Ok(d)
}

/// The nine springs of a pair at contact positions (m from N1), as a dict of arrays (N/m).
#[pyfunction]
#[pyo3(signature = (pinion, wheel, positions, root_model, crack=None))]
pub fn pair_stiffness<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    positions: PyReadonlyArray1<'py, f64>,
    root_model: &str,
    crack: Option<PyCrack>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = positions.as_array().to_vec();
    let cracked = crack.is_some();
    let c = py
        .detach(|| build(&pinion, &wheel, root_model, crack.as_ref(), &[])?.components(&s, cracked))
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    for (name, v) in [
        ("kh", c.kh),
        ("kb_pinion", c.kb_pinion),
        ("ks_pinion", c.ks_pinion),
        ("ka_pinion", c.ka_pinion),
        ("kf_pinion", c.kf_pinion),
        ("kb_wheel", c.kb_wheel),
        ("ks_wheel", c.ks_wheel),
        ("ka_wheel", c.ka_wheel),
        ("kf_wheel", c.kf_wheel),
        ("total", c.total),
    ] {
        d.set_item(name, v.into_pyarray(py))?;
    }
    Ok(d)
}

/// Mesh stiffness over one mesh period (healthy), one revolution of the cracked gear, or the
/// period of the faults (docs/faults.md §5).
#[pyfunction]
#[pyo3(signature = (pinion, wheel, points_per_mesh, root_model, crack=None, faults=Vec::new()))]
pub fn mesh_stiffness<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    points_per_mesh: usize,
    root_model: &str,
    crack: Option<PyCrack>,
    faults: Vec<PyFault>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = py
        .detach(|| mesh::mesh_stiffness(&build(&pinion, &wheel, root_model, crack.as_ref(), &faults)?, points_per_mesh))
        .map_err(|e| to_py(py, e))?;
    let shape = (m.slots, m.angle.len());
    let d = PyDict::new(py);
    d.set_item("angle", m.angle.into_pyarray(py))?;
    d.set_item("total", m.total.into_pyarray(py))?;
    d.set_item("per_pair", rows(shape, m.per_pair)?.into_pyarray(py))?;
    d.set_item("contact_position", rows(shape, m.contact_position)?.into_pyarray(py))?;
    d.set_item("in_contact", rows(shape, m.in_contact)?.into_pyarray(py))?;
    d.set_item("pinion_tooth", rows(shape, m.pinion_tooth)?.into_pyarray(py))?;
    d.set_item("wheel_tooth", rows(shape, m.wheel_tooth)?.into_pyarray(py))?;
    Ok(d)
}

/// The crack resolved on its tooth: q1, q2, q1_max, h_c, h_q, y_c (m).
#[pyfunction]
pub fn crack_geometry<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    root_model: &str,
    crack: PyCrack,
) -> PyResult<Bound<'py, PyDict>> {
    let model = build(&pinion, &wheel, root_model, Some(&crack), &[]).map_err(|e| to_py(py, e))?;
    let c = model
        .crack()
        .copied()
        .ok_or_else(|| internal("crack not resolved"))?;
    let d = PyDict::new(py);
    for (k, v) in [("q1", c.q1), ("q2", c.q2), ("q1_max", c.q1_max), ("h_c", c.h_c), ("h_q", c.h_q), ("y_c", c.y_c)] {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// ISO 6336-1 method B stiffness per unit face width (N/m^2).
#[pyfunction]
pub fn iso6336<'py>(py: Python<'py>, pinion: PyGear, wheel: PyGear) -> PyResult<Bound<'py, PyDict>> {
    let g = PairGeometry::new(pinion.spec(), wheel.spec()).map_err(|e| to_py(py, e))?;
    let r = iso::iso6336(&g);
    let d = PyDict::new(py);
    d.set_item("c_prime_theoretical", r.c_prime_theoretical)?;
    d.set_item("c_prime", r.c_prime)?;
    d.set_item("c_gamma_alpha", r.c_gamma_alpha)?;
    Ok(d)
}

/// Checks a gear's ranges and geometry (bore below the root, no pointed teeth); returns the
/// warnings: likely unit slips and an extrapolated fillet-foundation fit.
#[pyfunction]
pub fn check_gear(py: Python<'_>, gear: PyGear) -> PyResult<Vec<String>> {
    let run = || -> Result<Vec<String>, GearError> {
        let spec = gear.checked_spec()?;
        let mut warnings = spec.implausible();
        let g = GearGeometry::new(spec)?;
        // after a unit slip the fit's bore advice would scale the slip: the slip is the news
        if warnings.is_empty() {
            warnings.extend(fillet::fit_warning(&g));
        }
        let surface = gear.surface()?;
        warnings.extend(surface.modification.implausible(spec.module));
        if let Some(t) = &surface.errors {
            warnings.extend(t.implausible(spec.module));
        }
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

/// Checks a fault's ranges; with the pair's gears, also its tooth and its place on the flank.
#[pyfunction]
#[pyo3(signature = (fault, pinion=None, wheel=None))]
pub fn check_fault(py: Python<'_>, fault: PyFault, pinion: Option<PyGear>, wheel: Option<PyGear>) -> PyResult<Vec<String>> {
    let run = || -> Result<Vec<String>, GearError> {
        let spec = fault.spec()?;
        if let (Some(p), Some(w)) = (&pinion, &wheel) {
            let (ps, ws) = (p.checked_spec()?, w.checked_spec()?);
            let g = crate::stiffness::geometry::PairGeometry::new(ps, ws)?;
            FaultSet::new(&g, ps.face_width.min(ws.face_width), &[spec])?;
        }
        let module = pinion.as_ref().map_or(f64::INFINITY, |p| p.spec().module);
        Ok(FaultSet::implausible(&[spec], module))
    };
    run().map_err(|e| to_py(py, e))
}

/// Checks one tooth modification's ranges and shape (those that need no gear pair).
#[pyfunction]
pub fn check_modification(py: Python<'_>, modification: PyModification) -> PyResult<()> {
    modification.spec().map(|_| ()).map_err(|e| to_py(py, e))
}

// ---- ISO 1328-1:2013 tolerances and per-tooth manufacturing errors ------------------------
// Read from the Python `ToothErrors` dataclass by attribute; the kernel (stiffness::draws,
// stiffness::iso1328) owns every range and message (docs/manufacturing_errors.md).

use crate::stiffness::draws::{self, Amplitude, Runout, ToothErrors};
use crate::stiffness::iso1328::{Iso1328, tolerances as iso1328_tolerances};

/// An amplitude as the dataclass stores it: a float, or a tuple of per-tooth floats.
#[derive(FromPyObject)]
enum PyAmplitude {
    Tolerance(f64),
    Values(Vec<f64>),
}

impl From<PyAmplitude> for Amplitude {
    fn from(a: PyAmplitude) -> Self {
        match a {
            PyAmplitude::Tolerance(t) => Amplitude::Tolerance(t),
            PyAmplitude::Values(v) => Amplitude::Values(v),
        }
    }
}

/// The runout: a float, or a (runout, phase) pair.
#[derive(FromPyObject)]
enum PyRunout {
    Tolerance(f64),
    Exact((f64, f64)),
}

#[derive(FromPyObject)]
pub struct PyToothErrors<'py> {
    #[pyo3(attribute)]
    profile_slope: PyAmplitude,
    #[pyo3(attribute)]
    profile_form: PyAmplitude,
    #[pyo3(attribute)]
    single_pitch: PyAmplitude,
    #[pyo3(attribute)]
    runout: PyRunout,
    // any Python int: one too large even for i128 still gets the kernel's seed message
    #[pyo3(attribute)]
    seed: Bound<'py, PyAny>,
    #[pyo3(attribute)]
    grade: Option<i64>,
    #[pyo3(attribute)]
    rounded: bool,
}

impl PyToothErrors<'_> {
    fn spec(self) -> Result<ToothErrors, GearError> {
        let seed = match self.seed.extract::<i128>() {
            Ok(s) => s,
            Err(_) => {
                let shown = self.seed.str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into());
                return Err(GearError::count("seed", shown, draws::SEED_RANGE));
            }
        };
        let runout = match self.runout {
            PyRunout::Tolerance(t) => Runout::Tolerance(t),
            PyRunout::Exact((runout, phase)) => Runout::Exact { runout, phase },
        };
        let amplitudes = [self.profile_slope.into(), self.profile_form.into(), self.single_pitch.into()];
        ToothErrors::new(amplitudes, runout, self.grade, self.rounded, seed)
    }
}

fn tolerances_dict<'py>(py: Python<'py>, t: &Iso1328) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("grade", t.grade)?;
    for (k, v) in [
        ("reference_diameter", t.reference_diameter),
        ("single_pitch", t.single_pitch),
        ("total_pitch", t.total_pitch),
        ("profile_slope", t.profile_slope),
        ("profile_form", t.profile_form),
        ("total_profile", t.total_profile),
        ("runout", t.runout),
        ("helix_slope", t.helix_slope),
        ("helix_form", t.helix_form),
    ] {
        d.set_item(k, v)?;
    }
    d.set_item("rounded", t.rounded)?;
    Ok(d)
}

/// ISO 1328-1:2013 tolerances (m) of a gear (teeth, normal module and face width in m, helix
/// angle in rad) in class `grade`, rounded per clause 5.2.3 unless `rounded` is false.
#[pyfunction]
pub fn iso1328<'py>(
    py: Python<'py>,
    teeth: i64,
    module: f64,
    face_width: f64,
    grade: i64,
    helix_angle: f64,
    rounded: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let t = iso1328_tolerances(teeth, module, face_width, helix_angle, grade, rounded).map_err(|e| to_py(py, e))?;
    tolerances_dict(py, &t)
}

/// Checks a `ToothErrors`' ranges (per-tooth lengths need the gear: `tooth_error_table`).
#[pyfunction]
pub fn check_tooth_errors(py: Python<'_>, errors: PyToothErrors<'_>) -> PyResult<()> {
    errors.spec().map(|_| ()).map_err(|e| to_py(py, e))
}

/// The per-tooth errors (m, rad) of a gear of `teeth` teeth, `module` and `face_width` (m),
/// `gear_index` its place in the pair (0 pinion, 1 wheel).
#[pyfunction]
pub fn tooth_error_table<'py>(
    py: Python<'py>,
    errors: PyToothErrors<'py>,
    teeth: i64,
    module: f64,
    face_width: f64,
    gear_index: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let run = || -> Result<draws::ErrorTable, GearError> {
        errors.spec()?.table(teeth, module, face_width, draws::check_gear_index(gear_index)?)
    };
    let t = run().map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    for (k, v) in [
        ("profile_slope", t.profile_slope),
        ("profile_form", t.profile_form),
        ("form_phase", t.form_phase),
        ("single_pitch", t.single_pitch),
        ("pitch_position", t.pitch_position),
    ] {
        d.set_item(k, v.into_pyarray(py))?;
    }
    for (k, v) in [("form_cycles", t.form_cycles), ("runout", t.runout), ("runout_phase", t.runout_phase)] {
        d.set_item(k, v)?;
    }
    match &t.tolerances {
        Some(tol) => d.set_item("tolerances", tolerances_dict(py, tol)?)?,
        None => d.set_item("tolerances", py.None())?,
    }
    Ok(d)
}

// ---- Loaded static transmission error (docs/real_gears.md §7) -------------------------------
use crate::stiffness::separation::Modification;
use crate::stiffness::span::{self, Revolution};
use crate::stiffness::transmission;

/// LSTE of the pair under a pinion torque (N m): `points_per_mesh` positions per mesh period
/// over the span `revolution` gives (`span::record_periods`; with faults, at least their
/// period) from pinion angle 0; arrays per position, and per position and pair slot (points,
/// slots), and the warnings.
#[pyfunction]
#[pyo3(signature = (pinion, wheel, torque, points_per_mesh, revolution, root_model, crack=None, faults=Vec::new()))]
#[allow(clippy::too_many_arguments)]
pub fn static_transmission_error<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    torque: f64,
    points_per_mesh: i64,
    revolution: Option<PyRevolution>,
    root_model: &str,
    crack: Option<PyCrack>,
    faults: Vec<PyFault>,
) -> PyResult<Bound<'py, PyDict>> {
    let (te, span_warning) = py
        .detach(|| {
            let model = build(&pinion, &wheel, root_model, crack.as_ref(), &faults)?;
            let (p, w) = (pinion.surface()?, wheel.surface()?);
            let (periods, warning) = span::record_periods(&model, &p, &w, revolution_of(&revolution)?);
            let te = transmission::static_transmission_error(&model, p, w, torque, points_per_mesh, periods as i64)?;
            Ok::<_, GearError>((te, warning))
        })
        .map_err(|e| to_py(py, e))?;
    let shape = (te.angle.len(), te.slots);
    let d = PyDict::new(py);
    d.set_item("warnings", span_warning.into_iter().chain(te.unloaded_warning()).collect::<Vec<String>>())?;
    d.set_item("angle", te.angle.into_pyarray(py))?;
    d.set_item("te", te.te.into_pyarray(py))?;
    d.set_item("load_share", rows(shape, te.load_share)?.into_pyarray(py))?;
    d.set_item("contact_position", rows(shape, te.contact_position)?.into_pyarray(py))?;
    d.set_item("pinion_tooth", rows(shape, te.pinion_tooth)?.into_pyarray(py))?;
    d.set_item("wheel_tooth", rows(shape, te.wheel_tooth)?.into_pyarray(py))?;
    d.set_item("unloaded", te.unloaded.into_pyarray(py))?;
    d.set_item("force", te.force)?;
    Ok(d)
}

/// Peak-to-peak and mean LSTE (m) as (modifications, torques) arrays over the span
/// `revolution` gives, and the span's warning; each modification (None:
/// unmodified) applied to both gears in place of their own, their deviations kept.
#[pyfunction]
#[pyo3(signature = (pinion, wheel, torques, modifications, points_per_mesh, revolution, root_model, crack=None, faults=Vec::new()))]
#[allow(clippy::too_many_arguments)]
pub fn transmission_error_map<'py>(
    py: Python<'py>,
    pinion: PyGear,
    wheel: PyGear,
    torques: Vec<f64>,
    modifications: Vec<Option<PyModification>>,
    points_per_mesh: i64,
    revolution: Option<PyRevolution>,
    root_model: &str,
    crack: Option<PyCrack>,
    faults: Vec<PyFault>,
) -> PyResult<Bound<'py, PyDict>> {
    let mods = modifications
        .iter()
        .map(|m| m.as_ref().map_or(Ok(Modification::NONE), PyModification::spec))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| to_py(py, e))?;
    let (ptp, mean, span_warning) = py
        .detach(|| {
            let model = build(&pinion, &wheel, root_model, crack.as_ref(), &faults)?;
            let (p, w) = (pinion.surface()?, wheel.surface()?);
            let (periods, warning) = span::record_periods(&model, &p, &w, revolution_of(&revolution)?);
            let (ptp, mean) = transmission::statistics_map(&model, &p, &w, &mods, &torques, points_per_mesh, periods as i64)?;
            Ok::<_, GearError>((ptp, mean, warning))
        })
        .map_err(|e| to_py(py, e))?;
    let shape = (mods.len(), torques.len());
    let d = PyDict::new(py);
    d.set_item("peak_to_peak", rows(shape, ptp)?.into_pyarray(py))?;
    d.set_item("mean", rows(shape, mean)?.into_pyarray(py))?;
    d.set_item("warnings", span_warning.into_iter().collect::<Vec<String>>())?;
    Ok(d)
}

/// The warning for a pinion torque (N m), given as `name`, that looks like one in N mm on this
/// pair (its ranges are checked where it is used).
#[pyfunction]
pub fn check_torque(py: Python<'_>, pinion: PyGear, wheel: PyGear, name: &str, torque: f64) -> PyResult<Vec<String>> {
    let pair = PairGeometry::new(pinion.spec(), wheel.spec()).map_err(|e| to_py(py, e))?;
    Ok(transmission::implausible_torque(name, torque, &pair).into_iter().collect())
}

/// ISO/TR 10064-2 minimum normal backlash j_bn,min of the pair (m, the whole gap along the
/// line of action; the model's backlash is the half gap).
#[pyfunction]
pub fn iso_minimum_backlash(py: Python<'_>, pinion: PyGear, wheel: PyGear) -> PyResult<f64> {
    let pair = PairGeometry::new(pinion.spec(), wheel.spec()).map_err(|e| to_py(py, e))?;
    Ok(crate::dynamics::notes::iso_minimum_backlash(pair.centre_distance, pair.pinion.spec.module))
}

/// The largest relief length and amount (m) of a tip relief design, and its warnings
/// (`transmission::relief_design_bounds`).
#[pyfunction]
#[pyo3(signature = (pinion, wheel, max_length, max_relief))]
pub fn relief_design_bounds(
    py: Python<'_>,
    pinion: PyGear,
    wheel: PyGear,
    max_length: Option<f64>,
    max_relief: Option<f64>,
) -> PyResult<(f64, Option<f64>, Vec<String>)> {
    let pair = PairGeometry::new(pinion.spec(), wheel.spec()).map_err(|e| to_py(py, e))?;
    transmission::relief_design_bounds(&pair, max_length, max_relief).map_err(|e| to_py(py, e))
}

/// Checks a relief design torque (N m, finite and > 0).
#[pyfunction]
pub fn check_design_torque(py: Python<'_>, torque: f64) -> PyResult<()> {
    transmission::check_design_torque(torque).map_err(|e| to_py(py, e))
}
