//! Triangles in every format and both algorithms: closed meshes hit through their shared
//! edges and vertices (robust never leaves a crack; textbook's cracks are counted and
//! reported), hard single cases against exact rational arithmetic (parallel, grazing, tiny,
//! huge, far from the origin), degenerate triangles, and the f64 datapath against the f64
//! reference.

use glam::DVec3;
use modules::datapath::{reference_with, Bounds, Counters, Datapath, Miss};
use modules::format::{coordinate_range, int_bits_needed_with_triangles, Format};
use modules::geom::{Ray, Shape};
use modules::Algorithm;

use crate::exact::{check, Verdict};
use crate::hard_cases::{case, scale, Case};
use crate::Rng;

fn tri(p1: DVec3, p2: DVec3, p3: DVec3) -> Shape {
    Shape::Triangle { p1, p2, p3 }
}

/// A closed mesh: its vertices and its triangles (indices, outward winding).
struct Mesh {
    name: &'static str,
    vertices: Vec<DVec3>,
    faces: Vec<[usize; 3]>,
}

impl Mesh {
    fn shapes(&self) -> Vec<Shape> {
        self.faces
            .iter()
            .map(|f| {
                tri(
                    self.vertices[f[0]],
                    self.vertices[f[1]],
                    self.vertices[f[2]],
                )
            })
            .collect()
    }

    fn centre(&self) -> DVec3 {
        self.vertices.iter().sum::<DVec3>() / self.vertices.len() as f64
    }

    /// Points the rays aim at: every vertex, every edge's midpoint and two points along it.
    fn aims(&self) -> Vec<DVec3> {
        let mut v = self.vertices.clone();
        let mut edges: Vec<(usize, usize)> = Vec::new();
        for f in &self.faces {
            for k in 0..3 {
                let (a, b) = (f[k].min(f[(k + 1) % 3]), f[k].max(f[(k + 1) % 3]));
                if !edges.contains(&(a, b)) {
                    edges.push((a, b));
                }
            }
        }
        for (a, b) in edges {
            let (p, q) = (self.vertices[a], self.vertices[b]);
            v.push((p + q) * 0.5);
            v.push(p + (q - p) * 0.25);
            v.push(p + (q - p) * 0.625);
        }
        v
    }
}

/// An octahedron of radius `r` at `c` (vertices ±r on each axis).
fn octahedron(c: DVec3, r: f64) -> Mesh {
    let v = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ]
    .map(|d| c + d * r);
    let mut faces = Vec::new();
    for (a, b) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
        faces.push([a, b, 4]);
        faces.push([b, a, 5]);
    }
    Mesh {
        name: "octahedron",
        vertices: v.to_vec(),
        faces,
    }
}

/// A cube of half-size `h` at `c`, two triangles per face (the diagonals alternate).
fn cube(c: DVec3, h: f64) -> Mesh {
    let vertices: Vec<DVec3> = (0..8)
        .map(|i| {
            let s = |b: usize| if i & b != 0 { h } else { -h };
            c + DVec3::new(s(1), s(2), s(4))
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut faces = Vec::new();
    for (k, q) in quads.iter().enumerate() {
        if k % 2 == 0 {
            faces.push([q[0], q[1], q[2]]);
            faces.push([q[0], q[2], q[3]]);
        } else {
            faces.push([q[0], q[1], q[3]]);
            faces.push([q[1], q[2], q[3]]);
        }
    }
    Mesh {
        name: "cube",
        vertices,
        faces,
    }
}

/// The meshes: unit-sized near the origin, larger, and far from the origin.
fn meshes() -> Vec<(String, Mesh)> {
    let mut v = Vec::new();
    for (c, r) in [
        (DVec3::new(0.0, 0.0, 0.0), 1.0),
        (DVec3::new(0.3, -0.2, 5.0), 2.5),
        (DVec3::new(1e3, -2e3, 3e3), 7.0),
        (DVec3::new(-3e5, 1e5, 2e5), 40.0),
    ] {
        for m in [octahedron(c, r), cube(c, r * 0.7)] {
            v.push((format!("{} r={r} at {c:?}", m.name), m));
        }
    }
    v
}

/// Rays through every aim point of `m`: from inside (near the centre) and from outside
/// (beyond the aim, along the line from an inner point through it), each entering the solid
/// or starting in it, so the exact ray meets the closed surface.
fn mesh_rays(m: &Mesh, rng: &mut Rng) -> Vec<Ray> {
    let c = m.centre();
    let size = (m.vertices[0] - c).length();
    let mut rays = Vec::new();
    for aim in m.aims() {
        let inner = c + rng.vec(size * 0.1);
        rays.push(Ray::new(inner, aim - inner));
        let outside = aim + (aim - inner).normalize() * size * 3.0;
        rays.push(Ray::new(outside, aim - outside));
    }
    rays
}

/// Rays aimed exactly at shared edges and vertices of closed meshes, every format and both
/// algorithms: `robust` hits one or more triangles of the mesh for every ray whose tests
/// counted no exception (watertight; a ray that overflowed the format is reported as
/// flagged); `textbook`'s rays that hit no triangle (cracks) are counted and reported.
#[test]
fn closed_meshes_leave_no_crack_with_robust() {
    let seed = 0x7E57_0001;
    let mut rng = Rng::new(seed);
    let meshes: Vec<(String, Mesh, Vec<Ray>)> = meshes()
        .into_iter()
        .map(|(n, m)| {
            let r = mesh_rays(&m, &mut rng);
            (n, m, r)
        })
        .collect();
    let rays: usize = meshes.iter().map(|(_, _, r)| r.len()).sum();
    let mut table = format!(
        "{rays} rays aimed exactly at the shared vertices and edges of {} closed meshes (octahedra \
         and cubes, unit-sized to 40 at up to 3e5 from the origin), from inside and from outside.\n\
         cracks: rays that hit no triangle although no exception was counted; flagged: rays \
         whose tests counted an exception (outside the format's range).\n\n\
         | format | algorithm | hit | cracks | flagged |\n|---|---|---:|---:|---:|\n",
        meshes.len()
    );
    let mut failures = Vec::new();
    for f in Format::all() {
        for alg in Algorithm::ALL {
            let dp = Datapath::new(f, alg);
            let (mut hit, mut cracks, mut flagged) = (0u32, 0u32, 0u32);
            for (name, m, rays) in &meshes {
                let shapes = m.shapes();
                for ray in rays {
                    let mut c = Counters::default();
                    let r = dp.load_ray(ray, &mut c);
                    let mut hits = 0;
                    let mut discarded = 0;
                    for s in &shapes {
                        let s = dp.load_shape(s, &mut c);
                        let out = dp.intersect_outcome(&r, &s, &mut c);
                        hits += usize::from(out.hit.is_some());
                        discarded += out.overflows_discarded;
                    }
                    if c.any() || discarded > 0 {
                        flagged += 1;
                    } else if hits == 0 {
                        cracks += 1;
                        if alg == Algorithm::Robust {
                            failures.push(format!("seed {seed:#x}: {f} robust: {name}: {ray:?}"));
                        }
                    } else {
                        hit += 1;
                    }
                }
            }
            table.push_str(&format!("| {f} | {alg} | {hit} | {cracks} | {flagged} |\n"));
        }
    }
    println!("{table}");
    assert!(
        failures.is_empty(),
        "{} cracks:\n{}",
        failures.len(),
        failures.join("\n")
    );
    crate::snapshot!("modules_triangle_cracks", &table);
}

/// Hard single cases (module docs), each in range for a format when the `auto` rule would
/// allow that format for it.
fn suite() -> Vec<Case> {
    let mut v = Vec::new();
    let (a, b, c) = (
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.5, -0.5, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    );
    let base = tri(a, b, c);
    let o = DVec3::new(0.1, 0.05, -5.0);
    v.push(case("central", Ray::new(o, DVec3::Z), base, 0.0));
    v.push(case("behind", Ray::new(o, -DVec3::Z), base, 0.0));
    // In the triangle's plane, and parallel above it.
    v.push(case(
        "in plane",
        Ray::new(DVec3::new(-3.0, 0.0, 0.0), DVec3::X),
        base,
        0.0,
    ));
    v.push(case(
        "parallel above",
        Ray::new(DVec3::new(-3.0, 0.0, 0.5), DVec3::X),
        base,
        0.0,
    ));
    // Grazing: nearly in the plane, toward the centre.
    for k in 1..=8 {
        let e = 10f64.powi(-k);
        let d = DVec3::new(1.0, 0.0, e);
        let start = DVec3::new(0.1, 0.0, 0.0) - d.normalize() * 5.0;
        v.push(case(
            format!("grazing 1e-{k}"),
            Ray::new(start, d),
            base,
            0.0,
        ));
    }
    // Near an edge (a to b), inside and outside by 1e-k of the size.
    let mid = (a + b) * 0.5;
    let inward = (c - mid).normalize();
    for k in 1..=7 {
        let e = 10f64.powi(-k);
        for (tag, s) in [("inside", e), ("outside", -e)] {
            let p = mid + inward * s;
            v.push(case(
                format!("edge {tag} 1e-{k}"),
                Ray::new(p - DVec3::new(0.3, 0.2, 4.0), DVec3::new(0.3, 0.2, 4.0)),
                base,
                0.0,
            ));
        }
    }
    // Tiny and huge triangles, hit at the centroid and missed beside them.
    for s in [1e-6, 1e-3, 1e2, 1e4, 1e6] {
        let t = tri(a * s, b * s, c * s + DVec3::new(0.0, 0.0, s * 0.1));
        let g = (a + b + c) * s / 3.0 + DVec3::new(0.0, 0.0, s * 0.1 / 3.0);
        let from = g + DVec3::new(0.2, 0.1, -3.0) * s;
        v.push(case(
            format!("size {s:e} hit"),
            Ray::new(from, g - from),
            t,
            0.0,
        ));
        let beside = g + DVec3::new(3.0, 0.0, 0.0) * s;
        v.push(case(
            format!("size {s:e} miss"),
            Ray::new(from, beside - from),
            t,
            0.0,
        ));
    }
    // Far from the origin: a unit triangle at distance 10 .. 1e6 along an oblique line.
    let dir = DVec3::new(0.3, -0.2, 1.0).normalize();
    for k in 1..=6 {
        let far = dir * 10f64.powi(k);
        let t = tri(far + a, far + b, far + c);
        let g = far + (a + b + c) / 3.0;
        v.push(case(
            format!("at {:e} from origin", far.length()),
            Ray::new(DVec3::ZERO, g),
            t,
            0.0,
        ));
        let o = far + DVec3::new(0.1, 0.0, -2.0);
        v.push(case(
            format!("near at {:e}", far.length()),
            Ray::new(o, g - o),
            t,
            0.0,
        ));
    }
    v
}

fn in_range(format: Format, alg: Algorithm, c: &Case, roots: &[f64]) -> bool {
    let Format::Fixed(ff) = format else {
        return true;
    };
    let mut r = coordinate_range(
        std::slice::from_ref(&c.shape),
        c.ray.origin.abs().max_element(),
    )
    .unwrap_or(f64::INFINITY);
    for t in roots {
        r = r.max(t.abs());
    }
    int_bits_needed_with_triangles(r, alg) <= ff.int_bits()
}

/// The hard cases against exact arithmetic under the stated bounds (`crate::exact::stated`),
/// every format and both algorithms: in range, decided as exact arithmetic decides (or within
/// the bounds of a boundary) with no exception; out of range, within the bounds or counted.
#[test]
fn triangle_hard_cases_within_stated_bounds() {
    let cases = suite();
    let mut failures = Vec::new();
    let mut table = format!(
        "{} triangle cases per format and algorithm; columns as in modules_hard_cases.\n\n\
         | format | algorithm | correct | ambiguous | flagged |\n|---|---|---:|---:|---:|\n",
        cases.len()
    );
    for f in Format::all() {
        for alg in Algorithm::ALL {
            let (mut correct, mut ambiguous, mut flagged) = (0u32, 0u32, 0u32);
            for c in &cases {
                let mut b = Bounds::for_format(f);
                b.t_min = c.t_min * scale(c);
                let (chk, verdict) = check(f, alg, &b, &c.ray, &c.shape);
                let ok_range = in_range(f, alg, c, &chk.exact.roots);
                let clean = chk.counters == Counters::default();
                match verdict {
                    Ok(Verdict::Correct) if !ok_range || clean => correct += 1,
                    Ok(Verdict::Ambiguous) if !ok_range || clean => ambiguous += 1,
                    Ok(_) => failures.push(format!(
                        "{}: {f} {alg}: in range but counted {:?}",
                        c.name, chk.counters
                    )),
                    Err(_) if !ok_range && (chk.counters.any() || chk.discarded > 0) => {
                        flagged += 1
                    }
                    Err(e) => failures.push(format!("{}: {e}", c.name)),
                }
            }
            table.push_str(&format!(
                "| {f} | {alg} | {correct} | {ambiguous} | {flagged} |\n"
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    crate::snapshot!("modules_triangle_hard_cases", &table);
}

/// POV-Ray's rule (`Shape::is_degenerate`): a zero-length normal. Such a triangle never hits,
/// in any format or algorithm, and a non-degenerate one of the same size does.
#[test]
fn degenerate_triangles_are_detected_and_never_hit() {
    let o = DVec3::new(0.2, 0.1, -4.0);
    let degenerate = [
        tri(DVec3::ZERO, DVec3::X, DVec3::X * 2.0),
        tri(DVec3::ZERO, DVec3::ZERO, DVec3::Y),
        tri(DVec3::Y, DVec3::Y, DVec3::Y),
        tri(
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::ZERO,
        ),
    ];
    let good = tri(
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::Y,
    );
    assert!(!good.is_degenerate());
    for s in &degenerate {
        assert!(s.is_degenerate(), "{s:?}");
    }
    for f in Format::all() {
        for alg in Algorithm::ALL {
            let dp = Datapath::new(f, alg);
            for s in &degenerate {
                let mut c = Counters::default();
                let ray = Ray::new(
                    o,
                    DVec3::new(0.0, 0.0, 1.0) + DVec3::new(-0.05, -0.1, 0.0) / 4.0,
                );
                let out = dp.test_outcome(&ray, s, &mut c);
                assert_eq!(out.hit, None, "{f} {alg} {s:?}");
                assert_eq!(out.miss.map(Miss::stage), Some(3), "{f} {alg} {s:?}");
            }
            let mut c = Counters::default();
            assert!(
                dp.test(&Ray::new(o, DVec3::Z), &good, &mut c).is_some(),
                "{f} {alg}"
            );
        }
    }
}

/// Where each test leaves the pipeline: robust decides a ray beside the triangle at s3 (edge
/// functions), textbook at s4 (after the depth, as POV-Ray tests it); a depth behind the ray
/// is decided at s4 by both; a ray parallel to the plane at s3 by both.
#[test]
fn triangle_misses_are_decided_where_the_stage_programs_say() {
    let t = tri(
        DVec3::new(-1.0, -1.0, 3.0),
        DVec3::new(1.0, -1.0, 3.0),
        DVec3::new(0.0, 1.0, 3.0),
    );
    for f in Format::all() {
        for alg in Algorithm::ALL {
            let dp = Datapath::new(f, alg);
            let mut c = Counters::default();
            let beside =
                dp.test_outcome(&Ray::new(DVec3::new(5.0, 0.0, 0.0), DVec3::Z), &t, &mut c);
            let want = match alg {
                Algorithm::Robust => Miss::OutsideEdges,
                Algorithm::Textbook => Miss::OutsideTriangle,
            };
            assert_eq!(beside.miss, Some(want), "{f} {alg}");
            let behind = dp.test_outcome(&Ray::new(DVec3::ZERO, -DVec3::Z), &t, &mut c);
            match alg {
                Algorithm::Textbook => assert_eq!(behind.miss, Some(Miss::DepthOutOfRange)),
                // Behind the ray the sheared triangle is still around the ray's line: the
                // edge signs agree and the depth decides.
                Algorithm::Robust => assert_eq!(behind.miss, Some(Miss::DepthOutOfRange)),
            }
            let parallel =
                dp.test_outcome(&Ray::new(DVec3::new(-3.0, 0.0, 3.0), DVec3::X), &t, &mut c);
            assert_eq!(parallel.miss.map(Miss::stage), Some(3), "{f} {alg}");
            let hit = dp.test_outcome(&Ray::new(DVec3::ZERO, DVec3::Z), &t, &mut c);
            assert_eq!(hit.hit.map(|h| h.t), Some(3.0), "{f} {alg}");
            assert!(!c.any(), "{f} {alg}: {c:?}");
        }
    }
}

/// The f64 datapath is bit-identical to the f64 reference on seeded random triangles and rays
/// (both algorithms), and rays from inside random closed tetrahedra through their shared edges
/// and vertices always hit with robust, in every format fine enough for the tetrahedron.
#[test]
fn f64_datapath_is_the_reference_and_random_shared_edges_are_watertight() {
    let seed = 0x7E57_0002;
    let mut rng = Rng::new(seed);
    let b = Bounds::for_format(Format::F64);
    let mut hits = 0;
    let mut shared = 0;
    for k in 0..3000 {
        let s = 10f64.powf(rng.range(-3.0, 4.0));
        let (p, q, r) = (rng.vec(s), rng.vec(s), rng.vec(s));
        let shape = tri(p, q, r);
        let from = rng.vec(3.0 * s);
        let aim = if k % 2 == 0 {
            (p + q + r) / 3.0 + rng.vec(s * 0.3)
        } else {
            p + (q - p) * rng.unit()
        };
        let ray = Ray::new(from, aim - from);
        for alg in Algorithm::ALL {
            let dp = Datapath::new(Format::F64, alg);
            let mut c = Counters::default();
            let got = dp.test(&ray, &shape, &mut c);
            let want = reference_with(&ray, &shape, alg, &b);
            assert_eq!(
                got, want,
                "seed {seed:#x}, case {k}, {alg}: {ray:?} {shape:?}"
            );
            hits += usize::from(got.is_some());
        }
        // A random closed tetrahedron (p, q, r, w), rays from its centroid toward random
        // points of its shared edges and its vertices: robust hits one or more of its faces
        // in every format whose resolution is fine for its size.
        let w = p + (q - p).cross(r - p).normalize_or_zero() * s * rng.range(0.5, 1.5);
        let v = [p, q, r, w];
        let faces = [tri(p, q, r), tri(p, w, q), tri(q, w, r), tri(r, w, p)];
        let g = (p + q + r + w) / 4.0;
        // The centroid's distance to each face's plane, against the size: skip thin ones.
        let clear = faces
            .iter()
            .map(|f| {
                let Shape::Triangle { p1, p2, p3 } = *f else {
                    unreachable!()
                };
                let n = (p2 - p1).cross(p3 - p1);
                if n.length() == 0.0 {
                    0.0
                } else {
                    (g - p1).dot(n).abs() / n.length()
                }
            })
            .fold(f64::INFINITY, f64::min);
        if clear < 0.05 * s {
            continue;
        }
        let (i, j) = (rng.below(4) as usize, rng.below(4) as usize);
        let aim = if i == j {
            v[i]
        } else {
            v[i] + (v[j] - v[i]) * rng.unit()
        };
        let ray = Ray::new(g, aim - g);
        let least_area = faces
            .iter()
            .map(|f| {
                let Shape::Triangle { p1, p2, p3 } = *f else {
                    unreachable!()
                };
                (p2 - p1).cross(p3 - p1).length()
            })
            .fold(f64::INFINITY, f64::min);
        for f in Format::all() {
            let res = match f {
                Format::Fixed(ff) => ff.resolution(),
                _ => 0.0,
            };
            if clear < 64.0 * res {
                continue;
            }
            let dp = Datapath::new(f, Algorithm::Robust);
            let mut c = Counters::default();
            let outs: Vec<_> = faces
                .iter()
                .map(|t| dp.test_outcome(&ray, t, &mut c))
                .collect();
            if c.any() {
                continue;
            }
            // Watertight: one face at least passes its edge tests.
            let through = outs
                .iter()
                .filter(|o| !matches!(o.miss, Some(Miss::OutsideEdges | Miss::Parallel)))
                .count();
            assert!(
                through > 0,
                "seed {seed:#x}, case {k}, {f}: a crack: {ray:?} {faces:?}"
            );
            // And hits it, unless fixed point truncates the edge functions (areas) to a few
            // units of the last place (robust's depth then divides rounding noise).
            if least_area >= 4096.0 * res {
                let hit = outs.iter().filter(|o| o.hit.is_some()).count();
                assert!(
                    hit > 0,
                    "seed {seed:#x}, case {k}, {f}: no hit: {ray:?} {faces:?}"
                );
            }
            shared += 1;
        }
    }
    assert!(shared > 10_000, "{shared}");
    assert!(hits > 1000, "{hits}");
}
