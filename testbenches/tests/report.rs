//! `rtaccel report`: byte-identical files across thread counts and across shard + merge, the
//! sweep's figures against `run_job`'s, the Pareto front and lt's cycle error, bad input.

use std::path::Path;

use clap::Parser;
use testbenches::cli::{self, parse_shard, Cli};
use testbenches::job::{run_job, JobConfig};
use testbenches::report::{
    default_size, lt_errors, pareto_front, read_shards, render_report, run_sweep, Sweep,
};
use testbenches::scene::parse_str;

const SCENE: &str = "camera { location <0,1,-4> look_at 0 }
    light_source { <3,5,-4> color rgb 1 }
    sphere { 0, 1 pigment { color rgb <1,0.5,0> } } plane { y, -1 pigment { color rgb 0.7 } }";

/// The files that must not depend on threads or shards.
const DETERMINISTIC: [&str; 3] = ["report.md", "report.csv", "error-vs-speed.png"];

fn rtaccel(args: &[&str]) -> Result<(), String> {
    let cli = Cli::try_parse_from(std::iter::once("rtaccel").chain(args.iter().copied()))
        .map_err(|e| e.to_string())?;
    cli::run(cli).map_err(|e| e.to_string())
}

fn small_sweep(scene: &str, out: &Path, extra: &[&str]) -> Result<(), String> {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "report",
        scene,
        "--out",
        out,
        "--size",
        "16x12",
        "--formats",
        "f64,q16.16,q8.24",
        "--presets",
        "seed-parallel,pipelined",
    ];
    args.extend_from_slice(extra);
    rtaccel(&args)
}

fn assert_same_files(a: &Path, b: &Path) {
    for f in DETERMINISTIC {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn files_do_not_depend_on_threads_nor_on_shards() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.pov");
    std::fs::write(&scene, SCENE).unwrap();
    let scene = scene.to_str().unwrap();
    let d = |n: &str| dir.path().join(n);
    small_sweep(scene, &d("serial"), &["--jobs", "1"]).unwrap();
    small_sweep(scene, &d("parallel"), &["--jobs", "3"]).unwrap();
    assert_same_files(&d("serial"), &d("parallel"));
    // The wall figures are apart, and there.
    let wall = std::fs::read_to_string(d("serial").join("wall.csv")).unwrap();
    assert_eq!(wall.lines().count(), 1 + 24, "{wall}");
    assert!(!std::fs::read_to_string(d("serial").join("report.csv"))
        .unwrap()
        .contains("wall"));

    for i in 0..3 {
        let s = format!("{i}/3");
        small_sweep(scene, &d(&format!("shard{}", i % 2)), &["--shard", &s]).unwrap();
    }
    assert!(d("shard0").join("shard-0-of-3.json").exists());
    assert!(!d("shard0").join("report.md").exists());
    let (s0, s1, m) = (d("shard0"), d("shard1"), d("merged"));
    rtaccel(&[
        "report",
        "--merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        m.to_str().unwrap(),
    ])
    .unwrap();
    assert_same_files(&d("serial"), &m);
    // A merged unsharded run is itself.
    let again = d("again");
    rtaccel(&[
        "report",
        "--merge",
        d("serial").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ])
    .unwrap();
    assert_same_files(&d("serial"), &again);

    // A missing slice is an error naming it.
    let err = rtaccel(&[
        "report",
        "--merge",
        s1.to_str().unwrap(),
        "--out",
        d("partial").to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(err.contains("rows missing"), "{err}");
    // So is a slice of another sweep.
    small_sweep(
        scene,
        &d("other"),
        &["--shard", "0/3", "--fidelities", "at"],
    )
    .unwrap();
    let err = rtaccel(&[
        "report",
        "--merge",
        s0.to_str().unwrap(),
        d("other").to_str().unwrap(),
        "--out",
        d("bad").to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(err.contains("another sweep"), "{err}");
}

#[test]
fn sweep_figures_are_run_jobs_figures() {
    let scene = parse_str("s.pov", SCENE).unwrap();
    let sweep = Sweep {
        formats: vec!["q16.16".parse().unwrap(), "auto".parse().unwrap()],
        presets: vec!["seed-shared".parse().unwrap()],
        fidelities: vec![
            "at".parse().unwrap(),
            "lt".parse().unwrap(),
            "untimed".parse().unwrap(),
        ],
        ..Sweep::new("s.pov", 20, 15)
    };
    let shard = run_sweep(&scene, &sweep, None, Some(2), &|_| {}).unwrap();
    assert_eq!(shard.rows.len(), sweep.points().len());
    for (p, row) in sweep.points().iter().zip(&shard.rows) {
        let job = run_job(
            &scene,
            &JobConfig {
                scene: "s.pov".into(),
                width: 20,
                height: 15,
                preset: p.preset,
                format: p.format,
                algorithm: p.algorithm,
                fidelity: p.fidelity,
                ..JobConfig::default()
            },
        )
        .unwrap();
        let f = row.result.as_ref().unwrap();
        assert_eq!(
            f.key_figures(),
            testbenches::report::figures_of_job(&job.stats),
            "{p:?}"
        );
        assert_eq!(f.format_resolved, job.stats.format);
        assert_eq!(f.psnr_db, job.stats.psnr_db_vs_f64);
        assert_eq!(f.overflows, job.stats.overflows);
        assert_eq!(f.link_utilisation, job.stats.link_utilisation);
    }
}

#[test]
fn pareto_front_and_lt_error_follow_their_definitions() {
    let scene = parse_str("s.pov", SCENE).unwrap();
    let sweep = Sweep {
        formats: ["f64", "f32", "q8.24", "q16.16", "q24.8"]
            .iter()
            .map(|f| f.parse().unwrap())
            .collect(),
        algorithms: vec!["textbook".parse().unwrap()],
        ..Sweep::new("s.pov", 24, 18)
    };
    let shard = run_sweep(&scene, &sweep, None, None, &|_| {}).unwrap();
    let report = render_report(&[shard]).unwrap();
    let rows = &report.rows;
    let front = pareto_front(rows);
    assert_eq!(front, report.pareto);
    assert!(!front.is_empty());
    let at: Vec<_> = rows
        .iter()
        .filter(|r| r.fidelity == "at")
        .map(|r| {
            let f = r.result.as_ref().unwrap();
            (r.index, f.ns_per_test.unwrap(), f.pixels_differing)
        })
        .collect();
    for &(i, ns, err) in &at {
        let dominated = at
            .iter()
            .any(|&(_, n2, e2)| n2 <= ns && e2 <= err && (n2 < ns || e2 < err));
        let earlier_twin = at.iter().any(|&(j, n2, e2)| n2 == ns && e2 == err && j < i);
        assert_eq!(front.contains(&i), !dominated && !earlier_twin, "row {i}");
    }
    // f64 is exact: on the front unless a faster row is exact too.
    let lt = lt_errors(rows);
    assert_eq!(lt.len(), rows.len() / 2);
    for r in rows.iter().filter(|r| r.fidelity == "lt") {
        let at_row = rows
            .iter()
            .find(|a| {
                a.fidelity == "at"
                    && (&a.preset, &a.format, &a.algorithm) == (&r.preset, &r.format, &r.algorithm)
            })
            .unwrap();
        let (c_lt, c_at) = (
            r.result.as_ref().unwrap().cycles as f64,
            at_row.result.as_ref().unwrap().cycles as f64,
        );
        assert_eq!(lt[&r.index], (c_lt - c_at) / c_at * 100.0);
    }
    // The table names every row and the seed's figures.
    assert_eq!(report.csv.lines().count(), 1 + rows.len() + 4);
    assert!(report
        .markdown
        .contains("| seed: accelerator | seed-parallel | | | | 64 | 280,916 |"));
    assert!(report.csv.contains("seed: software, Pentium D 2.8 GHz"));
}

#[test]
fn bad_options_are_errors() {
    assert!(parse_shard("2/2").is_err());
    assert!(parse_shard("0/0").is_err());
    assert!(parse_shard("x").is_err());
    assert_eq!(parse_shard("1/4"), Ok((1, 4)));
    let dir = tempfile::tempdir().unwrap();
    let err = read_shards(&[dir.path().to_path_buf()]).unwrap_err();
    assert!(err.contains("no rows.json"), "{err}");
    assert!(rtaccel(&["report", "s.pov", "--out", "x", "--formats", "q99.99"]).is_err());
    assert!(rtaccel(&["report", "--out", "x"]).is_err());
    let err = rtaccel(&["report", "/nonexistent/s.pov", "--out", "x"]).unwrap_err();
    assert!(err.contains("nonexistent"), "{err}");
    let scene = parse_str("s.pov", SCENE).unwrap();
    let empty = Sweep {
        presets: Vec::new(),
        ..Sweep::new("s.pov", 8, 6)
    };
    let err = run_sweep(&scene, &empty, None, Some(1), &|_| {}).unwrap_err();
    assert!(err.contains("empty"), "{err}");
    assert!(render_report(&[]).is_err());
    assert_eq!(default_size(2), (320, 240));
    assert_eq!(default_size(251), (80, 60));
}
