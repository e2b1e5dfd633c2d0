//! Parameters of the 8-DOF model, SI units. Defaults and their sources live in the Python
//! `System` dataclass; here they are plain numbers.

/// Mesh damping law (docs/dynamics.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshDamping {
    /// C = (c_m / K_mean) K(t), c_m = 2 zeta sqrt(K_mean m_e).
    Proportional,
    /// C = c_m.
    Constant,
    /// C = 2 zeta sqrt(K(t) m_e).
    Sqrt,
}

/// How the normal load is shared between the pairs in contact for friction (section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionSplit {
    /// N_i = |N| k_i / K (same deflection on every pair).
    Stiffness,
    /// N_i = |N| / (pairs in contact).
    Equal,
    /// The whole load on the newest pair (the crude form of some public codes).
    Single,
}

/// Load torque model (section 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Load {
    /// T_l = (T_m - Delta T_f) R_g / R_p: constant, with the mean friction loss removed.
    Balanced,
    /// T_l = T_l0 (1 + phi_l' / Omega_g).
    Viscous,
}

/// Where the backlash dead zone acts (section 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeadZone {
    /// On the full mesh deflection u (default).
    Full,
    /// The paper's printed form: on the torsional part only.
    Torsional,
}

/// All parameters of one simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicsParams {
    pub pinion_mass: f64,
    pub wheel_mass: f64,
    pub pinion_inertia: f64,
    pub wheel_inertia: f64,
    pub motor_inertia: f64,
    pub load_inertia: f64,
    pub bearing_stiffness: f64,
    pub bearing_damping: f64,
    pub motor_coupling_stiffness: f64,
    pub load_coupling_stiffness: f64,
    pub motor_coupling_damping: f64,
    pub load_coupling_damping: f64,
    pub motor_torque: f64,
    /// Nominal pinion speed (rad/s).
    pub pinion_speed: f64,
    pub mesh_damping: MeshDamping,
    pub mesh_damping_ratio: f64,
    pub friction_coefficient: f64,
    pub friction_split: FrictionSplit,
    /// Half gap b (m).
    pub backlash: f64,
    pub contact_gated_damping: bool,
    pub deadzone: DeadZone,
    /// Use pitch radii instead of base radii in the transmission error (paper reproduction).
    pub pitch_radius_lever: bool,
    pub load: Load,
}

impl DynamicsParams {
    /// The paper's Tables 1-2 as docs/dynamics.md §11 corrects them, at 2400 rpm and 20 N m,
    /// frictionless and without backlash: the defaults of Python's `System.paper()`
    /// (the source of each value is documented there). For tests and benchmarks.
    pub fn paper() -> Self {
        DynamicsParams {
            pinion_mass: 0.3083,
            wheel_mass: 0.4439,
            pinion_inertia: 0.963e-4,
            wheel_inertia: 1.998e-4,
            motor_inertia: 0.0043,
            load_inertia: 0.0045,
            bearing_stiffness: 6.56e8,
            bearing_damping: 1.8e3,
            motor_coupling_stiffness: 4.4e4,
            load_coupling_stiffness: 4.4e4,
            motor_coupling_damping: 5.0,
            load_coupling_damping: 5.0,
            motor_torque: 20.0,
            pinion_speed: 2400.0 * std::f64::consts::PI / 30.0,
            mesh_damping: MeshDamping::Proportional,
            mesh_damping_ratio: 0.07,
            friction_coefficient: 0.0,
            friction_split: FrictionSplit::Stiffness,
            backlash: 0.0,
            contact_gated_damping: true,
            deadzone: DeadZone::Full,
            pitch_radius_lever: false,
            load: Load::Balanced,
        }
    }
}
