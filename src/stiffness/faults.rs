//! Tooth faults other than the root crack: a spall (pit) on a flank, a chipped tip and a
//! broken tooth (docs/faults.md). Each acts only on the pairs that hold its tooth, through
//! three things: the pair's contact window along the line of action, the fraction of the face
//! width that carries load, and the extra no-load separation of the pitted part.
//!
//! Every potential-energy spring of a pair scales with the face width in compliance, so a
//! strip of width w of a pair of width L is a parallel spring k(s) w / L (Chaari, Baccar,
//! Abbes and Haddar 2008 model a spall as this loss of contact width). A pit of depth d is
//! such a strip whose flank lies d below the intact one: it touches only once the intact part
//! has deflected by d (Luo et al. 2019 add this profile deviation to the width loss).
//!
//! Positions are along the line of action from N1, the pinion's base-circle tangency point,
//! the coordinate of `MeshStiffness::contact_position`: the pinion's flank point at s has
//! roll length s, the wheel's has roll length N1N2 - s.

use super::crack::{CrackedGear, check_tooth};
use super::geometry::PairGeometry;
use crate::error::{GearError, Result, real};

mod rules;

/// A fault as the caller gives it: which tooth, and what happened to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultSpec {
    pub gear: CrackedGear,
    /// As given; checked against the gear's tooth count.
    pub tooth: i64,
    pub kind: FaultKind,
}

/// The three fault models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// A flat-bottomed pit over [position, position + length] (m from N1 along the line of
    /// action), `width` (m) of the face wide and `depth` (m) deep.
    Spall { position: f64, length: f64, width: f64, depth: f64 },
    /// The tip lost down to `height` (m) below the tip circle, radially.
    Chip { height: f64 },
    /// The whole tooth gone.
    Broken,
}

impl FaultSpec {
    /// The ranges that need no gear pair: sizes finite and positive, the tooth index >= 0.
    /// `FaultSet::new` checks the rest against the pair.
    pub fn validate(&self) -> Result<()> {
        check_tooth(self.tooth, self.gear, None)?;
        let positive = |name: &'static str, x: f64| {
            if x.is_finite() && x > 0.0 { Ok(()) } else { Err(GearError::parameter(name, x, "a finite number > 0 (m)")) }
        };
        match self.kind {
            FaultKind::Spall { position, length, width, depth } => {
                if !position.is_finite() {
                    return Err(GearError::parameter("Spall position", position, "a finite position (m from N1)"));
                }
                positive("Spall length", length)?;
                positive("Spall width", width)?;
                positive("Spall depth", depth)
            }
            FaultKind::Chip { height } => positive("ChippedTooth height", height),
            FaultKind::Broken => Ok(()),
        }
    }
}

impl FaultKind {
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::Spall { .. } => "Spall",
            FaultKind::Chip { .. } => "ChippedTooth",
            FaultKind::Broken => "BrokenTooth",
        }
    }
}

/// A fault resolved on the pair: its tooth checked, its window and strip in pair coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Resolved {
    gear: CrackedGear,
    tooth: usize,
    /// As given (the checks of faults.rs/rules.rs compare faults on one tooth).
    kind: FaultKind,
    /// Contact window of the faulty tooth's pairs (m from N1); empty (lo > hi) when broken.
    lo: f64,
    hi: f64,
    /// Pit: [start, end] (m from N1), the width fraction w / L and the depth (m).
    pit: Option<(f64, f64, f64, f64)>,
}

/// How one pair carries load at one position: the intact part `intact` k(s) at the pair's
/// separation, and the pitted part `pit` k(s) at that separation plus `depth`. Outside the
/// window both are 0; a healthy pair is (1, 0, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slices {
    pub intact: f64,
    pub pit: f64,
    pub depth: f64,
}

impl Slices {
    pub const HEALTHY: Slices = Slices { intact: 1.0, pit: 0.0, depth: 0.0 };
}

/// The faults of one pair, resolved and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultSet {
    faults: Vec<Resolved>,
    contact_start: f64,
    contact_end: f64,
    base_pitch: f64,
    teeth: (u32, u32),
}

impl FaultSet {
    /// Checks every fault against the pair `g` with loaded face width `face_width` (m); None
    /// when there are none.
    pub fn new(g: &PairGeometry, face_width: f64, list: &[FaultSpec]) -> Result<Option<FaultSet>> {
        if list.is_empty() {
            return Ok(None);
        }
        let (s_a, s_d) = (g.contact_start, g.contact_end);
        let teeth = (g.pinion.spec.teeth, g.wheel.spec.teeth);
        // one part in 1e9 of a base pitch: a window edge given as the path's end is on it
        let tol = 1e-9 * g.base_pitch;
        let mut faults = Vec::with_capacity(list.len());
        for f in list {
            f.validate()?;
            let count = if f.gear == CrackedGear::Pinion { teeth.0 } else { teeth.1 };
            let tooth = check_tooth(f.tooth, f.gear, Some(count))? as usize;
            let mut r = Resolved { gear: f.gear, tooth, kind: f.kind, lo: s_a, hi: s_d, pit: None };
            match f.kind {
                FaultKind::Spall { position, length, width, depth } => {
                    if !(position.is_finite() && position >= s_a - tol && position < s_d) {
                        return Err(GearError::parameter(
                            "Spall position",
                            position,
                            format!(
                                "on the path of contact, {} <= position < {} (m along the line of action from N1, the \
                                 coordinate of MeshStiffness.contact_position)",
                                real(s_a),
                                real(s_d)
                            ),
                        ));
                    }
                    let room = s_d - position.max(s_a);
                    if !(length.is_finite() && length > 0.0 && length <= room + tol) {
                        return Err(GearError::parameter(
                            "Spall length",
                            length,
                            format!("0 < length <= {} m (from position to the end of the path of contact)", real(room)),
                        ));
                    }
                    if !(width.is_finite() && width > 0.0 && width <= face_width * (1.0 + 1e-12)) {
                        return Err(GearError::parameter(
                            "Spall width",
                            width,
                            format!("0 < width <= {} m (the loaded face width)", real(face_width)),
                        ));
                    }
                    // the tooth is pi m / 2 thick at the pitch circle and thinner towards its tip:
                    // a pit deeper than the module would all but cut through it
                    let module = g.pinion.spec.module;
                    if !(depth.is_finite() && depth > 0.0 && depth <= module) {
                        return Err(GearError::parameter(
                            "Spall depth",
                            depth,
                            format!(
                                "0 < depth <= {} m (the module; spalls are tens to hundreds of micrometres deep)",
                                real(module)
                            ),
                        ));
                    }
                    let start = position.max(s_a);
                    r.pit = Some((start, (start + length).min(s_d), (width / face_width).min(1.0), depth));
                }
                FaultKind::Chip { height } => {
                    let (gear, roll_of) = match f.gear {
                        CrackedGear::Pinion => (&g.pinion, s_a),
                        CrackedGear::Wheel => (&g.wheel, g.line_of_action_length - s_d),
                    };
                    // the lowest point of the flank that meets the mate: below it the chip
                    // has taken the whole active profile
                    let lowest = (gear.base_radius.powi(2) + roll_of.powi(2)).sqrt();
                    let max = gear.tip_radius - lowest;
                    if !(height.is_finite() && height > 0.0 && height < max) {
                        return Err(GearError::parameter(
                            "ChippedTooth height",
                            height,
                            format!(
                                "0 < height < {} m (tip radius minus the radius where the active profile starts); \
                                 a chip that deep takes the whole active flank: use BrokenTooth",
                                real(max)
                            ),
                        ));
                    }
                    let roll = ((gear.tip_radius - height).powi(2) - gear.base_radius.powi(2)).sqrt();
                    match f.gear {
                        CrackedGear::Pinion => r.hi = roll.min(s_d),
                        CrackedGear::Wheel => r.lo = (g.line_of_action_length - roll).max(s_a),
                    }
                }
                FaultKind::Broken => {
                    r.lo = f64::INFINITY;
                    r.hi = f64::NEG_INFINITY;
                }
            }
            faults.push(r);
        }
        let set = FaultSet { faults, contact_start: s_a, contact_end: s_d, base_pitch: g.base_pitch, teeth };
        set.check_conflicts()?;
        set.check_contact(g.contact_ratio)?;
        Ok(Some(set))
    }

    fn on(&self, tp: usize, tw: usize) -> impl Iterator<Item = &Resolved> {
        self.faults.iter().filter(move |f| match f.gear {
            CrackedGear::Pinion => f.tooth == tp,
            CrackedGear::Wheel => f.tooth == tw,
        })
    }

    /// Whether the pair of pinion tooth `tp` and wheel tooth `tw` holds a faulty tooth.
    pub fn involves(&self, tp: usize, tw: usize) -> bool {
        self.on(tp, tw).next().is_some()
    }

    /// Contact window of the pair (m from N1): the path of contact, cut by chips; empty
    /// (lo > hi) when a tooth of the pair is broken.
    pub fn window(&self, tp: usize, tw: usize) -> (f64, f64) {
        self.on(tp, tw).fold((self.contact_start, self.contact_end), |(lo, hi), f| (lo.max(f.lo), hi.min(f.hi)))
    }

    /// How the pair (tp, tw) carries load at position s (m from N1). Pits on the pair's two
    /// teeth that both cover s multiply their intact fractions; the pitted rest then sits at
    /// the shallower depth (its deeper part cannot touch first).
    pub fn slices(&self, tp: usize, tw: usize, s: f64) -> Slices {
        let (lo, hi) = self.window(tp, tw);
        if !(s >= lo && s <= hi) {
            return Slices { intact: 0.0, pit: 0.0, depth: 0.0 };
        }
        let mut out = Slices::HEALTHY;
        let mut depth = f64::INFINITY;
        for f in self.on(tp, tw) {
            if let Some((a, b, fraction, d)) = f.pit
                && s >= a
                && s <= b
            {
                out.intact *= 1.0 - fraction;
                depth = depth.min(d);
            }
        }
        if depth.is_finite() {
            out.pit = 1.0 - out.intact;
            out.depth = depth;
        }
        out
    }

    /// Positions where a faulty pair's load carrying jumps (m from N1): window ends inside
    /// the path of contact and pit edges. They are breakpoints of the integration.
    pub fn edges(&self) -> Vec<f64> {
        let mut out = Vec::new();
        let inside = |x: f64| x > self.contact_start && x < self.contact_end;
        for f in &self.faults {
            for x in [f.lo, f.hi] {
                if x.is_finite() && inside(x) {
                    out.push(x);
                }
            }
            if let Some((a, b, _, _)) = f.pit {
                out.extend([a, b].into_iter().filter(|&x| inside(x)));
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// Each fault's gear, model name and tooth, as given.
    pub fn teeth(&self) -> impl Iterator<Item = (CrackedGear, &'static str, usize)> + '_ {
        self.faults.iter().map(|f| (f.gear, f.kind.name(), f.tooth))
    }

    /// Whether any fault has a pit (its pairs then need the per-pair contact).
    pub fn has_pits(&self) -> bool {
        self.faults.iter().any(|f| f.pit.is_some())
    }

    /// Mesh periods after which the faults repeat: the faulty gear's tooth count, or the
    /// hunting period lcm(Z1, Z2) with faults on both gears.
    pub fn periods(&self) -> usize {
        let (z1, z2) = (self.teeth.0 as usize, self.teeth.1 as usize);
        let on_pinion = self.faults.iter().any(|f| f.gear == CrackedGear::Pinion);
        let on_wheel = self.faults.iter().any(|f| f.gear == CrackedGear::Wheel);
        match (on_pinion, on_wheel) {
            (true, true) => z1 / gcd(z1, z2) * z2,
            (true, false) => z1,
            (false, true) => z2,
            (false, false) => 1,
        }
    }

    /// Faults whose size looks like a unit slip: a pit deeper than a quarter of the module
    /// (micrometres given as mm, or mm as m).
    pub fn implausible(list: &[FaultSpec], module: f64) -> Vec<String> {
        let mut out = Vec::new();
        for f in list {
            if let FaultKind::Spall { depth, .. } = f.kind
                && depth > 0.25 * module
            {
                out.push(format!(
                    "Spall depth = {} m is more than a quarter of the module ({} m): spalls are tens to hundreds of \
                     micrometres deep; was it given in mm?",
                    real(depth),
                    real(module)
                ));
            }
        }
        out
    }
}

pub(crate) fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The contact of a pair slot from its k(s), the fault slices and its separation: the
/// elastic force sum over the slices of k_slice max(delta - e_slice, 0) for a deflection
/// delta (m). Used by the quasi-static solutions.
pub fn slice_force(k: f64, slices: Slices, e: f64, delta: f64) -> f64 {
    slices.intact * k * (delta - e).max(0.0) + slices.pit * k * (delta - e - slices.depth).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::geometry::GearSpec;

    fn paper() -> PairGeometry {
        PairGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01)).unwrap()
    }

    fn set(kind: FaultKind, gear: CrackedGear, tooth: i64) -> Result<Option<FaultSet>> {
        FaultSet::new(&paper(), 0.02, &[FaultSpec { gear, tooth, kind }])
    }

    #[test]
    fn chip_windows_follow_the_reduced_tip_circle() {
        let g = paper();
        let f = set(FaultKind::Chip { height: 0.5e-3 }, CrackedGear::Pinion, 3).unwrap().unwrap();
        let (lo, hi) = f.window(3, 7);
        let want = ((g.pinion.tip_radius - 0.5e-3).powi(2) - g.pinion.base_radius.powi(2)).sqrt();
        assert_eq!(lo, g.contact_start);
        assert!((hi - want).abs() < 1e-15 && hi < g.contact_end);
        // 12.2622 mm for the paper's pinion (docs/faults.md)
        assert!((hi * 1e3 - 12.2622).abs() < 1e-4, "{hi}");
        assert_eq!(f.window(4, 3), (g.contact_start, g.contact_end));
        let w = set(FaultKind::Chip { height: 0.5e-3 }, CrackedGear::Wheel, 3).unwrap().unwrap();
        let (lo, _) = w.window(0, 3);
        let roll = ((g.wheel.tip_radius - 0.5e-3).powi(2) - g.wheel.base_radius.powi(2)).sqrt();
        assert!((lo - (g.line_of_action_length - roll)).abs() < 1e-15 && lo > g.contact_start);
        assert_eq!(f.edges(), vec![hi]);
    }

    #[test]
    fn broken_tooth_has_an_empty_window_and_carries_nothing() {
        let f = set(FaultKind::Broken, CrackedGear::Wheel, 29).unwrap().unwrap();
        let g = paper();
        let mid = 0.5 * (g.contact_start + g.contact_end);
        assert_eq!(f.slices(0, 29, mid), Slices { intact: 0.0, pit: 0.0, depth: 0.0 });
        assert_eq!(f.slices(0, 28, mid), Slices::HEALTHY);
        assert!(f.edges().is_empty());
        assert_eq!(f.periods(), 30);
    }

    #[test]
    fn pits_split_the_width_and_combine() {
        let g = paper();
        let spall = |w: f64, d: f64, gear| FaultSpec {
            gear,
            tooth: 0,
            kind: FaultKind::Spall { position: 7.5e-3, length: 1e-3, width: w, depth: d },
        };
        let f = FaultSet::new(&g, 0.02, &[spall(0.01, 20e-6, CrackedGear::Pinion), spall(0.005, 5e-6, CrackedGear::Wheel)])
            .unwrap()
            .unwrap();
        let s = f.slices(0, 0, 8e-3);
        assert_eq!(s.intact, 0.5 * 0.75);
        assert_eq!(s.pit, 1.0 - 0.5 * 0.75);
        assert_eq!(s.depth, 5e-6);
        assert_eq!(f.slices(0, 1, 8e-3), Slices { intact: 0.5, pit: 0.5, depth: 20e-6 });
        assert_eq!(f.slices(0, 0, 9e-3), Slices::HEALTHY);
        assert_eq!(f.edges(), vec![7.5e-3, 8.5e-3]);
        assert_eq!(f.periods(), 150);
        // the force: the pit closes once the intact part has deflected by its depth
        let one = Slices { intact: 0.5, pit: 0.5, depth: 20e-6 };
        assert_eq!(slice_force(2e8, one, 0.0, 10e-6), 0.5 * 2e8 * 10e-6);
        assert!((slice_force(2e8, one, 0.0, 30e-6) - (0.5 * 2e8 * 30e-6 + 0.5 * 2e8 * 10e-6)).abs() < 1e-9);
    }

    #[test]
    fn bad_faults_name_the_parameter_and_the_range() {
        let msg = |r: Result<Option<FaultSet>>| r.unwrap_err().to_string();
        let e = msg(set(FaultKind::Broken, CrackedGear::Pinion, 25));
        assert!(e.contains("tooth") && e.contains("25") && e.contains("< 25"), "{e}");
        let spall = |position, length, width, depth| FaultKind::Spall { position, length, width, depth };
        let e = msg(set(spall(7.5, 1e-3, 0.01, 1e-5), CrackedGear::Pinion, 0));
        assert!(e.contains("Spall position") && e.contains("7.5"), "{e}");
        let e = msg(set(spall(12e-3, 2e-3, 0.01, 1e-5), CrackedGear::Pinion, 0));
        assert!(e.contains("Spall length"), "{e}");
        let e = msg(set(spall(8e-3, 1e-3, 0.03, 1e-5), CrackedGear::Pinion, 0));
        assert!(e.contains("Spall width") && e.contains("0.02"), "{e}");
        let e = msg(set(spall(8e-3, 1e-3, 0.01, -1e-5), CrackedGear::Pinion, 0));
        assert!(e.contains("Spall depth"), "{e}");
        // deeper than the module (2 mm): a depth in mm given as m
        let e = msg(set(spall(8e-3, 1e-3, 0.01, 0.03), CrackedGear::Pinion, 0));
        assert!(e.starts_with("Spall depth = 0.03 is out of range: 0 < depth <= 0.002 m (the module"), "{e}");
        assert!(set(spall(8e-3, 1e-3, 0.01, 2e-3), CrackedGear::Pinion, 0).is_ok());
        let e = msg(set(FaultKind::Chip { height: 3.5e-3 }, CrackedGear::Pinion, 0));
        assert!(e.contains("ChippedTooth height") && e.contains("BrokenTooth"), "{e}");
        let e = msg(set(FaultKind::Chip { height: f64::NAN }, CrackedGear::Wheel, 0));
        assert!(e.contains("ChippedTooth height"), "{e}");
        assert!(FaultSet::new(&paper(), 0.02, &[]).unwrap().is_none());
    }
}
