//! Simulation driver: builds the model from a gear pair, starts from static equilibrium,
//! integrates segment by segment between the known stiffness and friction jumps (and the
//! backlash events), and samples the dense output at t_k = k / fs (docs/dynamics.md §10, docs/integrator.md §5-7).

use super::curve::StiffnessCurve;
pub use super::intervals::{CHATTER_CAP, Chatter, Intervals};
use super::intervals::Tracker;
use super::model::{GearModel, Mode, State};
pub use super::record::{Outputs, Record};
use super::params::{DynamicsParams, LeverRadius, Load};
pub use super::start::{start_state, static_state};
use super::start::period_averages;
pub use super::tvms::{Tvms, TvmsModel};
use crate::error::{GearError, Result};
use crate::ode::dop853::Dop853;
use crate::ode::radau::Radau;
use crate::ode::{OdeError, Options, SegmentSolver};
use crate::stiffness::crack::CrackSpec;
use crate::stiffness::geometry::GearSpec;
use crate::stiffness::mesh::PairModel;
use crate::stiffness::tooth::RootModel;
use nalgebra::SVector;

/// Typical magnitudes of the 16 states (rad, m, rad/s, m/s): atol = rtol * scale gives the
/// reference tolerances at rtol = 1e-10 (docs/integrator.md §9).
pub const STATE_SCALE: [f64; 16] = [
    1e-3, 1e-3, 1e-3, 1e-3, 1e-5, 1e-5, 1e-5, 1e-5, 1.0, 1.0, 1.0, 1.0, 1e-2, 1e-2, 1e-2, 1e-2,
];

/// Builds the model: stiffness curves, mean stiffness, damping constant and load torque.
pub fn build_model(
    pinion: GearSpec,
    wheel: GearSpec,
    params: DynamicsParams,
    tvms: Tvms,
    crack: Option<CrackSpec>,
) -> Result<GearModel> {
    params.validate()?;
    tvms.check_crack(crack.as_ref())?;
    let root = match tvms {
        Tvms::PotentialEnergy(r) | Tvms::Constant(r) => r,
        Tvms::Rectangular(_) => RootModel::Block,
    };
    let pair = PairModel::new(pinion, wheel, root, crack)?;
    let g = pair.geometry;
    let (lo, hi) = (g.contact_start, g.contact_end);
    let (healthy, cracked) = match tvms {
        Tvms::PotentialEnergy(_) | Tvms::Constant(_) => (
            StiffnessCurve::from_model(&pair, false)?,
            if crack.is_some() { Some(StiffnessCurve::from_model(&pair, true)?) } else { None },
        ),
        Tvms::Rectangular(k) => (StiffnessCurve::constant(k, lo, hi), None),
    };
    let (r_p, r_g) = if params.radius == LeverRadius::Pitch {
        (g.pinion.pitch_radius, g.wheel.pitch_radius)
    } else {
        (g.pinion.base_radius, g.wheel.base_radius)
    };
    let (ip, ig) = (params.pinion_inertia, params.wheel_inertia);
    let equivalent_mass = ip * ig / (ip * r_g * r_g + ig * r_p * r_p);
    let mut model = GearModel {
        p: params,
        r_p,
        r_g,
        rb_p: g.pinion.base_radius,
        base_pitch: g.base_pitch,
        contact_start: lo,
        contact_end: hi,
        pitch_point: g.pitch_point(),
        line_length: g.line_of_action_length,
        teeth: (g.pinion.spec.teeth, g.wheel.spec.teeth),
        omega_g: params.pinion_speed * r_p / r_g,
        healthy,
        crack: match (crack, cracked) {
            (Some(c), Some(curve)) => Some((c.gear, c.tooth, curve)),
            _ => None,
        },
        mean_stiffness: 0.0,
        constant_mesh: false,
        c_mesh: 0.0,
        damping_per_stiffness: 0.0,
        equivalent_mass,
        load_torque: 0.0,
        inverse_inertia: [
            1.0 / params.motor_inertia,
            1.0 / ip,
            1.0 / ig,
            1.0 / params.load_inertia,
            1.0 / params.pinion_mass,
            1.0 / params.pinion_mass,
            1.0 / params.wheel_mass,
            1.0 / params.wheel_mass,
        ],
        contact: None,
        faults: None,
        speed: None,
        speed_ratio: g.pinion.spec.teeth as f64 / g.wheel.spec.teeth as f64,
        feed_forward_inertia: 0.0,
        torque_fluctuation: Vec::new(),
    };
    let rho = model.speed_ratio;
    model.feed_forward_inertia = params.motor_inertia + ip + rho * rho * (ig + params.load_inertia);
    let (mean, loss) = period_averages(&model);
    model.mean_stiffness = mean;
    model.constant_mesh = matches!(tvms, Tvms::Constant(_));
    model.c_mesh = 2.0 * params.mesh_damping_ratio * (mean * equivalent_mass).sqrt();
    model.damping_per_stiffness = model.c_mesh / mean;
    let ratio = r_g / r_p;
    model.load_torque = match params.load {
        Load::Balanced => (params.motor_torque - loss) * ratio,
        Load::Viscous => params.motor_torque * ratio,
    };
    Ok(model)
}

/// Fractions of the mesh period at which the pair set or a friction sign changes.
pub fn breakpoint_fractions(model: &GearModel) -> Vec<f64> {
    let eps = (model.contact_end - model.contact_start) / model.base_pitch;
    let pitch = (model.pitch_point - model.contact_start) / model.base_pitch;
    let mut f = vec![0.0, eps.fract(), pitch.rem_euclid(1.0)];
    if let Some(c) = &model.contact {
        // where a relief starts, the separation has a kink
        for s in c.kinks() {
            let x = ((s - model.contact_start) / model.base_pitch).rem_euclid(1.0);
            f.push(if x > 1.0 - 1e-12 { 0.0 } else { x });
        }
    }
    if let Some(faults) = &model.faults {
        // a fault's edges come once per revolution; every mesh period gets them (a
        // breakpoint where nothing jumps costs one restart)
        for s in faults.edges() {
            let x = ((s - model.contact_start) / model.base_pitch).rem_euclid(1.0);
            f.push(if x > 1.0 - 1e-12 { 0.0 } else { x });
        }
    }
    f.sort_by(f64::total_cmp);
    f.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    f
}

/// The integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Dop853,
    Radau,
}

/// Ratio of the fastest decay rate to the fastest oscillation of the model linearised at
/// `z0` (eigenvalues of a forward-difference Jacobian at t = 0). An explicit method's step
/// is set by accuracy to about 1 / (fastest oscillation) and its real-axis stability limit
/// is |h lambda| < ~6 for DOP853, so a ratio above 6 means the explicit method would be
/// stability-limited: the problem is stiff.
pub fn stiffness_ratio(model: &GearModel, z0: &State) -> f64 {
    let (decay, oscillation) = linear_rates(model, z0);
    decay / oscillation
}

/// The fastest decay rate (1/s) and the fastest oscillation (rad/s, at least 1) of the model
/// linearised at `z0` at t = 0.
pub fn linear_rates(model: &GearModel, z0: &State) -> (f64, f64) {
    let mode = model.mode_at(0.0, 1);
    let f0 = model.rhs(0.0, z0, &mode).0;
    let mut j = nalgebra::SMatrix::<f64, 16, 16>::zeros();
    for c in 0..16 {
        let h = 1e-7 * STATE_SCALE[c];
        let mut z = *z0;
        z[c] += h;
        j.set_column(c, &((model.rhs(0.0, &z, &mode).0 - f0) / h));
    }
    let eig = j.complex_eigenvalues();
    let decay = eig.iter().map(|l| (-l.re).max(0.0)).fold(0.0, f64::max);
    let oscillation = eig.iter().map(|l| l.im.abs()).fold(0.0, f64::max).max(1.0);
    (decay, oscillation)
}

/// Stiffness ratio above which `auto` picks Radau.
pub const STIFF_RATIO: f64 = 6.0;

/// What to sample and how tightly to integrate.
#[derive(Debug, Clone, Copy)]
pub struct Sampling {
    pub fs: f64,
    /// First sample index: samples are t_k = k / fs for k in [first, first + count).
    pub first: u64,
    pub count: usize,
    pub rtol: f64,
    pub atol: SVector<f64, 16>,
    pub max_steps: u64,
    /// The signals the record keeps.
    pub outputs: Outputs,
}

impl Sampling {
    /// One past the last sample index. Below 2^53 every index converts to f64 exactly, so
    /// t_k = k / fs is the correctly rounded time and the step loop's comparisons hold.
    pub fn end(&self) -> Result<u64> {
        let limit = 1u64 << 53;
        u64::try_from(self.count)
            .ok()
            .and_then(|n| self.first.checked_add(n))
            .filter(|&e| e <= limit)
            .ok_or_else(|| {
                let span = (self.first as f64 + self.count as f64) / self.fs;
                let expected = format!("below 2^53 samples ({:.3e} s at fs = {} Hz)", limit as f64 / self.fs, self.fs);
                GearError::parameter("transient + duration", span, expected)
            })
    }
}

/// A failed simulation: what went wrong and the time reached.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationError {
    pub error: OdeError,
}

impl SimulationError {
    pub fn time(&self) -> f64 {
        self.error.time()
    }
}

/// Why one simulation failed: its input was refused (or its record could not be
/// allocated), the integrator stopped, or a strip of the per-pair path chattered.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseError {
    Model(GearError),
    Solver(SimulationError),
    Chatter(Chatter),
}

impl From<GearError> for CaseError {
    fn from(e: GearError) -> Self {
        CaseError::Model(e)
    }
}

fn region_of(model: &GearModel, z: &State) -> i8 {
    let b = model.p.backlash;
    if b == 0.0 {
        return 1;
    }
    let g = model.gap_coordinate(z);
    if g > b {
        1
    } else if g < -b {
        -1
    } else {
        0
    }
}

/// The contact state after boundary `which` (0 drive side, 1 back side) is crossed.
fn switch(state: i8, which: usize) -> i8 {
    match (state, which) {
        (1, 0) => 0,
        (0, 0) => 1,
        (0, 1) => -1,
        (-1, 1) => 0,
        (r, _) => r,
    }
}

/// At a restart the state sits on a switching surface; a value on the wrong side by
/// round-off would fire the same event again. Reports 0 there (no sign yet) instead.
fn settle(state: i8, g: &mut [f64]) {
    let (want_lower, want_upper) = match state {
        1 => (1.0, 1.0),
        0 => (-1.0, 1.0),
        _ => (-1.0, -1.0),
    };
    if g[0] * want_lower < 0.0 {
        g[0] = 0.0;
    }
    if g[1] * want_upper < 0.0 {
        g[1] = 0.0;
    }
}

/// Per-pair path: the strips of `mode` that were in the previous segment keep their contact
/// state; a strip entering contact (a pair entering, or a pit starting) takes the state its
/// boundaries give at (t, z), so a relieved or separated pair can enter open
/// (docs/real_gears.md §2). A strip is the same when its pair (mesh count) and its kind
/// (intact or pit) are.
fn carry_states(model: &GearModel, mode: &mut Mode, previous: Option<&Mode>, t: f64, z: &State) {
    let mut fresh = *mode;
    model.classify_pairs(t, z, &mut fresh);
    for e in 0..mode.elements {
        let count = mode.n - mode.parent[e] as i64;
        let pit = mode.depth[e] > 0.0;
        let kept = previous.and_then(|p| {
            (0..p.elements).find(|&i| p.n - p.parent[i] as i64 == count && (p.depth[i] > 0.0) == pit).map(|i| p.state[i])
        });
        mode.state[e] = kept.unwrap_or(fresh.state[e]);
    }
}

/// Integrates from `z0` at t = 0 with `method` and samples the record. The record is
/// allocated first, whole: a size the allocator refuses is an error, not an abort.
pub fn simulate(
    model: &GearModel,
    z0: State,
    sampling: &Sampling,
    method: Method,
    cancel: &dyn Fn() -> bool,
) -> std::result::Result<Record, CaseError> {
    simulate_capped(model, z0, sampling, method, cancel, None)
}

/// `simulate` with a fixed chatter cap (switches per strip and mesh period, no allowance for
/// the excitation), for tests to stop an ordinary run; None: the model's cap.
pub(crate) fn simulate_capped(
    model: &GearModel,
    z0: State,
    sampling: &Sampling,
    method: Method,
    cancel: &dyn Fn() -> bool,
    cap: Option<u32>,
) -> std::result::Result<Record, CaseError> {
    sampling.end()?;
    let rec = Record::with_capacity(sampling.count, sampling.outputs)?;
    let options = Options { rtol: sampling.rtol, atol: sampling.atol, max_step: f64::INFINITY, max_steps: sampling.max_steps };
    match method {
        Method::Dop853 => {
            #[cfg(target_arch = "x86_64")]
            if crate::simd::use_avx2() {
                // SAFETY: use_avx2 is true only on a CPU with AVX2.
                return unsafe { run_dop853_avx2(model, z0, sampling, options, rec, cancel, cap) };
            }
            run(model, z0, sampling, Dop853::new(options), rec, cancel, cap)
        }
        Method::Radau => run(model, z0, sampling, Radau::new(options), rec, cancel, cap),
    }
}

/// The same DOP853 run compiled for AVX2 (wider vector registers for the 16-state stage
/// sums). Only element-wise additions and multiplications get wider; no fused multiply-add
/// and no re-association, so the results are bit for bit those of the baseline build, as
/// a reproducible data set needs.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_dop853_avx2(
    model: &GearModel,
    z0: State,
    sampling: &Sampling,
    options: Options<16>,
    rec: Record,
    cancel: &dyn Fn() -> bool,
    cap: Option<u32>,
) -> std::result::Result<Record, CaseError> {
    run(model, z0, sampling, Dop853::new(options), rec, cancel, cap)
}

#[inline(always)]
fn run<S: SegmentSolver<16>>(
    model: &GearModel,
    z0: State,
    sampling: &Sampling,
    mut solver: S,
    mut rec: Record,
    cancel: &dyn Fn() -> bool,
    cap: Option<u32>,
) -> std::result::Result<Record, CaseError> {
    let fs = sampling.fs;
    let k_first = sampling.first;
    // checked by simulate (Sampling::end)
    let k_end = k_first + sampling.count as u64;
    // One sample period past the last sample, so every sample lies strictly inside.
    let t_stop = k_end as f64 / fs;
    let mesh_time = model.base_pitch / (model.rb_p * model.p.pinion_speed);
    let fractions = breakpoint_fractions(model);
    // varying speed: breakpoint k + fraction is at Theta^-1((k + fraction) mesh angle), each
    // from its own k (no accumulated round-off); Omega' jumps at the profile's kinks
    let mesh_angle = model.base_pitch / model.rb_p;
    let kinks = model.speed.as_ref().map_or(Vec::new(), |s| s.kinks());
    let mut next_kink = 0usize;
    let next_k = std::cell::Cell::new(k_first);
    // time of the next sample, k / fs, kept alongside so the per-step test needs no division
    let next_t = std::cell::Cell::new(k_first as f64 / fs);
    let b = model.p.backlash;
    let per_pair = model.contact.is_some();
    // without backlash the aggregate path locates no events: u < 0 at a sample is its back contact
    let watch_back = !per_pair && b == 0.0;
    let mut z = z0;
    let mut region = region_of(model, &z);
    let (mut period, mut idx) = (0i64, 1usize);
    let mut t = 0.0;
    // per-pair path: the previous segment's mode, whose pair states carry over to the pairs
    // still in contact
    let mut previous: Option<Mode> = None;
    let mut strips = Tracker::new(model, &z0, k_first as f64 / fs, cap);
    // The mesh repeats itself: the first step that worked after each kind of breakpoint
    // last period is a better first guess than the step carried over the jump.
    let mut first_steps = vec![0.0; fractions.len()];
    while t < t_stop {
        // next breakpoint after t
        let mut tb;
        loop {
            if idx >= fractions.len() {
                idx = 0;
                period += 1;
            }
            tb = match &model.speed {
                None => (period as f64 + fractions[idx]) * mesh_time,
                Some(s) => s.time_at((period as f64 + fractions[idx]) * mesh_angle),
            };
            if tb > t * (1.0 + 1e-15) + 1e-300 {
                break;
            }
            idx += 1;
        }
        while next_kink < kinks.len() && kinks[next_kink] <= t * (1.0 + 1e-15) + 1e-300 {
            next_kink += 1;
        }
        if next_kink < kinks.len() && kinks[next_kink] < tb {
            tb = kinks[next_kink];
        }
        // A breakpoint within round-off of a sample time is moved onto it, so that the sample
        // reliably takes the right-hand limit (the new segment's mode).
        let k_near = (tb * fs).round();
        if (tb - k_near / fs).abs() <= 1e-12 * tb.abs().max(1.0 / fs) {
            tb = k_near / fs;
        }
        let tb = tb.min(t_stop);
        let mut mode = model.mode_at(0.5 * (t + tb), region);
        if per_pair {
            carry_states(model, &mut mode, previous.as_ref(), t, &z);
            strips.enter(model, &mode, t)?;
            let states = &mode.state[..mode.elements];
            rec.contact_lost |= states.iter().all(|&s| s == 0);
            rec.back_contact |= states.iter().any(|&s| s == -1);
        } else if model.faults.is_some() {
            // no pair carries: a broken tooth alone in the mesh
            rec.contact_lost |= mode.scale[..mode.pairs].iter().all(|&x| x == 0.0);
        }
        rec.segments += 1;
        let kind = (idx + fractions.len() - 1) % fractions.len();
        if first_steps[kind] > 0.0 {
            solver.set_step_size(first_steps[kind]);
        }
        let n_events = if per_pair {
            2 * mode.elements
        } else if b > 0.0 {
            2
        } else {
            0
        };
        let mut first_of_segment = true;
        loop {
            let current = if per_pair { mode } else { Mode { region, ..mode } };
            let record = &mut rec;
            let end = solver
                .integrate_segment(
                    model.segment_rhs(current),
                    t,
                    z,
                    tb,
                    n_events,
                    |tt, y, g| {
                        if per_pair {
                            model.pair_gaps(tt, y, &current, g);
                            if tt == t {
                                for j in 0..current.elements {
                                    settle(current.state[j], &mut g[2 * j..2 * j + 2]);
                                }
                            }
                        } else if let [lower, upper] = g {
                            let gap = model.gap_coordinate(y);
                            *lower = gap - b;
                            *upper = gap + b;
                            if tt == t {
                                settle(region, g);
                            }
                        }
                    },
                    |_, t_new| next_k.get() < k_end && next_t.get() < t_new,
                    |d| {
                        while next_k.get() < k_end {
                            let tk = next_k.get() as f64 / fs;
                            if tk >= d.end() {
                                break;
                            }
                            let zk = d.eval(tk);
                            record.push(tk, &zk, || model.rhs(tk, &zk, &current));
                            record.back_contact |= watch_back && model.gap_coordinate(&zk) < 0.0;
                            next_k.set(next_k.get() + 1);
                            next_t.set(next_k.get() as f64 / fs);
                        }
                    },
                    cancel,
                )
                .map_err(|error| CaseError::Solver(SimulationError { error }))?;
            t = end.t;
            z = end.y;
            if first_of_segment && end.first_step > 0.0 {
                first_steps[kind] = end.first_step;
                first_of_segment = false;
            }
            match end.event {
                None => break,
                Some(i) => {
                    if per_pair {
                        let j = i / 2;
                        let before = mode.state;
                        model.classify_pairs(t, &z, &mut mode);
                        if mode.state[j] == before[j] {
                            // a crossing was located: the pair switches even if its rate
                            // there is too small to tell
                            mode.state[j] = switch(before[j], i % 2);
                        }
                        // one event per boundary crossed: pairs switching together count
                        // each, drive to back (through a gap of no width) counts two
                        let crossed: u64 = (0..mode.elements).map(|k| (mode.state[k] - before[k]).unsigned_abs() as u64).sum();
                        rec.events += crossed.max(1);
                        let states = &mode.state[..mode.elements];
                        rec.contact_lost |= states.iter().all(|&s| s == 0);
                        rec.back_contact |= states.iter().any(|&s| s == -1);
                        strips.event(model, &before, &mode, t)?;
                    } else {
                        rec.events += 1;
                        region = switch(region, i);
                        rec.contact_lost |= region != 1;
                        rec.back_contact |= region == -1;
                    }
                    if t >= tb {
                        break;
                    }
                }
            }
        }
        if per_pair {
            previous = Some(mode);
        }
    }
    rec.intervals = strips.finish(model, t_stop)?;
    rec.stats = solver.stats();
    Ok(rec)
}
