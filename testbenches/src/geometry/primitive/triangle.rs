//! `triangle` and `smooth_triangle` (POV-Ray 3.7, triangle.cpp): the plane hit, then the
//! three edge tests in the projection that drops the normal's dominant axis (POV-Ray's own
//! test, not a watertight one); the smooth triangle interpolates its vertex normals as
//! POV-Ray does.

use super::super::{Aabb, Ray, EPSILON, MAX_DISTANCE};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, triangle.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-6;

/// POV-Ray 3.7's warning for a degenerate triangle (parse.cpp).
pub const DEGENERATE_WARNING: &str = "Degenerate triangle. Please remove.";

/// The axis of the largest of three values, POV-Ray's `max3_coordinate` (ties go to the
/// later axis).
fn max3_axis(x: f64, y: f64, z: f64) -> usize {
    if x > y {
        if x > z {
            0
        } else {
            2
        }
    } else if y > z {
        1
    } else {
        2
    }
}

#[derive(Clone, Debug)]
pub struct Triangle {
    p1: DVec3,
    p2: DVec3,
    p3: DVec3,
    normal: DVec3,
    distance: f64,
    axis: usize,
    pub degenerate: bool,
}

impl Triangle {
    /// triangle.cpp `Compute_Triangle`; also reports whether it swapped p1 and p2.
    fn compute(p1: DVec3, p2: DVec3, p3: DVec3) -> (Self, bool) {
        let n = (p1 - p2).cross(p3 - p2);
        let len = n.length();
        if len == 0.0 {
            let t = Self {
                p1,
                p2,
                p3,
                normal: DVec3::Y,
                distance: 0.0,
                axis: 1,
                degenerate: true,
            };
            return (t, false);
        }
        let normal = n / len;
        let distance = -normal.dot(p1);
        let axis = max3_axis(normal.x.abs(), normal.y.abs(), normal.z.abs());
        // The two axes kept by the projection.
        let (a, b) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let swap = (p2[a] - p3[a]) * (p2[b] - p1[b]) < (p2[b] - p3[b]) * (p2[a] - p1[a]);
        let (p1, p2) = if swap { (p2, p1) } else { (p1, p2) };
        let t = Self {
            p1,
            p2,
            p3,
            normal,
            distance,
            axis,
            degenerate: false,
        };
        (t, swap)
    }

    pub fn new(p1: DVec3, p2: DVec3, p3: DVec3) -> Self {
        Self::compute(p1, p2, p3).0
    }

    pub fn bounds(&self) -> Aabb {
        if self.degenerate {
            return Aabb::EMPTY;
        }
        let e = DVec3::splat(EPSILON);
        Aabb::new(
            self.p1.min(self.p2).min(self.p3) - e,
            self.p1.max(self.p2).max(self.p3) + e,
        )
    }

    /// The depth of the hit, if any (triangle.cpp `Triangle::Intersect`).
    fn depth(&self, ray: &Ray) -> Option<f64> {
        if self.degenerate {
            return None;
        }
        let nd = self.normal.dot(ray.dir);
        if nd.abs() < EPSILON {
            return None;
        }
        let no = self.normal.dot(ray.origin);
        let depth = -(self.distance + no) / nd;
        if !(DEPTH_TOLERANCE..=MAX_DISTANCE).contains(&depth) {
            return None;
        }
        let (a, b) = match self.axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let s = ray.origin[a] + depth * ray.dir[a];
        let t = ray.origin[b] + depth * ray.dir[b];
        let (p1, p2, p3) = (self.p1, self.p2, self.p3);
        let outside = |q: DVec3, r: DVec3| (q[a] - s) * (q[b] - r[b]) < (q[b] - t) * (q[a] - r[a]);
        if outside(p2, p1) || outside(p3, p2) || outside(p1, p3) {
            return None;
        }
        Some(depth)
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        if let Some(t) = self.depth(ray) {
            emit(t, self.normal);
        }
    }
}

#[derive(Clone, Debug)]
pub struct SmoothTriangle {
    tri: Triangle,
    n1: DVec3,
    n2: DVec3,
    n3: DVec3,
    perp: DVec3,
    v_axis: usize,
    /// POV-Ray flags a smooth triangle whose vertex normals are not all on one side of its
    /// plane as degenerate, and never hits it.
    smooth_degenerate: bool,
}

impl SmoothTriangle {
    /// parse.cpp `Parse_Smooth_Triangle` (vertex normals normalized, a zero one makes the
    /// triangle degenerate) and triangle.cpp `SmoothTriangle::Compute_Triangle`.
    pub fn new(p: [DVec3; 3], n: [DVec3; 3]) -> Self {
        Self::with_normals(
            p,
            n.map(|v| if v.length() == 0.0 { v } else { v.normalize() }),
        )
    }

    /// The same with the vertex normals as given (a mesh's, normalized where it was read and
    /// then carried through its transform, so that interpolating them is the transform of
    /// interpolating the originals).
    pub fn with_normals(p: [DVec3; 3], n: [DVec3; 3]) -> Self {
        let zero_normal = n.iter().any(|v| v.length() == 0.0);
        let (tri, swap) = Triangle::compute(p[0], p[1], p[2]);
        let (n1, n2) = if swap { (n[1], n[0]) } else { (n[0], n[1]) };
        let n3 = n[2];
        let mut s = Self {
            tri,
            n1,
            n2,
            n3,
            perp: DVec3::ZERO,
            v_axis: 0,
            smooth_degenerate: zero_normal,
        };
        if !s.tri.degenerate && !zero_normal {
            s.compute_smooth();
        }
        s
    }

    /// triangle.cpp `Compute_Smooth_Triangle`.
    fn compute_smooth(&mut self) {
        let (p1, p2, p3) = (self.tri.p1, self.tri.p2, self.tri.p3);
        let e = p3 - p2;
        self.v_axis = max3_axis(e.x.abs(), e.y.abs(), e.z.abs());
        let dir23 = (p2 - p3).normalize();
        let from3 = p1 - p3;
        let foot = dir23 * from3.dot(dir23);
        let perp = (foot - from3).normalize();
        let u_den = from3.dot(perp);
        self.perp = perp / -u_den;
        let nv = self.tri.normal;
        let (x, y, z) = (nv.dot(self.n1), nv.dot(self.n2), nv.dot(self.n3));
        let same_side = (x < 0.0 && y < 0.0 && z < 0.0) || (x > 0.0 && y > 0.0 && z > 0.0);
        if !same_side {
            self.smooth_degenerate = true;
        }
    }

    pub fn degenerate(&self) -> bool {
        self.tri.degenerate || self.smooth_degenerate
    }

    pub fn bounds(&self) -> Aabb {
        if self.degenerate() {
            return Aabb::EMPTY;
        }
        self.tri.bounds()
    }

    /// triangle.cpp `SmoothTriangle::Normal` at the point `p` of the triangle.
    pub fn normal_at(&self, p: DVec3) -> DVec3 {
        let from1 = p - self.tri.p1;
        let u = from1.dot(self.perp);
        if u < EPSILON {
            return self.n1;
        }
        let a = self.v_axis;
        let (p1, p2, p3) = (self.tri.p1, self.tri.p2, self.tri.p3);
        let v = (from1[a] / u + p1[a] - p2[a]) / (p3[a] - p2[a]);
        (self.n1 + u * (self.n2 - self.n1 + v * (self.n3 - self.n2))).normalize()
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        if self.smooth_degenerate {
            return;
        }
        if let Some(t) = self.tri.depth(ray) {
            emit(t, self.normal_at(ray.at(t)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::Solid;
    use super::super::test_util::*;
    use super::super::{Primitive, Shape};
    use super::*;

    #[test]
    fn flat_triangle() {
        let t = Primitive::Triangle {
            p1: DVec3::ZERO,
            p2: DVec3::X,
            p3: DVec3::Y,
        };
        let h = hits(t.clone(), DVec3::new(0.25, 0.25, -2.0), DVec3::Z);
        assert_eq!(h.len(), 1);
        near(h[0].t, 2.0);
        // (p1 - p2) x (p3 - p2) = (-1,0,0) x (-1,1,0) = (0,0,-1).
        close(h[0].normal, -DVec3::Z);
        assert!(hits(t.clone(), DVec3::new(0.75, 0.75, -2.0), DVec3::Z).is_empty());
        assert!(hits(t.clone(), DVec3::new(-0.1, 0.5, -2.0), DVec3::Z).is_empty());
        assert!(!Solid::primitive(t).unwrap().inside(DVec3::splat(0.1)));
        // Either winding is hit.
        let r = Primitive::Triangle {
            p1: DVec3::ZERO,
            p2: DVec3::Y,
            p3: DVec3::X,
        };
        assert_eq!(hits(r, DVec3::new(0.25, 0.25, -2.0), DVec3::Z).len(), 1);
        let d = Shape::new(Primitive::Triangle {
            p1: DVec3::ZERO,
            p2: DVec3::X,
            p3: DVec3::X * 2.0,
        })
        .unwrap();
        assert_eq!(d.warnings(), &[DEGENERATE_WARNING]);
    }

    #[test]
    fn smooth_triangle_interpolates() {
        let n1 = DVec3::new(-1.0, 0.0, -1.0).normalize();
        let n2 = DVec3::new(1.0, 0.0, -1.0).normalize();
        let n3 = DVec3::new(0.0, 1.0, -1.0).normalize();
        let t = Primitive::SmoothTriangle {
            p1: DVec3::ZERO,
            n1,
            p2: DVec3::X,
            n2,
            p3: DVec3::Y,
            n3,
        };
        // At the vertices the vertex normals, in between their blend.
        let rough = |a: DVec3, b: DVec3| assert!((a - b).length() < 1e-6, "{a} != {b}");
        rough(
            hits(t.clone(), DVec3::new(1e-7, 1e-7, -1.0), DVec3::Z)[0].normal,
            n1,
        );
        rough(
            hits(t.clone(), DVec3::new(1.0 - 2e-7, 1e-7, -1.0), DVec3::Z)[0].normal,
            n2,
        );
        let mid = hits(t.clone(), DVec3::new(0.5, 0.0 + 1e-12, -1.0), DVec3::Z)[0].normal;
        close(mid, (n1 + n2).normalize());
        let c = hits(t, DVec3::new(1.0 / 3.0, 1.0 / 3.0, -1.0), DVec3::Z)[0].normal;
        close(c, (n1 + n2 + n3).normalize());
    }

    #[test]
    fn smooth_triangle_with_normals_on_both_sides_is_never_hit() {
        let t = Primitive::SmoothTriangle {
            p1: DVec3::ZERO,
            n1: DVec3::Z,
            p2: DVec3::X,
            n2: -DVec3::Z,
            p3: DVec3::Y,
            n3: DVec3::Z,
        };
        let s = Shape::new(t.clone()).unwrap();
        assert_eq!(s.warnings(), &[DEGENERATE_WARNING]);
        assert!(hits(t, DVec3::new(0.25, 0.25, -2.0), DVec3::Z).is_empty());
    }
}
