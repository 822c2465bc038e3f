//! The FMUs built on the physics and the FMI framework, one folder each.
//!
//! - [`bumper`]: the bumper (its variable table, co-simulation step, model exchange, running
//!   shock response spectrum and directional derivatives);
//! - [`shock_pulse`]: the ShockPulse source FMU (the impact as an output), with its
//!   synthesized kind;
//! - [`foundation`]: the Foundation FMU (a deck mass on springs and dampers to the hull, loaded
//!   by the bumper's force).

pub mod bumper;
pub mod foundation;
pub mod shock_pulse;
