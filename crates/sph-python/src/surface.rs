//! Free-surface reconstruction for Python: particle positions in, `(vertices, triangles)`
//! as numpy arrays out (the pure-Python `splashdown.reconstruct_surface` checks the shapes).

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use splashdown::surface::{reconstruct, MeshFormat, SurfaceError, SurfaceMesh, SurfaceParams};

type Mesh<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

fn surface_error(e: SurfaceError) -> PyErr {
    match e {
        SurfaceError::Write { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Reconstructs the surface of the particles at `positions` (an `(N, 3)` float64 array)
/// with [`reconstruct`], without the GIL; with `path`, also writes it in `format`.
#[pyfunction]
#[pyo3(signature = (positions, spacing, smoothing_length, cube_size, iso_level, path=None, format=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn reconstruct_surface_raw<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray2<'py, f64>,
    spacing: f64,
    smoothing_length: f64,
    cube_size: f64,
    iso_level: f64,
    path: Option<std::path::PathBuf>,
    format: Option<String>,
) -> PyResult<Mesh<'py>> {
    let view = positions.as_array();
    if view.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "positions: expected an (N, 3) array of 3D positions, got shape ({}, {})",
            view.nrows(),
            view.ncols()
        )));
    }
    let points: Vec<[f64; 3]> = view
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    let format = match format.as_deref() {
        None => None,
        Some(f) => Some(f.parse::<MeshFormat>().map_err(PyValueError::new_err)?),
    };
    let params = SurfaceParams {
        smoothing_length,
        cube_size,
        iso_level,
    };
    let mesh: SurfaceMesh = py
        .detach(|| {
            let mesh = reconstruct(&points, spacing, &params)?;
            if let Some(path) = &path {
                mesh.write(path, format.unwrap_or(MeshFormat::Ply))?;
            }
            Ok(mesh)
        })
        .map_err(surface_error)?;
    let n = mesh.vertices.len();
    let vertices: Vec<f64> = mesh.vertices.into_iter().flatten().collect();
    let m = mesh.triangles.len();
    let triangles: Vec<i64> = mesh.triangles.iter().flatten().map(|&i| i as i64).collect();
    Ok((
        PyArray1::from_vec(py, vertices).reshape([n, 3])?,
        PyArray1::from_vec(py, triangles).reshape([m, 3])?,
    ))
}
