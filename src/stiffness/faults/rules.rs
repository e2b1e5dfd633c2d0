//! Fault sets the model cannot represent (docs/faults.md §4, §7): faults that contradict each
//! other on one tooth, and faults that leave the mesh without any pair in contact for longer
//! than a base pitch. A pair meets only on its line of action within the path of contact, so
//! past a base pitch of free flight the pinion runs ahead by a large part of a pitch before
//! the next pair can strike (the real tip-corner contact before the path is not modelled).

use super::{FaultKind, FaultSet, Resolved};
use crate::error::{GearError, Result, general};
use crate::stiffness::crack::CrackedGear;

/// The longest stretch of the faults' period with no pair in contact, in travel along the
/// line of action (m): [start, end], start where the last carrying pair lets go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Gap {
    pub start: f64,
    pub end: f64,
}

impl Gap {
    fn length(&self) -> f64 {
        self.end - self.start
    }
}

fn where_(f: &Resolved) -> String {
    format!("{} tooth {}", f.gear, f.tooth)
}

impl FaultSet {
    /// Refuses two faults on one tooth that say the same thing twice or contradict each other:
    /// a tooth breaks once and has one tip, a broken tooth has no flank left for another fault,
    /// and a pit cannot lie on the part a chip took. Pits that overlap without being the same
    /// combine (docs/faults.md §7), as do a chip and a pit on its remaining flank.
    pub(super) fn check_conflicts(&self) -> Result<()> {
        let tol = 1e-9 * self.base_pitch;
        for (i, a) in self.faults.iter().enumerate() {
            for b in &self.faults[i + 1..] {
                if a.gear != b.gear || a.tooth != b.tooth {
                    continue;
                }
                let at = where_(a);
                let refuse = |what: String| Err(GearError::Faults(format!("faults hold {what}")));
                match (&a.kind, &b.kind) {
                    (FaultKind::Broken, FaultKind::Broken) => return refuse(format!("2 BrokenTooth on {at}: a tooth breaks once")),
                    (FaultKind::Chip { .. }, FaultKind::Chip { .. }) => {
                        return refuse(format!("2 ChippedTooth on {at}: a tooth has one tip; give one chip, as deep as the deepest"));
                    }
                    (FaultKind::Spall { .. }, FaultKind::Spall { .. }) if a.kind == b.kind => {
                        return refuse(format!(
                            "the same Spall twice on {at}: two pits at one place would combine as two independent pits \
                             (docs/faults.md §7); give it once"
                        ));
                    }
                    (FaultKind::Broken, other) | (other, FaultKind::Broken) => {
                        return refuse(format!(
                            "a {} on {at}, which is broken (BrokenTooth): a broken tooth has no flank left for it",
                            other.name()
                        ));
                    }
                    (FaultKind::Chip { .. }, FaultKind::Spall { .. }) => pit_on_chip(a, b, tol)?,
                    (FaultKind::Spall { .. }, FaultKind::Chip { .. }) => pit_on_chip(b, a, tol)?,
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// Refuses a broken tooth that also holds the crack (the crack lives outside the set).
    pub fn check_crack(&self, gear: CrackedGear, tooth: usize) -> Result<()> {
        match self.faults.iter().find(|f| f.gear == gear && f.tooth == tooth && f.kind == FaultKind::Broken) {
            Some(f) => Err(GearError::Faults(format!(
                "faults hold a BrokenTooth on {}, the cracked tooth: a broken tooth has no root left to crack",
                where_(f)
            ))),
            None => Ok(()),
        }
    }

    /// The longest stretch without any pair in contact over the faults' period; None when
    /// no pair ever carries (every pair holds a broken tooth).
    pub(super) fn longest_gap(&self) -> Option<Gap> {
        let (z1, z2) = (self.teeth.0 as usize, self.teeth.1 as usize);
        let period = self.periods();
        let pb = self.base_pitch;
        // pair n enters at travel n p_b; its window [lo, hi] is travel n p_b + (lo, hi) - s_A
        let mut spans: Vec<(f64, f64)> = (0..period)
            .filter_map(|n| {
                let (lo, hi) = self.window(n % z1, n % z2);
                let at = n as f64 * pb - self.contact_start;
                (lo <= hi).then_some((at + lo, at + hi))
            })
            .collect();
        if spans.is_empty() {
            return None;
        }
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        // the next period's first pairs close the gap that wraps around its end
        let cycle = period as f64 * pb;
        let next: Vec<(f64, f64)> = spans.iter().map(|&(a, b)| (a + cycle, b + cycle)).collect();
        // the previous period's last pairs may still carry after the first pair lets go
        let mut reach = spans.iter().map(|&(_, b)| b - cycle).fold(spans[0].1, f64::max);
        let mut best = Gap { start: reach, end: reach };
        for &(a, b) in spans.iter().skip(1).chain(next.iter()) {
            if a > reach && a - reach > best.length() {
                best = Gap { start: reach, end: a };
            }
            reach = reach.max(b);
            if a > cycle + spans[0].0 {
                break;
            }
        }
        Some(best)
    }

    /// The faults that cut the windows of the pairs meant to carry over `gap`: "pinion
    /// tooth 5 (BrokenTooth), ..." in mesh order.
    fn culprits(&self, gap: Gap) -> String {
        let (z1, z2) = (self.teeth.0 as usize, self.teeth.1 as usize);
        let pb = self.base_pitch;
        let path = self.contact_end - self.contact_start;
        let (first, last) = (((gap.start - path) / pb).floor() as i64, (gap.end / pb).ceil() as i64);
        let mut names: Vec<String> = Vec::new();
        for n in first..=last {
            let (tp, tw) = (n.rem_euclid(z1 as i64) as usize, n.rem_euclid(z2 as i64) as usize);
            let (a, b) = (n as f64 * pb, n as f64 * pb + path);
            if b <= gap.start || a >= gap.end {
                continue;
            }
            for f in self.on(tp, tw).filter(|f| f.pit.is_none()) {
                let name = format!("{} ({})", where_(f), f.kind.name());
                if !names.contains(&name) {
                    names.push(name);
                }
            }
        }
        names.join(", ")
    }

    /// Refuses faults that leave the mesh with no pair in contact for more than a base pitch,
    /// or with no pair that ever carries. With a contact ratio eps below 2 one broken tooth
    /// leaves (2 - eps) p_b, two consecutive ones (3 - eps) p_b: the second is refused.
    pub(super) fn check_contact(&self, contact_ratio: f64) -> Result<()> {
        if !self.faults.iter().any(|f| f.pit.is_none()) {
            return Ok(());
        }
        let Some(gap) = self.longest_gap() else {
            return Err(GearError::Faults(
                "faults leave no tooth pair that can carry: every pair of the mesh holds a broken tooth (the mesh \
                 stiffness would be 0 throughout)"
                    .into(),
            ));
        };
        let pb = self.base_pitch;
        if gap.length() > pb * (1.0 + 1e-9) {
            return Err(GearError::Faults(format!(
                "faults leave the mesh with no tooth pair in contact over {} base pitches ({} m of travel along the line \
                 of action; contact ratio {}) at {}: the model has contact only on the path of contact, so the pinion \
                 would run ahead by a large part of a pitch before the next pair meets; at most one base pitch without \
                 contact can be simulated (docs/faults.md §4)",
                general(gap.length() / pb, 3),
                general(gap.length(), 4),
                general(contact_ratio, 4),
                self.culprits(gap)
            )));
        }
        Ok(())
    }

    /// The model limit a simulation with these faults runs into, if any: a stretch with no
    /// pair in contact (a broken tooth, a chip deeper than the overlap of contact), whose
    /// free flight ends at the next pair's entry with an impact that is an upper bound.
    pub fn free_flight_note(&self) -> Option<String> {
        let gap = self.longest_gap()?;
        if gap.length() <= 1e-9 * self.base_pitch {
            return None;
        }
        let culprits = self.culprits(gap);
        let verb = if culprits.contains(", ") { "leave" } else { "leaves" };
        Some(format!(
            "{culprits} {verb} the mesh with no tooth pair in contact over {} of a base pitch ({} m of travel along the line of \
             action): the pinion runs free there and the next pair meets only from the start of active contact; the \
             earlier contact of a real tooth's tip corner is not modelled, so the impact that ends the free flight and \
             its peak forces are upper bounds (docs/faults.md §4)",
            general(gap.length() / self.base_pitch, 3),
            general(gap.length(), 4)
        ))
    }
}

/// A pit must lie on what is left of a chipped tooth's flank: before the chip's cut on the
/// pinion (its contact ends there), after it on the wheel (its contact starts there).
fn pit_on_chip(chip: &Resolved, pit: &Resolved, tol: f64) -> Result<()> {
    let (Some((start, end, _, _)), FaultKind::Spall { position, length, .. }) = (pit.pit, pit.kind) else {
        return Ok(());
    };
    let why = "the chipped part has no flank to pit";
    match chip.gear {
        CrackedGear::Pinion if start >= chip.hi - tol => Err(GearError::parameter(
            "Spall position",
            position,
            format!("position < {} m on {}: its ChippedTooth ends the flank there; {why}", general(chip.hi, 6), where_(pit)),
        )),
        CrackedGear::Pinion if end > chip.hi + tol => Err(GearError::parameter(
            "Spall length",
            length,
            format!(
                "0 < length <= {} m on {}: its ChippedTooth ends the flank at {} m from N1; {why}",
                general(chip.hi - start, 6),
                where_(pit),
                general(chip.hi, 6)
            ),
        )),
        CrackedGear::Wheel if start < chip.lo - tol => Err(GearError::parameter(
            "Spall position",
            position,
            format!(
                "position >= {} m on {}: its ChippedTooth starts the flank there (m from N1); {why}",
                general(chip.lo, 6),
                where_(pit)
            ),
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::super::FaultSpec;
    use super::*;
    use crate::stiffness::geometry::{GearSpec, PairGeometry};

    fn paper() -> PairGeometry {
        PairGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01)).unwrap()
    }

    fn on(gear: CrackedGear, tooth: i64, kind: FaultKind) -> FaultSpec {
        FaultSpec { gear, tooth, kind }
    }

    fn pinion(tooth: i64, kind: FaultKind) -> FaultSpec {
        on(CrackedGear::Pinion, tooth, kind)
    }

    fn refused(list: &[FaultSpec]) -> String {
        FaultSet::new(&paper(), 0.02, list).unwrap_err().to_string()
    }

    fn set(list: &[FaultSpec]) -> FaultSet {
        FaultSet::new(&paper(), 0.02, list).unwrap().unwrap()
    }

    const BROKEN: FaultKind = FaultKind::Broken;

    fn spall(position: f64, length: f64) -> FaultKind {
        FaultKind::Spall { position, length, width: 0.01, depth: 50e-6 }
    }

    fn chip(height: f64) -> FaultKind {
        FaultKind::Chip { height }
    }

    #[test]
    fn faults_that_repeat_or_contradict_each_other_on_one_tooth_are_refused() {
        assert_eq!(refused(&[pinion(5, BROKEN), pinion(5, BROKEN)]), "faults hold 2 BrokenTooth on pinion tooth 5: a tooth breaks once");
        let e = refused(&[pinion(5, chip(0.5e-3)), pinion(5, chip(1e-3))]);
        assert!(e.starts_with("faults hold 2 ChippedTooth on pinion tooth 5: a tooth has one tip"), "{e}");
        let e = refused(&[pinion(5, spall(7.5e-3, 1e-3)), pinion(5, spall(7.5e-3, 1e-3))]);
        assert!(e.starts_with("faults hold the same Spall twice on pinion tooth 5: "), "{e}");
        for other in [spall(7.5e-3, 1e-3), chip(0.5e-3)] {
            let name = other.name();
            for list in [[pinion(5, BROKEN), pinion(5, other)], [pinion(5, other), pinion(5, BROKEN)]] {
                assert_eq!(
                    refused(&list),
                    format!("faults hold a {name} on pinion tooth 5, which is broken (BrokenTooth): a broken tooth has no flank left for it")
                );
            }
        }
        // pits that overlap without being the same combine (docs/faults.md §7); the same tooth
        // index on the other gear is another tooth
        set(&[pinion(5, spall(7.5e-3, 1e-3)), pinion(5, spall(8e-3, 1e-3))]);
        set(&[pinion(5, BROKEN), on(CrackedGear::Wheel, 5, spall(7.5e-3, 1e-3))]);
    }

    #[test]
    fn a_pit_must_lie_on_what_a_chip_left() {
        // a 1 mm chip ends the pinion's flank at 11.1405 mm
        set(&[pinion(3, chip(1e-3)), pinion(3, spall(9e-3, 2e-3))]);
        let e = refused(&[pinion(3, chip(1e-3)), pinion(3, spall(10.5e-3, 1.5e-3))]);
        assert!(e.starts_with("Spall length = 0.0015 is out of range: 0 < length <= 0.000640") && e.contains("pinion tooth 3"), "{e}");
        assert!(e.contains("ends the flank at 0.01114") && e.contains("the chipped part has no flank to pit"), "{e}");
        let e = refused(&[pinion(3, spall(11.5e-3, 1e-3)), pinion(3, chip(1e-3))]);
        assert!(e.starts_with("Spall position = 0.0115 is out of range: position < 0.01114"), "{e}");
        // on the wheel the chip moves the start of contact
        let wheel = |kind| on(CrackedGear::Wheel, 2, kind);
        let lo = set(&[wheel(chip(1e-3))]).window(0, 2).0;
        set(&[wheel(chip(1e-3)), wheel(spall(lo + 1e-4, 1e-3))]);
        let e = refused(&[wheel(chip(1e-3)), wheel(spall(lo - 1e-4, 1e-3))]);
        assert!(e.starts_with("Spall position = ") && e.contains(&format!("position >= {} m on wheel tooth 2", general(lo, 6))), "{e}");
    }

    #[test]
    fn a_broken_tooth_on_the_cracked_tooth_is_refused() {
        let f = set(&[pinion(4, BROKEN), pinion(7, chip(0.5e-3))]);
        assert!(f.check_crack(CrackedGear::Pinion, 3).is_ok() && f.check_crack(CrackedGear::Wheel, 4).is_ok());
        assert!(f.check_crack(CrackedGear::Pinion, 7).is_ok());
        assert_eq!(
            f.check_crack(CrackedGear::Pinion, 4).unwrap_err().to_string(),
            "faults hold a BrokenTooth on pinion tooth 4, the cracked tooth: a broken tooth has no root left to crack"
        );
    }

    #[test]
    fn no_contact_for_more_than_a_base_pitch_is_refused() {
        let g = paper();
        let eps = g.contact_ratio;
        // one broken tooth: (2 - eps) p_b without contact, 0.3674 p_b (docs/faults.md §4)
        let one = set(&[pinion(3, BROKEN)]);
        let gap = one.longest_gap().unwrap();
        assert!((gap.length() / g.base_pitch - (2.0 - eps)).abs() < 1e-12, "{gap:?}");
        let note = one.free_flight_note().unwrap();
        assert!(note.starts_with("pinion tooth 3 (BrokenTooth) leaves the mesh with no tooth pair in contact over 0.367 of a base pitch"), "{note}");
        assert!(note.contains("upper bounds"), "{note}");
        // two apart: two such windows, each short
        set(&[pinion(3, BROKEN), pinion(5, BROKEN)]);
        // two consecutive: (3 - eps) p_b = 1.37 p_b
        let e = refused(&[pinion(3, BROKEN), pinion(4, BROKEN)]);
        assert!(e.starts_with("faults leave the mesh with no tooth pair in contact over 1.37 base pitches"), "{e}");
        assert!(e.contains("at pinion tooth 3 (BrokenTooth), pinion tooth 4 (BrokenTooth): "), "{e}");
        assert!(e.contains("contact ratio 1.633") && e.contains("at most one base pitch"), "{e}");
        // across the end of the revolution
        assert!(refused(&[pinion(24, BROKEN), pinion(0, BROKEN)]).contains("pinion tooth 24 (BrokenTooth), pinion tooth 0 (BrokenTooth)"));
        // pinion tooth 0 and wheel tooth 1 follow each other in pairs 0 and 1 of the hunting period
        let e = refused(&[pinion(0, BROKEN), on(CrackedGear::Wheel, 1, BROKEN)]);
        assert!(e.contains("pinion tooth 0 (BrokenTooth), wheel tooth 1 (BrokenTooth)"), "{e}");
        // pinion 0 and wheel 0 never follow each other on 25/30 (gcd 5): one window each
        set(&[pinion(0, BROKEN), on(CrackedGear::Wheel, 0, BROKEN)]);
        // a chip beyond the overlap of contact (2 mm > 1.6319 mm) before a broken tooth: its pair
        // lets go 4.88 mm after entering, the pair after the broken one enters 2 p_b later
        let e = refused(&[pinion(3, chip(2e-3)), pinion(4, BROKEN)]);
        assert!(e.contains("pinion tooth 3 (ChippedTooth), pinion tooth 4 (BrokenTooth)") && e.contains("1.17 base pitches"), "{e}");
        set(&[pinion(3, chip(1e-3)), pinion(4, BROKEN)]);
        // every pinion tooth broken: nothing ever carries
        let all: Vec<FaultSpec> = (0..25).map(|t| pinion(t, BROKEN)).collect();
        assert_eq!(
            refused(&all),
            "faults leave no tooth pair that can carry: every pair of the mesh holds a broken tooth (the mesh stiffness would be 0 throughout)"
        );
    }

    #[test]
    fn only_a_stretch_without_contact_gets_the_free_flight_note() {
        assert!(set(&[pinion(3, chip(0.5e-3)), pinion(8, spall(7.5e-3, 1e-3))]).free_flight_note().is_none());
        // 2 mm: the chipped pair lets go before the next enters (34 of 5000 points, §8)
        let note = set(&[pinion(3, chip(2e-3))]).free_flight_note().unwrap();
        assert!(note.starts_with("pinion tooth 3 (ChippedTooth) leaves the mesh"), "{note}");
    }
}
