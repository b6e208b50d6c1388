//! The design files of the repository's `designs/` folder, embedded so that `--preset NAME`
//! works from any directory. The first four are the seed's designs and ours, in the seed's
//! order; the rest are the design exploration.

macro_rules! design {
    ($file:literal) => {
        (
            $file,
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../designs/", $file)),
        )
    };
}

/// `(file name, text)` of every shipped design.
pub(crate) const FILES: &[(&str, &str)] = &[
    design!("seed-naive.toml"),
    design!("seed-shared.toml"),
    design!("seed-parallel.toml"),
    design!("pipelined.toml"),
    design!("seed-unsplit.toml"),
    design!("seed-lean-link.toml"),
    design!("seed-in-flight.toml"),
    design!("seed-raygen.toml"),
    design!("bvh.toml"),
];
