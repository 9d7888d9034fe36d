//! fmusyn's own standard output, kept apart from the FMU's. An in-process FMU that prints
//! writes to descriptor 1, so at start-up descriptor 1 is pointed at stderr and fmusyn
//! keeps a duplicate of the real stdout for its CSV, JSON and tables. The output is
//! line-buffered (progress lines show as they come); [`flush`] runs at the end and in
//! every rescue, so nothing printed is lost.

use std::fmt;
use std::fs::File;
use std::io::{LineWriter, Write};
use std::os::fd::FromRawFd;
use std::sync::Mutex;

enum Sink {
    /// Not separated (yet): the process's stdout.
    Std,
    /// The duplicate of the real stdout.
    Dup(LineWriter<File>),
}

static OUT: Mutex<Sink> = Mutex::new(Sink::Std);

/// Keeps a duplicate of stdout for fmusyn and points descriptor 1 at stderr. Call once,
/// before any FMU is loaded; on failure fmusyn keeps writing to descriptor 1.
pub fn separate() {
    // SAFETY: dup and dup2 on the standard descriptors; the duplicate is owned by the
    // file made from it and by nothing else.
    let dup = unsafe {
        let fd = libc::dup(1);
        if fd < 0 {
            return;
        }
        if libc::dup2(2, 1) < 0 {
            libc::close(fd);
            return;
        }
        File::from_raw_fd(fd)
    };
    *OUT.lock().unwrap_or_else(|e| e.into_inner()) = Sink::Dup(LineWriter::new(dup));
}

/// Writes to fmusyn's stdout (the `out!` and `outln!` macros). A write that fails (a
/// closed pipe) is dropped, as there is nowhere left to report it.
pub fn print(args: fmt::Arguments) {
    match &mut *OUT.lock().unwrap_or_else(|e| e.into_inner()) {
        Sink::Std => {
            let _ = std::io::stdout().write_fmt(args);
        }
        Sink::Dup(w) => {
            let _ = w.write_fmt(args);
        }
    }
}

/// A `Write` onto fmusyn's stdout.
pub struct Stdout;

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut *OUT.lock().unwrap_or_else(|e| e.into_inner()) {
            Sink::Std => std::io::stdout().write(buf),
            Sink::Dup(w) => w.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut *OUT.lock().unwrap_or_else(|e| e.into_inner()) {
            Sink::Std => std::io::stdout().flush(),
            Sink::Dup(w) => w.flush(),
        }
    }
}

/// Flushes fmusyn's stdout. Never blocks on a lock held elsewhere (it may run while the
/// process ends).
pub fn flush() {
    if let Ok(mut out) = OUT.try_lock() {
        let _ = match &mut *out {
            Sink::Std => std::io::stdout().flush(),
            Sink::Dup(w) => w.flush(),
        };
    }
}
