//! The H2 norm of a stable, strictly proper system (seed 002, eqs. (9)-(10)) and its
//! gradient through the adjoint Lyapunov equation.
//!
//! With the controllability Gramian `P` (`A P + P A^T + B B^T = 0`) and the observability
//! Gramian `Q` (`A^T Q + Q A + C^T C = 0`), `J = ||G||_2^2 = tr(C P C^T)` and
//! `dJ = <2 Q P, dA> + <2 Q B, dB> + <2 C P, dC>`. `J` is also the steady-state output
//! variance `E[y^T y]` under unit-intensity white noise at the inputs (seed 001).

use super::error::NormError;
use super::{MatrixGradient, abscissa, lyapunov};
use crate::statespace::StateSpace;
use nalgebra::DMatrix;

/// `J = ||G||_2^2 = tr(C P C^T)` alone (one Lyapunov equation); infinite for an unstable
/// system, which the Lyapunov solver detects, so stable systems need no eigenvalue solve.
pub fn squared_value(sys: &StateSpace) -> Result<f64, NormError> {
    let p = stable(sys, || lyapunov::solve(&sys.a, &(&sys.b * sys.b.transpose())))?;
    Ok(p.map_or(f64::INFINITY, |p| trace_cpc(sys, &p)))
}

/// `J = ||G||_2^2` with its gradient (both Gramians, in one sign iteration); infinite
/// (with a zero gradient) for an unstable system.
pub fn squared_norm(sys: &StateSpace) -> Result<(f64, MatrixGradient), NormError> {
    let gramians = stable(sys, || {
        let (bb, cc) = (&sys.b * sys.b.transpose(), sys.c.transpose() * &sys.c);
        lyapunov::solve_both(&sys.a, &bb, &cc)
    })?;
    let Some((p, q)) = gramians else {
        return Ok((
            f64::INFINITY,
            MatrixGradient::zeros(sys.states(), sys.inputs(), sys.outputs()),
        ));
    };
    let j = trace_cpc(sys, &p);
    let grad = MatrixGradient {
        a: &q * &p * 2.0,
        b: &q * &sys.b * 2.0,
        c: &sys.c * &p * 2.0,
        d: DMatrix::zeros(sys.outputs(), sys.inputs()),
    };
    Ok((j, grad))
}

/// A transfer with direct feedthrough has an infinite H2 norm: an error.
fn no_feedthrough(sys: &StateSpace) -> Result<(), NormError> {
    match sys.d.iter().all(|&v| v == 0.0) {
        true => Ok(()),
        false => Err(NormError::Undefined(
            "the H2 norm of a transfer with direct feedthrough (D != 0) is infinite".into(),
        )),
    }
}

/// What `solve` gives (Lyapunov solutions of `sys`), or `None` where it fails because `A`
/// is unstable; a transfer with direct feedthrough is an error.
fn stable<T>(sys: &StateSpace, solve: impl FnOnce() -> Result<T, NormError>) -> Result<Option<T>, NormError> {
    no_feedthrough(sys)?;
    match solve() {
        Ok(x) => Ok(Some(x)),
        Err(_) if abscissa::spectral_abscissa(&sys.a)? >= 0.0 => Ok(None),
        Err(e) => Err(e),
    }
}

fn trace_cpc(sys: &StateSpace, p: &DMatrix<f64>) -> f64 {
    (&sys.c * p * sys.c.transpose()).trace().max(0.0)
}

/// `||G||_2` with its gradient.
pub fn norm(sys: &StateSpace) -> Result<(f64, MatrixGradient), NormError> {
    let (j, g) = squared_norm(sys)?;
    let n = j.sqrt();
    Ok((n, if n > 0.0 { g.scaled(0.5 / n) } else { g }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::discretize;
    use crate::norms::testing::{Rng, stable};

    /// `int_0^inf ||C e^{At} B||_F^2 dt` by the composite Simpson rule on the exact
    /// samples of the impulse response, far enough out that it has decayed.
    fn impulse_energy(sys: &StateSpace) -> f64 {
        let alpha = abscissa::spectral_abscissa(&sys.a).unwrap();
        let horizon = 40.0 / alpha.abs();
        let steps = 40000;
        let h = horizon / steps as f64;
        let (ad, _) = discretize(&sys.a, &sys.b, h);
        let mut x = sys.b.clone();
        let mut total = 0.0;
        for k in 0..=steps {
            let e = (&sys.c * &x).norm_squared();
            let w = if k == 0 || k == steps {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            total += w * e;
            x = &ad * x;
        }
        total * h / 3.0
    }

    #[test]
    fn norm_matches_the_impulse_response_energy() {
        let mut rng = Rng(21);
        for n in [2, 3, 5, 8, 12, 17, 24, 30] {
            let sys = stable(&mut rng, n, 2, 2, false);
            let (j, _) = squared_norm(&sys).unwrap();
            assert_eq!(j, squared_value(&sys).unwrap(), "n = {n}: the value alone");
            let e = impulse_energy(&sys);
            assert!((j - e).abs() < 1e-6 * e, "n = {n}: Lyapunov {j} vs impulse {e}");
        }
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let mut rng = Rng(17);
        for n in [2, 4, 9, 16, 30] {
            let sys = stable(&mut rng, n, 3, 2, false);
            let (v, grad) = norm(&sys).unwrap();
            let dir = (rng.matrix(n, n), rng.matrix(n, 3), rng.matrix(2, n));
            let at = |h: f64| {
                let moved = StateSpace::new(
                    &sys.a + &dir.0 * h,
                    &sys.b + &dir.1 * h,
                    &sys.c + &dir.2 * h,
                    sys.d.clone(),
                )
                .unwrap();
                norm(&moved).unwrap().0
            };
            let h = 1e-6;
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let an = grad.a.dot(&dir.0) + grad.b.dot(&dir.1) + grad.c.dot(&dir.2);
            assert!(
                (fd - an).abs() < 1e-6 * (1.0 + an.abs()),
                "n = {n}: {an} vs {fd} (norm {v})"
            );
        }
    }

    #[test]
    fn feedthrough_is_an_error_and_instability_infinite() {
        let g = StateSpace::from_tf(&[1.0, 0.0], &[1.0, 1.0]).unwrap();
        assert!(squared_norm(&g).unwrap_err().to_string().contains("feedthrough"));
        assert!(squared_value(&g).unwrap_err().to_string().contains("feedthrough"));
        for den in [[1.0, -1.0], [1.0, 0.0]] {
            let u = StateSpace::from_tf(&[1.0], &den).unwrap();
            assert_eq!(squared_norm(&u).unwrap().0, f64::INFINITY, "{den:?}");
            assert_eq!(squared_value(&u).unwrap(), f64::INFINITY, "{den:?}");
            assert_eq!(norm(&u).unwrap().0, f64::INFINITY);
        }
        // 1 / (s + a): ||G||_2^2 = 1 / (2 a).
        let g = StateSpace::from_tf(&[1.0], &[1.0, 4.0]).unwrap();
        assert!((squared_norm(&g).unwrap().0 - 0.125).abs() < 1e-15);
    }
}
