//! The fmi3 function table of one FMU library, resolved with `libloading`, with the C
//! types written out by hand as for FMI 2.0 (`fmi3Boolean` is C's `bool`).

use super::binding::{Component, Kind, RawStatus, load_error, preload};
use libloading::Library;
use std::ffi::{c_char, c_int, c_void};
use std::path::Path;

/// `fmi3LogMessageCallback`: environment, status, category, message (no format).
pub type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

type Vrs = *const u32;

fn_table! {
    /// Functions of both interfaces.
    Common3 {
        get_version = "fmi3GetVersion": fn() -> *const c_char;
        set_debug_logging = "fmi3SetDebugLogging": fn(Component, bool, usize, *const *const c_char) -> RawStatus;
        free_instance = "fmi3FreeInstance": fn(Component);
        enter_initialization_mode = "fmi3EnterInitializationMode": fn(Component, bool, f64, f64, bool, f64) -> RawStatus;
        exit_initialization_mode = "fmi3ExitInitializationMode": fn(Component) -> RawStatus;
        terminate = "fmi3Terminate": fn(Component) -> RawStatus;
        reset = "fmi3Reset": fn(Component) -> RawStatus;
        get_float32 = "fmi3GetFloat32": fn(Component, Vrs, usize, *mut f32, usize) -> RawStatus;
        get_float64 = "fmi3GetFloat64": fn(Component, Vrs, usize, *mut f64, usize) -> RawStatus;
        get_int8 = "fmi3GetInt8": fn(Component, Vrs, usize, *mut i8, usize) -> RawStatus;
        get_uint8 = "fmi3GetUInt8": fn(Component, Vrs, usize, *mut u8, usize) -> RawStatus;
        get_int16 = "fmi3GetInt16": fn(Component, Vrs, usize, *mut i16, usize) -> RawStatus;
        get_uint16 = "fmi3GetUInt16": fn(Component, Vrs, usize, *mut u16, usize) -> RawStatus;
        get_int32 = "fmi3GetInt32": fn(Component, Vrs, usize, *mut i32, usize) -> RawStatus;
        get_uint32 = "fmi3GetUInt32": fn(Component, Vrs, usize, *mut u32, usize) -> RawStatus;
        get_int64 = "fmi3GetInt64": fn(Component, Vrs, usize, *mut i64, usize) -> RawStatus;
        get_uint64 = "fmi3GetUInt64": fn(Component, Vrs, usize, *mut u64, usize) -> RawStatus;
        get_boolean = "fmi3GetBoolean": fn(Component, Vrs, usize, *mut bool, usize) -> RawStatus;
        get_string = "fmi3GetString": fn(Component, Vrs, usize, *mut *const c_char, usize) -> RawStatus;
        get_binary = "fmi3GetBinary": fn(Component, Vrs, usize, *mut usize, *mut *const u8, usize) -> RawStatus;
        set_float32 = "fmi3SetFloat32": fn(Component, Vrs, usize, *const f32, usize) -> RawStatus;
        set_float64 = "fmi3SetFloat64": fn(Component, Vrs, usize, *const f64, usize) -> RawStatus;
        set_int8 = "fmi3SetInt8": fn(Component, Vrs, usize, *const i8, usize) -> RawStatus;
        set_uint8 = "fmi3SetUInt8": fn(Component, Vrs, usize, *const u8, usize) -> RawStatus;
        set_int16 = "fmi3SetInt16": fn(Component, Vrs, usize, *const i16, usize) -> RawStatus;
        set_uint16 = "fmi3SetUInt16": fn(Component, Vrs, usize, *const u16, usize) -> RawStatus;
        set_int32 = "fmi3SetInt32": fn(Component, Vrs, usize, *const i32, usize) -> RawStatus;
        set_uint32 = "fmi3SetUInt32": fn(Component, Vrs, usize, *const u32, usize) -> RawStatus;
        set_int64 = "fmi3SetInt64": fn(Component, Vrs, usize, *const i64, usize) -> RawStatus;
        set_uint64 = "fmi3SetUInt64": fn(Component, Vrs, usize, *const u64, usize) -> RawStatus;
        set_boolean = "fmi3SetBoolean": fn(Component, Vrs, usize, *const bool, usize) -> RawStatus;
        set_string = "fmi3SetString": fn(Component, Vrs, usize, *const *const c_char, usize) -> RawStatus;
        set_binary = "fmi3SetBinary": fn(Component, Vrs, usize, *const usize, *const *const u8, usize) -> RawStatus;
        get_directional_derivative = "fmi3GetDirectionalDerivative": fn(Component, Vrs, usize, Vrs, usize, *const f64, usize, *mut f64, usize) -> RawStatus;
    }
}

fn_table! {
    /// Co-Simulation functions.
    CoSimulation3 {
        instantiate = "fmi3InstantiateCoSimulation": fn(*const c_char, *const c_char, *const c_char, bool, bool, bool, bool, Vrs, usize, *mut c_void, LogMessage, *const c_void) -> Component;
        do_step = "fmi3DoStep": fn(Component, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> RawStatus;
    }
}

fn_table! {
    /// Model Exchange functions.
    ModelExchange3 {
        instantiate = "fmi3InstantiateModelExchange": fn(*const c_char, *const c_char, *const c_char, bool, bool, *mut c_void, LogMessage) -> Component;
        enter_event_mode = "fmi3EnterEventMode": fn(Component) -> RawStatus;
        update_discrete_states = "fmi3UpdateDiscreteStates": fn(Component, *mut bool, *mut bool, *mut bool, *mut bool, *mut bool, *mut f64) -> RawStatus;
        enter_continuous_time_mode = "fmi3EnterContinuousTimeMode": fn(Component) -> RawStatus;
        completed_integrator_step = "fmi3CompletedIntegratorStep": fn(Component, bool, *mut bool, *mut bool) -> RawStatus;
        set_time = "fmi3SetTime": fn(Component, f64) -> RawStatus;
        set_continuous_states = "fmi3SetContinuousStates": fn(Component, *const f64, usize) -> RawStatus;
        get_derivatives = "fmi3GetContinuousStateDerivatives": fn(Component, *mut f64, usize) -> RawStatus;
        get_event_indicators = "fmi3GetEventIndicators": fn(Component, *mut f64, usize) -> RawStatus;
        get_continuous_states = "fmi3GetContinuousStates": fn(Component, *mut f64, usize) -> RawStatus;
        get_nominals_of_continuous_states = "fmi3GetNominalsOfContinuousStates": fn(Component, *mut f64, usize) -> RawStatus;
    }
}

/// A loaded FMI 3.0 library with its resolved functions, which stay valid as long as
/// the struct lives.
pub struct Binding3 {
    pub common: Common3,
    pub cs: Option<CoSimulation3>,
    pub me: Option<ModelExchange3>,
    _lib: Library,
}

impl Binding3 {
    /// Loads `path` and resolves the common functions and those of `kind`.
    pub fn load(path: &Path, kind: Kind) -> Result<Self, String> {
        preload()?;
        // SAFETY: as for FMI 2.0, loading runs the library's initializers.
        let lib = unsafe { Library::new(path) }.map_err(|e| load_error(&e))?;
        let common = Common3::load(&lib)?;
        let (cs, me) = match kind {
            Kind::CoSimulation => (Some(CoSimulation3::load(&lib)?), None),
            Kind::ModelExchange => (None, Some(ModelExchange3::load(&lib)?)),
        };
        Ok(Binding3 {
            common,
            cs,
            me,
            _lib: lib,
        })
    }
}
