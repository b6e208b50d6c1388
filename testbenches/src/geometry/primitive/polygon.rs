//! `polygon` (POV-Ray 3.7, polygon.cpp and the parser's closing of the point list): the
//! points are moved into their plane's 2-D frame once, and a hit in the plane is kept by the
//! crossings test POV-Ray uses (which handles several closed sub-polygons in one list).

use super::super::{Aabb, Ray, Transform, EPSILON, MAX_DISTANCE, SMALL_TOLERANCE};
use super::GeometryError;
use glam::{DVec2, DVec3};

/// Minimal intersection depth (POV-Ray 3.7, polygon.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-8;
/// Values below this are zero (polygon.cpp `ZERO_TOLERANCE`).
const ZERO_TOLERANCE: f64 = 1.0e-10;

/// POV-Ray 3.7's warning for an unclosed point list (parse.cpp `Parse_Polygon`).
pub const NOT_CLOSED_WARNING: &str = "Polygon not closed. Closing it.";

#[derive(Clone, Debug)]
pub struct Polygon {
    /// The polygon's 2-D frame (z = 0 is its plane) to the shape's frame.
    frame: Transform,
    normal: DVec3,
    points: Vec<DVec2>,
    degenerate: bool,
}

impl Polygon {
    pub fn new(input: &[DVec3], warnings: &mut Vec<&'static str>) -> Result<Self, GeometryError> {
        if input.len() < 3 {
            return Err(GeometryError::PolygonTooFewPoints);
        }
        let mut pts = input.to_vec();
        let n = pts.len();
        // Close the list as POV-Ray's parser does: a point equal (within EPSILON) to the
        // start of the current sub-polygon closes it (and is made exactly equal), and the
        // next point starts a new one.
        let mut start = pts[0];
        let mut closed = false;
        let mut i = 1;
        while i < n {
            closed = false;
            let q = pts[i];
            if (start.x - q.x).abs() < EPSILON
                && (start.y - q.y).abs() < EPSILON
                && (start.z - q.z).abs() < EPSILON
            {
                pts[i] = start;
                i += 1;
                if i < n {
                    start = pts[i];
                }
                closed = true;
            }
            i += 1;
        }
        if !closed {
            warnings.push(NOT_CLOSED_WARNING);
            pts.push(start);
        }
        Ok(Self::compute(&pts))
    }

    /// polygon.cpp `Compute_Polygon`.
    fn compute(pts: &[DVec3]) -> Self {
        let n = pts.len();
        let o = pts[0];
        let mut degenerate = false;
        let mut u = DVec3::ZERO;
        let mut i = 1;
        while i < n {
            u = pts[i] - o;
            if u.length_squared() > EPSILON {
                break;
            }
            i += 1;
        }
        if i == n {
            degenerate = true;
        }
        let mut v = DVec3::ZERO;
        let mut w = DVec3::ZERO;
        i += 1;
        let mut found = false;
        while i < n {
            v = pts[i] - o;
            w = u.cross(v);
            if v.length_squared() > EPSILON && w.length_squared() > EPSILON {
                found = true;
                break;
            }
            i += 1;
        }
        if !found {
            degenerate = true;
        }
        if degenerate {
            return Self {
                frame: Transform::identity(),
                normal: DVec3::Z,
                points: Vec::new(),
                degenerate,
            };
        }
        let u0 = v.cross(w);
        let v0 = w.cross(u0);
        let (u, v, w) = (u0.normalize(), v0.normalize(), w.normalize());
        // The shape's frame to the polygon's: move o to the origin, then onto (u, v, w).
        let to_plane = Transform::translate(-o).then(
            &Transform::from_rows([
                [u.x, v.x, w.x, 0.0],
                [u.y, v.y, w.y, 0.0],
                [u.z, v.z, w.z, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ])
            .unwrap_or_default(),
        );
        let mut points = Vec::with_capacity(n);
        for p in pts {
            let q = *p - o;
            if q.dot(w).abs() > ZERO_TOLERANCE {
                degenerate = true;
            }
            points.push(DVec2::new(q.dot(u), q.dot(v)));
        }
        let frame = to_plane.inverse();
        let normal = frame.transform_normal(DVec3::Z).normalize();
        Self {
            frame,
            normal,
            points,
            degenerate,
        }
    }

    pub fn bounds(&self) -> Aabb {
        if self.degenerate {
            return Aabb::EMPTY;
        }
        let mut b = Aabb::from_points(
            self.points
                .iter()
                .map(|p| self.frame.transform_point(p.extend(0.0))),
        );
        for i in 0..3 {
            if (b.max[i] - b.min[i]).abs() < SMALL_TOLERANCE {
                b.min[i] -= SMALL_TOLERANCE;
                b.max[i] += SMALL_TOLERANCE;
            }
        }
        b
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        if self.degenerate {
            return;
        }
        let p = self.frame.inverse_transform_point(ray.origin);
        let d = self.frame.inverse_transform_direction(ray.dir);
        let len = d.length();
        let d = d / len;
        if d.z.abs() < ZERO_TOLERANCE {
            return;
        }
        let depth = -p.z / d.z;
        if !(DEPTH_TOLERANCE..=MAX_DISTANCE).contains(&depth) {
            return;
        }
        let x = p.x + depth * d.x;
        let y = p.y + depth * d.y;
        if in_polygon(&self.points, x, y) {
            emit(depth / len, self.normal);
        }
    }
}

/// The crossings test of polygon.cpp `in_polygon`: count the edges a +x ray from `(tx, ty)`
/// crosses; a vertex equal to the current sub-polygon's first vertex ends that sub-polygon
/// and the next vertex starts a new one.
fn in_polygon(pts: &[DVec2], tx: f64, ty: f64) -> bool {
    let number = pts.len();
    let mut v0 = 0;
    let mut v1 = 1;
    let mut first = 0;
    let mut yflag0 = pts[v0].y >= ty;
    let mut inside = false;
    let mut i = 1;
    while i < number {
        let (a, b) = (pts[v0], pts[v1]);
        let yflag1 = b.y >= ty;
        if yflag0 != yflag1 && (((b.y - ty) * (a.x - b.x) >= (b.x - tx) * (a.y - b.y)) == yflag1) {
            inside = !inside;
        }
        if i + 2 < number && b == pts[first] {
            i += 1;
            v0 = i;
            i += 1;
            v1 = i;
            yflag0 = pts[v0].y >= ty;
            first = v0;
        } else {
            v0 = v1;
            i += 1;
            v1 = i;
            yflag0 = yflag1;
        }
        if v1 >= number {
            break;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::super::super::Solid;
    use super::super::test_util::*;
    use super::super::{Primitive, Shape};
    use super::*;

    fn square(z: f64) -> Vec<DVec3> {
        vec![
            DVec3::new(0.0, 0.0, z),
            DVec3::new(2.0, 0.0, z),
            DVec3::new(2.0, 2.0, z),
            DVec3::new(0.0, 2.0, z),
        ]
    }

    #[test]
    fn open_list_is_closed_with_a_warning() {
        let s = Shape::new(Primitive::Polygon {
            points: square(1.0),
        })
        .unwrap();
        assert_eq!(s.warnings(), &[NOT_CLOSED_WARNING]);
        let mut closed = square(1.0);
        closed.push(closed[0]);
        assert!(Shape::new(Primitive::Polygon { points: closed })
            .unwrap()
            .warnings()
            .is_empty());
    }

    #[test]
    fn hits_inside_the_outline() {
        let p = Primitive::Polygon {
            points: square(1.0),
        };
        let h = hits(p.clone(), DVec3::new(1.0, 1.0, -3.0), DVec3::Z);
        assert_eq!(h.len(), 1);
        near(h[0].t, 4.0);
        // The normal is (p1 - p0) x (p2 - p0) for a counter-clockwise outline seen from -z.
        assert!((h[0].normal.z.abs() - 1.0).abs() < 1e-12);
        assert!(hits(p.clone(), DVec3::new(3.0, 1.0, -3.0), DVec3::Z).is_empty());
        assert!(!Solid::primitive(p)
            .unwrap()
            .inside(DVec3::new(1.0, 1.0, 1.0)));
    }

    #[test]
    fn sub_polygons_make_holes() {
        let mut pts = vec![
            DVec3::ZERO,
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(4.0, 4.0, 0.0),
            DVec3::new(0.0, 4.0, 0.0),
            DVec3::ZERO,
        ];
        let hole = [
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(3.0, 1.0, 0.0),
            DVec3::new(3.0, 3.0, 0.0),
            DVec3::new(1.0, 3.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
        ];
        pts.extend(hole);
        let p = Primitive::Polygon { points: pts };
        assert!(hits(p.clone(), DVec3::new(2.0, 2.0, -1.0), DVec3::Z).is_empty());
        assert_eq!(hits(p, DVec3::new(0.5, 2.0, -1.0), DVec3::Z).len(), 1);
    }
}
