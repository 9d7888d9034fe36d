//! `--mpi`: a design or sweep run by `mpirun` (or Slurm's `srun`). Rank 0 runs the command
//! and writes every file; ranks 1 and up run its FMU jobs until rank 0 is done.

use anyhow::{Result, anyhow};
use orchestrator::design::eval::runner::mpi::{serve, with_ranks};
use orchestrator::design::{Backend, Isolation};

/// Runs `command` as rank 0 of the MPI job with the other ranks as its [`Backend`], or,
/// on ranks 1 and up, serves rank 0 until it stops. With a single rank, the command runs
/// alone, as without `--mpi`.
pub fn run(isolation: Option<Isolation>, command: impl FnOnce(Backend) -> Result<()> + Send) -> Result<()> {
    let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .ok_or_else(|| anyhow!("--mpi: MPI cannot be initialized (is it already?)"))?;
    let world = universe.world();
    use mpi::traits::Communicator;
    if world.rank() > 0 {
        // Rank 0 decides when the run ends: the signal that mpirun or srun passes on to
        // every rank at a Ctrl-C stops rank 0 after its current iteration, while the
        // others go on answering its jobs until it tells them to stop.
        // SAFETY: SIG_IGN is a valid disposition for these signals.
        unsafe {
            for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
                libc::signal(signal, libc::SIG_IGN);
            }
        }
        return serve(&world).map_err(|e| anyhow!(e));
    }
    if world.size() == 1 {
        return command(Backend::of(isolation));
    }
    with_ranks(&world, isolation, |pool| command(Backend::Mpi(pool)))
}
