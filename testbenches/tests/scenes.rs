//! The committed scenes: they parse, render, and the seed scene does the seed's work.

use std::path::Path;

use testbenches::cli::check_report;
use testbenches::job::SEED_INTERSECTION_TESTS;
use testbenches::render::{render, RenderOptions, SoftwareIntersector};
use testbenches::scene::{parse_file, parse_str};
use testbenches::scenes::{field, many_spheres, FIELDS, MANY_SEED, MANY_SPHERES};

fn path(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenes")
        .join(name)
}

#[test]
fn seed_scene_needs_the_seeds_intersection_tests_within_5_percent() {
    let scene = parse_file(path("seed.pov")).unwrap();
    assert_eq!(scene.objects.len(), 2);
    assert_eq!(scene.lights.len(), 1);
    let mut sw = SoftwareIntersector::new();
    let r = render(&scene, &mut sw, &RenderOptions::default(), &mut |_, _| {}).unwrap();
    let tests = r.counts.intersection_tests;
    assert_eq!(
        tests,
        sw.intersection_tests(),
        "render and intersector count the same tests"
    );
    assert_eq!(tests, (r.counts.primary_rays + r.counts.shadow_rays) * 2);
    let rel =
        (tests as f64 - SEED_INTERSECTION_TESTS as f64).abs() / SEED_INTERSECTION_TESTS as f64;
    assert!(
        rel < 0.05,
        "{tests} tests, {:.2}% from the seed's {SEED_INTERSECTION_TESTS}",
        rel * 100.0
    );
}

#[test]
fn many_pov_is_the_generators_output_and_fits_the_cache() {
    let committed = std::fs::read_to_string(path("many.pov")).unwrap();
    assert_eq!(
        committed,
        many_spheres(MANY_SPHERES, MANY_SEED),
        "regenerate: cargo run -p testbenches --example gen_many > scenes/many.pov"
    );
    let scene = parse_file(path("many.pov")).unwrap();
    assert!(
        scene.objects.len() > 240 && scene.objects.len() <= 256,
        "{}",
        scene.objects.len()
    );
}

/// `scenes/many-1k.pov` and `scenes/many-10k.pov` are the generator's output, byte for byte;
/// the 20,000- and 100,000-sphere scenes (not committed) are generated here and parse.
#[test]
fn field_scenes_are_the_generators_output_and_parse() {
    for (name, count, committed) in FIELDS {
        let text = field(name).unwrap();
        let size = name.trim_start_matches("many-");
        if committed {
            let file = std::fs::read_to_string(path(&format!("{name}.pov"))).unwrap();
            assert!(
                file == text,
                "scenes/{name}.pov differs from the generator's output; regenerate: \
                 cargo run -p testbenches --example gen_many -- {size} > scenes/{name}.pov"
            );
        } else {
            assert!(
                text.len() > 2_000_000,
                "{name}: {} bytes, small enough to commit",
                text.len()
            );
        }
        let scene = parse_str(&format!("{name}.pov"), &text).unwrap();
        assert_eq!(scene.objects.len(), count + 1, "{name}");
        assert_eq!(scene.needs().planes, 1, "{name}: one floor plane");
    }
    assert_eq!(FIELDS[3].1, 100_000);
    assert!(field("many-2k").is_none());
}

#[test]
fn every_scene_parses_and_renders() {
    for (name, objects) in [
        ("seed.pov", 2),
        ("spheres.pov", 5),
        ("far.pov", 2),
        ("grazing.pov", 4),
        ("many.pov", 251),
        ("many-1k.pov", 1001),
        ("many-10k.pov", 10001),
        ("mesh.pov", 240),
    ] {
        let scene = parse_file(path(name)).unwrap();
        assert_eq!(scene.objects.len(), objects, "{name}");
        let r = render(
            &scene,
            &mut SoftwareIntersector::new(),
            &RenderOptions {
                width: 32,
                height: 24,
            },
            &mut |_, _| {},
        )
        .unwrap();
        assert!(r.counts.primary_hits > 0, "{name}: something is visible");
    }
    let spheres = parse_file(path("spheres.pov")).unwrap();
    assert_eq!(spheres.needs().planes, 0, "sphere-only scene");
}

#[test]
fn check_report_of_the_seed_scene() {
    let scene = parse_file(path("seed.pov")).unwrap();
    insta::with_settings!({ snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"), prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("testbenches_check_seed", check_report("scenes/seed.pov", &scene));
    });
}

/// POV-Ray 3.7.0's own renders (`povray +W80 +H60 -D -A`, committed in scenes/povray/) against
/// ours: the same .pov gives the same picture. At 320x240 the measured PSNRs are in
/// scenes/README.md; here the bar is 60 dB and at most 1% of pixels differing by any amount.
#[test]
fn f64_renders_match_pov_rays_own_renders() {
    for name in [
        "seed", "spheres", "far", "grazing", "many", "many-1k", "features", "shapes", "mesh",
    ] {
        let scene = parse_file(path(&format!("{name}.pov"))).unwrap();
        let r = render(
            &scene,
            &mut SoftwareIntersector::new(),
            &RenderOptions {
                width: 80,
                height: 60,
            },
            &mut |_, _| {},
        )
        .unwrap();
        let ours = r.to_rgb8();
        let pov = image::open(path(&format!("povray/{name}-80x60.png")))
            .unwrap()
            .to_rgb8();
        let psnr = testbenches::render::psnr(&ours, &pov).unwrap();
        let differing = ours
            .pixels()
            .zip(pov.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            psnr.filter(|db| *db < 60.0).is_none(),
            "{name}: PSNR {psnr:?} dB against POV-Ray"
        );
        assert!(
            differing * 100 <= 80 * 60,
            "{name}: {differing} pixels differ from POV-Ray"
        );
    }
}

/// The mesh scene (a `mesh2` terrain, a `mesh` of triangles, a `mesh` of smooth triangles
/// whose normals the host's shading interpolates, a lone triangle) against POV-Ray 3.7.0's
/// own render at 160x120
/// (`povray +W160 +H120 -D -A`, committed as scenes/povray/mesh-160x120.png): at least 40 dB.
#[test]
fn mesh_scene_matches_pov_rays_own_render_at_160x120() {
    let scene = parse_file(path("mesh.pov")).unwrap();
    let needs = scene.needs();
    assert_eq!(needs.triangles, 239, "the accelerator's triangles");
    assert!(
        scene.host_objects.is_empty(),
        "the smooth triangles are the accelerator's"
    );
    let smooth: usize = scene
        .objects
        .meshes()
        .filter(|m| m.mesh.is_smooth())
        .map(|m| m.mesh.len())
        .sum();
    assert_eq!(smooth, 56, "the dome's smooth triangles, each stored once");
    let r = render(
        &scene,
        &mut SoftwareIntersector::new(),
        &RenderOptions {
            width: 160,
            height: 120,
        },
        &mut |_, _| {},
    )
    .unwrap();
    let ours = r.to_rgb8();
    let pov = image::open(path("povray/mesh-160x120.png"))
        .unwrap()
        .to_rgb8();
    let psnr = testbenches::render::psnr(&ours, &pov).unwrap();
    assert!(
        psnr.filter(|db| *db < 40.0).is_none(),
        "mesh.pov: PSNR {psnr:?} dB against POV-Ray at 160x120"
    );
}
