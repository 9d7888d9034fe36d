//! The fmi2 function table of one FMU library, resolved with `libloading`, with the C
//! types written out by hand (no headers, no bindgen).

use libloading::Library;
use std::ffi::{c_char, c_int, c_void};
use std::path::Path;

/// `fmi2Component`.
pub type Component = *mut c_void;
/// `fmi2Status` as returned over the C ABI (kept an integer: a foreign FMU may return
/// anything).
pub type RawStatus = c_int;

/// `fmi2CallbackFunctions`. The logger is the C shim in `logger.c`, typed here without
/// its varargs: only the shim is ever called through it.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    pub allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub free_memory: unsafe extern "C" fn(*mut c_void),
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// `fmi2EventInfo`.
#[repr(C)]
#[derive(Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

fn_table! {
    /// Functions every FMI 2.0 library exports.
    Common {
        get_types_platform = "fmi2GetTypesPlatform": fn() -> *const c_char;
        get_version = "fmi2GetVersion": fn() -> *const c_char;
        set_debug_logging = "fmi2SetDebugLogging": fn(Component, c_int, usize, *const *const c_char) -> RawStatus;
        instantiate = "fmi2Instantiate": fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component;
        free_instance = "fmi2FreeInstance": fn(Component);
        setup_experiment = "fmi2SetupExperiment": fn(Component, c_int, f64, f64, c_int, f64) -> RawStatus;
        enter_initialization_mode = "fmi2EnterInitializationMode": fn(Component) -> RawStatus;
        exit_initialization_mode = "fmi2ExitInitializationMode": fn(Component) -> RawStatus;
        terminate = "fmi2Terminate": fn(Component) -> RawStatus;
        reset = "fmi2Reset": fn(Component) -> RawStatus;
        get_real = "fmi2GetReal": fn(Component, *const u32, usize, *mut f64) -> RawStatus;
        get_integer = "fmi2GetInteger": fn(Component, *const u32, usize, *mut c_int) -> RawStatus;
        get_boolean = "fmi2GetBoolean": fn(Component, *const u32, usize, *mut c_int) -> RawStatus;
        get_string = "fmi2GetString": fn(Component, *const u32, usize, *mut *const c_char) -> RawStatus;
        set_real = "fmi2SetReal": fn(Component, *const u32, usize, *const f64) -> RawStatus;
        set_integer = "fmi2SetInteger": fn(Component, *const u32, usize, *const c_int) -> RawStatus;
        set_boolean = "fmi2SetBoolean": fn(Component, *const u32, usize, *const c_int) -> RawStatus;
        set_string = "fmi2SetString": fn(Component, *const u32, usize, *const *const c_char) -> RawStatus;
        get_fmu_state = "fmi2GetFMUstate": fn(Component, *mut *mut c_void) -> RawStatus;
        set_fmu_state = "fmi2SetFMUstate": fn(Component, *mut c_void) -> RawStatus;
        free_fmu_state = "fmi2FreeFMUstate": fn(Component, *mut *mut c_void) -> RawStatus;
        serialized_fmu_state_size = "fmi2SerializedFMUstateSize": fn(Component, *mut c_void, *mut usize) -> RawStatus;
        serialize_fmu_state = "fmi2SerializeFMUstate": fn(Component, *mut c_void, *mut c_char, usize) -> RawStatus;
        deserialize_fmu_state = "fmi2DeSerializeFMUstate": fn(Component, *const c_char, usize, *mut *mut c_void) -> RawStatus;
        get_directional_derivative = "fmi2GetDirectionalDerivative": fn(Component, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> RawStatus;
    }
}

fn_table! {
    /// Co-Simulation functions.
    CoSimulation {
        set_real_input_derivatives = "fmi2SetRealInputDerivatives": fn(Component, *const u32, usize, *const c_int, *const f64) -> RawStatus;
        get_real_output_derivatives = "fmi2GetRealOutputDerivatives": fn(Component, *const u32, usize, *const c_int, *mut f64) -> RawStatus;
        do_step = "fmi2DoStep": fn(Component, f64, f64, c_int) -> RawStatus;
        cancel_step = "fmi2CancelStep": fn(Component) -> RawStatus;
        get_status = "fmi2GetStatus": fn(Component, c_int, *mut c_int) -> RawStatus;
        get_real_status = "fmi2GetRealStatus": fn(Component, c_int, *mut f64) -> RawStatus;
        get_integer_status = "fmi2GetIntegerStatus": fn(Component, c_int, *mut c_int) -> RawStatus;
        get_boolean_status = "fmi2GetBooleanStatus": fn(Component, c_int, *mut c_int) -> RawStatus;
        get_string_status = "fmi2GetStringStatus": fn(Component, c_int, *mut *const c_char) -> RawStatus;
    }
}

fn_table! {
    /// Model Exchange functions.
    ModelExchange {
        enter_event_mode = "fmi2EnterEventMode": fn(Component) -> RawStatus;
        new_discrete_states = "fmi2NewDiscreteStates": fn(Component, *mut EventInfo) -> RawStatus;
        enter_continuous_time_mode = "fmi2EnterContinuousTimeMode": fn(Component) -> RawStatus;
        completed_integrator_step = "fmi2CompletedIntegratorStep": fn(Component, c_int, *mut c_int, *mut c_int) -> RawStatus;
        set_time = "fmi2SetTime": fn(Component, f64) -> RawStatus;
        set_continuous_states = "fmi2SetContinuousStates": fn(Component, *const f64, usize) -> RawStatus;
        get_derivatives = "fmi2GetDerivatives": fn(Component, *mut f64, usize) -> RawStatus;
        get_event_indicators = "fmi2GetEventIndicators": fn(Component, *mut f64, usize) -> RawStatus;
        get_continuous_states = "fmi2GetContinuousStates": fn(Component, *mut f64, usize) -> RawStatus;
        get_nominals_of_continuous_states = "fmi2GetNominalsOfContinuousStates": fn(Component, *mut f64, usize) -> RawStatus;
    }
}

/// Which FMI interface a library is loaded for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    ModelExchange,
    CoSimulation,
}

impl Kind {
    /// The `fmi2Type` value.
    pub fn fmi2_type(self) -> c_int {
        match self {
            Kind::ModelExchange => 0,
            Kind::CoSimulation => 1,
        }
    }
}

/// The environment variable naming libraries to load, with their symbols global, before
/// any FMU library: `:`-separated paths, e.g. libpython for FMUs exported from Python,
/// which expect the interpreter to be loaded already.
pub const PRELOAD_VAR: &str = "FMUSYN_PRELOAD";

/// Loads the libraries of [`PRELOAD_VAR`] once per process; they stay loaded.
pub(super) fn preload() -> Result<(), String> {
    use libloading::os::unix::{Library as UnixLibrary, RTLD_GLOBAL, RTLD_NOW};
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        let Some(list) = std::env::var_os(PRELOAD_VAR) else {
            return Ok(());
        };
        for path in std::env::split_paths(&list).filter(|p| !p.as_os_str().is_empty()) {
            // SAFETY: as for an FMU library: loading runs its initializers.
            let lib = unsafe { UnixLibrary::open(Some(&path), RTLD_NOW | RTLD_GLOBAL) }
                .map_err(|e| format!("{PRELOAD_VAR}: {}: {}", path.display(), load_error(&e)))?;
            // Kept for the life of the process: the FMUs link against its symbols.
            std::mem::forget(lib);
        }
        Ok(())
    })
    .clone()
}

/// The dynamic loader's own message for a library that does not load, with a hint where
/// the library expects symbols of an interpreter that is not loaded.
pub(super) fn load_error(e: &libloading::Error) -> String {
    let words = std::error::Error::source(e).map_or_else(|| e.to_string(), |s| s.to_string());
    let mut line = format!("cannot load the library: {words}");
    if let Some(symbol) = words.split("undefined symbol: ").nth(1) {
        let symbol = symbol.split_whitespace().next().unwrap_or(symbol);
        if symbol.starts_with("_Py") || symbol.starts_with("Py") {
            line.push_str(&format!(
                " (the library expects libpython to be loaded already: set {PRELOAD_VAR} to its path, e.g. {PRELOAD_VAR}=/usr/lib/x86_64-linux-gnu/libpython3.11.so.1.0)"
            ));
        } else {
            line.push_str(&format!(
                " (the library expects another library to be loaded already: set {PRELOAD_VAR} to the one that defines {symbol})"
            ));
        }
    }
    line
}

/// A loaded library with its resolved functions. The function pointers stay valid for
/// as long as the struct lives, since it owns the library.
pub struct Binding {
    pub common: Common,
    pub cs: Option<CoSimulation>,
    pub me: Option<ModelExchange>,
    _lib: Library,
}

impl Binding {
    /// Loads `path` and resolves the common functions and those of `kind`.
    pub fn load(path: &Path, kind: Kind) -> Result<Self, String> {
        preload()?;
        // SAFETY: loading runs the library's initializers; an FMU is trusted code to the
        // extent that it is run at all.
        let lib = unsafe { Library::new(path) }.map_err(|e| load_error(&e))?;
        let common = Common::load(&lib)?;
        let (cs, me) = match kind {
            Kind::CoSimulation => (Some(CoSimulation::load(&lib)?), None),
            Kind::ModelExchange => (None, Some(ModelExchange::load(&lib)?)),
        };
        Ok(Binding {
            common,
            cs,
            me,
            _lib: lib,
        })
    }
}
