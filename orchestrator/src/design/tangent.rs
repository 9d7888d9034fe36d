//! The tangent program (23) of seed 002 as a convex QP, solved with Clarabel:
//!
//! ```text
//! minimize    t + delta/2 |h|^2
//! subject to  c_i + grad_i . h <= t     for every piece i
//!             lower - kappa <= h <= upper - kappa
//!             a_j . h <= b_j                 for every linear constraint
//! ```
//!
//! with `c_i = phi_i - f - mu g+` for soft pieces (objective branch of the progress
//! function (16)) and `c_i = phi_i - g+` for hard ones (constraint branch).

use super::evaluate::Piece;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};

/// One row `c + grad . h` of the tangent model.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub c: f64,
    pub grad: Vec<f64>,
}

/// The rows of the tangent model of `F(., kappa)` from the pieces at `kappa`. With a
/// violation objective `f = max(0, ...)` (`smooth` false) its zero branch is a row too.
pub fn model_rows(pieces: &[Piece], f: f64, g: Option<f64>, mu: f64, q: usize, smooth: bool) -> Vec<Row> {
    let g_plus = g.unwrap_or(0.0).max(0.0);
    let mut rows = Vec::new();
    if !smooth {
        rows.push(Row {
            c: -f - mu * g_plus,
            grad: vec![0.0; q],
        });
    }
    for p in pieces {
        let c = if p.hard {
            p.value - g_plus
        } else {
            p.value - f - mu * g_plus
        };
        rows.push(Row {
            c,
            grad: p.grad.clone(),
        });
    }
    rows
}

/// The value of the tangent model at `h`.
pub fn model_value(rows: &[Row], h: &[f64]) -> f64 {
    rows.iter()
        .map(|r| r.c + r.grad.iter().zip(h).map(|(a, b)| a * b).sum::<f64>())
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Solution of the tangent program.
#[derive(Clone, Debug)]
pub struct Tangent {
    /// The step.
    pub h: Vec<f64>,
    /// The model value at `h` (the predicted `F(kappa + h, kappa)`; `F(kappa, kappa) = 0`).
    pub model: f64,
    /// Multipliers of the model rows (they sum to 1 at the optimum).
    pub multipliers: Vec<f64>,
}

/// `A x <= b` in Clarabel's form from rows of `(column, value)` entries and their bound.
pub(super) fn constraint_matrix(rows: &[(Vec<(usize, f64)>, f64)], n: usize) -> (CscMatrix<f64>, Vec<f64>) {
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for col in 0..n {
        for (i, (entries, _)) in rows.iter().enumerate() {
            if let Some(&(_, v)) = entries.iter().find(|(c, _)| *c == col) {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    let b = rows.iter().map(|(_, b)| *b).collect();
    (CscMatrix::new(rows.len(), n, colptr, rowval, nzval), b)
}

/// Clarabel's settings for the small dense QPs of the design loop: quiet, tight tolerances.
pub(super) fn tight_settings() -> Result<DefaultSettings<f64>, String> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .build()
        .map_err(|e| format!("QP settings: {e:?}"))
}

/// Solves the tangent program `min t + h^T (delta I + B) h / 2` over the rows; `metric`
/// is `B` (row-major `q x q`, symmetric positive semidefinite; empty for none),
/// `lower`/`upper` bound `h` (may be infinite) and every `(a, b)` of `halfspaces` is a
/// constraint `a . h <= b`.
pub fn solve(
    rows: &[Row],
    delta: f64,
    metric: &[f64],
    lower: &[f64],
    upper: &[f64],
    halfspaces: &[(Vec<f64>, f64)],
) -> Result<Tangent, String> {
    let q = lower.len();
    let n = q + 1;
    // Constraint rows: model rows, then finite bounds.
    let mut a_rows: Vec<(Vec<(usize, f64)>, f64)> = rows
        .iter()
        .map(|r| {
            let mut entries = vec![(0, -1.0)];
            entries.extend(
                r.grad
                    .iter()
                    .enumerate()
                    .filter(|(_, g)| **g != 0.0)
                    .map(|(j, g)| (j + 1, *g)),
            );
            (entries, -r.c)
        })
        .collect();
    for (a, b) in halfspaces {
        let entries = a
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(j, v)| (j + 1, *v));
        a_rows.push((entries.collect(), *b));
    }
    for j in 0..q {
        if upper[j].is_finite() {
            a_rows.push((vec![(j + 1, 1.0)], upper[j]));
        }
        if lower[j].is_finite() {
            a_rows.push((vec![(j + 1, -1.0)], -lower[j]));
        }
    }
    let (a, b) = constraint_matrix(&a_rows, n);
    let m = b.len();
    // Upper triangle of P = blkdiag(0, delta I + B), column by column.
    let (mut pcol, mut prow, mut pval) = (vec![0usize, 0], Vec::new(), Vec::new());
    for j in 0..q {
        for i in 0..=j {
            let b = if metric.is_empty() { 0.0 } else { metric[i * q + j] };
            let v = b + if i == j { delta } else { 0.0 };
            if v != 0.0 {
                prow.push(i + 1);
                pval.push(v);
            }
        }
        pcol.push(prow.len());
    }
    let p = CscMatrix::new(n, n, pcol, prow, pval);
    let mut lin = vec![0.0; n];
    lin[0] = 1.0;
    let settings = tight_settings()?;
    let cones = [NonnegativeConeT(m)];
    let mut solver =
        DefaultSolver::new(&p, &lin, &a, &b, &cones, settings).map_err(|e| format!("QP setup: {e:?}"))?;
    solver.solve();
    // A stalled interior point (insufficient progress, iteration cap) still returns its
    // last iterate; it is only a search direction, which the line search accepts or not.
    match solver.solution.status {
        SolverStatus::Solved
        | SolverStatus::AlmostSolved
        | SolverStatus::InsufficientProgress
        | SolverStatus::MaxIterations => {}
        other => return Err(format!("the tangent QP was not solved ({other:?})")),
    }
    let h = solver.solution.x[1..].to_vec();
    if h.iter().any(|v| !v.is_finite()) {
        return Err(format!(
            "the tangent QP was not solved ({:?})",
            solver.solution.status
        ));
    }
    Ok(Tangent {
        model: model_value(rows, &h),
        multipliers: solver.solution.z[..rows.len()].to_vec(),
        h,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<Row> {
        vec![
            Row {
                c: 0.0,
                grad: vec![1.0, 0.0],
            },
            Row {
                c: -0.1,
                grad: vec![-1.0, 2.0],
            },
            Row {
                c: -0.5,
                grad: vec![0.0, -1.0],
            },
        ]
    }

    /// KKT of min t + d/2 |h|^2, s.t. c_i + g_i h <= t: sum lambda = 1,
    /// d h + sum lambda_i g_i = 0, lambda >= 0, lambda_i (c_i + g_i h - t) = 0.
    #[test]
    fn the_solution_satisfies_the_kkt_conditions() {
        let inf = [f64::INFINITY; 2];
        let r = rows();
        let delta = 2.0;
        let sol = solve(&r, delta, &[], &inf.map(|x: f64| -x), &inf, &[]).unwrap();
        let lam = &sol.multipliers;
        assert!((lam.iter().sum::<f64>() - 1.0).abs() < 1e-8, "{lam:?}");
        for j in 0..2 {
            let stat = delta * sol.h[j] + lam.iter().zip(&r).map(|(l, row)| l * row.grad[j]).sum::<f64>();
            assert!(stat.abs() < 1e-8, "stationarity {j}: {stat}");
        }
        for (l, row) in lam.iter().zip(&r) {
            let slack = sol.model - (row.c + row.grad.iter().zip(&sol.h).map(|(a, b)| a * b).sum::<f64>());
            assert!(
                *l >= -1e-10 && (l * slack).abs() < 1e-8,
                "complementarity: {l} * {slack}"
            );
        }
        assert!(sol.model < 0.0, "a descent step: {}", sol.model);
    }

    #[test]
    fn bounds_limit_the_step() {
        let r = vec![Row {
            c: 0.0,
            grad: vec![-1.0],
        }];
        let sol = solve(&r, 1e-3, &[], &[-0.2], &[0.25], &[]).unwrap();
        assert!((sol.h[0] - 0.25).abs() < 1e-7, "{:?}", sol.h);
    }

    #[test]
    fn halfspaces_limit_the_step() {
        // Descent along x + y, cut by x + 2 y <= 0.1: the step ends on the cut.
        let r = vec![Row {
            c: 0.0,
            grad: vec![-1.0, -1.0],
        }];
        let inf = [f64::INFINITY; 2];
        let cut = [(vec![1.0, 2.0], 0.1)];
        let sol = solve(&r, 1e-2, &[], &[-1.0, -1.0], &inf, &cut).unwrap();
        let on_cut = sol.h[0] + 2.0 * sol.h[1];
        assert!((on_cut - 0.1).abs() < 1e-7, "{:?}", sol.h);
        let free = solve(&r, 1e-2, &[], &[-1.0, -1.0], &inf, &[]).unwrap();
        assert!(free.h[0] + 2.0 * free.h[1] > 0.2, "{:?}", free.h);
    }

    #[test]
    fn model_rows_follow_the_progress_function() {
        let pieces = vec![
            Piece {
                value: 0.3,
                grad: vec![1.0],
                hard: false,
            },
            Piece {
                value: 0.2,
                grad: vec![2.0],
                hard: true,
            },
        ];
        // Infeasible (g = 0.2 > 0): soft rows shift by -f - mu g, hard by -g.
        let r = model_rows(&pieces, 0.3, Some(0.2), 1.0, 1, false);
        assert_eq!(r.iter().map(|r| r.c).collect::<Vec<_>>(), [-0.5, 0.3 - 0.5, 0.0]);
        assert!((model_value(&r, &[0.0])).abs() < 1e-15, "F(kappa, kappa) = 0");
        // Feasible: g+ = 0.
        let r = model_rows(&pieces, 0.3, Some(-0.1), 1.0, 1, false);
        assert_eq!(r[2].c, 0.2);
    }
}
