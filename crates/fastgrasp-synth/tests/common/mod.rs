//! The synthesis tests' fixture: a 6 cm × 12 cm cylinder of 0.2 kg and its 4096-sample surface.

use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_synth::surface::ObjectSurface;

/// The 6 cm cylinder and its surface sampled from RNG stream `stream` (seed 0).
pub fn cylinder6(stream: u64) -> (ObjectModel, ObjectSurface) {
    let obj = fastgrasp_sim::primitives::cylinder_object("cyl6", 0.06, 0.12, 0.20);
    let mut rng = seeded_rng(0, SeedStream::Misc, stream);
    let surf = ObjectSurface::new(&obj, 4096, 0.01, &mut rng).unwrap();
    (obj, surf)
}
