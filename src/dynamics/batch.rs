//! One simulation from its complete input (`run_case`), and many of them at once on rayon
//! (`simulate_many`). The single-run binding goes through `run_case` too, so a batch gives
//! bit for bit the records of one-by-one runs: each case is integrated on one thread by the
//! same sequential code, and nothing is shared between cases.

use super::model::State;
use super::params::DynamicsParams;
use super::simulate::{self as kernel, Method, Record, Sampling, SimulationError, Tvms};
use crate::error::GearError;
use crate::options::options;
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
    pub sampling: Sampling,
    /// Start state at t = 0; None for the frictionless static equilibrium.
    pub initial_state: Option<State>,
    pub method: MethodChoice,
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

/// Why one case failed: the model could not be built, or the integrator stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseError {
    Model(GearError),
    Solver(SimulationError),
}

impl From<GearError> for CaseError {
    fn from(e: GearError) -> Self {
        CaseError::Model(e)
    }
}

/// Builds the model and integrates one case; `cancel` is polled once per step.
pub fn run_case(case: &Case, cancel: &dyn Fn() -> bool) -> Result<Outcome, CaseError> {
    let model = kernel::build_model(case.pinion, case.wheel, case.params, case.tvms, case.crack)?;
    let z0 = case.initial_state.unwrap_or_else(|| kernel::static_state(&model));
    let ratio = kernel::stiffness_ratio(&model, &z0);
    let method = match case.method {
        MethodChoice::Dop853 => Method::Dop853,
        MethodChoice::Radau => Method::Radau,
        MethodChoice::Auto if ratio > kernel::STIFF_RATIO => Method::Radau,
        MethodChoice::Auto => Method::Dop853,
    };
    let record = kernel::simulate(&model, z0, &case.sampling, method, cancel).map_err(CaseError::Solver)?;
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
            sampling: Sampling {
                fs: 20000.0,
                first: 0,
                count: 100,
                rtol,
                atol: SVector::from_iterator(kernel::STATE_SCALE.iter().map(|s| s * rtol)),
                max_steps: 1_000_000,
            },
            initial_state: None,
            method: MethodChoice::Auto,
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
