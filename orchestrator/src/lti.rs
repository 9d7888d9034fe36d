//! A linear plant from an FMU's linearization, discretized with zero-order hold once per
//! step size and stepped by matrix-vector products (the seed's LSIM remark), behind the
//! same value references as the FMU, so the closed-loop loop runs it unchanged.
//!
//! Around the operating point `(x0, u0, y0)`: `dx_k+1 = Ad dx_k + Bd (u_k - u0)`,
//! `y_k = y0 + C dx_k + D (u_k - u0)`, with `Ad = exp(A h)` and `Bd = int_0^h exp(A s) ds B`,
//! both read off `exp([[A, B], [0, 0]] h)`.

use crate::fmu::{FmuError, ModelDescription};
use crate::linearize::Linearization;
use crate::stepper::Stepper;
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Steps that differ by less than 1e-12 s share a discretization: communication points
/// `t0 + k h` give steps that differ from `h` in the last bits, and the discretizations of
/// such steps agree to rounding.
pub(crate) fn step_key(h: f64) -> u64 {
    (h * 1e12).round() as u64
}

/// `(Ad, Bd)` for one step size.
type Discrete = Arc<(DMatrix<f64>, DMatrix<f64>)>;

/// Where a value reference points in the linear model.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Slot {
    Input(usize),
    Output(usize),
}

/// Zero-order-hold discretization `(Ad, Bd)` of `(A, B)` over `h`.
pub fn discretize(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = aug.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// The linear model of one operating point, shared by all its simulations.
pub struct LtiModel {
    lin: Linearization,
    label: String,
    /// Indexed by value reference.
    slots: Vec<Option<Slot>>,
    /// Discretizations by step size ([`step_key`]).
    cache: Mutex<HashMap<u64, Discrete>>,
}

impl LtiModel {
    /// Wraps a linearization of the FMU described by `md`.
    pub fn new(lin: Linearization, md: &ModelDescription, label: &str) -> Result<Self, String> {
        let vr = |name: &String| {
            md.variable(name)
                .map(|v| v.value_reference as usize)
                .ok_or_else(|| format!("no variable '{name}'"))
        };
        let mut slots = Vec::new();
        let mut put = |vr: usize, slot: Slot| {
            if slots.len() <= vr {
                slots.resize(vr + 1, None);
            }
            slots[vr] = Some(slot);
        };
        for (i, n) in lin.inputs.iter().enumerate() {
            put(vr(n)?, Slot::Input(i));
        }
        for (i, n) in lin.outputs.iter().enumerate() {
            put(vr(n)?, Slot::Output(i));
        }
        Ok(LtiModel {
            lin,
            label: format!("{label} (linearized)"),
            slots,
            cache: Mutex::new(HashMap::new()),
        })
    }

    /// The linearization behind the model.
    pub fn linearization(&self) -> &Linearization {
        &self.lin
    }

    /// `(Ad, Bd)` over a step of `h`, computed once per step size and shared.
    pub(crate) fn discretized(&self, h: f64) -> Discrete {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        cache
            .entry(step_key(h))
            .or_insert_with(|| Arc::new(discretize(&self.lin.a, &self.lin.b, h)))
            .clone()
    }

    /// A plant at the operating point.
    pub fn plant(self: &Arc<Self>) -> LtiPlant {
        LtiPlant {
            model: self.clone(),
            x: DVector::zeros(self.lin.states.len()),
            du: DVector::zeros(self.lin.inputs.len()),
            y: DVector::from_column_slice(&self.lin.y0),
            y_stale: false,
            next: DVector::zeros(self.lin.states.len()),
            current: None,
        }
    }

    fn slot(&self, vr: u32) -> Option<Slot> {
        self.slots.get(vr as usize).copied().flatten()
    }
}

/// One simulation of an [`LtiModel`], with its work vectors.
pub struct LtiPlant {
    model: Arc<LtiModel>,
    /// State deviation from `x0`.
    x: DVector<f64>,
    /// Input deviation from `u0`.
    du: DVector<f64>,
    /// Outputs, recomputed when the state or the inputs changed.
    y: DVector<f64>,
    y_stale: bool,
    next: DVector<f64>,
    /// The discretization of the last step size, so the shared cache is locked only when
    /// the step changes.
    current: Option<(u64, Discrete)>,
}

impl LtiPlant {
    fn unknown(&self, vr: u32, what: &str) -> FmuError {
        FmuError::Variable {
            fmu: self.model.label.clone(),
            reason: format!("value reference {vr} is not {what} of the linear model"),
        }
    }
}

impl Stepper for LtiPlant {
    fn label(&self) -> &str {
        &self.model.label
    }

    fn set_communication_point(&mut self, _t: f64) {}

    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        let lin = &self.model.lin;
        if self.y_stale {
            self.y.copy_from_slice(&lin.y0);
            self.y.gemv(1.0, &lin.c, &self.x, 1.0);
            self.y.gemv(1.0, &lin.d, &self.du, 1.0);
            self.y_stale = false;
        }
        for (v, &vr) in values.iter_mut().zip(vrs) {
            *v = match self.model.slot(vr) {
                Some(Slot::Output(i)) => self.y[i],
                Some(Slot::Input(i)) => lin.u0[i] + self.du[i],
                None => return Err(self.unknown(vr, "an input or output")),
            };
        }
        Ok(())
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        for (&v, &vr) in values.iter().zip(vrs) {
            match self.model.slot(vr) {
                Some(Slot::Input(i)) => self.du[i] = v - self.model.lin.u0[i],
                _ => return Err(self.unknown(vr, "an input")),
            }
        }
        self.y_stale = true;
        Ok(())
    }

    fn do_step(&mut self, h: f64) -> Result<(), FmuError> {
        if self.current.as_ref().map(|c| c.0) != Some(step_key(h)) {
            self.current = Some((step_key(h), self.model.discretized(h)));
        }
        // Borrowed, not cloned: an Arc clone per step would bounce its count between threads.
        let d = &self.current.as_ref().expect("set above").1;
        self.next.gemv(1.0, &d.0, &self.x, 0.0);
        self.next.gemv(1.0, &d.1, &self.du, 1.0);
        std::mem::swap(&mut self.x, &mut self.next);
        self.y_stale = true;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_of_an_integrator_and_a_lag() {
        // x' = -2 x + u: Ad = e^{-2h}, Bd = (1 - e^{-2h}) / 2.
        let (ad, bd) = discretize(
            &DMatrix::from_element(1, 1, -2.0),
            &DMatrix::from_element(1, 1, 1.0),
            0.1,
        );
        assert!((ad[(0, 0)] - (-0.2f64).exp()).abs() < 1e-14);
        assert!((bd[(0, 0)] - (1.0 - (-0.2f64).exp()) / 2.0).abs() < 1e-14);
        // Double integrator: Ad = [[1, h], [0, 1]], Bd = [h^2/2, h].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let (ad, bd) = discretize(&a, &b, 0.5);
        assert!(
            (ad[(0, 1)] - 0.5).abs() < 1e-14
                && (bd[(0, 0)] - 0.125).abs() < 1e-14
                && (bd[(1, 0)] - 0.5).abs() < 1e-14
        );
    }
}
