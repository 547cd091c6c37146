//! The floating 2:1 box of `scenes/floating_box_2d.toml` at a chosen resolution: its mean
//! draft over the second half of a run against Archimedes, sampled every 0.01 s with
//! `sph_study::draft`, as the study measures it but at resolutions the study does
//! not run for their cost.
//!
//! `cargo run --release --example floating_draft -- N [f64|f32] [wcsph|pcisph] [END_TIME]`
//! (N particles across the reference length 0.5 m, so spacing 0.5/N; defaults f64, wcsph, 6 s as the study).

use sph_study as study;
use splashdown::simulation::SceneSimulation;
use splashdown::Scene;

// `!(x >= bound)` on purpose: a NaN argument must fail the check too.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: floating_draft N [f64|f32] [wcsph|pcisph] [END_TIME]";
    let n: f64 = args
        .first()
        .ok_or(usage)?
        .parse()
        .map_err(|e| format!("N: {e}; {usage}"))?;
    if !(n >= 4.0) {
        return Err(format!("N = {n}: needs at least 4 particles across; {usage}").into());
    }
    let end: f64 = args
        .get(3)
        .map_or(Ok(6.0), |t| t.parse())
        .map_err(|e| format!("END_TIME: {e}; {usage}"))?;
    if !(end >= 0.1) {
        return Err(format!(
            "END_TIME = {end}: needs at least 0.1 s to sample its second half; {usage}"
        )
        .into());
    }
    let mut scene = Scene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/floating_box_2d.toml"
    ))?;
    scene.spacing = 0.5 / n;
    scene.precision = args.get(1).map_or(Ok(Default::default()), |s| s.parse())?;
    scene.solver = args.get(2).map_or(Ok(Default::default()), |s| s.parse())?;
    let archimedes = study::archimedes_draft(&scene)?;
    let mut sim = SceneSimulation::new(&scene)?;
    let (mut sum, mut samples, mut k) = (0.0, 0u32, 0u32);
    while sim.time() < end {
        k += 1;
        let t = 0.01 * k as f64;
        while sim.time() < t {
            sim.step()?;
        }
        if t > 0.5 * end {
            sum += study::draft(&sim, &scene);
            samples += 1;
        }
    }
    let draft = sum / samples as f64;
    println!(
        "n = {n}, {} {}: mean draft {draft:.5} m over {:.1}-{end:.1} s ({samples} samples), Archimedes {archimedes:.5} m, error {:+.2}% ({:+.3} d)",
        scene.precision,
        scene.solver,
        0.5 * end,
        100.0 * (draft / archimedes - 1.0),
        (draft - archimedes) / scene.spacing
    );
    Ok(())
}
