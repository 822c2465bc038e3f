//! The FMUs built on the physics and the FMI framework.
//!
//! - [`bumper`]: the bumper's variable table and its binding to the core;
//! - [`shock_pulse`]: the ShockPulse source FMU (the impact as an output).

pub mod bumper;
pub mod shock_pulse;
