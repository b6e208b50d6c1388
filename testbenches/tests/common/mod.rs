//! The one seeded generator of the randomised tests: PCG (`rand_pcg::Pcg64`), seeded from
//! `RTACCEL_TEST_SEED` (decimal or `0x` hex) or else [`DEFAULT_SEED`]. Case `k` of a test draws
//! from its own generator, seeded with `seed + k`, so a failing case is reported as its seed
//! and case number and reruns alone.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};

pub use rand::RngExt;
use rand::SeedableRng;
pub use rand_pcg::Pcg64;

/// The seed when `RTACCEL_TEST_SEED` is not set.
pub const DEFAULT_SEED: u64 = 0x5CE4_EF02;

/// The seed of this run.
pub fn seed() -> u64 {
    let Ok(text) = std::env::var("RTACCEL_TEST_SEED") else {
        return DEFAULT_SEED;
    };
    let text = text.trim();
    let parsed = match text.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => text.parse(),
    };
    parsed.unwrap_or_else(|e| panic!("RTACCEL_TEST_SEED={text:?} is not a number: {e}"))
}

/// Runs `cases` cases of `test`, each with its generator; a failing case prints the seed and
/// the case number (and how to rerun it) before the failure propagates.
pub fn for_cases(cases: u64, mut test: impl FnMut(&mut Pcg64)) {
    let seed = seed();
    for case in 0..cases {
        let mut rng = Pcg64::seed_from_u64(seed.wrapping_add(case));
        if let Err(panic) = catch_unwind(AssertUnwindSafe(|| test(&mut rng))) {
            eprintln!(
                "failed with seed {seed:#x}, case {case} (rerun: RTACCEL_TEST_SEED={:#x}, case 0)",
                seed.wrapping_add(case)
            );
            resume_unwind(panic);
        }
    }
}
