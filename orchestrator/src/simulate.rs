//! Co-simulation of one FMU on a fixed communication grid, open loop or in closed loop
//! with a structured [`Controller`].

use crate::controller::Controller;
use crate::drive::Drive;
use crate::fmu::{FmuError, Instance, Kind, ModelDescription, VarType};
use crate::model_exchange::{self, Integrator};
use crate::stepper::{Numeric, Stepper, read_texts};
use crate::trajectory::Trajectory;
use crate::variables::{StartValue, apply_start_values, lookup, real_vrs};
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

/// How an FMU is simulated: by its own solver (Co-Simulation) or by fmusyn's (Model
/// Exchange).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interface {
    CoSimulation,
    ModelExchange(model_exchange::Options),
}

impl Interface {
    /// The FMI interface that `self` instantiates.
    pub fn kind(&self) -> Kind {
        match self {
            Interface::CoSimulation => Kind::CoSimulation,
            Interface::ModelExchange(_) => Kind::ModelExchange,
        }
    }

    /// `requested`, else Co-Simulation where the FMU has it, else Model Exchange, with
    /// `options` for Model Exchange. An interface the FMU lacks is an error.
    pub fn choose(
        md: &ModelDescription,
        requested: Option<Kind>,
        options: model_exchange::Options,
    ) -> Result<Self, String> {
        let (cs, me) = (md.co_simulation.is_some(), md.model_exchange.is_some());
        match requested {
            Some(Kind::CoSimulation) if !cs => Err("the FMU has no Co-Simulation interface".into()),
            Some(Kind::ModelExchange) if !me => Err("the FMU has no Model Exchange interface".into()),
            Some(Kind::CoSimulation) => Ok(Interface::CoSimulation),
            Some(Kind::ModelExchange) => Ok(Interface::ModelExchange(options)),
            None if cs => Ok(Interface::CoSimulation),
            None if me => Ok(Interface::ModelExchange(options)),
            None => Err("the FMU has neither a Co-Simulation nor a Model Exchange interface".into()),
        }
    }
}

/// Initializes `inst` (instantiated for `interface`) and simulates it: [`initialize`],
/// then [`run_observed`] on the instance itself (Co-Simulation) or on an
/// [`Integrator`] over it (Model Exchange, which also gives the solver's statistics).
pub fn simulate(
    inst: &mut Instance,
    md: &ModelDescription,
    setup: &Setup,
    drive: &Drive,
    interface: &Interface,
    fresh: bool,
    on_row: &mut OnRow,
) -> Result<(Trajectory, Option<model_exchange::Statistics>), Box<Failure>> {
    let failed = |error| {
        Box::new(Failure {
            partial: Trajectory::default(),
            error,
        })
    };
    initialize(inst, md, setup, fresh).map_err(failed)?;
    match interface {
        Interface::CoSimulation => run_observed(inst, md, setup, drive, on_row).map(|t| (t, None)),
        Interface::ModelExchange(options) => {
            let mut me = Integrator::start(inst, md, setup.start_time, *options, drive).map_err(failed)?;
            let traj = run_observed(&mut me, md, setup, drive, on_row)?;
            Ok((traj, Some(me.statistics())))
        }
    }
}

/// Called on every recorded row: its time, numeric values and texts (String columns).
pub type OnRow<'a> = dyn FnMut(f64, &[f64], &[String]) + 'a;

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

/// The variables recorded beside the controller's columns: the outputs, then the
/// `drive.record` variables that are not outputs.
fn recorded(md: &ModelDescription, drive: &Drive) -> Vec<String> {
    let mut names = output_names(md);
    for r in &drive.record {
        if !names.contains(r) {
            names.push(r.clone());
        }
    }
    names
}

/// Whether `name` is a String variable.
fn is_text(md: &ModelDescription, name: &str) -> bool {
    md.variable(name).is_some_and(|v| v.var_type == VarType::String)
}

/// The numeric columns of [`run`]: the recorded variables that are not Strings
/// (outputs, then `drive.record`), then (closed loop) the controls and the references
/// `ref(z)`.
pub fn column_names(md: &ModelDescription, drive: &Drive) -> Vec<String> {
    let mut names: Vec<String> = recorded(md, drive)
        .into_iter()
        .filter(|n| !is_text(md, n))
        .collect();
    if let Some((c, _)) = &drive.controller {
        names.extend(c.controls.iter().cloned());
        names.extend(c.regulated.iter().map(|z| format!("ref({z})")));
    }
    names
}

/// The String variables recorded (outputs, then `drive.record`): the text columns that
/// [`run_observed`] hands to its row callback after the numeric ones.
pub fn text_column_names(md: &ModelDescription, drive: &Drive) -> Vec<String> {
    recorded(md, drive)
        .into_iter()
        .filter(|n| is_text(md, n))
        .collect()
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
    run_observed(inst, md, setup, drive, &mut |_, _, _| {})
}

/// [`run`], with `on_row` called on every row (its time and values) as soon as it is
/// recorded, for callers that write results as they come.
pub fn run_observed<P: Stepper>(
    inst: &mut P,
    md: &ModelDescription,
    setup: &Setup,
    drive: &Drive,
    on_row: &mut OnRow,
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
    let mut traj = Trajectory::new(column_names(md, drive));
    match run_into(inst, md, &grid, drive, &mut traj, on_row).and_then(|()| inst.terminate()) {
        Ok(()) => Ok(traj),
        Err(error) => Err(Box::new(Failure { partial: traj, error })),
    }
}

fn run_into<P: Stepper>(
    inst: &mut P,
    md: &ModelDescription,
    grid: &[f64],
    drive: &Drive,
    traj: &mut Trajectory,
    on_row: &mut OnRow,
) -> Result<(), FmuError> {
    let fmu = inst.label().to_owned();
    let (numbers, texts): (Vec<String>, Vec<String>) =
        recorded(md, drive).into_iter().partition(|n| !is_text(md, n));
    let outputs = Numeric::new(md, &fmu, &numbers, "a recorded column")?;
    let text_vrs = texts
        .iter()
        .map(|n| lookup(md, &fmu, n).map(|v| v.value_reference))
        .collect::<Result<Vec<u32>, _>>()?;
    if drive.record_events {
        inst.watch_events(&outputs, &text_vrs);
    }
    let input_names: Vec<String> = drive.inputs.iter().map(|(n, _)| n.clone()).collect();
    if let Some(name) = input_names
        .iter()
        .find(|n| md.variable(n).is_none_or(|v| v.causality != "input"))
    {
        return Err(FmuError::Variable {
            fmu,
            reason: format!("'{name}' is not an input of the FMU"),
        });
    }
    let inputs = Numeric::new(md, &fmu, &input_names, "an input driven by a signal")?;
    let text_inputs = match &drive.text_inputs {
        Some(table) => table
            .names
            .iter()
            .map(|name| match md.variable(name) {
                Some(v) if v.causality == "input" && v.var_type == VarType::String => Ok(v.value_reference),
                _ => Err(FmuError::Variable {
                    fmu: fmu.clone(),
                    reason: format!("'{name}' is not a String input of the FMU"),
                }),
            })
            .collect::<Result<Vec<u32>, _>>()?,
        None => Vec::new(),
    };
    let loop_vars = match &drive.controller {
        Some((c, _)) => Some((
            real_vrs(md, &fmu, &c.controls)?,
            Numeric::new(md, &fmu, &c.regulated, "a regulated output")?,
            Numeric::new(md, &fmu, &c.measured, "a measured output")?,
        )),
        None => None,
    };
    let mut y_out = vec![0.0; outputs.len()];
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
    let mut in_vals = vec![0.0; inputs.len()];
    // A model that asks to end early gets one last row at that time.
    let (mut k, mut t, mut last, mut ended) = (0, grid[0], grid.len() == 1, false);
    // The controller samples every `every`-th communication point (and the last row of a
    // run that ends early).
    let every = match &drive.controller {
        Some((c, _)) => sample_every(c, grid, &fmu)?,
        None => 1,
    };
    let mut last_sample: Option<f64> = None;
    loop {
        inst.set_communication_point(t);
        let closed_inside = inst.loop_controls();
        if !inputs.is_empty() && closed_inside.is_none() {
            for (i, (v, (_, signal))) in in_vals.iter_mut().zip(&drive.inputs).enumerate() {
                *v = if inputs.is_real(i) {
                    signal.value(t)
                } else {
                    signal.held(t)
                };
            }
            inputs.write(inst, &in_vals, t)?;
        }
        if let Some(table) = &drive.text_inputs
            && !text_inputs.is_empty()
        {
            let values: Vec<&str> = (0..text_inputs.len()).map(|j| table.held(j, t)).collect();
            inst.set_string(&text_inputs, &values)?;
        }
        outputs.read(inst, &mut y_out, t)?;
        let text_row = read_texts(inst, &text_vrs)?;
        row.clear();
        row.extend_from_slice(&y_out);
        if let (Some((c, refs)), Some((u_vrs, z_vars, y_vars)), Some(xk)) =
            (&drive.controller, &loop_vars, &mut xk)
        {
            for (ri, signal) in r.iter_mut().zip(refs) {
                *ri = signal.value(t);
            }
            match &closed_inside {
                Some(applied) => u.copy_from_slice(applied),
                // A sample: the controller state integrates (forward Euler) over the time
                // since the last one, then reads the plant and sets the control.
                None if k % every == 0 || ended => {
                    if let Some(since) = last_sample {
                        c.advance(xk, &v, t - since, &mut dxk);
                    }
                    z_vars.read(inst, &mut z, t)?;
                    y_vars.read(inst, &mut y, t)?;
                    let errors = r.iter().zip(&z).map(|(ri, zi)| ri - zi);
                    for (vi, e) in v.iter_mut().zip(errors.chain(y.iter().copied())) {
                        *vi = e;
                    }
                    c.output(xk, &v, &mut u);
                    inst.set_real(u_vrs, u.as_slice())?;
                    last_sample = Some(t);
                }
                // Between samples the control holds.
                None => {}
            }
            row.extend_from_slice(u.as_slice());
            row.extend_from_slice(&r);
        }
        traj.push(t, &row);
        on_row(t, &row, &text_row);
        if last {
            break;
        }
        inst.do_step(grid[k + 1] - t)?;
        for e in inst.take_event_rows() {
            // The controller's columns hold over the step.
            let held = &row[e.values.len()..];
            let mut event_row = e.values;
            event_row.extend_from_slice(held);
            traj.push(e.time, &event_row);
            on_row(e.time, &event_row, &e.texts);
        }
        t = match inst.ended_at() {
            Some(end) => {
                (last, ended) = (true, true);
                end
            }
            None => {
                k += 1;
                last = k + 1 == grid.len();
                grid[k]
            }
        };
    }
    Ok(())
}

/// How many communication steps make the controller's sample period (1 without one).
pub(crate) fn sample_every(c: &Controller, grid: &[f64], fmu: &str) -> Result<usize, FmuError> {
    let (Some(period), [t0, t1, ..]) = (c.sample_period, grid) else {
        return Ok(1);
    };
    let h = t1 - t0;
    let n = (period / h).round();
    if n >= 1.0 && (n * h - period).abs() <= 1e-9 * period {
        Ok(n as usize)
    } else {
        Err(FmuError::Variable {
            fmu: fmu.to_owned(),
            reason: format!(
                "the controller's sample_period of {period} s is not a whole multiple of the communication step of {h} s"
            ),
        })
    }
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
