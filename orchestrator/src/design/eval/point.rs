//! One evaluated design ([`Point`]): its responses, envelope violations and
//! frequency-domain values; and the sensitivities of its responses ([`Sensitivities`]).

use super::envelope::{Violation, signal_at, signal_values};
use super::error::EvalError;
use super::gain_sensitivity::GainSensitivity;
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

/// `d F / d kappa_j` of a response objective `F` from the sensitivity `dz` of its signal
/// (on the samples [`signal_values`] gives).
pub(super) fn objective_slope(obj: &Objective, traj: &Trajectory, dz: &[f64]) -> Result<f64, EvalError> {
    let Objective::Response { signal, kind, .. } = obj else {
        return Err(EvalError::Measure("not a response objective".into()));
    };
    let (t, z) = signal_values(traj, signal)?;
    let n = z.len();
    Ok(match kind {
        ObjectiveKind::Final => dz[n - 1],
        ObjectiveKind::IntegralSquare => (0..n.saturating_sub(1))
            .map(|k| (t[k + 1] - t[k]) * (z[k] * dz[k] + z[k + 1] * dz[k + 1]))
            .sum(),
    })
}

/// Responses at a design and their sensitivities: finite differences of perturbed
/// responses, or exact for the gains of a scenario on a linearization.
#[derive(Debug, PartialEq)]
pub struct Sensitivities {
    /// Perturbation of each design variable.
    pub steps: Vec<f64>,
    pub central: bool,
    /// One response per scenario at the design.
    pub nominal: Vec<Trajectory>,
    /// Per scenario, per variable: the response with it perturbed by `+h_j` (then by
    /// `-h_j`, if central); none where `exact` has the variable.
    pub perturbed: Vec<Vec<Vec<Trajectory>>>,
    /// Per scenario: the exact gain sensitivities of a scenario on a linearization.
    pub exact: Vec<Option<GainSensitivity>>,
}

impl Sensitivities {
    /// The exact sensitivities of scenario `s` if they cover variable `j`.
    fn exact(&self, s: usize, j: usize) -> Option<&GainSensitivity> {
        self.exact[s].as_ref().filter(|e| e.covers(j))
    }

    /// `d F / d kappa_j` of a functional `F` of the response of scenario `s`, by finite
    /// differences.
    fn difference<E>(&self, s: usize, j: usize, f: impl Fn(&Trajectory) -> Result<f64, E>) -> Result<f64, E> {
        let h = self.steps[j];
        let perturbed = &self.perturbed[s][j];
        Ok(if self.central {
            (f(&perturbed[0])? - f(&perturbed[1])?) / (2.0 * h)
        } else {
            (f(&perturbed[0])? - f(&self.nominal[s])?) / h
        })
    }

    /// `d F / d kappa_j` of the response objective `obj` on scenario `s`.
    pub fn objective_derivative(&self, s: usize, j: usize, obj: &Objective) -> Result<f64, EvalError> {
        let Objective::Response { signal, .. } = obj else {
            return Err(EvalError::Measure("not a response objective".into()));
        };
        if self.exact(s, j).is_some() {
            objective_slope(obj, &self.nominal[s], &self.derivative(s, signal, j)?)
        } else {
            self.difference(s, j, |t| objective_value(obj, t))
        }
    }

    /// `d signal / d kappa_j` of scenario `s` at sample `k`.
    pub fn derivative_at(&self, s: usize, signal: &SignalRef, j: usize, k: usize) -> Result<f64, EvalError> {
        let nominal = &self.nominal[s];
        let column = nominal.index(&signal.column).ok_or_else(|| {
            EvalError::Measure(format!(
                "no signal '{}' in the closed-loop response",
                signal.column
            ))
        })?;
        let Some(exact) = self.exact(s, j) else {
            return self.difference(s, j, |t| Ok(signal_at(t, column, signal.rate, k)));
        };
        let at = |k: usize| {
            exact.at(column, j, k).ok_or_else(|| {
                EvalError::Measure(format!(
                    "no exact sensitivity of '{}' was computed",
                    signal.column
                ))
            })
        };
        Ok(if signal.rate {
            (at(k + 1)? - at(k)?) / (nominal.time[k + 1] - nominal.time[k])
        } else {
            at(k)?
        })
    }

    /// `d signal / d kappa_j` on the grid of scenario `s`.
    pub fn derivative(&self, s: usize, signal: &SignalRef, j: usize) -> Result<Vec<f64>, EvalError> {
        let n = self.nominal[s].len() - signal.rate as usize;
        (0..n).map(|k| self.derivative_at(s, signal, j, k)).collect()
    }
}
