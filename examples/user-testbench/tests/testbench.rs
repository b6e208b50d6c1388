//! Runs the directed testbench and the narrowed regression; the answers are an insta snapshot
//! kept in this crate's `snapshots/` (testbenches::testbench::snapshot_dir).

use glam::DVec3;
use modules::geom::Ray;
use user_testbench::{answers, grazing_regression};

#[test]
fn directed_answers_match_the_snapshot() {
    let rays = [
        Ray::new(DVec3::ZERO, DVec3::Z),
        Ray::new(DVec3::ZERO, DVec3::new(0.0, -1.0, 1.0)),
        Ray::new(DVec3::ZERO, DVec3::Y),
    ];
    let text = answers(&rays);
    insta::with_settings!({
        snapshot_path => testbenches::testbench::snapshot_dir(env!("CARGO_MANIFEST_DIR")),
        prepend_module_to_snapshot => false,
        omit_expression => true,
    }, {
        insta::assert_snapshot!("user_testbench_answers", text);
    });
}

#[test]
fn the_grazing_regression_passes() {
    let seed = 11;
    let report = grazing_regression(seed, 300);
    assert!(
        report.failure.is_none(),
        "seed {seed}: {}",
        report.failure.map(|f| f.to_string()).unwrap_or_default()
    );
    assert_eq!(report.rays, 300, "seed {seed}");
}
