//! One simulation from its complete input (`run_case`), and many of them at once on rayon
//! (`simulate_many`). The single-run binding goes through `run_case` too, so a batch gives
//! bit for bit the records of one-by-one runs: each case is integrated on one thread by the
//! same sequential code, and nothing is shared between cases.

use super::contact::ContactInput;
use super::model::State;
use super::params::DynamicsParams;
pub use super::simulate::CaseError;
use super::simulate::{self as kernel, Method, Record, Sampling, Tvms};
use super::speed::SpeedProfile;
use super::torque::TorqueHarmonic;
use crate::error::GearError;
use crate::options::options;
use crate::signal::tfr;
use crate::stiffness::crack::CrackSpec;
use crate::stiffness::geometry::GearSpec;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

options! {
    /// The integrator as asked for: `Auto` picks Radau when the linearised model is stiff.
    pub enum MethodChoice as "method" {
        Auto = "auto",
        Dop853 = "dop853",
        Radau = "radau",
    }
}

/// Everything one simulation needs.
#[derive(Debug, Clone)]
pub struct Case {
    pub pinion: GearSpec,
    pub wheel: GearSpec,
    pub params: DynamicsParams,
    pub tvms: Tvms,
    pub crack: Option<CrackSpec>,
    /// Tooth modifications, deviations and an imposed transmission error (per-pair contact).
    pub contact: ContactInput,
    pub sampling: Sampling,
    /// Start state at t = 0; None for the frictionless static equilibrium.
    pub initial_state: Option<State>,
    pub method: MethodChoice,
    /// Bytes the record, and what the caller derives from it, may take (`memory_needed`).
    pub memory_limit: f64,
    /// Set when the caller filters the record and keeps every `factor`-th sample (the
    /// measured chain: integrated at `factor` times the output rate).
    pub decimation: Option<Decimation>,
    /// A varying nominal pinion speed; None (or a constant profile, which replaces
    /// `params.pinion_speed`) runs at constant speed, bit for bit as without it.
    pub speed: Option<SpeedProfile>,
    /// The motor torque's fluctuation (docs/dynamics.md §17); empty for a constant torque.
    pub torque_fluctuation: Vec<TorqueHarmonic>,
}

/// The caller's low-pass filtering and decimation of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimation {
    pub factor: usize,
    /// Samples of the decimated record.
    pub samples: usize,
}

/// A finished simulation: the record and the model summary.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub record: Record,
    pub initial_state: State,
    pub mean_stiffness: f64,
    pub load_torque: f64,
    pub mesh_damping_coefficient: f64,
    pub method: Method,
    pub stiffness_ratio: f64,
}

/// Bytes a case needs at its peak: its record, and when the caller decimates it (the
/// measured chain filters each signal with numpy's convolution), two working copies of the
/// widest signal at the integration rate and the decimated record.
pub fn memory_needed(case: &Case) -> f64 {
    let o = &case.sampling.outputs;
    let n = case.sampling.count as f64;
    let record = o.record_bytes(n);
    match case.decimation {
        None => record,
        Some(d) => record + 2.0 * 8.0 * n * o.widest() as f64 + o.record_bytes(d.samples as f64),
    }
}

/// Refuses a case whose `memory_needed` is above its memory limit, naming the size and how
/// to bring it down.
pub fn check_memory(case: &Case) -> Result<(), GearError> {
    let o = &case.sampling.outputs;
    let what = match case.decimation {
        None => format!("this simulation ({} samples of {} signals)", case.sampling.count, o.columns()),
        Some(d) => format!(
            "this simulation ({} samples of {} signals at {} x fs, decimated to {})",
            case.sampling.count,
            o.columns(),
            d.factor,
            d.samples
        ),
    };
    let advice = "shorten the duration, keep only the signals needed with outputs=(\"y_p_acc\", ...), or raise the limit with gearsim.timefrequency.set_memory_limit";
    tfr::check_memory(&what, memory_needed(case), case.memory_limit, advice)
}

/// Builds the model and integrates one case; `cancel` is polled once per step.
pub fn run_case(case: &Case, cancel: &dyn Fn() -> bool) -> Result<Outcome, CaseError> {
    check_memory(case)?;
    // the model's constant speed is the profile's initial one (its period averages, the
    // plausibility checks); a constant profile is that speed and nothing else
    let mut params = case.params;
    let speed = match &case.speed {
        None => None,
        Some(SpeedProfile::Constant(w)) => {
            params.pinion_speed = *w;
            None
        }
        Some(s) => {
            params.pinion_speed = s.initial();
            Some(s.clone())
        }
    };
    let mut model = kernel::build_model(case.pinion, case.wheel, params, case.tvms, case.crack)?;
    model.set_speed(speed);
    model.set_torque_fluctuation(&case.torque_fluctuation)?;
    let geometry = crate::stiffness::geometry::PairGeometry::new(case.pinion, case.wheel)?;
    model.attach_contact(&geometry, case.contact.clone())?;
    if let (Some(f), Some((gear, tooth, _))) = (&model.faults, &model.crack) {
        f.check_crack(*gear, *tooth as usize)?;
    }
    let z0 = case.initial_state.unwrap_or_else(|| kernel::start_state(&model));
    let ratio = kernel::stiffness_ratio(&model, &z0);
    let method = match case.method {
        MethodChoice::Dop853 => Method::Dop853,
        MethodChoice::Radau => Method::Radau,
        MethodChoice::Auto if ratio > kernel::STIFF_RATIO => Method::Radau,
        MethodChoice::Auto => Method::Dop853,
    };
    let record = kernel::simulate(&model, z0, &case.sampling, method, cancel)?;
    Ok(Outcome {
        record,
        initial_state: z0,
        mean_stiffness: model.mean_stiffness,
        load_torque: model.load_torque,
        mesh_damping_coefficient: model.c_mesh,
        method,
        stiffness_ratio: ratio,
    })
}

/// Runs every case on the current rayon pool, one case per task, results in input order.
/// Once `cancel` is set, running cases stop at their next step and the cases not started
/// yet are not started; both report `GearError::Cancelled`.
pub fn simulate_many(cases: &[Case], cancel: &AtomicBool) -> Vec<Result<Outcome, CaseError>> {
    let stop = || cancel.load(Ordering::Relaxed);
    cases
        .par_iter()
        // one case per task: cases differ a lot in cost (cracks, backlash events, Radau)
        .with_max_len(1)
        .map(|case| if stop() { Err(CaseError::Model(GearError::Cancelled)) } else { run_case(case, &stop) })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::record::Outputs;
    use nalgebra::SVector;

    fn gear(teeth: u32) -> GearSpec {
        GearSpec::standard(teeth, 2e-3, 0.02, 0.01)
    }

    fn case(torque: f64, friction: f64) -> Case {
        let params = DynamicsParams { motor_torque: torque, friction_coefficient: friction, ..DynamicsParams::paper() };
        let rtol = 1e-8;
        Case {
            pinion: gear(25),
            wheel: gear(30),
            params,
            tvms: Tvms::Rectangular(2.3e8),
            crack: None,
            contact: ContactInput::IDEAL,
            sampling: Sampling {
                fs: 20000.0,
                first: 0,
                count: 100,
                rtol,
                atol: SVector::from_iterator(kernel::STATE_SCALE.iter().map(|s| s * rtol)),
                max_steps: 1_000_000,
                outputs: Outputs::ALL,
            },
            initial_state: None,
            method: MethodChoice::Auto,
            memory_limit: 1e9,
            decimation: None,
            speed: None,
            torque_fluctuation: Vec::new(),
        }
    }

    #[test]
    fn batch_equals_one_by_one() {
        let cases: Vec<Case> = (0..6).map(|i| case(10.0 + 2.0 * i as f64, 0.01 * i as f64)).collect();
        let never = || false;
        let serial: Vec<Record> = cases.iter().map(|c| run_case(c, &never).map(|o| o.record).ok().unwrap_or_default()).collect();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let batch = pool.install(|| simulate_many(&cases, &AtomicBool::new(false)));
        assert_eq!(batch.len(), cases.len());
        for (one, many) in serial.iter().zip(&batch) {
            let many = &many.as_ref().unwrap().record;
            assert_eq!(one.t.len(), 100);
            assert_eq!(one.states, many.states);
            assert_eq!(one.mesh_force, many.mesh_force);
            assert_eq!(one.stats, many.stats);
        }
    }

    #[test]
    fn a_failing_case_fails_alone() {
        let mut cases = vec![case(20.0, 0.0), case(20.0, 0.0)];
        cases[1].sampling.max_steps = 3;
        let out = simulate_many(&cases, &AtomicBool::new(false));
        assert!(out[0].is_ok());
        assert!(matches!(out[1], Err(CaseError::Solver(_))));
    }

    #[test]
    fn kept_signals_are_those_of_a_full_run() {
        let full = run_case(&case(20.0, 0.05), &|| false).unwrap().record;
        let mut c = case(20.0, 0.05);
        c.sampling.outputs = Outputs::select(&[5, 13], &[5], &[1]).unwrap();
        let part = run_case(&c, &|| false).unwrap().record;
        assert_eq!(part.t, full.t);
        let column = |v: &[f64], width: usize, i: usize| v.iter().skip(i).step_by(width).copied().collect::<Vec<_>>();
        assert_eq!(column(&part.states, 2, 0), column(&full.states, 16, 5));
        assert_eq!(column(&part.states, 2, 1), column(&full.states, 16, 13));
        assert_eq!(part.accelerations, column(&full.accelerations, 8, 5));
        assert_eq!(part.friction_force, full.friction_force);
        assert!(part.mesh_force.is_empty() && part.mesh_stiffness.is_empty() && part.mesh_deflection.is_empty());
        assert_eq!(part.stats, full.stats);
    }

    #[test]
    fn memory_is_checked_before_running() {
        let mut c = case(20.0, 0.0);
        assert_eq!(memory_needed(&c), 100.0 * 8.0 * 29.0);
        c.memory_limit = 1e4;
        let ran = std::cell::Cell::new(false);
        let out = run_case(&c, &|| {
            ran.set(true);
            false
        });
        let Err(CaseError::Model(GearError::Memory(msg))) = out else { panic!("expected a memory error, got {out:?}") };
        assert!(!ran.get(), "refused before the first step");
        assert!(msg.contains("100 samples of 28 signals") && msg.contains("GiB") && msg.contains("outputs="), "{msg}");
        // one signal fits
        c.sampling.outputs = Outputs::select(&[], &[5], &[]).unwrap();
        assert_eq!(memory_needed(&c), 100.0 * 8.0 * 2.0);
        assert!(run_case(&c, &|| false).is_ok());
        // the measured chain's filtering counts too
        c.decimation = Some(Decimation { factor: 5, samples: 20 });
        assert_eq!(memory_needed(&c), 1600.0 + 2.0 * 8.0 * 100.0 + 20.0 * 16.0);
    }

    #[test]
    fn an_endless_sample_range_is_refused_not_overflowed() {
        let mut c = case(20.0, 0.0);
        c.sampling.first = u64::MAX - 10;
        assert!(matches!(run_case(&c, &|| false), Err(CaseError::Model(GearError::Parameter { .. }))));
        c.sampling.first = 1 << 53;
        assert!(matches!(run_case(&c, &|| false), Err(CaseError::Model(GearError::Parameter { .. }))));
    }

    #[test]
    fn a_constant_profile_is_the_constant_speed_run_bit_for_bit() {
        let base = run_case(&case(20.0, 0.05), &|| false).unwrap().record;
        let mut c = case(20.0, 0.05);
        c.speed = Some(SpeedProfile::Constant(c.params.pinion_speed));
        let same = run_case(&c, &|| false).unwrap().record;
        assert_eq!(base.states, same.states);
        assert_eq!(base.accelerations, same.accelerations);
        assert_eq!(base.mesh_force, same.mesh_force);
        assert_eq!(base.stats, same.stats);
    }

    #[test]
    fn a_ramp_stays_on_the_nominal_rotation() {
        // 1200 -> 2400 rev/min in 4 ms: Omega' = 31 400 rad/s^2, a feed-forward of 240 N m
        let mut c = case(20.0, 0.0);
        c.sampling.count = 200;
        c.speed = Some(SpeedProfile::from_rpm("ramp", &[1200.0, 2400.0], &[0.004], 0.0).unwrap());
        let out = run_case(&c, &|| false).unwrap();
        let model = kernel::build_model(c.pinion, c.wheel, c.params, c.tvms, None).unwrap();
        // I_tot,p = I_m + I_p + rho^2 (I_g + I_l) of the paper's inertias (spec: 7.660e-3 kg m^2)
        assert!((model.feed_forward_inertia - 7.660e-3).abs() < 0.0005e-3, "{}", model.feed_forward_inertia);
        // the inertia the torque_fluctuation warning uses (check_system) is this one
        assert_eq!(model.feed_forward_inertia, c.params.drive_line_inertia(model.speed_ratio));
        // without the feed-forward phi_p would reach -Omega' t^2 / 2 = -0.25 rad by 4 ms; with
        // it the pinion only twists elastically, by the 240 N m over the couplings (< 1e-2 rad)
        let phi_p = out.record.states.iter().skip(1).step_by(16).fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(phi_p < 1e-2, "{phi_p}");
        // mesh periods at 20 -> 40 rev/s over 4 ms plus 40 rev/s for 6 ms: 3 segments per period
        // and the ramp's end: Theta(10 ms) / (2 pi / 25) = 7.5, so at least 22 segments
        assert!(out.record.segments >= 22, "{}", out.record.segments);
    }

    #[test]
    fn a_torque_fluctuation_starts_on_its_rigid_motion_and_a_given_start_is_kept() {
        let mut c = case(20.0, 0.0);
        let base = run_case(&c, &|| false).unwrap();
        c.torque_fluctuation = vec![TorqueHarmonic { amplitude: 2.0, frequency: 40.0, phase: 0.7 }];
        let out = run_case(&c, &|| false).unwrap();
        let model = kernel::build_model(c.pinion, c.wheel, c.params, c.tvms, None).unwrap();
        let (angle, rate) = super::super::torque::rigid_start(&c.torque_fluctuation, model.feed_forward_inertia);
        let rho = model.speed_ratio;
        let d = out.initial_state - base.initial_state;
        for (i, share) in [1.0, 1.0, rho, rho].into_iter().enumerate() {
            assert!((d[i] - share * angle).abs() < 1e-15 && (d[8 + i] - share * rate).abs() < 1e-12, "{d}");
        }
        assert!((4..8).chain(12..16).all(|i| d[i] == 0.0), "{d}");
        c.initial_state = Some(base.initial_state);
        assert_eq!(run_case(&c, &|| false).unwrap().initial_state, base.initial_state);
        // a zero amplitude acts as no fluctuation, bit for bit
        c.initial_state = None;
        c.torque_fluctuation[0].amplitude = 0.0;
        assert_eq!(run_case(&c, &|| false).unwrap().record.states, base.record.states);
        c.torque_fluctuation[0].frequency = -1.0;
        let e = run_case(&c, &|| false).unwrap_err();
        assert!(matches!(e, CaseError::Model(GearError::Parameter { name: "torque_fluctuation frequency", .. })), "{e:?}");
    }

    #[test]
    fn cancelled_batch_starts_nothing() {
        let cases = vec![case(20.0, 0.0); 4];
        let out = simulate_many(&cases, &AtomicBool::new(true));
        assert!(out.iter().all(|r| matches!(r, Err(CaseError::Model(GearError::Cancelled)))));
    }

    #[test]
    fn a_crack_needs_the_potential_energy_model() {
        let crack = CrackSpec { gear: crate::stiffness::crack::CrackedGear::Pinion, tooth: 0, angle: 0.7, size: crate::stiffness::crack::CrackSize::Depth(1e-3) };
        let root = crate::stiffness::tooth::RootModel::Block;
        for kind in [super::super::simulate::TvmsModel::Rectangular, super::super::simulate::TvmsModel::Constant] {
            let tvms = Tvms::new(kind, root, 2.3e8).unwrap();
            let e = tvms.check_crack(Some(&crack)).unwrap_err();
            assert_eq!(e.to_string(), format!("tvms = '{kind}' has no crack model: a crack needs tvms = 'potential_energy'"));
            assert_eq!(tvms.check_crack(None), Ok(()));
            // the kernel's own path refuses it with the same error
            let mut c = case(20.0, 0.0);
            c.tvms = tvms;
            c.crack = Some(crack);
            assert_eq!(run_case(&c, &|| false).unwrap_err(), CaseError::Model(e));
        }
        let pe = Tvms::new(super::super::simulate::TvmsModel::PotentialEnergy, root, 2.3e8).unwrap();
        assert_eq!(pe.check_crack(Some(&crack)), Ok(()));
        let e = Tvms::new(super::super::simulate::TvmsModel::Rectangular, root, -1.0).unwrap_err();
        assert_eq!(e.to_string(), "rectangular_pair_stiffness = -1.0 is out of range: a finite number > 0 (N/m)");
    }
}
