//! The export layer seen through its C API, on a toy model: state machine, range checks,
//! logging, FMU states, Model Exchange, and panics that must not cross the boundary.

use fmusyn_export::ffi::*;
use fmusyn_export::{Model, ModelInfo, ModelTable, TableBuilder, Variable, export_fmu, guid};
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

/// x' = -a x + gain u, y = x, with `gain` an Integer parameter; panics in `derivatives`
/// when a = 13 (to test panic capture).
#[derive(Clone)]
struct Decay {
    a: f64,
    x0: f64,
    gain: f64,
}

impl Model for Decay {
    fn table() -> &'static ModelTable {
        static T: OnceLock<ModelTable> = OnceLock::new();
        T.get_or_init(|| {
            let mut t = TableBuilder::new(ModelInfo {
                name: "Decay",
                description: "toy",
                author: "",
                version: "1",
                default_stop_time: 1.0,
                default_step: 0.1,
                internal_step: 0.01,
            });
            t.add(Variable::parameter("a", 1.0).min(0.0).max(100.0));
            t.add(Variable::parameter("x0", 1.0));
            t.add(Variable::input("u", 0.0));
            t.state(Variable::output("x"));
            t.add(Variable::parameter("gain", 1.0).integer().min(1.0).max(3.0));
            t.build()
        })
    }
    fn new(values: &[f64]) -> Result<Self, String> {
        Ok(Decay {
            a: values[0],
            x0: values[1],
            gain: values[4],
        })
    }
    fn initial_state(&self, x: &mut [f64]) {
        x[0] = self.x0;
    }
    fn derivatives(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        assert!(self.a != 13.0, "unlucky parameter");
        dx[0] = -self.a * x[0] + self.gain * u[0];
    }
}

export_fmu!(Decay);
use fmi2_exports::*;

const A: u32 = 0;
const X0: u32 = 1;
const U: u32 = 2;
const X: u32 = 3;
const GAIN: u32 = 4;
const DER_X: u32 = 6;

thread_local! {
    /// The logger runs on the calling thread, so each test sees only its own messages.
    static LOG: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

/// Non-variadic receiver: the layer passes no varargs, so this is ABI-compatible.
unsafe extern "C" fn logger(
    _env: *mut c_void,
    _name: FmiString,
    _status: Status,
    _cat: FmiString,
    msg: FmiString,
) {
    let text = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    LOG.with(|l| l.borrow_mut().push(text));
}

fn callbacks() -> CallbackFunctions {
    type Variadic = unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...);
    type Fixed = unsafe extern "C" fn(*mut c_void, FmiString, Status, FmiString, FmiString);
    CallbackFunctions {
        // SAFETY: see `logger`.
        logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(logger as Fixed) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    }
}

fn last_log() -> String {
    LOG.with(|l| l.borrow().last().cloned().unwrap_or_default())
}

fn instantiate(kind: i32) -> Component {
    let cb = callbacks();
    let name = CString::new("test").unwrap();
    let g = CString::new(guid(Decay::table())).unwrap();
    let c = unsafe { fmi2Instantiate(name.as_ptr(), kind, g.as_ptr(), null(), &cb, 0, 0) };
    assert!(!c.is_null());
    c
}

fn init(c: Component) {
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
    }
}

fn get(c: Component, vr: u32) -> f64 {
    let mut v = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut v) }, Status::Ok);
    v
}

#[test]
fn wrong_guid_and_kind_refuse_to_instantiate() {
    let cb = callbacks();
    let name = CString::new("x").unwrap();
    let bad = CString::new("{nope}").unwrap();
    assert!(unsafe { fmi2Instantiate(name.as_ptr(), 1, bad.as_ptr(), null(), &cb, 0, 0) }.is_null());
    assert!(last_log().contains("GUID"));
    let g = CString::new(guid(Decay::table())).unwrap();
    assert!(unsafe { fmi2Instantiate(name.as_ptr(), 7, g.as_ptr(), null(), &cb, 0, 0) }.is_null());
    assert!(last_log().contains("fmuType 7"));
}

#[test]
fn co_simulation_steps_match_the_exact_solution() {
    let c = instantiate(1);
    let two = 2.0;
    assert_eq!(unsafe { fmi2SetReal(c, &X0, 1, &two) }, Status::Ok);
    init(c);
    assert_eq!(get(c, X), 2.0);
    unsafe {
        for k in 0..10 {
            assert_eq!(fmi2DoStep(c, k as f64 * 0.1, 0.1, 1), Status::Ok);
        }
    }
    let x = get(c, X);
    assert!((x - 2.0 * (-1.0f64).exp()).abs() < 1e-9, "x(1) = {x}");
    assert!((get(c, DER_X) + x).abs() < 1e-15);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn an_integer_parameter_is_set_and_read_as_an_integer_only() {
    let c = instantiate(1);
    unsafe {
        let (three, one) = (3, 1.0);
        assert_eq!(fmi2SetReal(c, &GAIN, 1, &one), Status::Error);
        assert!(
            last_log().contains("'gain' (vr 4) is an Integer; use fmi2GetInteger/fmi2SetInteger"),
            "{}",
            last_log()
        );
        fmi2Reset(c);
        assert_eq!(fmi2SetInteger(c, &GAIN, 1, &4), Status::Error);
        assert!(last_log().contains("'gain' is above its max 3"), "{}", last_log());
        fmi2Reset(c);
        assert_eq!(fmi2SetInteger(c, &A, 1, &three), Status::Error);
        assert!(last_log().contains("'a' (vr 0) is a Real"), "{}", last_log());
        fmi2Reset(c);
        assert_eq!(fmi2SetInteger(c, &GAIN, 1, &three), Status::Ok);
        assert_eq!(fmi2SetReal(c, &U, 1, &one), Status::Ok);
        init(c);
        let mut gain = 0;
        assert_eq!(fmi2GetInteger(c, &GAIN, 1, &mut gain), Status::Ok);
        assert_eq!(gain, 3);
        let mut out = 0.0;
        assert_eq!(fmi2GetReal(c, &GAIN, 1, &mut out), Status::Error);
        fmi2Reset(c);
        assert_eq!(fmi2SetInteger(c, &GAIN, 1, &three), Status::Ok);
        assert_eq!(fmi2SetReal(c, &U, 1, &one), Status::Ok);
        init(c);
        // x' = -x + 3 from x(0) = 1: the model sees the Integer as its value.
        for k in 0..10 {
            assert_eq!(fmi2DoStep(c, k as f64 * 0.1, 0.1, 1), Status::Ok);
        }
        let x = get(c, X);
        assert!((x - (3.0 - 2.0 * (-1.0f64).exp())).abs() < 1e-9, "x(1) = {x}");
        fmi2FreeInstance(c);
    }
}

#[test]
fn errors_name_the_variable_and_move_to_the_error_state() {
    let c = instantiate(1);
    unsafe {
        let v = 200.0;
        assert_eq!(fmi2SetReal(c, &A, 1, &v), Status::Error);
        assert!(last_log().contains("'a' is above its max 100"), "{}", last_log());
        assert_eq!(
            fmi2DoStep(c, 0.0, 0.1, 1),
            Status::Error,
            "error state allows no step"
        );
        assert!(last_log().contains("not allowed in state Error"));
        assert_eq!(fmi2Reset(c), Status::Ok);
        init(c);
        let one = 1.0;
        assert_eq!(fmi2SetReal(c, &A, 1, &one), Status::Error);
        assert!(last_log().contains("fixed parameter"), "{}", last_log());
        fmi2Reset(c);
        init(c);
        assert_eq!(fmi2SetReal(c, &X, 1, &one), Status::Error);
        assert!(last_log().contains("'x' (vr 3) is a calculated output"));
        fmi2Reset(c);
        init(c);
        let vr = 99;
        let mut out = 0.0;
        assert_eq!(fmi2GetReal(c, &vr, 1, &mut out), Status::Error);
        assert!(last_log().contains("unknown value reference 99"));
        fmi2Reset(c);
        init(c);
        assert_eq!(fmi2GetReal(c, null(), 1, &mut out), Status::Error);
        assert!(last_log().contains("null pointer"));
        fmi2Reset(c);
        init(c);
        let nan = f64::NAN;
        assert_eq!(fmi2SetReal(c, &U, 1, &nan), Status::Error);
        assert!(last_log().contains("NaN"));
        fmi2Reset(c);
        init(c);
        assert_eq!(fmi2DoStep(c, 0.0, -0.1, 1), Status::Error);
        assert_eq!(fmi2Reset(c), Status::Ok);
        init(c);
        assert_eq!(
            fmi2DoStep(c, 5.0, 0.1, 1),
            Status::Error,
            "communication point must match"
        );
        assert_eq!(fmi2EnterEventMode(c), Status::Error, "ME call on a CS instance");
        fmi2FreeInstance(c);
        // Null components are rejected without a crash.
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 1), Status::Error);
        fmi2FreeInstance(null_mut());
    }
}

#[test]
fn a_panic_becomes_fatal_and_is_logged() {
    let c = instantiate(1);
    unsafe {
        let thirteen = 13.0;
        assert_eq!(fmi2SetReal(c, &A, 1, &thirteen), Status::Ok);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Fatal);
        assert!(
            last_log().contains("panic") && last_log().contains("unlucky parameter"),
            "{}",
            last_log()
        );
        assert_eq!(fmi2Reset(c), Status::Error, "nothing but free after fatal");
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmu_state_get_set_and_serialize_restore_the_trajectory() {
    let c = instantiate(1);
    init(c);
    unsafe {
        fmi2DoStep(c, 0.0, 0.3, 1);
        let mut s: FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Status::Ok);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), Status::Ok);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size), Status::Ok);
        fmi2DoStep(c, 0.3, 0.2, 1);
        let after = get(c, X);
        assert_eq!(fmi2SetFMUstate(c, s), Status::Ok);
        fmi2DoStep(c, 0.3, 0.2, 1);
        assert_eq!(get(c, X).to_bits(), after.to_bits());
        // A fresh instance restored from the bytes continues identically.
        let d = instantiate(1);
        let mut s2: FmuState = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, bytes.as_ptr(), size, &mut s2),
            Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(d, s2), Status::Ok);
        assert_eq!(fmi2DoStep(d, 0.3, 0.2, 1), Status::Ok);
        assert_eq!(get(d, X).to_bits(), after.to_bits());
        assert_eq!(
            fmi2DeSerializeFMUstate(d, bytes.as_ptr(), size - 1, &mut s2),
            Status::Error
        );
        assert!(last_log().contains("truncated"));
        assert_eq!(fmi2FreeFMUstate(c, &mut s), Status::Ok);
        assert!(s.is_null());
        fmi2FreeInstance(c);
        fmi2FreeInstance(d);
    }
}

#[test]
fn model_exchange_gives_derivatives_of_set_states() {
    let c = instantiate(0);
    init(c);
    unsafe {
        let mut x = [0.0];
        assert_eq!(fmi2GetContinuousStates(c, x.as_mut_ptr(), 1), Status::Ok);
        assert_eq!(x[0], 1.0, "the initial state, not its derivative");
        assert_eq!(fmi2EnterContinuousTimeMode(c), Status::Ok);
        let x = [2.0];
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 1), Status::Ok);
        let u = 0.5;
        assert_eq!(fmi2SetReal(c, &U, 1, &u), Status::Ok);
        let mut dx = [0.0];
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 1), Status::Ok);
        assert_eq!(dx[0], -2.0 + 0.5);
        assert_eq!(get(c, X), 2.0, "the output follows the state that was set");
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 2), Status::Error);
        assert!(last_log().contains("1 continuous states, not 2"));
        fmi2Reset(c);
        init(c);
        assert_eq!(
            fmi2DoStep(c, 0.0, 0.1, 1),
            Status::Error,
            "CS call on an ME instance"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn debug_logging_filters_by_category() {
    let c = instantiate(1);
    unsafe {
        let cat = CString::new("logEvents").unwrap();
        let cats = [cat.as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()), Status::Ok);
        init(c);
        assert!(last_log().contains("initialization done"));
        let bad = CString::new("noSuchCategory").unwrap();
        let cats = [bad.as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()), Status::Error);
        assert!(last_log().contains("unknown log category 'noSuchCategory'"));
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_step_too_long_for_the_integrator_is_refused_at_once() {
    for h in [1e300, f64::MAX, 1e5 + 0.5] {
        let c = instantiate(1);
        init(c);
        let t0 = std::time::Instant::now();
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, h, 1) }, Status::Error, "h = {h}");
        assert!(t0.elapsed().as_secs() < 5, "h = {h} took {:?}", t0.elapsed());
        assert!(
            last_log().contains("needs more than 1e6 substeps"),
            "{}",
            last_log()
        );
        unsafe { fmi2FreeInstance(c) };
    }
    // The longest accepted step: 1e6 substeps of 0.01 s.
    let c = instantiate(1);
    init(c);
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e4, 1) }, Status::Ok);
    unsafe { fmi2FreeInstance(c) };
}
