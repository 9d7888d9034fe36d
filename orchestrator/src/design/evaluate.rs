//! Closed-loop evaluation of a design over every scenario, and trajectory sensitivities by
//! extra simulations, in parallel over a pool of reused FMU instances.
//!
//! Sensitivities are finite differences: forward, `dz/dk_j = (z(k + h_j e_j) - z(k)) / h_j`
//! with `h_j = 1e-7 * max(1, |k_j|)`, one extra simulation per variable and scenario; or
//! central (option `central_differences`) with `h_j = eps^(1/3) * max(1, |k_j|)`, two.
//! With fixed-step integration the responses are smooth in the gains and rounding is the
//! only noise, but it accumulates over the steps of a simulation to about 1e-14 of the
//! signal rather than machine epsilon; the forward step balances the truncation error
//! `h |z''| / 2` against the rounding error `2 * noise / h`, and 1e-7 is where the
//! measured error (against Richardson-extrapolated central differences, on the launcher)
//! is smallest, about 3e-7 of the sensitivity. Every simulation is independent and
//! deterministic, so serial and parallel runs give the same bits.

use super::envelope::{Violation, signal_at, signal_values};
use super::isolation::{Isolation, Workers};
use super::lti_evaluate::{LtiCheck, LtiCurve, LtiValue, ParameterStep};
use super::models::Models;
use super::problem::{Objective, ObjectiveKind, Problem, SignalRef};
use crate::controller::Controller;
use crate::fmu::{Fmu, Instance, VarType};
use crate::linearize::Linearization;
use crate::lti::LtiModel;
use crate::simulate::{Drive, Interface, run, simulate};
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Responses and constraint values at one design.
#[derive(Clone, Debug)]
pub struct Point {
    pub kappa: Vec<f64>,
    /// One closed-loop response per scenario.
    pub responses: Vec<Trajectory>,
    /// Per scenario, per envelope.
    pub violations: Vec<Vec<Violation>>,
    /// Per frequency-domain or stability constraint and plant variant.
    pub lti: Vec<LtiValue>,
    /// The objective: the soft violation `max(0, max over soft envelopes)`, or the
    /// problem's smooth objective if it has one.
    pub f: f64,
    /// Hard violation (signed), if there are hard envelopes; with a smooth objective, every
    /// envelope is a constraint here.
    pub g: Option<f64>,
    /// Whether `f` is a smooth objective rather than a violation.
    pub smooth: bool,
}

impl Point {
    /// The largest violation over all constraints (0 when all are met).
    pub fn max_violation(&self) -> f64 {
        let soft = if self.smooth { 0.0 } else { self.f };
        soft.max(self.g.unwrap_or(0.0)).max(0.0)
    }
}

/// One linear piece of the tangent model: `value + grad . h` approximates a violation.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    pub value: f64,
    pub grad: Vec<f64>,
    pub hard: bool,
}

/// The value of a response objective on its scenario's response.
pub fn objective_value(obj: &Objective, traj: &Trajectory) -> Result<f64, String> {
    let Objective::Response { signal, kind, .. } = obj else {
        return Err("not a response objective".into());
    };
    let (t, z) = signal_values(traj, signal)?;
    let n = z.len();
    Ok(match kind {
        ObjectiveKind::Final => z[n - 1],
        ObjectiveKind::IntegralSquare => (0..n.saturating_sub(1))
            .map(|k| 0.5 * (t[k + 1] - t[k]) * (z[k] * z[k] + z[k + 1] * z[k + 1]))
            .sum(),
    })
}

/// Responses at a design and at its perturbations.
pub struct Sensitivities {
    /// Perturbation of each design variable.
    pub steps: Vec<f64>,
    pub central: bool,
    /// One response per scenario at the design.
    pub nominal: Vec<Trajectory>,
    /// Per scenario, per variable (and per sign, + then -, if central).
    pub perturbed: Vec<Trajectory>,
}

impl Sensitivities {
    /// The response of scenario `s` with variable `j` perturbed by `+h_j` (or `-h_j`).
    fn perturbed(&self, s: usize, j: usize, minus: bool) -> &Trajectory {
        let q = self.steps.len();
        if self.central {
            &self.perturbed[s * 2 * q + 2 * j + minus as usize]
        } else {
            &self.perturbed[s * q + j]
        }
    }

    /// `d F / d kappa_j` of a functional `F` of the response of scenario `s`.
    pub fn derivative_of(
        &self,
        s: usize,
        j: usize,
        f: impl Fn(&Trajectory) -> Result<f64, String>,
    ) -> Result<f64, String> {
        let h = self.steps[j];
        Ok(if self.central {
            (f(self.perturbed(s, j, false))? - f(self.perturbed(s, j, true))?) / (2.0 * h)
        } else {
            (f(self.perturbed(s, j, false))? - f(&self.nominal[s])?) / h
        })
    }

    /// `d signal / d kappa_j` of scenario `s` at sample `k`.
    pub fn derivative_at(&self, s: usize, signal: &SignalRef, j: usize, k: usize) -> Result<f64, String> {
        let column = self.nominal[s]
            .index(&signal.column)
            .ok_or_else(|| format!("no signal '{}' in the closed-loop response", signal.column))?;
        self.derivative_of(s, j, |t| Ok(signal_at(t, column, signal.rate, k)))
    }

    /// `d signal / d kappa_j` on the grid of scenario `s`.
    pub fn derivative(&self, s: usize, signal: &SignalRef, j: usize) -> Result<Vec<f64>, String> {
        let n = self.nominal[s].len() - signal.rate as usize;
        (0..n).map(|k| self.derivative_at(s, signal, j, k)).collect()
    }
}

/// Simulates the problem's scenarios with any design.
pub struct Evaluator<'a> {
    problem: &'a Problem,
    fmu: &'a Fmu,
    /// Per scenario: runs on its variant's linearization instead of the FMU.
    linear: Vec<bool>,
    models: Models<'a>,
    /// One per frequency-domain or stability constraint and variant.
    lti: Vec<LtiCheck>,
    /// The output objective's terms: index among the linearization's outputs, weight.
    objective_output: Vec<(usize, f64)>,
    /// How the FMU is simulated.
    interface: Interface,
    pool: Mutex<Vec<Instance>>,
    /// Isolated mode: the FMU runs in these worker processes, never in this one.
    workers: Option<Arc<Workers>>,
    simulations: AtomicUsize,
}

impl<'a> Evaluator<'a> {
    /// Checks every name of the problem against the FMU; scenarios run on the FMU
    /// in-process (or on the linearization where the problem says so).
    pub fn new(problem: &'a Problem, fmu: &'a Fmu) -> Result<Self, String> {
        Self::build(problem, fmu, false, None)
    }

    /// The problem evaluated.
    pub fn problem(&self) -> &'a Problem {
        self.problem
    }

    /// Every scenario on the FMU's linearization (the linear design stage).
    pub fn linear(problem: &'a Problem, fmu: &'a Fmu) -> Result<Self, String> {
        Self::build(problem, fmu, true, None)
    }

    /// [`Evaluator::new`] (or [`Evaluator::linear`] if `linear`), with every FMU call
    /// made in worker processes if `isolation` is given.
    pub fn build(
        problem: &'a Problem,
        fmu: &'a Fmu,
        linear: bool,
        isolation: Option<Isolation>,
    ) -> Result<Self, String> {
        let mut ev = Self::plain(problem, fmu)?;
        if let Some(isolation) = isolation {
            let workers = Arc::new(Workers::new(isolation, problem, fmu));
            ev.models = Models::new(
                fmu,
                &problem.variants,
                &problem.frozen_states,
                Some(workers.clone()),
            );
            ev.workers = Some(workers);
        }
        if linear {
            ev.linear = vec![true; problem.scenarios.len()];
        }
        let c = &problem.controller;
        let file = fmu.path().display();
        let kappa0 = problem.space.get(c);
        for (i, k) in problem.lti.iter().enumerate() {
            for v in &k.variants {
                let model = ev.model(v, &kappa0)?;
                ev.lti.push(LtiCheck::new(k, i, v, model.linearization(), c)?);
            }
        }
        if let Some(Objective::Output { terms, variants }) = &problem.objective {
            let model = ev.model(&variants[0], &kappa0)?;
            let outputs = &model.linearization().outputs;
            for (name, weight) in terms {
                let index = outputs.iter().position(|o| o == name);
                let index = index.ok_or_else(|| format!("objective: '{name}' is not an output of {file}"))?;
                ev.objective_output.push((index, *weight));
            }
        }
        Ok(ev)
    }

    /// Simulations and linearizations only, in-process: what an isolated worker runs.
    pub(super) fn plain(problem: &'a Problem, fmu: &'a Fmu) -> Result<Self, String> {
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
        let interface = problem.interface.choose(md).map_err(|e| format!("{file}: {e}"))?;
        Ok(Evaluator {
            problem,
            fmu,
            interface,
            linear: problem.scenarios.iter().map(|s| s.linearized).collect(),
            models: Models::new(fmu, &problem.variants, &problem.frozen_states, None),
            lti: Vec::new(),
            objective_output: Vec::new(),
            pool: Mutex::new(Vec::new()),
            workers: None,
            simulations: AtomicUsize::new(0),
        })
    }

    /// The linearization of `variant` with the designed `parameters` (an isolated
    /// worker's answer).
    pub(super) fn linearization(
        &self,
        variant: &str,
        parameters: &[(&str, f64)],
    ) -> Result<Linearization, String> {
        if !self.problem.variants.contains_key(variant) {
            return Err(format!("no plant variant '{variant}'"));
        }
        Ok(self.models.get(variant, parameters)?.linearization().clone())
    }

    /// Worker processes started and lost (crashed, or killed after the timeout), in
    /// isolated mode.
    pub fn workers(&self) -> Option<(usize, usize)> {
        self.workers.as_ref().map(|w| w.counts())
    }

    /// The designed FMU parameters of `kappa`.
    fn parameters<'k>(&'k self, kappa: &'k [f64]) -> Vec<(&'k str, f64)> {
        self.problem.space.parameters(kappa).collect()
    }

    /// The linear model of `variant` at the parameters of `kappa`.
    fn model(&self, variant: &str, kappa: &[f64]) -> Result<Arc<LtiModel>, String> {
        self.models.get(variant, &self.parameters(kappa))
    }

    /// Simulations run so far.
    pub fn simulations(&self) -> usize {
        self.simulations.load(Ordering::Relaxed)
    }

    fn controller(&self, kappa: &[f64]) -> Controller {
        let mut c = self.problem.controller.clone();
        self.problem.space.set(&mut c, kappa);
        c
    }

    /// The closed-loop response of scenario `s` with design `kappa`.
    pub fn simulate(&self, s: usize, kappa: &[f64]) -> Result<Trajectory, String> {
        let scenario = &self.problem.scenarios[s];
        let controller = self.controller(kappa);
        let md = self.fmu.description();
        let drive = Drive {
            inputs: scenario.inputs.clone(),
            controller: Some((&controller, scenario.references.clone())),
            ..Drive::default()
        };
        let parameters = self.parameters(kappa);
        if self.linear[s] {
            let model = self.models.get(&scenario.variant, &parameters)?;
            let mut plant = model.plant();
            self.simulations.fetch_add(1, Ordering::Relaxed);
            return run(&mut plant, md, &scenario.setup, &drive)
                .map_err(|f| format!("scenario '{}' (linear): {}", scenario.name, f.error));
        }
        if let Some(workers) = &self.workers {
            self.simulations.fetch_add(1, Ordering::Relaxed);
            return workers.simulate(s, &scenario.name, kappa);
        }
        let mut setup = scenario.setup.clone();
        if !parameters.is_empty() {
            setup.start_values = self.models.start_values(&scenario.variant, &parameters);
        }
        let taken = self.pool.lock().unwrap_or_else(|e| e.into_inner()).pop();
        let (mut inst, fresh) = match taken {
            Some(i) => (i, false),
            None => (
                self.fmu
                    .instantiate(self.interface.kind(), "design")
                    .map_err(|e| e.to_string())?,
                true,
            ),
        };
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
        self.simulations.fetch_add(1, Ordering::Relaxed);
        self.pool.lock().unwrap_or_else(|e| e.into_inner()).push(inst);
        result.map_err(|e| format!("scenario '{}': {e}", scenario.name))
    }

    /// The smooth objective at `kappa` (from the responses, or the output objective),
    /// divided by the problem's objective scale.
    fn objective(&self, kappa: &[f64], responses: &[Trajectory]) -> Result<Option<f64>, String> {
        let scale = self.problem.objective_scale;
        Ok(match &self.problem.objective {
            None => None,
            Some(obj @ Objective::Response { scenario, .. }) => {
                Some(objective_value(obj, &responses[*scenario])? / scale)
            }
            Some(Objective::Output { variants, .. }) => {
                let mut worst = f64::NEG_INFINITY;
                for v in variants {
                    worst = worst.max(self.output_objective(v, kappa)?);
                }
                Some(worst / scale)
            }
        })
    }

    /// The weighted outputs of the output objective in `variant` at `kappa` (unscaled).
    pub fn output_objective(&self, variant: &str, kappa: &[f64]) -> Result<f64, String> {
        let y0 = self.model(variant, kappa)?.linearization().y0.clone();
        Ok(self.objective_output.iter().map(|&(i, w)| w * y0[i]).sum())
    }

    fn point(&self, kappa: &[f64], responses: Vec<Trajectory>) -> Result<Point, String> {
        let mut violations = Vec::new();
        let (mut f, mut g) = (0.0f64, None::<f64>);
        let smooth = self.problem.objective.is_some();
        for (s, traj) in self.problem.scenarios.iter().zip(&responses) {
            let mut vs = Vec::new();
            for e in &s.envelopes {
                let (times, z) = signal_values(traj, &e.signal)?;
                let v = Violation::new(e, &times, &z);
                let worst = v.worst().0;
                if e.hard || smooth {
                    g = Some(g.map_or(worst, |g| g.max(worst)));
                } else {
                    f = f.max(worst);
                }
                vs.push(v);
            }
            violations.push(vs);
        }
        let lti = self.lti_values(kappa)?;
        for v in &lti {
            if v.hard {
                g = Some(g.map_or(v.violation, |g| g.max(v.violation)));
            } else {
                f = f.max(v.violation);
            }
        }
        if let Some(value) = self.objective(kappa, &responses)? {
            f = value;
        }
        if f.is_nan() || g.is_some_and(f64::is_nan) {
            return Err("a constrained signal, a frequency-domain measure or the objective is NaN".into());
        }
        Ok(Point {
            kappa: kappa.to_vec(),
            responses,
            violations,
            lti,
            f,
            g,
            smooth,
        })
    }

    /// Whether the constraint goes into `g` (hard, or every constraint with a smooth objective).
    fn lti_hard(&self, check: &LtiCheck) -> bool {
        self.problem.lti[check.constraint].hard || self.problem.objective.is_some()
    }

    /// The frequency-domain and stability constraints at `kappa`.
    fn lti_values(&self, kappa: &[f64]) -> Result<Vec<LtiValue>, String> {
        let c = self.controller(kappa);
        self.lti
            .par_iter()
            .map(|chk| {
                let model = self.model(&chk.variant, kappa)?;
                chk.value(
                    &self.problem.lti[chk.constraint],
                    &c,
                    model.linearization(),
                    self.lti_hard(chk),
                )
            })
            .collect()
    }

    /// Central-difference steps and directions for the designed FMU parameters:
    /// `(index in kappa, kappa + h e_j, kappa - h e_j, 2 h)`, with `h = eps^(1/3) max(1, |p|)`,
    /// one-sided where a bound is closer than `h` (each perturbed design is linearized
    /// again).
    fn parameter_steps(&self, kappa: &[f64]) -> Vec<(usize, Vec<f64>, Vec<f64>, f64)> {
        self.problem
            .space
            .vars
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_parameter())
            .map(|(j, v)| {
                let h = f64::EPSILON.cbrt() * kappa[j].abs().max(1.0);
                // One-sided at a bound: the FMU may refuse values outside it.
                let up = (kappa[j] + h).min(v.upper);
                let down = (kappa[j] - h).max(v.lower);
                let (mut plus, mut minus) = (kappa.to_vec(), kappa.to_vec());
                plus[j] = up;
                minus[j] = down;
                (j, plus, minus, up - down)
            })
            .collect()
    }

    /// The tangent pieces of every frequency-domain or stability constraint at `kappa`, in
    /// the order of [`Point::lti`]: analytic gradients for the gains, and for designed FMU
    /// parameters the same matrix gradients along the central difference of the
    /// linearized closed loop (see [`LtiCheck::pieces`]).
    pub fn lti_pieces(&self, kappa: &[f64]) -> Result<Vec<Vec<Piece>>, String> {
        let c = self.controller(kappa);
        let steps = self.parameter_steps(kappa);
        // Every perturbed linearization once, in parallel, before the checks share them.
        let mut variants: Vec<&str> = self.lti.iter().map(|chk| chk.variant.as_str()).collect();
        variants.sort_unstable();
        variants.dedup();
        let perturbed = variants
            .par_iter()
            .flat_map_iter(|&v| steps.iter().map(move |s| (v, s)))
            .map(|(v, (_, plus, minus, _))| Ok((v, self.model(v, plus)?, self.model(v, minus)?)))
            .collect::<Result<Vec<_>, String>>()?;
        self.lti
            .par_iter()
            .map(|chk| {
                let k = &self.problem.lti[chk.constraint];
                let model = self.model(&chk.variant, kappa)?;
                let mine = perturbed
                    .iter()
                    .filter(|(v, _, _)| *v == chk.variant)
                    .zip(&steps)
                    .map(|((_, plus, minus), (j, _, _, width))| ParameterStep {
                        index: *j,
                        plus: plus.linearization(),
                        minus: minus.linearization(),
                        width: *width,
                    })
                    .collect::<Vec<_>>();
                chk.pieces(
                    k,
                    &c,
                    model.linearization(),
                    &mine,
                    &self.problem.space,
                    &self.problem.options,
                    self.lti_hard(chk),
                )
            })
            .collect()
    }

    /// What the report plots for every frequency-domain or stability constraint at `kappa`,
    /// as `(constraint name, variant, curve)`.
    pub fn lti_curves(&self, kappa: &[f64]) -> Result<Vec<(String, String, LtiCurve)>, String> {
        let c = self.controller(kappa);
        self.lti
            .iter()
            .map(|chk| {
                let k = &self.problem.lti[chk.constraint];
                let model = self.model(&chk.variant, kappa)?;
                Ok((
                    k.name.clone(),
                    chk.variant.clone(),
                    chk.curve(k, &c, model.linearization(), &self.problem.options)?,
                ))
            })
            .collect()
    }

    /// Responses and constraint values of every scenario at `kappa`.
    pub fn evaluate(&self, kappa: &[f64]) -> Result<Point, String> {
        let n = self.problem.scenarios.len();
        let responses = (0..n)
            .into_par_iter()
            .map(|s| self.simulate(s, kappa))
            .collect::<Result<Vec<_>, _>>()?;
        self.point(kappa, responses)
    }

    fn step(&self, x: f64) -> f64 {
        let base = if self.problem.options.central_differences {
            f64::EPSILON.cbrt()
        } else {
            1e-7
        };
        base * x.abs().max(1.0)
    }

    /// The responses at `kappa` and their finite-difference sensitivities: runs
    /// `scenarios * (1 + q)` simulations (forward differences) or `scenarios * (1 + 2q)`
    /// (central), in parallel, in a fixed job order.
    pub fn sensitivities(&self, kappa: &[f64]) -> Result<Sensitivities, String> {
        let (ns, q) = (self.problem.scenarios.len(), kappa.len());
        let central = self.problem.options.central_differences;
        let signs: &[f64] = if central { &[1.0, -1.0] } else { &[1.0] };
        let mut jobs: Vec<(usize, Option<(usize, f64)>)> = (0..ns).map(|s| (s, None)).collect();
        for s in 0..ns {
            for j in 0..q {
                for &sign in signs {
                    jobs.push((s, Some((j, sign))));
                }
            }
        }
        let results = jobs
            .par_iter()
            .map(|&(s, pert)| {
                let mut k = kappa.to_vec();
                if let Some((j, sign)) = pert {
                    k[j] += sign * self.step(kappa[j]);
                }
                self.simulate(s, &k)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut results = results.into_iter();
        let nominal: Vec<Trajectory> = results.by_ref().take(ns).collect();
        Ok(Sensitivities {
            steps: kappa.iter().map(|&k| self.step(k)).collect(),
            central,
            nominal,
            perturbed: results.collect(),
        })
    }

    /// The point at `kappa` with the tangent pieces of every envelope: for each selected
    /// sample (see [`Violation::samples`]), its violation and gradient; then those of the
    /// frequency-domain and stability constraints and of the objective.
    pub fn linearize(&self, kappa: &[f64]) -> Result<(Point, Vec<Piece>), String> {
        let sens = self.sensitivities(kappa)?;
        let point = self.point(kappa, sens.nominal.clone())?;
        let k = self.problem.options.samples_per_envelope;
        let mut pieces = Vec::new();
        for (s, scenario) in self.problem.scenarios.iter().enumerate() {
            for (e, env) in scenario.envelopes.iter().enumerate() {
                let v = &point.violations[s][e];
                for i in v.samples(k) {
                    let grad = (0..kappa.len())
                        .map(|j| Ok(v.side[i] * sens.derivative_at(s, &env.signal, j, i)?))
                        .collect::<Result<Vec<_>, String>>()?;
                    pieces.push(Piece {
                        value: v.psi[i],
                        grad,
                        hard: env.hard || point.smooth,
                    });
                }
            }
        }
        pieces.extend(self.lti_pieces(kappa)?.into_iter().flatten());
        let grad = match &self.problem.objective {
            None => None,
            Some(obj @ Objective::Response { scenario, .. }) => Some(
                (0..kappa.len())
                    .map(|j| {
                        let d = sens.derivative_of(*scenario, j, |t| objective_value(obj, t))?;
                        Ok(d / self.problem.objective_scale)
                    })
                    .collect::<Result<Vec<_>, String>>()?,
            ),
            Some(Objective::Output { variants, .. }) => {
                // One piece per variant (the objective is their largest value). Gains do
                // not move an operating-point output; parameters do (each perturbed design
                // linearized again, in parallel).
                let scale = self.problem.objective_scale;
                let steps = self.parameter_steps(kappa);
                let jobs: Vec<(usize, usize)> = (0..variants.len())
                    .flat_map(|v| (0..steps.len()).map(move |k| (v, k)))
                    .collect();
                let slopes = jobs
                    .into_par_iter()
                    .map(|(v, k)| {
                        let (j, plus, minus, width) = &steps[k];
                        let at = |k: &[f64]| self.output_objective(&variants[v], k).map(|y| y / scale);
                        Ok((v, *j, (at(plus)? - at(minus)?) / width))
                    })
                    .collect::<Result<Vec<_>, String>>()?;
                for (v, name) in variants.iter().enumerate() {
                    let mut grad = vec![0.0; kappa.len()];
                    for &(_, j, slope) in slopes.iter().filter(|(w, _, _)| *w == v) {
                        grad[j] = slope;
                    }
                    pieces.push(Piece {
                        value: self.output_objective(name, kappa)? / scale,
                        grad,
                        hard: false,
                    });
                }
                None
            }
        };
        if let Some(grad) = grad {
            pieces.push(Piece {
                value: point.f,
                grad,
                hard: false,
            });
        }
        Ok((point, pieces))
    }
}
