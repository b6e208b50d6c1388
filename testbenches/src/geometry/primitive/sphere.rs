//! `sphere` (POV-Ray 3.7, spheres.cpp). The ray is always treated as POV-Ray treats the ray
//! of a transformed sphere (its "ellipsoid" path): the direction is normalized, the minimum
//! depth applies to that unit-speed distance, and the depth is scaled back.

use super::super::{Aabb, Ray, EPSILON, MAX_DISTANCE};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, spheres.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-6;

#[derive(Clone, Debug)]
pub struct Sphere {
    center: DVec3,
    radius: f64,
}

impl Sphere {
    pub fn new(center: DVec3, radius: f64) -> Self {
        Self { center, radius }
    }

    pub fn bounds(&self) -> Aabb {
        let r = DVec3::splat(self.radius.abs());
        Aabb::new(self.center - r, self.center + r)
    }

    /// The two depths along a unit-direction ray, when the ray meets the sphere ahead
    /// (spheres.cpp `Sphere::Intersect`).
    fn depths(&self, origin: DVec3, dir: DVec3) -> Option<(f64, f64)> {
        let r2 = self.radius * self.radius;
        let oc = self.center - origin;
        let oc2 = oc.dot(oc);
        let closest = oc.dot(dir);
        if oc2 >= r2 && closest < EPSILON {
            return None;
        }
        let half_chord2 = r2 - oc2 + closest * closest;
        if half_chord2 > EPSILON {
            let h = half_chord2.sqrt();
            Some((closest - h, closest + h))
        } else {
            None
        }
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let len = ray.dir.length();
        let dir = ray.dir / len;
        if let Some((d1, d2)) = self.depths(ray.origin, dir) {
            for d in [d1, d2] {
                if d > DEPTH_TOLERANCE && d < MAX_DISTANCE {
                    let p = ray.origin + dir * d;
                    emit(d / len, p - self.center);
                }
            }
        }
    }

    pub fn inside(&self, p: DVec3) -> bool {
        let oc = self.center - p;
        oc.dot(oc) < self.radius * self.radius
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;

    #[test]
    fn through_the_middle() {
        let h = hits(
            Primitive::Sphere {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 2.0,
            },
            DVec3::ZERO,
            DVec3::Z,
        );
        assert_eq!(h.len(), 2);
        near(h[0].t, 3.0);
        near(h[1].t, 7.0);
        close(h[0].normal, -DVec3::Z);
        close(h[1].normal, DVec3::Z);
        close(h[1].point, DVec3::new(0.0, 0.0, 7.0));
    }

    #[test]
    fn from_inside_and_behind() {
        let s = Primitive::Sphere {
            center: DVec3::ZERO,
            radius: 1.0,
        };
        let h = hits(s.clone(), DVec3::ZERO, DVec3::X);
        assert_eq!(h.len(), 1);
        near(h[0].t, 1.0);
        assert!(hits(s.clone(), DVec3::new(0.0, 0.0, 3.0), DVec3::Z).is_empty());
        // A non-unit direction: t stays in its units.
        let h = hits(s, DVec3::new(0.0, 0.0, -3.0), DVec3::new(0.0, 0.0, 2.0));
        near(h[0].t, 1.0);
        near(h[1].t, 2.0);
    }
}
