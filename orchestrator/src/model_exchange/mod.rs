//! Model Exchange simulation: the FMU's derivatives integrated by diffsol with error
//! control, FMI 2.0 events included.
//!
//! [`Integrator`] is a [`Stepper`], so the communication-grid loop of
//! [`crate::simulate::run`] drives it as it drives a Co-Simulation FMU: inputs set at a
//! communication point are held over the step to the next one.
//!
//! - **Solvers.** [`Method::Bdf`] (variable order BDF, for stiff models; the default, as
//!   CVode's BDF is FMPy's), [`Method::Esdirk34`] (an L-stable singly diagonally implicit
//!   Runge-Kutta method) and [`Method::Tsit45`] (explicit, for non-stiff models). The
//!   implicit methods take their Jacobian from forward differences of the derivatives.
//! - **Tolerances.** Relative `tolerance`, absolute `tolerance * nominal` per state.
//! - **State events** are located by diffsol's root finder on the event indicators (the
//!   Illinois-modified secant method of CVode's rootfinding). It brackets a sign change
//!   to `100 * eps * (|t| + |h|)` in time, about `2e-14 * (|t| + |h|)`; the event is
//!   handled at the bracket's upper end, where the indicator has changed sign.
//! - **Time events** (`nextEventTime`) end an integration segment exactly at their time.
//! - **Step events**: after every accepted step the FMU is set to the step's end and
//!   `fmi2CompletedIntegratorStep` asked (unless the FMU says it needs no such call).
//! - **Event iteration**: `fmi2NewDiscreteStates` until no new round is needed; changed
//!   states and nominals are read back and the solver restarts from them.
//! - **`terminateSimulation`** ends the run at the event's time ([`Stepper::ended_at`]).
//!
//! A change of an input value ends the solver's history: the next step restarts from the
//! current state, as after an event, since the derivatives jump. Integration is serial
//! and deterministic: the same inputs give bit-identical results.

mod feedback;

use crate::drive::Drive;
use crate::fmu::{FmuError, Instance, ModelDescription};
use crate::stepper::{EventRow, Numeric, Stepper, read_texts};
use diffsol::{
    BdfState, NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod, OdeSolverState,
    OdeSolverStopReason, RkState,
};
use feedback::Feedback;
use std::cell::RefCell;

/// The ODE method.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Variable-order BDF (orders 1 to 5): stiff models.
    #[default]
    Bdf,
    /// ESDIRK 3(4): stiff models, one step method.
    Esdirk34,
    /// Tsitouras 5(4) explicit Runge-Kutta: non-stiff models.
    Tsit45,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "bdf" => Ok(Method::Bdf),
            "esdirk34" => Ok(Method::Esdirk34),
            "tsit45" => Ok(Method::Tsit45),
            _ => Err(format!("unknown solver '{s}' (bdf, esdirk34 or tsit45)")),
        }
    }
}

/// When a controller acts on a Model Exchange FMU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeBase {
    /// Sample and hold at the communication points, the controller state by forward
    /// Euler, as with a Co-Simulation FMU (the default: the same loop on either interface).
    #[default]
    Sampled,
    /// The controller's states are integrated with the plant's in one ODE and the control
    /// (and every input signal) is recomputed at every evaluation of the derivatives.
    Continuous,
}

impl std::str::FromStr for TimeBase {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "sampled" => Ok(TimeBase::Sampled),
            "continuous" => Ok(TimeBase::Continuous),
            _ => Err(format!("unknown time base '{s}' (sampled or continuous)")),
        }
    }
}

/// The relative tolerance when neither the user nor the FMU's default experiment gives one.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// How a Model Exchange FMU is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub method: Method,
    /// Relative tolerance; the absolute one is this times each state's nominal.
    pub tolerance: f64,
    /// How a controller and input signals act.
    pub time_base: TimeBase,
}

impl Options {
    /// `method` at the given tolerance, else the default experiment's, else
    /// [`DEFAULT_TOLERANCE`].
    pub fn for_model(md: &ModelDescription, method: Method, tolerance: Option<f64>) -> Result<Self, String> {
        let tolerance = tolerance
            .or(md.default_experiment.tolerance)
            .unwrap_or(DEFAULT_TOLERANCE);
        if !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(format!("the tolerance must lie in (0, 1), not {tolerance}"));
        }
        Ok(Options {
            method,
            tolerance,
            time_base: TimeBase::default(),
        })
    }
}

/// Where one integration segment ended.
enum SegmentEnd {
    /// At the requested stop time.
    Reached,
    /// At an event: an event indicator changed sign, or `fmi2CompletedIntegratorStep`
    /// asked for Event Mode.
    Event,
    /// `fmi2CompletedIntegratorStep` asked to end the simulation.
    Terminate,
}

/// The solver history kept between communication steps.
enum Saved {
    Bdf(BdfState<V>),
    Rk(RkState<V>),
}

type M = NalgebraMat<f64>;
type V = diffsol::NalgebraVec<f64>;
type LinearSolver = NalgebraLU<f64>;

/// Counts of what the integration did, for benchmarks and messages.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Statistics {
    /// Accepted solver steps.
    pub steps: usize,
    /// Evaluations of the derivatives (Jacobian columns included).
    pub derivative_evaluations: usize,
    /// Events handled (state, time and step events).
    pub events: usize,
}

/// A Model Exchange FMU in Continuous-Time Mode, stepped by an ODE solver.
pub struct Integrator<'i> {
    inst: &'i mut Instance,
    options: Options,
    /// The continuous time base's loop, if a controller or input signals act.
    feedback: Option<Feedback<'i>>,
    /// The FMU's continuous states.
    nx: usize,
    /// The names of their derivatives, for messages.
    derivative_names: Vec<String>,
    /// The FMU's continuous states at `time`, then the controller's (continuous time base).
    x: Vec<f64>,
    nominals: Vec<f64>,
    indicators: usize,
    time: f64,
    next_time_event: Option<f64>,
    ended_at: Option<f64>,
    saved: Option<Saved>,
    /// The longest step of the last segment (or the solver's proposal, if longer): a
    /// restart after an input change tries twice this first, the most the
    /// solvers grow a step by, instead of the first-step heuristic's tiny step (the stop
    /// time clips it; error control shortens it where it is too long).
    step_size: Option<f64>,
    step_calls: bool,
    statistics: Statistics,
    /// Times of the events handled, in order.
    events: Vec<f64>,
    /// What to read just before and after each event, and the rows read.
    watch: Option<(Numeric, Vec<u32>)>,
    event_rows: Vec<EventRow>,
}

/// The FMU as the solver's closures see it: calls that cannot return an error keep the
/// first one here and give NaN, which fails the step.
struct Shared<'a, 'f> {
    inst: RefCell<&'a mut Instance>,
    feedback: Option<&'a Feedback<'f>>,
    nx: usize,
    error: RefCell<Option<FmuError>>,
    /// The last derivative that was NaN or infinite.
    non_finite: RefCell<Option<FmuError>>,
    derivative_names: &'a [String],
    evaluations: std::cell::Cell<usize>,
    /// The FMU has no event indicators: the solver gets one that never changes sign.
    no_indicators: bool,
}

/// Sets the FMU to time `t` and the state `x` (the FMU's `nx` states, then the
/// controller's), the loop's inputs and control with it; the controller's state
/// derivative goes to `dxk`.
fn set_point(
    inst: &mut Instance,
    feedback: Option<&Feedback>,
    nx: usize,
    t: f64,
    x: &[f64],
    dxk: &mut [f64],
) -> Result<(), FmuError> {
    inst.set_time(t)?;
    inst.set_continuous_states(&x[..nx])?;
    match feedback {
        Some(f) => f.apply(inst, t, &x[nx..], dxk),
        None => Ok(()),
    }
}

impl Shared<'_, '_> {
    fn guarded(&self, out: &mut [f64], f: impl FnOnce(&mut Instance, &mut [f64]) -> Result<(), FmuError>) {
        if self.error.borrow().is_some() {
            out.fill(f64::NAN);
            return;
        }
        let mut inst = self.inst.borrow_mut();
        if let Err(e) = f(&mut inst, out) {
            out.fill(f64::NAN);
            *self.error.borrow_mut() = Some(e);
        }
    }

    fn derivatives(&self, x: &[f64], t: f64, dx: &mut [f64]) {
        self.evaluations.set(self.evaluations.get() + 1);
        let (feedback, nx) = (self.feedback, self.nx);
        self.guarded(dx, |inst, dx| {
            let (plant, controller) = dx.split_at_mut(nx);
            set_point(inst, feedback, nx, t, x, controller)?;
            inst.get_derivatives(plant)
        });
        // Not an error by itself (a trial step may leave the model's domain and the solver
        // retries shorter), but the reason if the solver gives up.
        if let Some(i) = dx[..nx].iter().position(|v| !v.is_finite())
            && self.error.borrow().is_none()
        {
            *self.non_finite.borrow_mut() = Some(FmuError::NonFinite {
                fmu: self.inst.borrow().label().to_owned(),
                variable: self
                    .derivative_names
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| format!("derivative {}", i + 1)),
                value: dx[i],
                time: t,
            });
        }
    }

    /// `J v` by a forward difference along `v`.
    fn jacobian_times(&self, x: &[f64], t: f64, v: &[f64], jv: &mut [f64]) {
        let norm = |a: &[f64]| a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let vn = norm(v);
        if vn == 0.0 {
            jv.fill(0.0);
            return;
        }
        let sigma = f64::EPSILON.sqrt() * (1.0 + norm(x)) / vn;
        let shifted: Vec<f64> = x.iter().zip(v).map(|(x, v)| x + sigma * v).collect();
        let mut f0 = vec![0.0; x.len()];
        self.derivatives(x, t, &mut f0);
        self.derivatives(&shifted, t, jv);
        for (j, f) in jv.iter_mut().zip(&f0) {
            *j = (*j - f) / sigma;
        }
    }

    fn indicators(&self, x: &[f64], t: f64, z: &mut [f64]) {
        if self.no_indicators {
            z.fill(1.0);
            return;
        }
        let (feedback, nx) = (self.feedback, self.nx);
        self.guarded(z, |inst, z| {
            let mut dxk = vec![0.0; x.len() - nx];
            set_point(inst, feedback, nx, t, x, &mut dxk)?;
            inst.get_event_indicators(z)
        });
    }
}

impl<'i> Integrator<'i> {
    /// Takes an initialized instance (after `fmi2ExitInitializationMode`, so in Event
    /// Mode), runs the initial event iteration and enters Continuous-Time Mode. With the
    /// continuous time base, the integrator applies `drive` itself (controller states
    /// start at zero); with the sampled one, the caller does.
    pub fn start(
        inst: &'i mut Instance,
        md: &ModelDescription,
        start_time: f64,
        options: Options,
        drive: &'i Drive,
    ) -> Result<Self, FmuError> {
        let nx = md.derivatives.len();
        let feedback = match options.time_base {
            TimeBase::Continuous => Feedback::new(md, inst.label(), drive)?,
            TimeBase::Sampled => None,
        };
        let n = nx + feedback.as_ref().map_or(0, Feedback::order);
        // FMI 2.0 says when the call may be left out, FMI 3.0 when it is needed.
        let step_calls = md
            .model_exchange
            .as_ref()
            .is_none_or(|me| match md.fmi_version.trim() {
                "2.0" => !me.flag("completedIntegratorStepNotNeeded"),
                _ => me.flag("needsCompletedIntegratorStep"),
            });
        let mut me = Integrator {
            inst,
            options,
            feedback,
            nx,
            derivative_names: md
                .derivatives
                .iter()
                .map(|&i| {
                    md.variables
                        .get(i)
                        .map_or_else(|| format!("derivative {}", i + 1), |v| v.name.clone())
                })
                .collect(),
            x: vec![0.0; n],
            nominals: vec![1.0; n],
            indicators: md.number_of_event_indicators,
            time: start_time,
            next_time_event: None,
            ended_at: None,
            saved: None,
            step_size: None,
            step_calls,
            statistics: Statistics::default(),
            events: Vec::new(),
            watch: None,
            event_rows: Vec::new(),
        };
        me.settle(false)?;
        me.set_point()?;
        Ok(me)
    }

    /// What the integration did so far.
    pub fn statistics(&self) -> Statistics {
        self.statistics
    }

    /// The times of the events handled so far.
    pub fn events(&self) -> &[f64] {
        &self.events
    }

    /// In Event Mode: the event iteration, then back to Continuous-Time Mode with the
    /// states, nominals and next time event read again. `counted`: a real event (not the
    /// one that ends initialization).
    fn settle(&mut self, counted: bool) -> Result<(), FmuError> {
        let update = self.inst.update_discrete_states()?;
        if counted {
            self.statistics.events += 1;
            self.events.push(self.time);
        }
        if update.terminate {
            self.ended_at = Some(self.time);
            return Ok(());
        }
        self.inst.enter_continuous_time_mode()?;
        // Read unconditionally at the start; after events only when they changed.
        let nx = self.nx;
        if !counted || update.states_changed {
            self.inst.get_continuous_states(&mut self.x[..nx])?;
        }
        if !counted || update.nominals_changed {
            self.inst.get_nominals(&mut self.nominals[..nx])?;
            for n in &mut self.nominals[..nx] {
                // The standard asks for positive nominals; a zero or NaN one would stop
                // error control.
                if !(n.is_finite() && *n > 0.0) {
                    *n = 1.0;
                }
            }
        }
        self.next_time_event = update.next_event_time;
        self.saved = None;
        Ok(())
    }

    /// Sets the FMU to the current time and state (and the loop's control with them).
    fn set_point(&mut self) -> Result<(), FmuError> {
        let mut dxk = vec![0.0; self.x.len() - self.nx];
        set_point(
            self.inst,
            self.feedback.as_ref(),
            self.nx,
            self.time,
            &self.x,
            &mut dxk,
        )
    }

    /// Handles an event at the current time and state.
    fn event(&mut self) -> Result<(), FmuError> {
        // The dynamics may change at an event: the next segment starts with the
        // first-step heuristic, not the last step size.
        self.step_size = None;
        self.set_point()?;
        self.read_event_row()?;
        self.inst.enter_event_mode()?;
        self.settle(true)?;
        if self.ended_at.is_none() {
            self.set_point()?;
        }
        self.read_event_row()
    }

    /// Appends the watched variables now to the event rows, if any are watched.
    fn read_event_row(&mut self) -> Result<(), FmuError> {
        let Some((numbers, texts)) = &self.watch else {
            return Ok(());
        };
        let mut values = vec![0.0; numbers.len()];
        numbers.read(&mut *self.inst, &mut values, self.time)?;
        let texts = read_texts(&mut *self.inst, texts)?;
        self.event_rows.push(EventRow {
            time: self.time,
            values,
            texts,
        });
        Ok(())
    }

    /// Integrates from the current time to `stop` (or the first event before it).
    fn segment(&mut self, stop: f64) -> Result<SegmentEnd, FmuError> {
        let rtol = self.options.tolerance;
        let atol: Vec<f64> = self.nominals.iter().map(|n| rtol * n).collect();
        let nx = self.x.len();
        let x0 = self.x.clone();
        let shared = Shared {
            inst: RefCell::new(&mut *self.inst),
            feedback: self.feedback.as_ref(),
            nx: self.nx,
            error: RefCell::new(None),
            evaluations: std::cell::Cell::new(0),
            no_indicators: self.indicators == 0,
            non_finite: RefCell::new(None),
            derivative_names: &self.derivative_names,
        };
        let solver_error = |e: diffsol::error::DiffsolError, shared: &Shared, t: f64| {
            let fmu_error = shared.error.borrow_mut().take();
            fmu_error
                .or_else(|| shared.non_finite.borrow_mut().take())
                .unwrap_or_else(|| FmuError::Solver {
                    fmu: shared.inst.borrow().label().to_owned(),
                    time: t,
                    reason: e.to_string(),
                })
        };
        let problem = OdeBuilder::<M>::new()
            .t0(self.time)
            .h0(self.step_size.map_or(1.0, |h| 2.0 * h))
            .rtol(rtol)
            .atol(atol)
            .rhs_implicit(
                |x, _p, t, dx| shared.derivatives(x, t, dx),
                |x, _p, t, v, jv| shared.jacobian_times(x, t, v, jv),
            )
            .init(move |_p, _t, y| y.copy_from_slice(&x0), nx)
            .root(|x, _p, t, z| shared.indicators(x, t, z), self.indicators.max(1))
            .build()
            .map_err(|e| solver_error(e, &shared, self.time))?;
        let saved = self.saved.take();
        let restart = self.step_size.is_some();
        let (end, t, x, saved) = match self.options.method {
            Method::Bdf => {
                let solver = match saved {
                    Some(Saved::Bdf(state)) => problem.bdf_solver::<LinearSolver>(state),
                    _ if restart => BdfState::new_without_initialise(&problem)
                        .and_then(|state| problem.bdf_solver::<LinearSolver>(state)),
                    _ => problem.bdf::<LinearSolver>(),
                };
                let mut solver = solver.map_err(|e| solver_error(e, &shared, self.time))?;
                let end = drive(&mut solver, &shared, stop, self.step_calls);
                finish(solver, end, Saved::Bdf)
            }
            Method::Esdirk34 => {
                let solver = match saved {
                    Some(Saved::Rk(state)) => problem.esdirk34_solver::<LinearSolver>(state),
                    _ if restart => RkState::new_without_initialise(&problem)
                        .and_then(|state| problem.esdirk34_solver::<LinearSolver>(state)),
                    _ => problem.esdirk34::<LinearSolver>(),
                };
                let mut solver = solver.map_err(|e| solver_error(e, &shared, self.time))?;
                let end = drive(&mut solver, &shared, stop, self.step_calls);
                finish(solver, end, Saved::Rk)
            }
            Method::Tsit45 => {
                let solver = match saved {
                    Some(Saved::Rk(state)) => problem.tsit45_solver(state),
                    _ if restart => RkState::new_without_initialise(&problem)
                        .and_then(|state| problem.tsit45_solver(state)),
                    _ => problem.tsit45(),
                };
                let mut solver = solver.map_err(|e| solver_error(e, &shared, self.time))?;
                let end = drive(&mut solver, &shared, stop, self.step_calls);
                finish(solver, end, Saved::Rk)
            }
        };
        self.statistics.derivative_evaluations += shared.evaluations.get();
        let Driven {
            end,
            steps,
            step_size,
        } = end.map_err(|e| solver_error(e, &shared, t))?;
        self.statistics.steps += steps;
        self.step_size = step_size.or(self.step_size);
        if let Some(e) = shared.error.borrow_mut().take() {
            return Err(e);
        }
        drop(problem);
        self.time = t;
        self.x = x;
        self.saved = saved;
        if let Some(i) = self.x.iter().position(|v| !v.is_finite()) {
            return Err(FmuError::Solver {
                fmu: self.inst.label().to_owned(),
                time: t,
                reason: format!("continuous state {} is {}", i + 1, self.x[i]),
            });
        }
        // The FMU at the segment's end, where the caller reads it.
        self.set_point()?;
        Ok(end)
    }

    /// Advances to `t_end`, handling every event on the way.
    fn advance(&mut self, t_end: f64) -> Result<(), FmuError> {
        while self.time < t_end && self.ended_at.is_none() {
            let time_event = self.next_time_event.filter(|&te| te <= t_end);
            let stop = time_event.unwrap_or(t_end);
            if stop <= self.time {
                // A time event due now (or one the FMU put in the past).
                self.event()?;
                continue;
            }
            match self.segment(stop)? {
                SegmentEnd::Reached if time_event.is_some() => self.event()?,
                SegmentEnd::Reached => {}
                SegmentEnd::Event => self.event()?,
                SegmentEnd::Terminate => self.ended_at = Some(self.time),
            }
        }
        Ok(())
    }
}

/// What [`drive`] did.
struct Driven {
    end: SegmentEnd,
    /// Accepted steps.
    steps: usize,
    /// The larger of the longest step taken and the solver's proposals.
    step_size: Option<f64>,
}

/// Runs `solver` to `stop` or the first event.
fn drive<'p, Eqn, S>(
    solver: &mut S,
    shared: &Shared,
    stop: f64,
    step_calls: bool,
) -> Result<Driven, diffsol::error::DiffsolError>
where
    Eqn: OdeEquations<T = f64, V = V> + 'p,
    S: OdeSolverMethod<'p, Eqn>,
{
    solver.set_stop_time(stop)?;
    let mut done = Driven {
        end: SegmentEnd::Reached,
        steps: 0,
        step_size: None,
    };
    loop {
        let before = solver.state().t;
        let reason = solver.step()?;
        done.steps += 1;
        // The longest step taken (proposals near a stop time are clipped to it).
        let taken = solver.state().t - before;
        done.step_size = Some(taken.max(done.step_size.unwrap_or(0.0)));
        if shared.error.borrow().is_some() {
            return Ok(done);
        }
        match reason {
            OdeSolverStopReason::RootFound(t, _) => {
                solver.state_mut_back(t)?;
                done.end = SegmentEnd::Event;
                return Ok(done);
            }
            OdeSolverStopReason::InternalTimestep => {
                done.step_size = Some(solver.state().h.max(done.step_size.unwrap_or(0.0)))
            }
            OdeSolverStopReason::TstopReached => {}
        }
        let at_stop = matches!(reason, OdeSolverStopReason::TstopReached);
        if step_calls {
            // Every accepted step, the one that ends on the stop time too.
            let state = solver.state();
            let (t, x) = (state.t, state.y.batch_as_slice(0));
            let mut inst = shared.inst.borrow_mut();
            let mut dxk = vec![0.0; x.len() - shared.nx];
            let asked = set_point(&mut inst, shared.feedback, shared.nx, t, x, &mut dxk)
                .and_then(|()| inst.completed_integrator_step());
            match asked {
                Ok((_, true)) => done.end = SegmentEnd::Terminate,
                Ok((true, false)) => done.end = SegmentEnd::Event,
                Ok((false, false)) if !at_stop => continue,
                Ok((false, false)) => {}
                Err(e) => *shared.error.borrow_mut() = Some(e),
            }
            return Ok(done);
        }
        if at_stop {
            return Ok(done);
        }
    }
}

/// The segment's end, time and state from a finished `solver`, and its history if the
/// segment reached its stop time (after an event the next segment restarts).
#[allow(clippy::type_complexity)]
fn finish<'p, Eqn, S>(
    solver: S,
    driven: Result<Driven, diffsol::error::DiffsolError>,
    keep: impl FnOnce(S::State) -> Saved,
) -> (
    Result<Driven, diffsol::error::DiffsolError>,
    f64,
    Vec<f64>,
    Option<Saved>,
)
where
    Eqn: OdeEquations<T = f64, V = V> + 'p,
    S: OdeSolverMethod<'p, Eqn>,
{
    let state = solver.state();
    let (t, x) = (state.t, state.y.batch_as_slice(0).to_vec());
    let saved = match &driven {
        Ok(d) if matches!(d.end, SegmentEnd::Reached) => Some(keep(solver.into_state())),
        _ => None,
    };
    (driven, t, x, saved)
}

impl Stepper for Integrator<'_> {
    fn label(&self) -> &str {
        self.inst.label()
    }
    fn set_communication_point(&mut self, _t: f64) {}
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        self.inst.get_real(vrs, values)
    }
    // A changed input makes the derivatives jump: the solver's history no longer holds.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        let mut old = vec![0.0; vrs.len()];
        self.inst.get_real(vrs, &mut old)?;
        if old.iter().zip(values).any(|(a, b)| a.to_bits() != b.to_bits()) {
            self.saved = None;
            self.inst.set_real(vrs, values)?;
        }
        Ok(())
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), FmuError> {
        let mut old = vec![0; vrs.len()];
        self.inst.get_integer(vrs, &mut old)?;
        if old != values {
            self.saved = None;
            self.inst.set_integer(vrs, values)?;
        }
        Ok(())
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        let mut old = vec![false; vrs.len()];
        self.inst.get_boolean(vrs, &mut old)?;
        if old != values {
            self.saved = None;
            self.inst.set_boolean(vrs, values)?;
        }
        Ok(())
    }
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        let old = self.inst.get_string(vrs)?;
        if old.iter().zip(values).any(|(a, b)| a != b) {
            self.saved = None;
            self.inst.set_string(vrs, values)?;
        }
        Ok(())
    }
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i64]) -> Result<(), FmuError> {
        self.inst.get_integer(vrs, values)
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmuError> {
        self.inst.get_boolean(vrs, values)
    }
    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
        self.inst.get_string(vrs)
    }
    fn do_step(&mut self, h: f64) -> Result<(), FmuError> {
        self.advance(self.time + h)
    }
    fn ended_at(&self) -> Option<f64> {
        self.ended_at
    }
    fn watch_events(&mut self, numbers: &Numeric, texts: &[u32]) {
        self.watch = Some((numbers.clone(), texts.to_vec()));
    }
    fn take_event_rows(&mut self) -> Vec<EventRow> {
        std::mem::take(&mut self.event_rows)
    }
    fn loop_controls(&self) -> Option<Vec<f64>> {
        self.feedback.as_ref().map(Feedback::controls)
    }
    fn terminate(&mut self) -> Result<(), FmuError> {
        self.inst.terminate()
    }
}
