//! The closed loop of the continuous time base: the controller's output and every input
//! signal evaluated inside the derivatives, the controller's states integrated with the
//! plant's.
//!
//! At each evaluation the FMU is at `(t, x)`; the regulated and measured outputs are read
//! with the control of the previous evaluation still applied, then the new control is set.
//! A plant whose regulated or measured outputs depend directly on its controls (direct
//! feedthrough) would make this an algebraic loop, which is not solved here.

use crate::controller::Controller;
use crate::drive::Drive;
use crate::fmu::{FmuError, Instance, ModelDescription};
use crate::signal::Signal;
use crate::stepper::Numeric;
use crate::variables::real_vrs;
use nalgebra::DVector;
use std::cell::RefCell;

/// The controller and input signals of a continuous-time closed loop.
pub struct Feedback<'d> {
    inputs: &'d [(String, Signal)],
    input_vars: Numeric,
    controller: Option<Loop<'d>>,
    work: RefCell<Work>,
}

/// The controller's part of [`Feedback`].
struct Loop<'d> {
    controller: &'d Controller,
    references: &'d [Signal],
    controls: Vec<u32>,
    regulated: Numeric,
    measured: Numeric,
}

/// Work vectors, allocated once.
#[derive(Default)]
struct Work {
    inputs: Vec<f64>,
    z: Vec<f64>,
    y: Vec<f64>,
    v: DVector<f64>,
    u: DVector<f64>,
    xk: DVector<f64>,
    dxk: DVector<f64>,
}

impl<'d> Feedback<'d> {
    /// The loop of `drive` on the FMU described by `md`; `None` if nothing drives it.
    pub fn new(md: &ModelDescription, fmu: &str, drive: &'d Drive) -> Result<Option<Self>, FmuError> {
        if drive.inputs.is_empty() && drive.controller.is_none() {
            return Ok(None);
        }
        let names: Vec<String> = drive.inputs.iter().map(|(n, _)| n.clone()).collect();
        let input_vars = Numeric::new(md, fmu, &names, "an input driven by a signal")?;
        if let Some((
            Controller {
                sample_period: Some(p),
                ..
            },
            _,
        )) = &drive.controller
        {
            return Err(FmuError::Variable {
                fmu: fmu.to_owned(),
                reason: format!(
                    "the controller's sample_period of {p} s is for the sampled time base, not the continuous one"
                ),
            });
        }
        let controller = match &drive.controller {
            Some((c, references)) => Some(Loop {
                controller: c,
                references,
                controls: real_vrs(md, fmu, &c.controls)?,
                regulated: Numeric::new(md, fmu, &c.regulated, "a regulated output")?,
                measured: Numeric::new(md, fmu, &c.measured, "a measured output")?,
            }),
            None => None,
        };
        let work = match &controller {
            Some(l) => Work {
                inputs: vec![0.0; names.len()],
                z: vec![0.0; l.regulated.len()],
                y: vec![0.0; l.measured.len()],
                v: DVector::zeros(l.regulated.len() + l.measured.len()),
                u: DVector::zeros(l.controls.len()),
                xk: DVector::zeros(l.controller.order()),
                dxk: DVector::zeros(l.controller.order()),
            },
            None => Work {
                inputs: vec![0.0; names.len()],
                ..Work::default()
            },
        };
        Ok(Some(Feedback {
            inputs: &drive.inputs,
            input_vars,
            controller,
            work: RefCell::new(work),
        }))
    }

    /// The number of controller states (appended to the plant's in the ODE).
    pub fn order(&self) -> usize {
        self.controller.as_ref().map_or(0, |l| l.controller.order())
    }

    /// On an FMU set to time `t` and its plant state: sets the input signals and the
    /// control for controller state `xk`, and writes the controller's state derivative
    /// into `dxk`.
    pub fn apply(&self, inst: &mut Instance, t: f64, xk: &[f64], dxk: &mut [f64]) -> Result<(), FmuError> {
        let mut w = self.work.borrow_mut();
        let w = &mut *w;
        if !self.inputs.is_empty() {
            for (i, (v, (_, signal))) in w.inputs.iter_mut().zip(self.inputs).enumerate() {
                *v = if self.input_vars.is_real(i) {
                    signal.value(t)
                } else {
                    signal.held(t)
                };
            }
            self.input_vars.write(inst, &w.inputs, t)?;
        }
        let Some(l) = &self.controller else {
            return Ok(());
        };
        l.regulated.read(inst, &mut w.z, t)?;
        l.measured.read(inst, &mut w.y, t)?;
        let nz = w.z.len();
        for (i, (signal, z)) in l.references.iter().zip(&w.z).enumerate() {
            w.v[i] = signal.value(t) - z;
        }
        for (i, y) in w.y.iter().enumerate() {
            w.v[nz + i] = *y;
        }
        w.xk.copy_from_slice(xk);
        l.controller.output(&w.xk, &w.v, &mut w.u);
        inst.set_real(&l.controls, w.u.as_slice())?;
        l.controller.derivative(&w.xk, &w.v, &mut w.dxk);
        dxk.copy_from_slice(w.dxk.as_slice());
        Ok(())
    }

    /// The control of the last [`Feedback::apply`].
    pub fn controls(&self) -> Vec<f64> {
        self.work.borrow().u.as_slice().to_vec()
    }
}
