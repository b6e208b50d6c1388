//! Seeded properties of the render loop on random valid scenes: the seed's counting rule holds,
//! and the f64 datapath renders bit-identically to the f64 software path (one reference). The
//! generator is the tests' one seeded PCG (`common`), which prints the seed and case of a
//! failure.

mod common;

use common::{for_cases, Pcg64, RngExt};
use modules::datapath::Datapath;
use modules::format::Format;
use modules::Algorithm;
use testbenches::render::{render, DatapathIntersector, RenderOptions, SoftwareIntersector};
use testbenches::scene::parse_str;

/// Random scenes checked.
const CASES: u64 = 64;

/// A coordinate: a multiple of 0.5 in [-10, 10].
fn coord(rng: &mut Pcg64) -> f64 {
    f64::from(rng.random_range(-20i32..=20)) * 0.5
}

fn vec3(rng: &mut Pcg64) -> String {
    let (x, y, z) = (coord(rng), coord(rng), coord(rng));
    format!("<{x}, {y}, {z}>")
}

/// A random valid scene: a camera, 1-2 lights, 1-6 spheres and planes (three spheres to a
/// plane).
fn scene_text(rng: &mut Pcg64) -> String {
    let objects: Vec<String> = (0..rng.random_range(1..7))
        .map(|_| {
            if rng.random_range(0..4) < 3 {
                let c = vec3(rng);
                let r = f64::from(rng.random_range(1u32..6)) * 0.5;
                format!("sphere {{ {c}, {r} pigment {{ color rgb 0.7 }} finish {{ phong 0.5 }} }}")
            } else {
                let n = ["y", "-y", "x", "<1, 1, 0>"][rng.random_range(0..4)];
                let d = coord(rng);
                format!("plane {{ {n}, {d} pigment {{ color rgb <0.5, 0.6, 0.7> }} }}")
            }
        })
        .collect();
    let lights: Vec<String> = (0..rng.random_range(1..3)).map(|_| vec3(rng)).collect();
    let (lx, ly) = (coord(rng), coord(rng));
    let angle = rng.random_range(10u32..120);
    let mut s =
        format!("camera {{ location <{lx}, {ly}, -30> look_at <0, 0, 0> angle {angle} }}\n");
    for l in lights {
        s.push_str(&format!("light_source {{ {l} color rgb 1 }}\n"));
    }
    for o in objects {
        s.push_str(&o);
        s.push('\n');
    }
    s
}

#[test]
fn counting_rule_and_one_f64_reference() {
    for_cases(CASES, |rng| {
        let text = scene_text(rng);
        let alg = if rng.random() {
            Algorithm::Robust
        } else {
            Algorithm::Textbook
        };
        let scene = parse_str("gen.pov", &text).unwrap();
        let opts = RenderOptions {
            width: 12,
            height: 9,
        };
        let mut sw_path = SoftwareIntersector::with_algorithm(alg);
        let sw = render(&scene, &mut sw_path, &opts, &mut |_, _| {}).unwrap();
        let c = sw.counts;
        assert_eq!(c.primary_rays, 12 * 9);
        assert_eq!(c.rays, c.primary_rays + c.shadow_rays);
        assert_eq!(c.intersection_tests, c.rays * scene.objects.len() as u64);
        assert!(c.shadow_rays <= c.primary_hits * scene.lights.len() as u64);
        let mut dp = DatapathIntersector::new(Datapath::new(Format::F64, alg));
        let via_datapath = render(&scene, &mut dp, &opts, &mut |_, _| {}).unwrap();
        assert_eq!(
            via_datapath, sw,
            "f64 datapath differs from the reference\n{text}"
        );
    });
}
