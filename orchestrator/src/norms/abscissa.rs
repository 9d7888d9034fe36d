//! The spectral abscissa `alpha(A) = max Re(lambda_i(A))` (seed 002, eq. (11)) and the
//! gradients of the real parts of the leading eigenvalues.
//!
//! For a simple eigenvalue with right eigenvector `v` and left eigenvector `w`
//! (`w^T A = lambda w^T`, normalized `w^T v = 1`), `d lambda = w^T dA v`, so
//! `grad Re(lambda) = Re(w v^T)`. The left eigenvectors are the rows of `V^-1` (faer's
//! eigendecomposition and LU). A defective or nearly defective eigenvalue has no such
//! derivative (`alpha` is not Lipschitz there); the formula then gives a large, unreliable
//! vector, which [`Mode::condition`] exposes.

use super::error::NormError;
use crate::statespace::to_faer;
use faer::c64;
use faer::prelude::Solve;
use nalgebra::DMatrix;

/// One eigenvalue with the gradient of its real part.
#[derive(Clone, Debug)]
pub struct Mode {
    pub value: c64,
    /// `grad_A Re(lambda)`.
    pub grad: DMatrix<f64>,
    /// `|w| |v|` with `w^T v = 1`: 1 for a normal matrix, large near a defective one.
    pub condition: f64,
}

/// Eigenvalues of `a`, sorted by decreasing real part (ties: increasing imaginary part).
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<c64>, NormError> {
    let mut l = to_faer(a)
        .eigenvalues()
        .map_err(|e| NormError::NoConvergence(format!("eigenvalues did not converge: {e:?}")))?;
    l.sort_by(|x, y| y.re.total_cmp(&x.re).then(x.im.total_cmp(&y.im)));
    Ok(l)
}

/// `max Re(lambda_i)`.
pub fn spectral_abscissa(a: &DMatrix<f64>) -> Result<f64, NormError> {
    Ok(eigenvalues(a)?.first().map_or(f64::NEG_INFINITY, |l| l.re))
}

/// The `k` modes with the largest real parts, one per complex-conjugate pair (the one with
/// `Im >= 0`), with their gradients; the first is the active one.
pub fn leading_modes(a: &DMatrix<f64>, k: usize) -> Result<Vec<Mode>, NormError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let evd = to_faer(a)
        .eigen()
        .map_err(|e| NormError::NoConvergence(format!("the eigendecomposition did not converge: {e:?}")))?;
    let v = evd.U().to_owned();
    let s = evd.S();
    let inv = v.partial_piv_lu().solve(faer::Mat::<c64>::identity(n, n));
    let mut order: Vec<usize> = (0..n).filter(|&i| s[i].im >= 0.0).collect();
    order.sort_by(|&i, &j| s[j].re.total_cmp(&s[i].re).then(s[i].im.total_cmp(&s[j].im)));
    order.truncate(k);
    Ok(order
        .into_iter()
        .map(|i| {
            // d lambda_i = (V^-1 dA V)_ii: G_jk = Re(Vinv_ij V_ki).
            let grad = DMatrix::from_fn(n, n, |j, l| (inv[(i, j)] * v[(l, i)]).re);
            let norm = |it: &mut dyn Iterator<Item = c64>| it.map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            let condition = norm(&mut (0..n).map(|j| inv[(i, j)])) * norm(&mut (0..n).map(|j| v[(j, i)]));
            Mode {
                value: s[i],
                grad,
                condition,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::norms::testing::{Rng, stable};

    #[test]
    fn abscissa_matches_an_independent_eigenvalue_solve() {
        let mut rng = Rng(11);
        for n in [2, 4, 7, 12, 20, 30] {
            let a = rng.matrix(n, n);
            let ours = spectral_abscissa(&a).unwrap();
            // nalgebra's real Schur form, not faer.
            let plain = a
                .complex_eigenvalues()
                .iter()
                .map(|l| l.re)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (ours - plain).abs() < 1e-10 * (1.0 + plain.abs()),
                "n = {n}: {ours} vs {plain}"
            );
            assert_eq!(leading_modes(&a, 1).unwrap()[0].value.re, ours);
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let mut rng = Rng(5);
        for n in [2, 3, 6, 10, 18, 30] {
            let g = stable(&mut rng, n, 1, 1, false);
            let modes = leading_modes(&g.a, 3).unwrap();
            let dir = rng.matrix(n, n);
            let h = 1e-6;
            // The leading mode (simple for random matrices): central difference of its real part.
            let alpha = |s: f64| spectral_abscissa(&(&g.a + &dir * s)).unwrap();
            let fd = (alpha(h) - alpha(-h)) / (2.0 * h);
            let an = modes[0].grad.dot(&dir);
            assert!(
                (fd - an).abs() < 1e-5 * (1.0 + an.abs()) * modes[0].condition,
                "n = {n}: analytic {an}, finite differences {fd}"
            );
        }
    }

    #[test]
    fn conjugate_pairs_appear_once_and_grad_is_exact_for_a_normal_matrix() {
        // Rotation-plus-damping blocks: eigenvalues -1 +- 2j and -3.
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.0, -2.0, -1.0, 0.0, 0.0, 0.0, -3.0]);
        let m = leading_modes(&a, 5).unwrap();
        assert_eq!(m.len(), 2);
        assert!((m[0].value - c64::new(-1.0, 2.0)).norm() < 1e-12);
        // Re(lambda) of [[a, b], [-b, a]] moves with (dA_11 + dA_22) / 2.
        assert!((m[0].grad[(0, 0)] - 0.5).abs() < 1e-12 && (m[0].grad[(1, 1)] - 0.5).abs() < 1e-12);
        assert!((m[0].condition - 1.0).abs() < 1e-10);
    }
}
