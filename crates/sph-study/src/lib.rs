//! The runtime-vs-error study of splashdown: each validation scene at several resolutions,
//! across solvers, boundary models and precisions, timed and scored against its reference
//! (an exact solution or an experiment, [`metrics`]). `cargo bench --bench runtime_vs_error`
//! runs the full study and writes `benches/results/`; the test suite runs the quick mode.
//!
//! Every run is one [`Row`]; [`write_csv`] documents the columns. [`pareto`] marks the runs
//! no other run of the same scene beats in both wall time and error, and
//! [`convergence_orders`] fits the observed order `p` of `error ∝ d^p` per configuration.

pub mod energy;
pub mod floating;
pub mod hydrostatic;
pub mod metrics;

use energy::*;
use floating::*;
pub use floating::{
    archimedes_draft, draft, drafts, drafts_from, free_surface, water_on_body, zero_pressure_fit,
    FreeSurface, Section,
};
use metrics::*;
pub use metrics::{
    channel_profile_error, front_error, height_error, interpolate, martin_moyce,
    martin_moyce_height, Channel, FrontFit, FRONT_SAMPLE_DT,
};
use serde::{Deserialize, Serialize};
use splashdown::core::{BoundaryModel, BoundaryPressure, DensityForm, PressureGradient};
use splashdown::coupling::CouplingMode;
use splashdown::scene::{name_of, Precision, Solver};
use splashdown::{RunError, Scene, SceneError, SceneSimulation};
use std::path::Path;
use std::time::Instant;

/// How much of the study to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Tiny resolutions and short runs: seconds, for the test suite.
    Quick,
    /// The study of `benches/results/`: three or more resolutions per scene.
    Full,
}

/// A pressure solver setting of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSetting {
    /// Label in the CSV: `wcsph-c1`, `wcsph-c2` (twice the scene's sound speed),
    /// `pcisph-1%`, `pcisph-0.1%`, `dfsph-1%`, `dfsph-0.1%`; `-ext` for the extrapolated
    /// boundary pressure, `wcsph-delta` for the continuity form with δ-SPH diffusion,
    /// `-weak` for the explicit body coupling, `-renorm` for the renormalised pressure sums,
    /// `-head` for the head bound on the step (`[time_step] head = 0.25`).
    pub label: &'static str,
    /// The pressure solver.
    pub solver: Solver,
    /// Factor on the scene's sound speed.
    pub sound_speed_factor: f64,
    /// PCISPH η; DFSPH's η and η_v.
    pub eta: f64,
    /// How the walls take part in the pressure force.
    pub boundary_pressure: BoundaryPressure,
    /// How the pressure sums turn pressures into forces.
    pub pressure_gradient: PressureGradient,
    /// Densities from the sum (15) or the continuity equation with δ-SPH diffusion at the
    /// scene's `density_diffusion`.
    pub density_form: DensityForm,
    /// Every boundary model of [`BOUNDARIES`] (the settings of the paper's eq. (16)), or the
    /// paper's `single` model alone (the options beyond it, to keep the study's cost).
    pub every_model: bool,
    /// How PCISPH and DFSPH couple bodies (the `-weak` settings run on scenes with bodies
    /// only, for contrast with the default strong coupling).
    pub coupling: CouplingMode,
    /// `[time_step] head` (0: the bound left out).
    pub head_cfl: f64,
}

const fn setting(label: &'static str, solver: Solver, factor: f64, eta: f64) -> SolverSetting {
    SolverSetting {
        label,
        solver,
        sound_speed_factor: factor,
        eta,
        boundary_pressure: BoundaryPressure::OneSided,
        pressure_gradient: PressureGradient::Symmetric,
        density_form: DensityForm::Summation,
        every_model: true,
        coupling: CouplingMode::Strong,
        head_cfl: 0.0,
    }
}

/// `base` with the head bound `Δt ≤ 0.25 h/√(|g| H)` (the value that holds deep columns at
/// rest, docs/known-gaps.md).
const fn head_bounded(base: SolverSetting, label: &'static str) -> SolverSetting {
    SolverSetting {
        label,
        head_cfl: 0.25,
        every_model: false,
        ..base
    }
}

const fn weak(base: SolverSetting, label: &'static str) -> SolverSetting {
    SolverSetting {
        label,
        coupling: CouplingMode::Weak,
        every_model: false,
        ..base
    }
}

const fn extrapolated(base: SolverSetting, label: &'static str) -> SolverSetting {
    SolverSetting {
        label,
        boundary_pressure: BoundaryPressure::Extrapolated,
        every_model: false,
        ..base
    }
}

const fn renormalised(base: SolverSetting, label: &'static str) -> SolverSetting {
    SolverSetting {
        label,
        pressure_gradient: PressureGradient::Renormalised,
        every_model: false,
        ..base
    }
}

const WCSPH: SolverSetting = setting("wcsph-c1", Solver::Wcsph, 1.0, 0.01);
const PCISPH: SolverSetting = setting("pcisph-1%", Solver::Pcisph, 1.0, 0.01);
const DFSPH: SolverSetting = setting("dfsph-1%", Solver::Dfsph, 1.0, 0.01);

/// The solver settings every scene runs with.
pub const SOLVERS: [SolverSetting; 16] = [
    WCSPH,
    setting("wcsph-c2", Solver::Wcsph, 2.0, 0.01),
    PCISPH,
    setting("pcisph-0.1%", Solver::Pcisph, 1.0, 0.001),
    DFSPH,
    setting("dfsph-0.1%", Solver::Dfsph, 1.0, 0.001),
    extrapolated(WCSPH, "wcsph-c1-ext"),
    // The continuity form needs the extrapolated walls (eq. 16's leak at the floor's
    // corners, docs/known-gaps.md).
    SolverSetting {
        density_form: DensityForm::Continuity,
        ..extrapolated(WCSPH, "wcsph-delta")
    },
    extrapolated(PCISPH, "pcisph-1%-ext"),
    extrapolated(DFSPH, "dfsph-1%-ext"),
    weak(PCISPH, "pcisph-1%-weak"),
    weak(DFSPH, "dfsph-1%-weak"),
    renormalised(WCSPH, "wcsph-c1-renorm"),
    renormalised(PCISPH, "pcisph-1%-renorm"),
    head_bounded(PCISPH, "pcisph-1%-head"),
    head_bounded(DFSPH, "dfsph-1%-head"),
];

/// Boundary models (scenes without walls run only the first).
pub const BOUNDARIES: [BoundaryModel; 3] = [
    BoundaryModel::Single,
    BoundaryModel::SingleUncorrected,
    BoundaryModel::Multi,
];

/// Precisions (f32 is run with the `single` model only, see [`configurations`]).
pub const PRECISIONS: [Precision; 2] = [Precision::F64, Precision::F32];

/// One run of the study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Scene name.
    pub scene: String,
    /// Resolution: particles across the scene's reference length.
    pub resolution: u32,
    /// Particle spacing (m).
    pub spacing: f64,
    /// Solver label ([`SolverSetting::label`]).
    pub solver: String,
    /// Boundary model.
    pub boundary: String,
    /// `f64` or `f32`.
    pub precision: String,
    /// Fluid particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Wall time of the stepping (s), set-up excluded.
    pub wall_time_s: f64,
    /// Name of the error metric.
    pub metric: String,
    /// Name of the second metric (empty where the scene has none).
    pub secondary_metric: String,
    /// The second metric's value (a fraction), NaN where there is none (null in JSON).
    #[serde(with = "nan_as_null")]
    pub secondary_error: f64,
    /// The error (a fraction: 0.01 is 1%), or NaN if the run failed (null in JSON).
    #[serde(with = "nan_as_null")]
    pub error: f64,
    /// Why the run failed (empty if it did not).
    pub failure: String,
    /// On the scene's Pareto front of wall time against error.
    pub pareto: bool,
}

/// A validation scene of the study: how to vary it and how to score it.
struct Case {
    scene: &'static str,
    /// Resolutions (particles across `reference_length`), quick and full.
    quick: &'static [u32],
    full: &'static [u32],
    reference_length: f64,
    /// End times, quick and full.
    quick_time: f64,
    full_time: f64,
    walls: bool,
    metric: &'static str,
    secondary_metric: &'static str,
    /// Times at which `probe` records values while stepping (the dam break's front and
    /// column height).
    probe_times: fn(&Scene) -> Vec<f64>,
    probe: fn(&SceneSimulation, &Scene) -> Probe,
    /// The error from the final state and the probes.
    score: Score,
    /// The second metric, from the same.
    secondary: Score,
    /// What the case changes in its scene at each spacing, after the study's settings.
    prepare: fn(&mut Scene),
}

/// The values a case records at each probe time.
pub(crate) type Probe = Vec<f64>;

/// A metric from the final state and the probes.
type Score = fn(&SceneSimulation, &Scene, &[Probe]) -> Result<f64, String>;

fn no_probes(_: &Scene) -> Vec<f64> {
    Vec::new()
}

fn no_probe(_: &SceneSimulation, _: &Scene) -> Probe {
    Vec::new()
}

fn no_secondary(_: &SceneSimulation, _: &Scene, _: &[Probe]) -> Result<f64, String> {
    Ok(f64::NAN)
}

fn as_shipped(_: &mut Scene) {}

const CASES: [Case; 7] = [
    Case {
        scene: "hydrostatic_2d",
        quick: &[10, 20],
        full: &[10, 20, 40],
        reference_length: 0.5,
        quick_time: 0.5,
        full_time: 1.0,
        walls: true,
        metric: "wall pressure mean abs error / (rho0 g (H - y)), point by point, time-averaged",
        secondary_metric: "interior pressure mean abs error / (rho0 g H), last frame",
        probe_times: wall_pressure_times,
        probe: wall_pressures,
        score: wall_pressure_error,
        secondary: interior_pressure_error,
        prepare: as_shipped,
    },
    Case {
        scene: "poiseuille_2d",
        quick: &[10, 20],
        full: &[10, 20, 30],
        reference_length: 1e-3,
        quick_time: 0.0225,
        full_time: 0.5,
        walls: true,
        metric: "velocity L2 / u_max",
        secondary_metric: "",
        probe_times: no_probes,
        probe: no_probe,
        score: channel_error,
        secondary: no_secondary,
        prepare: as_shipped,
    },
    Case {
        scene: "couette_2d",
        quick: &[10],
        full: &[10, 20, 30],
        reference_length: 1e-3,
        quick_time: 0.0225,
        full_time: 0.5,
        walls: true,
        metric: "velocity L2 / V0",
        secondary_metric: "",
        probe_times: no_probes,
        probe: no_probe,
        score: channel_error,
        secondary: no_secondary,
        prepare: as_shipped,
    },
    Case {
        scene: "taylor_green_2d",
        quick: &[10],
        full: &[25, 50, 100],
        reference_length: 1.0,
        quick_time: 0.1,
        full_time: 1.0,
        walls: false,
        metric: "velocity L2 / U(t) at the end time",
        secondary_metric: "kinetic energy error at the end time",
        probe_times: no_probes,
        probe: no_probe,
        score: taylor_green_velocity_error,
        secondary: taylor_green_error,
        prepare: as_shipped,
    },
    Case {
        scene: "dam_break_2d",
        quick: &[8],
        full: &[10, 20, 40],
        reference_length: 0.05715,
        quick_time: 0.09,
        full_time: 0.1835,
        walls: true,
        metric: "front RMS error, every tabulated T, no fitted parameter",
        secondary_metric: "column height RMS error, every tabulated tau",
        probe_times: dam_break_times,
        probe: dam_break_front,
        score: dam_break_error,
        secondary: dam_break_height_error,
        prepare: as_shipped,
    },
    Case {
        scene: "floating_box_2d",
        quick: &[16],
        full: &[16, 24, 32],
        reference_length: 0.5,
        quick_time: 0.1,
        full_time: 6.0,
        walls: true,
        metric: "mean draft error vs Archimedes",
        secondary_metric: "mean draft error vs Archimedes, from the zero-pressure level",
        probe_times: draft_times,
        probe: drafts,
        score: draft_error,
        secondary: zero_pressure_draft_error,
        prepare: as_shipped,
    },
    // The paper's benchmark (Section 8), scored by its energy budget: nothing drives the
    // closed tank, so energy the method puts in is an error (tests/suite/energy.rs).
    Case {
        scene: "paper_tank",
        quick: &[50],
        full: &[80, 133, 200],
        reference_length: 2.0,
        quick_time: 0.05,
        full_time: 1.5,
        walls: true,
        metric: "energy put in (largest rise of the mechanical energy over its running minimum) / mechanical energy at the start",
        secondary_metric: "the resting boxes' largest rise / box height",
        probe_times: energy_times,
        probe: energy_probe,
        score: energy_gain,
        secondary: box_rise,
        prepare: rest_boxes_on_the_floor,
    },
];

/// The configurations of one resolution: every solver setting and boundary model in f64
/// (the settings beyond eq. (16) with `single` alone), and each solver setting with the
/// paper's `single` model in f32 too. A scene without walls skips the settings that differ
/// from another only in the walls' pressure, one without bodies those that differ only in
/// the coupling.
pub fn configurations(walls: bool, bodies: bool) -> Vec<(SolverSetting, BoundaryModel, Precision)> {
    let mut out = Vec::new();
    for setting in SOLVERS {
        let walls_only = setting.boundary_pressure != BoundaryPressure::OneSided
            && setting.density_form == DensityForm::Summation;
        let bodies_only = setting.coupling != CouplingMode::Strong;
        if (walls_only && !walls) || (bodies_only && !bodies) {
            continue;
        }
        let boundaries: &[BoundaryModel] = if walls && setting.every_model {
            &BOUNDARIES
        } else {
            &BOUNDARIES[..1]
        };
        for &boundary in boundaries {
            for &precision in &PRECISIONS {
                if precision == Precision::F64 || boundary == BoundaryModel::Single {
                    out.push((setting, boundary, precision));
                }
            }
        }
    }
    out
}

/// One run of the study, as plain data (it travels to sweep workers as JSON): the case,
/// the resolution, the solver setting's label and the scene with every setting applied.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Task {
    /// The case (its scene's name).
    pub case: String,
    /// Particles across the case's reference length.
    pub resolution: u32,
    /// The solver setting's label ([`SolverSetting::label`]).
    pub solver: String,
    /// The scene to run.
    pub scene: Scene,
}

/// Runs the study in `mode` on the scenes in `scenes_dir`, calling `progress` after each run.
pub fn run(
    mode: Mode,
    scenes_dir: &Path,
    mut progress: impl FnMut(&Row),
) -> Result<Vec<Row>, SceneError> {
    let mut rows = Vec::new();
    for task in tasks(mode, scenes_dir)? {
        let row = run_task(&task);
        progress(&row);
        rows.push(row);
    }
    pareto(&mut rows);
    Ok(rows)
}

/// The runs of the study in `mode`, in the order of the CSV, from the scenes in
/// `scenes_dir`.
pub fn tasks(mode: Mode, scenes_dir: &Path) -> Result<Vec<Task>, SceneError> {
    let mut tasks = Vec::new();
    for case in &CASES {
        let base = Scene::load(scenes_dir.join(format!("{}.toml", case.scene)))?;
        let resolutions = if mode == Mode::Quick {
            case.quick
        } else {
            case.full
        };
        for &n in resolutions {
            for (setting, boundary, precision) in configurations(case.walls, !base.body.is_empty())
            {
                let mut scene = base.clone();
                scene.spacing = case.reference_length / n as f64;
                scene.solver = setting.solver;
                scene.sound_speed *= setting.sound_speed_factor;
                scene.pcisph.eta = setting.eta;
                // DFSPH: both solves to η, in the mean norm (the speed settings at 1%).
                scene.dfsph.eta = setting.eta;
                scene.dfsph.divergence_eta = setting.eta;
                scene.boundary = boundary;
                scene.boundary_pressure = setting.boundary_pressure;
                scene.pressure_gradient = setting.pressure_gradient;
                scene.density_form = setting.density_form;
                scene.coupling.mode = setting.coupling;
                // The study's settings own the step: a scene's PCISPH head bound is theirs.
                scene.time_step.head = setting.head_cfl;
                scene.pcisph.head = None;
                scene.precision = precision;
                scene.run.end_time = Some(if mode == Mode::Quick {
                    case.quick_time
                } else {
                    case.full_time
                });
                (case.prepare)(&mut scene);
                tasks.push(Task {
                    case: case.scene.into(),
                    resolution: n,
                    solver: setting.label.into(),
                    scene,
                });
            }
        }
    }
    Ok(tasks)
}

/// Runs one task and scores it; a task whose run fails (or whose case is unknown) comes
/// back as a row with its `failure`.
pub fn run_task(task: &Task) -> Row {
    let scene = &task.scene;
    let case = CASES.iter().find(|c| c.scene == task.case);
    let mut row = Row::unrun(task);
    let Some(case) = case else {
        row.failure = format!("no study case `{}`", task.case);
        return row;
    };
    let end = scene.run.end_time.unwrap_or(1.0);
    let mut sim = match SceneSimulation::new(scene) {
        Ok(sim) => sim,
        Err(e) => {
            row.failure = e.to_string();
            return row;
        }
    };
    row.particles = sim.fluid_len();
    let started = Instant::now();
    let mut probes = Vec::new();
    let times: Vec<f64> = (case.probe_times)(scene)
        .into_iter()
        .filter(|&t| t <= end)
        .collect();
    // Each probe reads the first state at or past its time.
    let result: Result<(), RunError> = sim.step_while(|sim| {
        while probes.len() < times.len() && sim.time() >= times[probes.len()] {
            probes.push((case.probe)(sim, scene));
        }
        sim.time() < end
    });
    row.wall_time_s = started.elapsed().as_secs_f64();
    row.steps = sim.steps();
    row.sim_time = sim.time();
    match result
        .map_err(|e| e.to_string())
        .and_then(|_| (case.score)(&sim, scene, &probes))
    {
        Ok(e) if e.is_finite() => {
            row.error = e;
            row.secondary_error = (case.secondary)(&sim, scene, &probes).unwrap_or(f64::NAN);
        }
        Ok(e) => row.failure = format!("error metric is {e}"),
        Err(message) => row.failure = message,
    }
    row
}

impl Row {
    /// The row of `task` before its run: no error, no failure, nothing stepped (what a task
    /// whose run never came back, a lost worker, reports with its `failure`).
    pub fn unrun(task: &Task) -> Row {
        let case = CASES.iter().find(|c| c.scene == task.case);
        Row {
            scene: task.case.clone(),
            resolution: task.resolution,
            spacing: task.scene.spacing,
            solver: task.solver.clone(),
            boundary: task.scene.boundary.name().into(),
            precision: name_of(&task.scene.precision),
            particles: 0,
            steps: 0,
            sim_time: 0.0,
            wall_time_s: 0.0,
            metric: case.map_or("", |c| c.metric).into(),
            secondary_metric: case.map_or("", |c| c.secondary_metric).into(),
            secondary_error: f64::NAN,
            error: f64::NAN,
            failure: String::new(),
            pareto: false,
        }
    }
}

/// Marks, per scene, the runs on the Pareto front: no other successful run of the scene has
/// both a smaller wall time and a smaller error.
pub fn pareto(rows: &mut [Row]) {
    let snapshot: Vec<(String, f64, f64)> = rows
        .iter()
        .map(|r| (r.scene.clone(), r.wall_time_s, r.error))
        .collect();
    for r in rows.iter_mut() {
        r.pareto = r.error.is_finite()
            && !snapshot.iter().any(|(s, t, e)| {
                *s == r.scene
                    && e.is_finite()
                    && *t <= r.wall_time_s
                    && *e <= r.error
                    && (*t < r.wall_time_s || *e < r.error)
            });
    }
}

/// Observed order of convergence per configuration (scene, solver, boundary, precision):
/// the least-squares slope of `ln error` against `ln spacing` over its successful runs, when
/// it has at least two resolutions.
pub fn convergence_orders(rows: &[Row]) -> Vec<(String, String, String, String, f64)> {
    let mut keys: Vec<(String, String, String, String)> = rows
        .iter()
        .map(|r| {
            (
                r.scene.clone(),
                r.solver.clone(),
                r.boundary.clone(),
                r.precision.clone(),
            )
        })
        .collect();
    keys.dedup();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter_map(|k| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| {
                    (&r.scene, &r.solver, &r.boundary, &r.precision) == (&k.0, &k.1, &k.2, &k.3)
                        && r.error > 0.0
                })
                .map(|r| (r.spacing.ln(), r.error.ln()))
                .collect();
            if pts.len() < 2 {
                return None;
            }
            let n = pts.len() as f64;
            let (mx, my) = (
                pts.iter().map(|p| p.0).sum::<f64>() / n,
                pts.iter().map(|p| p.1).sum::<f64>() / n,
            );
            let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
            let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
            Some((k.0, k.1, k.2, k.3, sxy / sxx))
        })
        .collect()
}

/// Writes the rows as CSV. Columns: `scene, resolution` (particles across the reference
/// length), `spacing_m, solver, boundary, precision, particles, steps, sim_time_s,
/// wall_time_s, metric, error` (fraction; empty if the run failed), `pareto` (0/1),
/// `failure` (the error message of a failed run), `secondary_metric, secondary_error`.
pub fn write_csv(rows: &[Row], path: &Path) -> std::io::Result<()> {
    std::fs::write(path, format!("{CSV_HEADER}\n{}", csv_lines(rows)))
}

/// The header line of the study's CSV ([`write_csv`]).
pub const CSV_HEADER: &str = "scene,resolution,spacing_m,solver,boundary,precision,particles,steps,sim_time_s,wall_time_s,metric,error,pareto,failure,secondary_metric,secondary_error";

/// The CSV lines of `rows`, without the header ([`write_csv`]).
pub fn csv_lines(rows: &[Row]) -> String {
    let mut out = String::new();
    let value = |e: f64| {
        if e.is_finite() {
            format!("{e:.6e}")
        } else {
            String::new()
        }
    };
    for r in rows {
        let error = value(r.error);
        out += &format!(
            "{},{},{:.6e},{},{},{},{},{},{:.6},{:.4},\"{}\",{},{},\"{}\",\"{}\",{}\n",
            r.scene,
            r.resolution,
            r.spacing,
            r.solver,
            r.boundary,
            r.precision,
            r.particles,
            r.steps,
            r.sim_time,
            r.wall_time_s,
            r.metric,
            error,
            r.pareto as u8,
            r.failure.replace('"', "'"),
            r.secondary_metric,
            value(r.secondary_error)
        );
    }
    out
}

/// The rows of a `study.csv` written by [`write_csv`] (header first), so that a partial
/// rerun can replace some rows and keep the others. Errors name the line and the field.
pub fn parse_csv(text: &str) -> Result<Vec<Row>, String> {
    let mut lines = text.lines();
    match lines.next() {
        Some(h) if h == CSV_HEADER => {}
        _ => return Err(format!("study.csv: the first line is not `{CSV_HEADER}`")),
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
        let at = k + 2;
        // Fields split at commas outside double quotes (the writer quotes the text ones).
        let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
        for c in line.chars() {
            match c {
                '"' => quoted = !quoted,
                ',' if !quoted => fields.push(std::mem::take(&mut field)),
                c => field.push(c),
            }
        }
        fields.push(field);
        if fields.len() != 16 {
            return Err(format!(
                "study.csv line {at}: {} fields, not 16",
                fields.len()
            ));
        }
        let count = |i: usize| field_at::<u64>(&fields, i, at);
        let number = |i: usize| {
            if fields[i].is_empty() {
                Ok(f64::NAN)
            } else {
                field_at::<f64>(&fields, i, at)
            }
        };
        rows.push(Row {
            scene: fields[0].clone(),
            resolution: count(1)? as u32,
            spacing: number(2)?,
            solver: fields[3].clone(),
            boundary: fields[4].clone(),
            precision: fields[5].clone(),
            particles: count(6)? as usize,
            steps: count(7)?,
            sim_time: number(8)?,
            wall_time_s: number(9)?,
            metric: fields[10].clone(),
            error: number(11)?,
            pareto: fields[12] == "1",
            failure: fields[13].clone(),
            secondary_metric: fields[14].clone(),
            secondary_error: number(15)?,
        });
    }
    Ok(rows)
}

/// Field `i` of line `at` of study.csv, parsed, or an error naming both.
fn field_at<T: std::str::FromStr>(fields: &[String], i: usize, at: usize) -> Result<T, String> {
    fields[i]
        .parse()
        .map_err(|_| format!("study.csv line {at}, field {}: {:?}", i + 1, fields[i]))
}

/// A number that may be NaN as JSON, which has none: NaN is written as null and null read
/// back as NaN.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_nan() {
            s.serialize_none()
        } else {
            s.serialize_f64(*x)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
