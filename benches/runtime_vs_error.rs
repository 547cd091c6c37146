//! The runtime-vs-error study (full mode): `cargo bench --bench runtime_vs_error`.
//!
//! Writes `benches/results/study.csv` (one row per run, columns in
//! `sph_study::write_csv`), `benches/results/orders.csv` (observed order of
//! convergence per configuration), then draws one PNG per scene (wall time against error,
//! Pareto front marked) with `benches/plot_study.py`. `--quick` runs the test suite's
//! quick mode instead.

use sph_study::{self as study, Mode};
use std::path::Path;

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("benches/results");
    let mode = if quick { Mode::Quick } else { Mode::Full };
    let threads = rayon::current_num_threads();
    eprintln!("runtime-vs-error study ({mode:?}), {threads} threads");
    let rows = study::run(mode, &root.join("scenes"), |r| {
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
    })
    .unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    std::fs::create_dir_all(&out).expect("benches/results is writable");
    study::write_csv(&rows, &out.join("study.csv")).expect("study.csv written");
    let mut orders = String::from("scene,solver,boundary,precision,order\n");
    for (scene, solver, boundary, precision, p) in study::convergence_orders(&rows) {
        orders += &format!("{scene},{solver},{boundary},{precision},{p:.3}\n");
    }
    std::fs::write(out.join("orders.csv"), orders).expect("orders.csv written");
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
