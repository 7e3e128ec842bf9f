//! `foadrc._foadrc`: the Rust side of the Python package. Two entry points:
//!
//! - [`document`]: one CLI command's stdout (`foadrc::cli::document`), so every function of the
//!   package that returns a document returns exactly the CLI's JSON, numbers and errors alike;
//! - [`evaluate`]: the sweep engine's rows at given points ([`foadrc::sweep::evaluate_points_over`]),
//!   element-wise, in parallel with the GIL released, as numpy arrays.
//!
//! Every call runs inside `catch_unwind`: a library error is a `ValueError` (an `OSError` for
//! files) with the CLI's message, and a panic (a bug) is a `RuntimeError`, never a Rust panic
//! crossing into Python.

use foadrc::sweep::{evaluate_points_over, Base, Column, Param};
use foadrc::Controller;
use numpy::{IntoPyArray, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Run `f`, turning a library error into `ValueError` / `OSError` and a panic into
/// `RuntimeError`.
fn guarded<T>(f: impl FnOnce() -> foadrc::Result<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e @ foadrc::Error::Io { .. })) => Err(PyOSError::new_err(e.to_string())),
        Ok(Err(e)) => Err(PyValueError::new_err(e.to_string())),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in foadrc (a bug, please report it): {what}"
            )))
        }
    }
}

/// One CLI command's standard output, e.g. `document(["stability", "--format", "json"])`.
/// The GIL is released while it runs.
#[pyfunction]
fn document(py: Python<'_>, words: Vec<String>) -> PyResult<String> {
    py.detach(|| guarded(|| foadrc::cli::document(words)))
}

/// The sweep engine's rows at the given points, element-wise.
///
/// `params`: `(name, values)` pairs (`mu a0 b0 b K omega_o delay` or a named parameter of
/// `plant`), every array 1-D float64 of one length; the other values come from the scalars and
/// `plant_params`. `uncertain`: the box of the `robust` outputs (`NAME=LO:HI` each). Returns `{column: array}` in the
/// sweep's column order: floats as float64 (NaN where empty), counts as int64 (float64 with NaN
/// if some row has none), booleans as bool, text columns as `(codes int32, categories)`.
#[pyfunction]
#[pyo3(signature = (controllers, params, outputs, threads, mu, a0, b0, b, k, omega_o, q_max, plant, delay, plant_params, uncertain))]
#[allow(clippy::too_many_arguments)]
fn evaluate<'py>(
    py: Python<'py>,
    controllers: Vec<String>,
    params: Vec<(String, PyReadonlyArray1<'py, f64>)>,
    outputs: Vec<String>,
    threads: Option<usize>,
    mu: f64,
    a0: f64,
    b0: f64,
    b: Option<f64>,
    k: f64,
    omega_o: f64,
    q_max: u32,
    plant: Option<String>,
    delay: f64,
    plant_params: std::collections::BTreeMap<String, f64>,
    uncertain: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut columns: Vec<(Param, Vec<f64>)> = Vec::with_capacity(params.len());
    for (name, values) in &params {
        if values.ndim() != 1 {
            return Err(PyValueError::new_err(format!(
                "invalid {name}: expected a 1-D array, got {} dimensions",
                values.ndim()
            )));
        }
        let param = guarded(|| name.parse::<Param>())?;
        let data = values.as_slice().map_err(|_| {
            PyValueError::new_err(format!("invalid {name}: expected a contiguous array"))
        })?;
        columns.push((param, data.to_vec()));
    }
    let base = Base {
        mu,
        a0,
        b0,
        b,
        k,
        omega_o,
        q_max,
        plant,
        delay,
        plant_params,
    };
    let controllers = controllers
        .iter()
        .map(|c| guarded(|| c.parse::<Controller>()))
        .collect::<PyResult<Vec<_>>>()?;
    let table = py.detach(|| {
        guarded(|| {
            let refs: Vec<(Param, &[f64])> =
                columns.iter().map(|(p, v)| (*p, v.as_slice())).collect();
            evaluate_points_over(&base, &controllers, &refs, &outputs, &uncertain, threads)
        })
    })?;
    let out = PyDict::new(py);
    for (name, column) in table.header.iter().zip(table.columns) {
        match column {
            Column::Float(v) => {
                let a: Vec<f64> = v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect();
                out.set_item(name, a.into_pyarray(py))?;
            }
            Column::Int(v) => {
                if v.iter().all(Option::is_some) {
                    let a: Vec<i64> = v.into_iter().flatten().collect();
                    out.set_item(name, a.into_pyarray(py))?;
                } else {
                    let a: Vec<f64> = v
                        .into_iter()
                        .map(|x| x.map_or(f64::NAN, |n| n as f64))
                        .collect();
                    out.set_item(name, a.into_pyarray(py))?;
                }
            }
            Column::Bool(v) => {
                let a: Vec<bool> = v.into_iter().map(|x| x.unwrap_or(false)).collect();
                out.set_item(name, a.into_pyarray(py))?;
            }
            Column::Text(v) => {
                let mut categories: Vec<String> = Vec::new();
                let codes: Vec<i32> = v
                    .iter()
                    .map(|s| match categories.iter().position(|c| c == s.as_ref()) {
                        Some(i) => i as i32,
                        None => {
                            categories.push(s.to_string());
                            categories.len() as i32 - 1
                        }
                    })
                    .collect();
                out.set_item(name, (codes.into_pyarray(py), categories))?;
            }
        }
    }
    Ok(out)
}

/// Named 1-D float64 columns as the library's table.
fn table(columns: &[(String, PyReadonlyArray1<'_, f64>)]) -> PyResult<Vec<(String, Vec<f64>)>> {
    columns
        .iter()
        .map(|(name, values)| {
            if values.ndim() != 1 {
                return Err(PyValueError::new_err(format!(
                    "invalid {name}: expected a 1-D array, got {} dimensions",
                    values.ndim()
                )));
            }
            let data = values.as_slice().map_err(|_| {
                PyValueError::new_err(format!("invalid {name}: expected a contiguous array"))
            })?;
            Ok((name.clone(), data.to_vec()))
        })
        .collect()
}

/// `foadrc identify` on arrays: `data` is one table or several (a joint fit of time logs),
/// each `(name, array)` pairs (`t, u, y`, or `omega` with `re, im` or `magnitude_db,
/// phase_deg`), `validate` the same for a second log, `words` the command's flags after
/// `--data`. Returns the command's stdout (its JSON with `--format json`).
#[pyfunction]
#[pyo3(signature = (data, validate, words))]
fn identify<'py>(
    py: Python<'py>,
    data: Vec<Vec<(String, PyReadonlyArray1<'py, f64>)>>,
    validate: Option<Vec<(String, PyReadonlyArray1<'py, f64>)>>,
    words: Vec<String>,
) -> PyResult<String> {
    let data = data
        .iter()
        .map(|columns| table(columns))
        .collect::<PyResult<Vec<_>>>()?;
    let other = validate.as_deref().map(table).transpose()?;
    py.detach(|| {
        guarded(|| {
            use foadrc::analysis::identify::Data;
            let data = data
                .into_iter()
                .map(Data::from_columns)
                .collect::<foadrc::Result<Vec<_>>>()?;
            let other = other.map(Data::from_columns).transpose()?;
            foadrc::cli::identify_document(data, other, words)
        })
    })
}

/// The version of the Rust library this extension was built from.
#[pyfunction]
fn library_version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// The extension module.
#[pymodule]
fn _foadrc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(document, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(library_version, m)?)?;
    // The sweep's columns as the engine names them, and how many are computed by default.
    m.add("OUTPUTS", foadrc::sweep::spec::OUTPUTS.to_vec())?;
    m.add("DEFAULT_OUTPUTS", foadrc::sweep::spec::DEFAULT_OUTPUTS)?;
    Ok(())
}
