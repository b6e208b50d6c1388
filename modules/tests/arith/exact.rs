//! Exact rational answers for the host's f64 inputs (every f64 is a rational), and the error
//! bounds each format and algorithm is held to.

use glam::DVec3;
use modules::datapath::{Bounds, Counters, Datapath};
use modules::format::Format;
use modules::geom::{Hit, Ray, Shape};
use modules::Algorithm;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive, Zero};

pub fn rat(x: f64) -> BigRational {
    BigRational::from_float(x).expect("finite input")
}

fn f(x: &BigRational) -> f64 {
    x.to_f64().unwrap_or(f64::NAN)
}

type V = [BigRational; 3];

fn vec(v: DVec3) -> V {
    [rat(v.x), rat(v.y), rat(v.z)]
}

fn dot(a: &V, b: &V) -> BigRational {
    &a[0] * &b[0] + &a[1] * &b[1] + &a[2] * &b[2]
}

fn sub(a: &V, b: &V) -> V {
    [&a[0] - &b[0], &a[1] - &b[1], &a[2] - &b[2]]
}

/// `sqrt(x)` to a relative error below 2^-128 (x >= 0): `isqrt(p·q·4^128) / (q·2^128)`.
pub fn sqrt(x: &BigRational) -> BigRational {
    let k = 128u32;
    let p = x.numer() * x.denom() * (BigInt::from(1) << (2 * k));
    BigRational::new(p.sqrt(), x.denom() * (BigInt::from(1) << k))
}

/// The exact answer for one test.
#[derive(Clone, Debug)]
pub struct Exact {
    /// Least root in `[t_min, t_max]`, if any (f64 nearest of the rational value).
    pub hit: Option<f64>,
    /// All roots (sphere: two when the discriminant is >= 0, else `-b/a`; plane: one).
    pub roots: Vec<f64>,
    /// Sphere: `Δ/a = r² − (perpendicular distance)²`; plane: `|N·D|`.
    pub margin: f64,
}

pub fn exact(ray: &Ray, shape: &Shape, b: &Bounds) -> Exact {
    let o = vec(ray.origin);
    let d = vec(ray.dir);
    // POV-Ray 3.7's rules: a sphere root counts beyond t_min, a plane depth from it on.
    let t_min = rat(b.t_min);
    let below_max = |t: &BigRational| b.t_max.is_infinite() || *t <= rat(b.t_max);
    let in_range = |t: &BigRational| *t > t_min && below_max(t);
    let in_plane_range = |t: &BigRational| *t >= t_min && below_max(t);
    match *shape {
        Shape::Sphere { center, radius } => {
            let m = sub(&o, &vec(center));
            let a = dot(&d, &d);
            let bb = dot(&m, &d);
            let c = dot(&m, &m) - rat(radius) * rat(radius);
            let disc = &bb * &bb - &a * &c;
            let margin = f(&(&disc / &a));
            if disc.is_negative() {
                return Exact {
                    hit: None,
                    roots: vec![f(&(-&bb / &a))],
                    margin,
                };
            }
            let s = sqrt(&disc);
            let lo = (-&bb - &s) / &a;
            let hi = (-&bb + &s) / &a;
            let hit = if in_range(&lo) {
                Some(f(&lo))
            } else if in_range(&hi) {
                Some(f(&hi))
            } else {
                None
            };
            Exact {
                hit,
                roots: vec![f(&lo), f(&hi)],
                margin,
            }
        }
        Shape::Plane { normal, distance } => {
            let n = vec(normal);
            let den = dot(&n, &d);
            let margin = f(&den.abs());
            if den.is_zero() {
                return Exact {
                    hit: None,
                    roots: vec![],
                    margin,
                };
            }
            let t = (rat(distance) - dot(&n, &o)) / &den;
            if den.abs() < rat(b.parallel_tolerance) {
                return Exact {
                    hit: None,
                    roots: vec![f(&t)],
                    margin,
                };
            }
            let hit = in_plane_range(&t).then(|| f(&t));
            Exact {
                hit,
                roots: vec![f(&t)],
                margin,
            }
        }
        Shape::Triangle { p1, p2, p3 } => {
            let p = [vec(p1), vec(p2), vec(p3)];
            let n = cross(&sub(&p[0], &p[1]), &sub(&p[2], &p[1]));
            let den = dot(&n, &d);
            if den.is_zero() || n.iter().all(|x| x.is_zero()) {
                return Exact {
                    hit: None,
                    roots: vec![],
                    margin: 0.0,
                };
            }
            let t = dot(&n, &sub(&p[0], &o)) / &den;
            let q = [&o[0] + &t * &d[0], &o[1] + &t * &d[1], &o[2] + &t * &d[2]];
            // Signed distances of the hit point to the three edges' lines, positive on the
            // triangle's side (the orientation of n), in f64.
            let nl = f(&dot(&n, &n)).sqrt();
            let dist: Vec<f64> = (0..3)
                .map(|i| {
                    let (a, b) = (&p[i], &p[(i + 1) % 3]);
                    let e = sub(b, a);
                    let side = dot(&cross(&e, &sub(&q, a)), &n);
                    f(&side) / (nl * f(&dot(&e, &e)).sqrt())
                })
                .collect();
            let inside = dist.iter().all(|&x| x >= 0.0) || dist.iter().all(|&x| x <= 0.0);
            let margin = if dist.iter().all(|&x| x >= 0.0) {
                dist.iter().cloned().fold(f64::INFINITY, f64::min)
            } else if dist.iter().all(|&x| x <= 0.0) {
                -dist.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            } else {
                // Outside: minus the largest distance on the wrong side.
                let flip = if dist.iter().filter(|&&x| x > 0.0).count() >= 2 {
                    1.0
                } else {
                    -1.0
                };
                -dist
                    .iter()
                    .map(|&x| (-flip * x).max(0.0))
                    .fold(0.0, f64::max)
            };
            let parallel = f(&den.abs()) / nl < b.parallel_tolerance;
            let hit = (inside && !parallel && in_plane_range(&t)).then(|| f(&t));
            Exact {
                hit,
                roots: vec![f(&t)],
                margin,
            }
        }
    }
}

fn cross(a: &V, b: &V) -> V {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

/// `|N̂·D|` of a triangle (0 when degenerate), in f64.
pub fn triangle_cos(ray: &Ray, p: [DVec3; 3]) -> f64 {
    let n = (p[0] - p[1]).cross(p[2] - p[1]);
    let l = n.length();
    if l == 0.0 {
        0.0
    } else {
        (n.dot(ray.dir) / l).abs()
    }
}

/// Unit of error of a format: 2^-53, 2^-24, or 2^-F (absolute) for `qI.F`.
pub fn eps(format: Format) -> f64 {
    match format {
        Format::F64 => 2f64.powi(-53),
        Format::F32 => 2f64.powi(-24),
        Format::Fixed(ff) => ff.resolution(),
    }
}

/// The stated bounds for one test: classification may differ from the exact answer only when
/// the exact margin is within `margin_bound` of the decision boundary (or a root within
/// `t_bound` of `t_min`/`t_max`); a hit's `t` must be within `t_bound` of the exact root.
///
/// With `ε` = [`eps`] and `S` = the test's scale (`max(|O − C|, r)`, at least 1 for fixed):
/// - sphere, `textbook`: `E = 16·ε·S²` (the cancellation in `b² − c`);
/// - sphere, `robust`: `E = 16·ε·S·(r + 4·ε·S)` (`r² − |v|²` with `|v| <= r` at the boundary);
/// - `t_bound = 16·ε·S + min(√E, E / √|Δ|)` (the error of `b` plus that of `√Δ`);
/// - plane: `E = 8·ε` on `|N·D|`, `t_bound = 16·ε·(S + |t|) / |N·D|` with `S = max(|O|, |dist|)`.
#[derive(Clone, Copy, Debug)]
pub struct Stated {
    pub margin_bound: f64,
    pub t_bound: f64,
}

pub fn stated(format: Format, alg: Algorithm, ray: &Ray, shape: &Shape, ex: &Exact) -> Stated {
    let e = eps(format);
    let floor = if matches!(format, Format::Fixed(_)) {
        1.0
    } else {
        0.0
    };
    match *shape {
        Shape::Sphere { center, radius } => {
            let s = (ray.origin - center).length().max(radius).max(floor);
            let big_e = match alg {
                Algorithm::Textbook => 16.0 * e * s * s,
                Algorithm::Robust => 16.0 * e * s * (radius + 4.0 * e * s),
            };
            let t_bound = 16.0 * e * s + big_e.sqrt().min(big_e / ex.margin.abs().sqrt());
            Stated {
                margin_bound: big_e,
                t_bound,
            }
        }
        Shape::Plane { distance, .. } => {
            let s = ray
                .origin
                .abs()
                .max_element()
                .max(distance.abs())
                .max(floor);
            let t = ex.roots.first().copied().unwrap_or(0.0).abs();
            Stated {
                margin_bound: 8.0 * e,
                t_bound: 16.0 * e * (s + t) / ex.margin.max(e) + 2.0 * e,
            }
        }
        Shape::Triangle { p1, p2, p3 } => {
            // Vertices, shear (or normal) and depth rounded: an edge moves by a few units of
            // the scale, the depth by as many over the cosine.
            let s = [p1, p2, p3]
                .iter()
                .map(|p| (ray.origin - *p).length())
                .fold(floor, f64::max);
            let t = ex.roots.first().copied().unwrap_or(0.0).abs();
            let cos = triangle_cos(ray, [p1, p2, p3]).max(e);
            // Robust's depth divides by the edge functions' sum, twice the projected area
            // (at least `|N|·cos`), each edge function rounded at the scale of `S²`.
            let area2 = (p1 - p2).cross(p3 - p2).length().max(e);
            let depth = match alg {
                Algorithm::Textbook => 0.0,
                Algorithm::Robust => 32.0 * e * t * (s * s + s) / (area2 * cos),
            };
            Stated {
                margin_bound: 64.0 * e * (s + t) / cos,
                t_bound: 64.0 * e * (s + t) / cos + depth + 2.0 * e,
            }
        }
    }
}

/// How a datapath result compares with the exact answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Same classification, `t` within bound.
    Correct,
    /// The exact answer is within the bounds of a decision boundary; the result is one of the
    /// two allowed answers (a hit has `t` within bound of a root).
    Ambiguous,
}

pub struct Checked {
    pub counters: Counters,
    /// Overflows the datapath counted apart (a value it then discarded).
    pub discarded: u32,
    pub exact: Exact,
}

/// Run the datapath on one test and compare it with the exact answer under the stated bounds.
pub fn check(
    format: Format,
    alg: Algorithm,
    b: &Bounds,
    ray: &Ray,
    shape: &Shape,
) -> (Checked, Result<Verdict, String>) {
    let dp = Datapath::with_bounds(format, alg, *b);
    let mut counters = Counters::default();
    let out = dp.test_outcome(ray, shape, &mut counters);
    let got = out.hit;
    let ex = exact(ray, shape, b);
    let st = stated(format, alg, ray, shape, &ex);
    let near_end = ex
        .roots
        .iter()
        .any(|r| (r - b.t_min).abs() <= st.t_bound || (r - b.t_max).abs() <= st.t_bound);
    let near_boundary = match *shape {
        Shape::Sphere { .. } => ex.margin.abs() <= st.margin_bound,
        Shape::Plane { .. } => (ex.margin - b.parallel_tolerance).abs() <= st.margin_bound,
        Shape::Triangle { p1, p2, p3 } => {
            ex.margin.abs() <= st.margin_bound
                || triangle_cos(ray, [p1, p2, p3]) <= b.parallel_tolerance + 16.0 * eps(format)
        }
    };
    let ambiguous = near_end || near_boundary;
    let verdict = judge(format, ray, got, &ex, &st, ambiguous);
    let verdict = verdict.map_err(|m| {
        format!("{format} {alg} ray {ray:?} shape {shape:?}: {m}; counters {counters:?}")
    });
    (
        Checked {
            counters,
            discarded: out.overflows_discarded,
            exact: ex,
        },
        verdict,
    )
}

fn judge(
    format: Format,
    ray: &Ray,
    got: Option<Hit>,
    ex: &Exact,
    st: &Stated,
    ambiguous: bool,
) -> Result<Verdict, String> {
    let kind = if ambiguous {
        Verdict::Ambiguous
    } else {
        Verdict::Correct
    };
    match (got, ex.hit) {
        (Some(g), Some(e)) if (g.t - e).abs() <= st.t_bound => {
            let want = ray.origin + e * ray.dir;
            let point_bound = st.t_bound + 16.0 * eps(format) * want.abs().max_element().max(1.0);
            if (g.point - want).abs().max_element() > point_bound {
                return Err(format!(
                    "point {:?} vs exact {want:?} (bound {point_bound:e})",
                    g.point
                ));
            }
            Ok(kind)
        }
        (Some(g), _) if ambiguous => {
            let slack = st.t_bound + st.margin_bound.sqrt();
            if ex.roots.iter().any(|r| (g.t - r).abs() <= slack) {
                Ok(Verdict::Ambiguous)
            } else {
                Err(format!(
                    "ambiguous case hit at t={} far from roots {:?} (bound {slack:e})",
                    g.t, ex.roots
                ))
            }
        }
        (None, _) if ambiguous => Ok(Verdict::Ambiguous),
        (None, None) => Ok(Verdict::Correct),
        (g, e) => Err(format!(
            "got {:?}, exact {:?} (margin {:e}, bound {:e}, t bound {:e})",
            g.map(|h| h.t),
            e,
            ex.margin,
            st.margin_bound,
            st.t_bound
        )),
    }
}
