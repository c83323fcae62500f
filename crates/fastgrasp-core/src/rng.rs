//! Seeded, thread-count-independent random streams: one ChaCha8 stream per (seed, purpose, index).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Purposes get distinct stream ids so that adding a consumer never shifts another's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u64)]
pub enum SeedStream {
    /// Episode resets (object choice, poses, domain randomization) of env `index`.
    Reset = 1,
    /// Observation and action noise of env `index`.
    Noise = 2,
    /// Random policies and scripted controllers.
    Policy = 3,
    /// Object library generation.
    Objects = 4,
    /// Anything else (tests, tools).
    Misc = 5,
}

/// A ChaCha8 RNG for `(seed, stream, index)`; independent of thread scheduling.
pub fn seeded_rng(seed: u64, stream: SeedStream, index: u64) -> ChaCha8Rng {
    // SplitMix-style mixing of the three words into a 256-bit key.
    let mut key = [0u8; 32];
    let words = [seed, stream as u64, index, 0x9E37_79B9_7F4A_7C15];
    for (i, w) in words.iter().enumerate() {
        let mut z = w.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(i as u64 + 1));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        key[i * 8..i * 8 + 8].copy_from_slice(&z.to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = seeded_rng(1, SeedStream::Reset, 0).random();
        let b: u64 = seeded_rng(1, SeedStream::Reset, 0).random();
        let c: u64 = seeded_rng(1, SeedStream::Reset, 1).random();
        let d: u64 = seeded_rng(1, SeedStream::Noise, 0).random();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }
}
