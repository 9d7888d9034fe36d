//! The frequency-domain and stability constraints at a design: one [`LtiCheck`] per
//! constraint and plant variant gives the value, the tangent pieces (analytic gradients
//! through the closed-loop interconnection) and the curves for the plots.
//!
//! H-infinity and H2 measures are norms of a stable closed loop: when the linearized loop
//! is unstable they are infinite (the line search then rejects the step), and asking for
//! their pieces there is an error, since the norm has no gradient.

use super::interconnect::{ClosedLoop, Generalized, Selection, along_difference};
use crate::controller::Controller;
use crate::design::problem::lti_constraint::{Input, InputName, LtiConstraint, LtiKind, Output, OutputName};
use crate::design::problem::space::DesignSpace;
use crate::design::settings::Options;
use crate::design::solver::function::Piece;
use crate::linearize::Linearization;
use crate::norms::hinf::{self, Band};
use crate::norms::{MatrixGradient, abscissa, h2};
use faer::c64;

/// The value of one constraint on one variant.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LtiValue {
    pub name: String,
    pub variant: String,
    /// The table name of the constraint (`LtiKind::label`).
    pub kind: String,
    pub hard: bool,
    /// The spectral abscissa (1/s), the peak singular value, the H2 norm or the variance.
    pub measure: f64,
    /// Signed violation, `<= 0` when met.
    pub violation: f64,
    /// H-infinity: where the peak is (rad/s); abscissa: imaginary part of the leading pole.
    pub frequency: Option<f64>,
}

/// What a plot of one check shows.
#[derive(Clone, Debug)]
pub enum LtiCurve {
    /// `sigma_max` of the weighted transfer over frequency, with the bound on the band
    /// and the frequencies kept in the tangent program.
    Sigma {
        frequencies: Vec<f64>,
        sigma: Vec<f64>,
        band: Band,
        bound: f64,
        active: Vec<(f64, f64)>,
    },
    /// Closed-loop poles with the abscissa bound.
    Poles { poles: Vec<c64>, bound: f64 },
    /// A norm without a plot of its own.
    None,
}

/// A designed FMU parameter's central-difference step: the variant's linearizations at
/// `kappa + h e_index` and `kappa - h e_index`, `width` apart.
pub struct ParameterStep<'l> {
    pub index: usize,
    pub plus: &'l Linearization,
    pub minus: &'l Linearization,
    pub width: f64,
}

/// One constraint on one plant variant, its names resolved; the generalized plant is
/// built on each variant linearization (which changes with designed FMU parameters).
pub struct LtiCheck {
    pub constraint: usize,
    pub variant: String,
    /// How every linearization of the variant connects into the constraint's plant.
    selection: Selection,
}

impl LtiCheck {
    /// Resolves the names of `k` against the linearization of `variant`.
    pub(super) fn new(
        k: &LtiConstraint,
        constraint: usize,
        variant: &str,
        lin: &Linearization,
        c: &Controller,
    ) -> Result<Self, String> {
        let err = |e: String| format!("{} '{}': {e}", k.kind.label(), k.name);
        let inputs = k
            .inputs
            .iter()
            .map(|i| match i {
                InputName::Known(i) => Ok(*i),
                InputName::Fmu(n) => lin
                    .inputs
                    .iter()
                    .position(|x| x == n)
                    .map(Input::Disturbance)
                    .ok_or_else(|| format!("'{n}' is neither an FMU input nor ref(<regulated output>)")),
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        let outputs = k
            .outputs
            .iter()
            .map(|o| match o {
                OutputName::Known(o) => Ok(*o),
                OutputName::Fmu(n) => lin
                    .outputs
                    .iter()
                    .position(|x| x == n)
                    .map(Output::Plant)
                    .ok_or_else(|| {
                        format!("'{n}' is neither an FMU output, a control nor error(<regulated output>)")
                    }),
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        let check = LtiCheck {
            constraint,
            variant: variant.to_owned(),
            selection: Selection::new(lin, c, &inputs, &outputs).map_err(err)?,
        };
        check.plant(k, lin)?;
        Ok(check)
    }

    /// The constraint's plant on `lin`: the generalized plant, weighted unless the
    /// constraint is a stability one.
    fn plant(&self, k: &LtiConstraint, lin: &Linearization) -> Result<Generalized, String> {
        let plain = self.selection.apply(lin);
        if k.kind == LtiKind::Abscissa {
            Ok(plain)
        } else {
            plain
                .weighted(&k.filter, &k.weight)
                .map_err(|e| format!("{} '{}': {e}", k.kind.label(), k.name))
        }
    }

    /// The adjoint of [`LtiCheck::plant`] at `lin`.
    fn plant_adjoint(&self, k: &LtiConstraint, lin: &Linearization, g: &Generalized) -> MatrixGradient {
        if k.kind == LtiKind::Abscissa {
            self.selection.adjoint(g)
        } else {
            let n = lin.a.nrows();
            self.selection
                .adjoint(&Generalized::unweighted_gradient(g, n, &k.filter, &k.weight))
        }
    }

    fn close(&self, k: &LtiConstraint, c: &Controller, lin: &Linearization) -> Result<ClosedLoop, String> {
        self.plant(k, lin)?
            .close(c)
            .map_err(|e| format!("{} '{}' ({}): {e}", k.kind.label(), k.name, self.variant))
    }

    /// The error for the pieces of a norm on an unstable closed loop.
    fn unstable(&self, k: &LtiConstraint, cl: &ClosedLoop) -> String {
        let alpha = abscissa::spectral_abscissa(&cl.sys.a).unwrap_or(f64::NAN);
        format!(
            "{} '{}' ({}): the linearized closed loop is unstable (spectral abscissa {alpha:.4e} 1/s), so the \
             norm is infinite and has no gradient; start from a stabilizing design (an [[abscissa]] \
             constraint alone can find one)",
            k.kind.label(),
            k.name,
            self.variant
        )
    }

    /// The constraint's value at controller `c`.
    pub(super) fn value(
        &self,
        k: &LtiConstraint,
        c: &Controller,
        lin: &Linearization,
        hard: bool,
    ) -> Result<LtiValue, String> {
        let cl = self.close(k, c, lin)?;
        let mut frequency = None;
        let measure = match k.kind {
            LtiKind::Abscissa => {
                let leading = abscissa::eigenvalues(&cl.sys.a)
                    .map_err(|e| e.to_string())?
                    .first()
                    .copied();
                frequency = leading.map(|l| l.im.abs());
                leading.map_or(f64::NEG_INFINITY, |l| l.re)
            }
            LtiKind::Hinf(_) if abscissa::spectral_abscissa(&cl.sys.a).map_err(|e| e.to_string())? >= 0.0 => {
                f64::INFINITY
            }
            LtiKind::Hinf(band) => {
                let p = hinf::peak(&cl.sys, band).map_err(|e| e.to_string())?;
                frequency = Some(p.frequency);
                p.value
            }
            LtiKind::H2 => h2::squared_value(&cl.sys).map_err(|e| e.to_string())?.sqrt(),
            LtiKind::Variance => h2::squared_value(&cl.sys).map_err(|e| e.to_string())?,
        };
        Ok(LtiValue {
            name: k.name.clone(),
            variant: self.variant.clone(),
            kind: k.kind.label().to_owned(),
            hard,
            measure,
            violation: violation(k, measure),
            frequency,
        })
    }

    /// The tangent pieces at controller `c`: the leading modes (abscissa), the peak and
    /// local peaks with every singular value of their top cluster (H-infinity), or the
    /// value with its gradient (H2, variance).
    ///
    /// Gains get their gradients through the interconnection; each designed FMU parameter
    /// gets the gradient through the closed loop, the weights and the connection back to
    /// the linearization ([`ClosedLoop::plant_gradient`], then the adjoints of the
    /// weighting and of [`Selection::apply`]) applied to the central difference of the
    /// linearization over its `steps`: a re-linearization per step, but no plant built, no
    /// loop closed and no norm or eigenvalue computed again.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pieces(
        &self,
        k: &LtiConstraint,
        c: &Controller,
        lin: &Linearization,
        steps: &[ParameterStep],
        space: &DesignSpace,
        o: &Options,
        hard: bool,
    ) -> Result<Vec<Piece>, String> {
        let cl = self.close(k, c, lin)?;
        let order = c.order();
        let piece = |value: f64, g: &MatrixGradient| {
            let mut grad = cl.design_gradient(space, order, g);
            if !steps.is_empty() {
                let through = self.plant_adjoint(k, lin, &cl.plant_gradient(g));
                for s in steps {
                    grad[s.index] = along_difference(&through, s.plus, s.minus, s.width);
                }
            }
            Piece { value, grad, hard }
        };
        if matches!(k.kind, LtiKind::Hinf(_))
            && abscissa::spectral_abscissa(&cl.sys.a).map_err(|e| e.to_string())? >= 0.0
        {
            return Err(self.unstable(k, &cl));
        }
        let (n, m, p) = (cl.sys.states(), cl.sys.inputs(), cl.sys.outputs());
        Ok(match k.kind {
            LtiKind::Abscissa => abscissa::leading_modes(&cl.sys.a, o.modes_per_abscissa.max(1))
                .map_err(|e| e.to_string())?
                .into_iter()
                .map(|mode| {
                    let g = MatrixGradient {
                        a: mode.grad,
                        ..MatrixGradient::zeros(n, m, p)
                    };
                    piece(mode.value.re - k.bound, &g)
                })
                .collect(),
            LtiKind::Hinf(band) => {
                let mut out = Vec::new();
                for w in kept_frequencies(&cl, band, o.peaks_per_band)? {
                    for (s, g) in hinf::top_singular_gradients(&cl.sys, w).map_err(|e| e.to_string())? {
                        out.push(piece(s / k.bound - 1.0, &g.scaled(1.0 / k.bound)));
                    }
                }
                out
            }
            LtiKind::H2 | LtiKind::Variance => {
                let (v, g) = if k.kind == LtiKind::H2 {
                    h2::norm(&cl.sys).map_err(|e| e.to_string())?
                } else {
                    h2::squared_norm(&cl.sys).map_err(|e| e.to_string())?
                };
                if !v.is_finite() {
                    return Err(self.unstable(k, &cl));
                }
                vec![piece(v / k.bound - 1.0, &g.scaled(1.0 / k.bound))]
            }
        })
    }

    /// What the report plots for this check at controller `c`.
    pub(super) fn curve(
        &self,
        k: &LtiConstraint,
        c: &Controller,
        lin: &Linearization,
        o: &Options,
    ) -> Result<LtiCurve, String> {
        let cl = self.close(k, c, lin)?;
        Ok(match k.kind {
            LtiKind::Abscissa => LtiCurve::Poles {
                poles: abscissa::eigenvalues(&cl.sys.a).map_err(|e| e.to_string())?,
                bound: k.bound,
            },
            LtiKind::Hinf(band) => {
                let wide = hinf::grid(
                    &cl.sys,
                    Band {
                        low: 0.0,
                        high: f64::INFINITY,
                    },
                );
                let (lo, hi) = (
                    wide[1].min(band.low.max(1e-3)),
                    wide[wide.len() - 1].max(if band.low > 0.0 { 10.0 * band.low } else { 0.0 }),
                );
                let frequencies: Vec<f64> =
                    (0..=400).map(|i| lo * (hi / lo).powf(i as f64 / 400.0)).collect();
                let sigma = frequencies.iter().map(|&w| hinf::sigma_max(&cl.sys, w)).collect();
                let active = kept_frequencies(&cl, band, o.peaks_per_band)?
                    .into_iter()
                    .filter(|w| w.is_finite())
                    .map(|w| (w, hinf::sigma_max(&cl.sys, w)))
                    .collect();
                LtiCurve::Sigma {
                    frequencies,
                    sigma,
                    band,
                    bound: k.bound,
                    active,
                }
            }
            _ => LtiCurve::None,
        })
    }
}

/// The violation of `k` for a measured value.
fn violation(k: &LtiConstraint, measure: f64) -> f64 {
    match k.kind {
        LtiKind::Abscissa => measure - k.bound,
        _ => measure / k.bound - 1.0,
    }
}

/// The peak frequency and the largest `count` local peaks of the grid, at least 1% apart.
fn kept_frequencies(cl: &ClosedLoop, band: Band, count: usize) -> Result<Vec<f64>, String> {
    let peak = hinf::peak(&cl.sys, band).map_err(|e| e.to_string())?;
    let mut kept = vec![peak.frequency];
    for &(w, _) in peak.local.iter().take(count) {
        if kept.iter().all(|&k| (w - k).abs() > 0.01 * k.min(w)) {
            kept.push(w);
        }
    }
    Ok(kept)
}
