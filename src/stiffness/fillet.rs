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
use crate::error::general;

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

/// Ranges of L*, M*, P*, Q* over the fitted (h_f, theta_f) domain, as petrobras/ross
/// (gear_element.py) checks them; Sainsot et al.'s own statement of the domain is not
/// confirmed. Outside them the fit is extrapolated.
pub const FIT_RANGES: [(&str, f64, f64); 4] = [("L*", 6.82, 6.94), ("M*", 1.08, 3.29), ("P*", 2.56, 13.47), ("Q*", 0.141, 0.62)];

/// L*, M*, P*, Q* at h_f = r_f / r_int and theta_f.
fn coefficients(hf: f64, th: f64) -> [f64; 4] {
    let mut lmpq = [0.0; 4];
    for (x, c) in lmpq.iter_mut().zip(COEFFICIENTS.iter()) {
        *x = c[0] / (th * th) + c[1] * hf * hf + c[2] * hf / th + c[3] / th + c[4] * hf + c[5];
    }
    lmpq
}

fn in_fit(hf: f64, th: f64) -> bool {
    coefficients(hf, th).iter().zip(FIT_RANGES.iter()).all(|(x, (_, lo, hi))| (lo..=hi).contains(&x))
}

/// The h_f intervals (within 1 < h_f <= 100, a bore below the root circle) that keep every
/// coefficient of the fit in range at this theta_f: a log-spaced scan, each edge refined by
/// bisection.
fn fit_intervals(th: f64) -> Vec<(f64, f64)> {
    const N: usize = 4000;
    let (lo, hi) = (1.0f64.ln(), 100.0f64.ln());
    let h = |i: usize| (lo + (hi - lo) * i as f64 / N as f64).exp();
    let edge = |mut a: f64, mut b: f64| {
        // in_fit(a) != in_fit(b); returns the point on the in-range side
        let inside_a = in_fit(a, th);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if in_fit(m, th) == inside_a { a = m } else { b = m }
        }
        if inside_a { a } else { b }
    };
    let mut out = Vec::new();
    let mut start = if in_fit(h(0), th) { Some(h(0)) } else { None };
    for i in 1..=N {
        let (prev, x) = (h(i - 1), h(i));
        match (in_fit(prev, th), in_fit(x, th)) {
            (false, true) => start = Some(edge(prev, x)),
            (true, false) => {
                if let Some(s) = start.take() {
                    out.push((s, edge(prev, x)));
                }
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, h(N)));
    }
    out
}

/// A message when the gear lies outside the fit's validity range (the fit is then
/// extrapolated and kf, the softest spring, may be inaccurate), with the bore radii that
/// bring it back; None inside the range.
pub fn fit_warning(gear: &GearGeometry) -> Option<String> {
    let rf = gear.root_radius;
    let hf = rf / gear.spec.bore_radius;
    let th = gear.fillet_angle;
    let values = coefficients(hf, th);
    let out: Vec<String> = FIT_RANGES
        .iter()
        .zip(values.iter())
        .filter(|((_, lo, hi), x)| !(lo..=hi).contains(x))
        .map(|((name, lo, hi), x)| format!("{name} = {x:.3} not in [{lo}, {hi}]"))
        .collect();
    if out.is_empty() {
        return None;
    }
    let fix = match fit_intervals(th).as_slice() {
        [] => "no bore radius brings the fit back at this theta_f (set by the tooth count and the cutter, not the bore)".to_string(),
        spans => spans
            .iter()
            .map(|(a, b)| format!("bore_radius between {} and {} m", general(rf / b, 4), general(rf / a, 4)))
            .collect::<Vec<_>>()
            .join(" or ")
            + " keeps the fit in range",
    };
    Some(format!(
        "{}-tooth gear: the fillet-foundation fit of Sainsot et al. (2004) is extrapolated \
         (h_f = root_radius / bore_radius = {hf:.3}, theta_f = {th:.4} rad: {}); kf, the softest spring, may be inaccurate; {fix}",
        gear.spec.teeth,
        out.join("; "),
    ))
}

impl FilletFoundation {
    pub fn new(gear: &GearGeometry, width: f64) -> Self {
        let hf = gear.root_radius / gear.spec.bore_radius;
        let th = gear.fillet_angle;
        let lmpq = coefficients(hf, th);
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
    fn fit_warning_names_the_bore_radii_that_keep_the_fit_in_range() {
        let paper = GearGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01)).unwrap();
        assert_eq!(fit_warning(&paper), None);
        // a 1 mm bore in a 100-tooth, 5 mm gear: h_f = 243
        let g = GearGeometry::new(GearSpec::standard(100, 5e-3, 0.05, 1e-3)).unwrap();
        let msg = fit_warning(&g).unwrap();
        assert!(msg.contains("h_f = root_radius / bore_radius = 243"), "{msg}");
        let spans = fit_intervals(g.fillet_angle);
        assert!(!spans.is_empty(), "{msg}");
        for (a, b) in spans {
            assert!(a < b && in_fit(a, g.fillet_angle) && in_fit(b, g.fillet_angle));
            // just outside each end the fit is out of range again (unless at the scan's end)
            assert!(!in_fit(a * 0.999, g.fillet_angle) || a <= 1.0 + 1e-9);
            let bore = g.root_radius / (0.5 * (a + b));
            let inside = GearGeometry::new(GearSpec::standard(100, 5e-3, 0.05, bore)).unwrap();
            assert_eq!(fit_warning(&inside), None, "bore {bore}");
        }
    }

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
