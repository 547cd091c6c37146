//! MCAP write throughput for 1M-particle frames (2D, f32, fields x, y, vx, vy, density,
//! pressure: 24 MB per frame), by compression; the file is /dev/null so the figure is the
//! encoder's (protobuf + compression + MCAP framing), not the disk's.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use splashdown::core::{SimulationBuilder, Vector};
use splashdown::mcap::{Compression, LogOptions, LogWriter};

fn benches(c: &mut Criterion) {
    let n_side = 1000;
    let d = 0.01f32;
    let side = n_side as f32 * d;
    let sim = SimulationBuilder::<f32, 2>::new(d, 1000.0)
        .sound_speed(20.0)
        .fluid_block_with_velocity(
            Vector::<f32, 2>::zeros(),
            Vector::<f32, 2>::repeat(side),
            Vector::<f32, 2>::new(0.5, -0.25),
        )
        .build()
        .expect("1M-particle block builds");
    let bytes = (sim.fluid().len() * 6 * 4) as u64;
    let mut group = c.benchmark_group("log_frame_1m_2d_f32");
    group.throughput(Throughput::Bytes(bytes));
    for (name, compression) in [
        ("lz4", Compression::Lz4),
        ("zstd", Compression::Zstd),
        ("none", Compression::None),
    ] {
        let opts = LogOptions {
            compression,
            ..LogOptions::default()
        };
        let mut log =
            LogWriter::create("/dev/null", opts, "{}", "bench").expect("log on /dev/null");
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| log.frame(&sim, &[]).expect("frame written"))
        });
    }
    group.finish();
}

criterion_group! { name = logging; config = Criterion::default().sample_size(10); targets = benches }
criterion_main!(logging);
