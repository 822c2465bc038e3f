//! The FMI 2 C API as a Rust host sees it (fmi2Functions.h, fmi2FunctionTypes.h): the
//! signatures of the functions a host loads from the built library and the callbacks it
//! passes to fmi2Instantiate. Written once for the project's own hosts (the benches, the
//! linearization task, the fuzzer); nothing here is exported or called by the FMU itself.

use std::ffi::{c_char, c_int, c_void};

pub use super::fmi2::EventInfo;

/// fmi2Component.
pub type Component = *mut c_void;

/// fmi2CallbackLogger, non-variadic: a Rust host cannot define a variadic function, the FMU
/// passes no variadic arguments (it removes `%` from its messages), and on x86-64 System V a
/// non-variadic callee reads the fixed arguments as passed.
pub type Logger =
    unsafe extern "C" fn(Component, *const c_char, c_int, *const c_char, *const c_char);

/// fmi2CallbackFunctions as a host fills it.
#[repr(C)]
pub struct Callbacks {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// fmi2Instantiate: name, fmi2Type, GUID, resource location, callbacks, visible, logging on.
pub type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Callbacks,
    c_int,
    c_int,
) -> Component;
/// fmi2SetupExperiment: tolerance defined, tolerance, start, stop defined, stop.
pub type SetupExperiment = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
/// The calls that take the instance alone (fmi2EnterInitializationMode, fmi2Terminate, ...).
pub type Simple = unsafe extern "C" fn(Component) -> c_int;
pub type FreeInstance = unsafe extern "C" fn(Component);
pub type GetReal = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int;
pub type SetReal = unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> c_int;
pub type SetInteger = unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> c_int;
/// fmi2DoStep: current communication point, step, no set FMU state prior.
pub type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
pub type NewDiscreteStates = unsafe extern "C" fn(Component, *mut EventInfo) -> c_int;
/// fmi2GetDirectionalDerivative: unknowns, knowns, seed, sensitivity.
pub type DirectionalDerivative = unsafe extern "C" fn(
    Component,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    *mut f64,
) -> c_int;
