//! ISO 1328-1:2013 flank tolerances of a cylindrical gear for a tolerance class 1..=11
//! (docs/manufacturing_errors.md §2). The standard's formulas are in mm and µm; the API is SI:
//! lengths in m in, tolerances in m out.

use crate::error::{GearError, Result};
use std::f64::consts::{FRAC_PI_4, SQRT_2};

/// The flank tolerance classes of ISO 1328-1:2013 (clause 5.2.1).
pub const GRADES: std::ops::RangeInclusive<i64> = 1..=11;

/// A computed value this close (in units of the rounding step) below a half is taken as the
/// half: the formulas hit halves exactly for decimal inputs (4.85 µm on the paper pinion) and
/// the double lands a few 1e-15 step on either side (docs/manufacturing_errors.md §2.3).
const TIE: f64 = 1e-9;

/// Slack on the computed reference diameter's scope bounds: m z / cos(beta) carries round-off,
/// and a diameter of exactly 5 mm given as 1e-3 m x 5 teeth must not be refused for its last bit.
const DIAMETER_SLACK: f64 = 1e-12;

/// The tolerances of one gear and class, SI units (m). Field names follow the standard's
/// symbols: f_pT single pitch, F_pT total cumulative pitch, f_HαT profile slope, f_fαT profile
/// form, F_αT total profile, F_rT runout, f_HβT helix slope, f_fβT helix form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iso1328 {
    pub grade: u8,
    /// Reference diameter d = m_n z / cos(beta) (m), the size the formulas take.
    pub reference_diameter: f64,
    pub single_pitch: f64,
    pub total_pitch: f64,
    pub profile_slope: f64,
    pub profile_form: f64,
    pub total_profile: f64,
    pub runout: f64,
    pub helix_slope: f64,
    pub helix_form: f64,
    /// Whether the values are rounded per clause 5.2.3 (else the formulas' exact values).
    pub rounded: bool,
}

/// The class as the standard's index, or the error naming it.
pub fn check_grade(grade: i64) -> Result<u8> {
    if GRADES.contains(&grade) {
        Ok(grade as u8)
    } else {
        Err(GearError::count("grade", grade, "an integer 1 <= grade <= 11 (the ISO 1328-1:2013 tolerance classes)"))
    }
}

/// The step factor 2^((A - 5)/2) between classes (clause 5.2.2), exact: a power of two for odd
/// A, one rounding of sqrt(2) times a power of two for even A. `SQRT_2.powi(A - 5)` would not
/// be exact (sqrt(2)^-4 = 0.24999999999999994).
pub fn step_factor(grade: u8) -> f64 {
    let k = grade as i32 - 5;
    if k % 2 == 0 { libm::ldexp(1.0, k / 2) } else { libm::ldexp(SQRT_2, (k - 1) / 2) }
}

/// Rounds a tolerance in µm per clause 5.2.3 and returns it in m: above 10 µm to the integer,
/// from 5 to 10 µm to 0.5 µm, below 5 µm to 0.1 µm, halves up. The step is chosen on the
/// unrounded value; at 5 and 10 µm both neighbouring rules give the same result. The last
/// division goes straight from the count of steps to m, so 4.9 µm comes out as the double
/// nearest 4.9e-6.
pub fn round_tolerance(um: f64) -> f64 {
    let (steps_per_um, steps_per_m) = if um > 10.0 {
        (1.0, 1e6)
    } else if um >= 5.0 {
        (2.0, 2e6)
    } else {
        (10.0, 1e7)
    };
    // half up on the decimal value, not round-half-even on the double (docs §2.3)
    let steps = (um * steps_per_um + 0.5 + TIE).floor();
    steps / steps_per_m
}

/// The ISO 1328-1:2013 tolerances of a gear of `teeth` teeth, normal module `module` (m),
/// face width `face_width` (m) and helix angle `helix_angle` (rad, 0 for spur) in class
/// `grade`; rounded per clause 5.2.3 unless `rounded` is false. Refuses inputs outside the
/// scope of clause 1 (the standard does not extrapolate, clause 5.2.1).
pub fn tolerances(teeth: i64, module: f64, face_width: f64, helix_angle: f64, grade: i64, rounded: bool) -> Result<Iso1328> {
    let grade = check_grade(grade)?;
    if !(5..=1000).contains(&teeth) {
        return Err(GearError::count("teeth", teeth, "5 <= teeth <= 1000 (the ISO 1328-1:2013 scope)"));
    }
    // bounds compared in SI: a bound typed in m (0.5e-3) is the same double as the literal
    if !(0.5e-3..=70e-3).contains(&module) {
        return Err(GearError::parameter("module", module, "0.0005 <= module <= 0.07 m (the ISO 1328-1:2013 scope: 0.5 to 70 mm)"));
    }
    if !(4e-3..=1.2).contains(&face_width) {
        return Err(GearError::parameter(
            "face_width",
            face_width,
            "0.004 <= face_width <= 1.2 m (the ISO 1328-1:2013 scope: 4 to 1200 mm)",
        ));
    }
    if !(helix_angle.abs() <= FRAC_PI_4) {
        return Err(GearError::parameter(
            "helix_angle",
            helix_angle,
            "|helix_angle| <= pi/4 rad (45 deg, the ISO 1328-1:2013 scope)",
        ));
    }
    let d = module * teeth as f64 / helix_angle.cos();
    if !(d >= 5e-3 * (1.0 - DIAMETER_SLACK) && d <= 15.0 * (1.0 + DIAMETER_SLACK)) {
        return Err(GearError::parameter(
            "reference_diameter",
            d,
            "0.005 <= module teeth / cos(helix_angle) <= 15 m (the ISO 1328-1:2013 scope: 5 to 15000 mm)",
        ));
    }
    // The formulas (5)-(9) and the helix pair in their native units: d, m_n, b in mm, µm out,
    // each the class-5 value times the step factor (docs/manufacturing_errors.md §2.1).
    let (d_mm, m_mm, b_mm) = (d * 1e3, module * 1e3, face_width * 1e3);
    let s = step_factor(grade);
    let f_pt5 = 0.001 * d_mm + 0.4 * m_mm + 5.0;
    let big_f_pt5 = 0.002 * d_mm + 0.55 * d_mm.sqrt() + 0.7 * m_mm + 12.0;
    let f_ha5 = 0.4 * m_mm + 0.001 * d_mm + 4.0;
    let f_fa5 = 0.55 * m_mm + 5.0;
    // F_alphaT from the unrounded parts, as the standard defines it
    let big_f_a5 = (f_ha5 * f_ha5 + f_fa5 * f_fa5).sqrt();
    // F_rT = 0.9 F_pT [uncertain clause, docs §2.2]
    let f_r5 = 0.9 * big_f_pt5;
    let f_hb5 = 0.05 * d_mm.sqrt() + 0.35 * b_mm.sqrt() + 4.0;
    let f_fb5 = 0.07 * d_mm.sqrt() + 0.45 * b_mm.sqrt() + 4.0;
    let out = |class5_um: f64| {
        let um = class5_um * s;
        if rounded { round_tolerance(um) } else { um / 1e6 }
    };
    Ok(Iso1328 {
        grade,
        reference_diameter: d,
        single_pitch: out(f_pt5),
        total_pitch: out(big_f_pt5),
        profile_slope: out(f_ha5),
        profile_form: out(f_fa5),
        total_profile: out(big_f_a5),
        runout: out(f_r5),
        helix_slope: out(f_hb5),
        helix_form: out(f_fb5),
        rounded,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn um(v: f64) -> f64 {
        v * 1e6
    }

    #[test]
    fn the_step_factor_is_exact() {
        assert_eq!(step_factor(1), 0.25);
        assert_eq!(step_factor(5), 1.0);
        assert_eq!(step_factor(9), 4.0);
        assert_eq!(step_factor(11), 8.0);
        assert_eq!(step_factor(6), SQRT_2);
        assert_eq!(step_factor(4), SQRT_2 / 2.0);
        assert_eq!(step_factor(2), SQRT_2 / 4.0);
        assert_eq!(step_factor(10), SQRT_2 * 4.0);
        assert_ne!(SQRT_2.powi(-4), 0.25); // why powi is not used
    }

    #[test]
    fn rounding_is_half_up_on_the_decimal_value() {
        // 4.85 is stored as 4.8499999999999996...; half-even rounding of x*10 gives 4.8
        assert_eq!(round_tolerance(0.8 + 0.05 + 4.0), 4.9e-6);
        assert_eq!(round_tolerance(4.84), 4.8e-6);
        assert_eq!(round_tolerance(5.85), 6e-6);
        assert_eq!(round_tolerance(5.74), 5.5e-6);
        assert_eq!(round_tolerance(5.75), 6e-6);
        assert_eq!(round_tolerance(10.4), 10e-6);
        assert_eq!(round_tolerance(10.5), 11e-6);
        assert_eq!(round_tolerance(4.97), 5e-6);
        assert_eq!(round_tolerance(9.9), 10e-6);
    }

    #[test]
    fn paper_pinion_class_5_and_the_published_vector() {
        let t = tolerances(25, 2e-3, 20e-3, 0.0, 5, false).unwrap();
        assert!((um(t.single_pitch) - 5.85).abs() < 1e-12);
        assert!((um(t.total_pitch) - 17.389).abs() < 5e-4);
        assert!((um(t.total_profile) - 7.793).abs() < 5e-4);
        let r = tolerances(25, 2e-3, 20e-3, 0.0, 5, true).unwrap();
        assert_eq!(
            [r.single_pitch, r.total_pitch, r.profile_slope, r.profile_form, r.total_profile, r.runout],
            [6e-6, 17e-6, 4.9e-6, 6e-6, 8e-6, 16e-6]
        );
        // m_n = 3 mm, z = 40, b = 30 mm, class 6: f_pT 8.94 -> 9.0, F_pT 28.80 -> 29, F_alphaT 12
        let v = tolerances(40, 3e-3, 30e-3, 0.0, 6, true).unwrap();
        assert_eq!([v.single_pitch, v.total_pitch, v.total_profile], [9e-6, 29e-6, 12e-6]);
    }

    #[test]
    fn outside_the_scope_names_the_parameter() {
        let name = |r: Result<Iso1328>| match r {
            Err(GearError::Parameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(name(tolerances(25, 2e-3, 20e-3, 0.0, 0, true)), "grade");
        assert_eq!(name(tolerances(25, 2e-3, 20e-3, 0.0, 12, true)), "grade");
        assert_eq!(name(tolerances(4, 2e-3, 20e-3, 0.0, 6, true)), "teeth");
        assert_eq!(name(tolerances(25, 0.4e-3, 20e-3, 0.0, 6, true)), "module");
        assert_eq!(name(tolerances(25, f64::NAN, 20e-3, 0.0, 6, true)), "module");
        assert_eq!(name(tolerances(25, 2e-3, 3e-3, 0.0, 6, true)), "face_width");
        assert_eq!(name(tolerances(25, 2e-3, 20e-3, 0.8, 6, true)), "helix_angle");
        assert_eq!(name(tolerances(5, 0.5e-3, 20e-3, 0.0, 6, true)), "reference_diameter");
        // the bounds themselves are in scope
        assert!(tolerances(5, 1e-3, 4e-3, 0.0, 1, true).is_ok());
        assert!(tolerances(1000, 15e-3, 1.2, 0.0, 11, true).is_ok());
        assert_eq!(
            tolerances(25, 2e-3, 20e-3, 0.0, 12, true).unwrap_err().to_string(),
            "grade = 12 is out of range: an integer 1 <= grade <= 11 (the ISO 1328-1:2013 tolerance classes)"
        );
    }
}
