//! A counter-based random generator for reproducible draws (docs/manufacturing_errors.md §3):
//! 64 random bits as a pure function of (seed, gear, quantity, index), uniforms, and standard
//! normals by the inverse CDF.
//!
//! No stream state: adding a quantity or an index never shifts another's value, and the same
//! key gives the same bits on every platform (integer hashing, IEEE arithmetic in a fixed
//! order, and a logarithm of our own rather than the platform's).

use std::f64::consts::SQRT_2;

// ---- generator (docs §3.1) ---------------------------------------------------------------

/// The Weyl increment of SplitMix64 (Steele, Lea & Flood 2014): 2^64 / golden ratio, odd.
const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function (Stafford's "mix13" variant of the MurmurHash3 finaliser).
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Output `n` (from 0) of the SplitMix64 sequence whose state starts at `key`.
fn splitmix(key: u64, n: u64) -> u64 {
    mix64(key.wrapping_add(GOLDEN.wrapping_mul(n.wrapping_add(1))))
}

/// Identifiers of the drawn quantities: each is its own stream, so the numbers are part of
/// the format (changing one changes every table drawn with it; new quantities take new ids).
pub mod quantity {
    /// The slope's machine setting u_g, one per gear (index 0).
    pub const SLOPE_SETTING: u64 = 0;
    pub const SLOPE: u64 = 1;
    pub const FORM: u64 = 2;
    pub const FORM_PHASE: u64 = 3;
    pub const PITCH: u64 = 4;
    /// The eccentricity's fraction of F_r/2 (index 0).
    pub const RUNOUT: u64 = 5;
    pub const RUNOUT_PHASE: u64 = 6;
}

/// 64 random bits for draw `index` of `quantity` of gear `gear` under `seed`: each level's
/// key is an output of the level above (seed -> gear -> quantity -> index).
pub fn random_bits(seed: u64, gear: u64, quantity: u64, index: u64) -> u64 {
    splitmix(splitmix(splitmix(seed, gear), quantity), index)
}

const TWO_POW_M52: f64 = f64::EPSILON;
const TWO_POW_M53: f64 = f64::EPSILON / 2.0;
const LOW52: u64 = (1 << 52) - 1;

/// A uniform on [0, 1) from the top 53 bits, k 2^-53 (exact).
pub fn uniform(bits: u64) -> f64 {
    (bits >> 11) as f64 * TWO_POW_M53
}

/// A standard normal: the top bit is the sign and the next 52 bits give the lower-tail
/// probability p = (k + 1/2) 2^-53 in (0, 1/2) (exact), so the variate is symmetric to the
/// last bit and the tail keeps its full precision (no 1 - u).
pub fn normal(bits: u64) -> f64 {
    let p = (((bits >> 11) & LOW52) as f64 + 0.5) * TWO_POW_M53;
    signed(bits, lower_quantile(p))
}

/// Phi(-3), the double nearest 0.00134989803163009452665... (docs §3.2).
pub const PHI_MINUS_3: f64 = 0.0013498980316300946;

/// A standard normal truncated to |z| <= 3, by the inverse CDF on the truncated range (one
/// variate per draw, no redraw): p = Phi(-3) + (k + 1/2) 2^-52 (1/2 - Phi(-3)).
pub fn truncated_normal(bits: u64) -> f64 {
    let v = (((bits >> 11) & LOW52) as f64 + 0.5) * TWO_POW_M52;
    let p = PHI_MINUS_3 + v * (0.5 - PHI_MINUS_3);
    // the quantile's own 1e-16 error could step past -3 at the end of the range
    signed(bits, lower_quantile(p).max(-3.0))
}

fn signed(bits: u64, z: f64) -> f64 {
    if bits >> 63 == 1 { -z } else { z }
}

// ---- inverse normal CDF: Wichura, AS 241 (PPND16), Appl. Statist. 37 (1988) 477-484 --------

/// Coefficients from the constant term up; the denominators' constant term is 1.
const AS241_A: [f64; 8] = [
    3.3871328727963666080e0, 1.3314166789178437745e2, 1.9715909503065514427e3, 1.3731693765509461125e4,
    4.5921953931549871457e4, 6.7265770927008700853e4, 3.3430575583588128105e4, 2.5090809287301226727e3,
];
const AS241_B: [f64; 8] = [
    1.0, 4.2313330701600911252e1, 6.8718700749205790830e2, 5.3941960214247511077e3,
    2.1213794301586595867e4, 3.9307895800092710610e4, 2.8729085735721942674e4, 5.2264952788528545610e3,
];
const AS241_C: [f64; 8] = [
    1.42343711074968357734e0, 4.63033784615654529590e0, 5.76949722146069140550e0, 3.64784832476320460504e0,
    1.27045825245236838258e0, 2.41780725177450611770e-1, 2.27238449892691845833e-2, 7.74545014278341407640e-4,
];
const AS241_D: [f64; 8] = [
    1.0, 2.05319162663775882187e0, 1.67638483018380384940e0, 6.89767334985100004550e-1,
    1.48103976427480074590e-1, 1.51986665636164571966e-2, 5.47593808499534494600e-4, 1.05075007164441684324e-9,
];
const AS241_E: [f64; 8] = [
    6.65790464350110377720e0, 5.46378491116411436990e0, 1.78482653991729133580e0, 2.96560571828504891230e-1,
    2.65321895265761230930e-2, 1.24266094738807843860e-3, 2.71155556874348757815e-5, 2.01033439929228813265e-7,
];
const AS241_F: [f64; 8] = [
    1.0, 5.99832206555887937690e-1, 1.36929880922735805310e-1, 1.48753612908506148525e-2,
    7.86869131145613259100e-4, 1.84631831751005468180e-5, 1.42151175831644588870e-7, 2.04426310338993978564e-15,
];

/// Horner from the highest coefficient down: the order the test reference repeats.
fn horner(c: &[f64; 8], x: f64) -> f64 {
    c[..7].iter().rev().fold(c[7], |acc, &k| acc * x + k)
}

/// Phi^-1(p) for 0 < p <= 1/2 (so <= 0), relative error about 1e-16.
pub fn lower_quantile(p: f64) -> f64 {
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        return q * horner(&AS241_A, r) / horner(&AS241_B, r);
    }
    let r = (-ln(p)).sqrt();
    if r <= 5.0 {
        let r = r - 1.6;
        -(horner(&AS241_C, r) / horner(&AS241_D, r))
    } else {
        let r = r - 5.0;
        -(horner(&AS241_E, r) / horner(&AS241_F, r))
    }
}

// ---- a correctly rounded natural logarithm (docs §3.2) -------------------------------------
//
// Platform logarithms differ in the last bit, and so does the `libm` crate from a correctly
// rounded one (2.6 % of the tail arguments drawn here), so neither could be matched by an
// independent reference. This one is evaluated in double-double arithmetic (about 2^-100
// relative) and rounded once: the result is the double nearest ln x, which any exact
// arithmetic (Python's decimal, mpmath) reproduces.

type Dd = (f64, f64);

/// a + b exactly as hi + lo (Knuth).
fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// a + b exactly, given |a| >= |b| (Dekker).
fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    (s, b - (s - a))
}

/// a b exactly as hi + lo, by Dekker's splitting (no reliance on a fused multiply-add).
fn two_prod(a: f64, b: f64) -> Dd {
    let split = |x: f64| {
        let c = 134_217_729.0 * x; // 2^27 + 1
        let hi = c - (c - x);
        (hi, x - hi)
    };
    let p = a * b;
    let ((ah, al), (bh, bl)) = (split(a), split(b));
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

fn dd_add(x: Dd, y: Dd) -> Dd {
    let (s, e) = two_sum(x.0, y.0);
    let (t, f) = two_sum(x.1, y.1);
    let (s, e) = quick_two_sum(s, e + t);
    quick_two_sum(s, e + f)
}

fn dd_mul(x: Dd, y: Dd) -> Dd {
    let (p, e) = two_prod(x.0, y.0);
    quick_two_sum(p, e + (x.0 * y.1 + x.1 * y.0))
}

fn dd_div(x: Dd, y: Dd) -> Dd {
    // three quotient digits, each from the remainder left by the previous ones
    let q1 = x.0 / y.0;
    let r = dd_add(x, dd_mul(y, (-q1, 0.0)));
    let q2 = r.0 / y.0;
    let r = dd_add(r, dd_mul(y, (-q2, 0.0)));
    let q3 = r.0 / y.0;
    dd_add(quick_two_sum(q1, q2), (q3, 0.0))
}

/// ln 2 as a double-double.
const LN2: Dd = (0.6931471805599453, 2.3190468138462996e-17);

/// The natural logarithm of a positive normal double, correctly rounded (but for arguments
/// within 2^-100 of a rounding boundary, none of which a test has met).
pub fn ln(x: f64) -> f64 {
    debug_assert!(x.is_normal() && x > 0.0, "ln({x})");
    // x = 2^e m with m in (sqrt(1/2), sqrt(2)]
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & LOW52) | (1023 << 52));
    if m > SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    // ln m = 2 atanh(s), s = (m - 1)/(m + 1), |s| <= 0.1716; m - 1 is exact (Sterbenz)
    let s = dd_div((m - 1.0, 0.0), two_sum(m, 1.0));
    let s2 = dd_mul(s, s);
    // sum of s^2n / (2n + 1) for n = 0..=22: s^2 <= 0.0295, so the first term left out is below 2^-106
    let term = |n: u32| dd_div((1.0, 0.0), ((2 * n + 1) as f64, 0.0));
    let mut series = term(22);
    for n in (0..22).rev() {
        series = dd_add(dd_mul(series, s2), term(n));
    }
    let ln_m = dd_mul(dd_mul(s, series), (2.0, 0.0));
    let e = e as f64;
    let e_ln2 = dd_add(two_prod(e, LN2.0), (e * LN2.1, 0.0));
    let (hi, lo) = dd_add(e_ln2, ln_m);
    hi + lo
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn splitmix_gives_its_published_sequence() {
        // SplitMix64 seeded with 0: the reference implementation's first three outputs
        assert_eq!([splitmix(0, 0), splitmix(0, 1), splitmix(0, 2)], [0xE220_A839_7B1D_CDAF, 0x6E78_9E6A_A1B9_65F4, 0x06C4_5D18_8009_454F]);
        assert_ne!(random_bits(0, 0, quantity::SLOPE, 0), random_bits(0, 1, quantity::SLOPE, 0));
        assert_ne!(random_bits(0, 0, quantity::SLOPE, 0), random_bits(0, 0, quantity::FORM, 0));
    }

    #[test]
    fn uniforms_and_normals_at_the_ends_of_their_bits() {
        assert_eq!(uniform(0), 0.0);
        assert_eq!(uniform(u64::MAX), 1.0 - TWO_POW_M53);
        let tail = normal(0); // p = 2^-54
        assert!(tail < -8.0 && tail > -8.3, "{tail}");
        assert_eq!(normal(1 << 63), -tail);
        for bits in [0, u64::MAX, 1 << 63, (1 << 63) - 1, 0x1234_5678_9ABC_DEF0] {
            assert_eq!(normal(bits), -normal(bits ^ (1 << 63)));
            let t = truncated_normal(bits);
            assert!(t.abs() <= 3.0, "{t}");
        }
        assert!(truncated_normal(0) < -2.999_999);
        assert!(truncated_normal((1 << 63) - 1).abs() < 1e-15);
    }

    #[test]
    fn ln_agrees_with_an_independent_libm_to_one_ulp() {
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(2.0), LN2.0);
        assert_eq!(ln(0.5), -LN2.0);
        let mut worst = 0;
        for k in 0..20_000u64 {
            let x = f64::from_bits(random_bits(1, 2, 3, k) >> 2 | 0x0010_0000_0000_0000);
            worst = worst.max(ulps(ln(x), libm::log(x)));
        }
        // libm's log is within 1 ulp of ln x, ours within half an ulp
        assert!(worst <= 1, "{worst} ulps");
    }

    #[test]
    fn the_quantile_inverts_the_normal_cdf() {
        // erfc(x) at the rounded x = 3/sqrt(2): its error moves erfc by x |erfc'(x)| u, plus
        // erfc's own few ulps
        let x = 3.0 / SQRT_2;
        let slack = x * 2.0 / std::f64::consts::PI.sqrt() * (-x * x).exp() * TWO_POW_M53 + 4.0 * TWO_POW_M53 * PHI_MINUS_3;
        assert!((PHI_MINUS_3 - 0.5 * libm::erfc(x)).abs() <= slack);
        for k in 0..2_000u64 {
            // random p over (0, 1/2), and p from 1/2 down to 1e-250 (the far tail, r > 5)
            let p = if k % 2 == 0 { (((random_bits(9, 0, 0, k) >> 11) & LOW52) as f64 + 0.5) * TWO_POW_M53 } else { 0.5 * 10f64.powf(-0.125 * k as f64) };
            let z = lower_quantile(p);
            let back = 0.5 * libm::erfc(-z / SQRT_2);
            // AS241 gives z to ~1e-16 relative and -z/sqrt(2) rounds once; in the tail Phi turns
            // a relative error d of z into z^2 d of p; erfc adds its own few ulps
            assert!(((back - p) / p).abs() <= (z * z + 1.0) * 4.0 * f64::EPSILON, "p {p} z {z} back {back}");
        }
    }
}
