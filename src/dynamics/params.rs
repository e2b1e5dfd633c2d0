//! Parameters of the 8-DOF model, SI units. Defaults and their sources live in the Python
//! `System` dataclass; here they are plain numbers.

use crate::error::{GearError, Result, general, real};
use crate::options::options;
use crate::stiffness::geometry::PairGeometry;
use crate::stiffness::transmission::implausible_torque;

options! {
    /// Mesh damping law (docs/dynamics.md §5).
    pub enum MeshDamping as "mesh_damping" {
        /// C = (c_m / K_mean) K(t), c_m = 2 zeta sqrt(K_mean m_e).
        Proportional = "proportional",
        /// C = c_m.
        Constant = "constant",
        /// C = 2 zeta sqrt(K(t) m_e).
        Sqrt = "sqrt",
    }
}

options! {
    /// How the normal load is shared between the pairs in contact for friction.
    pub enum FrictionSplit as "friction_split" {
        /// N_i = |N| k_i / K (same deflection on every pair).
        Stiffness = "stiffness",
        /// N_i = |N| / (pairs in contact).
        Equal = "equal",
        /// The whole load on the newest pair (the crude form of some public codes).
        Single = "single",
    }
}

options! {
    /// Load torque model.
    pub enum Load as "load" {
        /// T_l = (T_m - Delta T_f) R_g / R_p: constant, with the mean friction loss removed.
        Balanced = "balanced",
        /// T_l = T_l0 (1 + phi_l' / Omega_g).
        Viscous = "viscous",
    }
}

options! {
    /// Where the backlash dead zone acts.
    pub enum DeadZone as "deadzone_on" {
        /// On the full mesh deflection u (default).
        Full = "full",
        /// The paper's printed form: on the torsional part only.
        Torsional = "torsional",
    }
}

options! {
    /// Lever radius of the mesh force in the transmission error.
    pub enum LeverRadius as "radius" {
        /// Base radii: correct for a force along the line of action (default).
        Base = "base",
        /// Pitch radii: the paper's printed form (paper reproduction).
        Pitch = "pitch",
    }
}

/// All parameters of one simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicsParams {
    pub pinion_mass: f64,
    pub wheel_mass: f64,
    pub pinion_inertia: f64,
    pub wheel_inertia: f64,
    pub motor_inertia: f64,
    pub load_inertia: f64,
    pub bearing_stiffness: f64,
    pub bearing_damping: f64,
    pub motor_coupling_stiffness: f64,
    pub load_coupling_stiffness: f64,
    pub motor_coupling_damping: f64,
    pub load_coupling_damping: f64,
    pub motor_torque: f64,
    /// Nominal pinion speed (rad/s).
    pub pinion_speed: f64,
    pub mesh_damping: MeshDamping,
    pub mesh_damping_ratio: f64,
    pub friction_coefficient: f64,
    pub friction_split: FrictionSplit,
    /// Half gap b (m).
    pub backlash: f64,
    pub contact_gated_damping: bool,
    pub deadzone: DeadZone,
    /// Lever radius of the mesh force in the transmission error.
    pub radius: LeverRadius,
    pub load: Load,
}

/// Bounds beyond which dynamic parameters are taken for a unit slip (warned, not refused);
/// the torque's line-load bound is shared with the static transmission error
/// (`stiffness::transmission::LINE_LOAD_MAX`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plausible {
    /// Backlash (half gap) in modules: real backlash is a few hundredths of a module
    /// (ISO 23509 / AGMA 2002 tables), so one module means mm were given for m.
    pub backlash_modules_max: f64,
    /// Pitch-line velocity (m/s): the fastest turbine gears run at about 200 m/s.
    pub pitch_line_velocity_max: f64,
    /// Coefficient of sliding friction: lubricated gear teeth run at 0.02-0.1 and dry steel
    /// on steel at about 0.15-0.3 (Xu, Kahraman et al. 2007); far above, the friction moments
    /// can drive the model unstable.
    pub friction_coefficient_max: f64,
}

/// The plausibility bounds of `DynamicsParams::implausible`.
pub const PLAUSIBLE: Plausible = Plausible {
    backlash_modules_max: 1.0,
    pitch_line_velocity_max: 200.0,
    friction_coefficient_max: 0.3,
};

impl DynamicsParams {
    /// Inertia of the rigid drive line on the pinion shaft, I_tot,p = J_m + J_p + rho^2 (J_g +
    /// J_l) with rho = Z1 / Z2 (kg m^2): what a motor torque accelerates when the whole line
    /// turns as one (`GearModel::feed_forward_inertia`, docs/dynamics.md §16-17).
    pub fn drive_line_inertia(&self, rho: f64) -> f64 {
        self.motor_inertia + self.pinion_inertia + rho * rho * (self.wheel_inertia + self.load_inertia)
    }

    /// The scalar parameters that must be finite and > 0, with their units.
    fn positive(&self) -> [(&'static str, f64, &'static str); 11] {
        [
            ("pinion_mass", self.pinion_mass, "kg"),
            ("wheel_mass", self.wheel_mass, "kg"),
            ("pinion_inertia", self.pinion_inertia, "kg m^2"),
            ("wheel_inertia", self.wheel_inertia, "kg m^2"),
            ("motor_inertia", self.motor_inertia, "kg m^2"),
            ("load_inertia", self.load_inertia, "kg m^2"),
            ("bearing_stiffness", self.bearing_stiffness, "N/m"),
            ("motor_coupling_stiffness", self.motor_coupling_stiffness, "N m/rad"),
            ("load_coupling_stiffness", self.load_coupling_stiffness, "N m/rad"),
            ("motor_torque", self.motor_torque, "N m"),
            ("pinion_speed", self.pinion_speed, "rad/s"),
        ]
    }

    /// The scalar parameters that must be finite and >= 0, with their units.
    fn non_negative(&self) -> [(&'static str, f64, &'static str); 6] {
        [
            ("bearing_damping", self.bearing_damping, "N s/m"),
            ("motor_coupling_damping", self.motor_coupling_damping, "N m s/rad"),
            ("load_coupling_damping", self.load_coupling_damping, "N m s/rad"),
            ("mesh_damping_ratio", self.mesh_damping_ratio, "dimensionless"),
            ("friction_coefficient", self.friction_coefficient, "dimensionless"),
            ("backlash", self.backlash, "m"),
        ]
    }

    /// Checks every scalar range; the messages name the parameter, its value, the range and
    /// the unit.
    pub fn validate(&self) -> Result<()> {
        for (name, v, unit) in self.positive() {
            if !(v.is_finite() && v > 0.0) {
                return Err(GearError::parameter(name, v, format!("a finite number > 0 ({unit})")));
            }
        }
        for (name, v, unit) in self.non_negative() {
            if !(v.is_finite() && v >= 0.0) {
                return Err(GearError::parameter(name, v, format!("a finite number >= 0 ({unit})")));
            }
        }
        Ok(())
    }

    /// Values that are valid but implausible for this gear pair, most likely a unit slip:
    /// one message per parameter, naming the value and the likely fix (bounds in `PLAUSIBLE`).
    pub fn implausible(&self, pair: &PairGeometry) -> Vec<String> {
        let p = &PLAUSIBLE;
        let mut out = Vec::new();
        let module = pair.pinion.spec.module;
        if self.backlash > p.backlash_modules_max * module {
            out.push(format!(
                "backlash = {} m is more than {} module ({} m): is it in mm? pass {}",
                real(self.backlash),
                p.backlash_modules_max,
                real(module),
                general(self.backlash * 1e-3, 6)
            ));
        }
        let v = self.pinion_speed * pair.pinion.pitch_radius;
        if v > p.pitch_line_velocity_max {
            out.push(format!(
                "pinion_speed = {} rad/s ({} rev/min) runs the pitch line at {} m/s, above the {} m/s of the fastest \
                 turbine gears: pinion_speed is in rad/s (System.paper(pinion_rpm=...) takes rev/min)",
                real(self.pinion_speed),
                general(self.pinion_speed * 30.0 / std::f64::consts::PI, 6),
                general(v, 3),
                general(p.pitch_line_velocity_max, 6)
            ));
        }
        out.extend(implausible_torque("motor_torque", self.motor_torque, pair));
        if self.friction_coefficient > p.friction_coefficient_max {
            out.push(format!(
                "friction_coefficient = {} is above {} (dry steel on steel; lubricated gear teeth run at 0.02-0.1): \
                 the friction moments can make the response grow without bound",
                real(self.friction_coefficient),
                general(p.friction_coefficient_max, 6)
            ));
        }
        out
    }

    /// The paper's Tables 1-2 as docs/dynamics.md §11 corrects them, at 2400 rpm and 20 N m,
    /// frictionless and without backlash: the defaults of Python's `System.paper()`
    /// (the source of each value is documented there). For tests and benchmarks.
    pub fn paper() -> Self {
        DynamicsParams {
            pinion_mass: 0.3083,
            wheel_mass: 0.4439,
            pinion_inertia: 0.963e-4,
            wheel_inertia: 1.998e-4,
            motor_inertia: 0.0043,
            load_inertia: 0.0045,
            bearing_stiffness: 6.56e8,
            bearing_damping: 1.8e3,
            motor_coupling_stiffness: 4.4e4,
            load_coupling_stiffness: 4.4e4,
            motor_coupling_damping: 5.0,
            load_coupling_damping: 5.0,
            motor_torque: 20.0,
            pinion_speed: 2400.0 * std::f64::consts::PI / 30.0,
            mesh_damping: MeshDamping::Proportional,
            mesh_damping_ratio: 0.07,
            friction_coefficient: 0.0,
            friction_split: FrictionSplit::Stiffness,
            backlash: 0.0,
            contact_gated_damping: true,
            deadzone: DeadZone::Full,
            radius: LeverRadius::Base,
            load: Load::Balanced,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::geometry::GearSpec;

    fn paper_pair() -> PairGeometry {
        PairGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01)).unwrap()
    }

    #[test]
    fn every_range_names_the_parameter_the_value_the_range_and_the_unit() {
        assert_eq!(DynamicsParams::paper().validate(), Ok(()));
        let mut p = DynamicsParams::paper();
        p.pinion_mass = 0.0;
        assert_eq!(p.validate().unwrap_err().to_string(), "pinion_mass = 0.0 is out of range: a finite number > 0 (kg)");
        let mut p = DynamicsParams::paper();
        p.backlash = -1e-5;
        assert_eq!(p.validate().unwrap_err().to_string(), "backlash = -1e-05 is out of range: a finite number >= 0 (m)");
        let mut p = DynamicsParams::paper();
        p.motor_coupling_damping = f64::NAN;
        assert_eq!(p.validate().unwrap_err().to_string(), "motor_coupling_damping = nan is out of range: a finite number >= 0 (N m s/rad)");
        let mut p = DynamicsParams::paper();
        p.pinion_speed = f64::INFINITY;
        assert!(p.validate().unwrap_err().to_string().starts_with("pinion_speed = inf is out of range"));
    }

    #[test]
    fn unit_slips_are_named_with_the_fix() {
        let pair = paper_pair();
        assert!(DynamicsParams::paper().implausible(&pair).is_empty());
        let mut p = DynamicsParams::paper();
        p.backlash = 0.05; // 50 um written as 0.05
        let w = p.implausible(&pair);
        assert_eq!(w, ["backlash = 0.05 m is more than 1 module (0.002 m): is it in mm? pass 5e-05"]);
        p.backlash = 50e-6;
        assert!(p.implausible(&pair).is_empty());
        let mut p = DynamicsParams::paper();
        p.motor_torque = 20e3; // N mm
        let w = p.implausible(&pair);
        assert!(w.len() == 1 && w[0].starts_with("motor_torque = 20000.0 N m loads the teeth with 4.26e+07 N/m"), "{w:?}");
        let mut p = DynamicsParams::paper();
        p.pinion_speed = 1e5 * std::f64::consts::PI / 30.0;
        let w = p.implausible(&pair);
        assert!(w.len() == 1 && w[0].contains("(100000 rev/min) runs the pitch line at 262 m/s"), "{w:?}");
        p.pinion_speed = 15000.0 * std::f64::consts::PI / 30.0; // the README's fastest study
        assert!(p.implausible(&pair).is_empty());
    }
}
