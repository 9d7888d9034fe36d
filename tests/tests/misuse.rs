//! Our plant FMUs under misuse: random call sequences through the raw FMI 2.0 and FMI 3.0
//! C APIs, the way a careless or hostile importer makes them, each checked against an
//! oracle of the standard's state machine (FMI 2.0, sections 3.2.3 and 4.2.4; FMI 3.0,
//! sections 3.2 and 4.2, the same for these calls): calls in the wrong
//! state, unknown value references, values of either type through either type's getter
//! and setter, NaN and out-of-range values, zero, negative, NaN and huge communication
//! steps, wrong communication points, FMU states set, serialized, corrupted and freed,
//! several instances of both kinds at once, instances freed while others run, on every
//! thread of the pool. Every call must return what the oracle says,
//! every failure must be logged, and nothing may crash.
//!
//! `FMUSYN_MISUSE_SEQUENCES` sets the sequences per FMU (default 300); the same harness
//! runs under valgrind with `scripts/misuse-valgrind.sh`.

use fmusyn_export::ffi::{Boolean, CallbackFunctions, Component, FmiString, FmuState, LogMessage3, Status};
use orchestrator::fmu::{Fmu, ScalarVariable, VarType};
use rayon::prelude::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};

type Log = Mutex<Vec<(Status, String)>>;

/// The FMI version a plant library is driven through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Version {
    Fmi2,
    Fmi3,
}

/// The fmi2 functions the harness calls.
struct Api2 {
    instantiate: unsafe extern "C" fn(
        FmiString,
        c_int,
        FmiString,
        FmiString,
        *const CallbackFunctions,
        Boolean,
        Boolean,
    ) -> Component,
    setup_experiment: unsafe extern "C" fn(Component, Boolean, f64, f64, Boolean, f64) -> Status,
    enter_init: unsafe extern "C" fn(Component) -> Status,
    get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status,
    set_real: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status,
    get_integer: unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status,
    set_integer: unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status,
    do_step: unsafe extern "C" fn(Component, f64, f64, Boolean) -> Status,
    cancel_step: unsafe extern "C" fn(Component) -> Status,
    get_status: unsafe extern "C" fn(Component, c_int, *mut Status) -> Status,
    debug_logging: unsafe extern "C" fn(Component, Boolean, usize, *const FmiString) -> Status,
}

/// The fmi3 functions the harness calls where they differ from fmi2.
struct Api3 {
    instantiate_cs: unsafe extern "C" fn(
        FmiString,
        FmiString,
        FmiString,
        bool,
        bool,
        bool,
        bool,
        *const u32,
        usize,
        *mut c_void,
        LogMessage3,
        *const c_void,
    ) -> Component,
    instantiate_me: unsafe extern "C" fn(
        FmiString,
        FmiString,
        FmiString,
        bool,
        bool,
        *mut c_void,
        LogMessage3,
    ) -> Component,
    enter_init: unsafe extern "C" fn(Component, bool, f64, f64, bool, f64) -> Status,
    get_float64: unsafe extern "C" fn(Component, *const u32, usize, *mut f64, usize) -> Status,
    set_float64: unsafe extern "C" fn(Component, *const u32, usize, *const f64, usize) -> Status,
    get_int32: unsafe extern "C" fn(Component, *const u32, usize, *mut i32, usize) -> Status,
    set_int32: unsafe extern "C" fn(Component, *const u32, usize, *const i32, usize) -> Status,
    do_step:
        unsafe extern "C" fn(Component, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> Status,
    enter_step_mode: unsafe extern "C" fn(Component) -> Status,
    enter_configuration_mode: unsafe extern "C" fn(Component) -> Status,
    debug_logging: unsafe extern "C" fn(Component, bool, usize, *const FmiString) -> Status,
}

/// A plant library's functions, called the same way whichever version they are: the
/// calls FMI 2.0 and FMI 3.0 share have one signature in both (`fmi3FreeInstance` is
/// `fmi2FreeInstance`'s, and so on), the others are wrapped.
struct Api {
    _lib: libloading::Library,
    v2: Option<Api2>,
    v3: Option<Api3>,
    free_instance: unsafe extern "C" fn(Component),
    exit_init: unsafe extern "C" fn(Component) -> Status,
    terminate: unsafe extern "C" fn(Component) -> Status,
    reset: unsafe extern "C" fn(Component) -> Status,
    get_state: unsafe extern "C" fn(Component, *mut FmuState) -> Status,
    set_state: unsafe extern "C" fn(Component, FmuState) -> Status,
    free_state: unsafe extern "C" fn(Component, *mut FmuState) -> Status,
    state_size: unsafe extern "C" fn(Component, FmuState, *mut usize) -> Status,
    serialize: unsafe extern "C" fn(Component, FmuState, *mut c_char, usize) -> Status,
    deserialize: unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuState) -> Status,
}

impl Api {
    fn load(path: &std::path::Path, version: Version) -> Api {
        // SAFETY: our own plant library; its initializers have no preconditions.
        let lib = unsafe { libloading::Library::new(path) }.expect("the plant library loads");
        macro_rules! sym {
            ($name:expr) => {{
                let name: String = $name;
                // SAFETY: the symbol has the signature of the field it fills.
                *unsafe { lib.get(format!("{name}\0").as_bytes()) }.expect(&name)
            }};
        }
        let v = |name: &str| match version {
            Version::Fmi2 => format!("fmi2{name}"),
            Version::Fmi3 => format!("fmi3{name}"),
        };
        // FMI 3.0 writes "FMUState" and "Deserialize" where FMI 2.0 has "FMUstate", "DeSerialize".
        let state = |name: &str| match version {
            Version::Fmi2 => format!("fmi2{name}"),
            Version::Fmi3 => format!(
                "fmi3{}",
                name.replace("FMUstate", "FMUState")
                    .replace("DeSerialize", "Deserialize")
            ),
        };
        let (v2, v3) = match version {
            Version::Fmi2 => (
                Some(Api2 {
                    instantiate: sym!(v("Instantiate")),
                    setup_experiment: sym!(v("SetupExperiment")),
                    enter_init: sym!(v("EnterInitializationMode")),
                    get_real: sym!(v("GetReal")),
                    set_real: sym!(v("SetReal")),
                    get_integer: sym!(v("GetInteger")),
                    set_integer: sym!(v("SetInteger")),
                    do_step: sym!(v("DoStep")),
                    cancel_step: sym!(v("CancelStep")),
                    get_status: sym!(v("GetStatus")),
                    debug_logging: sym!(v("SetDebugLogging")),
                }),
                None,
            ),
            Version::Fmi3 => (
                None,
                Some(Api3 {
                    instantiate_cs: sym!(v("InstantiateCoSimulation")),
                    instantiate_me: sym!(v("InstantiateModelExchange")),
                    enter_init: sym!(v("EnterInitializationMode")),
                    get_float64: sym!(v("GetFloat64")),
                    set_float64: sym!(v("SetFloat64")),
                    get_int32: sym!(v("GetInt32")),
                    set_int32: sym!(v("SetInt32")),
                    do_step: sym!(v("DoStep")),
                    enter_step_mode: sym!(v("EnterStepMode")),
                    enter_configuration_mode: sym!(v("EnterConfigurationMode")),
                    debug_logging: sym!(v("SetDebugLogging")),
                }),
            ),
        };
        Api {
            v2,
            v3,
            free_instance: sym!(v("FreeInstance")),
            exit_init: sym!(v("ExitInitializationMode")),
            terminate: sym!(v("Terminate")),
            reset: sym!(v("Reset")),
            get_state: sym!(state("GetFMUstate")),
            set_state: sym!(state("SetFMUstate")),
            free_state: sym!(state("FreeFMUstate")),
            state_size: sym!(state("SerializedFMUstateSize")),
            serialize: sym!(state("SerializeFMUstate")),
            deserialize: sym!(state("DeSerializeFMUstate")),
            _lib: lib,
        }
    }

    /// An instance (`cs`: Co-Simulation) logging into `log`, or null. FMI 2.0 gets
    /// `callbacks` (none when null), FMI 3.0 the plain-text logger.
    unsafe fn instantiate(
        &self,
        name: FmiString,
        cs: bool,
        token: FmiString,
        log: Option<&Log>,
    ) -> Component {
        let env = log.map_or(null_mut(), |l| l as *const Log as *mut c_void);
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => {
                    let cb = log.map(callbacks);
                    let cb = cb.as_ref().map_or(null(), |c| c as *const CallbackFunctions);
                    (a.instantiate)(name, i32::from(cs), token, null(), cb, 0, 1)
                }
                (None, Some(a)) if cs => (a.instantiate_cs)(
                    name,
                    token,
                    null(),
                    false,
                    true,
                    false,
                    false,
                    null(),
                    0,
                    env,
                    Some(logger3),
                    null(),
                ),
                (None, Some(a)) => (a.instantiate_me)(name, token, null(), false, true, env, Some(logger3)),
                (None, None) => unreachable!("a version is loaded"),
            }
        }
    }

    /// Whether this is the FMI 3.0 interface.
    fn fmi3(&self) -> bool {
        self.v3.is_some()
    }

    unsafe fn enter_init(&self, c: Component) -> Status {
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => (a.enter_init)(c),
                (_, Some(a)) => (a.enter_init)(c, false, 0.0, 0.0, false, 0.0),
                _ => unreachable!(),
            }
        }
    }

    unsafe fn get_real(&self, c: Component, vr: &u32, out: &mut f64) -> Status {
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => (a.get_real)(c, vr, 1, out),
                (_, Some(a)) => (a.get_float64)(c, vr, 1, out, 1),
                _ => unreachable!(),
            }
        }
    }

    unsafe fn set_real(&self, c: Component, vr: &u32, value: &f64) -> Status {
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => (a.set_real)(c, vr, 1, value),
                (_, Some(a)) => (a.set_float64)(c, vr, 1, value, 1),
                _ => unreachable!(),
            }
        }
    }

    unsafe fn get_integer(&self, c: Component, vr: &u32, out: &mut i32) -> Status {
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => (a.get_integer)(c, vr, 1, out),
                (_, Some(a)) => (a.get_int32)(c, vr, 1, out, 1),
                _ => unreachable!(),
            }
        }
    }

    unsafe fn set_integer(&self, c: Component, vr: &u32, value: &i32) -> Status {
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => (a.set_integer)(c, vr, 1, value),
                (_, Some(a)) => (a.set_int32)(c, vr, 1, value, 1),
                _ => unreachable!(),
            }
        }
    }

    unsafe fn do_step(&self, c: Component, t: f64, h: f64) -> Status {
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => (a.do_step)(c, t, h, 1),
                (_, Some(a)) => {
                    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
                    let s = (a.do_step)(c, t, h, true, &mut event, &mut terminate, &mut early, &mut last);
                    if s == Status::Ok {
                        assert!(
                            !event && !terminate && !early && last == t + h,
                            "fmi3DoStep's out-parameters"
                        );
                    }
                    s
                }
                _ => unreachable!(),
            }
        }
    }

    unsafe fn debug_logging(&self, c: Component, n: usize, cats: *const FmiString) -> Status {
        unsafe {
            match (&self.v2, &self.v3) {
                (Some(a), _) => (a.debug_logging)(c, 1, n, cats),
                (_, Some(a)) => (a.debug_logging)(c, true, n, cats),
                _ => unreachable!(),
            }
        }
    }
}

/// Non-variadic receiver: our FMUs pass the message with no varargs (a '%' is escaped),
/// so this is ABI-compatible with the variadic `fmi2CallbackLogger`.
unsafe extern "C" fn logger(
    env: *mut c_void,
    _name: FmiString,
    status: Status,
    _cat: FmiString,
    msg: FmiString,
) {
    // SAFETY: `env` is the instance's `Log`, alive until after fmi2FreeInstance.
    let log = unsafe { &*(env as *const Log) };
    let text = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, text));
}

fn callbacks(log: &Log) -> CallbackFunctions {
    type Variadic = unsafe extern "C" fn(*mut c_void, FmiString, Status, FmiString, FmiString, ...);
    type Fixed = unsafe extern "C" fn(*mut c_void, FmiString, Status, FmiString, FmiString);
    CallbackFunctions {
        // SAFETY: see `logger`.
        logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(logger as Fixed) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log as *const Log as *mut c_void,
    }
}

/// FMI 3.0's logger: plain text, no instance name.
unsafe extern "C" fn logger3(env: *mut c_void, status: Status, _cat: FmiString, msg: FmiString) {
    // SAFETY: `env` is the instance's `Log`, alive until after fmi3FreeInstance.
    let log = unsafe { &*(env as *const Log) };
    let text = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, text));
}

/// The oracle's state of an instance: Co-Simulation uses `StepComplete`, Model Exchange
/// `EventMode` after initialization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Instantiated,
    Initialization,
    StepComplete,
    EventMode,
    Terminated,
    Error,
}

/// What a plant offers the harness.
struct Plant {
    name: &'static str,
    version: Version,
    api: Api,
    guid: CString,
    variables: Vec<ScalarVariable>,
    internal_step: f64,
    _dir: tempfile::TempDir,
}

/// A plant's library, loaded from its FMU once per process. It stays loaded until the
/// process ends: unloading it would orphan the library's static tables, which a leak
/// checker then reports.
fn plant(name: &'static str, version: Version) -> &'static Plant {
    const PLANTS: [&str; 4] = ["Launcher", "Truss", "F16", "Spacecraft"];
    static CELLS: [OnceLock<Plant>; 8] = [const { OnceLock::new() }; 8];
    let k = PLANTS.iter().position(|p| *p == name).expect("a plant");
    let cell = &CELLS[2 * k + usize::from(version == Version::Fmi3)];
    cell.get_or_init(|| load_plant(name, version))
}

fn load_plant(name: &'static str, version: Version) -> Plant {
    let (path, platform) = match version {
        Version::Fmi2 => (fmusyn_tests::fmu(name), "linux64"),
        Version::Fmi3 => (fmusyn_tests::fmu3(name), "x86_64-linux"),
    };
    let fmu = Fmu::open(&path).unwrap();
    let md = fmu.description();
    let dir = tempfile::tempdir().unwrap();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let mut so = zip.by_name(&format!("binaries/{platform}/{name}.so")).unwrap();
    let lib = dir.path().join(format!("{name}.so"));
    std::io::copy(&mut so, &mut std::fs::File::create(&lib).unwrap()).unwrap();
    let internal_step = md.variable("internal_step").and_then(|v| v.start_real()).unwrap();
    Plant {
        name,
        version,
        api: Api::load(&lib, version),
        guid: CString::new(md.guid.clone()).unwrap(),
        variables: md.variables.clone(),
        internal_step,
        _dir: dir,
    }
}

/// One live instance and the oracle's view of it.
struct Inst {
    c: Component,
    co_simulation: bool,
    state: State,
    time: f64,
    log: Box<Log>,
    /// FMU states with the oracle state and time they captured.
    saved: Vec<(FmuState, State, f64)>,
}

/// What the oracle expects of a call.
#[derive(Debug, PartialEq)]
enum Expect {
    Ok,
    Error,
    /// Ok, or Error with a log message containing this text (e.g. dynamics that blow up).
    OkOr(&'static str),
}

struct Sequence<'p> {
    p: &'p Plant,
    rng: fastrand::Rng,
    live: Vec<Inst>,
    calls: usize,
}

impl<'p> Sequence<'p> {
    fn instantiate(&mut self) {
        let log = Box::new(Log::default());
        let co_simulation = self.rng.u8(0..4) != 0;
        let name = CString::new(format!("misuse-{}", self.calls)).unwrap();
        // SAFETY: valid strings and a log that outlives the instance.
        let c = unsafe {
            self.p
                .api
                .instantiate(name.as_ptr(), co_simulation, self.p.guid.as_ptr(), Some(&log))
        };
        self.calls += 1;
        assert!(
            !c.is_null(),
            "{} ({:?}): instantiation failed",
            self.p.name,
            self.p.version
        );
        self.live.push(Inst {
            c,
            co_simulation,
            state: State::Instantiated,
            time: 0.0,
            log,
            saved: vec![],
        });
    }

    fn free(&mut self, k: usize) {
        let mut inst = self.live.swap_remove(k);
        self.calls += 1 + inst.saved.len();
        for (mut s, _, _) in std::mem::take(&mut inst.saved) {
            // SAFETY: a state of this instance, freed once.
            let status = unsafe { (self.p.api.free_state)(inst.c, &mut s) };
            assert_eq!(status, Status::Ok, "{}: fmi2FreeFMUstate", self.p.name);
        }
        // SAFETY: a live instance, freed once; its log outlives the call.
        unsafe { (self.p.api.free_instance)(inst.c) };
    }

    /// A value reference of `causality` (or an unknown one for `None`).
    fn variable(&mut self, causality: Option<&str>) -> Option<&'p ScalarVariable> {
        let vars: Vec<&ScalarVariable> = self
            .p
            .variables
            .iter()
            .filter(|v| Some(v.causality.as_str()) == causality && v.name != "internal_step")
            .collect();
        if vars.is_empty() {
            None
        } else {
            Some(vars[self.rng.usize(0..vars.len())])
        }
    }

    /// One random call on instance `k`: what was called, what the oracle expects, the
    /// status and the oracle state on success.
    fn call(&mut self, k: usize) -> (String, Expect, Status, State) {
        let api = &self.p.api;
        let (state, time, cs, c) = {
            let i = &self.live[k];
            (i.state, i.time, i.co_simulation, i.c)
        };
        let init_states = matches!(state, State::Instantiated | State::Initialization);
        let after_init = matches!(
            state,
            State::Initialization | State::StepComplete | State::EventMode | State::Terminated | State::Error
        );
        let running = if cs { State::StepComplete } else { State::EventMode };
        let expect = |allowed: bool, valid: bool| {
            if allowed && valid {
                Expect::Ok
            } else {
                Expect::Error
            }
        };
        // SAFETY (every call below): `c` is live and every pointer is valid for its count.
        match self.rng.u8(0..16) {
            0 => match &api.v2 {
                Some(a) => {
                    let s = unsafe { (a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0) };
                    (
                        "SetupExperiment".into(),
                        expect(state == State::Instantiated, true),
                        s,
                        state,
                    )
                }
                // FMI 3.0 has no fmi3SetupExperiment; configuration mode is not offered.
                None => {
                    let s = unsafe { (api.v3.as_ref().unwrap().enter_configuration_mode)(c) };
                    ("EnterConfigurationMode".into(), Expect::Error, s, state)
                }
            },
            1 => {
                let s = unsafe { api.enter_init(c) };
                let e = expect(state == State::Instantiated, true);
                ("EnterInitializationMode".into(), e, s, State::Initialization)
            }
            2 => {
                let s = unsafe { (api.exit_init)(c) };
                (
                    "ExitInitializationMode".into(),
                    expect(state == State::Initialization, true),
                    s,
                    running,
                )
            }
            3 | 4 => {
                let h = match self.rng.u8(0..10) {
                    0 => 0.0,
                    1 => -0.01,
                    2 => f64::NAN,
                    3 => f64::INFINITY,
                    4 => 1e300,
                    5 => self.p.internal_step * 2e6,
                    _ => [0.001, 0.01, 0.1, 0.37][self.rng.usize(0..4)],
                };
                let wrong_time = self.rng.u8(0..8) == 0;
                let t = if wrong_time { time + 1.0 } else { time };
                let s = unsafe { api.do_step(c, t, h) };
                let valid = !wrong_time && h >= 0.0 && h.is_finite() && h / self.p.internal_step <= 1e6;
                let e = match expect(cs && state == State::StepComplete, valid) {
                    Expect::Ok => Expect::OkOr("became"),
                    e => e,
                };
                self.live[k].time = if s == Status::Ok { time + h } else { time };
                (format!("DoStep(t = {t}, h = {h})"), e, s, state)
            }
            5 | 6 => {
                // A variable of either type through either getter: only the matching
                // one may answer.
                let (vr, real, integer) = match self.rng.u8(0..4) {
                    0 => (1_000_000, false, false),
                    _ => {
                        let v = &self.p.variables[self.rng.usize(0..self.p.variables.len())];
                        (
                            v.value_reference,
                            v.var_type == VarType::Real,
                            v.var_type == VarType::Integer,
                        )
                    }
                };
                if self.rng.bool() {
                    let mut out = 0.0;
                    let s = unsafe { api.get_real(c, &vr, &mut out) };
                    // Values each inside its range can still combine into a spacecraft
                    // whose flanges have no physical section: its outputs refuse that.
                    let e = match expect(after_init, real) {
                        Expect::Ok => Expect::OkOr("gives no physical section"),
                        e => e,
                    };
                    (format!("GetReal(vr {vr})"), e, s, state)
                } else {
                    let mut out = 0;
                    let s = unsafe { api.get_integer(c, &vr, &mut out) };
                    (
                        format!("GetInteger(vr {vr})"),
                        expect(after_init, integer),
                        s,
                        state,
                    )
                }
            }
            7 | 8 => {
                let causality = ["input", "parameter", "output", "unknown"][self.rng.usize(0..4)];
                let var = self.variable(Some(causality));
                let value = match self.rng.u8(0..6) {
                    0 => f64::NAN,
                    1 => var.and_then(|v| v.min).map_or(-1.0, |m| m - 1.0),
                    _ => var.and_then(|v| v.start_real()).unwrap_or(0.0) * (0.9 + 0.2 * self.rng.f64()),
                };
                let vr = var.map_or(1_000_000, |v| v.value_reference);
                // Through the setter of the variable's type, or now and then the other one.
                let integer = var.is_some_and(|v| v.var_type == VarType::Integer) != (self.rng.u8(0..4) == 0);
                let (s, value) = if integer {
                    let whole = if value.is_nan() {
                        i32::MIN
                    } else {
                        value.round() as i32
                    };
                    (unsafe { api.set_integer(c, &vr, &whole) }, f64::from(whole))
                } else {
                    (unsafe { api.set_real(c, &vr, &value) }, value)
                };
                let typed = var.is_some_and(|v| (v.var_type == VarType::Integer) == integer);
                let settable = typed
                    && match var {
                        None => false,
                        Some(v) if v.causality == "input" => matches!(
                            state,
                            State::Instantiated
                                | State::Initialization
                                | State::StepComplete
                                | State::EventMode
                        ),
                        Some(v) if v.causality == "parameter" && v.variability == "tunable" => matches!(
                            state,
                            State::Instantiated
                                | State::Initialization
                                | State::StepComplete
                                | State::EventMode
                        ),
                        Some(v) if v.causality == "parameter" => init_states,
                        Some(_) => false,
                    };
                let in_range = !value.is_nan()
                    && var.is_some_and(|v| {
                        v.min.is_none_or(|m| value >= m) && v.max.is_none_or(|m| value <= m)
                    });
                let setter = if integer { "SetInteger" } else { "SetReal" };
                let what = format!("{setter}({} = {value})", var.map_or("unknown", |v| &v.name));
                (what, expect(settable, in_range), s, state)
            }
            9 => {
                let s = unsafe { (api.terminate)(c) };
                (
                    "Terminate".into(),
                    expect(state == running, true),
                    s,
                    State::Terminated,
                )
            }
            10 => {
                let s = unsafe { (api.reset)(c) };
                self.live[k].time = if s == Status::Ok { 0.0 } else { time };
                ("Reset".into(), Expect::Ok, s, State::Instantiated)
            }
            11 => {
                let mut fs: FmuState = null_mut();
                let s = unsafe { (api.get_state)(c, &mut fs) };
                if s == Status::Ok {
                    self.live[k].saved.push((fs, state, time));
                }
                ("GetFMUstate".into(), Expect::Ok, s, state)
            }
            12 if !self.live[k].saved.is_empty() => {
                let j = self.rng.usize(0..self.live[k].saved.len());
                let (fs, to, at) = self.live[k].saved[j];
                if self.rng.bool() {
                    let s = unsafe { (api.set_state)(c, fs) };
                    self.live[k].time = if s == Status::Ok { at } else { time };
                    ("SetFMUstate".into(), Expect::Ok, s, to)
                } else {
                    let (mut fs, _, _) = self.live[k].saved.swap_remove(j);
                    let s = unsafe { (api.free_state)(c, &mut fs) };
                    ("FreeFMUstate".into(), Expect::Ok, s, state)
                }
            }
            12 => {
                // Garbage bytes where a serialized state belongs.
                let bytes: Vec<c_char> = (0..self.rng.usize(0..64)).map(|_| self.rng.i8(..)).collect();
                let mut fs: FmuState = null_mut();
                let s = unsafe { (api.deserialize)(c, bytes.as_ptr(), bytes.len(), &mut fs) };
                ("DeSerializeFMUstate(garbage)".into(), Expect::Error, s, state)
            }
            13 if !self.live[k].saved.is_empty() => {
                // Serialize a saved state and read it back as a new one.
                let (fs, to, at) = self.live[k].saved[self.rng.usize(0..self.live[k].saved.len())];
                let mut n = 0usize;
                let s = unsafe { (api.state_size)(c, fs, &mut n) };
                assert_eq!(s, Status::Ok, "{}: fmi2SerializedFMUstateSize", self.p.name);
                let mut bytes = vec![0 as c_char; n];
                let s = unsafe { (api.serialize)(c, fs, bytes.as_mut_ptr(), n) };
                assert_eq!(s, Status::Ok, "{}: fmi2SerializeFMUstate", self.p.name);
                let cut = self.rng.bool();
                let len = if cut { n / 2 } else { n };
                let mut back: FmuState = null_mut();
                let s = unsafe { (api.deserialize)(c, bytes.as_ptr(), len, &mut back) };
                if s == Status::Ok {
                    self.live[k].saved.push((back, to, at));
                }
                self.calls += 2;
                let e = if cut { Expect::Error } else { Expect::Ok };
                (format!("DeSerializeFMUstate({len} of {n} bytes)"), e, s, state)
            }
            13 => match &api.v2 {
                Some(a) => {
                    let mut st = Status::Ok;
                    let s = unsafe { (a.get_status)(c, 0, &mut st) };
                    let allowed = cs && matches!(state, State::StepComplete | State::Terminated);
                    (
                        "GetStatus(fmi2DoStepStatus)".into(),
                        expect(allowed, true),
                        s,
                        state,
                    )
                }
                // FMI 3.0 has no status getters; Step Mode needs event mode, not offered.
                None => {
                    let s = unsafe { (api.v3.as_ref().unwrap().enter_step_mode)(c) };
                    ("EnterStepMode".into(), Expect::Error, s, state)
                }
            },
            14 if !api.fmi3() => {
                let s = unsafe { (api.v2.as_ref().unwrap().cancel_step)(c) };
                ("CancelStep".into(), Expect::Error, s, state)
            }
            _ => {
                let unknown = CString::new("noSuchCategory").unwrap();
                let (n, cats, valid, what) = match self.rng.u8(0..3) {
                    0 => (0, null(), true, "none"),
                    1 => (1, null(), false, "null categories"),
                    _ => (
                        1,
                        &unknown.as_ptr() as *const FmiString,
                        false,
                        "unknown category",
                    ),
                };
                let s = unsafe { api.debug_logging(c, n, cats) };
                (format!("SetDebugLogging({what})"), expect(true, valid), s, state)
            }
        }
    }

    fn run(&mut self, steps: usize) {
        self.instantiate();
        for _ in 0..steps {
            match self.rng.u8(0..40) {
                0 if self.live.len() < 4 => self.instantiate(),
                1 if self.live.len() > 1 => {
                    let k = self.rng.usize(0..self.live.len());
                    self.free(k);
                }
                _ => {
                    let k = self.rng.usize(0..self.live.len());
                    let before = self.live[k].log.lock().unwrap().len();
                    let (what, expect, status, next) = self.call(k);
                    self.calls += 1;
                    let inst = &mut self.live[k];
                    let log = inst.log.lock().unwrap();
                    let new: Vec<&(Status, String)> = log[before..].iter().collect();
                    let context = || {
                        format!(
                            "{}: {what} on a {} instance in state {:?}: {status:?}, expected {expect:?}; log {new:?}",
                            self.p.name,
                            if inst.co_simulation { "CS" } else { "ME" },
                            inst.state
                        )
                    };
                    let ok = match (&expect, status) {
                        (Expect::Ok | Expect::OkOr(_), Status::Ok) => true,
                        (Expect::Error, Status::Error) => true,
                        (Expect::OkOr(why), Status::Error) => new.iter().any(|(_, m)| m.contains(why)),
                        _ => false,
                    };
                    assert!(ok, "{}", context());
                    if status != Status::Ok {
                        assert!(new.iter().any(|(s, _)| *s == status), "not logged: {}", context());
                    }
                    drop(log);
                    inst.state = if status == Status::Ok { next } else { State::Error };
                }
            }
        }
        while !self.live.is_empty() {
            self.free(self.live.len() - 1);
        }
    }
}

/// Runs the random sequences on every plant through `version`'s functions.
fn random_sequences(version: Version) {
    let sequences: u64 = std::env::var("FMUSYN_MISUSE_SEQUENCES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    for name in ["Launcher", "Truss", "F16", "Spacecraft"] {
        let p = plant(name, version);
        let calls: usize = (0..sequences)
            .into_par_iter()
            .map(|seed| {
                let mut s = Sequence {
                    p,
                    rng: fastrand::Rng::with_seed(seed),
                    live: vec![],
                    calls: 0,
                };
                s.run(80);
                s.calls
            })
            .sum();
        eprintln!(
            "{name} ({version:?}): {sequences} call sequences, {calls} calls, every answer as the oracle says"
        );
    }
}

#[test]
fn random_fmi2_call_sequences_get_the_standard_answers_and_never_crash() {
    random_sequences(Version::Fmi2);
}

/// The same sequences through the fmi3 functions of the same libraries. For the calls the
/// harness makes, FMI 3.0's state machine (sections 3.2 and 4.2 of the FMI 3.0 standard:
/// Instantiated, Initialization Mode, Event or Step Mode, Terminated) allows what FMI
/// 2.0's does; fmi2SetupExperiment, fmi2GetStatus and fmi2CancelStep have no FMI 3.0
/// counterparts and give way to fmi3EnterConfigurationMode and fmi3EnterStepMode, which
/// these FMUs (no structural parameters, no event mode) must refuse.
#[test]
fn random_fmi3_call_sequences_get_the_standard_answers_and_never_crash() {
    random_sequences(Version::Fmi3);
}

#[test]
fn null_pointers_and_foreign_pointers_are_refused_without_a_crash() {
    let p = plant("Truss", Version::Fmi2);
    let api = &p.api;
    let a = api.v2.as_ref().expect("FMI 2.0 functions");
    let log = Log::default();
    let cb = callbacks(&log);
    let name = CString::new("nulls").unwrap();
    unsafe {
        // A null component is refused by every function; freeing it is a no-op.
        (api.free_instance)(null_mut());
        assert_eq!((a.enter_init)(null_mut()), Status::Error);
        assert_eq!((a.do_step)(null_mut(), 0.0, 0.1, 1), Status::Error);
        assert_eq!((a.get_real)(null_mut(), null(), 0, null_mut()), Status::Error);
        // Missing or wrong GUID, unknown fmuType: no instance.
        assert!((a.instantiate)(name.as_ptr(), 1, null(), null(), &cb, 0, 1).is_null());
        let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        assert!((a.instantiate)(name.as_ptr(), 1, wrong.as_ptr(), null(), &cb, 0, 1).is_null());
        assert!((a.instantiate)(name.as_ptr(), 9, p.guid.as_ptr(), null(), &cb, 0, 1).is_null());
        // No callbacks at all still gives a working (silent) instance.
        let quiet = (a.instantiate)(name.as_ptr(), 1, p.guid.as_ptr(), null(), null(), 0, 1);
        assert!(!quiet.is_null());
        assert_eq!((a.enter_init)(quiet), Status::Ok);
        (api.free_instance)(quiet);
        let c = (a.instantiate)(name.as_ptr(), 1, p.guid.as_ptr(), null(), &cb, 0, 1);
        assert!(!c.is_null());
        assert_eq!((a.enter_init)(c), Status::Ok);
        assert_eq!((api.exit_init)(c), Status::Ok);
        // Zero values with null arrays are fine; a null array with values is an error.
        assert_eq!((a.get_real)(c, null(), 0, null_mut()), Status::Ok);
        let vr = 0u32;
        assert_eq!((a.get_real)(c, &vr, 1, null_mut()), Status::Error);
        assert_eq!((api.reset)(c), Status::Ok);
        assert_eq!((api.get_state)(c, null_mut()), Status::Error);
        assert_eq!((api.set_state)(c, null_mut()), Status::Error);
        // A pointer to memory that is not one of our states.
        let mut fake = [0u64; 8];
        // (Our handles start with their tag, so the FMU reads the first 8 bytes only.)
        assert_eq!((api.set_state)(c, fake.as_mut_ptr().cast()), Status::Error);
        let mut n = 0usize;
        assert_eq!(
            (api.state_size)(c, fake.as_mut_ptr().cast(), &mut n),
            Status::Error
        );
        // Freeing a null state is ignored, as the standard says.
        let mut none: FmuState = null_mut();
        assert_eq!((api.free_state)(c, &mut none), Status::Ok);
        (api.free_instance)(c);
    }
    let messages = log.lock().unwrap();
    assert!(messages.iter().any(|(_, m)| m.contains("null")), "{messages:?}");
}
