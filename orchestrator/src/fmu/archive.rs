//! Unpacking an FMU archive into a private temporary directory, refusing entries that
//! would land outside it, duplicate entries and inflation past the caps.
//!
//! Each directory is named `fmusyn-<pid>-<random>`. A process that is killed cannot
//! remove its own; the next `unpack` removes those whose process is gone, and a
//! terminating signal removes them through [`remove_all`].

use std::collections::HashSet;
use std::io::Read;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;
use tempfile::TempDir;

/// Largest total uncompressed size accepted, against zip bombs.
const MAX_UNPACKED_BYTES: u64 = 4 << 30;

/// Largest `modelDescription.xml` accepted (the one entry fmusyn parses; it is read as it
/// comes, but one element of it is held whole).
pub const MAX_DESCRIPTION_BYTES: u64 = 256 << 20;

/// The name prefix of unpack directories in the temporary directory.
const PREFIX: &str = "fmusyn-";

/// Unpack directories of this process, for [`remove_all`].
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// An unpack directory, removed when dropped.
pub struct Unpacked(TempDir);

impl Unpacked {
    /// Takes `dir` over and registers it for [`remove_all`].
    fn new(dir: TempDir) -> Self {
        LIVE.lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(dir.path().to_path_buf());
        Unpacked(dir)
    }

    pub fn path(&self) -> &Path {
        self.0.path()
    }
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
        live.retain(|p| p != self.0.path());
    }
}

/// Removes every unpack directory of this process (for a process about to exit without
/// running destructors, after a terminating signal).
pub fn remove_all() {
    let live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    for dir in live.iter() {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// Checks an archive entry name and returns the relative path it unpacks to.
pub fn safe_entry_path(name: &str) -> Result<PathBuf, String> {
    if name.contains('\0') {
        return Err(format!("entry {name:?} has a NUL byte"));
    }
    let normalized = name.replace('\\', "/");
    if normalized.starts_with('/') || normalized.as_bytes().get(1) == Some(&b':') {
        return Err(format!("entry {name:?} has an absolute path"));
    }
    let mut path = PathBuf::new();
    for c in Path::new(&normalized).components() {
        match c {
            Component::Normal(part) => path.push(part),
            Component::CurDir => {}
            Component::ParentDir => return Err(format!("entry {name:?} escapes the archive with '..'")),
            _ => return Err(format!("entry {name:?} has an absolute path")),
        }
    }
    Ok(path)
}

/// The process id in an unpack directory's name `fmusyn-<pid>-<random>`.
fn owner_pid(name: &str) -> Option<libc::pid_t> {
    name.strip_prefix(PREFIX)?.split_once('-')?.0.parse().ok()
}

/// Removes the unpack directories, in `temp`, of this user's processes that are gone.
fn remove_stale(temp: &Path) {
    use std::os::unix::fs::MetadataExt;
    let Ok(entries) = std::fs::read_dir(temp) else {
        return;
    };
    // SAFETY: geteuid has no preconditions.
    let uid = unsafe { libc::geteuid() };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(owner_pid) else {
            continue;
        };
        let ours = entry.metadata().is_ok_and(|m| m.is_dir() && m.uid() == uid);
        // SAFETY: kill with signal 0 only checks whether the process exists.
        let gone = unsafe { libc::kill(pid, 0) } != 0
            && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH);
        if ours && gone && pid > 0 {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// Unpacks `fmu` into a new temporary directory.
pub fn unpack(fmu: &Path) -> Result<Unpacked, String> {
    let file = crate::files::open_regular(fmu)?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("not a valid zip archive ({e})"))?;
    if zip.has_duplicate_names() {
        return Err("two entries of the archive have the same name".into());
    }
    let temp = std::env::temp_dir();
    remove_stale(&temp);
    let dir = tempfile::Builder::new()
        .prefix(&format!("{PREFIX}{}-", std::process::id()))
        .tempdir_in(&temp)
        .map_err(|e| format!("cannot create a temporary directory: {e}"))?;
    let dir = Unpacked::new(dir);
    let mut seen = HashSet::new();
    let mut total = 0u64;
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| format!("cannot read entry {i}: {e}"))?;
        let name = entry
            .name()
            .map_err(|e| format!("entry {i} has an unreadable name: {e}"))?
            .into_owned();
        let rel = safe_entry_path(&name)?;
        if entry.is_symlink() {
            return Err(format!("entry {name:?} is a symbolic link"));
        }
        if !seen.insert(rel.clone()) && !entry.is_dir() {
            return Err(format!("entry {name:?} appears twice in the archive"));
        }
        let dest = dir.path().join(&rel);
        if entry.is_dir() {
            std::fs::create_dir_all(&dest).map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
            continue;
        }
        if let Some(parent) = dest.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
        }
        let mut out = std::fs::File::create(&dest).map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
        let description = rel == Path::new("modelDescription.xml");
        let limit = if description {
            MAX_DESCRIPTION_BYTES
        } else {
            MAX_UNPACKED_BYTES - total
        };
        let n = std::io::copy(&mut (&mut entry).take(limit + 1), &mut out)
            .map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
        if description && n > limit {
            return Err(format!(
                "modelDescription.xml inflates to more than {limit} bytes"
            ));
        }
        total += n;
        if total > MAX_UNPACKED_BYTES {
            return Err(format!("unpacks to more than {MAX_UNPACKED_BYTES} bytes"));
        }
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_paths_are_confined() {
        assert!(safe_entry_path("binaries/linux64/m.so").is_ok());
        assert_eq!(
            safe_entry_path("./a//b/./c").unwrap(),
            Path::new("a/b/c"),
            "one spelling per file, so that duplicates are found"
        );
        assert!(safe_entry_path("../evil.so").unwrap_err().contains(".."));
        assert!(safe_entry_path("a/../../evil").is_err());
        assert!(safe_entry_path("/etc/passwd").unwrap_err().contains("absolute"));
        assert!(safe_entry_path("C:\\x").unwrap_err().contains("absolute"));
        assert!(safe_entry_path("..\\x").is_err());
    }

    #[test]
    fn stale_directories_of_gone_processes_are_removed() {
        let temp = tempfile::tempdir().unwrap();
        // A process id that no process has (beyond the kernel's pid_max).
        let gone = temp.path().join(format!("{PREFIX}99999999-abc"));
        let alive = temp.path().join(format!("{PREFIX}{}-abc", std::process::id()));
        let other = temp.path().join("fmusyn-notapid");
        for d in [&gone, &alive, &other] {
            std::fs::create_dir(d).unwrap();
            std::fs::write(d.join("f"), "x").unwrap();
        }
        remove_stale(temp.path());
        assert!(!gone.exists());
        assert!(alive.exists() && other.exists());
        assert_eq!(owner_pid("fmusyn-12-x"), Some(12));
        assert_eq!(owner_pid("fmusyn-x"), None);
    }
}
