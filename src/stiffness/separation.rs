//! No-load separations of the tooth pairs along the line of action (docs/real_gears.md §2-4).
//!
//! A pair's separation e is how far its flanks stand apart, along the line of action, when
//! the gears sit at their nominal angles without load: e > 0 is a gap. It is the sum of a
//! rigid part, which depends on which teeth mesh (pitch deviations; runout is added by the
//! caller, as it depends on the gears' angles), and a flank part, which depends on where
//! along the two flanks the contact is (tip and root relief, profile deviations).

use super::geometry::PairGeometry;
use crate::trig::sin_cos4;
use crate::error::{GearError, Result, real};
use crate::options::options;

options! {
    /// How a relief grows from its start to its end (docs/real_gears.md §3).
    pub enum ReliefShape as "shape" {
        /// Amount proportional to the distance from the start of the relief.
        Linear = "linear",
        /// Amount proportional to the square of that distance.
        Parabolic = "parabolic",
    }
}

/// Tip and root relief of one gear: amounts (m, along the profile normal = the line of
/// action) and the lengths of the contact path they cover (m, along the line of action).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Modification {
    pub tip_relief: f64,
    pub tip_relief_length: f64,
    pub root_relief: f64,
    pub root_relief_length: f64,
    pub shape: ReliefShape,
}

impl Modification {
    pub const NONE: Modification = Modification {
        tip_relief: 0.0,
        tip_relief_length: 0.0,
        root_relief: 0.0,
        root_relief_length: 0.0,
        shape: ReliefShape::Linear,
    };

    pub fn is_none(&self) -> bool {
        self.tip_relief == 0.0 && self.root_relief == 0.0
    }

    /// Ranges of one gear's modification alone (amounts and lengths >= 0, a length for every
    /// amount); `check_on` adds the ones that need the pair.
    pub fn validate(&self) -> Result<()> {
        let fields = [
            ("tip_relief", self.tip_relief),
            ("tip_relief_length", self.tip_relief_length),
            ("root_relief", self.root_relief),
            ("root_relief_length", self.root_relief_length),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v >= 0.0) {
                return Err(GearError::parameter(name, v, "a finite number >= 0 (m)"));
            }
        }
        for (amount, name, length) in [
            (self.tip_relief, "tip_relief_length", self.tip_relief_length),
            (self.root_relief, "root_relief_length", self.root_relief_length),
        ] {
            if amount > 0.0 && length == 0.0 {
                return Err(GearError::parameter(
                    name,
                    length,
                    format!("> 0 (m) when the relief amount is {} m: a relief needs the length it covers", real(amount)),
                ));
            }
        }
        Ok(())
    }

    /// Amounts far above any real relief (more than 5 % of the module, about 100 um on a
    /// 2 mm module where 5-30 um is usual), most likely mm given for m.
    pub fn implausible(&self, module: f64) -> Vec<String> {
        [("tip_relief", self.tip_relief), ("root_relief", self.root_relief)]
            .into_iter()
            .filter_map(|(name, v)| implausible_relief(name, v, module))
            .collect()
    }

    /// The ranges that need the pair: tip and root relief together cover at most the path of
    /// contact g_alpha (they would overlap otherwise). The message names the length that is
    /// set, or both with their values.
    pub fn check_on(&self, gear: &str, path: f64) -> Result<()> {
        self.validate()?;
        let (tip, root) = (self.tip_relief_length, self.root_relief_length);
        let total = tip + root;
        if total > path * (1.0 + 1e-12) {
            let (name, value) = match (tip > 0.0, root > 0.0) {
                (true, false) => ("tip_relief_length", real(tip)),
                (false, true) => ("root_relief_length", real(root)),
                _ => ("tip_relief_length + root_relief_length", format!("{} + {} = {}", real(tip), real(root), real(total))),
            };
            return Err(GearError::Parameter {
                name,
                value,
                expected: format!(
                    "at most the path of contact g_alpha = {} m of this pair ({gear}: relief lengths are measured along the line of action)",
                    real(path)
                ),
            });
        }
        Ok(())
    }

    /// Relief amount and its derivative at distance `x` (m) into the relieved stretch of
    /// `length`: amount (x / length)^n. Not clipped: the caller decides whether the stretch
    /// is reached (`Separation::relief_mask`), and its far end is always an end of the path of
    /// contact, which a pair never passes.
    #[inline]
    fn ramp(amount: f64, length: f64, x: f64, shape: ReliefShape) -> (f64, f64) {
        let q = x / length;
        match shape {
            ReliefShape::Linear => (amount * q, amount / length),
            ReliefShape::Parabolic => (amount * q * q, 2.0 * amount * q / length),
        }
    }
}

/// Per-tooth manufacturing deviations of one gear (docs/manufacturing_errors.md), in m.
#[derive(Debug, Clone, PartialEq)]
pub struct ToothTable {
    /// f_Halpha,k: profile slope deviation over the roll range, deviation f_H (s_hat - s_hat_P).
    pub profile_slope: Vec<f64>,
    /// f_falpha,k: peak-to-valley of the sinusoidal profile form deviation.
    pub profile_form: Vec<f64>,
    /// Phase of the form deviation (rad).
    pub form_phase: Vec<f64>,
    /// Cycles of the form deviation over the roll range.
    pub form_cycles: f64,
    /// P_k: cumulative pitch deviation of flank k along the reference circle (m).
    pub pitch_position: Vec<f64>,
    /// Eccentricity e_c (m, half the radial runout F_r) and its phase (rad).
    pub runout: f64,
    pub runout_phase: f64,
}

impl ToothTable {
    /// Every array has one value per tooth and every value is finite.
    pub fn check(&self, teeth: u32) -> Result<()> {
        for (name, v) in [
            ("profile_slope", &self.profile_slope),
            ("profile_form", &self.profile_form),
            ("form_phase", &self.form_phase),
            ("pitch_position", &self.pitch_position),
        ] {
            if v.len() != teeth as usize {
                return Err(GearError::count(name, v.len(), format!("one value per tooth ({teeth})")));
            }
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(GearError::parameter(name, *x, "finite values (m or rad)"));
            }
        }
        for (name, v) in [("form_cycles", self.form_cycles), ("runout", self.runout), ("runout_phase", self.runout_phase)] {
            if !v.is_finite() {
                return Err(GearError::parameter(name, v, "a finite number"));
            }
        }
        Ok(())
    }

    /// Deviations far above any real gear's, most likely mm or um given for m: profile
    /// deviations above 5 % of the module (ISO 1328 grade 11 allows about 2 % on a 2 mm
    /// module), pitch positions or runout above half the module (grade 11's cumulative pitch
    /// on a 50 mm gear is 7 % of it).
    pub fn implausible(&self, module: f64) -> Vec<String> {
        let largest = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut out = Vec::new();
        for (name, v, share) in [
            ("profile_slope", largest(&self.profile_slope), 0.05),
            ("profile_form", largest(&self.profile_form), 0.05),
            ("pitch_position", largest(&self.pitch_position), 0.5),
            ("runout", self.runout.abs(), 0.5),
        ] {
            if v > share * module {
                out.push(format!(
                    "{name} reaches {} m, more than {} % of the module ({} m): tooth errors are micrometres (1e-6 m); were they given in mm or um?",
                    real(v),
                    share * 100.0,
                    real(module)
                ));
            }
        }
        out
    }
}

/// The per-tooth constants of one strip's profile deviations (`Separation::strip_profile`):
/// each gear's slope deviation f_H (m), form half-amplitude f_f / 2 (m) and the sin and cos
/// of the fixed angle its form sinusoid is turned by from slot 0's. Zero for ideal teeth.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StripProfile {
    slope_p: f64,
    amp_p: f64,
    sin_p: f64,
    cos_p: f64,
    slope_w: f64,
    amp_w: f64,
    sin_w: f64,
    cos_w: f64,
}

/// One gear's tooth surfaces: its modification and, if any, its deviations.
#[derive(Debug, Clone, PartialEq)]
pub struct GearSurface {
    pub modification: Modification,
    pub errors: Option<ToothTable>,
}

impl GearSurface {
    pub const IDEAL: GearSurface = GearSurface { modification: Modification::NONE, errors: None };

    pub fn is_ideal(&self) -> bool {
        self.modification.is_none() && self.errors.is_none()
    }
}

/// The separations of every pair of a gear pair with modified or erroneous teeth.
#[derive(Debug, Clone, PartialEq)]
pub struct Separation {
    pub pinion: GearSurface,
    pub wheel: GearSurface,
    /// Start and end of active contact, pitch point (m from N1) and the path g_alpha.
    s_a: f64,
    s_d: f64,
    path: f64,
    /// Pitch point in each gear's normalised roll position (the profile slope's pivot).
    pivot_pinion: f64,
    pivot_wheel: f64,
    /// cos alpha_0: reference-circle arcs (pitch deviations) projected onto the line.
    cos_pressure: f64,
}

impl Separation {
    /// Checks both surfaces against the pair (relief lengths, array lengths) and builds the
    /// separation; `None` for ideal teeth.
    pub fn new(g: &PairGeometry, pinion: GearSurface, wheel: GearSurface) -> Result<Option<Separation>> {
        let path = g.contact_end - g.contact_start;
        pinion.modification.check_on("pinion", path)?;
        wheel.modification.check_on("wheel", path)?;
        if let Some(t) = &pinion.errors {
            t.check(g.pinion.spec.teeth)?;
        }
        if let Some(t) = &wheel.errors {
            t.check(g.wheel.spec.teeth)?;
        }
        if pinion.is_ideal() && wheel.is_ideal() {
            return Ok(None);
        }
        let s_p = g.pitch_point();
        Ok(Some(Separation {
            pinion,
            wheel,
            s_a: g.contact_start,
            s_d: g.contact_end,
            path,
            pivot_pinion: (s_p - g.contact_start) / path,
            pivot_wheel: (g.contact_end - s_p) / path,
            cos_pressure: g.pinion.spec.pressure_angle.cos(),
        }))
    }

    /// Rigid part of the pair holding pinion tooth `tp` and wheel tooth `tw` (m): a pinion
    /// flank ahead of its nominal place (P > 0: the pitch before it is long) stands behind,
    /// a gap; a wheel flank so displaced comes towards the pinion flank.
    #[inline]
    pub fn rigid(&self, tp: usize, tw: usize) -> f64 {
        let p = self.pinion.errors.as_ref().map_or(0.0, |t| t.pitch_position[tp]);
        let w = self.wheel.errors.as_ref().map_or(0.0, |t| t.pitch_position[tw]);
        self.cos_pressure * (p - w)
    }

    /// Runout of both gears at nominal pinion angle `theta` (rad) with ratio rho = Z1/Z2:
    /// the separation common to every pair (m) and its derivative in theta (m/rad), as
    /// `sinusoids` gives it.
    pub fn runout(&self, theta: f64, rho: f64) -> (f64, f64) {
        self.sinusoids(self.s_a, theta, rho).1
    }

    /// Which reliefs a contact at s (m from N1) lies in: bit 0 pinion tip, 1 pinion root, 2
    /// wheel tip, 3 wheel root. A smooth stretch of the integration locks this mask at its
    /// midpoint, as it locks the pairs in contact: evaluated at a stretch's ends, where a
    /// relief starts, round-off would put the pair on either side of the kink, and the
    /// integrator's error estimate would see a jump in the slope.
    #[inline]
    pub fn relief_mask(&self, s: f64) -> u8 {
        let (p, w) = (&self.pinion.modification, &self.wheel.modification);
        let mut mask = 0;
        if p.tip_relief > 0.0 && s > self.s_d - p.tip_relief_length {
            mask |= 1;
        }
        if p.root_relief > 0.0 && s < self.s_a + p.root_relief_length {
            mask |= 2;
        }
        if w.tip_relief > 0.0 && s < self.s_a + w.tip_relief_length {
            mask |= 4;
        }
        if w.root_relief > 0.0 && s > self.s_d - w.root_relief_length {
            mask |= 8;
        }
        mask
    }

    /// Relief of both gears at contact position s (m from N1), for the reliefs in `mask`:
    /// the amount removed (m, a gap) and its derivative in s.
    #[inline(always)]
    pub fn relief_in(&self, s: f64, mask: u8) -> (f64, f64) {
        let (p, w) = (&self.pinion.modification, &self.wheel.modification);
        let (mut e, mut de) = (0.0, 0.0);
        // pinion tip at s_D, pinion root (start of active profile) at s_A; the wheel's mirrored
        if mask & 1 != 0 {
            let (a, da) = Modification::ramp(p.tip_relief, p.tip_relief_length, s - (self.s_d - p.tip_relief_length), p.shape);
            e += a;
            de += da;
        }
        if mask & 2 != 0 {
            let (a, da) = Modification::ramp(p.root_relief, p.root_relief_length, self.s_a + p.root_relief_length - s, p.shape);
            e += a;
            de -= da;
        }
        if mask & 4 != 0 {
            let (a, da) = Modification::ramp(w.tip_relief, w.tip_relief_length, self.s_a + w.tip_relief_length - s, w.shape);
            e += a;
            de -= da;
        }
        if mask & 8 != 0 {
            let (a, da) = Modification::ramp(w.root_relief, w.root_relief_length, s - (self.s_d - w.root_relief_length), w.shape);
            e += a;
            de += da;
        }
        (e, de)
    }

    /// Relief of both gears at contact position s, clamped to the path of contact.
    pub fn relief(&self, s: f64) -> (f64, f64) {
        let s = s.clamp(self.s_a, self.s_d);
        self.relief_in(s, self.relief_mask(s))
    }

    /// Flank part of the drive-side separation (m) and its derivative in s, for pinion tooth
    /// `tp` and wheel tooth `tw` in contact at s (clamped to the path of contact): `flank_at`
    /// for one strip, the computation the dynamics run.
    pub fn flank(&self, tp: usize, tw: usize, s: f64) -> (f64, f64) {
        let s = s.clamp(self.s_a, self.s_d);
        let (phases, _) = self.sinusoids(s, 0.0, 1.0);
        self.flank_at(&self.strip_profile(tp, tw, 0, 0.0), s, &phases, self.relief_in(s, self.relief_mask(s)))
    }

    /// The profile deviations of the strip of pair slot `slot` (its contact `slot` base
    /// pitches `pitch` (m) beyond slot 0's) with pinion tooth `tp` and wheel tooth `tw`, for
    /// `flank_at`.
    pub fn strip_profile(&self, tp: usize, tw: usize, slot: usize, pitch: f64) -> StripProfile {
        let offset = slot as f64 * pitch / self.path;
        let mut out = StripProfile::default();
        if let Some(t) = &self.pinion.errors {
            let c = std::f64::consts::TAU * t.form_cycles * offset + t.form_phase[tp];
            (out.sin_p, out.cos_p) = c.sin_cos();
            (out.slope_p, out.amp_p) = (t.profile_slope[tp], 0.5 * t.profile_form[tp]);
        }
        if let Some(t) = &self.wheel.errors {
            let c = -std::f64::consts::TAU * t.form_cycles * offset + t.form_phase[tw];
            (out.sin_w, out.cos_w) = c.sin_cos();
            (out.slope_w, out.amp_w) = (t.profile_slope[tw], 0.5 * t.profile_form[tw]);
        }
        out
    }

    /// The sinusoids of both gears' deviations at one instant, the four sin_cos in one call
    /// (`trig::sin_cos4`): the form sinusoids' phases of pair slot 0 in contact at `s0` (m
    /// from N1), for `flank_at` ((sin, cos) of 2 pi cycles s_hat on the pinion, then on the
    /// wheel), and the runout at nominal pinion angle `theta` (rad) with rho = Z1 / Z2, as
    /// `runout` gives it.
    #[inline(always)]
    pub fn sinusoids(&self, s0: f64, theta: f64, rho: f64) -> ([f64; 4], (f64, f64)) {
        let inv = 1.0 / self.path;
        let (p, w) = (self.pinion.errors.as_ref(), self.wheel.errors.as_ref());
        if p.is_none() && w.is_none() {
            // modifications only: flank_at reads no phase
            return ([0.0, 1.0, 0.0, 1.0], (0.0, 0.0));
        }
        let mut x = [0.0; 4];
        if let Some(t) = p {
            x[0] = std::f64::consts::TAU * t.form_cycles * (s0 - self.s_a) * inv;
            x[2] = theta + t.runout_phase;
        }
        if let Some(t) = w {
            x[1] = std::f64::consts::TAU * t.form_cycles * (self.s_d - s0) * inv;
            x[3] = rho * theta + t.runout_phase;
        }
        let (sin, cos) = sin_cos4(x);
        let (ep, ew) = (p.map_or(0.0, |t| t.runout), w.map_or(0.0, |t| t.runout));
        let runout = (ep * sin[2] + ew * sin[3], ep * cos[2] + ew * cos[3] * rho);
        ([sin[0], cos[0], sin[1], cos[1]], runout)
    }

    /// The flank part of the separation of one strip, for the reliefs `(q, dq)` (`relief_in`)
    /// already evaluated: the profile deviations of both teeth, f_H (s_hat - s_hat_P) +
    /// (f_f / 2) sin(2 pi cycles s_hat + phase_k), with the form sinusoids turned from slot
    /// 0's phases (`sinusoids`) by the strip's fixed angle (`strip_profile`):
    /// sin(a + c) = sin a cos c + cos a sin c, so one sin_cos per gear serves every strip.
    #[inline]
    pub fn flank_at(&self, strip: &StripProfile, s: f64, phases: &[f64; 4], relief: (f64, f64)) -> (f64, f64) {
        let (mut e, mut de) = relief;
        let inv = 1.0 / self.path;
        if let Some(t) = &self.pinion.errors {
            let w = std::f64::consts::TAU * t.form_cycles;
            let sin = phases[0] * strip.cos_p + phases[1] * strip.sin_p;
            let cos = phases[1] * strip.cos_p - phases[0] * strip.sin_p;
            let s_hat = (s - self.s_a) * inv;
            e -= strip.slope_p * (s_hat - self.pivot_pinion) + strip.amp_p * sin;
            de -= (strip.slope_p + strip.amp_p * w * cos) * inv;
        }
        if let Some(t) = &self.wheel.errors {
            let w = std::f64::consts::TAU * t.form_cycles;
            let sin = phases[2] * strip.cos_w + phases[3] * strip.sin_w;
            let cos = phases[3] * strip.cos_w - phases[2] * strip.sin_w;
            let s_hat = (self.s_d - s) * inv;
            e -= strip.slope_w * (s_hat - self.pivot_wheel) + strip.amp_w * sin;
            de += (strip.slope_w + strip.amp_w * w * cos) * inv;
        }
        (e, de)
    }

    /// Positions along the line of action (m from N1) where the separation has a kink: the
    /// starts of the reliefs.
    pub fn kinks(&self) -> Vec<f64> {
        let (p, w) = (&self.pinion.modification, &self.wheel.modification);
        let mut out = Vec::new();
        if p.tip_relief > 0.0 {
            out.push(self.s_d - p.tip_relief_length);
        }
        if p.root_relief > 0.0 {
            out.push(self.s_a + p.root_relief_length);
        }
        if w.tip_relief > 0.0 {
            out.push(self.s_a + w.tip_relief_length);
        }
        if w.root_relief > 0.0 {
            out.push(self.s_d - w.root_relief_length);
        }
        out
    }
}

/// Quasi-static deflection delta (m) of pairs with stiffnesses `k` (N/m) and separations `e`
/// (m) under a force `force` (N): the root of sum k_i max(delta - e_i, 0) = force, found
/// exactly by taking the pairs in order of separation (docs/real_gears.md §5). Infinite when
/// no pair has stiffness.
pub fn static_deflection(k: &[f64], e: &[f64], force: f64) -> f64 {
    let mut order: Vec<usize> = (0..k.len()).filter(|&i| k[i] > 0.0).collect();
    order.sort_by(|&a, &b| e[a].total_cmp(&e[b]));
    let (mut ks, mut kes) = (0.0, 0.0);
    for (m, &i) in order.iter().enumerate() {
        ks += k[i];
        kes += k[i] * e[i];
        let delta = (force + kes) / ks;
        match order.get(m + 1) {
            Some(&next) if delta > e[next] => continue,
            _ => return delta,
        }
    }
    f64::INFINITY
}

/// A relief amount `v` (m), given as `name`, of more than 5 % of the module (about 100 um on a
/// 2 mm module, where 5-30 um is usual): most likely mm given for m.
pub fn implausible_relief(name: &str, v: f64, module: f64) -> Option<String> {
    (v > 0.05 * module).then(|| {
        format!(
            "{name} = {} m is more than 5 % of the module ({} m): relief amounts are micrometres (1e-6 m); was it given in mm?",
            real(v),
            real(module)
        )
    })
}

#[cfg(test)]
#[path = "separation_tests.rs"]
mod tests;
