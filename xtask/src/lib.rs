//! Repository tasks, run as `cargo xtask TASK` (the alias is in `.cargo/config.toml`).
//!
//! `cargo xtask docs` regenerates every measured table of the docs from the `rtaccel` binary;
//! `cargo xtask docs --check` compares instead and exits 1 with a diff when one differs.
//! [`markers`] has the section syntax, [`generators::REGISTRY`] the generator names.
#![forbid(unsafe_code)]

pub mod docs;
pub mod generators;
pub mod markers;
pub mod tools;
