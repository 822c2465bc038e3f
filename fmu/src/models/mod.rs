//! The FMUs built on the physics and the FMI framework.
//!
//! - [`bumper`]: the bumper's variable table and its binding to the core;
//! - [`bumper_srs`]: the bumper's optional running shock response spectrum (`srs.*`);
//! - [`linearization`]: the bumper's exact Jacobian (A, B, C, D) for directional derivatives;
//! - [`shock_pulse`]: the ShockPulse source FMU (the impact as an output);
//! - [`shock_pulse_dva`]: its synthesized kind (`source` = 3, `dva.*`).

pub mod bumper;
pub mod bumper_srs;
pub mod linearization;
pub mod shock_pulse;
pub mod shock_pulse_dva;
