//! Writing a file so that a reader (or a killed run's resume) sees the old file or the new
//! one, never half of one: a sibling temporary file, fsync, rename over the target.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// The sibling temporary of `path` (`.NAME.tmp-PID`, hidden, unique per process).
fn temp_of(path: &Path) -> Result<(PathBuf, PathBuf)> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    Ok((dir, tmp))
}

/// Write `bytes` to `path` atomically (its folder is created if missing).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// Write `path` atomically through `write`, which streams into a buffered temporary file;
/// on any error the temporary is removed and `path` is untouched.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let (_, tmp) = temp_of(path)?;
    let result = (|| -> std::io::Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        write(&mut f)?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        let p = d.join("sub/out.txt");
        write_atomic(&p, b"old").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        let e = write_atomic_with(&p, |f| {
            f.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("out.txt") && e.contains("disk full"), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"old", "the old file survives");
        let left: Vec<_> = std::fs::read_dir(d.join("sub")).unwrap().collect();
        assert_eq!(left.len(), 1, "no temporary left behind");
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
    }
}
