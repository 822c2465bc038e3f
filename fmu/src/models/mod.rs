//! The FMUs built on the physics and the FMI framework.
//!
//! - [`bumper`]: the bumper's variable table and its binding to the core;
//! - [`linearization`]: the bumper's exact Jacobian (A, B, C, D) for directional derivatives;
//! - [`shock_pulse`]: the ShockPulse source FMU (the impact as an output).

pub mod bumper;
pub mod linearization;
pub mod shock_pulse;
