//! The FMUs built on the physics and the FMI framework.
//!
//! - [`bumper`]: the bumper's variable table and its binding to the core;
//! - [`bumper_srs`]: the bumper's optional running shock response spectrum (`srs.*`);
//! - [`shock_pulse`]: the ShockPulse source FMU (the impact as an output);
//! - [`shock_pulse_dva`]: its synthesized kind (`source` = 3, `dva.*`).

pub mod bumper;
pub mod bumper_srs;
pub mod shock_pulse;
pub mod shock_pulse_dva;
