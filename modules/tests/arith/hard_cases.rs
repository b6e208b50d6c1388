//! Hard cases, each checked against exact rational arithmetic under the bounds of
//! [`crate::exact::stated`], for every format and both algorithms.
//!
//! A case is *in range* for a format when the `auto` rule would allow that format for it
//! (coordinate range and the exact depth, see `modules::format`): then the result must be
//! within the bounds and no exception may be counted. Out of range, the result must be within
//! the bounds or the overflow must have been counted: nothing fails silently.

use glam::DVec3;
use modules::datapath::{Bounds, Counters};
use modules::format::{coordinate_range, int_bits_needed, FixedFormat, Format};
use modules::geom::{Ray, Shape};
use modules::Algorithm;

use crate::exact::{check, exact, Verdict};
use crate::Rng;

pub struct Case {
    pub name: String,
    pub ray: Ray,
    pub shape: Shape,
    /// `t_min` as a fraction of the case's scale (shadow rays), else 0.
    pub t_min: f64,
}

pub fn case(name: impl Into<String>, ray: Ray, shape: Shape, t_min: f64) -> Case {
    Case {
        name: name.into(),
        ray,
        shape,
        t_min,
    }
}

fn sphere(c: DVec3, r: f64) -> Shape {
    Shape::Sphere {
        center: c,
        radius: r,
    }
}

pub fn suite() -> Vec<Case> {
    let mut v = Vec::new();
    let mut rng = Rng::new(0x5EED_0003);
    // Tangent and grazing rays (exactly tangent: perpendicular distance = r in rationals).
    for &r in &[1.0, 0.5, 3.0] {
        let s = sphere(DVec3::new(0.0, 0.0, 10.0), r);
        v.push(case(
            format!("tangent r={r}"),
            Ray::new(DVec3::new(r, 0.0, 0.0), DVec3::Z),
            s,
            0.0,
        ));
        for k in 1..=8 {
            let d = 10f64.powi(-k);
            for (tag, off) in [("in", r * (1.0 - d)), ("out", r * (1.0 + d))] {
                let ray = Ray::new(DVec3::new(0.0, off, 0.0), DVec3::Z);
                v.push(case(format!("grazing {tag} 1e-{k} r={r}"), ray, s, 0.0));
            }
        }
    }
    // Oblique grazing: the offset perpendicular to a non-axis direction.
    let c = DVec3::new(3.0, -2.0, 12.0);
    for k in 1..=6 {
        let d = rng.dir();
        let perp = d.cross(DVec3::new(0.3, 0.5, 0.8)).normalize();
        for f in [1.0 - 10f64.powi(-k), 1.0 + 10f64.powi(-k)] {
            let o = c + perp * (2.0 * f) - d * 15.0;
            v.push(case(
                format!("oblique grazing {f}"),
                Ray::new(o, d),
                sphere(c, 2.0),
                0.0,
            ));
        }
    }
    // Parallel and nearly parallel to a plane.
    let floor = Shape::Plane {
        normal: DVec3::Y,
        distance: -1.0,
    };
    v.push(case(
        "parallel",
        Ray::new(DVec3::ZERO, DVec3::X),
        floor,
        0.0,
    ));
    for k in 1..=9 {
        let d = DVec3::new(1.0, -(10f64.powi(-k)), 0.0);
        v.push(case(
            format!("nearly parallel 1e-{k}"),
            Ray::new(DVec3::ZERO, d),
            floor,
            0.0,
        ));
    }
    let n = DVec3::new(1.0, 2.0, 3.0).normalize();
    let tilted = Shape::Plane {
        normal: n,
        distance: 2.5,
    };
    v.push(case(
        "parallel oblique",
        Ray::new(DVec3::ZERO, n.cross(DVec3::X)),
        tilted,
        0.0,
    ));
    v.push(case(
        "toward oblique",
        Ray::new(DVec3::new(1.0, 1.0, -4.0), n),
        tilted,
        0.0,
    ));
    // Origins on the surface (shadow rays, t_min = 1e-3 of the scale) and inside.
    let (c, r) = (DVec3::new(1.0, 2.0, 3.0), 2.0);
    for i in 0..12 {
        let u = if i < 6 {
            [
                DVec3::X,
                DVec3::Y,
                DVec3::Z,
                -DVec3::X,
                -DVec3::Y,
                -DVec3::Z,
            ][i]
        } else {
            rng.dir()
        };
        let o = c + u * r;
        let out = (u + rng.dir() * 0.5).normalize();
        let out = if out.dot(u) > 0.1 { out } else { u };
        v.push(case(
            format!("shadow outward {i}"),
            Ray::new(o, out),
            sphere(c, r),
            1e-3,
        ));
        v.push(case(
            format!("shadow inward {i}"),
            Ray::new(o, -out),
            sphere(c, r),
            1e-3,
        ));
        v.push(case(
            format!("inside {i}"),
            Ray::new(c + u * (r * 0.5), rng.dir()),
            sphere(c, r),
            0.0,
        ));
    }
    v.push(case(
        "inside at centre",
        Ray::new(c, rng.dir()),
        sphere(c, r),
        0.0,
    ));
    let o = DVec3::new(0.25, -1.0, 7.0);
    v.push(case(
        "plane shadow away",
        Ray::new(o, DVec3::new(0.2, -1.0, 0.3)),
        floor,
        1e-3,
    ));
    v.push(case(
        "plane shadow toward",
        Ray::new(o, DVec3::new(0.2, 1.0, 0.3)),
        floor,
        1e-3,
    ));
    // A unit sphere at distances 10 .. 1e6, hit centrally, at half radius, near the rim, missed.
    for k in 1..=6 {
        let dist = 10f64.powi(k);
        let dir = DVec3::new(0.3, 0.2, 1.0).normalize();
        let c = dir * dist;
        let perp = dir.cross(DVec3::X).normalize();
        for f in [0.0, 0.5, 0.9, 1.1, 2.0] {
            let aim = (c + perp * f) - DVec3::ZERO;
            v.push(case(
                format!("unit sphere at {dist:e} offset {f}"),
                Ray::new(DVec3::ZERO, aim),
                sphere(c, 1.0),
                0.0,
            ));
        }
    }
    // Huge and tiny radii.
    for (dist, r) in [(1.0, 1e-6), (10.0, 1e-3), (2e6, 1e6), (3e3, 1e3)] {
        let c = DVec3::new(0.0, 0.0, dist + r);
        for f in [0.0, 0.7, 1.3] {
            let o = DVec3::new(r * f, 0.0, 0.0);
            v.push(case(
                format!("radius {r:e} offset {f}"),
                Ray::new(o, DVec3::Z),
                sphere(c, r),
                0.0,
            ));
        }
    }
    // Coordinates at the edge of each fixed format's range for robust: R = 1.25·edge and
    // 4.5·R just below 2^(I-3).
    for ff in FixedFormat::ALL {
        let edge = 0.7 * 2f64.powi(ff.int_bits() as i32 - 5);
        let c = DVec3::new(0.0, 0.0, edge);
        let o = DVec3::new(0.0, 0.3, -edge * 0.5);
        let r = edge * 0.25;
        v.push(case(
            format!("edge of {ff} hit"),
            Ray::new(o, c - o),
            sphere(c, r),
            0.0,
        ));
        let aim = c + DVec3::new(0.0, r * 1.5, 0.0);
        v.push(case(
            format!("edge of {ff} miss"),
            Ray::new(o, aim - o),
            sphere(c, r),
            0.0,
        ));
        let wall = Shape::Plane {
            normal: DVec3::new(0.0, 0.6, 0.8).normalize(),
            distance: edge,
        };
        v.push(case(
            format!("edge of {ff} plane"),
            Ray::new(o, DVec3::new(0.1, 0.7, 0.7)),
            wall,
            0.0,
        ));
    }
    v
}

pub fn in_range(format: Format, alg: Algorithm, c: &Case, roots: &[f64]) -> bool {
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
    int_bits_needed(r, alg) <= ff.int_bits()
}

pub fn scale(c: &Case) -> f64 {
    let s = match c.shape {
        Shape::Sphere { center, radius } => (c.ray.origin - center).length().max(radius),
        Shape::Plane { distance, .. } => c.ray.origin.abs().max_element().max(distance.abs()),
        Shape::Triangle { p1, .. } => (c.ray.origin - p1).length(),
    };
    s.max(1.0)
}

#[test]
fn hard_cases_within_stated_bounds() {
    let cases = suite();
    let mut failures = Vec::new();
    let (mut correct, mut ambiguous, mut flagged) = (0u32, 0u32, 0u32);
    let mut table = format!(
        "{} cases per format and algorithm. correct: decided as exact arithmetic decides, t within bound; \
         ambiguous: within the stated bounds of a boundary (either answer allowed, t within bound of a root); \
         flagged: outside the format's range, wrong, overflow counted (or counted apart: a depth beyond the format, discarded).\n\n\
         | format | algorithm | correct | ambiguous | flagged |\n|---|---|---:|---:|---:|\n",
        cases.len()
    );
    for f in Format::all() {
        for alg in Algorithm::ALL {
            let before = (correct, ambiguous, flagged);
            for c in &cases {
                let mut b = Bounds::for_format(f);
                b.t_min = c.t_min * scale(c);
                let (chk, verdict) = check(f, alg, &b, &c.ray, &c.shape);
                let ok_range = in_range(f, alg, c, &chk.exact.roots);
                match verdict {
                    Ok(Verdict::Correct) if !ok_range || chk.counters == Counters::default() => {
                        correct += 1
                    }
                    Ok(Verdict::Ambiguous) if !ok_range || chk.counters == Counters::default() => {
                        ambiguous += 1
                    }
                    Ok(_) => failures.push(format!(
                        "{}: {f} {alg}: in range but counted {:?}",
                        c.name, chk.counters
                    )),
                    Err(_) if !ok_range && (chk.counters.overflows > 0 || chk.discarded > 0) => {
                        flagged += 1
                    }
                    Err(e) => failures.push(format!("{}: {e}", c.name)),
                }
            }
            table.push_str(&format!(
                "| {f} | {alg} | {} | {} | {} |\n",
                correct - before.0,
                ambiguous - before.1,
                flagged - before.2
            ));
        }
    }
    println!("hard cases: {correct} correct, {ambiguous} ambiguous (within bounds of a boundary), {flagged} out of range and flagged");
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    crate::snapshot!("modules_hard_cases", &table);
}

/// Robust in f32 decides the unit sphere outright (not within a boundary's bounds) up to 1e5.
#[test]
fn robust_f32_decides_the_unit_sphere_far_away() {
    for c in suite().iter().filter(|c| c.name.starts_with("unit sphere")) {
        let (_, v) = check(
            Format::F32,
            Algorithm::Robust,
            &Bounds::for_format(Format::F32),
            &c.ray,
            &c.shape,
        );
        let far = c.name.contains("1e6");
        assert!(
            v == Ok(Verdict::Correct) || (far && v.is_ok()),
            "{}: {v:?}",
            c.name
        );
    }
}

/// At the edge of its range a fixed format holds robust within bounds with no exception;
/// textbook, whose `c = m·m − r²` exceeds the format there, counts the overflow.
#[test]
fn edge_of_range_robust_holds_textbook_flags() {
    let suite = suite();
    for ff in FixedFormat::ALL {
        let name = format!("edge of {ff} hit");
        let c = suite.iter().find(|c| c.name == name).expect("case exists");
        let f = Format::Fixed(ff);
        let (chk, v) = check(
            f,
            Algorithm::Robust,
            &Bounds::for_format(f),
            &c.ray,
            &c.shape,
        );
        assert!(
            v == Ok(Verdict::Correct) && chk.counters == Counters::default(),
            "{name}: {v:?} {:?}",
            chk.counters
        );
        let Shape::Sphere { center, radius } = c.shape else {
            unreachable!()
        };
        let m = c.ray.origin - center;
        let (chk, _) = check(
            f,
            Algorithm::Textbook,
            &Bounds::for_format(f),
            &c.ray,
            &c.shape,
        );
        if m.length_squared() - radius * radius > ff.max_value() {
            assert!(
                chk.counters.overflows > 0,
                "{name}: textbook should count an overflow"
            );
        }
    }
}

/// POV-Ray 3.7's depth tolerance (`spheres.cpp`: a root counts beyond `DEPTH_TOLERANCE`;
/// `planes.cpp`: a depth from it on), in every format and algorithm, against exact
/// arithmetic: a ray leaving a sphere from its surface misses (decided at s4), one entering
/// from the surface hits the far side, a ray from a plane's surface misses it. Axis-aligned
/// cases are exact in every format, so the answer must be exact; an oblique 3-4-5 case must
/// be as exact arithmetic decides within the stated bounds (robust exactly: `c = 0` there).
#[test]
fn surface_origins_follow_the_depth_tolerance() {
    use modules::datapath::{Miss, DEPTH_TOLERANCE};
    let exact_cases = [
        // (shape, origin, direction, far-side depth or None)
        (sphere(DVec3::ZERO, 1.0), DVec3::Z, DVec3::Z, None),
        (sphere(DVec3::ZERO, 1.0), -DVec3::Z, DVec3::Z, Some(2.0)),
        (
            sphere(DVec3::new(1.0, 2.0, 3.0), 2.0),
            DVec3::new(1.0, 2.0, 5.0),
            -DVec3::Z,
            Some(4.0),
        ),
        (
            sphere(DVec3::new(1.0, 2.0, 3.0), 2.0),
            DVec3::new(3.0, 2.0, 3.0),
            DVec3::X,
            None,
        ),
        (
            Shape::Plane {
                normal: DVec3::Y,
                distance: 1.0,
            },
            DVec3::Y,
            DVec3::new(0.0, 1.0, 0.0),
            None,
        ),
    ];
    for f in Format::all() {
        let b = Bounds::for_format(f);
        assert_eq!(b.t_min, DEPTH_TOLERANCE);
        for alg in Algorithm::ALL {
            let dp = modules::datapath::Datapath::new(f, alg);
            for &(shape, o, d, far) in &exact_cases {
                let ray = Ray::new(o, d);
                let mut c = Counters::default();
                let out = dp.test_outcome(&ray, &shape, &mut c);
                assert_eq!(out.hit.map(|h| h.t), far, "{f} {alg} {ray:?} {shape:?}");
                if far.is_none() {
                    assert_eq!(out.miss, Some(Miss::DepthOutOfRange), "{f} {alg} {ray:?}");
                }
                assert!(!c.any(), "{f} {alg}: {c:?}");
                assert_eq!(exact(&ray, &shape, &b).hit, far, "exact {ray:?} {shape:?}");
            }
            // Oblique: (3, 4, 0) on a sphere of radius 5 at the origin, leaving and entering.
            let s = sphere(DVec3::ZERO, 5.0);
            let o = DVec3::new(3.0, 4.0, 0.0);
            for (dir, far) in [(o / 5.0, None), (-o / 5.0, Some(10.0))] {
                let ray = Ray::new(o, dir);
                let (chk, verdict) = check(f, alg, &b, &ray, &s);
                assert!(verdict.is_ok(), "{f} {alg}: {verdict:?}");
                assert_eq!(
                    chk.exact.hit.map(|t| (t - 10.0).abs() < 1e-9),
                    far.map(|_| true)
                );
                if alg == Algorithm::Robust {
                    let got = dp.test(&ray, &s, &mut Counters::default()).map(|h| h.t);
                    assert_eq!(got.is_some(), far.is_some(), "{f} robust {ray:?}: {got:?}");
                }
            }
        }
    }
}
