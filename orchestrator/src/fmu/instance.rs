//! A safe, `Send` FMU instance: every call checks its status and turns a failure into an
//! [`FmuError`] that carries the FMU's log.

pub(super) mod fmi3;

use super::binding::{Binding, CallbackFunctions, Component, EventInfo, Kind, RawStatus};
use super::binding3::Binding3;
use super::error::{FmuError, Status};
use super::log::{LogSink, fmusyn_logger};
use std::collections::HashMap;
use std::ffi::{CString, c_void};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc with any arguments is sound; it returns null on failure.
    unsafe { libc_calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: `p` came from `allocate` (the standard requires it) or is null.
    unsafe { libc_free(p) }
}

unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

/// The functions an instance calls: an FMI 2.0 or an FMI 3.0 library.
pub(super) enum Api {
    V2(Arc<Binding>),
    /// With where each value reference's value is (array elements have their own).
    V3(Arc<Binding3>, Arc<fmi3::Slots>),
}

/// One instantiated FMU.
pub struct Instance {
    label: Arc<str>,
    api: Api,
    component: Component,
    kind: Kind,
    /// The FMU may keep pointers to both until it is freed (FMI 2.0).
    _callbacks: Option<Box<CallbackFunctions>>,
    sink: Box<LogSink>,
    live: Arc<AtomicUsize>,
    time: f64,
    /// The stop time of `setup_experiment` (FMI 3.0 passes it on entering
    /// initialization).
    stop: Option<f64>,
    /// FMI 3.0, until initialization: the arrays written so far, element by element as
    /// text, since their values cannot be read back before then (`None` afterwards).
    staged: Option<HashMap<u32, Vec<Option<String>>>>,
}

// SAFETY: an FMU instance may be used from any thread as long as calls on it are not
// concurrent (FMI 2.0 section 2.1.4); `&mut self` on every call guarantees that.
unsafe impl Send for Instance {}

/// Rounds of `fmi2NewDiscreteStates` after which an event iteration counts as not
/// settling.
pub const MAX_EVENT_ITERATIONS: usize = 1000;

/// What an event iteration ([`Instance::update_discrete_states`]) reported.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventUpdate {
    /// The FMU asks to end the simulation.
    pub terminate: bool,
    /// The continuous states jumped: read them again.
    pub states_changed: bool,
    /// The state nominals changed: read them again.
    pub nominals_changed: bool,
    /// The next time event, if the FMU has one.
    pub next_event_time: Option<f64>,
}

impl Instance {
    /// Instantiates through an FMI 2.0 library.
    pub(super) fn new(
        label: Arc<str>,
        binding: Arc<Binding>,
        kind: Kind,
        name: &str,
        guid: &str,
        resources: &str,
        live: Arc<AtomicUsize>,
    ) -> Result<Self, FmuError> {
        let sink = Box::<LogSink>::default();
        let callbacks = Box::new(CallbackFunctions {
            logger: fmusyn_logger,
            allocate_memory: allocate,
            free_memory: free,
            step_finished: None,
            component_environment: &*sink as *const LogSink as *mut c_void,
        });
        let cstr = |s: &str| {
            CString::new(s).map_err(|_| FmuError::Variable {
                fmu: label.to_string(),
                reason: format!("{s:?} contains a NUL byte"),
            })
        };
        let (name_c, guid_c, res_c) = (cstr(name)?, cstr(guid)?, cstr(resources)?);
        super::foreign::install();
        let _call = super::foreign::Call::enter("fmi2Instantiate", &label);
        // SAFETY: all pointers are valid NUL-terminated strings or live boxes.
        let component = unsafe {
            (binding.common.instantiate)(
                name_c.as_ptr(),
                kind.fmi2_type(),
                guid_c.as_ptr(),
                res_c.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        drop(_call);
        if component.is_null() {
            return Err(FmuError::Null {
                fmu: label.to_string(),
                function: "fmi2Instantiate",
                log: sink.take(),
            });
        }
        live.fetch_add(1, Ordering::SeqCst);
        Ok(Instance {
            label,
            api: Api::V2(binding),
            component,
            kind,
            _callbacks: Some(callbacks),
            sink,
            live,
            time: 0.0,
            stop: None,
            staged: None,
        })
    }

    /// The FMI 2.0 functions; only called where [`Instance::is_fmi3`] is false.
    fn b2(&self) -> &Binding {
        match &self.api {
            Api::V2(b) => b,
            Api::V3(..) => unreachable!("an FMI 2.0 call on an FMI 3.0 instance"),
        }
    }

    /// Whether the FMU is an FMI 3.0 one.
    fn is_fmi3(&self) -> bool {
        matches!(self.api, Api::V3(..))
    }

    /// The FMU file name, for messages.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Prints the FMU's log lines to stderr as they arrive.
    pub fn echo_log(&self, on: bool) {
        self.sink.echo.store(on, Ordering::Relaxed);
    }

    /// Runs `f`, the foreign call `function`, marked as such for [`super::foreign`].
    #[inline]
    fn call<R>(&self, function: &'static str, f: impl FnOnce() -> R) -> R {
        let _call = super::foreign::Call::enter(function, &self.label);
        f()
    }

    /// Runs the foreign call `function` (marked as [`Instance::call`] does) and checks its
    /// status; `time` puts the current time into an error.
    fn invoke(
        &self,
        function: &'static str,
        time: bool,
        f: impl FnOnce() -> RawStatus,
    ) -> Result<Status, FmuError> {
        let raw = self.call(function, f);
        self.check(function, raw, time)
    }

    /// Turns a raw status into `Ok` (fmi2OK, fmi2Warning) or an error with the log.
    fn check(&self, function: &'static str, raw: RawStatus, time: bool) -> Result<Status, FmuError> {
        match Status::from_raw(raw) {
            s @ (Status::Ok | Status::Warning) => Ok(s),
            status => Err(FmuError::Call {
                fmu: self.label.to_string(),
                function,
                status,
                time: time.then_some(self.time),
                log: self.sink.take(),
            }),
        }
    }

    /// `fmi2SetDebugLogging` for all categories.
    pub fn set_debug_logging(&mut self, on: bool) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.set_debug_logging3(on);
        }
        // SAFETY: `component` is live; zero categories means all.
        self.invoke("fmi2SetDebugLogging", false, || unsafe {
            (self.b2().common.set_debug_logging)(self.component, on as i32, 0, std::ptr::null())
        })
        .map(drop)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmuError> {
        self.time = start;
        self.stop = stop;
        if self.is_fmi3() {
            return Ok(());
        }
        // SAFETY: `component` is live.
        self.invoke("fmi2SetupExperiment", false, || unsafe {
            (self.b2().common.setup_experiment)(
                self.component,
                0,
                0.0,
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        })
        .map(drop)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.enter_initialization_mode3();
        }
        // SAFETY: `component` is live.
        self.invoke("fmi2EnterInitializationMode", false, || unsafe {
            (self.b2().common.enter_initialization_mode)(self.component)
        })
        .map(drop)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.exit_initialization_mode3();
        }
        // SAFETY: `component` is live.
        self.invoke("fmi2ExitInitializationMode", false, || unsafe {
            (self.b2().common.exit_initialization_mode)(self.component)
        })
        .map(drop)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.terminate3();
        }
        // SAFETY: `component` is live.
        self.invoke("fmi2Terminate", true, || unsafe {
            (self.b2().common.terminate)(self.component)
        })
        .map(drop)
    }

    /// `fmi2Reset`: back to the instantiated state, for reuse without a new instance.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.reset3();
        }
        // SAFETY: `component` is live.
        let reset = self.invoke("fmi2Reset", false, || unsafe {
            (self.b2().common.reset)(self.component)
        });
        self.time = 0.0;
        reset.map(drop)
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_real3(vrs, values);
        }
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2GetReal", true, || unsafe {
            (self.b2().common.get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
        .map(drop)
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = (d unknowns / d knowns) dv_known`.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_directional_derivative3(unknowns, knowns, dv_known, dv_unknown);
        }
        assert_eq!(knowns.len(), dv_known.len());
        assert_eq!(unknowns.len(), dv_unknown.len());
        // SAFETY: each buffer has the length passed beside it.
        self.invoke("fmi2GetDirectionalDerivative", true, || unsafe {
            (self.b2().common.get_directional_derivative)(
                self.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        })
        .map(drop)
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.set_real3(vrs, values);
        }
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2SetReal", true, || unsafe {
            (self.b2().common.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
        .map(drop)
    }

    /// `fmi2SetInteger` (also for Enumerations); a value outside the 32-bit range of FMI
    /// 2.0 is an error.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.set_integer3(vrs, values);
        }
        assert_eq!(vrs.len(), values.len());
        let values = values
            .iter()
            .map(|&x| {
                i32::try_from(x).map_err(|_| FmuError::Variable {
                    fmu: self.label.to_string(),
                    reason: format!("{x} is outside the 32-bit range of an FMI 2.0 Integer"),
                })
            })
            .collect::<Result<Vec<i32>, _>>()?;
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2SetInteger", true, || unsafe {
            (self.b2().common.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
        .map(drop)
    }

    /// `fmi2GetInteger` (also for Enumerations).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_integer3(vrs, values);
        }
        assert_eq!(vrs.len(), values.len());
        let mut raw = vec![0; vrs.len()];
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2GetInteger", true, || unsafe {
            (self.b2().common.get_integer)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        })?;
        for (v, r) in values.iter_mut().zip(raw) {
            *v = i64::from(r);
        }
        Ok(())
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_boolean3(vrs, values);
        }
        assert_eq!(vrs.len(), values.len());
        let mut raw = vec![0; vrs.len()];
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2GetBoolean", true, || unsafe {
            (self.b2().common.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        })?;
        for (v, r) in values.iter_mut().zip(raw) {
            *v = r != 0;
        }
        Ok(())
    }

    /// `fmi2GetString`: the strings copied out (the FMU owns its buffers only until the
    /// next call). Text that is not UTF-8 is converted lossily.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
        if self.is_fmi3() {
            return self.get_string3(vrs);
        }
        let mut raw: Vec<*const std::ffi::c_char> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2GetString", true, || unsafe {
            (self.b2().common.get_string)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        })?;
        Ok(raw
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: the FMU returned a NUL-terminated string that lives until its
                    // next call; it is copied here.
                    unsafe { std::ffi::CStr::from_ptr(p) }
                        .to_string_lossy()
                        .into_owned()
                }
            })
            .collect())
    }

    /// `fmi2SetString`.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.set_string3(vrs, values);
        }
        assert_eq!(vrs.len(), values.len());
        let owned = values
            .iter()
            .map(|s| {
                CString::new(*s).map_err(|_| FmuError::Variable {
                    fmu: self.label.to_string(),
                    reason: format!("the string {s:?} contains a NUL byte"),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let ptrs: Vec<*const std::ffi::c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: both buffers have `vrs.len()` elements; the strings outlive the call.
        self.invoke("fmi2SetString", true, || unsafe {
            (self.b2().common.set_string)(self.component, vrs.as_ptr(), vrs.len(), ptrs.as_ptr())
        })
        .map(drop)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.set_boolean3(vrs, values);
        }
        let values: Vec<i32> = values.iter().map(|&b| b as i32).collect();
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2SetBoolean", true, || unsafe {
            (self.b2().common.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
        .map(drop)
    }

    fn cs(&self) -> &super::binding::CoSimulation {
        self.b2().cs.as_ref().expect("instance created for Co-Simulation")
    }

    fn me(&self) -> &super::binding::ModelExchange {
        self.b2()
            .me
            .as_ref()
            .expect("instance created for Model Exchange")
    }

    /// `fmi2DoStep` from the current time over `h` (Co-Simulation).
    pub fn do_step(&mut self, h: f64) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.do_step3(h);
        }
        debug_assert_eq!(self.kind, Kind::CoSimulation);
        // SAFETY: `component` is live.
        self.invoke("fmi2DoStep", true, || unsafe {
            (self.cs().do_step)(self.component, self.time, h, 1)
        })?;
        self.time += h;
        Ok(())
    }

    /// Sets the time to `t` before the next `do_step` (the master's grid, not a sum).
    pub fn set_communication_point(&mut self, t: f64) {
        self.time = t;
    }

    /// `fmi2EnterEventMode` (Model Exchange).
    pub fn enter_event_mode(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.enter_event_mode3();
        }
        // SAFETY: `component` is live.
        self.invoke("fmi2EnterEventMode", true, || unsafe {
            (self.me().enter_event_mode)(self.component)
        })
        .map(drop)
    }

    /// Runs `fmi2NewDiscreteStates` until no new iteration is needed (Model Exchange,
    /// in Event Mode) and sums up what the rounds reported.
    pub fn update_discrete_states(&mut self) -> Result<EventUpdate, FmuError> {
        if self.is_fmi3() {
            return self.update_discrete_states3();
        }
        let mut update = EventUpdate::default();
        for _ in 0..MAX_EVENT_ITERATIONS {
            let mut info = EventInfo::default();
            // SAFETY: `info` is a valid out-parameter.
            self.invoke("fmi2NewDiscreteStates", true, || unsafe {
                (self.me().new_discrete_states)(self.component, &mut info)
            })?;
            update.terminate |= info.terminate_simulation != 0;
            update.states_changed |= info.values_of_continuous_states_changed != 0;
            update.nominals_changed |= info.nominals_of_continuous_states_changed != 0;
            update.next_event_time = (info.next_event_time_defined != 0).then_some(info.next_event_time);
            if info.new_discrete_states_needed == 0 || update.terminate {
                return Ok(update);
            }
        }
        Err(FmuError::Variable {
            fmu: self.label.to_string(),
            reason: format!(
                "the event iteration at t = {} did not settle in {MAX_EVENT_ITERATIONS} rounds of fmi2NewDiscreteStates",
                self.time
            ),
        })
    }

    /// `fmi2SetTime` (Model Exchange).
    pub fn set_time(&mut self, t: f64) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.set_time3(t);
        }
        self.time = t;
        // SAFETY: `component` is live.
        self.invoke("fmi2SetTime", true, || unsafe {
            (self.me().set_time)(self.component, t)
        })
        .map(drop)
    }

    /// `fmi2GetEventIndicators` (Model Exchange).
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_event_indicators3(z);
        }
        // SAFETY: `z` has `z.len()` elements.
        self.invoke("fmi2GetEventIndicators", true, || unsafe {
            (self.me().get_event_indicators)(self.component, z.as_mut_ptr(), z.len())
        })
        .map(drop)
    }

    /// `fmi2GetNominalsOfContinuousStates` (Model Exchange).
    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_nominals3(nominals);
        }
        // SAFETY: `nominals` has `nominals.len()` elements.
        self.invoke("fmi2GetNominalsOfContinuousStates", true, || unsafe {
            (self.me().get_nominals_of_continuous_states)(
                self.component,
                nominals.as_mut_ptr(),
                nominals.len(),
            )
        })
        .map(drop)
    }

    /// `fmi2CompletedIntegratorStep` after an accepted step (Model Exchange): whether the
    /// FMU asks for Event Mode, and whether it asks to end the simulation.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), FmuError> {
        if self.is_fmi3() {
            return self.completed_integrator_step3();
        }
        let (mut enter_event_mode, mut terminate) = (0, 0);
        // SAFETY: both out-parameters are valid; no FMU state was set before the step.
        self.invoke("fmi2CompletedIntegratorStep", true, || unsafe {
            (self.me().completed_integrator_step)(self.component, 1, &mut enter_event_mode, &mut terminate)
        })?;
        Ok((enter_event_mode != 0, terminate != 0))
    }

    /// `fmi2EnterContinuousTimeMode` (Model Exchange).
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.enter_continuous_time_mode3();
        }
        // SAFETY: `component` is live.
        self.invoke("fmi2EnterContinuousTimeMode", true, || unsafe {
            (self.me().enter_continuous_time_mode)(self.component)
        })
        .map(drop)
    }

    /// `fmi2GetContinuousStates` (Model Exchange).
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_continuous_states3(x);
        }
        // SAFETY: `x` has `x.len()` elements.
        self.invoke("fmi2GetContinuousStates", true, || unsafe {
            (self.me().get_continuous_states)(self.component, x.as_mut_ptr(), x.len())
        })
        .map(drop)
    }

    /// `fmi2SetContinuousStates` (Model Exchange).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.set_continuous_states3(x);
        }
        // SAFETY: `x` has `x.len()` elements.
        self.invoke("fmi2SetContinuousStates", true, || unsafe {
            (self.me().set_continuous_states)(self.component, x.as_ptr(), x.len())
        })
        .map(drop)
    }

    /// `fmi2GetDerivatives` (Model Exchange).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), FmuError> {
        if self.is_fmi3() {
            return self.get_derivatives3(dx);
        }
        // SAFETY: `dx` has `dx.len()` elements.
        self.invoke("fmi2GetDerivatives", true, || unsafe {
            (self.me().get_derivatives)(self.component, dx.as_mut_ptr(), dx.len())
        })
        .map(drop)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `component` is live and freed exactly once, here.
        match &self.api {
            Api::V2(b) => self.call("fmi2FreeInstance", || unsafe {
                (b.common.free_instance)(self.component)
            }),
            Api::V3(b, _) => self.call("fmi3FreeInstance", || unsafe {
                (b.common.free_instance)(self.component)
            }),
        }
        self.live.fetch_sub(1, Ordering::SeqCst);
    }
}
