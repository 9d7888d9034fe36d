//! One FMU instance in safe Rust: variable values, continuous state, the state machine
//! and the integrator. The C functions in [`crate::api`] only translate pointers.

use crate::ffi::{FmuType, Status};
use crate::integrator::{Rk4, substeps};
use crate::logger::Logger;
use crate::model::Model;
use crate::phase::Phase;
use crate::variables::{Causality, ModelTable, Role, Variability};

/// A failed call: the message goes to the importer's logger.
pub type CallResult<T = Status> = Result<T, String>;

/// The part of an instance that `fmi2GetFMUstate` saves.
#[derive(Clone, Debug)]
pub struct Snapshot<M> {
    pub(crate) phase: Phase,
    pub(crate) time: f64,
    pub(crate) values: Vec<f64>,
    pub(crate) x: Vec<f64>,
    pub(crate) model: Option<M>,
}

/// An instance of model `M`.
pub struct Instance<M: Model> {
    pub(crate) kind: FmuType,
    pub(crate) log: Logger,
    pub(crate) s: Snapshot<M>,
    /// Outputs and derivatives in `s.values` lag behind the state.
    stale: bool,
    u: Vec<f64>,
    dx: Vec<f64>,
    rk4: Rk4,
    seed: Seed,
}

/// Scratch vectors of `fmi2GetDirectionalDerivative`, kept between calls: the seed
/// directions of the states and inputs, and the model's answer along them.
struct Seed {
    dx: Vec<f64>,
    du: Vec<f64>,
    ddx: Vec<f64>,
    values: Vec<f64>,
}

/// The most RK4 substeps one `fmi2DoStep` takes: a longer step is refused rather than
/// left to run for hours (or, for a step of 1e300 s, forever).
const MAX_SUBSTEPS: f64 = 1e6;

fn table<M: Model>() -> &'static ModelTable {
    M::table()
}

impl<M: Model> Instance<M> {
    /// A new instance with start values, in state `Instantiated`.
    pub fn new(kind: FmuType, log: Logger) -> Self {
        let t = table::<M>();
        let n = t.states.len();
        Instance {
            kind,
            log,
            s: Snapshot {
                phase: Phase::Instantiated,
                time: 0.0,
                values: t.start_values(),
                x: vec![0.0; n],
                model: None,
            },
            stale: true,
            u: vec![0.0; t.inputs.len()],
            dx: vec![0.0; n],
            rk4: Rk4::new(n),
            seed: Seed {
                dx: vec![0.0; n],
                du: vec![0.0; t.inputs.len()],
                ddx: vec![0.0; n],
                values: vec![0.0; t.variables.len()],
            },
        }
    }

    /// Current state of the state machine.
    pub fn phase(&self) -> Phase {
        self.s.phase
    }

    /// Moves to `phase` (used by the C layer for error states).
    pub fn set_phase(&mut self, phase: Phase) {
        self.s.phase = phase;
    }

    /// `fmi2Reset`: back to `Instantiated` with start values; logger settings are kept.
    pub fn reset(&mut self) {
        let t = table::<M>();
        self.s.phase = Phase::Instantiated;
        self.s.time = 0.0;
        self.s.values.copy_from_slice(&t.start_values());
        self.s.x.iter_mut().for_each(|x| *x = 0.0);
        self.s.model = None;
        self.stale = true;
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start_time: f64) -> CallResult {
        if !start_time.is_finite() {
            return Err(format!("start time {start_time} is not finite"));
        }
        self.s.time = start_time;
        Ok(Status::Ok)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> CallResult {
        self.s.phase = Phase::InitializationMode;
        Ok(Status::Ok)
    }

    /// `fmi2ExitInitializationMode`: builds the model and its initial state.
    pub fn exit_initialization(&mut self) -> CallResult {
        self.refresh()?;
        self.s.phase = match self.kind {
            FmuType::CoSimulation => Phase::StepComplete,
            FmuType::ModelExchange => Phase::EventMode,
        };
        self.log.log(Status::Ok, "initialization done");
        Ok(Status::Ok)
    }

    fn initializing(&self) -> bool {
        matches!(self.s.phase, Phase::Instantiated | Phase::InitializationMode)
    }

    /// Brings outputs and derivatives up to date with the state (building the model and
    /// its initial state first while initializing).
    fn refresh(&mut self) -> CallResult<()> {
        let t = table::<M>();
        if self.s.model.is_none() {
            self.s.model = Some(M::new(&self.s.values)?);
            self.stale = true;
        }
        if !self.stale {
            return Ok(());
        }
        let model = self.s.model.as_ref().expect("model built above");
        if self.initializing() {
            model.initial_state(&mut self.s.x);
        }
        for (u, &vr) in self.u.iter_mut().zip(&t.inputs) {
            *u = self.s.values[vr];
        }
        model.derivatives(self.s.time, &self.s.x, &self.u, &mut self.dx);
        for (i, &vr) in t.states.iter().enumerate() {
            self.s.values[vr] = self.s.x[i];
        }
        for (i, &vr) in t.derivatives.iter().enumerate() {
            self.s.values[vr] = self.dx[i];
        }
        model.outputs(self.s.time, &self.s.x, &self.u, &mut self.s.values);
        self.stale = false;
        Ok(())
    }

    fn check_vr(vr: u32) -> CallResult<usize> {
        let n = table::<M>().variables.len();
        let vr = vr as usize;
        if vr < n {
            Ok(vr)
        } else {
            Err(format!(
                "unknown value reference {vr} (the model has 0..{})",
                n - 1
            ))
        }
    }

    /// A value reference of the type that `integer` says (Integer or Real).
    fn check_typed_vr(vr: u32, integer: bool) -> CallResult<usize> {
        let i = Self::check_vr(vr)?;
        let var = &table::<M>().variables[i];
        if var.integer != integer {
            let (is, use_) = if var.integer {
                ("an Integer", "fmi2GetInteger/fmi2SetInteger")
            } else {
                ("a Real", "fmi2GetReal/fmi2SetReal")
            };
            return Err(format!("'{}' (vr {vr}) is {is}; use {use_}", var.name));
        }
        Ok(i)
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get(vrs, false, out.iter_mut())
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        let mut values = vec![0.0; vrs.len()];
        self.get(vrs, true, values.iter_mut())?;
        for (o, v) in out.iter_mut().zip(values) {
            *o = v as i32;
        }
        Ok(Status::Ok)
    }

    fn get<'o>(&mut self, vrs: &[u32], integer: bool, out: impl Iterator<Item = &'o mut f64>) -> CallResult {
        let t = table::<M>();
        let mut derived = false;
        for &vr in vrs {
            derived |= t.is_derived(Self::check_typed_vr(vr, integer)?);
        }
        // States are current after every step; only derivatives and other outputs lag.
        if derived || self.initializing() || self.s.model.is_none() {
            self.refresh()?;
        }
        for (o, &vr) in out.zip(vrs) {
            *o = self.s.values[vr as usize];
        }
        Ok(Status::Ok)
    }

    /// `fmi2SetReal`: all values are checked before any is written.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set(vrs, false, values)
    }

    /// `fmi2SetInteger`: as [`Instance::set_real`], for the Integer variables.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        let values: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
        self.set(vrs, true, &values)
    }

    fn set(&mut self, vrs: &[u32], integer: bool, values: &[f64]) -> CallResult {
        let t = table::<M>();
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = &t.variables[Self::check_typed_vr(vr, integer)?];
            if !var.is_settable() {
                return Err(format!(
                    "'{}' (vr {vr}) is a calculated {}; it cannot be set",
                    var.name,
                    if var.causality == Causality::Output {
                        "output"
                    } else {
                        "variable"
                    }
                ));
            }
            if var.variability == Variability::Fixed && !self.initializing() {
                return Err(format!(
                    "'{}' (vr {vr}) is a fixed parameter; it cannot be set after initialization",
                    var.name
                ));
            }
            var.check_range(value).map_err(|e| format!("{e} (vr {vr})"))?;
        }
        // A new parameter value means a new model, built at the next use.
        if vrs
            .iter()
            .any(|&vr| t.variables[vr as usize].causality == Causality::Parameter)
        {
            self.s.model = None;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.s.values[vr as usize] = value;
        }
        self.stale = true;
        Ok(Status::Ok)
    }

    /// `fmi2DoStep`: integrates from `t` over `h` with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        if !(h >= 0.0 && h.is_finite()) {
            return Err(format!("communication step size {h} must be finite and >= 0"));
        }
        if !t.is_finite() || (t - self.s.time).abs() > 1e-9 * self.s.time.abs().max(1.0) {
            return Err(format!(
                "current communication point {t} differs from the FMU time {}",
                self.s.time
            ));
        }
        if h == 0.0 {
            return Ok(Status::Ok);
        }
        let tab = table::<M>();
        for (u, &vr) in self.u.iter_mut().zip(&tab.inputs) {
            *u = self.s.values[vr];
        }
        if self.s.model.is_none() {
            // A deserialized state carries values, not the model built from them.
            self.s.model = Some(M::new(&self.s.values)?);
        }
        let model = self.s.model.as_ref().expect("model built above");
        let max_step = self.s.values[tab.internal_step];
        if h / max_step > MAX_SUBSTEPS {
            return Err(format!(
                "a communication step of {h} s needs more than {MAX_SUBSTEPS:e} substeps of internal_step = \
                 {max_step} s; take smaller communication steps or raise internal_step"
            ));
        }
        let u = &self.u;
        self.rk4.integrate(
            |ti, x, dx| model.derivatives(ti, x, u, dx),
            t,
            &mut self.s.x,
            h,
            substeps(h, max_step),
        );
        self.s.time = t + h;
        if let Some(i) = self.s.x.iter().position(|x| !x.is_finite()) {
            let name = &tab.variables[tab.states[i]].name;
            return Err(format!(
                "state '{name}' became {} in the step from t = {t} to {}",
                self.s.x[i], self.s.time
            ));
        }
        self.store_states();
        self.stale = true;
        Ok(Status::Ok)
    }

    /// Copies the state vector into the state variables, which `get_real` serves without
    /// a refresh.
    fn store_states(&mut self) {
        for (i, &vr) in table::<M>().states.iter().enumerate() {
            self.s.values[vr] = self.s.x[i];
        }
    }

    /// `fmi2SetTime` (Model Exchange).
    pub fn set_time(&mut self, t: f64) -> CallResult {
        if !t.is_finite() {
            return Err(format!("time {t} is not finite"));
        }
        self.s.time = t;
        self.stale = true;
        Ok(Status::Ok)
    }

    /// `fmi2SetContinuousStates` (Model Exchange).
    pub fn set_states(&mut self, x: &[f64]) -> CallResult {
        self.check_nx(x.len())?;
        if let Some(i) = x.iter().position(|v| v.is_nan()) {
            return Err(format!("state {i} is NaN"));
        }
        self.s.x.copy_from_slice(x);
        self.store_states();
        self.stale = true;
        Ok(Status::Ok)
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_states(&mut self, x: &mut [f64]) -> CallResult {
        self.check_nx(x.len())?;
        self.refresh()?;
        x.copy_from_slice(&self.s.x);
        Ok(Status::Ok)
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        self.check_nx(dx.len())?;
        self.refresh()?;
        dx.copy_from_slice(&self.dx);
        Ok(Status::Ok)
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = J dv_known`, the knowns states or
    /// inputs, the unknowns state derivatives or outputs, at the current state and inputs.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> CallResult {
        let t = table::<M>();
        let d = &mut self.seed;
        for v in [&mut d.dx, &mut d.du, &mut d.ddx, &mut d.values] {
            v.fill(0.0);
        }
        for (&vr, &v) in knowns.iter().zip(dv_known) {
            match t.roles.get(vr as usize) {
                Some(Role::State(i)) => d.dx[*i] += v,
                Some(Role::Input(i)) => d.du[*i] += v,
                _ => return Err(format!("value reference {vr} is neither a state nor an input")),
            }
        }
        self.refresh()?;
        let model = self.s.model.as_ref().expect("built by refresh");
        let d = &mut self.seed;
        model.directional(
            self.s.time,
            &self.s.x,
            &self.u,
            &d.dx,
            &d.du,
            &mut d.ddx,
            &mut d.values,
        );
        for (out, &vr) in dv_unknown.iter_mut().zip(unknowns) {
            *out = match t.roles.get(vr as usize) {
                Some(Role::Derivative(i)) => d.ddx[*i],
                Some(Role::State(i)) => d.dx[*i],
                Some(Role::Output) => d.values[vr as usize],
                _ => {
                    return Err(format!(
                        "value reference {vr} is neither a state derivative nor an output"
                    ));
                }
            };
        }
        Ok(Status::Ok)
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub fn get_nominals(&self, nominals: &mut [f64]) -> CallResult {
        self.check_nx(nominals.len())?;
        let t = table::<M>();
        for (n, &vr) in nominals.iter_mut().zip(&t.states) {
            *n = t.variables[vr].nominal.unwrap_or(1.0);
        }
        Ok(Status::Ok)
    }

    fn check_nx(&self, n: usize) -> CallResult<()> {
        let nx = self.s.x.len();
        if n == nx {
            Ok(())
        } else {
            Err(format!("the model has {nx} continuous states, not {n}"))
        }
    }

    /// `fmi2GetFMUstate`.
    pub fn snapshot(&self) -> Snapshot<M> {
        self.s.clone()
    }

    /// `fmi2SetFMUstate`.
    pub fn restore(&mut self, snapshot: &Snapshot<M>) {
        self.s.clone_from(snapshot);
        self.stale = true;
        self.log
            .log(Status::Ok, &format!("state restored at t = {}", self.s.time));
    }
}
