//! The verification regression: it passes on the design with the coverage the README
//! promises, every mutant is caught at the default seed, failures carry a reproducer that
//! reproduces them, and `rtaccel verify` keeps its exit statuses.

use std::process::{Command, Output};

use modules::accel::{Design, Fidelity, Mutant, MutantTarget};
use modules::datapath::{Counters, Datapath};
use modules::format::{Format, FormatChoice};
use modules::Algorithm;
use testbenches::verify::exact::ExactReference;
use testbenches::verify::random::{Constraints, Stimulus};
use testbenches::verify::{self, Coverage, VerifyConfig};

fn rtaccel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rtaccel"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("run rtaccel")
}

/// Rays per mutant: enough that each is caught (the last, `tie-keeps-later`, at ray 750 of
/// seed 7), few enough for a debug build.
const MUTANT_RAYS: usize = 1500;

#[test]
fn the_regression_passes_with_ninety_percent_of_its_bins_hit() {
    let cfg = VerifyConfig::new(Design::seed_parallel());
    let r = verify::run(&cfg).unwrap();
    assert!(
        r.failure.is_none(),
        "seed {}: {}",
        cfg.seed,
        r.failure.unwrap()
    );
    assert_eq!(r.rays, 3000, "seed {}", cfg.seed);
    let c = &r.coverage;
    assert!(c.len() >= 10, "seed {}: {} bins", cfg.seed, c.len());
    assert!(c.ratio() >= 0.9, "seed {}:\n{}", cfg.seed, c.table());
    // Closed: every bin hit or ignored, and no ignored bin hit.
    assert!(c.closed(), "seed {}: holes {:?}", cfg.seed, c.holes());
    assert!(c.ignored_but_hit().is_empty(), "seed {}", cfg.seed);
    for bin in [
        "path.sphere.hit",
        "path.sphere.miss_s3",
        "path.sphere.miss_s4",
        "path.plane.hit",
        "path.plane.miss_s3",
        "path.plane.miss_s4",
        "hit.inside_origin",
        "hit.tie",
        "idfifo.full",
        "cache.reset_between_scenes",
        "counters.overflow",
        "link.shape",
        "link.ray",
        "link.result",
    ] {
        assert!(
            c.bin(bin).is_some_and(|b| b.hits > 0),
            "seed {}: {bin} not hit\n{}",
            cfg.seed,
            c.table()
        );
    }
    // Accuracy is measured, not checked: the golden model against f64.
    assert_eq!(r.accuracy.rays, 3000);
    assert!(r.accuracy.same_object > 2000, "{:?}", r.accuracy);
}

#[test]
fn the_loosely_timed_model_and_other_presets_pass_too() {
    for (preset, fidelity) in [
        (Design::seed_shared(), Fidelity::At),
        (Design::pipelined(), Fidelity::At),
        (Design::seed_parallel(), Fidelity::Lt),
    ] {
        let cfg = VerifyConfig {
            fidelity,
            rays: 600,
            seed: 3,
            ..VerifyConfig::new(preset)
        };
        let r = verify::run(&cfg).unwrap();
        assert!(
            r.failure.is_none(),
            "{}: {}",
            cfg.design(),
            r.failure.unwrap()
        );
    }
}

#[test]
fn every_mutant_is_caught_at_the_default_seed() {
    for m in Mutant::for_design(Design::seed_parallel()) {
        let cfg = VerifyConfig {
            mutant: Some(m),
            rays: MUTANT_RAYS,
            ..VerifyConfig::new(Design::seed_parallel())
        };
        let r = verify::run(&cfg).unwrap();
        let Some(f) = r.failure else {
            panic!(
                "seed {}: mutant {m} was not caught in {MUTANT_RAYS} rays",
                cfg.seed
            );
        };
        assert_eq!(
            (f.seed, f.design.as_str()),
            (cfg.seed, cfg.design().as_str())
        );
        assert!(f.reproducer.contains(&format!("--mutant {m}")), "{f}");
        eprintln!("{m}: {}", f.violation);
    }
}

#[test]
fn a_failure_reproduces_with_its_command() {
    let cfg = VerifyConfig {
        mutant: Some(Mutant::DeepIdFifo),
        rays: MUTANT_RAYS,
        ..VerifyConfig::new(Design::seed_parallel())
    };
    let f = verify::run(&cfg).unwrap().failure.expect("caught");
    let args: Vec<&str> = f.reproducer.split_whitespace().skip(1).collect();
    let out = rtaccel(&args);
    assert_eq!(out.status.code(), Some(1), "{}", f.reproducer);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&f.violation.to_string()), "{err}\nwanted {f}");
    assert!(err.contains(&f.reproducer), "{err}");
}

#[test]
fn the_command_lists_mutants_writes_coverage_and_keeps_its_exit_statuses() {
    let out = rtaccel(&["verify", "--list-mutants"]);
    assert_eq!(out.status.code(), Some(0));
    let names: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    assert!(names.len() >= 4, "{names:?}");
    assert_eq!(
        names,
        Mutant::for_design(Design::seed_parallel())
            .iter()
            .map(|m| m.to_string())
            .collect::<Vec<_>>()
    );
    let out = rtaccel(&["verify", "--list-mutants", "--preset", "bvh"]);
    let bvh: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(
        bvh,
        [
            "far-child-skipped",
            "stale-node-line",
            "unmerged-miss",
            "lost-spill",
            "sqrt-rounds-up"
        ]
    );

    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("cov.json");
    let out = rtaccel(&[
        "verify",
        "--seed",
        "5",
        "--rays",
        "300",
        "--coverage",
        json.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("PASS") && stdout.contains("coverage:"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let bins = v["bins"].as_object().unwrap();
    assert!(bins.len() >= 10);
    assert!(bins.values().all(|b| b["hits"].is_u64()));
    assert!(bins["link.ray"]["hits"].as_u64().unwrap() >= 300);

    let out = rtaccel(&["verify", "--rays", "300", "--mutant", "short-unit"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("reproduce: rtaccel verify"), "{err}");

    for bad in [
        &["verify", "--mutant", "no-such-mutant"][..],
        &["verify", "--rays", "0"],
        &["verify", "--preset", "nope"],
        &["verify", "--fidelity", "untimed"],
        &["verify", "--fidelity", "lt", "--mutant", "short-unit"],
        &["verify", "--format", "auto"],
        &["verify", "--preset", "bvh", "--mutant", "short-unit"],
        &["verify", "--mutant", "lost-spill"],
        &[
            "verify",
            "--merge-coverage",
            "missing.json",
            "--out",
            "x.json",
        ],
    ] {
        let out = rtaccel(bad);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{bad:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

fn bvh() -> Design {
    "bvh".parse().unwrap()
}

#[test]
fn the_traversal_units_regression_passes_with_its_coverage_closed() {
    for format in ["q16.16", "f32"] {
        let f: Format = format.parse().unwrap();
        let cfg = VerifyConfig::with_format(bvh(), f);
        let r = verify::run(&cfg).unwrap();
        assert!(
            r.failure.is_none(),
            "seed {} {format}: {}",
            cfg.seed,
            r.failure.unwrap()
        );
        let c = &r.coverage;
        assert!(
            c.closed(),
            "seed {} {format}: holes {:?}\n{}",
            cfg.seed,
            c.holes(),
            c.table()
        );
        assert!(c.ignored_but_hit().is_empty(), "seed {} {format}", cfg.seed);
        for bin in [
            "trav.cache.hit",
            "trav.cache.miss",
            "trav.cache.evict",
            "trav.children.both",
            "trav.leaf.size4",
            "shadow.first_hit",
            "trav.origin_in_root_box",
            "trav.children.none",
        ] {
            assert!(c.bin(bin).is_some_and(|b| b.hits > 0), "{format}: {bin}");
        }
        // Both reach the spills (the sliver scene, and in floating point the chain too);
        // floating point reaches invalid operations (far objects), fixed point cannot with
        // the textbook test, and says why.
        let spills = c.bin("trav.stack.spill").unwrap();
        assert!(spills.hits > 0 && spills.ignored.is_none(), "{format}");
        assert!(c.bin("trav.stack.refill").unwrap().hits > 0, "{format}");
        let invalid = c.bin("counters.invalid").unwrap();
        if format == "f32" {
            assert!(invalid.hits > 0 && invalid.ignored.is_none());
        } else {
            assert!(invalid.ignored.is_some());
        }
        assert!(c.bin("counters.div_by_zero").unwrap().ignored.is_some());
    }
}

#[test]
fn every_traversal_mutant_is_caught_at_the_default_seed() {
    let mutants = Mutant::for_design(bvh()).into_iter().map(|m| (m, "q16.16"));
    // Spills in fixed point (the sliver scene) and in floating point (the chain too).
    for (m, format) in mutants.chain([(Mutant::LostSpill, "f32")]) {
        let cfg = VerifyConfig {
            mutant: Some(m),
            ..VerifyConfig::with_format(bvh(), format.parse().unwrap())
        };
        let r = verify::run(&cfg).unwrap();
        let Some(f) = r.failure else {
            panic!("seed {}: mutant {m} ({format}) was not caught", cfg.seed);
        };
        let want = match m {
            Mutant::FarChildSkipped => "scoreboard",
            Mutant::StaleNodeLine | Mutant::UnmergedMiss => "cache-fill",
            Mutant::LostSpill => "stack-spill",
            _ => "exact-reference",
        };
        assert_eq!(f.violation.check, want, "seed {}: {m}: {f}", cfg.seed);
        assert!(f.reproducer.contains(&format!("--mutant {m}")), "{f}");
        eprintln!("{m}: {}", f.violation);
    }
}

#[test]
fn only_the_exact_reference_catches_the_arithmetic_mutant() {
    assert_eq!(Mutant::SqrtRoundsUp.target(), MutantTarget::Arithmetic);
    for design in [Design::seed_parallel(), bvh()] {
        let cfg = VerifyConfig {
            mutant: Some(Mutant::SqrtRoundsUp),
            rays: 300,
            ..VerifyConfig::new(design)
        };
        let f = verify::run(&cfg).unwrap().failure.expect("caught");
        // The timed model and the golden model agree (both mutated): the scoreboard passed
        // the ray, the exact reference did not.
        assert_eq!(f.violation.check, "exact-reference", "{f}");
        let text = f.to_string();
        assert!(text.contains("exact reference mismatch"), "{text}");
        assert!(
            text.contains("ray: origin") && text.contains("seed 7"),
            "{text}"
        );
        assert!(text.contains("reproduce: rtaccel verify"), "{text}");
    }
}

#[test]
fn every_shipped_design_closes_its_coverage_at_the_default_seed() {
    for &design in Design::shipped() {
        let cfg = VerifyConfig::new(design);
        let r = verify::run(&cfg).unwrap();
        let name = design.name();
        assert!(
            r.failure.is_none(),
            "seed {} {name}: {}",
            cfg.seed,
            r.failure.unwrap()
        );
        let c = &r.coverage;
        assert!(
            c.closed(),
            "seed {} {name}: holes {:?}\n{}",
            cfg.seed,
            c.holes(),
            c.table()
        );
        assert!(
            c.ignored_but_hit().is_empty(),
            "seed {} {name}: ignored but hit {:?}",
            cfg.seed,
            c.ignored_but_hit()
        );
        for (bin, b) in c.bins() {
            assert!(
                b.ignored.as_ref().is_none_or(|r| r.len() > 20),
                "{name}: {bin} is ignored without a reason"
            );
        }
    }
}

#[test]
fn the_exact_reference_agrees_on_triangles_bit_for_bit() {
    use testbenches::verify::random::BvhSceneKind;
    let seed = std::env::var("RTACCEL_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(11u64);
    let mut tests = 0u64;
    let mut hits = 0u64;
    for format in Format::all() {
        let mut stim = Stimulus::new(seed, Constraints::for_format(format));
        for alg in Algorithm::ALL {
            let dp = Datapath::new(format, alg).with_t_range(1e-6, f64::INFINITY);
            for kind in [BvhSceneKind::Mesh, BvhSceneKind::Slivers] {
                let objects = stim.bvh_scene_of(kind).objects;
                let exact = ExactReference::new(&dp, &objects);
                for ray in stim.bvh_rays(kind, &objects, 12) {
                    for shape in &objects {
                        let mut c = Counters::default();
                        let got = dp.test(&ray, shape, &mut c);
                        let want = exact.test(&ray, shape);
                        let bits = |h: Option<modules::geom::Hit>| {
                            h.map(|h| (h.t.to_bits(), h.point.to_array().map(f64::to_bits)))
                        };
                        assert_eq!(
                            bits(got),
                            bits(want),
                            "seed {seed} (RTACCEL_TEST_SEED): {format} {alg}: {ray:?} {shape:?}"
                        );
                        tests += 1;
                        hits += u64::from(got.is_some());
                    }
                }
            }
        }
    }
    // Not only misses: the triangles are hit.
    assert!(
        hits * 50 > tests,
        "seed {seed}: {hits} hits of {tests} tests"
    );
}

#[test]
fn the_exact_reference_agrees_with_the_datapath_bit_for_bit() {
    let seed = std::env::var("RTACCEL_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(11u64);
    for format in Format::all() {
        let mut stim = Stimulus::new(seed, Constraints::for_format(format));
        for alg in Algorithm::ALL {
            let dp = Datapath::new(format, alg).with_t_range(1e-6, f64::INFINITY);
            for scene in 0..4 {
                let objects = stim.scene(scene).objects;
                let exact = ExactReference::new(&dp, &objects);
                for ray in stim.rays(&objects, 8) {
                    for shape in &objects {
                        let mut c = Counters::default();
                        let got = dp.test(&ray, shape, &mut c);
                        let want = exact.test(&ray, shape);
                        let bits = |h: Option<modules::geom::Hit>| {
                            h.map(|h| (h.t.to_bits(), h.point.to_array().map(f64::to_bits)))
                        };
                        assert_eq!(
                            bits(got),
                            bits(want),
                            "seed {seed} (RTACCEL_TEST_SEED): {format} {alg}: {ray:?} {shape:?}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn coverage_merges_across_runs_and_is_written_as_lcov() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.json");
    let b = dir.path().join("b.json");
    let p = |x: &std::path::Path| x.to_str().unwrap().to_string();
    for (file, extra) in [(&a, vec![]), (&b, vec!["--format", "f32"])] {
        let mut args = vec!["verify", "--preset", "bvh", "--rays", "600"];
        args.extend(extra);
        let f = p(file);
        args.extend(["--coverage", f.as_str()]);
        let out = rtaccel(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out_json = dir.path().join("all.json");
    let lcov = dir.path().join("all.info");
    let out = rtaccel(&[
        "verify",
        "--merge-coverage",
        &p(&a),
        &p(&b),
        "--out",
        &p(&out_json),
        "--lcov",
        &p(&lcov),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |f: &std::path::Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        Coverage::from_json(&v).unwrap()
    };
    let (ca, cb, all) = (read(&a), read(&b), read(&out_json));
    let hits = |c: &Coverage, n: &str| c.bin(n).map_or(0, |b| b.hits);
    for (n, _) in all.bins() {
        assert_eq!(hits(&all, n), hits(&ca, n) + hits(&cb, n), "{n}");
    }
    // Ignored in q16.16, reached in f32: the merged bin counts.
    assert!(ca.bin("counters.invalid").unwrap().ignored.is_some());
    assert!(all.bin("counters.invalid").unwrap().ignored.is_none());
    assert!(all.bin("counters.div_by_zero").unwrap().ignored.is_some());
    let info = std::fs::read_to_string(&lcov).unwrap();
    assert!(
        info.starts_with("TN:rtaccel_verify\nSF:all.bins.txt\n"),
        "{info}"
    );
    assert!(info.ends_with("end_of_record\n"));
    assert!(info.contains(&format!("LF:{}\n", all.coverable())));
    let listing = std::fs::read_to_string(dir.path().join("all.bins.txt")).unwrap();
    assert_eq!(listing.lines().count(), all.len());
    let das = info.lines().filter(|l| l.starts_with("DA:")).count();
    assert_eq!(das, all.coverable());
}

#[test]
fn a_format_choice_of_auto_is_refused_by_the_library_too() {
    let cfg = VerifyConfig {
        format: FormatChoice::Auto,
        ..VerifyConfig::new(bvh())
    };
    assert!(verify::run(&cfg).is_err());
}
