//! Sharded `rtaccel report` runs resume: each configuration's result is stored under a name
//! derived from what it depends on, a re-run computes only what is missing or incomplete, a
//! killed run's finished results are kept and its half-written file ignored; the slice comes
//! from a Slurm array task's variables; `--merge` names a differing sweep and the missing
//! configurations.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use testbenches::report::store::{Key, Lookup, Outcome};
use testbenches::report::{
    render_report, run_sweep, run_sweep_stored, sha256_hex, Store, Sweep, Tally,
};
use testbenches::scene::parse_str;

const SCENE: &str = "camera { location <0,1,-4> look_at 0 }
    light_source { <3,5,-4> color rgb 1 }
    sphere { 0, 1 pigment { color rgb <1,0.5,0> } } plane { y, -1 pigment { color rgb 0.7 } }";

fn rtaccel() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rtaccel"));
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
    ] {
        c.env_remove(k);
    }
    c
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The (computed, skipped) counts a shard run printed.
fn tally_of(o: &Output) -> (usize, usize) {
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.contains("configurations computed"))
        .unwrap_or_else(|| panic!("no tally in\n{}", text(o)));
    let nums: Vec<usize> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    // "shard I/N: C configurations computed, S skipped ..."
    (nums[2], nums[3])
}

fn small_sweep() -> Sweep {
    Sweep {
        formats: vec!["f64".parse().unwrap(), "q16.16".parse().unwrap()],
        presets: vec!["seed-parallel".parse().unwrap()],
        scene_sha256: sha256_hex(SCENE.as_bytes()),
        ..Sweep::new("s.pov", 16, 12)
    }
}

/// Every result file of the store, by name.
fn results(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap())
                .map(|e| {
                    (
                        e.file_name().to_string_lossy().into_owned(),
                        std::fs::read(e.path()).unwrap(),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn a_rerun_computes_only_what_is_missing_or_incomplete() {
    let scene = parse_str("s.pov", SCENE).unwrap();
    let sweep = small_sweep();
    let n = sweep.points().len();
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path().join("results"));
    let run = || run_sweep_stored(&scene, &sweep, Some((0, 1)), Some(2), &store, &|_| {});

    let (first, tally) = run().unwrap();
    assert_eq!(
        tally,
        Tally {
            computed: n,
            skipped: 0
        }
    );
    // One file per configuration and one for the f64 reference's timing (one reference for
    // every algorithm), named by its key.
    let before = results(store.dir());
    assert_eq!(before.len(), n + 1, "{:?}", before.keys());
    for p in sweep.points() {
        let key = Key::of_point(&sweep, &p);
        assert!(before.contains_key(&key.file_name()), "{p:?}");
        assert_eq!(key.file_name().len(), 64 + ".json".len());
    }

    // A second run computes nothing and gives the same slice.
    let (again, tally) = run().unwrap();
    assert_eq!(
        tally,
        Tally {
            computed: 0,
            skipped: n
        }
    );
    assert_eq!(again, first);
    assert_eq!(results(store.dir()), before);

    // One result deleted, one cut short (a copy that did not finish), one holding another
    // configuration's result, and a leftover temporary file of a killed write: the three are
    // run again, nothing else.
    let points = sweep.points();
    let path = |i: usize| store.path(&Key::of_point(&sweep, &points[i]));
    std::fs::remove_file(path(1)).unwrap();
    let whole = std::fs::read(path(2)).unwrap();
    std::fs::write(path(2), &whole[..whole.len() / 2]).unwrap();
    std::fs::copy(path(4), path(5)).unwrap();
    std::fs::write(
        store.dir().join(".rtaccel-killed.tmp"),
        &before[&Key::of_point(&sweep, &points[3]).file_name()][..40],
    )
    .unwrap();
    assert!(matches!(
        store.load::<Outcome>(&Key::of_point(&sweep, &points[2])),
        Lookup::Unusable(_)
    ));
    let lines = std::sync::Mutex::new(Vec::new());
    let (resumed, tally) = run_sweep_stored(&scene, &sweep, Some((0, 1)), Some(1), &store, &|l| {
        lines.lock().unwrap().push(l)
    })
    .unwrap();
    assert_eq!(
        tally,
        Tally {
            computed: 3,
            skipped: n - 3
        }
    );
    let lines = lines.into_inner().unwrap();
    assert!(
        lines.iter().any(|l| l.contains("not a complete result")),
        "{lines:?}"
    );
    assert!(
        lines.iter().any(|l| l.contains("another configuration")),
        "{lines:?}"
    );
    let after = results(store.dir());
    for (name, bytes) in &before {
        let rerun = [1, 2, 5]
            .iter()
            .any(|&i| Key::of_point(&sweep, &points[i]).file_name() == *name);
        if !rerun {
            assert_eq!(&after[name], bytes, "{name} was computed again");
        }
    }
    for i in [1, 2, 5] {
        assert!(matches!(
            store.load::<Outcome>(&Key::of_point(&sweep, &points[i])),
            Lookup::Found(_)
        ));
    }
    // The deterministic files are those of an unsharded run, whatever was read back.
    let whole =
        render_report(&[run_sweep(&scene, &sweep, None, Some(2), &|_| {}).unwrap()]).unwrap();
    for shard in [first, resumed] {
        let r = render_report(&[shard]).unwrap();
        assert_eq!(r.markdown, whole.markdown);
        assert_eq!(r.csv, whole.csv);
        assert_eq!(r.error_plot, whole.error_plot);
    }

    // Another scene, size or version is another name: nothing is reused.
    let other = Sweep {
        scene_sha256: sha256_hex(b"another scene"),
        ..sweep.clone()
    };
    let (_, tally) =
        run_sweep_stored(&scene, &other, Some((0, 1)), Some(2), &store, &|_| {}).unwrap();
    assert_eq!(tally.computed, n);
    let bigger = Sweep {
        width: 18,
        ..sweep.clone()
    };
    let newer = Sweep {
        rtaccel_version: "0.0.0-other".into(),
        ..sweep.clone()
    };
    for s in [&bigger, &newer] {
        for p in s.points() {
            assert!(!before.contains_key(&Key::of_point(s, &p).file_name()));
        }
    }
    // A store needs the scene's hash.
    let unnamed = Sweep {
        scene_sha256: String::new(),
        ..sweep.clone()
    };
    let err = run_sweep_stored(&scene, &unnamed, None, None, &store, &|_| {}).unwrap_err();
    assert!(err.contains("SHA-256"), "{err}");
}

/// A scene file and the arguments of a sweep of it at `size`.
fn sweep_args(dir: &Path, size: &str) -> (PathBuf, Vec<String>) {
    let scene = dir.join("s.pov");
    std::fs::write(&scene, SCENE).unwrap();
    let args = [
        "report",
        scene.to_str().unwrap(),
        "--size",
        size,
        "--formats",
        "f64,q16.16,q8.24",
        "--presets",
        "seed-parallel,pipelined",
    ]
    .map(String::from)
    .to_vec();
    (scene, args)
}

#[test]
fn a_killed_shard_resumes_without_recomputing_finished_configurations() {
    let dir = tempfile::tempdir().unwrap();
    let (_, args) = sweep_args(dir.path(), "96x72");
    let out = dir.path().join("out");
    let store = out.join("results");
    let total = 3 * 2 * 2 * 2;
    let shard_args = |c: &mut Command| {
        c.args(&args).args([
            "--out",
            out.to_str().unwrap(),
            "--shard",
            "0/1",
            "--jobs",
            "1",
        ]);
    };
    let mut c = rtaccel();
    shard_args(&mut c);
    let mut child = c
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Killed once four results are stored (the reference's timing and three configurations).
    let started = Instant::now();
    loop {
        // Names only: the run renames its temporary files while this looks.
        let n = std::fs::read_dir(&store)
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .filter(|e| e.file_name().to_string_lossy().ends_with(".json"))
                    .count()
            })
            .unwrap_or(0);
        if n >= 4 {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(started.elapsed() < Duration::from_secs(120), "no results");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !out.join("shard-0-of-1.json").exists(),
        "the run finished before it was killed"
    );
    let kept: BTreeMap<String, Vec<u8>> = results(&store)
        .into_iter()
        .filter(|(k, _)| k.ends_with(".json"))
        .collect();
    assert!(kept.len() >= 4 && kept.len() < total + 1, "{}", kept.len());
    // A half-written result, as a write killed before its rename leaves it.
    std::fs::write(store.join(".rtaccel-half.tmp"), b"{\n  \"key\": {").unwrap();

    let mut c = rtaccel();
    shard_args(&mut c);
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (computed, skipped) = tally_of(&o);
    // Results other than the reference's timing are configurations.
    assert_eq!(skipped, kept.len() - 1, "{}", text(&o));
    assert_eq!(computed + skipped, total, "{}", text(&o));
    let after = results(&store);
    for (name, bytes) in &kept {
        assert_eq!(&after[name], bytes, "{name} was computed again");
    }
    // And it merges to the single-machine report.
    let single = dir.path().join("single");
    let o = rtaccel()
        .args(&args)
        .args(["--out", single.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let merged = dir.path().join("merged");
    let o = rtaccel()
        .args(["report", "--merge", out.to_str().unwrap(), "--out"])
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    for f in ["report.md", "report.csv", "error-vs-speed.png"] {
        assert!(
            std::fs::read(single.join(f)).unwrap() == std::fs::read(merged.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

#[test]
fn a_slurm_array_task_runs_its_slice_and_bad_variables_are_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let (_, args) = sweep_args(dir.path(), "16x12");
    let out = dir.path().join("out");
    let run = |vars: &[(&str, &str)], extra: &[&str]| {
        let mut c = rtaccel();
        c.args(&args)
            .args(["--out", out.to_str().unwrap()])
            .args(extra);
        for (k, v) in vars {
            c.env(k, v);
        }
        c.output().unwrap()
    };
    fn task<'a>(id: &'a str, count: &'a str, min: &'a str) -> [(&'static str, &'a str); 3] {
        [
            ("SLURM_ARRAY_TASK_ID", id),
            ("SLURM_ARRAY_TASK_COUNT", count),
            ("SLURM_ARRAY_TASK_MIN", min),
        ]
    }
    // --array=1-3, task 2: slice 1 of 3.
    let o = run(&task("2", "3", "1"), &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(out.join("shard-1-of-3.json").exists());
    assert_eq!(tally_of(&o), (8, 0), "{}", text(&o));
    assert!(!out.join("report.md").exists());
    // An explicit --shard wins, even over variables that are wrong.
    let o = run(&task("9", "0", "0"), &["--shard", "2/3"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(out.join("shard-2-of-3.json").exists());
    for (vars, named) in [
        (
            task("3", "3", "0").to_vec(),
            "SLURM_ARRAY_TASK_ID=3 is outside the array",
        ),
        (task("0", "0", "0").to_vec(), "SLURM_ARRAY_TASK_COUNT=0"),
        (
            task("1", "three", "0").to_vec(),
            "SLURM_ARRAY_TASK_COUNT=`three`",
        ),
        (
            vec![("SLURM_ARRAY_TASK_ID", "1")],
            "SLURM_ARRAY_TASK_COUNT is not set",
        ),
    ] {
        let o = run(&vars, &[]);
        assert_eq!(o.status.code(), Some(2), "{vars:?}: {}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(named), "{vars:?}: {err}");
    }
    // A merge job is not a slice: the variables do not matter to it.
    let o = run(&task("0", "3", "0"), &["--shard", "0/3"]);
    assert!(o.status.success(), "{}", text(&o));
    let mut c = rtaccel();
    c.args(["report", "--merge", out.to_str().unwrap(), "--out"])
        .arg(dir.path().join("merged"));
    for (k, v) in task("7", "0", "0") {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn a_merge_names_a_differing_sweep_and_the_missing_configurations() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, args) = sweep_args(dir.path(), "16x12");
    let shard = |out: &Path, s: &str| {
        let o = rtaccel()
            .args(&args)
            .args(["--out", out.to_str().unwrap(), "--shard", s])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
    };
    let merge = |dirs: &[&Path]| {
        let mut c = rtaccel();
        c.arg("report").arg("--merge").args(dirs).arg("--out");
        c.arg(dir.path().join("merged"));
        c.output().unwrap()
    };
    let a = dir.path().join("a");
    shard(&a, "0/3");
    shard(&a, "1/3");
    // Slice 2 missing: its eight configurations are named, with the slice.
    let o = merge(&[&a]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("8 of 24 rows missing"), "{err}");
    assert!(
        err.contains("row 2 pipelined f64 textbook at (shard 2/3)"),
        "{err}"
    );
    assert!(
        err.contains("row 23 pipelined q8.24 robust lt (shard 2/3)"),
        "{err}"
    );
    // Slice 2 of an edited scene file (same name): refused, naming the hash.
    let b = dir.path().join("b");
    std::fs::write(&scene, format!("{SCENE}\n// edited\n")).unwrap();
    shard(&b, "2/3");
    let o = merge(&[&a, &b]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("another sweep") && err.contains("scene sha256"),
        "{err}"
    );
    // Slice 2 of another rtaccel version: refused, naming the versions.
    std::fs::write(&scene, SCENE).unwrap();
    let c = dir.path().join("c");
    shard(&c, "2/3");
    let p = c.join("shard-2-of-3.json");
    let edited = std::fs::read_to_string(&p).unwrap().replace(
        &format!("\"rtaccel_version\": \"{}\"", testbenches::report::VERSION),
        "\"rtaccel_version\": \"0.0.0-other\"",
    );
    std::fs::write(&p, edited).unwrap();
    let o = merge(&[&a, &c]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("rtaccel version"), "{err}");
    assert!(err.contains("0.0.0-other"), "{err}");
    // Other axes.
    let d = dir.path().join("d");
    let o = rtaccel()
        .args(&args)
        .args([
            "--out",
            d.to_str().unwrap(),
            "--shard",
            "2/3",
            "--fidelities",
            "at",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let o = merge(&[&a, &d]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("fidelities at,lt vs at") || err.contains("fidelities at vs at,lt"),
        "{err}"
    );
    // The same slice twice (another run's) is named too.
    let o = merge(&[&a, &a]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("is in two shards, 0/3 and 0/3"), "{err}");
    // The right slice 2 completes it.
    shard(&a, "2/3");
    let o = merge(&[&a]);
    assert!(o.status.success(), "{}", text(&o));
}

/// A row read back from JSON is the row written, bit for bit, however often: a merged report
/// (rows read from result files, slice files, then the report's own JSON step) is then an
/// unsharded one (one step). serde_json's own number parsing misses the nearest double for some
/// figures (e.g. 9.925023223368014e-8 reads back as ...015e-8, then ...016e-8).
#[test]
fn a_row_read_back_from_json_is_the_row_written() {
    use rand::{RngExt, SeedableRng};
    use testbenches::report::{Figures, Row};
    let seed: u64 = 0x005e_edc1;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut figure = || rng.random_range(1.0..10.0) * 10f64.powi(rng.random_range(-12..12));
    let mut last = None;
    for _ in 0..20_000 {
        let f = Figures {
            format_resolved: "q16.16".into(),
            clock_mhz: Some(figure()),
            rays: 1,
            intersection_tests: 2,
            cycles: 3,
            cycles_per_test: Some(figure()),
            ns_per_test: Some(figure()),
            end_to_end_ns_per_test: None,
            multipliers: 4,
            dsp48e: 5,
            luts: 14,
            flip_flops: 15,
            fits: true,
            link_utilisation: figure(),
            psnr_db: Some(figure()),
            pixels: 6,
            pixels_differing: 7,
            max_abs_dt: figure(),
            mean_abs_dt: Some(-figure()),
            misclassified_hits: 8,
            overflows: 9,
            div_by_zero: 10,
            invalid: 11,
            pixels_touched_by_overflow: 12,
            kernel_activations: 13,
            box_tests: 16,
            node_fetches: 17,
            node_cache_hit_rate: Some(figure()),
            dram_bytes: 18,
            ns_per_ray: Some(figure()),
        };
        let row = Row {
            index: 0,
            preset: "seed-parallel".into(),
            format: "q16.16".into(),
            algorithm: "textbook".into(),
            fidelity: "at".into(),
            result: Ok(f),
        };
        let mut back = row.clone();
        for _ in 0..3 {
            back = serde_json::from_str(&serde_json::to_string_pretty(&back).unwrap()).unwrap();
        }
        let bits = |r: &Row| {
            let f = r.result.as_ref().unwrap();
            [
                f.clock_mhz,
                f.cycles_per_test,
                f.ns_per_test,
                f.end_to_end_ns_per_test,
                Some(f.link_utilisation),
                f.psnr_db,
                Some(f.max_abs_dt),
                f.mean_abs_dt,
            ]
            .map(|v| v.map(f64::to_bits))
        };
        assert_eq!(
            bits(&back),
            bits(&row),
            "seed {seed:#x}: {row:?} read back as {back:?}"
        );
        assert_eq!(back, row, "seed {seed:#x}");
        last = Some(row);
    }
    let last = last.unwrap();
    // A figure that is not a number is an error, not a guess; an error row has none.
    let mut v = serde_json::to_value(&last).unwrap();
    assert_eq!(serde_json::from_str::<Row>(&v.to_string()).unwrap(), last);
    v["result"]["Ok"]["ns_per_test"] = serde_json::json!("363.0");
    let err = serde_json::from_str::<Row>(&v.to_string()).unwrap_err();
    assert!(err.to_string().contains("expected a number"), "{err}");
    let row: Row = serde_json::from_str(
        r#"{"index": 0, "preset": "p", "format": "f", "algorithm": "a", "fidelity": "at",
            "result": {"Err": "why"}}"#,
    )
    .unwrap();
    assert_eq!(row.result, Err("why".into()));
}

#[test]
fn the_pareto_front_counts_only_designs_that_fit_their_device() {
    use testbenches::report::{pareto_front, Figures, Row};
    let row = |index: usize, ns: f64, differing: u64, fits: bool| Row {
        index,
        preset: "p".into(),
        format: "q16.16".into(),
        algorithm: "textbook".into(),
        fidelity: "at".into(),
        result: Ok(Figures {
            format_resolved: "q16.16".into(),
            clock_mhz: Some(64.0),
            rays: 1,
            intersection_tests: 1,
            cycles: 1,
            cycles_per_test: Some(1.0),
            ns_per_test: Some(ns),
            end_to_end_ns_per_test: None,
            multipliers: 1,
            dsp48e: 4,
            luts: 1,
            flip_flops: 1,
            fits,
            link_utilisation: 0.0,
            psnr_db: None,
            pixels: 100,
            pixels_differing: differing,
            max_abs_dt: 0.0,
            mean_abs_dt: None,
            misclassified_hits: 0,
            overflows: 0,
            div_by_zero: 0,
            invalid: 0,
            pixels_touched_by_overflow: 0,
            kernel_activations: 0,
            box_tests: 0,
            node_fetches: 0,
            node_cache_hit_rate: None,
            dram_bytes: 0,
            ns_per_ray: None,
        }),
    };
    // Row 0 dominates row 1 but does not fit: row 1 is the front.
    let rows = [
        row(0, 100.0, 0, false),
        row(1, 200.0, 5, true),
        row(2, 300.0, 9, true),
    ];
    assert_eq!(pareto_front(&rows), [1]);
    let rows = [row(0, 100.0, 0, true), row(1, 200.0, 5, true)];
    assert_eq!(pareto_front(&rows), [0]);
}
