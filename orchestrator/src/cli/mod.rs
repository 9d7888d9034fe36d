//! Command implementations of the `fmusyn` binary that are more than a few lines.

pub mod design;
#[cfg(feature = "mpi")]
pub mod mpi;
pub mod out_lock;
pub mod output;
pub mod rows;
pub mod signals;
pub mod sweep;

use anyhow::{Result, anyhow, bail};
use orchestrator::design::{Backend, Isolation};
use std::time::Duration;

/// Options of every command that runs designs.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar and no summary.
    #[arg(long)]
    pub quiet: bool,
    /// Override options.max_iterations.
    #[arg(long)]
    pub max_iterations: Option<usize>,
    #[command(flatten)]
    pub isolation: IsolationArgs,
    /// Run as an MPI job under mpirun or srun: rank 0 designs and writes every file, the
    /// other ranks run the FMU (needs a build with `--features mpi`).
    #[arg(long)]
    pub mpi: bool,
}

impl RunArgs {
    /// Runs `command` with the runner these options ask for: the ranks of the MPI job
    /// with `--mpi` (where only rank 0 runs `command`), worker processes with
    /// `--isolated`, this process otherwise.
    pub fn with_backend(&self, command: impl FnOnce(Backend) -> Result<()> + Send) -> Result<()> {
        let isolation = self.isolation.isolation()?;
        if self.mpi {
            #[cfg(feature = "mpi")]
            return mpi::run(isolation, command);
            #[cfg(not(feature = "mpi"))]
            bail!(
                "--mpi: this fmusyn was built without MPI; build it with `cargo build --release --features mpi`"
            );
        }
        command(Backend::of(isolation))
    }
}

/// Where the FMU runs.
#[derive(clap::Args)]
pub struct IsolationArgs {
    /// Run the FMU in worker processes: an FMU that crashes or hangs costs one failed
    /// evaluation (the line search backtracks), not the run.
    #[arg(long)]
    pub isolated: bool,
    /// With --isolated: the longest wait for one simulation or linearization, in seconds;
    /// a worker that takes longer is killed.
    #[arg(
        long,
        requires = "isolated",
        default_value_t = 60.0,
        value_name = "SECONDS",
        allow_negative_numbers = true
    )]
    pub timeout: f64,
}

impl IsolationArgs {
    /// The isolation of these options (workers are this program's `worker` command).
    pub fn isolation(&self) -> Result<Option<Isolation>> {
        if !self.isolated {
            return Ok(None);
        }
        let timeout = match Duration::try_from_secs_f64(self.timeout) {
            Ok(t) if !t.is_zero() => t,
            _ => bail!(
                "--timeout must be a positive number of seconds, not {}",
                self.timeout
            ),
        };
        let program = std::env::current_exe()
            .map_err(|e| anyhow!("cannot find the fmusyn program for its workers: {e}"))?;
        Ok(Some(Isolation {
            program,
            args: vec!["worker".into()],
            timeout: Some(timeout),
        }))
    }
}

/// A thread pool of `threads` workers (default: all cores).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build()
        .map_err(|e| anyhow!("cannot start the thread pool: {e}"))
}

pub use signals::stop_flag;
