//! What every binding shares: the thread pool, the runner that releases the GIL and turns
//! Ctrl-C into a cancellation of the kernel, and the conversion of the kernels' row-major
//! buffers into numpy arrays; and the table of every string option.
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use super::errors::to_py;
use crate::error::GearError;
use pyo3::exceptions::{PyKeyError, PyRuntimeError};
use pyo3::types::{PyDict, PyTuple};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// A thread pool of `n` threads, or None for rayon's global pool (RAYON_NUM_THREADS or all cores).
pub fn pool(n: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match n {
        None => Ok(None),
        Some(k) => rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .map(Some)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start {k} threads: {e}"))),
    }
}

fn run_in<T: Send>(pool: &Option<rayon::ThreadPool>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// Runs `work` on a worker thread (inside `pool` when given) with the GIL released, and
/// polls for Ctrl-C from the calling thread: Python runs signal handlers on the main
/// thread only, so a worker cannot see them. On Ctrl-C the flag handed to `work` is set,
/// the worker is joined (kernels poll the flag every step or row) and the pending
/// KeyboardInterrupt is returned. The wait ends as soon as the worker is done, so short
/// calls pay no polling delay. `work`'s own result, an error included, is returned as is.
pub fn interruptible<T: Send>(py: Python<'_>, pool: &Option<rayon::ThreadPool>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let done = (Mutex::new(false), Condvar::new());
    std::thread::scope(|s| {
        let worker = s.spawn(|| {
            let r = run_in(pool, || work(&cancel));
            *done.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
            done.1.notify_all();
            r
        });
        loop {
            let finished = py.detach(|| {
                let guard = done.0.lock().unwrap_or_else(|e| e.into_inner());
                let (guard, _) = done
                    .1
                    .wait_timeout_while(guard, Duration::from_millis(50), |d| !*d)
                    .unwrap_or_else(|e| e.into_inner());
                *guard
            });
            if finished {
                break;
            }
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                let _ = py.detach(|| worker.join());
                return Err(e);
            }
        }
        worker.join().map_err(|_| internal("a worker thread panicked"))
    })
}

/// A RuntimeError for a broken invariant of the bindings (a bug, never bad input).
pub fn internal(what: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("gearsim internal error: {what}"))
}

/// A row-major (rows, cols) buffer as a 2-D array, moving the buffer (no copy).
pub fn rows<T>(shape: (usize, usize), v: Vec<T>) -> PyResult<Array2<T>> {
    Array2::from_shape_vec(shape, v).map_err(internal)
}

/// A row-major (rows, cols) buffer as a numpy array (no copy).
pub fn array2<'py, T: numpy::Element>(py: Python<'py>, shape: (usize, usize), v: Vec<T>) -> PyResult<Bound<'py, PyAny>> {
    Ok(rows(shape, v)?.into_pyarray(py).into_any())
}

/// Checks that `value` is one of the names of the option `name` (a key of `options()`):
/// the options that Python checks before it calls the kernel (before a batch starts, say).
#[pyfunction]
pub fn check_option(py: Python<'_>, name: &str, value: &str) -> PyResult<()> {
    match crate::options::TABLE.iter().find(|(n, _)| *n == name) {
        Some((_, names)) if names.contains(&value) => Ok(()),
        Some((n, names)) => Err(to_py(py, GearError::choice(n, value, names))),
        None => Err(PyKeyError::new_err(format!("gearsim internal error: no option named {name:?}"))),
    }
}

/// Every string option: {parameter: (valid names, ...)}.
#[pyfunction]
pub fn options(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (name, choices) in crate::options::TABLE {
        d.set_item(*name, PyTuple::new(py, choices.iter())?)?;
    }
    Ok(d)
}
