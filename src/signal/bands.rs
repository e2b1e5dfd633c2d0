//! Fault frequency bands of a gear mesh: the shaft and mesh frequencies, their harmonics and
//! the mesh line's sidebands (docs/signal.md §16), and the metrics of a spectrum in them. The
//! sideband rule here is the one the sideband energy ratio and the difference signal use.

use crate::error::{GearError, Result};
use crate::options::options;

options! {
    /// Units of the bands: Hz, or orders of the input shaft (multiples of its rotation frequency).
    pub enum Domain as "domain" {
        Frequency = "frequency",
        Order = "order",
    }
}

/// The kind of characteristic frequency a band is centred on (MATLAB's fault groups 1-5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// Input shaft rotation F_i.
    Input = 1,
    /// Output shaft rotation F_o = F_i N_i / N_o.
    Output = 2,
    /// Assembly phase frequency F_a = F_m / gcd(N_i, N_o).
    Assembly = 3,
    /// Mesh line and its sidebands spaced by F_i.
    MeshInput = 4,
    /// Mesh line and its sidebands spaced by F_o.
    MeshOutput = 5,
}

/// One band: `[low, high]` around `centre`, in the requested domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub centre: f64,
    pub low: f64,
    pub high: f64,
    pub label: String,
    pub group: Group,
    pub harmonic: usize,
    /// Signed sideband index s (centre h F_m + s spacing); 0 for the lines themselves.
    pub sideband: i64,
}

/// The centres `centre + s spacing` for s = -k, ..., -1, (0), 1, ..., k over the `sidebands`
/// k given (0 stands for the centre itself), ascending in s, with their signed index.
pub fn sideband_centres(centre: f64, spacing: f64, sidebands: &[usize]) -> Vec<(i64, f64)> {
    let mut s: Vec<i64> = sidebands.iter().flat_map(|&k| [-(k as i64), k as i64]).collect();
    s.sort_unstable();
    s.dedup();
    s.into_iter().map(|s| (s, centre + s as f64 * spacing)).collect()
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

fn counts(name: &'static str, values: &[i64], lo: i64, what: &str) -> Result<Vec<usize>> {
    if values.is_empty() {
        return Err(GearError::count(name, "[]", format!("at least one {what}")));
    }
    match values.iter().find(|&&v| v < lo) {
        Some(&bad) => Err(GearError::count(name, format!("{values:?}"), format!("{what}s >= {lo} ({bad} given)"))),
        None => Ok(values.iter().map(|&v| v as usize).collect()),
    }
}

/// The fault bands of a mesh whose input gear has `teeth_in` teeth and turns at
/// `rotation_frequency` (Hz), driving `teeth_out` teeth. Rows: F_i, F_o, F_a for every
/// harmonic, then every harmonic's mesh line h F_m with its `sidebands` spaced by F_i, then the
/// same spaced by F_o. Each band is `width` wide (Hz; default 0.1 F_i), clipped at 0.
pub fn fault_bands(
    rotation_frequency: f64,
    teeth_in: i64,
    teeth_out: i64,
    harmonics: &[i64],
    sidebands: &[i64],
    width: Option<f64>,
    domain: Domain,
) -> Result<Vec<Band>> {
    if !(rotation_frequency.is_finite() && rotation_frequency > 0.0) {
        return Err(GearError::parameter("rotation_frequency", rotation_frequency, "a finite frequency > 0 (Hz)"));
    }
    for (name, z) in [("teeth_in", teeth_in), ("teeth_out", teeth_out)] {
        if z < 1 {
            return Err(GearError::count(name, z, "a tooth count >= 1"));
        }
    }
    let harmonics = counts("harmonics", harmonics, 1, "harmonic")?;
    let sidebands = counts("sidebands", sidebands, 0, "sideband order")?;
    let (ni, no) = (teeth_in as usize, teeth_out as usize);
    // the lowest sideband of the lowest mesh harmonic must stay above 0 Hz
    let h_min = *harmonics.iter().min().unwrap_or(&1);
    let limit = h_min * ni.min(no);
    if let Some(&bad) = sidebands.iter().find(|&&s| s >= limit) {
        return Err(GearError::count(
            "sidebands",
            format!("{sidebands:?}"),
            format!(
                "sideband orders below {limit} = lowest harmonic x fewer teeth, so every sideband of the mesh line lies \
                 above 0 Hz ({bad} given)"
            ),
        ));
    }
    let w = width.unwrap_or(0.1 * rotation_frequency);
    if !(w.is_finite() && w > 0.0) {
        return Err(GearError::parameter("width", w, "a finite band width > 0 (Hz)"));
    }
    let fi = rotation_frequency;
    let fo = fi * ni as f64 / no as f64;
    let fm = fi * ni as f64;
    let fa = fm / gcd(ni, no) as f64;
    let scale = match domain {
        Domain::Frequency => 1.0,
        Domain::Order => 1.0 / fi,
    };
    let mut out = Vec::new();
    let mut push = |centre: f64, label: String, group: Group, harmonic: usize, sideband: i64| {
        out.push(Band {
            centre: centre * scale,
            low: (centre - w / 2.0).max(0.0) * scale,
            high: (centre + w / 2.0) * scale,
            label,
            group,
            harmonic,
            sideband,
        })
    };
    for (f, name, group) in [(fi, "Fi", Group::Input), (fo, "Fo", Group::Output), (fa, "Fa", Group::Assembly)] {
        for &h in &harmonics {
            push(h as f64 * f, format!("{h}{name}"), group, h, 0);
        }
    }
    for (spacing, name, group) in [(fi, "Fi", Group::MeshInput), (fo, "Fo", Group::MeshOutput)] {
        for &h in &harmonics {
            for (s, c) in sideband_centres(h as f64 * fm, spacing, &sidebands) {
                let label = match s {
                    0 => format!("{h}Fm"),
                    s => format!("{h}Fm{}{}{name}", if s < 0 { '-' } else { '+' }, s.abs()),
                };
                push(c, label, group, h, s);
            }
        }
    }
    Ok(out)
}

/// Peak amplitude, its frequency and the power in each band of an amplitude spectrum, and the
/// power over all bands (each bin counted once).
#[derive(Debug, Clone, PartialEq)]
pub struct BandMetrics {
    pub peak_amplitude: Vec<f64>,
    pub peak_frequency: Vec<f64>,
    pub power: Vec<f64>,
    pub total_power: f64,
}

/// Metrics of the single-sided amplitude spectrum (`frequency`, `amplitude`: a line of
/// amplitude A reads A) in every `[low, high]` band. A band's power sums A_k^2 / 2 over its
/// bins and divides by the window's noise bandwidth in bins, so a line whose main lobe lies in
/// the band contributes A^2 / 2, its mean-square value.
pub fn band_metrics(frequency: &[f64], amplitude: &[f64], bands: &[(f64, f64)], noise_bandwidth: f64) -> Result<BandMetrics> {
    if frequency.len() != amplitude.len() || frequency.len() < 2 {
        return Err(GearError::count(
            "spectrum",
            format!("{} frequencies and {} amplitudes", frequency.len(), amplitude.len()),
            "as many amplitudes as frequencies, at least 2",
        ));
    }
    if let Some(i) = amplitude.iter().position(|a| !a.is_finite()) {
        return Err(GearError::parameter("spectrum", amplitude[i], format!("finite amplitudes (bin {i} is not)")));
    }
    if !(noise_bandwidth.is_finite() && noise_bandwidth >= 1.0) {
        return Err(GearError::parameter("noise_bandwidth", noise_bandwidth, "a noise bandwidth >= 1 bin"));
    }
    let top = frequency[frequency.len() - 1];
    let mut m = BandMetrics { peak_amplitude: vec![], peak_frequency: vec![], power: vec![], total_power: 0.0 };
    let mut counted = vec![false; frequency.len()];
    for &(low, high) in bands {
        if !(low.is_finite() && high.is_finite() && 0.0 <= low && low <= high && high <= top) {
            return Err(GearError::count(
                "bands",
                format!("[{}, {}]", crate::error::real(low), crate::error::real(high)),
                format!("bands inside the spectrum, 0 <= low <= high <= {}", crate::error::real(top)),
            ));
        }
        let first = frequency.partition_point(|&f| f < low);
        let last = frequency.partition_point(|&f| f <= high);
        if first >= last {
            let df = frequency[1] - frequency[0];
            return Err(GearError::count(
                "width",
                format!("{} (band [{}, {}])", crate::error::real(high - low), crate::error::real(low), crate::error::real(high)),
                format!("a band wide enough to hold a spectrum bin, >= the resolution {} (a longer record or a wider band)", crate::error::real(df)),
            ));
        }
        let (mut peak, mut at, mut power) = (f64::NEG_INFINITY, 0.0, 0.0);
        for k in first..last {
            let a = amplitude[k];
            if a > peak {
                peak = a;
                at = frequency[k];
            }
            power += a * a / 2.0;
            if !counted[k] {
                counted[k] = true;
                m.total_power += a * a / 2.0 / noise_bandwidth;
            }
        }
        m.peak_amplitude.push(peak);
        m.peak_frequency.push(at);
        m.power.push(power / noise_bandwidth);
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_example_pair() {
        // 8-tooth pinion at 20 (Hz) driving 42 teeth: MATLAB gearMeshFaultBands' documented rows
        let b = fault_bands(20.0, 8, 42, &[1], &[0], None, Domain::Frequency).unwrap();
        let rows: Vec<(f64, f64)> = b.iter().map(|b| (b.low, b.high)).collect();
        let expected = [(19.0, 21.0), (2.8095, 4.8095), (79.0, 81.0), (159.0, 161.0), (159.0, 161.0)];
        for (r, e) in rows.iter().zip(expected) {
            assert!((r.0 - e.0).abs() < 5e-5 && (r.1 - e.1).abs() < 5e-5, "{r:?} {e:?}");
        }
        let labels: Vec<&str> = b.iter().map(|b| b.label.as_str()).collect();
        assert_eq!(labels, ["1Fi", "1Fo", "1Fa", "1Fm", "1Fm"]);
        let side = fault_bands(20.0, 8, 42, &[1], &[1, 2, 3], None, Domain::Frequency).unwrap();
        assert_eq!(side.len(), 15);
        assert_eq!((side[3].low, side[3].high), (99.0, 101.0));
        assert_eq!((side[8].low, side[8].high), (219.0, 221.0));
        assert!((side[9].centre - (160.0 - 3.0 * 20.0 * 8.0 / 42.0)).abs() < 1e-12);
        assert_eq!(side[9].label, "1Fm-3Fo");
    }

    #[test]
    fn orders_divide_by_the_rotation_frequency_and_bad_input_is_named() {
        let b = fault_bands(40.0, 25, 30, &[1, 2], &[1], Some(2.0), Domain::Order).unwrap();
        assert_eq!(b[0].centre, 1.0);
        assert!(b.iter().any(|b| b.label == "2Fm+1Fi" && (b.centre - 51.0).abs() < 1e-12));
        let e = fault_bands(40.0, 25, 30, &[1], &[25], None, Domain::Order).unwrap_err().to_string();
        assert!(e.starts_with("sidebands = [25] is out of range: sideband orders below 25"), "{e}");
        assert!(fault_bands(40.0, 0, 30, &[1], &[0], None, Domain::Order).unwrap_err().to_string().starts_with("teeth_in = 0"));
        assert!(fault_bands(40.0, 25, 30, &[0], &[0], None, Domain::Order).unwrap_err().to_string().starts_with("harmonics"));
        assert!(fault_bands(40.0, 25, 30, &[1], &[0], Some(-1.0), Domain::Order).unwrap_err().to_string().starts_with("width"));
    }

    #[test]
    fn a_line_in_its_band_has_its_mean_square_power() {
        // a Hann-windowed line spreads A/2 into each neighbour: (1 + 2/4) A^2/2 over 1.5 bins
        let f: Vec<f64> = (0..100).map(|k| k as f64).collect();
        let mut a = vec![0.0; 100];
        a[40] = 2.0;
        a[39] = 1.0;
        a[41] = 1.0;
        let m = band_metrics(&f, &a, &[(38.5, 41.5), (39.5, 40.5)], 1.5).unwrap();
        assert_eq!(m.peak_amplitude, [2.0, 2.0]);
        assert_eq!(m.peak_frequency, [40.0, 40.0]);
        assert!((m.power[0] - 2.0).abs() < 1e-15);
        assert!((m.total_power - 2.0).abs() < 1e-15);
        assert!(band_metrics(&f, &a, &[(40.2, 40.4)], 1.5).unwrap_err().to_string().starts_with("width"));
        assert!(band_metrics(&f, &a, &[(40.0, 120.0)], 1.5).unwrap_err().to_string().starts_with("bands"));
    }
}
