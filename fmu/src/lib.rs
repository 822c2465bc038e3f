//! # stewart-bumper
//!
//! The shock-isolation model of a shipborne Stewart-platform bumper (Tu et al., J. Mar. Sci.
//! Eng. 2025, 13, 1007) as a plain Rust library: a hexapod of six spring-damper struts carrying
//! a rigid load, driven by the motion of its base.
//!
//! The tree reads as the design:
//! - [`physics`]: the core (parameters, geometry, matrices, modes, the model, excitations,
//!   solvers, the offline run, shock response spectra and spectrum-matched shocks), a plain
//!   library with no FFI in it;
//! - [`fmi`]: the FMI framework (the C ABI edge, the instance life cycle, variable tables);
//! - [`models`]: the two FMUs built on both, the bumper and the ShockPulse source.
//!
//! The physics modules are re-exported at the crate root (`stewart_bumper::params`, ...), the
//! framework's and the models' under their earlier names too.

pub mod fmi;
pub mod models;
pub mod physics;
pub mod units;

pub use physics::{
    excitation, geometry, large_motion, matrices, model, modes, params, shock_synthesis,
    simulation, solver, srs,
};

#[doc(hidden)]
pub use fmi::{ffi, glue};
pub use fmi::{fmi2, fmi3, instance, variables};
pub use models::{bumper as bumper_fmu, shock_pulse as shock_pulse_fmu};

pub use excitation::{Axis, Excitation, HalfSinePulse, Interpolation, SampledRecord};
pub use large_motion::{EndStops, Kinematics, LargeMotion, NonlinearModel, Plant, PlantState};
pub use model::{BumperModel, State};
pub use params::{MassModel, ModelError, Parameters, STANDARD_GRAVITY};
pub use simulation::{simulate, Peaks, RunResult, RunSettings, Sample, StageThree};
pub use solver::{InputInterpolation, Method, Solver, SolverError, SolverSettings};

// One binary exports one model: the bumper by default, the ShockPulse source with
// `--no-default-features --features shock-pulse` (what `cargo xtask fmu` builds for it).
#[cfg(all(feature = "bumper", feature = "shock-pulse"))]
compile_error!("features `bumper` and `shock-pulse` select the FMU a binary exports: enable one");
#[cfg(feature = "bumper")]
export_fmi2!(bumper_fmu::BumperFmu);
#[cfg(feature = "bumper")]
export_fmi3!(bumper_fmu::BumperFmu);
#[cfg(feature = "shock-pulse")]
export_fmi2!(shock_pulse_fmu::ShockPulseFmu);
#[cfg(feature = "shock-pulse")]
export_fmi3!(shock_pulse_fmu::ShockPulseFmu);
