//! The checkpoint-folder protocol shared by PPO (`fastgrasp_rl::checkpoint`) and the CVAE
//! (`fastgrasp_cvae::checkpoint`): each checkpoint is a folder `RUN/checkpoints/NAME`,
//! written into a fresh `NAME.tmp` and renamed into place, and `RUN/checkpoints/latest` (a
//! one-line file, itself replaced atomically) names the newest. A killed run leaves at
//! worst a stale `.tmp`, never a half-written checkpoint or pointer.

use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// A checkpoint folder being written: fill [`DirWrite::path`], then [`DirWrite::commit`].
#[derive(Debug)]
pub struct DirWrite {
    dir: PathBuf,
    tmp: PathBuf,
}

impl DirWrite {
    /// Start writing the checkpoint folder `dir` (`RUN/checkpoints/NAME`): a fresh, empty
    /// sibling `NAME.tmp` (a stale one from a killed run is removed).
    pub fn begin(dir: &Path) -> Result<DirWrite> {
        let tmp = dir.with_extension("tmp");
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
        }
        std::fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
        Ok(DirWrite {
            dir: dir.to_path_buf(),
            tmp,
        })
    }

    /// Where the checkpoint's files go until [`DirWrite::commit`].
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Replace `dir` with the written folder and point `checkpoints/latest` at it; returns
    /// `dir`.
    pub fn commit(self) -> Result<PathBuf> {
        if self.dir.exists() {
            std::fs::remove_dir_all(&self.dir).map_err(|e| Error::io(&self.dir, e))?;
        }
        std::fs::rename(&self.tmp, &self.dir).map_err(|e| Error::io(&self.dir, e))?;
        let name = self
            .dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let root = self.dir.parent().unwrap_or(Path::new("."));
        crate::write_atomic(&root.join("latest"), name.as_bytes())?;
        Ok(self.dir)
    }
}

/// Resolve a checkpoint path: a checkpoint folder itself (`is_checkpoint`), a run folder or
/// its `checkpoints/` folder (then the one `latest` names), or the `checkpoints/latest`
/// pointer file itself; `None` when none of these holds a checkpoint.
pub fn resolve_checkpoint(path: &Path, is_checkpoint: impl Fn(&Path) -> bool) -> Option<PathBuf> {
    if is_checkpoint(path) {
        return Some(path.to_path_buf());
    }
    let named = |pointer: &Path| {
        let name = std::fs::read_to_string(pointer).ok()?;
        let dir = pointer.parent()?.join(name.trim());
        is_checkpoint(&dir).then_some(dir)
    };
    if path.is_file() {
        return named(path);
    }
    [path.join("checkpoints"), path.to_path_buf()]
        .iter()
        .find_map(|base| named(&base.join("latest")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_committed_checkpoint_is_found_from_every_spelling_and_a_stale_tmp_is_replaced() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        let run = d.join("run");
        let dir = run.join("checkpoints/iter_000007");
        // A killed run's leftover temporary folder.
        std::fs::create_dir_all(dir.with_extension("tmp")).unwrap();
        std::fs::write(dir.with_extension("tmp").join("junk"), "x").unwrap();
        let w = DirWrite::begin(&dir).unwrap();
        assert!(
            !w.path().join("junk").exists(),
            "the stale temporary is emptied"
        );
        std::fs::write(w.path().join("state.json"), "{}").unwrap();
        assert_eq!(w.commit().unwrap(), dir);
        let is = |p: &Path| p.join("state.json").is_file();
        for p in [
            run.clone(),
            run.join("checkpoints"),
            run.join("checkpoints/latest"),
            dir.clone(),
        ] {
            assert_eq!(
                resolve_checkpoint(&p, is),
                Some(dir.clone()),
                "{}",
                p.display()
            );
        }
        assert_eq!(resolve_checkpoint(d, is), None);
        assert!(!dir.with_extension("tmp").exists());
    }
}
