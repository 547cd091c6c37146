//! The `splashdown` command line.

use clap::{Parser, Subcommand};
use splashdown::{RunError, RunOptions, Scene};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "splashdown", version, about = "SPH fluids with volume-corrected single-layer boundaries")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene file (TOML or JSON).
    Run {
        /// Scene file.
        scene: PathBuf,
        /// Number of steps (overrides the scene).
        #[arg(long, conflicts_with = "time")]
        steps: Option<u64>,
        /// Simulated time in seconds (overrides the scene).
        #[arg(long)]
        time: Option<f64>,
        /// Pressure solver (overrides the scene).
        #[arg(long, value_parser = ["wcsph", "pcisph"])]
        solver: Option<String>,
        /// Boundary model (overrides the scene).
        #[arg(long, value_parser = ["single", "single-uncorrected", "multi"])]
        boundary: Option<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Print a JSON summary as the last line of stdout.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { scene, steps, time, solver, boundary, threads, json } => {
            if let Some(n) = threads {
                if n == 0 {
                    eprintln!("error: --threads must be >= 1");
                    return ExitCode::FAILURE;
                }
                if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
                    eprintln!("error: cannot start {n} threads: {e}");
                    return ExitCode::FAILURE;
                }
            }
            let mut sc = match Scene::load(&scene) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::FAILURE;
                }
            };
            if let Some(s) = solver {
                sc.solver = s;
            }
            if let Some(b) = boundary {
                sc.boundary = b;
            }
            if let Some(t) = time {
                if !(t.is_finite() && t > 0.0) {
                    eprintln!("error: --time {t} must be finite and > 0");
                    return ExitCode::FAILURE;
                }
            }
            let opts = RunOptions { steps, time, progress: std::io::stderr().is_terminal() };
            match splashdown::run(&sc, &opts) {
                Ok(summary) => {
                    if json {
                        println!("{}", serde_json::to_string(&summary).unwrap_or_default());
                    } else {
                        eprintln!(
                            "{}: {} steps, {:.4} s simulated in {:.2} s ({:.0} ns per particle-step), max density error {:.4}",
                            summary.scene, summary.steps, summary.sim_time, summary.wall_time_s, summary.ns_per_particle_step, summary.max_density_error
                        );
                    }
                    ExitCode::SUCCESS
                }
                Err(RunError::BlowUp { source, summary }) => {
                    if json {
                        println!("{}", serde_json::to_string(&summary).unwrap_or_default());
                    }
                    eprintln!("error: {}: run stopped: {source}", scene.display());
                    ExitCode::FAILURE
                }
                Err(e) => {
                    eprintln!("error: {}: {e}", scene.display());
                    ExitCode::FAILURE
                }
            }
        }
    }
}
