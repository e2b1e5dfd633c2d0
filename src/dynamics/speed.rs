//! Nominal speed profiles of the pinion: Omega(t) (rad/s), its rate, the nominal angle
//! Theta(t) = integral of Omega from 0 in closed form, and the exact inverse Theta^-1 that
//! places the mesh breakpoints and the tachometer pulses (docs/dynamics.md §16, spec
//! docs/dynamics.md §16). Pure: no pyo3.
//!
//! Every profile is piecewise smooth in t; its kinks (ramp end, table knots) are where
//! Omega' jumps, which the integrator must see as breakpoints.

use crate::error::{GearError, Result};
use std::f64::consts::PI;

/// rev/min to rad/s, the same operations as the Python `System` (`rpm * 2.0 * math.pi / 60.0`),
/// so a constant profile gives the very speed of `System(pinion_rpm=...)`, bit for bit.
#[inline]
pub fn rad_per_s(rpm: f64) -> f64 {
    rpm * 2.0 * PI / 60.0
}

/// A nominal pinion speed against time, t >= 0 (before 0 the start speed is held).
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedProfile {
    /// Omega (rad/s).
    Constant(f64),
    /// Linear from `start` to `end` (rad/s) over `duration` (s), then `end` held.
    Ramp { start: f64, end: f64, duration: f64 },
    /// Omega = mean + amplitude sin(2 pi frequency t) (rad/s, rad/s, Hz).
    Sinusoidal { mean: f64, amplitude: f64, frequency: f64 },
    /// Linear in speed between knots (times from 0, strictly increasing; speeds rad/s), the
    /// last speed held. `angles` holds Theta at each knot (precomputed, so Theta(t) costs one
    /// search and one quadratic).
    Table { times: Vec<f64>, speeds: Vec<f64>, angles: Vec<f64> },
}

fn finite_positive(name: &'static str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(GearError::parameter(name, v, format!("a finite number > 0 ({unit})")))
    }
}

/// Theta on a linear-speed piece: omega_a at its start, acceleration a, time dt into it.
#[inline]
fn quadratic(omega_a: f64, a: f64, dt: f64) -> f64 {
    dt * (omega_a + 0.5 * a * dt)
}

/// The time into a linear-speed piece at which it has turned theta >= 0. The root of
/// a/2 dt^2 + omega_a dt - theta = 0 in the form that never subtracts nearly equal numbers
/// (omega_a > 0 and the speed stays > 0, so the square root is of Omega(dt)^2 > 0).
#[inline]
fn quadratic_inverse(omega_a: f64, a: f64, theta: f64) -> f64 {
    let disc = (omega_a * omega_a + 2.0 * a * theta).max(0.0);
    2.0 * theta / (omega_a + disc.sqrt())
}

impl SpeedProfile {
    /// A profile from its public parameters in rev/min (the names and units the Python
    /// classmethods take), every range checked: Omega > 0 everywhere, finite numbers,
    /// `duration` and `frequency` > 0, table times from 0 and strictly increasing.
    pub fn from_rpm(kind: &str, rpm: &[f64], times: &[f64], frequency: f64) -> Result<SpeedProfile> {
        let count = |name: &'static str, n: usize, want: usize| {
            if n == want {
                Ok(())
            } else {
                Err(GearError::count(name, n, format!("{want} values")))
            }
        };
        match kind {
            "constant" => {
                count("rpm", rpm.len(), 1)?;
                finite_positive("rpm", rpm[0], "rev/min")?;
                Ok(SpeedProfile::Constant(rad_per_s(rpm[0])))
            }
            "ramp" => {
                count("rpm", rpm.len(), 2)?;
                count("duration", times.len(), 1)?;
                finite_positive("start_rpm", rpm[0], "rev/min")?;
                finite_positive("end_rpm", rpm[1], "rev/min")?;
                finite_positive("duration", times[0], "s")?;
                Ok(SpeedProfile::Ramp { start: rad_per_s(rpm[0]), end: rad_per_s(rpm[1]), duration: times[0] })
            }
            "sinusoidal" => {
                count("rpm", rpm.len(), 2)?;
                let (mean, amp) = (rpm[0], rpm[1]);
                finite_positive("mean_rpm", mean, "rev/min")?;
                if !(amp.is_finite() && amp >= 0.0 && amp < mean) {
                    let expected = format!("0 <= amplitude_rpm < mean_rpm = {} (the speed must stay > 0)", crate::error::real(mean));
                    return Err(GearError::parameter("amplitude_rpm", amp, expected));
                }
                finite_positive("frequency", frequency, "Hz")?;
                Ok(SpeedProfile::Sinusoidal { mean: rad_per_s(mean), amplitude: rad_per_s(amp), frequency })
            }
            "table" => {
                if times.len() != rpm.len() || times.is_empty() {
                    return Err(GearError::count("times", times.len(), format!("as many times as rpm values ({}), at least 1", rpm.len())));
                }
                if times[0] != 0.0 {
                    return Err(GearError::parameter("times", times[0], "a first time of 0 (s)"));
                }
                for w in times.windows(2) {
                    if !(w[1].is_finite() && w[1] > w[0]) {
                        return Err(GearError::parameter("times", w[1], format!("finite and strictly increasing: after {} s", crate::error::real(w[0]))));
                    }
                }
                for &n in rpm {
                    finite_positive("rpm", n, "rev/min, every table value")?;
                }
                let speeds: Vec<f64> = rpm.iter().map(|&n| rad_per_s(n)).collect();
                let mut angles = vec![0.0; times.len()];
                for i in 1..times.len() {
                    let dt = times[i] - times[i - 1];
                    angles[i] = angles[i - 1] + 0.5 * (speeds[i - 1] + speeds[i]) * dt;
                }
                Ok(SpeedProfile::Table { times: times.to_vec(), speeds, angles })
            }
            other => Err(GearError::choice("kind", other, &["constant", "ramp", "sinusoidal", "table"])),
        }
    }

    /// Speed at the start, t = 0 (rad/s).
    pub fn initial(&self) -> f64 {
        self.omega(0.0)
    }

    /// The largest |dOmega/dt| (rad/s^2), closed form: 0 at constant speed, the slope of a
    /// ramp or of the steepest piece of a table, 2 pi f times the amplitude of a sinusoid.
    pub fn max_rate(&self) -> f64 {
        match self {
            SpeedProfile::Constant(_) => 0.0,
            SpeedProfile::Ramp { start, end, duration } => (end - start).abs() / duration,
            SpeedProfile::Sinusoidal { amplitude, frequency, .. } => 2.0 * PI * frequency * amplitude,
            SpeedProfile::Table { times, speeds, .. } => times
                .windows(2)
                .zip(speeds.windows(2))
                .map(|(t, w)| (w[1] - w[0]).abs() / (t[1] - t[0]))
                .fold(0.0, f64::max),
        }
    }

    /// The highest speed the profile reaches (rad/s).
    pub fn maximum(&self) -> f64 {
        match self {
            SpeedProfile::Constant(w) => *w,
            SpeedProfile::Ramp { start, end, .. } => start.max(*end),
            SpeedProfile::Sinusoidal { mean, amplitude, .. } => mean + amplitude,
            SpeedProfile::Table { speeds, .. } => speeds.iter().copied().fold(0.0, f64::max),
        }
    }

    /// Index of the table piece holding t (the last knot's index past the end).
    #[inline]
    fn piece(times: &[f64], t: f64) -> usize {
        times.partition_point(|&x| x <= t).saturating_sub(1)
    }

    /// Omega(t) (rad/s).
    pub fn omega(&self, t: f64) -> f64 {
        let t = t.max(0.0);
        match self {
            SpeedProfile::Constant(w) => *w,
            SpeedProfile::Ramp { start, end, duration } => {
                if t >= *duration {
                    *end
                } else {
                    start + (end - start) * (t / duration)
                }
            }
            SpeedProfile::Sinusoidal { mean, amplitude, frequency } => mean + amplitude * (2.0 * PI * frequency * t).sin(),
            SpeedProfile::Table { times, speeds, .. } => {
                let i = Self::piece(times, t);
                if i + 1 >= times.len() {
                    return speeds[speeds.len() - 1];
                }
                let a = (speeds[i + 1] - speeds[i]) / (times[i + 1] - times[i]);
                speeds[i] + a * (t - times[i])
            }
        }
    }

    /// Omega'(t) (rad/s^2), the right-hand limit at a kink (what the segment after it sees).
    pub fn omega_dot(&self, t: f64) -> f64 {
        match self {
            SpeedProfile::Constant(_) => 0.0,
            SpeedProfile::Ramp { start, end, duration } => {
                if t >= *duration || t < 0.0 {
                    0.0
                } else {
                    (end - start) / duration
                }
            }
            SpeedProfile::Sinusoidal { amplitude, frequency, .. } => {
                let w = 2.0 * PI * frequency;
                if t < 0.0 { 0.0 } else { amplitude * w * (w * t).cos() }
            }
            SpeedProfile::Table { times, speeds, .. } => {
                let i = Self::piece(times, t);
                if t < 0.0 || i + 1 >= times.len() {
                    0.0
                } else {
                    (speeds[i + 1] - speeds[i]) / (times[i + 1] - times[i])
                }
            }
        }
    }

    /// Omega'(t) within a segment whose Omega' was `locked` at its midpoint: the sinusoid's
    /// rate is smooth and taken at t; the other profiles are linear in speed between kinks,
    /// so their rate is constant on a segment and the locked value is exact up to its ends.
    #[inline]
    pub fn segment_rate(&self, t: f64, locked: f64) -> f64 {
        match self {
            SpeedProfile::Sinusoidal { .. } => self.omega_dot(t),
            _ => locked,
        }
    }

    /// Theta(t) = integral of Omega from 0 to t (rad), closed form.
    pub fn theta(&self, t: f64) -> f64 {
        match self {
            SpeedProfile::Constant(w) => w * t,
            _ if t <= 0.0 => self.omega(0.0) * t,
            SpeedProfile::Ramp { start, end, duration } => {
                if t <= *duration {
                    quadratic(*start, (end - start) / duration, t)
                } else {
                    // Theta(T) = (start + end) T / 2, then the end speed
                    0.5 * (start + end) * duration + end * (t - duration)
                }
            }
            SpeedProfile::Sinusoidal { mean, amplitude, frequency } => {
                let w = 2.0 * PI * frequency;
                // 1 - cos x = 2 sin^2(x / 2): no cancellation at small x
                let s = (0.5 * w * t).sin();
                mean * t + amplitude * 2.0 * s * s / w
            }
            SpeedProfile::Table { times, speeds, angles } => {
                let i = Self::piece(times, t);
                let dt = t - times[i];
                if i + 1 >= times.len() {
                    return angles[i] + speeds[i] * dt;
                }
                let a = (speeds[i + 1] - speeds[i]) / (times[i + 1] - times[i]);
                angles[i] + quadratic(speeds[i], a, dt)
            }
        }
    }

    /// The time t >= 0 at which Theta(t) = theta (theta >= 0): exact for the piecewise
    /// quadratics, safeguarded Newton (Theta is strictly increasing) for the sinusoid.
    pub fn time_at(&self, theta: f64) -> f64 {
        if !(theta > 0.0) {
            return if theta < 0.0 { theta / self.omega(0.0) } else { 0.0 };
        }
        match self {
            SpeedProfile::Constant(w) => theta / w,
            SpeedProfile::Ramp { start, end, duration } => {
                let at_end = 0.5 * (start + end) * duration;
                if theta <= at_end {
                    quadratic_inverse(*start, (end - start) / duration, theta).min(*duration)
                } else {
                    duration + (theta - at_end) / end
                }
            }
            SpeedProfile::Table { times, speeds, angles } => {
                let i = angles.partition_point(|&x| x <= theta).saturating_sub(1);
                let rest = theta - angles[i];
                if i + 1 >= times.len() {
                    return times[i] + rest / speeds[i];
                }
                let a = (speeds[i + 1] - speeds[i]) / (times[i + 1] - times[i]);
                times[i] + quadratic_inverse(speeds[i], a, rest).min(times[i + 1] - times[i])
            }
            SpeedProfile::Sinusoidal { mean, amplitude, .. } => {
                // mean t <= Theta(t) <= (mean + amplitude) t brackets the root by
                // theta / (mean + amplitude) and theta / mean; widened so round-off in those
                // bounds cannot leave the root outside
                let mut lo = 0.5 * theta / (mean + amplitude);
                let mut hi = 2.0 * theta / mean;
                let mut t = theta / mean;
                for _ in 0..200 {
                    let f = self.theta(t) - theta;
                    if f > 0.0 {
                        hi = t;
                    } else {
                        lo = t;
                    }
                    let step = f / self.omega(t);
                    let mut next = t - step;
                    if !(next > lo && next < hi) {
                        next = 0.5 * (lo + hi);
                    }
                    let done = (next - t).abs() <= 1e-15 * next.abs() || hi - lo <= 4.0 * f64::EPSILON * hi;
                    t = next;
                    if done {
                        break;
                    }
                }
                t
            }
        }
    }

    /// Times in (0, inf) where Omega' jumps: the ramp's end, the table's interior knots and last
    /// knot (where the hold starts).
    pub fn kinks(&self) -> Vec<f64> {
        match self {
            SpeedProfile::Ramp { duration, .. } => vec![*duration],
            SpeedProfile::Table { times, .. } => times[1..].to_vec(),
            _ => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn the_steepest_rate_is_the_largest_omega_dot() {
        let profiles = [
            SpeedProfile::from_rpm("ramp", &[600.0, 3000.0], &[0.05], 0.0).unwrap(),
            SpeedProfile::from_rpm("sinusoidal", &[2400.0, 600.0], &[], 10.0).unwrap(),
            SpeedProfile::from_rpm("table", &[2400.0, 2500.0, 900.0], &[0.0, 0.01, 0.05], 0.0).unwrap(),
        ];
        for p in &profiles {
            // omega_dot on a 1 us grid: exact on the linear pieces, within (w dt)^2 of the peak on the sinusoid
            let sampled = (0..200_000).map(|k| p.omega_dot(k as f64 * 1e-6).abs()).fold(0.0, f64::max);
            assert!(rel(p.max_rate(), sampled) < 1e-9, "{p:?}: {} vs {sampled}", p.max_rate());
        }
        assert_eq!(SpeedProfile::Constant(100.0).max_rate(), 0.0);
    }

    #[test]
    fn closed_forms_match_the_spec_vectors() {
        let ramp = SpeedProfile::from_rpm("ramp", &[600.0, 2400.0], &[1.0], 0.0).unwrap();
        assert!(rel(ramp.theta(1.0), 50.0 * PI) < 1e-15, "{}", ramp.theta(1.0));
        // after the ramp: the end speed held
        assert!(rel(ramp.theta(2.0), 50.0 * PI + 80.0 * PI) < 1e-15);
        let sine = SpeedProfile::from_rpm("sinusoidal", &[2400.0, 240.0], &[], 2.0).unwrap();
        // 80 pi / 4 + (8 pi)(1 - cos(pi)) / (4 pi) = 62.832 + 4.000
        assert!(rel(sine.theta(0.25), 20.0 * PI + 4.0) < 1e-15, "{}", sine.theta(0.25));
        let table = SpeedProfile::from_rpm("table", &[600.0, 2400.0, 2400.0], &[0.0, 1.0, 2.0], 0.0).unwrap();
        for t in [0.0, 0.1, 0.5, 1.0, 1.7, 2.0, 3.5] {
            assert!(rel(table.theta(t).max(1e-300), ramp.theta(t).max(1e-300)) < 1e-14, "t = {t}");
            assert_eq!(table.omega(t), ramp.omega(t));
        }
    }

    #[test]
    fn the_inverse_is_exact() {
        let profiles = [
            SpeedProfile::from_rpm("constant", &[2400.0], &[], 0.0).unwrap(),
            SpeedProfile::from_rpm("ramp", &[1200.0, 2400.0], &[0.2], 0.0).unwrap(),
            SpeedProfile::from_rpm("ramp", &[2400.0, 600.0], &[0.5], 0.0).unwrap(),
            SpeedProfile::from_rpm("sinusoidal", &[2400.0, 2000.0], &[], 7.0).unwrap(),
            SpeedProfile::from_rpm("table", &[100.0, 3000.0, 50.0, 50.0], &[0.0, 0.1, 0.3, 0.4], 0.0).unwrap(),
        ];
        for p in &profiles {
            for k in 1..2000 {
                // each target from k: (k + fraction) mesh angles
                let theta = (k as f64 + 0.37) * 2.0 * PI / 25.0;
                let t = p.time_at(theta);
                assert!(rel(p.theta(t), theta) < 1e-12, "{p:?} k = {k}: {} vs {theta}", p.theta(t));
            }
        }
    }

    #[test]
    fn rates_are_derivatives() {
        let p = SpeedProfile::from_rpm("sinusoidal", &[2400.0, 240.0], &[], 2.0).unwrap();
        let h = 1e-6;
        for t in [0.01, 0.1, 0.33] {
            let d = (p.theta(t + h) - p.theta(t - h)) / (2.0 * h);
            assert!(rel(d, p.omega(t)) < 1e-8);
            let dd = (p.omega(t + h) - p.omega(t - h)) / (2.0 * h);
            assert!((dd - p.omega_dot(t)).abs() < 1e-6 * p.omega_dot(0.0).abs());
        }
    }

    #[test]
    fn bad_profiles_name_their_parameter() {
        let cases: [(&str, &[f64], &[f64], f64, &str); 9] = [
            ("constant", &[0.0], &[], 0.0, "rpm = 0.0"),
            ("constant", &[f64::NAN], &[], 0.0, "rpm = nan"),
            ("ramp", &[600.0, -1.0], &[1.0], 0.0, "end_rpm = -1.0"),
            ("ramp", &[600.0, 900.0], &[0.0], 0.0, "duration = 0.0"),
            ("sinusoidal", &[2400.0, 2400.0], &[], 1.0, "amplitude_rpm = 2400.0"),
            ("sinusoidal", &[2400.0, 24.0], &[], f64::INFINITY, "frequency = inf"),
            ("table", &[600.0, 900.0], &[0.0, 0.0], 0.0, "times = 0.0"),
            ("table", &[600.0, 0.0], &[0.0, 1.0], 0.0, "rpm = 0.0"),
            ("table", &[600.0], &[0.5], 0.0, "times = 0.5"),
        ];
        for (kind, rpm, times, f, start) in cases {
            let e = SpeedProfile::from_rpm(kind, rpm, times, f).unwrap_err().to_string();
            assert!(e.starts_with(start) && e.contains("out of range"), "{e}");
        }
        assert!(SpeedProfile::from_rpm("spiral", &[1.0], &[], 0.0).unwrap_err().to_string().starts_with("kind = 'spiral'"));
    }

    #[test]
    fn constant_speed_matches_the_system_conversion() {
        let p = SpeedProfile::from_rpm("constant", &[2400.0], &[], 0.0).unwrap();
        assert_eq!(p.omega(1.0), 2400.0 * 2.0 * PI / 60.0);
        assert!(p.kinks().is_empty());
    }
}
