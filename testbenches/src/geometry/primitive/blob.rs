//! `blob` (POV-Ray 3.7, blob.cpp, and parse.cpp `Parse_Blob`): the surface where the sum of
//! the components' fields equals the threshold. Each component's field is
//! `strength (1 - d²/r²)²` within its radius `r` (for a cylinder, `d` is the distance to the
//! axis, with half-sphere ends). Along a ray, POV-Ray sorts where each component starts and
//! stops to matter, and solves the quartic of the active components' sum on each interval
//! between those points.

use super::super::solver::solve_polynomial;
use super::super::{Aabb, Ray, Transform, BOUND_HUGE, EPSILON, MAX_DISTANCE, SMALL_TOLERANCE};
use super::{BlobComponent, BlobShape, GeometryError};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, blob.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-2;
/// The inside test's tolerance (blob.cpp `INSIDE_TOLERANCE`).
const INSIDE_TOLERANCE: f64 = 1.0e-6;
/// Order reduction tolerance of the quartics (blob.cpp, its call of `Solve_Polynomial`).
const ROOT_TOLERANCE: f64 = 1.0e-11;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Sphere,
    Ellipsoid,
    BaseHemisphere,
    ApexHemisphere,
    Cylinder,
}

#[derive(Clone, Debug)]
struct Element {
    kind: Kind,
    /// The centre of a sphere or ellipsoid (in the element's frame for an ellipsoid).
    o: DVec3,
    rad2: f64,
    /// A cylinder's length (its axis is +z of its frame).
    len: f64,
    /// The field `c0 d⁴ + c1 d² + c2` for `d² < rad2`.
    c: [f64; 3],
    trans: Option<Transform>,
}

impl Element {
    fn local(&self, p: DVec3, d: DVec3) -> (DVec3, DVec3) {
        match &self.trans {
            Some(t) => (
                t.inverse_transform_point(p),
                t.inverse_transform_direction(d),
            ),
            None => (p, d),
        }
    }

    fn field(&self, d2: f64) -> f64 {
        d2 * (d2 * self.c[0] + self.c[1]) + self.c[2]
    }

    /// The depths along the unit-direction ray where the element starts and stops to
    /// matter (blob.cpp `intersect_element`).
    fn interval(&self, p: DVec3, d: DVec3, mindist: f64) -> Option<(f64, f64)> {
        match self.kind {
            Kind::Sphere | Kind::Ellipsoid => {
                let (pp, mut dd) = self.local(p, d);
                let len = if self.kind == Kind::Ellipsoid {
                    let l = dd.length();
                    dd /= l;
                    l
                } else {
                    1.0
                };
                let v = pp - self.o;
                let b = v.dot(dd);
                let disc = b * b - v.dot(v) + self.rad2;
                if disc < EPSILON {
                    return None;
                }
                let s = disc.sqrt();
                let mut tmax = (-b + s) / len;
                let mut tmin = (-b - s) / len;
                if tmax < mindist {
                    tmax = 0.0;
                }
                if tmin < mindist {
                    tmin = 0.0;
                }
                if tmax == tmin {
                    return None;
                }
                Some(if tmax < tmin {
                    (tmax, tmin)
                } else {
                    (tmin, tmax)
                })
            }
            Kind::BaseHemisphere | Kind::ApexHemisphere => {
                let (mut pp, dd) = self.local(p, d);
                let len = dd.length();
                let dd = dd / len;
                // The half on the far side of the end plane (z <= 0 at the base, z >= len at
                // the apex); `out` says a point is in it.
                let apex = self.kind == Kind::ApexHemisphere;
                if apex {
                    pp.z -= self.len;
                }
                let b = pp.dot(dd);
                let disc = b * b - pp.dot(pp) + self.rad2;
                if disc < EPSILON {
                    return None;
                }
                let s = disc.sqrt();
                let (mut tmin, mut tmax) = (-b - s, -b + s);
                if tmax < tmin {
                    std::mem::swap(&mut tmin, &mut tmax);
                }
                let z1 = pp.z + tmin * dd.z;
                let z2 = pp.z + tmax * dd.z;
                let out = |z: f64| if apex { z > 0.0 } else { z < 0.0 };
                if !out(z1) && !out(z2) {
                    return None;
                }
                if out(z1) && out(z2) {
                    return Some((tmin / len, tmax / len));
                }
                let t = -pp.z / dd.z;
                let t = if t < mindist { 0.0 } else { t };
                if !out(z1) {
                    tmin = t;
                } else {
                    tmax = t;
                }
                Some((tmin / len, tmax / len))
            }
            Kind::Cylinder => {
                let (pp, dd) = self.local(p, d);
                let len = dd.length();
                let dd = dd / len;
                let mut tmin = BOUND_HUGE;
                let mut tmax = -BOUND_HUGE;
                let mut take = |t: f64| {
                    tmin = tmin.min(t);
                    tmax = tmax.max(t);
                };
                let a = dd.x * dd.x + dd.y * dd.y;
                if a > EPSILON {
                    let b = pp.x * dd.x + pp.y * dd.y;
                    let c = pp.x * pp.x + pp.y * pp.y - self.rad2;
                    let disc = b * b - a * c;
                    if disc > EPSILON {
                        let s = disc.sqrt();
                        for t in [(-b + s) / a, (-b - s) / a] {
                            let w = pp.z + t * dd.z;
                            if w >= 0.0 && w <= self.len {
                                take(t);
                            }
                        }
                    }
                }
                if dd.z.abs() > EPSILON {
                    for h in [0.0, self.len] {
                        let t = (h - pp.z) / dd.z;
                        let u = pp.x + t * dd.x;
                        let v = pp.y + t * dd.y;
                        if u * u + v * v <= self.rad2 {
                            take(t);
                        }
                    }
                }
                let mut tmin = tmin / len;
                let mut tmax = tmax / len;
                if tmin < mindist {
                    tmin = 0.0;
                }
                if tmax < mindist {
                    tmax = 0.0;
                }
                if tmin >= tmax {
                    None
                } else {
                    Some((tmin, tmax))
                }
            }
        }
    }

    /// The coefficients (highest power first) of the element's field along the ray
    /// `p + t d` (with `d` not unit: `t2 = d·d`), as blob.cpp builds them.
    fn coefficients(&self, p: DVec3, d: DVec3, max_bound: f64) -> [f64; 5] {
        let (t0, t1, t2) = match self.kind {
            Kind::Sphere => {
                let v = p - self.o;
                (v.dot(v), v.dot(d), max_bound * max_bound)
            }
            Kind::Ellipsoid => {
                let (pp, dd) = self.local(p, d);
                let v = pp - self.o;
                (v.dot(v), v.dot(dd), dd.dot(dd))
            }
            Kind::BaseHemisphere | Kind::ApexHemisphere => {
                let (mut pp, dd) = self.local(p, d);
                if self.kind == Kind::ApexHemisphere {
                    pp.z -= self.len;
                }
                (pp.dot(pp), pp.dot(dd), dd.dot(dd))
            }
            Kind::Cylinder => {
                let (pp, dd) = self.local(p, d);
                (
                    pp.x * pp.x + pp.y * pp.y,
                    pp.x * dd.x + pp.y * dd.y,
                    dd.x * dd.x + dd.y * dd.y,
                )
            }
        };
        let [c0, c1, c2] = self.c;
        [
            c0 * t2 * t2,
            4.0 * c0 * t1 * t2,
            2.0 * c0 * (2.0 * t1 * t1 + t0 * t2) + c1 * t2,
            2.0 * t1 * (2.0 * c0 * t0 + c1),
            t0 * (c0 * t0 + c1) + c2,
        ]
    }

    /// The element's field at `p` (blob.cpp `calculate_element_field`).
    fn density(&self, p: DVec3) -> f64 {
        match self.kind {
            Kind::Sphere | Kind::Ellipsoid => {
                let (pp, _) = self.local(p, DVec3::ZERO);
                let v = pp - self.o;
                let d2 = v.dot(v);
                if d2 < self.rad2 {
                    self.field(d2)
                } else {
                    0.0
                }
            }
            Kind::BaseHemisphere | Kind::ApexHemisphere => {
                let (mut pp, _) = self.local(p, DVec3::ZERO);
                let side = if self.kind == Kind::ApexHemisphere {
                    pp.z -= self.len;
                    pp.z >= 0.0
                } else {
                    pp.z <= 0.0
                };
                let d2 = pp.dot(pp);
                if side && d2 <= self.rad2 {
                    self.field(d2)
                } else {
                    0.0
                }
            }
            Kind::Cylinder => {
                let (pp, _) = self.local(p, DVec3::ZERO);
                let d2 = pp.x * pp.x + pp.y * pp.y;
                if pp.z >= 0.0 && pp.z <= self.len && d2 <= self.rad2 {
                    self.field(d2)
                } else {
                    0.0
                }
            }
        }
    }

    /// The element's part of the normal at `p` (blob.cpp `element_normal`).
    fn normal(&self, p: DVec3) -> DVec3 {
        let to_outer = |v: DVec3| match &self.trans {
            Some(t) => t.transform_normal(v),
            None => v,
        };
        let scale = |d2: f64| -2.0 * self.c[0] * d2 - self.c[1];
        let (pp, _) = self.local(p, DVec3::ZERO);
        match self.kind {
            Kind::Sphere | Kind::Ellipsoid => {
                let v = pp - self.o;
                let d2 = v.dot(v);
                if d2 <= self.rad2 {
                    to_outer(v) * scale(d2)
                } else {
                    DVec3::ZERO
                }
            }
            Kind::BaseHemisphere | Kind::ApexHemisphere => {
                let mut v = pp;
                let side = if self.kind == Kind::ApexHemisphere {
                    v.z -= self.len;
                    v.z >= 0.0
                } else {
                    v.z <= 0.0
                };
                let d2 = v.dot(v);
                if side && d2 <= self.rad2 {
                    to_outer(v) * scale(d2)
                } else {
                    DVec3::ZERO
                }
            }
            Kind::Cylinder => {
                let d2 = pp.x * pp.x + pp.y * pp.y;
                if pp.z >= 0.0 && pp.z <= self.len && d2 <= self.rad2 {
                    to_outer(DVec3::new(pp.x, pp.y, 0.0)) * scale(d2)
                } else {
                    DVec3::ZERO
                }
            }
        }
    }

    /// A sphere holding the element (blob.cpp `get_element_bounding_sphere`).
    fn bounding_sphere(&self) -> (DVec3, f64) {
        let (c, r2) = match self.kind {
            Kind::Sphere | Kind::Ellipsoid => (self.o, self.rad2),
            Kind::BaseHemisphere => (DVec3::ZERO, self.rad2),
            Kind::ApexHemisphere => (DVec3::new(0.0, 0.0, self.len), self.rad2),
            Kind::Cylinder => (
                DVec3::new(0.0, 0.0, 0.5 * self.len),
                self.rad2 + 0.25 * self.len * self.len,
            ),
        };
        match &self.trans {
            Some(t) => {
                let r = r2.sqrt();
                let b = Aabb::new(DVec3::ZERO, DVec3::splat(r)).transformed(t);
                let l = b.max - b.min;
                let r = l.x.abs().max(l.y.abs()).max(l.z.abs());
                (t.transform_point(c), r * r + EPSILON)
            }
            None => (c, r2),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Blob {
    threshold: f64,
    elements: Vec<Element>,
    sturm: bool,
}

/// One entry of the sorted list of where elements start (`enter`) and stop mattering.
#[derive(Clone, Copy, Debug)]
struct Bound {
    bound: f64,
    enter: bool,
    element: usize,
}

impl Blob {
    pub fn new(
        threshold: f64,
        components: &[BlobComponent],
        sturm: bool,
    ) -> Result<Self, GeometryError> {
        if components.is_empty() {
            return Err(GeometryError::BlobEmpty);
        }
        let mut elements = Vec::new();
        // POV-Ray keeps the components last first.
        for comp in components.iter().rev() {
            let s = comp.strength;
            let (kind, o, r, len, trans) = match comp.shape {
                BlobShape::Sphere { center, radius } => match &comp.transform {
                    None => (Kind::Sphere, center, radius, 0.0, None),
                    Some(t) => (Kind::Ellipsoid, center, radius, 0.0, Some(*t)),
                },
                BlobShape::Cylinder { base, apex, radius } => {
                    let axis = apex - base;
                    let len = axis.length();
                    if len < EPSILON {
                        return Err(GeometryError::BlobCylinder);
                    }
                    let frame = Transform::coordinate(base, axis / len, 1.0, 1.0);
                    let frame = match &comp.transform {
                        Some(t) => frame.then(t),
                        None => frame,
                    };
                    (Kind::Cylinder, DVec3::ZERO, radius, len, Some(frame))
                }
            };
            let rad2 = r * r;
            let element = Element {
                kind,
                o,
                rad2,
                len,
                c: [s / (rad2 * rad2), -(2.0 * s) / rad2, s],
                trans,
            };
            if kind == Kind::Cylinder {
                let mut base = element.clone();
                base.kind = Kind::BaseHemisphere;
                let mut apex = element.clone();
                apex.kind = Kind::ApexHemisphere;
                elements.extend([element, base, apex]);
            } else {
                elements.push(element);
            }
        }
        Ok(Blob {
            threshold,
            elements,
            sturm,
        })
    }

    /// The box of the components with a positive strength (blob.cpp `Compute_BBox`).
    pub fn bounds(&self) -> Aabb {
        let mut b = Aabb::EMPTY;
        for e in self.elements.iter().filter(|e| e.c[2] > 0.0) {
            let (c, r2) = e.bounding_sphere();
            let r = DVec3::splat(r2.sqrt());
            b = b.union(&Aabb::new(c - r, c + r));
        }
        b
    }

    /// All hits, as when the blob is part of a CSG (alone, POV-Ray stops after the first
    /// interval with one).
    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let len = ray.dir.length();
        let d = ray.dir / len;
        let mut p = ray.origin;
        // Where each element starts and stops to matter, sorted as blob.cpp inserts them.
        let mut list: Vec<Bound> = Vec::new();
        for (i, e) in self.elements.iter().enumerate() {
            if let Some((t0, t1)) = e.interval(p, d, DEPTH_TOLERANCE) {
                insert(&mut list, i, t0, t1);
            }
        }
        if list.is_empty() {
            return;
        }
        let mut start = list[0].bound;
        if start < SMALL_TOLERANCE {
            start = 0.0;
        }
        for b in &mut list {
            b.bound -= start;
        }
        p += d * start;
        let mut max_bound = list.iter().fold(list[0].bound, |m, b| m.max(b.bound));
        let mut dn = d;
        if max_bound != 0.0 {
            dn = d * max_bound;
            for b in &mut list {
                b.bound /= max_bound;
            }
        } else {
            max_bound = 1.0;
        }
        let mut coeffs = [0.0, 0.0, 0.0, 0.0, -self.threshold];
        let mut element_coeffs = vec![[0.0; 5]; self.elements.len()];
        let mut active = 0;
        for i in 0..list.len() {
            let b = list[i];
            if b.enter {
                active += 1;
                let c = self.elements[b.element].coefficients(p, dn, max_bound);
                element_coeffs[b.element] = c;
                for (a, v) in coeffs.iter_mut().zip(c) {
                    *a += v;
                }
            } else {
                for (a, v) in coeffs.iter_mut().zip(element_coeffs[b.element]) {
                    *a -= v;
                }
                active -= 1;
                if active == 0 {
                    continue;
                }
            }
            if i + 1 < list.len() && (b.bound - list[i + 1].bound).abs() < EPSILON {
                continue;
            }
            let Some(next) = list.get(i + 1) else {
                continue;
            };
            // The quartic on [l, l + w] as a Bézier curve in [0, 1]: no root when all its
            // control values have one sign.
            let l = b.bound;
            let w = next.bound - l;
            let c = coeffs;
            let n0 = c[0] * w * w * w * w;
            let n1 = (c[1] + 4.0 * c[0] * l) * w * w * w;
            let n2 = (3.0 * l * (2.0 * c[0] * l + c[1]) + c[2]) * w * w;
            let n3 = (2.0 * l * (2.0 * l * (c[0] * l + 0.75 * c[1]) + c[2]) + c[3]) * w;
            let n4 = l * (l * (l * (c[0] * l + c[1]) + c[2]) + c[3]) + c[4];
            let dk = [
                n4,
                n4 + 0.25 * n3,
                n4 + 0.5 * (n3 + n2 / 3.0),
                n4 + 0.5 * (1.5 * n3 + n2 + 0.5 * n1),
                n4 + n3 + n2 + n1 + n0,
            ];
            if dk.iter().all(|&v| v >= 0.0) || dk.iter().all(|&v| v <= 0.0) {
                continue;
            }
            let mut roots = [0.0; 4];
            let n = solve_polynomial(&coeffs, &mut roots, self.sturm, ROOT_TOLERANCE);
            for &r in &roots[..n] {
                if r >= b.bound && r <= next.bound {
                    let t = (r * max_bound + start) / len;
                    if t > DEPTH_TOLERANCE && t < MAX_DISTANCE {
                        emit(t, self.normal_at(ray.at(t)));
                    }
                }
            }
        }
    }

    fn density(&self, p: DVec3) -> f64 {
        self.elements.iter().map(|e| e.density(p)).sum()
    }

    pub fn inside(&self, p: DVec3) -> bool {
        self.density(p) > self.threshold - INSIDE_TOLERANCE
    }

    /// Whether points far from every component are inside (a threshold at or below zero).
    pub fn inside_everywhere_else(&self) -> bool {
        0.0 > self.threshold - INSIDE_TOLERANCE
    }

    /// blob.cpp `Normal`: the sum of the elements' parts, +x where it vanishes.
    fn normal_at(&self, p: DVec3) -> DVec3 {
        let n: DVec3 = self.elements.iter().map(|e| e.normal(p)).sum();
        if n.length_squared() == 0.0 {
            DVec3::X
        } else {
            n
        }
    }
}

/// blob.cpp `insert_hit`: adds an element's entry and exit to the sorted list, each after
/// the entries with a smaller bound (and the exit after its own entry).
fn insert(list: &mut Vec<Bound>, element: usize, t0: f64, t1: f64) {
    let k = list
        .iter()
        .position(|b| t0 <= b.bound)
        .unwrap_or(list.len());
    let enter = Bound {
        bound: t0,
        enter: true,
        element,
    };
    let exit = Bound {
        bound: t1,
        enter: false,
        element,
    };
    if k < list.len() {
        list.insert(k, enter);
        let j = list[k + 1..]
            .iter()
            .position(|b| t1 <= b.bound)
            .map_or(list.len(), |j| j + k + 1);
        list.insert(j, exit);
    } else {
        list.push(enter);
        list.push(exit);
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::{Ray, Solid, Transform};
    use super::super::test_util::*;
    use super::super::{BlobComponent, BlobShape, Primitive};
    use glam::DVec3;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    fn sphere(center: DVec3, radius: f64, strength: f64) -> BlobComponent {
        BlobComponent {
            shape: BlobShape::Sphere { center, radius },
            strength,
            transform: None,
        }
    }

    #[test]
    fn one_sphere_component() {
        // strength (1 - d²/r²)² = threshold at d = r sqrt(1 - sqrt(threshold / strength)).
        let (r, s, th): (f64, f64, f64) = (2.0, 1.0, 0.25);
        let surface = r * (1.0 - (th / s).sqrt()).sqrt();
        for sturm in [false, true] {
            let blob = Primitive::Blob {
                threshold: th,
                components: vec![sphere(DVec3::new(0.5, 0.0, 0.0), r, s)],
                sturm,
            };
            let h = hits(blob.clone(), DVec3::new(0.5, 0.0, -5.0), DVec3::Z);
            assert_eq!(h.len(), 2, "{h:?}");
            assert!(
                (h[0].t - (5.0 - surface)).abs() < 1e-7,
                "{} vs {}",
                h[0].t,
                5.0 - surface
            );
            assert!((h[1].t - (5.0 + surface)).abs() < 1e-7);
            close(h[0].normal, -DVec3::Z);
            let solid = Solid::primitive(blob).unwrap();
            assert!(solid.inside(DVec3::new(0.5 + surface * 0.99, 0.0, 0.0)));
            assert!(!solid.inside(DVec3::new(0.5 + surface * 1.01, 0.0, 0.0)));
        }
    }

    #[test]
    fn transformed_sphere_component_and_random_rays() {
        let seed = 0x5eed_0601_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        // A sphere component scaled by 2 along x is the ellipsoid with half-axes 2s, s, s.
        let (r, s, th): (f64, f64, f64) = (1.0, 2.0, 0.5);
        let surface = r * (1.0 - (th / s).sqrt()).sqrt();
        let blob = Solid::primitive(Primitive::Blob {
            threshold: th,
            components: vec![BlobComponent {
                shape: BlobShape::Sphere {
                    center: DVec3::ZERO,
                    radius: r,
                },
                strength: s,
                transform: Some(Transform::scale(DVec3::new(2.0, 1.0, 1.0))),
            }],
            sturm: false,
        })
        .unwrap();
        let ellipsoid = Solid::primitive(Primitive::Sphere {
            center: DVec3::ZERO,
            radius: surface,
        })
        .unwrap()
        .transformed(&Transform::scale(DVec3::new(2.0, 1.0, 1.0)));
        for case in 0..300 {
            let o = DVec3::new(
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
            );
            let target = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
            );
            let ray = Ray::new(o, (target - o) * rng.random_range(0.5..2.0));
            let a = hits_of(&blob, &ray);
            let b = hits_of(&ellipsoid, &ray);
            if b.len() == 2 && (b[1].t - b[0].t) < 1e-3 {
                continue;
            }
            assert_eq!(
                a.len(),
                b.len(),
                "seed {seed:#x} case {case}: {a:?} vs {b:?}"
            );
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x.t - y.t).abs() < 1e-6,
                    "seed {seed:#x} case {case}: {} vs {}",
                    x.t,
                    y.t
                );
                assert!(
                    (x.normal - y.normal).length() < 1e-6,
                    "seed {seed:#x} case {case}: {x:?} vs {y:?}"
                );
            }
        }
    }

    #[test]
    fn cylinder_component_and_two_spheres() {
        // A cylinder component from (0,0,0) to (0,3,0): its surface is a capsule of radius
        // `surface` about the segment.
        let (r, s, th): (f64, f64, f64) = (1.0, 1.0, 0.25);
        let surface = r * (1.0 - (th / s).sqrt()).sqrt();
        let blob = Solid::primitive(Primitive::Blob {
            threshold: th,
            components: vec![BlobComponent {
                shape: BlobShape::Cylinder {
                    base: DVec3::ZERO,
                    apex: DVec3::new(0.0, 3.0, 0.0),
                    radius: r,
                },
                strength: s,
                transform: None,
            }],
            sturm: false,
        })
        .unwrap();
        let h = hits_of(&blob, &Ray::new(DVec3::new(-5.0, 1.0, 0.0), DVec3::X));
        assert_eq!(h.len(), 2, "{h:?}");
        near(h[0].t, 5.0 - surface);
        close(h[0].normal, -DVec3::X);
        let h = hits_of(&blob, &Ray::new(DVec3::new(0.0, 10.0, 0.0), -DVec3::Y));
        assert_eq!(h.len(), 2, "{h:?}");
        assert!((h[0].t - (7.0 - surface)).abs() < 1e-7);
        assert!((h[1].t - (10.0 + surface)).abs() < 1e-7);
        close(h[0].normal, DVec3::Y);
        let b = blob.bounds();
        assert!(b.min.y < -0.99 && b.max.y > 3.99);
        // Two spheres far apart: four hits; close together: they merge into one surface.
        for (gap, want) in [(6.0, 4), (1.0, 2)] {
            let two = Primitive::Blob {
                threshold: 0.5,
                components: vec![
                    sphere(DVec3::new(-gap / 2.0, 0.0, 0.0), 1.5, 1.0),
                    sphere(DVec3::new(gap / 2.0, 0.0, 0.0), 1.5, 1.0),
                ],
                sturm: false,
            };
            let h = hits(two.clone(), DVec3::new(-10.0, 0.0, 0.0), DVec3::X);
            assert_eq!(h.len(), want, "gap {gap}: {h:?}");
            let solid = Solid::primitive(two).unwrap();
            let r = Ray::new(DVec3::new(-10.0, 0.0, 0.0), DVec3::X);
            for hit in &h {
                assert!(solid.inside(r.at(hit.t + 1e-4)) != solid.inside(r.at(hit.t - 1e-4)));
            }
        }
        // A negative component carves a hole.
        let holed = Primitive::Blob {
            threshold: 0.5,
            components: vec![
                sphere(DVec3::ZERO, 2.0, 1.0),
                sphere(DVec3::ZERO, 1.0, -1.0),
            ],
            sturm: false,
        };
        assert_eq!(hits(holed, DVec3::new(-10.0, 0.0, 0.0), DVec3::X).len(), 4);
    }
}
