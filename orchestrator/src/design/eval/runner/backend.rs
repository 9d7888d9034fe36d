//! Where a run's FMU work goes: the choice of runner, made once per run and applied to
//! every problem the run evaluates (its stages, a sweep's cells, a worst-case search's
//! derived problems).

use super::in_process::{InProcess, check_names};
use super::isolated::{Isolation, Workers};
use super::job::Runner;
use crate::design::eval::EvalError;
use crate::design::eval::evaluator::Evaluator;
use crate::design::eval::optimize::Optimized;
use crate::design::problem::Problem;
use crate::design::solver::error::SolverError;
use crate::fmu::Fmu;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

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

    /// The evaluator of `problem` (every scenario on the linearization if `linear`),
    /// with every FMU call made on this backend.
    pub fn evaluator<'a>(
        &self,
        problem: &'a Problem,
        fmu: &'a Fmu,
        linear: bool,
    ) -> Result<Evaluator<'a>, EvalError> {
        Evaluator::with_runner(problem, fmu, linear, self.runner(problem, fmu)?)
    }

    /// A whole new run of Algorithm 1 on `problem` from `start` (every scenario on the
    /// linearization if `linear`): on one rank of an MPI job, which sends back only the
    /// outcome; here otherwise, on a new evaluator of this backend. A `stop` ends the run
    /// after its current iteration, wherever it runs.
    pub fn optimize(
        &self,
        problem: &Problem,
        fmu: &Fmu,
        start: &[f64],
        linear: bool,
        stop: &AtomicBool,
    ) -> Result<Optimized, SolverError<EvalError>> {
        #[cfg(feature = "mpi")]
        if let Backend::Mpi(pool) = self {
            check_names(problem, fmu).map_err(SolverError::Function)?;
            return pool.optimize(problem, start, linear, stop);
        }
        let ev = self
            .evaluator(problem, fmu, linear)
            .map_err(SolverError::Function)?;
        Optimized::run(&ev, start, stop)
    }

    /// Runs `f`, whose parallel iterators start one whole design or evaluation per item,
    /// on threads enough to keep the backend busy: one per rank that serves an MPI job,
    /// the current thread pool otherwise.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match self {
            #[cfg(feature = "mpi")]
            Backend::Mpi(pool) => pool.install(f),
            _ => f(),
        }
    }
}
