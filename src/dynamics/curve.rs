//! Single-pair stiffness as a function of contact position, tabulated once per tooth state
//! so that the right-hand side never runs the potential-energy integrals (docs/integrator.md §2).
//!
//! A healthy pair's stiffness is analytic in the contact position. It is interpolated by
//! Chebyshev polynomials of degree 7 on 64 equal pieces of the path (the interpolant matches
//! the quadrature to ~1e-13 and costs ~10 flops to evaluate, which matters: the right-hand
//! side runs a million times per simulated second). A stage-1 crack has a kink where the
//! limit line leaves the load point (Case B to Case A, docs/crack.md §3); the path is split
//! there first, so no piece straddles the kink.

use crate::error::Result;
use crate::stiffness::crack::CrackedGear;
use crate::stiffness::mesh::PairModel;
use crate::stiffness::tooth::half_thickness;

// Estrin's scheme in UniformPieces::eval is written out for exactly degree 7.
const DEGREE: usize = 7;
const PIECES: usize = 64;

/// One Chebyshev piece on [lo, hi].
#[derive(Debug, Clone, PartialEq)]
pub struct ChebyshevPiece {
    pub lo: f64,
    pub hi: f64,
    pub coefficients: Vec<f64>,
}

impl ChebyshevPiece {
    fn fit(lo: f64, hi: f64, values: &[f64], theta: &[f64]) -> Self {
        let n = theta.len();
        let coefficients = (0..n)
            .map(|j| {
                let c: f64 = values.iter().zip(theta).map(|(v, t)| v * (j as f64 * t).cos()).sum();
                c * 2.0 / n as f64 * if j == 0 { 0.5 } else { 1.0 }
            })
            .collect();
        ChebyshevPiece { lo, hi, coefficients }
    }

    /// Clenshaw recurrence (used by the tests; the right-hand side uses the monomial form).
    #[cfg(test)]
    fn eval(&self, s: f64) -> f64 {
        let x = (2.0 * s - self.lo - self.hi) / (self.hi - self.lo);
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.coefficients.iter().skip(1).rev() {
            let b0 = 2.0 * x * b1 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        x * b1 - b2 + self.coefficients[0]
    }
}

/// Equal pieces covering [lo, hi] (one smooth stretch of the curve). Each piece keeps its
/// Chebyshev coefficients (reported to Python) and the same polynomial in monomial form in
/// the local variable x in [-1, 1], evaluated by Horner's rule in the right-hand side.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformPieces {
    pub lo: f64,
    pub hi: f64,
    inv_width: f64,
    pub pieces: Vec<ChebyshevPiece>,
    monomial: Vec<[f64; DEGREE + 1]>,
    /// monomial.len() - 1
    last: i64,
}

/// Monomial coefficients of sum_k c_k T_k(x).
fn chebyshev_to_monomial(c: &[f64]) -> [f64; DEGREE + 1] {
    let mut out = [0.0; DEGREE + 1];
    // T_0 = 1, T_1 = x, T_{k+1} = 2 x T_k - T_{k-1}
    let mut t_prev = [0.0; DEGREE + 1];
    let mut t_cur = [0.0; DEGREE + 1];
    t_prev[0] = 1.0;
    t_cur[1] = 1.0;
    for (k, &ck) in c.iter().enumerate() {
        let tk = if k == 0 { t_prev } else { t_cur };
        for (o, t) in out.iter_mut().zip(tk.iter()) {
            *o += ck * t;
        }
        if k >= 1 {
            let mut next = [0.0; DEGREE + 1];
            for d in 0..DEGREE {
                next[d + 1] += 2.0 * t_cur[d];
            }
            for d in 0..=DEGREE {
                next[d] -= t_prev[d];
            }
            t_prev = t_cur;
            t_cur = next;
        }
    }
    out
}

impl UniformPieces {
    fn fit(lo: f64, hi: f64, count: usize, f: impl Fn(&[f64]) -> Result<Vec<f64>>) -> Result<Self> {
        let n = DEGREE + 1;
        let theta: Vec<f64> = (0..n).map(|k| std::f64::consts::PI * (k as f64 + 0.5) / n as f64).collect();
        let width = (hi - lo) / count as f64;
        let mut s = Vec::with_capacity(n * count);
        for p in 0..count {
            let (a, b) = (lo + p as f64 * width, lo + (p + 1) as f64 * width);
            s.extend(theta.iter().map(|t| a + 0.5 * (t.cos() + 1.0) * (b - a)));
        }
        let values = f(&s)?;
        let pieces: Vec<ChebyshevPiece> = (0..count)
            .map(|p| {
                let (a, b) = (lo + p as f64 * width, lo + (p + 1) as f64 * width);
                ChebyshevPiece::fit(a, b, &values[p * n..(p + 1) * n], &theta)
            })
            .collect();
        let monomial = pieces.iter().map(|q| chebyshev_to_monomial(&q.coefficients)).collect();
        let last = count as i64 - 1;
        Ok(UniformPieces { lo, hi, inv_width: count as f64 / (hi - lo), pieces, monomial, last })
    }

    #[inline(always)]
    fn eval(&self, s: f64) -> f64 {
        let u = (s - self.lo) * self.inv_width;
        // u is in [0, pieces] (s is clamped to the curve): through i64, whose saturating
        // conversion is about half the instructions of usize's, the same piece as `u as usize`
        let i = (u as i64).clamp(0, self.last) as usize;
        // local variable in [-1, 1] on piece i
        let x = 2.0 * (u - i as f64) - 1.0;
        let c = &self.monomial[i];
        // Estrin's scheme: three dependent levels instead of Horner's seven
        let x2 = x * x;
        let x4 = x2 * x2;
        let a = (c[0] + c[1] * x) + x2 * (c[2] + c[3] * x);
        let b = (c[4] + c[5] * x) + x2 * (c[6] + c[7] * x);
        a + x4 * b
    }
}

/// k_pair(s) for one tooth state, N/m, clamped to the path of contact.
#[derive(Debug, Clone, PartialEq)]
pub enum StiffnessCurve {
    Constant { value: f64, lo: f64, hi: f64 },
    /// Smooth stretches, in order along the path.
    Pieces(Stretches),
}

impl StiffnessCurve {
    /// The pair curve of `model` (the cracked pair's when `cracked`).
    pub fn from_model(model: &PairModel, cracked: bool) -> Result<Self> {
        let g = &model.geometry;
        let (lo, hi) = (g.contact_start, g.contact_end);
        let mut cuts = vec![lo];
        if cracked && let Some(k) = case_switch(model) {
            cuts.push(k);
        }
        cuts.push(hi);
        let span = hi - lo;
        let pieces = cuts
            .windows(2)
            .map(|w| {
                let count = ((PIECES as f64 * (w[1] - w[0]) / span).ceil() as usize).max(1);
                UniformPieces::fit(w[0], w[1], count, |s| Ok(model.components(s, cracked)?.total))
            })
            .collect::<Result<Vec<_>>>()?;
        let mut rest = pieces;
        let first = rest.remove(0);
        Ok(StiffnessCurve::Pieces(Stretches { lo, hi, first, rest }))
    }

    pub fn constant(value: f64, lo: f64, hi: f64) -> Self {
        StiffnessCurve::Constant { value, lo, hi }
    }

    /// k(s). The right-hand side inlines this: one copy of the polynomial evaluation, the
    /// search over several stretches (a cracked pair only) kept out of line.
    #[inline(always)]
    pub fn eval(&self, s: f64) -> f64 {
        match self {
            StiffnessCurve::Constant { value, .. } => *value,
            StiffnessCurve::Pieces(p) => {
                let s = s.clamp(p.lo, p.hi);
                let q = if p.rest.is_empty() || s <= p.first.hi { &p.first } else { stretch(&p.rest, s) };
                q.eval(s)
            }
        }
    }
}

/// The smooth stretches of a curve along the path. The first (a healthy curve's only one)
/// and the clamp interval are held in place rather than behind a list, which saves the
/// right-hand side two dependent loads per pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Stretches {
    lo: f64,
    hi: f64,
    first: UniformPieces,
    rest: Vec<UniformPieces>,
}

impl Stretches {
    /// The stretches in order along the path.
    pub fn iter(&self) -> impl Iterator<Item = &UniformPieces> {
        std::iter::once(&self.first).chain(self.rest.iter())
    }
}

/// The stretch that holds s (s past the first one), or the last.
#[inline(never)]
fn stretch(rest: &[UniformPieces], s: f64) -> &UniformPieces {
    rest.iter().find(|q| s <= q.hi).unwrap_or(&rest[rest.len() - 1])
}

/// Contact position where a stage-1 crack's limit line leaves the load point of the cracked
/// tooth (h_q = load-point half thickness), if it lies inside the path of contact.
fn case_switch(model: &PairModel) -> Option<f64> {
    let crack = model.crack()?;
    let gear = model.cracked_gear()?;
    if crack.q2 > 0.0 {
        return None;
    }
    let g = &model.geometry;
    let (tooth, sign) = match gear {
        CrackedGear::Pinion => (&g.pinion, 1.0),
        CrackedGear::Wheel => (&g.wheel, -1.0),
    };
    let f = |s: f64| {
        let (ap, aw) = g.load_angles(s);
        let a1 = if sign > 0.0 { ap } else { aw };
        tooth.base_radius * half_thickness(tooth.half_base_angle, -a1) - crack.h_q
    };
    let (mut a, mut b) = (g.contact_start, g.contact_end);
    let (fa, fb) = (f(a), f(b));
    if fa.signum() == fb.signum() {
        return None;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m).signum() == fa.signum() {
            a = m;
        } else {
            b = m;
        }
        if b - a < 1e-15 * g.base_pitch {
            break;
        }
    }
    Some(0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::crack::{CrackSize, CrackSpec};
    use crate::stiffness::geometry::GearSpec;
    use crate::stiffness::tooth::RootModel;

    fn model(crack: Option<CrackSpec>) -> PairModel {
        PairModel::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01), RootModel::Block, crack)
            .unwrap()
    }

    #[test]
    fn interpolant_matches_the_quadrature() {
        let crack = CrackSpec { gear: CrackedGear::Pinion, tooth: 0, angle: 45f64.to_radians(), size: CrackSize::Depth(1.5e-3) };
        for (m, cracked) in [(model(None), false), (model(Some(crack)), true)] {
            let c = StiffnessCurve::from_model(&m, cracked).unwrap();
            let g = &m.geometry;
            let s: Vec<f64> = (0..=997).map(|i| g.contact_start + (g.contact_end - g.contact_start) * i as f64 / 997.0).collect();
            let exact = m.components(&s, cracked).unwrap().total;
            let worst = s.iter().zip(&exact).map(|(x, k)| (c.eval(*x) / k - 1.0).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-11, "cracked={cracked}: {worst:e}");
            // the monomial form used in the right-hand side equals the Chebyshev form
            if let StiffnessCurve::Pieces(p) = &c {
                let p: Vec<&UniformPieces> = p.iter().collect();
                for x in &s {
                    let u = p.iter().find(|q| *x <= q.hi).unwrap_or(&p[p.len() - 1]);
                    let piece = u.pieces.iter().find(|q| *x <= q.hi + 1e-18).unwrap_or(&u.pieces[u.pieces.len() - 1]);
                    assert!((piece.eval(*x) / c.eval(*x) - 1.0).abs() < 1e-13);
                }
            }
        }
    }
}
