//! [`export_fmu!`]: the 44 `extern "C"` fmi2 functions of one model, and the fmi3 ones
//! beside them in the same library.

/// Inside [`export_fmu!`]: the fmi3 getter and setter of a type the models have no
/// variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_absent {
    ($get:ident, $set:ident, $t:ty) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            c: Component,
            vr: *const ValueReference,
            n: usize,
            v: *mut $t,
            _nv: usize,
        ) -> Status {
            unsafe { api::no_such_values::<M>(c, stringify!($get), true, vr, n, v as *const c_void) }
        }
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            c: Component,
            vr: *const ValueReference,
            n: usize,
            v: *const $t,
            _nv: usize,
        ) -> Status {
            unsafe { api::no_such_values::<M>(c, stringify!($set), false, vr, n, v as *const c_void) }
        }
    };
}
/// Inside [`export_fmu!`]: an fmi3 function of what the models do not have; it takes the
/// instance first and answers fmi3Error with a logged reason.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_refused {
    ($name:ident, $what:literal, ($($arg:ident: $t:ty),*)) => {
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: Component, $($arg: $t),*) -> Status {
            $(let _ = $arg;)*
            unsafe { api3::refused::<M>(c, stringify!($name), $what) }
        }
    };
}

/// Exports every FMI 2.0 and FMI 3.0 function (common, Model Exchange and Co-Simulation)
/// for the model type `$model`, which implements [`crate::Model`]. Use it once in a `cdylib`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        /// The exported fmi2 functions (callable from Rust too, e.g. by tests).
        pub mod fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use std::ffi::{c_char, c_int, c_void};
            use $crate::api;
            use $crate::ffi::*;
            use $crate::phase::{Call, Phase};
            type M = $model;

            /// Not an FMI function: the model description the archive must carry, so that
            /// the packager reads it from the built library itself.
            #[unsafe(no_mangle)]
            pub extern "C" fn fmusynModelDescription() -> *const c_char {
                static XML: std::sync::OnceLock<std::ffi::CString> = std::sync::OnceLock::new();
                XML.get_or_init(|| {
                    std::ffi::CString::new(api::description::<M>()).expect("the XML has no NUL byte")
                })
                .as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                api::types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                api::version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Component,
                on: Boolean,
                n: usize,
                cats: *const FmiString,
            ) -> Status {
                unsafe { api::set_debug_logging::<M>(c, "fmi2SetDebugLogging", on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: FmiString,
                kind: c_int,
                guid: FmiString,
                resources: FmiString,
                functions: *const CallbackFunctions,
                visible: Boolean,
                logging_on: Boolean,
            ) -> Component {
                unsafe { api::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
                unsafe { api::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Component,
                tol_defined: Boolean,
                tol: f64,
                start: f64,
                stop_defined: Boolean,
                stop: f64,
            ) -> Status {
                unsafe { api::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
                unsafe { api::enter_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
                unsafe { api::exit_initialization_mode::<M>(c, "fmi2ExitInitializationMode") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
                unsafe { api::terminate::<M>(c, "fmi2Terminate") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
                unsafe { api::reset::<M>(c, "fmi2Reset") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *mut f64,
            ) -> Status {
                unsafe { api::get_real::<M>(c, "fmi2GetReal", vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *mut c_int,
            ) -> Status {
                unsafe { api::get_integer::<M>(c, "fmi2GetInteger", vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *mut Boolean,
            ) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi2GetBoolean", true, vr, n, v as *const c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *mut FmiString,
            ) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi2GetString", true, vr, n, v as *const c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *const f64,
            ) -> Status {
                unsafe { api::set_real::<M>(c, "fmi2SetReal", vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *const c_int,
            ) -> Status {
                unsafe { api::set_integer::<M>(c, "fmi2SetInteger", vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *const Boolean,
            ) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi2SetBoolean", false, vr, n, v as *const c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *const FmiString,
            ) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi2SetString", false, vr, n, v as *const c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, s: *mut FmuState) -> Status {
                unsafe { api::get_fmu_state::<M>(c, "fmi2GetFMUstate", s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, s: FmuState) -> Status {
                unsafe { api::set_fmu_state::<M>(c, "fmi2SetFMUstate", s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, s: *mut FmuState) -> Status {
                unsafe { api::free_fmu_state::<M>(c, "fmi2FreeFMUstate", s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Component,
                s: FmuState,
                size: *mut usize,
            ) -> Status {
                unsafe { api::serialized_size::<M>(c, "fmi2SerializedFMUstateSize", s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Component,
                s: FmuState,
                b: *mut Byte,
                size: usize,
            ) -> Status {
                unsafe { api::serialize_state::<M>(c, "fmi2SerializeFMUstate", s, b, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Component,
                b: *const Byte,
                size: usize,
                s: *mut FmuState,
            ) -> Status {
                unsafe { api::deserialize_state::<M>(c, "fmi2DeSerializeFMUstate", b, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Component,
                vu: *const ValueReference,
                nu: usize,
                vk: *const ValueReference,
                nk: usize,
                dk: *const f64,
                du: *mut f64,
            ) -> Status {
                unsafe { api::get_directional_derivative::<M>(c, "fmi2GetDirectionalDerivative", vu, nu, vk, nk, dk, du) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: Component) -> Status {
                unsafe {
                    api::enter_mode::<M>(
                        c,
                        "fmi2EnterEventMode",
                        Call::EnterEventMode,
                        Phase::EventMode,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Component, info: *mut EventInfo) -> Status {
                unsafe { api::new_discrete_states::<M>(c, info) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Component) -> Status {
                unsafe {
                    api::enter_mode::<M>(
                        c,
                        "fmi2EnterContinuousTimeMode",
                        Call::EnterContinuousTimeMode,
                        Phase::ContinuousTimeMode,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: Component,
                no_set: Boolean,
                enter: *mut Boolean,
                stop: *mut Boolean,
            ) -> Status {
                unsafe { api::completed_integrator_step::<M>(c, "fmi2CompletedIntegratorStep", no_set, enter, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: Component, t: f64) -> Status {
                unsafe { api::set_time::<M>(c, "fmi2SetTime", t) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: Component,
                x: *const f64,
                nx: usize,
            ) -> Status {
                unsafe { api::set_continuous_states::<M>(c, "fmi2SetContinuousStates", x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(c: Component, dx: *mut f64, nx: usize) -> Status {
                unsafe { api::get_state_vector::<M>(c, "fmi2GetDerivatives", Call::GetDerivatives, dx, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: Component,
                ind: *mut f64,
                ni: usize,
            ) -> Status {
                unsafe { api::get_event_indicators::<M>(c, "fmi2GetEventIndicators", ind, ni) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(c: Component, x: *mut f64, nx: usize) -> Status {
                unsafe {
                    api::get_state_vector::<M>(
                        c,
                        "fmi2GetContinuousStates",
                        Call::GetContinuousStates,
                        x,
                        nx,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: Component,
                x: *mut f64,
                nx: usize,
            ) -> Status {
                unsafe {
                    api::get_state_vector::<M>(
                        c,
                        "fmi2GetNominalsOfContinuousStates",
                        Call::GetNominals,
                        x,
                        nx,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Component,
                _vr: *const ValueReference,
                _n: usize,
                _order: *const c_int,
                _v: *const f64,
            ) -> Status {
                unsafe {
                    api::unsupported::<M>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        Call::InputDerivatives,
                        "canInterpolateInputs=\"false\"",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Component,
                _vr: *const ValueReference,
                _n: usize,
                _order: *const c_int,
                _v: *mut f64,
            ) -> Status {
                unsafe {
                    api::unsupported::<M>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        Call::OutputDerivatives,
                        "maxOutputDerivativeOrder=\"0\"",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(c: Component, t: f64, h: f64, no_set: Boolean) -> Status {
                unsafe { api::do_step::<M>(c, "fmi2DoStep", t, h, no_set) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
                unsafe { api::cancel_step::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, v: *mut Status) -> Status {
                unsafe { api::get_status::<M>(c, "fmi2GetStatus", kind, v as *mut c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, v: *mut f64) -> Status {
                unsafe { api::get_status::<M>(c, "fmi2GetRealStatus", kind, v as *mut c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Component,
                kind: c_int,
                v: *mut c_int,
            ) -> Status {
                unsafe { api::get_status::<M>(c, "fmi2GetIntegerStatus", kind, v as *mut c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Component,
                kind: c_int,
                v: *mut Boolean,
            ) -> Status {
                unsafe { api::get_status::<M>(c, "fmi2GetBooleanStatus", kind, v as *mut c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Component,
                kind: c_int,
                v: *mut FmiString,
            ) -> Status {
                unsafe { api::get_status::<M>(c, "fmi2GetStringStatus", kind, v as *mut c_void) }
            }
        }

        /// The exported fmi3 functions, beside the fmi2 ones in the same library.
        pub mod fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use std::ffi::{c_char, c_void};
            use $crate::api;
            use $crate::api::fmi3 as api3;
            use $crate::ffi::*;
            use $crate::phase::{Call, Phase};
            type M = $model;

            /// Not an FMI function: the FMI 3.0 model description, for the packager.
            #[unsafe(no_mangle)]
            pub extern "C" fn fmusynModelDescription3() -> *const c_char {
                static XML: std::sync::OnceLock<std::ffi::CString> = std::sync::OnceLock::new();
                XML.get_or_init(|| {
                    std::ffi::CString::new($crate::model_description3(<M as $crate::Model>::table()))
                        .expect("the XML has no NUL byte")
                })
                .as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                c"3.0".as_ptr()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: Component, on: Boolean3, n: usize, cats: *const FmiString) -> Status {
                unsafe { api::set_debug_logging::<M>(c, "fmi3SetDebugLogging", on as Boolean, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: FmiString,
                token: FmiString,
                _resources: FmiString,
                _visible: Boolean3,
                logging_on: Boolean3,
                env: ComponentEnvironment,
                log: LogMessage3,
            ) -> Component {
                unsafe { api3::instantiate::<M>("fmi3InstantiateModelExchange", FmuType::ModelExchange, name, token, logging_on, env, log) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: FmiString,
                token: FmiString,
                _resources: FmiString,
                _visible: Boolean3,
                logging_on: Boolean3,
                event_mode_used: Boolean3,
                _early_return_allowed: Boolean3,
                _required: *const ValueReference,
                _n_required: usize,
                env: ComponentEnvironment,
                log: LogMessage3,
                _intermediate_update: *const c_void,
            ) -> Component {
                if event_mode_used {
                    // The description says hasEventMode="false".
                    return std::ptr::null_mut();
                }
                unsafe { api3::instantiate::<M>("fmi3InstantiateCoSimulation", FmuType::CoSimulation, name, token, logging_on, env, log) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                _name: FmiString,
                _token: FmiString,
                _resources: FmiString,
                _visible: Boolean3,
                _logging_on: Boolean3,
                _env: ComponentEnvironment,
                _log: LogMessage3,
                _clock_update: *const c_void,
                _lock: *const c_void,
                _unlock: *const c_void,
            ) -> Component {
                // Not declared in the model description.
                std::ptr::null_mut()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Component) {
                unsafe { api::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Component,
                _tol_defined: Boolean3,
                _tol: f64,
                start: f64,
                _stop_defined: Boolean3,
                _stop: f64,
            ) -> Status {
                unsafe { api3::enter_initialization_mode::<M>(c, start) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Component) -> Status {
                unsafe { api::exit_initialization_mode::<M>(c, "fmi3ExitInitializationMode") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: Component) -> Status {
                unsafe { api::enter_mode::<M>(c, "fmi3EnterEventMode", Call::EnterEventMode, Phase::EventMode) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Terminate(c: Component) -> Status {
                unsafe { api::terminate::<M>(c, "fmi3Terminate") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Reset(c: Component) -> Status {
                unsafe { api::reset::<M>(c, "fmi3Reset") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat64(c: Component, vr: *const ValueReference, n: usize, v: *mut f64, nv: usize) -> Status {
                unsafe { api3::scalars::<M>(c, "fmi3GetFloat64", Call::GetValues, n, nv, || api3::get_float64::<M>(c, vr, n, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat64(c: Component, vr: *const ValueReference, n: usize, v: *const f64, nv: usize) -> Status {
                unsafe { api3::scalars::<M>(c, "fmi3SetFloat64", Call::SetValues, n, nv, || api::set_real::<M>(c, "fmi3SetFloat64", vr, n, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt32(c: Component, vr: *const ValueReference, n: usize, v: *mut i32, nv: usize) -> Status {
                unsafe { api3::scalars::<M>(c, "fmi3GetInt32", Call::GetValues, n, nv, || api::get_integer::<M>(c, "fmi3GetInt32", vr, n, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt32(c: Component, vr: *const ValueReference, n: usize, v: *const i32, nv: usize) -> Status {
                unsafe { api3::scalars::<M>(c, "fmi3SetInt32", Call::SetValues, n, nv, || api::set_integer::<M>(c, "fmi3SetInt32", vr, n, v)) }
            }
            $crate::__fmi3_absent!(fmi3GetFloat32, fmi3SetFloat32, f32);
            $crate::__fmi3_absent!(fmi3GetInt8, fmi3SetInt8, i8);
            $crate::__fmi3_absent!(fmi3GetUInt8, fmi3SetUInt8, u8);
            $crate::__fmi3_absent!(fmi3GetInt16, fmi3SetInt16, i16);
            $crate::__fmi3_absent!(fmi3GetUInt16, fmi3SetUInt16, u16);
            $crate::__fmi3_absent!(fmi3GetUInt32, fmi3SetUInt32, u32);
            $crate::__fmi3_absent!(fmi3GetInt64, fmi3SetInt64, i64);
            $crate::__fmi3_absent!(fmi3GetUInt64, fmi3SetUInt64, u64);
            $crate::__fmi3_absent!(fmi3GetBoolean, fmi3SetBoolean, Boolean3);
            $crate::__fmi3_absent!(fmi3GetString, fmi3SetString, FmiString);
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBinary(c: Component, vr: *const ValueReference, n: usize, _sizes: *mut usize, v: *mut *const u8, _nv: usize) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi3GetBinary", true, vr, n, v as *const c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBinary(c: Component, vr: *const ValueReference, n: usize, _sizes: *const usize, v: *const *const u8, _nv: usize) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi3SetBinary", false, vr, n, v as *const c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetClock(c: Component, vr: *const ValueReference, n: usize, v: *mut Boolean3) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi3GetClock", true, vr, n, v as *const c_void) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetClock(c: Component, vr: *const ValueReference, n: usize, v: *const Boolean3) -> Status {
                unsafe { api::no_such_values::<M>(c, "fmi3SetClock", false, vr, n, v as *const c_void) }
            }
            $crate::__fmi3_refused!(fmi3GetNumberOfVariableDependencies, "no variable dependencies", (_vr: ValueReference, _n: *mut usize));
            $crate::__fmi3_refused!(fmi3GetVariableDependencies, "no variable dependencies", (_d: ValueReference, _e: *mut usize, _i: *mut ValueReference, _ie: *mut usize, _k: *mut c_void, _n: usize));
            $crate::__fmi3_refused!(fmi3GetAdjointDerivative, "no adjoint derivatives", (_u: *const ValueReference, _nu: usize, _k: *const ValueReference, _nk: usize, _s: *const f64, _ns: usize, _v: *mut f64, _nv: usize));
            $crate::__fmi3_refused!(fmi3EnterConfigurationMode, "no structural parameters", ());
            $crate::__fmi3_refused!(fmi3ExitConfigurationMode, "no structural parameters", ());
            $crate::__fmi3_refused!(fmi3GetIntervalDecimal, "no clocks", (_vr: *const ValueReference, _n: usize, _i: *mut f64, _q: *mut c_void));
            $crate::__fmi3_refused!(fmi3GetIntervalFraction, "no clocks", (_vr: *const ValueReference, _n: usize, _counters: *mut u64, _r: *mut u64, _q: *mut c_void));
            $crate::__fmi3_refused!(fmi3GetShiftDecimal, "no clocks", (_vr: *const ValueReference, _n: usize, _s: *mut f64));
            $crate::__fmi3_refused!(fmi3GetShiftFraction, "no clocks", (_vr: *const ValueReference, _n: usize, _counters: *mut u64, _r: *mut u64));
            $crate::__fmi3_refused!(fmi3SetIntervalDecimal, "no clocks", (_vr: *const ValueReference, _n: usize, _i: *const f64));
            $crate::__fmi3_refused!(fmi3SetIntervalFraction, "no clocks", (_vr: *const ValueReference, _n: usize, _counters: *const u64, _r: *const u64));
            $crate::__fmi3_refused!(fmi3SetShiftDecimal, "no clocks", (_vr: *const ValueReference, _n: usize, _s: *const f64));
            $crate::__fmi3_refused!(fmi3SetShiftFraction, "no clocks", (_vr: *const ValueReference, _n: usize, _counters: *const u64, _r: *const u64));
            $crate::__fmi3_refused!(fmi3EvaluateDiscreteStates, "no clocks", ());
            $crate::__fmi3_refused!(fmi3EnterStepMode, "hasEventMode=\"false\"", ());
            $crate::__fmi3_refused!(fmi3GetOutputDerivatives, "maxOutputDerivativeOrder=\"0\"", (_vr: *const ValueReference, _n: usize, _o: *const i32, _v: *mut f64, _nv: usize));
            $crate::__fmi3_refused!(fmi3ActivateModelPartition, "no Scheduled Execution", (_clock: ValueReference, _t: f64));
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFMUState(c: Component, s: *mut FmuState) -> Status {
                unsafe { api::get_fmu_state::<M>(c, "fmi3GetFMUState", s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFMUState(c: Component, s: FmuState) -> Status {
                unsafe { api::set_fmu_state::<M>(c, "fmi3SetFMUState", s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: Component, s: *mut FmuState) -> Status {
                unsafe { api::free_fmu_state::<M>(c, "fmi3FreeFMUState", s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: Component, s: FmuState, size: *mut usize) -> Status {
                unsafe { api::serialized_size::<M>(c, "fmi3SerializedFMUStateSize", s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: Component, s: FmuState, bytes: *mut u8, size: usize) -> Status {
                unsafe { api::serialize_state::<M>(c, "fmi3SerializeFMUState", s, bytes as *mut Byte, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: Component, bytes: *const u8, size: usize, s: *mut FmuState) -> Status {
                unsafe { api::deserialize_state::<M>(c, "fmi3DeserializeFMUState", bytes as *const Byte, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: Component,
                unknowns: *const ValueReference,
                n_unknowns: usize,
                knowns: *const ValueReference,
                n_knowns: usize,
                seed: *const f64,
                n_seed: usize,
                sensitivity: *mut f64,
                n_sensitivity: usize,
            ) -> Status {
                const NAME: &str = "fmi3GetDirectionalDerivative";
                unsafe {
                    api3::scalars::<M>(c, NAME, Call::DirectionalDerivative, n_knowns, n_seed, || {
                        api3::scalars::<M>(c, NAME, Call::DirectionalDerivative, n_unknowns, n_sensitivity, || {
                            api::get_directional_derivative::<M>(c, NAME, unknowns, n_unknowns, knowns, n_knowns, seed, sensitivity)
                        })
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: Component,
                needs_update: *mut Boolean3,
                terminate: *mut Boolean3,
                nominals_changed: *mut Boolean3,
                values_changed: *mut Boolean3,
                next_defined: *mut Boolean3,
                next_time: *mut f64,
            ) -> Status {
                unsafe { api3::update_discrete_states::<M>(c, needs_update, terminate, nominals_changed, values_changed, next_defined, next_time) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Component) -> Status {
                unsafe { api::enter_mode::<M>(c, "fmi3EnterContinuousTimeMode", Call::EnterContinuousTimeMode, Phase::ContinuousTimeMode) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: Component, _no_set_prior: Boolean3, enter: *mut Boolean3, terminate: *mut Boolean3) -> Status {
                unsafe { api3::completed_integrator_step::<M>(c, enter, terminate) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(c: Component, t: f64) -> Status {
                unsafe { api::set_time::<M>(c, "fmi3SetTime", t) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: Component, x: *const f64, nx: usize) -> Status {
                unsafe { api::set_continuous_states::<M>(c, "fmi3SetContinuousStates", x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: Component, dx: *mut f64, nx: usize) -> Status {
                unsafe { api::get_state_vector::<M>(c, "fmi3GetContinuousStateDerivatives", Call::GetDerivatives, dx, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: Component, z: *mut f64, n: usize) -> Status {
                unsafe { api::get_event_indicators::<M>(c, "fmi3GetEventIndicators", z, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: Component, x: *mut f64, nx: usize) -> Status {
                unsafe { api::get_state_vector::<M>(c, "fmi3GetContinuousStates", Call::GetContinuousStates, x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize) -> Status {
                unsafe { api::get_state_vector::<M>(c, "fmi3GetNominalsOfContinuousStates", Call::GetNominals, x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Component, n: *mut usize) -> Status {
                unsafe { api3::count::<M>(c, "fmi3GetNumberOfEventIndicators", false, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: Component, n: *mut usize) -> Status {
                unsafe { api3::count::<M>(c, "fmi3GetNumberOfContinuousStates", true, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DoStep(
                c: Component,
                t: f64,
                h: f64,
                _no_set_prior: Boolean3,
                event_handling_needed: *mut Boolean3,
                terminate: *mut Boolean3,
                early_return: *mut Boolean3,
                last_successful_time: *mut f64,
            ) -> Status {
                unsafe { api3::do_step::<M>(c, t, h, event_handling_needed, terminate, early_return, last_successful_time) }
            }
        }
    };
}
