//! `superellipsoid { <e, n> }` (POV-Ray 3.7, super.cpp): the surface
//! `(|x|^(2/e) + |y|^(2/e))^(e/n) + |z|^(2/n) = 1`. POV-Ray samples the ray where it crosses
//! the planes cutting the shape into pieces on which the function is well behaved, and finds
//! the roots between samples with a mix of secant and bisection steps.

use super::super::{Aabb, Ray, BOUND_HUGE, EPSILON, MAX_DISTANCE};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, super.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-4;
/// Values below this are zero (super.cpp `ZERO_TOLERANCE`).
const ZERO_TOLERANCE: f64 = 1.0e-10;
/// The box the ray is clipped to (super.cpp `MIN_VALUE`, `MAX_VALUE`).
const MIN_VALUE: f64 = -1.01;
const MAX_VALUE: f64 = 1.01;
/// Root-finding steps (super.cpp `MAX_ITERATIONS`).
const MAX_ITERATIONS: usize = 20;
/// The planes through the origin cutting the shape (super.cpp `planes`).
const PLANES: [[f64; 3]; 9] = [
    [1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, 1.0, -1.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
];

#[derive(Clone, Debug)]
pub struct Superellipsoid {
    /// `2/e`, `e/n`, `2/n` (parse.cpp `Parse_Superellipsoid`).
    power: DVec3,
}

/// `x^e`, exact for small integer powers (super.cpp `power`).
fn power(x: f64, e: f64) -> f64 {
    if e == e.trunc() && (0.0..=6.0).contains(&e) {
        match e as i32 {
            0 => 1.0,
            1 => x,
            2 => x * x,
            3 => x * x * x,
            4 => {
                let b = x * x;
                b * b
            }
            5 => {
                let b = x * x;
                b * b * x
            }
            _ => {
                let b = x * x;
                b * b * b
            }
        }
    } else {
        x.powf(e)
    }
}

/// `(x^e + y^e)^(1/e)` for `x, y >= 0`, computed from the larger (super.cpp `evaluate_g`).
fn evaluate_g(x: f64, y: f64, e: f64) -> f64 {
    let (big, small) = if x > y {
        (x, y)
    } else if y != 0.0 {
        (y, x)
    } else {
        return 0.0;
    };
    let mut g = 1.0 + power(small / big, e);
    if g != 1.0 {
        g = power(g, 1.0 / e);
    }
    g * big
}

impl Superellipsoid {
    pub fn new(e: f64, n: f64) -> Self {
        Self {
            power: DVec3::new(2.0 / e, e / n, 2.0 / n),
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(DVec3::splat(-1.0001), DVec3::splat(1.0001))
    }

    /// The implicit function (super.cpp `evaluate_superellipsoid`), negative inside.
    fn value(&self, p: DVec3) -> f64 {
        evaluate_g(
            evaluate_g(p.x.abs(), p.y.abs(), self.power.x),
            p.z.abs(),
            self.power.z,
        ) - 1.0
    }

    pub fn inside(&self, p: DVec3) -> bool {
        self.value(p) < EPSILON
    }

    /// All hits, as when the shape is part of a CSG (alone, POV-Ray stops at the first).
    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let len = ray.dir.length();
        let d = ray.dir / len;
        let p = ray.origin;
        let Some((mut t1, t2)) = intersect_box(p, d) else {
            return;
        };
        if t2 < DEPTH_TOLERANCE {
            return;
        }
        if t1 < DEPTH_TOLERANCE {
            t1 = DEPTH_TOLERANCE;
        }
        let mut dists = [0.0; PLANES.len() + 2];
        dists[0] = t1;
        dists[1] = t2;
        let mut cnt = 2;
        // The planes' crossings, with the range widened a little against rounding.
        let widen = EPSILON * (t2 - t1);
        let (lo, hi) = (t1 - widen, t2 + widen);
        for pl in PLANES {
            let pl = DVec3::from_array(pl);
            let dd = d.dot(pl);
            if dd.abs() < EPSILON {
                continue;
            }
            let t = -p.dot(pl) / dd;
            if t >= lo && t <= hi {
                dists[cnt] = t;
                cnt += 1;
            }
        }
        let dists = &mut dists[..cnt];
        dists.sort_by(f64::total_cmp);
        let mut hit = |depth: f64| {
            let t = depth / len;
            if t > DEPTH_TOLERANCE && t < MAX_DISTANCE {
                emit(t, self.normal_at(ray.at(t)));
                true
            } else {
                false
            }
        };
        let mut p0 = p + d * dists[0];
        let mut v0 = self.value(p0);
        if v0.abs() < ZERO_TOLERANCE {
            hit(dists[0]);
        }
        for i in 1..cnt {
            let p1 = p + d * dists[i];
            let v1 = self.value(p1);
            if v1.abs() < ZERO_TOLERANCE {
                hit(dists[i]);
            } else if v0 * v1 < 0.0 {
                let q = self.solve_hit(v0, p0, v1, p1);
                hit((q - p).length());
            } else if let Some(t) = self.check_hit2(p, d, dists[i - 1], p0, v0, dists[i]) {
                // super.cpp stops looking when this grazing hit is too close.
                if !hit(t) {
                    break;
                }
            }
            v0 = v1;
            p0 = p1;
        }
    }

    /// A root between `p0` and `p1`, where the function changes sign (super.cpp
    /// `solve_hit1`).
    fn solve_hit(&self, mut v0: f64, mut p0: DVec3, mut v1: f64, mut p1: DVec3) -> DVec3 {
        for _ in 0..MAX_ITERATIONS {
            if v0.abs() < ZERO_TOLERANCE {
                return p0;
            }
            if v1.abs() < ZERO_TOLERANCE {
                return p1;
            }
            let x = v0.abs() / (v1 - v0).abs();
            let p2 = p0 + (p1 - p0) * x;
            let v2 = self.value(p2);
            let p3 = p0 + (p1 - p0) * 0.5;
            let v3 = self.value(p3);
            if v2 * v3 < 0.0 {
                (v0, p0, v1, p1) = (v2, p2, v3, p3);
            } else if v2.abs() < v3.abs() {
                if v0 * v2 < 0.0 {
                    (v1, p1) = (v2, p2);
                } else {
                    (v0, p0) = (v2, p2);
                }
            } else if v0 * v3 < 0.0 {
                (v1, p1) = (v3, p3);
            } else {
                (v0, p0) = (v3, p3);
            }
        }
        if v0.abs() < v1.abs() {
            p0
        } else {
            p1
        }
    }

    /// A root the samples miss because the ray only approaches the surface between them
    /// (super.cpp `check_hit2`): the unit-ray depth.
    fn check_hit2(&self, p: DVec3, d: DVec3, t0: f64, p0: DVec3, v0: f64, t1: f64) -> Option<f64> {
        let (mut v0, mut dt0) = (v0, t0);
        let mut dt1 = t0 + 0.0001 * (t1 - t0);
        let maxdelta = t1 - t0;
        let mut i = 0;
        while dt0 < t1 && i < MAX_ITERATIONS {
            let p1 = p + d * dt1;
            let v1 = self.value(p1);
            if v0 * v1 < 0.0 {
                // super.cpp starts from the first sample point here.
                let q = self.solve_hit(v0, p0, v1, p1);
                return Some((q - p).length());
            }
            if v1.abs() < ZERO_TOLERANCE {
                return Some(dt1);
            }
            if (v0 > 0.0 && v1 > v0) || (v0 < 0.0 && v1 < v0) || v1 == v0 {
                break;
            }
            let deltat = v1 * (dt1 - dt0) / (v1 - v0);
            if deltat.abs() > maxdelta {
                break;
            }
            v0 = v1;
            dt0 = dt1;
            dt1 -= deltat;
            i += 1;
        }
        None
    }

    /// super.cpp `Normal`.
    fn normal_at(&self, p: DVec3) -> DVec3 {
        let e = self.power;
        let mut n = p;
        let mut z2n = 0.0;
        if p.z != 0.0 {
            z2n = power(p.z.abs(), e.z);
            n.z = z2n / p.z;
        }
        let mut r = 0.0;
        if p.x.abs() > p.y.abs() {
            r = power((p.y / p.x).abs(), e.x);
            n.x = (1.0 - z2n) / p.x;
            n.y = if p.y != 0.0 {
                (1.0 - z2n) * r / p.y
            } else {
                0.0
            };
        } else if p.y != 0.0 {
            r = power((p.x / p.y).abs(), e.x);
            n.x = if p.x != 0.0 {
                (1.0 - z2n) * r / p.x
            } else {
                0.0
            };
            n.y = (1.0 - z2n) / p.y;
        }
        if n.z != 0.0 {
            n.z *= 1.0 + r;
        }
        n
    }
}

/// The unit-ray depths where the ray is inside the box `[MIN_VALUE, MAX_VALUE]³` (super.cpp
/// `intersect_box`).
fn intersect_box(p: DVec3, d: DVec3) -> Option<(f64, f64)> {
    let (mut dmin, mut dmax);
    if d.x.abs() > EPSILON {
        if d.x > EPSILON {
            dmin = (MIN_VALUE - p.x) / d.x;
            dmax = (MAX_VALUE - p.x) / d.x;
            if dmax < EPSILON {
                return None;
            }
        } else {
            dmax = (MIN_VALUE - p.x) / d.x;
            if dmax < EPSILON {
                return None;
            }
            dmin = (MAX_VALUE - p.x) / d.x;
        }
        if dmin > dmax {
            return None;
        }
    } else {
        if !(MIN_VALUE..=MAX_VALUE).contains(&p.x) {
            return None;
        }
        dmin = -BOUND_HUGE;
        dmax = BOUND_HUGE;
    }
    for axis in [1, 2] {
        let (o, dd) = (p[axis], d[axis]);
        if dd.abs() > EPSILON {
            let (tmin, tmax) = if dd > EPSILON {
                ((MIN_VALUE - o) / dd, (MAX_VALUE - o) / dd)
            } else {
                ((MAX_VALUE - o) / dd, (MIN_VALUE - o) / dd)
            };
            if tmax < dmax {
                if tmax < EPSILON {
                    return None;
                }
                if tmin > dmin {
                    if tmin > tmax {
                        return None;
                    }
                    dmin = tmin;
                } else if dmin > tmax {
                    return None;
                }
                dmax = tmax;
            } else if tmin > dmin {
                if tmin > dmax {
                    return None;
                }
                dmin = tmin;
            }
        } else if !(MIN_VALUE..=MAX_VALUE).contains(&o) {
            return None;
        }
    }
    Some((dmin, dmax))
}

#[cfg(test)]
mod tests {
    use super::super::super::{Ray, Solid};
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    #[test]
    fn one_one_is_the_unit_sphere() {
        let seed = 0x5eed_0501_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        let sup = Solid::primitive(Primitive::Superellipsoid { e: 1.0, n: 1.0 }).unwrap();
        let sphere = Solid::primitive(Primitive::Sphere {
            center: DVec3::ZERO,
            radius: 1.0,
        })
        .unwrap();
        let mut all = 0;
        for case in 0..500 {
            let o = DVec3::new(
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
            );
            let target = DVec3::new(
                rng.random_range(-0.9..0.9),
                rng.random_range(-0.9..0.9),
                rng.random_range(-0.9..0.9),
            );
            let r = Ray::new(o, (target - o) * rng.random_range(0.5..2.0));
            let a = hits_of(&sup, &r);
            let want = hits_of(&sphere, &r);
            // POV-Ray's sampling finds at most one root between two samples: a short chord
            // may lose its exit. Every hit is on the sphere, and with a long enough chord
            // the hits are the sphere's.
            assert!(
                a.len() <= want.len(),
                "seed {seed:#x} case {case}: {a:?} vs {want:?}"
            );
            for x in &a {
                assert!(
                    (x.point.length() - 1.0).abs() < 1e-9,
                    "seed {seed:#x} case {case}: {x:?}"
                );
                assert!(
                    (x.normal - x.point.normalize()).length() < 1e-6,
                    "seed {seed:#x} case {case}: {x:?}"
                );
            }
            // POV-Ray's sampling finds at most one root between two samples: a ray may lose
            // its exit when both fall between the same samples. The first hit (all POV-Ray
            // uses of a shape outside CSG) is the sphere's.
            if want.len() == 2 && want[1].t - want[0].t > 0.05 {
                assert!(!a.is_empty(), "seed {seed:#x} case {case}: {want:?}");
                assert!(
                    (a[0].t - want[0].t).abs() < 1e-7,
                    "seed {seed:#x} case {case}: {a:?} vs {want:?}"
                );
            }
            if a.len() == want.len() {
                all += 1;
            }
            let q = target * 1.3;
            if (q.length() - 1.0).abs() > 1e-6 {
                assert_eq!(sup.inside(q), sphere.inside(q), "seed {seed:#x} {q:?}");
            }
        }
        assert!(
            all > 450,
            "seed {seed:#x}: only {all} of 500 rays with all hits"
        );
    }

    #[test]
    fn boxy_superellipsoid() {
        // Small exponents approach the cube [-1, 1]³.
        let s = Primitive::Superellipsoid { e: 0.05, n: 0.05 };
        let h = hits(s.clone(), DVec3::new(0.1, 0.2, -3.0), DVec3::Z);
        assert_eq!(h.len(), 2);
        assert!(
            (h[0].t - 2.0).abs() < 1e-3 && (h[1].t - 4.0).abs() < 1e-3,
            "{h:?}"
        );
        assert!((h[0].normal + DVec3::Z).length() < 1e-3);
        let solid = Solid::primitive(s).unwrap();
        assert!(solid.inside(DVec3::splat(0.9)));
        assert!(!solid.inside(DVec3::splat(1.01)));
    }
}
