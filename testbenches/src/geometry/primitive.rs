//! The primitives: [`Primitive`] as a scene gives them, [`Shape`] prepared for ray tests
//! (POV-Ray's parse-time set-up: sorted box corners, the cone's canonical frame, the
//! polygon's plane, the triangle's dominant axis, the spline segments of prisms, lathes and
//! surfaces of revolution, the blob's components), and the per-shape test counts.

pub mod blob;
pub mod boxes;
pub mod cone;
pub mod disc;
pub mod lathe;
pub mod plane;
pub mod poly;
pub mod polygon;
pub mod prism;
pub mod quadric;
pub mod sor;
pub mod sphere;
mod spline;
pub mod superellipsoid;
pub mod torus;
pub mod triangle;

use super::{Aabb, Ray, Transform};
use glam::{DVec2, DVec3};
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
    /// `poly { order, <coefficients> }`, `cubic { <20 coefficients> }` (order 3) and
    /// `quartic { <35 coefficients> }` (order 4): the sum of `c x^i y^j z^k` over
    /// `i + j + k <= order`, the coefficients in POV-Ray's order (`i` falling from the order,
    /// then `j`, then `k`: `x⁴, x³y, x³z, x³, x²y², x²yz, x²y, x²z², ...`), which must number
    /// [`poly::term_count`]`(order)`. Order 2 to 35.
    Poly {
        order: u32,
        coefficients: Vec<f64>,
        sturm: bool,
    },
    /// `prism { sweep spline height1, height2, n, points [open] }`: the points `(x, z)` of
    /// the outline as written.
    Prism {
        sweep: Sweep,
        spline: SplineKind,
        height1: f64,
        height2: f64,
        points: Vec<DVec2>,
        open: bool,
        sturm: bool,
    },
    /// `lathe { spline n, points }`: the points `(radius, height)` as written.
    Lathe {
        spline: SplineKind,
        points: Vec<DVec2>,
        sturm: bool,
    },
    /// `sor { n, points [open] }`: the points `(radius, height)` as written.
    Sor {
        points: Vec<DVec2>,
        open: bool,
        sturm: bool,
    },
    /// `superellipsoid { <e, n> }`.
    Superellipsoid { e: f64, n: f64 },
    /// `blob { threshold T components }` (POV-Ray's default threshold is 1).
    Blob {
        threshold: f64,
        components: Vec<BlobComponent>,
        sturm: bool,
    },
}

/// The spline of a `prism` or `lathe` (POV-Ray's default is `linear_spline`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SplineKind {
    #[default]
    Linear,
    Quadratic,
    Cubic,
    Bezier,
}

impl SplineKind {
    fn name(self) -> &'static str {
        match self {
            SplineKind::Linear => "linear",
            SplineKind::Quadratic => "quadratic",
            SplineKind::Cubic => "cubic",
            SplineKind::Bezier => "Bezier",
        }
    }
}

/// How a `prism` sweeps its outline (POV-Ray's default is `linear_sweep`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sweep {
    #[default]
    Linear,
    Conic,
}

/// One component of a `blob`.
#[derive(Clone, Debug, PartialEq)]
pub struct BlobComponent {
    /// Its shape.
    pub shape: BlobShape,
    /// `strength`: the field at the centre (or the axis); negative ones carve.
    pub strength: f64,
    /// The component's own transforms composed in order (`translate`, `rotate`, `scale`,
    /// `matrix`, `transform` inside the component), applied before the blob's.
    pub transform: Option<Transform>,
}

/// The shape of a blob component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BlobShape {
    /// `sphere { center, radius, [strength] S }` (and the old `component S, radius, center`).
    Sphere { center: DVec3, radius: f64 },
    /// `cylinder { base, apex, radius, [strength] S }`: with half-sphere ends.
    Cylinder {
        base: DVec3,
        apex: DVec3,
        radius: f64,
    },
}

impl Primitive {
    /// Sets the `sturm` flag of the shapes that have one (POV-Ray takes `sturm [on|off]` as
    /// an object modifier); returns whether this one has it.
    pub fn set_sturm(&mut self, on: bool) -> bool {
        match self {
            Primitive::Torus { sturm, .. }
            | Primitive::Poly { sturm, .. }
            | Primitive::Prism { sturm, .. }
            | Primitive::Lathe { sturm, .. }
            | Primitive::Sor { sturm, .. }
            | Primitive::Blob { sturm, .. } => {
                *sturm = on;
                true
            }
            _ => false,
        }
    }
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
    /// `poly` with an order outside 2..=35: "Order of poly is out of range."
    PolyOrder,
    /// `poly` whose coefficients do not number `(n+1)(n+2)(n+3)/6` for order `n`.
    PolyCoefficients,
    /// `prism` with too few points for its spline (POV-Ray's message per spline kind).
    PrismPoints(SplineKind),
    /// `prism` whose outline runs out of points in a segment: "Too few points in prism."
    PrismTooFewPoints,
    /// `lathe` with too few points for its spline (POV-Ray's message per spline kind).
    LathePoints(SplineKind),
    /// `lathe` with a negative radius other than at its ends: "Incorrect point in lathe."
    LathePoint,
    /// `sor` with fewer than four points.
    SorTooFewPoints,
    /// `sor` with a negative radius or heights not increasing: "Incorrect point in surface
    /// of revolution."
    SorPoint,
    /// `blob` without components: "Need at least one component in a blob."
    BlobEmpty,
    /// A blob cylinder whose ends coincide: "Degenerate cylindrical component in blob."
    BlobCylinder,
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GeometryError::PrismPoints(SplineKind::Bezier) => {
                f.write_str("Prism with Bezier splines must have four points per segment.")
            }
            GeometryError::PrismPoints(k) => {
                let n = match k {
                    SplineKind::Linear => "three",
                    SplineKind::Quadratic => "five",
                    _ => "six",
                };
                write!(
                    f,
                    "Prism with {} splines must have at least {n} points.",
                    k.name()
                )
            }
            GeometryError::LathePoints(SplineKind::Bezier) => {
                f.write_str("Lathe with Bezier splines must have four points per segment.")
            }
            // POV-Ray 3.7 names the prism in its lathe message for cubic splines.
            GeometryError::LathePoints(SplineKind::Cubic) => {
                f.write_str("Prism with cubic splines must have at least four points.")
            }
            GeometryError::LathePoints(k) => {
                let n = if *k == SplineKind::Linear {
                    "two"
                } else {
                    "three"
                };
                write!(
                    f,
                    "Lathe with {} splines must have at least {n} points.",
                    k.name()
                )
            }
            other => f.write_str(match other {
                GeometryError::DegeneratePlane => "Degenerate plane normal.",
                GeometryError::DegenerateCone => "Degenerate cone/cylinder.",
                GeometryError::PolygonTooFewPoints => "Polygon needs at least three points.",
                GeometryError::PolyOrder => "Order of poly is out of range.",
                GeometryError::PolyCoefficients => "Wrong number of poly coefficients.",
                GeometryError::PrismTooFewPoints => "Too few points in prism.",
                GeometryError::LathePoint => "Incorrect point in lathe.",
                GeometryError::SorTooFewPoints => {
                    "Surface of revolution must have at least four points."
                }
                GeometryError::SorPoint => "Incorrect point in surface of revolution.",
                GeometryError::BlobEmpty => "Need at least one component in a blob.",
                GeometryError::BlobCylinder => "Degenerate cylindrical component in blob.",
                _ => unreachable!("handled above"),
            }),
        }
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
    Poly,
    Prism,
    Lathe,
    Sor,
    Superellipsoid,
    Blob,
}

impl ShapeKind {
    /// Every kind, in index order.
    pub const ALL: [ShapeKind; 17] = [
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
        ShapeKind::Poly,
        ShapeKind::Prism,
        ShapeKind::Lathe,
        ShapeKind::Sor,
        ShapeKind::Superellipsoid,
        ShapeKind::Blob,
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
            // `cubic`, `quartic` and `poly` alike.
            ShapeKind::Poly => "poly",
            ShapeKind::Prism => "prism",
            ShapeKind::Lathe => "lathe",
            ShapeKind::Sor => "sor",
            ShapeKind::Superellipsoid => "superellipsoid",
            ShapeKind::Blob => "blob",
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
    Poly(poly::Poly),
    Prism(prism::Prism),
    Lathe(lathe::Lathe),
    Sor(sor::Sor),
    Superellipsoid(superellipsoid::Superellipsoid),
    Blob(blob::Blob),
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
            Primitive::Poly {
                order,
                coefficients,
                sturm,
            } => {
                let n = *order as usize;
                if !(2..=super::solver::MAX_ORDER).contains(&n) {
                    return Err(GeometryError::PolyOrder);
                }
                if coefficients.len() != poly::term_count(n) {
                    return Err(GeometryError::PolyCoefficients);
                }
                (
                    ShapeKind::Poly,
                    Prepared::Poly(poly::Poly::new(n, coefficients, *sturm)),
                )
            }
            Primitive::Prism {
                sweep,
                spline,
                height1,
                height2,
                points,
                open,
                sturm,
            } => {
                let p = prism::Prism::new(
                    *sweep,
                    *spline,
                    *height1,
                    *height2,
                    points,
                    *open,
                    *sturm,
                    &mut warnings,
                )?;
                (ShapeKind::Prism, Prepared::Prism(p))
            }
            Primitive::Lathe {
                spline,
                points,
                sturm,
            } => (
                ShapeKind::Lathe,
                Prepared::Lathe(lathe::Lathe::new(*spline, points, *sturm)?),
            ),
            Primitive::Sor {
                points,
                open,
                sturm,
            } => (
                ShapeKind::Sor,
                Prepared::Sor(sor::Sor::new(points, *open, *sturm)?),
            ),
            Primitive::Superellipsoid { e, n } => (
                ShapeKind::Superellipsoid,
                Prepared::Superellipsoid(superellipsoid::Superellipsoid::new(*e, *n)),
            ),
            Primitive::Blob {
                threshold,
                components,
                sturm,
            } => (
                ShapeKind::Blob,
                Prepared::Blob(blob::Blob::new(*threshold, components, *sturm)?),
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
            Prepared::Quadric(_) | Prepared::Poly(_) => Aabb::INFINITE,
            Prepared::Prism(p) => p.bounds(),
            Prepared::Lathe(l) => l.bounds(),
            Prepared::Sor(s) => s.bounds(),
            Prepared::Superellipsoid(s) => s.bounds(),
            Prepared::Blob(b) => b.bounds(),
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
    /// "Degenerate triangle. Please remove.", "Linear prism not closed. Closing it.",
    /// "Prism not closed. Ignoring it.").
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
            Prepared::Disc(_) | Prepared::Quadric(_) | Prepared::Poly(_) => Aabb::INFINITE,
            Prepared::Blob(b) if b.inside_everywhere_else() => Aabb::INFINITE,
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
            Prepared::Poly(p) => p.intersect(ray, emit),
            Prepared::Prism(p) => p.intersect(ray, emit),
            Prepared::Lathe(l) => l.intersect(ray, emit),
            Prepared::Sor(s) => s.intersect(ray, emit),
            Prepared::Superellipsoid(s) => s.intersect(ray, emit),
            Prepared::Blob(b) => b.intersect(ray, emit),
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
            Prepared::Poly(q) => q.inside(p) != inverted,
            Prepared::Prism(q) => q.inside(p) != inverted,
            Prepared::Lathe(q) => q.inside(p) != inverted,
            Prepared::Sor(q) => q.inside(p) != inverted,
            Prepared::Superellipsoid(q) => q.inside(p) != inverted,
            Prepared::Blob(q) => q.inside(p) != inverted,
        }
    }
}

/// Helpers for the shapes' tests.
#[cfg(test)]
pub(crate) mod test_util {
    use super::super::{Intersection, Ray, Solid};
    use super::{Primitive, ShapeTests};
    use glam::DVec3;

    /// A seeded random ray from the box `[-4, 4] x origin_y x [-4, 4]` towards a point of
    /// `[-1.2, 1.2] x [-1.2, 2.2] x [-1.2, 1.2]` (around the unit shapes the tests compare),
    /// its direction of a random length.
    pub fn ray_toward_unit_shape(
        rng: &mut rand_pcg::Pcg64,
        origin_y: std::ops::Range<f64>,
    ) -> (Ray, DVec3) {
        use rand::RngExt;
        let o = DVec3::new(
            rng.random_range(-4.0..4.0),
            rng.random_range(origin_y),
            rng.random_range(-4.0..4.0),
        );
        let target = DVec3::new(
            rng.random_range(-1.2..1.2),
            rng.random_range(-1.2..2.2),
            rng.random_range(-1.2..1.2),
        );
        (
            Ray::new(o, (target - o) * rng.random_range(0.5..2.0)),
            target,
        )
    }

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

    /// The shapes added for POV-Ray's sample scenes, turned and scaled: along random rays,
    /// every hit is where the inside changes, and its normal crosses the surface.
    #[test]
    fn new_shapes_hits_are_boundaries() {
        use super::super::{Ray, Solid, Transform};
        use rand::{RngExt, SeedableRng};
        use rand_pcg::Pcg64;
        let v2 = DVec2::new;
        let torus = {
            // (x² + y² + z² + R² - r²)² - 4R²(x² + z²), R = 0.7, r = 0.3.
            let (k, f) = (0.49 - 0.09, 4.0 * 0.49);
            let mut c = vec![0.0; 35];
            let idx = |i: usize, j: usize, kk: usize| {
                let mut n = 0;
                for a in (0..=4usize).rev() {
                    for b in (0..=4 - a).rev() {
                        for e in (0..=4 - a - b).rev() {
                            if (a, b, e) == (i, j, kk) {
                                return n;
                            }
                            n += 1;
                        }
                    }
                }
                unreachable!()
            };
            for (v, i, j, kk) in [
                (1.0, 4, 0, 0),
                (1.0, 0, 4, 0),
                (1.0, 0, 0, 4),
                (2.0, 2, 2, 0),
                (2.0, 2, 0, 2),
                (2.0, 0, 2, 2),
                (2.0 * k - f, 2, 0, 0),
                (2.0 * k, 0, 2, 0),
                (2.0 * k - f, 0, 0, 2),
                (k * k, 0, 0, 0),
            ] {
                c[idx(i, j, kk)] = v;
            }
            Primitive::Poly {
                order: 4,
                coefficients: c,
                sturm: false,
            }
        };
        let star: Vec<DVec2> = (0..=10)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 10.0;
                let r = if i % 2 == 0 { 1.0 } else { 0.45 };
                v2(r * a.cos(), r * a.sin())
            })
            .collect();
        let shapes = vec![
            torus,
            Primitive::Prism {
                sweep: Sweep::Linear,
                spline: SplineKind::Linear,
                height1: -0.5,
                height2: 0.5,
                points: star.clone(),
                open: false,
                sturm: false,
            },
            Primitive::Prism {
                sweep: Sweep::Conic,
                spline: SplineKind::Linear,
                height1: 0.2,
                height2: 1.0,
                points: star,
                open: false,
                sturm: false,
            },
            Primitive::Prism {
                sweep: Sweep::Linear,
                spline: SplineKind::Cubic,
                height1: 0.0,
                height2: 0.6,
                points: vec![
                    v2(-0.8, 0.6),
                    v2(-0.6, -0.7),
                    v2(0.7, -0.5),
                    v2(0.5, 0.8),
                    v2(-0.8, 0.6),
                    v2(-0.6, -0.7),
                    v2(0.7, -0.5),
                ],
                open: false,
                sturm: true,
            },
            Primitive::Lathe {
                spline: SplineKind::Bezier,
                points: vec![
                    v2(0.0, -0.8),
                    v2(1.2, -0.8),
                    v2(0.1, 0.0),
                    v2(0.6, 0.4),
                    v2(0.6, 0.4),
                    v2(0.9, 0.7),
                    v2(0.3, 0.9),
                    v2(0.0, 0.9),
                ],
                sturm: false,
            },
            Primitive::Lathe {
                spline: SplineKind::Cubic,
                points: vec![
                    v2(0.2, -1.2),
                    v2(0.0, -1.0),
                    v2(0.8, -0.7),
                    v2(0.4, 0.0),
                    v2(0.9, 0.6),
                    v2(0.0, 0.9),
                    v2(-0.2, 1.0),
                ],
                sturm: true,
            },
            Primitive::Sor {
                points: vec![
                    v2(0.3, -1.2),
                    v2(0.6, -1.0),
                    v2(0.9, -0.4),
                    v2(0.3, 0.2),
                    v2(0.7, 0.8),
                    v2(0.5, 1.2),
                ],
                open: false,
                sturm: false,
            },
            Primitive::Superellipsoid { e: 0.4, n: 2.2 },
            Primitive::Blob {
                threshold: 0.6,
                components: vec![
                    BlobComponent {
                        shape: BlobShape::Sphere {
                            center: DVec3::new(-0.4, 0.0, 0.0),
                            radius: 0.8,
                        },
                        strength: 1.0,
                        transform: None,
                    },
                    BlobComponent {
                        shape: BlobShape::Sphere {
                            center: DVec3::new(0.0, 0.3, 0.0),
                            radius: 0.5,
                        },
                        strength: 1.5,
                        transform: Some(
                            Transform::scale(DVec3::new(1.0, 2.0, 0.7))
                                .then(&Transform::translate(DVec3::new(0.4, 0.0, 0.0))),
                        ),
                    },
                    BlobComponent {
                        shape: BlobShape::Cylinder {
                            base: DVec3::new(-0.6, -0.5, 0.2),
                            apex: DVec3::new(0.7, 0.4, -0.3),
                            radius: 0.4,
                        },
                        strength: 2.0,
                        transform: Some(Transform::rotate(DVec3::new(0.0, 0.0, 20.0))),
                    },
                    BlobComponent {
                        shape: BlobShape::Sphere {
                            center: DVec3::new(0.0, 0.0, 0.0),
                            radius: 0.4,
                        },
                        strength: -1.0,
                        transform: None,
                    },
                ],
                sturm: false,
            },
        ];
        let seed = 0x5eed_0701_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        let v = |rng: &mut Pcg64, s: f64| {
            DVec3::new(
                rng.random_range(-s..s),
                rng.random_range(-s..s),
                rng.random_range(-s..s),
            )
        };
        for (case, p) in shapes.into_iter().enumerate() {
            let kind = Shape::new(p.clone()).unwrap().kind();
            let tr = Transform::rotate(v(&mut rng, 90.0))
                .then(&Transform::scale(DVec3::new(1.2, 0.8, 1.0)))
                .then(&Transform::translate(v(&mut rng, 0.3)));
            let solid = Solid::primitive(p).unwrap().transformed(&tr);
            let mut seen = 0;
            for _ in 0..300 {
                let o = v(&mut rng, 1.0).normalize() * 4.0;
                let target = v(&mut rng, 0.8);
                let r = Ray::new(o, (target - o) * rng.random_range(0.5..2.0));
                let h = test_util::hits_of(&solid, &r);
                seen += h.len();
                for (i, hit) in h.iter().enumerate() {
                    assert_eq!(hit.shape, kind);
                    let close = |j: usize| h.get(j).is_some_and(|o| (o.t - hit.t).abs() < 4e-3);
                    let grazing = hit.normal.dot(r.dir.normalize()).abs() < 0.2;
                    // The cubic of a surface of revolution is badly conditioned for rays
                    // nearly across its axis (its leading term goes with the cube of the
                    // direction's y): POV-Ray's closed form loses digits there.
                    let flat = kind == ShapeKind::Sor
                        && tr.inverse_transform_direction(r.dir).normalize().y.abs() < 0.1;
                    if flat {
                        continue;
                    }
                    if grazing || close(i + 1) || (i > 0 && close(i - 1)) {
                        continue;
                    }
                    // Poly counts a thin band around its surface as inside; the closed-form
                    // cubics of sor and prism lose some digits on nearly flat rays.
                    let step = if kind == ShapeKind::Poly { 1e-3 } else { 1e-4 };
                    let eps = step / r.dir.length();
                    let before = solid.inside(r.at(hit.t - eps));
                    let after = solid.inside(r.at(hit.t + eps));
                    assert!(
                        before != after,
                        "seed {seed:#x} case {case} ({kind:?}): hit at {} is not a boundary ({hit:?})",
                        hit.t
                    );
                    assert!((hit.normal.length() - 1.0).abs() < 1e-9);
                    let behind = solid.inside(hit.point - hit.normal * step);
                    let ahead = solid.inside(hit.point + hit.normal * step);
                    assert!(
                        behind != ahead,
                        "seed {seed:#x} case {case} ({kind:?}): normal along the surface at {hit:?}"
                    );
                }
            }
            assert!(seen > 100, "seed {seed:#x} case {case}: only {seen} hits");
        }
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
