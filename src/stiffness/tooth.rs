//! The tooth as a variable-section cantilever: bending, shear and axial compliance by the
//! potential-energy method (Yang & Lin 1987; Tian 2004; docs/stiffness.md §3-4, docs/crack.md).
//!
//! Every section at centre-line height y has a load-carrying width t (2 h_x when healthy,
//! h_x + x_lim under a crack limit line), I = t^3 L / 12 and A = t L. With the load angle
//! alpha1 (c = cos alpha1, s = sin alpha1) the bending moment per unit force is
//! r_b - y c, so each compliance splits into alpha1-free section moments
//!
//! ```text
//! E L / kb = B0 + 2 c B1 + c^2 B2,   E L / ks = 2.4 (1 + nu) c^2 A,   E L / ka = s^2 A,
//! B_k = int (-y/r_b)^k 12 / (t/r_b)^3 d(y/r_b),   A = int (r_b / t) d(y/r_b),
//! ```
//!
//! integrated from the load point down to the clamp section. The moments depend on alpha1
//! only through the lower limit, so a whole contact path is integrated cumulatively, panel
//! by panel, instead of from scratch at every position.

use super::crack::CrackGeometry;
use super::geometry::GearGeometry;
use super::quadrature::GaussLegendre;
use crate::error::{GearError, Result};
use crate::options::options;

options! {
    /// Where the cantilever is clamped (docs/stiffness.md §4).
    pub enum RootModel as "root_model" {
        /// Involute cantilever on the base circle plus a constant-thickness block down to the
        /// root circle when the root lies below the base circle (Z < 42 at 20 deg); clamped at
        /// the root circle otherwise (Wan et al. 2014; Chen & Shao).
        Block = "block",
        /// Tian's original: clamped at the base circle, whatever the root radius.
        Tian = "tian",
    }
}

/// The alpha1-free section moments (dimensionless, see the module doc).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionMoments {
    pub b0: f64,
    pub b1: f64,
    pub b2: f64,
    pub a: f64,
}

impl std::ops::AddAssign for SectionMoments {
    fn add_assign(&mut self, o: Self) {
        self.b0 += o.b0;
        self.b1 += o.b1;
        self.b2 += o.b2;
        self.a += o.a;
    }
}

/// Bending, shear and axial compliance of one tooth (m/N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToothCompliance {
    pub bending: f64,
    pub shear: f64,
    pub axial: f64,
}

/// Longest Gauss-Legendre panel (rad of the involute parameter). The integrands vary on the
/// scale of alpha2 (about 0.07 rad); 8 nodes on 0.02 rad panels are exact to ~1e-13.
const MAX_PANEL: f64 = 0.02;

/// One tooth (healthy or cracked) of one gear, ready to be evaluated at any load angle.
#[derive(Debug, Clone)]
pub struct ToothModel {
    alpha2: f64,
    /// Upper end of the involute integral: alpha2, or alpha5 when clamped at the root circle.
    alpha_top: f64,
    /// Block from y0 to y1 (both / r_b) with half thickness h_b / r_b, when modelled.
    block: Option<(f64, f64, f64)>,
    crack: Option<CrackGeometry>,
    /// Involute parameter where the stage-1 limit line meets the flank (a kink), if any.
    kink: Option<f64>,
    rb: f64,
    /// E L (N).
    el: f64,
    nu: f64,
    block_moments: SectionMoments,
}

impl ToothModel {
    /// Builds the tooth of `gear` for face width `width`. `crack` is resolved against the
    /// clamp section of this root model by the caller through [`ToothModel::clamp_section`].
    pub fn new(gear: &GearGeometry, width: f64, root: RootModel, crack: Option<CrackGeometry>) -> Result<Self> {
        let rb = gear.base_radius;
        let alpha2 = gear.half_base_angle;
        let (alpha_top, block) = Self::clamp(gear, root);
        let mut tooth = ToothModel {
            alpha2,
            alpha_top,
            block,
            crack,
            kink: None,
            rb,
            el: gear.spec.youngs_modulus * width,
            nu: gear.spec.poisson_ratio,
            block_moments: SectionMoments::default(),
        };
        if let Some(c) = crack {
            if c.q2 == 0.0 {
                tooth.kink = tooth.stage1_kink(c.h_q / rb);
            }
        }
        tooth.block_moments = tooth.integrate_block()?;
        Ok(tooth)
    }

    fn clamp(gear: &GearGeometry, root: RootModel) -> (f64, Option<(f64, f64, f64)>) {
        let rb = gear.base_radius;
        let rf = gear.root_radius;
        let alpha2 = gear.half_base_angle;
        match root {
            RootModel::Tian => (alpha2, None),
            RootModel::Block if rf < rb => {
                let alpha3 = (rb * alpha2.sin() / rf).asin();
                let y0 = rf * alpha3.cos() / rb;
                let y1 = alpha2.cos();
                (alpha2, Some((y0, y1, alpha2.sin())))
            }
            // r(alpha)^2 = r_b^2 [1 + (alpha2 - alpha)^2], so the involute meets the root
            // circle at alpha5 = alpha2 - sqrt((r_f/r_b)^2 - 1).
            RootModel::Block => (alpha2 - ((rf / rb).powi(2) - 1.0).sqrt(), None),
        }
    }

    /// The crack-start section of this root model: (half thickness, centre-line height), m.
    pub fn clamp_section(gear: &GearGeometry, root: RootModel) -> (f64, f64) {
        let rb = gear.base_radius;
        let (alpha_top, block) = Self::clamp(gear, root);
        match block {
            Some((y0, _, hb)) => (hb * rb, y0 * rb),
            None => (rb * half_thickness(gear.half_base_angle, alpha_top), rb * height(gear.half_base_angle, alpha_top)),
        }
    }

    /// Lowest load-point parameter allowed: the load must sit above the clamp.
    pub fn alpha_top(&self) -> f64 {
        self.alpha_top
    }

    /// Solves h_x(alpha) = h_q on alpha <= 0, where h_x rises monotonically towards the root
    /// (d h_x/d alpha = -r_b (alpha2 - alpha) sin alpha).
    fn stage1_kink(&self, hq: f64) -> Option<f64> {
        let e = |a: f64| half_thickness(self.alpha2, a);
        let mut lo = -1.5f64;
        let mut hi = self.alpha_top.min(0.0);
        if !(e(lo) < hq && e(hi) > hq) {
            return None;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if e(mid) < hq {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-15 {
                break;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// Load-carrying width / r_b of a section with half thickness e (/ r_b) at height y (/ r_b).
    #[inline]
    fn ligament(&self, e: f64, y: f64) -> f64 {
        match &self.crack {
            None => 2.0 * e,
            Some(c) => e + e.min(c.limit_line(y * self.rb) / self.rb),
        }
    }

    fn integrate_block(&self) -> Result<SectionMoments> {
        let Some((y0, y1, hb)) = self.block else {
            return Ok(SectionMoments::default());
        };
        let mut m = SectionMoments::default();
        let mut min_t = f64::INFINITY;
        GaussLegendre::order8().for_each_node(y0, y1, 4, |y, wq| {
            let t = self.ligament(hb, y);
            min_t = min_t.min(t);
            let fi = 12.0 / (t * t * t);
            m.b0 += wq * fi;
            m.b1 -= wq * y * fi;
            m.b2 += wq * y * y * fi;
            m.a += wq / t;
        });
        check_ligament(min_t)?;
        Ok(m)
    }

    /// Involute-part moments over [lo, hi] (parameter alpha), one kink-free segment.
    fn integrate_involute(&self, lo: f64, hi: f64, min_t: &mut f64) -> SectionMoments {
        let panels = ((hi - lo) / MAX_PANEL).ceil().max(1.0) as usize;
        let mut m = SectionMoments::default();
        GaussLegendre::order8().for_each_node(lo, hi, panels, |a, w| {
            let (sa, ca) = a.sin_cos();
            let d = self.alpha2 - a;
            let e = sa + d * ca;
            let y = ca - d * sa;
            let t = self.ligament(e, y);
            *min_t = min_t.min(t);
            let fi = 12.0 / (t * t * t);
            let wq = w * d * ca; // |dy| / r_b = (alpha2 - alpha) cos(alpha) d(alpha)
            m.b0 += wq * fi;
            m.b1 -= wq * y * fi;
            m.b2 += wq * y * y * fi;
            m.a += wq / t;
        });
        m
    }

    /// Section moments for each load-point parameter in `lower` (= -alpha1), integrated
    /// cumulatively from the clamp towards the tip so that a whole path costs one pass.
    pub fn moments(&self, lower: &[f64]) -> Result<Vec<SectionMoments>> {
        let mut order: Vec<usize> = (0..lower.len()).collect();
        order.sort_by(|&i, &j| lower[j].total_cmp(&lower[i]));
        let mut out = vec![SectionMoments::default(); lower.len()];
        let mut acc = self.block_moments;
        let mut upper = self.alpha_top;
        let mut min_t = f64::INFINITY;
        for &i in &order {
            let lo = lower[i];
            if !(lo.is_finite() && lo < self.alpha_top) {
                return Err(GearError::Geometry(format!(
                    "load point (alpha = {lo:.6}) below the clamp section (alpha = {:.6}): the contact leaves the modelled flank",
                    self.alpha_top
                )));
            }
            if lo < upper {
                match self.kink {
                    Some(k) if lo < k && k < upper => {
                        acc += self.integrate_involute(k, upper, &mut min_t);
                        acc += self.integrate_involute(lo, k, &mut min_t);
                    }
                    _ => acc += self.integrate_involute(lo, upper, &mut min_t),
                }
                upper = lo;
            }
            out[i] = acc;
        }
        check_ligament(min_t)?;
        Ok(out)
    }

    /// Bending, shear and axial compliance at load angle alpha1 from its section moments.
    pub fn compliance(&self, m: &SectionMoments, alpha1: f64) -> ToothCompliance {
        let (s, c) = alpha1.sin_cos();
        ToothCompliance {
            bending: (m.b0 + 2.0 * c * m.b1 + c * c * m.b2) / self.el,
            shear: 2.4 * (1.0 + self.nu) * c * c * m.a / self.el,
            axial: s * s * m.a / self.el,
        }
    }
}

fn check_ligament(min_t: f64) -> Result<()> {
    if min_t > 0.0 {
        Ok(())
    } else {
        Err(GearError::Geometry(
            "the crack leaves no load-carrying ligament in some tooth section: reduce the crack depth".into(),
        ))
    }
}

/// h_x / r_b on the involute at parameter alpha.
#[inline]
pub fn half_thickness(alpha2: f64, a: f64) -> f64 {
    a.sin() + (alpha2 - a) * a.cos()
}

/// y / r_b on the involute at parameter alpha.
#[inline]
pub fn height(alpha2: f64, a: f64) -> f64 {
    a.cos() - (alpha2 - a) * a.sin()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::geometry::GearSpec;

    fn pinion() -> GearGeometry {
        GearGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01)).unwrap()
    }

    #[test]
    fn block_matches_the_closed_form() {
        let g = pinion();
        let t = ToothModel::new(&g, 0.02, RootModel::Block, None).unwrap();
        let tian = ToothModel::new(&g, 0.02, RootModel::Tian, None).unwrap();
        let a1: f64 = 0.28623;
        let m = t.moments(&[-a1]).unwrap()[0];
        let mt = tian.moments(&[-a1]).unwrap()[0];
        let (bl, tn) = (t.compliance(&m, a1), tian.compliance(&mt, a1));
        // docs/stiffness.md §4: closed forms for the block alone
        let (a2, rb, rf) = (g.half_base_angle, g.base_radius, g.root_radius);
        let a3 = (rb * a2.sin() / rf).asin();
        let el = 2e11 * 0.02;
        let c = a1.cos();
        let kb = ((1.0 - rf / rb * c * a3.cos()).powi(3) - (1.0 - c * a2.cos()).powi(3)) / (2.0 * el * c * a2.sin().powi(3));
        let ks = 1.2 * 1.3 * c * c * (a2.cos() - rf / rb * a3.cos()) / (el * a2.sin());
        let ka = a1.sin().powi(2) * (a2.cos() - rf / rb * a3.cos()) / (2.0 * el * a2.sin());
        assert!(((bl.bending - tn.bending) / kb - 1.0).abs() < 1e-12);
        assert!(((bl.shear - tn.shear) / ks - 1.0).abs() < 1e-12);
        assert!(((bl.axial - tn.axial) / ka - 1.0).abs() < 1e-12);
    }

    #[test]
    fn pitch_point_components_match_the_spec_table() {
        let g = pinion();
        let t = ToothModel::new(&g, 0.02, RootModel::Block, None).unwrap();
        let a1 = 20f64.to_radians().tan() - g.half_base_angle;
        let c = t.compliance(&t.moments(&[-a1]).unwrap()[0], a1);
        // docs/stiffness.md §8, pinion: kb 5.899e9, ks 1.950e9, ka 7.02e10 N/m
        assert!((1.0 / c.bending / 5.899e9 - 1.0).abs() < 1e-3, "{}", 1.0 / c.bending);
        assert!((1.0 / c.shear / 1.950e9 - 1.0).abs() < 1e-3, "{}", 1.0 / c.shear);
        assert!((1.0 / c.axial / 7.02e10 - 1.0).abs() < 2e-3, "{}", 1.0 / c.axial);
    }

    #[test]
    fn cumulative_equals_direct_integration() {
        let g = pinion();
        let t = ToothModel::new(&g, 0.02, RootModel::Block, None).unwrap();
        let lows: Vec<f64> = (0..50).map(|i| -0.08 - 0.4 * i as f64 / 49.0).collect();
        let all = t.moments(&lows).unwrap();
        for (i, &lo) in lows.iter().enumerate().step_by(7) {
            let one = t.moments(&[lo]).unwrap()[0];
            assert!((all[i].b0 / one.b0 - 1.0).abs() < 1e-12);
            assert!((all[i].a / one.a - 1.0).abs() < 1e-12);
        }
    }
}
