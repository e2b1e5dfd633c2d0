//! Reproducible per-tooth manufacturing errors of one gear: profile slope, profile form,
//! pitch and runout, drawn from the counter-based generator of `random` or given per tooth
//! (docs/manufacturing_errors.md §4). Standard variates are drawn independent of the
//! amplitudes and scaled once (common random numbers).

use super::geometry::check_teeth;
use super::iso1328::{self, Iso1328};
use super::random::{normal, quantity, random_bits, truncated_normal, uniform};
use crate::error::{GearError, Result, real};
use std::f64::consts::TAU;

/// One amplitude of `ToothErrors`: a tolerance from which per-tooth values are drawn, or the
/// per-tooth values themselves (m).
#[derive(Debug, Clone, PartialEq)]
pub enum Amplitude {
    Tolerance(f64),
    Values(Vec<f64>),
}

/// The runout: a tolerance F_r from which the eccentricity and its phase are drawn, or the
/// runout F_r (= 2 e_c, m) with its phase (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Runout {
    Tolerance(f64),
    Exact { runout: f64, phase: f64 },
}

/// Where the amplitudes come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    Amplitudes { profile_slope: Amplitude, profile_form: Amplitude, single_pitch: Amplitude, runout: Runout },
    /// The ISO 1328-1:2013 tolerances of the gear the errors are attached to.
    Iso1328 { grade: u8, rounded: bool },
}

/// The manufacturing errors of one gear, before a gear gives them a tooth count.
#[derive(Debug, Clone, PartialEq)]
pub struct ToothErrors {
    pub source: Source,
    pub seed: u64,
}

/// Per-tooth errors of one gear (m, rad), tooth k in entry order (docs/geometry.md §6).
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorTable {
    /// f_Halpha,k: the profile deviation is f_Halpha,k (s_hat - s_hat_P) over the roll range
    /// s_hat in [0, 1], root to tip; positive is plus material.
    pub profile_slope: Vec<f64>,
    /// f_falpha,k >= 0: peak-to-valley of the form term (f_falpha,k/2) sin(2 pi n_c s_hat + phi_k).
    pub profile_form: Vec<f64>,
    /// phi_k in [0, 2 pi).
    pub form_phase: Vec<f64>,
    /// n_c, the form term's cycles over the roll range.
    pub form_cycles: f64,
    /// f_pt,k: deviation of the pitch from flank k - 1 to flank k (f_pt,0 closes from flank
    /// Z - 1); the values sum to 0.
    pub single_pitch: Vec<f64>,
    /// P_k: position of flank k along the reference circle from nominal, relative to flank 0
    /// (P_0 = 0); the running sum of `single_pitch`.
    pub pitch_position: Vec<f64>,
    /// e_c, the eccentricity (half the radial runout F_r).
    pub runout: f64,
    /// psi in [0, 2 pi): the eccentricity's projection on the line of action is e_c sin(theta + psi).
    pub runout_phase: f64,
    /// The ISO tolerances used, for `Source::Iso1328`.
    pub tolerances: Option<Iso1328>,
}

/// The valid seeds, as the messages state them.
pub const SEED_RANGE: &str = "an integer 0 <= seed <= 18446744073709551615 (2**64 - 1)";

/// A seed as the generator takes it; `value` is the integer the user gave.
pub fn check_seed(value: i128) -> Result<u64> {
    u64::try_from(value).map_err(|_| GearError::count("seed", value, SEED_RANGE))
}

fn check_tolerance(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(GearError::parameter(name, v, "a finite tolerance >= 0 (m)")) }
}

fn check_values(name: &'static str, values: &[f64], non_negative: bool) -> Result<()> {
    if values.is_empty() {
        return Err(GearError::count(name, "0 values", "a tolerance or one value per tooth"));
    }
    let what = if non_negative { "finite per-tooth amplitudes >= 0 (m)" } else { "finite per-tooth values (m)" };
    match values.iter().position(|&v| !(v.is_finite() && (!non_negative || v >= 0.0))) {
        Some(k) => Err(GearError::parameter(name, values[k], format!("{what} (tooth {k} is not)"))),
        None => Ok(()),
    }
}

fn check_amplitude(name: &'static str, a: &Amplitude, non_negative: bool) -> Result<()> {
    match a {
        Amplitude::Tolerance(t) => check_tolerance(name, *t),
        Amplitude::Values(v) => check_values(name, v, non_negative),
    }
}

fn check_length(name: &'static str, values: &[f64], teeth: usize) -> Result<()> {
    if values.len() == teeth {
        Ok(())
    } else {
        Err(GearError::count(name, format!("{} values", values.len()), format!("one value per tooth, {teeth} for this gear")))
    }
}

/// A gear index as the generator takes it.
pub fn check_gear_index(value: i64) -> Result<u64> {
    u64::try_from(value).map_err(|_| GearError::count("gear_index", value, "an integer >= 0 (0 for the pinion, 1 for the wheel)"))
}

impl Amplitude {
    fn is_zero(&self) -> bool {
        matches!(self, Amplitude::Tolerance(t) if *t == 0.0)
    }

    fn shown(&self) -> String {
        match self {
            Amplitude::Tolerance(t) => real(*t),
            Amplitude::Values(v) => format!("{} values", v.len()),
        }
    }
}

impl ToothErrors {
    /// From the fields of the Python `ToothErrors`: drawn from the amplitudes, or with a
    /// `grade` from the ISO 1328-1:2013 tolerances of the gear, when every amplitude must be 0
    /// (the tolerances set them all). Every range is checked.
    pub fn new(
        amplitudes: [Amplitude; 3],
        runout: Runout,
        grade: Option<i64>,
        rounded: bool,
        seed: i128,
    ) -> Result<Self> {
        let seed = check_seed(seed)?;
        let [profile_slope, profile_form, single_pitch] = amplitudes;
        let source = match grade {
            None => Source::Amplitudes { profile_slope, profile_form, single_pitch, runout },
            Some(g) => {
                let grade = iso1328::check_grade(g)?;
                let why = format!("0 when grade = {g} is given (the ISO 1328-1:2013 tolerances set every amplitude)");
                for (name, a) in [("profile_slope", &profile_slope), ("profile_form", &profile_form), ("single_pitch", &single_pitch)] {
                    if !a.is_zero() {
                        return Err(GearError::count(name, a.shown(), why));
                    }
                }
                if runout != Runout::Tolerance(0.0) {
                    let shown = match runout {
                        Runout::Tolerance(t) => real(t),
                        Runout::Exact { runout, phase } => format!("({}, {})", real(runout), real(phase)),
                    };
                    return Err(GearError::count("runout", shown, why));
                }
                Source::Iso1328 { grade, rounded }
            }
        };
        let errors = ToothErrors { source, seed };
        errors.validate()?;
        Ok(errors)
    }

    /// Checks every amplitude's range (lengths need the gear: `table`).
    pub fn validate(&self) -> Result<()> {
        let Source::Amplitudes { profile_slope, profile_form, single_pitch, runout } = &self.source else {
            return Ok(()); // the grade was checked when the source was built
        };
        check_amplitude("profile_slope", profile_slope, false)?;
        check_amplitude("profile_form", profile_form, true)?;
        check_amplitude("single_pitch", single_pitch, false)?;
        match *runout {
            Runout::Tolerance(t) => check_tolerance("runout", t),
            Runout::Exact { runout, phase } => {
                if !(runout.is_finite() && runout >= 0.0) {
                    return Err(GearError::parameter("runout", runout, "a finite runout F_r >= 0 (m) in (runout, phase)"));
                }
                if !phase.is_finite() {
                    return Err(GearError::parameter("runout phase", phase, "a finite angle (rad) in (runout, phase)"));
                }
                Ok(())
            }
        }
    }

    /// The per-tooth errors on a gear of `teeth` teeth, `module` and `face_width` (m; both
    /// read only by `Source::Iso1328`), `gear` its index in the pair (0 pinion, 1 wheel), so
    /// that one seed on both gears draws independent errors.
    pub fn table(&self, teeth: i64, module: f64, face_width: f64, gear: u64) -> Result<ErrorTable> {
        self.validate()?;
        let z = check_teeth(teeth)? as usize;
        let (slope, form, pitch, runout, bound, tolerances) = match &self.source {
            Source::Amplitudes { profile_slope, profile_form, single_pitch, runout } => {
                (profile_slope.clone(), profile_form.clone(), single_pitch.clone(), *runout, None, None)
            }
            Source::Iso1328 { grade, rounded } => {
                let t = iso1328::tolerances(teeth, module, face_width, 0.0, *grade as i64, *rounded)?;
                (
                    Amplitude::Tolerance(t.profile_slope),
                    Amplitude::Tolerance(t.profile_form),
                    Amplitude::Tolerance(t.single_pitch),
                    Runout::Tolerance(t.runout),
                    Some(t.total_pitch),
                    Some(t),
                )
            }
        };
        for (name, a) in [("profile_slope", &slope), ("profile_form", &form), ("single_pitch", &pitch)] {
            if let Amplitude::Values(v) = a {
                check_length(name, v, z)?;
            }
        }
        let draw = |quantity: u64, index: usize| random_bits(self.seed, gear, quantity, index as u64);
        let profile_slope = match slope {
            Amplitude::Values(v) => v,
            Amplitude::Tolerance(t) => {
                let setting = 2.0 * uniform(draw(quantity::SLOPE_SETTING, 0)) - 1.0;
                (0..z).map(|k| t * (0.5 * setting + normal(draw(quantity::SLOPE, k)) / 6.0).clamp(-1.0, 1.0)).collect()
            }
        };
        let profile_form = match form {
            Amplitude::Values(v) => v,
            Amplitude::Tolerance(t) => (0..z).map(|k| t * (0.5 + normal(draw(quantity::FORM, k)) / 6.0).clamp(0.0, 1.0)).collect(),
        };
        let form_phase = (0..z).map(|k| TAU * uniform(draw(quantity::FORM_PHASE, k))).collect();
        let (single_pitch, pitch_position) = match pitch {
            Amplitude::Values(v) => measured_pitch(v),
            Amplitude::Tolerance(t) => drawn_pitch((0..z).map(|k| truncated_normal(draw(quantity::PITCH, k))).collect(), t, bound),
        };
        let (runout, runout_phase) = match runout {
            Runout::Exact { runout, phase } => (0.5 * runout, phase),
            Runout::Tolerance(t) => (0.5 * t * (0.5 + 0.5 * uniform(draw(quantity::RUNOUT, 0))), TAU * uniform(draw(quantity::RUNOUT_PHASE, 0))),
        };
        Ok(ErrorTable {
            profile_slope,
            profile_form,
            form_phase,
            // PHM-BGU's rule of thumb (genSurfQualityErrs.m), docs §4.3
            form_cycles: if z >= 20 { 3.5 } else { 2.5 },
            single_pitch,
            pitch_position,
            runout,
            runout_phase,
            tolerances,
        })
    }
}

/// The mean of `v`, summed in tooth order.
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// P_0 = 0, P_k = P_(k-1) + f_k.
fn running_sum(f: &[f64]) -> Vec<f64> {
    let mut p = Vec::with_capacity(f.len());
    let mut acc = 0.0;
    p.push(acc);
    for &step in &f[1..] {
        acc += step;
        p.push(acc);
    }
    p
}

/// Given single pitch deviations: closed by removing their mean (the pitches of a gear add up
/// to its circumference; metrology refers them to the mean pitch), then accumulated.
fn measured_pitch(mut f: Vec<f64>) -> (Vec<f64>, Vec<f64>) {
    let m = mean(&f);
    f.iter_mut().for_each(|x| *x -= m);
    let p = running_sum(&f);
    (f, p)
}

/// Drawn single pitch deviations (docs §4.4): truncated normals z_k with sigma = f_pT/3,
/// closed, shrunk so that no |f_pt,k| exceeds f_pT, accumulated, and shrunk again so that the
/// range of positions stays within F_pT when `bound` gives it. The shape is built from the
/// standard variates alone and scaled once, so tables of different classes are proportional.
fn drawn_pitch(z: Vec<f64>, single: f64, bound: Option<f64>) -> (Vec<f64>, Vec<f64>) {
    let mut g: Vec<f64> = z.iter().map(|z| z / 3.0).collect();
    let m = mean(&g);
    g.iter_mut().for_each(|x| *x -= m);
    let largest = g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if largest > 1.0 {
        g.iter_mut().for_each(|x| *x /= largest);
    }
    let q = running_sum(&g);
    let range = q.iter().fold(f64::NEG_INFINITY, |a, &x| a.max(x)) - q.iter().fold(f64::INFINITY, |a, &x| a.min(x));
    let scale = match bound {
        Some(total) if single * range > total => total / range,
        _ => single,
    };
    (g.iter().map(|x| scale * x).collect(), q.iter().map(|x| scale * x).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn amplitudes(slope: f64, form: f64, pitch: f64, runout: f64) -> ToothErrors {
        let a = Amplitude::Tolerance;
        ToothErrors {
            source: Source::Amplitudes { profile_slope: a(slope), profile_form: a(form), single_pitch: a(pitch), runout: Runout::Tolerance(runout) },
            seed: 7,
        }
    }

    #[test]
    fn drawn_tables_keep_their_bounds() {
        for seed in 0..40 {
            let iso = ToothErrors { source: Source::Iso1328 { grade: 6, rounded: true }, seed };
            let t = iso.table(25, 2e-3, 20e-3, 0).unwrap();
            let tol = t.tolerances.unwrap();
            let sum: f64 = t.single_pitch.iter().sum();
            let size: f64 = t.single_pitch.iter().map(|x| x.abs()).sum();
            assert!(sum.abs() <= 30.0 * f64::EPSILON * size, "{sum}");
            let (lo, hi) = t.pitch_position.iter().fold((0.0f64, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            assert!(hi - lo <= tol.total_pitch * (1.0 + 4.0 * f64::EPSILON));
            assert!(t.single_pitch.iter().all(|x| x.abs() <= tol.single_pitch * (1.0 + 2.0 * f64::EPSILON)));
            assert!(t.profile_slope.iter().all(|x| x.abs() <= tol.profile_slope));
            assert!(t.profile_form.iter().all(|&x| (0.0..=tol.profile_form).contains(&x)));
            assert!(t.runout >= tol.runout / 4.0 && t.runout <= tol.runout / 2.0);
            assert_eq!(t.pitch_position[0], 0.0);
        }
    }

    #[test]
    fn a_new_tooth_or_quantity_shifts_no_other_draw() {
        let e = amplitudes(1e-6, 2e-6, 3e-6, 4e-6);
        let (a, b) = (e.table(25, 2e-3, 0.02, 0).unwrap(), e.table(30, 2e-3, 0.02, 0).unwrap());
        assert_eq!(a.profile_slope[..], b.profile_slope[..25]);
        assert_eq!(a.profile_form[..], b.profile_form[..25]);
        assert_eq!((a.runout, a.runout_phase), (b.runout, b.runout_phase));
        // the same seed on the wheel (gear index 1) draws other errors
        assert_ne!(a.profile_slope, e.table(25, 2e-3, 0.02, 1).unwrap().profile_slope);
        // switching one amplitude off leaves the others' draws alone
        let no_form = amplitudes(1e-6, 0.0, 3e-6, 4e-6).table(25, 2e-3, 0.02, 0).unwrap();
        assert_eq!((no_form.profile_slope, no_form.pitch_position), (a.profile_slope, a.pitch_position));
    }

    #[test]
    fn given_values_are_kept_and_pitch_is_closed() {
        let f = vec![1e-6, -2e-6, 4e-6, 0.0, 0.0, 0.0];
        let e = ToothErrors {
            source: Source::Amplitudes {
                profile_slope: Amplitude::Values(vec![1e-6; 6]),
                profile_form: Amplitude::Values(vec![2e-6; 6]),
                single_pitch: Amplitude::Values(f),
                runout: Runout::Exact { runout: 3e-6, phase: 0.5 },
            },
            seed: 0,
        };
        let t = e.table(6, 2e-3, 0.02, 0).unwrap();
        assert_eq!((t.profile_slope, t.profile_form), (vec![1e-6; 6], vec![2e-6; 6]));
        assert_eq!((t.runout, t.runout_phase), (1.5e-6, 0.5));
        let mean = 0.5e-6;
        for (got, want) in t.single_pitch.iter().zip([1e-6 - mean, -2e-6 - mean, 4e-6 - mean, -mean, -mean, -mean]) {
            assert!((got - want).abs() <= 1e-21, "{got} {want}");
        }
        let err = e.table(7, 2e-3, 0.02, 0).unwrap_err().to_string();
        assert_eq!(err, "profile_slope = 6 values is out of range: one value per tooth, 7 for this gear");
    }

    #[test]
    fn bad_amplitudes_name_the_parameter() {
        let msg = |e: ToothErrors| e.validate().unwrap_err().to_string();
        assert_eq!(msg(amplitudes(-1e-6, 0.0, 0.0, 0.0)), "profile_slope = -1e-06 is out of range: a finite tolerance >= 0 (m)");
        assert_eq!(msg(amplitudes(0.0, 0.0, 0.0, f64::NAN)), "runout = nan is out of range: a finite tolerance >= 0 (m)");
        let mut e = amplitudes(0.0, 0.0, 0.0, 0.0);
        e.source = Source::Amplitudes {
            profile_slope: Amplitude::Tolerance(0.0),
            profile_form: Amplitude::Values(vec![1e-6, -1e-6]),
            single_pitch: Amplitude::Tolerance(0.0),
            runout: Runout::Tolerance(0.0),
        };
        assert_eq!(msg(e), "profile_form = -1e-06 is out of range: finite per-tooth amplitudes >= 0 (m) (tooth 1 is not)");
        assert_eq!(check_seed(-1).unwrap_err().to_string(), format!("seed = -1 is out of range: {SEED_RANGE}"));
        assert_eq!(check_seed(u64::MAX as i128), Ok(u64::MAX));
    }
}
