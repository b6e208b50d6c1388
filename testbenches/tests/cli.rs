//! The `rtaccel` command-line contract (README.md, "Usage"): exit codes, located error messages, JSON keys,
//! default outputs, atomic writes and byte-identical reruns.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rtaccel(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rtaccel"))
        .args(args)
        .current_dir(cwd)
        .env("NO_COLOR", "1")
        .output()
        .expect("run rtaccel")
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn scene(name: &str) -> String {
    scenes().join(name).display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The stats JSON's required keys, in their order (README.md lists them).
const STATS_KEYS: &[&str] = &[
    "scene",
    "width",
    "height",
    "preset",
    "format",
    "algorithm",
    "clock_mhz",
    "rays",
    "intersection_tests",
    "cycles",
    "ns_per_test",
    "sim_wall_s",
    "psnr_db_vs_f64",
    "pixels_differing_vs_f64",
    "max_abs_depth_error",
    "overflows",
    "multipliers",
    "end_to_end_ns_per_test",
    "link_utilisation",
];

#[test]
fn no_arguments_renders_the_seed_scene_into_out() {
    let dir = tempfile::tempdir().unwrap();
    let o = rtaccel(dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["out/seed.png", "out/seed-error.png", "out/seed.json"] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let img = image::open(dir.path().join("out/seed.png")).unwrap();
    assert_eq!((img.width(), img.height()), (320, 240));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for seed in [
        "280,916",
        "525.0 ns",
        "363.0 ns",
        "preset seed-parallel (64 MHz, at)",
    ] {
        assert!(stdout.contains(seed), "summary shows {seed}: {stdout}");
    }
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/seed.json")).unwrap()).unwrap();
    assert_eq!(v["preset"], "seed-parallel");
    assert_eq!(v["format"], "q16.16");
    assert_eq!(v["fidelity"], "at");
    // The model's figure is printed beside the seed's.
    let ns = v["ns_per_test"].as_f64().unwrap();
    assert!(
        stdout.contains(&format!("{ns:.1} ns")),
        "{ns} in the summary: {stdout}"
    );
}

/// Reads a JSON file.
fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn stats_json_has_the_design_keys_typed_and_honest_counts() {
    let dir = tempfile::tempdir().unwrap();
    let o = rtaccel(
        dir.path(),
        &[
            "render",
            &scene("seed.pov"),
            "--size",
            "64x48",
            "--stats",
            "s.json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&dir.path().join("s.json"));
    for k in STATS_KEYS {
        assert!(v.get(k).is_some(), "key {k} missing in {v}");
    }
    for k in ["scene", "preset", "format", "algorithm"] {
        assert!(v[k].is_string(), "{k}: {v}");
    }
    for k in [
        "width",
        "height",
        "rays",
        "intersection_tests",
        "cycles",
        "pixels_differing_vs_f64",
        "overflows",
        "multipliers",
    ] {
        assert!(v[k].is_u64(), "{k}: {v}");
    }
    for k in [
        "clock_mhz",
        "ns_per_test",
        "sim_wall_s",
        "max_abs_depth_error",
        "end_to_end_ns_per_test",
        "link_utilisation",
    ] {
        assert!(v[k].is_f64(), "{k}: {v}");
    }
    assert!(v["psnr_db_vs_f64"].is_f64() || v["psnr_db_vs_f64"].is_null());
    assert_eq!(v["width"], 64);
    assert_eq!(v["height"], 48);
    assert_eq!(v["clock_mhz"], 64.0);
    assert_eq!(
        (v["multipliers"].clone(), v["dsp48e"].clone()),
        (11.into(), 44.into())
    );
    let rays = v["rays"].as_u64().unwrap();
    assert_eq!(
        v["primary_rays"].as_u64().unwrap() + v["shadow_rays"].as_u64().unwrap(),
        rays
    );
    assert_eq!(v["primary_rays"], 64 * 48);
    assert_eq!(v["intersection_tests"].as_u64().unwrap(), rays * 2);
    // ns per test is the seed's measure: cycles x period / tests.
    let ns = v["cycles"].as_f64().unwrap() * 1000.0 / 64.0 / (rays * 2) as f64;
    assert!(
        (v["ns_per_test"].as_f64().unwrap() - ns).abs() < 1e-9,
        "{v}"
    );
    assert!(v["end_to_end_ns_per_test"].as_f64().unwrap() > ns);
    assert!(v["wall"]["total_wall_s"].is_f64());
}

/// The stats file without its wall-clock figures (`sim_wall_s`, `wall`), as bytes.
fn deterministic_stats(path: &Path) -> Vec<u8> {
    let text = std::fs::read_to_string(path).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("  \"sim_wall_s\":"))
        .collect();
    let mut v: serde_json::Value = serde_json::from_str(&kept.join("\n")).unwrap();
    assert!(v.as_object_mut().unwrap().remove("wall").is_some());
    serde_json::to_vec_pretty(&v).unwrap()
}

#[test]
fn two_runs_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("spheres.pov");
    for run in ["a", "b"] {
        let out = format!("{run}.png");
        let err = format!("{run}-err.png");
        let stats = format!("{run}.json");
        let vcd = format!("{run}.vcd");
        let fst = format!("{run}.fst");
        let perfetto = format!("{run}.trace.json");
        let o = rtaccel(
            dir.path(),
            &[
                "render",
                &s,
                "--size",
                "40x30",
                "--out",
                &out,
                "--error-map",
                &err,
                "--stats",
                &stats,
                "--vcd",
                &vcd,
                "--fst",
                &fst,
                "--perfetto",
                &perfetto,
                "--trace-rays",
                "100..104",
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for (a, b) in [
        ("a.png", "b.png"),
        ("a-err.png", "b-err.png"),
        ("a.vcd", "b.vcd"),
        ("a.fst", "b.fst"),
        ("a.trace.json", "b.trace.json"),
    ] {
        let (a, b) = (
            std::fs::read(dir.path().join(a)).unwrap(),
            std::fs::read(dir.path().join(b)).unwrap(),
        );
        assert!(!a.is_empty());
        assert!(a == b, "files differ");
    }
    let (a, b) = (
        deterministic_stats(&dir.path().join("a.json")),
        deterministic_stats(&dir.path().join("b.json")),
    );
    assert_eq!(String::from_utf8(a).unwrap(), String::from_utf8(b).unwrap());
}

#[test]
fn scene_errors_exit_2_and_name_file_line_column() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.pov"),
        "sphere { <0,0,0>, 1 }\n  julia_fractal { <0.4, 0, 0, 0> }\n",
    )
    .unwrap();
    let o = rtaccel(dir.path(), &["render", "bad.pov"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad.pov:2:3: unsupported construct `julia_fractal`"),
        "{e}"
    );
    assert!(
        e.contains("julia_fractal { <0.4, 0, 0, 0> }"),
        "caret snippet shows the line: {e}"
    );
    assert!(!dir.path().join("out").exists(), "no output on failure");

    std::fs::write(dir.path().join("r.pov"), "sphere {\n <0,0,0>, -1 }\n").unwrap();
    let o = rtaccel(dir.path(), &["check", "r.pov"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("r.pov:2:11: sphere radius must be > 0"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn unreadable_scene_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = rtaccel(dir.path(), &["render", "missing.pov"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot read scene file missing.pov"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn bad_usage_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["render", "--size", "0x10"][..],
        &["render", "--size", "100000x100000"],
        &["render", "--size", "banana"],
        &["frobnicate"],
        &["render", "--no-such-flag"],
        &["render", "--preset", "seed-fastest"],
        &["render", "--fidelity", "ct"],
        &["render", "--link", "ethernet"],
        &["render", "--format", "q99.1"],
        &["render", "--rays-in-flight", "0"],
        &["render", "--cache-capacity", "0"],
        &["render", "--max-sim-time", "5"],
        &["render", "--max-sim-time", "5 fortnights"],
        &["render", "--max-events", "-3"],
        &["render", "--trace-rays", "4..2", "--vcd", "a.vcd"],
        &["render", "--trace-rays", "0..2"],
        &["render", "--gtkw", "a.gtkw"],
        &["render", "--vcd", "a.vcd", "--fidelity", "lt"],
        &["render", "--fst", "a.fst", "--fidelity", "untimed"],
        &[
            "render",
            "--stall-fifo",
            "top.accel.idfifo",
            "--fidelity",
            "untimed",
        ],
        &["render", "--stuck-unit", "@3"],
        &["render", "--stuck-unit", "u@x"],
        &["check"],
        &["presets", "--format", "auto"],
    ] {
        let o = rtaccel(dir.path(), args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn unwritable_output_exits_1_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("blocker"), "a file, not a directory").unwrap();
    let o = rtaccel(
        dir.path(),
        &[
            "render",
            &scene("seed.pov"),
            "--size",
            "8x6",
            "--out",
            "blocker/x.png",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot write blocker/x.png"),
        "{}",
        stderr(&o)
    );
}

/// An FST (or VCD) that cannot be created fails the run as any output does: exit 1, the
/// path named, none of the run's outputs written.
#[test]
fn unwritable_wave_file_exits_1_and_writes_no_output() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("blocker"), "a file, not a directory").unwrap();
    for (flag, path) in [("--fst", "blocker/w.fst"), ("--vcd", "blocker/w.vcd")] {
        let o = rtaccel(
            dir.path(),
            &[
                "render",
                &scene("seed.pov"),
                "--size",
                "8x6",
                "--out",
                "x.png",
                flag,
                path,
            ],
        );
        assert_eq!(o.status.code(), Some(1), "{flag}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("cannot write {path}")),
            "{flag}: {}",
            stderr(&o)
        );
        assert!(!dir.path().join("x.png").exists(), "{flag}");
    }
}

/// One variable of a waveform: full name, type, and the value after each time it changes
/// at (time in ps), text without the FST's padding spaces.
type WaveVar = (String, String, Vec<(u64, String)>);

/// Every variable of a VCD or FST file as `wellen` reads it, in hierarchy order.
fn waveform(path: &Path) -> Vec<WaveVar> {
    let mut w = wellen::simple::read(path).unwrap_or_else(|e| panic!("{path:?}: {e:?}"));
    let h = w.hierarchy();
    let vars: Vec<_> = h
        .all_vars()
        .map(|v| {
            let var = &h[v];
            (
                var.full_name(h),
                format!("{:?}", var.var_type()),
                var.signal_ref(),
            )
        })
        .collect();
    let refs: Vec<_> = vars.iter().map(|v| v.2).collect();
    w.load_signals(&refs);
    let times = w.time_table().to_vec();
    vars.into_iter()
        .map(|(name, tpe, r)| {
            let mut changes: Vec<(u64, String)> = Vec::new();
            for (i, v) in w.get_signal(r).unwrap().iter_changes() {
                let change = (
                    times[i as usize],
                    v.to_string().trim_end_matches(' ').to_string(),
                );
                // The VCD's $dumpvars and a change at time 0 are two changes at 0.
                match changes.last_mut() {
                    Some(last) if last.0 == change.0 => *last = change,
                    _ => changes.push(change),
                }
            }
            (name, tpe, changes)
        })
        .collect()
}

/// `--fst` and `--vcd` of one render: `wellen` reads the same variables with the same changes
/// at the same times from both.
#[test]
fn fst_and_vcd_of_a_render_are_the_same_waves() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("scenes")).unwrap();
    std::fs::copy(
        scenes().join("seed.pov"),
        dir.path().join("scenes/seed.pov"),
    )
    .unwrap();
    let o = rtaccel(
        dir.path(),
        &[
            "render",
            "scenes/seed.pov",
            "--size",
            "32x24",
            "--fst",
            "a.fst",
            "--vcd",
            "a.vcd",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let fst = waveform(&dir.path().join("a.fst"));
    let vcd = waveform(&dir.path().join("a.vcd"));
    let names = |w: &[WaveVar]| w.iter().map(|v| v.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fst), names(&vcd));
    assert!(fst.len() > 20, "{} variables", fst.len());
    for (f, v) in fst.iter().zip(&vcd) {
        assert_eq!(f.1, v.1, "type of {}", f.0);
        assert_eq!(f.2, v.2, "changes of {}", f.0);
    }
    let changes: usize = fst.iter().map(|v| v.2.len()).sum();
    assert!(changes > 100, "{changes} changes");
    assert!(
        fst.iter().any(|v| v.1 == "String" && v.2.len() > 2),
        "a state probe changes"
    );
    let (fst_len, vcd_len) = (
        std::fs::metadata(dir.path().join("a.fst")).unwrap().len(),
        std::fs::metadata(dir.path().join("a.vcd")).unwrap().len(),
    );
    assert!(fst_len < vcd_len, "FST {fst_len} bytes, VCD {vcd_len}");
}

#[test]
fn check_prints_what_the_scene_needs() {
    let dir = tempfile::tempdir().unwrap();
    let o = rtaccel(
        dir.path(),
        &["check", &scene("many.pov"), "--size", "16x12"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "objects: 251 (spheres 250, planes 1)",
        "shape paths needed: ray-sphere, ray-plane",
        "elaboration:",
        "preset seed-parallel (64 MHz) on XC5VLX110T: 11 multipliers = 44 of 64 DSP48E, 1374 of 69120 LUTs, 433 of 69120 flip-flops, fits",
        "format q16.16, algorithm textbook, fidelity at",
        "objects 251 (250 spheres, 1 planes) in top.accel.cache (256 slots)",
        "paths: sphere, plane",
        "top.accel.pipe.sphere.sqrt",
    ] {
        assert!(out.contains(want), "`{want}` in {out}");
    }
    // auto resolves, and says so.
    let o = rtaccel(
        dir.path(),
        &[
            "check",
            &scene("spheres.pov"),
            "--size",
            "16x12",
            "--format",
            "auto",
            "--algorithm",
            "robust",
            "--preset",
            "pipelined",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("(auto), algorithm robust"), "{out}");
    assert!(out.contains("paths: sphere\n"), "sphere-only scene: {out}");
}

#[test]
fn intersect_prints_the_design_json() {
    let dir = tempfile::tempdir().unwrap();
    let o = rtaccel(
        dir.path(),
        &[
            "intersect",
            "--format",
            "q16.16",
            "--algorithm",
            "textbook",
            "--ray",
            "0,0,0,0,0,1",
            "--sphere",
            "0,0,10,2",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort_unstable();
    // The intersect JSON's required keys (hit, t, point, shape, exception counts), then the resolved format and the algorithm (useful with `auto`).
    assert_eq!(
        keys,
        [
            "algorithm",
            "div_by_zero",
            "format",
            "hit",
            "invalid",
            "overflows",
            "point",
            "shape",
            "t"
        ]
    );
    assert_eq!(
        (v["format"].clone(), v["algorithm"].clone()),
        ("q16.16".into(), "textbook".into())
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.starts_with("{\"hit\":true,\"t\":8.0,\"point\":"),
        "the intersect JSON's key order: {text}"
    );
    assert_eq!(v["hit"], true);
    assert_eq!(v["t"], 8.0);
    assert_eq!(v["point"], serde_json::json!([0.0, 0.0, 8.0]));
    assert_eq!(v["shape"], "sphere");

    let o = rtaccel(
        dir.path(),
        &["intersect", "--ray", "0,0,0,1,0,0", "--plane", "0,1,0,-1"],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (v["hit"].clone(), v["t"].clone(), v["shape"].clone()),
        (false.into(), serde_json::Value::Null, "plane".into())
    );

    for bad in [
        &["intersect", "--ray", "0,0,0", "--sphere", "0,0,1,1"][..],
        &["intersect", "--ray", "0,0,0,0,0,1"],
        &["intersect", "--ray", "0,0,0,0,0,1", "--sphere", "0,0,1,-1"],
        &["intersect", "--ray", "0,0,0,0,0,0", "--sphere", "0,0,1,1"],
        &["intersect", "--ray", "0,0,0,0,0,1", "--plane", "0,0,0,1"],
        &[
            "intersect",
            "--format",
            "q99.99",
            "--ray",
            "0,0,0,0,0,1",
            "--plane",
            "0,0,1,1",
        ],
    ] {
        let o = rtaccel(dir.path(), bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
}

/// POV-Ray 3.7's depth tolerance on the command line: a ray leaving a sphere from its surface
/// misses, one entering from the surface hits the far side, in every format; `--t-min` moves
/// the bound and rejects bad values with exit 2.
#[test]
fn intersect_counts_roots_only_beyond_the_depth_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let json = |args: &[&str]| -> serde_json::Value {
        let o = rtaccel(dir.path(), args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    for format in ["f64", "f32", "q16.16", "q8.24", "q24.8"] {
        for algorithm in ["textbook", "robust"] {
            let base = ["intersect", "--format", format, "--algorithm", algorithm];
            let leaving =
                json(&[&base[..], &["--ray", "0,0,1,0,0,1", "--sphere", "0,0,0,1"]].concat());
            assert_eq!(
                leaving["hit"], false,
                "{format} {algorithm} leaving: {leaving}"
            );
            let entering =
                json(&[&base[..], &["--ray", "0,0,-1,0,0,1", "--sphere", "0,0,0,1"]].concat());
            assert_eq!(
                entering["t"], 2.0,
                "{format} {algorithm} entering: {entering}"
            );
        }
    }
    // A plane depth counts from t_min on: a ray starting 0.5 in front misses with --t-min 1.
    let plane = ["intersect", "--ray", "0,0,0,0,0,1", "--plane", "0,0,1,0.5"];
    assert_eq!(json(&plane)["t"], 0.5);
    assert_eq!(
        json(&[&plane[..], &["--t-min", "1"]].concat())["hit"],
        false
    );
    for bad in ["-1", "inf", "x"] {
        let o = rtaccel(dir.path(), &[&plane[..], &["--t-min", bad]].concat());
        assert_eq!(o.status.code(), Some(2), "--t-min {bad}: {}", stderr(&o));
    }
}

#[test]
fn overflow_is_counted_and_the_pixels_it_touched_reported() {
    let dir = tempfile::tempdir().unwrap();
    let o = rtaccel(
        dir.path(),
        &[
            "render",
            &scene("seed.pov"),
            "--size",
            "64x48",
            "--format",
            "q8.24",
            "--fidelity",
            "untimed",
            "--stats",
            "q.json",
            "--error-map",
            "e.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&dir.path().join("q.json"));
    assert_eq!(v["format"], "q8.24");
    assert!(v["overflows"].as_u64().unwrap() > 0, "{v}");
    let touched = v["pixels_touched_by_overflow"].as_u64().unwrap();
    assert!(touched > 0 && touched < 64 * 48, "{v}");
    assert!(v["pixels_touched_by_invalid"].is_u64());
    // Untimed: no time per test.
    assert!(
        v["ns_per_test"].is_null() && v["end_to_end_ns_per_test"].is_null(),
        "{v}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!("{touched}/")),
        "summary reports the touched pixels: {stdout}"
    );
    assert!(dir.path().join("e.png").is_file());
}

#[test]
fn stats_json_of_a_small_seed_render() {
    let dir = tempfile::tempdir().unwrap();
    let stats = dir.path().join("s.json").display().to_string();
    let png = dir.path().join("s.png").display().to_string();
    let err = dir.path().join("e.png").display().to_string();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let o = rtaccel(
        &root,
        &[
            "render",
            "scenes/seed.pov",
            "--size",
            "64x48",
            "--stats",
            &stats,
            "--out",
            &png,
            "--error-map",
            &err,
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json = String::from_utf8(deterministic_stats(Path::new(&stats))).unwrap();
    insta::with_settings!({ snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"), prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("testbenches_stats_seed_64x48", json);
    });
}

/// `--format auto` runs `rtaccel tune`'s search for the scene, size, design and algorithm
/// (50 dB): the render meets the target, the stats say `auto` and the format chosen, the
/// search is kept in out/tune-auto, and a second run reads it and renders the same bytes; a
/// per-signal choice runs at `at` (`--format tuned.toml` of the same description too).
#[test]
fn auto_format_is_the_search_and_is_cached() {
    let dir = tempfile::tempdir().unwrap();
    let render = |out: &str, stats: &str, format: &str| {
        let o = rtaccel(
            dir.path(),
            &[
                "render",
                &scene("seed.pov"),
                "--size",
                "48x36",
                "--format",
                format,
                "--algorithm",
                "robust",
                "--out",
                out,
                "--stats",
                stats,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        json(&dir.path().join(stats))
    };
    let v = render("a.png", "a.json", "auto");
    assert_eq!(v["format_requested"], "auto");
    let psnr = v["psnr_db_vs_f64"].as_f64().unwrap_or(f64::INFINITY);
    assert!(psnr >= 50.0, "auto meets 50 dB: {v}");
    assert_eq!(v["format_search"]["meets_target"], true, "{v}");
    assert_eq!(v["format_search"]["target_psnr_db"], 50.0, "{v}");
    let cache: Vec<_> = std::fs::read_dir(dir.path().join("out/tune-auto"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(cache.len(), 1, "{cache:?}");
    let stamp = std::fs::metadata(&cache[0]).unwrap().modified().unwrap();
    let again = render("b.png", "b.json", "auto");
    assert_eq!(again["format"], v["format"]);
    assert_eq!(
        std::fs::metadata(&cache[0]).unwrap().modified().unwrap(),
        stamp,
        "read, not searched again"
    );
    assert_eq!(
        std::fs::read(dir.path().join("a.png")).unwrap(),
        std::fs::read(dir.path().join("b.png")).unwrap()
    );
    // The cached description as a tuned.toml renders the same image.
    let stored: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&cache[0]).unwrap()).unwrap();
    std::fs::write(
        dir.path().join("tuned.toml"),
        stored["tuned_toml"].as_str().unwrap(),
    )
    .unwrap();
    let file = render("c.png", "c.json", "tuned.toml");
    assert_eq!(file["format"], v["format"]);
    assert_eq!(file["cycles"], v["cycles"]);
    assert_eq!(
        std::fs::read(dir.path().join("a.png")).unwrap(),
        std::fs::read(dir.path().join("c.png")).unwrap()
    );
    // A damaged cache file is searched again and replaced, with the same result.
    std::fs::write(&cache[0], "{ not json").unwrap();
    let redone = render("d.png", "d.json", "auto");
    assert_eq!(redone["format"], v["format"]);
    let again: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&cache[0]).unwrap()).unwrap();
    assert_eq!(again, stored);
}

/// `rtaccel check`'s elaboration report, locked: what the seed scene instantiates.
#[test]
fn check_elaborates_the_seed_scene() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let o = rtaccel(&root, &["check", "scenes/seed.pov", "--size", "64x48"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    insta::with_settings!({ snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"), prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("testbenches_cli_check_elaboration_seed", text);
    });
}

/// Without `--trace-rays` the wave files cover four rays at the middle of the image's centre
/// row (numbered as the f64 pass sends them), which reach the seed scene's objects; every
/// integer and bit variable has a defined value from time 0.
#[test]
fn default_trace_rays_are_the_centre_row_and_start_defined() {
    use testbenches::render::{render, RenderOptions, SoftwareIntersector};
    use testbenches::waves::{centre_row_rays, DEFAULT_TRACE_RAY_COUNT};

    let dir = tempfile::tempdir().unwrap();
    let s = scene("seed.pov");
    let o = rtaccel(
        dir.path(),
        &[
            "render",
            &s,
            "--size",
            "32x24",
            "--vcd",
            "w.vcd",
            "--perfetto",
            "w.json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let parsed = testbenches::scene::parse_file(&s).unwrap();
    let opts = RenderOptions {
        width: 32,
        height: 24,
    };
    let mut sw = SoftwareIntersector::with_algorithm(modules::Algorithm::Textbook);
    let reference = render(&parsed, &mut sw, &opts, &mut |_, _| {}).unwrap();
    let want = centre_row_rays(&reference, DEFAULT_TRACE_RAY_COUNT);
    assert!(want.start > 12 * 32, "{want:?} is past the rows above");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("w.json")).unwrap()).unwrap();
    let mut rays: Vec<String> = json["traceEvents"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["ph"] == "b" && e["cat"] == "ray")
        .map(|e| e["name"].as_str().unwrap().to_string())
        .collect();
    rays.dedup();
    let names: Vec<String> = want.clone().map(|i| format!("ray {i}")).collect();
    assert_eq!(rays, names);
    // The centre of the seed scene is its sphere: the traced rays hit.
    let vcd = std::fs::read_to_string(dir.path().join("w.vcd")).unwrap();
    let hit_id = vcd
        .lines()
        .find_map(|l| l.strip_prefix("$var wire 1 ")?.strip_suffix(" hit $end"))
        .expect("a hit variable");
    assert!(vcd.lines().any(|l| l == format!("1{hit_id}")), "no hit");
    // No unknown values: $dumpvars gives every variable a defined value.
    let dumpvars = vcd.split("$dumpvars").nth(1).unwrap();
    let dumpvars = &dumpvars[..dumpvars.find("$end").unwrap()];
    assert!(
        !dumpvars
            .lines()
            .any(|l| l.starts_with('x') || l.starts_with("bx")),
        "{dumpvars}"
    );
}
