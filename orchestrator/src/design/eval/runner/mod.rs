//! Runners: where the FMU work of a design run happens. A [`Runner`] takes a batch of
//! simulation and linearization jobs and gives their results in job order; it is
//! implemented in this process over a pool of FMU instances ([`InProcess`]) and by
//! isolated worker processes ([`Workers`]) and, with the `mpi` feature, by the other
//! ranks of an MPI job ([`mpi`]). A [`Backend`] says which one a run uses.

mod backend;
mod in_process;
mod isolated;
mod job;
#[cfg(feature = "mpi")]
pub mod mpi;

pub use backend::Backend;
pub use in_process::{InProcess, check_names, choose_interface};
pub use isolated::{Isolation, Workers, serve, serve_stdio};
pub use job::{Done, Job, Runner};
