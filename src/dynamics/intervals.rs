//! Per-pair path: the stretches of time a load-carrying strip stands open or touches on its
//! back flank while in the path of contact, and the cap on how often a strip may switch
//! (docs/real_gears.md §2.6). Bookkeeping only: nothing here feeds back into the integration,
//! so a run's record is bit for bit what it was without it.

use super::model::{GearModel, MAX_ELEMENTS, Mode};
use super::simulate::CaseError;
use crate::error::GearError;

/// Contact-state switches (boundaries crossed, counted as `Record::events` counts them) one
/// strip may make in one mesh period before the run stops as chattering, beyond those its
/// excitation can cause (`excitation_switches`). A strip that opens on a relief or a pitch
/// deviation and closes again switches a few times a period; a pair grazing its flank with
/// gated damping can switch without end, every switch a restart, and would otherwise run
/// until `max_steps` after hours.
pub const CHATTER_CAP: u32 = 64;

/// Switches per mesh period a strip can make by following its separation alone: an imposed
/// transmission error of highest harmonic k crosses each of the two boundaries up to 2k
/// times a mesh period (a sum of sinusoids up to k has at most 2k zeros a period), and the
/// form deviations of the two teeth, of n_p and n_w cycles over the path of contact, cross
/// the drive boundary up to 2 (n_p + n_w) times. A harmonic-40 error opening the mesh is
/// some 160 switches a period, none of them chatter.
fn excitation_switches(model: &GearModel) -> u32 {
    let Some(c) = &model.contact else { return 0 };
    let harmonic = c.transmission_error.iter().fold(0.0_f64, |m, h| m.max(h.harmonic));
    let form = c.separation.as_ref().map_or(0.0, |sep| {
        [&sep.pinion, &sep.wheel].iter().map(|g| g.errors.as_ref().map_or(0.0, |t| t.form_cycles.abs())).sum()
    });
    // saturating: a float beyond u32 converts to u32::MAX
    (4.0 * harmonic.ceil() + 2.0 * form.ceil()) as u32
}

/// The intervals of a run, one entry per interval in every array, ordered by start.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Intervals {
    /// Start and end (s); an interval under way when the record starts begins at its first
    /// sample, one still under way when the run ends ends at the run's end.
    pub t_open: Vec<f64>,
    pub t_close: Vec<f64>,
    /// The teeth of the strip's pair (entered at mesh count c: c mod Z1, c mod Z2).
    pub pinion_tooth: Vec<i64>,
    pub wheel_tooth: Vec<i64>,
    /// The strip is a spall's pit strip (else the pair's intact strip, or the whole pair).
    pub pit: Vec<bool>,
    /// Back-flank contact (state -1) rather than open (state 0).
    pub back: Vec<bool>,
    /// Still under way when the run ended.
    pub still_open: Vec<bool>,
}

impl Intervals {
    pub fn len(&self) -> usize {
        self.t_open.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_open.is_empty()
    }

    fn swap(&mut self, a: usize, b: usize) {
        self.t_open.swap(a, b);
        self.t_close.swap(a, b);
        self.pinion_tooth.swap(a, b);
        self.wheel_tooth.swap(a, b);
        self.pit.swap(a, b);
        self.back.swap(a, b);
        self.still_open.swap(a, b);
    }
}

/// A strip that switched more than the cap allows: where, when and how often.
#[derive(Debug, Clone, PartialEq)]
pub struct Chatter {
    /// The time of the switch over the cap (s).
    pub t: f64,
    pub pinion_tooth: i64,
    pub wheel_tooth: i64,
    pub pit: bool,
    /// Switches in the mesh period so far, and the cap.
    pub events: u32,
    pub cap: u32,
}

impl std::fmt::Display for Chatter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let strip = if self.pit { "the pit strip of the pair" } else { "the pair" };
        write!(
            f,
            "contact chatter at t = {:.9} s: {strip} of pinion tooth {} and wheel tooth {} switched contact state {} times \
             within one mesh period (at most {} allowed): it keeps touching and leaving its flank, each switch a restart of \
             the integration. Damp the mesh more (a larger mesh_damping_ratio), let the damping act across the gap \
             (contact_gated_damping=False), give the teeth backlash, or lower rtol",
            self.t, self.pinion_tooth, self.wheel_tooth, self.events, self.cap
        )
    }
}

/// One strip of the current mode: its identity (as `carry_states` tells strips apart), the
/// state of the interval under way (1: none) since when, and its switches this mesh period.
#[derive(Debug, Clone, Copy, Default)]
struct Strip {
    count: i64,
    pit: bool,
    state: i8,
    since: f64,
    events: u32,
}

/// Follows every strip of the per-pair path through the run and collects its intervals.
pub(crate) struct Tracker {
    strips: [Strip; MAX_ELEMENTS],
    elements: usize,
    /// The mesh count of the current mesh period (the newest pair's), whose switches count.
    period: i64,
    /// The first sample time: an interval ending before it is not kept, one under way there
    /// starts there.
    start: f64,
    cap: u32,
    intervals: Intervals,
}

impl Tracker {
    /// Intervals from `start` (s) on; `cap` switches a mesh period allowed beyond the
    /// model's `excitation_switches`.
    pub(crate) fn new(model: &GearModel, start: f64, cap: u32) -> Self {
        let cap = cap.saturating_add(excitation_switches(model));
        Tracker { strips: [Strip::default(); MAX_ELEMENTS], elements: 0, period: i64::MIN, start, cap, intervals: Intervals::default() }
    }

    /// A new segment at `t` with `mode` (its states already carried): strips that left the path
    /// of contact end their interval at `t`, strips that entered start one if they entered open
    /// or on the back flank.
    pub(crate) fn enter(&mut self, model: &GearModel, mode: &Mode, t: f64) -> Result<(), CaseError> {
        let mut next = [Strip::default(); MAX_ELEMENTS];
        let mut kept = [false; MAX_ELEMENTS];
        let new_period = mode.n != self.period;
        for e in 0..mode.elements {
            let count = mode.n - mode.parent[e] as i64;
            let pit = mode.depth[e] > 0.0;
            let old = (0..self.elements).find(|&i| self.strips[i].count == count && self.strips[i].pit == pit);
            next[e] = match old {
                Some(i) => {
                    kept[i] = true;
                    self.strips[i]
                }
                None => Strip { count, pit, state: 1, since: t, events: 0 },
            };
            if new_period {
                next[e].events = 0;
            }
        }
        for i in 0..self.elements {
            if !kept[i] {
                self.close(model, self.strips[i], t, false)?;
            }
        }
        self.strips = next;
        self.elements = mode.elements;
        self.period = mode.n;
        for e in 0..mode.elements {
            self.set(model, e, mode.state[e], t)?;
        }
        Ok(())
    }

    /// An event at `t`: the states went from `before` to `mode.state`; `located` is the strip
    /// whose boundary fired, which counts a switch even when no state changed (as the event
    /// count does), so that an event firing again and again is caught too.
    pub(crate) fn event(&mut self, model: &GearModel, before: &[i8], mode: &Mode, located: usize, t: f64) -> Result<(), CaseError> {
        for e in 0..self.elements {
            let crossed = (mode.state[e] - before[e]).unsigned_abs() as u32;
            let s = &mut self.strips[e];
            s.events += if e == located { crossed.max(1) } else { crossed };
            if s.events > self.cap {
                let (tp, tw) = model.teeth_of(s.count);
                return Err(CaseError::Chatter(Chatter { t, pinion_tooth: tp as i64, wheel_tooth: tw as i64, pit: s.pit, events: s.events, cap: self.cap }));
            }
            self.set(model, e, mode.state[e], t)?;
        }
        Ok(())
    }

    /// The intervals, those still under way ended at the run's end `t_stop`.
    pub(crate) fn finish(mut self, model: &GearModel, t_stop: f64) -> Result<Intervals, CaseError> {
        for i in 0..self.elements {
            self.close(model, self.strips[i], t_stop, true)?;
        }
        // collected as they ended, which is nearly by start: an interval is overtaken only by
        // those of the other strips that lie within it (a few per mesh period, at most the
        // chatter cap's), so an insertion sort is linear in practice and needs no memory
        let v = &mut self.intervals;
        for i in 1..v.len() {
            let mut j = i;
            while j > 0 && v.t_open[j - 1] > v.t_open[j] {
                v.swap(j - 1, j);
                j -= 1;
            }
        }
        Ok(self.intervals)
    }

    /// Strip `e` is in `state` from `t` on: the interval under way ends if the state differs,
    /// and one starts unless the strip is in drive contact.
    fn set(&mut self, model: &GearModel, e: usize, state: i8, t: f64) -> Result<(), CaseError> {
        let s = self.strips[e];
        if s.state == state {
            return Ok(());
        }
        self.close(model, s, t, false)?;
        self.strips[e].state = state;
        self.strips[e].since = t;
        Ok(())
    }

    fn close(&mut self, model: &GearModel, s: Strip, t: f64, still_open: bool) -> Result<(), CaseError> {
        let t_open = s.since.max(self.start);
        // a drive-contact strip has no interval; a switch through a zone of no width, or one
        // before the record, leaves none of positive length
        if s.state == 1 || t <= t_open {
            return Ok(());
        }
        let v = &mut self.intervals;
        // an allocation failure would abort the process (and the interpreter): report it
        if v.t_open.len() == v.t_open.capacity() {
            let grow = v.t_open.len().max(64);
            let fail = |e: std::collections::TryReserveError| {
                CaseError::Model(GearError::Memory(format!("cannot allocate the contact intervals ({} so far): {e}", grow)))
            };
            v.t_open.try_reserve(grow).map_err(fail)?;
            v.t_close.try_reserve(grow).map_err(fail)?;
            v.pinion_tooth.try_reserve(grow).map_err(fail)?;
            v.wheel_tooth.try_reserve(grow).map_err(fail)?;
            v.pit.try_reserve(grow).map_err(fail)?;
            v.back.try_reserve(grow).map_err(fail)?;
            v.still_open.try_reserve(grow).map_err(fail)?;
        }
        let (tp, tw) = model.teeth_of(s.count);
        v.t_open.push(t_open);
        v.t_close.push(t);
        v.pinion_tooth.push(tp as i64);
        v.wheel_tooth.push(tw as i64);
        v.pit.push(s.pit);
        v.back.push(s.state == -1);
        v.still_open.push(still_open);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::contact::ContactInput;
    use crate::dynamics::params::DynamicsParams;
    use crate::dynamics::record::{Outputs, Record};
    use crate::dynamics::simulate::{self as kernel, Method, Sampling};
    use crate::dynamics::tvms::Tvms;
    use crate::stiffness::geometry::{GearSpec, PairGeometry};
    use crate::stiffness::separation::{GearSurface, Modification, ReliefShape};
    use crate::stiffness::tooth::RootModel;
    use nalgebra::SVector;

    /// The paper pair with 10 um of linear tip relief on the pinion over 4 mm: a pair enters
    /// open, closes under load a little later and the pair leaving opens before its exit, a
    /// few switches every mesh period (docs/real_gears.md §2.3).
    fn relieved() -> crate::dynamics::model::GearModel {
        let (p, w) = (GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01));
        let mut model = kernel::build_model(p, w, DynamicsParams::paper(), Tvms::PotentialEnergy(RootModel::Block), None).unwrap();
        let relief = Modification { tip_relief: 10e-6, tip_relief_length: 4e-3, shape: ReliefShape::Linear, ..Modification::NONE };
        let input = ContactInput { pinion: GearSurface { modification: relief, errors: None }, wheel: GearSurface { modification: relief, errors: None }, ..ContactInput::IDEAL };
        model.attach_contact(&PairGeometry::new(p, w).unwrap(), input).unwrap();
        model
    }

    fn sampling(first: u64, count: usize) -> Sampling {
        let rtol = 1e-8;
        Sampling {
            fs: 20000.0,
            first,
            count,
            rtol,
            atol: SVector::from_iterator(kernel::STATE_SCALE.iter().map(|s| s * rtol)),
            max_steps: 1_000_000,
            outputs: Outputs::select(&[5], &[], &[]).unwrap(),
        }
    }

    fn run(model: &crate::dynamics::model::GearModel, s: &Sampling, cap: u32) -> Result<Record, CaseError> {
        kernel::simulate_capped(model, kernel::start_state(model), s, Method::Dop853, &|| false, cap)
    }

    #[test]
    fn intervals_are_ordered_disjoint_per_strip_and_within_the_run() {
        let model = relieved();
        let s = sampling(0, 200);
        let rec = run(&model, &s, CHATTER_CAP).unwrap();
        let iv = &rec.intervals;
        let t_stop = 200.0 / s.fs;
        assert!(rec.events > 10 && iv.len() > 5, "{} events, {} intervals", rec.events, iv.len());
        assert!(iv.t_open.windows(2).all(|w| w[0] <= w[1]));
        for i in 0..iv.len() {
            assert!(0.0 <= iv.t_open[i] && iv.t_open[i] < iv.t_close[i] && iv.t_close[i] <= t_stop, "{i}");
            assert_eq!(iv.still_open[i], iv.t_close[i] == t_stop, "{i}");
            assert!(!iv.pit[i]);
            for j in i + 1..iv.len() {
                let same = iv.pinion_tooth[i] == iv.pinion_tooth[j] && iv.wheel_tooth[i] == iv.wheel_tooth[j];
                assert!(!same || iv.t_close[i] <= iv.t_open[j], "{i} and {j} overlap");
            }
        }
        // the aggregate path has none
        let (p, w) = (GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01));
        let params = DynamicsParams { backlash: 1e-6, motor_torque: 1.0, ..DynamicsParams::paper() };
        let ideal = kernel::build_model(p, w, params, Tvms::PotentialEnergy(RootModel::Block), None).unwrap();
        assert!(run(&ideal, &s, CHATTER_CAP).unwrap().intervals.is_empty());
    }

    #[test]
    fn a_later_record_keeps_the_intervals_of_its_span_cut_at_its_start() {
        let model = relieved();
        let full = run(&model, &sampling(0, 200), CHATTER_CAP).unwrap();
        // 4.15 ms: the pair that entered at 4 ms is still open
        let late = run(&model, &sampling(83, 117), CHATTER_CAP).unwrap();
        let start = 83.0 / 20000.0;
        let kept: Vec<usize> = (0..full.intervals.len()).filter(|&i| full.intervals.t_close[i] > start).collect();
        assert!(kept.len() < full.intervals.len() && !kept.is_empty());
        let iv = &late.intervals;
        assert_eq!(iv.len(), kept.len());
        // the integration does not depend on where the record starts: same events, same times
        for (n, &i) in kept.iter().enumerate() {
            assert_eq!(iv.t_open[n], full.intervals.t_open[i].max(start));
            let f = &full.intervals;
            assert_eq!((iv.t_close[n], iv.pinion_tooth[n], iv.wheel_tooth[n], iv.back[n]), (f.t_close[i], f.pinion_tooth[i], f.wheel_tooth[i], f.back[i]));
        }
        assert_eq!((iv.t_open[0], iv.pinion_tooth[0]), (start, 4), "the interval under way starts at the record");
    }

    #[test]
    fn the_chatter_cap_stops_a_strip_that_switches_too_often() {
        let model = relieved();
        let s = sampling(0, 200);
        let ok = run(&model, &s, CHATTER_CAP).unwrap();
        // each strip switches once a mesh period here (a pair closes after entering open,
        // another opens before leaving): with no switch allowed, the first one stops the run
        let Err(CaseError::Chatter(c)) = run(&model, &s, 0) else { panic!("expected chatter") };
        assert_eq!((c.events, c.cap, c.pit), (1, 0, false));
        let first = ok.intervals.t_close.iter().copied().filter(|&t| t > 0.0).fold(f64::INFINITY, f64::min);
        assert_eq!((c.t, c.pinion_tooth, c.wheel_tooth), (first, 0, 0), "the pair that entered at t = 0 closing");
        let msg = c.to_string();
        for part in ["pinion tooth 0 and wheel tooth 0", "1 times", "at most 0", "mesh_damping_ratio", "contact_gated_damping=False", "backlash", "rtol"] {
            assert!(msg.contains(part), "{part}: {msg}");
        }
        // a cap of 1 is not reached: nothing changes
        let capped = run(&model, &s, 1).unwrap();
        assert_eq!((capped.states, capped.events, capped.intervals), (ok.states, ok.events, ok.intervals));
    }
}
