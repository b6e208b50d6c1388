//! Seeded randomised tests: random bytes and mutated valid scenes never panic the parser; they
//! give a scene or an error, and an accepted scene renders. The generator is the tests' one
//! seeded PCG (`common`), which prints the seed and case of a failure.

mod common;

use common::{for_cases, Pcg64, RngExt};
use testbenches::render::{render, RenderOptions, SoftwareIntersector};
use testbenches::scene::parse_str;

/// Cases of each randomised test.
const CASES: u64 = 400;

const SCENES: &[&str] = &[
    include_str!("../../scenes/seed.pov"),
    include_str!("../../scenes/spheres.pov"),
    include_str!("../../scenes/far.pov"),
    include_str!("../../scenes/grazing.pov"),
];

const SNIPPETS: &[&str] = &[
    "{",
    "}",
    "<",
    ">",
    ",",
    ";",
    "-",
    "*",
    "/",
    "(",
    ")",
    "0",
    "-1",
    "1e308",
    "1e-320",
    " x ",
    " pi ",
    "sphere",
    "plane",
    "camera",
    "look_at",
    "location",
    "angle 0",
    "angle 179.9",
    "#declare A = ",
    "#version 3.7;",
    "color rgb",
    "pigment {",
    "finish {",
    "phong_size",
    "box",
    "/*",
    "*/",
    "//",
    "\"",
    "\u{e9}",
    "\0",
    "#",
    "sky y",
    "up 0",
    "right -x",
];

/// Parses; on success renders a tiny image. Panics propagate (which is what the test catches).
fn exercise(text: &str) {
    match parse_str("prop.pov", text) {
        Ok(scene) => {
            let opts = RenderOptions {
                width: 4,
                height: 3,
            };
            let r = render(
                &scene,
                &mut SoftwareIntersector::new(),
                &opts,
                &mut |_, _| {},
            );
            assert!(r.is_ok(), "accepted scene failed to render: {r:?}\n{text}");
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("prop.pov:") || msg.starts_with("cannot read"),
                "{msg}"
            );
            let _ = format!("{:?}", miette::Report::new(e));
        }
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, snippet: usize },
    Replace { at: usize, byte: u8 },
    Duplicate { at: usize, len: usize },
}

fn mutation(rng: &mut Pcg64) -> Mutation {
    let at = rng.random::<u64>() as usize;
    match rng.random_range(0..4) {
        0 => Mutation::Delete {
            at,
            len: rng.random_range(1..40),
        },
        1 => Mutation::Insert {
            at,
            snippet: rng.random_range(0..SNIPPETS.len()),
        },
        2 => Mutation::Replace {
            at,
            byte: rng.random(),
        },
        _ => Mutation::Duplicate {
            at,
            len: rng.random_range(1..60),
        },
    }
}

fn apply(src: &str, muts: &[Mutation]) -> String {
    let mut b = src.as_bytes().to_vec();
    for m in muts {
        let n = b.len().max(1);
        match *m {
            Mutation::Delete { at, len } => {
                let at = at % n;
                let end = (at + len).min(b.len());
                if at < end {
                    b.drain(at..end);
                }
            }
            Mutation::Insert { at, snippet } => {
                let at = at % (b.len() + 1);
                b.splice(at..at, SNIPPETS[snippet].bytes());
            }
            Mutation::Replace { at, byte } => {
                if !b.is_empty() {
                    let at = at % b.len();
                    b[at] = byte;
                }
            }
            Mutation::Duplicate { at, len } => {
                let at = at % n;
                let end = (at + len).min(b.len());
                if at < end {
                    let piece: Vec<u8> = b[at..end].to_vec();
                    b.splice(end..end, piece);
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

#[test]
fn random_bytes_never_panic() {
    for_cases(CASES, |rng| {
        let len = rng.random_range(0..400);
        let bytes: Vec<u8> = (0..len).map(|_| rng.random()).collect();
        exercise(&String::from_utf8_lossy(&bytes));
    });
}

#[test]
fn random_token_soup_never_panics() {
    for_cases(CASES, |rng| {
        let parts = rng.random_range(0..60);
        let text: Vec<&str> = (0..parts)
            .map(|_| SNIPPETS[rng.random_range(0..SNIPPETS.len())])
            .collect();
        exercise(&text.join(" "));
    });
}

#[test]
fn mutated_scenes_never_panic() {
    for_cases(CASES, |rng| {
        let scene = SCENES[rng.random_range(0..SCENES.len())];
        let muts: Vec<Mutation> = (0..rng.random_range(1..6)).map(|_| mutation(rng)).collect();
        exercise(&apply(scene, &muts));
    });
}

#[test]
fn unmutated_scenes_parse() {
    for s in SCENES {
        parse_str("scene.pov", s).unwrap();
    }
}

/// Every input of the committed fuzz corpus (fuzz/corpus/parse_scene, found by cargo-fuzz) still
/// gives a scene or an error: the fuzzer's findings run in stable CI too.
#[test]
fn fuzz_corpus_never_panics() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/parse_scene");
    let mut n = 0;
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let bytes = std::fs::read(&path).unwrap();
        exercise(&String::from_utf8_lossy(&bytes));
        n += 1;
    }
    assert!(n >= 10, "corpus has {n} inputs");
}
