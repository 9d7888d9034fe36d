//! The C types of the FMI 2.0 API (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`) and the
//! few of FMI 3.0 that differ, written out by hand so that nothing needs the standard's
//! headers or libclang. `fmi3Instance` is the same pointer as `fmi2Component`, and
//! `fmi3Status` has the values of `fmi2Status` (without `Pending`).

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the instance pointer handed to the importer.
pub type Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer passed back to the logger.
pub type ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`.
pub type FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type ValueReference = c_uint;
/// `fmi2Boolean`.
pub type Boolean = c_int;
/// `fmi2String`.
pub type FmiString = *const c_char;
/// `fmi2Byte`.
pub type Byte = c_char;

/// `fmi2True`.
pub const TRUE: Boolean = 1;
/// `fmi2False`.
pub const FALSE: Boolean = 0;

/// `fmi2Status`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// `fmi3Boolean`: C's `bool`.
pub type Boolean3 = bool;

/// `fmi3LogMessageCallback`: the message is plain text, not a format.
pub type LogMessage3 = Option<unsafe extern "C" fn(ComponentEnvironment, Status, FmiString, FmiString)>;

/// `fmi2Type`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmuType {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// `fmi2CallbackLogger`: variadic, `message` is a printf format.
pub type CallbackLogger =
    Option<unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: CallbackLogger,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(ComponentEnvironment, Status)>,
    pub component_environment: ComponentEnvironment,
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct EventInfo {
    pub new_discrete_states_needed: Boolean,
    pub terminate_simulation: Boolean,
    pub nominals_of_continuous_states_changed: Boolean,
    pub values_of_continuous_states_changed: Boolean,
    pub next_event_time_defined: Boolean,
    pub next_event_time: f64,
}
