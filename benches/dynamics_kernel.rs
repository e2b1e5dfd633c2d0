//! Times the pure-Rust dynamics kernel (no Python): 1 simulated second of the paper system.
//! `cargo bench --bench dynamics_kernel`. The Python-level comparison with the peers is
//! benchmarks/bench_dynamics.py.
use _core::dynamics::params::DynamicsParams;
use _core::dynamics::simulate::{self, Method, Outputs, STATE_SCALE, Sampling, Tvms};
use _core::stiffness::geometry::GearSpec;
use _core::stiffness::tooth::RootModel;
use nalgebra::SVector;
use std::time::Instant;

fn main() {
    let p = DynamicsParams::paper();
    let g = |z| GearSpec::standard(z, 2e-3, 0.02, 0.01);
    let model = simulate::build_model(g(25), g(30), p, Tvms::PotentialEnergy(RootModel::Block), None).unwrap();
    let z0 = simulate::static_state(&model);
    for rtol in [1e-7, 1e-8, 1e-10] {
        let atol = SVector::<f64, 16>::from_iterator(STATE_SCALE.iter().map(|s| s * rtol));
        let sampling = Sampling { fs: 20_000.0, first: 0, count: 20_000, rtol, atol, max_steps: 100_000_000, outputs: Outputs::ALL };
        let mut best = f64::INFINITY;
        let mut evals = 0;
        for _ in 0..5 {
            let t0 = Instant::now();
            let r = simulate::simulate(&model, z0, &sampling, Method::Dop853, &|| false).unwrap();
            best = best.min(t0.elapsed().as_secs_f64());
            evals = r.stats.rhs_evaluations;
        }
        println!("rtol {rtol:e}: {:.1} ms per simulated second, {evals} RHS calls, {:.1} ns per call", best * 1e3, best * 1e9 / evals as f64);
    }
}
