//! The FMI framework, shared by every model: the C ABI edge and the instance life cycle.
//!
//! - [`variables`]: the vocabulary of a variable table (causality, units, the token);
//! - [`instance`]: the life cycle shared by both APIs;
//! - `ffi`: the panic boundary and the pointer checks of every exported function;
//! - `glue`: the bodies shared by the FMI 2 and FMI 3 functions;
//! - [`fmi2`], [`fmi3`]: the C ABI of each standard, as macros a model instantiates.

#[doc(hidden)]
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
#[doc(hidden)]
pub mod glue;
pub mod instance;
pub mod variables;
