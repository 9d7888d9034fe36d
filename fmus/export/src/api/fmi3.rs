//! The fmi3 functions, generic over the model: the same instance, state machine and checks
//! as FMI 2.0 (an `fmi3Instance` is the same wrapper as an `fmi2Component`), with FMI 3.0's
//! signatures: `nValues` beside every value array, `bool` flags, the start time passed on
//! entering initialization, out-parameters of `fmi3DoStep`. The models have Float64 and
//! Int32 variables only; the other types have none, and clocks, configuration mode, event
//! mode in Co-Simulation and adjoint derivatives are refused.

use super::{INSTANCE_TAG, Wrapper, c_str, out, slice, slice_mut, unsupported, with};
use crate::description::{guid, time_value_reference};
use crate::ffi::*;
use crate::instance::Instance;
use crate::logger::Logger;
use crate::model::Model;
use crate::phase::Call;
use std::panic::catch_unwind;

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateCoSimulation`.
///
/// # Safety
/// Arguments as the FMI 3.0 standard specifies.
pub unsafe fn instantiate<M: Model>(
    function: &str,
    kind: FmuType,
    instance_name: FmiString,
    token: FmiString,
    logging_on: Boolean3,
    environment: ComponentEnvironment,
    log_message: LogMessage3,
) -> Component {
    let result = catch_unwind(|| {
        let name = unsafe { c_str(instance_name) }.unwrap_or("");
        let log = Logger::new3(log_message, environment, name, logging_on);
        let own = guid(M::table());
        match unsafe { c_str(token) } {
            Some(t) if t == own => {}
            t => {
                let msg = format!("{function}: instantiationToken {t:?} does not match the model's {own}");
                log.log(Status::Error, &msg);
                return std::ptr::null_mut();
            }
        }
        if name.is_empty() {
            log.log(
                Status::Error,
                &format!("{function}: instanceName is empty or null"),
            );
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

/// `fmi3EnterInitializationMode`: FMI 2.0's `fmi2SetupExperiment` and
/// `fmi2EnterInitializationMode` in one call.
///
/// # Safety
/// `c` as for [`super::free_instance`].
pub unsafe fn enter_initialization_mode<M: Model>(c: Component, start_time: f64) -> Status {
    unsafe {
        with::<M>(
            c,
            "fmi3EnterInitializationMode",
            Call::EnterInitializationMode,
            None,
            |w| {
                w.inst.setup_experiment(start_time)?;
                w.inst.enter_initialization()
            },
        )
    }
}

/// `fmi3GetFloat64`: the table's Real variables, and `time`, which FMI 3.0 declares.
///
/// # Safety
/// Arguments as the FMI 3.0 standard specifies (`n_values` checked by the caller).
pub unsafe fn get_float64<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    values: *mut f64,
) -> Status {
    let time = time_value_reference(M::table()) as ValueReference;
    unsafe {
        with::<M>(c, "fmi3GetFloat64", Call::GetValues, None, |w| {
            let vrs = slice(vr, n, "valueReferences")?;
            let out = slice_mut(values, n, "values")?;
            if !vrs.contains(&time) {
                return w.inst.get_real(vrs, out);
            }
            for (k, &r) in vrs.iter().enumerate() {
                if r == time {
                    out[k] = w.inst.s.time;
                } else {
                    w.inst.get_real(&[r], &mut out[k..=k])?;
                }
            }
            Ok(Status::Ok)
        })
    }
}

/// Runs `then` if every one of the `n_vr` variables gets one value, as scalars do; else
/// answers `fmi3Error` naming the mismatch.
///
/// # Safety
/// `c` as for [`super::free_instance`].
pub unsafe fn scalars<M: Model>(
    c: Component,
    function: &str,
    call: Call,
    n_vr: usize,
    n_values: usize,
    then: impl FnOnce() -> Status,
) -> Status {
    if n_vr == n_values {
        return then();
    }
    unsafe {
        with::<M>(c, function, call, None, |_| {
            Err(format!(
                "nValues is {n_values} for {n_vr} value references, and every variable of this model is a scalar"
            ))
        })
    }
}

/// `fmi3UpdateDiscreteStates`: the models have no discrete states or events.
///
/// # Safety
/// Arguments as the FMI 3.0 standard specifies.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: Model>(
    c: Component,
    needs_update: *mut Boolean3,
    terminate: *mut Boolean3,
    nominals_changed: *mut Boolean3,
    values_changed: *mut Boolean3,
    next_time_defined: *mut Boolean3,
    next_time: *mut f64,
) -> Status {
    unsafe {
        with::<M>(
            c,
            "fmi3UpdateDiscreteStates",
            Call::NewDiscreteStates,
            Some(FmuType::ModelExchange),
            |_| {
                *out(needs_update, "discreteStatesNeedUpdate")? = false;
                *out(terminate, "terminateSimulation")? = false;
                *out(nominals_changed, "nominalsOfContinuousStatesChanged")? = false;
                *out(values_changed, "valuesOfContinuousStatesChanged")? = false;
                *out(next_time_defined, "nextEventTimeDefined")? = false;
                *out(next_time, "nextEventTime")? = 0.0;
                Ok(Status::Ok)
            },
        )
    }
}

/// `fmi3CompletedIntegratorStep`.
///
/// # Safety
/// Arguments as the FMI 3.0 standard specifies.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Component,
    enter_event_mode: *mut Boolean3,
    terminate: *mut Boolean3,
) -> Status {
    unsafe {
        with::<M>(
            c,
            "fmi3CompletedIntegratorStep",
            Call::CompletedIntegratorStep,
            Some(FmuType::ModelExchange),
            |_| {
                *out(enter_event_mode, "enterEventMode")? = false;
                *out(terminate, "terminateSimulation")? = false;
                Ok(Status::Ok)
            },
        )
    }
}

/// `fmi3GetNumberOfContinuousStates` and `fmi3GetNumberOfEventIndicators` (none).
///
/// # Safety
/// Arguments as the FMI 3.0 standard specifies.
pub unsafe fn count<M: Model>(c: Component, function: &str, states: bool, n: *mut usize) -> Status {
    unsafe {
        with::<M>(c, function, Call::SetDebugLogging, None, |_| {
            *out(n, "the count")? = if states { M::table().states.len() } else { 0 };
            Ok(Status::Ok)
        })
    }
}

/// `fmi3DoStep`: a step always completes; no event is encountered, no early return.
///
/// # Safety
/// Arguments as the FMI 3.0 standard specifies.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: Component,
    t: f64,
    h: f64,
    event_handling_needed: *mut Boolean3,
    terminate: *mut Boolean3,
    early_return: *mut Boolean3,
    last_successful_time: *mut f64,
) -> Status {
    unsafe {
        with::<M>(c, "fmi3DoStep", Call::DoStep, Some(FmuType::CoSimulation), |w| {
            *out(event_handling_needed, "eventHandlingNeeded")? = false;
            *out(terminate, "terminateSimulation")? = false;
            *out(early_return, "earlyReturn")? = false;
            let last = out(last_successful_time, "lastSuccessfulTime")?;
            *last = t;
            let status = w.inst.do_step(t, h)?;
            *last = t + h;
            Ok(status)
        })
    }
}

/// What FMI 3.0 adds that the models do not have: answered with `fmi3Error`.
///
/// # Safety
/// `c` as for [`super::free_instance`].
pub unsafe fn refused<M: Model>(c: Component, function: &str, what: &str) -> Status {
    unsafe { unsupported::<M>(c, function, Call::SetDebugLogging, what) }
}
