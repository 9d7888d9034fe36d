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
//! the tangent program again (at most 6 times).

use super::evaluate::{Evaluator, Piece, Point};
use super::feasible_set::FeasibleSet;
use super::problem::{Metric, Options};
use super::tangent::{model_rows, solve};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Why the run ended. Not converging is an outcome, not an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every constraint is met.
    Solved,
    /// The tangent step vanished: a stationary point of the violation.
    Stationary,
    /// No step gives sufficient decrease, even with a tighter trust weight.
    LineSearchFailed,
    MaxIterations,
    Interrupted,
}

/// One row of the convergence history.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    pub iteration: usize,
    pub f: f64,
    pub g: Option<f64>,
    pub max_violation: f64,
    pub step_norm: f64,
    pub xi: f64,
    pub delta: f64,
    pub simulations: usize,
    pub time_s: f64,
}

/// A line-search trial whose evaluation failed (an FMU error, NaN, a crashed or timed-out
/// isolated worker); the line search backtracked past it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrialFailure {
    /// The iteration the trial belonged to (1 for the first step).
    pub iteration: usize,
    /// The trial's step fraction.
    pub xi: f64,
    pub error: String,
}

/// Where the wall time of a run went.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Simulations (responses, sensitivities, line-search trials).
    pub simulation_s: f64,
    /// Tangent programs.
    pub qp_s: f64,
    pub total_s: f64,
}

/// The outcome of a run.
pub struct Outcome {
    pub status: Status,
    pub initial: Point,
    pub best: Point,
    pub history: Vec<Record>,
    /// Every failed line-search trial, in order.
    pub failures: Vec<TrialFailure>,
    pub iterations: usize,
    pub timing: Timing,
}

/// Progress function `F(new, old)`.
pub fn progress(new_f: f64, new_g: Option<f64>, old: &Point, mu: f64) -> f64 {
    let g_plus = old.g.unwrap_or(0.0).max(0.0);
    let objective = new_f - old.f - mu * g_plus;
    match new_g {
        Some(g) => objective.max(g - g_plus),
        None => objective,
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The state the iteration continues from: the start of a run, or a checkpoint.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    pub iteration: usize,
    pub kappa: Vec<f64>,
    pub delta: f64,
    pub history: Vec<Record>,
    /// The BFGS metric `B` (row-major), empty unless `metric = "bfgs"`.
    #[serde(default)]
    pub metric: Vec<f64>,
    /// The failed line-search trials so far.
    #[serde(default)]
    pub failures: Vec<TrialFailure>,
}

impl Checkpoint {
    /// Checks a state read back from a file against a problem with `q` design variables:
    /// every length, and every number finite.
    pub fn validate(&self, q: usize) -> Result<(), String> {
        if self.kappa.len() != q {
            return Err(format!(
                "the design has {} values; the problem has {q} design variables",
                self.kappa.len()
            ));
        }
        if let Some(v) = self.kappa.iter().find(|v| !v.is_finite()) {
            return Err(format!("the design has the value {v}, which is not finite"));
        }
        if !(self.delta.is_finite() && self.delta > 0.0) {
            return Err(format!(
                "the trust weight {} is not a positive number",
                self.delta
            ));
        }
        if !(self.metric.is_empty() || self.metric.len() == q * q) {
            return Err(format!(
                "the metric has {} entries, not {} ({q} x {q})",
                self.metric.len(),
                q * q
            ));
        }
        if self.metric.iter().any(|v| !v.is_finite()) {
            return Err("the metric has a value that is not finite".into());
        }
        // A started run has its row 0 and one row per iteration; a new one has none.
        let fresh = self.history.is_empty() && self.iteration == 0;
        if !fresh && self.history.len() != self.iteration + 1 {
            return Err(format!(
                "{} history rows for {} iterations",
                self.history.len(),
                self.iteration
            ));
        }
        if let Some(r) = self
            .history
            .iter()
            .find(|r| !(r.f.is_finite() && r.max_violation.is_finite()))
        {
            return Err(format!(
                "history row {} has a value that is not finite",
                r.iteration
            ));
        }
        Ok(())
    }

    /// The state of a new run from `kappa` with trust weight `delta`.
    pub fn start(kappa: Vec<f64>, delta: f64) -> Self {
        Checkpoint {
            iteration: 0,
            kappa,
            delta,
            history: vec![],
            metric: vec![],
            failures: vec![],
        }
    }
}

/// Runs Algorithm 1 from `from` (its history empty for a new run). `initial` is the
/// problem's start design, evaluated for reports. `observe` sees every accepted iterate
/// with the state to resume from; `stop` ends the run after the current iteration.
#[allow(clippy::too_many_arguments)]
pub fn optimize(
    ev: &Evaluator,
    initial: &[f64],
    from: Checkpoint,
    lower: &[f64],
    upper: &[f64],
    o: &Options,
    stop: &AtomicBool,
    mut observe: impl FnMut(&Record, &Point, &Checkpoint),
) -> Result<Outcome, String> {
    let start = Instant::now();
    let time_offset = from.history.last().map_or(0.0, |r| r.time_s);
    let sim_offset = from.history.last().map_or(0, |r| r.simulations);
    let q = initial.len();
    let mut delta = from.delta;
    let (mut sim_s, mut qp_s) = (0.0, 0.0);
    let timed = |acc: &mut f64, t: Instant| *acc += t.elapsed().as_secs_f64();
    // The problem's linear constraints and L1 budgets hold at every iterate: project a
    // start outside them.
    let set = FeasibleSet {
        lower: lower.to_vec(),
        upper: upper.to_vec(),
        rows: ev.problem().linear_constraints.clone(),
        budgets: ev.problem().l1_constraints.clone(),
    };
    let mut from = from;
    if set.worst(&from.kappa).is_some_and(|(v, _)| v > 0.0) {
        from.kappa = set.project(&from.kappa)?;
    }
    let t = Instant::now();
    let (mut point, mut pieces) = ev.linearize(&from.kappa)?;
    let initial = if from.kappa == initial {
        point.clone()
    } else {
        ev.evaluate(initial)?
    };
    timed(&mut sim_s, t);
    let record = |it: usize, p: &Point, step: f64, xi: f64, delta: f64| Record {
        iteration: it,
        f: p.f,
        g: p.g,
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
    let state =
        |it: usize, p: &Point, delta: f64, history: &[Record], metric: &[f64], failures: &[TrialFailure]| {
            Checkpoint {
                iteration: it,
                kappa: p.kappa.clone(),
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
        &state(it, &point, delta, &history, &metric, &failures),
    );
    let mut status = Status::MaxIterations;
    while it < o.max_iterations {
        if point.max_violation() == 0.0 && !point.smooth {
            status = Status::Solved;
            break;
        }
        if stop.load(Ordering::Relaxed) {
            status = Status::Interrupted;
            break;
        }
        let rows = model_rows(&pieces, point.f, point.g, o.mu, q, point.smooth);
        let lo: Vec<f64> = lower.iter().zip(&point.kappa).map(|(l, k)| l - k).collect();
        let hi: Vec<f64> = upper.iter().zip(&point.kappa).map(|(u, k)| u - k).collect();
        let constraints = set.step_constraints(&point.kappa, &vec![1.0; q]);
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
            if step <= o.step_tolerance * (1.0 + norm(&point.kappa)) || theta >= -o.model_tolerance {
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
                    .kappa
                    .iter()
                    .zip(&tangent.h)
                    .map(|(k, h)| k + xi * h)
                    .collect();
                // A failed evaluation (NaN, FMU error, lost worker) counts as no
                // decrease, here or in the sensitivities of an accepted trial: backtrack.
                let t = Instant::now();
                let evaluated = ev.evaluate(&trial).and_then(|p| {
                    if progress(p.f, p.g, &point, o.mu) <= o.gamma * xi * theta {
                        ev.linearize(&trial).map(Some)
                    } else {
                        Ok(None)
                    }
                });
                timed(&mut sim_s, t);
                match evaluated {
                    Ok(Some(linearized)) => {
                        accepted = Some((linearized, xi, step * xi, tangent.multipliers.clone()));
                        break;
                    }
                    Ok(None) => {}
                    Err(error) => failures.push(TrialFailure {
                        iteration: it + 1,
                        xi,
                        error,
                    }),
                }
                xi *= o.beta;
            }
            if accepted.is_some() {
                break;
            }
            delta = (delta * 10.0).min(1e8);
        }
        let Some(((next, next_pieces), xi, step, multipliers)) = accepted else {
            status = if vanished {
                Status::Stationary
            } else {
                Status::LineSearchFailed
            };
            break;
        };
        delta = if xi == 1.0 {
            (delta / 2.0).max(1e-8)
        } else {
            (delta / xi).min(1e8)
        };
        it += 1;
        let old = std::mem::replace(&mut pieces, next_pieces);
        let before = std::mem::replace(&mut point, next).kappa;
        if !metric.is_empty() {
            // The rows are the pieces, after the zero branch of a violation objective.
            let offset = usize::from(!point.smooth);
            update_bfgs(
                &mut metric,
                &before,
                &point.kappa,
                &old,
                &pieces,
                &multipliers[offset..],
            );
        }
        let r = record(it, &point, step, xi, delta);
        history.push(r.clone());
        observe(
            &r,
            &point,
            &state(it, &point, delta, &history, &metric, &failures),
        );
    }
    if point.max_violation() == 0.0 && !point.smooth {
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

/// Runs Algorithm 1 on the evaluator's problem from `start`, within the problem's bounds
/// and options: a new run with no checkpoint and no progress report.
pub fn optimize_from(ev: &Evaluator, start: &[f64], stop: &AtomicBool) -> Result<Outcome, String> {
    let p = ev.problem();
    let lower: Vec<f64> = p.space.vars.iter().map(|v| v.lower).collect();
    let upper: Vec<f64> = p.space.vars.iter().map(|v| v.upper).collect();
    let from = Checkpoint::start(start.to_vec(), p.options.delta);
    optimize(ev, start, from, &lower, &upper, &p.options, stop, |_, _, _| {})
}

/// The damped BFGS update (Powell) of `b` with the step `kappa -> next` and the change of
/// the tangent model's Lagrangian gradient `sum_i z_i grad_i` between the two designs. The
/// pieces must correspond one to one (the same constraints in the same order, as in
/// problems whose pieces do not come from sampled envelopes); otherwise `b` is kept.
fn update_bfgs(b: &mut [f64], kappa: &[f64], next: &[f64], old: &[Piece], new: &[Piece], z: &[f64]) {
    let q = kappa.len();
    if old.len() != new.len() || z.len() < old.len() {
        return;
    }
    let s: Vec<f64> = next.iter().zip(kappa).map(|(a, b)| a - b).collect();
    let mut y = vec![0.0; q];
    for ((p0, p1), zi) in old.iter().zip(new).zip(z) {
        for (yj, (a, b)) in y.iter_mut().zip(p1.grad.iter().zip(&p0.grad)) {
            *yj += zi * (a - b);
        }
    }
    let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
    let times = |b: &[f64]| -> Vec<f64> {
        (0..q)
            .map(|i| (0..q).map(|j| b[i * q + j] * s[j]).sum())
            .collect()
    };
    let mut bs = times(b);
    let mut sbs: f64 = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
    if sbs <= 0.0 {
        // B s = 0 (at the start, B = 0): start from the secant scaling (y^T y / s^T y) I.
        let yy: f64 = y.iter().map(|v| v * v).sum();
        if !(sy > 0.0 && yy > 0.0) {
            return;
        }
        for i in 0..q {
            b[i * q + i] = yy / sy;
        }
        bs = times(b);
        sbs = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
    }
    let theta = if sy >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sy)
    };
    let r: Vec<f64> = y
        .iter()
        .zip(&bs)
        .map(|(y, bs)| theta * y + (1.0 - theta) * bs)
        .collect();
    let sr: f64 = s.iter().zip(&r).map(|(a, b)| a * b).sum();
    if !(sr > 0.0 && sr.is_finite()) {
        return;
    }
    for i in 0..q {
        for j in 0..q {
            b[i * q + j] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(f: f64, g: Option<f64>) -> Point {
        Point {
            kappa: vec![],
            responses: vec![],
            violations: vec![],
            lti: vec![],
            f,
            g,
            smooth: false,
        }
    }

    fn piece(grad: Vec<f64>) -> Piece {
        Piece {
            value: 0.0,
            grad,
            hard: true,
        }
    }

    #[test]
    fn bfgs_learns_the_curvature_of_a_quadratic() {
        // One piece, the gradient of 0.5 x^T H x: after every step the secant condition
        // B s = y holds and B stays symmetric positive definite.
        let h = [[4.0, 1.0], [1.0, 2.0]];
        let grad = |x: &[f64]| vec![h[0][0] * x[0] + h[0][1] * x[1], h[1][0] * x[0] + h[1][1] * x[1]];
        let mut b = vec![0.0; 4];
        let mut x = vec![1.0, 1.0];
        for step in [[0.5, 0.0], [0.0, 0.5], [0.3, -0.2], [-0.1, 0.4]] {
            let next = vec![x[0] + step[0], x[1] + step[1]];
            update_bfgs(
                &mut b,
                &x,
                &next,
                &[piece(grad(&x))],
                &[piece(grad(&next))],
                &[1.0],
            );
            let bs = [b[0] * step[0] + b[1] * step[1], b[2] * step[0] + b[3] * step[1]];
            let y = [grad(&next)[0] - grad(&x)[0], grad(&next)[1] - grad(&x)[1]];
            assert!(
                (bs[0] - y[0]).abs() < 1e-12 && (bs[1] - y[1]).abs() < 1e-12,
                "{b:?}"
            );
            assert!((b[1] - b[2]).abs() < 1e-12 && b[0] > 0.0 && b[0] * b[3] - b[1] * b[2] > 0.0);
            x = next;
        }
        // Negative curvature along a step (s^T y < 0) is damped: B stays positive definite.
        let next = vec![x[0] + 0.2, x[1]];
        update_bfgs(
            &mut b,
            &x,
            &next,
            &[piece(vec![1.0, 0.0])],
            &[piece(vec![0.5, 0.0])],
            &[1.0],
        );
        assert!(b[0] > 0.0 && b[0] * b[3] - b[1] * b[2] > 0.0, "{b:?}");
        // Pieces that do not correspond leave B alone.
        let kept = b.clone();
        update_bfgs(&mut b, &x, &[0.0, 0.0], &[], &[piece(vec![1.0, 1.0])], &[1.0]);
        assert_eq!(b, kept);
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
