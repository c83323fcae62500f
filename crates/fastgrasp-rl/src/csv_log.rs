//! Per-iteration CSV log with CleanRL's keys (`charts/SPS`, `losses/approx_kl`, ...) plus
//! `reward/<term>`; one row per iteration, header fixed when the run starts.

use fastgrasp_core::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Appends rows to `metrics.csv`.
pub struct CsvLog {
    path: PathBuf,
    columns: Vec<String>,
}

impl CsvLog {
    /// Create (or, when resuming, reopen) the CSV at `path` with `columns`; rows whose first
    /// field (the iteration) exceeds `keep_up_to` are dropped so a resumed run rewrites them.
    pub fn open(path: &Path, columns: Vec<String>, keep_up_to: Option<usize>) -> Result<Self> {
        let header = columns.join(",");
        let mut text = format!("{header}\n");
        if let (Some(limit), Ok(old)) = (keep_up_to, std::fs::read_to_string(path)) {
            let mut lines = old.lines();
            if lines.next() == Some(header.as_str()) {
                for l in lines {
                    match l.split(',').next().and_then(|s| s.parse::<usize>().ok()) {
                        Some(it) if it <= limit => text.push_str(&format!("{l}\n")),
                        _ => {}
                    }
                }
            }
        }
        std::fs::write(path, text).map_err(|e| Error::io(path, e))?;
        Ok(CsvLog {
            path: path.into(),
            columns,
        })
    }

    /// Column names.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Append one row; `values` aligned with the columns (NaN written as empty).
    pub fn append(&mut self, values: &[f64]) -> Result<()> {
        assert_eq!(values.len(), self.columns.len(), "one value per column");
        let row: Vec<String> = values
            .iter()
            .map(|v| {
                if v.is_finite() {
                    format!("{v}")
                } else {
                    String::new()
                }
            })
            .collect();
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&self.path)
            .map_err(|e| Error::io(&self.path, e))?;
        writeln!(f, "{}", row.join(",")).map_err(|e| Error::io(&self.path, e))
    }
}
