//! One evaluated design ([`Point`]): its responses, envelope violations and
//! frequency-domain values; and the responses at its perturbations ([`Sensitivities`]).

use super::envelope::{Violation, signal_at, signal_values};
use super::error::EvalError;
use super::lti_evaluate::LtiValue;
use crate::design::problem::{Objective, ObjectiveKind, SignalRef};
use crate::design::solver::function::Evaluated;
use crate::trajectory::Trajectory;

/// Responses and constraint values at one design.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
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

impl Evaluated for Point {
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

/// The value of a response objective on its scenario's response.
pub(super) fn objective_value(obj: &Objective, traj: &Trajectory) -> Result<f64, EvalError> {
    let Objective::Response { signal, kind, .. } = obj else {
        return Err(EvalError::Measure("not a response objective".into()));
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
    pub fn derivative_of<E>(
        &self,
        s: usize,
        j: usize,
        f: impl Fn(&Trajectory) -> Result<f64, E>,
    ) -> Result<f64, E> {
        let h = self.steps[j];
        Ok(if self.central {
            (f(self.perturbed(s, j, false))? - f(self.perturbed(s, j, true))?) / (2.0 * h)
        } else {
            (f(self.perturbed(s, j, false))? - f(&self.nominal[s])?) / h
        })
    }

    /// `d signal / d kappa_j` of scenario `s` at sample `k`.
    pub fn derivative_at(&self, s: usize, signal: &SignalRef, j: usize, k: usize) -> Result<f64, EvalError> {
        let column = self.nominal[s].index(&signal.column).ok_or_else(|| {
            EvalError::Measure(format!(
                "no signal '{}' in the closed-loop response",
                signal.column
            ))
        })?;
        self.derivative_of(s, j, |t| Ok(signal_at(t, column, signal.rate, k)))
    }

    /// `d signal / d kappa_j` on the grid of scenario `s`.
    pub fn derivative(&self, s: usize, signal: &SignalRef, j: usize) -> Result<Vec<f64>, EvalError> {
        let n = self.nominal[s].len() - signal.rate as usize;
        (0..n).map(|k| self.derivative_at(s, signal, j, k)).collect()
    }
}
