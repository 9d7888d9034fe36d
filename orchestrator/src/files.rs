//! Opening the files a user names (FMUs, problem files, controller files, input tables,
//! designs, checkpoints): only regular files are read, since a named pipe or a device
//! would block or never end, and text files are read up to a size cap.

use std::fs::File;
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// Largest text file read whole (problem files, controller files, designs, checkpoints).
pub const MAX_TEXT_BYTES: u64 = 1 << 30;

/// What a non-regular file is, for messages.
fn kind(t: std::fs::FileType) -> &'static str {
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a named pipe"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else {
        "not a regular file"
    }
}

/// Opens `path` for reading if it is a regular file; the error is the reason alone (the
/// caller names the file). The open itself never blocks: it is made with `O_NONBLOCK`
/// (which makes opening a FIFO return at once), the type is checked on the open
/// descriptor, and only then is the flag cleared.
pub fn open_regular(path: &Path) -> Result<File, String> {
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| e.to_string())?;
    let t = file.metadata().map_err(|e| e.to_string())?.file_type();
    if !t.is_file() {
        return Err(format!("{}, not a regular file", kind(t)));
    }
    use std::os::fd::AsRawFd;
    let fd = file.as_raw_fd();
    // SAFETY: fcntl on a descriptor this function owns, with flags it read from it.
    let cleared = unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFL);
        flags >= 0 && libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) == 0
    };
    if !cleared {
        return Err(std::io::Error::last_os_error().to_string());
    }
    Ok(file)
}

/// The bytes of the regular file `path`, refused past `limit` bytes.
pub fn read_capped(path: &Path, limit: u64) -> Result<Vec<u8>, String> {
    let file = open_regular(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if bytes.len() as u64 > limit {
        return Err(format!("{}: larger than {limit} bytes", path.display()));
    }
    Ok(bytes)
}

/// The UTF-8 text of the regular file `path` (at most [`MAX_TEXT_BYTES`]).
pub fn read_text(path: &Path) -> Result<String, String> {
    String::from_utf8(read_capped(path, MAX_TEXT_BYTES)?)
        .map_err(|_| format!("{}: not UTF-8 text", path.display()))
}

/// Creates the folder `path` is to be written into, if it is missing (as `mkdir -p`).
pub fn create_parent(path: &Path) -> std::io::Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir),
        _ => Ok(()),
    }
}

/// Writes a file so that a reader never sees it half written: temporary file, fsync, rename.
///
/// The temporary file has a name of its own (two writers never share it), and the folder
/// is synced after the rename, so that a kill at any moment leaves the old file or the
/// new one, whole, even across a power failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    replace(path, bytes, true)
}

/// [`write_atomic`], with the two fsyncs only if `durable`: without them a killed process
/// still leaves the old file or the new one, whole (the rename is atomic), and only a
/// crash of the whole machine may lose the latest writes. For files replaced many times
/// a second, such as checkpoints, which are then synced now and then.
pub fn replace(path: &Path, bytes: &[u8], durable: bool) -> Result<(), String> {
    use std::io::Write;
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".partial-")
        .tempfile_in(dir)
        .map_err(err)?;
    tmp.write_all(bytes).map_err(err)?;
    if durable {
        tmp.as_file().sync_all().map_err(err)?;
    }
    tmp.persist(path).map_err(|e| err(e.error))?;
    if durable && let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Replaces a file many times a second, as a checkpoint after every iterate: a write is
/// made only if the last one is older than [`Self::INTERVAL`], and synced to disk only if
/// the last synced one is older than [`Self::SYNC_INTERVAL`] (see [`replace`]). A killed
/// process therefore loses at most the last [`Self::INTERVAL`] of work; the write after the
/// last one of a run should be [`write_atomic`].
#[derive(Debug)]
pub struct Replacer {
    written: Option<std::time::Instant>,
    synced: Option<std::time::Instant>,
}

impl Replacer {
    /// The longest time between two writes.
    pub const INTERVAL: std::time::Duration = std::time::Duration::from_millis(100);
    /// The longest time between two synced writes.
    pub const SYNC_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

    /// A replacer whose first write is made and synced.
    pub fn new() -> Self {
        Replacer {
            written: None,
            synced: None,
        }
    }

    /// Whether the next [`Self::write`] writes: the last write is older than
    /// [`Self::INTERVAL`]. The caller may skip building the bytes otherwise.
    pub fn due(&self) -> bool {
        self.written.is_none_or(|t| t.elapsed() >= Self::INTERVAL)
    }

    /// Replaces `path` with `bytes` if [`Self::due`], synced if the last synced write is
    /// older than [`Self::SYNC_INTERVAL`].
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), String> {
        if !self.due() {
            return Ok(());
        }
        let durable = self.synced.is_none_or(|t| t.elapsed() >= Self::SYNC_INTERVAL);
        replace(path, bytes, durable)?;
        let now = std::time::Instant::now();
        self.written = Some(now);
        if durable {
            self.synced = Some(now);
        }
        Ok(())
    }
}

impl Default for Replacer {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pipes_and_directories_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = read_text(&fifo).unwrap_err();
        assert!(e.contains("a named pipe, not a regular file"), "{e}");
        let e = read_text(dir.path()).unwrap_err();
        assert!(e.contains("a directory"), "{e}");
        let file = dir.path().join("f.txt");
        std::fs::write(&file, "hello").unwrap();
        assert_eq!(read_text(&file).unwrap(), "hello");
        assert!(read_capped(&file, 4).unwrap_err().contains("larger than 4 bytes"));
        assert_eq!(read_capped(&file, u64::MAX).unwrap(), b"hello", "no cap");
        std::fs::write(&file, b"\xff\xfe").unwrap();
        assert!(read_text(&file).unwrap_err().contains("not UTF-8"));
    }
}
