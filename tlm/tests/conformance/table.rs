//! The crate docs' conformance table against the suite itself: the folder rows' `ported`
//! column adds up to the golden logs committed here (a fixture is only committed with the test
//! that compares it), and `passing` equals `ported` (every test of this binary passes, or the
//! run fails).

use std::path::{Path, PathBuf};

fn fixtures(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            fixtures(&p, out);
        } else if p.extension().is_some_and(|e| e == "log") {
            out.push(p);
        }
    }
}

#[test]
fn the_docs_table_counts_the_ported_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let here = root.join("tests/conformance");
    let mut logs = Vec::new();
    for top in ["systemc", "tlm"] {
        fixtures(&here.join(top), &mut logs);
    }
    // The table: `| folder | tests | ported | passing | ... |` rows of the crate docs.
    let docs = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let (mut ported, mut passing) = (0usize, 0usize);
    for line in docs.lines() {
        let cells: Vec<&str> = line
            .trim_start_matches("//!")
            .split('|')
            .map(str::trim)
            .collect();
        if cells.len() > 5 && cells[2].parse::<usize>().is_ok() {
            ported += cells[3].parse::<usize>().unwrap();
            passing += cells[4].parse::<usize>().unwrap();
        }
    }
    assert_eq!(
        ported,
        logs.len(),
        "the table's ported column against the fixtures"
    );
    assert_eq!(passing, ported, "every ported test passes in this binary");
    let claim = format!(
        "{} are ported, and all\n//! {} pass",
        logs.len(),
        logs.len()
    );
    assert!(
        docs.contains(&claim),
        "the crate docs' count: expected {claim:?}"
    );
}
