//! Inputs that several domains read: the Python `Gear` and `Crack` dataclasses, read by
//! attribute. The Python layer has validated them; the kernels check again and their errors
//! map onto `gearsim.errors`.
use crate::error::GearError;
use crate::stiffness::crack::{CrackSize, CrackSpec, CrackedGear};
use crate::stiffness::geometry::GearSpec;
use pyo3::prelude::*;

#[derive(FromPyObject)]
pub struct PyGear {
    #[pyo3(attribute)]
    teeth: u32,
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
}

impl PyGear {
    pub fn spec(&self) -> GearSpec {
        GearSpec {
            teeth: self.teeth,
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
}

#[derive(FromPyObject)]
pub struct PyCrack {
    #[pyo3(attribute)]
    depth: f64,
    #[pyo3(attribute)]
    angle: f64,
    #[pyo3(attribute)]
    tooth: u32,
    #[pyo3(attribute)]
    gear: String,
    #[pyo3(attribute)]
    measured_from: String,
}

impl PyCrack {
    pub fn spec(&self) -> Result<CrackSpec, GearError> {
        let gear = match self.gear.as_str() {
            "pinion" => CrackedGear::Pinion,
            "wheel" => CrackedGear::Wheel,
            _ => return Err(GearError::parameter("gear", f64::NAN, "\"pinion\" or \"wheel\"")),
        };
        let size = match self.measured_from.as_str() {
            "root" => CrackSize::Depth(self.depth),
            "centre_line" => CrackSize::Stage2(self.depth),
            _ => return Err(GearError::parameter("measured_from", f64::NAN, "\"root\" or \"centre_line\"")),
        };
        Ok(CrackSpec { gear, tooth: self.tooth, angle: self.angle, size })
    }
}
