//! SIGINT, SIGTERM and SIGHUP (Ctrl-C, `timeout`, Slurm, systemd). A command that stops
//! cleanly at its next iteration asks for [`stop_flag`]; the first signal then sets the
//! flag and the run ends the normal way, with its results written and its unpack folder
//! removed. Any other command, and a second signal, ends the process at once: the
//! command's rescue saves what was computed (the rows so far, the design so far), the
//! unpack folders are removed, and the exit status is 130.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

fn flag() -> &'static Arc<AtomicBool> {
    static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    STOP.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

/// Whether the running command watches [`stop_flag`].
static STOPPABLE: AtomicBool = AtomicBool::new(false);

/// Installs the handler; call once, early.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        if STOPPABLE.load(Ordering::SeqCst) && !flag().swap(true, Ordering::SeqCst) {
            return;
        }
        orchestrator::fmu::foreign::rescue();
        super::output::flush();
        orchestrator::fmu::remove_unpacked();
        let _ = writeln!(std::io::stderr(), "fmusyn: interrupted");
        // SAFETY: _exit ends the process without running destructors or atexit hooks
        // while other threads may still be inside the FMU.
        unsafe { libc::_exit(130) }
    });
}

/// The flag that the first signal sets (runs then stop at their next iteration and keep
/// what they have); a second signal ends the process at once.
pub fn stop_flag() -> Arc<AtomicBool> {
    STOPPABLE.store(true, Ordering::SeqCst);
    flag().clone()
}
