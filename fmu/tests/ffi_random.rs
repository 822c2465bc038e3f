//! Issue 4 item 5: a randomized API-sequence test. A seeded PRNG drives at least 100,000 calls
//! per run through both APIs of the real shared library: random call order, values (NaN, ±inf,
//! huge, negative, tiny), value references (invalid ones included), states (FMU states taken,
//! restored, serialized, corrupted) and instances (created, reset, freed). Checked on every
//! call: the process lives, the status is a valid enum value and never Fatal (Fatal is what
//! the panic boundary returns, so no panic happened inside), and the calls that the state
//! machine forbids return Error. A shadow state machine predicts the phase of each instance;
//! in particular an instance whose exitInitializationMode failed (Error state) refuses doStep
//! until reset.
//!
//! One test in its own binary: instances are freed and created all the time, and no other
//! test thread must create instances at freed addresses.
// Drives the bumper's exports: the ShockPulse build (`--features shock-pulse`) has its own tests.
#![cfg(feature = "bumper")]

mod ffi_common;

use ffi_common::*;
use std::ffi::c_int;

/// splitmix64: small, seedable, good enough to pick calls.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A value of any kind: ordinary, special, huge, negative, tiny. (Not arbitrary bit
    /// patterns: a parameter like 1e-9 for solver.step or a load of 1e-15 kg under dopri45 is
    /// valid and merely makes a step take minutes, which is the master's choice, not a fault.)
    fn value(&mut self, nominal: f64) -> f64 {
        match self.below(13) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 1e300,
            4 => -1e300,
            5 => 0.0,
            6 => -nominal,
            7 => 1e-300,
            8 => f64::MIN_POSITIVE / 2.0,
            _ => nominal * (0.5 + 1.5 * self.unit()),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
}

/// What the shadow knows of an instance (and of a saved state of it).
#[derive(Clone, Copy, Debug)]
struct Shadow {
    phase: Phase,
    time: f64,
    start: f64,
    stop: Option<f64>,
}

impl Shadow {
    fn new() -> Shadow {
        Shadow {
            phase: Phase::Instantiated,
            time: 0.0,
            start: 0.0,
            stop: None,
        }
    }
}

struct Live {
    fmu: Fmu,
    shadow: Shadow,
    states: Vec<(State, Shadow)>,
    blob: Option<(Vec<u8>, Shadow)>,
}

struct Counts {
    calls: u64,
    by_status: [u64; 5],
    error_state_refusals: u64,
    steps_ok: u64,
}

#[track_caller]
fn check(counts: &mut Counts, status: i32, what: &str) -> i32 {
    counts.calls += 1;
    assert!(
        (0..=4).contains(&status),
        "{what}: status {status} is not an fmiStatus"
    );
    assert_ne!(status, FATAL, "{what}: Fatal (a panic inside the FMU)");
    counts.by_status[status as usize] += 1;
    status
}

/// The parameters and inputs the test sets, with nominal magnitudes.
fn settable() -> Vec<(u32, f64)> {
    [
        ("base.a.x", 100.0),
        ("base.a.y", 100.0),
        ("base.a.z", 1000.0),
        ("base.alpha.x", 10.0),
        ("base.alpha.z", 10.0),
        ("strut.k", 44_000.0),
        ("strut.c", 200.0),
        ("load.m", 30.0),
        ("load.I.xx", 0.26),
        ("load.I.xy", 0.0002),
        ("load.p.z", 0.3),
        ("geometry.h", 0.17),
        ("geometry.alpha_m", 0.25),
        ("solver.step", 1e-4),
        ("solver.tolerance", 1e-6),
        ("validity.strokeLimit", 0.1),
        ("load.a.z", 1.0),
        ("mode[1].frequency", 1.0),
        ("time", 1.0),
    ]
    .iter()
    .map(|&(n, v)| (vr(n), v))
    .collect()
}

fn valid_interval(start: f64, stop: Option<f64>) -> bool {
    start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= start)
}

/// The call in progress, for the watchdog.
static LAST: std::sync::Mutex<(u64, String)> = std::sync::Mutex::new((0, String::new()));

fn note(calls: u64, what: impl FnOnce() -> String) {
    if let Ok(mut last) = LAST.lock() {
        *last = (calls, what());
    }
}

/// Aborts the process (naming the call) if no call finishes for `secs`: a hang inside the FMU
/// fails the test instead of blocking CI.
fn watchdog(secs: u64) {
    std::thread::spawn(move || {
        let mut seen = u64::MAX;
        loop {
            std::thread::sleep(std::time::Duration::from_secs(secs));
            let (calls, what) = LAST.lock().map(|l| l.clone()).unwrap_or_default();
            if calls == seen {
                eprintln!("watchdog: no progress for {secs} s after call {calls}: {what}");
                std::process::abort();
            }
            seen = calls;
        }
    });
}

#[test]
fn random_api_sequences() {
    watchdog(10);
    let seed: u64 = std::env::var("FFI_RANDOM_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5eed_b0b5);
    let target: u64 = std::env::var("FFI_RANDOM_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let mut rng = Rng(seed);
    let lib = lib();
    let settable = settable();
    let all = all_reals();
    let mut live: Vec<Live> = Vec::new();
    let mut counts = Counts {
        calls: 0,
        by_status: [0; 5],
        error_state_refusals: 0,
        steps_ok: 0,
    };
    let clock = std::time::Instant::now();
    while counts.calls < target {
        // Keep a few instances around.
        if live.len() < 2 || (live.len() < 6 && rng.chance(0.01)) {
            let api = APIS[rng.below(2)];
            let sink = LogSink::new();
            let wrong_token = rng.chance(0.05);
            let options = Options {
                name: Some(format!("r{}", counts.calls)),
                token: wrong_token.then(|| "{bad}".to_string()),
                resources: rng.chance(0.2).then(|| "file:///no/such/dir".to_string()),
                logging_on: rng.chance(0.5),
                model_exchange: false,
            };
            let f = try_instantiate(api, &options, &sink);
            counts.calls += 1;
            assert_eq!(
                f.is_none(),
                wrong_token,
                "a wrong token and only that gives NULL"
            );
            if let Some(fmu) = f {
                live.push(Live {
                    fmu,
                    shadow: Shadow::new(),
                    states: Vec::new(),
                    blob: None,
                });
            }
            continue;
        }
        let i = rng.below(live.len());
        let action = rng.below(100);
        // The last blob any instance serialized (states are the FMU's, not the instance's).
        let any_blob = if (90..=92).contains(&action) {
            live.iter().find_map(|x| x.blob.clone())
        } else {
            None
        };
        let n_live = live.len();
        let l = &mut live[i];
        let api = l.fmu.api;
        let ph = l.shadow.phase;
        note(counts.calls, || {
            let params: Vec<f64> = [
                "strut.k",
                "load.m",
                "solver.step",
                "load.I.xx",
                "geometry.h",
            ]
            .iter()
            .map(|n| l.fmu.get_real(&[vr(n)]).1[0])
            .collect();
            let (_, m) = l.fmu.get_int(&[vr("solver.method")]);
            format!("action {action} on {api:?} in {ph:?} at t = {}, method {m:?}, k/m/step/Ixx/h {params:?}", l.shadow.time)
        });
        match action {
            // doStep: mostly continuing with a sane step, sometimes anything.
            0..=24 => {
                let t = if rng.chance(0.85) {
                    l.shadow.time
                } else {
                    rng.value(1e-3)
                };
                // Not arbitrary huge steps: a communication step of 1e5 s is valid and takes
                // 1e9 internal steps (1e300 is refused by the time-resolution guard).
                let h = match rng.below(10) {
                    0 => rng.value(1e-3),
                    1 => 1e-5,
                    _ => 1e-4 * (1.0 + 9.0 * rng.unit()),
                };
                note(counts.calls, || {
                    format!(
                        "doStep({t:e}, {h:e}) on {api:?} in {ph:?}, shadow {:?}, k/m/step {:?}",
                        l.shadow,
                        [
                            "strut.k",
                            "load.m",
                            "solver.step",
                            "load.I.xx",
                            "solver.tolerance"
                        ]
                        .map(|n| l.fmu.get_real(&[vr(n)]).1[0])
                    )
                });
                let s = check(&mut counts, l.fmu.do_step(t, h), "doStep");
                let slack = 1e-9 * h + 8.0 * f64::EPSILON * l.shadow.time.abs();
                let args_ok = h.is_finite()
                    && h > 0.0
                    && t.is_finite()
                    && (t - l.shadow.time).abs() <= slack
                    && l.shadow
                        .stop
                        .is_none_or(|stop| t + h <= stop * (1.0 + 1e-12) + 1e-12);
                if ph != Phase::Step {
                    assert_eq!(s, ERROR, "doStep in {ph:?} must be refused");
                    if ph == Phase::Error {
                        counts.error_state_refusals += 1;
                    }
                } else if !args_ok {
                    assert_eq!(s, ERROR, "doStep({t}, {h}) from {}", l.shadow.time);
                } else {
                    assert!(s <= DISCARD, "doStep in Step mode: {s}");
                    if s <= WARNING {
                        l.shadow.time = t + h;
                        counts.steps_ok += 1;
                    }
                }
            }
            // Set reals: inputs, parameters, outputs, unknown references; any value.
            25..=44 => {
                let n = 1 + rng.below(3);
                let mut vrs = Vec::new();
                let mut values = Vec::new();
                for _ in 0..n {
                    if rng.chance(0.05) {
                        vrs.push(if rng.chance(0.5) {
                            UNKNOWN_VR
                        } else {
                            rng.next() as u32
                        });
                        values.push(1.0);
                    } else {
                        let (v, nominal) = settable[rng.below(settable.len())];
                        vrs.push(v);
                        values.push(if rng.chance(0.7) {
                            nominal * (0.8 + 0.4 * rng.unit())
                        } else {
                            rng.value(nominal)
                        });
                    }
                }
                let s = check(&mut counts, l.fmu.set_real(&vrs, &values), "set");
                assert!(s == OK || s == ERROR);
                if values.iter().any(|v| !v.is_finite())
                    || vrs.iter().any(|&v| v as usize >= all.len())
                {
                    assert_eq!(s, ERROR, "set {vrs:?} = {values:?}");
                }
            }
            // Get reals, integers, booleans.
            45..=54 => {
                let n = 1 + rng.below(8);
                let vrs: Vec<u32> = (0..n)
                    .map(|_| {
                        if rng.chance(0.05) {
                            rng.next() as u32
                        } else {
                            all[rng.below(all.len())]
                        }
                    })
                    .collect();
                let (s, values) = l.fmu.get_real(&vrs);
                check(&mut counts, s, "get");
                if s == OK && ph == Phase::Step {
                    // Time reads back as the shadow has it.
                    if let Some(k) = vrs.iter().position(|&v| v == vr("time")) {
                        assert_eq!(values[k], l.shadow.time);
                    }
                }
                let (s, _) = l.fmu.get_int(&[vr("solver.method"), vr("massModel")]);
                assert_eq!(check(&mut counts, s, "getInt"), OK);
                let (s, _) = l.fmu.get_bool(&[vr("validity.exceeded")]);
                check(&mut counts, s, "getBool");
            }
            // Set integers (solver.method, massModel), valid or not.
            55..=58 => {
                let v = [vr("solver.method"), vr("massModel"), vr("solver.method")][rng.below(3)];
                let x = rng.below(6) as i32 - 1;
                let s = check(&mut counts, l.fmu.set_int(&[v], &[x]), "setInt");
                if matches!(ph, Phase::Step | Phase::Terminated | Phase::Error) {
                    assert_eq!(s, ERROR);
                }
            }
            // Enter initialization (FMI 2: setup experiment and enter, separately).
            59..=64 => {
                let start = if rng.chance(0.8) { 0.0 } else { rng.value(1.0) };
                let stop = rng.chance(0.2).then(|| rng.value(0.1));
                let valid = valid_interval(start, stop);
                match api {
                    Api::Fmi2 => {
                        // SAFETY: a handle and plain values.
                        let s = unsafe {
                            (lib.fmi2_setup_experiment)(
                                l.fmu.c,
                                0,
                                0.0,
                                start,
                                stop.is_some() as c_int,
                                stop.unwrap_or(0.0),
                            )
                        };
                        check(&mut counts, s, "setupExperiment");
                        if ph == Phase::Instantiated && valid {
                            assert_eq!(s, OK);
                            l.shadow.start = start;
                            l.shadow.stop = stop;
                        } else {
                            assert_eq!(s, ERROR);
                        }
                        // SAFETY: a handle only.
                        let s = unsafe { (lib.fmi2_enter_initialization_mode)(l.fmu.c) };
                        check(&mut counts, s, "enterInit");
                        if ph == Phase::Instantiated {
                            assert_eq!(s, OK);
                            l.shadow.phase = Phase::Init;
                        } else {
                            assert_eq!(s, ERROR);
                        }
                    }
                    Api::Fmi3 => {
                        let s = check(&mut counts, l.fmu.enter_init(start, stop), "enterInit");
                        if ph == Phase::Instantiated && valid {
                            assert_eq!(s, OK);
                            l.shadow.phase = Phase::Init;
                            l.shadow.start = start;
                            l.shadow.stop = stop;
                        } else {
                            assert_eq!(s, ERROR);
                        }
                    }
                }
            }
            // Exit initialization.
            65..=70 => {
                let s = check(&mut counts, l.fmu.exit_init(), "exitInit");
                if ph == Phase::Init {
                    assert!(s == OK || s == ERROR);
                    if s == OK {
                        l.shadow.phase = Phase::Step;
                        l.shadow.time = l.shadow.start;
                    } else {
                        l.shadow.phase = Phase::Error;
                    }
                } else {
                    assert_eq!(s, ERROR, "exitInit in {ph:?}");
                }
            }
            71..=73 => {
                let s = check(&mut counts, l.fmu.terminate(), "terminate");
                if matches!(ph, Phase::Init | Phase::Step | Phase::Error) {
                    assert_eq!(s, OK);
                    l.shadow.phase = Phase::Terminated;
                } else {
                    assert_eq!(s, ERROR);
                }
            }
            74..=76 => {
                assert_eq!(check(&mut counts, l.fmu.reset(), "reset"), OK);
                l.shadow = Shadow::new();
            }
            // FMU states.
            77..=80 => {
                let mut s_ptr: State = std::ptr::null_mut();
                let s = check(&mut counts, l.fmu.get_state(&mut s_ptr), "getState");
                if ph == Phase::Error {
                    assert_eq!(s, ERROR);
                } else {
                    assert_eq!(s, OK);
                    l.states.push((s_ptr, l.shadow));
                }
            }
            81..=84 if !l.states.is_empty() => {
                let (p, saved) = l.states[rng.below(l.states.len())];
                let s = check(&mut counts, l.fmu.set_state(p), "setState");
                if ph == Phase::Error {
                    assert_eq!(s, ERROR);
                } else {
                    assert_eq!(s, OK);
                    l.shadow = saved;
                }
            }
            85..=86 if !l.states.is_empty() => {
                let k = rng.below(l.states.len());
                let (mut p, _) = l.states.swap_remove(k);
                assert_eq!(
                    check(&mut counts, l.fmu.free_state(&mut p), "freeState"),
                    OK
                );
            }
            87..=89 if !l.states.is_empty() => {
                let (p, saved) = l.states[rng.below(l.states.len())];
                let (s, blob) = l.fmu.serialize(p);
                assert_eq!(check(&mut counts, s, "serialize"), OK);
                l.blob = Some((blob, saved));
            }
            90..=92 => {
                // Deserialize the last blob of any instance, maybe corrupted.
                let Some((mut blob, saved)) = any_blob else {
                    continue;
                };
                let corrupt = rng.chance(0.3);
                if corrupt && !blob.is_empty() {
                    match rng.below(3) {
                        0 => blob.truncate(rng.below(blob.len())),
                        1 => {
                            let k = rng.below(blob.len());
                            blob[k] ^= 1 << rng.below(8);
                        }
                        _ => blob.iter_mut().for_each(|b| *b = rng.next() as u8),
                    }
                }
                let mut p: State = std::ptr::null_mut();
                let s = check(&mut counts, l.fmu.deserialize(&blob, &mut p), "deserialize");
                if l.shadow.phase == Phase::Error || corrupt {
                    assert_eq!(s, ERROR, "corrupt = {corrupt}");
                } else {
                    assert_eq!(s, OK);
                    l.states.push((p, saved));
                }
            }
            93..=94 => {
                let categories: &[&str] = match rng.below(4) {
                    0 => &[],
                    1 => &["logEvents", "logStatusError"],
                    2 => &["logAll"],
                    _ => &["noSuchCategory"],
                };
                let s = check(
                    &mut counts,
                    l.fmu.set_debug_logging(rng.chance(0.5), categories),
                    "setDebugLogging",
                );
                assert_eq!(
                    s,
                    if categories == ["noSuchCategory"] {
                        ERROR
                    } else {
                        OK
                    }
                );
            }
            // NULL arrays, NULL and foreign handles.
            95..=96 => {
                // SAFETY: NULL pointers with n > 0 are the misuse under test.
                let s = unsafe {
                    l.fmu
                        .get_real_raw(std::ptr::null(), 2, std::ptr::null_mut())
                };
                assert_eq!(check(&mut counts, s, "get NULL"), ERROR);
                let saved = l.fmu.c;
                l.fmu.c = if rng.chance(0.5) {
                    std::ptr::null_mut()
                } else {
                    (0x10_0000 + 8 * rng.below(1000)) as *mut _
                };
                let s = check(&mut counts, l.fmu.do_step(0.0, 1e-4), "doStep foreign");
                assert_eq!(s, ERROR);
                let s = check(&mut counts, l.fmu.exit_init(), "exitInit foreign");
                assert_eq!(s, ERROR);
                l.fmu.c = saved;
            }
            // FMI 2 input derivatives.
            97 if api == Api::Fmi2 => {
                let vrs = [vr("base.a.z"), rng.next() as u32 % 200];
                let orders = [1 as c_int, rng.below(3) as c_int];
                let values = [rng.value(1e4), rng.value(1e4)];
                // SAFETY: arrays of `n` elements each.
                let s = unsafe {
                    (lib.fmi2_set_real_input_derivatives)(
                        l.fmu.c,
                        vrs.as_ptr(),
                        1 + rng.below(2),
                        orders.as_ptr(),
                        values.as_ptr(),
                    )
                };
                check(&mut counts, s, "setRealInputDerivatives");
            }
            // Free the instance (in any state, with its states outstanding).
            98..=99 if n_live > 2 => {
                let l = live.swap_remove(i);
                l.fmu.free();
                counts.calls += 1;
            }
            _ => {
                let s = check(&mut counts, l.fmu.get_real(&[UNKNOWN_VR]).0, "get unknown");
                assert_eq!(s, ERROR);
            }
        }
    }
    let elapsed = clock.elapsed();
    for l in live.drain(..) {
        l.fmu.free();
    }
    eprintln!(
        "seed {seed:#x}: {} calls in {elapsed:.2?}; statuses OK {} Warning {} Discard {} Error {} \
         Fatal {}; {} successful steps; {} doStep refusals in the Error state",
        counts.calls,
        counts.by_status[0],
        counts.by_status[1],
        counts.by_status[2],
        counts.by_status[3],
        counts.by_status[4],
        counts.steps_ok,
        counts.error_state_refusals,
    );
    assert!(counts.calls >= 100_000);
    assert!(
        counts.steps_ok > 1000,
        "the sequence must get instances stepping"
    );
    assert!(
        counts.error_state_refusals > 10,
        "the sequence must reach the Error state"
    );
}
