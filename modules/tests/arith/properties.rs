//! Property tests against the f64 reference (`modules::datapath::reference`), with
//! log-uniform adversarial magnitudes: a third of the scales at each end of the format's
//! range. Seeded (ChaCha); the seed is printed on failure.
//!
//! - The f64 datapath is bit-identical to the glam reference.
//! - Every other format agrees with the reference's hit/miss unless the case is within the
//!   stated bounds of a decision boundary (`crate::exact::stated`, the margin measured by the
//!   reference in f64), and a hit's `t` is within the stated bound of the reference's.

use glam::DVec3;
use modules::datapath::{reference_with, Bounds, Counters, Datapath};
use modules::format::{coordinate_range, int_bits_needed, Format};
use modules::geom::{Ray, Shape};
use modules::Algorithm;
use proptest::prelude::*;

use crate::exact::{stated, Exact};
use crate::units_bit_true::runner;

fn unit_vec() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("non-degenerate", |(x, y, z)| x * x + y * y + z * z > 1e-4)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z).normalize())
}

/// log2 of the scale: a third at each end of [lo, hi], a third uniform between.
fn log_scale(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![Just(lo), Just(hi), lo..hi]
}

#[derive(Clone, Debug)]
struct Test {
    ray: Ray,
    shape: Shape,
}

fn test_case(lo: f64, hi: f64) -> impl Strategy<Value = Test> {
    (
        log_scale(lo, hi),
        -12.0f64..0.0,
        0.0f64..3.0,
        unit_vec(),
        unit_vec(),
        unit_vec(),
        0.0f64..2.0,
        0u8..4,
    )
        .prop_map(|(ls, lr, k, u, v, w, off, kind)| {
            let s = ls.exp2();
            let r = s * lr.exp2();
            let origin = u * (s * 0.5);
            let center = origin + v * (s * k);
            match kind {
                // Aimed near the sphere's rim (grazing is likely), or anywhere.
                0 | 1 => {
                    let aim = center + w * (r * off);
                    let dir = if aim == origin { w } else { aim - origin };
                    Test {
                        ray: Ray::new(origin, dir),
                        shape: Shape::Sphere { center, radius: r },
                    }
                }
                2 => Test {
                    ray: Ray::new(origin, w),
                    shape: Shape::Sphere { center, radius: r },
                },
                _ => Test {
                    ray: Ray::new(origin, w),
                    shape: Shape::Plane {
                        normal: v,
                        distance: s * (k - 1.5),
                    },
                },
            }
        })
}

/// The reference's answer in the shape of the exact one (margin measured in f64).
fn reference_exact(t: &Test, alg: Algorithm, b: &Bounds) -> Exact {
    let hit = reference_with(&t.ray, &t.shape, alg, b).map(|h| h.t);
    match t.shape {
        Shape::Sphere { center, radius } => {
            let m = t.ray.origin - center;
            let bb = m.dot(t.ray.dir);
            let v = m - bb * t.ray.dir;
            let margin = radius * radius - v.dot(v);
            let s = margin.max(0.0).sqrt();
            Exact {
                hit,
                roots: vec![-bb - s, -bb + s],
                margin,
            }
        }
        Shape::Plane { normal, distance } => {
            let den = normal.dot(t.ray.dir);
            Exact {
                hit,
                roots: vec![(distance - normal.dot(t.ray.origin)) / den],
                margin: den.abs(),
            }
        }
        Shape::Triangle { .. } => unreachable!("the generator makes no triangles"),
    }
}

fn agrees(format: Format, alg: Algorithm, t: &Test) -> Result<(), String> {
    let b = Bounds::for_format(format);
    let mut c = Counters::default();
    let got = Datapath::new(format, alg).test(&t.ray, &t.shape, &mut c);
    let want = reference_exact(t, alg, &b);
    let st = stated(format, alg, &t.ray, &t.shape, &want);
    let near_boundary = match t.shape {
        Shape::Sphere { .. } => want.margin.abs() <= st.margin_bound,
        Shape::Plane { .. } => (want.margin - b.parallel_tolerance).abs() <= st.margin_bound,
        Shape::Triangle { .. } => unreachable!("the generator makes no triangles"),
    };
    let near_end = want.roots.iter().any(|r| r.abs() <= st.t_bound);
    if c.any() {
        return Err(format!("exceptions counted in range: {c:?}"));
    }
    match (got, want.hit) {
        (Some(g), Some(w)) if (g.t - w).abs() <= st.t_bound => Ok(()),
        (Some(g), _) if near_boundary || near_end => {
            let slack = st.t_bound + st.margin_bound.sqrt();
            if want.roots.iter().any(|r| (g.t - r).abs() <= slack) {
                Ok(())
            } else {
                Err(format!("hit at {} far from {:?}", g.t, want.roots))
            }
        }
        (None, _) if near_boundary || near_end => Ok(()),
        (None, None) => Ok(()),
        (g, w) => Err(format!(
            "got {:?}, reference {w:?} (margin {:e}, bound {:e}, t bound {:e})",
            g.map(|h| h.t),
            want.margin,
            st.margin_bound,
            st.t_bound
        )),
    }
}

#[test]
fn f64_datapath_is_bit_identical_to_reference() {
    let seed = 0xF64_0001;
    runner(seed, 3000)
        .run(&test_case(-40.0, 40.0), |t| {
            for alg in Algorithm::ALL {
                let mut c = Counters::default();
                let got = Datapath::new(Format::F64, alg).test(&t.ray, &t.shape, &mut c);
                let want = reference_with(&t.ray, &t.shape, alg, &Bounds::for_format(Format::F64));
                prop_assert_eq!(got, want, "{}", alg);
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("seed {seed:#x}: {e}"));
}

/// Log2 of the largest scale whose scene stays in range for `format` and `alg` (the auto
/// rule; the test scene's range is at most 4.5 times its scale).
fn max_log_scale(format: Format, alg: Algorithm) -> f64 {
    match format {
        Format::F64 => 100.0,
        Format::F32 => match alg {
            Algorithm::Textbook => 50.0,
            Algorithm::Robust => 60.0,
        },
        Format::Fixed(ff) => {
            let mut ls = ff.int_bits() as f64;
            while int_bits_needed(4.5 * ls.exp2(), alg) > ff.int_bits() {
                ls -= 0.25;
            }
            ls
        }
    }
}

#[test]
fn formats_agree_with_reference_within_bounds() {
    for (i, f) in Format::all().filter(|f| *f != Format::F64).enumerate() {
        for alg in Algorithm::ALL {
            let seed = 0xA9EE_0000 + (i as u64) * 2 + alg as u64;
            let hi = max_log_scale(f, alg);
            let lo = match f {
                Format::Fixed(ff) => -(ff.frac_bits() as f64) / 2.0,
                _ => -30.0,
            };
            let (cases, hits) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
            runner(seed, 400)
                .run(&test_case(lo, hi), |t| {
                    let mut r = coordinate_range(
                        std::slice::from_ref(&t.shape),
                        t.ray.origin.abs().max_element(),
                    )
                    .unwrap();
                    for root in reference_exact(&t, alg, &Bounds::for_format(Format::F64)).roots {
                        r = r.max(root.abs());
                    }
                    let in_range = match f {
                        Format::Fixed(ff) => int_bits_needed(r, alg) <= ff.int_bits(),
                        _ => true,
                    };
                    prop_assume!(in_range);
                    cases.set(cases.get() + 1);
                    let b = Bounds::for_format(Format::F64);
                    hits.set(
                        hits.get() + reference_with(&t.ray, &t.shape, alg, &b).is_some() as u32,
                    );
                    agrees(f, alg, &t).map_err(TestCaseError::fail)
                })
                .unwrap_or_else(|e| panic!("{f} {alg} seed {seed:#x}: {e}"));
            println!(
                "{f} {alg}: {} cases, {} hits (log2 scale {lo}..{hi})",
                cases.get(),
                hits.get()
            );
            assert!(
                hits.get() * 5 > cases.get(),
                "{f} {alg}: too few hits to test anything"
            );
        }
    }
}
