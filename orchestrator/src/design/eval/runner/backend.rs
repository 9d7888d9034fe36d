//! Where a run's FMU work goes: the choice of runner, made once per run and applied to
//! every problem the run evaluates (its stages, a sweep's cells, a worst-case search's
//! derived problems).

use super::in_process::{InProcess, check_names};
use super::isolated::{Isolation, Workers};
use super::job::Runner;
use crate::design::eval::EvalError;
use crate::design::problem::Problem;
use crate::fmu::Fmu;
use std::sync::Arc;

/// The runner a run uses for every problem it evaluates.
#[derive(Clone, Debug, Default)]
pub enum Backend {
    /// A pool of FMU instances in this process.
    #[default]
    InProcess,
    /// Worker processes (`--isolated`).
    Isolated(Isolation),
    /// The other ranks of an MPI job (`--mpi`).
    #[cfg(feature = "mpi")]
    Mpi(super::mpi::Pool),
}

impl Backend {
    /// The backend of `isolation`: isolated workers if given, this process otherwise.
    pub fn of(isolation: Option<Isolation>) -> Self {
        isolation.map_or(Backend::InProcess, Backend::Isolated)
    }

    /// A runner for `problem` on `fmu`, whose names are checked against the FMU first.
    pub fn runner<'a>(&self, problem: &'a Problem, fmu: &'a Fmu) -> Result<Arc<dyn Runner + 'a>, EvalError> {
        Ok(match self {
            Backend::InProcess => Arc::new(InProcess::new(problem, fmu)?),
            Backend::Isolated(isolation) => {
                check_names(problem, fmu)?;
                Arc::new(Workers::new(isolation.clone(), problem, fmu))
            }
            #[cfg(feature = "mpi")]
            Backend::Mpi(pool) => {
                check_names(problem, fmu)?;
                Arc::new(pool.runner(problem))
            }
        })
    }
}
