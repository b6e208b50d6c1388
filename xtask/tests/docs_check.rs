//! `cargo xtask docs --check` on this repository: every generated section and file matches
//! what the current `rtaccel` prints (run under `cargo test --workspace`, with the dev-profile
//! binary; the generators run in parallel, so this takes about as long as the report sweep).

use xtask::docs::{self, Options};
use xtask::markers::{BEGIN, CLOSE, END};
use xtask::tools::{self, Profile};

#[test]
fn generated_docs_match_the_binary() {
    let root = docs::repo_root();
    let opts = Options {
        check: true,
        profile: Profile::Dev,
        ..Options::default()
    };
    let outcome = docs::run(&root, &opts).unwrap_or_else(|e| panic!("cargo xtask docs: {e}"));
    for (name, secs) in &outcome.ran {
        eprintln!("{name}: {secs:.1} s");
    }
    // The docs do use the generators (a check of nothing would pass).
    for name in [
        "sample-run",
        "default-choice",
        "povray",
        "report-seed",
        "stats-json",
    ] {
        assert!(
            outcome.ran.iter().any(|(n, _)| n == name),
            "generator {name} did not run; sections found: {:?}",
            outcome.sections
        );
    }
    assert!(
        outcome.differences.is_empty(),
        "{} generated section(s) differ from the binary's output; run `cargo xtask docs` and commit:\n{}",
        outcome.differences.len(),
        outcome.differences.join("\n")
    );
}

#[test]
fn a_stale_section_is_a_difference_until_regenerated() {
    let root = docs::repo_root();
    let binaries = tools::build(&root, Profile::Dev).unwrap_or_else(|e| panic!("{e}"));
    let repo = tempfile::tempdir().unwrap();
    let file = repo.path().join("lib.rs");
    let stale = format!(
        "//! Crate.\n//! {BEGIN}help{CLOSE}\n//! stale line\n//! {END}help{CLOSE}\nfn f() {{}}\n"
    );
    std::fs::write(&file, &stale).unwrap();
    let opts = |check| Options {
        check,
        only: Some(vec!["help".to_string()]),
        profile: Profile::Dev,
        binaries: Some(binaries.clone()),
    };
    let o = docs::run(repo.path(), &opts(true)).unwrap();
    assert_eq!(o.differences.len(), 1, "{:?}", o.differences);
    let d = &o.differences[0];
    assert!(d.contains("lib.rs:2 `help`"), "{d}");
    assert!(d.contains("-//! stale line"), "{d}");
    assert!(d.contains("+//! $ rtaccel --help"), "{d}");
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        stale,
        "--check wrote"
    );

    let o = docs::run(repo.path(), &opts(false)).unwrap();
    assert_eq!(o.written, vec!["lib.rs".to_string()]);
    let fresh = std::fs::read_to_string(&file).unwrap();
    assert!(
        fresh.starts_with("//! Crate.\n") && fresh.ends_with("//! <!-- end help -->\nfn f() {}\n")
    );
    assert!(
        fresh
            .lines()
            .all(|l| l.starts_with("//!") || l == "fn f() {}"),
        "{fresh}"
    );
    let o = docs::run(repo.path(), &opts(true)).unwrap();
    assert!(o.differences.is_empty(), "{:?}", o.differences);

    // An unknown name is an error naming the file and line.
    std::fs::write(
        &file,
        format!("x\n{BEGIN}nosuch{CLOSE}\n{END}nosuch{CLOSE}\n"),
    )
    .unwrap();
    let e = docs::run(repo.path(), &opts(true)).unwrap_err();
    assert!(e.contains("lib.rs:2: no generator `nosuch`"), "{e}");
}
