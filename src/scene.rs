//! Scene files (TOML or JSON): what a run simulates. Every key is documented in
//! `scenes/README.md`; unknown keys are rejected, and every error names the key.

use serde::{Deserialize, Serialize};
use sph_core::{
    BoundaryModel, BoundaryPressure, DensityNorm, Real, SimulationBuilder, SolverKind, SphError,
    Vector,
};
use std::path::Path;

/// Errors from reading or checking a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The text is not a valid scene (syntax, unknown key, wrong type).
    #[error("{path}: {message}")]
    Parse {
        /// File.
        path: String,
        /// The parser's message (names key, line and column).
        message: String,
    },
    /// A value is out of range.
    #[error("{path}: key `{key}`: {message}")]
    Invalid {
        /// File (or `<scene>` when built in code).
        path: String,
        /// The key.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The solver refused the scene.
    #[error("{path}: {source}")]
    Solver {
        /// File.
        path: String,
        /// The solver's error.
        source: SphError,
    },
    /// A body could not be coupled.
    #[error("{path}: {source}")]
    Coupling {
        /// File.
        path: String,
        /// The coupling's error.
        source: sph_coupling::CouplingError,
    },
}

/// PCISPH settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PcisphConfig {
    /// Target density error η (fraction, e.g. 0.01).
    pub eta: f64,
    /// The norm η bounds: `"max"` or `"mean"` (see [`sph_core::DensityNorm`]).
    pub norm: String,
    /// Minimum iterations per step.
    pub min_iterations: u32,
    /// Maximum iterations per step.
    pub max_iterations: u32,
    /// Fraction of the previous step's pressures to start from, in [0, 1).
    pub warm_start: f64,
}

impl Default for PcisphConfig {
    fn default() -> Self {
        PcisphConfig {
            eta: 0.01,
            norm: "max".into(),
            min_iterations: 2,
            max_iterations: 100,
            warm_start: 0.0,
        }
    }
}

/// DFSPH settings (`[dfsph]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DfsphConfig {
    /// Target mean (or max) density error η of the constant-density solve (fraction).
    pub eta: f64,
    /// Bound η_v on the density change per step `Δt Dρ/Dt / ρ0` of the divergence-free
    /// solve (fraction).
    pub divergence_eta: f64,
    /// The norm both bounds apply to: `"mean"` (default) or `"max"`.
    pub norm: String,
    /// Minimum iterations of each solve.
    pub min_iterations: u32,
    /// Maximum iterations of the constant-density solve.
    pub max_iterations: u32,
    /// Maximum iterations of the divergence-free solve (0: no divergence-free solve).
    pub divergence_max_iterations: u32,
    /// Fraction of the previous step's pressures both solves start from, in [0, 1].
    pub warm_start: f64,
}

impl Default for DfsphConfig {
    fn default() -> Self {
        // 1%: the study's choice (docs/results.md: η = 0.1% sits on no Pareto front, and
        // near the lattice-density floor of the mean compression it ran into the iteration
        // cap in the stress suite's 50-across tank).
        match SolverKind::dfsph(0.01) {
            SolverKind::Dfsph {
                eta,
                divergence_eta,
                min_iterations,
                max_iterations,
                divergence_max_iterations,
                warm_start,
                ..
            } => DfsphConfig {
                eta,
                divergence_eta,
                norm: "mean".into(),
                min_iterations,
                max_iterations,
                divergence_max_iterations,
                warm_start,
            },
            _ => unreachable!("SolverKind::dfsph builds DFSPH settings"),
        }
    }
}

/// Fluid-body coupling (`[coupling]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingConfig {
    /// `"strong"` (default: bodies inside the PCISPH or DFSPH pressure solve; WCSPH couples weakly
    /// either way) or `"weak"` (explicit, staggered).
    pub mode: sph_coupling::CouplingMode,
}

/// Step size control, eqs. (30)-(32).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimeStepConfig {
    /// CFL factor of eq. (30), in (0, 1).
    pub cfl: f64,
    /// Viscous factor of eq. (31), in (0, 1).
    pub viscous: f64,
    /// PCISPH force factor, in (0, 1).
    pub force: f64,
    /// Upper bound on Δt (s).
    pub max_dt: f64,
}

impl Default for TimeStepConfig {
    fn default() -> Self {
        TimeStepConfig {
            cfl: 0.4,
            viscous: 0.4,
            force: 0.25,
            max_dt: 0.005,
        }
    }
}

/// How long to run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Number of steps.
    pub steps: Option<u64>,
    /// Simulated end time (s).
    pub end_time: Option<f64>,
}

/// A block of fluid on the lattice of spacing `d`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidBlock {
    /// Lower corner (m).
    pub min: Vec<f64>,
    /// Upper corner (m).
    pub max: Vec<f64>,
    /// Initial velocity (m/s); zero if absent.
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Adds the Taylor-Green vortex of this speed `U` (m/s) with the block's size as period
    /// (2D): `u = −U cos(2πx/Lx) sin(2πy/Ly)`, `v = U sin(2πx/Lx) cos(2πy/Ly)`.
    #[serde(default)]
    pub taylor_green_speed: Option<f64>,
    /// `"square"` (the default): the axis-aligned lattice of `sampling::lattice_block`;
    /// `"turned"` (2D): the same lattice turned by 36.87°, `sampling::turned_lattice_block`.
    #[serde(default = "default_lattice")]
    pub lattice: String,
}

/// A static box container: `[min, max]` is the region the fluid may fill.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Container {
    /// Lower corner of the fluid region (m).
    pub min: Vec<f64>,
    /// Upper corner of the fluid region (m).
    pub max: Vec<f64>,
    /// Leave the top face (last axis) open.
    #[serde(default)]
    pub open_top: bool,
    /// Velocity (m/s) with which the lid (top face) slides in its own plane.
    #[serde(default)]
    pub lid_velocity: Option<Vec<f64>>,
}

/// Periodic axes: `x = [min, max]` makes the first axis wrap over that period.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicConfig {
    /// Period of the first axis (m).
    #[serde(default)]
    pub x: Option<Vec<f64>>,
    /// Period of the second axis (m).
    #[serde(default)]
    pub y: Option<Vec<f64>>,
    /// Period of the third axis (m).
    #[serde(default)]
    pub z: Option<Vec<f64>>,
}

impl PeriodicConfig {
    /// `(axis, key, [min, max])` of each periodic axis.
    fn axes(&self) -> impl Iterator<Item = (usize, &'static str, &Vec<f64>)> {
        [
            ("periodic.x", &self.x),
            ("periodic.y", &self.y),
            ("periodic.z", &self.z),
        ]
        .into_iter()
        .enumerate()
        .filter_map(|(a, (k, v))| v.as_ref().map(|v| (a, k, v)))
    }
}

fn default_f64<const N: u32>() -> f64 {
    N as f64
}
fn default_lattice() -> String {
    "square".into()
}
fn default_true() -> bool {
    true
}
fn default_alpha() -> f64 {
    0.02
}
fn default_c() -> f64 {
    20.0
}
fn default_precision() -> String {
    "f64".into()
}
fn default_solver() -> String {
    "wcsph".into()
}
fn default_boundary() -> String {
    "single".into()
}

/// Logging to MCAP (`[output]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Log file; none by default (the command line's `--out` overrides it).
    pub path: Option<String>,
    /// Simulated time between point-cloud frames (s).
    pub frame_interval: f64,
    /// Simulated time between checkpoints (s).
    pub checkpoint_interval: f64,
    /// `"lz4"`, `"zstd"` or `"none"`.
    pub compression: String,
    /// Point-cloud fields beyond positions: any of `"velocity"`, `"density"` (density and pressure).
    pub fields: Vec<String>,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            path: None,
            frame_interval: 1.0 / 60.0,
            checkpoint_interval: 0.5,
            compression: "lz4".into(),
            fields: vec!["velocity".into(), "density".into()],
        }
    }
}

/// A complete scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name, for reports.
    #[serde(default)]
    pub name: String,
    /// 2 or 3.
    pub dimension: usize,
    /// `"f64"` or `"f32"`.
    #[serde(default = "default_precision")]
    pub precision: String,
    /// Fluid particle spacing d (m).
    pub spacing: f64,
    /// Rest density ρ0 (kg/m^D).
    #[serde(default = "default_f64::<1000>")]
    pub rest_density: f64,
    /// h/d.
    #[serde(default = "default_f64::<1>")]
    pub smoothing_ratio: f64,
    /// Speed of sound c (m/s).
    #[serde(default = "default_c")]
    pub sound_speed: f64,
    /// Artificial viscosity α.
    #[serde(default = "default_alpha")]
    pub viscosity: f64,
    /// Laminar kinematic viscosity ν (m²/s).
    #[serde(default)]
    pub kinematic_viscosity: f64,
    /// Background pressure (Pa): lets the pressure fall below zero in flows without a free
    /// surface.
    #[serde(default)]
    pub background_pressure: f64,
    /// False for a fluid that fills its domain: pressures are not clamped at `−p_b`.
    #[serde(default = "default_true")]
    pub free_surface: bool,
    /// Particle shifting coefficient A (0: off).
    #[serde(default)]
    pub particle_shifting: f64,
    /// Periodic axes.
    #[serde(default)]
    pub periodic: PeriodicConfig,
    /// Gravity vector (m/s²); default −9.81 along the last axis.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    /// Gravity ramp time (s).
    #[serde(default)]
    pub gravity_ramp: f64,
    /// `"wcsph"`, `"pcisph"` or `"dfsph"`.
    #[serde(default = "default_solver")]
    pub solver: String,
    /// `"single"`, `"single-uncorrected"` or `"multi"`.
    #[serde(default = "default_boundary")]
    pub boundary: String,
    /// How walls take part in the pressure force: `"one-sided"` (eq. 16) or
    /// `"extrapolated"` (wall pressures extrapolated from the fluid, Adami et al. 2012).
    #[serde(default)]
    pub boundary_pressure: BoundaryPressure,
    /// Spacing of wall samples as a multiple of `spacing`.
    #[serde(default = "default_f64::<1>")]
    pub wall_spacing: f64,
    /// Steps between Z-order reorderings.
    #[serde(default = "default_f64::<10>")]
    pub reorder_interval: f64,
    /// Verlet skin of the neighbour lists, in spacings (0: search every step); default
    /// 0.3 for WCSPH, 0 for PCISPH.
    #[serde(default)]
    pub neighbor_skin: Option<f64>,
    /// Blow-up guard: stop when any particle's `ρ/ρ0 − 1` exceeds this (default 1).
    #[serde(default = "default_f64::<1>")]
    pub density_error_limit: f64,
    /// Memory limit in MiB (default: the machine's available memory).
    #[serde(default)]
    pub memory_limit_mib: Option<u64>,
    /// PCISPH settings.
    #[serde(default)]
    pub pcisph: PcisphConfig,
    /// DFSPH settings.
    #[serde(default)]
    pub dfsph: DfsphConfig,
    /// Fluid-body coupling.
    #[serde(default)]
    pub coupling: CouplingConfig,
    /// Step size control.
    #[serde(default)]
    pub time_step: TimeStepConfig,
    /// Duration.
    #[serde(default)]
    pub run: RunConfig,
    /// Fluid blocks.
    #[serde(default)]
    pub fluid: Vec<FluidBlock>,
    /// Containers.
    #[serde(default)]
    pub container: Vec<Container>,
    /// Rigid bodies, two-way coupled (see [`crate::bodies::Body`]).
    #[serde(default)]
    pub body: Vec<crate::bodies::Body>,
    /// Logging.
    #[serde(default)]
    pub output: OutputConfig,
}

impl Scene {
    /// Reads a scene from a `.toml` or `.json` file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: p.clone(),
            source,
        })?;
        let json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let mut scene = if json {
            Scene::from_json_str(&text, &p)?
        } else {
            Scene::from_toml_str(&text, &p)?
        };
        if scene.name.is_empty() {
            scene.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        Ok(scene)
    }

    /// Parses TOML text; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scene, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Parse {
            path: origin.into(),
            message: e.to_string().trim().replace('\n', " "),
        })
    }

    /// Parses JSON text; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Scene, SceneError> {
        serde_json::from_str(text).map_err(|e| SceneError::Parse {
            path: origin.into(),
            message: e.to_string(),
        })
    }

    pub(crate) fn invalid(&self, key: impl Into<String>, message: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            path: self.origin(),
            key: key.into(),
            message: message.into(),
        }
    }

    pub(crate) fn origin(&self) -> String {
        if self.name.is_empty() {
            "<scene>".into()
        } else {
            format!("scene `{}`", self.name)
        }
    }

    /// The log options of `[output]`, checked.
    pub fn log_options(&self) -> Result<sph_mcap::LogOptions, SceneError> {
        let o = &self.output;
        for (key, v) in [
            ("output.frame_interval", o.frame_interval),
            ("output.checkpoint_interval", o.checkpoint_interval),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(self.invalid(key, format!("{v} must be finite and > 0")));
            }
        }
        let compression = sph_mcap::Compression::from_name(&o.compression).ok_or_else(|| {
            self.invalid(
                "output.compression",
                format!(
                    "`{}` is not one of \"lz4\", \"zstd\", \"none\"",
                    o.compression
                ),
            )
        })?;
        if let Some(f) = o
            .fields
            .iter()
            .find(|f| f.as_str() != "velocity" && f.as_str() != "density")
        {
            return Err(self.invalid(
                "output.fields",
                format!("`{f}` is not one of \"velocity\", \"density\""),
            ));
        }
        Ok(sph_mcap::LogOptions {
            frame_interval: o.frame_interval,
            checkpoint_interval: o.checkpoint_interval,
            compression,
            velocities: o.fields.iter().any(|f| f == "velocity"),
            densities: o.fields.iter().any(|f| f == "density"),
        })
    }

    /// The density norm named `name` at scene key `key`.
    fn density_norm(&self, key: &str, name: &str) -> Result<DensityNorm, SceneError> {
        DensityNorm::from_name(name)
            .ok_or_else(|| self.invalid(key, format!("`{name}` is not one of \"max\", \"mean\"")))
    }

    /// The solver choice with its settings.
    pub fn solver_kind(&self) -> Result<SolverKind, SceneError> {
        match self.solver.as_str() {
            "wcsph" => Ok(SolverKind::Wcsph),
            "pcisph" => Ok(SolverKind::Pcisph {
                eta: self.pcisph.eta,
                norm: self.density_norm("pcisph.norm", &self.pcisph.norm)?,
                min_iterations: self.pcisph.min_iterations,
                max_iterations: self.pcisph.max_iterations,
                warm_start: self.pcisph.warm_start,
            }),
            "dfsph" => Ok(SolverKind::Dfsph {
                eta: self.dfsph.eta,
                divergence_eta: self.dfsph.divergence_eta,
                norm: self.density_norm("dfsph.norm", &self.dfsph.norm)?,
                min_iterations: self.dfsph.min_iterations,
                max_iterations: self.dfsph.max_iterations,
                divergence_max_iterations: self.dfsph.divergence_max_iterations,
                warm_start: self.dfsph.warm_start,
            }),
            s => Err(self.invalid(
                "solver",
                format!("`{s}` is not one of \"wcsph\", \"pcisph\", \"dfsph\""),
            )),
        }
    }

    /// The boundary model.
    pub fn boundary_model(&self) -> Result<BoundaryModel, SceneError> {
        BoundaryModel::from_name(&self.boundary).ok_or_else(|| {
            self.invalid(
                "boundary",
                format!(
                    "`{}` is not one of \"single\", \"single-uncorrected\", \"multi\"",
                    self.boundary
                ),
            )
        })
    }

    /// Checks the keys that do not depend on the precision: dimension, precision, vector lengths.
    pub fn check(&self) -> Result<(), SceneError> {
        if self.dimension != 2 && self.dimension != 3 {
            return Err(self.invalid("dimension", format!("{} is not 2 or 3", self.dimension)));
        }
        if self.precision != "f64" && self.precision != "f32" {
            return Err(self.invalid(
                "precision",
                format!("`{}` is not \"f64\" or \"f32\"", self.precision),
            ));
        }
        self.solver_kind()?;
        self.boundary_model()?;
        if self.fluid.is_empty() {
            return Err(self.invalid("fluid", "no fluid block: add at least one [[fluid]] table"));
        }
        let d = self.dimension;
        let check_vec = |key: String, v: &[f64]| {
            if v.len() != d {
                Err(self.invalid(key, format!("expected {d} components, got {}", v.len())))
            } else if v.iter().any(|x| !x.is_finite()) {
                Err(self.invalid(key, format!("{v:?} is not finite")))
            } else {
                Ok(())
            }
        };
        if let Some(g) = &self.gravity {
            check_vec("gravity".into(), g)?;
        }
        for (k, b) in self.fluid.iter().enumerate() {
            check_vec(format!("fluid[{k}].min"), &b.min)?;
            check_vec(format!("fluid[{k}].max"), &b.max)?;
            if let Some(v) = &b.velocity {
                check_vec(format!("fluid[{k}].velocity"), v)?;
            }
            if let Some(u) = b.taylor_green_speed {
                if d != 2 || !u.is_finite() {
                    return Err(self.invalid(
                        format!("fluid[{k}].taylor_green_speed"),
                        format!("{u}: the vortex is 2D and its speed must be finite"),
                    ));
                }
            }
            match b.lattice.as_str() {
                "square" => {}
                "turned" if d == 2 => {
                    // Across a periodic seam the turned lattice continues only over sides
                    // that are multiples of 5 d.
                    for (axis, name, _) in self.periodic.axes() {
                        let fives = (b.max[axis] - b.min[axis]) / (5.0 * self.spacing);
                        if (fives - fives.round()).abs() > 1e-6 || fives.round() < 1.0 {
                            return Err(self.invalid(
                                format!("fluid[{k}].lattice"),
                                format!("\"turned\": the block's side along {name} ({} m) must be a multiple of 5 x spacing ({} m)", b.max[axis] - b.min[axis], 5.0 * self.spacing),
                            ));
                        }
                    }
                }
                other => {
                    return Err(self.invalid(
                        format!("fluid[{k}].lattice"),
                        format!("{other:?}: expected \"square\", or \"turned\" in 2D"),
                    ))
                }
            }
        }
        for (k, c) in self.container.iter().enumerate() {
            check_vec(format!("container[{k}].min"), &c.min)?;
            check_vec(format!("container[{k}].max"), &c.max)?;
            if let Some(v) = &c.lid_velocity {
                check_vec(format!("container[{k}].lid_velocity"), v)?;
                if c.open_top {
                    return Err(self.invalid(
                        format!("container[{k}].lid_velocity"),
                        "an open-topped container has no lid",
                    ));
                }
            }
        }
        for (axis, key, range) in self.periodic.axes() {
            if axis >= d {
                return Err(self.invalid(key, format!("the scene is {d}D")));
            }
            if range.len() != 2 || range[0].partial_cmp(&range[1]) != Some(std::cmp::Ordering::Less)
            {
                return Err(
                    self.invalid(key, format!("{range:?} is not [min, max] with min < max"))
                );
            }
        }
        if let Some(t) = self.run.end_time {
            if !(t.is_finite() && t > 0.0) {
                return Err(self.invalid("run.end_time", format!("{t} must be finite and > 0")));
            }
        }
        if !(self.reorder_interval >= 1.0 && self.reorder_interval.fract() == 0.0) {
            return Err(self.invalid(
                "reorder_interval",
                format!("{} must be a whole number >= 1", self.reorder_interval),
            ));
        }
        // The solver's own range checks (spacing, densities, sound speed, CFL factors, ...).
        let params = match self.dimension {
            2 => self.builder_unchecked::<f64, 2>()?.params_mut().validate(),
            _ => self.builder_unchecked::<f64, 3>()?.params_mut().validate(),
        };
        params.map_err(|source| SceneError::Solver {
            path: self.origin(),
            source,
        })
    }

    /// Builds the simulation in precision `T` and dimension `D` (which must match
    /// `dimension`), without bodies (see [`Self::build_coupled_2d`] for scenes with bodies).
    pub fn build<T: Real, const D: usize>(&self) -> Result<sph_core::Simulation<T, D>, SceneError> {
        if !self.body.is_empty() {
            return Err(self.invalid(
                "body",
                "this scene has bodies: build it with build_coupled_2d / build_coupled_3d",
            ));
        }
        self.builder::<T, D>()?
            .build()
            .map_err(|source| SceneError::Solver {
                path: self.origin(),
                source,
            })
    }

    /// Builds a 2D scene with its bodies coupled through rapier2d.
    pub fn build_coupled_2d<T: Real>(&self) -> Result<sph_coupling::Coupled2<T>, SceneError> {
        let fluid = self.builder::<T, 2>()?;
        let (world, specs) = crate::bodies::dim2::insert(self)?;
        let mut coupled =
            sph_coupling::Coupled::new(fluid, world, specs).map_err(|e| self.coupling_error(e))?;
        coupled.set_mode(self.coupling.mode);
        Ok(coupled)
    }

    /// Builds a 3D scene with its bodies coupled through rapier3d.
    pub fn build_coupled_3d<T: Real>(&self) -> Result<sph_coupling::Coupled3<T>, SceneError> {
        let fluid = self.builder::<T, 3>()?;
        let (world, specs) = crate::bodies::dim3::insert(self)?;
        let mut coupled =
            sph_coupling::Coupled::new(fluid, world, specs).map_err(|e| self.coupling_error(e))?;
        coupled.set_mode(self.coupling.mode);
        Ok(coupled)
    }

    fn coupling_error(&self, e: sph_coupling::CouplingError) -> SceneError {
        match e {
            sph_coupling::CouplingError::Fluid(source) => SceneError::Solver {
                path: self.origin(),
                source,
            },
            source => SceneError::Coupling {
                path: self.origin(),
                source,
            },
        }
    }

    /// The fluid part of the scene as a builder.
    fn builder<T: Real, const D: usize>(&self) -> Result<SimulationBuilder<T, D>, SceneError> {
        self.check()?;
        self.builder_unchecked()
    }

    /// [`Self::builder`] after the structural checks of [`Self::check`].
    fn builder_unchecked<T: Real, const D: usize>(
        &self,
    ) -> Result<SimulationBuilder<T, D>, SceneError> {
        if D != self.dimension {
            return Err(self.invalid(
                "dimension",
                format!("scene is {}D, built as {D}D", self.dimension),
            ));
        }
        let v = |x: &[f64]| Vector::<T, D>::from_fn(|a, _| sph_core::real(x[a]));
        let r = sph_core::real::<T>;
        let mut b = SimulationBuilder::<T, D>::new(r(self.spacing), r(self.rest_density))
            .solver(self.solver_kind()?)
            .boundary_model(self.boundary_model()?)
            .sound_speed(r(self.sound_speed))
            .viscosity(r(self.viscosity))
            .gravity_ramp(r(self.gravity_ramp))
            .wall_spacing_ratio(r(self.wall_spacing));
        if let Some(g) = &self.gravity {
            b = b.gravity(v(g));
        }
        {
            let p = b.params_mut();
            p.smoothing_ratio = r(self.smoothing_ratio);
            p.cfl = r(self.time_step.cfl);
            p.viscous_cfl = r(self.time_step.viscous);
            p.force_cfl = r(self.time_step.force);
            p.max_dt = r(self.time_step.max_dt);
            p.reorder_interval = self.reorder_interval as u32;
            p.neighbor_skin = self.neighbor_skin.map(r);
            p.memory_limit_bytes = self
                .memory_limit_mib
                .map(|m| m << 20)
                .or_else(available_memory);
            p.density_error_limit = r(self.density_error_limit);
        }
        {
            let p = b.params_mut();
            p.kinematic_viscosity = r(self.kinematic_viscosity);
            p.background_pressure = r(self.background_pressure);
            p.free_surface = self.free_surface;
            p.particle_shifting = r(self.particle_shifting);
            p.boundary_pressure = self.boundary_pressure;
        }
        // Lattice blocks other than the square one are generated here, point by point:
        // their count is checked first, so a tiny spacing is an error, not a hang.
        if self
            .fluid
            .iter()
            .any(|f| f.lattice != "square" || f.taylor_green_speed.is_some())
        {
            let count: f64 = self
                .fluid
                .iter()
                .map(|f| {
                    (0..D)
                        .map(|a| ((f.max[a] - f.min[a]) / self.spacing).abs().floor() + 1.0)
                        .product::<f64>()
                })
                .sum();
            sph_core::budget::check_particle_budget(b.params_mut(), count, 0.0).map_err(
                |source| SceneError::Solver {
                    path: self.origin(),
                    source,
                },
            )?;
        }
        for f in &self.fluid {
            let vel = f
                .velocity
                .as_deref()
                .map(v)
                .unwrap_or_else(Vector::<T, D>::zeros);
            let (lo, hi) = (v(&f.min), v(&f.max));
            match (f.taylor_green_speed, f.lattice.as_str()) {
                (None, "square") => b = b.fluid_block_with_velocity(lo, hi, vel),
                (u, lattice) => {
                    let points = if lattice == "turned" {
                        turned_lattice(&lo, &hi, self.spacing)
                    } else {
                        sph_core::sampling::lattice_block(&lo, &hi, r(self.spacing))
                    };
                    let swirl = |x: &Vector<T, D>| {
                        u.map_or_else(Vector::<T, D>::zeros, |u| taylor_green(x, &lo, &hi, u))
                    };
                    b = b.fluid_particles(points.into_iter().map(|x| (x, vel + swirl(&x))));
                }
            }
        }
        for c in &self.container {
            b = match &c.lid_velocity {
                Some(lid) => b.container_with_lid(v(&c.min), v(&c.max), v(lid)),
                None => b.container(v(&c.min), v(&c.max), c.open_top),
            };
        }
        for (axis, _, range) in self.periodic.axes() {
            b = b.periodic(axis, r(range[0]), r(range[1]));
        }
        Ok(b)
    }
}

/// `sampling::turned_lattice_block` over `[lo, hi]` (2D; the caller has checked the
/// dimension).
fn turned_lattice<T: Real, const D: usize>(
    lo: &Vector<T, D>,
    hi: &Vector<T, D>,
    d: f64,
) -> Vec<Vector<T, D>> {
    let flat =
        |x: &Vector<T, D>| Vector::<f64, 2>::new(sph_core::to_f64(x[0]), sph_core::to_f64(x[1]));
    sph_core::sampling::turned_lattice_block(&flat(lo), &flat(hi), d)
        .into_iter()
        .map(|p| Vector::<T, D>::from_fn(|a, _| sph_core::real(p[a])))
        .collect()
}

/// Velocity of the Taylor-Green vortex of speed `u` with period `[lo, hi]` at `x` (2D; the
/// caller has checked the dimension): `(−U cos kx sin ky, U sin kx cos ky)`.
fn taylor_green<T: Real, const D: usize>(
    x: &Vector<T, D>,
    lo: &Vector<T, D>,
    hi: &Vector<T, D>,
    u: f64,
) -> Vector<T, D> {
    let phase =
        |a: usize| 2.0 * std::f64::consts::PI * sph_core::to_f64((x[a] - lo[a]) / (hi[a] - lo[a]));
    let (kx, ky) = (phase(0), phase(1));
    let mut out = Vector::<T, D>::zeros();
    out[0] = sph_core::real(-u * kx.cos() * ky.sin());
    out[1] = sph_core::real(u * kx.sin() * ky.cos());
    out
}

pub use sph_core::budget::available_memory;
