//! The output file of a recording, checked before the episode runs: it must end in `.rrd`, not
//! be a folder, not exist unless `force`, and its folder must be creatable and writable.
//! Files are written to `<out>.partial` and renamed at the end, so a failed run never leaves a
//! truncated `.rrd` behind.

use std::path::{Path, PathBuf};

use fastgrasp_core::Error;

/// The temporary file a recording is written to before it is renamed to `out`.
pub fn partial_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

/// Check (and create the folder of) the output file `out`; errors name `--out` and the fix.
pub fn check_out(out: &Path, force: bool) -> fastgrasp_core::Result<()> {
    let bad = |msg: String| Error::config("--out", msg);
    if out.extension().and_then(|e| e.to_str()) != Some("rrd") {
        return Err(bad(format!(
            "{}: a recording file must end in .rrd (e.g. out/record/trial0.rrd)",
            out.display()
        )));
    }
    if out.is_dir() {
        return Err(bad(format!(
            "{} is a folder; give a file name ending in .rrd",
            out.display()
        )));
    }
    if out.exists() && !force {
        return Err(bad(format!(
            "{} already exists; pass --force to overwrite it or choose another --out",
            out.display()
        )));
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| {
        bad(format!(
            "cannot create the folder {} of {} ({e}); choose a writable --out",
            dir.display(),
            out.display()
        ))
    })?;
    let probe = partial_path(out);
    std::fs::write(&probe, b"").map_err(|e| {
        bad(format!(
            "cannot write to {} ({e}); choose a writable --out",
            dir.display()
        ))
    })?;
    std::fs::remove_file(&probe).map_err(|e| Error::io(&probe, e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_wrong_extension_existing_files_and_folders() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("a.rrd");
        check_out(&f, false).unwrap();
        assert!(!partial_path(&f).exists(), "the probe is removed");
        std::fs::write(&f, b"x").unwrap();
        let e = check_out(&f, false).unwrap_err().to_string();
        assert!(e.contains("--force"), "{e}");
        check_out(&f, true).unwrap();
        let e = check_out(&d.path().join("a.txt"), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains(".rrd"), "{e}");
        let sub = d.path().join("x.rrd");
        std::fs::create_dir(&sub).unwrap();
        assert!(
            check_out(&sub, true)
                .unwrap_err()
                .to_string()
                .contains("folder")
        );
        // The folder is created.
        check_out(&d.path().join("new/deeper/b.rrd"), false).unwrap();
        assert!(d.path().join("new/deeper").is_dir());
    }

    #[test]
    fn refuses_a_folder_under_a_file() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("file");
        std::fs::write(&f, b"x").unwrap();
        let e = check_out(&f.join("a.rrd"), false).unwrap_err().to_string();
        assert!(e.contains("writable --out"), "{e}");
    }
}
