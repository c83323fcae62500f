//! Routes MuJoCo's own messages (instability warnings, model compiler notes) away from
//! `MUJOCO_LOG.TXT` in the working directory: they are counted, and the first few of each run
//! go to stderr with a `mujoco:` prefix. Call [`route_mujoco_log`] first thing in `main`.

use std::sync::Once;
use std::sync::atomic::{AtomicU64, Ordering};

use mujoco_rs::prelude::*;

static WARNINGS: AtomicU64 = AtomicU64::new(0);
static INSTALL: Once = Once::new();
/// Messages printed in full before the rest are only counted.
const PRINT_FIRST: u64 = 5;

fn handler(m: &MjLogMessage) {
    let n = WARNINGS.fetch_add(1, Ordering::Relaxed);
    if n < PRINT_FIRST {
        eprintln!("mujoco: {:?}: {}", m.level(), m.subject());
    } else if n == PRINT_FIRST {
        eprintln!("mujoco: further messages are counted, not printed");
    }
}

/// Install the handler (once per process). Must run before any thread uses MuJoCo.
pub fn route_mujoco_log() {
    INSTALL.call_once(|| {
        // SAFETY: called at the start of `main`, before any other thread exists or MuJoCo runs.
        unsafe { set_log_handler(handler) };
    });
}

/// MuJoCo messages seen since [`route_mujoco_log`].
pub fn mujoco_messages() -> u64 {
    WARNINGS.load(Ordering::Relaxed)
}
