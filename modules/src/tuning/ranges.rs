//! Range analysis: how large each signal group gets ([`Ranges`]), observed over a scene's
//! `f64` pass and bounded statically from the scene's coordinate range, and the integer bits
//! that follow ([`int_bits`]).
//!
//! # Observed ranges
//! [`Ranges::observe`] runs the test's steps in `f64` (the steps of [`super::mixed`], no
//! rounding) for one ray and one shape and keeps each group's largest magnitude, along the
//! branch the `f64` values take: a test that misses at the discriminant sees no root. The
//! depth `t` and the hit point are observed only for the root the test picks (a hit in
//! `(t_min, +inf)`): quotients of misses (a plane nearly parallel to the ray, robust's `c/q`
//! for a small `q`) may be arbitrarily large, and the datapath turns their overflow into a
//! miss anyway. Run over every primary and shadow ray of the render at the requested size.
//!
//! Triangles are observed along the steps of their algorithm
//! ([`crate::datapath::triangle`]: POV-Ray 3.7's test, or the watertight one); the
//! `textbook` edge tests' differences (`edge`) are observed on a hit only, as `t` and
//! `point`, since a miss's projected point may be anywhere.
//!
//! # Static bounds
//! With `R` the scene's coordinate range ([`crate::format::coordinate_range`]: the largest
//! `|centre coordinate| + radius`, `|plane distance|`, vertex and ray-origin coordinate) and
//! unit directions and normals, per component: `|O|, |C|, r, |dist| <= R` (`shape`: `√3·R`
//! with triangles, whose distance is `−N·P1`); `|D|, |N| <= 1`;
//! `|m| <= 2R`; `|b| <= 2√3·R`; `|c| <= 12R²`; `Δ <= 24R²` (textbook; `b² + |c|`), `<= R²`
//! (robust, `r² − v·v`); `s <= √(24)·R` or `R`; `|v| <= (2 + 2√3)·R`; `|q| <= (2√3 + 1)·R`;
//! `|N·D| <= √3`; `|num| <= (1 + √3)·R` (planes), `2√3·R` (textbook triangles), `192√3·R³`
//! (robust triangles' `T`); robust triangles: `|Sz| <= √3` (the largest of a unit
//! direction's components is at least `1/√3`), `|Sx|, |Sy| <= 1`, `|P − O| <= 2R`, sheared
//! coordinates `<= 4R`, `|U|, |V|, |W| <= 32R²`, `|det| <= 96R²`, `|Sz·A.kz| <= 2√3·R`.
//! The depth, the hit point and the `textbook` edge differences (a difference with the
//! projected point) have **no static bound**
//! (`t = num/den` with `|den|` down to the parallel tolerance, `c/q` with `q` near 0): they
//! use the observed range only, and a larger value overflows the divider (a miss, counted
//! apart) or saturates the point register (counted in `point`).
//!
//! # Integer bits
//! A group's magnitude bound is `min(static, 2 · observed)` (one bit of margin over what the
//! scene showed, never more than can occur); `I` is the least integer bits (sign included)
//! whose range holds it, `I = floor(log2 v) + 2` (`1` below 1). A wide group's `I` is the
//! least whose accumulator (`2I + 1` integer bits beyond the sign, module docs of
//! [`super::signals`]) holds it. A group the scene never exercised gets `I = 2`.

use crate::algorithm::Algorithm;
use crate::datapath::triangle::{max3_axis, projection, ray_axes, TriangleSetup, DEGENERATE_AXIS};
use crate::geom::{Camera, Paths, Ray, Shape};

use crate::arith::signals::{Signal, SIGNALS};

/// The largest magnitude each group took (0 where never seen).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ranges {
    /// Per group, in [`Signal::ALL`]'s order.
    pub max_abs: [f64; SIGNALS],
}

impl Ranges {
    fn see(&mut self, s: Signal, x: f64) {
        let a = x.abs();
        if a.is_finite() && a > self.max_abs[s.index()] {
            self.max_abs[s.index()] = a;
        }
    }

    fn see3(&mut self, s: Signal, v: [f64; 3]) {
        for x in v {
            self.see(s, x);
        }
    }

    /// The group's largest magnitude.
    pub fn get(&self, s: Signal) -> f64 {
        self.max_abs[s.index()]
    }

    /// Takes the larger of each group's ranges.
    pub fn merge(&mut self, o: &Ranges) {
        for (a, b) in self.max_abs.iter_mut().zip(o.max_abs.iter()) {
            *a = a.max(*b);
        }
    }

    /// Observes one test of `ray` against `shape` with `algorithm` (module docs); `t_min` is
    /// the depth tolerance.
    pub fn observe(&mut self, ray: &Ray, shape: &Shape, algorithm: Algorithm, t_min: f64) {
        use Signal as G;
        let o = ray.origin.to_array();
        let d = ray.dir.to_array();
        self.see3(G::Origin, o);
        self.see3(G::Dir, d);
        let t = match *shape {
            Shape::Sphere { center, radius } => {
                let c = center.to_array();
                self.see3(G::Shape, c);
                self.see(G::Shape, radius);
                let m = [o[0] - c[0], o[1] - c[1], o[2] - c[2]];
                self.see3(G::M, m);
                let b = dot(m, d);
                self.see(G::B, b);
                let r2 = radius * radius;
                let cc = dot(m, m) - r2;
                self.see(G::C, cc);
                let pick = |t0: f64, t1: f64| {
                    let (lo, hi) = if t1 < t0 { (t1, t0) } else { (t0, t1) };
                    if lo > t_min {
                        Some(lo)
                    } else if hi > t_min {
                        Some(hi)
                    } else {
                        None
                    }
                };
                match algorithm {
                    Algorithm::Textbook => {
                        if cc > 0.0 && b > 0.0 {
                            return;
                        }
                        let disc = b * b - cc;
                        self.see(G::Disc, disc);
                        if disc < 0.0 {
                            return;
                        }
                        let s = disc.sqrt();
                        self.see(G::Sqrt, s);
                        pick(-b - s, -b + s)
                    }
                    Algorithm::Robust => {
                        let v = [m[0] - b * d[0], m[1] - b * d[1], m[2] - b * d[2]];
                        self.see3(G::V, v);
                        let disc = r2 - dot(v, v);
                        self.see(G::Disc, disc);
                        if disc < 0.0 || (cc > 0.0 && b > 0.0) {
                            return;
                        }
                        let s = disc.sqrt();
                        self.see(G::Sqrt, s);
                        let q = if b < 0.0 { -b + s } else { -b - s };
                        self.see(G::Q, q);
                        if q == 0.0 {
                            return;
                        }
                        pick(cc / q, q)
                    }
                }
            }
            Shape::Plane { normal, distance } => {
                let n = normal.to_array();
                self.see3(G::Normal, n);
                self.see(G::Shape, distance);
                let den = dot(n, d);
                self.see(G::Den, den);
                let num = distance - dot(n, o);
                self.see(G::Num, num);
                if den == 0.0 {
                    return;
                }
                let t = num / den;
                (t >= t_min).then_some(t)
            }
            Shape::Triangle { p1, p2, p3 } => {
                let setup = TriangleSetup::of(p1, p2, p3);
                for p in setup.p {
                    self.see3(G::Shape, p.to_array());
                }
                self.see(G::Shape, setup.distance);
                self.see3(G::Normal, setup.normal.to_array());
                match algorithm {
                    Algorithm::Textbook => self.textbook_triangle(&setup, o, d, t_min),
                    Algorithm::Robust => self.robust_triangle(&setup, o, d, t_min),
                }
            }
        };
        if let Some(t) = t {
            self.see(G::T, t);
            self.see3(
                G::Point,
                [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]],
            );
        }
    }
}

impl Ranges {
    /// POV-Ray's test in `f64` (the steps of [`crate::datapath::triangle`]): the depth if
    /// it hits. The edge tests' differences are observed on a hit only (as `t` and
    /// `point`: a miss's projected point may be anywhere).
    fn textbook_triangle(
        &mut self,
        setup: &TriangleSetup,
        o: [f64; 3],
        d: [f64; 3],
        t_min: f64,
    ) -> Option<f64> {
        use Signal as G;
        if setup.axis >= DEGENERATE_AXIS {
            return None;
        }
        let n = setup.normal.to_array();
        let den = dot(n, d);
        self.see(G::Den, den);
        let num = -(setup.distance + dot(n, o));
        self.see(G::Num, num);
        if den == 0.0 {
            return None;
        }
        let t = num / den;
        if t < t_min {
            return None;
        }
        let (i, j) = projection(usize::from(setup.axis));
        let (ps, pu) = (o[i] + t * d[i], o[j] + t * d[j]);
        let [p1, p2, p3] = setup.p.map(|v| v.to_array());
        let mut diffs = Vec::with_capacity(12);
        for (a, b) in [(p2, p1), (p3, p2), (p1, p3)] {
            let e = [a[i] - ps, a[j] - b[j], a[j] - pu, a[i] - b[i]];
            if e[0] * e[1] < e[2] * e[3] {
                return None;
            }
            diffs.extend(e);
        }
        for e in diffs {
            self.see(G::Edge, e);
        }
        self.see(G::Point, ps);
        self.see(G::Point, pu);
        Some(t)
    }

    /// The watertight test in `f64`: the depth if it hits.
    fn robust_triangle(
        &mut self,
        setup: &TriangleSetup,
        o: [f64; 3],
        d: [f64; 3],
        t_min: f64,
    ) -> Option<f64> {
        use Signal as G;
        let kz = max3_axis(d[0].abs(), d[1].abs(), d[2].abs());
        let (kx, ky, kz) = ray_axes(d[kz] < 0.0, kz);
        let sz = 1.0 / d[kz];
        self.see(G::Rcp, sz);
        let (sx, sy) = (d[kx] * sz, d[ky] * sz);
        self.see(G::Shear, sx);
        self.see(G::Shear, sy);
        let rel = setup.p.map(|p| [p.x - o[0], p.y - o[1], p.z - o[2]]);
        for r in rel {
            self.see3(G::Rel, r);
        }
        let sh = rel.map(|v| (v[kx] - sx * v[kz], v[ky] - sy * v[kz]));
        for (x, y) in sh {
            self.see(G::Sheared, x);
            self.see(G::Sheared, y);
        }
        let [(ax, ay), (bx, by), (cx, cy)] = sh;
        let e = [cx * by - cy * bx, ax * cy - ay * cx, bx * ay - by * ax];
        self.see3(G::Uvw, e);
        if e.iter().any(|&x| x < 0.0) && e.iter().any(|&x| x > 0.0) {
            return None;
        }
        let det = e[0] + e[1] + e[2];
        self.see(G::Det, det);
        if det == 0.0 {
            return None;
        }
        let z = rel.map(|v| sz * v[kz]);
        self.see3(G::Z, z);
        let num = dot(e, z);
        self.see(G::Num, num);
        let t = num / det;
        (t >= t_min).then_some(t)
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The cap of `inv`'s range: a reciprocal beyond it saturates the divider, which the slab
/// test takes as "every depth beyond" on that axis (conservative, module docs).
pub const INV_BOUND: f64 = 65536.0;

impl Ranges {
    /// Observes a ray as the traversal unit loads it: `1/D` per axis (`inv`).
    pub fn observe_ray(&mut self, ray: &Ray) {
        for d in ray.dir.to_array() {
            if d != 0.0 {
                self.see(Signal::Inv, 1.0 / d);
            }
        }
    }

    /// Observes a shape's bounds as the traversal unit's boxes hold them (`box`; planes
    /// have none).
    pub fn observe_bounds(&mut self, shape: &Shape) {
        match *shape {
            Shape::Sphere { center, radius } => {
                self.see3(Signal::Box, (center.abs() + radius.abs()).to_array());
            }
            Shape::Triangle { p1, p2, p3 } => {
                for p in [p1, p2, p3] {
                    self.see3(Signal::Box, p.to_array());
                }
            }
            Shape::Plane { .. } => {}
        }
    }

    /// Observes the camera unit's registers in `f64` for every pixel of `camera`'s image
    /// (the steps of [`crate::datapath::camera`]), and the slab depths as the depths `t`
    /// seen so far (a box on the way to the nearest hit is entered before it; a deeper
    /// depth saturates `slab`, which keeps the test conservative).
    pub fn observe_camera(&mut self, camera: &Camera) {
        use Signal as G;
        for v in [camera.direction, camera.right, camera.up] {
            self.see3(G::Camera, v.to_array());
        }
        let (w, h) = (f64::from(camera.width), f64::from(camera.height));
        self.see(G::Pixel, w.max(h));
        for j in 0..camera.height {
            let y0 = (h - (f64::from(j) + 0.5)) / h - 0.5;
            self.see(G::Offset, y0);
            for i in 0..camera.width {
                let x0 = (f64::from(i) + 0.5) / w - 0.5;
                self.see(G::Offset, x0);
                let v = camera.direction + x0 * camera.right + y0 * camera.up;
                self.see3(G::View, v.to_array());
                let len = v.length();
                self.see(G::Length, len);
                if len > 0.0 {
                    self.see(G::InvLength, 1.0 / len);
                }
            }
        }
    }

    /// The slab depths' range: the depths `t` seen (see [`Ranges::observe_camera`]).
    pub fn observe_slab_depths(&mut self) {
        let t = self.get(Signal::T);
        self.see(Signal::Slab, t);
    }
}

/// The static magnitude bound of each group for a scene of coordinate range `r` whose
/// shapes use `paths` (module docs; `+inf` for `t`, `point` and `edge`).
pub fn static_bounds(r: f64, algorithm: Algorithm, paths: impl Into<Paths>) -> [f64; SIGNALS] {
    let s3 = 3f64.sqrt();
    let Paths([_, plane, triangle]) = paths.into();
    let num = match (triangle, algorithm) {
        (false, _) => (1.0 + s3) * r,
        (true, Algorithm::Textbook) => 2.0 * s3 * r,
        (true, Algorithm::Robust) => {
            (192.0 * s3 * r * r * r).max(if plane { (1.0 + s3) * r } else { 0.0 })
        }
    };
    Signal::ALL.map(|s| match s {
        Signal::Origin => r,
        // A triangle's distance `−N·P1` is up to `√3·R`.
        Signal::Shape => {
            if triangle {
                s3 * r
            } else {
                r
            }
        }
        Signal::Dir | Signal::Normal => 1.0,
        Signal::M => 2.0 * r,
        Signal::B => 2.0 * s3 * r,
        Signal::C => 12.0 * r * r,
        Signal::Disc => match algorithm {
            Algorithm::Textbook => 24.0 * r * r,
            Algorithm::Robust => r * r,
        },
        Signal::Sqrt => match algorithm {
            Algorithm::Textbook => 24f64.sqrt() * r,
            Algorithm::Robust => r,
        },
        Signal::V => (2.0 + 2.0 * s3) * r,
        Signal::Q => (2.0 * s3 + 1.0) * r,
        Signal::Den => s3,
        Signal::Num => num,
        Signal::T | Signal::Point | Signal::Edge => f64::INFINITY,
        Signal::Rcp => s3,
        Signal::Shear => 1.0,
        Signal::Rel => 2.0 * r,
        Signal::Sheared => 4.0 * r,
        Signal::Uvw => 32.0 * r * r,
        Signal::Det => 96.0 * r * r,
        Signal::Z => 2.0 * s3 * r,
        Signal::Box => 2.0 * r,
        Signal::Inv => INV_BOUND,
        Signal::Offset => 0.5,
        Signal::Slab
        | Signal::Camera
        | Signal::Pixel
        | Signal::View
        | Signal::Length
        | Signal::InvLength => f64::INFINITY,
    })
}

/// Integer bits (sign included) of a `W`-bit register that holds magnitudes up to `v`.
fn bits_for(v: f64) -> u32 {
    if v.is_nan() || v < 1.0 {
        1
    } else {
        (v.log2().floor() as i64 + 2).clamp(1, 64) as u32
    }
}

/// Each group's integer bits from observed ranges and static bounds (module docs).
pub fn int_bits(
    observed: &Ranges,
    static_bounds: &[f64; SIGNALS],
    algorithm: Algorithm,
) -> [u32; SIGNALS] {
    Signal::ALL.map(|s| {
        let seen = observed.get(s);
        if seen == 0.0 {
            return 2;
        }
        let v = (2.0 * seen).min(static_bounds[s.index()]);
        if s.is_wide(algorithm) {
            // The accumulator holds magnitudes below 2^(2I + 1).
            let need = bits_for(v); // bits of a plain register: v < 2^(need - 1)
            (1..=63).find(|&i| 2 * i + 2 >= need).unwrap_or(63)
        } else {
            bits_for(v)
        }
    })
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;

    #[test]
    fn integer_bits_follow_the_rule() {
        assert_eq!(bits_for(0.5), 1);
        assert_eq!(bits_for(1.0), 2);
        assert_eq!(bits_for(1.99), 2);
        assert_eq!(bits_for(2.0), 3);
        assert_eq!(bits_for(100.0), 8);
        let mut r = Ranges::default();
        let ray = Ray::new(DVec3::new(0.0, 0.0, -10.0), DVec3::Z);
        r.observe(
            &ray,
            &Shape::Sphere {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 1.0,
            },
            Algorithm::Robust,
            1e-6,
        );
        assert_eq!(r.get(Signal::M), 15.0);
        assert_eq!(r.get(Signal::T), 14.0);
        assert_eq!(r.get(Signal::Point), 10.0 - 6.0);
        let st = static_bounds(16.0, Algorithm::Robust, [true, false]);
        let i = int_bits(&r, &st, Algorithm::Robust);
        // |m| = 15, margin 30 -> 6 bits; dir: static bound 1 -> 2 bits.
        assert_eq!(i[Signal::M.index()], 6);
        assert_eq!(i[Signal::Dir.index()], 2);
        // c = 224 (wide): 2·224 = 448 needs 10 plain bits -> I = 4 (2·4 + 2 = 10).
        assert_eq!(i[Signal::C.index()], 4);
        // Never seen: 2.
        assert_eq!(i[Signal::Den.index()], 2);
    }

    #[test]
    fn triangles_are_observed_along_their_steps() {
        let ray = Ray::new(DVec3::new(0.0, 0.0, -10.0), DVec3::Z);
        let tri = Shape::Triangle {
            p1: DVec3::new(-1.0, -1.0, 5.0),
            p2: DVec3::new(1.0, -1.0, 5.0),
            p3: DVec3::new(0.0, 1.0, 5.0),
        };
        let mut r = Ranges::default();
        r.observe(&ray, &tri, Algorithm::Robust, 1e-6);
        assert_eq!(r.get(Signal::T), 15.0);
        assert_eq!(r.get(Signal::Rcp), 1.0);
        assert_eq!(r.get(Signal::Rel), 15.0);
        assert_eq!(r.get(Signal::Z), 15.0);
        // det = twice the projected area, 4.
        assert_eq!(r.get(Signal::Det), 4.0);
        assert_eq!(r.get(Signal::Edge), 0.0);
        let mut t = Ranges::default();
        t.observe(&ray, &tri, Algorithm::Textbook, 1e-6);
        assert_eq!(t.get(Signal::T), 15.0);
        assert_eq!(t.get(Signal::Edge), 2.0);
        assert_eq!(t.get(Signal::Det), 0.0);
        // A miss beside it: no depth, no edge differences.
        let mut m = Ranges::default();
        let beside = Ray::new(DVec3::new(5.0, 0.0, -10.0), DVec3::Z);
        m.observe(&beside, &tri, Algorithm::Textbook, 1e-6);
        assert_eq!((m.get(Signal::T), m.get(Signal::Edge)), (0.0, 0.0));
        // The triangle's distance needs √3·R in `shape`; robust's T is a cube of R.
        let st = static_bounds(10.0, Algorithm::Robust, Paths([false, false, true]));
        assert!(st[Signal::Shape.index()] > 17.0 && st[Signal::Num.index()] > 3e5);
    }
}
