//! `cone` and `cylinder` (POV-Ray 3.7, cones.cpp): tested in POV-Ray's canonical frame (the
//! unit cylinder `x² + y² = 1, 0 <= z <= 1`, or the cone `x² + y² = z²,
//! dist <= z <= 1` with the wider end at `z = 1`), with end caps unless `open`.

use super::super::{Aabb, Ray, Transform, EPSILON, MAX_DISTANCE};
use super::GeometryError;
use glam::DVec3;

/// Minimal depth in the canonical frame (POV-Ray 3.7, cones.cpp `Cone_Tolerance`).
const CONE_TOLERANCE: f64 = 1.0e-9;

/// Which part was hit (cones.cpp `BASE_HIT`, `CAP_HIT`, `SIDE_HIT`).
#[derive(Clone, Copy)]
enum Part {
    Base,
    Cap,
    Side,
}

#[derive(Clone, Debug)]
pub struct Cone {
    /// Canonical frame to the shape's frame.
    frame: Transform,
    cylinder: bool,
    /// The canonical z of the narrow end (0 for a cylinder).
    dist: f64,
    closed: bool,
}

impl Cone {
    /// `cylinder { base, cap, radius }` (cones.cpp `Compute_Cylinder_Data`: POV-Ray puts
    /// the canonical z = 0 at the second point).
    pub fn new_cylinder(
        base: DVec3,
        cap: DVec3,
        radius: f64,
        open: bool,
    ) -> Result<Self, GeometryError> {
        Self::cylinder_frame(base, cap, radius, !open)
    }

    fn cylinder_frame(
        apex: DVec3,
        base: DVec3,
        radius: f64,
        closed: bool,
    ) -> Result<Self, GeometryError> {
        let axis = apex - base;
        let len = axis.length();
        if len < EPSILON {
            return Err(GeometryError::DegenerateCone);
        }
        Ok(Self {
            frame: Transform::coordinate(base, axis / len, radius, len),
            cylinder: true,
            dist: 0.0,
            closed,
        })
    }

    /// `cone { base, base_radius, cap, cap_radius }` (cones.cpp `Compute_Cone_Data`,
    /// including its turning nearly-equal radii into a cylinder).
    pub fn new(
        base: DVec3,
        base_radius: f64,
        cap: DVec3,
        cap_radius: f64,
        open: bool,
    ) -> Result<Self, GeometryError> {
        // POV-Ray's names: the first end is its "apex", the second its "base".
        let (mut apex, mut apex_r, mut bot, mut bot_r) = (base, base_radius, cap, cap_radius);
        let closed = !open;
        let mut axis = apex - bot;
        let len = axis.length();
        if len < EPSILON {
            return Err(GeometryError::DegenerateCone);
        }
        axis /= len;
        if (apex_r - bot_r).abs() < EPSILON {
            return Self::cylinder_frame(apex, bot, apex_r, closed);
        }
        if apex_r < bot_r {
            std::mem::swap(&mut apex, &mut bot);
            std::mem::swap(&mut apex_r, &mut bot_r);
            axis = -axis;
        }
        let tmpf = bot_r * len / (apex_r - bot_r);
        let origin = bot - axis * tmpf;
        let tlen = tmpf + len;
        if (apex_r - bot_r) * len / tlen < EPSILON {
            return Self::cylinder_frame(apex, bot, apex_r, closed);
        }
        Ok(Self {
            frame: Transform::coordinate(origin, axis, apex_r, tlen),
            cylinder: false,
            dist: tmpf / tlen,
            closed,
        })
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(DVec3::new(-1.0, -1.0, self.dist), DVec3::ONE).transformed(&self.frame)
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let p = self.frame.inverse_transform_point(ray.origin);
        let d = self.frame.inverse_transform_direction(ray.dir);
        let len = d.length();
        let d = d / len;
        let mut hit = |t: f64, part: Part| {
            let q = p + d * t;
            let n = match part {
                Part::Side if self.cylinder => DVec3::new(q.x, q.y, 0.0),
                Part::Side => DVec3::new(q.x, q.y, -q.z),
                Part::Base => -DVec3::Z,
                Part::Cap => DVec3::Z,
            };
            emit(t / len, self.frame.transform_normal(n));
        };
        let ok = |t: f64| t > CONE_TOLERANCE && t < MAX_DISTANCE;
        if self.cylinder {
            let a = d.x * d.x + d.y * d.y;
            if a > EPSILON {
                let b = p.x * d.x + p.y * d.y;
                let c = p.x * p.x + p.y * p.y - 1.0;
                let disc = b * b - a * c;
                if disc >= 0.0 {
                    let s = disc.sqrt();
                    for t in [(-b + s) / a, (-b - s) / a] {
                        let z = p.z + t * d.z;
                        if ok(t) && (0.0..=1.0).contains(&z) {
                            hit(t, Part::Side);
                        }
                    }
                }
            }
        } else {
            let a = d.x * d.x + d.y * d.y - d.z * d.z;
            let b = d.x * p.x + d.y * p.y - d.z * p.z;
            let c = p.x * p.x + p.y * p.y - p.z * p.z;
            if a.abs() < EPSILON {
                if b.abs() > EPSILON {
                    let t = -0.5 * c / b;
                    let z = p.z + t * d.z;
                    if ok(t) && z >= self.dist && z <= 1.0 {
                        hit(t, Part::Side);
                    }
                }
            } else {
                let disc = b * b - a * c;
                if disc >= 0.0 {
                    let s = disc.sqrt();
                    for t in [(-b - s) / a, (-b + s) / a] {
                        let z = p.z + t * d.z;
                        if ok(t) && z >= self.dist && z <= 1.0 {
                            hit(t, Part::Side);
                        }
                    }
                }
            }
        }
        if self.closed && d.z.abs() > EPSILON {
            let t = (1.0 - p.z) / d.z;
            let (u, v) = (p.x + t * d.x, p.y + t * d.y);
            if u * u + v * v <= 1.0 && ok(t) {
                hit(t, Part::Cap);
            }
            let t = (self.dist - p.z) / d.z;
            let (u, v) = (p.x + t * d.x, p.y + t * d.y);
            let r2 = if self.cylinder {
                1.0
            } else {
                self.dist * self.dist
            };
            if u * u + v * v <= r2 && ok(t) {
                hit(t, Part::Base);
            }
        }
    }

    pub fn inside(&self, point: DVec3) -> bool {
        let offset = if self.closed { -EPSILON } else { EPSILON };
        let q = self.frame.inverse_transform_point(point);
        let w2 = q.x * q.x + q.y * q.y;
        if self.cylinder {
            !(w2 > 1.0 + offset || q.z < 0.0 - offset || q.z > 1.0 + offset)
        } else {
            !(w2 > q.z * q.z + offset || q.z < self.dist - offset || q.z > 1.0 + offset)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::Solid;
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;

    fn cyl(open: bool) -> Primitive {
        Primitive::Cylinder {
            base: DVec3::ZERO,
            cap: DVec3::new(0.0, 2.0, 0.0),
            radius: 1.0,
            open,
        }
    }

    #[test]
    fn cylinder_side_and_caps() {
        let h = hits(cyl(false), DVec3::new(-5.0, 1.0, 0.0), DVec3::X);
        assert_eq!(h.len(), 2);
        near(h[0].t, 4.0);
        near(h[1].t, 6.0);
        close(h[0].normal, -DVec3::X);
        close(h[1].normal, DVec3::X);
        let h = hits(cyl(false), DVec3::new(0.5, 5.0, 0.0), -DVec3::Y);
        assert_eq!(h.len(), 2);
        near(h[0].t, 3.0);
        near(h[1].t, 5.0);
        close(h[0].normal, DVec3::Y);
        close(h[1].normal, -DVec3::Y);
        assert!(hits(cyl(true), DVec3::new(0.5, 5.0, 0.0), -DVec3::Y).is_empty());
        let s = Solid::primitive(cyl(false)).unwrap();
        assert!(s.inside(DVec3::new(0.5, 1.9, 0.5)));
        assert!(!s.inside(DVec3::new(0.5, 2.1, 0.5)));
    }

    #[test]
    fn cone_side_normal_and_caps() {
        // Radius 2 at y = 0 down to 1 at y = 1: the side leans at 45 degrees.
        let c = Primitive::Cone {
            base: DVec3::ZERO,
            base_radius: 2.0,
            cap: DVec3::Y,
            cap_radius: 1.0,
            open: false,
        };
        let h = hits(c.clone(), DVec3::new(-5.0, 0.5, 0.0), DVec3::X);
        assert_eq!(h.len(), 2);
        near(h[0].t, 3.5);
        near(h[1].t, 6.5);
        close(h[0].normal, DVec3::new(-1.0, 1.0, 0.0).normalize());
        let h = hits(c.clone(), DVec3::new(0.0, 5.0, 0.0), -DVec3::Y);
        assert_eq!(h.len(), 2);
        close(h[0].normal, DVec3::Y);
        close(h[1].normal, -DVec3::Y);
        near(h[1].t, 5.0);
        let s = Solid::primitive(c).unwrap();
        assert!(s.inside(DVec3::new(1.4, 0.5, 0.0)));
        assert!(!s.inside(DVec3::new(1.6, 0.5, 0.0)));
        // Equal radii make a cylinder, as POV-Ray does.
        let e = Primitive::Cone {
            base: DVec3::ZERO,
            base_radius: 1.0,
            cap: DVec3::Y,
            cap_radius: 1.0,
            open: true,
        };
        let h = hits(e, DVec3::new(-5.0, 0.5, 0.0), DVec3::X);
        near(h[0].t, 4.0);
    }

    #[test]
    fn pointed_cone() {
        let c = Primitive::Cone {
            base: DVec3::ZERO,
            base_radius: 1.0,
            cap: DVec3::Y,
            cap_radius: 0.0,
            open: false,
        };
        let h = hits(c, DVec3::new(0.0, 5.0, 0.0), -DVec3::Y);
        // The apex (a cap of radius 0 is still tested) and the base.
        assert!(!h.is_empty());
        near(h.last().unwrap().t, 5.0);
        close(h.last().unwrap().normal, -DVec3::Y);
    }
}
