//! Read a `.rrd` file back with rerun's own decoder (feature `rerun`): its magic bytes, the
//! number of messages and chunks, the entity paths and the span of the `sim_time` timeline —
//! what the tests and `fastgrasp eval record` check after writing.

use std::collections::BTreeSet;
use std::io::Read;
use std::path::Path;

use fastgrasp_core::Error;
use re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

/// The first four bytes of an RRD stream (`re_log_encoding::RRD_FOURCC`).
pub const RRD_MAGIC: [u8; 4] = re_log_encoding::RRD_FOURCC;

/// What a decoded file holds.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct RrdSummary {
    /// Decoded messages (store info + data).
    pub messages: usize,
    /// Data chunks.
    pub chunks: usize,
    /// Rows over all chunks.
    pub rows: usize,
    /// Distinct entity paths (`/world/robot/palm`, ...).
    pub entities: BTreeSet<String>,
    /// Largest `sim_time` seen (s).
    pub max_time_s: f64,
}

/// Decode every message of the file at `path`.
pub fn inspect_rrd(path: &Path) -> fastgrasp_core::Result<RrdSummary> {
    let bad = |msg: String| Error::Input {
        path: path.to_path_buf(),
        msg,
    };
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut magic = [0u8; 4];
    f.read_exact(&mut magic).map_err(|e| Error::io(path, e))?;
    if magic != RRD_MAGIC {
        return Err(bad(format!(
            "not an RRD file: starts with {magic:?}, expected {:?}",
            RRD_MAGIC
        )));
    }
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let dec = DecoderApp::decode_eager(std::io::BufReader::new(f))
        .map_err(|e| bad(format!("rerun decoder: {e}")))?;
    let mut s = RrdSummary::default();
    let timeline = rerun::TimelineName::from(crate::rrd::TIMELINE);
    for msg in dec {
        let msg = msg.map_err(|e| bad(format!("rerun decoder: {e}")))?;
        s.messages += 1;
        if let LogMsg::ArrowMsg(_, arrow) = &msg {
            let chunk = Chunk::from_arrow_msg(arrow).map_err(|e| bad(format!("chunk: {e}")))?;
            s.chunks += 1;
            s.rows += chunk.num_rows();
            s.entities.insert(chunk.entity_path().to_string());
            if let Some(t) = chunk.timelines().get(&timeline) {
                let r = t.time_range();
                s.max_time_s = s.max_time_s.max(r.max().as_i64() as f64 * 1e-9);
            }
        }
    }
    Ok(s)
}
