//! The intersect-test datapath: ray-sphere, ray-plane and ray-triangle, bit-true in any [`Format`](crate::arith::format::Format).
//!
//! [`Datapath`] converts host shapes and rays once ([`Datapath::load_shape`],
//! [`Datapath::load_ray`]) and runs [`Datapath::intersect`], which matches on the format once and
//! runs the test monomorphised for that format's [`Scalar`](crate::arith::scalar::Scalar). [`reference`](mod@reference) is the same test in
//! plain `f64` with glam; the `f64` datapath is bit-identical to it.
//!
//! # Ray-sphere (`m = O − C`, `D` unit)
//! Registers are `W` bits unless marked *wide* (the `2W`-bit accumulator, see [`crate::scalar`]).
//!
//! | step | `textbook` (seed, Ericson 5.3.2) | `robust` (Ray Tracing Gems ch. 7) |
//! |---|---|---|
//! | 1 | `b = m·D` (dot3) | `b = m·D` (dot3) |
//! | 2 | `c = m·m − r²` (4-product sum, truncated) | `v = m − b·D` (3 multiply-subtracts) |
//! | 3 | miss if `c > 0 && b > 0` | `Δ = r² − v·v` (*wide*); miss if `Δ < 0` |
//! | 4 | `Δ = b·b − c` (multiply-subtract); miss if `Δ < 0` | `c = m·m − r²` (*wide*); miss if `c > 0 && b > 0` |
//! | 5 | `s = √Δ`; roots `−b − s`, `−b + s` | `s = √Δ` (wide radicand); `q = −b − sign(b)·s`; roots `t0 = c/q` (divider, wide dividend), `t1 = q` |
//!
//! The hit is the least root in `(t_min, t_max]` (POV-Ray 3.7's rule, `spheres.cpp`; `t_min`
//! defaults to its `DEPTH_TOLERANCE`, see [`bounds`]): a ray starting inside the sphere hits
//! its far side, one leaving the sphere from its surface misses. `textbook` keeps `c` and `b²` (up to `12·R²` for a scene of range `R`) in `W`
//! bits and loses the small `Δ` to cancellation between them; `robust` never forms `b²`, keeps
//! `Δ` and `c` (squares, up to `r²` and `12·R²`) only in the accumulator, and every `W`-bit
//! register at the scale of a length.
//!
//! # Ray-plane (`N·p = dist`)
//! `den = N·D`; miss if `|den| < tolerance` (parallel); `t = (dist − N·O) / den` with the
//! numerator kept wide as the divider's dividend; hit if `t` is in `[t_min, t_max]`
//! (`planes.cpp`). A quotient that overflows the format is beyond any `t_max` the format can
//! hold, so it is a miss (robust's `t0 = c/q` likewise drops out, leaving `t1`); such an
//! overflow changes no result and is counted apart ([`Outcome::overflows_discarded`]).
//!
//! # Ray-triangle
//! [`triangle`]: `textbook` is POV-Ray 3.7's test (the host's setup: unit normal, distance,
//! dominant axis; per test the plane's depth, then the projected point against the three
//! edges: not watertight), `robust` the watertight test of Woop, Benthin and Wald (shear to
//! the ray's dominant axis, edge functions with their fallback when one is exactly 0): a ray
//! through a shared edge or vertex of a closed mesh hits one of its triangles in every format.
//! A triangle depth counts from `t_min` on, as a plane's.
//!
//! # Where a test is decided
//! [`Datapath::intersect_outcome`] gives, with the result, the branch the format's values
//! took ([`Miss`]): stage 3 for a negative discriminant, an origin outside pointing away, a
//! ray parallel to the plane (or to a triangle's), a watertight triangle test's edge signs;
//! stage 4 for a depth out of range and POV-Ray's triangle edge tests. The accelerator times each
//! test by it.
//! The point is `O + t·D` (multiply-add per component, truncated once).
//!
//! ```
//! use glam::DVec3;
//! use modules::datapath::{Counters, Datapath};
//! use modules::format::Format;
//! use modules::geom::{Ray, Shape, ShapeTag};
//! use modules::Algorithm;
//!
//! let dp = Datapath::new("q16.16".parse::<Format>().unwrap(), Algorithm::Robust);
//! let mut c = Counters::default();
//! let s = dp.load_shape(&Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 }, &mut c);
//! let r = dp.load_ray(&Ray::new(DVec3::ZERO, DVec3::Z), &mut c);
//! let hit = dp.intersect(&r, &s, &mut c).unwrap();
//! assert_eq!((hit.t, hit.shape), (8.0, ShapeTag::Sphere));
//! assert!(!c.any());
//! ```
//!
//! # Ray-box
//! [`slab`] is the slab test for bounding boxes in the same formats, conservative: it never
//! loses a box the exact test says the ray meets.

pub mod bounds;
pub mod camera;
pub mod decision;
pub mod intersect;
pub mod mixed;
pub mod plane;
pub mod point;
pub mod reference;
pub mod registers;
pub mod report;
pub mod slab;
pub mod sphere;
pub mod triangle;

pub use crate::algorithm::{Algorithm, AlgorithmError};
pub use crate::arith::counters::Counters;
pub use bounds::{Bounds, DEPTH_TOLERANCE};
pub use camera::{DpCamera, RowOffset};
pub use decision::{Miss, Outcome};
pub use intersect::Datapath;
pub use mixed::{MixedDatapath, MixedRay, MixedShape, SignalCounters};
pub use plane::plane_t;
pub use point::point_at;
pub use reference::{reference, reference_with, REFERENCE_ALGORITHM};
pub use registers::{DpRay, DpShape};
pub use report::{intersect_report, IntersectReport};
pub use slab::{SlabBox, SlabCounts, SlabRay, SlabUnit};
pub use sphere::sphere_t;
pub use triangle::{triangle_t, TriangleRegs, TriangleSetup};
