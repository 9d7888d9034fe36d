//! The [`Evaluator`]: a problem's scenarios simulated in closed loop on an FMU at any
//! design, their trajectory sensitivities, and the frequency-domain constraints on the
//! linearized plant variants.

use super::envelope::{Violation, signal_values};
use super::error::EvalError;
use super::gain_sensitivity::LoopPlan;
use super::lti_evaluate::{LtiCheck, LtiCurve, LtiValue, ParameterStep};
use super::models::Models;
use super::point::{Point, Sensitivities, objective_value};
use super::runner::{InProcess, Job, Runner};
use crate::design::problem::{Objective, Problem};
use crate::design::solver::function::{DesignFunction, Piece};
use crate::drive::Drive;
use crate::fmu::Fmu;
use crate::lti::LtiModel;
use crate::simulate::{column_names, run, sample_every};
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Simulates the problem's scenarios with any design: the FMU's [`DesignFunction`].
pub struct Evaluator<'a> {
    problem: &'a Problem,
    fmu: &'a Fmu,
    /// Per scenario: runs on its variant's linearization instead of the FMU.
    linear: Vec<bool>,
    /// Where the FMU's simulations and linearizations run.
    runner: Arc<dyn Runner + 'a>,
    models: Models<'a>,
    /// One per frequency-domain or stability constraint and variant.
    lti: Vec<LtiCheck>,
    /// The output objective's terms: index among the linearization's outputs, weight.
    objective_output: Vec<(usize, f64)>,
    simulations: AtomicUsize,
}

impl<'a> Evaluator<'a> {
    /// Checks every name of the problem against the FMU; scenarios run on the FMU
    /// in-process (or on the linearization where the problem says so).
    pub fn new(problem: &'a Problem, fmu: &'a Fmu) -> Result<Self, EvalError> {
        Self::with_runner(problem, fmu, false, Arc::new(InProcess::new(problem, fmu)?))
    }

    /// The problem evaluated.
    pub fn problem(&self) -> &'a Problem {
        self.problem
    }

    /// Every scenario on the FMU's linearization (the linear design stage).
    pub fn linear(problem: &'a Problem, fmu: &'a Fmu) -> Result<Self, EvalError> {
        Self::with_runner(problem, fmu, true, Arc::new(InProcess::new(problem, fmu)?))
    }

    /// The evaluator whose FMU work runs on `runner` (which has checked the problem's
    /// names against the FMU).
    pub fn with_runner(
        problem: &'a Problem,
        fmu: &'a Fmu,
        linear: bool,
        runner: Arc<dyn Runner + 'a>,
    ) -> Result<Self, EvalError> {
        let mut ev = Evaluator {
            problem,
            fmu,
            linear: (problem.scenarios.iter())
                .map(|s| linear || s.linearized)
                .collect(),
            models: Models::new(fmu, runner.clone()),
            runner,
            lti: Vec::new(),
            objective_output: Vec::new(),
            simulations: AtomicUsize::new(0),
        };
        let c = &problem.controller;
        let file = fmu.path().display();
        let kappa0 = problem.space.get(c);
        for (i, k) in problem.lti.iter().enumerate() {
            for v in &k.variants {
                let model = ev.model(v, &kappa0)?;
                ev.lti
                    .push(LtiCheck::new(k, i, v, model.linearization(), c).map_err(EvalError::Setup)?);
            }
        }
        if let Some(Objective::Output { terms, variants }) = &problem.objective {
            let model = ev.model(&variants[0], &kappa0)?;
            let outputs = &model.linearization().outputs;
            for (name, weight) in terms {
                let index = outputs.iter().position(|o| o == name);
                let index = index.ok_or_else(|| {
                    EvalError::Setup(format!("objective: '{name}' is not an output of {file}"))
                })?;
                ev.objective_output.push((index, *weight));
            }
        }
        Ok(ev)
    }

    /// Worker processes started and lost (crashed, or killed after the timeout), in
    /// isolated mode.
    pub fn workers(&self) -> Option<(usize, usize)> {
        self.runner.workers()
    }

    /// The designed FMU parameters of `kappa`.
    fn parameters<'k>(&'k self, kappa: &'k [f64]) -> Vec<(&'k str, f64)> {
        self.problem.space.parameters(kappa).collect()
    }

    /// The linear model of `variant` at the parameters of `kappa`.
    fn model(&self, variant: &str, kappa: &[f64]) -> Result<Arc<LtiModel>, EvalError> {
        self.models.get(variant, &self.parameters(kappa))
    }

    /// Simulations run so far.
    pub fn simulations(&self) -> usize {
        self.simulations.load(Ordering::Relaxed)
    }

    /// The closed-loop response of scenario `s` with design `kappa`.
    pub fn simulate(&self, s: usize, kappa: &[f64]) -> Result<Trajectory, EvalError> {
        let mut one = self.responses(vec![(s, kappa.to_vec())])?;
        Ok(one.pop().expect("one response"))
    }

    /// The response of scenario `s` on its variant's linearization, with design `kappa`.
    fn simulate_linear(&self, s: usize, kappa: &[f64]) -> Result<Trajectory, EvalError> {
        let scenario = &self.problem.scenarios[s];
        let controller = self.problem.controller_at(kappa);
        let drive = Drive {
            inputs: scenario.inputs.clone(),
            controller: Some((&controller, scenario.references.clone())),
            ..Drive::default()
        };
        let model = self.model(&scenario.variant, kappa)?;
        let mut plant = model.plant();
        run(&mut plant, self.fmu.description(), &scenario.setup, &drive)
            .map_err(|f| EvalError::Job(format!("scenario '{}' (linear): {}", scenario.name, f.error)))
    }

    /// The closed-loop responses of `jobs` (scenario, design), in job order: the FMU's
    /// in one batch on the runner, the linearized ones here beside it. The first error
    /// in job order is the error.
    fn responses(&self, jobs: Vec<(usize, Vec<f64>)>) -> Result<Vec<Trajectory>, EvalError> {
        self.simulations.fetch_add(jobs.len(), Ordering::Relaxed);
        let (linear, fmu): (Vec<usize>, Vec<usize>) = (0..jobs.len()).partition(|&i| self.linear[jobs[i].0]);
        let batch: Vec<Job> = (fmu.iter())
            .map(|&i| Job::Simulate {
                scenario: jobs[i].0,
                kappa: jobs[i].1.clone(),
            })
            .collect();
        let on_linear = || {
            (linear.par_iter())
                .map(|&i| self.simulate_linear(jobs[i].0, &jobs[i].1))
                .collect::<Vec<_>>()
        };
        let (on_fmu, on_linear) = match (batch.is_empty(), linear.is_empty()) {
            (false, false) => rayon::join(|| self.runner.run(&batch), on_linear),
            (false, true) => (self.runner.run(&batch), Vec::new()),
            _ => (Vec::new(), on_linear()),
        };
        let mut out: Vec<Option<Result<Trajectory, EvalError>>> = (0..jobs.len()).map(|_| None).collect();
        for (&i, r) in fmu.iter().zip(on_fmu) {
            out[i] = Some(r.and_then(|done| done.trajectory()));
        }
        for (&i, r) in linear.iter().zip(on_linear) {
            out[i] = Some(r);
        }
        out.into_iter().map(|r| r.expect("every job ran")).collect()
    }

    /// The smooth objective at `kappa` (from the responses, or the output objective),
    /// divided by the problem's objective scale.
    fn objective(&self, kappa: &[f64], responses: &[Trajectory]) -> Result<Option<f64>, EvalError> {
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
    pub fn output_objective(&self, variant: &str, kappa: &[f64]) -> Result<f64, EvalError> {
        let y0 = self.model(variant, kappa)?.linearization().y0.clone();
        Ok(self.objective_output.iter().map(|&(i, w)| w * y0[i]).sum())
    }

    fn point(&self, kappa: &[f64], responses: Vec<Trajectory>) -> Result<Point, EvalError> {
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
            return Err(EvalError::Measure(
                "a constrained signal, a frequency-domain measure or the objective is NaN".into(),
            ));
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
    fn lti_values(&self, kappa: &[f64]) -> Result<Vec<LtiValue>, EvalError> {
        let c = self.problem.controller_at(kappa);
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
                .map_err(EvalError::Measure)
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
    pub fn lti_pieces(&self, kappa: &[f64]) -> Result<Vec<Vec<Piece>>, EvalError> {
        let c = self.problem.controller_at(kappa);
        let steps = self.parameter_steps(kappa);
        // Every perturbed linearization once, in parallel, before the checks share them.
        let mut variants: Vec<&str> = self.lti.iter().map(|chk| chk.variant.as_str()).collect();
        variants.sort_unstable();
        variants.dedup();
        let pairs: Vec<_> = variants
            .iter()
            .flat_map(|&v| steps.iter().map(move |s| (v, s)))
            .collect();
        let perturbed = pairs
            .par_iter()
            .map(|&(v, (_, plus, minus, _))| {
                let (plus, minus) = rayon::join(|| self.model(v, plus), || self.model(v, minus));
                Ok((v, plus?, minus?))
            })
            .collect::<Result<Vec<_>, EvalError>>()?;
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
                .map_err(EvalError::Measure)
            })
            .collect()
    }

    /// What the report plots for every frequency-domain or stability constraint at `kappa`,
    /// as `(constraint name, variant, curve)`.
    pub fn lti_curves(&self, kappa: &[f64]) -> Result<Vec<(String, String, LtiCurve)>, EvalError> {
        let c = self.problem.controller_at(kappa);
        self.lti
            .iter()
            .map(|chk| {
                let k = &self.problem.lti[chk.constraint];
                let model = self.model(&chk.variant, kappa)?;
                Ok((
                    k.name.clone(),
                    chk.variant.clone(),
                    chk.curve(k, &c, model.linearization(), &self.problem.options)
                        .map_err(EvalError::Measure)?,
                ))
            })
            .collect()
    }

    /// Responses and constraint values of every scenario at `kappa`.
    pub fn evaluate(&self, kappa: &[f64]) -> Result<Point, EvalError> {
        let n = self.problem.scenarios.len();
        let responses = self.responses((0..n).map(|s| (s, kappa.to_vec())).collect())?;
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

    /// The plan of exact gain sensitivities for scenario `s`, if it runs on a
    /// linearization and every column it reads is one the linear loop carries.
    fn loop_plan(&self, s: usize, kappa: &[f64]) -> Result<Option<LoopPlan>, EvalError> {
        if !self.linear[s] {
            return Ok(None);
        }
        let scenario = &self.problem.scenarios[s];
        let c = &self.problem.controller;
        let drive = Drive {
            controller: Some((c, Vec::new())),
            ..Drive::default()
        };
        let names = column_names(self.fmu.description(), &drive);
        let mut wanted: Vec<&str> = scenario
            .envelopes
            .iter()
            .map(|e| e.signal.column.as_str())
            .collect();
        if let Some(Objective::Response {
            scenario: o, signal, ..
        }) = &self.problem.objective
            && *o == s
        {
            wanted.push(&signal.column);
        }
        let Some(wanted) = (wanted.iter())
            .map(|w| names.iter().position(|n| n == w))
            .collect::<Option<Vec<usize>>>()
        else {
            return Ok(None);
        };
        let model = self.model(&scenario.variant, kappa)?;
        Ok(LoopPlan::new(model.linearization(), c, &names, &wanted))
    }

    /// The responses at `kappa` and their sensitivities: exact for the gains of a
    /// scenario on a linearization ([`LoopPlan`]), and otherwise finite differences, one
    /// simulation per variable and scenario (forward) or two (central), all in one batch
    /// in a fixed job order.
    pub fn sensitivities(&self, kappa: &[f64]) -> Result<Sensitivities, EvalError> {
        self.sensitivities_from(kappa, None)
    }

    /// [`Evaluator::sensitivities`], with the responses at `kappa` given (`nominal`) or
    /// simulated in the batch.
    fn sensitivities_from(
        &self,
        kappa: &[f64],
        nominal: Option<Vec<Trajectory>>,
    ) -> Result<Sensitivities, EvalError> {
        let (ns, q) = (self.problem.scenarios.len(), kappa.len());
        let central = self.problem.options.central_differences;
        let signs: &[f64] = if central { &[1.0, -1.0] } else { &[1.0] };
        let plans = (0..ns)
            .map(|s| self.loop_plan(s, kappa))
            .collect::<Result<Vec<_>, _>>()?;
        let is_gain = |j: usize| !self.problem.space.vars[j].is_parameter();
        let differenced = |s: usize, j: usize| plans[s].is_none() || !is_gain(j);
        let mut jobs: Vec<(usize, Vec<f64>)> = match nominal {
            Some(_) => Vec::new(),
            None => (0..ns).map(|s| (s, kappa.to_vec())).collect(),
        };
        for s in 0..ns {
            for j in (0..q).filter(|&j| differenced(s, j)) {
                for &sign in signs {
                    let mut k = kappa.to_vec();
                    k[j] += sign * self.step(kappa[j]);
                    jobs.push((s, k));
                }
            }
        }
        let mut results = self.responses(jobs)?.into_iter();
        let nominal: Vec<Trajectory> = match nominal {
            Some(n) => n,
            None => results.by_ref().take(ns).collect(),
        };
        let perturbed = (0..ns)
            .map(|s| {
                (0..q)
                    .map(|j| match differenced(s, j) {
                        true => results.by_ref().take(signs.len()).collect(),
                        false => Vec::new(),
                    })
                    .collect()
            })
            .collect();
        let c = self.problem.controller_at(kappa);
        let exact = (plans.par_iter().enumerate())
            .map(|(s, plan)| {
                let Some(plan) = plan else { return Ok(None) };
                let scenario = &self.problem.scenarios[s];
                let model = self.model(&scenario.variant, kappa)?;
                let every = sample_every(&c, &nominal[s].time, &self.fmu.path().display().to_string())
                    .map_err(|e| EvalError::Job(format!("scenario '{}' (linear): {e}", scenario.name)))?;
                Ok(Some(plan.run(
                    &model,
                    &c,
                    &self.problem.space,
                    &nominal[s],
                    every,
                )))
            })
            .collect::<Result<Vec<_>, EvalError>>()?;
        Ok(Sensitivities {
            steps: kappa.iter().map(|&k| self.step(k)).collect(),
            central,
            nominal,
            perturbed,
            exact,
        })
    }

    /// The point at `kappa` with the tangent pieces of every envelope: for each selected
    /// sample (see [`Violation::samples`]), its violation and gradient; then those of the
    /// frequency-domain and stability constraints and of the objective.
    pub fn linearize(&self, kappa: &[f64]) -> Result<(Point, Vec<Piece>), EvalError> {
        self.linearized(kappa, None)
    }

    /// [`Evaluator::linearize`] at an evaluated design (`point`, with its responses and
    /// frequency-domain values), or at `kappa` evaluated in the sensitivities' batch.
    fn linearized(&self, kappa: &[f64], point: Option<Point>) -> Result<(Point, Vec<Piece>), EvalError> {
        let (sens, point) = match point {
            Some(point) => (
                self.sensitivities_from(kappa, Some(point.responses.clone()))?,
                point,
            ),
            None => {
                let sens = self.sensitivities_from(kappa, None)?;
                let point = self.point(kappa, sens.nominal.clone())?;
                (sens, point)
            }
        };
        let k = self.problem.options.samples_per_envelope;
        let mut pieces = Vec::new();
        for (s, scenario) in self.problem.scenarios.iter().enumerate() {
            for (e, env) in scenario.envelopes.iter().enumerate() {
                let v = &point.violations[s][e];
                for i in v.samples(k) {
                    let grad = (0..kappa.len())
                        .map(|j| Ok(v.side[i] * sens.derivative_at(s, &env.signal, j, i)?))
                        .collect::<Result<Vec<_>, EvalError>>()?;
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
                        let d = sens.objective_derivative(*scenario, j, obj)?;
                        Ok(d / self.problem.objective_scale)
                    })
                    .collect::<Result<Vec<_>, EvalError>>()?,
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
                    .collect::<Result<Vec<_>, EvalError>>()?;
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

impl DesignFunction for Evaluator<'_> {
    type Point = Point;
    type Error = EvalError;

    fn evaluate(&self, kappa: &[f64]) -> Result<Point, EvalError> {
        Evaluator::evaluate(self, kappa)
    }

    fn linearize(&self, kappa: &[f64]) -> Result<(Point, Vec<Piece>), EvalError> {
        Evaluator::linearize(self, kappa)
    }

    /// Reuses the point's responses and frequency-domain values: only the perturbed
    /// simulations and the tangent pieces are new.
    fn linearize_at(&self, point: Point) -> Result<(Point, Vec<Piece>), EvalError> {
        let kappa = point.kappa.clone();
        self.linearized(&kappa, Some(point))
    }

    fn simulations(&self) -> usize {
        Evaluator::simulations(self)
    }
}
