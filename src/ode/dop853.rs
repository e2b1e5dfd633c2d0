//! DOP853: the explicit Runge-Kutta pair of order 8(5,3) of Dormand & Prince with Hairer's
//! step-size control and 7th-order dense output (Hairer, Norsett & Wanner, Solving ODEs I,
//! 2nd ed. 1993, II.10), for a state of fixed size N held on the stack.
//!
//! The solver integrates one smooth segment at a time: the caller stops it at every known
//! discontinuity of the right-hand side (a "breakpoint") and restarts it on the other side
//! with the discrete mode of the new segment. Inside a segment it can also locate the first
//! sign change of event functions on the dense output (Illinois method) and stop there.

use super::dop853_stages as stages;
use super::dop853_tableau as tab;
use super::{Dense, OdeError, Options, Rhs, SegmentEnd, SegmentSolver, Stats, clear_of_events, report_step};
use nalgebra::SVector;

/// The dense-output polynomial of one accepted step.
#[derive(Debug, Clone)]
pub struct DenseStep<const N: usize> {
    pub t_old: f64,
    /// End of the interval this polynomial is reported for (the step end, or an event).
    pub t_new: f64,
    /// The full step the polynomial was built on.
    h: f64,
    y_old: SVector<f64, N>,
    f: [SVector<f64, N>; tab::INTERPOLATOR_POWER],
}

impl<const N: usize> Dense<N> for DenseStep<N> {
    fn end(&self) -> f64 {
        self.t_new
    }

    fn start(&self) -> f64 {
        self.t_old
    }

    /// The interpolated state at `t` in [t_old, t_new].
    fn eval(&self, t: f64) -> SVector<f64, N> {
        let x = if self.h == 0.0 { 0.0 } else { (t - self.t_old) / self.h };
        let mut y = SVector::<f64, N>::zeros();
        for (i, f) in self.f.iter().rev().enumerate() {
            y += f;
            if i % 2 == 0 {
                y *= x;
            } else {
                y *= 1.0 - x;
            }
        }
        y + self.y_old
    }
}

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;


/// The integrator; keeps the step size and counters from one segment to the next.
pub struct Dop853<const N: usize> {
    pub options: Options<N>,
    pub stats: Stats,
    /// Step size to try next (0: choose one).
    h: f64,
}

impl<const N: usize> Dop853<N> {
    pub fn new(options: Options<N>) -> Self {
        Dop853 { options, stats: Stats::default(), h: 0.0 }
    }

    // inline(always) here and below: a helper left out of line is compiled for the baseline
    // CPU even when the integrator runs in the AVX2 build (simulate.rs), and the error norm
    // alone then took ~14 % of a run
    #[inline(always)]
    fn scale(&self, y: &SVector<f64, N>, y_new: &SVector<f64, N>) -> SVector<f64, N> {
        let mut s = self.options.atol;
        for i in 0..N {
            s[i] += self.options.rtol * y[i].abs().max(y_new[i].abs());
        }
        s
    }

    /// Hairer's initial step estimate (Solving ODEs I, II.4).
    fn initial_step(&mut self, f: &mut impl Rhs<N>, t0: f64, y0: &SVector<f64, N>, f0: &SVector<f64, N>, span: f64) -> f64 {
        let sc = self.scale(y0, y0);
        let d0 = rms(&y0.component_div(&sc));
        let d1 = rms(&f0.component_div(&sc));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(span);
        let y1 = y0 + f0 * h0;
        let f1 = f.eval(t0 + h0, &y1);
        self.stats.rhs_evaluations += 1;
        let d2 = rms(&(f1 - f0).component_div(&sc)) / h0;
        let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / 8.0)
        };
        (100.0 * h0).min(h1).min(span)
    }

    #[inline(always)]
    fn rk_step(
        &mut self,
        f: &mut impl Rhs<N>,
        t: f64,
        y: &SVector<f64, N>,
        fy: &SVector<f64, N>,
        h: f64,
        k: &mut [SVector<f64, N>; tab::STAGES_EXTENDED],
    ) -> SVector<f64, N> {
        k[0] = *fy;
        self.stats.rhs_evaluations += (tab::STAGES - 1) as u64;
        stages::stages(f, t, y, h, k)
    }

    /// The embedded error estimate of DOP853 (Hairer's combination of the 5th- and 3rd-order
    /// estimators), as an RMS norm relative to `scale`.
    #[inline(always)]
    fn error_norm(&self, k: &[SVector<f64, N>; tab::STAGES_EXTENDED], h: f64, scale: &SVector<f64, N>) -> f64 {
        let (e5, e3) = stages::errors(k);
        // one reciprocal per component instead of two divisions
        let inv = scale.map(|s| 1.0 / s);
        let n5 = e5.component_mul(&inv).norm_squared();
        let n3 = e3.component_mul(&inv).norm_squared();
        if n5 == 0.0 && n3 == 0.0 {
            return 0.0;
        }
        h.abs() * n5 / ((n5 + 0.01 * n3) * N as f64).sqrt()
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn dense(
        &mut self,
        f: &mut impl Rhs<N>,
        t: f64,
        t_new: f64,
        y: &SVector<f64, N>,
        y_new: &SVector<f64, N>,
        fy: &SVector<f64, N>,
        f_new: &SVector<f64, N>,
        k: &mut [SVector<f64, N>; tab::STAGES_EXTENDED],
    ) -> DenseStep<N> {
        let h = t_new - t;
        stages::dense_stages(f, t, y, h, k);
        self.stats.rhs_evaluations += (tab::STAGES_EXTENDED - tab::STAGES - 1) as u64;
        let dy = y_new - y;
        let [d0, d1, d2, d3] = stages::dense_terms(k);
        let coef = [dy, fy * h - dy, dy * 2.0 - (f_new + fy) * h, d0 * h, d1 * h, d2 * h, d3 * h];
        DenseStep { t_old: t, t_new, h, y_old: *y, f: coef }
    }
}

impl<const N: usize> SegmentSolver<N> for Dop853<N> {
    fn stats(&self) -> Stats {
        self.stats
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn set_step_size(&mut self, h: f64) {
        self.h = h;
    }

    /// Integrates the smooth segment [t0, t1] from y0 (with f0 = f(t0, y0) if known).
    ///
    /// `wants_dense(t_old, t_new)` says whether the caller needs the dense output of a step
    /// (it costs three extra stages); `on_step` then sees it (the last one ends at the event
    /// or at t1). `events(t, y, out)` fills the event-function values; the segment stops at
    /// the first sign change of any of them. `cancel` is polled once per step.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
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
        debug_assert!(n_events <= super::MAX_EVENTS);
        let mut t = t0;
        let mut y = y0;
        let mut fy = f.eval(t, &y);
        self.stats.rhs_evaluations += 1;
        if !all_finite(&fy) {
            return Err(OdeError::NotFinite { t });
        }
        let mut g_old = [0.0; super::MAX_EVENTS];
        let mut g_new = [0.0; super::MAX_EVENTS];
        events(t, &y, &mut g_old[..n_events]);
        if self.h <= 0.0 {
            self.h = self.initial_step(&mut f, t, &y, &fy, t1 - t0);
        }
        let mut k = [SVector::<f64, N>::zeros(); tab::STAGES_EXTENDED];
        let mut first_step = 0.0;
        while t < t1 {
            if cancel() {
                return Err(OdeError::Cancelled { t });
            }
            let mut h = self.h.min(self.options.max_step);
            let mut rejected = false;
            let (t_new, y_new, f_new) = loop {
                if h < 10.0 * f64::EPSILON * t.abs().max(1e-300) {
                    return Err(OdeError::StepSizeUnderflow { t, h });
                }
                let mut t_new = t + h;
                // land exactly on the segment end rather than a hair before it
                if t_new >= t1 || t1 - t_new < 1e-9 * h {
                    t_new = t1;
                }
                let h_step = t_new - t;
                let y_new = self.rk_step(&mut f, t, &y, &fy, h_step, &mut k);
                let f_new = f.eval(t_new, &y_new);
                self.stats.rhs_evaluations += 1;
                k[tab::STAGES] = f_new;
                let err = self.error_norm(&k, h_step, &self.scale(&y, &y_new));
                if err.is_nan() || !all_finite(&y_new) {
                    return Err(OdeError::NotFinite { t });
                }
                if err < 1.0 {
                    let mut factor = if err == 0.0 { MAX_FACTOR } else { (SAFETY * inverse_eighth_root(err)).min(MAX_FACTOR) };
                    if rejected {
                        factor = factor.min(1.0);
                    }
                    self.h = h_step.max(h) * factor;
                    self.stats.accepted_steps += 1;
                    if first_step == 0.0 {
                        first_step = h_step;
                    }
                    break (t_new, y_new, f_new);
                }
                h *= (SAFETY * inverse_eighth_root(err)).max(MIN_FACTOR);
                rejected = true;
                self.stats.rejected_steps += 1;
            };
            if self.stats.accepted_steps > self.options.max_steps {
                return Err(OdeError::TooManySteps { t, steps: self.options.max_steps });
            }
            events(t_new, &y_new, &mut g_new[..n_events]);
            // a step with events gets a dense output, grazes looked for inside it, unless the
            // events are clearly far (no sample needing it either)
            let sampled = wants_dense(t, t_new);
            let clear = n_events > 0
                && !sampled
                && clear_of_events(t, &y, &fy, t_new, &y_new, &f_new, &g_old[..n_events], &g_new[..n_events], &mut events);
            if !clear && (n_events > 0 || sampled) {
                let dense = self.dense(&mut f, t, t_new, &y, &y_new, &fy, &f_new, &mut k);
                if let Some(end) = report_step(&dense, &g_old[..n_events], &g_new[..n_events], &mut events, &mut on_step, first_step) {
                    return Ok(end);
                }
            }
            t = t_new;
            y = y_new;
            fy = f_new;
            g_old = g_new;
        }
        Ok(SegmentEnd { t, y, event: None, first_step })
    }

}

/// err^(-1/8) by three square roots (the controller's exponent), cheaper than powf.
#[inline]
fn inverse_eighth_root(err: f64) -> f64 {
    1.0 / err.sqrt().sqrt().sqrt()
}

pub(crate) fn rms<const N: usize>(v: &SVector<f64, N>) -> f64 {
    (v.norm_squared() / N as f64).sqrt()
}

pub(crate) fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::SegmentSolver;

    fn opts<const N: usize>(rtol: f64, atol: f64) -> Options<N> {
        Options { rtol, atol: SVector::<f64, N>::repeat(atol), max_step: f64::INFINITY, max_steps: 10_000_000 }
    }

    #[test]
    fn harmonic_oscillator_is_accurate_and_dense_output_is_7th_order() {
        let w = 2.0 * std::f64::consts::PI * 13.0;
        let mut s = Dop853::<2>::new(opts(1e-10, 1e-12));
        let mut max_err: f64 = 0.0;
        let end = s
            .integrate_segment(
                crate::ode::rhs(|_, y| SVector::<f64, 2>::new(y[1], -w * w * y[0])),
                0.0,
                SVector::<f64, 2>::new(1.0, 0.0),
                1.0,
                0,
                |_, _, _| {},
                |_, _| true,
                |d| {
                    for j in 0..10 {
                        let t = d.start() + (d.end() - d.start()) * j as f64 / 10.0;
                        max_err = max_err.max((d.eval(t)[0] - (w * t).cos()).abs());
                    }
                },
                &|| false,
            )
            .unwrap();
        assert!((end.y[0] - w.cos()).abs() < 1e-8, "{}", end.y[0] - w.cos());
        assert!(max_err < 1e-8, "dense error {max_err}");
    }

    #[test]
    fn event_is_located_on_the_dense_output() {
        // y' = 1: crosses 0.3 at t = 0.3
        let mut s = Dop853::<1>::new(opts(1e-10, 1e-12));
        let end = s
            .integrate_segment(
                crate::ode::rhs(|_, _| SVector::<f64, 1>::new(1.0)),
                0.0,
                SVector::<f64, 1>::new(0.0),
                1.0,
                1,
                |_, y, g| g[0] = y[0] - 0.3,
                |_, _| false,
                |_| {},
                &|| false,
            )
            .unwrap();
        assert_eq!(end.event, Some(0));
        assert!((end.t - 0.3).abs() < 1e-14 && (end.y[0] - 0.3).abs() < 1e-14);
    }

    #[test]
    fn nan_is_an_error() {
        let mut s = Dop853::<1>::new(opts(1e-8, 1e-10));
        let r = s.integrate_segment(crate::ode::rhs(|t, _| SVector::<f64, 1>::new(if t > 0.5 { f64::NAN } else { 1.0 })), 0.0, SVector::<f64, 1>::new(0.0), 1.0, 0, |_, _, _| {}, |_, _| false, |_| {}, &|| false);
        assert!(matches!(r, Err(OdeError::NotFinite { .. })));
    }
}
