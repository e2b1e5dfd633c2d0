//! Fast kurtogram (Antoni 2007, "Fast computation of the kurtogram for the detection of
//! transient faults", MSSP 21(1):108-124), docs/signal.md §15: the kurtosis of the complex
//! envelope in every cell of a 1/3-binary tree of quasi-analytic filters, and the decimated
//! envelope of any one cell.
//!
//! The tree follows Antoni's published filter bank: a 16th-order low-pass prototype p
//! (Hamming-windowed sinc, cut-off a fifth of the sampling rate, unit DC gain) shifted to
//! [0, 1/4] (h) and mirrored to [1/4, 1/2] (g) for the binary splits, a 24th-order one shifted
//! to the three thirds of [0, 1/2] for the ternary ones. Each split filters causally and keeps
//! every second (third) output; the high band is shifted back to [0, 1/2] by (-1)^(j+1), so a
//! node's children stay in frequency order.

use super::check_signal;
use crate::error::{GearError, Result};
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Shortest record per level: Antoni's code refuses a level above log2(N) - 7.
const SAMPLES_PER_LEVEL: u32 = 7;
/// Taps of the binary prototype and of the ternary one (orders 16 and 24).
const BINARY_TAPS: usize = 17;
const TERNARY_TAPS: usize = 25;

/// The kurtogram of a record: one row per level, `3 * 2^levels` columns, each cell of a row
/// repeated over the columns it spans.
#[derive(Debug, Clone, PartialEq)]
pub struct Kurtogram {
    /// The deepest binary level (the rows are 2 levels).
    pub levels: usize,
    /// Level of each row: 0, 1, log2(3), 2, 1 + log2(3), ..., levels.
    pub level: Vec<f64>,
    /// Row-major (rows, 3 * 2^levels) kurtosis, clipped at 0.
    pub kurtosis: Vec<f64>,
    pub columns: usize,
}

/// A Hamming-windowed sinc of `taps` taps and cut-off `cutoff` cycles per sample, scaled to
/// unit DC gain (MATLAB `fir1`, scipy `firwin`).
fn prototype(taps: usize, cutoff: f64) -> Vec<f64> {
    let mid = (taps - 1) as f64 / 2.0;
    let mut p: Vec<f64> = (0..taps)
        .map(|n| {
            let x = 2.0 * cutoff * (n as f64 - mid);
            let sinc = if x == 0.0 { 1.0 } else { (PI * x).sin() / (PI * x) };
            let w = 0.54 - 0.46 * (2.0 * PI * n as f64 / (taps - 1) as f64).cos();
            2.0 * cutoff * sinc * w
        })
        .collect();
    let sum: f64 = p.iter().sum();
    p.iter_mut().for_each(|v| *v /= sum);
    p
}

fn shifted(p: &[f64], cycles: f64) -> Vec<Complex64> {
    p.iter().enumerate().map(|(n, &v)| Complex64::from_polar(v, 2.0 * PI * cycles * n as f64)).collect()
}

/// The filter bank: h (band [0, 1/4]), g ([1/4, 1/2], 16 taps), and the ternary h1, h2, h3,
/// each stored reversed so that an output is a dot product with a contiguous input window.
struct Bank {
    h: Vec<Complex64>,
    g: Vec<Complex64>,
    thirds: [Vec<Complex64>; 3],
}

impl Bank {
    fn new() -> Bank {
        let h = shifted(&prototype(BINARY_TAPS, 0.2), 1.0 / 8.0);
        // g[m] = h[15 - m] (-1)^(m+1): h[16] is dropped (Antoni's code)
        let g: Vec<Complex64> = (0..BINARY_TAPS - 1).map(|m| h[BINARY_TAPS - 2 - m] * if m % 2 == 0 { -1.0 } else { 1.0 }).collect();
        let h1 = shifted(&prototype(TERNARY_TAPS, 0.4 / 3.0), 1.0 / 12.0);
        let turned = |cycles: f64| -> Vec<Complex64> {
            h1.iter().enumerate().map(|(n, &v)| v * Complex64::from_polar(1.0, 2.0 * PI * n as f64 * cycles)).collect()
        };
        let (h2, h3) = (turned(1.0 / 6.0), turned(1.0 / 3.0));
        let rev = |f: &[Complex64]| f.iter().rev().copied().collect::<Vec<_>>();
        Bank { h: rev(&h), g: rev(&g), thirds: [rev(&h1), rev(&h2), rev(&h3)] }
    }
}

/// Causal FIR filtering of `x` by the filter whose taps reversed are `rev`, keeping outputs
/// `first`, `first + step`, ... (the oldest sample of each window first: no bounds checks
/// in the inner loop).
fn filter_decimate(x: &[Complex64], rev: &[Complex64], first: usize, step: usize) -> Vec<Complex64> {
    let t = rev.len();
    let mut out = Vec::with_capacity(x.len().saturating_sub(first).div_ceil(step));
    let mut m = first;
    while m < x.len() {
        let window = &x[(m + 1).saturating_sub(t)..=m];
        let taps = &rev[t - window.len()..];
        let (mut re, mut im) = (0.0, 0.0);
        for (a, b) in window.iter().zip(taps) {
            re += a.re * b.re - a.im * b.im;
            im += a.re * b.im + a.im * b.re;
        }
        out.push(Complex64::new(re, im));
        m += step;
    }
    out
}

/// One binary child of a node: the low band a = (h * s)[1::2], or the high band
/// d = (g * s)[1::2] (-1)^(j+1).
fn half(s: &[Complex64], bank: &Bank, high: bool) -> Vec<Complex64> {
    if !high {
        return filter_decimate(s, &bank.h, 1, 2);
    }
    let mut d = filter_decimate(s, &bank.g, 1, 2);
    d.iter_mut().step_by(2).for_each(|v| *v = -*v);
    d
}

fn third(s: &[Complex64], bank: &Bank, k: usize) -> Vec<Complex64> {
    filter_decimate(s, &bank.thirds[k], 2, 3)
}

/// The root of the tree: the record less its mean, as complex samples.
fn centred(x: &[f64]) -> Vec<Complex64> {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    x.iter().map(|&v| Complex64::new(v - mean, 0.0)).collect()
}

/// E|c|^4 / (E|c|^2)^2 - 2 of a complex node after the filter's start-up samples (`skip`)
/// and its mean are removed; 0 for a node without energy or too short.
fn kurtosis(c: &[Complex64], skip: usize, real: bool) -> f64 {
    let c = if c.len() > skip { &c[skip..] } else { &[][..] };
    if c.is_empty() || c.iter().all(|v| *v == Complex64::new(0.0, 0.0)) {
        return 0.0;
    }
    let n = c.len() as f64;
    let mean = c.iter().sum::<Complex64>() / n;
    let (mut e2, mut e4) = (0.0, 0.0);
    for v in c {
        let p = (*v - mean).norm_sqr();
        e2 += p;
        e4 += p * p;
    }
    let (e2, e4) = (e2 / n, e4 / n);
    if e2 < f64::EPSILON {
        return 0.0;
    }
    e4 / (e2 * e2) - if real { 3.0 } else { 2.0 }
}

/// The levels of a kurtogram of `n` samples: `levels`, or by default the deepest a record
/// allows, log2(n) - 7 (Antoni's bound: each level halves the samples left).
pub fn check_levels(n: usize, levels: Option<i64>) -> Result<usize> {
    let most = (usize::BITS - 1 - n.max(1).leading_zeros()).saturating_sub(SAMPLES_PER_LEVEL) as i64;
    let shortest = 1u64 << (1 + SAMPLES_PER_LEVEL);
    let Some(l) = levels else {
        if most < 1 {
            return Err(GearError::count("x", n, format!("at least {shortest} samples for a kurtogram ({n} given)")));
        }
        return Ok(most as usize);
    };
    if l < 1 || l > most {
        let need = if (1..40).contains(&l) { format!(": {} samples are needed for {l}", 1u64 << (l as u32 + SAMPLES_PER_LEVEL)) } else { String::new() };
        return Err(GearError::count("levels", l, format!("1 <= levels <= log2(N) - 7 = {most} for N = {n} samples{need}")));
    }
    Ok(l as usize)
}

/// The fast kurtogram of `x` down to `levels` (`check_levels`; None: the deepest); negative
/// kurtosis clipped to 0 unless `clip` is false. `cancel` is polled once per level.
pub fn kurtogram(x: &[f64], levels: Option<i64>, clip: bool, cancel: &dyn Fn() -> bool) -> Result<Kurtogram> {
    check_signal("x", x)?;
    let levels = check_levels(x.len(), levels)?;
    let bank = Bank::new();
    let root = centred(x);
    let columns = 3usize << levels;
    let rows = 2 * levels;
    let mut out = vec![0.0; rows * columns];
    let mut level = vec![0.0; rows];
    let put = |out: &mut Vec<f64>, row: usize, cells: &[f64]| {
        let width = columns / cells.len();
        for (i, &k) in cells.iter().enumerate() {
            let k = if clip { k.max(0.0) } else { k };
            out[row * columns + i * width..row * columns + (i + 1) * width].fill(k);
        }
    };
    put(&mut out, 0, &[kurtosis(&root, 0, true)]);
    let skip = BINARY_TAPS - 1;
    let mut nodes = vec![root];
    for k in 1..=levels {
        if cancel() {
            return Err(GearError::Cancelled);
        }
        // the ternary split of the depth-(k-1) nodes: level k - 1 + log2(3), up to levels - 0.415
        if k < levels {
            let mut cells = Vec::with_capacity(3 * nodes.len());
            for node in &nodes {
                for b in 0..3 {
                    cells.push(kurtosis(&third(node, &bank, b), skip, false));
                }
            }
            level[2 * k] = (k - 1) as f64 + 3f64.log2();
            put(&mut out, 2 * k, &cells);
        }
        let mut children = Vec::with_capacity(2 * nodes.len());
        let mut cells = Vec::with_capacity(2 * nodes.len());
        for node in &nodes {
            let (a, d) = (half(node, &bank, false), half(node, &bank, true));
            cells.push(kurtosis(&a, skip, false));
            cells.push(kurtosis(&d, skip - 1, false));
            children.push(a);
            children.push(d);
        }
        level[2 * k - 1] = k as f64;
        put(&mut out, 2 * k - 1, &cells);
        nodes = children;
    }
    Ok(Kurtogram { levels, level, kurtosis: out, columns })
}

/// The complex envelope of cell `cell` of row `row` (`Kurtogram` layout) of `x` down to
/// `levels`: the cell's node before trimming, times 2 (a tone of amplitude A reads about A at
/// a cell centre), with the decimation factor and the input index of output 0 (filter delays
/// included: output j lies at input index offset + factor * j).
pub fn cell_envelope(x: &[f64], levels: i64, row: usize, cell: usize) -> Result<(Vec<Complex64>, usize, f64)> {
    check_signal("x", x)?;
    let levels = check_levels(x.len(), Some(levels))?;
    if row >= 2 * levels {
        return Err(GearError::count("row", row, format!("0 <= row < 2 levels = {}", 2 * levels)));
    }
    let ternary = row > 0 && row % 2 == 0;
    let depth = if ternary { row / 2 - 1 } else { row.div_ceil(2) };
    let cells = if ternary { 3usize << depth } else { 1usize << depth };
    if cell >= cells {
        return Err(GearError::count("cell", cell, format!("0 <= cell < {cells}, the cells of row {row}")));
    }
    let mut s = centred(x);
    if row == 0 {
        return Ok((s.iter().map(|v| v * 2.0).collect(), 1, 0.0));
    }
    let bank = Bank::new();
    let node = if ternary { cell / 3 } else { cell };
    // the path: binary digits of the node index, most significant first (0 low, 1 high);
    // output j of a stage sits at input index step j + first - delay of that stage
    let (mut factor, mut offset) = (1usize, 0.0);
    for bit in (0..depth).rev() {
        let high = (node >> bit) & 1 == 1;
        s = half(&s, &bank, high);
        let delay = if high { 7.0 } else { 8.0 };
        offset += factor as f64 * (1.0 - delay);
        factor *= 2;
    }
    if ternary {
        s = third(&s, &bank, cell % 3);
        offset += factor as f64 * (2.0 - 12.0);
        factor *= 3;
    }
    Ok((s.iter().map(|v| v * 2.0).collect(), factor, offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn never() -> bool {
        false
    }

    #[test]
    fn the_prototype_is_firwin() {
        // scipy.signal.firwin(17, 0.4)[:9]
        let want = [-1.87252117e-3, 3.07669713e-3, 1.08432041e-2, 0.0, -4.09023391e-2, -4.46929844e-2, 8.10117371e-2, 0.292371309, 0.400329795];
        let p = prototype(17, 0.2);
        for (k, w) in want.iter().enumerate() {
            // the reference is printed to 9 digits: within 5e-10
            assert!((p[k] - w).abs() < 1e-9 && (p[16 - k] - w).abs() < 1e-9, "{k}: {}", p[k]);
        }
    }

    #[test]
    fn a_tone_at_a_cell_centre_reads_its_amplitude_there() {
        // 2 cos(2 pi 4375 n / 20000): the centre of level-3 cell 3 ([3750, 5000] Hz)
        let x: Vec<f64> = (0..65536).map(|n| 2.0 * (2.0 * PI * 4375.0 * n as f64 / 20000.0).cos()).collect();
        let (c, factor, _) = cell_envelope(&x, 7, 5, 3).unwrap();
        assert_eq!(factor, 8);
        let mid = &c[100..c.len() - 100];
        let mean = mid.iter().map(|v| v.norm()).sum::<f64>() / mid.len() as f64;
        // the cell's filters pass 1.004 of the tone's half amplitude there, doubled
        assert!((mean - 2.0 * 1.004).abs() < 2e-3, "{mean}");
        // a pure tone has kurtosis -1 (E|c|^4 / E|c|^2^2 = 1): clipped to 0 in the map
        let k = kurtogram(&x, Some(7), false, &never).unwrap();
        assert!((k.kurtosis[5 * k.columns + 3 * 48] + 1.0).abs() < 1e-3);
        assert_eq!(kurtogram(&x, Some(7), true, &never).unwrap().kurtosis[5 * k.columns + 3 * 48], 0.0);
    }

    #[test]
    fn an_impulse_peaks_where_the_path_delays_put_it() {
        // level 3, path (h, g, g) = cell 3 of row 5: output j sits at input 8 j - 43
        let mut x = vec![0.0; 65536];
        x[30001] = 1.0;
        let (c, factor, offset) = cell_envelope(&x, 7, 5, 3).unwrap();
        let peak = (0..c.len()).max_by(|&a, &b| c[a].norm().total_cmp(&c[b].norm())).unwrap();
        assert_eq!((peak, factor, offset), (3755, 8, -43.0));
    }

    #[test]
    fn rows_and_levels() {
        let x: Vec<f64> = (0..4096).map(|n| ((n * 7919) % 101) as f64).collect();
        let k = kurtogram(&x, None, true, &never).unwrap();
        assert_eq!((k.levels, k.columns, k.kurtosis.len()), (5, 96, 10 * 96));
        let want = [0.0, 1.0, 3f64.log2(), 2.0, 1.0 + 3f64.log2(), 3.0, 2.0 + 3f64.log2(), 4.0, 3.0 + 3f64.log2(), 5.0];
        for (a, b) in k.level.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
        let e = kurtogram(&x, Some(6), true, &never).unwrap_err().to_string();
        assert_eq!(e, "levels = 6 is out of range: 1 <= levels <= log2(N) - 7 = 5 for N = 4096 samples: 8192 samples are needed for 6");
        assert!(kurtogram(&x, Some(0), true, &never).is_err());
        let e = kurtogram(&x[..200], None, true, &never).unwrap_err().to_string();
        assert_eq!(e, "x = 200 is out of range: at least 256 samples for a kurtogram (200 given)");
        assert!(cell_envelope(&x, 5, 10, 0).is_err() && cell_envelope(&x, 5, 2, 3).is_err() && cell_envelope(&x, 5, 2, 2).is_ok());
    }
}
