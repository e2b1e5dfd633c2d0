//! Pair stiffness (nine springs in series) and the time-varying mesh stiffness over a mesh
//! period, one revolution of a cracked gear, or the period of tooth faults (docs/geometry.md
//! §3-4, docs/stiffness.md §6, docs/faults.md §5).
//!
//! Angle convention: pinion angle theta1 = 0 when tooth 0 of the pinion and tooth 0 of the
//! wheel enter contact at the start of active contact. Teeth are numbered in the order in
//! which they enter the mesh, so the pair that enters at theta1 = n * 2 pi / Z1 holds pinion
//! tooth n mod Z1 and wheel tooth n mod Z2.

use super::crack::{CrackGeometry, CrackSpec, CrackedGear, check_tooth};
use super::faults::{FaultSet, FaultSpec, Slices, gcd};
use super::fillet::FilletFoundation;
use super::geometry::{GearSpec, PairGeometry};
use super::tooth::{RootModel, ToothModel};
use super::transmission::check_points;
use crate::error::{GearError, Result};

/// The nine springs of one pair along a set of contact positions (N/m).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PairComponents {
    pub kh: Vec<f64>,
    pub kb_pinion: Vec<f64>,
    pub ks_pinion: Vec<f64>,
    pub ka_pinion: Vec<f64>,
    pub kf_pinion: Vec<f64>,
    pub kb_wheel: Vec<f64>,
    pub ks_wheel: Vec<f64>,
    pub ka_wheel: Vec<f64>,
    pub kf_wheel: Vec<f64>,
    pub total: Vec<f64>,
}

struct CrackedTooth {
    gear: CrackedGear,
    tooth: u32,
    model: ToothModel,
    geometry: CrackGeometry,
}

/// A gear pair ready for stiffness evaluation: tooth models built once.
pub struct PairModel {
    pub geometry: PairGeometry,
    pinion: ToothModel,
    wheel: ToothModel,
    fillet_pinion: FilletFoundation,
    fillet_wheel: FilletFoundation,
    cracked: Option<CrackedTooth>,
    /// Spalls, chipped and broken teeth (docs/faults.md); None for none.
    faults: Option<FaultSet>,
    /// Hertzian contact stiffness (N/m), constant along the path.
    pub kh: f64,
}

impl PairModel {
    pub fn new(pinion: GearSpec, wheel: GearSpec, root: RootModel, crack: Option<CrackSpec>) -> Result<Self> {
        let geometry = PairGeometry::new(pinion, wheel)?;
        // Only the overlapping face width carries load.
        let width = pinion.face_width.min(wheel.face_width);
        let (p, w) = (&geometry.pinion, &geometry.wheel);
        // Yang & Sun (1985): kh = pi E L / (4 (1 - nu^2)) for equal materials; the same line
        // contact with two materials is pi L / (2 [(1 - nu1^2)/E1 + (1 - nu2^2)/E2]).
        let kh = std::f64::consts::PI * width
            / (2.0
                * ((1.0 - pinion.poisson_ratio.powi(2)) / pinion.youngs_modulus
                    + (1.0 - wheel.poisson_ratio.powi(2)) / wheel.youngs_modulus));
        let cracked = match crack {
            None => None,
            Some(c) => {
                let gear = match c.gear {
                    CrackedGear::Pinion => p,
                    CrackedGear::Wheel => w,
                };
                check_tooth(c.tooth.into(), c.gear, Some(gear.spec.teeth))?;
                let (h_c, y_c) = ToothModel::clamp_section(gear, root);
                let geom = c.resolve(h_c, y_c, gear.tip_radius)?;
                Some(CrackedTooth {
                    gear: c.gear,
                    tooth: c.tooth,
                    model: ToothModel::new(gear, width, root, Some(geom))?,
                    geometry: geom,
                })
            }
        };
        Ok(PairModel {
            pinion: ToothModel::new(p, width, root, None)?,
            wheel: ToothModel::new(w, width, root, None)?,
            fillet_pinion: FilletFoundation::new(p, width),
            fillet_wheel: FilletFoundation::new(w, width),
            cracked,
            faults: None,
            kh,
            geometry,
        })
    }

    /// The model with the tooth faults `list` (docs/faults.md), each checked against the pair;
    /// an empty list leaves the teeth as they are.
    pub fn with_faults(mut self, list: &[FaultSpec]) -> Result<Self> {
        let width = self.geometry.pinion.spec.face_width.min(self.geometry.wheel.spec.face_width);
        self.faults = FaultSet::new(&self.geometry, width, list)?;
        if let (Some(f), Some(c)) = (&self.faults, &self.cracked) {
            f.check_crack(c.gear, c.tooth as usize)?;
        }
        Ok(self)
    }

    /// The cracked tooth, if any: its gear and tooth index.
    pub fn crack_tooth(&self) -> Option<(CrackedGear, usize)> {
        self.cracked.as_ref().map(|c| (c.gear, c.tooth as usize))
    }

    /// The resolved faults, if any.
    pub fn faults(&self) -> Option<&FaultSet> {
        self.faults.as_ref()
    }

    /// How the pair that entered contact at mesh count n carries load at contact position s
    /// (m from N1): its fault slices, or the whole face width at its own separation.
    pub fn slices(&self, n: i64, s: f64) -> Slices {
        match &self.faults {
            Some(f) => {
                let g = &self.geometry;
                let tp = n.rem_euclid(g.pinion.spec.teeth as i64) as usize;
                let tw = n.rem_euclid(g.wheel.spec.teeth as i64) as usize;
                if f.involves(tp, tw) { f.slices(tp, tw, s) } else { Slices::HEALTHY }
            }
            None => Slices::HEALTHY,
        }
    }

    /// The resolved crack, if any.
    pub fn crack(&self) -> Option<&CrackGeometry> {
        self.cracked.as_ref().map(|c| &c.geometry)
    }

    /// The gear holding the crack, if any.
    pub fn cracked_gear(&self) -> Option<CrackedGear> {
        self.cracked.as_ref().map(|c| c.gear)
    }


    /// The nine springs at contact positions `s` (m from N1). With `cracked`, the pair that
    /// holds the cracked tooth; otherwise a healthy pair.
    pub fn components(&self, s: &[f64], cracked: bool) -> Result<PairComponents> {
        let g = &self.geometry;
        let tol = 1e-9 * g.base_pitch;
        for &x in s {
            if !(x.is_finite() && x >= g.contact_start - tol && x <= g.contact_end + tol) {
                return Err(GearError::parameter(
                    "contact_position",
                    x,
                    format!("within the path of contact [{:.9e}, {:.9e}] m from N1", g.contact_start, g.contact_end),
                ));
            }
        }
        let mut pinion = &self.pinion;
        let mut wheel = &self.wheel;
        if cracked && let Some(c) = &self.cracked {
            match c.gear {
                CrackedGear::Pinion => pinion = &c.model,
                CrackedGear::Wheel => wheel = &c.model,
            }
        }
        let (a_p, a_w): (Vec<f64>, Vec<f64>) = s.iter().map(|&x| g.load_angles(x)).unzip();
        let lo_p: Vec<f64> = a_p.iter().map(|a| -a).collect();
        let lo_w: Vec<f64> = a_w.iter().map(|a| -a).collect();
        let m_p = pinion.moments(&lo_p)?;
        let m_w = wheel.moments(&lo_w)?;
        let n = s.len();
        let mut out = PairComponents {
            kh: vec![self.kh; n],
            ..Default::default()
        };
        for i in 0..n {
            let cp = pinion.compliance(&m_p[i], a_p[i]);
            let cw = wheel.compliance(&m_w[i], a_w[i]);
            let fp = self.fillet_pinion.compliance(a_p[i]);
            let fw = self.fillet_wheel.compliance(a_w[i]);
            let springs = [cp.bending, cp.shear, cp.axial, fp, cw.bending, cw.shear, cw.axial, fw];
            if !springs.iter().all(|c| c.is_finite() && *c > 0.0) {
                // Only the fillet-foundation fit can do this, far outside its (h_f, theta_f) range.
                return Err(GearError::Geometry(format!(
                    "non-positive spring compliance at contact position {:.6e} m (fillet-foundation fit extrapolated: \
                     h_f = root radius / bore radius is {:.3} for the pinion, {:.3} for the wheel); use a larger bore_radius",
                    s[i],
                    g.pinion.root_radius / g.pinion.spec.bore_radius,
                    g.wheel.root_radius / g.wheel.spec.bore_radius
                )));
            }
            let sum = 1.0 / self.kh + springs.iter().sum::<f64>();
            out.kb_pinion.push(1.0 / cp.bending);
            out.ks_pinion.push(1.0 / cp.shear);
            out.ka_pinion.push(1.0 / cp.axial);
            out.kf_pinion.push(1.0 / fp);
            out.kb_wheel.push(1.0 / cw.bending);
            out.ks_wheel.push(1.0 / cw.shear);
            out.ka_wheel.push(1.0 / cw.axial);
            out.kf_wheel.push(1.0 / fw);
            out.total.push(1.0 / sum);
        }
        Ok(out)
    }

    /// Whether the pair that entered contact at mesh count n holds the cracked tooth.
    pub fn holds_crack(&self, n: i64) -> bool {
        match &self.cracked {
            None => false,
            Some(c) => {
                let z = match c.gear {
                    CrackedGear::Pinion => self.geometry.pinion.spec.teeth,
                    CrackedGear::Wheel => self.geometry.wheel.spec.teeth,
                } as i64;
                n.rem_euclid(z) == c.tooth as i64
            }
        }
    }

    /// Mesh periods in the returned record: 1 when healthy, the cracked gear's tooth count
    /// (one revolution of that gear) with a crack, and with other faults the least common
    /// multiple of that and the faults' period (`FaultSet::periods`).
    pub fn periods(&self) -> usize {
        let crack = match &self.cracked {
            None => 1,
            Some(c) => match c.gear {
                CrackedGear::Pinion => self.geometry.pinion.spec.teeth as usize,
                CrackedGear::Wheel => self.geometry.wheel.spec.teeth as usize,
            },
        };
        match &self.faults {
            None => crack,
            Some(f) => crack / gcd(crack, f.periods()) * f.periods(),
        }
    }
}

/// Time-varying mesh stiffness on a uniform pinion-angle grid.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshStiffness {
    /// Pinion angle (rad), uniform, starting at 0, endpoint excluded (the record is periodic).
    pub angle: Vec<f64>,
    /// Sum over the pairs in contact (N/m).
    pub total: Vec<f64>,
    /// Row-major (slots, points): slot j holds the pair that entered contact j mesh periods
    /// before the newest one; 0 when that pair is out of contact. With faults, the no-load
    /// contact stiffness: the intact part of the face width times k (docs/faults.md §5).
    pub per_pair: Vec<f64>,
    /// Contact position of each slot's pair (m from N1); NaN-free: 0 where out of the mesh.
    pub contact_position: Vec<f64>,
    /// Whether the slot's pair touches at no load: false out of the mesh, and for a faulty
    /// pair where none of its face width touches (outside a chip's window, a broken tooth).
    pub in_contact: Vec<bool>,
    /// Pinion and wheel tooth of each slot's pair (-1 when out of the mesh).
    pub pinion_tooth: Vec<i64>,
    pub wheel_tooth: Vec<i64>,
    pub slots: usize,
}

/// Mesh stiffness with `points_per_mesh` points per mesh period, over `PairModel::periods`
/// mesh periods: one when healthy, one revolution of the cracked gear, the faults' period.
pub fn mesh_stiffness(model: &PairModel, points_per_mesh: usize) -> Result<MeshStiffness> {
    if points_per_mesh < 2 {
        return Err(GearError::count("points_per_mesh", points_per_mesh, "an integer >= 2"));
    }
    if model.faults.is_some() {
        // the hunting period of faults on both gears can be long: bound the record as the LSTE does
        check_points(points_per_mesh as i64, model.periods() as i64)?;
    }
    let g = &model.geometry;
    let npm = points_per_mesh;
    let pitch = g.pinion.angular_pitch();
    let step = pitch / npm as f64;
    let contact = g.contact_angle();
    // Local grid index k covers a pair's whole contact: k * step <= contact angle.
    let last = ((contact / step) * (1.0 + 1e-12)).floor() as usize;
    let positions: Vec<f64> = (0..=last).map(|k| g.position_after(k as f64 * step).min(g.contact_end)).collect();
    let healthy = model.components(&positions, false)?.total;
    let cracked = if model.cracked.is_some() { Some(model.components(&positions, true)?.total) } else { None };
    let slots = last / npm + 1;
    let n = model.periods() * npm;
    let (z1, z2) = (g.pinion.spec.teeth as i64, g.wheel.spec.teeth as i64);
    let mut out = MeshStiffness {
        angle: (0..n).map(|i| i as f64 * step).collect(),
        total: vec![0.0; n],
        per_pair: vec![0.0; slots * n],
        contact_position: vec![0.0; slots * n],
        in_contact: vec![false; slots * n],
        pinion_tooth: vec![-1; slots * n],
        wheel_tooth: vec![-1; slots * n],
        slots,
    };
    for i in 0..n {
        let base = (i / npm) as i64;
        for j in 0..slots {
            let local = i % npm + j * npm;
            if local > last {
                continue;
            }
            let count = base - j as i64;
            let curve = match &cracked {
                Some(c) if model.holds_crack(count) => c,
                _ => &healthy,
            };
            // a pit stands open at no load: only the intact part of the face width touches
            let intact = model.slices(count, positions[local]).intact;
            let k = curve[local] * intact;
            let at = j * n + i;
            out.total[i] += k;
            out.per_pair[at] = k;
            out.contact_position[at] = positions[local];
            out.in_contact[at] = intact > 0.0;
            out.pinion_tooth[at] = count.rem_euclid(z1);
            out.wheel_tooth[at] = count.rem_euclid(z2);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::crack::CrackSize;

    fn paper(root: RootModel, crack: Option<CrackSpec>) -> PairModel {
        PairModel::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01), root, crack)
            .unwrap()
    }

    fn stats(v: &[f64]) -> (f64, f64, f64) {
        let min = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = v.iter().cloned().fold(0.0, f64::max);
        (min, max, v.iter().sum::<f64>() / v.len() as f64)
    }

    #[test]
    fn healthy_mesh_matches_the_spec_reference_numbers() {
        // docs/stiffness.md §8: min 2.565e8, max 4.576e8, mean 3.808e8 N/m
        let m = mesh_stiffness(&paper(RootModel::Block, None), 2000).unwrap();
        let (min, max, mean) = stats(&m.total);
        assert!((min / 2.565e8 - 1.0).abs() < 2e-3, "{min:e}");
        assert!((max / 4.576e8 - 1.0).abs() < 2e-3, "{max:e}");
        assert!((mean / 3.808e8 - 1.0).abs() < 2e-3, "{mean:e}");
        let tian = mesh_stiffness(&paper(RootModel::Tian, None), 2000).unwrap();
        assert!((stats(&tian.total).2 / 4.518e8 - 1.0).abs() < 2e-3);
    }

    #[test]
    fn double_contact_share_is_contact_ratio_minus_one() {
        let model = paper(RootModel::Block, None);
        let m = mesh_stiffness(&model, 10_000).unwrap();
        let n = m.angle.len();
        let double = (0..n).filter(|&i| m.in_contact[n + i]).count() as f64 / n as f64;
        assert!((double - (model.geometry.contact_ratio - 1.0)).abs() < 2e-4);
    }

    #[test]
    fn crack_changes_only_its_own_pair_once_per_revolution() {
        let crack = CrackSpec { gear: CrackedGear::Pinion, tooth: 3, angle: 45f64.to_radians(), size: CrackSize::Depth(1e-3) };
        let healthy = mesh_stiffness(&paper(RootModel::Block, None), 100).unwrap();
        let cracked = mesh_stiffness(&paper(RootModel::Block, Some(crack)), 100).unwrap();
        assert_eq!(cracked.angle.len(), 2500);
        for i in 0..cracked.angle.len() {
            let h = healthy.total[i % 100];
            let holds = (0..cracked.slots).any(|j| cracked.pinion_tooth[j * 2500 + i] == 3);
            if holds {
                assert!(cracked.total[i] < h);
            } else {
                assert_eq!(cracked.total[i], h);
            }
        }
    }

    #[test]
    fn faults_change_only_their_pairs_and_a_broken_tooth_is_exactly_zero() {
        use crate::stiffness::faults::{FaultKind, FaultSpec};
        let healthy = mesh_stiffness(&paper(RootModel::Block, None), 200).unwrap();
        let with = |f: FaultSpec| mesh_stiffness(&paper(RootModel::Block, None).with_faults(&[f]).unwrap(), 200).unwrap();
        let broken = with(FaultSpec { gear: CrackedGear::Wheel, tooth: 4, kind: FaultKind::Broken });
        let pit = FaultKind::Spall { position: 7.5e-3, length: 1e-3, width: 5e-3, depth: 1e-4 };
        let spall = with(FaultSpec { gear: CrackedGear::Pinion, tooth: 2, kind: pit });
        assert_eq!((broken.angle.len(), spall.angle.len()), (30 * 200, 25 * 200));
        // every pair as healthy but those of the faulty tooth, scaled by `intact` there
        let check = |m: &MeshStiffness, faulty: &dyn Fn(usize) -> bool, intact: f64| {
            let n = m.angle.len();
            for i in 0..n {
                for j in 0..m.slots {
                    let (at, k) = (j * n + i, healthy.per_pair[j * 200 + i % 200]);
                    let want = if faulty(at) { k * intact } else { k };
                    assert_eq!(m.per_pair[at], want, "{i} {j}");
                    assert_eq!(m.in_contact[at], want > 0.0);
                }
            }
        };
        check(&broken, &|at| broken.wheel_tooth[at] == 4, 0.0);
        check(&spall, &|at| spall.pinion_tooth[at] == 2 && (7.5e-3..=8.5e-3).contains(&spall.contact_position[at]), 0.75);
        // alone over (2 - eps) p_b of its contact: 73.5 of 200 points, exactly 0 there
        let zero = broken.total.iter().filter(|&&k| k == 0.0).count();
        assert!(zero == 73 || zero == 74, "{zero}");
        let g = paper(RootModel::Block, None).geometry;
        assert!((zero as f64 / 200.0 - (2.0 - g.contact_ratio)).abs() <= 1.0 / 200.0);
    }

    #[test]
    fn faults_set_the_record_period() {
        use crate::stiffness::faults::{FaultKind, FaultSpec};
        let crack = CrackSpec { gear: CrackedGear::Pinion, tooth: 3, angle: 45f64.to_radians(), size: CrackSize::Depth(1e-3) };
        let on = |gear, crack| {
            paper(RootModel::Block, crack).with_faults(&[FaultSpec { gear, tooth: 1, kind: FaultKind::Chip { height: 5e-4 } }]).unwrap()
        };
        assert_eq!(on(CrackedGear::Pinion, None).periods(), 25);
        assert_eq!(on(CrackedGear::Pinion, Some(crack)).periods(), 25);
        assert_eq!(on(CrackedGear::Wheel, Some(crack)).periods(), 150);
        assert_eq!(paper(RootModel::Block, Some(crack)).with_faults(&[]).unwrap().periods(), 25);
        match mesh_stiffness(&on(CrackedGear::Wheel, None), 400_000) {
            Err(GearError::Parameter { name, .. }) => assert_eq!(name, "points_per_mesh"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn stage1_drops_match_the_spec_table() {
        // docs/crack.md §7, v = 45 deg: (q1 mm, entry %, mid single-contact %, exit %)
        let table = [(0.5, -0.7, -2.7, -7.1), (1.0, -1.7, -6.5, -17.8), (2.0, -4.7, -18.7, -46.6), (2.5, -7.5, -28.6, -62.6)];
        for (q1, entry, mid, exit) in table {
            let crack = CrackSpec { gear: CrackedGear::Pinion, tooth: 0, angle: 45f64.to_radians(), size: CrackSize::Depth(q1 * 1e-3) };
            let model = paper(RootModel::Block, Some(crack));
            let g = &model.geometry;
            let mid_s = 0.5 * (g.contact_end - g.base_pitch + g.contact_start + g.base_pitch);
            let s = [g.contact_start, mid_s, g.contact_end];
            let h = model.components(&s, false).unwrap().total;
            let c = model.components(&s, true).unwrap().total;
            for (k, want) in [entry, mid, exit].into_iter().enumerate() {
                let drop = 100.0 * (c[k] / h[k] - 1.0);
                assert!((drop - want).abs() < 0.06, "q1={q1} point {k}: {drop:.3} vs {want}");
            }
        }
    }
}
