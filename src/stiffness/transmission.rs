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
use super::separation::{GearSurface, Modification, Separation, static_deflection};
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::crack::{CrackSize, CrackSpec, CrackedGear};
    use crate::stiffness::geometry::GearSpec;
    use crate::stiffness::separation::{ReliefShape, ToothTable};
    use crate::stiffness::tooth::RootModel;

    fn paper(crack: Option<CrackSpec>) -> PairModel {
        PairModel::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01), RootModel::Block, crack)
            .unwrap()
    }

    fn long_relief(model: &PairModel, amount: f64, shape: ReliefShape) -> GearSurface {
        let g = &model.geometry;
        let m = Modification {
            tip_relief: amount,
            tip_relief_length: (g.contact_ratio - 1.0) * g.base_pitch,
            shape,
            ..Modification::NONE
        };
        GearSurface { modification: m, errors: None }
    }

    fn ideal(model: &PairModel, torque: f64, npm: i64, periods: i64) -> TransmissionError {
        static_transmission_error(model, GearSurface::IDEAL, GearSurface::IDEAL, torque, npm, periods).unwrap()
    }

    #[test]
    fn unmodified_te_is_force_over_mesh_stiffness_and_linear_in_torque() {
        let model = paper(None);
        let te = ideal(&model, 20.0, 200, 1);
        let k = crate::stiffness::mesh::mesh_stiffness(&model, 200).unwrap();
        for i in 0..200 {
            // sum of two pairs' stiffness in one order or the other: a few ulps
            assert!((te.te[i] * k.total[i] / te.force - 1.0).abs() < 1e-14, "{i}");
        }
        let double = ideal(&model, 40.0, 200, 1);
        for i in 0..200 {
            assert!((double.te[i] / te.te[i] - 2.0).abs() < 1e-14);
        }
        // the numbers of docs/real_gears.md §7 for this k(s) and grid (docs/real_gears.md §7), within 0.5 %
        assert!((te.peak_to_peak() / 1.4577e-6 - 1.0).abs() < 5e-3, "{}", te.peak_to_peak());
        assert!((te.mean() / 2.3957e-6 - 1.0).abs() < 5e-3, "{}", te.mean());
        assert!((te.force - 851.34).abs() < 0.01);
        // at entry the entering pair's share is k(s_A) / K
        assert!((te.load_share[0] - 0.4133).abs() < 5e-4, "{}", te.load_share[0]);
        assert!(te.unloaded.iter().all(|u| !u));
    }

    #[test]
    fn long_linear_relief_unloads_the_entering_pair() {
        let model = paper(None);
        let s = long_relief(&model, 3e-6, ReliefShape::Linear);
        let te = static_transmission_error(&model, s.clone(), s, 20.0, 200, 1).unwrap();
        // At entry the entering pair stands open by C_a and its partner, at the highest point
        // of single contact, by 0; F / k_1 = 3.313 um exceeds C_a, so both carry:
        // delta = (F + k_0 C_a) / (k_0 + k_1), share k_0 (delta - C_a) / F.
        let g = &model.geometry;
        let k = model.components(&[g.contact_start, g.contact_start + g.base_pitch], false).unwrap().total;
        let delta = (te.force + k[0] * 3e-6) / (k[0] + k[1]);
        assert!((te.te[0] / delta - 1.0).abs() < 1e-12, "{} vs {delta}", te.te[0]);
        assert!((te.load_share[0] - k[0] * (delta - 3e-6) / te.force).abs() < 1e-9, "{}", te.load_share[0]);
        // docs/real_gears.md §7: p-p 0.1768 um on this grid (0.173 independently): 5 %
        assert!((te.peak_to_peak() / 0.1768e-6 - 1.0).abs() < 0.05, "{}", te.peak_to_peak());
        for i in 0..200 {
            let sum: f64 = te.load_share[2 * i..2 * i + 2].iter().sum();
            assert!((sum - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn no_load_gives_the_smallest_separation() {
        let model = paper(None);
        let g = &model.geometry;
        for (shape, fraction) in [(ReliefShape::Linear, 0.5), (ReliefShape::Parabolic, 0.25)] {
            let s = long_relief(&model, 3e-6, shape);
            let te = static_transmission_error(&model, s.clone(), s, 0.0, 200, 1).unwrap();
            // min(e1, e2) peaks at C_a/2 (linear) or C_a/4 (parabolic) mid double zone; the
            // grid misses that peak by at most one step along the path at slope C_a/L_a
            let slope = 3e-6 / ((g.contact_ratio - 1.0) * g.base_pitch);
            let step = g.base_pitch / 200.0;
            let ptp = te.peak_to_peak();
            assert!(ptp <= fraction * 3e-6 * (1.0 + 1e-12) && ptp >= fraction * 3e-6 - slope * step, "{ptp}");
            assert!(te.te.iter().cloned().fold(f64::INFINITY, f64::min) == 0.0);
            // shares in the limit F -> 0+ sum to 1
            assert!((te.load_share[0] + te.load_share[1] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn runout_shifts_the_te_and_keeps_the_shares() {
        let model = paper(None);
        let table = |runout: f64, phase: f64, z: usize| ToothTable {
            profile_slope: vec![0.0; z],
            profile_form: vec![0.0; z],
            form_phase: vec![0.0; z],
            form_cycles: 2.5,
            pitch_position: vec![0.0; z],
            runout,
            runout_phase: phase,
        };
        let p = GearSurface { modification: Modification::NONE, errors: Some(table(5e-6, 0.3, 25)) };
        let w = GearSurface { modification: Modification::NONE, errors: Some(table(2e-6, 1.1, 30)) };
        let with = static_transmission_error(&model, p, w, 20.0, 50, 25).unwrap();
        let without = ideal(&model, 20.0, 50, 25);
        for i in 0..with.te.len() {
            let theta = with.angle[i];
            let shift = 5e-6 * (theta + 0.3).sin() + 2e-6 * (theta * 25.0 / 30.0 + 1.1).sin();
            assert!((with.te[i] - without.te[i] - shift).abs() < 1e-18, "{i}");
        }
        for (a, b) in with.load_share.iter().zip(&without.load_share) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn a_crack_raises_the_te_only_where_its_tooth_meshes() {
        let crack = CrackSpec { gear: CrackedGear::Pinion, tooth: 3, angle: 45f64.to_radians(), size: CrackSize::Depth(1e-3) };
        let model = paper(Some(crack));
        let cracked = ideal(&model, 20.0, 40, 25);
        let healthy = ideal(&paper(None), 20.0, 40, 1);
        let slots = cracked.slots;
        for i in 0..cracked.te.len() {
            let holds = (0..slots).any(|j| cracked.pinion_tooth[i * slots + j] == 3);
            if holds {
                assert!(cracked.te[i] > healthy.te[i % 40]);
            } else {
                assert_eq!(cracked.te[i], healthy.te[i % 40]);
            }
        }
    }

    #[test]
    fn a_torque_in_n_mm_is_named_with_the_fix() {
        let g = paper(None).geometry;
        assert_eq!(implausible_torque("torque", 20.0, &g), None);
        let w = implausible_torque("torque", 20e3, &g).unwrap();
        assert!(w.starts_with("torque = 20000.0 N m loads the teeth with 4.26e+07 N/m of face width, above 1e+07 N/m"), "{w}");
        assert!(w.ends_with("is it in N mm? pass 20"), "{w}");
    }

    #[test]
    fn no_stiffness_is_unloaded() {
        let mut share = [1.0, 1.0];
        assert_eq!(solve_position(&[0.0, 0.0], &[0.0, 1e-6], 100.0, &mut share), f64::INFINITY);
        assert_eq!(share, [0.0, 0.0]);
        // at no load the pair at the smallest separation takes it all, even where k e / k
        // rounds below e
        let k = 1.8100123e8;
        let e = (1..5000).map(|j| j as f64 * 1.1e-9).find(|e| k * e / k != *e).unwrap();
        assert_eq!(solve_position(&[k, 2e8], &[e, 1e-6], 0.0, &mut share), k * e / k);
        assert_eq!(share, [1.0, 0.0]);
        let (lo, hi, mean) = finite_stats(&[1.0, f64::INFINITY, 3.0]);
        assert_eq!((lo, hi, mean), (1.0, 3.0, 2.0));
        assert!(finite_stats(&[f64::INFINITY]).0.is_nan());
    }

    #[test]
    fn slices_are_extra_springs_and_nothing_touching_is_nan() {
        use crate::stiffness::faults::{FaultKind, FaultSpec};
        // a full-width pit 20 um deep beside a pair open by 10 um: that pair touches first,
        // the pit strip once delta > 20 um; delta = (F + sum k e) / K over both
        let (mut share, mut springs) = ([0.0; 2], [Vec::new(), Vec::new(), Vec::new()]);
        let pit = Slices { intact: 0.0, pit: 1.0, depth: 20e-6 };
        let d = solve_slices(&[2e8, 1e8], &[0.0, 1e-5], &[pit, Slices::HEALTHY], 3000.0, &mut share, &mut springs);
        assert!((d - 8000.0 / 3e8).abs() < 1e-20, "{d}");
        assert!((share[0] - 2e8 * (d - 20e-6) / 3000.0).abs() < 1e-14 && (share[0] + share[1] - 1.0).abs() < 1e-14);
        // a broken tooth: NaN (and unloaded) where its pair alone would carry, the rest finite
        let broken = FaultSpec { gear: CrackedGear::Pinion, tooth: 2, kind: FaultKind::Broken };
        let te = ideal(&paper(None).with_faults(&[broken]).unwrap(), 20.0, 200, 1);
        assert_eq!(te.angle.len(), 5000); // one mesh period asked for, the faults' period given
        let gaps = te.unloaded.iter().filter(|&&u| u).count();
        assert!(gaps == 73 || gaps == 74, "{gaps}");
        assert!((0..5000).all(|i| te.te[i].is_nan() == te.unloaded[i]));
        assert!(te.unloaded_warning().unwrap().contains(&format!("{gaps} of 5000 positions")));
        assert!(te.peak_to_peak().is_finite() && ideal(&paper(None), 20.0, 200, 1).unloaded_warning().is_none());
    }

    #[test]
    fn the_map_matches_single_solutions() {
        let model = paper(None);
        let s = long_relief(&model, 3e-6, ReliefShape::Linear);
        let (ptp, mean) =
            statistics_map(&model, &GearSurface::IDEAL, &GearSurface::IDEAL, &[Modification::NONE, s.modification], &[10.0, 20.0], 100, 1)
                .unwrap();
        let one = static_transmission_error(&model, s.clone(), s, 20.0, 100, 1).unwrap();
        assert_eq!(ptp[3], one.peak_to_peak());
        assert_eq!(mean[3], one.mean());
        assert!((ptp[1] / ptp[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_named() {
        let model = paper(None);
        let name = |r: Result<TransmissionError>| match r {
            Err(GearError::Parameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        let run = |t: f64, n: i64, p: i64| static_transmission_error(&model, GearSurface::IDEAL, GearSurface::IDEAL, t, n, p);
        assert_eq!(name(run(-1.0, 200, 1)), "torque");
        assert_eq!(name(run(f64::NAN, 200, 1)), "torque");
        assert_eq!(name(run(20.0, 1, 1)), "points_per_mesh");
        assert_eq!(name(run(20.0, -5, 1)), "points_per_mesh");
        assert_eq!(name(run(20.0, 200_000, 1)), "points_per_mesh");
        let map = |t: &[f64], m: &[Modification]| statistics_map(&model, &GearSurface::IDEAL, &GearSurface::IDEAL, m, t, 100, 1);
        assert_eq!(map(&[], &[Modification::NONE]).unwrap_err().to_string(), "torques = [] is out of range: at least one torque (N m)");
        assert_eq!(
            map(&[20.0], &[]).unwrap_err().to_string(),
            "modifications = [] is out of range: at least one modification (None for unmodified teeth)"
        );
        assert_eq!(name(run(20.0, 100_000, 150)), "points_per_mesh");
        assert_eq!(name(run(20.0, 200, 0)), "periods");
        assert!(check_design_torque(0.0).is_err() && check_design_torque(20.0).is_ok());
    }
}
