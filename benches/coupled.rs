//! Cost of one coupled step of the paper's tank (Section 8) by boundary model: the fluid
//! step plus body placement, reactions → loads, and the rapier step (ns per fluid
//! particle-step via criterion's elements/s); and under PCISPH, with the bodies coupled
//! weakly or strongly, from one shared state.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use splashdown::Scene;

fn benches(c: &mut Criterion) {
    let path = format!("{}/scenes/paper_tank.toml", env!("CARGO_MANIFEST_DIR"));
    let mut group = c.benchmark_group("paper_tank_step_f32");
    for model in ["single", "single-uncorrected", "multi"] {
        let mut scene = Scene::load(&path).expect("paper_tank loads");
        scene.boundary = splashdown::scene::parse_name(model).unwrap();
        let mut sim = scene.build_coupled_2d::<f32>().expect("paper_tank builds");
        for _ in 0..5 {
            sim.step().expect("warm-up step");
        }
        group.throughput(Throughput::Elements(sim.fluid().fluid().len() as u64));
        group.bench_function(BenchmarkId::from_parameter(model), |b| {
            b.iter(|| sim.step().map(|s| s.fluid.dt).unwrap())
        });
    }
    group.finish();
    // The same tank under PCISPH (η = 1%), bodies coupled weakly (explicit) or strongly
    // (inside the pressure iteration): the strong coupling's extra cost per step. Both
    // modes step from one state, a copy of the run at t = 0.25 s (the disc has entered the
    // water, the boxes rest on the floor): the two couplings take different paths from the
    // release, and a bench that follows each path compares different flows.
    let mut scene = Scene::load(&path).expect("paper_tank loads");
    scene.solver = splashdown::scene::Solver::Pcisph;
    let mut start = scene.build_coupled_2d::<f32>().expect("paper_tank builds");
    while start.fluid().time() < 0.25 {
        start.step().expect("step to the benched state");
    }
    let mut group = c.benchmark_group("paper_tank_pcisph_step_f32");
    group.throughput(Throughput::Elements(start.fluid().fluid().len() as u64));
    for mode in [
        splashdown::coupling::CouplingMode::Weak,
        splashdown::coupling::CouplingMode::Strong,
    ] {
        let mut state = start.clone();
        state.set_mode(mode);
        let one = state.clone().step().expect("probe step").fluid.clone();
        eprintln!(
            "{}: {} iterations, {} fluid-fluid pairs, {} body pair evaluations in the solve",
            mode.name(),
            one.iterations,
            one.fluid_fluid_pairs,
            one.body_pair_evaluations
        );
        group.bench_function(BenchmarkId::from_parameter(mode.name()), |b| {
            b.iter_batched(
                || state.clone(),
                |mut sim| sim.step().map(|s| s.fluid.iterations).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group! { name = coupled; config = Criterion::default().sample_size(10); targets = benches }
criterion_main!(coupled);
