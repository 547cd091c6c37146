//! `splashdown.Simulation`: a scene's simulation stepped from Python.
//!
//! Particle fields are returned as new float64 numpy arrays (copies, rows in particle-id
//! order), so they stay valid whatever the simulation does next; setters copy in.

use crate::{json_to_py, run_error, scene_error};
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use splashdown::{BodyReport, Field, Scene, SceneSimulation, Span};
use std::sync::atomic::Ordering::Relaxed;
use std::sync::{Mutex, MutexGuard};

/// A scene's simulation: Simulation(scene) with a Scene, a dict of scene keys or a scene
/// file path. Fields are float64 copies, rows in particle-id order; errors are ValueError
/// (bad scene or value), OSError (files) and RuntimeError (a step that blows up).
#[pyclass(module = "splashdown")]
pub struct Simulation {
    inner: Mutex<SceneSimulation>,
}

/// The scene an argument stands for: a path, or any object with `to_json()` (a
/// `splashdown.Scene`), or a dict of scene keys.
fn scene_of(obj: &Bound<'_, PyAny>) -> PyResult<Scene> {
    let py = obj.py();
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
        let path: std::path::PathBuf = obj.extract()?;
        return Scene::load(&path).map_err(scene_error);
    }
    let scene = if obj.is_instance_of::<PyDict>() {
        py.import("splashdown")?
            .getattr("Scene")?
            .call_method1("from_dict", (obj,))?
    } else {
        obj.clone()
    };
    if !scene.hasattr("to_json")? {
        return Err(PyTypeError::new_err(format!(
            "expected a Scene, a dict of scene keys or a path, got {}",
            obj.get_type().name()?
        )));
    }
    let text: String = scene.call_method0("to_json")?.extract()?;
    Scene::from_json_str(&text, "<scene>").map_err(scene_error)
}

fn vectors<'py>(py: Python<'py>, values: Vec<f64>, d: usize) -> PyResult<Bound<'py, PyAny>> {
    let n = values.len() / d;
    Ok(PyArray1::from_vec(py, values).reshape([n, d])?.into_any())
}

fn body_dict<'py>(py: Python<'py>, b: &BodyReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &b.name)?;
    d.set_item("kind", b.kind)?;
    for (key, v) in [
        ("position", &b.position),
        ("rotation", &b.rotation),
        ("linear_velocity", &b.linear_velocity),
        ("angular_velocity", &b.angular_velocity),
        ("force", &b.force),
        ("torque", &b.torque),
    ] {
        d.set_item(key, PyArray1::from_slice(py, v))?;
    }
    d.set_item("penetrating", b.penetrating)?;
    Ok(d)
}

/// A float64 vector of `len` values from any array-like (scalars count as one value).
fn float_vector(name: &str, obj: &Bound<'_, PyAny>, len: usize) -> PyResult<Vec<f64>> {
    let a: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected numbers, got {}",
            obj.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })?;
    let v: Vec<f64> = a.as_array().iter().copied().collect();
    if v.len() != len {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {len} values, got {}",
            v.len()
        )));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{name}: {x} is not finite")));
    }
    Ok(v)
}

impl Simulation {
    fn sim(&self) -> PyResult<MutexGuard<'_, SceneSimulation>> {
        self.inner.lock().map_err(|_| {
            PyRuntimeError::new_err(
                "the simulation is unusable after an internal error in an earlier call",
            )
        })
    }

    fn field<'py>(&self, py: Python<'py>, field: Field) -> PyResult<Bound<'py, PyAny>> {
        let (values, d) = {
            let s = self.sim()?;
            (s.field(field), s.dimension())
        };
        match field {
            Field::Positions | Field::Velocities => vectors(py, values, d),
            Field::Densities | Field::Pressures => Ok(PyArray1::from_vec(py, values).into_any()),
        }
    }

    fn set_field(&self, field: Field, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut s = self.sim()?;
        let (n, d) = (s.fluid_len(), s.dimension());
        let name = field.name();
        let a: PyArrayLikeDyn<'_, f64, AllowTypeChange> = value.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "{name}: expected an array of numbers of shape ({n}, {d})"
            ))
        })?;
        if a.shape() != [n, d] {
            let shape: Vec<String> = a.shape().iter().map(usize::to_string).collect();
            return Err(PyValueError::new_err(format!(
                "{name}: expected shape ({n}, {d}), got ({})",
                shape.join(", ")
            )));
        }
        let values: Vec<f64> = a.as_array().iter().copied().collect();
        s.set_field(field, &values)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Steps while `more` holds, in stretches of at most 50 ms of wall time (GIL released,
    /// each stretch on a worker of the thread pool, `SceneSimulation::step_while`), Ctrl-C
    /// honoured between stretches. `more` is asked only when a step follows a yes.
    fn advance_while(
        &self,
        py: Python<'_>,
        more: impl Fn(&SceneSimulation) -> bool + Send + Sync,
    ) -> PyResult<()> {
        use std::sync::atomic::AtomicBool;
        let finished = AtomicBool::new(false);
        while !finished.load(Relaxed) {
            py.detach(|| -> PyResult<()> {
                let mut s = self.sim()?;
                let stretch = std::time::Instant::now();
                s.step_while(|s| {
                    if stretch.elapsed() >= STRETCH {
                        return false;
                    }
                    let go = more(s);
                    finished.store(!go, Relaxed);
                    go
                })
                .map_err(run_error)
            })?;
            py.check_signals()?;
        }
        Ok(())
    }

    /// The index of body `name` in `bodies` (scene order).
    fn body_index(bodies: &[BodyReport], name: &str) -> PyResult<usize> {
        bodies.iter().position(|b| b.name == name).ok_or_else(|| {
            let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
            PyKeyError::new_err(format!("no body named `{name}` (bodies: {names:?})"))
        })
    }
}

#[pymethods]
impl Simulation {
    /// Builds the simulation of a Scene, a dict of scene keys or a scene file path.
    #[new]
    fn new(py: Python<'_>, scene: &Bound<'_, PyAny>) -> PyResult<Self> {
        let scene = scene_of(scene)?;
        let sim = py
            .detach(|| SceneSimulation::new(&scene))
            .map_err(scene_error)?;
        Ok(Simulation {
            inner: Mutex::new(sim),
        })
    }

    /// The scene of an MCAP log, restored to its last checkpoint.
    #[staticmethod]
    fn resume(py: Python<'_>, log: std::path::PathBuf) -> PyResult<Self> {
        let sim = py
            .detach(|| SceneSimulation::resume(&log))
            .map_err(run_error)?;
        Ok(Simulation {
            inner: Mutex::new(sim),
        })
    }

    /// Takes n steps (GIL released, Ctrl-C honoured within 50 ms or one step); returns the last step's stats.
    #[pyo3(signature = (n = 1))]
    fn step<'py>(&self, py: Python<'py>, n: u64) -> PyResult<Bound<'py, PyAny>> {
        // This call's own n steps, whatever other threads step in between.
        let left = std::sync::atomic::AtomicU64::new(n);
        self.advance_while(py, |_| {
            left.fetch_update(Relaxed, Relaxed, |k| k.checked_sub(1))
                .is_ok()
        })?;
        self.stats(py)
    }

    /// Steps for `time` simulated seconds or `steps` steps (default: the scene's run table); returns summary().
    #[pyo3(signature = (time = None, steps = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        time: Option<f64>,
        steps: Option<u64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (span, start) = {
            let s = self.sim()?;
            (
                Span::resolve(steps, time, s.scene()).map_err(run_error)?,
                (s.steps(), s.time()),
            )
        };
        self.advance_while(py, |s| !span.reached(s, start))?;
        self.summary(py)
    }

    /// Starts an MCAP log at `path` (frame every `every` s, checkpoint every `checkpoint_every` s).
    #[pyo3(signature = (path, every = None, checkpoint_every = None, compression = None, fields = None))]
    fn record(
        &self,
        path: std::path::PathBuf,
        every: Option<f64>,
        checkpoint_every: Option<f64>,
        compression: Option<String>,
        fields: Option<Vec<String>>,
    ) -> PyResult<()> {
        let mut s = self.sim()?;
        let mut o = s.scene().output.clone();
        o.frame_interval = every.unwrap_or(o.frame_interval);
        o.checkpoint_interval = checkpoint_every.unwrap_or(o.checkpoint_interval);
        if let Some(c) = compression {
            o.compression = named("output.compression", &c)?;
        }
        if let Some(f) = fields {
            o.fields = f
                .iter()
                .map(|name| named("output.fields", name))
                .collect::<PyResult<_>>()?;
        }
        s.record(&path, Some(o)).map_err(run_error)
    }

    /// Writes a last frame and checkpoint and closes the log.
    fn stop_recording(&self) -> PyResult<()> {
        self.sim()?.stop_recording().map_err(run_error)
    }

    /// True while a log is open.
    #[getter]
    fn recording(&self) -> PyResult<bool> {
        Ok(self.sim()?.is_recording())
    }

    /// 2 or 3.
    #[getter]
    fn dimension(&self) -> PyResult<usize> {
        Ok(self.sim()?.dimension())
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.sim()?.time())
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        Ok(self.sim()?.steps())
    }

    /// Number of fluid particles.
    #[getter]
    fn fluid_count(&self) -> PyResult<usize> {
        Ok(self.sim()?.fluid_len())
    }

    /// Number of boundary particles (walls and bodies).
    #[getter]
    fn boundary_count(&self) -> PyResult<usize> {
        Ok(self.sim()?.boundary_len())
    }

    /// The scene, every default filled in.
    #[getter]
    fn scene<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(self.sim()?.scene())
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        py.import("splashdown")?
            .getattr("Scene")?
            .call_method1("from_json", (text,))
    }

    /// Statistics of the last step (dict).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = splashdown::mcap::stats_json(self.sim()?.stats());
        json_to_py(py, &v)
    }

    /// The command line's JSON summary of the steps since the build or resume (dict).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.sim()?.summary())
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }

    /// Particle ids, ascending: the row order of every field.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let ids: Vec<u32> = self.sim()?.ids();
        Ok(PyArray1::from_vec(py, ids).into_any())
    }

    /// (N, dimension) float64 copy of the positions (m); settable.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, Field::Positions)
    }

    #[setter]
    fn set_positions(&self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set_field(Field::Positions, value)
    }

    /// (N, dimension) float64 copy of the velocities (m/s); settable.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, Field::Velocities)
    }

    #[setter]
    fn set_velocities(&self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set_field(Field::Velocities, value)
    }

    /// (N,) float64 copy of the densities, eq. (15).
    #[getter]
    fn densities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, Field::Densities)
    }

    /// (N,) float64 copy of the pressures (Pa).
    #[getter]
    fn pressures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, Field::Pressures)
    }

    /// Every body's state and last fluid load, in scene order (list of dicts).
    #[getter]
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.sim()?
            .bodies()
            .iter()
            .map(|b| body_dict(py, b))
            .collect()
    }

    /// One body's state and last fluid load (dict); KeyError for an unknown name.
    fn body<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
        let bodies = self.sim()?.bodies();
        body_dict(py, &bodies[Self::body_index(&bodies, name)?])
    }

    /// Prescribes the linear (and angular) velocity of a kinematic body from the next step on.
    #[pyo3(signature = (name, linear_velocity, angular_velocity = None))]
    fn set_body_motion(
        &self,
        name: &str,
        linear_velocity: &Bound<'_, PyAny>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let mut s = self.sim()?;
        let k = Self::body_index(&s.bodies(), name)?;
        let d = s.dimension();
        let spin = if d == 2 { 1 } else { 3 };
        let v = float_vector("linear_velocity", linear_velocity, d)?;
        let w = match angular_velocity {
            Some(w) => float_vector("angular_velocity", w, spin)?,
            None => vec![0.0; spin],
        };
        s.set_motion(k, &v, &w).map_err(scene_error)
    }

    fn __repr__(&self) -> PyResult<String> {
        let s = self.sim()?;
        Ok(format!(
            "Simulation(scene={:?}, dimension={}, fluid={}, boundary={}, bodies={}, time={:.6}, steps={})",
            s.scene().name,
            s.dimension(),
            s.fluid_len(),
            s.boundary_len(),
            s.scene().body.len(),
            s.time(),
            s.steps()
        ))
    }
}

/// The longest stretch of stepping between two looks at Ctrl-C.
const STRETCH: std::time::Duration = std::time::Duration::from_millis(50);

/// A scene-file name of a closed set (`"lz4"`, `"velocity"`, ...), or a ValueError naming
/// the argument.
fn named<E: serde::de::DeserializeOwned>(key: &str, name: &str) -> PyResult<E> {
    splashdown::scene::parse_name(name).map_err(|e| PyValueError::new_err(format!("{key}: {e}")))
}
