//! Spur-gear and gear-pair geometry: radii, tooth angles, path of contact.
//!
//! Positions along the line of action are measured from N1, the point where the line of
//! action touches the pinion base circle, so a pinion flank point at roll angle
//! tan(alpha_c) sits at s = r_b1 tan(alpha_c). All lengths in metres, angles in radians.

use crate::error::{GearError, Result, general, real};
use std::f64::consts::PI;

/// The involute function inv(a) = tan a - a.
pub fn involute(a: f64) -> f64 {
    a.tan() - a
}

/// Inverse of the involute function on (0, pi/2), by Newton iteration from Cheng's guess.
pub fn inverse_involute(inv: f64) -> f64 {
    let mut a = (3.0 * inv).cbrt() * (1.0 - 0.2 * (3.0 * inv).cbrt().powi(2)).max(0.3);
    for _ in 0..60 {
        let f = involute(a) - inv;
        let d = a.tan().powi(2); // d/da (tan a - a) = tan^2 a
        let step = f / d;
        a = (a - step).clamp(1e-9, PI / 2.0 - 1e-9);
        if step.abs() < 1e-15 {
            break;
        }
    }
    a
}

/// The design data of one spur gear, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearSpec {
    pub teeth: u32,
    /// Module (m).
    pub module: f64,
    /// Face width (m).
    pub face_width: f64,
    /// Bore (hub inner) radius used by the fillet-foundation spring (m).
    pub bore_radius: f64,
    /// Reference pressure angle (rad).
    pub pressure_angle: f64,
    /// Young's modulus (Pa).
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    /// Addendum coefficient h_a*.
    pub addendum_coefficient: f64,
    /// Dedendum coefficient h_f*, equal to the rack-cutter addendum h_ac*.
    pub dedendum_coefficient: f64,
    /// Cutter tip radius coefficient rho*.
    pub tip_radius_coefficient: f64,
    /// Profile shift coefficient x (kept in the geometry so that shifted gears can be added;
    /// the Python API fixes it at 0 for now).
    pub profile_shift: f64,
}

impl GearSpec {
    /// A standard full-depth gear (h_a* = 1, h_f* = 1.25, rho* = 0.38, no shift).
    pub fn standard(teeth: u32, module: f64, face_width: f64, bore_radius: f64) -> Self {
        GearSpec {
            teeth,
            module,
            face_width,
            bore_radius,
            pressure_angle: 20f64.to_radians(),
            youngs_modulus: 2.0e11,
            poisson_ratio: 0.3,
            addendum_coefficient: 1.0,
            dedendum_coefficient: 1.25,
            tip_radius_coefficient: 0.38,
            profile_shift: 0.0,
        }
    }

    /// Checks every scalar range; the messages name the parameter, its value, the range and
    /// the unit.
    pub fn validate(&self) -> Result<()> {
        let finite_pos = |name: &'static str, v: f64, unit: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(GearError::parameter(name, v, format!("a finite number > 0 ({unit})")))
            }
        };
        check_teeth(self.teeth.into())?;
        finite_pos("module", self.module, "m")?;
        finite_pos("face_width", self.face_width, "m")?;
        finite_pos("bore_radius", self.bore_radius, "m")?;
        finite_pos("youngs_modulus", self.youngs_modulus, "Pa")?;
        finite_pos("addendum_coefficient", self.addendum_coefficient, "dimensionless")?;
        finite_pos("dedendum_coefficient", self.dedendum_coefficient, "dimensionless")?;
        let pa = self.pressure_angle;
        if !(pa.is_finite() && pa > 0.0 && pa < PI / 4.0) {
            // 14.5, 20 or 25 given in degrees is the usual slip: say so
            let expected = if pa >= 1.0 && pa < 45.0 {
                format!("0 < pressure_angle < pi/4 rad (45 deg); in degrees? pass {} rad", general(pa.to_radians(), 6))
            } else {
                "0 < pressure_angle < pi/4 rad (45 deg)".to_string()
            };
            return Err(GearError::parameter("pressure_angle", pa, expected));
        }
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > 0.0 && nu < 0.5) {
            return Err(GearError::parameter("poisson_ratio", nu, "0 < poisson_ratio < 0.5 (dimensionless)"));
        }
        // ISO 53 profile A uses rho* = 0.38, a hair above the radius that just fits the
        // clearance (c*/(1 - sin a) = 0.3799), so only the gross bound rho* < h_f* is enforced.
        let rho = self.tip_radius_coefficient;
        if !(rho.is_finite() && rho >= 0.0 && rho < self.dedendum_coefficient) {
            return Err(GearError::parameter(
                "tip_radius_coefficient",
                rho,
                format!("0 <= tip_radius_coefficient < dedendum_coefficient = {} (dimensionless)", real(self.dedendum_coefficient)),
            ));
        }
        if self.dedendum_coefficient <= self.addendum_coefficient {
            return Err(GearError::parameter(
                "dedendum_coefficient",
                self.dedendum_coefficient,
                format!("> addendum_coefficient = {} (the mating tip needs clearance)", real(self.addendum_coefficient)),
            ));
        }
        if !self.profile_shift.is_finite() {
            return Err(GearError::parameter("profile_shift", self.profile_shift, "a finite number (dimensionless)"));
        }
        Ok(())
    }

    /// Values that are valid but implausible for a gear, most likely a unit slip (mm or MPa
    /// given where the API takes m and Pa): one message per parameter, naming the value and
    /// the likely fix. The thresholds are in `PLAUSIBLE` and documented on the Python `Gear`.
    pub fn implausible(&self) -> Vec<String> {
        let p = &PLAUSIBLE;
        let mut out = Vec::new();
        let (m, b, r) = (self.module, self.face_width, self.bore_radius);
        if m > p.module_max {
            out.push(format!(
                "module = {} m is above {} m (no machined gear is that coarse): is it in mm? pass {}",
                real(m),
                general(p.module_max, 6),
                general(m * 1e-3, 6)
            ));
        } else if m < p.module_min {
            out.push(format!("module = {} m is below {} m (0.1 mm, finer than machined gears): check its unit (m)", real(m), general(p.module_min, 6)));
        }
        if b > p.face_width_max {
            out.push(format!("face_width = {} m is above {} m: is it in mm? pass {}", real(b), general(p.face_width_max, 6), general(b * 1e-3, 6)));
        } else if b > p.face_width_modules_max * m {
            out.push(format!(
                "face_width = {} m is {} modules wide (more than {}): check the units of face_width and module (m)",
                real(b),
                general(b / m, 3),
                p.face_width_modules_max
            ));
        }
        if r > p.bore_radius_max {
            out.push(format!("bore_radius = {} m is above {} m: is it in mm? pass {}", real(r), general(p.bore_radius_max, 6), general(r * 1e-3, 6)));
        }
        let e = self.youngs_modulus;
        if e < p.youngs_modulus_min {
            let (unit, scale) = if e < 1e4 { ("GPa", 1e9) } else { ("N/mm^2 (MPa)", 1e6) };
            out.push(format!(
                "youngs_modulus = {} Pa is below {} Pa (softer than any gear material): it looks like {unit}: pass {}",
                real(e),
                general(p.youngs_modulus_min, 6),
                general(e * scale, 6)
            ));
        } else if e > p.youngs_modulus_max {
            out.push(format!(
                "youngs_modulus = {} Pa is above {} Pa (stiffer than diamond): check its unit (Pa)",
                real(e),
                general(p.youngs_modulus_max, 6)
            ));
        }
        out
    }
}

/// Bounds beyond which a gear's data is taken for a unit slip (warned, not refused).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plausible {
    /// Module (m): the coarsest industrial spur gears are about 50 mm (ISO 54 stops at 50).
    pub module_max: f64,
    /// Module (m): 0.1 mm, about the finest hobbed gears.
    pub module_min: f64,
    /// Face width (m).
    pub face_width_max: f64,
    /// Face width in modules: spur gears are about 8-20 modules wide (ISO 6336 and AGMA
    /// designs), so 50 is generous.
    pub face_width_modules_max: f64,
    /// Bore radius (m).
    pub bore_radius_max: f64,
    /// Young's modulus (Pa): polymer gears (PTFE about 0.5 GPa) stay above 1e8 Pa; steel in
    /// N/mm^2 (2.1e5) or GPa (210) falls far below.
    pub youngs_modulus_min: f64,
    /// Young's modulus (Pa): diamond, 1.2e12 Pa, is the stiffest solid.
    pub youngs_modulus_max: f64,
}

/// The plausibility bounds of `GearSpec::implausible`.
pub const PLAUSIBLE: Plausible = Plausible {
    module_max: 0.1,
    module_min: 1e-4,
    face_width_max: 2.0,
    face_width_modules_max: 50.0,
    bore_radius_max: 2.0,
    youngs_modulus_min: 1e8,
    youngs_modulus_max: 1.5e12,
};

/// The tooth count as the kernel stores it: an integer >= 6 (fewer teeth cannot be cut by a
/// standard rack without severe undercut, and the tooth model assumes a proper involute).
pub fn check_teeth(teeth: i64) -> Result<u32> {
    match u32::try_from(teeth) {
        Ok(z) if z >= 6 => Ok(z),
        _ => Err(GearError::count("teeth", teeth, "an integer >= 6")),
    }
}

/// Derived geometry of one gear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearGeometry {
    pub spec: GearSpec,
    pub pitch_radius: f64,
    pub base_radius: f64,
    pub tip_radius: f64,
    pub root_radius: f64,
    /// alpha2: half the tooth angle on the base circle (rad).
    pub half_base_angle: f64,
    /// theta_f: angle between the tooth centre line and the end of the fillet on the root
    /// circle, for a rack-generated tooth (docs/stiffness.md §5).
    pub fillet_angle: f64,
}

impl GearGeometry {
    pub fn new(spec: GearSpec) -> Result<Self> {
        spec.validate()?;
        let z = spec.teeth as f64;
        let m = spec.module;
        let a0 = spec.pressure_angle;
        let x = spec.profile_shift;
        let pitch_radius = 0.5 * m * z;
        let base_radius = pitch_radius * a0.cos();
        let tip_radius = pitch_radius + (spec.addendum_coefficient + x) * m;
        let root_radius = pitch_radius - (spec.dedendum_coefficient - x) * m;
        let half_base_angle = PI / (2.0 * z) + 2.0 * x * a0.tan() / z + involute(a0);
        // The shift moves the rack's reference line but not the pitch circle, so the fillet
        // end stays at the same polar angle: theta_f does not depend on x.
        let rho = spec.tip_radius_coefficient;
        let fillet_angle = (PI / 2.0
            + 2.0 * (spec.dedendum_coefficient - rho) * a0.tan()
            + 2.0 * rho / a0.cos())
            / z;
        if !(root_radius > 0.0) {
            return Err(GearError::parameter(
                "dedendum_coefficient",
                spec.dedendum_coefficient,
                format!("a root radius > 0 (got {root_radius:.4e} m)"),
            ));
        }
        if spec.bore_radius >= root_radius {
            return Err(GearError::parameter(
                "bore_radius",
                spec.bore_radius,
                format!("0 < bore_radius < root radius {root_radius:.6e} m"),
            ));
        }
        let g = GearGeometry {
            spec,
            pitch_radius,
            base_radius,
            tip_radius,
            root_radius,
            half_base_angle,
            fillet_angle,
        };
        if g.half_thickness_at_radius(tip_radius) <= 0.0 {
            return Err(GearError::Geometry(format!(
                "the {}-tooth gear has pointed teeth (tip thickness <= 0): reduce addendum_coefficient",
                spec.teeth
            )));
        }
        Ok(g)
    }

    /// Angular pitch 2 pi / Z (rad).
    pub fn angular_pitch(&self) -> f64 {
        2.0 * PI / self.spec.teeth as f64
    }

    /// Radius where the involute flank begins: the base circle, or the root circle when it
    /// lies above the base circle.
    pub fn involute_start_radius(&self) -> f64 {
        self.base_radius.max(self.root_radius)
    }

    /// Half the chordal-angle tooth thickness times the radius, at radius r on the involute.
    pub fn half_thickness_at_radius(&self, r: f64) -> f64 {
        let ar = (self.base_radius / r).clamp(-1.0, 1.0).acos();
        r * (self.half_base_angle - involute(ar))
    }
}

/// Derived geometry of a meshing pair (pinion drives the wheel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairGeometry {
    pub pinion: GearGeometry,
    pub wheel: GearGeometry,
    pub working_pressure_angle: f64,
    pub centre_distance: f64,
    /// Length N1N2 of the line of action between the base-circle tangency points (m).
    pub line_of_action_length: f64,
    /// Start of active contact (the wheel tip), from N1 (m).
    pub contact_start: f64,
    /// End of active contact (the pinion tip), from N1 (m).
    pub contact_end: f64,
    pub base_pitch: f64,
    pub contact_ratio: f64,
}

impl PairGeometry {
    pub fn new(pinion: GearSpec, wheel: GearSpec) -> Result<Self> {
        let p = GearGeometry::new(pinion)?;
        let w = GearGeometry::new(wheel)?;
        if (pinion.module - wheel.module).abs() > 1e-12 * pinion.module {
            return Err(GearError::parameter(
                "wheel.module",
                wheel.module,
                format!("must equal pinion.module = {} (m): a spur pair shares one module", real(pinion.module)),
            ));
        }
        if (pinion.pressure_angle - wheel.pressure_angle).abs() > 1e-12 {
            return Err(GearError::parameter(
                "wheel.pressure_angle",
                wheel.pressure_angle,
                format!("must equal pinion.pressure_angle = {} (rad)", real(pinion.pressure_angle)),
            ));
        }
        let a0 = pinion.pressure_angle;
        let (z1, z2) = (pinion.teeth as f64, wheel.teeth as f64);
        let inv_w = involute(a0) + 2.0 * a0.tan() * (pinion.profile_shift + wheel.profile_shift) / (z1 + z2);
        let aw = if inv_w == involute(a0) { a0 } else { inverse_involute(inv_w) };
        let centre_distance = (p.base_radius + w.base_radius) / aw.cos();
        let loa = centre_distance * aw.sin();
        let wheel_tip_roll = (w.tip_radius.powi(2) - w.base_radius.powi(2)).sqrt();
        let pinion_tip_roll = (p.tip_radius.powi(2) - p.base_radius.powi(2)).sqrt();
        let contact_start = loa - wheel_tip_roll;
        let contact_end = pinion_tip_roll;
        let base_pitch = PI * pinion.module * a0.cos();
        let contact_ratio = (contact_end - contact_start) / base_pitch;
        let g = PairGeometry {
            pinion: p,
            wheel: w,
            working_pressure_angle: aw,
            centre_distance,
            line_of_action_length: loa,
            contact_start,
            contact_end,
            base_pitch,
            contact_ratio,
        };
        g.check_meshing()?;
        Ok(g)
    }

    fn check_meshing(&self) -> Result<()> {
        let (z1, z2) = (self.pinion.spec.teeth, self.wheel.spec.teeth);
        let p_form = roll_length(&self.pinion, self.pinion.involute_start_radius());
        let w_form = roll_length(&self.wheel, self.wheel.involute_start_radius());
        if self.contact_start < p_form {
            return Err(GearError::Geometry(format!(
                "{z1}/{z2} teeth: the wheel tip reaches below the pinion's involute \
                 (tip interference; contact starts {:.3e} m from N1, the involute {:.3e} m): use more pinion teeth",
                self.contact_start, p_form
            )));
        }
        if self.line_of_action_length - self.contact_end < w_form {
            return Err(GearError::Geometry(format!(
                "{z1}/{z2} teeth: the pinion tip reaches below the wheel's involute (tip interference): use more wheel teeth"
            )));
        }
        if !(self.contact_ratio >= 1.0) {
            return Err(GearError::parameter(
                "contact_ratio",
                self.contact_ratio,
                format!("contact_ratio >= 1 for a continuous mesh ({z1}/{z2} teeth)"),
            ));
        }
        Ok(())
    }

    /// Pinion rotation (rad) during which one tooth pair stays in contact.
    pub fn contact_angle(&self) -> f64 {
        (self.contact_end - self.contact_start) / self.pinion.base_radius
    }

    /// Contact position (from N1, m) of a pair that entered contact `theta` rad of pinion
    /// rotation ago.
    pub fn position_after(&self, theta: f64) -> f64 {
        self.contact_start + self.pinion.base_radius * theta
    }

    /// Load angles alpha1 (pinion, wheel) at contact position s: the angle between the
    /// line of action and the normal to each tooth's centre line (docs/geometry.md §5).
    pub fn load_angles(&self, s: f64) -> (f64, f64) {
        let a_p = s / self.pinion.base_radius - self.pinion.half_base_angle;
        let a_w = (self.line_of_action_length - s) / self.wheel.base_radius - self.wheel.half_base_angle;
        (a_p, a_w)
    }

    /// Position of the pitch point from N1 (m).
    pub fn pitch_point(&self) -> f64 {
        self.pinion.base_radius * self.working_pressure_angle.tan()
    }
}

/// Distance along the line of action from a gear's base-tangency point to the flank point at
/// radius r.
fn roll_length(g: &GearGeometry, r: f64) -> f64 {
    (r * r - g.base_radius * g.base_radius).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> PairGeometry {
        PairGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01)).unwrap()
    }

    #[test]
    fn paper_pair_matches_spec_numbers() {
        let g = paper();
        assert!((g.contact_ratio - 1.6326).abs() < 1e-4, "{}", g.contact_ratio);
        assert!((g.pinion.base_radius - 23.4923e-3).abs() < 1e-7);
        assert!((g.pinion.half_base_angle - 0.077736).abs() < 1e-6);
        assert!((g.wheel.half_base_angle - 0.067264).abs() < 1e-6);
        assert!((g.contact_start / g.pinion.base_radius - 0.1561836).abs() < 1e-6);
        // a hand value of 0.566493 is a slip: sqrt(27^2 - 23.49232^2) / 23.49232 = 0.5664963
        assert!((g.contact_end / g.pinion.base_radius - 0.5664963).abs() < 1e-6);
        assert!((g.centre_distance - 0.055).abs() < 1e-12);
        // pitch point load angle of the pinion: tan a0 - alpha2
        let (ap, aw) = g.load_angles(g.pitch_point());
        assert!((ap - 0.28623).abs() < 1e-5 && (aw - 0.29671).abs() < 1e-5, "{ap} {aw}");
    }

    #[test]
    fn inverse_involute_round_trips() {
        for a in [0.1, 0.3, 0.35, 0.6, 1.2] {
            assert!((inverse_involute(involute(a)) - a).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let mut s = GearSpec::standard(25, 2e-3, 0.02, 0.01);
        s.poisson_ratio = 0.5;
        assert!(matches!(GearGeometry::new(s), Err(GearError::Parameter { name: "poisson_ratio", .. })));
        let s = GearSpec::standard(25, 2e-3, 0.02, 0.03);
        assert!(matches!(GearGeometry::new(s), Err(GearError::Parameter { name: "bore_radius", .. })));
        let s = GearSpec::standard(25, f64::NAN, 0.02, 0.01);
        assert!(GearGeometry::new(s).is_err());
    }

    #[test]
    fn tooth_counts_are_checked_before_the_cast() {
        assert_eq!(check_teeth(25), Ok(25));
        for bad in [5, 0, -25, i64::from(u32::MAX) + 1] {
            let e = check_teeth(bad).unwrap_err();
            assert_eq!(e.to_string(), format!("teeth = {bad} is out of range: an integer >= 6"));
        }
    }

    #[test]
    fn unit_slips_are_named_with_the_fix() {
        assert!(GearSpec::standard(25, 2e-3, 0.02, 0.01).implausible().is_empty());
        // Gear(20, module=3, face_width=25, bore_radius=15): everything in mm
        let w = GearSpec::standard(20, 3.0, 25.0, 15.0).implausible();
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(w[0].starts_with("module = 3.0 m is above 0.1 m") && w[0].ends_with("pass 0.003"), "{}", w[0]);
        assert!(w[1].starts_with("face_width = 25.0 m") && w[1].ends_with("pass 0.025"), "{}", w[1]);
        assert!(w[2].starts_with("bore_radius = 15.0 m") && w[2].ends_with("pass 0.015"), "{}", w[2]);
        let w = GearSpec::standard(25, 5e-5, 1e-3, 1e-4).implausible();
        assert!(w[0].starts_with("module = 5e-05 m is below 0.0001 m"), "{w:?}");
        let w = GearSpec::standard(25, 2e-3, 0.2, 0.01).implausible();
        assert!(w[0].starts_with("face_width = 0.2 m is 100 modules wide"), "{w:?}");
        let mut s = GearSpec::standard(25, 2e-3, 0.02, 0.01);
        s.youngs_modulus = 2.1e5;
        assert!(s.implausible()[0].ends_with("it looks like N/mm^2 (MPa): pass 2.1e+11"), "{:?}", s.implausible());
        s.youngs_modulus = 210.0;
        assert!(s.implausible()[0].ends_with("it looks like GPa: pass 2.1e+11"), "{:?}", s.implausible());
        s.youngs_modulus = 3e12;
        assert!(s.implausible()[0].contains("stiffer than diamond"));
        s.youngs_modulus = 2.5e9; // a polymer gear is plausible
        assert!(s.implausible().is_empty());
    }

    #[test]
    fn a_pair_shares_one_module_and_pressure_angle() {
        let p = GearSpec::standard(25, 2e-3, 0.02, 0.01);
        let e = PairGeometry::new(p, GearSpec::standard(30, 3e-3, 0.02, 0.01)).unwrap_err();
        assert_eq!(e.to_string(), "wheel.module = 0.003 is out of range: must equal pinion.module = 0.002 (m): a spur pair shares one module");
    }
}
