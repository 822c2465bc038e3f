//! # stewart-bumper
//!
//! The shock-isolation model of a shipborne Stewart-platform bumper (Tu et al., J. Mar. Sci.
//! Eng. 2025, 13, 1007) as a plain Rust library: a hexapod of six spring-damper struts carrying
//! a rigid load, driven by the motion of its base.
//!
//! - [`params`]: the parameters (paper Tables 1–2) and their validation;
//! - [`geometry`]: hinge layout and the strut Jacobian (eq. 8–10);
//! - [`matrices`]: stiffness, damping and mass (eq. 16–20);
//! - [`modes`]: natural frequencies, mode shapes, modal damping;
//! - [`model`]: the assembled equations of motion (eq. 31);
//! - [`excitation`]: the double half-sine impact (eq. 21–22) and sampled records;
//! - [`solver`]: RK4, Dormand–Prince 5(4) and the exact discretization;
//! - [`simulation`]: the three-stage solution (4.2) and the peaks behind the SAR (eq. 33).
//!
//! The FMU side, kept apart from the physics:
//! - [`variables`]: the vocabulary of a variable table (causality, units, the token);
//! - [`bumper_fmu`]: the bumper's variable table and its binding to the core;
//! - [`shock_pulse_fmu`]: the ShockPulse source FMU (the impact as an output);
//! - [`instance`]: the life cycle shared by both APIs;
//! - `fmi2`, `fmi3`: the C ABI glue.

pub mod bumper_fmu;
pub mod excitation;
pub mod geometry;
pub mod instance;
pub mod matrices;
pub mod model;
pub mod modes;
pub mod params;
pub mod shock_pulse_fmu;
pub mod simulation;
pub mod solver;
pub mod variables;

pub use excitation::{Axis, Excitation, HalfSinePulse, Interpolation, SampledRecord};
pub use model::{BumperModel, State};
pub use params::{MassModel, ModelError, Parameters, STANDARD_GRAVITY};
pub use simulation::{simulate, Peaks, RunResult, RunSettings, Sample, StageThree};
pub use solver::{InputInterpolation, Method, Solver, SolverError, SolverSettings};

#[doc(hidden)]
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
#[doc(hidden)]
pub mod glue;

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
