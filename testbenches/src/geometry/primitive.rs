//! The primitives: [`Primitive`] as a scene gives them, [`Shape`] prepared for ray tests
//! (POV-Ray's parse-time set-up: sorted box corners, the cone's canonical frame, the
//! polygon's plane, the triangle's dominant axis), and the per-shape test counts.

pub mod boxes;
pub mod cone;
pub mod disc;
pub mod plane;
pub mod polygon;
pub mod quadric;
pub mod sphere;
pub mod torus;
pub mod triangle;

use super::{Aabb, Ray};
use glam::DVec3;
use std::fmt;

/// A primitive shape with the parameters of its POV-Ray 3.7 statement.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// `sphere { center, radius }`.
    Sphere { center: DVec3, radius: f64 },
    /// `plane { normal, distance }`: the points `p` with `normal · p = distance` (the normal
    /// is normalized first, as POV-Ray does).
    Plane { normal: DVec3, distance: f64 },
    /// `box { corner1, corner2 }` (any two opposite corners).
    Box { corner1: DVec3, corner2: DVec3 },
    /// `cylinder { base, cap, radius [open] }`.
    Cylinder {
        base: DVec3,
        cap: DVec3,
        radius: f64,
        open: bool,
    },
    /// `cone { base, base_radius, cap, cap_radius [open] }`.
    Cone {
        base: DVec3,
        base_radius: f64,
        cap: DVec3,
        cap_radius: f64,
        open: bool,
    },
    /// `disc { center, normal, radius [, hole_radius] }` (`hole_radius` 0 for none).
    Disc {
        center: DVec3,
        normal: DVec3,
        radius: f64,
        hole_radius: f64,
    },
    /// `torus { major, minor [sturm] }`: in the x-z plane about the origin.
    Torus { major: f64, minor: f64, sturm: bool },
    /// `polygon { n, points }`: the points as written (several closed sub-polygons allowed;
    /// an unclosed one is closed, as POV-Ray does).
    Polygon { points: Vec<DVec3> },
    /// `triangle { p1, p2, p3 }`.
    Triangle { p1: DVec3, p2: DVec3, p3: DVec3 },
    /// `smooth_triangle { p1, n1, p2, n2, p3, n3 }`.
    SmoothTriangle {
        p1: DVec3,
        n1: DVec3,
        p2: DVec3,
        n2: DVec3,
        p3: DVec3,
        n3: DVec3,
    },
    /// `quadric { <A,B,C>, <D,E,F>, <G,H,I>, J }`:
    /// `A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J = 0`.
    Quadric {
        square: DVec3,
        mixed: DVec3,
        linear: DVec3,
        constant: f64,
    },
}

/// Why a primitive can't be prepared (POV-Ray stops parsing with these errors).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GeometryError {
    /// `plane` with a zero normal: "Degenerate plane normal."
    DegeneratePlane,
    /// `cone` or `cylinder` whose ends coincide: "Degenerate cone/cylinder."
    DegenerateCone,
    /// `polygon` with fewer than three points: "Polygon needs at least three points."
    PolygonTooFewPoints,
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            GeometryError::DegeneratePlane => "Degenerate plane normal.",
            GeometryError::DegenerateCone => "Degenerate cone/cylinder.",
            GeometryError::PolygonTooFewPoints => "Polygon needs at least three points.",
        })
    }
}

impl std::error::Error for GeometryError {}

/// Which primitive a test or a hit belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ShapeKind {
    Sphere,
    Plane,
    Box,
    Cylinder,
    Cone,
    Disc,
    Torus,
    Polygon,
    Triangle,
    SmoothTriangle,
    Quadric,
}

impl ShapeKind {
    /// Every kind, in index order.
    pub const ALL: [ShapeKind; 11] = [
        ShapeKind::Sphere,
        ShapeKind::Plane,
        ShapeKind::Box,
        ShapeKind::Cylinder,
        ShapeKind::Cone,
        ShapeKind::Disc,
        ShapeKind::Torus,
        ShapeKind::Polygon,
        ShapeKind::Triangle,
        ShapeKind::SmoothTriangle,
        ShapeKind::Quadric,
    ];

    /// The POV-Ray keyword.
    pub fn name(self) -> &'static str {
        match self {
            ShapeKind::Sphere => "sphere",
            ShapeKind::Plane => "plane",
            ShapeKind::Box => "box",
            ShapeKind::Cylinder => "cylinder",
            ShapeKind::Cone => "cone",
            ShapeKind::Disc => "disc",
            ShapeKind::Torus => "torus",
            ShapeKind::Polygon => "polygon",
            ShapeKind::Triangle => "triangle",
            ShapeKind::SmoothTriangle => "smooth_triangle",
            ShapeKind::Quadric => "quadric",
        }
    }

    /// The position in [`ShapeKind::ALL`] and in [`ShapeTests`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Ray-primitive tests counted per kind (one each time a primitive is tested against a ray,
/// the tests of `bounded_by` objects included).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShapeTests(pub [u64; ShapeKind::ALL.len()]);

impl ShapeTests {
    /// The count of one kind.
    pub fn get(&self, kind: ShapeKind) -> u64 {
        self.0[kind.index()]
    }

    /// Counts one test of `kind`.
    #[inline]
    pub fn count(&mut self, kind: ShapeKind) {
        self.0[kind.index()] += 1;
    }

    /// All tests.
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }

    /// Adds another set of counts.
    pub fn add(&mut self, other: &ShapeTests) {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a += b;
        }
    }

    /// `(name, count)` of every kind.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, u64)> + '_ {
        ShapeKind::ALL.iter().map(|k| (k.name(), self.get(*k)))
    }
}

/// The prepared form of each primitive.
#[derive(Clone, Debug)]
enum Prepared {
    Sphere(sphere::Sphere),
    Plane(plane::Plane),
    Box(boxes::BoxShape),
    Cone(cone::Cone),
    Disc(disc::Disc),
    Torus(torus::Torus),
    Polygon(polygon::Polygon),
    Triangle(triangle::Triangle),
    SmoothTriangle(triangle::SmoothTriangle),
    Quadric(quadric::Quadric),
}

/// A primitive prepared for ray tests, with the warnings POV-Ray would give for it.
#[derive(Clone, Debug)]
pub struct Shape {
    primitive: Primitive,
    kind: ShapeKind,
    prepared: Prepared,
    warnings: Vec<&'static str>,
    surface: Aabb,
}

impl Shape {
    /// Prepares `primitive` as POV-Ray's parser does.
    pub fn new(primitive: Primitive) -> Result<Shape, GeometryError> {
        let mut warnings = Vec::new();
        let (kind, prepared) = match &primitive {
            Primitive::Sphere { center, radius } => (
                ShapeKind::Sphere,
                Prepared::Sphere(sphere::Sphere::new(*center, *radius)),
            ),
            Primitive::Plane { normal, distance } => (
                ShapeKind::Plane,
                Prepared::Plane(plane::Plane::new(*normal, *distance)?),
            ),
            Primitive::Box { corner1, corner2 } => (
                ShapeKind::Box,
                Prepared::Box(boxes::BoxShape::new(*corner1, *corner2)),
            ),
            Primitive::Cylinder {
                base,
                cap,
                radius,
                open,
            } => {
                let c = cone::Cone::new_cylinder(*base, *cap, *radius, *open)?;
                (ShapeKind::Cylinder, Prepared::Cone(c))
            }
            Primitive::Cone {
                base,
                base_radius,
                cap,
                cap_radius,
                open,
            } => {
                let c = cone::Cone::new(*base, *base_radius, *cap, *cap_radius, *open)?;
                (ShapeKind::Cone, Prepared::Cone(c))
            }
            Primitive::Disc {
                center,
                normal,
                radius,
                hole_radius,
            } => (
                ShapeKind::Disc,
                Prepared::Disc(disc::Disc::new(*center, *normal, *radius, *hole_radius)),
            ),
            Primitive::Torus {
                major,
                minor,
                sturm,
            } => (
                ShapeKind::Torus,
                Prepared::Torus(torus::Torus::new(*major, *minor, *sturm)),
            ),
            Primitive::Polygon { points } => {
                let p = polygon::Polygon::new(points, &mut warnings)?;
                (ShapeKind::Polygon, Prepared::Polygon(p))
            }
            Primitive::Triangle { p1, p2, p3 } => {
                let t = triangle::Triangle::new(*p1, *p2, *p3);
                if t.degenerate {
                    warnings.push(triangle::DEGENERATE_WARNING);
                }
                (ShapeKind::Triangle, Prepared::Triangle(t))
            }
            Primitive::SmoothTriangle {
                p1,
                n1,
                p2,
                n2,
                p3,
                n3,
            } => {
                let t = triangle::SmoothTriangle::new([*p1, *p2, *p3], [*n1, *n2, *n3]);
                if t.degenerate() {
                    warnings.push(triangle::DEGENERATE_WARNING);
                }
                (ShapeKind::SmoothTriangle, Prepared::SmoothTriangle(t))
            }
            Primitive::Quadric {
                square,
                mixed,
                linear,
                constant,
            } => (
                ShapeKind::Quadric,
                Prepared::Quadric(quadric::Quadric::new(*square, *mixed, *linear, *constant)),
            ),
        };
        let surface = match &prepared {
            Prepared::Sphere(s) => s.bounds(),
            Prepared::Plane(p) => p.surface_bounds(),
            Prepared::Box(b) => b.bounds(),
            Prepared::Cone(c) => c.bounds(),
            Prepared::Disc(d) => d.bounds(),
            Prepared::Torus(t) => t.bounds(),
            Prepared::Polygon(p) => p.bounds(),
            Prepared::Triangle(t) => t.bounds(),
            Prepared::SmoothTriangle(t) => t.bounds(),
            Prepared::Quadric(_) => Aabb::INFINITE,
        }
        .padded();
        Ok(Shape {
            primitive,
            kind,
            prepared,
            warnings,
            surface,
        })
    }

    /// The primitive as given.
    pub fn primitive(&self) -> &Primitive {
        &self.primitive
    }

    /// Which kind it is.
    pub fn kind(&self) -> ShapeKind {
        self.kind
    }

    /// The warnings POV-Ray 3.7 gives when parsing it ("Polygon not closed. Closing it.",
    /// "Degenerate triangle. Please remove.").
    pub fn warnings(&self) -> &[&'static str] {
        &self.warnings
    }

    /// A box (in the shape's frame) holding every point a ray can hit.
    pub fn surface_bounds(&self) -> Aabb {
        self.surface
    }

    /// A box holding every point [`Shape::inside`] accepts (with `inverted` as given).
    pub fn inside_bounds(&self, inverted: bool) -> Aabb {
        match &self.prepared {
            // POV-Ray's polygons and triangles have no inside, inverted or not.
            Prepared::Polygon(_) | Prepared::Triangle(_) | Prepared::SmoothTriangle(_) => {
                Aabb::EMPTY
            }
            Prepared::Plane(p) => p.inside_bounds(inverted),
            _ if inverted => Aabb::INFINITE,
            Prepared::Disc(_) | Prepared::Quadric(_) => Aabb::INFINITE,
            _ => self.surface,
        }
    }

    /// Every hit of `ray` (in the shape's frame) beyond the shape's own minimum depth and
    /// below `MAX_DISTANCE`, as `(t, normal)` with the normal in the shape's frame (not
    /// necessarily unit) as POV-Ray's `Normal()` gives it, the inverse's effect included.
    /// Counts one test.
    pub fn intersect(
        &self,
        ray: &Ray,
        inverted: bool,
        counts: &mut ShapeTests,
        emit: &mut impl FnMut(f64, DVec3),
    ) {
        counts.count(self.kind);
        match &self.prepared {
            Prepared::Sphere(s) => s.intersect(ray, emit),
            Prepared::Plane(p) => p.intersect(ray, inverted, emit),
            Prepared::Box(b) => b.intersect(ray, emit),
            Prepared::Cone(c) => c.intersect(ray, emit),
            Prepared::Disc(d) => d.intersect(ray, emit),
            Prepared::Torus(t) => t.intersect(ray, emit),
            Prepared::Polygon(p) => p.intersect(ray, emit),
            Prepared::Triangle(t) => t.intersect(ray, emit),
            Prepared::SmoothTriangle(t) => t.intersect(ray, emit),
            Prepared::Quadric(q) => q.intersect(ray, inverted, emit),
        }
    }

    /// POV-Ray's `Inside` for the shape (point in the shape's frame).
    pub fn inside(&self, p: DVec3, inverted: bool) -> bool {
        match &self.prepared {
            Prepared::Sphere(s) => s.inside(p) != inverted,
            Prepared::Plane(pl) => pl.inside(p, inverted),
            Prepared::Box(b) => b.inside(p) != inverted,
            Prepared::Cone(c) => c.inside(p) != inverted,
            Prepared::Disc(d) => d.inside(p) != inverted,
            Prepared::Torus(t) => t.inside(p) != inverted,
            Prepared::Polygon(_) | Prepared::Triangle(_) | Prepared::SmoothTriangle(_) => false,
            Prepared::Quadric(q) => q.inside(p, inverted),
        }
    }
}

/// Helpers for the shapes' tests.
#[cfg(test)]
pub(crate) mod test_util {
    use super::super::{Intersection, Ray, Solid};
    use super::{Primitive, ShapeTests};
    use glam::DVec3;

    /// All hits of `ray` with `solid`, nearest first.
    pub fn hits_of(solid: &Solid, ray: &Ray) -> Vec<Intersection> {
        let mut out = Vec::new();
        solid.all_intersections(ray, &mut out, &mut ShapeTests::default());
        out.sort_by(|a, b| a.t.total_cmp(&b.t));
        out
    }

    /// All hits of a ray from `origin` along `dir` with `primitive`, nearest first.
    pub fn hits(primitive: Primitive, origin: DVec3, dir: DVec3) -> Vec<Intersection> {
        hits_of(
            &Solid::primitive(primitive).unwrap(),
            &Ray::new(origin, dir),
        )
    }

    /// Asserts two vectors agree to `1e-9`.
    #[track_caller]
    pub fn close(a: DVec3, b: DVec3) {
        assert!((a - b).length() < 1e-9, "{a:?} != {b:?}");
    }

    /// Asserts two numbers agree to `1e-9`.
    #[track_caller]
    pub fn near(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-9, "{a} != {b}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_counts() {
        assert_eq!(ShapeKind::Box.name(), "box");
        assert_eq!(ShapeKind::SmoothTriangle.name(), "smooth_triangle");
        for (i, k) in ShapeKind::ALL.iter().enumerate() {
            assert_eq!(k.index(), i);
        }
        let mut c = ShapeTests::default();
        c.count(ShapeKind::Torus);
        c.count(ShapeKind::Torus);
        assert_eq!(c.get(ShapeKind::Torus), 2);
        assert_eq!(c.total(), 2);
        assert!(c.iter().any(|(n, v)| n == "torus" && v == 2));
    }

    #[test]
    fn errors_like_povray() {
        let e = Shape::new(Primitive::Plane {
            normal: DVec3::ZERO,
            distance: 1.0,
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "Degenerate plane normal.");
        let c = Primitive::Cylinder {
            base: DVec3::ONE,
            cap: DVec3::ONE,
            radius: 1.0,
            open: false,
        };
        assert_eq!(Shape::new(c).unwrap_err(), GeometryError::DegenerateCone);
        let p = Primitive::Polygon {
            points: vec![DVec3::ZERO, DVec3::X],
        };
        assert_eq!(
            Shape::new(p).unwrap_err(),
            GeometryError::PolygonTooFewPoints
        );
    }
}
