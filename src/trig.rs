//! sin and cos together for the right-hand side's sinusoids (profile form, runout, imposed
//! transmission error), evaluated a few times per stage.
//!
//! The reduction is Cody and Waite's (1980): x = k pi/2 + r with pi/2 split in three parts,
//! the first two of 33 significant bits, so that k p1 and k p2 are exact for |k| < 2^20;
//! then sin r and cos r by their Taylor series on |r| <= pi/4, to the term whose remainder
//! is below half an ulp (r^17 / 17! = 4.6e-17 for sin, r^18 / 18! = 1.9e-18 for cos at pi/4).
//! Only multiplications and additions, no fused multiply-add: the AVX2 and the baseline
//! builds of the right-hand side give the same bits, on every x86-64 CPU (libm's `sincos`
//! picks an FMA or a plain variant by CPU). Beyond |x| = 1e5 rad (a runout angle after
//! about 10 minutes at 1500 rpm) the library function takes over.

const P1: f64 = 1.5707963267341256;
const P2: f64 = 6.077100506303966e-11;
const P3: f64 = 2.0222662487959506e-21;
const TWO_OVER_PI: f64 = 0.6366197723675814;
/// Largest |x| reduced here: |k| < 2^17, well inside the exact range of k p1 and k p2.
const REDUCED: f64 = 1e5;

// (-1)^n / (2n + 1)! for n = 1..7 and (-1)^n / (2n)! for n = 2..8
const SIN: [f64; 7] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362880.0,
    -1.0 / 39916800.0,
    1.0 / 6227020800.0,
    -1.0 / 1307674368000.0,
];
const COS: [f64; 7] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40320.0,
    -1.0 / 3628800.0,
    1.0 / 479001600.0,
    -1.0 / 87178291200.0,
    1.0 / 20922789888000.0,
];

/// 1.5 2^52: adding and subtracting it rounds |y| < 2^51 to the nearest integer (ties to
/// even) with two additions (`f64::round` is a library call on baseline x86-64), and leaves
/// that integer modulo 4 in the low bits of the sum.
const SHIFTER: f64 = 6755399441055744.0;

/// (sin x, cos x) of four arguments at once, each within 2 ulps of the correctly rounded
/// values for |x| <= 1e5 (tested below against the library on a million arguments), the
/// library's beyond. Written lane by lane with no branch so that the compiler keeps the four
/// in one vector register where the CPU has one (the AVX2 build of the right-hand side).
#[inline(always)]
pub fn sin_cos4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    if !x.iter().all(|v| v.abs() <= REDUCED) {
        let mut out = ([0.0; 4], [0.0; 4]);
        for i in 0..4 {
            (out.0[i], out.1[i]) = x[i].sin_cos();
        }
        return out;
    }
    let mut s = [0.0; 4];
    let mut c = [0.0; 4];
    for i in 0..4 {
        (s[i], c[i]) = reduced(x[i]);
    }
    (s, c)
}

/// (sin x, cos x), as one lane of `sin_cos4`.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= REDUCED { reduced(x) } else { x.sin_cos() }
}

/// (sin x, cos x) for |x| <= 1e5, without a branch.
#[inline(always)]
fn reduced(x: f64) -> (f64, f64) {
    let shifted = x * TWO_OVER_PI + SHIFTER;
    let k = shifted - SHIFTER;
    let quadrant = shifted.to_bits() & 3;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let r2 = r * r;
    let mut ps = SIN[6];
    let mut pc = COS[6];
    for j in (0..6).rev() {
        ps = ps * r2 + SIN[j];
        pc = pc * r2 + COS[j];
    }
    let sr = r + r * r2 * ps;
    let cr = (1.0 - 0.5 * r2) + r2 * r2 * pc;
    // quadrant q: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s)
    let swap = quadrant & 1 == 1;
    let (a, b) = if swap { (cr, sr) } else { (sr, cr) };
    let sign_s = (quadrant >> 1) << 63;
    let sign_c = ((quadrant + 1) >> 1 & 1) << 63;
    (f64::from_bits(a.to_bits() ^ sign_s), f64::from_bits(b.to_bits() ^ sign_c))
}


#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// Distance in ulps between a and b (same sign assumed near; 0 for equal values).
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        (a - b).abs() / (f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE))
    }

    #[test]
    fn within_two_ulps_of_the_library() {
        // xorshift: a fixed, reproducible spread of magnitudes from 1e-8 to 1e5
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut worst: f64 = 0.0;
        for i in 0..1_000_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = (if i % 2 == 0 { 1.0 } else { -1.0 }) * 10f64.powf(-8.0 + 13.0 * u);
            let (s, c) = sin_cos(x);
            let (s_ref, c_ref) = x.sin_cos();
            // near a zero of sin or cos the relative distance is meaningless: compare there
            // against the function's scale, 1
            worst = worst.max(ulps(s, s_ref).min((s - s_ref).abs() / f64::EPSILON));
            worst = worst.max(ulps(c, c_ref).min((c - c_ref).abs() / f64::EPSILON));
        }
        // each of ours and the library's is within about 1 ulp of the exact value
        assert!(worst <= 2.0, "worst {worst} ulps");
    }

    #[test]
    fn quadrants_and_the_fallback() {
        for (x, s, c) in [(0.0, 0.0, 1.0), (std::f64::consts::FRAC_PI_2, 1.0, 0.0), (std::f64::consts::PI, 0.0, -1.0), (-std::f64::consts::FRAC_PI_2, -1.0, 0.0)] {
            let (a, b) = sin_cos(x);
            assert!((a - s).abs() < 1e-15 && (b - c).abs() < 1e-15, "{x}: {a} {b}");
        }
        assert_eq!(sin_cos(1e7), 1e7f64.sin_cos());
        let (s4, c4) = super::sin_cos4([0.3, -2.0, 1e7, 40.0]);
        for (i, x) in [0.3f64, -2.0, 1e7, 40.0].into_iter().enumerate() {
            let (s, c) = if x.abs() > 1e5 { x.sin_cos() } else { sin_cos(x) };
            // one lane beyond the reduced range sends all four to the library
            assert!((s4[i] - s).abs() <= 2.0 * f64::EPSILON && (c4[i] - c).abs() <= 2.0 * f64::EPSILON, "{x}");
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
