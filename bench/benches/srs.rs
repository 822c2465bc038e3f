//! The shock response spectrum of a 1 s record sampled at 100 kHz on the 1/12-octave grid
//! 1 Hz–10 kHz (160 frequencies), maximax absolute acceleration at ζ = 0.05, residual response
//! included; `bench/srs_endaq.py` times endaq-python's `shock_spectrum` on the same record
//! (BENCHMARKS.md).
//!
//! `cargo bench -p stewart-bumper-bench --bench srs`

use criterion::{black_box, Criterion};
use std::time::Duration;
use stewart_bumper::srs::{octave_grid, shock_response_spectrum, SpectrumKind};
use stewart_bumper_bench::srs_bench_record;

fn main() {
    let (record, h) = srs_bench_record();
    let frequencies = octave_grid(1.0, 10_000.0, 12).expect("valid grid");
    let mut c = Criterion::default().configure_from_args();
    let mut group = c.benchmark_group("srs");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(2));
    group.bench_function("core_1s_100kHz_160f", |b| {
        b.iter(|| {
            shock_response_spectrum(
                black_box(&record),
                h,
                &frequencies,
                0.05,
                SpectrumKind::Maximax,
            )
            .expect("valid record")
        })
    });
    group.finish();
    println!(
        "  {} samples, {} frequencies ({:.3} Hz to {:.1} Hz)",
        record.len(),
        frequencies.len(),
        frequencies[0],
        frequencies[frequencies.len() - 1]
    );
    c.final_summary();
}
