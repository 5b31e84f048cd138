//! Seeds and random streams.
//!
//! Every run's seed is derived from (base seed, scenario name, run index), so results never
//! depend on thread count or order. Within a run, the world's draws and the sensor's draws
//! come from separate streams, and the sensor's stream is re-seeded every cycle from the
//! cycle index: plans A, B and C on one seed see the same world and the same detector draws
//! (common random numbers) even when their egos, and so their fields of view, differ.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// SplitMix64's finalizer: a bijective mix of 64 bits.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// FNV-1a, 64 bits, of a byte string: a platform-independent hash for names.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The seed of run `run_index` of scenario `scenario` under base seed `base`.
pub fn run_seed(base: u64, scenario: &str, run_index: u64) -> u64 {
    mix64(mix64(base ^ fnv1a64(scenario.as_bytes())) ^ mix64(run_index))
}

/// The independent random streams of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// The scenario's `[random]` draws (the world).
    World,
    /// The detector, re-seeded per sensor cycle.
    Sensor,
}

/// The RNG of `stream` for a run with `seed`; `cycle` selects the sensor cycle.
pub fn rng(seed: u64, stream: Stream, cycle: u64) -> ChaCha8Rng {
    let tag = match stream {
        Stream::World => 0x5752_4c44,
        Stream::Sensor => 0x534e_5352,
    };
    ChaCha8Rng::seed_from_u64(mix64(mix64(seed ^ tag) ^ cycle))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_published_vectors() {
        // Reference values of the FNV-1a 64-bit test suite (Fowler, Noll, Vo).
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn splitmix_matches_reference_sequence() {
        // SplitMix64 seeded with 0 yields 0xe220a8397b1dcdaf first (Vigna's reference code);
        // mix64(0) is that first output.
        assert_eq!(mix64(0), 0xe220_a839_7b1d_cdaf);
    }

    #[test]
    fn run_seeds_differ_by_name_and_index_and_repeat() {
        let a = run_seed(1, "phantom_ahead", 0);
        assert_eq!(a, run_seed(1, "phantom_ahead", 0));
        assert_ne!(a, run_seed(1, "phantom_ahead", 1));
        assert_ne!(a, run_seed(1, "cut_in", 0));
        assert_ne!(a, run_seed(2, "phantom_ahead", 0));
        let mut seen: Vec<u64> = (0..10_000).map(|i| run_seed(7, "x", i)).collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 10_000);
    }
}
