//! The native part of the Python package `splashdown` (`splashdown._native`): the
//! `Simulation` class, scene checking, log reading and the study's runs. The
//! pure-Python part (`python/splashdown`) builds on it; `_native.pyi` documents it.
//!
//! Errors become Python exceptions with the library's message: unreadable files `OSError`,
//! bad scenes, values and logs `ValueError`, a run that blows up `RuntimeError`. A Rust
//! panic arrives as pyo3's `PanicException`, never as a crash of the interpreter.

mod log;
mod simulation;
mod study;
mod surface;

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use splashdown::mcap::LogError;
use splashdown::{RunError, Scene, SceneError};

/// A [`SceneError`] as the Python exception that fits it.
pub(crate) fn scene_error(e: SceneError) -> PyErr {
    match e {
        SceneError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A [`RunError`] as the Python exception that fits it.
pub(crate) fn run_error(e: RunError) -> PyErr {
    match e {
        RunError::Scene(s) => scene_error(s),
        RunError::Log(l) => log_error(l),
        RunError::BlowUp { .. } => PyRuntimeError::new_err(e.to_string()),
        RunError::NoDuration | RunError::BadDuration(_) | RunError::Resume { .. } => {
            PyValueError::new_err(e.to_string())
        }
    }
}

/// A [`LogError`] as the Python exception that fits it.
pub(crate) fn log_error(e: LogError) -> PyErr {
    match e {
        LogError::Io { .. } | LogError::Write { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A JSON value as the Python object of the same shape (dict, list, float, int, str, ...).
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// The scene as normalised JSON: every key present, defaults filled in.
fn scene_json(scene: &Scene) -> PyResult<String> {
    serde_json::to_string(scene).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Reads and checks a scene file (TOML or JSON); returns it as normalised JSON.
#[pyfunction]
fn load_scene(path: std::path::PathBuf) -> PyResult<String> {
    let scene = Scene::load(&path).map_err(scene_error)?;
    scene.check().map_err(scene_error)?;
    scene_json(&scene)
}

/// Parses and checks a scene given as JSON text (`origin` names it in errors); returns it
/// as normalised JSON.
#[pyfunction]
fn check_scene(text: &str, origin: &str) -> PyResult<String> {
    let scene = Scene::from_json_str(text, origin).map_err(scene_error)?;
    scene.check().map_err(scene_error)?;
    scene_json(&scene)
}

/// The library version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<simulation::Simulation>()?;
    m.add_function(wrap_pyfunction!(load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(check_scene, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(log::read_log_raw, m)?)?;
    m.add_function(wrap_pyfunction!(log::export_vtk_raw, m)?)?;
    m.add_function(wrap_pyfunction!(surface::reconstruct_surface_raw, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_tasks, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_run, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_finish, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_failed, m)?)?;
    Ok(())
}
