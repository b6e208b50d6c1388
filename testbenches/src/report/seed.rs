//! The seed's own figures as report rows beside the model's.

use crate::job::{
    SEED_ACCELERATOR_NS_PER_TEST, SEED_INTERSECTION_TESTS, SEED_SOFTWARE_NS_PER_TEST,
};

/// (label, preset, clock MHz, tests, ns per test, DSP48E slices).
pub type SeedRow = (
    &'static str,
    &'static str,
    Option<f64>,
    Option<u64>,
    Option<f64>,
    Option<u32>,
);

/// The seed's own figures (its report, section 5), as rows beside the model's:
/// (label, preset, clock MHz, tests, ns per test, DSP48E slices).
pub fn seed_rows() -> Vec<SeedRow> {
    vec![
        (
            "seed: software, Pentium D 2.8 GHz",
            "software",
            None,
            Some(SEED_INTERSECTION_TESTS),
            Some(SEED_SOFTWARE_NS_PER_TEST),
            None,
        ),
        (
            "seed: accelerator, no timing closure",
            "seed-naive",
            None,
            None,
            None,
            Some(64),
        ),
        (
            "seed: accelerator",
            "seed-shared",
            Some(60.0),
            None,
            None,
            Some(32),
        ),
        (
            "seed: accelerator",
            "seed-parallel",
            Some(64.0),
            Some(SEED_INTERSECTION_TESTS),
            Some(SEED_ACCELERATOR_NS_PER_TEST),
            Some(44),
        ),
    ]
}
