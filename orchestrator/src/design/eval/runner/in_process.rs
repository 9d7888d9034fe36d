//! The in-process runner: simulations on a pool of reused FMU instances, linearizations
//! through Model Exchange, all in this process (what an isolated worker runs, too).

use super::job::Runner;
use crate::design::eval::EvalError;
use crate::design::problem::{InterfaceRequest, Problem};
use crate::drive::Drive;
use crate::fmu::{Fmu, Instance, ModelDescription, VarType};
use crate::linearize::{Linearization, linearize};
use crate::model_exchange::{self, TimeBase};
use crate::simulate::{Interface, Setup, simulate};
use crate::trajectory::Trajectory;
use std::sync::Mutex;

/// Checks every name of the problem against the FMU (controls are inputs, measured and
/// constrained signals are numeric outputs, frozen states and designed parameters
/// exist) and chooses the interface the scenarios run on.
pub fn check_names(problem: &Problem, fmu: &Fmu) -> Result<Interface, EvalError> {
    names(problem, fmu).map_err(EvalError::Setup)
}

fn names(problem: &Problem, fmu: &Fmu) -> Result<Interface, String> {
    let md = fmu.description();
    let has = |name: &str, causality: &str| md.variable(name).is_some_and(|v| v.causality == causality);
    let c = &problem.controller;
    let file = fmu.path().display();
    for u in &c.controls {
        if !has(u, "input") {
            return Err(format!("controller: control '{u}' is not an input of {file}"));
        }
    }
    for y in c.regulated.iter().chain(&c.measured) {
        if !has(y, "output") {
            return Err(format!("controller: '{y}' is not an output of {file}"));
        }
    }
    let text = |name: &str| md.variable(name).is_some_and(|v| v.var_type == VarType::String);
    if let Some(y) = c.regulated.iter().chain(&c.measured).find(|y| text(y)) {
        return Err(format!(
            "controller: '{y}' of {file} is a String; a controller reads numbers"
        ));
    }
    for s in &problem.scenarios {
        for e in &s.envelopes {
            let col = &e.signal.column;
            if text(col) {
                return Err(format!(
                    "scenario '{}': envelope signal '{col}' of {file} is a String; an envelope needs a number",
                    s.name
                ));
            }
            if !(has(col, "output") || c.controls.contains(col)) {
                return Err(format!(
                    "scenario '{}': envelope signal '{col}' is neither an output of {file} nor a control",
                    s.name
                ));
            }
        }
    }
    if !problem.frozen_states.is_empty() {
        let states = crate::linearize::state_names(md).map_err(|e| format!("{file}: {e}"))?;
        if let Some(s) = problem.frozen_states.iter().find(|s| !states.contains(s)) {
            return Err(format!("plant.frozen_states: '{s}' is not a state of {file}"));
        }
    }
    for (name, _) in problem.space.parameters(&problem.space.get(c)) {
        if !has(name, "parameter") {
            return Err(format!("plant.design: '{name}' is not a parameter of {file}"));
        }
    }
    interface(&problem.interface, md).map_err(|e| format!("{file}: {e}"))
}

/// The interface the problem's `request` gets on the FMU described by `md`.
pub fn choose_interface(request: &InterfaceRequest, md: &ModelDescription) -> Result<Interface, EvalError> {
    interface(request, md).map_err(EvalError::Setup)
}

fn interface(request: &InterfaceRequest, md: &ModelDescription) -> Result<Interface, String> {
    let mut options = model_exchange::Options::for_model(md, request.solver, request.tolerance)
        .map_err(|e| format!("plant.tolerance: {e}"))?;
    options.time_base = request.time_base;
    let interface = Interface::choose(md, request.interface, options)?;
    if interface == Interface::CoSimulation && request.time_base == TimeBase::Continuous {
        return Err(
            "plant.time_base = \"continuous\" needs Model Exchange (plant.interface = \"me\")".into(),
        );
    }
    Ok(interface)
}

/// Runs jobs in this process.
pub struct InProcess<'a> {
    problem: &'a Problem,
    fmu: &'a Fmu,
    interface: Interface,
    pool: Mutex<Vec<Instance>>,
}

impl<'a> InProcess<'a> {
    /// A runner for `problem` on `fmu`, whose names are checked first.
    pub fn new(problem: &'a Problem, fmu: &'a Fmu) -> Result<Self, EvalError> {
        Ok(InProcess {
            interface: check_names(problem, fmu)?,
            problem,
            fmu,
            pool: Mutex::new(Vec::new()),
        })
    }
}

impl Runner for InProcess<'_> {
    /// The closed-loop response of scenario `s` on the FMU with design `kappa`.
    fn simulate(&self, s: usize, kappa: &[f64]) -> Result<Trajectory, EvalError> {
        let problem = self.problem;
        let scenario = problem
            .scenarios
            .get(s)
            .ok_or_else(|| EvalError::Setup(format!("no scenario {s}")))?;
        let controller = problem.controller_at(kappa);
        let drive = Drive {
            inputs: scenario.inputs.clone(),
            controller: Some((&controller, scenario.references.clone())),
            ..Drive::default()
        };
        let parameters: Vec<(&str, f64)> = problem.space.parameters(kappa).collect();
        let mut setup = scenario.setup.clone();
        if !parameters.is_empty() {
            setup.start_values = problem.start_values(&scenario.variant, &parameters);
        }
        let taken = self.pool.lock().unwrap_or_else(|e| e.into_inner()).pop();
        let (mut inst, fresh) = match taken {
            Some(i) => (i, false),
            None => (
                self.fmu
                    .instantiate(self.interface.kind(), "design")
                    .map_err(|e| EvalError::Job(e.to_string()))?,
                true,
            ),
        };
        let md = self.fmu.description();
        let result = simulate(
            &mut inst,
            md,
            &setup,
            &drive,
            &self.interface,
            fresh,
            &mut |_, _, _| {},
        )
        .map(|(traj, _)| traj)
        .map_err(|f| f.error.to_string());
        self.pool.lock().unwrap_or_else(|e| e.into_inner()).push(inst);
        result.map_err(|e| EvalError::Job(format!("scenario '{}': {e}", scenario.name)))
    }

    /// The linearization of `variant` with the designed `parameters`, frozen states left
    /// out.
    fn linearize(&self, variant: &str, parameters: &[(String, f64)]) -> Result<Linearization, EvalError> {
        if !self.problem.variants.contains_key(variant) {
            return Err(EvalError::Setup(format!("no plant variant '{variant}'")));
        }
        let parameters: Vec<(&str, f64)> = parameters.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let setup = Setup {
            start_time: 0.0,
            stop_time: 1.0,
            step: 1.0,
            start_values: self.problem.start_values(variant, &parameters),
        };
        let lin = linearize(self.fmu, &setup)
            .map_err(|e| EvalError::Job(format!("linearizing variant '{variant}': {e}")))?;
        lin.freeze(&self.problem.frozen_states).map_err(|e| {
            EvalError::Setup(format!(
                "plant.frozen_states: {e} of {}",
                self.fmu.path().display()
            ))
        })
    }
}
