//! Neighbour search alone: grid rebuild and pair lists with kernel values, per particle.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use splashdown::core::neighbors::NeighborSearch;
use splashdown::core::sampling::lattice_block;
use splashdown::core::{CubicSpline, Vector};

fn search<const D: usize>(c: &mut Criterion, sizes: &[usize]) {
    let mut group = c.benchmark_group(format!("neighbor_search_{D}d"));
    for &n in sizes {
        let d = 0.01;
        let side = (n as f64).powf(1.0 / D as f64).round();
        let x = lattice_block(
            &Vector::<f64, D>::zeros(),
            &Vector::<f64, D>::repeat(side * d),
            d,
        );
        let kernel = CubicSpline::<f64, D>::new(d);
        let mut nb = NeighborSearch::<f64, D>::default();
        group.throughput(Throughput::Elements(x.len() as u64));
        // Full grid search every call (no skin), and pairs from reused candidate lists
        // (skin 0.3 d, particles unmoved: the steps between two list rebuilds).
        for (label, skin) in [("grid", 0.0), ("lists", 0.3 * d)] {
            nb.index_boundary(&[], &kernel, skin);
            nb.update(&x, &[], &kernel, skin);
            group.bench_with_input(BenchmarkId::new(label, x.len()), &x, |b, x| {
                b.iter(|| nb.update(x, &[], &kernel, skin))
            });
        }
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    search::<2>(c, &[10_000, 100_000]);
    search::<3>(c, &[10_000, 100_000]);
}

criterion_group! { name = neighbors; config = Criterion::default().sample_size(10); targets = benches }
criterion_main!(neighbors);
