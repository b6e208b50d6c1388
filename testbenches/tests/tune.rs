//! `rtaccel tune`: the search is deterministic and its result on two scenes is pinned; on the
//! shipped scenes at 160x120 and on seeded generated scenes the choice meets the target with
//! no more DSP48E slices than the cheapest uniform format that meets it (and is at least as
//! accurate as the best uniform format that fits when none does); bad `tuned.toml` files exit
//! 2 with file:line:column.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{for_cases, RngExt};
use modules::accel::Design;
use modules::tuning::{Signal, TunedFormat};
use testbenches::render::{Culling, RenderOptions};
use testbenches::scene::{parse_file, parse_str, Scene};
use testbenches::tune::{tune, TuneConfig, TuneOutcome, EXHAUSTIVE_MAX_OBJECTS};

fn scene(name: &str) -> Scene {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("scenes")
        .join(name);
    parse_file(p).unwrap()
}

fn config(width: u32, height: u32) -> TuneConfig {
    TuneConfig::new(RenderOptions { width, height })
}

/// The requirement: the choice meets the target with no more DSP48E slices than the cheapest
/// uniform format that meets it; where none meets it, its PSNR is at least the best of the
/// uniform formats that fit. Returns (choice DSP, cheapest meeting uniform DSP).
fn check_requirement(what: &str, o: &TuneOutcome) -> (u32, Option<u32>) {
    let c = o.chosen();
    let uniform = || {
        o.candidates
            .iter()
            .filter(|c| matches!(c.format, TunedFormat::Uniform(_)))
    };
    let cheapest = uniform()
        .filter(|u| u.meets && u.fits)
        .map(|u| u.resources.dsp)
        .min();
    match cheapest {
        Some(dsp) => {
            assert!(
                c.meets,
                "{what}: a uniform format meets the target, the choice does not"
            );
            assert!(
                c.resources.dsp <= dsp,
                "{what}: choice {} takes {} DSP48E, a uniform format meeting the target {dsp}",
                c.label,
                c.resources.dsp
            );
        }
        None => {
            let best = uniform()
                .filter(|u| u.fits)
                .map(|u| u.measure.psnr_db)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                c.meets || c.measure.psnr_db >= best,
                "{what}: choice {} at {} dB, a uniform format reaches {best} dB",
                c.label,
                c.measure.psnr_db
            );
        }
    }
    (c.resources.dsp, cheapest)
}

#[test]
fn search_is_deterministic_and_pinned_on_two_scenes() {
    for (name, format, dsp, luts) in [
        ("seed.pov", "origin=q8.12,dir=q2.14,shape=q3.1,normal=q2.1,m=q9.12,b=q9.9,c=q7.4,disc=q4.6,sqrt=q2.10,v=q5.12,q=q5.10,den=q2.10,num=q1.4,t=q9.9,point=q9.11", 13, 226),
        ("spheres.pov", "origin=q4.12,dir=q2.13,shape=q4.9,normal=q2.0,m=q5.12,b=q6.9,c=q4.4,disc=q3.6,sqrt=q3.11,v=q5.12,q=q6.11,den=q2.0,num=q2.0,t=q6.10,point=q4.11", 7, 143),
    ] {
        let s = scene(name);
        let cfg = config(64, 48);
        let a = tune(&s, &cfg).unwrap();
        let b = tune(&s, &cfg).unwrap();
        assert_eq!(a, b, "{name}: two runs differ");
        let c = a.chosen();
        // The sphere and plane groups are pinned; the others (triangle, traversal and
        // camera groups) are unused on this design and scene: no fraction bits.
        let text = c.format.to_string();
        let (pinned, rest) = text.split_once(",edge=").unwrap_or((&text, ""));
        assert_eq!(
            (pinned, c.resources.dsp, c.resources.luts),
            (format, dsp, luts),
            "{name}"
        );
        assert!(
            rest.split(',').all(|g| g.ends_with(".0")),
            "{name}: {rest}"
        );
        check_requirement(name, &a);
    }
}

fn shipped_at_160x120(name: &str) {
    let o = tune(&scene(name), &config(160, 120)).unwrap();
    let (dsp, cheapest) = check_requirement(name, &o);
    // The per-signal result itself (not a uniform fallback) is chosen and meets the target.
    let c = o.chosen();
    assert!(
        matches!(c.format, TunedFormat::Signals(_)) && c.meets,
        "{name}: chose {} ({} dB)",
        c.label,
        c.measure.psnr_db
    );
    eprintln!("{name}: tuned {dsp} DSP48E, cheapest uniform meeting 50 dB: {cheapest:?}");
}

#[test]
fn shipped_seed_meets_the_requirement() {
    shipped_at_160x120("seed.pov");
}

#[test]
fn shipped_far_meets_the_requirement() {
    shipped_at_160x120("far.pov");
}

#[test]
fn shipped_features_meets_the_requirement() {
    shipped_at_160x120("features.pov");
}

#[test]
fn shipped_grazing_meets_the_requirement() {
    shipped_at_160x120("grazing.pov");
}

#[test]
fn shipped_spheres_meets_the_requirement() {
    shipped_at_160x120("spheres.pov");
}

/// A seeded scene: a floor plane, a camera, a light and up to six spheres at a random scale.
fn generated(rng: &mut common::Pcg64) -> Scene {
    let scale: f64 = [1.0, 10.0, 100.0][rng.random_range(0..3usize)];
    let mut text = format!(
        "camera {{ location <0, {}, {}> look_at <0, 0, 0> }}\n\
         light_source {{ <{}, {}, {}> color rgb 1 }}\n\
         plane {{ y, {} pigment {{ color rgb 0.7 }} }}\n",
        2.0 * scale,
        -6.0 * scale,
        3.0 * scale,
        8.0 * scale,
        -4.0 * scale,
        -scale
    );
    for _ in 0..rng.random_range(1..=6usize) {
        text.push_str(&format!(
            "sphere {{ <{:.3}, {:.3}, {:.3}>, {:.3} pigment {{ color rgb <1, 0.5, 0.2> }} }}\n",
            rng.random_range(-2.0..2.0) * scale,
            rng.random_range(-0.5..1.0) * scale,
            rng.random_range(-1.0..3.0) * scale,
            rng.random_range(0.2..1.0) * scale
        ));
    }
    parse_str("generated.pov", &text).unwrap()
}

#[test]
fn generated_scenes_meet_the_requirement() {
    for_cases(3, |rng| {
        let s = generated(rng);
        let o = tune(&s, &config(48, 36)).unwrap();
        check_requirement("generated scene", &o);
    });
}

fn rtaccel(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rtaccel"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .output()
        .unwrap()
}

fn temp_file(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    (dir, p)
}

#[test]
fn bad_tuned_files_exit_2_with_their_place() {
    for (text, line_col, says) in [
        (
            "[signals]\ndefault = \"q16.16\"\nspeed = \"q2.16\"\n",
            ":3:1:",
            "unknown signal `speed`",
        ),
        (
            "[signals]\ndefault = \"q16.16\"\nt = \"q40.30\"\n",
            ":3:5:",
            "70 bits",
        ),
        (
            "[signals]\ndefault = \"q16.16\"\nm = \"q12.-4\"\n",
            ":3:5:",
            "negative",
        ),
        ("[signals]\nm = \"q12.4\"\n", ":1:1:", "no `origin`"),
    ] {
        let (_dir, p) = temp_file("tuned.toml", text);
        let out = rtaccel(&[
            "tune",
            "scenes/seed.pov",
            "--size",
            "16x12",
            "--format",
            p.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(
            err.contains(line_col) && err.contains(says),
            "{text}: {err}"
        );
    }
}

#[test]
fn a_tuned_file_is_measured_and_a_run_writes_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = rtaccel(&["tune", "scenes/spheres.pov", "--size", "32x24", "--out", d]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("choice: "), "{stdout}");
    for f in ["tuned.toml", "tune.csv", "tune.png"] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.path().join("tune.csv")).unwrap();
    assert!(csv.starts_with("candidate,format,dsp48e"), "{csv}");
    // The written description, measured again, gives the figures the run chose.
    let tuned = dir.path().join("tuned.toml");
    let out = rtaccel(&[
        "tune",
        "scenes/spheres.pov",
        "--size",
        "32x24",
        "--format",
        tuned.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let measured = String::from_utf8_lossy(&out.stdout);
    let toml = std::fs::read_to_string(&tuned).unwrap();
    let dsp = toml
        .lines()
        .find_map(|l| l.strip_prefix("dsp48e = "))
        .unwrap();
    assert!(
        measured.contains(&format!("DSP48E {dsp},")),
        "{measured}\n{toml}"
    );
    assert!(measured.contains("meets the 50 dB target"), "{measured}");
}

#[test]
fn format_files_reach_intersect_and_render() {
    let mut g = "[signals]\ndefault = \"q12.12\"\ndir = \"q2.16\"\n".to_string();
    let (_d1, per_signal) = temp_file("tuned.toml", &g);
    let p = per_signal.to_str().unwrap();
    let out = rtaccel(&[
        "intersect",
        "--format",
        p,
        "--ray",
        "0,0,0,0,0,1",
        "--sphere",
        "0,0,10,2",
    ]);
    let json = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(json.contains(r#""hit":true,"t":8.0"#), "{json}");
    assert!(
        json.contains(r#""format":"origin=q12.12,dir=q2.16,"#),
        "{json}"
    );
    // A per-signal file elaborates on every design, each unit at its widths: the
    // ObjectCache designs, the traversal unit's and the camera unit's.
    let out = rtaccel(&["check", "scenes/seed.pov", "--format", p]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("format origin=q12.12,dir=q2.16,"), "{text}");
    for preset in ["bvh", "seed-raygen"] {
        let out = rtaccel(&[
            "check",
            "scenes/seed.pov",
            "--preset",
            preset,
            "--format",
            p,
        ]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{preset}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            text.contains("format origin=q12.12,dir=q2.16,"),
            "{preset}: {text}"
        );
    }
    // One format for every group is that format.
    g = "[signals]\ndefault = \"q12.20\"\n".to_string();
    let (_d2, uniform) = temp_file("tuned.toml", &g);
    let out = rtaccel(&[
        "check",
        "scenes/seed.pov",
        "--format",
        uniform.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("q12.20"), "{text}");
    // Exceptions are reported per signal group: m = O − C overflows q4.12 on the seed scene.
    let (_d4, narrow_m) = temp_file(
        "tuned.toml",
        "[signals]\ndefault = \"q12.12\"\nm = \"q4.12\"\n",
    );
    let out = rtaccel(&[
        "tune",
        "scenes/seed.pov",
        "--size",
        "32x24",
        "--format",
        narrow_m.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("\n  m: overflows "), "{text}");
    assert!(!text.contains("\n  t: "), "{text}");
    // A bad file: exit 2 at its place, for intersect too.
    let (_d3, bad) = temp_file(
        "tuned.toml",
        "[signals]\ndefault = \"q12.12\"\nspeed = \"q2.16\"\n",
    );
    let out = rtaccel(&[
        "intersect",
        "--format",
        bad.to_str().unwrap(),
        "--ray",
        "0,0,0,0,0,1",
        "--sphere",
        "0,0,10,2",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(":3:1:") && err.contains("unknown signal"),
        "{err}"
    );
}

#[test]
fn a_rerun_of_the_same_search_is_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["tune", "scenes/spheres.pov", "--size", "32x24", "--out", d];
        args.extend_from_slice(extra);
        let out = rtaccel(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        (
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (first, e1) = run(&[]);
    assert!(e1.contains("renders of"), "{e1}");
    let (second, e2) = run(&[]);
    assert_eq!(first, second);
    assert!(e2.contains("holds this search's result"), "{e2}");
    // Another target is another search; --rerun searches again.
    let (_, e3) = run(&["--target-psnr", "40"]);
    assert!(e3.contains("renders of"), "{e3}");
    let (_, e4) = run(&["--target-psnr", "40", "--rerun"]);
    assert!(e4.contains("renders of"), "{e4}");
}

/// `--format auto` searches per signal group on every design (its camera and traversal
/// units included), meets the requirement, and the accelerator runs its choice: `tune`'s own
/// choice, which a second resolve in the same cache directory reads.
#[test]
fn auto_is_the_search_and_respects_the_design() {
    use modules::accel::Design;
    use testbenches::tune::auto::{resolve, search_config};
    let s = scene("seed.pov");
    let dir = tempfile::tempdir().unwrap();
    // The camera design renders every candidate anew (its primary rays are the camera
    // unit's): a smaller image keeps the test short.
    for (design, (width, height)) in [
        (Design::seed_parallel(), (32, 24)),
        (Design::preset("bvh").unwrap(), (32, 24)),
        (Design::preset("seed-raygen").unwrap(), (16, 12)),
    ] {
        let size = RenderOptions { width, height };
        let config = search_config(size, design, modules::Algorithm::Robust);
        assert!(config.per_signal, "{design}");
        let o = tune(&s, &config).unwrap();
        check_requirement(&format!("seed.pov on {design}"), &o);
        assert!(
            o.candidates
                .iter()
                .any(|c| matches!(c.format, TunedFormat::Signals(_))),
            "{design}: per-signal candidates"
        );
        if design.spec().camera.is_some() {
            assert!(o.used.contains(&Signal::View), "{design}: {:?}", o.used);
        }
        let first = resolve(&s, &config, Some(dir.path())).unwrap();
        assert_eq!(first.format, o.chosen().format, "{design}");
        assert_eq!(first.met, o.met, "{design}");
        let again = resolve(&s, &config, Some(dir.path())).unwrap();
        assert!(again.cached, "{design}");
        assert_eq!(again.format, first.format, "{design}");
        let job = testbenches::job::JobConfig {
            width: size.width,
            height: size.height,
            format: modules::format::FormatChoice::Auto,
            algorithm: modules::Algorithm::Robust,
            tune_cache: Some(dir.path().to_path_buf()),
            ..testbenches::job::JobConfig::new(design)
        };
        let out = testbenches::job::run_job(&s, &job).unwrap();
        assert_eq!(out.stats.format_requested, "auto", "{design}");
        assert_eq!(out.stats.format, first.format.to_string(), "{design}");
    }
}

/// A small mesh (`mesh.pov`: a terrain, an icosahedron, a dome and a triangle over a plane, 222
/// objects) is searched through the hierarchy on a design with a traversal unit and on one
/// without (more than `EXHAUSTIVE_MAX_OBJECTS` objects), deterministically, and the choice
/// meets the requirement; without a traversal unit the choice is the one every ray tested
/// against every object gives; the shipped sphere scenes stay exhaustive without one.
#[test]
fn a_small_mesh_is_searched_through_the_hierarchy() {
    let s = scene("mesh.pov");
    assert!(s.shapes().len() > EXHAUSTIVE_MAX_OBJECTS);
    let size = RenderOptions {
        width: 32,
        height: 24,
    };
    for design in [Design::seed_parallel(), Design::preset("bvh").unwrap()] {
        let cfg = TuneConfig::for_design(size, design);
        let a = tune(&s, &cfg).unwrap();
        let what = format!("mesh.pov on {}", design.name());
        assert_eq!(a.culling, Culling::Hierarchy, "{what}");
        let observed = if cfg.traversal_unit() {
            Culling::Hierarchy
        } else {
            Culling::Exhaustive
        };
        assert_eq!(a.observed, observed, "{what}");
        assert_eq!(a, tune(&s, &cfg).unwrap(), "{what}: two runs differ");
        check_requirement(&what, &a);
        assert!(a.chosen().meets, "{what}: {:?}", a.chosen());
    }
    // Without a traversal unit the hierarchy's choice is the exhaustive test's.
    let culled = tune(&s, &TuneConfig::new(size)).unwrap();
    let exhaustive = TuneConfig {
        exhaustive_max_objects: usize::MAX,
        ..TuneConfig::new(size)
    };
    let every = tune(&s, &exhaustive).unwrap();
    assert_eq!(every.culling, Culling::Exhaustive);
    let (a, b) = (culled.chosen(), every.chosen());
    assert_eq!(
        (&a.label, a.format, a.resources, a.measure.misclassified),
        (&b.label, b.format, b.resources, b.measure.misclassified),
        "mesh.pov: the choice depends on the culling"
    );
    let small = TuneConfig::new(size);
    assert_eq!(
        small.culling(scene("spheres.pov").shapes().len()),
        Culling::Exhaustive
    );
}
