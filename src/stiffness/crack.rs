//! Straight tooth-root crack: stage 1 (depth q1 up to q1max) and stage 2 (q2 beyond the
//! tooth centre line), as a limit line that bounds the load-carrying ligament of each
//! section (Tian 2004; Wu, Zuo & Parey 2008; docs/crack.md).
//!
//! # Stage-2 rule (docs/crack.md §4)
//!
//! In stage 1 the limit line runs parallel to the centre line at the crack-tip offset
//! h_q = h_c - q1 sin v; material between it and the cracked flank carries no load. Carried
//! into stage 2 literally (h_q = -q2 sin v for every section) the ligament h_x + h_q vanishes
//! near the tooth tip already at q2 = 1.02 mm for the paper's pinion at 45 deg, so the paper's
//! Fig. 4 range (q2 up to 1.6 mm) would be unreachable. gearsim therefore pivots the stage-2
//! limit line about the point where the centre line meets the tip circle (y = r_a):
//!
//! ```text
//! x_lim(y) = h_q (r_a - y) / (r_a - y_c),   h_q = -q2 sin v,
//! ```
//!
//! with y_c the height of the crack-start (clamp) section. Reasons: at q2 = 0 it is the
//! stage-1 line at q1max (x_lim = 0 everywhere), so the stiffness is continuous there; it
//! moves towards the compression flank at every height as q2 grows, so the stiffness falls
//! monotonically; the ligament stays positive at every section (the involute tooth is convex,
//! so its half thickness lies above the chord from the root to the tip) until q2 reaches
//! q1max, when the crack has crossed the whole root, which is the paper's "q2 symmetric to
//! q1"; and the load-carrying region narrows towards the root as in the sloped limit lines
//! that Mohammed, Rantatalo & Aidanpaa (EFA 34, 2013) found closer to FE for large cracks.
//! It is a gearsim modelling choice, not the paper's printed formula, which is garbled.

use crate::error::{GearError, Result};
use crate::options::options;

options! {
    /// Which gear carries the cracked tooth.
    pub enum CrackedGear as "gear" {
        Pinion = "pinion",
        Wheel = "wheel",
    }
}

options! {
    /// Where a crack's depth is measured from.
    pub enum MeasuredFrom as "measured_from" {
        /// From the root: the depth is q1 + q2.
        Root = "root",
        /// From the tooth centre line: the depth is q2, with q1 at its maximum.
        CentreLine = "centre_line",
    }
}

impl MeasuredFrom {
    /// The crack size of a crack `depth` (m) long measured from here.
    pub fn size(self, depth: f64) -> CrackSize {
        match self {
            MeasuredFrom::Root => CrackSize::Depth(depth),
            MeasuredFrom::CentreLine => CrackSize::Stage2(depth),
        }
    }
}

/// The index of the cracked tooth as the kernel stores it: 0 <= tooth, and below the tooth
/// count of the cracked gear when it is known.
pub fn check_tooth(tooth: i64, gear: CrackedGear, teeth: Option<u32>) -> Result<u32> {
    let limit = match teeth {
        Some(z) => format!("0 <= tooth < {z} (the {gear}'s teeth)"),
        None => format!("an integer >= 0 (below the {gear}'s tooth count)"),
    };
    match u32::try_from(tooth) {
        Ok(t) if teeth.is_none_or(|z| t < z) => Ok(t),
        _ => Err(GearError::count("tooth", tooth, limit)),
    }
}

/// How the crack size is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CrackSize {
    /// Total length along the crack path from the root (m): q1 + q2.
    Depth(f64),
    /// q1 at its maximum, plus this q2 (m): the paper's Fig. 4 parameter.
    Stage2(f64),
}

/// A crack as the user specifies it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrackSpec {
    pub gear: CrackedGear,
    pub tooth: u32,
    /// Angle v between the crack and the tooth centre line (the paper's beta), rad.
    pub angle: f64,
    pub size: CrackSize,
}

/// The crack resolved against one tooth's clamp section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrackGeometry {
    pub q1: f64,
    pub q2: f64,
    pub q1_max: f64,
    /// Half thickness of the crack-start section (m).
    pub h_c: f64,
    /// Signed offset of the crack tip from the centre line (m): positive on the cracked side.
    pub h_q: f64,
    /// Centre-line height of the crack-start section from the gear centre (m).
    pub y_c: f64,
    /// Pivot height of the stage-2 limit line: the tip radius (m).
    pub y_a: f64,
}

impl CrackSpec {
    pub fn validate(&self) -> Result<()> {
        let v = self.angle;
        if !(v.is_finite() && v > 0.0 && v < std::f64::consts::FRAC_PI_2) {
            return Err(GearError::parameter("crack angle", v, "0 < angle < pi/2 rad (90 deg)"));
        }
        let (name, size) = match self.size {
            CrackSize::Depth(d) => ("crack depth", d),
            CrackSize::Stage2(q) => ("q2", q),
        };
        if !(size.is_finite() && size >= 0.0) {
            return Err(GearError::parameter(name, size, "a finite length >= 0 (m)"));
        }
        Ok(())
    }

    /// Resolves q1, q2 and the limit line for a tooth whose crack starts at the section of
    /// half thickness `h_c` and height `y_c`, on a gear of tip radius `r_a`.
    pub fn resolve(&self, h_c: f64, y_c: f64, r_a: f64) -> Result<CrackGeometry> {
        self.validate()?;
        let sv = self.angle.sin();
        let q1_max = h_c / sv;
        let (q1, q2) = match self.size {
            CrackSize::Depth(d) => (d.min(q1_max), (d - q1_max).max(0.0)),
            CrackSize::Stage2(q) => (q1_max, q),
        };
        if q2 >= q1_max {
            let (name, value, limit) = match self.size {
                CrackSize::Depth(d) => ("crack depth", d, 2.0 * q1_max),
                CrackSize::Stage2(q) => ("q2", q, q1_max),
            };
            return Err(GearError::parameter(
                name,
                value,
                format!("< {limit:.6e} m (the crack would run through the tooth: q1max = {q1_max:.6e} m at this angle)"),
            ));
        }
        let h_q = if q2 > 0.0 { -q2 * sv } else { h_c - q1 * sv };
        Ok(CrackGeometry { q1, q2, q1_max, h_c, h_q, y_c, y_a: r_a })
    }
}

impl CrackGeometry {
    /// Offset of the limit line from the centre line at height y (m, positive towards the
    /// cracked flank). Material beyond it carries no load.
    pub fn limit_line(&self, y: f64) -> f64 {
        if self.q2 > 0.0 {
            self.h_q * (self.y_a - y) / (self.y_a - self.y_c)
        } else {
            self.h_q
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn tooth_index_is_checked_against_the_cracked_gear() {
        assert_eq!(check_tooth(3, CrackedGear::Pinion, None), Ok(3));
        assert_eq!(check_tooth(24, CrackedGear::Pinion, Some(25)), Ok(24));
        let e = check_tooth(25, CrackedGear::Pinion, Some(25)).unwrap_err();
        assert_eq!(e.to_string(), "tooth = 25 is out of range: 0 <= tooth < 25 (the pinion's teeth)");
        let e = check_tooth(-1, CrackedGear::Wheel, None).unwrap_err();
        assert!(e.to_string().starts_with("tooth = -1 is out of range: an integer >= 0"), "{e}");
        assert_eq!(MeasuredFrom::CentreLine.size(1e-3), CrackSize::Stage2(1e-3));
        assert_eq!("centre".parse::<MeasuredFrom>().unwrap_err().to_string(), "measured_from = 'centre' is not one of 'root', 'centre_line'");
    }

    use super::*;

    fn spec(size: CrackSize) -> CrackSpec {
        CrackSpec { gear: CrackedGear::Pinion, tooth: 0, angle: 45f64.to_radians(), size }
    }

    #[test]
    fn depth_splits_into_stages() {
        let h_c = 1.8244e-3;
        let g = spec(CrackSize::Depth(1e-3)).resolve(h_c, 0.0225, 0.027).unwrap();
        assert!((g.q1 - 1e-3).abs() < 1e-15 && g.q2 == 0.0);
        assert!((g.q1_max - 2.580e-3).abs() < 1e-6);
        let g = spec(CrackSize::Depth(3e-3)).resolve(h_c, 0.0225, 0.027).unwrap();
        assert!((g.q2 - (3e-3 - g.q1_max)).abs() < 1e-15);
        let s2 = spec(CrackSize::Stage2(g.q2)).resolve(h_c, 0.0225, 0.027).unwrap();
        assert!((s2.h_q - g.h_q).abs() < 1e-15);
    }

    #[test]
    fn stage2_line_is_continuous_and_pivots_at_the_tip() {
        let s2 = spec(CrackSize::Stage2(1e-9)).resolve(1.8e-3, 0.0225, 0.027).unwrap();
        assert!(s2.limit_line(0.0225).abs() < 1e-9);
        let s2 = spec(CrackSize::Stage2(1e-3)).resolve(1.8e-3, 0.0225, 0.027).unwrap();
        assert!(s2.limit_line(0.027).abs() < 1e-18);
        assert!((s2.limit_line(0.0225) + 1e-3 * 45f64.to_radians().sin()).abs() < 1e-15);
    }

    #[test]
    fn through_crack_is_rejected() {
        assert!(spec(CrackSize::Stage2(3e-3)).resolve(1.8244e-3, 0.0225, 0.027).is_err());
        assert!(spec(CrackSize::Depth(-1e-3)).resolve(1.8244e-3, 0.0225, 0.027).is_err());
        let mut s = spec(CrackSize::Depth(1e-3));
        s.angle = std::f64::consts::FRAC_PI_2;
        assert!(s.validate().is_err());
    }
}
