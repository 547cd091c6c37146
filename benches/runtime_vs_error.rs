//! The runtime-vs-error study (full mode): `cargo bench --bench runtime_vs_error`.
//!
//! Writes `benches/results/study.csv` (one row per run, columns in
//! `sph_study::write_csv`), `benches/results/orders.csv` (observed order of
//! convergence per configuration), then draws one PNG per scene (wall time against error,
//! Pareto front marked) with `benches/plot_study.py`. `--quick` runs the test suite's
//! quick mode instead. `--scene NAME` reruns one scene's runs and replaces its rows (and
//! its orders) in the existing CSVs, leaving the other scenes' as they were.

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
    let only = args
        .iter()
        .position(|a| a == "--scene")
        .map(|k| args.get(k + 1).cloned().unwrap_or_default());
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
    match only {
        None => {
            let rows = study::run(mode, &root.join("scenes"), report)
                .unwrap_or_else(|e| fail(e.to_string()));
            study::write_csv(&rows, &csv).expect("study.csv written");
            std::fs::write(
                &orders_csv,
                format!("{ORDERS_HEADER}\n{}", orders_of(&rows)),
            )
            .expect("orders.csv written");
        }
        Some(scene) => {
            let tasks =
                study::tasks(mode, &root.join("scenes")).unwrap_or_else(|e| fail(e.to_string()));
            let tasks: Vec<_> = tasks.into_iter().filter(|t| t.case == scene).collect();
            if tasks.is_empty() {
                fail(format!("--scene {scene:?}: the study has no such scene"));
            }
            let mut rows: Vec<study::Row> = tasks
                .iter()
                .map(|t| {
                    let r = study::run_task(t);
                    report(&r);
                    r
                })
                .collect();
            study::pareto(&mut rows);
            // The other scenes' lines as they were (the Pareto fronts are per scene).
            let keep = |path: &Path, header: &str| {
                let old = std::fs::read_to_string(path).unwrap_or_default();
                let prefix = format!("{scene},");
                let mut text = format!("{header}\n");
                for line in old.lines().skip(1).filter(|l| !l.starts_with(&prefix)) {
                    text += line;
                    text.push('\n');
                }
                text
            };
            let text = keep(&csv, study::CSV_HEADER) + &study::csv_lines(&rows);
            std::fs::write(&csv, text).expect("study.csv written");
            let text = keep(&orders_csv, ORDERS_HEADER) + &orders_of(&rows);
            std::fs::write(&orders_csv, text).expect("orders.csv written");
        }
    }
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
