//! Frequency-domain and stability constraints of a design problem (seed 002, eqs.
//! (6)-(12)): `[[abscissa]]`, `[[hinf]]`, `[[h2]]` and `[[variance]]` tables, each on the
//! linearized closed loop of one or more plant variants.
//!
//! A transfer is named by its exogenous inputs (`from`) and performance outputs (`to`),
//! or by a loop-breaking point (`loop = "input"` or `"output"`, `transfer = "S"` or
//! `"T"`). Inputs: `ref(<regulated>)`, a control (additive at the plant input), or any
//! other FMU input (a disturbance). Outputs: an FMU output, a control (as the controller
//! computes it), or `error(<regulated>)`.
//!
//! Violations, all `<= 0` when met: abscissa `alpha(A_cl) - bound`; H-infinity
//! `peak / bound - 1`; H2 `||W T F||_2 / bound - 1`; variance `E[z^T W z] / bound - 1`.

use crate::controller::Controller;
use crate::norms::hinf::Band;
use crate::statespace::StateSpace;
use nalgebra::DMatrix;
use serde::Deserialize;

/// `[[abscissa]]`: `alpha(A_cl) <= bound` (1/s).
/// An exogenous input of a closed-loop transfer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// The reference of regulated output `i`.
    Reference(usize),
    /// FMU input `i` of the linearization (not a control): a disturbance.
    Disturbance(usize),
    /// Additive at the plant input of control `j` (loop broken at the plant input).
    PlantInput(usize),
    /// Additive on the controller's reading of channel `i` of `[z; y]` (loop broken at
    /// the plant output; sensor noise).
    ReadNoise(usize),
}

/// A performance output of a closed-loop transfer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// FMU output `i` of the linearization.
    Plant(usize),
    /// Control `j` as the controller computes it.
    Control(usize),
    /// Control `j` as the plant receives it (controller output plus plant-input injection).
    PlantInput(usize),
    /// Tracking error `r_i - z_i`.
    Error(usize),
    /// Channel `i` of `[z; y]` as the plant produces it.
    Read(usize),
    /// Channel `i` of `[z; y]` as the controller reads it (with the read noise).
    ReadNoisy(usize),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbscissaSpec {
    pub name: Option<String>,
    /// Plant variants (default: `["nominal"]`).
    #[serde(default)]
    pub variants: Vec<String>,
    /// `alpha_P` of eq. (11), 1/s; negative for a stability margin.
    pub bound: f64,
    #[serde(default)]
    pub hard: bool,
}

/// Where the loop is broken for `S` and `T`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum LoopAt {
    /// At the plant input (the controls): `T_i = K G (I + K G)^-1`, `S_i = (I + K G)^-1`.
    Input,
    /// At the plant outputs the controller reads (`[z; y]`): `T_o = G K (I + G K)^-1`.
    Output,
}

/// Sensitivity or complementary sensitivity.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum LoopTransfer {
    S,
    T,
}

/// A SISO transfer function.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TfSpec {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

/// A filter or weight: one transfer function for every channel, one per channel, or a
/// MIMO state space.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum WeightSpec {
    Tf(TfSpec),
    Diagonal(Vec<TfSpec>),
    StateSpace {
        a: Vec<Vec<f64>>,
        b: Vec<Vec<f64>>,
        c: Vec<Vec<f64>>,
        d: Vec<Vec<f64>>,
    },
}

/// `[[hinf]]`, `[[h2]]`, `[[variance]]`: a closed-loop transfer and its bound.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormSpec {
    pub name: Option<String>,
    #[serde(default)]
    pub variants: Vec<String>,
    #[serde(rename = "loop")]
    pub loop_at: Option<LoopAt>,
    pub transfer: Option<LoopTransfer>,
    #[serde(default)]
    pub from: Vec<String>,
    #[serde(default)]
    pub to: Vec<String>,
    /// Shaping filter before the inputs (e.g. a gust filter).
    pub filter: Option<WeightSpec>,
    /// Weight after the outputs.
    pub weight: Option<WeightSpec>,
    /// `[[hinf]]` only: `[w1, w2]` in rad/s (`inf` allowed), default `[0, inf]`.
    pub band: Option<[f64; 2]>,
    /// `[[variance]]` only: white-noise intensity per input (default 1).
    pub intensity: Option<Vec<f64>>,
    /// `[[variance]]` only: diagonal of the output weight `W` (default 1).
    pub output_weights: Option<Vec<f64>>,
    /// H-infinity: bound on the peak; H2: on the norm; variance: on `E[z^T W z]`.
    #[serde(default = "one")]
    pub bound: f64,
    #[serde(default)]
    pub hard: bool,
}

fn one() -> f64 {
    1.0
}

/// What is constrained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LtiKind {
    Abscissa,
    Hinf(Band),
    H2,
    Variance,
}

impl LtiKind {
    /// The table name in the problem file.
    pub fn label(&self) -> &'static str {
        match self {
            LtiKind::Abscissa => "abscissa",
            LtiKind::Hinf(_) => "hinf",
            LtiKind::H2 => "h2",
            LtiKind::Variance => "variance",
        }
    }
}

/// An input named by the file: resolved against the controller, or an FMU input resolved
/// against the linearization.
#[derive(Clone, Debug, PartialEq)]
pub enum InputName {
    Known(Input),
    Fmu(String),
}

/// An output named by the file.
#[derive(Clone, Debug, PartialEq)]
pub enum OutputName {
    Known(Output),
    Fmu(String),
}

/// A validated constraint.
#[derive(Clone, Debug)]
pub struct LtiConstraint {
    pub name: String,
    pub kind: LtiKind,
    pub variants: Vec<String>,
    pub hard: bool,
    pub bound: f64,
    pub inputs: Vec<InputName>,
    pub outputs: Vec<OutputName>,
    pub filter: StateSpace,
    pub weight: StateSpace,
}

fn inner<'a>(name: &'a str, prefix: &str) -> Option<&'a str> {
    name.strip_prefix(prefix)?.strip_prefix('(')?.strip_suffix(')')
}

fn weight(spec: &Option<WeightSpec>, channels: usize, what: &str) -> Result<StateSpace, String> {
    let tf = |t: &TfSpec| StateSpace::from_tf(&t.num, &t.den).map_err(|e| format!("{what}: {e}"));
    match spec {
        None => Ok(StateSpace::identity(channels)),
        Some(WeightSpec::Tf(t)) => {
            let g = tf(t)?;
            Ok(StateSpace::diagonal(&vec![g; channels]))
        }
        Some(WeightSpec::Diagonal(list)) => {
            if list.len() != channels {
                return Err(format!(
                    "{what}: {} transfer functions for {channels} channels",
                    list.len()
                ));
            }
            Ok(StateSpace::diagonal(
                &list.iter().map(tf).collect::<Result<Vec<_>, _>>()?,
            ))
        }
        Some(WeightSpec::StateSpace { a, b, c, d }) => {
            let m = |rows: &[Vec<f64>]| -> Result<DMatrix<f64>, String> {
                let cols = rows.first().map_or(0, Vec::len);
                if rows.iter().any(|r| r.len() != cols) {
                    return Err(format!("{what}: rows of different lengths"));
                }
                Ok(DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j]))
            };
            let (a, d) = (m(a)?, m(d)?);
            // A static weight may leave b and c empty.
            let b = if a.nrows() == 0 {
                DMatrix::zeros(0, d.ncols())
            } else {
                m(b)?
            };
            let c = if a.nrows() == 0 {
                DMatrix::zeros(d.nrows(), 0)
            } else {
                m(c)?
            };
            StateSpace::new(a, b, c, d).map_err(|e| format!("{what}: {e}"))
        }
    }
}

impl LtiConstraint {
    /// A validated `[[abscissa]]`.
    pub(super) fn abscissa(spec: &AbscissaSpec, index: usize) -> Result<Self, String> {
        if !spec.bound.is_finite() {
            return Err(format!("abscissa {}: the bound must be finite", index + 1));
        }
        Ok(LtiConstraint {
            name: spec
                .name
                .clone()
                .unwrap_or_else(|| format!("abscissa {}", index + 1)),
            kind: LtiKind::Abscissa,
            variants: variants(&spec.variants),
            hard: spec.hard,
            bound: spec.bound,
            inputs: Vec::new(),
            outputs: Vec::new(),
            filter: StateSpace::identity(0),
            weight: StateSpace::identity(0),
        })
    }

    /// A validated `[[hinf]]`, `[[h2]]` or `[[variance]]` (`table` names which).
    pub(super) fn norm(spec: &NormSpec, table: &str, index: usize, c: &Controller) -> Result<Self, String> {
        let name = spec
            .name
            .clone()
            .unwrap_or_else(|| format!("{table} {}", index + 1));
        let key = format!("{table} '{name}'");
        let err = |e: String| format!("{key}: {e}");
        if !(spec.bound > 0.0 && spec.bound.is_finite()) {
            return Err(err(format!(
                "the bound must be positive and finite, not {}",
                spec.bound
            )));
        }
        if spec.band.is_some() && table != "hinf" {
            return Err(err("band applies to [[hinf]] only".into()));
        }
        if (spec.intensity.is_some() || spec.output_weights.is_some()) && table != "variance" {
            return Err(err(
                "intensity and output_weights apply to [[variance]] only".into()
            ));
        }
        let (nu, nv) = (c.controls.len(), c.regulated.len() + c.measured.len());
        let (inputs, outputs): (Vec<InputName>, Vec<OutputName>) = match (spec.loop_at, spec.transfer) {
            (Some(at), Some(t)) => {
                if !spec.from.is_empty() || !spec.to.is_empty() {
                    return Err(err("give either loop and transfer, or from and to".into()));
                }
                match (at, t) {
                    (LoopAt::Input, t) => (
                        (0..nu).map(|j| InputName::Known(Input::PlantInput(j))).collect(),
                        (0..nu)
                            .map(|j| {
                                OutputName::Known(if t == LoopTransfer::T {
                                    Output::Control(j)
                                } else {
                                    Output::PlantInput(j)
                                })
                            })
                            .collect(),
                    ),
                    (LoopAt::Output, t) => (
                        (0..nv).map(|i| InputName::Known(Input::ReadNoise(i))).collect(),
                        (0..nv)
                            .map(|i| {
                                OutputName::Known(if t == LoopTransfer::T {
                                    Output::Read(i)
                                } else {
                                    Output::ReadNoisy(i)
                                })
                            })
                            .collect(),
                    ),
                }
            }
            (None, None) => {
                if spec.from.is_empty() || spec.to.is_empty() {
                    return Err(err("name the transfer: from and to, or loop and transfer".into()));
                }
                let inputs = spec
                    .from
                    .iter()
                    .map(|n| {
                        if let Some(z) = inner(n, "ref") {
                            c.regulated_index(z)
                                .map(|i| InputName::Known(Input::Reference(i)))
                        } else if let Some(j) = c.controls.iter().position(|u| u == n) {
                            Ok(InputName::Known(Input::PlantInput(j)))
                        } else {
                            Ok(InputName::Fmu(n.clone()))
                        }
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(&err)?;
                let outputs = spec
                    .to
                    .iter()
                    .map(|n| {
                        if let Some(z) = inner(n, "error") {
                            c.regulated_index(z).map(|i| OutputName::Known(Output::Error(i)))
                        } else if let Some(j) = c.controls.iter().position(|u| u == n) {
                            Ok(OutputName::Known(Output::Control(j)))
                        } else {
                            Ok(OutputName::Fmu(n.clone()))
                        }
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(&err)?;
                (inputs, outputs)
            }
            _ => return Err(err("loop and transfer go together".into())),
        };
        let mut filter = weight(&spec.filter, inputs.len(), "filter").map_err(&err)?;
        let mut weight = weight(&spec.weight, outputs.len(), "weight").map_err(&err)?;
        if filter.outputs() != inputs.len() || weight.inputs() != outputs.len() {
            return Err(err(format!(
                "the filter needs {} outputs and the weight {} inputs (the transfer is {} x {})",
                inputs.len(),
                outputs.len(),
                outputs.len(),
                inputs.len()
            )));
        }
        let diag = |v: &Option<Vec<f64>>, n: usize, what: &str| -> Result<Vec<f64>, String> {
            let v = v.clone().unwrap_or_else(|| vec![1.0; n]);
            if v.len() != n || v.iter().any(|x| !(*x >= 0.0 && x.is_finite())) {
                return Err(err(format!("{what} needs {n} values, each finite and >= 0")));
            }
            Ok(v.iter().map(|x| x.sqrt()).collect())
        };
        // E[z^T W z] under intensity V is ||W^1/2 T V^1/2||_2^2.
        let v = diag(&spec.intensity, filter.inputs(), "intensity")?;
        let w = diag(&spec.output_weights, weight.outputs(), "output_weights")?;
        for (j, s) in v.iter().enumerate() {
            filter.b.column_mut(j).scale_mut(*s);
            filter.d.column_mut(j).scale_mut(*s);
        }
        for (i, s) in w.iter().enumerate() {
            weight.c.row_mut(i).scale_mut(*s);
            weight.d.row_mut(i).scale_mut(*s);
        }
        let kind = match table {
            "hinf" => {
                let [low, high] = spec.band.unwrap_or([0.0, f64::INFINITY]);
                if !(low >= 0.0 && high > low && low.is_finite()) {
                    return Err(err(format!(
                        "band [{low}, {high}] must have 0 <= w1 < w2 (rad/s)"
                    )));
                }
                LtiKind::Hinf(Band { low, high })
            }
            "h2" => LtiKind::H2,
            _ => LtiKind::Variance,
        };
        Ok(LtiConstraint {
            name,
            kind,
            variants: variants(&spec.variants),
            hard: spec.hard,
            bound: spec.bound,
            inputs,
            outputs,
            filter,
            weight,
        })
    }
}

fn variants(v: &[String]) -> Vec<String> {
    if v.is_empty() {
        vec!["nominal".into()]
    } else {
        v.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ControllerFile;

    fn controller() -> Controller {
        Controller::new(&ControllerFile {
            controls: vec!["u".into()],
            regulated: vec!["z".into()],
            measured: vec!["y".into()],
            ki: Some(vec![vec![1.0]]),
            kx: Some(vec![vec![0.0]]),
            ..ControllerFile::default()
        })
        .unwrap()
    }

    fn spec(toml_text: &str) -> NormSpec {
        toml::from_str(toml_text).unwrap()
    }

    #[test]
    fn names_resolve_to_points() {
        let c = controller();
        let k = LtiConstraint::norm(
            &spec("from = [\"ref(z)\", \"u\", \"gust\"]\nto = [\"error(z)\", \"u\", \"z\"]\nbound = 2.0"),
            "h2",
            0,
            &c,
        )
        .unwrap();
        assert_eq!(
            k.inputs,
            [
                InputName::Known(Input::Reference(0)),
                InputName::Known(Input::PlantInput(0)),
                InputName::Fmu("gust".into())
            ]
        );
        assert_eq!(
            k.outputs,
            [
                OutputName::Known(Output::Error(0)),
                OutputName::Known(Output::Control(0)),
                OutputName::Fmu("z".into())
            ]
        );
        assert_eq!(
            (k.name.as_str(), k.kind, k.variants.clone()),
            ("h2 1", LtiKind::H2, vec!["nominal".to_string()])
        );
        let t = LtiConstraint::norm(
            &spec("loop = \"output\"\ntransfer = \"T\"\nband = [100.0, inf]"),
            "hinf",
            1,
            &c,
        )
        .unwrap();
        assert_eq!(t.inputs.len(), 2, "one channel per controller reading: z and y");
        assert_eq!(
            t.kind,
            LtiKind::Hinf(Band {
                low: 100.0,
                high: f64::INFINITY
            })
        );
    }

    #[test]
    fn a_scalar_filter_is_applied_per_channel_and_variance_weights_fold_in() {
        let c = controller();
        let k = LtiConstraint::norm(
            &spec("from = [\"g1\", \"g2\"]\nto = [\"z\"]\nfilter = { num = [1.0], den = [1.0, 1.0] }\nintensity = [4.0, 9.0]\noutput_weights = [16.0]"),
            "variance",
            0,
            &c,
        )
        .unwrap();
        assert_eq!(
            (k.filter.states(), k.filter.inputs(), k.filter.outputs()),
            (2, 2, 2)
        );
        assert_eq!(k.filter.b[(1, 1)], 3.0, "sqrt of the intensity");
        assert_eq!(k.weight.d[(0, 0)], 4.0, "sqrt of the weight");
    }

    #[test]
    fn misuse_is_named() {
        let c = controller();
        let e = |t: &str, table: &str| LtiConstraint::norm(&spec(t), table, 0, &c).unwrap_err();
        assert!(
            e("from = [\"u\"]\nto = [\"z\"]\nband = [1.0, 2.0]", "h2").contains("band applies to [[hinf]]")
        );
        assert!(e("loop = \"input\"", "hinf").contains("go together"));
        assert!(e("from = [\"ref(q)\"]\nto = [\"z\"]", "hinf").contains("'q' is not a regulated output"));
        assert!(e("from = [\"u\"]\nto = [\"z\"]\nbound = -1.0", "hinf").contains("positive"));
        assert!(e("from = [\"u\"]\nto = [\"z\"]\nband = [5.0, 1.0]", "hinf").contains("0 <= w1 < w2"));
        assert!(
            e("from = [\"u\"]\nto = [\"z\"]\nweight = [{ num = [1.0], den = [1.0] }, { num = [1.0], den = [1.0] }]", "hinf")
                .contains("2 transfer functions for 1 channels")
        );
    }
}
