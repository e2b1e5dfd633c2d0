//! The not-a-knot cubic spline (de Boor, A Practical Guide to Splines, ch. IV): the shaft
//! angle through tachometer pulses (order tracking) and the speed through an STFT ridge.

/// A not-a-knot cubic spline y(t) (the `scipy.interpolate.CubicSpline` default; a parabola
/// through three points), stored as the second derivatives at the knots.
#[derive(Debug, Clone)]
pub struct Spline {
    t: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
}

impl Spline {
    /// Through (t[i], y[i]), t strictly increasing, at least 3 knots (checked by the caller).
    pub fn not_a_knot(t: &[f64], y: &[f64]) -> Spline {
        let n = t.len();
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let mut m = vec![0.0; n];
        if n == 3 {
            let c = 6.0 * (d[1] - d[0]) / (3.0 * (h[0] + h[1]));
            m.fill(c);
            return Spline { t: t.to_vec(), y: y.to_vec(), m };
        }
        // interior rows h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] = 6 (d[i] - d[i-1]),
        // i = 1..n-2, with M[0] and M[n-1] eliminated by the not-a-knot conditions (a continuous
        // third derivative at t[1] and t[n-2]); the reduced system stays diagonally dominant.
        let k = n - 2;
        let (mut lo, mut di, mut up, mut rhs) = (vec![0.0; k], vec![0.0; k], vec![0.0; k], vec![0.0; k]);
        for r in 0..k {
            let i = r + 1;
            lo[r] = h[i - 1];
            di[r] = 2.0 * (h[i - 1] + h[i]);
            up[r] = h[i];
            rhs[r] = 6.0 * (d[i] - d[i - 1]);
        }
        // M0 = ((h0 + h1) M1 - h0 M2) / h1
        di[0] += h[0] * (h[0] + h[1]) / h[1];
        up[0] -= h[0] * h[0] / h[1];
        // M[n-1] = ((h[n-3] + h[n-2]) M[n-2] - h[n-2] M[n-3]) / h[n-3]
        let (a, b) = (h[n - 3], h[n - 2]);
        di[k - 1] += b * (a + b) / a;
        lo[k - 1] -= b * b / a;
        // Thomas algorithm
        for r in 1..k {
            let w = lo[r] / di[r - 1];
            di[r] -= w * up[r - 1];
            rhs[r] -= w * rhs[r - 1];
        }
        m[k] = rhs[k - 1] / di[k - 1];
        for r in (0..k - 1).rev() {
            m[r + 1] = (rhs[r] - up[r] * m[r + 2]) / di[r];
        }
        m[0] = ((h[0] + h[1]) * m[1] - h[0] * m[2]) / h[1];
        m[n - 1] = ((a + b) * m[n - 2] - b * m[n - 3]) / a;
        Spline { t: t.to_vec(), y: y.to_vec(), m }
    }

    /// (y, dy/dt) at `s`; outside the knots the end pieces are extended. `seg` is a hint (the
    /// piece of the previous call) for monotone sweeps.
    pub fn eval(&self, s: f64, seg: &mut usize) -> (f64, f64) {
        let n = self.t.len();
        while *seg + 2 < n && s > self.t[*seg + 1] {
            *seg += 1;
        }
        while *seg > 0 && s < self.t[*seg] {
            *seg -= 1;
        }
        let i = *seg;
        let h = self.t[i + 1] - self.t[i];
        let (a, b) = (self.t[i + 1] - s, s - self.t[i]);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let y = (m0 * a * a * a + m1 * b * b * b) / (6.0 * h) + (self.y[i] / h - m0 * h / 6.0) * a + (self.y[i + 1] / h - m1 * h / 6.0) * b;
        let dy = (-m0 * a * a + m1 * b * b) / (2.0 * h) + (self.y[i + 1] - self.y[i]) / h - (m1 - m0) * h / 6.0;
        (y, dy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spline_reproduces_a_cubic_and_a_parabola_through_three_points() {
        let t = [0.0, 0.3, 0.7, 1.2, 2.0, 2.1];
        let f = |s: f64| 1.0 + 2.0 * s - 0.5 * s * s + 0.25 * s * s * s;
        let y: Vec<f64> = t.iter().map(|s| f(*s)).collect();
        let sp = Spline::not_a_knot(&t, &y);
        let mut seg = 0;
        for s in [0.1, 0.5, 1.0, 1.9, 2.05] {
            let (v, dv) = sp.eval(s, &mut seg);
            assert!((v - f(s)).abs() < 1e-12 && (dv - (2.0 - s + 0.75 * s * s)).abs() < 1e-11, "{s}");
        }
        let sp = Spline::not_a_knot(&[0.0, 1.0, 3.0], &[0.0, 1.0, 9.0]);
        assert!((sp.eval(2.0, &mut 0).0 - 4.0).abs() < 1e-12);
    }
}
