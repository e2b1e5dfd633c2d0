//! Notes on the model's limits that one simulation runs into, returned as warning texts (the
//! Python layer emits them as `ValidityWarning` when it prepares the run): a mesh without
//! backlash on teeth with pitch deviations, and the free flight a broken tooth leaves. Pure:
//! no pyo3; nothing here changes what is integrated.

use super::batch::Case;
use super::contact::{self, PairContact};
use crate::error::{Result, general, real};
use crate::stiffness::geometry::PairGeometry;

/// ISO/TR 10064-2 minimum normal backlash for industrial drives (steel gears, steel or cast
/// iron housing): j_bn,min = (2/3)(0.06 mm + 0.0005 a + 0.03 m_n) for centre distance `a`
/// and module `m` (m); the gap along the line of action, twice the model's half gap b.
pub fn iso_minimum_backlash(a: f64, m: f64) -> f64 {
    2.0 / 3.0 * (0.06e-3 + 0.0005 * a + 0.03 * m)
}

/// Whether some tooth of either gear has a pitch deviation: the one separation that moves a
/// pair's two flanks the same way, so that with no backlash the pair whose drive flank it
/// lifts off is pressed onto its back flank (profile deviations and relief open the drive
/// flank alone, runout and an imposed transmission error move every pair alike).
fn has_pitch_deviations(c: &PairContact) -> bool {
    let Some(s) = &c.separation else { return false };
    [&s.pinion, &s.wheel].iter().any(|g| g.errors.as_ref().is_some_and(|t| t.pitch_position.iter().any(|&p| p != 0.0)))
}

/// The notes for `case`, after the checks of `check_case` (its inputs are valid).
pub fn case_notes(case: &Case) -> Result<Vec<String>> {
    let g = PairGeometry::new(case.pinion, case.wheel)?;
    let (pairs, faults) = contact::resolve(&case.params, &g, case.contact.clone())?;
    let mut out = Vec::new();
    if case.params.backlash == 0.0 && pairs.as_ref().is_some_and(has_pitch_deviations) {
        let j = iso_minimum_backlash(g.centre_distance, g.pinion.spec.module);
        out.push(format!(
            "backlash = 0.0 with pitch deviations on the teeth: without clearance a pair whose drive flank a \
             pitch deviation lifts off meets its back flank at once, so the mesh runs jammed (back_contact, tensile \
             mesh forces); ISO/TR 10064-2 gives a minimum normal backlash of (2/3)(0.06 mm + 0.0005 a + 0.03 m) = {} \
             m for this pair (a = {} m, m = {} m): pass backlash = {} (the half gap, m)",
            general(j, 3),
            real(g.centre_distance),
            real(g.pinion.spec.module),
            general(0.5 * j, 2)
        ));
    }
    if let Some(note) = faults.as_ref().and_then(|f| f.free_flight_note()) {
        out.push(note);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_iso_backlash_of_the_trial_and_the_paper_pairs() {
        // 23/61, m = 3 mm: a = 126 mm, j = 0.142 mm; the paper's 25/30, m = 2 mm: 98.3 um
        assert!((iso_minimum_backlash(0.126, 3e-3) - 0.142e-3).abs() < 1e-9);
        assert!((iso_minimum_backlash(0.055, 2e-3) - 98.33e-6).abs() < 1e-8);
    }
}
