//! Reading an MCAP log for Python: scene, version, frames and statistics (the pure-Python
//! `splashdown.read_log` turns them into `Log` and `Frame` objects), and exporting it as
//! VTK series.

use crate::{json_to_py, log_error};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use splashdown::mcap::LogReader;

/// Reads a log: `(scene_json, version, frames, stats)`, each frame a `(time, fields)` pair
/// with `fields` a dict of 1-D float64 arrays (`x`, `y`, (`z`), `vx`, ..., `density`,
/// `pressure`, `id`), each stats entry a dict of one step's statistics.
#[pyfunction]
pub(crate) fn read_log_raw<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
) -> PyResult<Bound<'py, PyAny>> {
    let (frames, stats, (version, scene)) = py
        .detach(|| {
            let reader = LogReader::open(&path)?;
            Ok((reader.frames()?, reader.stats()?, reader.metadata()?))
        })
        .map_err(log_error)?;
    let frames_py = PyList::empty(py);
    for f in frames {
        let fields = PyDict::new(py);
        for (name, values) in f.fields {
            fields.set_item(name, PyArray1::from_vec(py, values))?;
        }
        frames_py.append((f.time, fields))?;
    }
    let stats_py = PyList::empty(py);
    for s in &stats {
        stats_py.append(json_to_py(py, s)?)?;
    }
    Ok((scene, version, frames_py, stats_py)
        .into_pyobject(py)?
        .into_any())
}

/// Writes the log's frames into `dir` as VTK series (`splashdown export LOG --vtk DIR`);
/// returns `(fluid_pvd, bodies_pvd or None, walls_vtu or None, frames)`.
#[pyfunction]
pub(crate) fn export_vtk_raw(
    py: Python<'_>,
    path: std::path::PathBuf,
    dir: std::path::PathBuf,
) -> PyResult<(String, Option<String>, Option<String>, usize)> {
    let series = py
        .detach(|| {
            let reader = LogReader::open(&path)?;
            splashdown::mcap::export::export_vtk(&reader, &dir, |_, _| {})
        })
        .map_err(log_error)?;
    let text = |p: &std::path::Path| p.display().to_string();
    Ok((
        text(&series.fluid),
        series.bodies.as_deref().map(text),
        series.walls.as_deref().map(text),
        series.frames,
    ))
}
