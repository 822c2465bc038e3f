//! # stewart-bumper
//!
//! The shock-isolation model of a shipborne Stewart-platform bumper (Tu et al., J. Mar. Sci.
//! Eng. 2025, 13, 1007), a hexapod of six spring-damper struts carrying a rigid load, driven by
//! the motion of its base: a Rust library, and the FMUs its cdylib exports.
//!
//! The tree reads as the design, in layers that import only downwards:
//! - [`units`]: the standard gravity, the one constant both layers below need;
//! - [`physics`]: the core (parameters, geometry, matrices, modes, the model, excitations,
//!   solvers, the offline run, shock response spectra and spectrum-matched shocks), a plain
//!   library with no FFI in it; its solver knows systems only through
//!   [`FirstOrderSystem`](physics::solver::FirstOrderSystem) and
//!   [`LinearSystem`](physics::solver::LinearSystem);
//! - [`fmi`]: the FMI framework (the C ABI edge, the instance life cycle, variable tables),
//!   which knows no bumper physics;
//! - [`models`]: the three FMUs built on both, the bumper, the ShockPulse source and the
//!   Foundation deck.
//!
//! Code inside the crate names the real homes (`crate::physics::model`, `crate::fmi::instance`,
//! ...). The root's public face, below, is for the tools, benches, fuzzers and tests: the
//! physics modules under short paths (`stewart_bumper::params`, ...), the framework's modules
//! and the FMUs under the names they have always had, and the types a run needs.

pub mod fmi;
pub mod models;
pub mod physics;
pub mod units;

// The physics modules, under short paths.
pub use physics::{
    excitation, geometry, large_motion, matrices, model, modes, params, shock_synthesis,
    simulation, solver, srs,
};

// The framework's modules (the C glue hidden: only the fuzzer reaches into it).
#[doc(hidden)]
pub use fmi::{ffi, glue};
pub use fmi::{fmi2, fmi3, instance, variables};
// The three FMUs.
pub use models::{
    bumper as bumper_fmu, foundation as foundation_fmu, shock_pulse as shock_pulse_fmu,
};

// The types of a run, at the root.
pub use excitation::{Axis, Excitation, HalfSinePulse, Interpolation, SampledRecord};
pub use large_motion::{EndStops, Kinematics, LargeMotion, NonlinearModel, Plant, PlantState};
pub use model::{BumperModel, State};
pub use params::{MassModel, ModelError, Parameters, STANDARD_GRAVITY};
pub use simulation::{simulate, Peaks, RunResult, RunSettings, Sample, StageThree};
pub use solver::{InputInterpolation, Method, Solver, SolverError, SolverSettings};

// One binary exports one model: the bumper by default, the ShockPulse source with
// `--no-default-features --features shock-pulse` and the Foundation deck with
// `--no-default-features --features foundation` (what `cargo xtask fmu` builds for them).
#[cfg(any(
    all(feature = "bumper", feature = "shock-pulse"),
    all(feature = "bumper", feature = "foundation"),
    all(feature = "shock-pulse", feature = "foundation")
))]
compile_error!(
    "features `bumper`, `shock-pulse` and `foundation` select the FMU a binary exports: enable one"
);
#[cfg(feature = "bumper")]
fmi::fmi2::export_fmi2!(models::bumper::BumperFmu);
#[cfg(feature = "bumper")]
fmi::fmi3::export_fmi3!(models::bumper::BumperFmu);
#[cfg(feature = "shock-pulse")]
fmi::fmi2::export_fmi2!(models::shock_pulse::ShockPulseFmu);
#[cfg(feature = "shock-pulse")]
fmi::fmi3::export_fmi3!(models::shock_pulse::ShockPulseFmu);
#[cfg(feature = "foundation")]
fmi::fmi2::export_fmi2!(models::foundation::FoundationFmu);
#[cfg(feature = "foundation")]
fmi::fmi3::export_fmi3!(models::foundation::FoundationFmu);
