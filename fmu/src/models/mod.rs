//! The FMUs built on the physics and the FMI framework, one folder each.
//!
//! - [`bumper`]: the bumper (its variable table, co-simulation step, model exchange, running
//!   shock response spectrum and directional derivatives);
//! - [`shock_pulse`]: the ShockPulse source FMU (the impact as an output), with its
//!   synthesized kind.

pub mod bumper;
pub mod shock_pulse;
