//! [`export_fmu!`]: the 44 `extern "C"` fmi2 functions of one model.

/// Exports every FMI 2.0 function (common, Model Exchange and Co-Simulation) for the
/// model type `$model`, which implements [`crate::Model`]. Use it once in a `cdylib`.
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
                unsafe { api::set_debug_logging::<M>(c, on, n, cats) }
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
                unsafe { api::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
                unsafe { api::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
                unsafe { api::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *mut f64,
            ) -> Status {
                unsafe { api::get_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *mut c_int,
            ) -> Status {
                unsafe { api::get_integer::<M>(c, vr, n, v) }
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
                unsafe { api::set_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                v: *const c_int,
            ) -> Status {
                unsafe { api::set_integer::<M>(c, vr, n, v) }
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
                unsafe { api::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, s: FmuState) -> Status {
                unsafe { api::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, s: *mut FmuState) -> Status {
                unsafe { api::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Component,
                s: FmuState,
                size: *mut usize,
            ) -> Status {
                unsafe { api::serialized_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Component,
                s: FmuState,
                b: *mut Byte,
                size: usize,
            ) -> Status {
                unsafe { api::serialize_state::<M>(c, s, b, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Component,
                b: *const Byte,
                size: usize,
                s: *mut FmuState,
            ) -> Status {
                unsafe { api::deserialize_state::<M>(c, b, size, s) }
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
                unsafe { api::get_directional_derivative::<M>(c, vu, nu, vk, nk, dk, du) }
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
                unsafe { api::completed_integrator_step::<M>(c, no_set, enter, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: Component, t: f64) -> Status {
                unsafe { api::set_time::<M>(c, t) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: Component,
                x: *const f64,
                nx: usize,
            ) -> Status {
                unsafe { api::set_continuous_states::<M>(c, x, nx) }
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
                unsafe { api::get_event_indicators::<M>(c, ind, ni) }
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
                unsafe { api::do_step::<M>(c, t, h, no_set) }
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
    };
}
