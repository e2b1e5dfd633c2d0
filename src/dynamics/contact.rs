//! Per-pair contact (docs/real_gears.md §2): every tooth pair in contact has its own
//! deflection u_i = u - e_i(t), its own dead zone and its own contact events, where e_i is
//! its no-load separation (modifications, manufacturing deviations, runout, an imposed
//! transmission error). The aggregate model of `model.rs` (K(t) f(u)) is the special case of
//! no separations and stays the code path for it, bit for bit.

use super::model::{GearModel, MAX_ELEMENTS, MAX_PAIRS, MeshState, Mode, State};
use super::params::{DeadZone, DynamicsParams, FrictionSplit};
use crate::error::{GearError, Result};
use crate::stiffness::faults::{FaultSet, FaultSpec};
use crate::stiffness::geometry::PairGeometry;
use crate::stiffness::separation::{GearSurface, Separation};

/// One harmonic of an imposed transmission error: e(Theta) = amplitude sin(harmonic Z1 Theta
/// + phase), a gap when positive (Kahraman and Singh 1990).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// m along the line of action.
    pub amplitude: f64,
    /// Multiple of the mesh frequency (> 0).
    pub harmonic: f64,
    /// rad.
    pub phase: f64,
}

impl Harmonic {
    pub fn check(list: &[Harmonic]) -> Result<()> {
        for h in list {
            if !h.amplitude.is_finite() {
                return Err(GearError::parameter("transmission_error amplitude", h.amplitude, "a finite number (m)"));
            }
            if !(h.harmonic.is_finite() && h.harmonic > 0.0) {
                return Err(GearError::parameter(
                    "transmission_error harmonic",
                    h.harmonic,
                    "a finite number > 0 (multiple of the mesh frequency)",
                ));
            }
            if !h.phase.is_finite() {
                return Err(GearError::parameter("transmission_error phase", h.phase, "a finite number (rad)"));
            }
        }
        Ok(())
    }
}

/// Harmonics that look like a unit slip: an amplitude above 5 % of the module (micrometres
/// given in mm), or a harmonic above 50 (a frequency in Hz given for the multiple of the mesh
/// frequency: it would also make the run very long).
pub fn implausible(list: &[Harmonic], module: f64) -> Vec<String> {
    let mut out = Vec::new();
    for h in list {
        if h.amplitude.abs() > 0.05 * module {
            out.push(format!(
                "transmission_error amplitude = {} m is more than 5 % of the module ({} m): transmission errors are micrometres (1e-6 m); was it given in mm or um?",
                crate::error::real(h.amplitude),
                crate::error::real(module)
            ));
        }
        if h.harmonic > 50.0 {
            out.push(format!(
                "transmission_error harmonic = {} is the multiple of the mesh frequency, not a frequency in Hz: the run resolves {} times the mesh frequency",
                crate::error::real(h.harmonic),
                crate::error::real(h.harmonic)
            ));
        }
    }
    out
}

/// Sources of separation of one gear pair, as the caller gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactInput {
    pub pinion: GearSurface,
    pub wheel: GearSurface,
    pub transmission_error: Vec<Harmonic>,
    /// Spalls, chipped and broken teeth (the crack is `Case::crack`).
    pub faults: Vec<FaultSpec>,
}

impl ContactInput {
    pub const IDEAL: ContactInput = ContactInput {
        pinion: GearSurface::IDEAL,
        wheel: GearSurface::IDEAL,
        transmission_error: Vec::new(),
        faults: Vec::new(),
    };
}

/// What the per-pair right-hand side needs beyond the aggregate model.
#[derive(Debug, Clone, PartialEq)]
pub struct PairContact {
    pub separation: Option<Separation>,
    pub transmission_error: Vec<Harmonic>,
    /// Z1 / Z2 (wheel angle per pinion angle) and Z1.
    rho: f64,
    z1: f64,
}

impl PairContact {
    /// Checks the input against the pair; `None` when nothing separates the teeth and
    /// `needed` is false (the aggregate path then runs).
    pub fn new(g: &PairGeometry, input: ContactInput, needed: bool) -> Result<Option<PairContact>> {
        Harmonic::check(&input.transmission_error)?;
        let separation = Separation::new(g, input.pinion, input.wheel)?;
        let te: Vec<Harmonic> = input.transmission_error.into_iter().filter(|h| h.amplitude != 0.0).collect();
        if separation.is_none() && te.is_empty() && !needed {
            return Ok(None);
        }
        let (z1, z2) = (g.pinion.spec.teeth as f64, g.wheel.spec.teeth as f64);
        Ok(Some(PairContact { separation, transmission_error: te, rho: z1 / z2, z1 }))
    }

    /// Separation common to every pair (runout and the imposed transmission error, m) and its
    /// rate (m/s) at nominal pinion angle theta (rad) and speed omega (rad/s), and the form
    /// sinusoids' phases of pair slot 0 in contact at s0 (`Separation::sinusoids`).
    #[inline(always)]
    fn common(&self, theta: f64, omega: f64, s0: f64) -> (f64, f64, [f64; 4]) {
        let (phases, (mut e, mut de)) = match &self.separation {
            Some(s) => s.sinusoids(s0, theta, self.rho),
            None => ([0.0; 4], (0.0, 0.0)),
        };
        for h in &self.transmission_error {
            let w = h.harmonic * self.z1;
            let (s, c) = crate::trig::sin_cos(w * theta + h.phase);
            e += h.amplitude * s;
            de += h.amplitude * c * w;
        }
        (e, de * omega, phases)
    }

    /// Pitch part of pair slot j's separation (m), fixed while the pair meshes.
    pub fn rigid(&self, tp: usize, tw: usize) -> f64 {
        self.separation.as_ref().map_or(0.0, |s| s.rigid(tp, tw))
    }

    /// Positions along the line of action where a separation has a kink (m from N1).
    pub fn kinks(&self) -> Vec<f64> {
        self.separation.as_ref().map_or(Vec::new(), |s| s.kinks())
    }
}

/// The two contact boundaries of one pair and their rates: drive side u - e - b (closed while
/// > 0) and back side u - r + relief + b (closed while < 0). The back flank carries the
/// modifications only (its deviations are not drawn) and shares the rigid part, whose sign
/// relative to the coast gap is the reverse of the drive side's.
#[derive(Debug, Clone, Copy)]
struct Boundaries {
    drive: f64,
    drive_rate: f64,
    coast: f64,
    coast_rate: f64,
}

/// The per-pair contact of `input` on pair `g` with parameters `p`, and its faults, every
/// range checked. The contact is None for ideal teeth without an imposed transmission error
/// or a spall (a pit is a strip with its own separation); chipped and broken teeth alone
/// only cut the pairs' stiffness and keep the aggregate path.
pub fn resolve(p: &DynamicsParams, g: &PairGeometry, input: ContactInput) -> Result<(Option<PairContact>, Option<FaultSet>)> {
    let width = g.pinion.spec.face_width.min(g.wheel.spec.face_width);
    let faults = FaultSet::new(g, width, &input.faults)?;
    let pits = faults.as_ref().is_some_and(FaultSet::has_pits);
    let contact = PairContact::new(g, input, pits)?;
    if contact.is_some() && p.deadzone == DeadZone::Torsional {
        return Err(GearError::Unsupported {
            name: DeadZone::PARAMETER,
            value: DeadZone::Torsional.name(),
            reason: "is the paper's aggregate form, without per-pair contact: use deadzone_on = 'full' with tooth modifications, deviations, a transmission error or a spall".into(),
        });
    }
    // a pit doubles its pair's strips; every pair may hold one at once
    let pairs = (g.contact_ratio.ceil() as usize).min(MAX_PAIRS);
    if pits && 2 * pairs > MAX_ELEMENTS {
        return Err(GearError::Unsupported {
            name: "faults",
            value: "Spall",
            reason: format!(
                "on a pair with contact ratio {:.3}: up to {pairs} pairs each split in two strips exceed the {MAX_ELEMENTS} the kernel tracks",
                g.contact_ratio
            ),
        });
    }
    Ok((contact, faults))
}

impl GearModel {
    /// Checks the contact input and its faults and attaches them (with a separation the
    /// model runs the per-pair path).
    pub fn attach_contact(&mut self, g: &PairGeometry, input: ContactInput) -> Result<()> {
        (self.contact, self.faults) = resolve(&self.p, g, input)?;
        Ok(())
    }

    /// Pinion and wheel tooth of the pair that entered at mesh count `count`.
    #[inline]
    pub fn teeth_of(&self, count: i64) -> (usize, usize) {
        (count.rem_euclid(self.teeth.0 as i64) as usize, count.rem_euclid(self.teeth.1 as i64) as usize)
    }

    #[inline(always)]
    fn boundaries(&self, c: &PairContact, t: f64, z: &State, mode: &Mode, out: &mut [Boundaries; MAX_ELEMENTS]) {
        // nominal angle and speed: Omega t and Omega at constant speed, Theta(t) and Omega(t)
        let (theta, omega) = self.nominal(t);
        let travel = self.travel(t);
        let s_dot = self.rb_p * omega;
        let b = self.p.backlash;
        let u = self.r_p * z[1] - self.r_g * z[2] - z[5] + z[7];
        let du = self.r_p * z[9] - self.r_g * z[10] - z[13] + z[15];
        let s0 = self.contact_start + travel - mode.n as f64 * self.base_pitch;
        let (ec, dec, phases) = c.common(theta, omega, s0);
        for e in 0..mode.elements {
            let j = mode.parent[e] as usize;
            let s = self.contact_start + travel - (mode.n - j as i64) as f64 * self.base_pitch;
            let r = mode.rigid[e] + ec;
            let (flank, d_flank, relief, d_relief) = match &c.separation {
                Some(sep) => {
                    let (q, dq) = sep.relief_in(s, mode.relief[e]);
                    let (p, dp) = sep.flank_at(&mode.profile[e], s, &phases, (q, dq));
                    (p, dp, q, dq)
                }
                None => (0.0, 0.0, 0.0, 0.0),
            };
            // a pit lies `depth` below the drive flank; the back flank is intact
            let drive = u - r - flank - b;
            out[e] = Boundaries {
                drive: if self.faults.is_some() { drive - mode.depth[e] } else { drive },
                drive_rate: du - dec - d_flank * s_dot,
                coast: u - r + relief + b,
                coast_rate: du - dec + d_relief * s_dot,
            };
        }
    }

    /// The event functions of the per-pair path: two per pair slot, drive and back side.
    pub fn pair_gaps(&self, t: f64, z: &State, mode: &Mode, g: &mut [f64]) {
        let Some(c) = &self.contact else { return };
        let mut bd = [Boundaries { drive: 0.0, drive_rate: 0.0, coast: 0.0, coast_rate: 0.0 }; MAX_ELEMENTS];
        self.boundaries(c, t, z, mode, &mut bd);
        for e in 0..mode.elements {
            g[2 * e] = bd[e].drive;
            g[2 * e + 1] = bd[e].coast;
        }
    }

    /// Contact state of every pair slot from its boundaries at (t, z): drive while the drive
    /// boundary is positive, back side while the back boundary is negative, open between.
    /// A boundary within round-off of 0 (the integration restarts on it after an event, or a
    /// pair enters exactly touching) is decided by its rate: the side it is moving to. This is
    /// how a pair whose drive side opens goes straight into back contact when its open zone
    /// has no width, and how pairs whose boundaries cross at the same instant (an imposed
    /// transmission error moves every pair alike) all switch together (docs/real_gears.md §2.3).
    pub fn classify_pairs(&self, t: f64, z: &State, mode: &mut Mode) {
        let Some(c) = &self.contact else { return };
        let mut bd = [Boundaries { drive: 0.0, drive_rate: 0.0, coast: 0.0, coast_rate: 0.0 }; MAX_ELEMENTS];
        self.boundaries(c, t, z, mode, &mut bd);
        // an event is located to a few ulps of t; the boundary there is its rate times that
        let u = self.r_p * z[1] - self.r_g * z[2] - z[5] + z[7];
        let rate = bd[..mode.elements].iter().map(|b| b.drive_rate.abs().max(b.coast_rate.abs())).fold(0.0, f64::max);
        let tol = 1e-12 * (u.abs() + self.p.backlash) + 64.0 * f64::EPSILON * t.abs() * rate;
        for e in 0..mode.elements {
            let b = &bd[e];
            let drive = b.drive > tol || (b.drive.abs() <= tol && b.drive_rate > 0.0);
            let coast = b.coast < -tol || (b.coast.abs() <= tol && b.coast_rate < 0.0);
            mode.state[e] = if drive {
                1
            } else if coast {
                -1
            } else {
                0
            };
        }
    }

    /// Mesh force, damping and friction of the per-pair path: N = sum_i N_i with
    /// N_i = k_i f_i + c_i du_i (damping gated per strip), friction from each strip's own
    /// N_i. `k` and `s` are per pair slot; a strip takes its part of its pair's k.
    #[inline(always)]
    pub(super) fn mesh_per_pair(&self, c: &PairContact, t: f64, z: &State, mode: &Mode, k: &[f64; MAX_PAIRS], s: &[f64; MAX_PAIRS]) -> MeshState {
        let p = &self.p;
        let mut bd = [Boundaries { drive: 0.0, drive_rate: 0.0, coast: 0.0, coast_rate: 0.0 }; MAX_ELEMENTS];
        self.boundaries(c, t, z, mode, &mut bd);
        let mut ke = [0.0; MAX_ELEMENTS];
        for e in 0..mode.elements {
            let j = mode.parent[e] as usize;
            ke[e] = if self.faults.is_some() { k[j] * mode.fraction[e] } else { k[j] };
        }
        // stiffness of the strips the damping acts on: the closed ones, or all when not gated
        let mut k_closed = 0.0;
        let mut k_damped = 0.0;
        for e in 0..mode.elements {
            let closed = mode.state[e] != 0;
            if closed {
                k_closed += ke[e];
            }
            if closed || !p.contact_gated_damping {
                k_damped += ke[e];
            }
        }
        let law = self.mesh_damping(k_damped);
        let per_stiffness = if k_damped > 0.0 { law / k_damped } else { 0.0 };
        let mut n = [0.0; MAX_ELEMENTS];
        let mut force = 0.0;
        for e in 0..mode.elements {
            let (f, rate) = match mode.state[e] {
                1 => (bd[e].drive, bd[e].drive_rate),
                -1 => (bd[e].coast, bd[e].coast_rate),
                _ => (0.0, bd[e].drive_rate),
            };
            let damped = mode.state[e] != 0 || !p.contact_gated_damping;
            n[e] = ke[e] * f + if damped { per_stiffness * ke[e] * rate } else { 0.0 };
            force += n[e];
        }
        let deflection = self.r_p * z[1] - self.r_g * z[2] - z[5] + z[7];
        let mut out = MeshState { stiffness: k_closed, damping: law, deflection, force, ..Default::default() };
        if p.friction_coefficient > 0.0 {
            let mu = p.friction_coefficient;
            let load = force.abs();
            // the equal and single splits share the load among the pairs that carry (those
            // with strips; a fault can leave one with none), a pair's first strip taking its
            // share; the single split gives it all to the newest carrying pair
            let first = |e: usize| e == 0 || mode.parent[e - 1] != mode.parent[e];
            let pairs = (0..mode.elements).filter(|&e| first(e)).count().max(1) as f64;
            for e in 0..mode.elements {
                let j = mode.parent[e] as usize;
                let share = match p.friction_split {
                    FrictionSplit::Stiffness => n[e].abs(),
                    FrictionSplit::Equal => f64::from(first(e)) * load / pairs,
                    FrictionSplit::Single => f64::from(e == 0) * load,
                };
                let f = -mu * share * mode.sign[j];
                out.friction += f;
                out.friction_moment_pinion += s[j] * f;
                out.friction_moment_wheel -= (self.line_length - s[j]) * f;
            }
        }
        out
    }
}
