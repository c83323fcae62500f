//! Allocation regression: after a warm-up call, `Selector::select` in every mode (ES, GDC, GWC, random, FS)
//! on 150 candidates and a 1024-point cloud performs zero heap allocations (counted by a global
//! allocator wrapper that counts only the test's own thread: the harness' threads allocate on
//! their own schedule under load), so it can run inside a 15 Hz control loop.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use fastgrasp_grasp::{Grasp, HAND_DOF, SelectionMode, SelectionParams, Selector, WorldFrame};
use nalgebra::Vector3;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Set on the thread whose allocations are counted (select is single-threaded).
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTED.try_with(Cell::get).unwrap_or(false) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn select_allocates_nothing_after_warm_up() {
    let points: Vec<[f64; 3]> = (0..1024)
        .map(|i| {
            let t = i as f64 * 0.618;
            [
                0.03 * t.sin(),
                0.5 + 0.04 * (1.3 * t).cos(),
                0.8 + 0.05 * (0.7 * t).sin(),
            ]
        })
        .collect();
    let cands: Vec<Grasp<WorldFrame>> = (0..150)
        .map(|k| {
            let a = k as f64 * 0.01;
            Grasp::new(
                Vector3::new(0.02 * a.sin(), 0.42, 0.85),
                [
                    std::f64::consts::FRAC_PI_2 + 0.3 * a.cos(),
                    0.2 * a.sin(),
                    0.0,
                ],
                [0.5; HAND_DOF],
            )
        })
        .collect();
    let mut sel = Selector::new(SelectionParams::default()).unwrap();
    COUNTED.with(|c| c.set(true));
    let robot = Vector3::new(0.0, -1.0, 0.0);
    for mode in [
        SelectionMode::Es,
        SelectionMode::GdcOnly,
        SelectionMode::GwcOnly,
        SelectionMode::Random,
        SelectionMode::Fs,
    ] {
        sel.select(&points, &cands, mode, robot).unwrap();
        let before = ALLOCS.load(Ordering::Relaxed);
        let chosen = sel.select(&points, &cands, mode, robot).unwrap().chosen;
        let after = ALLOCS.load(Ordering::Relaxed);
        assert!(chosen.is_some());
        assert_eq!(
            after - before,
            0,
            "mode {mode:?}: {} heap allocations in one select call",
            after - before
        );
    }
}
