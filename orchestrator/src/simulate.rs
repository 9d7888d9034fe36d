//! Co-simulation of one FMU on a fixed communication grid, open loop or in closed loop
//! with a structured [`Controller`].

use crate::controller::Controller;
use crate::fmu::{FmuError, Instance, ModelDescription};
use crate::signal::Signal;
use crate::trajectory::Trajectory;
use crate::variables::{StartValue, apply_start_values, real_vr, real_vrs};
use nalgebra::DVector;

/// Time grid and initialization of one simulation.
#[derive(Clone, Debug)]
pub struct Setup {
    pub start_time: f64,
    pub stop_time: f64,
    /// Communication step, s.
    pub step: f64,
    pub start_values: Vec<StartValue>,
}

impl Setup {
    /// The communication points: `start + k * step`, the last one clipped to `stop`.
    pub fn grid(&self) -> Result<Vec<f64>, String> {
        let (t0, t1, h) = (self.start_time, self.stop_time, self.step);
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("the step size must be positive, not {h}"));
        }
        if !(t1 > t0 && t0.is_finite() && t1.is_finite()) {
            return Err(format!(
                "the stop time {t1} must be finite and after the start time {t0}"
            ));
        }
        let n = ((t1 - t0) / h * (1.0 - 1e-12)).ceil() as usize;
        if n > 100_000_000 {
            return Err(format!("{n} communication steps are too many"));
        }
        let mut grid: Vec<f64> = (0..=n).map(|k| t0 + k as f64 * h).collect();
        grid[n] = t1;
        Ok(grid)
    }
}

/// The communication step used when neither the user nor the FMU's default experiment
/// gives one: the smallest round step (1, 2 or 5 times a power of ten, in seconds) that
/// splits `duration` into at most 1,000 steps.
pub fn default_step(duration: f64) -> f64 {
    if !(duration.is_finite() && duration > 0.0) {
        // No step fits; the grid refuses the times themselves.
        return duration;
    }
    let mut decade = 10f64.powi((duration / 1000.0).log10().floor() as i32);
    loop {
        for m in [1.0, 2.0, 5.0] {
            let h = m * decade;
            if duration / h <= 1000.0 * (1.0 + 1e-12) {
                return h;
            }
        }
        decade *= 10.0;
    }
}

/// A simulation that failed part way: the samples computed so far and the reason.
#[derive(Debug)]
pub struct Failure {
    pub partial: Trajectory,
    pub error: FmuError,
}

/// Initializes `inst` (reset first, so that instances can be reused) with start values.
pub fn initialize(
    inst: &mut Instance,
    md: &ModelDescription,
    setup: &Setup,
    fresh: bool,
) -> Result<(), FmuError> {
    if !fresh {
        inst.reset()?;
    }
    apply_start_values(inst, md, &setup.start_values)?;
    inst.setup_experiment(setup.start_time, Some(setup.stop_time))?;
    inst.enter_initialization_mode()?;
    inst.exit_initialization_mode()
}

/// Names of the outputs, in model-description order.
pub fn output_names(md: &ModelDescription) -> Vec<String> {
    let structure: Vec<String> = md
        .outputs
        .iter()
        .filter_map(|&i| md.variables.get(i))
        .map(|v| v.name.clone())
        .collect();
    if structure.is_empty() {
        md.by_causality("output").map(|v| v.name.clone()).collect()
    } else {
        structure
    }
}

/// The recorded columns of [`run`]: the outputs, then (closed loop) the controls and
/// the references `ref(z)`.
pub fn column_names(md: &ModelDescription, drive: &Drive) -> Vec<String> {
    let mut names = output_names(md);
    if let Some((c, _)) = &drive.controller {
        names.extend(c.controls.iter().cloned());
        names.extend(c.regulated.iter().map(|z| format!("ref({z})")));
    }
    names
}

/// What drives the FMU inputs.
#[derive(Default)]
pub struct Drive<'a> {
    /// Signals on FMU inputs (disturbances, open-loop commands), by input name.
    pub inputs: Vec<(String, Signal)>,
    /// Closed loop: the controller and one reference signal per regulated output.
    pub controller: Option<(&'a Controller, Vec<Signal>)>,
}

impl Drive<'_> {
    /// Input signals from the columns of a trajectory (e.g. a CSV file).
    pub fn table_inputs(table: &Trajectory) -> Vec<(String, Signal)> {
        let data = std::sync::Arc::new(table.clone());
        (0..table.names.len())
            .map(|column| {
                (
                    table.names[column].clone(),
                    Signal::Table {
                        data: data.clone(),
                        column,
                    },
                )
            })
            .collect()
    }
}

/// What the simulation loop steps: an FMU instance, or a linear model of one
/// ([`crate::lti::LtiPlant`]) addressed by the same value references.
pub trait Stepper {
    /// Name for messages.
    fn label(&self) -> &str;
    /// The time of the next step.
    fn set_communication_point(&mut self, t: f64);
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError>;
    fn do_step(&mut self, h: f64) -> Result<(), FmuError>;
    /// Ends a finished simulation (`fmi2Terminate`, where the FMU may write files or
    /// release resources).
    fn terminate(&mut self) -> Result<(), FmuError> {
        Ok(())
    }
}

impl Stepper for Instance {
    fn label(&self) -> &str {
        Instance::label(self)
    }
    fn set_communication_point(&mut self, t: f64) {
        Instance::set_communication_point(self, t)
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        Instance::get_real(self, vrs, values)
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        Instance::set_real(self, vrs, values)
    }
    fn do_step(&mut self, h: f64) -> Result<(), FmuError> {
        Instance::do_step(self, h)
    }
    fn terminate(&mut self) -> Result<(), FmuError> {
        Instance::terminate(self)
    }
}

/// Simulates an initialized instance from `setup.start_time` to `setup.stop_time`.
///
/// Recorded columns: the FMU outputs, then (closed loop) the controls applied from each
/// point on and the references, named `ref(z)`. The row at `t_k` holds the outputs at
/// `t_k` and the inputs applied over `[t_k, t_k+1)`.
pub fn run<P: Stepper>(
    inst: &mut P,
    md: &ModelDescription,
    setup: &Setup,
    drive: &Drive,
) -> Result<Trajectory, Box<Failure>> {
    run_observed(inst, md, setup, drive, &mut |_, _| {})
}

/// [`run`], with `on_row` called on every row (its time and values) as soon as it is
/// recorded, for callers that write results as they come.
pub fn run_observed<P: Stepper>(
    inst: &mut P,
    md: &ModelDescription,
    setup: &Setup,
    drive: &Drive,
    on_row: &mut dyn FnMut(f64, &[f64]),
) -> Result<Trajectory, Box<Failure>> {
    let grid = match setup.grid() {
        Ok(g) => g,
        Err(reason) => {
            return Err(Box::new(Failure {
                partial: Trajectory::default(),
                error: FmuError::Variable {
                    fmu: inst.label().to_owned(),
                    reason,
                },
            }));
        }
    };
    let outputs = output_names(md);
    let mut traj = Trajectory::new(column_names(md, drive));
    match run_into(inst, md, &grid, drive, &outputs, &mut traj, on_row).and_then(|()| inst.terminate()) {
        Ok(()) => Ok(traj),
        Err(error) => Err(Box::new(Failure { partial: traj, error })),
    }
}

fn run_into<P: Stepper>(
    inst: &mut P,
    md: &ModelDescription,
    grid: &[f64],
    drive: &Drive,
    outputs: &[String],
    traj: &mut Trajectory,
    on_row: &mut dyn FnMut(f64, &[f64]),
) -> Result<(), FmuError> {
    let fmu = inst.label().to_owned();
    let out_vrs = real_vrs(md, &fmu, outputs)?;
    let in_vrs: Vec<u32> = drive
        .inputs
        .iter()
        .map(|(name, _)| {
            if md.variable(name).is_none_or(|v| v.causality != "input") {
                return Err(FmuError::Variable {
                    fmu: fmu.clone(),
                    reason: format!("'{name}' is not an input of the FMU"),
                });
            }
            real_vr(md, &fmu, name)
        })
        .collect::<Result<_, _>>()?;
    let loop_vrs = match &drive.controller {
        Some((c, _)) => Some((
            real_vrs(md, &fmu, &c.controls)?,
            real_vrs(md, &fmu, &c.regulated)?,
            real_vrs(md, &fmu, &c.measured)?,
        )),
        None => None,
    };
    let mut y_out = vec![0.0; out_vrs.len()];
    let mut row = Vec::with_capacity(traj.names.len());
    // Controller state and work vectors, allocated once.
    let mut xk = drive.controller.as_ref().map(|(c, _)| DVector::zeros(c.order()));
    let (mut v, mut u, mut dxk) = match &drive.controller {
        Some((c, _)) => (
            DVector::zeros(c.regulated.len() + c.measured.len()),
            DVector::zeros(c.controls.len()),
            DVector::zeros(c.order()),
        ),
        None => (DVector::zeros(0), DVector::zeros(0), DVector::zeros(0)),
    };
    let (mut z, mut y, mut r) = match &drive.controller {
        Some((c, _)) => (
            vec![0.0; c.regulated.len()],
            vec![0.0; c.measured.len()],
            vec![0.0; c.regulated.len()],
        ),
        None => (Vec::new(), Vec::new(), Vec::new()),
    };
    let mut in_vals = vec![0.0; in_vrs.len()];
    for (k, &t) in grid.iter().enumerate() {
        inst.set_communication_point(t);
        if !in_vrs.is_empty() {
            for (v, (_, signal)) in in_vals.iter_mut().zip(&drive.inputs) {
                *v = signal.value(t);
            }
            inst.set_real(&in_vrs, &in_vals)?;
        }
        inst.get_real(&out_vrs, &mut y_out)?;
        if let Some(i) = y_out.iter().position(|v| !v.is_finite()) {
            return Err(FmuError::NonFinite {
                fmu,
                variable: outputs[i].clone(),
                value: y_out[i],
                time: t,
            });
        }
        row.clear();
        row.extend_from_slice(&y_out);
        if let (Some((c, refs)), Some((u_vrs, z_vrs, y_vrs)), Some(xk)) =
            (&drive.controller, &loop_vrs, &mut xk)
        {
            inst.get_real(z_vrs, &mut z)?;
            inst.get_real(y_vrs, &mut y)?;
            for (ri, signal) in r.iter_mut().zip(refs) {
                *ri = signal.value(t);
            }
            let errors = r.iter().zip(&z).map(|(ri, zi)| ri - zi);
            for (vi, e) in v.iter_mut().zip(errors.chain(y.iter().copied())) {
                *vi = e;
            }
            c.output(xk, &v, &mut u);
            inst.set_real(u_vrs, u.as_slice())?;
            row.extend_from_slice(u.as_slice());
            row.extend_from_slice(&r);
            if let Some(&next) = grid.get(k + 1) {
                c.advance(xk, &v, next - t, &mut dxk);
            }
        }
        traj.push(t, &row);
        on_row(t, &row);
        if let Some(&next) = grid.get(k + 1) {
            inst.do_step(next - t)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_step_is_round_and_gives_at_most_1000_steps() {
        for (duration, step) in [
            (1.0, 1e-3),
            (2.0, 2e-3),
            (3.0, 5e-3),
            (5.0, 5e-3),
            (10.0, 1e-2),
            (0.7, 1e-3),
            (400.0, 0.5),
        ] {
            let h = default_step(duration);
            assert!((h - step).abs() < 1e-15 * step.max(1.0), "{duration}: {h}");
            assert!(duration / h <= 1000.0 + 1e-9 && duration / h > 400.0);
        }
        assert!(
            default_step(f64::INFINITY).is_infinite(),
            "returns, and the grid refuses it"
        );
    }

    #[test]
    fn grid_ends_exactly_at_stop() {
        let s = Setup {
            start_time: 0.0,
            stop_time: 1.0,
            step: 0.1,
            start_values: vec![],
        };
        let g = s.grid().unwrap();
        assert_eq!(g.len(), 11);
        assert_eq!(g[3], 3.0 * 0.1);
        assert_eq!(*g.last().unwrap(), 1.0);
        let s = Setup { stop_time: 1.05, ..s };
        assert_eq!(s.grid().unwrap().len(), 12);
        let bad = Setup {
            step: 0.0,
            ..s.clone()
        };
        assert!(bad.grid().is_err());
    }
}
