//! An FMU that ends the process from inside a call. A library that calls `exit()` in
//! fmi2DoStep would end fmusyn with the FMU's status (often 0), no message and no result.
//! An `atexit` hook, installed with the first instance, sees whether the exit comes from
//! inside a foreign call. If so it runs the rescue that the running command registered
//! (which saves what was computed), prints one line and ends the process with status 1.
//!
//! The rescue is also what a command runs before it ends on a terminating signal.

use std::cell::Cell;
use std::io::Write;
use std::panic::AssertUnwindSafe;
use std::sync::{Arc, Mutex, Once};

thread_local! {
    /// The foreign function this thread is in and its FMU's label (the pointer and length
    /// of an `Arc<str>` that the instance keeps alive during the call). Plain `Copy` data
    /// without a destructor, so that it can still be read while the process exits.
    static CURRENT: Cell<Option<(&'static str, *const u8, usize)>> = const { Cell::new(None) };
}

type Rescue = Box<dyn Fn() + Send + Sync>;

static RESCUE: Mutex<Option<Rescue>> = Mutex::new(None);

/// Registers what to save if the process ends early (replaces an earlier rescue).
pub fn set_rescue(f: impl Fn() + Send + Sync + 'static) {
    *RESCUE.lock().unwrap_or_else(|e| e.into_inner()) = Some(Box::new(f));
}

/// Removes the registered rescue (its command has saved its results the normal way).
pub fn clear_rescue() {
    *RESCUE.lock().unwrap_or_else(|e| e.into_inner()) = None;
}

/// Runs the registered rescue, once; a panic in it is swallowed.
pub fn rescue() {
    let taken = match RESCUE.try_lock() {
        Ok(mut r) => r.take(),
        Err(std::sync::TryLockError::Poisoned(e)) => e.into_inner().take(),
        Err(std::sync::TryLockError::WouldBlock) => None,
    };
    if let Some(f) = taken {
        let _ = std::panic::catch_unwind(AssertUnwindSafe(f));
    }
}

/// Marks the calling thread as inside `function` of the FMU `label` until dropped.
pub(super) struct Call {
    outer: Option<(&'static str, *const u8, usize)>,
}

impl Call {
    #[inline]
    pub(super) fn enter(function: &'static str, label: &Arc<str>) -> Call {
        let outer = CURRENT.with(|c| c.replace(Some((function, label.as_ptr(), label.len()))));
        Call { outer }
    }
}

impl Drop for Call {
    #[inline]
    fn drop(&mut self) {
        CURRENT.with(|c| c.set(self.outer));
    }
}

extern "C" fn at_exit() {
    let Some((function, ptr, len)) = CURRENT.try_with(Cell::get).ok().flatten() else {
        return;
    };
    rescue();
    // SAFETY: the pointer and length are those of the label the instance holds for the
    // call that is still running on this thread.
    let label = unsafe { std::str::from_utf8_unchecked(std::slice::from_raw_parts(ptr, len)) };
    let _ = writeln!(
        std::io::stderr(),
        "fmusyn: error: {label}: the FMU ended the process (exit) inside {function}"
    );
    // SAFETY: _exit ends the process at once, which is the point here: the FMU's exit
    // must not report success.
    unsafe { libc::_exit(1) }
}

/// Installs the hook (once per process); called before the first foreign call.
pub(super) fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // SAFETY: registering a function with no preconditions.
        unsafe { libc::atexit(at_exit) };
    });
}
