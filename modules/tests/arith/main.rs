//! Integration tests of the arithmetic and the intersect datapath: one binary, one module per
//! behaviour.

mod exact;
mod hard_cases;
mod misclassification;
mod properties;
mod timing;
mod triangles;
mod units_bit_true;

#[path = "../support/rng.rs"]
mod rng;
pub use rng::Rng;

/// Insta settings of this crate: snapshots in the top-level snapshots/ dir.
#[macro_export]
macro_rules! snapshot {
    ($name:expr, $value:expr) => {
        insta::with_settings!({
            snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"),
            prepend_module_to_snapshot => false,
        }, {
            insta::assert_snapshot!($name, $value);
        })
    };
}
