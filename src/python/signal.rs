//! Bindings of the signal kernels: Python checks the argument types, the kernels their ranges.
use super::errors::to_py;
use super::runtime::{array2, interruptible, pool};
use crate::error::GearError;
use crate::signal::{Double, Precision, Single, analytic, bands, cepstrum as cep, cwt as wavelet, envelope, indicators as ind, kurtosis, order, spectrum, speed, tfr, tsa as sync};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rustfft::num_complex::{Complex, Complex64};
use std::sync::atomic::AtomicBool;

/// Analytic signal (scipy.signal.hilbert convention).
#[pyfunction]
pub fn analytic_signal<'py>(py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let v = x.as_array().to_vec();
    let z = py.detach(|| analytic::analytic_signal(&v)).map_err(|e| to_py(py, e))?;
    Ok(z.into_pyarray(py))
}

/// Single-sided amplitude spectrum: (frequencies, amplitudes).
#[pyfunction]
pub fn amplitude_spectrum<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    window: &str,
    detrend: bool,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    let v = x.as_array().to_vec();
    let w: spectrum::Window = window.parse().map_err(|e| to_py(py, e))?;
    let (f, a) = py.detach(|| spectrum::amplitude_spectrum(&v, fs, w, detrend)).map_err(|e| to_py(py, e))?;
    Ok((f.into_pyarray(py), a.into_pyarray(py)))
}

/// Envelope spectrum: (frequencies, amplitudes) of the mean-removed squared or plain envelope.
#[pyfunction]
#[pyo3(signature = (x, fs, band, kind, window))]
pub fn envelope_spectrum<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    band: Option<(f64, f64)>,
    kind: &str,
    window: &str,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    let v = x.as_array().to_vec();
    let k: envelope::EnvelopeKind = kind.parse().map_err(|e| to_py(py, e))?;
    let w: spectrum::Window = window.parse().map_err(|e| to_py(py, e))?;
    let (f, a) = py.detach(|| envelope::envelope_spectrum(&v, fs, band, k, w)).map_err(|e| to_py(py, e))?;
    Ok((f.into_pyarray(py), a.into_pyarray(py)))
}

/// Spectral kurtosis (STFT estimator): (frequencies, kurtosis, segments, effective segments).
#[pyfunction]
#[pyo3(signature = (x, fs, nperseg, hop, window, correct_bias))]
#[allow(clippy::type_complexity)]
pub fn spectral_kurtosis<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    nperseg: i64,
    hop: Option<i64>,
    window: &str,
    correct_bias: bool,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, usize, f64)> {
    let v = x.as_array().to_vec();
    let w: spectrum::Window = window.parse().map_err(|e| to_py(py, e))?;
    let sk = py.detach(|| kurtosis::spectral_kurtosis(&v, fs, nperseg, hop, w, correct_bias)).map_err(|e| to_py(py, e))?;
    Ok((sk.frequency.into_pyarray(py), sk.kurtosis.into_pyarray(py), sk.segments, sk.effective_segments))
}

/// Real cepstrum Re IFFT(log|X|), |X| floored at LOG_FLOOR max|X|.
#[pyfunction]
pub fn cepstrum<'py>(py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let v = x.as_array().to_vec();
    let c = py.detach(|| cep::real_cepstrum(&v)).map_err(|e| to_py(py, e))?;
    Ok(c.into_pyarray(py))
}

/// Cepstral prewhitening Re IFFT(X/|X|), bins with |X| <= eps max|X| zeroed.
#[pyfunction]
pub fn prewhiten<'py>(py: Python<'py>, x: PyReadonlyArray1<'py, f64>, eps: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let v = x.as_array().to_vec();
    let y = py.detach(|| cep::prewhiten(&v, eps)).map_err(|e| to_py(py, e))?;
    Ok(y.into_pyarray(py))
}

/// Time-synchronous average: (average, revolutions, resampled).
#[pyfunction]
pub fn tsa<'py>(py: Python<'py>, x: PyReadonlyArray1<'py, f64>, fs: f64, rotation_frequency: f64) -> PyResult<(Bound<'py, PyArray1<f64>>, usize, bool)> {
    let v = x.as_array().to_vec();
    let t = py.detach(|| sync::tsa(&v, fs, rotation_frequency)).map_err(|e| to_py(py, e))?;
    Ok((t.average.into_pyarray(py), t.revolutions, t.resampled))
}

/// Regular, residual and difference signals of the whole revolutions of x.
#[pyfunction]
#[pyo3(signature = (x, fs, mesh_frequency, rotation_frequency, harmonics, shaft_harmonics, sidebands))]
#[allow(clippy::too_many_arguments)]
pub fn decompose<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    mesh_frequency: f64,
    rotation_frequency: f64,
    harmonics: usize,
    shaft_harmonics: usize,
    sidebands: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let v = x.as_array().to_vec();
    let out = py
        .detach(|| -> crate::error::Result<_> {
            let (m, n) = sync::whole_revolutions(&v, fs, rotation_frequency)?;
            let z = sync::mesh_order(mesh_frequency, rotation_frequency)?;
            let parts = sync::decompose(&v[..m * n], m, sync::Orders { mesh_order: z, mesh_harmonics: harmonics, shaft_harmonics, sidebands })?;
            Ok((parts, m))
        })
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    d.set_item("regular", out.0.regular.into_pyarray(py))?;
    d.set_item("residual", out.0.residual.into_pyarray(py))?;
    d.set_item("difference", out.0.difference.into_pyarray(py))?;
    d.set_item("revolutions", out.1)?;
    Ok(d)
}

/// Condition indicators as a dict.
#[pyfunction]
#[pyo3(signature = (x, fs, mesh_frequency, rotation_frequency, sidebands, baseline_variance=None))]
pub fn indicators<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    mesh_frequency: f64,
    rotation_frequency: f64,
    sidebands: usize,
    baseline_variance: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = x.as_array().to_vec();
    let r = py
        .detach(|| ind::indicators(&v, fs, mesh_frequency, rotation_frequency, sidebands, baseline_variance))
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    for (k, val) in [
        ("rms", r.rms),
        ("peak", r.peak),
        ("peak_to_peak", r.peak_to_peak),
        ("crest_factor", r.crest_factor),
        ("kurtosis", r.kurtosis),
        ("fm0", r.fm0),
        ("fm4", r.fm4),
        ("m6a", r.m6a),
        ("m8a", r.m8a),
        ("na4", r.na4),
        ("nb4", r.nb4),
        ("energy_ratio", r.energy_ratio),
        ("sideband_energy_ratio", r.sideband_energy_ratio),
    ] {
        d.set_item(k, val)?;
    }
    d.set_item("revolutions", r.revolutions)?;
    Ok(d)
}

/// A transform that can store its output in either precision (dtype "float64" or
/// "float32"); `in_precision` picks one at run time, so each kernel is written once.
trait Transform<P: Precision>: Sync {
    type Item: numpy::Element + Send;
    fn run(&self, cancel: &AtomicBool) -> crate::error::Result<Vec<Self::Item>>;
}

/// Runs `kernel` in single or double precision on `pool` (interruptibly, the GIL released)
/// and returns its row-major output as a (rows, cols) array.
fn in_precision<'py, K>(py: Python<'py>, pool: &Option<rayon::ThreadPool>, shape: (usize, usize), single: bool, kernel: &K) -> PyResult<Bound<'py, PyAny>>
where
    K: Transform<Single> + Transform<Double>,
{
    if single {
        array2(py, shape, interruptible(py, pool, |c| <K as Transform<Single>>::run(kernel, c))?.map_err(|e| to_py(py, e))?)
    } else {
        array2(py, shape, interruptible(py, pool, |c| <K as Transform<Double>>::run(kernel, c))?.map_err(|e| to_py(py, e))?)
    }
}

struct Spwvd {
    x: Vec<f64>,
    fs: f64,
    options: tfr::SpwvdOptions,
}

impl<P: Precision> Transform<P> for Spwvd
where
    P::Real: numpy::Element,
{
    type Item = P::Real;
    fn run(&self, cancel: &AtomicBool) -> crate::error::Result<Vec<P::Real>> {
        tfr::spwvd::<P>(&self.x, self.fs, &self.options, cancel)
    }
}

/// SPWVD rows first_row..=last_row at every hop-th sample: (values (rows, cols) float64 or
/// (single=True) float32, freqs, column sample indices).
#[pyfunction]
#[pyo3(signature = (x, fs, g, h, n_freqs, hop, first_row, last_row, memory_limit, n_threads=None, single=false))]
#[allow(clippy::too_many_arguments)]
pub fn spwvd<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    g: PyReadonlyArray1<'py, f64>,
    h: PyReadonlyArray1<'py, f64>,
    n_freqs: usize,
    hop: usize,
    first_row: usize,
    last_row: usize,
    memory_limit: f64,
    n_threads: Option<usize>,
    single: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<usize>>)> {
    let kernel = Spwvd {
        x: x.as_array().to_vec(),
        fs,
        options: tfr::SpwvdOptions {
            g: g.as_array().to_vec(),
            h: h.as_array().to_vec(),
            n_freqs,
            hop,
            first_row,
            last_row,
            memory_limit,
        },
    };
    if last_row < first_row {
        return Err(to_py(py, crate::error::GearError::count("last_row", last_row, format!("a row >= first_row = {first_row}"))));
    }
    let (cols, freqs) = tfr::spwvd_axes(kernel.x.len(), fs, &kernel.options);
    let p = pool(n_threads)?;
    let values = in_precision(py, &p, (last_row + 1 - first_row, cols.len()), single, &kernel)?;
    Ok((values, freqs.into_pyarray(py), cols.into_pyarray(py)))
}

struct STransform {
    x: Vec<f64>,
    lo: usize,
    hi: usize,
    gamma: f64,
    hop: usize,
    memory_limit: f64,
}

impl<P: Precision> Transform<P> for STransform
where
    Complex<P::Real>: numpy::Element,
{
    type Item = Complex<P::Real>;
    fn run(&self, cancel: &AtomicBool) -> crate::error::Result<Vec<Self::Item>> {
        tfr::stransform::<P>(&self.x, self.lo, self.hi, self.gamma, self.hop, self.memory_limit, cancel)
    }
}

/// S-transform rows lo..=hi (FFT bins) at every hop-th sample, complex (rows, cols),
/// complex128 or (single=True) complex64.
#[pyfunction]
#[pyo3(signature = (x, lo, hi, gamma, hop, memory_limit, n_threads=None, single=false))]
#[allow(clippy::too_many_arguments)]
pub fn stransform<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    lo: usize,
    hi: usize,
    gamma: f64,
    hop: usize,
    memory_limit: f64,
    n_threads: Option<usize>,
    single: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if hi < lo {
        return Err(to_py(py, crate::error::GearError::count("hi", hi, format!("a row >= lo = {lo}"))));
    }
    let kernel = STransform { x: x.as_array().to_vec(), lo, hi, gamma, hop, memory_limit };
    let shape = (hi + 1 - lo, kernel.x.len().div_ceil(hop.max(1)));
    in_precision(py, &pool(n_threads)?, shape, single, &kernel)
}

/// Inverse of a full-band, full-rate S-transform of a length-n signal.
#[pyfunction]
pub fn istransform<'py>(py: Python<'py>, values: numpy::PyReadonlyArray2<'py, Complex64>, n: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let v: Vec<Complex64> = values.as_array().iter().copied().collect();
    let x = py.detach(|| tfr::istransform(&v, n)).map_err(|e| to_py(py, e))?;
    Ok(x.into_pyarray(py))
}

struct Cwt {
    x: Vec<f64>,
    fs: f64,
    freqs: Vec<f64>,
    wavelet: wavelet::Wavelet,
    norm: wavelet::Normalization,
    hop: usize,
    memory_limit: f64,
}

impl<P: Precision> Transform<P> for Cwt
where
    Complex<P::Real>: numpy::Element,
{
    type Item = Complex<P::Real>;
    fn run(&self, cancel: &AtomicBool) -> crate::error::Result<Vec<Self::Item>> {
        wavelet::cwt::<P>(&self.x, self.fs, &self.freqs, self.wavelet, self.norm, self.hop, self.memory_limit, cancel)
    }
}

/// CWT rows at `freqs` (Hz), complex (rows, cols), complex128 or (single=True) complex64;
/// the Morlet wavelet with omega0, or the generalised Morse wavelet when morse = (beta, gamma).
#[pyfunction]
#[pyo3(signature = (x, fs, freqs, omega0, normalization, hop, memory_limit, n_threads=None, single=false, morse=None))]
#[allow(clippy::too_many_arguments)]
pub fn cwt<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    freqs: PyReadonlyArray1<'py, f64>,
    omega0: f64,
    normalization: &str,
    hop: usize,
    memory_limit: f64,
    n_threads: Option<usize>,
    single: bool,
    morse: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyAny>> {
    let wavelet = match morse {
        Some((beta, gamma)) => wavelet::Wavelet::Morse { beta, gamma },
        None => wavelet::Wavelet::Morlet { omega0 },
    };
    let norm: wavelet::Normalization = normalization.parse().map_err(|e| to_py(py, e))?;
    let kernel = Cwt { x: x.as_array().to_vec(), fs, freqs: freqs.as_array().to_vec(), wavelet, norm, hop, memory_limit };
    let shape = (kernel.freqs.len(), kernel.x.len().div_ceil(hop.max(1)));
    in_precision(py, &pool(n_threads)?, shape, single, &kernel)
}

/// Checks a sampling frequency and the mesh and shaft frequencies of a signal function.
#[pyfunction]
#[pyo3(signature = (fs, mesh_frequency=None, rotation_frequency=None))]
pub fn check_frequencies(py: Python<'_>, fs: f64, mesh_frequency: Option<f64>, rotation_frequency: Option<f64>) -> PyResult<()> {
    let run = || -> Result<(), GearError> {
        crate::signal::check_fs(fs)?;
        for (name, f) in [("mesh_frequency", mesh_frequency), ("rotation_frequency", rotation_frequency)] {
            if let Some(f) = f {
                crate::signal::check_frequency(name, f, fs)?;
            }
        }
        Ok(())
    };
    run().map_err(|e| to_py(py, e))
}

/// Fast kurtogram (`signal::kurtogram`): (levels, level per row, kurtosis (rows, 3 2^levels));
/// Ctrl-C stops it between levels.
#[pyfunction]
#[pyo3(signature = (x, levels=None, clip=true))]
pub fn kurtogram<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    levels: Option<i64>,
    clip: bool,
) -> PyResult<(usize, Bound<'py, PyArray1<f64>>, Bound<'py, PyAny>)> {
    let v = x.as_array().to_vec();
    let k = interruptible(py, &None, |c| {
        crate::signal::kurtogram::kurtogram(&v, levels, clip, &|| c.load(std::sync::atomic::Ordering::Relaxed))
    })?
    .map_err(|e| to_py(py, e))?;
    let shape = (k.level.len(), k.columns);
    Ok((k.levels, k.level.into_pyarray(py), array2(py, shape, k.kurtosis)?))
}

/// The complex envelope of one kurtogram cell (`signal::kurtogram::cell_envelope`): (values,
/// decimation factor, input index of output 0).
#[pyfunction]
pub fn kurtogram_cell<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    levels: i64,
    row: usize,
    cell: usize,
) -> PyResult<(Bound<'py, PyArray1<Complex64>>, usize, f64)> {
    let v = x.as_array().to_vec();
    let (c, factor, offset) =
        py.detach(|| crate::signal::kurtogram::cell_envelope(&v, levels, row, cell)).map_err(|e| to_py(py, e))?;
    Ok((c.into_pyarray(py), factor, offset))
}

/// Fault bands of a mesh: (centres, lows, highs, labels, groups, harmonics, sideband indices).
#[pyfunction]
#[pyo3(signature = (rotation_frequency, teeth_in, teeth_out, harmonics, sidebands, width, domain))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn fault_bands<'py>(
    py: Python<'py>,
    rotation_frequency: f64,
    teeth_in: i64,
    teeth_out: i64,
    harmonics: Vec<i64>,
    sidebands: Vec<i64>,
    width: Option<f64>,
    domain: &str,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Vec<String>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
)> {
    let d: bands::Domain = domain.parse().map_err(|e| to_py(py, e))?;
    let b = bands::fault_bands(rotation_frequency, teeth_in, teeth_out, &harmonics, &sidebands, width, d).map_err(|e| to_py(py, e))?;
    let col = |f: &dyn Fn(&bands::Band) -> f64| b.iter().map(f).collect::<Vec<f64>>().into_pyarray(py);
    let int = |f: &dyn Fn(&bands::Band) -> i64| b.iter().map(f).collect::<Vec<i64>>().into_pyarray(py);
    Ok((
        col(&|b| b.centre),
        col(&|b| b.low),
        col(&|b| b.high),
        b.iter().map(|b| b.label.clone()).collect(),
        int(&|b| b.group as i64),
        int(&|b| b.harmonic as i64),
        int(&|b| b.sideband),
    ))
}

/// Metrics of an amplitude spectrum taken with `window` over `n` samples in each band:
/// (peak amplitudes, peak frequencies, band powers, total power).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn band_metrics<'py>(
    py: Python<'py>,
    frequency: PyReadonlyArray1<'py, f64>,
    amplitude: PyReadonlyArray1<'py, f64>,
    low: PyReadonlyArray1<'py, f64>,
    high: PyReadonlyArray1<'py, f64>,
    window: &str,
    n: usize,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, f64)> {
    let w: spectrum::Window = window.parse().map_err(|e| to_py(py, e))?;
    let bands: Vec<(f64, f64)> = low.as_array().iter().copied().zip(high.as_array().iter().copied()).collect();
    let m = bands::band_metrics(frequency.as_slice()?, amplitude.as_slice()?, &bands, w.noise_bandwidth(n.max(1)))
        .map_err(|e| to_py(py, e))?;
    Ok((m.peak_amplitude.into_pyarray(py), m.peak_frequency.into_pyarray(py), m.power.into_pyarray(py), m.total_power))
}

/// Computed order tracking (`signal::order`): (values, time s, index of the first angle step,
/// samples per revolution, lowest cut-off Hz); Ctrl-C stops it.
#[pyfunction]
#[pyo3(signature = (x, fs, speed, tacho, pulses_per_revolution, samples_per_revolution, memory_limit))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn order_track<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    speed: Option<PyReadonlyArray1<'py, f64>>,
    tacho: Option<PyReadonlyArray1<'py, f64>>,
    pulses_per_revolution: i64,
    samples_per_revolution: Option<i64>,
    memory_limit: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, usize, usize, f64)> {
    let v = x.as_array().to_vec();
    let speed = speed.map(|s| s.as_array().to_vec());
    let tacho = tacho.map(|t| t.as_array().to_vec());
    let tr = interruptible(py, &None, |c| {
        let model = order::angle_model(speed.as_deref(), tacho.as_deref(), pulses_per_revolution, v.len(), fs)?;
        order::order_track(&v, fs, &model, samples_per_revolution, memory_limit, &|| c.load(std::sync::atomic::Ordering::Relaxed))
    })?
    .map_err(|e| to_py(py, e))?;
    Ok((tr.values.into_pyarray(py), tr.time.into_pyarray(py), tr.first, tr.samples_per_revolution, tr.min_cutoff))
}

/// Checks an order against the Nyquist order samples_per_revolution / 2.
#[pyfunction]
pub fn check_order(py: Python<'_>, order: f64, samples_per_revolution: usize) -> PyResult<()> {
    order::check_order(order, samples_per_revolution).map_err(|e| to_py(py, e))
}

/// Tacho-less speed (`signal::speed`): a dict of rpm, valid, ridge_time, ridge_rpm, band,
/// nperseg and taps; Ctrl-C stops it.
#[pyfunction]
#[pyo3(signature = (x, fs, order, band, initial_rpm, rpm_range, memory_limit))]
#[allow(clippy::too_many_arguments)]
pub fn estimate_speed<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    order: f64,
    band: Option<(f64, f64)>,
    initial_rpm: Option<f64>,
    rpm_range: Option<(f64, f64)>,
    memory_limit: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let v = x.as_array().to_vec();
    let hints = speed::Hints { band, initial_rpm, rpm_range };
    let e = interruptible(py, &None, |c| speed::estimate_speed(&v, fs, order, &hints, memory_limit, &|| c.load(std::sync::atomic::Ordering::Relaxed)))?
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    d.set_item("rpm", e.rpm.into_pyarray(py))?;
    d.set_item("valid", e.valid.into_pyarray(py))?;
    d.set_item("ridge_time", e.ridge_time.into_pyarray(py))?;
    d.set_item("ridge_rpm", e.ridge_rpm.into_pyarray(py))?;
    d.set_item("band", e.band)?;
    d.set_item("nperseg", e.nperseg)?;
    d.set_item("taps", e.taps)?;
    Ok(d)
}
