//! Host-side geometry in `f64` (glam's [`DVec3`]): what the host sends over the link and what
//! the accelerator answers, before and after conversion to the datapath's format.

use glam::DVec3;

/// A ray `origin + t·dir`; `dir` is a unit vector (the seed's `Ray.D`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Ray origin (`Ray.O`), scene units.
    pub origin: DVec3,
    /// Unit direction (`Ray.D`).
    pub dir: DVec3,
}

impl Ray {
    /// A ray from `origin` along `dir`, normalised here so callers cannot forget it.
    pub fn new(origin: DVec3, dir: DVec3) -> Self {
        Ray {
            origin,
            dir: dir.normalize(),
        }
    }

    /// The point at depth `t`.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.dir
    }
}

/// The shapes the intersect block supports: the seed's spheres and planes, and triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// `sphere { center, radius }`.
    Sphere {
        /// Centre (`Sphere.C`).
        center: DVec3,
        /// Radius (`Sphere.R`), > 0.
        radius: f64,
    },
    /// `plane { normal, distance }`: the points `p` with `normal · p = distance` (POV-Ray's form).
    Plane {
        /// Unit normal (`Plane.N`).
        normal: DVec3,
        /// Signed distance from the origin along `normal` (`Plane.D`).
        distance: f64,
    },
    /// `triangle { p1, p2, p3 }`: the three vertices, in POV-Ray's order (either winding: the
    /// tests do not cull back faces).
    Triangle {
        /// First vertex.
        p1: DVec3,
        /// Second vertex.
        p2: DVec3,
        /// Third vertex.
        p3: DVec3,
    },
}

impl Shape {
    /// The tag the intersect block returns with a hit.
    pub fn tag(&self) -> ShapeTag {
        match self {
            Shape::Sphere { .. } => ShapeTag::Sphere,
            Shape::Plane { .. } => ShapeTag::Plane,
            Shape::Triangle { .. } => ShapeTag::Triangle,
        }
    }

    /// Whether the host drops the shape at load: a triangle of zero area by POV-Ray 3.7's
    /// rule (`triangle.cpp`, `Triangle::Compute_Triangle`: the normal
    /// `(P1 − P2) × (P3 − P2)` has length 0 in `f64`, so the triangle is flagged degenerate
    /// and never intersected). Spheres and planes are never degenerate here.
    ///
    /// ```
    /// use glam::DVec3;
    /// use modules::geom::Shape;
    /// let t = |p3| Shape::Triangle { p1: DVec3::ZERO, p2: DVec3::X, p3 };
    /// assert!(!t(DVec3::Y).is_degenerate());
    /// assert!(t(DVec3::X * 2.0).is_degenerate()); // collinear
    /// assert!(t(DVec3::ZERO).is_degenerate()); // two equal vertices
    /// ```
    pub fn is_degenerate(&self) -> bool {
        match *self {
            Shape::Triangle { p1, p2, p3 } => (p1 - p2).cross(p3 - p2).length() == 0.0,
            Shape::Sphere { .. } | Shape::Plane { .. } => false,
        }
    }
}

/// Which shape path produced a result (the seed's shape tag).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ShapeTag {
    /// The ray-sphere path.
    Sphere,
    /// The ray-plane path.
    Plane,
    /// The ray-triangle path.
    Triangle,
}

impl ShapeTag {
    /// Every shape path, in the order of per-path arrays.
    pub const ALL: [ShapeTag; 3] = [ShapeTag::Sphere, ShapeTag::Plane, ShapeTag::Triangle];

    /// Lower-case name, as in the CLI's JSON (`"sphere"`, `"plane"`, `"triangle"`).
    pub fn name(self) -> &'static str {
        match self {
            ShapeTag::Sphere => "sphere",
            ShapeTag::Plane => "plane",
            ShapeTag::Triangle => "triangle",
        }
    }

    /// Its index in [`ShapeTag::ALL`] (and in per-path arrays).
    #[inline]
    pub const fn index(self) -> usize {
        match self {
            ShapeTag::Sphere => 0,
            ShapeTag::Plane => 1,
            ShapeTag::Triangle => 2,
        }
    }
}

/// Which shape paths are in use, indexed by [`ShapeTag::index`] (`[sphere, plane, triangle]`).
/// From `[sphere, plane]` for a scene without triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Paths(pub [bool; 3]);

impl Paths {
    /// The paths `shapes` use.
    pub fn of(shapes: &[Shape]) -> Paths {
        let mut p = Paths::default();
        for s in shapes {
            p.0[s.tag().index()] = true;
        }
        p
    }

    /// Whether the path of `tag` is in use.
    pub fn has(self, tag: ShapeTag) -> bool {
        self.0[tag.index()]
    }

    /// The paths in use, in [`ShapeTag::ALL`]'s order.
    pub fn tags(self) -> impl Iterator<Item = ShapeTag> {
        ShapeTag::ALL.into_iter().filter(move |t| self.has(*t))
    }
}

impl From<[bool; 2]> for Paths {
    fn from([sphere, plane]: [bool; 2]) -> Paths {
        Paths([sphere, plane, false])
    }
}

impl From<[bool; 3]> for Paths {
    fn from(p: [bool; 3]) -> Paths {
        Paths(p)
    }
}

impl std::ops::Index<usize> for Paths {
    type Output = bool;
    fn index(&self, i: usize) -> &bool {
        &self.0[i]
    }
}

/// A hit as the intersect block reports it: depth, point and shape tag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Depth along the ray (`t`), in units of the ray's unit direction.
    pub t: f64,
    /// Intersection point `O + t·D`.
    pub point: DVec3,
    /// Shape path that produced the hit.
    pub shape: ShapeTag,
}

/// A perspective camera as the host sends it to a camera unit (the seed's section 6: primary
/// rays generated on the accelerator): the eye, the image plane's centre relative to it and
/// its full width and height vectors, and the image size in pixels. Pixel `(i, j)` (column,
/// row from the top) looks along `direction + x0·right + y0·up`, `x0 = (i + 0.5)/w − 0.5`,
/// `y0 = (h − j − 0.5)/h − 0.5`, from `location`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye point (every primary ray's origin).
    pub location: DVec3,
    /// Centre of the image plane relative to `location`.
    pub direction: DVec3,
    /// Full width of the image plane.
    pub right: DVec3,
    /// Full height of the image plane.
    pub up: DVec3,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}
