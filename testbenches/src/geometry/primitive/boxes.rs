//! `box` (POV-Ray 3.7, boxes.cpp): slabs with POV-Ray's side choice when two sides are hit
//! at (nearly) the same depth, and its tolerances.

use super::super::{Aabb, Ray, BOUND_HUGE, EPSILON};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, boxes.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-6;
/// Depths closer than this count as equal when choosing the side (boxes.cpp
/// `CLOSE_TOLERANCE`).
const CLOSE_TOLERANCE: f64 = 1.0e-6;

/// Which side a depth belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    None,
    X0,
    X1,
    Y0,
    Y1,
    Z0,
    Z1,
}

impl Side {
    fn normal(self) -> DVec3 {
        match self {
            Side::X0 => -DVec3::X,
            Side::X1 => DVec3::X,
            Side::Y0 => -DVec3::Y,
            Side::Y1 => DVec3::Y,
            Side::Z0 => -DVec3::Z,
            Side::Z1 => DVec3::Z,
            // POV-Ray stops with "Unknown box side" here; only a ray that starts inside and
            // is parallel to all three slabs' normals could get it.
            Side::None => DVec3::ZERO,
        }
    }

    fn is_x(self) -> bool {
        matches!(self, Side::X0 | Side::X1)
    }

    fn is_y(self) -> bool {
        matches!(self, Side::Y0 | Side::Y1)
    }
}

#[derive(Clone, Debug)]
pub struct BoxShape {
    lo: DVec3,
    hi: DVec3,
}

impl BoxShape {
    /// The corners sorted per axis, as POV-Ray's parser does.
    pub fn new(a: DVec3, b: DVec3) -> Self {
        Self {
            lo: a.min(b),
            hi: a.max(b),
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.lo, self.hi)
    }

    pub fn inside(&self, p: DVec3) -> bool {
        !(p.x < self.lo.x
            || p.x > self.hi.x
            || p.y < self.lo.y
            || p.y > self.hi.y
            || p.z < self.lo.z
            || p.z > self.hi.z)
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        if let Some((t1, s1, t2, s2)) = self.slabs(ray) {
            if t1 > DEPTH_TOLERANCE {
                emit(t1, s1.normal());
            }
            // POV-Ray keeps the far depth without a further check (the slab test already
            // required it to be at least DEPTH_TOLERANCE).
            emit(t2, s2.normal());
        }
    }

    /// The entry and exit depths and sides (boxes.cpp `Box::Intersect`).
    fn slabs(&self, ray: &Ray) -> Option<(f64, Side, f64, Side)> {
        let (p, d) = (ray.origin, ray.dir);
        let (c1, c2) = (self.lo, self.hi);
        let mut smin = Side::None;
        let mut smax = Side::None;
        let mut tmin = 0.0;
        let mut tmax = BOUND_HUGE;

        // x: no side comparison yet.
        if !(-EPSILON..=EPSILON).contains(&d.x) {
            let (far, far_side, near, near_side) = if d.x < 0.0 {
                (c1.x, Side::X0, c2.x, Side::X1)
            } else {
                (c2.x, Side::X1, c1.x, Side::X0)
            };
            let t = (far - p.x) / d.x;
            if t < tmin {
                return None;
            }
            if t <= tmax {
                smax = far_side;
                tmax = t;
            }
            let t = (near - p.x) / d.x;
            if t >= tmin {
                if t > tmax {
                    return None;
                }
                smin = near_side;
                tmin = t;
            }
        } else if p.x < c1.x || p.x > c2.x {
            return None;
        }

        // y and z: a near-tie keeps the side the ray meets more squarely.
        for axis in 1..3 {
            let (dd, pp) = (d[axis], p[axis]);
            let (side_lo, side_hi) = if axis == 1 {
                (Side::Y0, Side::Y1)
            } else {
                (Side::Z0, Side::Z1)
            };
            if !(-EPSILON..=EPSILON).contains(&dd) {
                let (far, far_side, near, near_side) = if dd < 0.0 {
                    (c1[axis], side_lo, c2[axis], side_hi)
                } else {
                    (c2[axis], side_hi, c1[axis], side_lo)
                };
                let ad = dd.abs();
                // Whether this axis wins a tie against the side already chosen.
                let wins = |current: Side| -> bool {
                    if axis == 1 || current.is_x() {
                        ad > d.x.abs()
                    } else if current.is_y() {
                        ad > d.y.abs()
                    } else {
                        false
                    }
                };
                let t = (far - pp) / dd;
                if t < tmin {
                    return None;
                }
                if t <= tmax - CLOSE_TOLERANCE {
                    smax = far_side;
                    tmax = t;
                } else if t <= tmax + CLOSE_TOLERANCE && wins(smax) {
                    smax = far_side;
                }
                let t = (near - pp) / dd;
                if t >= tmin + CLOSE_TOLERANCE {
                    if t > tmax {
                        return None;
                    }
                    smin = near_side;
                    tmin = t;
                } else if t >= tmin - CLOSE_TOLERANCE && wins(smin) {
                    smin = near_side;
                }
            } else if pp < c1[axis] || pp > c2[axis] {
                return None;
            }
        }

        if tmax < DEPTH_TOLERANCE {
            return None;
        }
        Some((tmin, smin, tmax, smax))
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::{Ray, Solid};
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;

    fn unit_box() -> Primitive {
        // Corners given in the "wrong" order are sorted, as POV-Ray's parser does.
        Primitive::Box {
            corner1: DVec3::new(1.0, 1.0, -1.0),
            corner2: DVec3::new(-1.0, -1.0, 1.0),
        }
    }

    #[test]
    fn through_the_middle_along_each_axis() {
        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            let h = hits(unit_box(), -axis * 5.0, axis);
            assert_eq!(h.len(), 2, "{axis}");
            near(h[0].t, 4.0);
            near(h[1].t, 6.0);
            close(h[0].normal, -axis);
            close(h[1].normal, axis);
        }
    }

    #[test]
    fn from_inside_only_the_exit() {
        let h = hits(
            unit_box(),
            DVec3::ZERO,
            DVec3::new(1.0, 0.5, 0.0).normalize(),
        );
        assert_eq!(h.len(), 1);
        close(h[0].normal, DVec3::X);
    }

    #[test]
    fn near_tie_picks_the_squarer_side() {
        // Aimed exactly at the edge x = -1, y = -1: both sides are hit at the same depth;
        // POV-Ray keeps the y side when the ray's y component is the larger.
        let dir = DVec3::new(1.0, 2.0, 0.0).normalize();
        let origin = DVec3::new(-1.0, -1.0, 0.0) - dir * 3.0;
        let h = hits(unit_box(), origin, dir);
        close(h[0].normal, -DVec3::Y);
        let dir = DVec3::new(2.0, 1.0, 0.0).normalize();
        let origin = DVec3::new(-1.0, -1.0, 0.0) - dir * 3.0;
        let h = hits(unit_box(), origin, dir);
        close(h[0].normal, -DVec3::X);
    }

    #[test]
    fn misses_and_inside() {
        assert!(hits(unit_box(), DVec3::new(2.0, 0.0, -5.0), DVec3::Z).is_empty());
        assert!(hits(unit_box(), DVec3::new(0.0, 0.0, 5.0), DVec3::Z).is_empty());
        let s = Solid::primitive(unit_box()).unwrap();
        assert!(s.inside(DVec3::new(0.5, -0.5, 1.0)));
        assert!(!s.inside(DVec3::new(0.5, -0.5, 1.1)));
        assert!(s.clone().inverted().inside(DVec3::new(0.5, -0.5, 1.1)));
        let h = hits_of(
            &s.inverted(),
            &Ray::new(DVec3::new(0.0, 0.0, -5.0), DVec3::Z),
        );
        // POV-Ray doesn't turn a box's normal round when it is inverted.
        close(h[0].normal, -DVec3::Z);
    }
}
