//! The one `f64` test every error figure is measured against: the datapath's steps in plain
//! `f64` with glam (the `f64` datapath is bit-identical to it).

use crate::algorithm::Algorithm;
use crate::arith::format::Format;
use crate::geom::{Hit, Ray, Shape};

use super::bounds::Bounds;
use super::sphere::pick;
use super::triangle::{reference_triangle, TriangleSetup};

/// The ray-sphere algorithm of the one f64 reference image every error figure (PSNR, pixels
/// differing, misclassified hits, depth errors) is measured against, whatever algorithm the
/// configuration under test runs: POV-Ray 3.7's own sphere test (`spheres.cpp`,
/// `Sphere::Intersect`: half chord² = r² − |OC|² + t_ca², roots t_ca ∓ half chord), which is
/// the `textbook` form `b² − c`. The reference is therefore the picture POV-Ray 3.7 renders
/// (the README measures it against POV-Ray's own output), and `textbook` and `robust`
/// configurations are compared with the same image.
pub const REFERENCE_ALGORITHM: Algorithm = Algorithm::Textbook;

/// The same test in plain `f64` with glam, [`Bounds::for_format`]`(F64)`.
pub fn reference(ray: &Ray, shape: &Shape, algorithm: Algorithm) -> Option<Hit> {
    reference_with(ray, shape, algorithm, &Bounds::for_format(Format::F64))
}

/// [`reference()`] with explicit bounds (a sphere root counts in `(t_min, t_max]`, a plane or
/// triangle depth in `[t_min, t_max]`, as in the datapath). A triangle's test is POV-Ray 3.7's
/// (`textbook`) or the watertight one (`robust`), see [`crate::datapath::triangle`].
pub fn reference_with(
    ray: &Ray,
    shape: &Shape,
    algorithm: Algorithm,
    bounds: &Bounds,
) -> Option<Hit> {
    let pick = |t0: f64, t1: f64| pick(t0, t1, bounds.t_min, bounds.t_max).ok();
    let t = match *shape {
        Shape::Sphere { center, radius } => {
            let m = ray.origin - center;
            let b = m.dot(ray.dir);
            match algorithm {
                Algorithm::Textbook => {
                    let c = m.dot(m) - radius * radius;
                    if c > 0.0 && b > 0.0 {
                        return None;
                    }
                    let disc = b * b - c;
                    if disc < 0.0 {
                        return None;
                    }
                    let s = disc.sqrt();
                    pick(-b - s, -b + s)?
                }
                Algorithm::Robust => {
                    let v = m - b * ray.dir;
                    let disc = radius * radius - v.dot(v);
                    if disc < 0.0 {
                        return None;
                    }
                    let c = m.dot(m) - radius * radius;
                    if c > 0.0 && b > 0.0 {
                        return None;
                    }
                    let s = disc.sqrt();
                    let q = if b < 0.0 { -b + s } else { -b - s };
                    if q == 0.0 {
                        pick(0.0, 0.0)?
                    } else {
                        pick(c / q, q)?
                    }
                }
            }
        }
        Shape::Plane { normal, distance } => {
            let den = normal.dot(ray.dir);
            if den.abs() < bounds.parallel_tolerance {
                return None;
            }
            let t = (distance - normal.dot(ray.origin)) / den;
            if !(t >= bounds.t_min && t <= bounds.t_max) {
                return None;
            }
            t
        }
        Shape::Triangle { p1, p2, p3 } => reference_triangle(
            algorithm,
            ray.origin,
            ray.dir,
            &TriangleSetup::of(p1, p2, p3),
            bounds.parallel_tolerance,
            bounds.t_min,
            bounds.t_max,
        )?,
    };
    Some(Hit {
        t,
        point: ray.origin + t * ray.dir,
        shape: shape.tag(),
    })
}
