//! A safe, `Send` FMU instance: every call checks its status and turns a failure into an
//! [`FmuError`] that carries the FMU's log.

use super::binding::{Binding, CallbackFunctions, Component, EventInfo, Kind, RawStatus};
use super::error::{FmuError, Status};
use super::log::{LogSink, fmusyn_logger};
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

/// One instantiated FMU.
pub struct Instance {
    label: Arc<str>,
    binding: Arc<Binding>,
    component: Component,
    kind: Kind,
    /// The FMU may keep pointers to both until it is freed.
    _callbacks: Box<CallbackFunctions>,
    sink: Box<LogSink>,
    live: Arc<AtomicUsize>,
    time: f64,
}

// SAFETY: an FMU instance may be used from any thread as long as calls on it are not
// concurrent (FMI 2.0 section 2.1.4); `&mut self` on every call guarantees that.
unsafe impl Send for Instance {}

impl Instance {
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
            binding,
            component,
            kind,
            _callbacks: callbacks,
            sink,
            live,
            time: 0.0,
        })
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
        // SAFETY: `component` is live; zero categories means all.
        self.invoke("fmi2SetDebugLogging", false, || unsafe {
            (self.binding.common.set_debug_logging)(self.component, on as i32, 0, std::ptr::null())
        })
        .map(drop)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmuError> {
        self.time = start;
        // SAFETY: `component` is live.
        self.invoke("fmi2SetupExperiment", false, || unsafe {
            (self.binding.common.setup_experiment)(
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
        // SAFETY: `component` is live.
        self.invoke("fmi2EnterInitializationMode", false, || unsafe {
            (self.binding.common.enter_initialization_mode)(self.component)
        })
        .map(drop)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: `component` is live.
        self.invoke("fmi2ExitInitializationMode", false, || unsafe {
            (self.binding.common.exit_initialization_mode)(self.component)
        })
        .map(drop)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        // SAFETY: `component` is live.
        self.invoke("fmi2Terminate", true, || unsafe {
            (self.binding.common.terminate)(self.component)
        })
        .map(drop)
    }

    /// `fmi2Reset`: back to the instantiated state, for reuse without a new instance.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        // SAFETY: `component` is live.
        let reset = self.invoke("fmi2Reset", false, || unsafe {
            (self.binding.common.reset)(self.component)
        });
        self.time = 0.0;
        reset.map(drop)
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2GetReal", true, || unsafe {
            (self.binding.common.get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
        .map(drop)
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2SetReal", true, || unsafe {
            (self.binding.common.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
        .map(drop)
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2SetInteger", true, || unsafe {
            (self.binding.common.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
        .map(drop)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        let values: Vec<i32> = values.iter().map(|&b| b as i32).collect();
        // SAFETY: both buffers have `vrs.len()` elements.
        self.invoke("fmi2SetBoolean", true, || unsafe {
            (self.binding.common.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
        .map(drop)
    }

    fn cs(&self) -> &super::binding::CoSimulation {
        self.binding
            .cs
            .as_ref()
            .expect("instance created for Co-Simulation")
    }

    fn me(&self) -> &super::binding::ModelExchange {
        self.binding
            .me
            .as_ref()
            .expect("instance created for Model Exchange")
    }

    /// `fmi2DoStep` from the current time over `h` (Co-Simulation).
    pub fn do_step(&mut self, h: f64) -> Result<(), FmuError> {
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
        // SAFETY: `component` is live.
        self.invoke("fmi2EnterEventMode", true, || unsafe {
            (self.me().enter_event_mode)(self.component)
        })
        .map(drop)
    }

    /// Runs `fmi2NewDiscreteStates` until no new iteration is needed (Model Exchange).
    pub fn settle_discrete_states(&mut self) -> Result<(), FmuError> {
        for _ in 0..1000 {
            let mut info = EventInfo::default();
            // SAFETY: `info` is a valid out-parameter.
            self.invoke("fmi2NewDiscreteStates", true, || unsafe {
                (self.me().new_discrete_states)(self.component, &mut info)
            })?;
            if info.new_discrete_states_needed == 0 {
                return Ok(());
            }
        }
        Err(FmuError::Variable {
            fmu: self.label.to_string(),
            reason: "event iteration did not converge in 1000 rounds".into(),
        })
    }

    /// `fmi2EnterContinuousTimeMode` (Model Exchange).
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: `component` is live.
        self.invoke("fmi2EnterContinuousTimeMode", true, || unsafe {
            (self.me().enter_continuous_time_mode)(self.component)
        })
        .map(drop)
    }

    /// `fmi2GetContinuousStates` (Model Exchange).
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), FmuError> {
        // SAFETY: `x` has `x.len()` elements.
        self.invoke("fmi2GetContinuousStates", true, || unsafe {
            (self.me().get_continuous_states)(self.component, x.as_mut_ptr(), x.len())
        })
        .map(drop)
    }

    /// `fmi2SetContinuousStates` (Model Exchange).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), FmuError> {
        // SAFETY: `x` has `x.len()` elements.
        self.invoke("fmi2SetContinuousStates", true, || unsafe {
            (self.me().set_continuous_states)(self.component, x.as_ptr(), x.len())
        })
        .map(drop)
    }

    /// `fmi2GetDerivatives` (Model Exchange).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), FmuError> {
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
        self.call("fmi2FreeInstance", || unsafe {
            (self.binding.common.free_instance)(self.component)
        });
        self.live.fetch_sub(1, Ordering::SeqCst);
    }
}
