//! One run per output folder. A run holds an exclusive `flock` on `<out>/fmusyn.lock` for
//! its whole life; the kernel releases it when the process ends, however it ends, so a
//! lock is never stale. A second run on the same folder is refused with one line that
//! names the holder.

use anyhow::{Result, anyhow, bail};
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::os::fd::AsRawFd;
use std::path::Path;

/// The lock on an output folder, held until dropped.
pub struct OutLock {
    _file: File,
}

/// Creates `dir` if needed and locks it for this process.
pub fn lock(dir: &Path) -> Result<OutLock> {
    std::fs::create_dir_all(dir).map_err(|e| anyhow!("{}: {e}", dir.display()))?;
    let path = dir.join("fmusyn.lock");
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    // SAFETY: flock on a descriptor owned by `file`.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
        let mut holder = String::new();
        let _ = file.read_to_string(&mut holder);
        let holder = holder.lines().next().unwrap_or("").trim();
        bail!(
            "{}: another run uses this output folder ({}); wait for it to end or give another --out",
            dir.display(),
            if holder.is_empty() {
                "a process that is starting"
            } else {
                holder
            }
        );
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let note = format!("pid {}: fmusyn {}\n", std::process::id(), args.join(" "));
    file.set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| file.write_all(note.as_bytes()))
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(OutLock { _file: file })
}
