//! Compiles the plain-C RK4 baseline (c/rk4.c) with -O2 for the benchmarks.

fn main() {
    println!("cargo:rerun-if-changed=c/rk4.c");
    cc::Build::new()
        .file("c/rk4.c")
        .opt_level(2)
        .warnings(true)
        .compile("rk4_baseline");
}
