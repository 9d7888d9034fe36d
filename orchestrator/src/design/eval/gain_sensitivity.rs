//! Exact sensitivities of a scenario run on a plant linearization to the controller's
//! gain entries.
//!
//! On a linearization, the closed loop that [`crate::simulate::run`] steps is a linear
//! recursion for fixed gains: the zero-order-hold plant `dx+ = Ad dx + Bd du`, its outputs
//! `y = y0 + C dx + D du` read before the control is set, and the controller, sampled
//! every `every` steps, advanced by forward Euler `xK += dt (A_K xK + B_K v)` and setting
//! `u = C_K xK + D_K v` with `v = (r - z, y)`. Differentiating that recursion along the
//! recorded response gives `d column / d gain` at every row for all gains at once, in one
//! pass of small matrix products: no perturbed simulation per gain and no truncation
//! error. FMU parameters change the linearization itself, so they keep finite differences.

use crate::controller::Controller;
use crate::design::problem::space::{DesignSpace, Gain, Target};
use crate::linearize::Linearization;
use crate::lti::{LtiModel, step_key};
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};

/// What a recorded column is in the linear loop.
#[derive(Clone, Copy, Debug)]
enum Source {
    /// Row of the plant outputs the recursion carries.
    Output(usize),
    /// Index among the controls.
    Control(usize),
    /// A reference `ref(z)`: it does not depend on the gains.
    Reference,
}

/// Which columns of a linearized scenario's response carry what, resolved before the
/// run: the regulated and measured outputs the controller reads, the controls it sets
/// and the columns whose sensitivities are wanted.
#[derive(Clone, Debug)]
pub struct LoopPlan {
    /// Linearization output rows the recursion carries.
    rows: Vec<usize>,
    /// Linearization input index of each control.
    controls: Vec<usize>,
    /// Per regulated output: its response column, its reference's column, its carried row.
    regulated: Vec<(usize, usize, usize)>,
    /// Per measured output: its response column and its carried row.
    measured: Vec<(usize, usize)>,
    /// Wanted response columns and what they are.
    wanted: Vec<(usize, Source)>,
}

impl LoopPlan {
    /// The plan for a response with columns `names` on `lin` under controller `c`, for the
    /// columns `wanted`; `None` if a regulated, measured or wanted column is not a Real
    /// output of the linearization, a control or a reference (the scenario then keeps
    /// finite differences).
    pub fn new(lin: &Linearization, c: &Controller, names: &[String], wanted: &[usize]) -> Option<Self> {
        let column = |name: &str| names.iter().position(|n| n == name);
        let mut rows: Vec<usize> = Vec::new();
        let mut carry = |name: &str| -> Option<usize> {
            let row = lin.outputs.iter().position(|o| o == name)?;
            Some(rows.iter().position(|&r| r == row).unwrap_or_else(|| {
                rows.push(row);
                rows.len() - 1
            }))
        };
        let regulated = (c.regulated.iter())
            .map(|z| Some((column(z)?, column(&format!("ref({z})"))?, carry(z)?)))
            .collect::<Option<Vec<_>>>()?;
        let measured = (c.measured.iter())
            .map(|y| Some((column(y)?, carry(y)?)))
            .collect::<Option<Vec<_>>>()?;
        let controls = (c.controls.iter())
            .map(|u| lin.inputs.iter().position(|i| i == u))
            .collect::<Option<Vec<_>>>()?;
        let wanted = (wanted.iter())
            .map(|&k| {
                let name = names.get(k)?;
                let source = if let Some(i) = c.controls.iter().position(|u| u == name) {
                    Source::Control(i)
                } else if name.starts_with("ref(") {
                    Source::Reference
                } else {
                    Source::Output(carry(name)?)
                };
                Some((k, source))
            })
            .collect::<Option<Vec<_>>>()?;
        Some(LoopPlan {
            rows,
            controls,
            regulated,
            measured,
            wanted,
        })
    }

    /// Differentiates the loop of `model` under controller `c` (sampled every `every`
    /// rows) along its recorded response `traj`, for the gains of `space`.
    pub fn run(
        &self,
        model: &LtiModel,
        c: &Controller,
        space: &DesignSpace,
        traj: &Trajectory,
        every: usize,
    ) -> GainSensitivity {
        let lin = model.linearization();
        let gains: Vec<(usize, Gain, usize, usize)> = (space.vars.iter().enumerate())
            .filter_map(|(j, v)| match v.target {
                Target::Gain { gain, row, col } => Some((j, gain, row, col)),
                Target::Parameter { .. } => None,
            })
            .collect();
        let mut column_of = vec![None; space.vars.len()];
        for (g, &(j, ..)) in gains.iter().enumerate() {
            column_of[j] = Some(g);
        }
        let (n, q, nk) = (lin.states.len(), gains.len(), c.order());
        let (nz, nv, nu) = (
            c.regulated.len(),
            c.regulated.len() + c.measured.len(),
            c.controls.len(),
        );
        // Every sensitivity is held transposed, one row per gain, so that each product
        // runs along the gains (long, contiguous columns) rather than the few states.
        let cr = DMatrix::from_fn(n, self.rows.len(), |k, i| lin.c[(self.rows[i], k)]);
        let dr = DMatrix::from_fn(nu, self.rows.len(), |k, i| {
            lin.d[(self.rows[i], self.controls[k])]
        });
        let (ak, bk, ck, dk) = (
            c.ak.transpose(),
            c.bk.transpose(),
            c.ck.transpose(),
            c.dk.transpose(),
        );
        // Of the plant state, the carried outputs, the controller state, its input v and
        // the held controls.
        let (mut sx, mut next) = (DMatrix::zeros(q, n), DMatrix::zeros(q, n));
        let mut so = DMatrix::zeros(q, self.rows.len());
        let (mut sxk, mut dsxk) = (DMatrix::zeros(q, nk), DMatrix::zeros(q, nk));
        let mut sv = DMatrix::zeros(q, nv);
        let mut su = DMatrix::zeros(q, nu);
        // The nominal controller state and input, rebuilt from the recorded response.
        let (mut xk, mut dxk, mut v) = (DVector::zeros(nk), DVector::zeros(nk), DVector::zeros(nv));
        let rows = traj.len();
        let mut columns: Vec<(usize, DMatrix<f64>)> = (self.wanted.iter())
            .map(|&(k, _)| (k, DMatrix::zeros(q, rows)))
            .collect();
        let mut last_sample: Option<f64> = None;
        let mut step: Option<(u64, DMatrix<f64>, DMatrix<f64>)> = None;
        for k in 0..rows {
            let (t, row) = (traj.time[k], traj.row(k));
            product(&mut so, &sx, &cr, false);
            product(&mut so, &su, &dr, true);
            if k % every == 0 {
                if let Some(since) = last_sample {
                    product(&mut dsxk, &sxk, &ak, false);
                    product(&mut dsxk, &sv, &bk, true);
                    for (g, &(_, gain, r, col)) in gains.iter().enumerate() {
                        match gain {
                            Gain::Ak => dsxk[(g, r)] += xk[col],
                            Gain::Bk => dsxk[(g, r)] += v[col],
                            Gain::Ck | Gain::Dk => {}
                        }
                    }
                    sxk.zip_apply(&dsxk, |x, dx| *x += (t - since) * dx);
                    c.advance(&mut xk, &v, t - since, &mut dxk);
                }
                for (i, &(z, r, carried)) in self.regulated.iter().enumerate() {
                    v[i] = row[r] - row[z];
                    sv.column_mut(i).zip_apply(&so.column(carried), |e, dz| *e = -dz);
                }
                for (i, &(y, carried)) in self.measured.iter().enumerate() {
                    v[nz + i] = row[y];
                    sv.column_mut(nz + i).copy_from(&so.column(carried));
                }
                product(&mut su, &sxk, &ck, false);
                product(&mut su, &sv, &dk, true);
                for (g, &(_, gain, r, col)) in gains.iter().enumerate() {
                    match gain {
                        Gain::Ck => su[(g, r)] += xk[col],
                        Gain::Dk => su[(g, r)] += v[col],
                        Gain::Ak | Gain::Bk => {}
                    }
                }
                last_sample = Some(t);
            }
            for ((_, out), &(_, source)) in columns.iter_mut().zip(&self.wanted) {
                match source {
                    Source::Output(i) => out.column_mut(k).copy_from(&so.column(i)),
                    Source::Control(i) => out.column_mut(k).copy_from(&su.column(i)),
                    Source::Reference => {}
                }
            }
            if k + 1 < rows {
                let h = traj.time[k + 1] - t;
                if step.as_ref().is_none_or(|s| s.0 != step_key(h)) {
                    let (ad, bd) = &*model.discretized(h);
                    let bdu = DMatrix::from_fn(nu, n, |j, i| bd[(i, self.controls[j])]);
                    step = Some((step_key(h), ad.transpose(), bdu));
                }
                let (_, ad, bdu) = step.as_ref().expect("set above");
                // The discretized A is dense: a blocked, vectorized product (matrixmultiply).
                next.gemm(1.0, &sx, ad, 0.0);
                product(&mut next, &su, bdu, true);
                std::mem::swap(&mut sx, &mut next);
            }
        }
        GainSensitivity { column_of, columns }
    }
}

/// `out = s m` (`out += s m` when `accumulate`), `s` with one row per gain: each column of
/// `out` a sum of columns of `s`, skipping the zero entries of `m` (the plant's output
/// rows and the gains are sparse).
fn product(out: &mut DMatrix<f64>, s: &DMatrix<f64>, m: &DMatrix<f64>, accumulate: bool) {
    let q = s.nrows();
    if !accumulate {
        out.fill(0.0);
    }
    let (out, s) = (out.as_mut_slice(), s.as_slice());
    for j in 0..m.ncols() {
        let column = &mut out[j * q..(j + 1) * q];
        for k in 0..m.nrows() {
            let w = m[(k, j)];
            if w != 0.0 {
                for (o, x) in column.iter_mut().zip(&s[k * q..(k + 1) * q]) {
                    *o += w * x;
                }
            }
        }
    }
}

/// The sensitivities of some columns of one response to every gain entry.
#[derive(Clone, Debug, PartialEq)]
pub struct GainSensitivity {
    /// Per design variable, its column in the matrices (`None`: an FMU parameter).
    column_of: Vec<Option<usize>>,
    /// A response column and its sensitivities, `gains x rows`.
    columns: Vec<(usize, DMatrix<f64>)>,
}

impl GainSensitivity {
    /// Whether design variable `j` is a gain (its sensitivities are here).
    pub fn covers(&self, j: usize) -> bool {
        self.column_of.get(j).is_some_and(Option::is_some)
    }

    /// `d column / d kappa_j` at row `k`; `None` if `j` is not a gain or the column was
    /// not wanted.
    pub fn at(&self, column: usize, j: usize, k: usize) -> Option<f64> {
        let g = self.column_of.get(j).copied().flatten()?;
        let (_, m) = self.columns.iter().find(|(c, _)| *c == column)?;
        Some(m[(g, k)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Form;
    use crate::design::problem::space::DesignVar;
    use crate::drive::Drive;
    use crate::fmu::ModelDescription;
    use crate::signal::Signal;
    use crate::simulate::{Setup, column_names, run, sample_every};
    use std::sync::Arc;

    /// A plant with a control `u`, a disturbance `d` and outputs `y` and `a`; `a` feeds
    /// `u` through (as an acceleration does).
    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="P" guid="{p}">
  <ModelExchange modelIdentifier="p"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="d" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="a" valueReference="3" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3"/><Unknown index="4"/></Outputs>
  </ModelStructure>
</fmiModelDescription>"#;

    fn plant() -> (ModelDescription, Arc<LtiModel>) {
        let md = ModelDescription::parse(XML).unwrap();
        let m = |r: usize, c: usize, v: &[f64]| DMatrix::from_row_slice(r, c, v);
        let lin = Linearization {
            states: vec!["x1".into(), "x2".into()],
            inputs: vec!["u".into(), "d".into()],
            outputs: vec!["y".into(), "a".into()],
            x0: vec![0.0; 2],
            u0: vec![0.1, 0.0],
            y0: vec![0.2, -0.1],
            a: m(2, 2, &[0.0, 1.0, -4.0, -0.6]),
            b: m(2, 2, &[0.0, 0.0, 2.0, 1.0]),
            c: m(2, 2, &[1.0, 0.0, -4.0, -0.6]),
            d: m(2, 2, &[0.0, 0.0, 2.0, 1.0]),
        };
        let model = Arc::new(LtiModel::new(lin, &md, "P").unwrap());
        (md, model)
    }

    /// `u = C_K xK + D_K (r - y, y, a)`, one state, sampled every other step.
    fn controller() -> Controller {
        let m = |r: usize, c: usize, v: &[f64]| DMatrix::from_row_slice(r, c, v);
        Controller {
            controls: vec!["u".into()],
            regulated: vec!["y".into()],
            measured: vec!["y".into(), "a".into()],
            form: Form::StateSpace,
            ak: m(1, 1, &[-0.3]),
            bk: m(1, 3, &[1.0, -0.2, 0.05]),
            ck: m(1, 1, &[1.5]),
            dk: m(1, 3, &[0.8, -0.5, -0.1]),
            sample_period: Some(0.02),
        }
    }

    fn space() -> DesignSpace {
        let gain = |name: &str, gain, row, col| DesignVar {
            name: name.into(),
            target: Target::Gain { gain, row, col },
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
        };
        DesignSpace {
            vars: vec![
                gain("ak", Gain::Ak, 0, 0),
                gain("bk", Gain::Bk, 0, 2),
                DesignVar {
                    name: "k".into(),
                    target: Target::Parameter { start: 1.0 },
                    lower: 0.0,
                    upper: 2.0,
                },
                gain("ck", Gain::Ck, 0, 0),
                gain("dk", Gain::Dk, 0, 2),
            ],
        }
    }

    fn simulate(md: &ModelDescription, model: &Arc<LtiModel>, c: &Controller) -> Trajectory {
        let setup = Setup {
            start_time: 0.0,
            stop_time: 2.0,
            step: 0.01,
            start_values: vec![],
        };
        let drive = Drive {
            inputs: vec![(
                "d".into(),
                Signal::Sine {
                    amplitude: 0.3,
                    frequency: 5.0,
                    phase: 0.0,
                    at: 0.0,
                },
            )],
            controller: Some((
                c,
                vec![Signal::Step {
                    amplitude: 1.0,
                    at: 0.0,
                }],
            )),
            ..Drive::default()
        };
        run(&mut model.plant(), md, &setup, &drive).unwrap()
    }

    /// Through the feedthrough of `a`, the sampled controller and the disturbance, the
    /// recursion's derivative matches central differences of the loop `simulate::run`
    /// steps, and the parameter is left to finite differences.
    #[test]
    fn the_recursion_differentiates_the_simulated_loop() {
        let (md, model) = plant();
        let (c, space) = (controller(), space());
        let nominal = simulate(&md, &model, &c);
        let names = column_names(
            &md,
            &Drive {
                controller: Some((&c, Vec::new())),
                ..Drive::default()
            },
        );
        let wanted: Vec<usize> = ["y", "a", "u", "ref(y)"]
            .iter()
            .map(|w| nominal.index(w).unwrap())
            .collect();
        let plan = LoopPlan::new(model.linearization(), &c, &names, &wanted).unwrap();
        let every = sample_every(&c, &nominal.time, "P").unwrap();
        assert_eq!(every, 2);
        let exact = plan.run(&model, &c, &space, &nominal, every);
        assert!(!exact.covers(2), "an FMU parameter");
        for (j, var) in space.vars.iter().enumerate().filter(|(j, _)| *j != 2) {
            let h = 1e-5;
            let response = |sign: f64| {
                let mut c = c.clone();
                let Target::Gain { gain, row, col } = var.target else {
                    unreachable!()
                };
                match gain {
                    Gain::Ak => c.ak[(row, col)] += sign * h,
                    Gain::Bk => c.bk[(row, col)] += sign * h,
                    Gain::Ck => c.ck[(row, col)] += sign * h,
                    Gain::Dk => c.dk[(row, col)] += sign * h,
                }
                simulate(&md, &model, &c)
            };
            let (plus, minus) = (response(1.0), response(-1.0));
            for &column in &wanted {
                let mut largest = 0.0f64;
                for k in 0..nominal.len() {
                    let central = (plus.row(k)[column] - minus.row(k)[column]) / (2.0 * h);
                    let d = exact.at(column, j, k).unwrap();
                    largest = largest.max(central.abs());
                    assert!(
                        (d - central).abs() <= 1e-6 * (1.0 + central.abs()),
                        "d {} / d {} at row {k}: {d} against {central}",
                        nominal.names[column],
                        var.name
                    );
                }
                assert_eq!(largest == 0.0, nominal.names[column] == "ref(y)", "{}", var.name);
            }
        }
    }

    #[test]
    fn a_column_the_loop_does_not_carry_has_no_plan() {
        let (md, model) = plant();
        let c = controller();
        let mut names = column_names(
            &md,
            &Drive {
                controller: Some((&c, Vec::new())),
                ..Drive::default()
            },
        );
        names.push("recorded".into());
        let last = names.len() - 1;
        assert!(LoopPlan::new(model.linearization(), &c, &names, &[0]).is_some());
        assert!(LoopPlan::new(model.linearization(), &c, &names, &[last]).is_none());
    }
}
