//! The seed's workload, generated: `scenes/seed.pov` (a plane and a sphere, one light) at
//! 320x240, primary rays row by row, each row followed by its shadow rays toward the light,
//! as the host renderer sends them (`testbenches::render`). Hits that decide the shadow rays
//! come from the `f64` reference, so every preset sees the same rays.

use glam::DVec3;

use crate::algorithm::Algorithm;
use crate::arith::format::Format;
use crate::datapath::{reference_with, Bounds};
use crate::geom::{Ray, Shape};

/// Rays in the batches the host would send.
#[derive(Clone, Debug, PartialEq)]
pub struct Workload {
    /// The scene's shapes (sphere, plane).
    pub shapes: Vec<Shape>,
    /// Batches: a row's primary rays, then that row's shadow rays.
    pub batches: Vec<Vec<Ray>>,
    /// Primary rays.
    pub primary_rays: u64,
    /// Shadow rays.
    pub shadow_rays: u64,
}

impl Workload {
    /// Ray-object tests the workload needs.
    pub fn intersection_tests(&self) -> u64 {
        (self.primary_rays + self.shadow_rays) * self.shapes.len() as u64
    }
}

/// POV-Ray's `DEPTH_TOLERANCE`.
const DEPTH_TOLERANCE: f64 = 1e-6;
/// Shadow rays start this far toward the light (the host's `SHADOW_TOLERANCE`).
const SHADOW_TOLERANCE: f64 = 1e-3;

/// `scenes/seed.pov` at `width x height`: camera `<0, 1.6, -5>` looking at `<0, 0.2, 0>`,
/// `angle 60`; sphere `<0, 1, 0>, 1`; plane `y, 0`; light `<-4, 8, -6>`.
///
/// ```
/// let w = modules::accel::workload::seed(320, 240);
/// assert_eq!(w.primary_rays, 76_800);
/// // The seed counted 280,916 tests for its 320x240 scene.
/// assert!((w.intersection_tests() as f64 / 280_916.0 - 1.0).abs() < 0.05);
/// ```
pub fn seed(width: u32, height: u32) -> Workload {
    let shapes = vec![
        Shape::Sphere {
            center: DVec3::new(0.0, 1.0, 0.0),
            radius: 1.0,
        },
        Shape::Plane {
            normal: DVec3::Y,
            distance: 0.0,
        },
    ];
    let light = DVec3::new(-4.0, 8.0, -6.0);
    // POV-Ray 3.7 camera: right 1.33 x, up y, direction from `angle`, then look_at.
    let location = DVec3::new(0.0, 1.6, -5.0);
    let look_at = DVec3::new(0.0, 0.2, 0.0);
    let right_len = 1.33;
    let dir_len = right_len / (60f64.to_radians() / 2.0).tan() / 2.0;
    let d = (look_at - location).normalize();
    let r = DVec3::Y.cross(d).normalize();
    let up = d.cross(r);
    let direction = d * dir_len;
    let right = r * right_len;
    let bounds = Bounds {
        t_min: DEPTH_TOLERANCE,
        ..Bounds::for_format(Format::F64)
    };
    let nearest = |ray: &Ray| {
        shapes
            .iter()
            .filter_map(|s| reference_with(ray, s, Algorithm::Robust, &bounds).map(|h| (h, *s)))
            .min_by(|a, b| a.0.t.total_cmp(&b.0.t))
    };
    let (w, h) = (f64::from(width), f64::from(height));
    let mut batches = Vec::new();
    let (mut primary_rays, mut shadow_rays) = (0, 0);
    for j in 0..height {
        let mut row = Vec::with_capacity(width as usize);
        let mut shadows = Vec::new();
        for i in 0..width {
            let x0 = (f64::from(i) + 0.5) / w - 0.5;
            let y0 = ((h - 1.0) - (f64::from(j) - 0.5)) / h - 0.5;
            let ray = Ray::new(location, direction + x0 * right + y0 * up);
            row.push(ray);
            if let Some((hit, shape)) = nearest(&ray) {
                let p = hit.point;
                let mut n = match shape {
                    Shape::Sphere { center, radius } => (p - center) / radius,
                    Shape::Plane { normal, .. } => normal,
                    Shape::Triangle { p1, p2, p3 } => (p1 - p2).cross(p3 - p2).normalize(),
                };
                if n.dot(ray.dir) > 0.0 {
                    n = -n;
                }
                let l = (light - p).normalize();
                if n.dot(l) >= 1e-10 {
                    shadows.push(Ray {
                        origin: p + SHADOW_TOLERANCE * l,
                        dir: l,
                    });
                }
            }
        }
        primary_rays += row.len() as u64;
        shadow_rays += shadows.len() as u64;
        batches.push(row);
        if !shadows.is_empty() {
            batches.push(shadows);
        }
    }
    Workload {
        shapes,
        batches,
        primary_rays,
        shadow_rays,
    }
}
