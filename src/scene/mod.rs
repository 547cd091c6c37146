//! Scene files (TOML or JSON): what a run simulates, as data. Every key is documented in
//! `scenes/README.md`; unknown keys and names outside a closed set are rejected by the
//! parser, with the key's path in the message. Building a simulation from a scene, and the
//! range checks that go with it, live in the crate's `build` module (`Scene::build` and friends).

mod body;

pub use body::{Body, Shape};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sph_core::{
    BoundaryModel, BoundaryPressure, DensityForm, DensityNorm, PressureGradient, SolverKind,
    SolverParams, SphError,
};
use sph_mcap::Compression;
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

/// Floating-point precision of the fluid state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// Single precision.
    F32,
    /// Double precision (the default).
    #[default]
    F64,
}

/// The pressure solver (its settings are the `[pcisph]` and `[dfsph]` tables).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Weakly compressible SPH, equation of state (3) (the default).
    #[default]
    Wcsph,
    /// Predictive-corrective incompressible SPH.
    Pcisph,
    /// Divergence-free SPH.
    Dfsph,
}

/// The lattice a fluid block is sampled on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Lattice {
    /// The axis-aligned lattice of `sampling::lattice_block` (the default).
    #[default]
    Square,
    /// 2D: the same lattice turned by 36.87°, `sampling::turned_lattice_block`.
    Turned,
}

/// A point-cloud field logged beyond the positions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogField {
    /// Velocities.
    Velocity,
    /// Densities and pressures.
    Density,
}

/// The name a closed-set value has in scene files (its serde spelling: the one list).
pub fn name_of<E: Serialize>(value: &E) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        other => format!("{other:?}"),
    }
}

/// Parses a closed-set value from its scene-file name (for the command line and the
/// Python package); the error lists the valid names.
pub fn parse_name<E: DeserializeOwned>(name: &str) -> Result<E, String> {
    E::deserialize(serde::de::value::StrDeserializer::<serde::de::value::Error>::new(name))
        .map_err(|e| e.to_string())
}

/// The solver defaults every scene value falls back on: one home for them.
fn core_defaults() -> SolverParams<f64, 2> {
    SolverParams::new(1.0, 1.0)
}

/// PCISPH settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PcisphConfig {
    /// Target density error η (fraction, e.g. 0.01).
    pub eta: f64,
    /// The norm η bounds: `"max"` or `"mean"` (see [`sph_core::DensityNorm`]).
    pub norm: DensityNorm,
    /// Bound on the largest predicted compression beside η (fraction; absent: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_eta: Option<f64>,
    /// Minimum iterations per step.
    pub min_iterations: u32,
    /// Maximum iterations per step.
    pub max_iterations: u32,
    /// Fraction of the previous step's pressures to start from, in [0, 1).
    pub warm_start: f64,
    /// `C_H` of the head bound `Δt ≤ C_H h/√(|g| H)` when the solver is PCISPH, ≥ 0;
    /// absent: `[time_step] head`. PCISPH starts each step's pressures from zero, so its
    /// iteration must rebuild the column's weight within the step, and a scene may ask
    /// PCISPH for shorter steps without changing those of its DFSPH runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub head: Option<f64>,
}

impl Default for PcisphConfig {
    fn default() -> Self {
        let SolverKind::Pcisph {
            eta,
            norm,
            peak_eta: _,
            min_iterations,
            max_iterations,
            warm_start,
        } = SolverKind::pcisph(0.01)
        else {
            unreachable!("SolverKind::pcisph builds PCISPH settings")
        };
        PcisphConfig {
            eta,
            norm,
            peak_eta: None,
            min_iterations,
            max_iterations,
            warm_start,
            head: None,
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
    pub norm: DensityNorm,
    /// Bound on the largest predicted compression of the constant-density solve beside η
    /// (fraction; absent: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_eta: Option<f64>,
    /// Minimum iterations of the constant-density solve.
    pub min_iterations: u32,
    /// Maximum iterations of the constant-density solve.
    pub max_iterations: u32,
    /// Minimum iterations of the divergence-free solve.
    pub divergence_min_iterations: u32,
    /// Maximum iterations of the divergence-free solve (0: no divergence-free solve).
    pub divergence_max_iterations: u32,
    /// Fraction of the previous step's pressures both solves start from, in [0, 1].
    pub warm_start: f64,
    /// `C_cfl` of eq. (30) when the solver is DFSPH, in (0, 1); absent: `[time_step] cfl`.
    /// The divergence-free solve keeps longer steps stable, so a scene can ask DFSPH for
    /// longer ones without changing the step of its WCSPH or PCISPH runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cfl: Option<f64>,
}

impl Default for DfsphConfig {
    fn default() -> Self {
        // 1%: the study's choice (docs/results.md: η = 0.1% sits on no Pareto front, and
        // near the lattice-density floor of the mean compression it ran into the iteration
        // cap in the stress suite's 50-across tank).
        let SolverKind::Dfsph {
            eta,
            divergence_eta,
            norm,
            peak_eta: _,
            min_iterations,
            max_iterations,
            divergence_min_iterations,
            divergence_max_iterations,
            warm_start,
        } = SolverKind::dfsph(0.01)
        else {
            unreachable!("SolverKind::dfsph builds DFSPH settings")
        };
        DfsphConfig {
            eta,
            divergence_eta,
            norm,
            peak_eta: None,
            min_iterations,
            max_iterations,
            divergence_min_iterations,
            divergence_max_iterations,
            warm_start,
            cfl: None,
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
    /// Head factor of the incompressible solvers' bound `Δt ≤ C_H h/√(|g| H)`, `H` the
    /// fluid's extent along gravity, ≥ 0 (0, the default, leaves it out).
    pub head: f64,
    /// Upper bound on Δt (s).
    pub max_dt: f64,
}

impl Default for TimeStepConfig {
    fn default() -> Self {
        let p = core_defaults();
        TimeStepConfig {
            cfl: p.cfl,
            viscous: p.viscous_cfl,
            force: p.force_cfl,
            head: p.head_cfl,
            max_dt: p.max_dt,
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
    /// `"square"` (the default) or `"turned"` (2D).
    #[serde(default)]
    pub lattice: Lattice,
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
    pub(crate) fn axes(&self) -> impl Iterator<Item = (usize, &'static str, &Vec<f64>)> {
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

fn default_rest_density() -> f64 {
    1000.0
}
fn default_smoothing_ratio() -> f64 {
    core_defaults().smoothing_ratio
}
fn default_sound_speed() -> f64 {
    core_defaults().sound_speed
}
fn default_viscosity() -> f64 {
    core_defaults().viscosity_alpha
}
fn default_boundary_viscosity() -> f64 {
    core_defaults().boundary_viscosity
}
fn default_free_surface() -> bool {
    core_defaults().free_surface
}
fn default_boundary() -> BoundaryModel {
    core_defaults().boundary_model
}
fn default_density_form() -> DensityForm {
    core_defaults().density_form
}
fn default_density_diffusion() -> f64 {
    core_defaults().density_diffusion
}
fn default_wall_spacing() -> f64 {
    1.0
}
fn default_reorder_interval() -> f64 {
    f64::from(core_defaults().reorder_interval)
}
fn default_density_error_limit() -> f64 {
    core_defaults().density_error_limit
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
    pub compression: Compression,
    /// Point-cloud fields beyond positions: any of `"velocity"`, `"density"` (density and pressure).
    pub fields: Vec<LogField>,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            path: None,
            frame_interval: 1.0 / 60.0,
            checkpoint_interval: 0.5,
            compression: Compression::default(),
            fields: vec![LogField::Velocity, LogField::Density],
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
    #[serde(default)]
    pub precision: Precision,
    /// Fluid particle spacing d (m).
    pub spacing: f64,
    /// Rest density ρ0 (kg/m^D).
    #[serde(default = "default_rest_density")]
    pub rest_density: f64,
    /// h/d.
    #[serde(default = "default_smoothing_ratio")]
    pub smoothing_ratio: f64,
    /// Speed of sound c (m/s).
    #[serde(default = "default_sound_speed")]
    pub sound_speed: f64,
    /// Artificial viscosity α.
    #[serde(default = "default_viscosity")]
    pub viscosity: f64,
    /// Laminar kinematic viscosity ν (m²/s).
    #[serde(default)]
    pub kinematic_viscosity: f64,
    /// Factor on both viscosities between fluid and walls or bodies: 1 (default) no-slip
    /// as eq. (18), 0 free-slip.
    #[serde(default = "default_boundary_viscosity")]
    pub boundary_viscosity: f64,
    /// Background pressure (Pa): lets the pressure fall below zero in flows without a free
    /// surface.
    #[serde(default)]
    pub background_pressure: f64,
    /// False for a fluid that fills its domain: pressures are not clamped at `−p_b`.
    #[serde(default = "default_free_surface")]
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
    #[serde(default)]
    pub solver: Solver,
    /// `"single"`, `"single-uncorrected"` or `"multi"`.
    #[serde(default = "default_boundary")]
    pub boundary: BoundaryModel,
    /// How walls take part in the pressure force: `"one-sided"` (eq. 16) or
    /// `"extrapolated"` (wall pressures extrapolated from the fluid, Adami et al. 2012).
    #[serde(default)]
    pub boundary_pressure: BoundaryPressure,
    /// How the pressure sums turn pressures into forces: `"symmetric"` (eq. 28) or
    /// `"renormalised"` (each `P_i` weighted by the inverse of its packing's gradient
    /// moment, `sph_core::PressureGradient`).
    #[serde(default)]
    pub pressure_gradient: PressureGradient,
    /// WCSPH's densities: `"summation"` (eq. 15) or `"continuity"` (the continuity equation
    /// with δ-SPH diffusion, `sph_core::continuity`).
    #[serde(default = "default_density_form")]
    pub density_form: DensityForm,
    /// `δ` of the continuity form's density diffusion (0: none).
    #[serde(default = "default_density_diffusion")]
    pub density_diffusion: f64,
    /// Spacing of wall samples as a multiple of `spacing`.
    #[serde(default = "default_wall_spacing")]
    pub wall_spacing: f64,
    /// Steps between Z-order reorderings.
    #[serde(default = "default_reorder_interval")]
    pub reorder_interval: f64,
    /// Verlet skin of the neighbour lists, in spacings (0: search every step); default
    /// 0.3 for WCSPH, 0 for PCISPH.
    #[serde(default)]
    pub neighbor_skin: Option<f64>,
    /// Blow-up guard: stop when any particle's `ρ/ρ0 − 1` exceeds this (default 1).
    #[serde(default = "default_density_error_limit")]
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
    /// Rigid bodies, two-way coupled (see [`Body`]).
    #[serde(default)]
    pub body: Vec<Body>,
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
        let parse_error = |message: String| SceneError::Parse {
            path: origin.into(),
            message: message.trim().replace('\n', " "),
        };
        let de = toml::Deserializer::parse(text).map_err(|e| parse_error(e.to_string()))?;
        serde_path_to_error::deserialize(de).map_err(|e| parse_error(keyed(&e)))
    }

    /// Parses JSON text; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Scene, SceneError> {
        let mut de = serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(&mut de).map_err(|e| SceneError::Parse {
            path: origin.into(),
            message: keyed(&e),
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
        Ok(sph_mcap::LogOptions {
            frame_interval: o.frame_interval,
            checkpoint_interval: o.checkpoint_interval,
            compression: o.compression,
            velocities: o.fields.contains(&LogField::Velocity),
            densities: o.fields.contains(&LogField::Density),
        })
    }

    /// `C_cfl` of eq. (30) for this scene's solver: `[dfsph] cfl` under DFSPH where given,
    /// else `[time_step] cfl`.
    pub fn step_cfl(&self) -> f64 {
        match (self.solver, self.dfsph.cfl) {
            (Solver::Dfsph, Some(cfl)) => cfl,
            _ => self.time_step.cfl,
        }
    }

    /// `C_H` of the head bound for this scene's solver: `[pcisph] head` under PCISPH where
    /// given, else `[time_step] head`.
    pub fn step_head(&self) -> f64 {
        match (self.solver, self.pcisph.head) {
            (Solver::Pcisph, Some(head)) => head,
            _ => self.time_step.head,
        }
    }

    /// The solver choice with its settings.
    pub fn solver_kind(&self) -> SolverKind {
        match self.solver {
            Solver::Wcsph => SolverKind::Wcsph,
            Solver::Pcisph => SolverKind::Pcisph {
                eta: self.pcisph.eta,
                norm: self.pcisph.norm,
                peak_eta: self.pcisph.peak_eta.unwrap_or(f64::INFINITY),
                min_iterations: self.pcisph.min_iterations,
                max_iterations: self.pcisph.max_iterations,
                warm_start: self.pcisph.warm_start,
            },
            Solver::Dfsph => SolverKind::Dfsph {
                eta: self.dfsph.eta,
                divergence_eta: self.dfsph.divergence_eta,
                norm: self.dfsph.norm,
                peak_eta: self.dfsph.peak_eta.unwrap_or(f64::INFINITY),
                min_iterations: self.dfsph.min_iterations,
                max_iterations: self.dfsph.max_iterations,
                divergence_min_iterations: self.dfsph.divergence_min_iterations,
                divergence_max_iterations: self.dfsph.divergence_max_iterations,
                warm_start: self.dfsph.warm_start,
            },
        }
    }
}

/// A deserialisation error with the path of the key it is about in front (`body[0].kind:
/// unknown variant ...`).
fn keyed<E: std::fmt::Display>(e: &serde_path_to_error::Error<E>) -> String {
    let path = e.path().to_string();
    if path.is_empty() || path == "." {
        e.inner().to_string()
    } else {
        format!("key `{path}`: {}", e.inner())
    }
}

/// Closed-set values parse from and print as their scene-file names
/// (`"pcisph".parse::<Solver>()`).
macro_rules! from_scene_name {
    ($($t:ty),*) => {$(
        impl std::str::FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                parse_name(s)
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(&name_of(self))
            }
        }
    )*};
}
from_scene_name!(Precision, Solver, Lattice, LogField, Shape);

#[cfg(test)]
mod tests {
    use super::*;

    /// The solver's own names (`BoundaryModel::name`, `SolverKind::name`, reported in the
    /// summary) are the names scene files parse.
    #[test]
    fn reported_names_parse_back() {
        for m in [
            BoundaryModel::Single,
            BoundaryModel::SingleUncorrected,
            BoundaryModel::Multi,
        ] {
            assert_eq!(name_of(&m), m.name());
            assert_eq!(parse_name::<BoundaryModel>(m.name()), Ok(m));
        }
        for s in [Solver::Wcsph, Solver::Pcisph, Solver::Dfsph] {
            let scene = Scene {
                solver: s,
                ..Scene::from_toml_str("dimension = 2\nspacing = 0.1", "t").unwrap()
            };
            assert_eq!(scene.solver_kind().name(), s.to_string());
        }
        assert_eq!("f32".parse::<Precision>(), Ok(Precision::F32));
        let refused = "f16".parse::<Precision>().unwrap_err();
        assert!(
            refused.contains("`f32`") && refused.contains("`f64`"),
            "{refused}"
        );
    }
}
