//! `plane` (POV-Ray 3.7, planes.cpp). Inverting a plane turns its normal and distance
//! around (planes.cpp `Plane::Invert`), so the normal of an inverted plane points the other
//! way.

use super::super::{Aabb, Ray, EPSILON, MAX_DISTANCE};
use super::GeometryError;
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, planes.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-6;

#[derive(Clone, Debug)]
pub struct Plane {
    /// Unit normal.
    normal: DVec3,
    /// POV-Ray's `Distance`: the plane is `normal · p + distance = 0`.
    distance: f64,
}

impl Plane {
    /// `plane { normal, d }` as POV-Ray's parser sets it up (normal normalized,
    /// `Distance = -d`).
    pub fn new(normal: DVec3, d: f64) -> Result<Self, GeometryError> {
        let len = normal.length();
        if len < EPSILON {
            return Err(GeometryError::DegeneratePlane);
        }
        Ok(Self {
            normal: normal / len,
            distance: -d,
        })
    }

    fn oriented(&self, inverted: bool) -> (DVec3, f64) {
        if inverted {
            (-self.normal, -self.distance)
        } else {
            (self.normal, self.distance)
        }
    }

    pub fn intersect(&self, ray: &Ray, inverted: bool, emit: &mut impl FnMut(f64, DVec3)) {
        let (n, dist) = self.oriented(inverted);
        let nd = n.dot(ray.dir);
        if nd.abs() < EPSILON {
            return;
        }
        let t = -(n.dot(ray.origin) + dist) / nd;
        if (DEPTH_TOLERANCE..=MAX_DISTANCE).contains(&t) {
            emit(t, n);
        }
    }

    pub fn inside(&self, p: DVec3, inverted: bool) -> bool {
        let (n, dist) = self.oriented(inverted);
        p.dot(n) + dist < EPSILON
    }

    /// The plane itself: unbounded, flat along an axis it is perpendicular to.
    pub fn surface_bounds(&self) -> Aabb {
        let mut b = Aabb::INFINITE;
        for i in 0..3 {
            if self.normal[i].abs() == 1.0 {
                let at = -self.distance * self.normal[i];
                b.min[i] = at;
                b.max[i] = at;
            }
        }
        b
    }

    /// The half-space inside: bounded on one side along an axis it is perpendicular to.
    pub fn inside_bounds(&self, inverted: bool) -> Aabb {
        let (n, dist) = self.oriented(inverted);
        let mut b = Aabb::INFINITE;
        for i in 0..3 {
            if n[i] == 1.0 {
                b.max[i] = -dist + EPSILON;
            } else if n[i] == -1.0 {
                b.min[i] = dist - EPSILON;
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::Solid;
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;

    #[test]
    fn hit_normal_and_inside() {
        let p = Primitive::Plane {
            normal: DVec3::new(0.0, 2.0, 0.0),
            distance: -1.0,
        };
        let h = hits(p.clone(), DVec3::new(0.0, 3.0, 0.0), -DVec3::Y);
        assert_eq!(h.len(), 1);
        near(h[0].t, 4.0);
        close(h[0].normal, DVec3::Y);
        assert!(hits(p.clone(), DVec3::new(0.0, 3.0, 0.0), DVec3::X).is_empty());
        let s = Solid::primitive(p).unwrap();
        assert!(s.inside(DVec3::new(5.0, -2.0, 1.0)));
        assert!(!s.inside(DVec3::new(5.0, 0.0, 1.0)));
        let inv = s.clone().inverted();
        assert!(inv.inside(DVec3::new(5.0, 0.0, 1.0)));
        let h = hits_of(
            &inv,
            &super::super::super::Ray::new(DVec3::new(0.0, 3.0, 0.0), -DVec3::Y),
        );
        close(h[0].normal, -DVec3::Y);
        assert!((s.bounds().min.y + 1.0).abs() < 1e-8);
        assert!((s.bounds().max.y + 1.0).abs() < 1e-8);
        assert_eq!(s.inside_bounds().min.y, f64::NEG_INFINITY);
    }
}
