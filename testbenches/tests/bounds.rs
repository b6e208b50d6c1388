//! Bounds checked before any work: `--jobs` outside 1..=cores.

use std::process::Command;

#[test]
fn jobs_zero_is_a_usage_error_naming_the_range() {
    let out = Command::new(env!("CARGO_BIN_EXE_rtaccel"))
        .args(["report", "--jobs", "0"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert!(
        stderr.contains("--jobs") && stderr.contains(&format!("expected 1 to {cores}")),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
}
