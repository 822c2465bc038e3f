//! A C-ABI driver for valgrind (scripts/valgrind.sh): N (default 1,000) cycles through each API
//! of the real shared library of instantiate, initialize, step, get FMU state, serialize,
//! deserialize, set state, step, free FMU states, terminate, free, plus the refused paths that
//! allocate (wrong token, a bad blob, an exitInitializationMode error, free with states
//! outstanding). Loads `libstewart_bumper.so` next to this binary (`target/<profile>/`), or
//! `STEWART_BUMPER_SO`.
//!
//! `cargo run --release -p stewart-bumper --example lifecycle_cycles -- [cycles]`

#[path = "../tests/ffi_common/mod.rs"]
mod ffi_common;

use ffi_common::*;

fn cycle(api: Api, k: usize) {
    let sink = LogSink::new();
    let mut f = try_instantiate(api, &Options::default(), &sink).expect("instance");
    assert_eq!(f.set_real(&[vr("strut.k")], &[40_000.0 + k as f64]), OK);
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.exit_init(), OK);
    run_pulse(&mut f, 0, 1e-4, 5);
    let mut s: State = std::ptr::null_mut();
    assert_eq!(f.get_state(&mut s), OK);
    let (status, blob) = f.serialize(s);
    assert_eq!(status, OK);
    let mut r: State = std::ptr::null_mut();
    assert_eq!(f.deserialize(&blob, &mut r), OK);
    assert_eq!(f.set_state(r), OK);
    run_pulse(&mut f, 5, 1e-4, 5);
    // Refused deserialization (allocates a message) and an overwritten state.
    let mut bad = blob.clone();
    bad[blob.len() / 2] ^= 1;
    let mut none: State = std::ptr::null_mut();
    assert_eq!(f.deserialize(&bad, &mut none), ERROR);
    assert_eq!(f.get_state(&mut s), OK);
    assert_eq!(f.free_state(&mut r), OK);
    // Every other cycle the instance is freed with a state outstanding and without terminate.
    if k.is_multiple_of(2) {
        assert_eq!(f.free_state(&mut s), OK);
        assert_eq!(f.terminate(), OK);
    }
    f.free();
    // A refused instantiation, and an instance that fails initialization.
    let wrong = Options {
        token: Some("{wrong}".into()),
        ..Options::default()
    };
    assert!(try_instantiate(api, &wrong, &sink).is_none());
    let mut g = try_instantiate(api, &Options::default(), &sink).expect("instance");
    assert_eq!(g.set_real(&[vr("load.m")], &[0.0]), OK);
    assert_eq!(g.enter_init(0.0, None), OK);
    assert_eq!(g.exit_init(), ERROR);
    assert_eq!(g.reset(), OK);
    g.free();
}

fn main() {
    let cycles: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    for k in 0..cycles {
        for api in APIS {
            cycle(api, k);
        }
    }
    println!(
        "lifecycle_cycles: {cycles} cycles through FMI 2 and FMI 3 of {}",
        library_path().display()
    );
}
