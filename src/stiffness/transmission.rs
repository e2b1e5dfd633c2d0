//! Loaded static transmission error (LSTE) of a gear pair with modified or erroneous teeth
//! (docs/real_gears.md §6-7).
//!
//! At each pinion angle of a uniform grid the pairs in contact are found as in
//! `mesh::mesh_stiffness` (same grid, same pair slots, same tooth numbering), each with its
//! single-pair stiffness k_i and its no-load separation e_i, and the quasi-static deflection
//! delta along the line of action solves sum_i k_i max(delta - e_i, 0) = F with F = T / r_b1
//! (`separation::static_deflection`). Rigid kinematics: the backlash is not part of delta.
//! A pair with a spall is two springs of that sum, its intact strip at e_i and its pit strip
//! at e_i plus the pit depth (docs/faults.md §6).

use super::faults::{Slices, gcd};
use super::geometry::PairGeometry;
use super::mesh::PairModel;
use super::separation::{GearSurface, Modification, Separation, implausible_relief, static_deflection};
use crate::error::{GearError, Result, general, real};

/// Tangential load per face width (N/m) above which a pinion torque is taken for a unit slip:
/// hardened steel spur gears carry up to about 2000 N/mm (2e6 N/m); 1e7 N/m is 5 times that
/// (a torque in N mm, for example). The dynamics' `motor_torque` check uses the same bound.
pub const LINE_LOAD_MAX: f64 = 1e7;

/// A warning when the pinion torque `torque` (N m), given as `name`, loads the teeth of `pair`
/// with more than `LINE_LOAD_MAX` of face width: most likely a torque in N mm.
pub fn implausible_torque(name: &str, torque: f64, pair: &PairGeometry) -> Option<String> {
    let width = pair.pinion.spec.face_width.min(pair.wheel.spec.face_width);
    let line_load = torque / (pair.pinion.base_radius * width);
    (line_load > LINE_LOAD_MAX).then(|| {
        format!(
            "{name} = {} N m loads the teeth with {} N/m of face width, above {} N/m (5 times what hardened steel \
             carries): is it in N mm? pass {}",
            real(torque),
            general(line_load, 3),
            general(LINE_LOAD_MAX, 6),
            general(torque * 1e-3, 6)
        )
    })
}

/// Largest points per mesh period, as `mesh_stiffness` allows.
pub const MAX_POINTS_PER_MESH: usize = 100_000;
/// Largest record: ten million positions, each with a few pairs' shares, positions and teeth
/// (about 1 GB), the largest output that still fits beside its Python copies.
pub const MAX_POSITIONS: usize = 10_000_000;

/// Checks the grid size: `points_per_mesh` in [2, 100000] and at most `MAX_POSITIONS` over
/// `periods` mesh periods (>= 1). Signed inputs, so a negative count from Python is named
/// as given.
pub fn check_points(points_per_mesh: i64, periods: i64) -> Result<(usize, usize)> {
    if !(2..=MAX_POINTS_PER_MESH as i64).contains(&points_per_mesh) {
        return Err(GearError::count(
            "points_per_mesh",
            points_per_mesh,
            format!("an integer, 2 <= points_per_mesh <= {MAX_POINTS_PER_MESH}"),
        ));
    }
    if periods < 1 {
        return Err(GearError::count("periods", periods, "an integer >= 1 (mesh periods)"));
    }
    let (npm, periods) = (points_per_mesh as usize, periods as usize);
    if npm.saturating_mul(periods) > MAX_POSITIONS {
        return Err(GearError::count(
            "points_per_mesh",
            npm,
            format!(
                "at most {} over {periods} mesh periods ({MAX_POSITIONS} positions in all: the record would not fit in memory)",
                MAX_POSITIONS / periods
            ),
        ));
    }
    Ok((npm, periods))
}

/// The mesh force F = T / r_b1 (N) of a pinion torque (N m, finite and >= 0: the drive flank
/// is loaded; a reversed torque loads the back flanks, which this solution does not model).
pub fn force_of(model: &PairModel, torque: f64) -> Result<f64> {
    if !(torque.is_finite() && torque >= 0.0) {
        return Err(GearError::parameter("torque", torque, "a finite number >= 0 (N m, on the pinion)"));
    }
    Ok(torque / model.geometry.pinion.base_radius)
}

/// The LSTE on a grid of pinion angles.
#[derive(Debug, Clone, PartialEq)]
pub struct TransmissionError {
    /// Pinion angle (rad), uniform from 0 (pinion tooth 0 and wheel tooth 0 entering), endpoint
    /// excluded.
    pub angle: Vec<f64>,
    /// Deflection along the line of action (m); NaN where no pair can carry load (`unloaded`):
    /// a fault left no tooth in contact, and no static deflection carries F there.
    pub te: Vec<f64>,
    /// Row-major (points, slots): the share of F that each slot's pair carries (0 out of
    /// contact or open). Slot j holds the pair that entered j mesh periods before the newest.
    pub load_share: Vec<f64>,
    /// Row-major (points, slots): contact position from N1 (m), 0 out of contact.
    pub contact_position: Vec<f64>,
    /// Row-major (points, slots): the pair's pinion and wheel tooth, -1 out of contact.
    pub pinion_tooth: Vec<i64>,
    pub wheel_tooth: Vec<i64>,
    /// Where no pair can carry load (K = 0).
    pub unloaded: Vec<bool>,
    pub slots: usize,
    /// F = T / r_b1 (N).
    pub force: f64,
}

/// (min, max, mean) over the finite values; NaN for all three when none is finite.
pub fn finite_stats(values: &[f64]) -> (f64, f64, f64) {
    let (mut lo, mut hi, mut sum, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
    for &x in values.iter().filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
        sum += x;
        n += 1;
    }
    if n == 0 { (f64::NAN, f64::NAN, f64::NAN) } else { (lo, hi, sum / n as f64) }
}

impl TransmissionError {
    /// The warning for positions where no pair can carry load, if any.
    pub fn unloaded_warning(&self) -> Option<String> {
        let count = self.unloaded.iter().filter(|&&u| u).count();
        let first = self.unloaded.iter().position(|&u| u)?;
        Some(format!(
            "the transmission error is undefined at {count} of {} positions (the first at pinion angle {:.4} rad): no \
             tooth pair is in contact there (a broken tooth, or a chip deeper than the overlap of contact), so no \
             static deflection carries the load; te is NaN and unloaded is True there, and peak_to_peak, mean, min \
             and max skip them (docs/faults.md §6)",
            self.te.len(),
            self.angle[first]
        ))
    }

    /// max - min over the loaded positions (m).
    pub fn peak_to_peak(&self) -> f64 {
        let (lo, hi, _) = finite_stats(&self.te);
        hi - lo
    }

    /// Mean over the loaded grid positions (m): a grid mean, not the time integral.
    pub fn mean(&self) -> f64 {
        finite_stats(&self.te).2
    }
}

/// Deflection at one position and each pair's share of the force written to `share`. At
/// F = 0 the shares are the limit F -> 0+: the pairs at the smallest separation, in
/// proportion to their stiffness.
fn solve_position(k: &[f64], e: &[f64], force: f64, share: &mut [f64]) -> f64 {
    let delta = static_deflection(k, e, force);
    share.iter_mut().for_each(|w| *w = 0.0);
    if !delta.is_finite() {
        return delta;
    }
    if force > 0.0 {
        for i in 0..k.len() {
            share[i] = k[i] * (delta - e[i]).max(0.0) / force;
        }
    } else {
        // compared with the smallest separation itself: delta = k e / k may be an ulp off it
        let least = (0..k.len()).filter(|&i| k[i] > 0.0).map(|i| e[i]).fold(f64::INFINITY, f64::min);
        let touching = |i: usize| k[i] > 0.0 && e[i] == least;
        let total: f64 = (0..k.len()).filter(|&i| touching(i)).map(|i| k[i]).sum();
        for i in (0..k.len()).filter(|&i| touching(i)) {
            share[i] = k[i] / total;
        }
    }
    delta
}

/// Deflection and shares at one position where pairs carry fault slices (docs/faults.md §6):
/// each slice is a spring of its own, the intact part at the pair's separation, the pit at
/// that plus its depth, and a pair carries the sum of its slices' loads. `springs` is scratch
/// (stiffness, separation, share) of twice the pairs' length.
fn solve_slices(k: &[f64], e: &[f64], slices: &[Slices], force: f64, share: &mut [f64], springs: &mut [Vec<f64>; 3]) -> f64 {
    let [ks, es, loads] = springs;
    ks.clear();
    es.clear();
    for j in 0..k.len() {
        ks.extend([slices[j].intact * k[j], slices[j].pit * k[j]]);
        es.extend([e[j], e[j] + slices[j].depth]);
    }
    loads.resize(ks.len(), 0.0);
    let delta = solve_position(ks, es, force, loads);
    for j in 0..k.len() {
        share[j] = loads[2 * j] + loads[2 * j + 1];
    }
    delta
}

/// The positions of a record and each pair's stiffness there, evaluated once so that many
/// loads and modifications can be solved on them (the relief design, the Harris map).
pub struct Grid<'a> {
    model: &'a PairModel,
    npm: usize,
    periods: usize,
    step: f64,
    /// Largest local index (grid steps since entry) at which a pair is still in contact.
    last: usize,
    pub slots: usize,
    /// Contact position and stiffness (healthy, and of the pair holding the cracked tooth)
    /// `local` grid steps after a pair entered at s_A.
    positions: Vec<f64>,
    healthy: Vec<f64>,
    cracked: Option<Vec<f64>>,
    teeth: (i64, i64),
}

impl<'a> Grid<'a> {
    /// `points_per_mesh` positions per mesh period over `periods` mesh periods from angle 0,
    /// or, with faults, over the least common multiple of that and the model's period, so
    /// that every faulty tooth meets the mesh in the record.
    pub fn new(model: &'a PairModel, points_per_mesh: i64, periods: i64) -> Result<Grid<'a>> {
        let periods = match model.faults() {
            Some(_) if periods >= 1 => {
                let (a, b) = (periods as usize, model.periods());
                i64::try_from(a / gcd(a, b) * b).unwrap_or(i64::MAX)
            }
            _ => periods,
        };
        let (npm, periods) = check_points(points_per_mesh, periods)?;
        let g = &model.geometry;
        let step = g.pinion.angular_pitch() / npm as f64;
        // the same local grid as mesh_stiffness, so both give a pair the same k at an angle
        let last = ((g.contact_angle() / step) * (1.0 + 1e-12)).floor() as usize;
        let positions: Vec<f64> = (0..=last).map(|k| g.position_after(k as f64 * step).min(g.contact_end)).collect();
        let healthy = model.components(&positions, false)?.total;
        let cracked = if model.crack().is_some() { Some(model.components(&positions, true)?.total) } else { None };
        Ok(Grid {
            model,
            npm,
            periods,
            step,
            last,
            slots: last / npm + 1,
            positions,
            healthy,
            cracked,
            teeth: (g.pinion.spec.teeth as i64, g.wheel.spec.teeth as i64),
        })
    }

    pub fn len(&self) -> usize {
        self.npm * self.periods
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Calls `visit(i, k, e, slices)` for each position i with the stiffness, separation and
    /// fault slices of the pairs in contact, slot by slot (slot j at k[j], e[j], slices[j]).
    fn for_each(&self, sep: Option<&Separation>, mut visit: impl FnMut(usize, &[f64], &[f64], &[Slices])) {
        let (z1, z2) = self.teeth;
        let rho = z1 as f64 / z2 as f64;
        let mut k = vec![0.0; self.slots];
        let mut e = vec![0.0; self.slots];
        let mut slices = vec![Slices::HEALTHY; self.slots];
        for i in 0..self.len() {
            let base = (i / self.npm) as i64;
            let theta = i as f64 * self.step;
            let common = sep.map_or(0.0, |s| s.runout(theta, rho).0);
            let mut m = 0;
            for j in 0..self.slots {
                let local = i % self.npm + j * self.npm;
                if local > self.last {
                    break;
                }
                let count = base - j as i64;
                k[j] = match &self.cracked {
                    Some(c) if self.model.holds_crack(count) => c[local],
                    _ => self.healthy[local],
                };
                e[j] = match sep {
                    Some(s) => {
                        let (tp, tw) = (count.rem_euclid(z1) as usize, count.rem_euclid(z2) as usize);
                        common + s.rigid(tp, tw) + s.flank(tp, tw, self.positions[local]).0
                    }
                    None => 0.0,
                };
                slices[j] = self.model.slices(count, self.positions[local]);
                m = j + 1;
            }
            visit(i, &k[..m], &e[..m], &slices[..m]);
        }
    }

    /// The full record under force `force` (N) with separations `sep` (None: ideal teeth).
    pub fn solve(&self, sep: Option<&Separation>, force: f64) -> TransmissionError {
        let (n, slots) = (self.len(), self.slots);
        let (z1, z2) = self.teeth;
        let mut out = TransmissionError {
            angle: (0..n).map(|i| i as f64 * self.step).collect(),
            te: vec![0.0; n],
            load_share: vec![0.0; n * slots],
            contact_position: vec![0.0; n * slots],
            pinion_tooth: vec![-1; n * slots],
            wheel_tooth: vec![-1; n * slots],
            unloaded: vec![false; n],
            slots,
            force,
        };
        let mut springs = [Vec::new(), Vec::new(), Vec::new()];
        self.for_each(sep, |i, k, e, sl| {
            let row = i * slots;
            let share = &mut out.load_share[row..row + k.len()];
            let delta = match self.model.faults() {
                None => solve_position(k, e, force, share),
                Some(_) => solve_slices(k, e, sl, force, share, &mut springs),
            };
            // no static deflection carries F where nothing touches: undefined, not infinite
            out.unloaded[i] = !delta.is_finite();
            out.te[i] = if out.unloaded[i] { f64::NAN } else { delta };
            for j in 0..k.len() {
                let count = (i / self.npm) as i64 - j as i64;
                out.contact_position[row + j] = self.positions[i % self.npm + j * self.npm];
                out.pinion_tooth[row + j] = count.rem_euclid(z1);
                out.wheel_tooth[row + j] = count.rem_euclid(z2);
            }
        });
        out
    }

    /// (peak-to-peak, mean) of the LSTE over the loaded positions, without the record.
    pub fn statistics(&self, sep: Option<&Separation>, force: f64) -> (f64, f64) {
        let (mut lo, mut hi, mut sum, mut count) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        let mut springs = [Vec::new(), Vec::new(), Vec::new()];
        let mut share = vec![0.0; self.slots];
        self.for_each(sep, |_, k, e, sl| {
            let d = match self.model.faults() {
                None => static_deflection(k, e, force),
                Some(_) => solve_slices(k, e, sl, force, &mut share[..k.len()], &mut springs),
            };
            if d.is_finite() {
                lo = lo.min(d);
                hi = hi.max(d);
                sum += d;
                count += 1;
            }
        });
        if count == 0 { (f64::NAN, f64::NAN) } else { (hi - lo, sum / count as f64) }
    }
}

/// The LSTE of the pair `model` whose teeth have surfaces `pinion` and `wheel`, under pinion
/// torque `torque` (N m), `points_per_mesh` positions per mesh period over `periods` periods.
pub fn static_transmission_error(
    model: &PairModel,
    pinion: GearSurface,
    wheel: GearSurface,
    torque: f64,
    points_per_mesh: i64,
    periods: i64,
) -> Result<TransmissionError> {
    let force = force_of(model, torque)?;
    let sep = Separation::new(&model.geometry, pinion, wheel)?;
    Ok(Grid::new(model, points_per_mesh, periods)?.solve(sep.as_ref(), force))
}

/// Peak-to-peak and mean LSTE (m), row-major (modifications, torques), for each modification
/// applied to both gears (in place of their own; their deviations are kept) and each torque.
pub fn statistics_map(
    model: &PairModel,
    pinion: &GearSurface,
    wheel: &GearSurface,
    modifications: &[Modification],
    torques: &[f64],
    points_per_mesh: i64,
    periods: i64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    // an empty map is a call that forgot its inputs, not a result
    for (name, n, what) in [("torques", torques.len(), "at least one torque (N m)"), ("modifications", modifications.len(), "at least one modification (None for unmodified teeth)")] {
        if n == 0 {
            return Err(GearError::Parameter { name, value: "[]".into(), expected: what.into() });
        }
    }
    let forces = torques.iter().map(|&t| force_of(model, t)).collect::<Result<Vec<f64>>>()?;
    let grid = Grid::new(model, points_per_mesh, periods)?;
    let mut ptp = Vec::with_capacity(modifications.len() * forces.len());
    let mut mean = Vec::with_capacity(ptp.capacity());
    for m in modifications {
        m.validate()?;
        let surface = |s: &GearSurface| GearSurface { modification: *m, errors: s.errors.clone() };
        let sep = Separation::new(&model.geometry, surface(pinion), surface(wheel))?;
        for &f in &forces {
            let (p, a) = grid.statistics(sep.as_ref(), f);
            ptp.push(p);
            mean.push(a);
        }
    }
    Ok((ptp, mean))
}

/// Checks that a design torque leaves a relief to design (> 0): at no load every relief
/// only adds transmission error.
pub fn check_design_torque(torque: f64) -> Result<()> {
    if !(torque.is_finite() && torque > 0.0) {
        return Err(GearError::parameter(
            "torque",
            torque,
            format!("a finite number > 0 (N m): relief is designed for a load ({} given)", real(torque)),
        ));
    }
    Ok(())
}

/// The largest relief length (m along the line of action) and amount (m; None: no cap) a tip
/// relief design may return, and the warnings about them. The length is 0 < L <= g_alpha,
/// the path of contact, by default the long relief (eps_alpha - 1) p_b; the amount is > 0
/// and warned about above 5 % of the module, as a `ToothModification` amount is.
pub fn relief_design_bounds(
    pair: &PairGeometry,
    max_length: Option<f64>,
    max_relief: Option<f64>,
) -> Result<(f64, Option<f64>, Vec<String>)> {
    let path = pair.contact_end - pair.contact_start;
    let length = match max_length {
        None => (pair.contact_ratio - 1.0) * pair.base_pitch,
        Some(l) if l > 0.0 && l <= path => l,
        Some(l) => {
            return Err(GearError::parameter(
                "max_length",
                l,
                format!(
                    "a length 0 < max_length <= g_alpha = {} m (the path of contact of this pair, along the line of action)",
                    general(path, 6)
                ),
            ));
        }
    };
    let mut warnings = Vec::new();
    if let Some(a) = max_relief {
        if !(a.is_finite() && a > 0.0) {
            return Err(GearError::parameter("max_relief", a, "a finite number > 0 (m)"));
        }
        warnings.extend(implausible_relief("max_relief", a, pair.pinion.spec.module));
    }
    Ok((length, max_relief, warnings))
}

#[cfg(test)]
#[path = "transmission_tests.rs"]
mod tests;
