//! Radau IIA of order 5 (three stages), the implicit method for stiff settings, with the
//! simplified Newton iteration on the transformed stage system, the embedded error estimate
//! and the collocation polynomial as dense output (Hairer & Wanner, Solving Ordinary
//! Differential Equations II, 2nd ed. 1996, IV.8; the constants below are the published
//! ones). The Jacobian is taken by forward differences and refreshed when Newton is slow.
//!
//! Same segment interface as DOP853: the caller stops the solver at every breakpoint.

use super::{Dense, OdeError, Options, Rhs, SegmentEnd, SegmentSolver, Stats, report_step};
use nalgebra::{Complex, SMatrix, SVector};

const NEWTON_MAXITER: usize = 6;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;

struct Constants {
    c: [f64; 3],
    e: [f64; 3],
    t: [[f64; 3]; 3],
    ti: [[f64; 3]; 3],
    mu_real: f64,
    mu_complex: Complex<f64>,
    p: [[f64; 3]; 3],
}

fn constants() -> Constants {
    let s6 = 6f64.sqrt();
    let c13 = 3f64.powf(1.0 / 3.0);
    let c23 = 3f64.powf(2.0 / 3.0);
    Constants {
        // collocation nodes (4 -/+ sqrt 6)/10 and 1
        c: [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0],
        // error estimator weights
        e: [(-13.0 - 7.0 * s6) / 3.0, (-13.0 + 7.0 * s6) / 3.0, -1.0 / 3.0],
        // eigenvectors of A^-1 (real Schur-like form) and their inverse
        t: [
            [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
            [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
            [1.0, 1.0, 0.0],
        ],
        ti: [
            [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
            [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
            [0.50287263494578682, -2.57192694985560522, 0.59603920482822492],
        ],
        // eigenvalues of A^-1: one real, one complex pair
        mu_real: 3.0 + c23 - c13,
        mu_complex: Complex::new(3.0 + 0.5 * (c13 - c23), -0.5 * (3f64.powf(5.0 / 6.0) + 3f64.powf(7.0 / 6.0))),
        // dense output: y(t_old + x h) = y_old + sum_k Q_k x^(k+1), Q = Z^T P
        p: [
            [13.0 / 3.0 + 7.0 * s6 / 3.0, -23.0 / 3.0 - 22.0 * s6 / 3.0, 10.0 / 3.0 + 5.0 * s6],
            [13.0 / 3.0 - 7.0 * s6 / 3.0, -23.0 / 3.0 + 22.0 * s6 / 3.0, 10.0 / 3.0 - 5.0 * s6],
            [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0],
        ],
    }
}

/// The collocation polynomial of one accepted step.
#[derive(Debug, Clone)]
pub struct RadauDense<const N: usize> {
    t_old: f64,
    t_new: f64,
    h: f64,
    y_old: SVector<f64, N>,
    q: [SVector<f64, N>; 3],
}

impl<const N: usize> Dense<N> for RadauDense<N> {
    fn start(&self) -> f64 {
        self.t_old
    }
    fn end(&self) -> f64 {
        self.t_new
    }
    fn eval(&self, t: f64) -> SVector<f64, N> {
        let x = if self.h == 0.0 { 0.0 } else { (t - self.t_old) / self.h };
        self.y_old + (self.q[0] + (self.q[1] + self.q[2] * x) * x) * x
    }
}

/// Real or complex scalars of the two linear systems of a Radau step.
pub trait Field: nalgebra::Scalar + Copy + std::ops::Sub<Output = Self> + std::ops::Mul<Output = Self> + std::ops::Div<Output = Self> {
    fn magnitude(self) -> f64;
    fn zero() -> Self;
}

impl Field for f64 {
    fn magnitude(self) -> f64 {
        self.abs()
    }
    fn zero() -> Self {
        0.0
    }
}

impl Field for Complex<f64> {
    fn magnitude(self) -> f64 {
        self.norm()
    }
    fn zero() -> Self {
        Complex::new(0.0, 0.0)
    }
}

/// LU factors with partial pivoting of a small dense matrix (stack allocated).
#[derive(Clone)]
pub struct Lu<T: Field, const N: usize> {
    lu: SMatrix<T, N, N>,
    perm: [usize; N],
}

impl<T: Field, const N: usize> Lu<T, N> {
    fn new(mut a: SMatrix<T, N, N>) -> Option<Self> {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..N {
            let pivot = (k..N).max_by(|&i, &j| a[(i, k)].magnitude().total_cmp(&a[(j, k)].magnitude()))?;
            if a[(pivot, k)].magnitude() == 0.0 || !a[(pivot, k)].magnitude().is_finite() {
                return None;
            }
            if pivot != k {
                a.swap_rows(pivot, k);
                perm.swap(pivot, k);
            }
            for i in k + 1..N {
                let m = a[(i, k)] / a[(k, k)];
                a[(i, k)] = m;
                for j in k + 1..N {
                    let v = a[(i, j)] - m * a[(k, j)];
                    a[(i, j)] = v;
                }
            }
        }
        Some(Lu { lu: a, perm })
    }

    fn solve(&self, b: &SVector<T, N>) -> Option<SVector<T, N>> {
        let mut x = SVector::<T, N>::from_fn(|i, _| b[self.perm[i]]);
        for i in 0..N {
            for j in 0..i {
                let v = x[i] - self.lu[(i, j)] * x[j];
                x[i] = v;
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                let v = x[i] - self.lu[(i, j)] * x[j];
                x[i] = v;
            }
            x[i] = x[i] / self.lu[(i, i)];
        }
        Some(x)
    }
}

/// Radau IIA (5) with step-size control; keeps its step and Jacobian across segments.
pub struct Radau<const N: usize> {
    pub options: Options<N>,
    pub stats: Stats,
    k: Constants,
    h: f64,
    h_old: Option<f64>,
    err_old: Option<f64>,
}

fn norm<const N: usize>(v: &SVector<f64, N>, scale: &SVector<f64, N>) -> f64 {
    (v.component_div(scale).norm_squared() / N as f64).sqrt()
}

impl<const N: usize> Radau<N> {
    pub fn new(options: Options<N>) -> Self {
        Radau { options, stats: Stats::default(), k: constants(), h: 0.0, h_old: None, err_old: None }
    }

    fn jacobian(&mut self, f: &mut impl Rhs<N>, t: f64, y: &SVector<f64, N>, fy: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let mut j = SMatrix::<f64, N, N>::zeros();
        for c in 0..N {
            let step = f64::EPSILON.sqrt() * y[c].abs().max(self.options.atol[c] / self.options.rtol.max(1e-300)).max(1e-300);
            let mut yp = *y;
            yp[c] += step;
            let d = (f.eval(t, &yp) - fy) / step;
            j.set_column(c, &d);
        }
        self.stats.rhs_evaluations += N as u64;
        j
    }

    fn factor(&self, h: f64, j: &SMatrix<f64, N, N>) -> Option<(Lu<f64, N>, Lu<Complex<f64>, N>)> {
        let (mr, mc) = (self.k.mu_real / h, self.k.mu_complex / h);
        let real = SMatrix::<f64, N, N>::from_fn(|r, c| if r == c { mr } else { 0.0 } - j[(r, c)]);
        let complex = SMatrix::<Complex<f64>, N, N>::from_fn(|r, c| {
            (if r == c { mc } else { Complex::new(0.0, 0.0) }) - Complex::new(j[(r, c)], 0.0)
        });
        Some((Lu::new(real)?, Lu::new(complex)?))
    }

    /// Simplified Newton on the transformed stage system; Some((Z, iterations, rate)).
    #[allow(clippy::too_many_arguments)]
    fn collocation(
        &mut self,
        f: &mut impl Rhs<N>,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
        z0: [SVector<f64, N>; 3],
        scale: &SVector<f64, N>,
        tol: f64,
        lu: &(Lu<f64, N>, Lu<Complex<f64>, N>),
    ) -> Option<([SVector<f64, N>; 3], usize, f64)> {
        let k = &self.k;
        let mut z = z0;
        let mut w = [SVector::<f64, N>::zeros(); 3];
        for (i, wi) in w.iter_mut().enumerate() {
            *wi = z[0] * k.ti[i][0] + z[1] * k.ti[i][1] + z[2] * k.ti[i][2];
        }
        let (m_real, m_complex) = (k.mu_real / h, k.mu_complex / h);
        let mut dw_norm_old: Option<f64> = None;
        let mut rate = 0.0;
        for iter in 0..NEWTON_MAXITER {
            let mut fz = [SVector::<f64, N>::zeros(); 3];
            for i in 0..3 {
                fz[i] = f.eval(t + k.c[i] * h, &(y + z[i]));
            }
            self.stats.rhs_evaluations += 3;
            if !fz.iter().all(|v| v.iter().all(|x| x.is_finite())) {
                return None;
            }
            let f_real = fz[0] * k.ti[0][0] + fz[1] * k.ti[0][1] + fz[2] * k.ti[0][2] - w[0] * m_real;
            let mut f_complex = SVector::<Complex<f64>, N>::zeros();
            for r in 0..N {
                let fr = fz[0][r] * k.ti[1][0] + fz[1][r] * k.ti[1][1] + fz[2][r] * k.ti[1][2];
                let fi = fz[0][r] * k.ti[2][0] + fz[1][r] * k.ti[2][1] + fz[2][r] * k.ti[2][2];
                f_complex[r] = Complex::new(fr, fi) - m_complex * Complex::new(w[1][r], w[2][r]);
            }
            let dw_real = lu.0.solve(&f_real)?;
            let dw_complex = lu.1.solve(&f_complex)?;
            let dw = [dw_real, dw_complex.map(|c| c.re), dw_complex.map(|c| c.im)];
            let dw_norm = ((0..3).map(|i| norm(&dw[i], scale).powi(2)).sum::<f64>() / 3.0).sqrt();
            if let Some(old) = dw_norm_old {
                rate = dw_norm / old;
                if rate >= 1.0 || rate.powi((NEWTON_MAXITER - iter) as i32) / (1.0 - rate) * dw_norm > tol {
                    return None;
                }
            }
            for i in 0..3 {
                w[i] += dw[i];
            }
            for (i, zi) in z.iter_mut().enumerate() {
                *zi = w[0] * k.t[i][0] + w[1] * k.t[i][1] + w[2] * k.t[i][2];
            }
            if dw_norm == 0.0 || (dw_norm_old.is_some() && rate / (1.0 - rate) * dw_norm < tol) {
                return Some((z, iter + 1, rate));
            }
            dw_norm_old = Some(dw_norm);
        }
        None
    }

    fn predict_factor(&self, h: f64, err: f64) -> f64 {
        let multiplier = match (self.h_old, self.err_old) {
            (Some(ho), Some(eo)) if err > 0.0 => h / ho * (eo / err).powf(0.25),
            _ => 1.0,
        };
        if err == 0.0 { MAX_FACTOR } else { multiplier.min(1.0) * err.powf(-0.25) }
    }
}

impl<const N: usize> SegmentSolver<N> for Radau<N> {
    fn stats(&self) -> Stats {
        self.stats
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn set_step_size(&mut self, h: f64) {
        self.h = h;
    }

    fn integrate_segment(
        &mut self,
        mut f: impl Rhs<N>,
        t0: f64,
        y0: SVector<f64, N>,
        t1: f64,
        n_events: usize,
        mut events: impl FnMut(f64, &SVector<f64, N>, &mut [f64]),
        wants_dense: impl Fn(f64, f64) -> bool,
        mut on_step: impl FnMut(&dyn Dense<N>),
        cancel: &dyn Fn() -> bool,
    ) -> Result<SegmentEnd<N>, OdeError> {
        let rtol = self.options.rtol;
        let newton_tol = (10.0 * f64::EPSILON / rtol).max(0.03f64.min(rtol.sqrt()));
        let mut t = t0;
        let mut y = y0;
        let mut fy = f.eval(t, &y);
        self.stats.rhs_evaluations += 1;
        // each segment has its own smooth right-hand side: a fresh Jacobian
        let mut jac = self.jacobian(&mut f, t, &y, &fy);
        let mut current_jac = true;
        if self.h <= 0.0 {
            self.h = (1e-3 * (t1 - t0)).max(1e-9);
        }
        let mut g_old = [0.0; super::MAX_EVENTS];
        let mut g_new = [0.0; super::MAX_EVENTS];
        events(t, &y, &mut g_old[..n_events]);
        let mut lu: Option<(Lu<f64, N>, Lu<Complex<f64>, N>)> = None;
        let mut last: Option<RadauDense<N>> = None;
        let mut first_step = 0.0;
        while t < t1 {
            if cancel() {
                return Err(OdeError::Cancelled { t });
            }
            let mut h = self.h.min(self.options.max_step);
            let mut rejected = false;
            let (t_new, y_new, z, err, iters, rate) = loop {
                if h < 10.0 * f64::EPSILON * t.abs().max(1e-300) {
                    return Err(OdeError::StepSizeUnderflow { t, h });
                }
                let mut t_new = t + h;
                if t_new >= t1 || t1 - t_new < 1e-9 * h {
                    t_new = t1;
                }
                let hs = t_new - t;
                // start Newton from the previous step's collocation polynomial
                let z0 = match &last {
                    Some(d) => [0, 1, 2].map(|i| d.eval(t + self.k.c[i] * hs) - y),
                    None => [SVector::<f64, N>::zeros(); 3],
                };
                let mut scale = self.options.atol;
                for i in 0..N {
                    scale[i] += rtol * y[i].abs();
                }
                let mut solved = None;
                loop {
                    if lu.is_none() {
                        lu = self.factor(hs, &jac);
                    }
                    let Some(factors) = &lu else { break };
                    let factors = factors.clone();
                    solved = self.collocation(&mut f, t, &y, hs, z0, &scale, newton_tol, &factors);
                    if solved.is_some() || current_jac {
                        break;
                    }
                    jac = self.jacobian(&mut f, t, &y, &fy);
                    current_jac = true;
                    lu = None;
                }
                let Some((z, iters, rate)) = solved else {
                    h = 0.5 * hs;
                    lu = None;
                    rejected = true;
                    self.stats.rejected_steps += 1;
                    continue;
                };
                let y_new = y + z[2];
                let ze = (z[0] * self.k.e[0] + z[1] * self.k.e[1] + z[2] * self.k.e[2]) / hs;
                let factors = lu.as_ref().ok_or(OdeError::NotFinite { t })?;
                let mut err_vec = factors.0.solve(&(fy + ze)).ok_or(OdeError::NotFinite { t })?;
                let mut scale = self.options.atol;
                for i in 0..N {
                    scale[i] += rtol * y[i].abs().max(y_new[i].abs());
                }
                let mut err = norm(&err_vec, &scale);
                if rejected && err > 1.0 {
                    let fe = f.eval(t, &(y + err_vec));
                    self.stats.rhs_evaluations += 1;
                    err_vec = factors.0.solve(&(fe + ze)).ok_or(OdeError::NotFinite { t })?;
                    err = norm(&err_vec, &scale);
                }
                if !err.is_finite() {
                    return Err(OdeError::NotFinite { t });
                }
                if err > 1.0 {
                    let safety = 0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iters) as f64;
                    h = hs * (safety * self.predict_factor(hs, err)).max(MIN_FACTOR);
                    lu = None;
                    rejected = true;
                    self.stats.rejected_steps += 1;
                    continue;
                }
                break (t_new, y_new, z, err, iters, rate);
            };
            self.stats.accepted_steps += 1;
            if first_step == 0.0 {
                first_step = t_new - t;
            }
            if self.stats.accepted_steps > self.options.max_steps {
                return Err(OdeError::TooManySteps { t, steps: self.options.max_steps });
            }
            let hs = t_new - t;
            let safety = 0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iters) as f64;
            let mut factor = (safety * self.predict_factor(hs, err)).min(MAX_FACTOR);
            let recompute_jac = iters > 2 && rate > 1e-3;
            if !recompute_jac && factor < 1.2 {
                factor = 1.0;
            } else {
                lu = None;
            }
            let f_new = f.eval(t_new, &y_new);
            self.stats.rhs_evaluations += 1;
            if recompute_jac {
                jac = self.jacobian(&mut f, t_new, &y_new, &f_new);
                current_jac = true;
            } else {
                current_jac = false;
            }
            self.h_old = Some(hs);
            self.err_old = Some(err);
            self.h = hs * factor;
            let p = &self.k.p;
            let q = [0, 1, 2].map(|c| z[0] * p[0][c] + z[1] * p[1][c] + z[2] * p[2][c]);
            let dense = RadauDense { t_old: t, t_new, h: hs, y_old: y, q };
            events(t_new, &y_new, &mut g_new[..n_events]);
            // with events every step gets a dense output: grazes are looked for inside it
            if n_events > 0 || wants_dense(t, t_new) {
                if let Some(end) = report_step(&dense, &g_old[..n_events], &g_new[..n_events], &mut events, &mut on_step, first_step) {
                    return Ok(end);
                }
            }
            last = Some(dense);
            t = t_new;
            y = y_new;
            fy = f_new;
            g_old = g_new;
        }
        Ok(SegmentEnd { t, y, event: None, first_step })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiff_linear_system_is_accurate() {
        // y0' = -1e6 (y0 - cos t) - sin t, exact y0 = cos t once the stiff transient dies;
        // y1' = y2, y2' = -(2 pi 50)^2 y1 (an oscillator alongside)
        let w = 2.0 * std::f64::consts::PI * 50.0;
        let mut s = Radau::<3>::new(Options { rtol: 1e-8, atol: SVector::<f64, 3>::repeat(1e-10), max_step: f64::INFINITY, max_steps: 1_000_000 });
        let end = s
            .integrate_segment(
                crate::ode::rhs(|t, y| SVector::<f64, 3>::new(-1e6 * (y[0] - t.cos()) - t.sin(), y[2], -w * w * y[1])),
                0.0,
                SVector::<f64, 3>::new(1.0, 1.0, 0.0),
                0.1,
                0,
                |_, _, _| {},
                |_, _| false,
                |_| {},
                &|| false,
            )
            .unwrap();
        assert!((end.y[0] - 0.1f64.cos()).abs() < 1e-8);
        assert!((end.y[1] - (w * 0.1).cos()).abs() < 1e-5, "{}", end.y[1] - (w * 0.1).cos());
        // an explicit method would need ~1e6 * 0.1 / 3 steps; Radau takes few
        assert!(s.stats.accepted_steps < 5000, "{:?}", s.stats);
    }
}
