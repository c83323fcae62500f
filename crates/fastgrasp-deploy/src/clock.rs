//! The loop's clock: wall time paced in real time on a robot, or simulated time that advances
//! the physics (the simulator in lock step).

use std::time::{Duration, Instant};

/// Time source and pacing of the 15 Hz loop.
pub trait Clock {
    /// Current time (s) since the clock started.
    fn now(&self) -> f64;
    /// Block (or simulate) until time `t` (s). Returns at once if `t` has passed.
    fn wait_until(&mut self, t: f64);
}

/// Real time: `now` is the wall time since creation, `wait_until` sleeps (the last 1.5 ms spin,
/// for sub-millisecond jitter).
#[derive(Debug, Clone, Copy)]
pub struct WallClock {
    start: Instant,
}

impl Default for WallClock {
    fn default() -> Self {
        WallClock {
            start: Instant::now(),
        }
    }
}

impl Clock for WallClock {
    fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
    fn wait_until(&mut self, t: f64) {
        let spin = 1.5e-3;
        loop {
            let left = t - self.now();
            if left <= 0.0 {
                return;
            }
            if left > spin {
                std::thread::sleep(Duration::from_secs_f64(left - spin));
            } else {
                std::hint::spin_loop();
            }
        }
    }
}
