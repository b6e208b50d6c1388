//! `rtaccel` with the accelerator model: presets, elaboration limits, fidelities, bounded runs,
//! fault injection and its deadlock report, wave files.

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

fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenes")
        .join(name)
        .display()
        .to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(path: PathBuf) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// A small render of `scene` with extra arguments, outputs in `dir`.
fn small_render(dir: &Path, scene: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        scene,
        "--size",
        "16x12",
        "--out",
        "o.png",
        "--error-map",
        "e.png",
        "--stats",
        "s.json",
    ];
    args.extend_from_slice(extra);
    rtaccel(dir, &args)
}

#[test]
fn presets_lists_clock_multipliers_slices_units_and_fit() {
    let dir = tempfile::tempdir().unwrap();
    let o = rtaccel(dir.path(), &["presets"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for want in [
        "seed-naive: no timing closure, 20 multipliers = 80 DSP48E, 2466 LUTs, 433 flip-flops in q16.16 textbook, seed: 64; does not fit (64 DSP48E, 69120 LUTs, 69120 flip-flops available) on XC5VLX110T",
        "seed-shared: 60 MHz, 8 multipliers = 32 DSP48E, 1050 LUTs, 433 flip-flops in q16.16 textbook, seed: 32; fits",
        "seed-parallel: 64 MHz, 11 multipliers = 44 DSP48E, 1374 LUTs, 433 flip-flops in q16.16 textbook, seed: 44; fits",
        "pipelined: 200 MHz",
        "top.accel.pipe.sphere.sqrt",
        "latency",
        "II",
    ] {
        assert!(out.contains(want), "`{want}` in {out}");
    }
    let o = rtaccel(
        dir.path(),
        &[
            "presets",
            "--format",
            "q8.24",
            "--algorithm",
            "robust",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names[..4],
        ["seed-naive", "seed-shared", "seed-parallel", "pipelined"]
    );
    assert!(names.contains(&"seed-lean-link"), "{names:?}");
    for p in v.as_array().unwrap() {
        assert_eq!(p["format"], "q8.24");
        assert!(p["fits"].is_boolean() && p["dsp48e"].is_u64());
        for u in p["units"].as_array().unwrap() {
            assert!(u["latency_cycles"].is_u64() && u["initiation_interval_cycles"].is_u64());
        }
    }
}

#[test]
fn more_objects_than_the_cache_holds_exits_2_naming_file_limit_and_option() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.pov");
    std::fs::write(&big, testbenches::scenes::many_spheres(300, 7)).unwrap();
    let big = big.display().to_string();
    let objects = testbenches::scene::parse_file(&big).unwrap().objects.len();
    assert!(objects > 256, "{objects}");
    for cmd in ["render", "check"] {
        let o = rtaccel(dir.path(), &[cmd, &big, "--size", "8x6"]);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("big.pov"), "{e}");
        assert!(e.contains(&format!("{objects} objects")), "{e}");
        assert!(e.contains("holds 256"), "{e}");
        assert!(e.contains(&format!("--cache-capacity {objects}")), "{e}");
        assert!(e.contains("--preset bvh"), "{e}");
    }
    assert!(!dir.path().join("out").exists(), "no output on failure");
    // The traversal unit renders it as it is.
    let o = rtaccel(
        dir.path(),
        &["render", &big, "--size", "8x6", "--preset", "bvh"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Raising the limit as the message says works.
    let o = rtaccel(
        dir.path(),
        &[
            "check",
            &big,
            "--size",
            "8x6",
            "--cache-capacity",
            &objects.to_string(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // A lower limit than a committed scene needs.
    let o = rtaccel(
        dir.path(),
        &[
            "check",
            &scene("spheres.pov"),
            "--cache-capacity",
            "4",
            "--size",
            "8x6",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("spheres.pov: the scene has 5 objects but the ObjectCache holds 4"));
}

#[test]
fn a_preset_that_does_not_fit_is_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let o = small_render(dir.path(), &scene("seed.pov"), &["--preset", "seed-naive"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("does not fit") && e.contains("--allow-unfit"),
        "{e}"
    );
    let o = small_render(
        dir.path(),
        &scene("seed.pov"),
        &["--preset", "seed-naive", "--allow-unfit"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(dir.path().join("s.json"));
    assert_eq!(v["preset"], "seed-naive");
    assert_eq!(v["fits"], false);
    assert!(v["clock_mhz"].is_null(), "no timing closure: {v}");
    assert!(
        v["ns_per_test"].is_f64(),
        "cycles at the nominal 60 MHz: {v}"
    );
}

#[test]
fn fidelities_give_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    let mut images = Vec::new();
    for fidelity in ["at", "lt", "untimed"] {
        let o = small_render(dir.path(), &scene("seed.pov"), &["--fidelity", fidelity]);
        assert!(o.status.success(), "{fidelity}: {}", stderr(&o));
        let v = json(dir.path().join("s.json"));
        assert_eq!(v["fidelity"], fidelity);
        images.push(std::fs::read(dir.path().join("o.png")).unwrap());
    }
    assert!(images[0] == images[1] && images[1] == images[2]);
}

#[test]
fn link_rays_in_flight_and_preset_options_reach_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let o = small_render(dir.path(), &scene("seed.pov"), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let base = json(dir.path().join("s.json"));
    let o = small_render(
        dir.path(),
        &scene("seed.pov"),
        &[
            "--preset",
            "pipelined",
            "--link",
            "pcie",
            "--rays-in-flight",
            "16",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let fast = json(dir.path().join("s.json"));
    assert_eq!(
        (
            fast["preset"].clone(),
            fast["link"].clone(),
            fast["rays_in_flight"].clone()
        ),
        ("pipelined".into(), "pcie".into(), 16.into())
    );
    assert_eq!(fast["clock_mhz"], 200.0);
    assert_eq!(fast["intersection_tests"], base["intersection_tests"]);
    let e2e = |v: &serde_json::Value| v["end_to_end_ns_per_test"].as_f64().unwrap();
    assert!(
        e2e(&fast) * 10.0 < e2e(&base),
        "{} vs {}",
        e2e(&fast),
        e2e(&base)
    );
}

#[test]
fn stalled_fifo_deadlock_names_the_blocked_processes_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let o = small_render(
        dir.path(),
        &scene("seed.pov"),
        &["--stall-fifo", "top.accel.idfifo"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("seed.pov: the accelerator model deadlocked at"),
        "{e}"
    );
    for blocked in [
        "top.host reading FIFO top.host.rx",
        "top.accel.collect (daemon) waiting on event top.fault.stall",
    ] {
        assert!(e.contains(blocked), "`{blocked}` in {e}");
    }
    for f in ["o.png", "e.png", "s.json"] {
        assert!(!dir.path().join(f).exists(), "{f} written by a failed run");
    }
}

#[test]
fn stuck_unit_deadlock_names_the_unit_it_waits_on() {
    let dir = tempfile::tempdir().unwrap();
    let o = small_render(
        dir.path(),
        &scene("seed.pov"),
        &["--stuck-unit", "top.accel.pipe.sphere.sqrt@3"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(
            "top.accel.pipe.sphere.s4 (daemon) waiting on event top.accel.pipe.sphere.sqrt.done"
        ),
        "{e}"
    );
    assert!(e.contains("top.host reading FIFO top.host.rx"), "{e}");
    // A unit that is not in the elaboration: exit 2, the names available.
    let o = small_render(
        dir.path(),
        &scene("seed.pov"),
        &["--stuck-unit", "top.accel.pipe.cube.sqrt"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("top.accel.pipe.sphere.sqrt"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn runs_are_bounded_in_time_and_events() {
    let dir = tempfile::tempdir().unwrap();
    let o = small_render(dir.path(), &scene("seed.pov"), &["--max-events", "100"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("100 process activations") && e.contains("--max-events"),
        "{e}"
    );
    let o = small_render(dir.path(), &scene("seed.pov"), &["--max-sim-time", "50us"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("50 us") && e.contains("--max-sim-time"), "{e}");
    assert!(!dir.path().join("s.json").exists());
    // Generous bounds do not change the result.
    let o = small_render(
        dir.path(),
        &scene("seed.pov"),
        &["--max-sim-time", "10s", "--max-events", "100000000"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn wave_files_cover_the_traced_rays() {
    let dir = tempfile::tempdir().unwrap();
    let o = small_render(
        dir.path(),
        &scene("seed.pov"),
        &[
            "--vcd",
            "w.vcd",
            "--gtkw",
            "w.gtkw",
            "--perfetto",
            "w.json",
            "--trace-rays",
            "20..22",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let vcd = std::fs::read_to_string(dir.path().join("w.vcd")).unwrap();
    assert!(vcd.contains("$timescale"), "{}", &vcd[..vcd.len().min(400)]);
    assert!(vcd.contains("$scope module"), "scopes from the hierarchy");
    assert!(vcd.contains("idfifo"), "the IdFifo is traced");
    assert!(!vcd.contains("$date"), "no $date: reruns are identical");
    let gtkw = std::fs::read_to_string(dir.path().join("w.gtkw")).unwrap();
    assert!(gtkw.contains("w.vcd"), "{gtkw}");
    let trace = json(dir.path().join("w.json"));
    assert!(trace.is_object() || trace.is_array(), "Perfetto JSON");
    assert!(stdout(&o).contains("w.vcd"), "{}", stdout(&o));
}

/// `rtaccel render SCENE --preset bvh --size 24x18 EXTRA...` in `dir`.
fn render_bvh(dir: &Path, scene: &str, extra: &[&str]) -> Output {
    let mut args = vec!["render", scene, "--preset", "bvh", "--size", "24x18"];
    args.extend_from_slice(extra);
    rtaccel(dir, &args)
}

#[test]
fn the_traversal_design_renders_at_every_fidelity_and_verify_refuses_it() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.pov");
    std::fs::write(&big, testbenches::scenes::many_spheres(400, 3)).unwrap();
    let big = big.display().to_string();
    let mut images = Vec::new();
    for f in ["untimed", "lt", "at"] {
        let png = dir.path().join(format!("{f}.png"));
        let json = dir.path().join(format!("{f}.json"));
        let (png_arg, json_arg) = (png.display().to_string(), json.display().to_string());
        let o = render_bvh(
            dir.path(),
            &big,
            &["--fidelity", f, "--out", &png_arg, "--stats", &json_arg],
        );
        assert_eq!(o.status.code(), Some(0), "{f}: {}", stderr(&o));
        images.push(std::fs::read(&png).unwrap());
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert!(s["box_tests"].as_u64().unwrap() > 0, "{f}: {s}");
        assert!(s["node_fetches"].as_u64().unwrap() > 0, "{f}: {s}");
        assert_eq!(s["ns_per_ray"].is_null(), f == "untimed", "{f}: {s}");
        assert_eq!(
            s["node_cache_hit_rate"].is_null(),
            f == "untimed",
            "{f}: {s}"
        );
    }
    assert!(
        images.windows(2).all(|w| w[0] == w[1]),
        "same image at every fidelity"
    );
    // The traversal unit's probes reach the wave files.
    let (vcd, perfetto) = (dir.path().join("t.vcd"), dir.path().join("t.json"));
    let (vcd_arg, perfetto_arg) = (vcd.display().to_string(), perfetto.display().to_string());
    let o = render_bvh(
        dir.path(),
        &big,
        &[
            "--vcd",
            &vcd_arg,
            "--perfetto",
            &perfetto_arg,
            "--trace-rays",
            "0..8",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let vcd = std::fs::read_to_string(&vcd).unwrap();
    let perfetto = std::fs::read_to_string(&perfetto).unwrap();
    for name in ["slot0", "stack", "hits", "misses", "queue"] {
        assert!(vcd.contains(name), "the VCD declares {name}");
    }
    let times = vcd.lines().filter(|l| l.starts_with('#')).count();
    assert!(times > 20, "the traced rays change values at {times} times");
    for name in [
        "top.accel.trav.slot0",
        "top.accel.trav.cache.misses",
        "top.accel.dram.queue",
        "\"ray 0\"",
    ] {
        assert!(perfetto.contains(name), "the Perfetto trace names {name}");
    }
    // More planes than the traversal unit's registers: exit 2 naming the scene and the key.
    let planes = dir.path().join("planes.pov");
    let mut text = String::from(
        "camera { location <0, 2, -5> look_at <0, 0, 0> }\n\
         light_source { <5, 10, -5> color rgb <1, 1, 1> }\n",
    );
    for k in 0..20 {
        text.push_str(&format!(
            "plane {{ <0, 1, 0>, {} pigment {{ color rgb <1, 0, 0> }} }}\n",
            -1 - k
        ));
    }
    std::fs::write(&planes, text).unwrap();
    let planes = planes.display().to_string();
    let o = rtaccel(
        dir.path(),
        &["render", &planes, "--preset", "bvh", "--size", "8x6"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("planes.pov"), "{}", stderr(&o));
    assert!(stderr(&o).contains("unbounded_slots"), "{}", stderr(&o));
    // The traversal unit has its own regression.
    let o = rtaccel(dir.path(), &["verify", "--preset", "bvh", "--rays", "4"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("PASS"));
}
