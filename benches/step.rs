//! Cost of one step by solver, dimension and size (report: ns per particle-step =
//! time per iteration / particles, shown by criterion as elements/s).
//!
//! Sizes 10k and 100k by default; set `SPLASHDOWN_BENCH_1M=1` to add 1M particles.
//! A dam-break block fills the left third of a closed tank, so walls, free surface and
//! moving fluid all take part. Each benchmark restarts from the warmed-up state every
//! [`RESTART`] steps (the restart is not timed), so every size and solver is measured over
//! the same stretch of the collapse, however many iterations criterion asks for (how long
//! criterion runs depends on the machine's speed). `pcisph_fixed` runs PCISPH with
//! [`FIXED_ITERATIONS`] iterations every step, whatever the density error; `dfsph` runs
//! DFSPH at its defaults (1% mean density and divergence errors). `far_wall_*`
//! compares the 10k WCSPH step without and with a static wall of 10k boundary particles
//! far from the fluid.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use splashdown::core::{DensityNorm, Simulation, SimulationBuilder, SolverKind, Vector};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The dam-break scene of about `n` particles; with `far_wall`, plus a static wall of `n`
/// boundary particles (a line, or a square sheet in 3D, at half the fluid spacing) a tank
/// length beyond the tank's far side, where no fluid reaches in the benchmarked steps.
fn scene<const D: usize>(n: usize, solver: SolverKind, far_wall: bool) -> Simulation<f32, D> {
    let d = 0.01f32;
    let side = (n as f64).powf(1.0 / D as f64) as f32 * d;
    let mut hi = Vector::<f32, D>::repeat(side);
    let mut tank = Vector::<f32, D>::repeat(side * 1.5);
    hi[0] = side;
    tank[0] = side * 3.0;
    let c = 10.0 * (2.0 * 9.81 * side).sqrt();
    let mut builder = SimulationBuilder::<f32, D>::new(d, 1000.0)
        .solver(solver)
        .sound_speed(c)
        .viscosity(0.05)
        .fluid_block(Vector::<f32, D>::zeros(), hi)
        .container(Vector::<f32, D>::zeros(), tank, false);
    if far_wall {
        let per_side = (n as f64).powf(1.0 / (D - 1) as f64).ceil() as usize;
        let wall = (0..per_side.pow(D as u32 - 1))
            .map(|k| {
                let mut p = Vector::<f32, D>::repeat(0.0);
                p[0] = 2.0 * tank[0];
                let mut rest = k;
                for a in 1..D {
                    p[a] = (rest % per_side) as f32 * 0.5 * d;
                    rest /= per_side;
                }
                p
            })
            .collect();
        builder = builder.static_boundary("far wall", wall);
    }
    let mut sim = builder.build().expect("benchmark scene builds");
    for _ in 0..5 {
        sim.step().expect("warm-up step");
    }
    sim
}

/// PCISPH iterations per step in the `pcisph_fixed` groups.
const FIXED_ITERATIONS: u32 = 4;

/// Steps after the warm-up before a benchmark starts again from the warmed-up state.
const RESTART: u64 = 200;

/// Times steps of `warm`'s copy, restarting from `warm` every [`RESTART`] steps.
fn time_steps<const D: usize>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: BenchmarkId,
    warm: &Simulation<f32, D>,
) {
    let mut sim = warm.clone();
    group.throughput(Throughput::Elements(sim.fluid().len() as u64));
    group.bench_function(id, |b| {
        b.iter_custom(|iters| {
            let mut elapsed = Duration::ZERO;
            for _ in 0..iters {
                if sim.steps() >= warm.steps() + RESTART {
                    sim = warm.clone();
                }
                let start = Instant::now();
                black_box(sim.step().map(|s| s.dt).unwrap());
                elapsed += start.elapsed();
            }
            elapsed
        })
    });
}

fn step_bench<const D: usize>(c: &mut Criterion, sizes: &[usize]) {
    let pcisph = SolverKind::pcisph(0.01);
    // The iteration count PCISPH needs for η grows with the column (its correction is
    // Jacobi-like), so its step cost moves with size for a reason of the method; with the
    // count fixed, the cost per particle shows how the implementation itself scales.
    // (`min_iterations = max_iterations`, so η does not matter; it must only be one the
    // solver accepts, above the lattice-density offset.)
    let fixed = SolverKind::Pcisph {
        eta: 0.01,
        norm: DensityNorm::Max,
        peak_eta: f64::INFINITY,
        min_iterations: FIXED_ITERATIONS,
        max_iterations: FIXED_ITERATIONS,
        warm_start: 0.0,
    };
    for (name, solver) in [
        ("wcsph", SolverKind::Wcsph),
        ("pcisph", pcisph),
        ("pcisph_fixed", fixed),
        ("dfsph", SolverKind::dfsph(0.01)),
    ] {
        let mut group = c.benchmark_group(format!("step_{name}_{D}d_f32"));
        for &n in sizes {
            let warm = scene::<D>(n, solver, false);
            time_steps(
                &mut group,
                BenchmarkId::from_parameter(warm.fluid().len()),
                &warm,
            );
        }
        group.finish();
    }
}

/// A WCSPH step of the 10k scene without and with a static wall of as many boundary
/// particles far from the fluid: indexed once, never a neighbour, it should cost nothing.
fn far_wall_bench<const D: usize>(c: &mut Criterion) {
    let mut group = c.benchmark_group(format!("far_wall_wcsph_{D}d_f32"));
    for (label, far_wall) in [("without", false), ("with", true)] {
        let warm = scene::<D>(10_000, SolverKind::Wcsph, far_wall);
        time_steps(&mut group, BenchmarkId::from_parameter(label), &warm);
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    let mut sizes = vec![10_000, 100_000];
    if std::env::var("SPLASHDOWN_BENCH_1M").is_ok() {
        sizes.push(1_000_000);
    }
    step_bench::<2>(c, &sizes);
    step_bench::<3>(c, &sizes);
    far_wall_bench::<2>(c);
    far_wall_bench::<3>(c);
}

criterion_group! { name = step; config = Criterion::default().sample_size(10); targets = benches }
criterion_main!(step);
