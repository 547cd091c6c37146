//! The runtime-vs-error study (`sph-study`) for `splashdown.study`: its runs as JSON tasks
//! that any executor can ship to its workers, one task run to its scored row, and the rows'
//! Pareto marks and CSV.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sph_study::{Mode, Row, Task};
use std::path::PathBuf;

fn json_error(what: &str, e: serde_json::Error) -> PyErr {
    PyValueError::new_err(format!("{what}: {e}"))
}

/// The study's runs in `mode` (`"quick"` or `"full"`) from the scenes in `scenes_dir`, in
/// the order of the study's CSV, each a task as JSON text.
#[pyfunction]
pub(crate) fn study_tasks(mode: &str, scenes_dir: PathBuf) -> PyResult<Vec<String>> {
    let mode = match mode {
        "quick" => Mode::Quick,
        "full" => Mode::Full,
        other => {
            return Err(PyValueError::new_err(format!(
                "mode: `{other}` is not \"quick\" or \"full\""
            )))
        }
    };
    let tasks = sph_study::tasks(mode, &scenes_dir).map_err(crate::scene_error)?;
    tasks
        .iter()
        .map(|t| serde_json::to_string(t).map_err(|e| json_error("task", e)))
        .collect()
}

/// Runs one task (JSON text from `study_tasks`) and returns its scored row as JSON text; a
/// run that fails comes back as a row with its `failure`. Steps without the GIL.
#[pyfunction]
pub(crate) fn study_run(py: Python<'_>, task: &str) -> PyResult<String> {
    let task: Task = serde_json::from_str(task).map_err(|e| json_error("task", e))?;
    let row = py.detach(|| sph_study::run_task(&task));
    serde_json::to_string(&row).map_err(|e| json_error("row", e))
}

/// Marks each scene's Pareto front of wall time against error on `rows` (JSON texts from
/// `study_run`), writes them as the study's CSV to `path` if given, and returns them
/// (JSON texts) with their marks.
#[pyfunction]
#[pyo3(signature = (rows, path = None))]
pub(crate) fn study_finish(rows: Vec<String>, path: Option<PathBuf>) -> PyResult<Vec<String>> {
    let mut rows = rows
        .iter()
        .map(|r| serde_json::from_str::<Row>(r).map_err(|e| json_error("row", e)))
        .collect::<PyResult<Vec<Row>>>()?;
    sph_study::pareto(&mut rows);
    if let Some(path) = path {
        sph_study::write_csv(&rows, &path).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", path.display()))
        })?;
    }
    rows.iter()
        .map(|r| serde_json::to_string(r).map_err(|e| json_error("row", e)))
        .collect()
}

/// The row of a task (JSON text) whose run never came back (a lost worker), with its
/// `failure`, as JSON text.
#[pyfunction]
pub(crate) fn study_failed(task: &str, failure: &str) -> PyResult<String> {
    let task: Task = serde_json::from_str(task).map_err(|e| json_error("task", e))?;
    let row = Row {
        failure: failure.into(),
        ..Row::unrun(&task)
    };
    serde_json::to_string(&row).map_err(|e| json_error("row", e))
}
