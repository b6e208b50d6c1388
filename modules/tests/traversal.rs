//! The BVH traversal unit (`--preset bvh`): the same answers at every fidelity; in `f64` the
//! brute-force datapath's answers exactly; in narrower formats the brute force's but for rays
//! whose datapath hit lies outside the exact box (counted, bounded); shadow rays answer
//! whether something lies below their bound; a spilling stack changes time, not answers; the
//! design file's `[traversal]` table is checked.

use glam::DVec3;
use modules::accel::{AccelConfig, Accelerator, BestHit, Design, Fidelity};
use modules::format::{Format, FormatChoice};
use modules::geom::{Ray, Shape};

#[path = "support/rng.rs"]
mod rng;
use rng::Rng;

/// Spheres in a box of side 40 and one floor plane.
fn field(rng: &mut Rng, n: usize) -> Vec<Shape> {
    let mut s: Vec<Shape> = (0..n)
        .map(|_| Shape::Sphere {
            center: rng.vec(20.0) + DVec3::new(0.0, 0.0, 40.0),
            radius: rng.range(0.2, 2.0),
        })
        .collect();
    s.push(Shape::Plane {
        normal: DVec3::Y,
        distance: -21.0,
    });
    s
}

/// Rays from near the origin into the field.
fn rays(rng: &mut Rng, n: usize) -> Vec<Ray> {
    (0..n)
        .map(|_| {
            let target = rng.vec(20.0) + DVec3::new(0.0, 0.0, 40.0);
            let origin = rng.vec(1.0);
            Ray::new(origin, (target - origin).normalize())
        })
        .collect()
}

fn accel(design: Design, format: &str, fidelity: Fidelity, shapes: &[Shape]) -> Accelerator {
    let mut c = AccelConfig::new(design);
    c.format = FormatChoice::Exact(format.parse::<Format>().unwrap());
    c.fidelity = fidelity;
    c.check_device = false;
    c.cache_capacity = c.cache_capacity.max(shapes.len());
    Accelerator::elaborate(c, shapes).unwrap()
}

fn bvh() -> Design {
    Design::preset("bvh").unwrap()
}

fn same(a: &Option<BestHit>, b: &Option<BestHit>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => a.object == b.object && a.hit.t == b.hit.t,
        _ => false,
    }
}

#[test]
fn f64_answers_are_the_brute_force_datapaths_and_narrow_formats_differ_rarely() {
    for (k, format) in ["f64", "f32", "q16.16"].into_iter().enumerate() {
        let seed = 0x7A5E_0000 + k as u64;
        let mut rng = Rng::new(seed);
        let shapes = field(&mut rng, 200);
        let rays = rays(&mut rng, 2000);
        let mut brute = accel(Design::pipelined(), format, Fidelity::Untimed, &shapes);
        let mut trav = accel(bvh(), format, Fidelity::Untimed, &shapes);
        let a = brute.find_intersections(&rays).unwrap();
        let b = trav.find_intersections(&rays).unwrap();
        let differ = a.iter().zip(&b).filter(|(a, b)| !same(a, b)).count();
        let hits = a.iter().filter(|h| h.is_some()).count();
        println!(
            "{format}: {differ} of {} answers differ ({hits} hits)",
            rays.len()
        );
        assert!(
            hits > 500,
            "seed {seed:#x}: the field must be hit often ({hits})"
        );
        if format == "f64" {
            assert_eq!(differ, 0, "seed {seed:#x}");
        } else {
            assert!(
                differ * 200 <= rays.len(),
                "seed {seed:#x}: {differ} differ"
            );
        }
        let s = trav.stats();
        assert!(s.intersection_tests < brute.stats().intersection_tests / 10);
        assert!(s.box_tests > 0 && s.node_fetches > 0, "{s:?}");
    }
}

#[test]
fn every_fidelity_gives_the_same_answers_nearest_and_shadow() {
    let seed = 0x7A5E_1000;
    let mut rng = Rng::new(seed);
    let shapes = field(&mut rng, 300);
    let rays = rays(&mut rng, 600);
    let bounds: Vec<f64> = (0..rays.len()).map(|_| rng.range(5.0, 80.0)).collect();
    let mut answers = Vec::new();
    let mut cycles = Vec::new();
    for f in [Fidelity::Untimed, Fidelity::Lt, Fidelity::At] {
        let mut a = accel(bvh(), "q16.16", f, &shapes);
        let near = a.find_intersections(&rays).unwrap();
        let shadow = a.find_shadow_intersections(&rays, &bounds).unwrap();
        let s = a.stats();
        cycles.push(s.cycles);
        answers.push((near, shadow));
        if f != Fidelity::Untimed {
            let rate = s.node_cache_hit_rate.unwrap();
            assert!(rate > 0.0 && rate < 1.0, "{f}: hit rate {rate}");
            assert!(s.dram_bytes > 0 && s.ns_per_ray.unwrap() > 0.0, "{s:?}");
        }
    }
    for (f, ans) in answers.iter().enumerate().skip(1) {
        for i in 0..rays.len() {
            assert!(
                same(&ans.0[i], &answers[0].0[i]),
                "seed {seed:#x} fidelity {f} ray {i}"
            );
            assert!(
                same(&ans.1[i], &answers[0].1[i]),
                "seed {seed:#x} fidelity {f} ray {i}"
            );
        }
    }
    // A shadow ray is blocked exactly when the nearest hit lies below its bound.
    let (near, shadow) = &answers[0];
    for i in 0..rays.len() {
        let below = near[i].is_some_and(|b| b.hit.t < bounds[i]);
        assert_eq!(shadow[i].is_some(), below, "seed {seed:#x} ray {i}");
        if let Some(s) = shadow[i] {
            assert!(s.hit.t < bounds[i]);
        }
    }
    // Lt runs the slots' steps in time order without the kernel: At's cycles.
    let (lt, at) = (cycles[1] as f64, cycles[2] as f64);
    println!("cycles: lt {lt}, at {at}");
    assert!(
        (lt - at).abs() / at < 0.01,
        "seed {seed:#x}: lt {lt} at {at}"
    );
}

/// A bumpy sphere of `2 * columns * (rings - 1)` triangles (quads between rings of latitude,
/// split along a diagonal; the poles left open) of radius about 1 at the origin.
fn bumpy_sphere(columns: usize, rings: usize) -> Vec<Shape> {
    let point = |i: usize, j: usize| {
        let (u, v) = (
            std::f64::consts::TAU * i as f64 / columns as f64,
            std::f64::consts::PI * j as f64 / rings as f64,
        );
        let d = DVec3::new(v.sin() * u.cos(), v.cos(), v.sin() * u.sin());
        d * (1.0 + 0.05 * (7.0 * d.x).sin() * (5.0 * d.y + 1.0).sin() * (3.0 * d.z + 2.0).sin())
    };
    let mut s = Vec::new();
    for j in 1..rings - 1 {
        for i in 0..columns {
            let (a, b) = (point(i, j), point(i + 1, j));
            let (c, d) = (point(i, j + 1), point(i + 1, j + 1));
            s.push(Shape::Triangle {
                p1: a,
                p2: b,
                p3: d,
            });
            s.push(Shape::Triangle {
                p1: a,
                p2: d,
                p3: c,
            });
        }
    }
    s
}

/// On a triangle mesh whose hierarchy does not fit the node cache, with many rays in flight
/// (their memory requests, node-cache lines and units overlapping), `Lt` keeps `At`'s cycles:
/// a model that schedules each ray whole would queue a ray's memory requests behind every
/// request of the rays ahead of it, a later request before an earlier one.
#[test]
fn lt_keeps_ats_cycles_on_a_triangle_mesh_with_rays_in_flight() {
    let seed = 0x7A5E_4000;
    let mut rng = Rng::new(seed);
    let shapes = bumpy_sphere(40, 21);
    let rays: Vec<Ray> = (0..600)
        .map(|_| {
            let origin = DVec3::new(0.0, 0.0, -4.0) + rng.vec(0.5);
            let target = rng.vec(1.2);
            Ray::new(origin, (target - origin).normalize())
        })
        .collect();
    let bounds: Vec<f64> = (0..rays.len()).map(|_| rng.range(2.0, 5.0)).collect();
    // A quarter of the shipped node cache: 128 lines.
    let design = design_with(&[("node_cache_bytes = 32768", "node_cache_bytes = 8192")]).unwrap();
    let mut runs = Vec::new();
    for f in [Fidelity::Lt, Fidelity::At] {
        let mut a = accel(design, "q16.16", f, &shapes);
        let near = a.find_intersections(&rays).unwrap();
        let shadow = a.find_shadow_intersections(&rays, &bounds).unwrap();
        runs.push((near, shadow, a.stats()));
    }
    let ((ln, ls, lt), (an, ash, at)) = (&runs[0], &runs[1]);
    assert_eq!((ln, ls), (an, ash), "seed {seed:#x}: the same answers");
    let hits = an.iter().filter(|h| h.is_some()).count();
    let rate = at.node_cache_hit_rate.unwrap();
    println!(
        "{} triangles, {hits} hits, node cache hit rate {rate:.3}, DRAM bytes {}; cycles: lt {}, at {}",
        shapes.len(),
        at.dram_bytes,
        lt.cycles,
        at.cycles
    );
    assert!(
        hits > 200 && rate < 0.95,
        "seed {seed:#x}: memory must matter"
    );
    let err = (lt.cycles as f64 - at.cycles as f64).abs() / at.cycles as f64;
    assert!(
        err < 0.01,
        "seed {seed:#x}: lt {} cycles, at {}",
        lt.cycles,
        at.cycles
    );
}

fn design_with(replace: &[(&str, &str)]) -> Result<Design, modules::accel::DesignError> {
    let mut text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../designs/bvh.toml"))
            .unwrap();
    for (a, b) in replace {
        assert!(text.contains(a), "{a}");
        text = text.replace(a, b);
    }
    Design::parse("mine.toml", &text)
}

#[test]
fn a_shallow_stack_spills_and_changes_only_time() {
    let seed = 0x7A5E_2000;
    let mut rng = Rng::new(seed);
    let shapes = field(&mut rng, 400);
    let rays = rays(&mut rng, 300);
    let shallow = design_with(&[("stack_depth = 32 ", "stack_depth = 1 ")]).unwrap();
    let mut deep = accel(bvh(), "q16.16", Fidelity::At, &shapes);
    let mut spill = accel(shallow, "q16.16", Fidelity::At, &shapes);
    let a = deep.find_intersections(&rays).unwrap();
    let b = spill.find_intersections(&rays).unwrap();
    assert!(a.iter().zip(&b).all(|(a, b)| same(a, b)), "seed {seed:#x}");
    let (sd, ss) = (deep.stats(), spill.stats());
    let (td, ts) = (sd.traversal.unwrap(), ss.traversal.unwrap());
    assert_eq!(td.stack_spills, 0);
    assert!(ts.stack_spills > 0 && ts.max_stack > 1, "{ts:?}");
    assert!(ss.dram_bytes > sd.dram_bytes);
    assert!(ss.cycles > sd.cycles, "{} vs {}", ss.cycles, sd.cycles);
}

#[test]
fn more_ray_slots_hide_memory_latency() {
    let seed = 0x7A5E_3000;
    let mut rng = Rng::new(seed);
    let shapes = field(&mut rng, 1000);
    let rays = rays(&mut rng, 400);
    let one = design_with(&[("ray_slots = 64 ", "ray_slots = 1 ")]).unwrap();
    let mut a = accel(one, "q16.16", Fidelity::At, &shapes);
    let mut b = accel(bvh(), "q16.16", Fidelity::At, &shapes);
    a.find_intersections(&rays).unwrap();
    b.find_intersections(&rays).unwrap();
    let (sa, sb) = (a.stats(), b.stats());
    println!(
        "ns per ray: 1 slot {:?}, 32 slots {:?}",
        sa.ns_per_ray, sb.ns_per_ray
    );
    assert!(sb.ns_per_ray.unwrap() * 4.0 < sa.ns_per_ray.unwrap());
    assert_eq!(sa.intersection_tests, sb.intersection_tests);
}

#[test]
fn the_traversal_table_is_checked_with_line_and_column() {
    let e = design_with(&[("node_cache_bytes = 32768", "node_cache_bytes = 30000")]).unwrap_err();
    let m = e.to_string();
    assert!(
        m.starts_with("mine.toml:") && m.contains("traversal.node_cache_bytes"),
        "{m}"
    );
    assert!(e.line_column().is_some(), "{m}");
    let e = design_with(&[("preset = \"xupv5-ddr2\"", "preset = \"hbm\"")]).unwrap_err();
    assert!(e.to_string().contains("unknown memory `hbm`"), "{e}");
    let e = design_with(&[("ray_slots = 64 ", "ray_slots = 0 ")]).unwrap_err();
    assert!(
        e.to_string()
            .contains("traversal.ray_slots: 0 is out of range"),
        "{e}"
    );
    let e = design_with(&[("node_cache_ways = 4 ", "node_cache_wayz = 4 ")]).unwrap_err();
    assert!(e.to_string().contains("node_cache_wayz"), "{e}");
    // The shipped design reads back with its figures.
    let t = bvh().traversal.unwrap();
    assert_eq!(
        (t.ray_slots, t.stack_depth, t.node_cache_bytes),
        (64, 32, 32768)
    );
    assert_eq!(t.dram.peak_bytes_per_s(), 3.2e9);
}

#[test]
fn records_through_the_node_cache_change_memory_traffic_not_answers() {
    let seed = 0x7A5E_4000;
    let mut rng = Rng::new(seed);
    let shapes = field(&mut rng, 500);
    let rays = rays(&mut rng, 400);
    let direct = design_with(&[("cache_records = true ", "cache_records = false ")]).unwrap();
    let mut a = accel(bvh(), "q16.16", Fidelity::At, &shapes);
    let mut b = accel(direct, "q16.16", Fidelity::At, &shapes);
    let x = a.find_intersections(&rays).unwrap();
    let y = b.find_intersections(&rays).unwrap();
    assert!(x.iter().zip(&y).all(|(x, y)| same(x, y)), "seed {seed:#x}");
    let (sa, sb) = (a.stats(), b.stats());
    println!(
        "DRAM bytes: cached {}, direct {}",
        sa.dram_bytes, sb.dram_bytes
    );
    assert!(sa.dram_bytes * 2 < sb.dram_bytes, "seed {seed:#x}");
    assert_eq!(sa.box_tests, sb.box_tests);
}

/// The traversal unit's `At` and `Lt` cycles, answers and stats are the same in either of the
/// kernel's delta orders (`DeltaOrder`), on a seeded field with many rays in flight.
#[test]
fn traversal_cycles_do_not_depend_on_the_kernels_delta_order() {
    use tlm::DeltaOrder;
    for fidelity in [Fidelity::At, Fidelity::Lt] {
        let seed = 0x0DE1_7A00 + fidelity as u64;
        let mut rng = Rng::new(seed);
        let shapes = field(&mut rng, 300);
        let rays = rays(&mut rng, 400);
        let run = |delta_order| {
            let mut c = AccelConfig::new(bvh());
            c.format = FormatChoice::Exact("q16.16".parse::<Format>().unwrap());
            c.fidelity = fidelity;
            c.check_device = false;
            c.cache_capacity = c.cache_capacity.max(shapes.len());
            c.delta_order = delta_order;
            let mut a = Accelerator::elaborate(c, &shapes).unwrap();
            let hits = a.find_intersections(&rays).unwrap();
            (hits, a.stats())
        };
        let (as_made, reference) = (run(DeltaOrder::AsMade), run(DeltaOrder::Reference));
        assert_eq!(as_made.0, reference.0, "seed {seed:#x} {fidelity:?}");
        assert_eq!(as_made.1, reference.1, "seed {seed:#x} {fidelity:?}");
    }
}
