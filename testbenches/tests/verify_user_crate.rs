//! A testbench crate outside the repository (examples/user-testbench, copied to a temporary
//! directory, its path dependencies pointed at this repository) builds, passes, and keeps
//! its insta snapshots in its own `snapshots/` folder.
//!
//! It builds with the workspace's target directory (`CARGO_TARGET_DIR`, shared: the
//! dependencies compiled for the workspace are reused), offline, with this repository's
//! Cargo.lock.

use std::path::{Path, PathBuf};
use std::process::Command;

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let (src, dst) = (e.path(), to.join(e.file_name()));
        if e.file_type().unwrap().is_dir() {
            if e.file_name() != "target" {
                copy_dir(&src, &dst);
            }
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}

fn snapshots(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn cargo_test(krate: &Path, target: &Path, update: bool) -> std::process::Output {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.args(["test", "--offline", "--quiet"])
        .current_dir(krate)
        .env("CARGO_TARGET_DIR", target)
        .env_remove("RTACCEL_SNAPSHOT_DIR")
        .env_remove("INSTA_WORKSPACE_ROOT");
    if update {
        c.env("INSTA_UPDATE", "always").env_remove("CI");
    } else {
        c.env("CI", "true").env("INSTA_UPDATE", "no");
    }
    c.output().expect("run cargo")
}

#[test]
fn a_crate_outside_the_repository_builds_passes_and_keeps_its_snapshots() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let example = repo.join("examples/user-testbench");
    let tmp = tempfile::tempdir().unwrap();
    assert!(!tmp.path().starts_with(repo));
    let krate = tmp.path().join("user-testbench");
    copy_dir(&example, &krate);
    let manifest = std::fs::read_to_string(krate.join("Cargo.toml")).unwrap();
    let repo_path = repo.display().to_string().replace('\\', "/");
    let pointed = manifest.replace("path = \"../../", &format!("path = \"{repo_path}/"));
    assert_ne!(
        pointed, manifest,
        "the example names its dependencies by path"
    );
    std::fs::write(krate.join("Cargo.toml"), pointed).unwrap();
    std::fs::copy(repo.join("Cargo.lock"), krate.join("Cargo.lock")).unwrap();
    let target: PathBuf = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo.join("target"));
    let repo_snapshots = snapshots(&repo.join("snapshots"));

    // With the shipped snapshot, under CI rules (a mismatch or a missing snapshot fails).
    let t0 = std::time::Instant::now();
    let out = cargo_test(&krate, &target, false);
    let built = t0.elapsed();
    assert!(
        out.status.success(),
        "cargo test in {}:\n{}\n{}",
        krate.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("the outside crate built and passed in {built:?}");
    let own = krate.join("snapshots");
    assert_eq!(snapshots(&own), ["user_testbench_answers.snap"]);

    // Without it, recorded anew: into the crate's own folder, nowhere in the repository.
    std::fs::remove_dir_all(&own).unwrap();
    let out = cargo_test(&krate, &target, true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(snapshots(&own), ["user_testbench_answers.snap"]);
    assert_eq!(
        std::fs::read_to_string(own.join("user_testbench_answers.snap")).unwrap(),
        std::fs::read_to_string(example.join("snapshots/user_testbench_answers.snap")).unwrap()
    );
    assert_eq!(snapshots(&repo.join("snapshots")), repo_snapshots);
    assert_eq!(
        snapshots(&example.join("snapshots")),
        ["user_testbench_answers.snap"]
    );
}
