//! Motor torque fluctuation (docs/dynamics.md §17): T_m(t) = T_0 + sum_j A_j sin(2 pi f_j t +
//! phi_j), t from the start of the run, and the rigid-body start that keeps the drive line on
//! the nominal rotation on average. Pure: no pyo3.

use super::model::State;
use crate::error::{GearError, Result, general, real};
use std::f64::consts::PI;

/// One harmonic of the motor torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueHarmonic {
    /// N m, >= 0: the phase carries the sign.
    pub amplitude: f64,
    /// Hz, > 0.
    pub frequency: f64,
    /// rad.
    pub phase: f64,
}

/// Above this multiple of the mesh frequency a fluctuation is taken for a unit slip: motor
/// torque ripple sits at multiples of the shaft, supply or firing frequency, well below the
/// mesh frequency, while a frequency given in rad/s is 2 pi times too high and one in
/// rev/min 60 times.
pub const MESH_MULTIPLE_MAX: f64 = 10.0;

/// Checks every harmonic: amplitude finite and >= 0 (N m), frequency finite and > 0 (Hz),
/// phase finite (rad).
pub fn check(list: &[TorqueHarmonic]) -> Result<()> {
    for h in list {
        if !(h.amplitude.is_finite() && h.amplitude >= 0.0) {
            return Err(GearError::parameter(
                "torque_fluctuation amplitude",
                h.amplitude,
                "a finite number >= 0 (N m; the phase gives the sign)",
            ));
        }
        if !(h.frequency.is_finite() && h.frequency > 0.0) {
            return Err(GearError::parameter("torque_fluctuation frequency", h.frequency, "a finite number > 0 (Hz)"));
        }
        if !h.phase.is_finite() {
            return Err(GearError::parameter("torque_fluctuation phase", h.phase, "a finite number (rad)"));
        }
    }
    Ok(())
}

/// Fluctuations that look like a unit slip: amplitudes adding up to more than the mean motor
/// torque `motor_torque` (N m; the drive torque can then reverse), or a frequency above
/// `MESH_MULTIPLE_MAX` times `mesh_frequency` (Hz).
pub fn implausible(list: &[TorqueHarmonic], motor_torque: f64, mesh_frequency: f64) -> Vec<String> {
    let mut out = Vec::new();
    let total: f64 = list.iter().map(|h| h.amplitude).sum();
    if total > motor_torque {
        let what = match list {
            [h] => format!("torque_fluctuation amplitude = {} N m is", real(h.amplitude)),
            _ => format!("torque_fluctuation amplitudes add up to {} N m,", general(total, 6)),
        };
        out.push(format!(
            "{what} more than motor_torque = {} N m: the motor torque reverses during the run (the teeth are driven on \
             their back flanks or separate); is an amplitude in N mm, or is the drive meant to reverse?",
            real(motor_torque)
        ));
    }
    for h in list {
        if h.frequency > MESH_MULTIPLE_MAX * mesh_frequency {
            out.push(format!(
                "torque_fluctuation frequency = {} Hz is more than {} times the mesh frequency ({} Hz): motor torque \
                 ripple lies at multiples of the shaft or supply frequency; the frequency is in Hz (rad/s is 2 pi times, \
                 rev/min 60 times the value in Hz), and the run has to resolve it",
                real(h.frequency),
                general(MESH_MULTIPLE_MAX, 6),
                general(mesh_frequency, 6)
            ));
        }
    }
    out
}

/// Largest rigid-body swing of the pinion angle about the nominal rotation, as a fraction of
/// the mesh angle 2 pi / Z1, that passes without a warning. The mesh position follows the
/// nominal angle, so a swing of this size shifts the mesh phase by 0.05 x 2 pi at the first
/// mesh harmonic, and the frequency modulation it would cause is missing from the record.
pub const MESH_SWING_MAX: f64 = 0.05;

/// Amplitude (rad) of the rigid-body swing of the pinion angle that each harmonic drives on a
/// drive line of inertia `inertia` (I_tot,p, kg m^2): A / (I_tot,p (2 pi f)^2), the angle of
/// `rigid_start` without the phase.
pub fn swing(h: &TorqueHarmonic, inertia: f64) -> f64 {
    let w = 2.0 * PI * h.frequency;
    h.amplitude / (inertia * w * w)
}

/// A warning when the harmonics together swing the pinion by more than `MESH_SWING_MAX` of
/// its mesh angle 2 pi / `pinion_teeth` (the sum of the amplitudes: their peak when they
/// line up), naming the speed profile that would make the mesh follow the largest one.
/// `inertia` is I_tot,p (kg m^2), `pinion_speed` the nominal speed (rad/s).
pub fn mesh_swing(list: &[TorqueHarmonic], inertia: f64, pinion_teeth: u32, pinion_speed: f64) -> Option<String> {
    let total: f64 = list.iter().map(|h| swing(h, inertia)).sum();
    let mesh_angle = 2.0 * PI / pinion_teeth as f64;
    if total <= MESH_SWING_MAX * mesh_angle {
        return None;
    }
    let largest = list.iter().max_by(|a, b| swing(a, inertia).total_cmp(&swing(b, inertia)))?;
    let rpm = 30.0 / PI;
    // the rigid rate oscillation of that harmonic, A / (I w), in rev/min
    let ripple = largest.amplitude / (inertia * 2.0 * PI * largest.frequency) * rpm;
    Some(format!(
        "torque_fluctuation swings the pinion by up to {} rad about its nominal rotation, {} % of the mesh angle \
         2 pi / {} = {} rad (the rigid drive line, {} kg m^2 on the pinion shaft): the mesh position follows the \
         nominal angle, not the actual one, so the frequency modulation of the mesh that this speed ripple causes is \
         not modelled (docs/dynamics.md §17); for a speed variation the mesh follows, pass \
         speed=SpeedProfile.sinusoidal({}, {}, {}), the rigid speed ripple of the {} Hz harmonic in rev/min",
        general(total, 3),
        general(100.0 * total / mesh_angle, 3),
        pinion_teeth,
        general(mesh_angle, 4),
        general(inertia, 4),
        general(pinion_speed * rpm, 6),
        general(ripple, 3),
        general(largest.frequency, 6),
        general(largest.frequency, 6)
    ))
}

/// The harmonics that act: zero amplitudes are dropped, so that they leave a run bit for bit
/// as without them.
pub fn active(list: &[TorqueHarmonic]) -> Vec<TorqueHarmonic> {
    list.iter().copied().filter(|h| h.amplitude != 0.0).collect()
}

/// sum_j A_j sin(2 pi f_j t + phi_j) (N m). Out of line: it runs only with a fluctuation and
/// would otherwise bloat every inlined right-hand side.
#[inline(never)]
pub fn fluctuation(list: &[TorqueHarmonic], t: f64) -> f64 {
    list.iter().map(|h| h.amplitude * (2.0 * PI * h.frequency * t + h.phase).sin()).sum()
}

/// The rigid-body angle and rate (rad, rad/s, on the pinion shaft) at t = 0 that make the
/// fluctuation's rigid response periodic about the nominal rotation: integrating
/// I q'' = sum A sin(w t + phi) gives q' = v0 + sum A (cos phi - cos(w t + phi)) / (I w), which
/// has no mean for v0 = -sum A cos phi / (I w), and then q = a0 + sum A (sin phi - sin(w t + phi))
/// / (I w^2), which has none for a0 = -sum A sin phi / (I w^2). `inertia` is I_tot,p.
pub fn rigid_start(list: &[TorqueHarmonic], inertia: f64) -> (f64, f64) {
    let (mut angle, mut rate) = (0.0, 0.0);
    for h in list {
        let w = 2.0 * PI * h.frequency;
        let (s, c) = h.phase.sin_cos();
        angle -= h.amplitude * s / (inertia * w * w);
        rate -= h.amplitude * c / (inertia * w);
    }
    (angle, rate)
}

/// Adds the rigid start of `list` to the state `z` (model.rs order): the angle and rate of
/// `rigid_start` on the motor and pinion, rho times them on the wheel and load (rho = Z1 / Z2).
/// A rigid rotation, as R_g rho = R_p, changes neither the mesh deflection nor the coupling
/// twists, so the elastic state is left as it was. Nothing for an empty list.
pub fn add_rigid_start(z: &mut State, list: &[TorqueHarmonic], inertia: f64, rho: f64) {
    if list.is_empty() {
        return;
    }
    let (angle, rate) = rigid_start(list, inertia);
    for (i, share) in [1.0, 1.0, rho, rho].into_iter().enumerate() {
        z[i] += share * angle;
        z[8 + i] += share * rate;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(amplitude: f64, frequency: f64, phase: f64) -> TorqueHarmonic {
        TorqueHarmonic { amplitude, frequency, phase }
    }

    #[test]
    fn every_range_names_the_field_the_value_and_the_range() {
        assert_eq!(check(&[]), Ok(()));
        assert_eq!(check(&[h(2.0, 40.0, 0.3), h(0.0, 1.0, -7.0)]), Ok(()));
        let message = |x: TorqueHarmonic| check(&[h(1.0, 1.0, 0.0), x]).unwrap_err().to_string();
        assert_eq!(
            message(h(-1.0, 40.0, 0.0)),
            "torque_fluctuation amplitude = -1.0 is out of range: a finite number >= 0 (N m; the phase gives the sign)"
        );
        assert!(message(h(f64::NAN, 40.0, 0.0)).starts_with("torque_fluctuation amplitude = nan is out of range"));
        assert_eq!(message(h(1.0, 0.0, 0.0)), "torque_fluctuation frequency = 0.0 is out of range: a finite number > 0 (Hz)");
        assert!(message(h(1.0, f64::INFINITY, 0.0)).starts_with("torque_fluctuation frequency = inf"));
        assert_eq!(message(h(1.0, 40.0, f64::NAN)), "torque_fluctuation phase = nan is out of range: a finite number (rad)");
    }

    #[test]
    fn unit_slips_are_named() {
        assert!(implausible(&[h(2.0, 40.0, 0.0)], 20.0, 1000.0).is_empty());
        // exactly the mean torque: the torque touches zero but does not reverse
        assert!(implausible(&[h(20.0, 40.0, 0.0)], 20.0, 1000.0).is_empty());
        let w = implausible(&[h(2000.0, 40.0, 0.0)], 20.0, 1000.0);
        assert!(w.len() == 1 && w[0].starts_with("torque_fluctuation amplitude = 2000.0 N m is more than motor_torque = 20.0 N m"), "{w:?}");
        let w = implausible(&[h(12.0, 40.0, 0.0), h(12.0, 80.0, 0.0)], 20.0, 1000.0);
        assert!(w.len() == 1 && w[0].starts_with("torque_fluctuation amplitudes add up to 24 N m, more than"), "{w:?}");
        let w = implausible(&[h(1.0, 10001.0, 0.0)], 20.0, 1000.0);
        assert!(w.len() == 1 && w[0].starts_with("torque_fluctuation frequency = 10001.0 Hz is more than 10 times the mesh frequency (1000 Hz)"), "{w:?}");
    }

    #[test]
    fn a_large_swing_of_the_mesh_position_is_named() {
        // the paper system: I_tot,p = 7.66e-3 kg m^2, Z1 = 25, 2400 rpm; 2 N m at 40 Hz
        // swings by 4.13e-3 rad, 1.6 % of the 0.2513 rad mesh angle
        let omega = 2400.0 * PI / 30.0;
        assert!((swing(&h(2.0, 40.0, 1.0), 7.66e-3) - 4.13e-3).abs() < 0.005e-3);
        assert_eq!(mesh_swing(&[h(2.0, 40.0, 1.0)], 7.66e-3, 25, omega), None);
        assert_eq!(mesh_swing(&[], 7.66e-3, 25, omega), None);
        // 10 N m at 25 Hz and 0.5 N m at 200 Hz: 0.053 rad, 21 %
        let w = mesh_swing(&[h(10.0, 25.0, 0.0), h(0.5, 200.0, 0.0)], 7.66e-3, 25, omega).unwrap();
        assert!(w.starts_with("torque_fluctuation swings the pinion by up to 0.053 rad about its nominal rotation, 21.1 % of the mesh"), "{w}");
        assert!(w.contains("SpeedProfile.sinusoidal(2400, 79.4, 25)"), "{w}");
        // just above and below the limit
        let at = |f: f64| h(MESH_SWING_MAX * 2.0 * PI / 25.0 * 7.66e-3 * (2.0 * PI * 40.0).powi(2) * f, 40.0, 0.0);
        assert!(mesh_swing(&[at(1.001)], 7.66e-3, 25, omega).is_some());
        assert!(mesh_swing(&[at(0.999)], 7.66e-3, 25, omega).is_none());
    }

    #[test]
    fn the_rigid_start_removes_the_mean_rate_and_angle() {
        // 2 N m at 40 Hz on I_tot,p = 7.66e-3 kg m^2: A / (I w) = 1.039 rad/s
        let list = [h(2.0, 40.0, 0.0)];
        let (a, v) = rigid_start(&list, 7.66e-3);
        assert!((v + 2.0 / (7.66e-3 * 80.0 * PI)).abs() < 1e-12 && a == 0.0, "{a} {v}");
        assert!((v + 1.0389).abs() < 1e-4, "{v}");
        // q'(t) = v0 + integral of the torque / I: its mean over whole periods is 0, and so
        // is that of q(t) - q(0) + a0 (trapezoidal sums over 2 periods of both harmonics)
        let list = [h(2.0, 40.0, 0.7), h(0.5, 120.0, -2.0)];
        let inertia = 7.66e-3;
        let (a0, v0) = rigid_start(&list, inertia);
        let n = 200_000;
        let dt = 0.05 / n as f64;
        let (mut q, mut dq, mut mean_q, mut mean_dq) = (a0, v0, 0.0, 0.0);
        for i in 0..n {
            let t = i as f64 * dt;
            let acc0 = fluctuation(&list, t) / inertia;
            let acc1 = fluctuation(&list, t + dt) / inertia;
            let dq1 = dq + 0.5 * (acc0 + acc1) * dt;
            mean_dq += 0.5 * (dq + dq1) * dt;
            let q1 = q + 0.5 * (dq + dq1) * dt;
            mean_q += 0.5 * (q + q1) * dt;
            q = q1;
            dq = dq1;
        }
        assert!((mean_dq / 0.05).abs() < 1e-6, "{}", mean_dq / 0.05);
        assert!((mean_q / 0.05).abs() < 1e-8, "{}", mean_q / 0.05);
        assert_eq!(active(&[h(0.0, 40.0, 1.0), h(1.0, 2.0, 0.0)]), vec![h(1.0, 2.0, 0.0)]);
    }
}
