//! Host-side f64 geometry of POV-Ray 3.7's shapes, CSG and transforms.
//!
//! Every algorithm follows POV-Ray 3.7's own (the per-shape tolerances, the box's side
//! selection, the cone's canonical space, the quartic solver, the polygon's crossing test, the
//! triangle's dominant-axis test, the spline segments and bounding cylinders of prisms, lathes
//! and surfaces of revolution, the superellipsoid's sampling, the blob's field intervals, the
//! CSG rules), so that a picture rendered through this module matches POV-Ray's.
//!
//! - [`Transform`]: POV-Ray's `TRANSFORM` (a 4x4 affine matrix in POV-Ray's row-vector
//!   convention and its inverse) with POV-Ray's constructors.
//! - [`Primitive`]: the shapes as a scene describes them (sphere, plane, box, cylinder, cone,
//!   disc, torus, polygon, triangles, quadric, poly/cubic/quartic, prism, lathe, sor,
//!   superellipsoid, blob); [`Shape`]: one prepared for tests.
//! - [`Solid`]: a primitive or a CSG node with its transform, `inverse`, `clipped_by`,
//!   `bounded_by`, texture and `no_shadow`; [`Solid::all_intersections`], [`Solid::inside`],
//!   [`Solid::nearest`].
//! - [`Aabb`]: the boxes used to skip subtrees a ray misses.
//! - [`solver`]: POV-Ray's polynomial solver (`Solve_Polynomial`).
//!
//! Rays: `t` is always in units of the ray's direction as given (POV-Ray's rays have unit
//! directions; any direction works, and `t` stays in the caller's units through transforms).

pub mod aabb;
pub mod csg;
pub mod primitive;
pub mod solver;
pub mod transform;

pub use aabb::Aabb;
pub use csg::{Solid, SolidKind};
pub use primitive::{GeometryError, Primitive, Shape, ShapeKind, ShapeTests};
pub use transform::Transform;

use glam::DVec3;

/// A small value used to see whether a value is nearly zero (POV-Ray 3.7, configbackend.h
/// `EPSILON`).
pub const EPSILON: f64 = 1.0e-10;
/// Hits farther than this are ignored by every shape (POV-Ray 3.7, configbackend.h
/// `MAX_DISTANCE`).
pub const MAX_DISTANCE: f64 = 1.0e7;
/// POV-Ray 3.7's `SMALL_TOLERANCE` (configbackend.h): the shadow rays' minimum distance.
pub const SMALL_TOLERANCE: f64 = 0.001;
/// The smallest depth POV-Ray 3.7 accepts as the nearest hit of an object, and for a hit of a
/// bounding object (configbackend.h `MIN_ISECT_DEPTH`); the `t_min` to pass to
/// [`Solid::nearest`] to match POV-Ray.
pub const MIN_ISECT_DEPTH: f64 = 1.0e-4;
/// POV-Ray 3.7's `BOUND_HUGE` (configbackend.h).
pub const BOUND_HUGE: f64 = 2.0e10;

/// A ray: `origin + t * dir`. `dir` need not be unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: DVec3,
    /// Its direction (POV-Ray's rays are unit; any non-zero direction works).
    pub dir: DVec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    pub fn new(origin: DVec3, dir: DVec3) -> Self {
        Self { origin, dir }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        // POV-Ray's VEvaluateRay: origin + t * direction.
        self.origin + self.dir * t
    }

    /// The ray seen from inside `transform` (its origin and direction through the inverse);
    /// the parameter `t` is unchanged.
    #[inline]
    pub fn to_local(&self, transform: &Transform) -> Ray {
        Ray {
            origin: transform.inverse_transform_point(self.origin),
            dir: transform.inverse_transform_direction(self.dir),
        }
    }
}

/// One intersection of a ray with a [`Solid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intersection {
    /// The ray parameter, in units of the (world) ray's direction.
    pub t: f64,
    /// The point hit, in the frame of the ray given to [`Solid::all_intersections`].
    pub point: DVec3,
    /// The unit surface normal in that frame, as POV-Ray's `Normal()` gives it (before any
    /// flip toward the eye): outward for solids, the inverse's for inverted planes and
    /// quadrics, the interpolated one for smooth triangles.
    pub normal: DVec3,
    /// The texture of the innermost node on the path from the root to the primitive hit that
    /// has one (POV-Ray hands textures down to children without one).
    pub texture: Option<u32>,
    /// Which primitive was hit.
    pub shape: ShapeKind,
    /// Whether some node on the path has `no_shadow` (POV-Ray hands the flag down to the
    /// children, and tests it on the primitive hit).
    pub no_shadow: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_at_and_to_local_keep_t() {
        let ray = Ray::new(DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.0, 0.0, 2.0));
        assert_eq!(ray.at(1.5), DVec3::new(1.0, 2.0, 6.0));
        let tr = Transform::scale(DVec3::splat(2.0)).then(&Transform::translate(DVec3::X));
        let local = ray.to_local(&tr);
        let p = tr.transform_point(local.at(1.5));
        assert!((p - ray.at(1.5)).length() < 1e-12);
    }
}
