//! Unpacking an FMU archive into a private temporary directory, refusing entries that
//! would land outside it.

use std::io::Read;
use std::path::{Component, Path, PathBuf};
use tempfile::TempDir;

/// Largest total uncompressed size accepted, against zip bombs.
const MAX_UNPACKED_BYTES: u64 = 4 << 30;

/// Checks an archive entry name and returns the relative path it unpacks to.
pub fn safe_entry_path(name: &str) -> Result<PathBuf, String> {
    if name.contains('\0') {
        return Err(format!("entry {name:?} has a NUL byte"));
    }
    let normalized = name.replace('\\', "/");
    if normalized.starts_with('/') || normalized.as_bytes().get(1) == Some(&b':') {
        return Err(format!("entry {name:?} has an absolute path"));
    }
    let path = PathBuf::from(&normalized);
    for c in path.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return Err(format!("entry {name:?} escapes the archive with '..'")),
            _ => return Err(format!("entry {name:?} has an absolute path")),
        }
    }
    Ok(path)
}

/// Unpacks `fmu` into a new temporary directory.
pub fn unpack(fmu: &Path) -> Result<TempDir, String> {
    let file = std::fs::File::open(fmu).map_err(|e| format!("cannot open: {e}"))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("not a valid zip archive ({e})"))?;
    let dir = tempfile::Builder::new()
        .prefix("fmusyn-")
        .tempdir()
        .map_err(|e| format!("cannot create a temporary directory: {e}"))?;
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
        let dest = dir.path().join(&rel);
        if entry.is_dir() {
            std::fs::create_dir_all(&dest).map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
            continue;
        }
        if let Some(parent) = dest.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
        }
        let mut out = std::fs::File::create(&dest).map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
        let limit = MAX_UNPACKED_BYTES - total;
        let n = std::io::copy(&mut (&mut entry).take(limit + 1), &mut out)
            .map_err(|e| format!("cannot unpack {name:?}: {e}"))?;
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
        assert!(safe_entry_path("./modelDescription.xml").is_ok());
        assert!(safe_entry_path("../evil.so").unwrap_err().contains(".."));
        assert!(safe_entry_path("a/../../evil").is_err());
        assert!(safe_entry_path("/etc/passwd").unwrap_err().contains("absolute"));
        assert!(safe_entry_path("C:\\x").unwrap_err().contains("absolute"));
        assert!(safe_entry_path("..\\x").is_err());
    }
}
