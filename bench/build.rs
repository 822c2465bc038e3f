//! Compiles the two plain-C RK4 baselines with -O2 for the benchmarks: the fair one
//! (c/rk4_fair.c, static matrices, restrict, one unit) and the naive one kept for comparison
//! (c/rk4_naive.c).

fn main() {
    for file in ["c/rk4_fair.c", "c/rk4_naive.c"] {
        println!("cargo:rerun-if-changed={file}");
    }
    cc::Build::new()
        .file("c/rk4_fair.c")
        .file("c/rk4_naive.c")
        .opt_level(2)
        .warnings(true)
        .compile("rk4_baselines");
}
