//! Fillet-foundation (gear body) compliance of Sainsot, Velex & Duverger (2004),
//! J. Mech. Des. 126:748-752, docs/stiffness.md §5.
//!
//! ```text
//! 1/kf = cos^2 alpha1 / (E L) { L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2 alpha1) }
//! X*(h_f, theta_f) = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f + E h_f + F
//! ```
//!
//! with h_f = r_f / r_int, S_f = 2 r_f theta_f and u_f = r_b / cos alpha1 - r_f, the distance
//! along the centre line from the root circle to where the force line crosses it.

use super::geometry::GearGeometry;

/// Rows L*, M*, P*, Q*; columns A..F (Sainsot et al. 2004, Table 1).
const COEFFICIENTS: [[f64; 6]; 4] = [
    [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
    [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
    [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
    [-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904],
];

/// The fillet-foundation spring of one gear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilletFoundation {
    /// L*, M*, P*, Q* for this gear's h_f and theta_f.
    pub lmpq: [f64; 4],
    rb: f64,
    rf: f64,
    sf: f64,
    el: f64,
}

impl FilletFoundation {
    pub fn new(gear: &GearGeometry, width: f64) -> Self {
        let hf = gear.root_radius / gear.spec.bore_radius;
        let th = gear.fillet_angle;
        let mut lmpq = [0.0; 4];
        for (x, c) in lmpq.iter_mut().zip(COEFFICIENTS.iter()) {
            *x = c[0] / (th * th) + c[1] * hf * hf + c[2] * hf / th + c[3] / th + c[4] * hf + c[5];
        }
        FilletFoundation {
            lmpq,
            rb: gear.base_radius,
            rf: gear.root_radius,
            sf: 2.0 * gear.root_radius * th,
            el: gear.spec.youngs_modulus * width,
        }
    }

    /// Compliance 1/kf (m/N) at load angle alpha1.
    pub fn compliance(&self, alpha1: f64) -> f64 {
        let (s, c) = alpha1.sin_cos();
        let u = (self.rb / c - self.rf) / self.sf;
        let [l, m, p, q] = self.lmpq;
        c * c / self.el * (l * u * u + m * u + p * (1.0 + q * (s / c).powi(2)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::geometry::GearSpec;

    #[test]
    fn pitch_point_values_match_the_spec_table() {
        // docs/stiffness.md §8: kf at the pitch point, r_int = 10 mm: 9.85e8 (pinion), 8.59e8 (wheel)
        for (z, want) in [(25, 9.85e8), (30, 8.59e8)] {
            let g = GearGeometry::new(GearSpec::standard(z, 2e-3, 0.02, 0.01)).unwrap();
            let a1 = 20f64.to_radians().tan() - g.half_base_angle;
            let k = 1.0 / FilletFoundation::new(&g, 0.02).compliance(a1);
            assert!((k / want - 1.0).abs() < 2e-3, "Z={z}: {k:e}");
        }
    }
}
