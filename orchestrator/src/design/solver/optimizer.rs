//! Algorithm 1 of seed 002: the nonsmooth descent on the progress function
//!
//! ```text
//! F(k+, k) = max{ f(k+) - f(k) - mu g(k)+ ,  g(k+) - g(k)+ }
//! ```
//!
//! (phase I while the hard constraints are violated, phase II after), with search
//! directions from the tangent program and an Armijo backtracking line search.
//!
//! Trust rule for the quadratic weight `delta`: a step accepted at the full length halves
//! `delta` (down to 1e-8), so the next tangent step may be longer; a step accepted only
//! after backtracking to `xi` multiplies it by `1 / xi` (up to 1e8); a line search that
//! fails, or a tangent program the QP solver cannot solve, multiplies it by 10 and solves
//! the tangent program again (at most 6 times). With `trust = "ratio"`, a full step that
//! makes at least 3/4 of the predicted progress divides `delta` by 10 instead of 2; with
//! `initial_step`, a new run first lowers `delta` until its first step has that length
//! relative to the design (tangent programs only, no evaluation). The default,
//! `trust = "auto"`, is both for a violation objective and the plain halving for a smooth
//! one ([`Options::trust_rule`]).

use super::bfgs::update_bfgs;
use super::error::SolverError;
use super::feasible_set::FeasibleSet;
use super::function::{DesignFunction, Evaluated};
use super::solution::{Checkpoint, Outcome, Record, Status, Timing, TrialFailure};
use super::tangent::{model_rows, solve};
use crate::design::settings::{Metric, OBJECTIVE_WINDOW, Options, Trust};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Progress function `F(new, old)`.
pub fn progress(new_f: f64, new_g: Option<f64>, old: &impl Evaluated, mu: f64) -> f64 {
    let g_plus = old.g().unwrap_or(0.0).max(0.0);
    let objective = new_f - old.f() - mu * g_plus;
    match new_g {
        Some(g) => objective.max(g - g_plus),
        None => objective,
    }
}

/// The weight at which the first tangent step, `length(delta)` long, is about `target`
/// long: lowered from `delta` (the step is about inversely proportional to it while the
/// quadratic term binds) until the step is at least half the target or stops growing.
fn initial_delta(mut delta: f64, target: f64, length: impl Fn(f64) -> f64) -> f64 {
    let mut step = length(delta);
    for _ in 0..10 {
        if !(step > 0.0 && step < 0.5 * target) {
            break;
        }
        let lower = (delta * step / target).max(1e-8);
        let longer = length(lower);
        if longer < 1.1 * step {
            break;
        }
        (delta, step) = (lower, longer);
    }
    delta
}

/// Whether the last [`OBJECTIVE_WINDOW`] iterations were feasible and lowered the
/// objective by less than `tolerance * (1 + |f|)` in all.
fn stalled(history: &[Record], tolerance: f64) -> bool {
    let Some(first) = history.len().checked_sub(OBJECTIVE_WINDOW + 1) else {
        return false;
    };
    let window = &history[first..];
    let (start, end) = (&window[0], &window[OBJECTIVE_WINDOW]);
    window.iter().all(|r| r.max_violation == 0.0) && start.f - end.f < tolerance * (1.0 + end.f.abs())
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Algorithm 1 with its settings, over a feasible set of designs: the bounds, linear rows
/// and L1 budgets that hold exactly at every iterate.
pub struct Optimizer<'o> {
    pub options: &'o Options,
    pub set: FeasibleSet,
}

impl Optimizer<'_> {
    /// Runs Algorithm 1 on `ev` from `from` (its history empty for a new run). `initial`
    /// is the problem's start design, evaluated for reports. `observe` sees every
    /// accepted iterate with the state to resume from; `stop` ends the run after the
    /// current iteration.
    pub fn run<F: DesignFunction>(
        &self,
        ev: &F,
        initial: &[f64],
        from: Checkpoint,
        stop: &AtomicBool,
        observe: impl FnMut(&Record, &F::Point, Checkpoint),
    ) -> Result<Outcome<F::Point>, SolverError<F::Error>> {
        run(ev, initial, from, self.options, &self.set, stop, observe)
    }
}

fn run<F: DesignFunction>(
    ev: &F,
    initial: &[f64],
    from: Checkpoint,
    o: &Options,
    set: &FeasibleSet,
    stop: &AtomicBool,
    mut observe: impl FnMut(&Record, &F::Point, Checkpoint),
) -> Result<Outcome<F::Point>, SolverError<F::Error>> {
    let (lower, upper) = (&set.lower, &set.upper);
    let start = Instant::now();
    let time_offset = from.history.last().map_or(0.0, |r| r.time_s);
    let sim_offset = from.history.last().map_or(0, |r| r.simulations);
    let q = initial.len();
    let mut delta = from.delta;
    let (mut sim_s, mut qp_s) = (0.0, 0.0);
    let timed = |acc: &mut f64, t: Instant| *acc += t.elapsed().as_secs_f64();
    // The linear constraints and L1 budgets hold at every iterate: project a start
    // outside them.
    let mut from = from;
    if set.worst(&from.kappa).is_some_and(|(v, _)| v > 0.0) {
        from.kappa = set.project(&from.kappa)?;
    }
    let t = Instant::now();
    let (mut point, mut pieces) = ev.linearize(&from.kappa).map_err(SolverError::Function)?;
    let initial = if from.kappa == initial {
        point.clone()
    } else {
        ev.evaluate(initial).map_err(SolverError::Function)?
    };
    timed(&mut sim_s, t);
    let record = |it: usize, p: &F::Point, step: f64, xi: f64, delta: f64| Record {
        iteration: it,
        f: p.f(),
        g: p.g(),
        max_violation: p.max_violation(),
        step_norm: step,
        xi,
        delta,
        simulations: sim_offset + ev.simulations(),
        time_s: time_offset + start.elapsed().as_secs_f64(),
    };
    let mut it = from.iteration;
    let mut history = from.history;
    if history.is_empty() {
        history.push(record(0, &point, 0.0, 0.0, delta));
    }
    let mut metric = if o.metric == Metric::Bfgs && from.metric.len() != q * q {
        vec![0.0; q * q]
    } else {
        from.metric
    };
    let mut failures = from.failures;
    let state = |it: usize,
                 p: &F::Point,
                 delta: f64,
                 history: &[Record],
                 metric: &[f64],
                 failures: &[TrialFailure]| {
        Checkpoint {
            iteration: it,
            kappa: p.kappa().to_vec(),
            delta,
            history: history.to_vec(),
            metric: metric.to_vec(),
            failures: failures.to_vec(),
        }
    };
    let last = history.last().expect("history has its first row").clone();
    observe(
        &last,
        &point,
        state(it, &point, delta, &history, &metric, &failures),
    );
    let mut status = Status::MaxIterations;
    let (trust, initial_step) = o.trust_rule(point.smooth());
    while it < o.max_iterations {
        if point.max_violation() == 0.0 && !point.smooth() {
            status = Status::Solved;
            break;
        }
        if stop.load(Ordering::Relaxed) {
            status = Status::Interrupted;
            break;
        }
        let rows = model_rows(&pieces, point.f(), point.g(), o.mu, q, point.smooth());
        let lo: Vec<f64> = lower.iter().zip(point.kappa()).map(|(l, k)| l - k).collect();
        let hi: Vec<f64> = upper.iter().zip(point.kappa()).map(|(u, k)| u - k).collect();
        let constraints = set.step_constraints(point.kappa(), &vec![1.0; q]);
        if let Some(fraction) = initial_step.filter(|_| it == 0) {
            let length = |delta: f64| {
                let solved = solve(&rows, delta, &metric, &lo, &hi, &constraints);
                solved.map_or(0.0, |t| norm(&t.h))
            };
            delta = initial_delta(delta, fraction * (1.0 + norm(point.kappa())), length);
        }
        let mut accepted = None;
        let mut vanished = false;
        for _retry in 0..6 {
            let t = Instant::now();
            let solved = solve(&rows, delta, &metric, &lo, &hi, &constraints);
            timed(&mut qp_s, t);
            // An unsolved tangent program is treated like a failed line search.
            let Ok(tangent) = solved else {
                delta = (delta * 10.0).min(1e8);
                continue;
            };
            let theta = tangent.model;
            // Worse than not moving: the QP solver stopped short of the solution; treat
            // it like an unsolved program.
            if theta > o.model_tolerance {
                delta = (delta * 10.0).min(1e8);
                continue;
            }

            let step = norm(&tangent.h);
            if step <= o.step_tolerance * (1.0 + norm(point.kappa())) || theta >= -o.model_tolerance {
                if metric.iter().any(|&b| b != 0.0) {
                    // A metric grown from noisy curvature pairs (a leading mode that
                    // switched, say) can pin the step: restart it before giving up.
                    metric.fill(0.0);
                    continue;
                }
                vanished = true;
                break;
            }
            let mut xi = 1.0;
            for _ in 0..30 {
                let trial: Vec<f64> = point
                    .kappa()
                    .iter()
                    .zip(&tangent.h)
                    .map(|(k, h)| k + xi * h)
                    .collect();
                // A failed evaluation (NaN, FMU error, lost worker) counts as no
                // decrease, here or in the sensitivities of an accepted trial: backtrack.
                let t = Instant::now();
                let evaluated = ev.evaluate(&trial).and_then(|p| {
                    let made = progress(p.f(), p.g(), &point, o.mu);
                    if made <= o.gamma * xi * theta {
                        ev.linearize_at(p).map(|l| Some((l, made / (xi * theta))))
                    } else {
                        Ok(None)
                    }
                });
                timed(&mut sim_s, t);
                match evaluated {
                    Ok(Some((linearized, ratio))) => {
                        accepted = Some((linearized, xi, ratio, step * xi, tangent.multipliers.clone()));
                        break;
                    }
                    Ok(None) => {}
                    Err(error) => failures.push(TrialFailure {
                        iteration: it + 1,
                        xi,
                        error: error.to_string(),
                    }),
                }
                xi *= o.beta;
            }
            if accepted.is_some() {
                break;
            }
            delta = (delta * 10.0).min(1e8);
        }
        let Some(((next, next_pieces), xi, ratio, step, multipliers)) = accepted else {
            status = if vanished {
                Status::Stationary
            } else {
                Status::LineSearchFailed
            };
            break;
        };
        delta = if xi == 1.0 {
            let shrink = if trust == Trust::Ratio && ratio >= 0.75 {
                10.0
            } else {
                2.0
            };
            (delta / shrink).max(1e-8)
        } else {
            (delta / xi).min(1e8)
        };
        it += 1;
        let old = std::mem::replace(&mut pieces, next_pieces);
        let before = std::mem::replace(&mut point, next).kappa().to_vec();
        if !metric.is_empty() {
            // The rows are the pieces, after the zero branch of a violation objective.
            let offset = usize::from(!point.smooth());
            update_bfgs(
                &mut metric,
                &before,
                point.kappa(),
                &old,
                &pieces,
                &multipliers[offset..],
            );
        }
        let r = record(it, &point, step, xi, delta);
        history.push(r.clone());
        observe(&r, &point, state(it, &point, delta, &history, &metric, &failures));
        if point.smooth() && stalled(&history, o.objective_tolerance) {
            status = Status::Converged;
            break;
        }
    }
    if point.max_violation() == 0.0 && !point.smooth() {
        status = Status::Solved;
    }
    let timing = Timing {
        simulation_s: sim_s,
        qp_s,
        total_s: start.elapsed().as_secs_f64(),
    };
    Ok(Outcome {
        status,
        initial,
        best: point,
        history,
        failures,
        iterations: it,
        timing,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::settings::AUTO_INITIAL_STEP;
    use crate::design::solver::function::Piece;
    use std::sync::atomic::AtomicUsize;

    /// A design and its values, as an analytic function gives them.
    #[derive(Clone, Debug)]
    struct Value {
        kappa: Vec<f64>,
        f: f64,
        g: Option<f64>,
        smooth: bool,
    }

    impl Evaluated for Value {
        fn kappa(&self) -> &[f64] {
            &self.kappa
        }
        fn f(&self) -> f64 {
            self.f
        }
        fn g(&self) -> Option<f64> {
            self.g
        }
        fn smooth(&self) -> bool {
            self.smooth
        }
    }

    /// An affine piece `a . x + b`.
    struct Affine {
        a: Vec<f64>,
        b: f64,
        hard: bool,
    }

    impl Affine {
        fn at(&self, x: &[f64]) -> f64 {
            self.a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>() + self.b
        }
    }

    /// A smooth objective: its value and gradient.
    type Smooth = fn(&[f64]) -> (f64, Vec<f64>);

    /// `f = max(0, max of the soft pieces)` (or, if `objective` is given, that smooth
    /// function and its gradient), `g = max of the hard pieces`; `broken` designs fail
    /// to evaluate.
    struct Toy {
        pieces: Vec<Affine>,
        objective: Option<Smooth>,
        broken: fn(&[f64]) -> bool,
        calls: AtomicUsize,
    }

    impl Toy {
        fn new(pieces: Vec<Affine>) -> Self {
            Toy {
                pieces,
                objective: None,
                broken: |_| false,
                calls: AtomicUsize::new(0),
            }
        }
    }

    /// The error of a design where a toy function has no value.
    #[derive(Debug, thiserror::Error)]
    #[error("no value at {0:?}")]
    struct NoValue(Vec<f64>);

    impl DesignFunction for Toy {
        type Point = Value;
        type Error = NoValue;

        fn evaluate(&self, kappa: &[f64]) -> Result<Value, NoValue> {
            self.calls.fetch_add(1, Ordering::Relaxed);
            if (self.broken)(kappa) {
                return Err(NoValue(kappa.to_vec()));
            }
            let max = |hard: bool| {
                (self.pieces.iter().filter(|p| p.hard == hard))
                    .map(|p| p.at(kappa))
                    .reduce(f64::max)
            };
            let f = match self.objective {
                Some(objective) => objective(kappa).0,
                None => max(false).unwrap_or(0.0).max(0.0),
            };
            Ok(Value {
                kappa: kappa.to_vec(),
                f,
                g: max(true),
                smooth: self.objective.is_some(),
            })
        }

        fn linearize(&self, kappa: &[f64]) -> Result<(Value, Vec<Piece>), NoValue> {
            let value = self.evaluate(kappa)?;
            let mut pieces: Vec<Piece> = (self.pieces.iter())
                .map(|p| Piece {
                    value: p.at(kappa),
                    grad: p.a.clone(),
                    hard: p.hard,
                })
                .collect();
            if let Some(objective) = self.objective {
                let (value, grad) = objective(kappa);
                pieces.push(Piece {
                    value,
                    grad,
                    hard: false,
                });
            }
            Ok((value, pieces))
        }

        fn simulations(&self) -> usize {
            self.calls.load(Ordering::Relaxed)
        }
    }

    fn affine(a: &[f64], b: f64, hard: bool) -> Affine {
        Affine {
            a: a.to_vec(),
            b,
            hard,
        }
    }

    fn solve_toy(toy: &Toy, start: &[f64], options: &Options, stop: bool) -> Outcome<Value> {
        let q = start.len();
        let optimizer = Optimizer {
            options,
            set: FeasibleSet {
                lower: vec![-10.0; q],
                upper: vec![10.0; q],
                rows: vec![],
                budgets: vec![],
            },
        };
        let from = Checkpoint::start(start.to_vec(), options.delta);
        let mut seen = Vec::new();
        let outcome = optimizer
            .run(toy, start, from, &AtomicBool::new(stop), |r, p, c| {
                assert_eq!((r.iteration, p.kappa()), (c.iteration, &c.kappa[..]));
                seen.push(p.clone());
            })
            .unwrap();
        // Every accepted iterate makes progress on the one before it (Armijo on the
        // progress function, which is 0 at the current point).
        for pair in seen.windows(2) {
            let (old, new) = (&pair[0], &pair[1]);
            assert!(
                progress(new.f, new.g, old, options.mu) < 0.0,
                "{old:?} -> {new:?}"
            );
        }
        assert_eq!(outcome.history.len(), outcome.iterations + 1);
        outcome
    }

    fn point(f: f64, g: Option<f64>) -> Value {
        Value {
            kappa: vec![],
            f,
            g,
            smooth: false,
        }
    }

    #[test]
    fn a_max_of_affine_pieces_is_driven_to_zero() {
        // f = max(0, x + y - 1, -x + 0.5, y - 3): zero on a triangle the start is outside.
        let toy = Toy::new(vec![
            affine(&[1.0, 1.0], -1.0, false),
            affine(&[-1.0, 0.0], 0.5, false),
            affine(&[0.0, 1.0], -3.0, false),
        ]);
        let o = solve_toy(&toy, &[4.0, 5.0], &Options::default(), false);
        assert_eq!(o.status, Status::Solved);
        assert_eq!(o.best.f, 0.0);
        assert!(o.initial.f > 7.0 && o.iterations >= 1, "{:?}", o.history);
        let x = &o.best.kappa;
        assert!(x[0] + x[1] <= 1.0 && x[0] >= 0.5, "{x:?}");
    }

    /// `f = max(0, x - 1)` from `x = 9`, with a start weight that makes the first steps
    /// short: the model is exact, so every full step makes the progress it predicts.
    fn far_ramp() -> (Toy, Options) {
        let options = Options {
            delta: 100.0,
            trust: Trust::Halve,
            ..Options::default()
        };
        (Toy::new(vec![affine(&[1.0], -1.0, false)]), options)
    }

    #[test]
    fn a_trusted_model_lengthens_the_steps_ten_times_faster() {
        let (toy, halve) = far_ramp();
        let plain = solve_toy(&toy, &[9.0], &halve, false);
        let ratio = Options {
            trust: Trust::Ratio,
            ..halve.clone()
        };
        let (toy, _) = far_ramp();
        let fast = solve_toy(&toy, &[9.0], &ratio, false);
        // Both land on x = 1 (up to rounding, where the step vanishes).
        assert!(
            plain.best.f < 1e-9 && fast.best.f < 1e-9,
            "{} {}",
            plain.best.f,
            fast.best.f
        );
        assert_eq!(plain.history[1].delta, 50.0);
        assert_eq!(fast.history[1].delta, 10.0);
        assert!(
            fast.iterations + 3 <= plain.iterations,
            "{} against {} iterations",
            fast.iterations,
            plain.iterations
        );
        // The simulations to a violation: the first row at or below it.
        let reached = fast.history.iter().find(|r| r.max_violation <= 1e-9).unwrap();
        assert_eq!(
            fast.simulations_to(1e-9),
            Some((reached.iteration, reached.simulations))
        );
        assert_eq!(fast.simulations_to(100.0), Some((0, fast.history[0].simulations)));
        assert_eq!(fast.simulations_to(-1.0), None);
    }

    #[test]
    fn the_first_step_is_about_as_long_as_initial_step_asks_at_no_simulation() {
        let (toy, options) = far_ramp();
        let plain = solve_toy(&toy, &[9.0], &options, false);
        let scaled = Options {
            initial_step: Some(0.5),
            ..options.clone()
        };
        let (toy, _) = far_ramp();
        let long = solve_toy(&toy, &[9.0], &scaled, false);
        assert!(plain.history[1].step_norm < 0.02, "{:?}", plain.history[1]);
        // 0.5 (1 + 9) = 5: the weight is lowered until the step is at least half of it.
        let first = long.history[1].step_norm;
        assert!((2.5..=5.0 + 1e-9).contains(&first), "first step {first}");
        assert!(long.iterations < plain.iterations);
        // Only tangent programs were solved to choose the weight.
        assert_eq!(long.history[1].simulations, plain.history[1].simulations);
    }

    #[test]
    fn auto_trusts_a_violation_objective_and_halves_for_a_smooth_one() {
        let auto = Options::default();
        assert_eq!(auto.trust, Trust::Auto);
        assert_eq!(auto.trust_rule(false), (Trust::Ratio, Some(AUTO_INITIAL_STEP)));
        assert_eq!(auto.trust_rule(true), (Trust::Halve, None));
        let given = Options {
            initial_step: Some(0.1),
            ..Options::default()
        };
        assert_eq!(given.trust_rule(false), (Trust::Ratio, Some(0.1)));
        let halve = Options {
            trust: Trust::Halve,
            ..Options::default()
        };
        assert_eq!(halve.trust_rule(false), (Trust::Halve, None));
        // On the ramp (a violation objective), the default runs as ratio with the first
        // step of AUTO_INITIAL_STEP.
        let (toy, halving) = far_ramp();
        let explicit = Options {
            trust: Trust::Ratio,
            initial_step: Some(AUTO_INITIAL_STEP),
            ..halving.clone()
        };
        let by_default = Options {
            trust: Trust::Auto,
            ..halving
        };
        let a = solve_toy(&toy, &[9.0], &explicit, false);
        let (toy, _) = far_ramp();
        let b = solve_toy(&toy, &[9.0], &by_default, false);
        let path = |o: &Outcome<_>| {
            (o.history.iter())
                .map(|r| (r.f, r.delta, r.step_norm))
                .collect::<Vec<_>>()
        };
        assert_eq!(path(&a), path(&b));
        assert!(a.history.len() <= 4, "the first step is long: {:?}", a.history);
    }

    /// `min (x - c0)^2 + (y - c1)^2` subject to `x + y <= 1`.
    fn quadratic(objective: Smooth) -> Toy {
        let mut toy = Toy::new(vec![affine(&[1.0, 1.0], -1.0, true)]);
        toy.objective = Some(objective);
        toy
    }

    #[test]
    fn phase_one_ends_feasible_and_phase_two_keeps_it() {
        // The optimum (0.2, 0.1) lies inside; the start (3, 3) violates the constraint.
        let toy = quadratic(|x| {
            let (a, b) = (x[0] - 0.2, x[1] - 0.1);
            (a * a + b * b, vec![2.0 * a, 2.0 * b])
        });
        let o = solve_toy(&toy, &[3.0, 3.0], &Options::default(), false);
        assert_eq!(o.status, Status::Stationary);
        let g: Vec<f64> = o.history.iter().map(|r| r.g.unwrap()).collect();
        assert!(g[0] > 0.0, "the start violates the constraint");
        let feasible = g.iter().position(|&g| g <= 0.0).expect("phase I ends");
        assert!(
            g[feasible..].iter().all(|&g| g <= 0.0),
            "phase II stays feasible: {g:?}"
        );
        let f: Vec<f64> = o.history[feasible..].iter().map(|r| r.f).collect();
        assert!(
            f.len() > 2 && f.windows(2).all(|w| w[1] < w[0]),
            "phase II lowers f: {f:?}"
        );
        let x = &o.best.kappa;
        assert!((x[0] - 0.2).abs() < 1e-4 && (x[1] - 0.1).abs() < 1e-4, "{x:?}");
    }

    #[test]
    fn a_smooth_objective_stops_on_its_active_hard_constraint() {
        // The unconstrained optimum (2, 1) lies outside: the solution is (1, 0).
        let toy = quadratic(|x| {
            let (a, b) = (x[0] - 2.0, x[1] - 1.0);
            (a * a + b * b, vec![2.0 * a, 2.0 * b])
        });
        let o = solve_toy(&toy, &[3.0, 3.0], &Options::default(), false);
        assert_eq!(o.status, Status::Stationary);
        let x = &o.best.kappa;
        assert!((x[0] - 1.0).abs() < 1e-4 && x[1].abs() < 1e-4, "{x:?}");
        assert!(o.best.g.unwrap().abs() < 1e-6 && o.initial.g == Some(5.0));
    }

    #[test]
    fn a_smooth_objective_that_stops_falling_has_converged() {
        // min x^4 from x = 1: the steps shrink with the gradient 4 x^3, so the objective
        // stops moving long before the step vanishes.
        let toy = quadratic(|x| (x[0].powi(4) + x[1] * x[1], vec![4.0 * x[0].powi(3), 2.0 * x[1]]));
        let o = solve_toy(&toy, &[1.0, 0.0], &Options::default(), false);
        assert_eq!(o.status, Status::Converged);
        let f: Vec<f64> = o.history.iter().map(|r| r.f).collect();
        let n = f.len() - 1;
        let tolerance = Options::default().objective_tolerance;
        assert!(f[n - OBJECTIVE_WINDOW] - f[n] < tolerance * (1.0 + f[n]), "{f:?}");
        assert!(
            f[n - OBJECTIVE_WINDOW - 1] - f[n - 1] >= tolerance * (1.0 + f[n - 1]),
            "{f:?}"
        );
        // Without the test the run goes on to a vanishing step or the cap.
        let off = Options {
            objective_tolerance: 0.0,
            ..Options::default()
        };
        let longer = solve_toy(&toy, &[1.0, 0.0], &off, false);
        assert_ne!(longer.status, Status::Converged);
        assert!(
            longer.iterations > o.iterations,
            "{} iterations",
            longer.iterations
        );
    }

    #[test]
    fn a_kink_that_stays_positive_is_a_stationary_point() {
        // f = max(0, x + 1, -x + 1) >= 1, with its kink at 0.
        let toy = Toy::new(vec![affine(&[1.0], 1.0, false), affine(&[-1.0], 1.0, false)]);
        let o = solve_toy(&toy, &[3.0], &Options::default(), false);
        assert_eq!(o.status, Status::Stationary);
        assert!(
            o.best.kappa[0].abs() < 1e-6 && (o.best.f - 1.0).abs() < 1e-6,
            "{:?}",
            o.best
        );
    }

    #[test]
    fn every_other_status_is_reached() {
        let far = || Toy::new(vec![affine(&[1.0], -1.0, false)]);
        // An iteration cap.
        let capped = Options {
            max_iterations: 1,
            delta: 1e3,
            ..Options::default()
        };
        let o = solve_toy(&far(), &[50.0], &capped, false);
        assert_eq!((o.status, o.iterations), (Status::MaxIterations, 1));
        // A stop asked for before the first step.
        let o = solve_toy(&far(), &[5.0], &Options::default(), true);
        assert_eq!((o.status, o.iterations), (Status::Interrupted, 0));
        // Every trial design fails to evaluate: each failure is recorded, none accepted.
        let mut broken = far();
        broken.broken = |x| x[0] != 5.0;
        let o = solve_toy(&broken, &[5.0], &Options::default(), false);
        assert_eq!((o.status, o.iterations), (Status::LineSearchFailed, 0));
        assert!(!o.failures.is_empty() && o.failures[0].error.starts_with("no value at"));
        // A start that meets every constraint.
        let o = solve_toy(&far(), &[0.0], &Options::default(), false);
        assert_eq!((o.status, o.iterations), (Status::Solved, 0));
    }

    #[test]
    fn a_start_outside_the_linear_rows_is_projected_first() {
        let toy = Toy::new(vec![affine(&[1.0, 0.0], -1.0, false)]);
        let options = Options::default();
        let optimizer = Optimizer {
            options: &options,
            set: FeasibleSet {
                lower: vec![-10.0; 2],
                upper: vec![10.0; 2],
                rows: vec![crate::design::problem::linear_constraint::LinearConstraint {
                    name: "x + y <= 1".into(),
                    a: vec![1.0, 1.0],
                    lower: f64::NEG_INFINITY,
                    upper: 1.0,
                }],
                budgets: vec![],
            },
        };
        let from = Checkpoint::start(vec![3.0, 3.0], options.delta);
        let o = (optimizer.run(&toy, &[3.0, 3.0], from, &AtomicBool::new(false), |_, _, _| {})).unwrap();
        let x = &o.best.kappa;
        assert!(x[0] + x[1] <= 1.0 + 1e-9 && o.status == Status::Solved, "{x:?}");
    }

    #[test]
    fn progress_is_zero_at_the_current_point() {
        for (f, g) in [(0.3, Some(0.2)), (0.3, Some(-0.1)), (0.0, None)] {
            assert_eq!(progress(f, g, &point(f, g), 1.0), 0.0);
        }
    }

    #[test]
    fn phase_one_reduces_the_hard_violation() {
        let old = point(0.5, Some(0.2));
        // The hard violation falls while the objective rises by less than mu g+: progress.
        assert!(progress(0.6, Some(0.1), &old, 1.0) < 0.0);
        // The objective may not rise by more than mu g+ = 0.2.
        assert!(progress(0.75, Some(0.1), &old, 1.0) > 0.0);
    }

    #[test]
    fn phase_two_keeps_feasibility() {
        let old = point(0.5, Some(-0.1));
        assert!(
            progress(0.4, Some(-0.05), &old, 1.0) < 0.0,
            "lower f, still feasible"
        );
        assert!(
            progress(0.4, Some(0.01), &old, 1.0) > 0.0,
            "leaving the feasible set is no progress"
        );
        assert!(
            (progress(0.4, None, &point(0.5, None), 1.0) + 0.1).abs() < 1e-15,
            "no hard constraints: f(new) - f(old)"
        );
    }
}
