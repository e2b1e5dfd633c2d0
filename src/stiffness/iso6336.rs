//! ISO 6336-1:2006 method B single stiffness c' and mesh stiffness c_gamma_alpha of spur
//! gears (formulas as quoted in gfsReboucas/Drivetrain `Gear_Set.m` and efirvida/python-gearbox;
//! docs/stiffness.md §9). The independent cross-check of the potential-energy TVMS.

use super::geometry::PairGeometry;

/// C1..C9 of the ISO 6336-1 series for q' (mm um / N).
const C: [f64; 9] = [0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182];

/// ISO stiffnesses per unit face width (N/m per m of face width, i.e. N/m^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoStiffness {
    /// Theoretical single stiffness c'_th.
    pub c_prime_theoretical: f64,
    /// Single stiffness c' (solid discs, no load correction).
    pub c_prime: f64,
    /// Mesh stiffness c_gamma_alpha = c' (0.75 eps_alpha + 0.25).
    pub c_gamma_alpha: f64,
}

/// Method B for solid spur gears (C_M = 0.8, C_R = 1, beta = 0) with a basic rack dedendum
/// equal to each gear's dedendum (h_fP = h_f* m) and pressure angle alpha_Pn = alpha.
pub fn iso6336(pair: &PairGeometry) -> IsoStiffness {
    let (g1, g2) = (&pair.pinion.spec, &pair.wheel.spec);
    let (z1, z2) = (g1.teeth as f64, g2.teeth as f64);
    let (x1, x2) = (g1.profile_shift, g2.profile_shift);
    let q = C[0] + C[1] / z1 + C[2] / z2 + C[3] * x1 + C[4] * x1 / z1 + C[5] * x2 + C[6] * x2 / z2
        + C[7] * x1 * x1
        + C[8] * x2 * x2;
    let c_th = 1.0 / q; // N/(mm um)
    let hfp = 0.5 * (g1.dedendum_coefficient + g2.dedendum_coefficient);
    let alpha_deg = g1.pressure_angle.to_degrees();
    let c_b = (1.0 + 0.5 * (1.2 - hfp)) * (1.0 - 0.02 * (20.0 - alpha_deg));
    let e = 2.0 * g1.youngs_modulus * g2.youngs_modulus / (g1.youngs_modulus + g2.youngs_modulus);
    let c_prime = c_th * 0.8 * 1.0 * c_b * (e / 206_000e6);
    // 1 N/(mm um) = 1e9 N/m^2
    IsoStiffness {
        c_prime_theoretical: c_th * 1e9,
        c_prime: c_prime * 1e9,
        c_gamma_alpha: c_prime * (0.75 * pair.contact_ratio + 0.25) * 1e9,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::geometry::GearSpec;

    #[test]
    fn paper_pair_matches_the_spec_table() {
        let p = PairGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01)).unwrap();
        let iso = iso6336(&p);
        // docs/stiffness.md §9: c'_th = 16.117, c' = 12.205, c_gamma_alpha = 17.996 N/(mm um) at E = 200 GPa
        assert!((iso.c_prime_theoretical / 16.117e9 - 1.0).abs() < 1e-4);
        assert!((iso.c_prime / 12.205e9 - 1.0).abs() < 1e-4);
        assert!((iso.c_gamma_alpha / 17.996e9 - 1.0).abs() < 1e-4);
    }
}
