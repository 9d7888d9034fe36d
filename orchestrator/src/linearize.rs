//! Linearization of any FMU with a Model Exchange interface at its initial (or a given)
//! operating point, over the Real states, Real inputs and Real outputs (other types are
//! left out): exact, column by column from `fmi2GetDirectionalDerivative`, when the FMU
//! declares `providesDirectionalDerivative`, and otherwise by central differences of
//! `fmi2GetDerivatives` and `fmi2GetReal`.
//!
//! The perturbation of state or input `v` is `h = eps^(1/3) * max(1, |v|)` (about
//! `6e-6` for unit values), the step that balances the `O(h^2)` truncation error of
//! central differences against the `O(eps / h)` rounding error.

use crate::fmu::{Fmu, FmuError, Instance, Kind, ModelDescription, VarType};
use crate::simulate::{Setup, initialize, output_names};
use crate::variables::real_vrs;
use nalgebra::{DMatrix, DVector};

/// `x' = A dx + B du`, `dy = C dx + D du` around `(x0, u0)`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Linearization {
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub x0: Vec<f64>,
    pub u0: Vec<f64>,
    pub y0: Vec<f64>,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// Names of the continuous states in state-vector order (the order of
/// `ModelStructure/Derivatives`).
pub fn state_names(md: &ModelDescription) -> Result<Vec<String>, String> {
    md.derivatives
        .iter()
        .map(|&i| {
            let der = md.variables.get(i).ok_or("a Derivatives index is out of range")?;
            let s = der.derivative.ok_or_else(|| {
                format!(
                    "'{}' is listed as a derivative but has no derivative attribute",
                    der.name
                )
            })?;
            md.variables
                .get(s - 1)
                .map(|v| v.name.clone())
                .ok_or_else(|| format!("the derivative attribute of '{}' is out of range", der.name))
        })
        .collect()
}

struct Evaluator {
    inst: Instance,
    in_vrs: Vec<u32>,
    out_vrs: Vec<u32>,
}

impl Evaluator {
    fn eval(&mut self, x: &[f64], u: &[f64]) -> Result<(DVector<f64>, DVector<f64>), FmuError> {
        self.inst.set_real(&self.in_vrs, u)?;
        self.inst.set_continuous_states(x)?;
        let mut dx = DVector::zeros(x.len());
        let mut y = DVector::zeros(self.out_vrs.len());
        self.inst.get_derivatives(dx.as_mut_slice())?;
        self.inst.get_real(&self.out_vrs, y.as_mut_slice())?;
        Ok((dx, y))
    }
}

/// How the Jacobians are formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Jacobians {
    /// `fmi2GetDirectionalDerivative`, one state or input direction at a time.
    Directional,
    /// Central differences of the derivatives and outputs.
    CentralDifferences,
}

impl Jacobians {
    /// Directional derivatives where the FMU's Model Exchange interface provides them,
    /// else central differences.
    pub fn best(md: &ModelDescription) -> Self {
        // FMI 3.0 spells the flag in the plural, and its call is used on Float64 scalars.
        let provided = md.model_exchange.as_ref().is_some_and(|me| {
            me.flag("providesDirectionalDerivative") || me.flag("providesDirectionalDerivatives")
        });
        let scalar = |v: &crate::fmu::ScalarVariable| {
            v.fmi3
                .is_none_or(|f| f.elements == 1 && f.ty != crate::fmu::Fmi3Type::Float32)
        };
        match provided && md.variables.iter().all(scalar) {
            true => Jacobians::Directional,
            false => Jacobians::CentralDifferences,
        }
    }
}

/// Linearizes `fmu` at the operating point reached by initializing it with `setup`'s
/// start values, with the best Jacobians it offers ([`Jacobians::best`]).
pub fn linearize(fmu: &Fmu, setup: &Setup) -> Result<Linearization, FmuError> {
    linearize_with(fmu, setup, Jacobians::best(fmu.description()))
}

/// [`linearize`] with the Jacobians formed by `jacobians`.
pub fn linearize_with(fmu: &Fmu, setup: &Setup, jacobians: Jacobians) -> Result<Linearization, FmuError> {
    let md = fmu.description();
    let label = fmu.path().display().to_string();
    let states = state_names(md).map_err(|reason| FmuError::Variable {
        fmu: label.clone(),
        reason,
    })?;
    // Over the Real variables only: discrete inputs and outputs have no derivatives.
    let is_real = |name: &String| md.variable(name).is_some_and(|v| v.var_type == VarType::Real);
    let inputs: Vec<String> = md
        .by_causality("input")
        .map(|v| v.name.clone())
        .filter(is_real)
        .collect();
    let outputs: Vec<String> = output_names(md).into_iter().filter(is_real).collect();
    let mut inst = fmu.instantiate(Kind::ModelExchange, "linearize")?;
    initialize(&mut inst, md, setup, true)?;
    inst.update_discrete_states()?;
    inst.enter_continuous_time_mode()?;
    let mut x0 = vec![0.0; states.len()];
    inst.get_continuous_states(&mut x0)?;
    let in_vrs = real_vrs(md, &label, &inputs)?;
    let mut u0 = vec![0.0; inputs.len()];
    inst.get_real(&in_vrs, &mut u0)?;
    let out_vrs = real_vrs(md, &label, &outputs)?;
    let mut ev = Evaluator {
        inst,
        in_vrs,
        out_vrs,
    };
    let (_, y0) = ev.eval(&x0, &u0)?;
    let (nx, nu, ny) = (states.len(), inputs.len(), outputs.len());
    let (mut a, mut b) = (DMatrix::zeros(nx, nx), DMatrix::zeros(nx, nu));
    let (mut c, mut d) = (DMatrix::zeros(ny, nx), DMatrix::zeros(ny, nu));
    if jacobians == Jacobians::Directional {
        // At the operating point (the last evaluation), every derivative and output along
        // each state and input direction in turn.
        let state_vrs = real_vrs(md, &label, &states)?;
        let der_vrs: Vec<u32> = md
            .derivatives
            .iter()
            .map(|&i| md.variables[i].value_reference)
            .collect();
        let unknowns: Vec<u32> = der_vrs.iter().chain(&ev.out_vrs).copied().collect();
        let knowns: Vec<u32> = state_vrs.iter().chain(&ev.in_vrs).copied().collect();
        let mut column = vec![0.0; unknowns.len()];
        for (j, &known) in knowns.iter().enumerate() {
            ev.inst
                .get_directional_derivative(&unknowns, &[known], &[1.0], &mut column)?;
            let (df, dy) = column.split_at(nx);
            if j < nx {
                a.set_column(j, &DVector::from_column_slice(df));
                c.set_column(j, &DVector::from_column_slice(dy));
            } else {
                b.set_column(j - nx, &DVector::from_column_slice(df));
                d.set_column(j - nx, &DVector::from_column_slice(dy));
            }
        }
    } else {
        let step = |v: f64| f64::EPSILON.cbrt() * v.abs().max(1.0);
        for j in 0..nx + nu {
            let (mut xp, mut xm, mut up, mut um) = (x0.clone(), x0.clone(), u0.clone(), u0.clone());
            let h = if j < nx { step(x0[j]) } else { step(u0[j - nx]) };
            if j < nx {
                xp[j] += h;
                xm[j] -= h;
            } else {
                up[j - nx] += h;
                um[j - nx] -= h;
            }
            let (fp, yp) = ev.eval(&xp, &up)?;
            let (fm, ym) = ev.eval(&xm, &um)?;
            let df = (fp - fm) / (2.0 * h);
            let dy = (yp - ym) / (2.0 * h);
            if j < nx {
                a.set_column(j, &df);
                c.set_column(j, &dy);
            } else {
                b.set_column(j - nx, &df);
                d.set_column(j - nx, &dy);
            }
        }
    }
    ev.inst.terminate()?;
    Ok(Linearization {
        states,
        inputs,
        outputs,
        x0,
        u0,
        y0: y0.as_slice().to_vec(),
        a,
        b,
        c,
        d,
    })
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl Linearization {
    /// The model with the states `frozen` left out (their rows and columns of `A`, their
    /// rows of `B`, their columns of `C`): exact for states that act on no other state and
    /// no output (heading, position), and otherwise the model with them held at their
    /// operating point. Names that are not states are an error; with none, the model is
    /// returned as it is.
    pub fn freeze(self, frozen: &[String]) -> Result<Linearization, String> {
        if let Some(name) = frozen.iter().find(|n| !self.states.contains(n)) {
            return Err(format!("'{name}' is not a state"));
        }
        if frozen.is_empty() {
            return Ok(self);
        }
        let keep: Vec<usize> = (0..self.states.len())
            .filter(|&i| !frozen.contains(&self.states[i]))
            .collect();
        Ok(Linearization {
            states: keep.iter().map(|&i| self.states[i].clone()).collect(),
            x0: keep.iter().map(|&i| self.x0[i]).collect(),
            a: self.a.select_rows(&keep).select_columns(&keep),
            b: self.b.select_rows(&keep),
            c: self.c.select_columns(&keep),
            ..self
        })
    }

    /// JSON with row-major matrices `A`, `B`, `C`, `D` and the names of rows and columns.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "states": self.states, "inputs": self.inputs, "outputs": self.outputs,
            "x0": self.x0, "u0": self.u0, "y0": self.y0,
            "A": rows(&self.a), "B": rows(&self.b), "C": rows(&self.c), "D": rows(&self.d),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frozen_states_leave_their_rows_and_columns() {
        let lin = Linearization {
            states: vec!["a".into(), "b".into(), "c".into()],
            inputs: vec!["u".into()],
            outputs: vec!["y".into()],
            x0: vec![1.0, 2.0, 3.0],
            u0: vec![0.0],
            y0: vec![0.0],
            a: DMatrix::from_fn(3, 3, |i, j| (10 * i + j) as f64),
            b: DMatrix::from_column_slice(3, 1, &[1.0, 2.0, 3.0]),
            c: DMatrix::from_row_slice(1, 3, &[4.0, 5.0, 6.0]),
            d: DMatrix::zeros(1, 1),
        };
        assert_eq!(lin.clone().freeze(&[]).unwrap().a, lin.a, "nothing frozen");
        let f = lin.clone().freeze(&["b".into()]).unwrap();
        assert_eq!(f.states, ["a", "c"]);
        assert_eq!(f.x0, [1.0, 3.0]);
        assert_eq!(f.a, DMatrix::from_row_slice(2, 2, &[0.0, 2.0, 20.0, 22.0]));
        assert_eq!(f.b.as_slice(), [1.0, 3.0]);
        assert_eq!(f.c.as_slice(), [4.0, 6.0]);
        assert!(
            lin.freeze(&["z".into()])
                .unwrap_err()
                .contains("'z' is not a state")
        );
    }
}
