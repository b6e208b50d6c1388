use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use super::*;
use crate::arith::format::{FixedFormat, Format};
use crate::datapath::Datapath;

fn random_unit(rng: &mut Pcg64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l < 1.0 {
            return v / l;
        }
    }
}

/// Every uniform fixed format, both algorithms, seeded random rays and shapes (near and
/// far, some overflowing the narrow formats): the same hits, misses and counter totals as
/// the uniform datapath.
#[test]
fn uniform_is_the_uniform_datapath() {
    let seed = 0x7u64;
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut with_exceptions = 0;
    let mut hits = 0;
    for ff in FixedFormat::ALL {
        for alg in Algorithm::ALL {
            let dp = Datapath::new(Format::Fixed(ff), alg);
            let mx = MixedDatapath::new(SignalFormats::uniform(ff), alg);
            for i in 0..400 {
                let scale: f64 = [1.0, 30.0, 300.0, 5000.0][i % 4];
                let ray = Ray::new(
                    DVec3::new(
                        rng.random_range(-scale..scale),
                        rng.random_range(-scale..scale),
                        rng.random_range(-scale..scale),
                    ),
                    random_unit(&mut rng),
                );
                let shape = if rng.random_bool(0.5) {
                    let aim = ray.origin + ray.dir * rng.random_range(0.0..scale * 2.0);
                    Shape::Sphere {
                        center: aim
                            + DVec3::new(
                                rng.random_range(-1.0..1.0),
                                rng.random_range(-1.0..1.0),
                                rng.random_range(-1.0..1.0),
                            ),
                        radius: rng.random_range(0.1..scale.max(2.0)),
                    }
                } else {
                    Shape::Plane {
                        normal: random_unit(&mut rng),
                        distance: rng.random_range(-scale..scale),
                    }
                };
                let mut c = Counters::default();
                let want = dp.test_outcome(&ray, &shape, &mut c);
                let mut g = SignalCounters::default();
                let (r, s) = (mx.load_ray(&ray, &mut g), mx.load_shape(&shape, &mut g));
                let got = mx.intersect_outcome(&r, &s, &mut g);
                with_exceptions += usize::from(c.any());
                hits += usize::from(want.hit.is_some());
                assert_eq!(
                    (got, g.total()),
                    (want, c),
                    "seed {seed:#x}, {ff} {alg}, case {i}: {ray:?} {shape:?}"
                );
            }
        }
    }
    // The cases reach both hits and counted exceptions.
    assert!(
        with_exceptions > 100 && hits > 1000,
        "{with_exceptions} {hits}"
    );
}

/// A random triangle test at `scale` (seeded): the ray aims at a vertex, an edge's
/// midpoint, a point inside or beside the triangle; some directions are axis-aligned or tie
/// two components (the watertight test's axis choice), some triangles are degenerate or
/// contain the ray's direction (parallel), some are far beyond the narrow formats.
fn random_triangle_case(rng: &mut Pcg64, scale: f64) -> (Ray, Shape) {
    let origin = DVec3::new(
        rng.random_range(-scale..scale),
        rng.random_range(-scale..scale),
        rng.random_range(-scale..scale),
    );
    let centre = origin + random_unit(rng) * rng.random_range(0.5..4.0 * scale.max(1.0));
    let size = rng.random_range(0.01..2.0) * scale.max(1.0);
    let mut p = [0; 3].map(|_| centre + random_unit(rng) * size);
    match rng.random_range(0..8u32) {
        // Degenerate: collinear vertices.
        0 => p[2] = p[0] + (p[1] - p[0]) * rng.random_range(-1.0..2.0),
        // Axis-aligned.
        1 => {
            let a = rng.random_range(0..3usize);
            for v in &mut p {
                v[a] = centre[a];
            }
        }
        _ => {}
    }
    let aim = match rng.random_range(0..6u32) {
        0 => p[rng.random_range(0..3usize)],
        1 => (p[0] + p[1]) * 0.5,
        2 => (p[1] + p[2]) * 0.5,
        3 => p[0] + (p[1] - p[0]) * rng.random_range(0.0..1.0) + (p[2] - p[0]) * 0.1,
        _ => {
            let (u, v) = (rng.random_range(-0.2..1.0), rng.random_range(-0.2..1.0));
            p[0] + (p[1] - p[0]) * u + (p[2] - p[0]) * v * (1.0 - u)
        }
    };
    let dir = match rng.random_range(0..8u32) {
        // Axis-aligned, or two components tied.
        0 => [DVec3::X, DVec3::Y, DVec3::Z, -DVec3::Z][rng.random_range(0..4usize)],
        1 => DVec3::new(1.0, 1.0, 0.0).normalize(),
        2 => DVec3::new(-1.0, 1.0, 1.0).normalize(),
        // In the triangle's plane (parallel).
        3 => {
            let e = p[1] - p[0];
            if e.length() > 0.0 {
                e.normalize()
            } else {
                DVec3::Z
            }
        }
        _ => {
            let v = aim - origin;
            if v.length() > 0.0 {
                v.normalize()
            } else {
                DVec3::Z
            }
        }
    };
    let origin = if rng.random_range(0..8u32) == 0 {
        // Aimed along the direction: the ray through `aim` exactly.
        aim - dir * rng.random_range(0.5..2.0 * scale.max(1.0))
    } else {
        origin
    };
    (
        Ray::new(origin, dir),
        Shape::Triangle {
            p1: p[0],
            p2: p[1],
            p3: p[2],
        },
    )
}

/// Triangles, every uniform fixed format, both algorithms (POV-Ray 3.7's test and the
/// watertight one), seeded random rays with the hard cases of [`random_triangle_case`]:
/// the same hits, misses and counter totals as the uniform datapath.
#[test]
fn uniform_triangles_are_the_uniform_datapath() {
    let seed = 0x7417u64;
    let mut rng = Pcg64::seed_from_u64(seed);
    let (mut with_exceptions, mut hits) = (0, 0);
    let mut misses = std::collections::BTreeMap::new();
    for ff in FixedFormat::ALL {
        for alg in Algorithm::ALL {
            let dp = Datapath::new(Format::Fixed(ff), alg);
            let mx = MixedDatapath::new(SignalFormats::uniform(ff), alg);
            for i in 0..300 {
                let scale: f64 = [1.0, 30.0, 300.0, 5000.0][i % 4];
                let (ray, shape) = random_triangle_case(&mut rng, scale);
                let mut c = Counters::default();
                let want = dp.test_outcome(&ray, &shape, &mut c);
                let mut g = SignalCounters::default();
                let (r, s) = (mx.load_ray(&ray, &mut g), mx.load_shape(&shape, &mut g));
                let got = mx.intersect_outcome(&r, &s, &mut g);
                with_exceptions += usize::from(c.any());
                hits += usize::from(want.hit.is_some());
                *misses.entry(format!("{:?}", want.miss)).or_insert(0) += 1;
                assert_eq!(
                    (got, g.total()),
                    (want, c),
                    "seed {seed:#x}, {ff} {alg}, case {i}: {ray:?} {shape:?}"
                );
                assert_eq!(s.to_host(), dp.load_shape(&shape, &mut c).to_host());
            }
        }
    }
    // The cases reach hits, counted exceptions and every way to miss.
    assert!(
        with_exceptions > 100 && hits > 1000 && misses.len() >= 5,
        "{with_exceptions} {hits} {misses:?}"
    );
}

/// Seeded random word lengths (1 to 64 bits) and random rays and shapes at any scale:
/// never a panic, every hit's depth and point finite and within `t`'s and `point`'s
/// ranges.
#[test]
fn random_word_lengths_are_safe() {
    use crate::arith::signals::SignalFormat;
    let seed = 0x51u64;
    let mut rng = Pcg64::seed_from_u64(seed);
    for case in 0..300 {
        let f = SignalFormats::from_array(Signal::ALL.map(|_| {
            let i = rng.random_range(1..=40u32);
            let frac = rng.random_range(0..=64 - i);
            SignalFormat::new(i, frac).unwrap()
        }));
        let alg = Algorithm::ALL[case % 2];
        let mx = MixedDatapath::new(f, alg);
        let scale = [1e-3, 1.0, 1e3, 1e9][case % 4];
        let ray = Ray::new(
            DVec3::new(
                rng.random_range(-scale..scale),
                rng.random_range(-scale..scale),
                rng.random_range(-scale..scale),
            ),
            random_unit(&mut rng),
        );
        let shape = if case % 5 == 4 {
            random_triangle_case(&mut rng, scale).1
        } else if case % 3 == 0 {
            Shape::Plane {
                normal: random_unit(&mut rng),
                distance: rng.random_range(-scale..scale),
            }
        } else {
            Shape::Sphere {
                center: ray.origin + ray.dir * rng.random_range(0.0..2.0 * scale),
                radius: rng.random_range(0.0..scale),
            }
        };
        let mut g = SignalCounters::default();
        let (r, s) = (mx.load_ray(&ray, &mut g), mx.load_shape(&shape, &mut g));
        if let Some(h) = mx.intersect(&r, &s, &mut g) {
            let lim = |s: Signal| (2f64).powi(f.get(s).int_bits() as i32 - 1);
            assert!(
                h.t.is_finite() && h.t.abs() <= lim(Signal::T),
                "seed {seed:#x}, case {case}: {f:?} {h:?}"
            );
            assert!(
                h.point.abs().max_element() <= lim(Signal::Point),
                "seed {seed:#x}, case {case}: {f:?} {h:?}"
            );
        }
    }
}

#[test]
fn narrow_groups_count_where_they_saturate() {
    let mut f = SignalFormats::uniform(FixedFormat::Q16_16);
    f.set(
        Signal::M,
        crate::arith::signals::SignalFormat::new(4, 12).unwrap(),
    );
    let mx = MixedDatapath::new(f, Algorithm::Robust);
    let mut g = SignalCounters::default();
    let ray = mx.load_ray(&Ray::new(DVec3::ZERO, DVec3::Z), &mut g);
    let near = mx.load_shape(
        &Shape::Sphere {
            center: DVec3::new(0.0, 0.0, 5.0),
            radius: 1.0,
        },
        &mut g,
    );
    assert_eq!(mx.intersect(&ray, &near, &mut g).unwrap().t, 4.0);
    assert_eq!(g.total(), Counters::default());
    // m = -20 does not fit q4.12 ([-8, 8)): counted in `m`, nowhere else.
    let far = mx.load_shape(
        &Shape::Sphere {
            center: DVec3::new(0.0, 0.0, 20.0),
            radius: 1.0,
        },
        &mut g,
    );
    let _ = mx.intersect(&ray, &far, &mut g);
    assert_eq!(g.get(Signal::M).overflows, 1);
    assert_eq!(g.total().overflows, 1);
}

/// The slab test, every uniform fixed format: a per-signal unit with every group in that
/// format loads the same rays and boxes (the same words, reciprocals and counts) and gives
/// the same answers and counter totals as the uniform unit, over seeded random rays and
/// boxes with the hard cases (parallel axes, a bound on the origin, reciprocals beyond the
/// format, boxes beyond it, NaN and infinite bounds).
#[test]
fn uniform_slab_is_the_uniform_slab() {
    use crate::bvh::Aabb;
    use crate::datapath::slab::{SlabCounts, SlabUnit};
    let seed = 0x51ab_u64;
    let mut rng = Pcg64::seed_from_u64(seed);
    let (mut hits, mut with_exceptions) = (0, 0);
    for ff in FixedFormat::ALL {
        let t_min = [0.0, crate::datapath::DEPTH_TOLERANCE][ff.frac_bits() as usize % 2];
        let uni = SlabUnit::with_t_range(Format::Fixed(ff), t_min, f64::INFINITY);
        let per = SlabUnit::per_signal(SignalFormats::uniform(ff), t_min, f64::INFINITY);
        assert_eq!(uni.t_range(), per.t_range(), "{ff}");
        for i in 0..200 {
            let scale: f64 = [1.0, 30.0, 300.0, 5000.0][i % 4];
            let origin = DVec3::new(
                rng.random_range(-scale..scale),
                rng.random_range(-scale..scale),
                rng.random_range(-scale..scale),
            );
            let mut dir = random_unit(&mut rng);
            match i % 7 {
                0 => dir[i % 3] = 0.0,
                1 => dir[(i + 1) % 3] = 1e-9,
                2 => dir[i % 3] = 2e-3,
                _ => {}
            }
            let ray = Ray { origin, dir };
            let (mut cu, mut cp) = (Counters::default(), Counters::default());
            let (mut nu, mut np) = (SlabCounts::default(), SlabCounts::default());
            let ru = uni.load_ray(&ray, &mut cu, &mut nu);
            let rp = per.load_ray(&ray, &mut cp, &mut np);
            assert_eq!((cp, np), (cu, nu), "seed {seed:#x} {ff} case {i}: {ray:?}");
            assert_eq!(rp.to_host(), ru.to_host(), "seed {seed:#x} {ff} case {i}");
            assert_eq!(
                rp.inv_to_host(),
                ru.inv_to_host(),
                "seed {seed:#x} {ff} case {i}"
            );
            assert_eq!(rp.parallel(), ru.parallel());
            for b in 0..4 {
                let centre = origin + dir * rng.random_range(-scale..3.0 * scale);
                let half = DVec3::new(
                    rng.random_range(0.0..scale),
                    rng.random_range(0.0..scale),
                    rng.random_range(0.0..scale),
                );
                let mut bx = Aabb {
                    min: (centre - half).to_array(),
                    max: (centre + half).to_array(),
                };
                match (i + b) % 9 {
                    0 => bx.min[b % 3] = origin[b % 3],
                    1 => bx.max[b % 3] = origin[b % 3],
                    2 => bx.max[b % 3] = 1e12,
                    3 => bx.min[b % 3] = f64::NEG_INFINITY,
                    4 if b == 3 => bx.max[0] = f64::NAN,
                    _ => {}
                }
                let bu = uni.load_box(&bx, &mut cu);
                let bp = per.load_box(&bx, &mut cp);
                assert_eq!(cp, cu, "seed {seed:#x} {ff} case {i} box {b}: {bx:?}");
                let (hu, hp) = (bu.to_host(), bp.to_host());
                assert_eq!(
                    format!("{hp:?}"),
                    format!("{hu:?}"),
                    "seed {seed:#x} {ff} case {i} box {b}"
                );
                let tu = uni.test(&ru, &bu, &mut cu, &mut nu);
                let tp = per.test(&rp, &bp, &mut cp, &mut np);
                assert_eq!(
                    (tp, cp, np),
                    (tu, cu, nu),
                    "seed {seed:#x} {ff} case {i} box {b}: {ray:?} {bx:?}"
                );
                hits += usize::from(tu.is_some());
            }
            with_exceptions += usize::from(cu.any());
        }
    }
    assert!(
        hits > 500 && with_exceptions > 100,
        "{hits} {with_exceptions}"
    );
    // A ray of one unit on a box of another is invalid, a miss.
    let other = SlabUnit::new(Format::Fixed(FixedFormat::Q16_16));
    let per = SlabUnit::per_signal(SignalFormats::uniform(FixedFormat::Q16_16), 0.0, 1e9);
    let (mut c, mut n) = (Counters::default(), SlabCounts::default());
    let r = other.load_ray(&Ray::new(DVec3::ZERO, DVec3::X), &mut c, &mut n);
    let bx = per.load_box(
        &Aabb {
            min: [1.0, -1.0, -1.0],
            max: [2.0, 1.0, 1.0],
        },
        &mut c,
    );
    assert_eq!(per.test(&r, &bx, &mut c, &mut n), None);
    assert_eq!(c.invalid, 1);
}

/// The camera unit, every uniform fixed format: a per-signal datapath with every group in
/// that format generates the same rays with the same counts, over seeded random cameras and
/// image sizes (some beyond the narrow formats' integer range).
#[test]
fn uniform_camera_is_the_uniform_camera() {
    use crate::geom::Camera;
    let seed = 0xca3e_u64;
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut with_exceptions = 0;
    for ff in FixedFormat::ALL {
        for case in 0..8 {
            let scale = [1.0, 10.0, 100.0][case % 3];
            let cam = Camera {
                location: DVec3::new(
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                ),
                direction: random_unit(&mut rng) * rng.random_range(0.5..2.0),
                right: DVec3::new(rng.random_range(0.5..1.5), 0.0, rng.random_range(-0.2..0.2)),
                up: DVec3::new(0.0, rng.random_range(0.5..1.5), rng.random_range(-0.2..0.2)),
                width: [8, 200, 640, 5000][case % 4],
                height: [6, 3, 300, 2][case % 4],
            };
            let dp = Datapath::new(Format::Fixed(ff), Algorithm::Robust);
            let mx = Datapath::per_signal(SignalFormats::uniform(ff), Algorithm::Robust);
            let (mut cu, mut cp) = (Counters::default(), Counters::default());
            let (ku, kp) = (dp.load_camera(&cam, &mut cu), mx.load_camera(&cam, &mut cp));
            assert_eq!(cp, cu, "seed {seed:#x} {ff} case {case}");
            let rows = [0, cam.height / 2, cam.height - 1];
            for j in rows {
                let (yu, yp) = (
                    dp.camera_row(&ku, j, &mut cu),
                    mx.camera_row(&kp, j, &mut cp),
                );
                assert_eq!(
                    (yp, cp),
                    (yu, cu),
                    "seed {seed:#x} {ff} case {case} row {j}"
                );
                for i in (0..cam.width).step_by(1 + cam.width as usize / 40) {
                    let ru = dp.camera_ray(&ku, yu, i, &mut cu);
                    let rp = mx.camera_ray(&kp, yp, i, &mut cp);
                    assert_eq!(
                        (rp.to_host(), cp),
                        (ru.to_host(), cu),
                        "seed {seed:#x} {ff} case {case} pixel ({i}, {j})"
                    );
                }
            }
            with_exceptions += usize::from(cu.any());
        }
    }
    assert!(with_exceptions > 5, "{with_exceptions}");
}

#[test]
fn a_parallel_tolerance_keeps_the_per_signal_formats() {
    use crate::arith::signals::TunedFormat;
    // A plane almost parallel to the ray (|N·D| about 1e-3), hit at t = 10 under the default
    // tolerance (4·2^-16 in q16.16) and parallel under 1e-2.
    let ray = Ray::new(DVec3::ZERO, DVec3::X);
    let normal = DVec3::new(1e-3, 1.0, 0.0).normalize();
    let plane = Shape::Plane {
        normal,
        distance: 0.01 * normal.y,
    };
    let ff = FixedFormat::ALL
        .into_iter()
        .find(|f| f.to_string() == "q16.16")
        .expect("q16.16");
    let mut outcomes = Vec::new();
    for tolerance in [None, Some(1e-2)] {
        let uniform = Datapath::new(Format::Fixed(ff), Algorithm::Robust);
        let signals = Datapath::of(
            TunedFormat::Signals(SignalFormats::uniform(ff)),
            Algorithm::Robust,
        );
        let (uniform, signals) = match tolerance {
            Some(t) => (
                uniform.with_parallel_tolerance(t),
                signals.with_parallel_tolerance(t),
            ),
            None => (uniform, signals),
        };
        assert!(
            signals.mixed().is_some(),
            "the per-signal formats were dropped"
        );
        let (mut a, mut b) = (Counters::default(), Counters::default());
        let want = uniform.test_outcome(&ray, &plane, &mut a);
        let got = signals.test_outcome(&ray, &plane, &mut b);
        assert_eq!((got, b), (want, a), "tolerance {tolerance:?}");
        outcomes.push(want.hit.is_some());
    }
    assert_eq!(outcomes, [true, false], "the tolerance decides the case");
}
