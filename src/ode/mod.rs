//! Ordinary differential equation solvers for small fixed-size systems, integrating one
//! smooth segment at a time (the caller stops them at every known discontinuity).
pub mod dop853;
mod dop853_stages;
mod dop853_tableau;
pub mod radau;

use nalgebra::SVector;

/// A right-hand side y' = f(t, y). Every closure `FnMut(t, &y) -> y'` is one; a type of its
/// own can mark `eval` `#[inline(always)]`, so that it is compiled into the integrator's
/// step loop (and into its AVX2 build, simulate.rs) rather than called 13 times a step.
pub trait Rhs<const N: usize> {
    fn eval(&mut self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
}

impl<const N: usize, F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>> Rhs<N> for F {
    #[inline(always)]
    fn eval(&mut self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        self(t, y)
    }
}

/// A closure as a right-hand side: passing it through here gives it the signature that
/// `impl Rhs<N>` alone cannot infer (`rhs(|t, y| ...)`).
pub fn rhs<const N: usize, F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(f: F) -> F {
    f
}

/// A solver that integrates one smooth segment [t0, t1] at a time.
pub trait SegmentSolver<const N: usize> {
    /// Integrates from y0 at t0 to t1 (or to the first sign change of an event function).
    /// `wants_dense(t_old, t_new)` says whether `on_step` needs a step's dense output;
    /// `events(t, y, out)` fills the event-function values; `cancel` is polled per step.
    #[allow(clippy::too_many_arguments)]
    fn integrate_segment(
        &mut self,
        f: impl Rhs<N>,
        t0: f64,
        y0: SVector<f64, N>,
        t1: f64,
        n_events: usize,
        events: impl FnMut(f64, &SVector<f64, N>, &mut [f64]),
        wants_dense: impl Fn(f64, f64) -> bool,
        on_step: impl FnMut(&dyn Dense<N>),
        cancel: &dyn Fn() -> bool,
    ) -> Result<SegmentEnd<N>, OdeError>;

    fn stats(&self) -> Stats;

    /// The step size the next step will try.
    fn step_size(&self) -> f64;

    /// Sets the step size to try next (a caller that knows the problem repeats itself).
    fn set_step_size(&mut self, h: f64);
}

/// A step's continuous extension (dense output).
pub trait Dense<const N: usize> {
    /// Start of the step.
    fn start(&self) -> f64;
    /// End of the interval it is reported for (the step end, or an event).
    fn end(&self) -> f64;
    /// The interpolated state at `t` in [start, end].
    fn eval(&self, t: f64) -> SVector<f64, N>;
}

/// Why an integration failed. The message (Display) is what `gearsim.errors.SolverError`
/// shows, so it names the time reached and, for a limit, the limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OdeError {
    /// The step size fell below the round-off limit at time `t`.
    #[error("step size underflow (h = {h:.3e} s) at t = {t:.9} s")]
    StepSizeUnderflow { t: f64, h: f64 },
    /// More than the allowed number of steps.
    #[error("step limit of {steps} steps reached at t = {t:.9} s")]
    TooManySteps { t: f64, steps: u64 },
    /// The right-hand side or the state became NaN or infinite at time `t`.
    #[error("the state became NaN or infinite at t = {t:.9} s")]
    NotFinite { t: f64 },
    /// Stopped from outside (Ctrl-C).
    #[error("cancelled at t = {t:.9} s")]
    Cancelled { t: f64 },
}

impl OdeError {
    /// The time the integration reached (s).
    pub fn time(&self) -> f64 {
        match *self {
            OdeError::StepSizeUnderflow { t, .. } | OdeError::TooManySteps { t, .. } | OdeError::NotFinite { t } | OdeError::Cancelled { t } => t,
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub struct Options<const N: usize> {
    pub rtol: f64,
    pub atol: SVector<f64, N>,
    /// Largest step (s); infinity for none.
    pub max_step: f64,
    /// Total step budget over all segments.
    pub max_steps: u64,
}

/// Work counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    pub rhs_evaluations: u64,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
}

/// How a segment ended.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentEnd<const N: usize> {
    pub t: f64,
    pub y: SVector<f64, N>,
    /// Index of the event function that fired, if the segment stopped at an event.
    pub event: Option<usize>,
    /// Size of the segment's first accepted step (0 if none).
    pub first_step: f64,
}

/// A dense output reported as ending earlier (at an event); values are unchanged.
struct EndingAt<'a, const N: usize> {
    inner: &'a dyn Dense<N>,
    end: f64,
}

impl<const N: usize> Dense<N> for EndingAt<'_, N> {
    fn start(&self) -> f64 {
        self.inner.start()
    }
    fn end(&self) -> f64 {
        self.end
    }
    fn eval(&self, t: f64) -> SVector<f64, N> {
        self.inner.eval(t)
    }
}

/// Hands an accepted step's dense output to the caller, stopping at the first event in it:
/// Some(the segment end) when an event fired, None otherwise.
pub(crate) fn report_step<const N: usize>(
    dense: &dyn Dense<N>,
    g_old: &[f64],
    g_new: &[f64],
    events: &mut impl FnMut(f64, &SVector<f64, N>, &mut [f64]),
    on_step: &mut impl FnMut(&dyn Dense<N>),
    first_step: f64,
) -> Option<SegmentEnd<N>> {
    let n = g_old.len();
    if let Some((i, te)) = first_event(dense, g_old, g_new, events, n) {
        on_step(&EndingAt { inner: dense, end: te });
        return Some(SegmentEnd { t: te, y: dense.eval(te), event: Some(i), first_step });
    }
    on_step(dense);
    None
}

/// Interior points per step at which event functions are also checked, so that a graze
/// (the function dips across zero and back within one step) is not missed by the step-end
/// sign test alone.
const EVENT_SUBDIVISIONS: usize = 4;

/// Most event functions one segment watches (two per load-carrying strip, six strips:
/// `dynamics::model::MAX_ELEMENTS`).
pub const MAX_EVENTS: usize = 12;

/// Whether no event function can cross zero within the step [t0, t1], judged without the
/// step's dense output (three more stages): every function, evaluated at the step ends and
/// at the interior check points of `first_event` on the cubic Hermite interpolant of the
/// states (y, f at both ends, free), keeps one sign and stays farther from 0 than a tenth of
/// its variation over the step. The cubic's error is about (omega h)^4 / 384 of an
/// oscillation's amplitude, 0.3 % at omega h = 1, where the variation is of the order of the
/// amplitude; an 8th-order step at the tolerances used is shorter, so the margin is many
/// times the interpolation error. Any doubt (a value near 0, a function just restarted on
/// its surface) sends the step to the exact search.
#[allow(clippy::too_many_arguments)]
pub(crate) fn clear_of_events<const N: usize>(
    t0: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    t1: f64,
    y1: &SVector<f64, N>,
    f1: &SVector<f64, N>,
    g_old: &[f64],
    g_new: &[f64],
    events: &mut impl FnMut(f64, &SVector<f64, N>, &mut [f64]),
) -> bool {
    let n = g_old.len();
    let h = t1 - t0;
    let mut lo = [0.0; MAX_EVENTS];
    let mut hi = [0.0; MAX_EVENTS];
    for i in 0..n {
        if g_old[i] == 0.0 || g_new[i] == 0.0 || g_old[i].signum() != g_new[i].signum() {
            return false;
        }
        lo[i] = g_old[i].min(g_new[i]);
        hi[i] = g_old[i].max(g_new[i]);
    }
    let mut g = [0.0; MAX_EVENTS];
    for k in 1..EVENT_SUBDIVISIONS {
        let th = k as f64 / EVENT_SUBDIVISIONS as f64;
        // cubic Hermite basis on [0, 1]
        let (th2, th3) = (th * th, th * th * th);
        let (a0, a1) = (2.0 * th3 - 3.0 * th2 + 1.0, -2.0 * th3 + 3.0 * th2);
        let (b0, b1) = ((th3 - 2.0 * th2 + th) * h, (th3 - th2) * h);
        let y = y0 * a0 + y1 * a1 + f0 * b0 + f1 * b1;
        events(t0 + h * th, &y, &mut g[..n]);
        for i in 0..n {
            if g[i] == 0.0 || g[i].signum() != g_old[i].signum() {
                return false;
            }
            lo[i] = lo[i].min(g[i]);
            hi[i] = hi[i].max(g[i]);
        }
    }
    (0..n).all(|i| {
        let margin = 0.1 * (hi[i] - lo[i]);
        lo[i] > margin || hi[i] < -margin
    })
}

/// The earliest root of any event function that changes sign over the step (at its ends or
/// between the interior check points), found by the Illinois variant of regula falsi on the
/// dense output. A function whose start value is 0 (a restart on its surface) is not
/// checked on the first sub-interval.
pub(crate) fn first_event<const N: usize>(
    dense: &dyn Dense<N>,
    g_old: &[f64],
    g_new: &[f64],
    events: &mut impl FnMut(f64, &SVector<f64, N>, &mut [f64]),
    n: usize,
) -> Option<(usize, f64)> {
    if n == 0 {
        return None;
    }
    let (t0, t1) = (dense.start(), dense.end());
    let mut times = [0.0; EVENT_SUBDIVISIONS + 1];
    let mut values = [[0.0; MAX_EVENTS]; EVENT_SUBDIVISIONS + 1];
    for k in 0..=EVENT_SUBDIVISIONS {
        times[k] = t0 + (t1 - t0) * k as f64 / EVENT_SUBDIVISIONS as f64;
    }
    values[0][..n].copy_from_slice(&g_old[..n]);
    values[EVENT_SUBDIVISIONS][..n].copy_from_slice(&g_new[..n]);
    for k in 1..EVENT_SUBDIVISIONS {
        events(times[k], &dense.eval(times[k]), &mut values[k][..n]);
    }
    let mut best: Option<(usize, f64)> = None;
    let mut buf = [0.0; MAX_EVENTS];
    for i in 0..n {
        let Some(k) = (0..EVENT_SUBDIVISIONS).find(|&k| {
            let (ga, gb) = (values[k][i], values[k + 1][i]);
            ga != 0.0 && gb != 0.0 && ga.signum() != gb.signum() || (k > 0 && ga == 0.0 && gb != 0.0 && values[k - 1][i].signum() != gb.signum())
        }) else {
            continue;
        };
        if best.is_some_and(|(_, tb)| times[k] >= tb) {
            continue;
        }
        let (mut a, mut b) = (times[k], times[k + 1]);
        let (mut ga, mut gb) = (values[k][i], values[k + 1][i]);
        let mut side = 0i8;
        for _ in 0..100 {
            let c = if gb != ga { (a * gb - b * ga) / (gb - ga) } else { 0.5 * (a + b) };
            events(c, &dense.eval(c), &mut buf[..n]);
            let gc = buf[i];
            if gc == 0.0 {
                b = c;
                break;
            }
            if (b - a).abs() < 4.0 * f64::EPSILON * b.abs().max(1e-300) {
                // b is the end whose sign is the new one: restart there
                break;
            }
            if gc.signum() == gb.signum() {
                b = c;
                gb = gc;
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            } else {
                a = c;
                ga = gc;
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            }
        }
        if best.is_none_or(|(_, tb)| b < tb) {
            best = Some((i, b));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::OdeError;

    #[test]
    fn messages_name_the_time_and_the_limit() {
        let cases = [
            (OdeError::StepSizeUnderflow { t: 0.5, h: 1.25e-17 }, "step size underflow (h = 1.250e-17 s) at t = 0.500000000 s"),
            (OdeError::TooManySteps { t: 0.125, steps: 50 }, "step limit of 50 steps reached at t = 0.125000000 s"),
            (OdeError::NotFinite { t: 1.0 }, "the state became NaN or infinite at t = 1.000000000 s"),
            (OdeError::Cancelled { t: 2.0 }, "cancelled at t = 2.000000000 s"),
        ];
        for (e, msg) in cases {
            assert_eq!(e.to_string(), msg);
        }
        assert_eq!(OdeError::TooManySteps { t: 0.125, steps: 50 }.time(), 0.125);
    }
}
