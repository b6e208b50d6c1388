//! The misclassification table: how often each format and algorithm calls a hit a miss or a
//! miss a hit, against exact rational arithmetic, for a unit sphere at distances 10 .. 1e6.
//!
//! Rays start at the origin and aim at points spread uniformly over a disc of radius 2 around
//! the sphere's centre (perpendicular to the line of sight), so about a quarter hit. A cell is
//! the percentage of the rays misclassified; `*` marks a cell where exceptions were counted
//! (the sphere is outside the format's range for that algorithm).

use glam::DVec3;
use modules::datapath::{Bounds, Counters, Datapath};
use modules::format::Format;
use modules::geom::{Ray, Shape};
use modules::Algorithm;

use crate::exact::exact;
use crate::Rng;

const SEED: u64 = 0x7AB1E;
const RAYS: usize = 800;
const DISTANCES: [f64; 6] = [1e1, 1e2, 1e3, 1e4, 1e5, 1e6];

struct Scene {
    sphere: Shape,
    rays: Vec<(Ray, bool)>,
}

fn scenes() -> Vec<Scene> {
    let mut rng = Rng::new(SEED);
    let axis = DVec3::new(0.3, 0.2, 1.0).normalize();
    let u = axis.cross(DVec3::X).normalize();
    let w = axis.cross(u);
    DISTANCES
        .iter()
        .map(|&d| {
            let center = axis * d;
            let sphere = Shape::Sphere {
                center,
                radius: 1.0,
            };
            let rays = (0..RAYS)
                .map(|_| {
                    let rho = 2.0 * rng.unit().sqrt();
                    let phi = rng.range(0.0, std::f64::consts::TAU);
                    let aim = center + u * (rho * phi.cos()) + w * (rho * phi.sin());
                    let ray = Ray::new(DVec3::ZERO, aim);
                    let hit = exact(&ray, &sphere, &Bounds::for_format(Format::F64))
                        .hit
                        .is_some();
                    (ray, hit)
                })
                .collect();
            Scene { sphere, rays }
        })
        .collect()
}

/// Percentage misclassified and whether exceptions were counted, per distance.
fn row(scenes: &[Scene], format: Format, alg: Algorithm) -> Vec<(f64, bool)> {
    let dp = Datapath::new(format, alg);
    scenes
        .iter()
        .map(|s| {
            let mut c = Counters::default();
            let shape = dp.load_shape(&s.sphere, &mut c);
            let wrong = s
                .rays
                .iter()
                .filter(|(ray, hit)| {
                    let r = dp.load_ray(ray, &mut c);
                    dp.intersect(&r, &shape, &mut c).is_some() != *hit
                })
                .count();
            (100.0 * wrong as f64 / s.rays.len() as f64, c.any())
        })
        .collect()
}

/// One table row: format, algorithm, (% misclassified, exceptions counted) per distance.
type Row = (Format, Algorithm, Vec<(f64, bool)>);

pub fn table() -> (String, Vec<Row>) {
    let scenes = scenes();
    let mut rows = Vec::new();
    let mut s = String::from("| format | algorithm |");
    for d in DISTANCES {
        s.push_str(&format!(" {d:e} |"));
    }
    s.push_str("\n|---|---|");
    s.push_str(&"---:|".repeat(DISTANCES.len()));
    s.push('\n');
    for f in Format::all() {
        for alg in Algorithm::ALL {
            let r = row(&scenes, f, alg);
            s.push_str(&format!("| {f} | {alg} |"));
            for (pct, flagged) in &r {
                s.push_str(&format!(" {pct:.1}{} |", if *flagged { "*" } else { "" }));
            }
            s.push('\n');
            rows.push((f, alg, r));
        }
    }
    let hits: usize = scenes
        .iter()
        .map(|s| s.rays.iter().filter(|r| r.1).count())
        .sum();
    s.push_str(&format!(
        "\n{RAYS} rays per distance (seed {SEED:#x}), {:.1}% of them hit; cells: % misclassified, * = exceptions counted.\n",
        100.0 * hits as f64 / (RAYS * DISTANCES.len()) as f64
    ));
    (s, rows)
}

#[test]
fn misclassification_table() {
    let (text, rows) = table();
    crate::snapshot!("modules_misclassification", &text);
    let cell = |f: &str, alg: Algorithm, d: f64| {
        let f: Format = f.parse().unwrap();
        let i = DISTANCES.iter().position(|&x| x == d).unwrap();
        rows.iter().find(|r| r.0 == f && r.1 == alg).unwrap().2[i]
    };
    // Where textbook fails and robust holds.
    let (tb, rb) = (
        cell("f32", Algorithm::Textbook, 1e4),
        cell("f32", Algorithm::Robust, 1e4),
    );
    assert!(
        tb.0 > 10.0 && rb.0 < 1.0,
        "f32 at 1e4: textbook {tb:?}, robust {rb:?}"
    );
    let (tb, rb) = (
        cell("q16.16", Algorithm::Textbook, 100.0),
        cell("q16.16", Algorithm::Robust, 100.0),
    );
    assert!(
        tb.0 >= 1.0 && tb.0 > 5.0 * rb.0 && !rb.1,
        "q16.16 at 100: textbook {tb:?}, robust {rb:?}"
    );
    // f64 robust is right everywhere here.
    for d in DISTANCES {
        assert_eq!(
            cell("f64", Algorithm::Robust, d).0,
            0.0,
            "f64 robust at {d}"
        );
    }
    // The table is copied into the crate docs: keep them in step.
    let docs = include_str!("../../src/lib.rs");
    let body: String = text
        .lines()
        .map(|l| format!("//! {l}").trim_end().to_string() + "\n")
        .collect();
    assert!(docs.contains(&body), "copy the misclassification table (snapshot modules_misclassification) into src/lib.rs docs:\n{body}");
}
