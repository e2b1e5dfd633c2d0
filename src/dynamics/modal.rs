//! The model linearised about its nominal rotation (docs/dynamics.md §18): the mass, damping
//! and stiffness matrices of the 8 degrees of freedom with the teeth in contact, the mesh at
//! one stiffness, friction off. The eigen-analysis of these matrices gives the natural
//! frequencies, mode shapes and damped eigenvalues.

use super::model::GearModel;
use super::params::Load;
use crate::error::{GearError, Result};
use nalgebra::{SMatrix, SVector};

pub type Matrix8 = SMatrix<f64, 8, 8>;

/// M q'' + C q' + K q = 0 for q = (phi_m, phi_p, phi_g, phi_l, x_p, y_p, x_g, y_g); K and C
/// split by the element they come from, so that each mode's strain energy can be shared out.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    pub mass: Matrix8,
    pub damping: Matrix8,
    pub mesh_stiffness_matrix: Matrix8,
    pub coupling_stiffness: Matrix8,
    pub bearing_stiffness: Matrix8,
    /// du/dq: the mesh deflection u = g^T q.
    pub mesh_direction: SVector<f64, 8>,
    /// The mesh stiffness (N/m) and damping (N s/m) of the linearisation.
    pub mesh_stiffness: f64,
    pub mesh_damping: f64,
}

impl LinearModel {
    /// The whole stiffness matrix (N/m, N m/rad).
    pub fn stiffness(&self) -> Matrix8 {
        self.mesh_stiffness_matrix + self.coupling_stiffness + self.bearing_stiffness
    }
}

/// Adds a spring (or dashpot) of constant `k` between coordinates i and j (j = None: to ground).
fn spring(m: &mut Matrix8, k: f64, i: usize, j: Option<usize>) {
    m[(i, i)] += k;
    if let Some(j) = j {
        m[(j, j)] += k;
        m[(i, j)] -= k;
        m[(j, i)] -= k;
    }
}

/// The linearisation of `model` at mesh stiffness `mesh_stiffness` (N/m; None: the mean of the
/// healthy mesh stiffness over a mesh period). The mesh damping follows the system's law at
/// that stiffness; a viscous load adds T_l0 / Omega_g on the load's rate.
pub fn linearise(model: &GearModel, mesh_stiffness: Option<f64>) -> Result<LinearModel> {
    let k = match mesh_stiffness {
        None => model.mean_stiffness,
        Some(k) if k.is_finite() && k > 0.0 => k,
        Some(k) => return Err(GearError::parameter("mesh_stiffness", k, "\"mean\" or a finite stiffness > 0 (N/m)")),
    };
    let p = &model.p;
    let inertia = model.inverse_inertia.map(|v| 1.0 / v);
    let mass = Matrix8::from_diagonal(&SVector::<f64, 8>::from(inertia));
    let g = SVector::<f64, 8>::from([0.0, model.r_p, -model.r_g, 0.0, 0.0, -1.0, 0.0, 1.0]);
    let c_mesh = model.mesh_damping(k);
    let mut coupling = Matrix8::zeros();
    spring(&mut coupling, p.motor_coupling_stiffness, 0, Some(1));
    spring(&mut coupling, p.load_coupling_stiffness, 2, Some(3));
    let mut bearing = Matrix8::zeros();
    let mut damping = g * g.transpose() * c_mesh;
    spring(&mut damping, p.motor_coupling_damping, 0, Some(1));
    spring(&mut damping, p.load_coupling_damping, 2, Some(3));
    for i in 4..8 {
        spring(&mut bearing, p.bearing_stiffness, i, None);
        spring(&mut damping, p.bearing_damping, i, None);
    }
    if p.load == Load::Viscous {
        // the load torque T_l0 (1 + phi_l' / Omega_g) damps the load's rate
        spring(&mut damping, model.load_torque / model.omega_g, 3, None);
    }
    Ok(LinearModel {
        mass,
        damping,
        mesh_stiffness_matrix: g * g.transpose() * k,
        coupling_stiffness: coupling,
        bearing_stiffness: bearing,
        mesh_direction: g,
        mesh_stiffness: k,
        mesh_damping: c_mesh,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::params::DynamicsParams;
    use crate::dynamics::simulate::{Tvms, build_model};
    use crate::stiffness::geometry::GearSpec;
    use crate::stiffness::tooth::RootModel;

    #[test]
    fn the_matrices_are_symmetric_and_the_rigid_rotation_is_free() {
        let g = |z| GearSpec::standard(z, 2e-3, 0.02, 0.01);
        let model = build_model(g(25), g(30), DynamicsParams::paper(), Tvms::PotentialEnergy(RootModel::Block), None).unwrap();
        let lin = linearise(&model, None).unwrap();
        let k = lin.stiffness();
        assert_eq!(k, k.transpose());
        assert_eq!(lin.damping, lin.damping.transpose());
        // the drive line turning as one (rates in the gear ratio) stretches nothing
        let rho = model.r_p / model.r_g;
        let rigid = SVector::<f64, 8>::from([1.0, 1.0, rho, rho, 0.0, 0.0, 0.0, 0.0]);
        assert!((k * rigid).norm() < 1e-9 * k.norm());
        assert!((lin.mesh_stiffness - model.mean_stiffness).abs() == 0.0);
        let e = linearise(&model, Some(-1.0)).unwrap_err().to_string();
        assert_eq!(e, "mesh_stiffness = -1.0 is out of range: \"mean\" or a finite stiffness > 0 (N/m)");
    }
}
