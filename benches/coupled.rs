//! Cost of one coupled step of the paper's tank (Section 8) by boundary model: the fluid
//! step plus body placement, reactions → loads, and the rapier step (ns per fluid
//! particle-step via criterion's elements/s); and under PCISPH, with the bodies coupled
//! weakly or strongly.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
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
    // (inside the pressure iteration): the strong coupling's extra cost per step.
    let mut group = c.benchmark_group("paper_tank_pcisph_step_f32");
    for mode in [
        splashdown::coupling::CouplingMode::Weak,
        splashdown::coupling::CouplingMode::Strong,
    ] {
        let mut scene = Scene::load(&path).expect("paper_tank loads");
        scene.solver = splashdown::scene::Solver::Pcisph;
        scene.coupling.mode = mode;
        let mut sim = scene.build_coupled_2d::<f32>().expect("paper_tank builds");
        for _ in 0..5 {
            sim.step().expect("warm-up step");
        }
        group.throughput(Throughput::Elements(sim.fluid().fluid().len() as u64));
        group.bench_function(BenchmarkId::from_parameter(mode.name()), |b| {
            b.iter(|| sim.step().map(|s| s.fluid.iterations).unwrap())
        });
    }
    group.finish();
}

criterion_group! { name = coupled; config = Criterion::default().sample_size(10); targets = benches }
criterion_main!(coupled);
