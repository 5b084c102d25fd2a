//! Helpers shared by the crate's unit tests (compiled only under `cfg(test)`).
//!
//! Property tests are deterministic by default: every `proptest!` block takes its
//! configuration from [`proptest_config`], which fixes the RNG seed so `cargo test` draws
//! the same cases on every machine and every run. Set `PARAKIN_THOROUGH=1` to draw fresh
//! random cases (10× as many); a failure found that way is kept as an explicit regression
//! test next to the property it broke.

use proptest::test_runner::{Config, RngSeed};

/// Seed of the deterministic (CI) mode.
pub const CI_SEED: u64 = 0x5041_5241_4b49_4e31; // "PARAKIN1"

/// True when `PARAKIN_THOROUGH=1` (random seeds, more cases).
pub fn thorough() -> bool {
    std::env::var("PARAKIN_THOROUGH").is_ok_and(|v| v.trim() == "1")
}

/// Proptest configuration with `cases` cases and a fixed seed, or (thorough mode) a random
/// seed and `10 × cases` cases. Failure persistence files are not written: regressions are
/// kept as named unit tests instead.
pub fn proptest_config(cases: u32) -> Config {
    let base = Config::default();
    let (cases, rng_seed) = if thorough() { (cases.saturating_mul(10), RngSeed::Random) } else { (cases, RngSeed::Fixed(CI_SEED)) };
    // rejections (prop_assume!) scale with the number of cases: the default cap of 1024
    // aborted the 10× thorough runs of properties that reject most unreachable poses
    let max_global_rejects = base.max_global_rejects.max(cases.saturating_mul(8));
    Config { cases, rng_seed, max_global_rejects, failure_persistence: None, ..base }
}
