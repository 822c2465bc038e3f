//! Ratios of criterion medians measured in the same run: criterion writes each benchmark's
//! estimates to `<target>/criterion/<group>/<name>/new/estimates.json`; only files written
//! by this process are read, so that a ratio never mixes two runs.

use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

/// `<target>/criterion`, from `CARGO_TARGET_DIR` or the benchmark binary's place
/// (`<target>/release/deps/<bench>`).
pub fn criterion_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("CARGO_TARGET_DIR").filter(|d| !d.is_empty()) {
        return PathBuf::from(dir).join("criterion");
    }
    let exe = std::env::current_exe().expect("current exe");
    exe.ancestors()
        .nth(3)
        .map(|target| target.join("criterion"))
        .unwrap_or_else(|| PathBuf::from("target/criterion"))
}

/// The median [ns] of benchmark `id` ("group/name") if this run measured it.
pub fn median_ns(id: &str, since: SystemTime) -> Option<f64> {
    let path = criterion_dir().join(id).join("new").join("estimates.json");
    let modified = std::fs::metadata(&path).ok()?.modified().ok()?;
    if modified < since {
        return None;
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).ok()?).ok()?;
    json["median"]["point_estimate"].as_f64()
}

/// Prints "label: median(a) / median(b) = ratio (goal ≤ g)" for each triple measured now.
pub fn print_ratios(since: SystemTime, ratios: &[(&str, &str, &str, f64)]) {
    println!("\nratios of medians measured in this run:");
    for &(label, a, b, goal) in ratios {
        match (median_ns(a, since), median_ns(b, since)) {
            (Some(x), Some(y)) => {
                let r = x / y;
                println!(
                    "  {label}: {x:.1} ns / {y:.1} ns = {r:.3} (goal <= {goal}: {})",
                    if r <= goal { "met" } else { "NOT met" }
                );
            }
            _ => println!("  {label}: not measured in this run ({a}, {b})"),
        }
    }
}

/// The result of [`interleaved`]: medians over the rounds, and the fastest block of each.
#[derive(Clone, Copy, Debug)]
pub struct Interleaved {
    pub a_ns: f64,
    pub b_ns: f64,
    /// Median of the per-round ratios a / b.
    pub ratio: f64,
    /// The fastest block of each [ns per call]: other work on the machine only ever adds
    /// time, so the minima estimate the unloaded times; their ratio is a second, load-robust
    /// figure beside the median ratio.
    pub a_min_ns: f64,
    pub b_min_ns: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Times `a` and `b` in alternating blocks of about `block` each (the order swapped every
/// round), `rounds` times, and gives the median time per call of each and the median of the
/// per-round ratios: on a machine shared with other work, a change of load between two
/// criterion benchmarks shifts their ratio, while it hits both halves of a round alike.
pub fn interleaved(
    mut a: impl FnMut(),
    mut b: impl FnMut(),
    block: Duration,
    rounds: usize,
) -> Interleaved {
    let calls = |f: &mut dyn FnMut()| {
        let mut n = 1u64;
        loop {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            if t.elapsed() >= block / 4 || n >= 1 << 30 {
                let per = t.elapsed().as_secs_f64() / n as f64;
                return ((block.as_secs_f64() / per).ceil() as u64).max(1);
            }
            n *= 2;
        }
    };
    let (na, nb) = (calls(&mut a), calls(&mut b));
    let time = |f: &mut dyn FnMut(), n: u64| {
        let t = Instant::now();
        for _ in 0..n {
            f();
        }
        t.elapsed().as_secs_f64() * 1e9 / n as f64
    };
    let (mut ta, mut tb, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..rounds {
        let (x, y) = if round % 2 == 0 {
            let x = time(&mut a, na);
            (x, time(&mut b, nb))
        } else {
            let y = time(&mut b, nb);
            (time(&mut a, na), y)
        };
        ta.push(x);
        tb.push(y);
        r.push(x / y);
    }
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    Interleaved {
        a_min_ns: min(&ta),
        b_min_ns: min(&tb),
        a_ns: median(ta),
        b_ns: median(tb),
        ratio: median(r),
    }
}

/// Prints one interleaved comparison.
pub fn print_interleaved(label: &str, m: Interleaved, goal: f64) {
    println!(
        "  {label}: {:.1} ns / {:.1} ns, median ratio {:.3} (goal <= {goal}: {}); fastest \
         blocks {:.1} ns / {:.1} ns, ratio {:.3}",
        m.a_ns,
        m.b_ns,
        m.ratio,
        if m.ratio <= goal { "met" } else { "NOT met" },
        m.a_min_ns,
        m.b_min_ns,
        m.a_min_ns / m.b_min_ns
    );
}
