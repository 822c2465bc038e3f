//! fmi2DoStep through the C ABI of the built shared library, as a co-simulation master calls it
//! (fmi2SetReal of base.a.z, fmi2DoStep over 1e-5 s, fmi2GetReal of load.a.z, per step),
//! against the plain-C RK4 loop doing the same per step (BENCHMARKS.md).
//!
//! `cargo build --release -p stewart-bumper && cargo bench -p stewart-bumper-bench --bench dostep`

use criterion::{black_box, Criterion, Throughput};
use std::time::{Duration, SystemTime};
use stewart_bumper::excitation::Excitation;
use stewart_bumper_bench::fmu::{library_path, Lib, Slave};
use stewart_bumper_bench::{paper_model, report, z_impact, Dense};

/// Communication step [s].
const H: f64 = 1e-5;
/// Steps per benchmark iteration: 20 ms, the z impact (0–13 ms) and its aftermath. Each
/// iteration continues from the state the previous one left (a repeated impact).
const STEPS: usize = 2000;

fn main() {
    let started = SystemTime::now();
    let model = paper_model();
    let dense = Dense::new(&model);
    let pulse = z_impact();
    let a_z: Vec<f64> = (0..STEPS)
        .map(|k| pulse.acceleration(k as f64 * H)[2])
        .collect();
    println!("library: {}", library_path().display());
    let lib = Lib::load();

    // The outputs agree before anything is timed: from rest over one pass of the impact.
    let mut x = [0.0; 12];
    let mut reference = vec![0.0; STEPS];
    dense.c_rk4_run(&mut x, &a_z, H, &mut reference);
    let peak = reference.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    for (method, name) in [(1, "rk4"), (3, "exact")] {
        let mut s = Slave::new(&lib, method, H);
        let worst = a_z
            .iter()
            .zip(&reference)
            .map(|(&a, &y)| (s.step(a, H) - y).abs() / peak)
            .fold(0.0, f64::max);
        println!("  FMU {name} vs C RK4: largest difference of load.a.z {worst:.1e} of its peak");
        assert!(worst < 1e-6, "the FMU ({name}) and the C loop disagree");
    }

    let mut c = Criterion::default()
        .output_directory(&report::criterion_dir())
        .configure_from_args();
    let mut group = c.benchmark_group("dostep");
    group
        .sample_size(200)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(2))
        .throughput(Throughput::Elements(STEPS as u64));
    let mut x = [0.0; 12];
    let mut out = vec![0.0; STEPS];
    group.bench_function("c_rk4", |b| {
        b.iter(|| {
            dense.c_rk4_run(&mut x, black_box(&a_z), H, &mut out);
            black_box(out[STEPS - 1])
        })
    });
    for (method, name) in [(1, "fmu_rk4"), (3, "fmu_exact")] {
        let mut s = Slave::new(&lib, method, H);
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut last = 0.0;
                for &a in black_box(&a_z) {
                    last = s.step(a, H);
                }
                last
            })
        });
    }
    group.finish();
    c.final_summary();

    // The same ratios with the FMU and the C loop alternated in blocks (robust to the load of
    // a shared machine changing between two criterion benchmarks).
    println!("\ninterleaved, 600 rounds of 2 ms blocks (one pass of {STEPS} steps each), medians:");
    for (method, name, goal) in [(1, "doStep rk4", 1.2), (3, "doStep exact", 0.5)] {
        let mut s = Slave::new(&lib, method, H);
        let mut x = [0.0; 12];
        let m = report::interleaved(
            || {
                for &a in black_box(&a_z) {
                    black_box(s.step(a, H));
                }
            },
            || dense.c_rk4_run(&mut x, black_box(&a_z), H, &mut out),
            Duration::from_millis(2),
            600,
        );
        report::print_interleaved(&format!("{name} / C RK4 loop"), m, goal);
    }
    report::print_ratios(
        started,
        &[
            (
                "doStep rk4 / C RK4 loop",
                "dostep/fmu_rk4",
                "dostep/c_rk4",
                1.2,
            ),
            (
                "doStep exact / C RK4 loop",
                "dostep/fmu_exact",
                "dostep/c_rk4",
                0.5,
            ),
        ],
    );
}
