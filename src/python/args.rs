//! Inputs that several binding files read: the Python `Gear`, `Crack` and `System`
//! dataclasses, read by attribute. Python checks their types; the kernels check their ranges
//! and options (at construction through the `check_*` functions, and again when they run), and their errors
//! map onto `gearsim.errors`.
use crate::dynamics::contact::{ContactInput, Harmonic};
use crate::dynamics::params::DynamicsParams;
use crate::dynamics::simulate::Tvms;
use crate::dynamics::torque::{self, TorqueHarmonic};
use crate::error::GearError;
use crate::stiffness::crack::{CrackSpec, CrackedGear, MeasuredFrom, check_tooth};
use crate::stiffness::faults::{FaultKind, FaultSpec};
use crate::stiffness::geometry::{GearSpec, check_teeth};
use crate::stiffness::separation::{GearSurface, Modification, ToothTable};
use pyo3::prelude::*;

#[derive(FromPyObject)]
pub struct PyGear {
    // i64, not u32: a negative count reaches the kernel's range check instead of failing
    // the conversion with a bare OverflowError
    #[pyo3(attribute)]
    teeth: i64,
    #[pyo3(attribute)]
    module: f64,
    #[pyo3(attribute)]
    face_width: f64,
    #[pyo3(attribute)]
    bore_radius: f64,
    #[pyo3(attribute)]
    pressure_angle: f64,
    #[pyo3(attribute)]
    youngs_modulus: f64,
    #[pyo3(attribute)]
    poisson_ratio: f64,
    #[pyo3(attribute)]
    addendum_coefficient: f64,
    #[pyo3(attribute)]
    dedendum_coefficient: f64,
    #[pyo3(attribute)]
    tip_radius_coefficient: f64,
    #[pyo3(attribute)]
    modification: Option<PyModification>,
    #[pyo3(attribute)]
    error_table: Option<PyErrorTable>,
}

/// `gearsim.ToothModification`.
#[derive(FromPyObject)]
pub struct PyModification {
    #[pyo3(attribute)]
    tip_relief: f64,
    #[pyo3(attribute)]
    tip_relief_length: f64,
    #[pyo3(attribute)]
    root_relief: f64,
    #[pyo3(attribute)]
    root_relief_length: f64,
    #[pyo3(attribute)]
    shape: String,
}

impl PyModification {
    pub fn spec(&self) -> Result<Modification, GearError> {
        let m = Modification {
            tip_relief: self.tip_relief,
            tip_relief_length: self.tip_relief_length,
            root_relief: self.root_relief,
            root_relief_length: self.root_relief_length,
            shape: self.shape.parse()?,
        };
        m.validate()?;
        Ok(m)
    }
}

/// A gear's drawn deviations (`ErrorTable` of gearsim.stiffness.tooth_errors), m and rad.
#[derive(FromPyObject)]
pub struct PyErrorTable {
    #[pyo3(attribute)]
    profile_slope: Vec<f64>,
    #[pyo3(attribute)]
    profile_form: Vec<f64>,
    #[pyo3(attribute)]
    form_phase: Vec<f64>,
    #[pyo3(attribute)]
    form_cycles: f64,
    #[pyo3(attribute)]
    pitch_position: Vec<f64>,
    #[pyo3(attribute)]
    runout: f64,
    #[pyo3(attribute)]
    runout_phase: f64,
}

impl PyErrorTable {
    fn table(&self) -> ToothTable {
        ToothTable {
            profile_slope: self.profile_slope.clone(),
            profile_form: self.profile_form.clone(),
            form_phase: self.form_phase.clone(),
            form_cycles: self.form_cycles,
            pitch_position: self.pitch_position.clone(),
            runout: self.runout,
            runout_phase: self.runout_phase,
        }
    }
}

impl PyGear {
    /// The gear's tooth surfaces: its modification (ranges checked) and its deviations.
    pub fn surface(&self) -> Result<GearSurface, GearError> {
        let modification = self.modification.as_ref().map(PyModification::spec).transpose()?.unwrap_or(Modification::NONE);
        let errors = self.error_table.as_ref().map(PyErrorTable::table);
        if let Some(t) = &errors {
            t.check(u32::try_from(self.teeth).unwrap_or(0))?;
        }
        Ok(GearSurface { modification, errors })
    }

    /// The gear as the kernel reads it. A tooth count that does not fit is read as 0, which
    /// the kernel refuses; `checked_spec` names the count given.
    pub fn spec(&self) -> GearSpec {
        GearSpec {
            teeth: u32::try_from(self.teeth).unwrap_or(0),
            module: self.module,
            face_width: self.face_width,
            bore_radius: self.bore_radius,
            pressure_angle: self.pressure_angle,
            youngs_modulus: self.youngs_modulus,
            poisson_ratio: self.poisson_ratio,
            addendum_coefficient: self.addendum_coefficient,
            dedendum_coefficient: self.dedendum_coefficient,
            tip_radius_coefficient: self.tip_radius_coefficient,
            profile_shift: 0.0,
        }
    }

    /// The gear with its tooth count and every range checked.
    pub fn checked_spec(&self) -> Result<GearSpec, GearError> {
        check_teeth(self.teeth)?;
        let spec = self.spec();
        spec.validate()?;
        Ok(spec)
    }
}

#[derive(FromPyObject)]
pub struct PyCrack {
    #[pyo3(attribute)]
    depth: f64,
    #[pyo3(attribute)]
    angle: f64,
    #[pyo3(attribute)]
    tooth: i64,
    #[pyo3(attribute)]
    gear: String,
    #[pyo3(attribute)]
    measured_from: String,
}

impl PyCrack {
    /// The crack as the kernel reads it; with the tooth counts of the pair (pinion, wheel),
    /// the tooth index is checked against the cracked gear's.
    pub fn spec_on(&self, teeth: Option<(u32, u32)>) -> Result<CrackSpec, GearError> {
        let gear: CrackedGear = self.gear.parse()?;
        let count = teeth.map(|(p, w)| if gear == CrackedGear::Pinion { p } else { w });
        let tooth = check_tooth(self.tooth, gear, count)?;
        let size = self.measured_from.parse::<MeasuredFrom>()?.size(self.depth);
        Ok(CrackSpec { gear, tooth, angle: self.angle, size })
    }

    pub fn spec(&self) -> Result<CrackSpec, GearError> {
        self.spec_on(None)
    }
}

/// `gearsim.Spall`, `ChippedTooth` or `BrokenTooth`, told apart by their `kind`; the sizes
/// a kind does not have are absent.
#[derive(FromPyObject)]
pub struct PyFault {
    #[pyo3(attribute)]
    kind: String,
    #[pyo3(attribute)]
    tooth: i64,
    #[pyo3(attribute)]
    gear: String,
    #[pyo3(attribute, default)]
    position: f64,
    #[pyo3(attribute, default)]
    length: f64,
    #[pyo3(attribute, default)]
    width: f64,
    #[pyo3(attribute, default)]
    depth: f64,
    #[pyo3(attribute, default)]
    height: f64,
}

impl PyFault {
    /// The fault as the kernel reads it, its pair-free ranges checked.
    pub fn spec(&self) -> Result<FaultSpec, GearError> {
        let kind = match self.kind.as_str() {
            "spall" => FaultKind::Spall { position: self.position, length: self.length, width: self.width, depth: self.depth },
            "chipped_tooth" => FaultKind::Chip { height: self.height },
            "broken_tooth" => FaultKind::Broken,
            other => return Err(GearError::choice("fault", other, &["spall", "chipped_tooth", "broken_tooth"])),
        };
        let f = FaultSpec { gear: self.gear.parse()?, tooth: self.tooth, kind };
        f.validate()?;
        Ok(f)
    }
}

/// A list of faults as the kernel reads it.
pub fn fault_specs(list: &[PyFault]) -> Result<Vec<FaultSpec>, GearError> {
    list.iter().map(PyFault::spec).collect()
}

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
    #[pyo3(attribute)]
    transmission_error: Vec<(f64, f64, f64)>,
    #[pyo3(attribute)]
    torque_fluctuation: Vec<(f64, f64, f64)>,
}

impl PySystem {
    /// The kernel's parameters; the option strings are parsed by their enums, which name the
    /// valid choices when one is not.
    pub fn params(&self) -> Result<(DynamicsParams, Tvms), GearError> {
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

    /// The motor torque's fluctuation, its ranges checked.
    pub fn torque_fluctuation(&self) -> Result<Vec<TorqueHarmonic>, GearError> {
        let list: Vec<TorqueHarmonic> = self
            .torque_fluctuation
            .iter()
            .map(|&(amplitude, frequency, phase)| TorqueHarmonic { amplitude, frequency, phase })
            .collect();
        torque::check(&list)?;
        Ok(list)
    }

    /// The per-pair contact input of this system on these gears, with these faults.
    pub fn contact(&self, pinion: &PyGear, wheel: &PyGear, faults: &[PyFault]) -> Result<ContactInput, GearError> {
        let transmission_error =
            self.transmission_error.iter().map(|&(amplitude, harmonic, phase)| Harmonic { amplitude, harmonic, phase }).collect();
        let faults = fault_specs(faults)?;
        let te = ContactInput { pinion: pinion.surface()?, wheel: wheel.surface()?, transmission_error, faults };
        Harmonic::check(&te.transmission_error)?;
        Ok(te)
    }
}
