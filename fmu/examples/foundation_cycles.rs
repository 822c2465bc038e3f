//! The Foundation deck's C-ABI driver for valgrind (`scripts/valgrind.sh [cycles] foundation`):
//! N (default 40) cycles through each API of the real shared library of instantiate, set
//! parameters (a refused one among them, which allocates its message), initialize, step, get FMU
//! state, serialize, deserialize, set state, step, free FMU states, terminate, free, the refused
//! paths that allocate (wrong token, a bad blob), and a model-exchange cycle (states,
//! derivatives, FMU state round trip). Every other cycle frees with an FMU state outstanding.
//! Loads the cdylib next to this binary (`target/foundation/<profile>/`), or `STEWART_BUMPER_SO`.
//!
//! `cargo run --release -p stewart-bumper --no-default-features --features foundation
//!  --target-dir target/foundation --example foundation_cycles -- [cycles]`

#[path = "../tests/ffi_common/mod.rs"]
mod ffi_common;

use ffi_common::me::{me_running, Vector};
use ffi_common::*;

const APIS: [Api; 2] = [Api::Fmi2, Api::Fmi3];

fn step(f: &mut Fmu, n0: usize, n: usize) {
    for k in n0..n0 + n {
        let t = k as f64 * 1e-4;
        assert_eq!(
            f.set_real(&[vr("hull.a.z"), vr("equipment.F.z")], &[100.0 * t, -50.0]),
            OK
        );
        assert_eq!(f.do_step(t, 1e-4), OK);
    }
}

fn cycle(api: Api, k: usize) {
    let sink = LogSink::new();
    let mut f = try_instantiate(api, &Options::default(), &sink).expect("instance");
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.set_real(&[vr("deck.m")], &[-1.0]), ERROR);
    assert_eq!(f.set_real(&[vr("deck.k.z")], &[1e6 + k as f64]), OK);
    assert_eq!(f.exit_init(), OK);
    step(&mut f, 0, 5);
    let mut s: State = std::ptr::null_mut();
    assert_eq!(f.get_state(&mut s), OK);
    let (status, blob) = f.serialize(s);
    assert_eq!(status, OK);
    let mut r: State = std::ptr::null_mut();
    assert_eq!(f.deserialize(&blob, &mut r), OK);
    assert_eq!(f.set_state(r), OK);
    step(&mut f, 5, 5);
    let mut bad = blob.clone();
    bad[blob.len() / 2] ^= 1;
    let mut none: State = std::ptr::null_mut();
    assert_eq!(f.deserialize(&bad, &mut none), ERROR);
    assert_eq!(f.get_state(&mut s), OK);
    assert_eq!(f.free_state(&mut r), OK);
    if k.is_multiple_of(2) {
        assert_eq!(f.free_state(&mut s), OK);
        assert_eq!(f.terminate(), OK);
    }
    f.free();
    let wrong = Options {
        token: Some("{wrong}".into()),
        ..Options::default()
    };
    assert!(try_instantiate(api, &wrong, &sink).is_none());
}

fn model_exchange_cycle(api: Api, k: usize) {
    let mut f = me_running(api, |f| {
        assert_eq!(f.set_real(&[vr("deck.c.x")], &[100.0 + k as f64]), OK);
    });
    let x: Vec<f64> = (0..6).map(|i| 1e-4 * (i as f64 + 1.0)).collect();
    assert_eq!(f.set_time(1e-3), OK);
    assert_eq!(f.set_states(&x), OK);
    assert_eq!(f.get_vector(Vector::Derivatives, 6).0, OK);
    assert_eq!(f.completed_integrator_step().0, OK);
    assert_eq!(f.set_states(&x[..3]), ERROR);
    let mut s: State = std::ptr::null_mut();
    assert_eq!(f.get_state(&mut s), OK);
    let (status, blob) = f.serialize(s);
    assert_eq!(status, OK);
    let mut r: State = std::ptr::null_mut();
    assert_eq!(f.deserialize(&blob, &mut r), OK);
    assert_eq!(f.set_state(r), OK);
    assert_eq!(f.free_state(&mut r), OK);
    if k.is_multiple_of(2) {
        assert_eq!(f.terminate(), OK);
    }
    f.free();
}

fn main() {
    let cycles: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(40);
    for k in 0..cycles {
        for api in APIS {
            cycle(api, k);
            model_exchange_cycle(api, k);
        }
    }
    println!(
        "foundation_cycles: {cycles} cycles (co-simulation and model exchange) through FMI 2 and FMI 3 of {}",
        library_path().display()
    );
}
