//! Right-hand side of the 8-DOF model in perturbation coordinates (docs/dynamics.md §7-8).
//!
//! State z = [phi_m, phi_p, phi_g, phi_l, x_p, y_p, x_g, y_g, and their rates]: angles are
//! deviations from the nominal rotation (theta = Omega t + phi), each positive in its own
//! direction of rotation; y along the line of action, x off it (the friction direction).
//! The mesh deflection is u = R_p phi_p - R_g phi_g - y_p + y_g, the mesh force acts along +y
//! on the pinion and -y on the wheel.

use super::contact::PairContact;
use super::curve::StiffnessCurve;
use super::params::{DeadZone, DynamicsParams, FrictionSplit, Load, MeshDamping};
use super::speed::SpeedProfile;
use super::torque::{self, TorqueHarmonic};
use crate::ode::Rhs;
use crate::stiffness::crack::CrackedGear;
use crate::stiffness::faults::{FaultSet, Slices};
use crate::stiffness::separation::StripProfile;
use nalgebra::SVector;

pub type State = SVector<f64, 16>;

/// Most tooth pairs in contact at once (contact ratio below 4).
pub const MAX_PAIRS: usize = 4;

/// Most load-carrying strips of the per-pair path at once: a pair is one strip, or two
/// when a spall splits its face width (docs/faults.md); two events each.
pub const MAX_ELEMENTS: usize = 6;

/// The discrete mode of a smooth segment: which pairs touch, which tooth state each has,
/// the friction sign of each, and the backlash region. Locked per segment so that stages
/// landing on a segment end are never classified on the wrong side of a jump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Mesh count of the newest pair (it entered at travel = n p_b).
    pub n: i64,
    pub pairs: usize,
    pub cracked: [bool; MAX_PAIRS],
    pub sign: [f64; MAX_PAIRS],
    /// +1 drive-side contact, 0 inside the gap, -1 back-side contact.
    pub region: i8,
    /// Faults (docs/faults.md), aggregate path: the part of each pair slot's k that carries
    /// (0 outside a chipped tooth's window or for a broken tooth; 1 without faults).
    pub scale: [f64; MAX_PAIRS],
    /// Per-pair path only: the load-carrying strips. Without faults there is one per pair
    /// slot (element e is slot e); a spall splits its pair into an intact strip and a pit
    /// strip, and a pair that carries nothing (a broken tooth) has none. Each has its pair
    /// slot, its part of that pair's k and the pit depth added to its separation (m).
    pub elements: usize,
    pub parent: [u8; MAX_ELEMENTS],
    pub fraction: [f64; MAX_ELEMENTS],
    pub depth: [f64; MAX_ELEMENTS],
    /// Per-pair path only: each element's contact state (+1, 0, -1 as `region`) and the
    /// pitch part of its separation (m).
    pub state: [i8; MAX_ELEMENTS],
    pub rigid: [f64; MAX_ELEMENTS],
    /// Per-pair path only: the reliefs each element lies in (`Separation::relief_mask`).
    pub relief: [u8; MAX_ELEMENTS],
    /// Per-pair path only: each element's teeth' profile-deviation constants.
    pub profile: [StripProfile; MAX_ELEMENTS],
    /// The nominal acceleration Omega' of a piecewise-linear speed profile over the segment
    /// (rad/s^2; 0 without a profile). Locked like the rest: Omega' jumps at the profile's
    /// kinks, which are segment ends, and a stage landing on the end must see this side.
    pub accel: f64,
}

/// Mesh quantities at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MeshState {
    /// Mesh stiffness K (N/m) and damping C (N s/m).
    pub stiffness: f64,
    pub damping: f64,
    /// Mesh deflection u (m) and the deflection the dead zone acts on.
    pub deflection: f64,
    /// Normal mesh force N (N).
    pub force: f64,
    /// Total friction force on the pinion along x (N) and the friction moments (N m).
    pub friction: f64,
    pub friction_moment_pinion: f64,
    pub friction_moment_wheel: f64,
}

/// The model with everything precomputed that the right-hand side needs.
pub struct GearModel {
    pub p: DynamicsParams,
    /// Lever radii in the transmission error (base radii by default).
    pub r_p: f64,
    pub r_g: f64,
    /// Base radius of the pinion: converts nominal rotation into travel along the line.
    pub rb_p: f64,
    pub base_pitch: f64,
    pub contact_start: f64,
    pub contact_end: f64,
    pub pitch_point: f64,
    /// Length of the line of action between the base tangency points (m).
    pub line_length: f64,
    pub teeth: (u32, u32),
    pub omega_g: f64,
    pub healthy: StiffnessCurve,
    /// The cracked tooth: gear, index and its pair's curve.
    pub crack: Option<(CrackedGear, u32, StiffnessCurve)>,
    /// Mean healthy mesh stiffness K_mean (N/m), used by the damping law and the start state.
    pub mean_stiffness: f64,
    /// K(t) = K_mean, shared equally by the pairs in contact (linear reference model).
    pub constant_mesh: bool,
    /// c_m = 2 zeta sqrt(K_mean m_e) (N s/m) and the torsional equivalent mass m_e (kg).
    pub c_mesh: f64,
    /// c_m / K_mean (s), the proportional damping law's factor.
    pub damping_per_stiffness: f64,
    pub equivalent_mass: f64,
    /// Constant load torque of the balanced load, or T_l0 of the viscous load (N m).
    pub load_torque: f64,
    /// 1 / (I_m, I_p, I_g, I_l, m_p, m_p, m_g, m_g): the right-hand side multiplies, as a
    /// division costs several multiplications and there are eight per call.
    pub inverse_inertia: [f64; 8],
    /// Per-pair contact (modifications, deviations, imposed transmission error); None runs
    /// the aggregate model.
    pub contact: Option<PairContact>,
    /// Spalls, chipped and broken teeth (docs/faults.md); None for none.
    pub faults: Option<FaultSet>,
    /// A varying nominal speed (docs/dynamics.md §16); None rotates at `p.pinion_speed`, by
    /// today's expressions exactly (a constant profile is turned into that speed).
    pub speed: Option<SpeedProfile>,
    /// rho = Z1 / Z2 and I_tot,p = I_m + I_p + rho^2 (I_g + I_l) (kg m^2): the nominal
    /// acceleration's inertia terms and the motor's feed-forward.
    pub speed_ratio: f64,
    pub feed_forward_inertia: f64,
    /// The motor torque's fluctuation (docs/dynamics.md §17), zero amplitudes dropped; empty
    /// runs the constant torque by today's expressions exactly.
    pub torque_fluctuation: Vec<TorqueHarmonic>,
}

impl GearModel {
    /// Travel of the nominal contact along the line of action since t = 0 (m).
    #[inline]
    pub fn travel(&self, t: f64) -> f64 {
        match &self.speed {
            None => self.rb_p * self.p.pinion_speed * t,
            Some(s) => self.rb_p * s.theta(t),
        }
    }

    /// Nominal pinion angle Theta(t) (rad) and speed Omega(t) (rad/s).
    #[inline]
    pub fn nominal(&self, t: f64) -> (f64, f64) {
        match &self.speed {
            None => (self.p.pinion_speed * t, self.p.pinion_speed),
            Some(s) => (s.theta(t), s.omega(t)),
        }
    }

    /// Mesh damping c (N s/m) at mesh stiffness k (N/m) by the system's damping law.
    #[inline(always)]
    pub fn mesh_damping(&self, k: f64) -> f64 {
        match self.p.mesh_damping {
            MeshDamping::Proportional => self.damping_per_stiffness * k,
            MeshDamping::Constant => self.c_mesh,
            MeshDamping::Sqrt => 2.0 * self.p.mesh_damping_ratio * (k * self.equivalent_mass).sqrt(),
        }
    }

    /// Sets a varying nominal speed (None: constant `p.pinion_speed`).
    pub fn set_speed(&mut self, speed: Option<SpeedProfile>) {
        self.speed = speed;
    }

    /// Sets the motor torque's fluctuation, its ranges checked.
    pub fn set_torque_fluctuation(&mut self, list: &[TorqueHarmonic]) -> crate::error::Result<()> {
        torque::check(list)?;
        self.torque_fluctuation = torque::active(list);
        Ok(())
    }

    /// Whether the pair that entered at mesh count `count` holds the cracked tooth.
    pub fn holds_crack(&self, count: i64) -> bool {
        match &self.crack {
            None => false,
            Some((gear, tooth, _)) => {
                let z = match gear {
                    CrackedGear::Pinion => self.teeth.0,
                    CrackedGear::Wheel => self.teeth.1,
                } as i64;
                count.rem_euclid(z) == *tooth as i64
            }
        }
    }

    /// The discrete mode at time t (normally a segment midpoint) with backlash region `region`.
    pub fn mode_at(&self, t: f64, region: i8) -> Mode {
        let travel = self.travel(t);
        let n = (travel / self.base_pitch).floor() as i64;
        let tau = travel - n as f64 * self.base_pitch;
        let mut mode = Mode {
            n,
            pairs: 0,
            cracked: [false; MAX_PAIRS],
            sign: [0.0; MAX_PAIRS],
            region,
            scale: [1.0; MAX_PAIRS],
            elements: 0,
            parent: [0; MAX_ELEMENTS],
            fraction: [1.0; MAX_ELEMENTS],
            depth: [0.0; MAX_ELEMENTS],
            state: [region; MAX_ELEMENTS],
            rigid: [0.0; MAX_ELEMENTS],
            relief: [0; MAX_ELEMENTS],
            profile: [StripProfile::default(); MAX_ELEMENTS],
            accel: self.speed.as_ref().map_or(0.0, |s| s.omega_dot(t)),
        };
        for j in 0..MAX_PAIRS {
            let s = self.contact_start + tau + j as f64 * self.base_pitch;
            if s > self.contact_end {
                break;
            }
            mode.pairs += 1;
            mode.cracked[j] = self.holds_crack(n - j as i64);
            mode.sign[j] = if s >= self.pitch_point { 1.0 } else { -1.0 };
            let (tp, tw) = self.teeth_of(n - j as i64);
            // fault edges are breakpoints: the strips at the midpoint hold over the segment
            let slices = self.faults.as_ref().map_or(Slices::HEALTHY, |f| f.slices(tp, tw, s));
            mode.scale[j] = slices.intact;
            if let Some(c) = &self.contact {
                let rigid = c.rigid(tp, tw);
                let relief = c.separation.as_ref().map_or(0, |sep| sep.relief_mask(s));
                let profile = c.separation.as_ref().map_or(StripProfile::default(), |sep| sep.strip_profile(tp, tw, j, self.base_pitch));
                for (fraction, depth) in [(slices.intact, 0.0), (slices.pit, slices.depth)] {
                    if fraction > 0.0 && mode.elements < MAX_ELEMENTS {
                        let e = mode.elements;
                        mode.parent[e] = j as u8;
                        mode.fraction[e] = fraction;
                        mode.depth[e] = depth;
                        mode.rigid[e] = rigid;
                        mode.relief[e] = relief;
                        mode.profile[e] = profile;
                        mode.elements += 1;
                    }
                }
            }
        }
        mode
    }

    /// Contact position of pair slot j at time t within the mode's segment (m from N1).
    #[inline]
    fn position(&self, travel: f64, mode: &Mode, j: usize) -> f64 {
        self.contact_start + travel - (mode.n - j as i64) as f64 * self.base_pitch
    }

    /// The deflection the dead zone and the contact test act on.
    #[inline]
    pub fn gap_coordinate(&self, z: &State) -> f64 {
        let dte = self.r_p * z[1] - self.r_g * z[2];
        match self.p.deadzone {
            DeadZone::Full => dte - z[5] + z[7],
            DeadZone::Torsional => dte,
        }
    }

    /// Mesh force, damping and friction at (t, z) in `mode`.
    #[inline(always)]
    pub fn mesh(&self, t: f64, z: &State, mode: &Mode) -> MeshState {
        let p = &self.p;
        let travel = self.travel(t);
        let mut k = [0.0; MAX_PAIRS];
        let mut s = [0.0; MAX_PAIRS];
        let mut stiffness = 0.0;
        for j in 0..mode.pairs {
            s[j] = self.position(travel, mode, j);
            // pick the curve, then evaluate: one inlined copy of the evaluation
            let curve = match (&self.crack, mode.cracked[j]) {
                (Some((_, _, curve)), true) => curve,
                _ => &self.healthy,
            };
            k[j] = curve.eval(s[j]);
            stiffness += k[j];
        }
        if self.constant_mesh && mode.pairs > 0 {
            stiffness = self.mean_stiffness;
            k = [stiffness / mode.pairs as f64; MAX_PAIRS];
        }
        if self.faults.is_some() && self.contact.is_none() {
            stiffness = 0.0;
            for j in 0..mode.pairs {
                k[j] *= mode.scale[j];
                stiffness += k[j];
            }
        }
        if let Some(c) = &self.contact {
            return self.mesh_per_pair(c, t, z, mode, &k, &s);
        }
        let u = self.r_p * z[1] - self.r_g * z[2] - z[5] + z[7];
        let du = self.r_p * z[9] - self.r_g * z[10] - z[13] + z[15];
        let b = p.backlash;
        let (elastic, in_contact) = match p.deadzone {
            DeadZone::Full => {
                let f = match mode.region {
                    1 => u - b,
                    -1 => u + b,
                    _ => 0.0,
                };
                (f, mode.region != 0)
            }
            DeadZone::Torsional => {
                let dte = self.r_p * z[1] - self.r_g * z[2];
                let f = match mode.region {
                    1 => dte - b,
                    -1 => dte + b,
                    _ => 0.0,
                };
                (f - (z[5] - z[7]), mode.region != 0)
            }
        };
        let damping = self.mesh_damping(stiffness);
        // no tooth touches where a fault leaves no pair carrying (a broken tooth)
        let in_contact = in_contact && (self.faults.is_none() || stiffness > 0.0);
        let gate = if in_contact || !p.contact_gated_damping { 1.0 } else { 0.0 };
        let force = stiffness * elastic + damping * du * gate;
        let mut out = MeshState { stiffness, damping, deflection: u, force, ..Default::default() };
        if p.friction_coefficient > 0.0 && stiffness > 0.0 && mode.pairs > 0 {
            self.friction(&mut out, mode, &k, &s);
        }
        out
    }

    /// Sliding friction of the pairs in contact (docs/dynamics.md §6), into `out`. Out of line:
    /// it is skipped when mu = 0 and would otherwise bloat every inlined right-hand side.
    #[inline(never)]
    fn friction(&self, out: &mut MeshState, mode: &Mode, k: &[f64; MAX_PAIRS], s: &[f64; MAX_PAIRS]) {
        let p = &self.p;
        let mu = p.friction_coefficient;
        let load = out.force.abs();
        let stiffness = out.stiffness;
        // the equal and single splits share among the pairs that carry: all of them for
        // ideal teeth, fewer where a fault leaves a pair without stiffness
        let (carrying, newest) = if self.faults.is_some() {
            let c = k[..mode.pairs].iter().filter(|&&x| x > 0.0).count();
            (c.max(1), k[..mode.pairs].iter().position(|&x| x > 0.0).unwrap_or(0))
        } else {
            (mode.pairs, 0)
        };
        for j in 0..mode.pairs {
            let share = match p.friction_split {
                FrictionSplit::Stiffness => load * k[j] / stiffness,
                FrictionSplit::Equal => f64::from(k[j] > 0.0 || self.faults.is_none()) * load / carrying as f64,
                FrictionSplit::Single => {
                    if j == newest {
                        load
                    } else {
                        0.0
                    }
                }
            };
            let f = -mu * share * mode.sign[j];
            out.friction += f;
            out.friction_moment_pinion += s[j] * f;
            out.friction_moment_wheel -= (self.line_length - s[j]) * f;
        }
    }

    /// dz/dt, and the mesh state it used.
    #[inline(always)]
    pub fn rhs(&self, t: f64, z: &State, mode: &Mode) -> (State, MeshState) {
        let p = &self.p;
        let m = self.mesh(t, z, mode);
        let tc1 = p.motor_coupling_stiffness * (z[0] - z[1]) + p.motor_coupling_damping * (z[8] - z[9]);
        let tc2 = p.load_coupling_stiffness * (z[2] - z[3]) + p.load_coupling_damping * (z[10] - z[11]);
        // the nominal acceleration Omega' (0 at constant speed: x - 0 * y is x, bit for bit)
        let (acc, omega_g) = match &self.speed {
            None => (0.0, self.omega_g),
            Some(s) => (s.segment_rate(t, mode.accel), s.omega(t) * self.r_p / self.r_g),
        };
        let tl = match p.load {
            Load::Balanced => self.load_torque,
            // damping T_l0 / Omega_g(t) about the nominal motion: the nominal load stays T_l0
            Load::Viscous => self.load_torque * (1.0 + z[11] / omega_g),
        };
        let (kb, cb) = (p.bearing_stiffness, p.bearing_damping);
        let mut d = State::zeros();
        for i in 0..8 {
            d[i] = z[8 + i];
        }
        let inv = &self.inverse_inertia;
        // theta = Theta + phi: each rotational equation gains -I Omega' (rho Omega' on the
        // wheel side), and the motor supplies the feed-forward I_tot,p Omega' that keeps the
        // rigid mode on the nominal rotation (docs/dynamics.md §16)
        let mut tm = p.motor_torque + self.feed_forward_inertia * acc;
        if !self.torque_fluctuation.is_empty() {
            tm += torque::fluctuation(&self.torque_fluctuation, t);
        }
        let acc_g = self.speed_ratio * acc;
        d[8] = (tm - tc1) * inv[0] - acc;
        d[9] = (tc1 - self.r_p * m.force + m.friction_moment_pinion) * inv[1] - acc;
        d[10] = (self.r_g * m.force - tc2 + m.friction_moment_wheel) * inv[2] - acc_g;
        d[11] = (tc2 - tl) * inv[3] - acc_g;
        d[12] = (m.friction - kb * z[4] - cb * z[12]) * inv[4];
        d[13] = (m.force - kb * z[5] - cb * z[13]) * inv[5];
        d[14] = (-m.friction - kb * z[6] - cb * z[14]) * inv[6];
        d[15] = (-m.force - kb * z[7] - cb * z[15]) * inv[7];
        (d, m)
    }
}

/// The right-hand side of one smooth segment (its mode fixed), as the integrator calls it.
///
/// It runs out of line (inlined 17 times into the step loop it made the loop 90 KB and a
/// run 13-16 % slower), and on a CPU with AVX2 it runs a copy compiled for AVX2. That copy
/// stores the 128-byte result with 32-byte writes, which the integrator's AVX2 build reads
/// straight back as 32-byte loads; the baseline copy writes 16-byte halves, and a wide load
/// that spans two narrower stores cannot be forwarded from the store buffer, a stall at
/// every stage (about 5 % of a run). Same operations, no FMA: both copies give the same bits.
pub struct SegmentRhs<'a> {
    model: &'a GearModel,
    mode: Mode,
    /// rhs_avx2 or rhs_baseline, chosen once per segment (one call site in the step loop
    /// instead of a branch between two).
    rhs: RhsFn,
}

type RhsFn = unsafe fn(&GearModel, f64, &State, &Mode) -> State;

impl GearModel {
    pub fn segment_rhs(&self, mode: Mode) -> SegmentRhs<'_> {
        #[cfg(target_arch = "x86_64")]
        let rhs: RhsFn = if crate::simd::use_avx2() { rhs_avx2 } else { rhs_baseline };
        #[cfg(not(target_arch = "x86_64"))]
        let rhs: RhsFn = rhs_baseline;
        SegmentRhs { model: self, mode, rhs }
    }
}

impl Rhs<16> for SegmentRhs<'_> {
    #[inline(always)]
    fn eval(&mut self, t: f64, z: &State) -> State {
        // SAFETY: `rhs` is rhs_avx2 only when the CPU has AVX2 (segment_rhs, simd::use_avx2).
        unsafe { (self.rhs)(self.model, t, z, &self.mode) }
    }
}

#[inline(never)]
fn rhs_baseline(model: &GearModel, t: f64, z: &State, mode: &Mode) -> State {
    model.rhs(t, z, mode).0
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn rhs_avx2(model: &GearModel, t: f64, z: &State, mode: &Mode) -> State {
    model.rhs(t, z, mode).0
}
