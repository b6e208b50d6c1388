//! Triangles through the accelerator: every shipped design at every fidelity gives the
//! untimed answers (the datapath's), `Lt` is within 5% of `At`'s cycles, the
//! tests are counted per shape, the triangle path is elaborated only when the scene has
//! triangles, a design without triangle units refuses them, and a per-signal format tests
//! them.

use glam::DVec3;
use modules::accel::{AccelConfig, Accelerator, Design, ElabError, Fidelity};
use modules::datapath::Counters;
use modules::format::{FixedFormat, Format, FormatChoice};
use modules::geom::{Ray, Shape, ShapeTag};
use modules::tuning::SignalFormats;
use modules::Algorithm;

#[path = "support/rng.rs"]
mod rng;
use rng::Rng;

/// An octahedron at `c`, a sphere and a floor: every path.
fn scene(c: DVec3) -> Vec<Shape> {
    let r = 1.5;
    let v = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ]
    .map(|d| c + d * r);
    let mut s = Vec::new();
    for (a, b) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
        s.push(Shape::Triangle {
            p1: v[a],
            p2: v[b],
            p3: v[4],
        });
        s.push(Shape::Triangle {
            p1: v[b],
            p2: v[a],
            p3: v[5],
        });
    }
    s.push(Shape::Sphere {
        center: c + DVec3::new(3.0, 0.0, 0.0),
        radius: 1.0,
    });
    s.push(Shape::Plane {
        normal: DVec3::Y,
        distance: -3.0,
    });
    s
}

fn rays(rng: &mut Rng, c: DVec3, n: usize) -> Vec<Ray> {
    (0..n)
        .map(|_| {
            let o = DVec3::new(0.0, 0.5, -6.0) + rng.vec(0.5);
            Ray::new(o, c + rng.vec(2.0) - o)
        })
        .collect()
}

#[test]
fn every_design_and_fidelity_answers_as_the_datapath() {
    let seed = 0x7E57_0010;
    let mut rng = Rng::new(seed);
    let c = DVec3::new(0.0, 0.0, 4.0);
    let shapes = scene(c);
    let rays = rays(&mut rng, c, 40);
    for &design in Design::shipped() {
        for alg in Algorithm::ALL {
            let config = |fidelity| AccelConfig {
                algorithm: alg,
                fidelity,
                check_device: false,
                ..AccelConfig::new(design)
            };
            let mut untimed = Accelerator::elaborate(config(Fidelity::Untimed), &shapes).unwrap();
            let want = untimed.find_intersections(&rays).unwrap();
            // The datapath's own answers: the nearest of the tests in object order.
            let dp = untimed.datapath();
            for (ray, w) in rays.iter().zip(&want) {
                let mut k = Counters::default();
                let mut best: Option<(u32, f64)> = None;
                for (i, s) in shapes.iter().enumerate() {
                    if let Some(h) = dp.test(ray, s, &mut k) {
                        if best.is_none_or(|(_, t)| h.t < t) {
                            best = Some((i as u32, h.t));
                        }
                    }
                }
                assert_eq!(
                    w.map(|b| (b.object, b.hit.t)),
                    best,
                    "seed {seed:#x} {}",
                    design.name()
                );
            }
            assert!(
                want.iter()
                    .any(|w| w.is_some_and(|b| b.hit.shape == ShapeTag::Triangle)),
                "{}",
                design.name()
            );
            let mut cycles = Vec::new();
            for fidelity in [Fidelity::At, Fidelity::Lt] {
                let mut acc = Accelerator::elaborate(config(fidelity), &shapes).unwrap();
                let got = acc.find_intersections(&rays).unwrap();
                assert_eq!(
                    got,
                    want,
                    "seed {seed:#x}, {} {alg} {fidelity:?}",
                    design.name()
                );
                let st = acc.stats();
                assert_eq!(st.tests_by_shape.total(), st.intersection_tests);
                if design.spec().traversal.is_none() {
                    assert_eq!(st.tests_by_shape.triangle, 8 * rays.len() as u64);
                    assert_eq!(st.tests_by_shape.sphere, rays.len() as u64);
                    assert_eq!(st.tests_by_shape.plane, rays.len() as u64);
                }
                assert!(acc.elaboration().paths.contains(&"triangle"));
                cycles.push(st.cycles);
            }
            // Lt's closed form against At's modules: within 5% (the invariant for workloads
            // other than the seed's and many.pov's).
            let (at, lt) = (cycles[0] as f64, cycles[1] as f64);
            assert!(
                (at - lt).abs() <= 0.05 * at,
                "{} {alg}: At {at} and Lt {lt} cycles",
                design.name()
            );
        }
    }
}

#[test]
fn triangle_path_only_when_the_scene_has_triangles() {
    let spheres = [Shape::Sphere {
        center: DVec3::new(0.0, 0.0, 5.0),
        radius: 1.0,
    }];
    let acc = Accelerator::elaborate(AccelConfig::new(Design::pipelined()), &spheres).unwrap();
    assert!(acc
        .elaboration()
        .units
        .iter()
        .all(|u| !u.name.contains("triangle")));
    let with = Accelerator::elaborate(
        AccelConfig::new(Design::pipelined()),
        &scene(DVec3::new(0.0, 0.0, 4.0)),
    )
    .unwrap();
    let names: Vec<&str> = with
        .elaboration()
        .units
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    assert!(
        names.contains(&"top.accel.pipe.triangle.cross_inside"),
        "{names:?}"
    );
    assert!(with.elaboration().dsp48e > acc.elaboration().dsp48e);
    // A new scene with triangles needs the path.
    let mut acc = acc;
    let no_plane: Vec<Shape> = scene(DVec3::ZERO)
        .into_iter()
        .filter(|s| s.tag() != ShapeTag::Plane)
        .collect();
    assert!(matches!(
        acc.load_scene(&no_plane),
        Err(ElabError::MissingPath(ShapeTag::Triangle))
    ));
}

#[test]
fn triangles_need_units_in_any_format() {
    let shapes = scene(DVec3::new(0.0, 0.0, 4.0));
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../designs/seed-parallel.toml"
    ))
    .unwrap();
    // The design without its triangle units (the last three).
    let cut = text.find("\n# The triangle path").unwrap();
    let design = Design::parse("no-triangles.toml", &text[..cut]).unwrap();
    let err = Accelerator::elaborate(AccelConfig::new(design), &shapes)
        .err()
        .unwrap();
    assert!(
        matches!(
            err,
            ElabError::NoUnitsFor {
                path: ShapeTag::Triangle,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("triangle"), "{err}");
    // Half of them bound: the file is refused, naming what is missing.
    let half = text.replace("\"triangle.rcp\", ", "");
    let e = Design::parse("half.toml", &half).err().unwrap().to_string();
    assert!(e.contains("triangle.rcp"), "{e}");
    let mut f = SignalFormats::uniform(FixedFormat::Q16_16);
    f.set(
        modules::tuning::Signal::Dir,
        modules::tuning::SignalFormat::new(2, 20).unwrap(),
    );
    // A format per signal group tests them too.
    let config = AccelConfig {
        format: FormatChoice::Signals(f),
        check_device: false,
        ..AccelConfig::new(Design::seed_parallel())
    };
    assert!(Accelerator::elaborate(config, &shapes).is_ok());
    // One format is fine, and a scene without triangles keeps its message sizes.
    let ok = Accelerator::elaborate(
        AccelConfig {
            format: FormatChoice::Exact(Format::F32),
            check_device: false,
            ..AccelConfig::new(Design::seed_parallel())
        },
        &shapes,
    )
    .unwrap();
    assert!(ok.elaboration().messages.triangle_bits.is_some());
}
