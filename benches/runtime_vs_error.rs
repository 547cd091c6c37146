//! The runtime-vs-error study (full mode): `cargo bench --bench runtime_vs_error`.
//!
//! Writes `benches/results/study.csv` (one row per run, columns in
//! `sph_study::write_csv`), `benches/results/orders.csv` (observed order of
//! convergence per configuration), then draws one PNG per scene (wall time against error,
//! Pareto front marked) with `benches/plot_study.py`. `--quick` runs the test suite's
//! quick mode instead. `--scene NAME` reruns one scene's runs, `--solver PREFIX` the runs of
//! the solver settings whose label starts with `PREFIX` (`dfsph`: every DFSPH setting), both
//! together their intersection: the rerun rows replace theirs in the existing `study.csv`,
//! the others are kept as they were, and the Pareto fronts and orders are recomputed.

use sph_study::{self as study, Mode};
use std::path::Path;

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("benches/results");
    let mode = if quick { Mode::Quick } else { Mode::Full };
    let threads = rayon::current_num_threads();
    eprintln!("runtime-vs-error study ({mode:?}), {threads} threads");
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .map(|k| args.get(k + 1).cloned().unwrap_or_default())
    };
    let (only_scene, only_solver) = (flag("--scene"), flag("--solver"));
    let report = |r: &study::Row| {
        eprintln!(
            "{:16} n={:3} {:12} {:18} {:3} {:7} particles {:7.2} s  error {:.4e} {}",
            r.scene,
            r.resolution,
            r.solver,
            r.boundary,
            r.precision,
            r.particles,
            r.wall_time_s,
            r.error,
            r.failure
        )
    };
    let fail = |e: String| -> ! {
        eprintln!("error: {e}");
        std::process::exit(1)
    };
    std::fs::create_dir_all(&out).expect("benches/results is writable");
    let (csv, orders_csv) = (out.join("study.csv"), out.join("orders.csv"));
    let orders_of = |rows: &[study::Row]| {
        let mut lines = String::new();
        for (scene, solver, boundary, precision, p) in study::convergence_orders(rows) {
            lines += &format!("{scene},{solver},{boundary},{precision},{p:.3}\n");
        }
        lines
    };
    const ORDERS_HEADER: &str = "scene,solver,boundary,precision,order";
    let rows = if only_scene.is_none() && only_solver.is_none() {
        study::run(mode, &root.join("scenes"), report).unwrap_or_else(|e| fail(e.to_string()))
    } else {
        let chosen = |scene: &str, solver: &str| {
            only_scene.as_deref().is_none_or(|s| s == scene)
                && only_solver.as_deref().is_none_or(|p| solver.starts_with(p))
        };
        let tasks =
            study::tasks(mode, &root.join("scenes")).unwrap_or_else(|e| fail(e.to_string()));
        let tasks: Vec<_> = tasks
            .into_iter()
            .filter(|t| chosen(&t.case, &t.solver))
            .collect();
        if tasks.is_empty() {
            fail(format!(
                "--scene {only_scene:?} --solver {only_solver:?}: the study has no such runs"
            ));
        }
        let old = std::fs::read_to_string(&csv)
            .map_err(|e| format!("{}: {e}", csv.display()))
            .and_then(|text| study::parse_csv(&text))
            .unwrap_or_else(|e| fail(e));
        let mut scenes: Vec<String> = old.iter().map(|r| r.scene.clone()).collect();
        scenes.dedup();
        let mut rows: Vec<study::Row> = old
            .into_iter()
            .filter(|r| !chosen(&r.scene, &r.solver))
            .collect();
        for t in &tasks {
            let r = study::run_task(t);
            report(&r);
            rows.push(r);
        }
        // Each scene's rows together, in the file's order of scenes.
        let place = |r: &study::Row| scenes.iter().position(|s| *s == r.scene);
        rows.sort_by_key(|r| place(r).unwrap_or(usize::MAX));
        study::pareto(&mut rows);
        rows
    };
    study::write_csv(&rows, &csv).expect("study.csv written");
    std::fs::write(
        &orders_csv,
        format!("{ORDERS_HEADER}\n{}", orders_of(&rows)),
    )
    .expect("orders.csv written");
    eprintln!("wrote {}", out.join("study.csv").display());
    let plot = std::process::Command::new("python3")
        .arg(root.join("benches/plot_study.py"))
        .arg(&out)
        .status();
    match plot {
        Ok(s) if s.success() => eprintln!("plots written to {}", out.display()),
        Ok(s) => {
            eprintln!("plot_study.py failed ({s}); the CSVs are written (it needs matplotlib)")
        }
        Err(e) => eprintln!("could not run python3 for the plots: {e}; the CSVs are written"),
    }
}
