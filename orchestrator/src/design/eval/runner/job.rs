//! The jobs a runner runs, their results, and the [`Runner`] trait.

use crate::design::eval::EvalError;
use crate::linearize::Linearization;
use crate::trajectory::Trajectory;
use rayon::prelude::*;

/// One unit of FMU work.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Job {
    /// The closed-loop response of a scenario on the FMU, with design `kappa`.
    Simulate { scenario: usize, kappa: Vec<f64> },
    /// The linearization of a plant variant with the designed FMU parameters.
    Linearize {
        variant: String,
        parameters: Vec<(String, f64)>,
    },
}

/// The result of a [`Job`].
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub enum Done {
    Trajectory(Trajectory),
    Linearization(Box<Linearization>),
}

/// Runs batches of jobs. Every job is independent and deterministic, so a runner may run
/// them in any order and on any number of threads or processes; it returns the results
/// in job order, and the same bits as any other runner.
pub trait Runner: Send + Sync {
    /// The closed-loop response of scenario `scenario` on the FMU with design `kappa`;
    /// an error names what failed.
    fn simulate(&self, scenario: usize, kappa: &[f64]) -> Result<Trajectory, EvalError>;

    /// The linearization of `variant` with the designed `parameters`.
    fn linearize(&self, variant: &str, parameters: &[(String, f64)]) -> Result<Linearization, EvalError>;

    /// One job.
    fn run_one(&self, job: &Job) -> Result<Done, EvalError> {
        match job {
            Job::Simulate { scenario, kappa } => self.simulate(*scenario, kappa).map(Done::Trajectory),
            Job::Linearize { variant, parameters } => self
                .linearize(variant, parameters)
                .map(|l| Done::Linearization(Box::new(l))),
        }
    }

    /// Every job of `jobs`, in parallel, with the results in job order.
    fn run(&self, jobs: &[Job]) -> Vec<Result<Done, EvalError>> {
        match jobs {
            [one] => vec![self.run_one(one)],
            _ => jobs.par_iter().map(|job| self.run_one(job)).collect(),
        }
    }

    /// Worker processes started and lost (crashed, or killed after a timeout), for a
    /// runner that has them.
    fn workers(&self) -> Option<(usize, usize)> {
        None
    }
}

impl Done {
    /// The trajectory of a simulation job.
    pub fn trajectory(self) -> Result<Trajectory, EvalError> {
        match self {
            Done::Trajectory(t) => Ok(t),
            Done::Linearization(_) => Err(EvalError::Job(
                "a linearization where a trajectory was expected".into(),
            )),
        }
    }
}
