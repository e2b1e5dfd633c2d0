//! Notes on the model's limits that one simulation runs into, returned as warning texts (the
//! Python layer emits them as `ValidityWarning` when it prepares the run): a mesh without
//! backlash on teeth with pitch deviations, the free flight a broken tooth leaves, and a speed
//! profile steeper than the motor can follow. Pure: no pyo3; nothing here changes what is
//! integrated.

use super::batch::Case;
use super::contact::{self, PairContact};
use super::params::DynamicsParams;
use super::speed::SpeedProfile;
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

/// The wheel side's inertial torque rho^2 (J_g + J_l) max|dOmega/dt| a speed profile may ask
/// for, as a multiple of the motor torque, before a run is warned about. At 1 the nominal mesh
/// force (T_m + rho^2 (J_g + J_l) dOmega/dt) / R_bp reaches 0 at the steepest fall of the speed
/// (twice its constant-speed value at the steepest rise): beyond it the teeth are driven on
/// their back flanks, which a speed input seldom means (rad/s^2 for rev/min per s, or a
/// frequency in rad/s, make the rate 10 to 60 times too large).
pub const INERTIAL_TORQUE_MAX: f64 = 1.0;

/// The note on a profile whose inertial torque exceeds `INERTIAL_TORQUE_MAX` times the motor
/// torque, for a pair of speed ratio `rho` = Z1 / Z2 (none otherwise).
pub fn inertial_torque_note(params: &DynamicsParams, rho: f64, speed: &SpeedProfile) -> Option<String> {
    let rate = speed.max_rate();
    let wheel_side = rho * rho * (params.wheel_inertia + params.load_inertia);
    let torque = wheel_side * rate;
    if !(torque > INERTIAL_TORQUE_MAX * params.motor_torque) {
        return None;
    }
    let drive_line = params.motor_inertia + params.pinion_inertia + wheel_side;
    Some(format!(
        "speed (the SpeedProfile) changes the speed at up to {} rad/s^2: the wheel side's inertial torque {} N m \
         (rho^2 (J_g + J_l) = {} kg m^2 times that rate) is {} times motor_torque = {} N m (more than {}), so the \
         nominal mesh force reverses while the speed falls and more than doubles while it rises, and the motor feeds \
         forward up to {} N m (the drive line's {} kg m^2); are the speeds in rev/min and the times in s, the \
         frequency in Hz?",
        general(rate, 4),
        general(torque, 4),
        general(wheel_side, 4),
        general(torque / params.motor_torque, 3),
        real(params.motor_torque),
        general(INERTIAL_TORQUE_MAX, 6),
        general(drive_line * rate, 4),
        general(drive_line, 4)
    ))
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
    let rho = case.pinion.teeth as f64 / case.wheel.teeth as f64;
    out.extend(case.speed.as_ref().and_then(|p| inertial_torque_note(&case.params, rho, p)));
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
