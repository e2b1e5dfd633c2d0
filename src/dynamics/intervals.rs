//! Per-pair path: the stretches of time a load-carrying strip stands open or touches on its
//! back flank while in the path of contact, and the cap on how often a strip may switch
//! (docs/real_gears.md §2.6). Bookkeeping only: nothing here feeds back into the integration,
//! so a run's record is bit for bit what it was without it.

use super::model::{GearModel, MAX_ELEMENTS, Mode, State};
use super::simulate::{CaseError, linear_rates};
use crate::error::GearError;

/// Switches into or out of the open state one strip may make in one mesh period before the
/// run stops as chattering, beyond those its separation and the model's vibration can cause
/// (`excitation_switches`, `VIBRATION_SWITCHES`). A strip that opens on a relief or a pitch
/// deviation and closes again switches a few times a period (at most 18 for ISO grade 6-9
/// deviations at 300-2400 rev/min, with or without backlash); a pair grazing its flank
/// with gated damping can switch without end, every switch a restart, and would otherwise
/// run until `max_steps` after hours.
pub const CHATTER_CAP: u32 = 64;

/// Openings and closings a strip can make per cycle of the model's fastest oscillation: a
/// pair vibrating through its whole open zone goes drive, open, back, open, drive. More
/// cycles fit in a mesh period at a lower speed.
const VIBRATION_SWITCHES: f64 = 4.0;

/// Switches per mesh period a strip can make by following its separation alone: an imposed
/// transmission error of highest harmonic k crosses each of the two boundaries up to 2k
/// times a mesh period (a sum of sinusoids up to k has at most 2k zeros a period), and the
/// form deviations of the two teeth, of n_p and n_w cycles over the path of contact, cross
/// the drive boundary up to 2 (n_p + n_w) times. A harmonic-40 error opening the mesh is
/// some 80 switches a period through zones of no width, none of them chatter.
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
    /// Openings and closings in the mesh period so far, and the cap.
    pub events: u32,
    pub cap: u32,
}

impl std::fmt::Display for Chatter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let strip = if self.pit { "the pit strip of the pair" } else { "the pair" };
        write!(
            f,
            "contact chatter at t = {:.9} s: {strip} of pinion tooth {} and wheel tooth {} opened or closed {} times \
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
    /// Switches allowed per mesh period beyond the vibration's, and the fastest oscillation
    /// of the model (Hz; 0 with a fixed cap); the current period's cap.
    base: u32,
    fastest: f64,
    cap: u32,
    intervals: Intervals,
}

impl Tracker {
    /// Intervals from `start` (s) on. The cap on switches per strip and mesh period is
    /// `fixed`, or `CHATTER_CAP` plus what the model's excitation and its fastest
    /// oscillation, linearised at `z0`, can cause.
    pub(crate) fn new(model: &GearModel, z0: &State, start: f64, fixed: Option<u32>) -> Self {
        let (base, fastest) = match fixed {
            Some(cap) => (cap, 0.0),
            // the linearisation is a 16 x 16 eigenproblem, not worth it without strips
            None if model.contact.is_none() => (CHATTER_CAP, 0.0),
            None => (CHATTER_CAP.saturating_add(excitation_switches(model)), linear_rates(model, z0).1 / std::f64::consts::TAU),
        };
        Tracker { strips: [Strip::default(); MAX_ELEMENTS], elements: 0, period: i64::MIN, start, base, fastest, cap: base, intervals: Intervals::default() }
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
        if new_period {
            // the mesh period's length now (it changes along a speed profile)
            let mesh_time = model.base_pitch / (model.rb_p * model.nominal(t).1);
            let vibration = (VIBRATION_SWITCHES * (self.fastest * mesh_time).ceil()).min(u32::MAX as f64) as u32;
            self.cap = self.base.saturating_add(vibration);
        }
        self.period = mode.n;
        for e in 0..mode.elements {
            self.set(model, e, mode.state[e], t)?;
        }
        Ok(())
    }

    /// An event at `t`: the states went from `before` to `mode.state`. Only opening and
    /// closing count: where plus material leaves the open zone no width, deviations without
    /// backlash make a pair jump between its flanks hundreds of times a mesh period at low
    /// speed (the jammed mesh `System` warns of), and cross its back boundary in drive contact
    /// as often without a change, both handled at a fraction of a second a run.
    pub(crate) fn event(&mut self, model: &GearModel, before: &[i8], mode: &Mode, t: f64) -> Result<(), CaseError> {
        for e in 0..self.elements {
            let (old, new) = (before[e], mode.state[e]);
            if old != new && (old == 0 || new == 0) {
                let s = &mut self.strips[e];
                s.events += 1;
                if s.events > self.cap {
                    let (tp, tw) = model.teeth_of(s.count);
                    return Err(CaseError::Chatter(Chatter { t, pinion_tooth: tp as i64, wheel_tooth: tw as i64, pit: s.pit, events: s.events, cap: self.cap }));
                }
            }
            self.set(model, e, new, t)?;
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
        relieved_at(DynamicsParams::paper().pinion_speed)
    }

    fn relieved_at(pinion_speed: f64) -> crate::dynamics::model::GearModel {
        let (p, w) = (GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01));
        let params = DynamicsParams { pinion_speed, ..DynamicsParams::paper() };
        let mut model = kernel::build_model(p, w, params, Tvms::PotentialEnergy(RootModel::Block), None).unwrap();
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

    fn run(model: &crate::dynamics::model::GearModel, s: &Sampling, cap: Option<u32>) -> Result<Record, CaseError> {
        kernel::simulate_capped(model, kernel::start_state(model), s, Method::Dop853, &|| false, cap)
    }

    #[test]
    fn intervals_are_ordered_disjoint_per_strip_and_within_the_run() {
        let model = relieved();
        let s = sampling(0, 200);
        let rec = run(&model, &s, None).unwrap();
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
        assert!(run(&ideal, &s, None).unwrap().intervals.is_empty());
    }

    #[test]
    fn a_later_record_keeps_the_intervals_of_its_span_cut_at_its_start() {
        let model = relieved();
        let full = run(&model, &sampling(0, 200), None).unwrap();
        // 4.15 ms: the pair that entered at 4 ms is still open
        let late = run(&model, &sampling(83, 117), None).unwrap();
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
        let ok = run(&model, &s, None).unwrap();
        // each strip switches once a mesh period here (a pair closes after entering open,
        // another opens before leaving): with no switch allowed, the first one stops the run
        let Err(CaseError::Chatter(c)) = run(&model, &s, Some(0)) else { panic!("expected chatter") };
        assert_eq!((c.events, c.cap, c.pit), (1, 0, false));
        let first = ok.intervals.t_close.iter().copied().filter(|&t| t > 0.0).fold(f64::INFINITY, f64::min);
        assert_eq!((c.t, c.pinion_tooth, c.wheel_tooth), (first, 0, 0), "the pair that entered at t = 0 closing");
        let msg = c.to_string();
        for part in ["pinion tooth 0 and wheel tooth 0", "opened or closed 1 times", "at most 0", "mesh_damping_ratio", "contact_gated_damping=False", "backlash", "rtol"] {
            assert!(msg.contains(part), "{part}: {msg}");
        }
        // a cap of 1 is not reached: nothing changes
        let capped = run(&model, &s, Some(1)).unwrap();
        assert_eq!((capped.states, capped.events, capped.intervals), (ok.states, ok.events, ok.intervals));
    }

    #[test]
    fn the_cap_allows_what_the_excitation_and_the_vibration_cause() {
        let cap_of = |model: &crate::dynamics::model::GearModel, fixed: Option<u32>| {
            let mut t = Tracker::new(model, &kernel::start_state(model), 0.0, fixed);
            t.enter(model, &model.mode_at(1e-6, 1), 0.0).unwrap();
            (t.cap, t.fastest)
        };
        let w = DynamicsParams::paper().pinion_speed;
        let mut model = relieved();
        let (cap, fastest) = cap_of(&model, None);
        // the paper pair's fastest mode is 13.0 kHz; the mesh period 1 ms at 2400 rev/min
        assert!((1.2e4..1.4e4).contains(&fastest), "{fastest}");
        assert_eq!(cap, CHATTER_CAP + 4 * (fastest * 1e-3).ceil() as u32);
        // a quarter of the speed: four times the vibration cycles a mesh period
        let (slow, _) = cap_of(&relieved_at(w / 4.0), None);
        assert_eq!(slow, CHATTER_CAP + 4 * (fastest * 4e-3).ceil() as u32);
        // a transmission error of harmonic 19.5 adds 4 x 20
        model.contact.as_mut().unwrap().transmission_error = vec![crate::dynamics::contact::Harmonic { amplitude: 1e-6, harmonic: 19.5, phase: 0.0 }];
        assert_eq!(cap_of(&model, None).0, cap + 80);
        assert_eq!(cap_of(&model, Some(3)).0, 3);
    }
}
