//! The fmi2 functions, generic over the model. Each one checks its pointers and the state
//! machine, runs the safe [`Instance`] method under `catch_unwind` and turns the outcome
//! into a status, logging the message of every failure. [`crate::export_fmu!`] exports
//! them under their C names.

pub mod fmi3;

use crate::description::{guid, model_description};
use crate::ffi::*;
use crate::instance::{CallResult, Instance, Snapshot};
use crate::logger::Logger;
use crate::model::Model;
use crate::phase::{Call, Phase};
use crate::serialize;
use std::ffi::{CStr, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

const INSTANCE_TAG: u64 = 0x464d_5553_594e_4931; // "FMUSYNI1"
const STATE_TAG: u64 = 0x464d_5553_594e_5331; // "FMUSYNS1"

/// What a `fmi2Component` points to; `repr(C)` puts the tag first, so checking a foreign
/// pointer reads its first 8 bytes only.
#[repr(C)]
struct Wrapper<M: Model> {
    tag: u64,
    guid: String,
    inst: Instance<M>,
}

/// What a `fmi2FMUstate` points to (tag first, as in [`Wrapper`]).
#[repr(C)]
struct StateBox<M> {
    tag: u64,
    snapshot: Snapshot<M>,
}

/// `fmi2GetTypesPlatform`.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// The model description of `M`, as packaged next to the library.
pub fn description<M: Model>() -> String {
    model_description(M::table())
}

unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the caller passes a NUL-terminated string, as the standard requires.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what} is a null pointer"))
    } else {
        // SAFETY: the standard makes the caller provide `n` elements at `p`.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(format!("{what} is a null pointer"))
    } else {
        // SAFETY: as for `slice`, and the importer does not alias the output buffer.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

unsafe fn out<'a, T>(p: *mut T, what: &str) -> CallResult<&'a mut T> {
    // SAFETY: a non-null output pointer must be valid, as the standard requires.
    unsafe { p.as_mut() }.ok_or_else(|| format!("{what} is a null pointer"))
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the instance behind `c` if `call` is allowed in its state.
unsafe fn with<M: Model>(
    c: Component,
    function: &str,
    call: Call,
    kind: Option<FmuType>,
    f: impl FnOnce(&mut Wrapper<M>) -> CallResult,
) -> Status {
    let w = c as *mut Wrapper<M>;
    // SAFETY: a non-null component was returned by our fmi2Instantiate; the tag catches
    // pointers that were not.
    let Some(w) = (unsafe { w.as_mut() }) else {
        return Status::Error;
    };
    if w.tag != INSTANCE_TAG {
        return Status::Error;
    }
    let phase = w.inst.phase();
    if let Some(kind) = kind.filter(|k| *k != w.inst.kind) {
        let msg = format!(
            "{function} is a {kind:?} function; this instance is {:?}",
            w.inst.kind
        );
        return fail(w, Status::Error, &msg);
    }
    if !phase.allows(call) {
        let msg = format!("{function} is not allowed in state {phase:?}");
        return fail(w, Status::Error, &msg);
    }
    match catch_unwind(AssertUnwindSafe(|| f(w))) {
        Ok(Ok(status)) => status,
        Ok(Err(msg)) => fail(w, Status::Error, &format!("{function}: {msg}")),
        Err(payload) => {
            let msg = format!("{function}: internal error (panic): {}", panic_text(&*payload));
            fail(w, Status::Fatal, &msg)
        }
    }
}

fn fail<M: Model>(w: &mut Wrapper<M>, status: Status, msg: &str) -> Status {
    w.inst.log.log(status, msg);
    if w.inst.phase() != Phase::Fatal {
        w.inst.set_phase(if status == Status::Fatal {
            Phase::Fatal
        } else {
            Phase::Error
        });
    }
    status
}

/// `fmi2Instantiate`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn instantiate<M: Model>(
    instance_name: FmiString,
    fmu_type: c_int,
    fmu_guid: FmiString,
    _resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    let result = catch_unwind(|| {
        // SAFETY: the importer passes a valid callback struct or null; it is copied.
        let functions = unsafe { functions.as_ref() };
        let name = unsafe { c_str(instance_name) }.unwrap_or("");
        let log = Logger::new(functions, name, logging_on != FALSE);
        let own = guid(M::table());
        let kind = match fmu_type {
            0 => FmuType::ModelExchange,
            1 => FmuType::CoSimulation,
            other => {
                log.log(
                    Status::Error,
                    &format!("fmi2Instantiate: unknown fmuType {other}"),
                );
                return std::ptr::null_mut();
            }
        };
        match unsafe { c_str(fmu_guid) } {
            Some(g) if g == own => {}
            g => {
                let msg = format!("fmi2Instantiate: GUID {g:?} does not match the model's {own}");
                log.log(Status::Error, &msg);
                return std::ptr::null_mut();
            }
        }
        if name.is_empty() {
            log.log(Status::Error, "fmi2Instantiate: instanceName is empty or null");
            return std::ptr::null_mut();
        }
        let w = Box::new(Wrapper {
            tag: INSTANCE_TAG,
            guid: own,
            inst: Instance::<M>::new(kind, log),
        });
        Box::into_raw(w) as Component
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` is null or a component of this model not yet freed.
pub unsafe fn free_instance<M: Model>(c: Component) {
    let w = c as *mut Wrapper<M>;
    // SAFETY: see `with`.
    if let Some(wr) = unsafe { w.as_mut() }
        && wr.tag == INSTANCE_TAG
    {
        wr.tag = 0;
        // SAFETY: allocated by Box::into_raw in `instantiate`.
        drop(unsafe { Box::from_raw(w) });
    }
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    function: &str,
    on: Boolean,
    n: usize,
    categories: *const FmiString,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::SetDebugLogging, None, |w| {
            let cats = slice(categories, n, "categories")?
                .iter()
                .map(|&p| {
                    c_str(p)
                        .map(str::to_owned)
                        .ok_or("a category is null or not UTF-8")
                })
                .collect::<Result<Vec<_>, _>>()?;
            w.inst.log.set_debug(on != FALSE, &cats)?;
            Ok(Status::Ok)
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: Boolean,
    _stop_time: f64,
) -> Status {
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", Call::SetupExperiment, None, |w| {
            w.inst.setup_experiment(start_time)
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_initialization_mode<M: Model>(c: Component) -> Status {
    unsafe {
        with::<M>(
            c,
            "fmi2EnterInitializationMode",
            Call::EnterInitializationMode,
            None,
            |w| w.inst.enter_initialization(),
        )
    }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn exit_initialization_mode<M: Model>(c: Component, function: &str) -> Status {
    unsafe {
        with::<M>(c, function, Call::ExitInitializationMode, None, |w| {
            w.inst.exit_initialization()
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn terminate<M: Model>(c: Component, function: &str) -> Status {
    unsafe {
        with::<M>(c, function, Call::Terminate, None, |w| {
            w.inst.set_phase(Phase::Terminated);
            Ok(Status::Ok)
        })
    }
}

/// `fmi2Reset`.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn reset<M: Model>(c: Component, function: &str) -> Status {
    unsafe {
        with::<M>(c, function, Call::Reset, None, |w| {
            w.inst.reset();
            w.inst.log.log(Status::Ok, "reset to start values");
            Ok(Status::Ok)
        })
    }
}

/// `fmi2GetReal`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn get_real<M: Model>(
    c: Component,
    function: &str,
    vr: *const ValueReference,
    n: usize,
    value: *mut f64,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::GetValues, None, |w| {
            let vrs = slice(vr, n, "vr")?;
            let out = slice_mut(value, n, "value")?;
            w.inst.get_real(vrs, out)
        })
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn set_real<M: Model>(
    c: Component,
    function: &str,
    vr: *const ValueReference,
    n: usize,
    value: *const f64,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::SetValues, None, |w| {
            let vrs = slice(vr, n, "vr")?;
            let values = slice(value, n, "value")?;
            w.inst.set_real(vrs, values)
        })
    }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn get_integer<M: Model>(
    c: Component,
    function: &str,
    vr: *const ValueReference,
    n: usize,
    value: *mut c_int,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::GetValues, None, |w| {
            let vrs = slice(vr, n, "vr")?;
            let out = slice_mut(value, n, "value")?;
            w.inst.get_integer(vrs, out)
        })
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn set_integer<M: Model>(
    c: Component,
    function: &str,
    vr: *const ValueReference,
    n: usize,
    value: *const c_int,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::SetValues, None, |w| {
            let vrs = slice(vr, n, "vr")?;
            let values = slice(value, n, "value")?;
            w.inst.set_integer(vrs, values)
        })
    }
}

/// `fmi2Get/SetBoolean`, `String`: the models have no such variables, so every value
/// reference is unknown.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn no_such_values<M: Model>(
    c: Component,
    function: &str,
    get: bool,
    vr: *const ValueReference,
    n: usize,
    value: *const c_void,
) -> Status {
    let call = if get { Call::GetValues } else { Call::SetValues };
    unsafe {
        with::<M>(c, function, call, None, |_| {
            let vrs = slice(vr, n, "vr")?;
            if n > 0 && value.is_null() {
                return Err("value is a null pointer".into());
            }
            match vrs.first() {
                Some(vr) => Err(format!(
                    "unknown value reference {vr}: the model has no variables of this type"
                )),
                None => Ok(Status::Ok),
            }
        })
    }
}

/// `fmi2GetFMUstate`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn get_fmu_state<M: Model>(c: Component, function: &str, state: *mut FmuState) -> Status {
    unsafe {
        with::<M>(c, function, Call::GetFmuState, None, |w| {
            let slot = out(state, "FMUstate")?;
            let snapshot = w.inst.snapshot();
            match (*slot as *mut StateBox<M>).as_mut() {
                Some(b) if b.tag == STATE_TAG => b.snapshot = snapshot,
                Some(_) => return Err("FMUstate does not point to a state of this model".into()),
                None => {
                    let b = Box::new(StateBox {
                        tag: STATE_TAG,
                        snapshot,
                    });
                    *slot = Box::into_raw(b) as FmuState;
                }
            }
            Ok(Status::Ok)
        })
    }
}

unsafe fn state_ref<'a, M>(state: FmuState) -> CallResult<&'a StateBox<M>> {
    match unsafe { (state as *const StateBox<M>).as_ref() } {
        Some(b) if b.tag == STATE_TAG => Ok(b),
        Some(_) => Err("FMUstate does not point to a state of this model".into()),
        None => Err("FMUstate is a null pointer".into()),
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn set_fmu_state<M: Model>(c: Component, function: &str, state: FmuState) -> Status {
    unsafe {
        with::<M>(c, function, Call::SetFmuState, None, |w| {
            let b = state_ref::<M>(state)?;
            w.inst.restore(&b.snapshot);
            Ok(Status::Ok)
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn free_fmu_state<M: Model>(c: Component, function: &str, state: *mut FmuState) -> Status {
    unsafe {
        with::<M>(c, function, Call::FreeFmuState, None, |_| {
            let slot = out(state, "FMUstate")?;
            if slot.is_null() {
                return Ok(Status::Ok);
            }
            let b = *slot as *mut StateBox<M>;
            if (*b).tag != STATE_TAG {
                return Err("FMUstate does not point to a state of this model".into());
            }
            (*b).tag = 0;
            drop(Box::from_raw(b));
            *slot = std::ptr::null_mut();
            Ok(Status::Ok)
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn serialized_size<M: Model>(
    c: Component,
    function: &str,
    state: FmuState,
    size: *mut usize,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::SerializeFmuState, None, |w| {
            let b = state_ref::<M>(state)?;
            *out(size, "size")? = serialize::to_bytes(&b.snapshot, &w.guid).len();
            Ok(Status::Ok)
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn serialize_state<M: Model>(
    c: Component,
    function: &str,
    state: FmuState,
    bytes: *mut Byte,
    size: usize,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::SerializeFmuState, None, |w| {
            let b = state_ref::<M>(state)?;
            let data = serialize::to_bytes(&b.snapshot, &w.guid);
            if data.len() != size {
                return Err(format!("buffer has {size} bytes, the state needs {}", data.len()));
            }
            let dst = slice_mut(bytes as *mut u8, size, "serializedState")?;
            dst.copy_from_slice(&data);
            Ok(Status::Ok)
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn deserialize_state<M: Model>(
    c: Component,
    function: &str,
    bytes: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::DeserializeFmuState, None, |w| {
            let data = slice(bytes as *const u8, size, "serializedState")?;
            let t = M::table();
            let snapshot = serialize::from_bytes(data, &w.guid, t.states.len(), t.variables.len())?;
            let slot = out(state, "FMUstate")?;
            match (*slot as *mut StateBox<M>).as_mut() {
                Some(b) if b.tag == STATE_TAG => b.snapshot = snapshot,
                Some(_) => return Err("FMUstate does not point to a state of this model".into()),
                None => {
                    *slot = Box::into_raw(Box::new(StateBox {
                        tag: STATE_TAG,
                        snapshot,
                    })) as FmuState
                }
            }
            Ok(Status::Ok)
        })
    }
}

/// A function the models do not provide (directional and input/output derivatives).
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn unsupported<M: Model>(c: Component, function: &str, call: Call, capability: &str) -> Status {
    unsafe {
        with::<M>(c, function, call, None, |_| {
            Err(format!(
                "not supported: the model description declares {capability}"
            ))
        })
    }
}

/// `fmi2GetDirectionalDerivative`, for models whose table declares exact derivatives
/// ([`ModelTable::directional`](crate::ModelTable)).
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(
    c: Component,
    function: &str,
    unknown: *const ValueReference,
    n_unknown: usize,
    known: *const ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Status {
    if !M::table().directional {
        return unsafe {
            unsupported::<M>(
                c,
                function,
                Call::DirectionalDerivative,
                "providesDirectionalDerivative=\"false\"",
            )
        };
    }
    unsafe {
        with::<M>(c, function, Call::DirectionalDerivative, None, |w| {
            let unknowns = slice(unknown, n_unknown, "vUnknown_ref")?;
            let knowns = slice(known, n_known, "vKnown_ref")?;
            let dv_known = slice(dv_known, n_known, "dvKnown")?;
            let dv_unknown = slice_mut(dv_unknown, n_unknown, "dvUnknown")?;
            w.inst
                .get_directional_derivative(unknowns, knowns, dv_known, dv_unknown)
        })
    }
}

// ---- Model Exchange ----

/// `fmi2EnterEventMode`, `fmi2EnterContinuousTimeMode`: mode switches.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn enter_mode<M: Model>(c: Component, function: &str, call: Call, to: Phase) -> Status {
    unsafe {
        with::<M>(c, function, call, Some(FmuType::ModelExchange), |w| {
            w.inst.set_phase(to);
            Ok(Status::Ok)
        })
    }
}

/// `fmi2NewDiscreteStates`: the models have no discrete states or events.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn new_discrete_states<M: Model>(c: Component, info: *mut EventInfo) -> Status {
    unsafe {
        with::<M>(
            c,
            "fmi2NewDiscreteStates",
            Call::NewDiscreteStates,
            Some(FmuType::ModelExchange),
            |_| {
                let info = out(info, "eventInfo")?;
                info.new_discrete_states_needed = FALSE;
                info.terminate_simulation = FALSE;
                info.nominals_of_continuous_states_changed = FALSE;
                info.values_of_continuous_states_changed = FALSE;
                info.next_event_time_defined = FALSE;
                info.next_event_time = 0.0;
                Ok(Status::Ok)
            },
        )
    }
}

/// `fmi2CompletedIntegratorStep`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Component,
    function: &str,
    _no_set_prior: Boolean,
    enter_event_mode: *mut Boolean,
    terminate_simulation: *mut Boolean,
) -> Status {
    unsafe {
        with::<M>(
            c,
            function,
            Call::CompletedIntegratorStep,
            Some(FmuType::ModelExchange),
            |_| {
                *out(enter_event_mode, "enterEventMode")? = FALSE;
                *out(terminate_simulation, "terminateSimulation")? = FALSE;
                Ok(Status::Ok)
            },
        )
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn set_time<M: Model>(c: Component, function: &str, time: f64) -> Status {
    unsafe {
        with::<M>(c, function, Call::SetTime, Some(FmuType::ModelExchange), |w| {
            w.inst.set_time(time)
        })
    }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn set_continuous_states<M: Model>(
    c: Component,
    function: &str,
    x: *const f64,
    nx: usize,
) -> Status {
    unsafe {
        with::<M>(
            c,
            function,
            Call::SetContinuousStates,
            Some(FmuType::ModelExchange),
            |w| w.inst.set_states(slice(x, nx, "x")?),
        )
    }
}

/// `fmi2GetContinuousStates`, `fmi2GetDerivatives`, `fmi2GetNominalsOfContinuousStates`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn get_state_vector<M: Model>(
    c: Component,
    function: &str,
    call: Call,
    x: *mut f64,
    nx: usize,
) -> Status {
    unsafe {
        with::<M>(c, function, call, Some(FmuType::ModelExchange), |w| {
            let dst = slice_mut(x, nx, "vector")?;
            match call {
                Call::GetDerivatives => w.inst.get_derivatives(dst),
                Call::GetNominals => w.inst.get_nominals(dst),
                Call::GetContinuousStates => w.inst.get_states(dst),
                other => unreachable!("{other:?} is not a state-vector call"),
            }
        })
    }
}

/// `fmi2GetEventIndicators`: the models have none.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn get_event_indicators<M: Model>(
    c: Component,
    function: &str,
    _ind: *mut f64,
    ni: usize,
) -> Status {
    unsafe {
        with::<M>(
            c,
            function,
            Call::GetDerivatives,
            Some(FmuType::ModelExchange),
            |_| {
                if ni == 0 {
                    Ok(Status::Ok)
                } else {
                    Err(format!("the model has 0 event indicators, not {ni}"))
                }
            },
        )
    }
}

// ---- Co-Simulation ----

/// `fmi2DoStep`.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn do_step<M: Model>(
    c: Component,
    function: &str,
    t: f64,
    h: f64,
    _no_set_prior: Boolean,
) -> Status {
    unsafe {
        with::<M>(c, function, Call::DoStep, Some(FmuType::CoSimulation), |w| {
            w.inst.do_step(t, h)
        })
    }
}

/// `fmi2CancelStep`: never allowed, since no step is ever pending.
///
/// # Safety
/// `c` as for [`free_instance`].
pub unsafe fn cancel_step<M: Model>(c: Component) -> Status {
    unsafe {
        with::<M>(
            c,
            "fmi2CancelStep",
            Call::CancelStep,
            Some(FmuType::CoSimulation),
            |_| Ok(Status::Ok),
        )
    }
}

/// `fmi2GetStatus` and its typed variants. `value` is written only for the kinds this
/// FMU can answer: `fmi2DoStepStatus` (Ok), `fmi2LastSuccessfulTime`, `fmi2Terminated`.
///
/// # Safety
/// Arguments as the FMI 2.0 standard specifies.
pub unsafe fn get_status<M: Model>(c: Component, function: &str, kind: c_int, value: *mut c_void) -> Status {
    unsafe {
        with::<M>(c, function, Call::GetStatus, Some(FmuType::CoSimulation), |w| {
            match (function, kind) {
                ("fmi2GetStatus", 0) => *out(value as *mut Status, "value")? = Status::Ok,
                ("fmi2GetRealStatus", 2) => *out(value as *mut f64, "value")? = w.inst.s.time,
                ("fmi2GetBooleanStatus", 3) => *out(value as *mut Boolean, "value")? = FALSE,
                _ => return Ok(Status::Discard),
            }
            Ok(Status::Ok)
        })
    }
}
