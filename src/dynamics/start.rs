//! The start of a simulation: the period averages of the healthy mesh (mean stiffness,
//! friction loss) and the static equilibrium the run starts from (docs/dynamics.md §6, §10).

use super::model::{GearModel, State};
use super::params::FrictionSplit;
use super::simulate::breakpoint_fractions;
use crate::stiffness::quadrature::GaussLegendre;

/// Healthy mean mesh stiffness over a mesh period (at constant speed: both are averages over
/// the positions of a mesh period, which a varying speed does not change), and the quasi-static friction torque loss
/// referred to the pinion, Delta T_f = mu (1 + rho) <sum |N_i| |s_i - s_P|> with N = T_m / R_p
/// (docs/dynamics.md §6), both integrated exactly on the smooth pieces of the period.
pub(crate) fn period_averages(model: &GearModel) -> (f64, f64) {
    let mesh_time = model.base_pitch / (model.rb_p * model.p.pinion_speed);
    let mut cuts = breakpoint_fractions(model);
    cuts.push(1.0);
    let healthy_only = GearModel { crack: None, ..clone_shallow(model) };
    let rule = GaussLegendre::new(16);
    let (mut k_sum, mut loss_sum) = (0.0, 0.0);
    let z = State::zeros();
    let load = model.p.motor_torque / model.r_p;
    let rho = model.r_p / model.r_g;
    for w in cuts.windows(2) {
        let mid = 0.5 * (w[0] + w[1]) * mesh_time;
        let mode = healthy_only.mode_at(mid, 1);
        rule.for_each_node(w[0] * mesh_time, w[1] * mesh_time, 2, |t, wt| {
            let m = healthy_only.mesh(t, &z, &mode);
            k_sum += wt * m.stiffness;
            let travel = healthy_only.travel(t);
            let mut arm = 0.0;
            for j in 0..mode.pairs {
                let s = model.contact_start + travel - (mode.n - j as i64) as f64 * model.base_pitch;
                let k = healthy_only.healthy.eval(s);
                let share = match model.p.friction_split {
                    FrictionSplit::Stiffness => k / m.stiffness,
                    FrictionSplit::Equal => 1.0 / mode.pairs as f64,
                    FrictionSplit::Single => f64::from(j == 0),
                };
                arm += share * (s - model.pitch_point).abs();
            }
            loss_sum += wt * arm;
        });
    }
    let mean = k_sum / mesh_time;
    let loss = model.p.friction_coefficient * (1.0 + rho) * load * loss_sum / mesh_time;
    (mean, loss)
}

fn clone_shallow(m: &GearModel) -> GearModel {
    let (crack, contact, faults, speed, torque_fluctuation) = (None, None, None, None, Vec::new());
    GearModel { healthy: m.healthy.clone(), crack, constant_mesh: false, contact, faults, speed, torque_fluctuation, ..*m }
}

/// Static equilibrium at the mean stiffness without friction forces (docs/dynamics.md §10); the
/// load coupling carries the load torque, so the load inertia starts balanced.
pub fn static_state(model: &GearModel) -> State {
    let p = &model.p;
    let n0 = p.motor_torque / model.r_p;
    let y_p = n0 / p.bearing_stiffness;
    let y_g = -n0 / p.bearing_stiffness;
    let mut dte = p.backlash + n0 / model.mean_stiffness + y_p - y_g;
    if model.contact.is_some() || model.faults.is_some() {
        // with separations or faults the quasi-static deflection at t = 0 differs from
        // N0 / K(0) by what they add (0 for ideal teeth)
        dte += static_offset(model, n0);
    }
    let phi_g = -dte / model.r_g;
    let mut z = State::zeros();
    z[0] = p.motor_torque / p.motor_coupling_stiffness;
    z[2] = phi_g;
    z[3] = phi_g - model.load_torque / p.load_coupling_stiffness;
    z[5] = y_p;
    z[7] = y_g;
    z
}

/// The default start: `static_state`, plus the rigid-body start of a torque fluctuation
/// (docs/dynamics.md §17).
pub fn start_state(model: &GearModel) -> State {
    let mut z = static_state(model);
    super::torque::add_rigid_start(&mut z, &model.torque_fluctuation, model.feed_forward_inertia, model.speed_ratio);
    z
}

/// delta(0) - N0 / K(0): the quasi-static deflection of the strips in contact at t = 0
/// with their separations and faults, less that of ideal teeth (K(0) the healthy pairs').
fn static_offset(model: &GearModel, n0: f64) -> f64 {
    use super::model::{MAX_ELEMENTS, MAX_PAIRS};
    let mode = model.mode_at(0.0, 1);
    let mut z = State::zeros();
    let mut kp = [0.0; MAX_PAIRS];
    for j in 0..mode.pairs {
        let s = model.contact_start + model.travel(0.0) - (mode.n - j as i64) as f64 * model.base_pitch;
        let curve = match (&model.crack, mode.cracked[j]) {
            (Some((_, _, curve)), true) => curve,
            _ => &model.healthy,
        };
        kp[j] = curve.eval(s);
    }
    let mut k = [0.0; MAX_ELEMENTS];
    let mut e = [0.0; MAX_ELEMENTS];
    // K(0) of ideal teeth: every pair, also one a fault keeps from carrying
    let total: f64 = kp[..mode.pairs].iter().sum();
    let count = if model.contact.is_some() {
        let mut g = [0.0; 2 * MAX_ELEMENTS];
        // at z = 0 and b = 0 the drive boundary is -e: evaluate it with the backlash removed
        z[1] = model.p.backlash / model.r_p;
        model.pair_gaps(0.0, &z, &mode, &mut g);
        for i in 0..mode.elements {
            k[i] = kp[mode.parent[i] as usize] * mode.fraction[i];
            e[i] = -g[2 * i];
        }
        mode.elements
    } else {
        for j in 0..mode.pairs {
            k[j] = kp[j] * mode.scale[j];
        }
        mode.pairs
    };
    let delta = crate::stiffness::separation::static_deflection(&k[..count], &e[..count], n0);
    if delta.is_finite() && total > 0.0 { delta - n0 / total } else { 0.0 }
}
