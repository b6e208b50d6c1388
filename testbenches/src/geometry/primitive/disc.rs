//! `disc` (POV-Ray 3.7, discs.cpp): tested in its canonical frame (the z = 0 plane) with the
//! hole; its inside is the half-space behind the normal.

use super::super::{Aabb, Ray, Transform, EPSILON, MAX_DISTANCE, SMALL_TOLERANCE};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, discs.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-6;

#[derive(Clone, Debug)]
pub struct Disc {
    frame: Transform,
    normal: DVec3,
    outer2: f64,
    inner2: f64,
}

impl Disc {
    pub fn new(center: DVec3, normal: DVec3, radius: f64, hole_radius: f64) -> Self {
        let normal = normal.normalize();
        Self {
            frame: Transform::coordinate(center, normal, 1.0, 1.0),
            normal,
            outer2: radius * radius,
            inner2: hole_radius * hole_radius,
        }
    }

    pub fn bounds(&self) -> Aabb {
        let r = self.outer2.sqrt();
        Aabb::new(
            DVec3::new(-r, -r, -SMALL_TOLERANCE),
            DVec3::new(r, r, SMALL_TOLERANCE),
        )
        .transformed(&self.frame)
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let p = self.frame.inverse_transform_point(ray.origin);
        let d = self.frame.inverse_transform_direction(ray.dir);
        let len = d.length();
        let d = d / len;
        if d.z.abs() > EPSILON {
            let t = -p.z / d.z;
            if t >= 0.0 {
                let (u, v) = (p.x + t * d.x, p.y + t * d.y);
                let r2 = u * u + v * v;
                if r2 >= self.inner2 && r2 <= self.outer2 {
                    let depth = t / len;
                    if depth > DEPTH_TOLERANCE && depth < MAX_DISTANCE {
                        emit(depth, self.normal);
                    }
                }
            }
        }
    }

    pub fn inside(&self, point: DVec3) -> bool {
        self.frame.inverse_transform_point(point).z < 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::Solid;
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;

    #[test]
    fn disc_with_hole() {
        let d = Primitive::Disc {
            center: DVec3::new(0.0, 1.0, 0.0),
            normal: DVec3::new(0.0, 3.0, 0.0),
            radius: 2.0,
            hole_radius: 1.0,
        };
        let h = hits(d.clone(), DVec3::new(1.5, 5.0, 0.0), -DVec3::Y);
        assert_eq!(h.len(), 1);
        near(h[0].t, 4.0);
        close(h[0].normal, DVec3::Y);
        assert!(hits(d.clone(), DVec3::new(0.5, 5.0, 0.0), -DVec3::Y).is_empty());
        assert!(hits(d.clone(), DVec3::new(2.5, 5.0, 0.0), -DVec3::Y).is_empty());
        let s = Solid::primitive(d).unwrap();
        assert!(s.inside(DVec3::new(9.0, 0.5, 0.0)));
        assert!(!s.inside(DVec3::new(9.0, 1.5, 0.0)));
    }
}
