//! The host renderer: POV-Ray 3.7's camera and shading for the scene subset, with every primary and
//! shadow ray sent through an [`Intersector`] in batches (a row of primary rays, then that row's
//! shadow rays), as POV-Ray's `FindIntersection` was sent to the accelerator in the seed.
//!
//! Shading follows POV-Ray 3.7 (`trace.cpp`): the normal is flipped to face the eye; colour =
//! `ambient·pigment` plus, for each light whose direction makes `N·L >= EPSILON` and whose shadow
//! ray is not blocked, `diffuse·(N·L)·pigment·light` and `phong·(R·L)^phong_size·light`, with `R`
//! the eye ray reflected about `N`. Output: clipped to [0, 1], decoded from the working gamma
//! (`assumed_gamma`) and encoded as sRGB, POV-Ray 3.7's default `File_Gamma` for PNG.
//!
//! ```
//! use testbenches::render::{render, RenderOptions, SoftwareIntersector};
//! use testbenches::scene::parse_str;
//! let scene = parse_str("s.pov", "camera { location <0,0,-3> look_at 0 }
//!     light_source { <5,5,-5> color rgb 1 } sphere { 0, 1 pigment { color rgb <1,0,0> } }").unwrap();
//! let mut sw = SoftwareIntersector::new();
//! let out = render(&scene, &mut sw, &RenderOptions { width: 32, height: 24 }, &mut |_, _| {}).unwrap();
//! assert_eq!(out.counts.primary_rays, 32 * 24);
//! // every ray is tested against every object, as the seed counts tests
//! assert_eq!(out.counts.intersection_tests, out.counts.rays * 1);
//! ```

mod camera;
mod compare;
mod frame;
mod intersector;

use glam::DVec3;
use modules::geom::{Ray, Shape};

use crate::scene::Scene;

pub use camera::primary_ray;
pub use compare::{compare, psnr, Comparison};
pub use frame::{srgb_encode, PixelExceptions, Render, RenderCounts, RenderError};
pub use intersector::{BestHit, DatapathIntersector, Intersector, SoftwareIntersector};

/// POV-Ray's `SMALL_TOLERANCE`: a shadow ray ignores hits nearer than this to its surface point.
/// The renderer starts shadow rays this far along the light direction instead, so that an
/// accelerator with a coarse number format sees the same tolerance.
pub const SHADOW_TOLERANCE: f64 = 1.0e-3;

/// POV-Ray's `EPSILON`: a light with `N·L` below this is behind the surface (no shadow ray).
pub const POV_EPSILON: f64 = 1.0e-10;

/// Image size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Default for RenderOptions {
    /// The seed's 320x240.
    fn default() -> Self {
        RenderOptions {
            width: 320,
            height: 240,
        }
    }
}

/// A shading step waiting for its shadow ray's answer.
struct PendingLight {
    pixel: usize,
    light: usize,
    distance: f64,
    diffuse: DVec3,
    phong: DVec3,
}

/// Renders `scene` through `intersector`; `progress(rows_done, rows)` is called after each row.
pub fn render(
    scene: &Scene,
    intersector: &mut dyn Intersector,
    opts: &RenderOptions,
    progress: &mut dyn FnMut(u32, u32),
) -> Result<Render, RenderError> {
    let (width, height) = (opts.width, opts.height);
    if width == 0 || height == 0 {
        return Err(RenderError::EmptyImage { width, height });
    }
    let shapes = scene.shapes();
    let objects = shapes.len();
    intersector
        .load(&shapes)
        .map_err(|reason| RenderError::Load { objects, reason })?;
    let pixels = width as usize * height as usize;
    let mut out = Render {
        width,
        height,
        color: vec![scene.background; pixels],
        depth: vec![None; pixels],
        object: vec![None; pixels],
        exceptions: vec![PixelExceptions::default(); pixels],
        assumed_gamma: scene.assumed_gamma,
        max_abs_ray_origin: 0.0,
        counts: RenderCounts::default(),
        row_first_ray: Vec::with_capacity(height as usize),
    };
    let mut max_abs_ray_origin = 0.0f64;
    let mut counts = RenderCounts::default();
    let mut exceptions = vec![PixelExceptions::default(); pixels];
    // Traces a batch; `pixel_of(k)` is the pixel ray `k` belongs to.
    let mut trace = |rays: &[Ray],
                     counts: &mut RenderCounts,
                     pixel_of: &dyn Fn(usize) -> usize|
     -> Result<Vec<Option<BestHit>>, RenderError> {
        for r in rays {
            max_abs_ray_origin = max_abs_ray_origin.max(r.origin.abs().max_element());
        }
        let answers = intersector.find_intersections(rays);
        if answers.len() != rays.len() {
            return Err(RenderError::AnswerCount {
                sent: rays.len(),
                got: answers.len(),
            });
        }
        if let Some(per_ray) = intersector.take_ray_exceptions() {
            if per_ray.len() != rays.len() {
                return Err(RenderError::AnswerCount {
                    sent: rays.len(),
                    got: per_ray.len(),
                });
            }
            for (k, c) in per_ray.iter().enumerate() {
                if c.any() {
                    exceptions[pixel_of(k)].add(c);
                }
            }
        }
        counts.rays += rays.len() as u64;
        counts.intersection_tests += rays.len() as u64 * objects as u64;
        answers
            .into_iter()
            .map(|a| match a {
                Some(b) if b.object as usize >= objects => Err(RenderError::BadObject {
                    object: b.object,
                    objects,
                }),
                Some(b) if !(b.hit.t.is_finite() && b.hit.point.is_finite()) => {
                    counts.non_finite_hits += 1;
                    Ok(None)
                }
                other => Ok(other),
            })
            .collect()
    };

    let mut rays = Vec::with_capacity(width as usize);
    let mut pending: Vec<PendingLight> = Vec::new();
    let mut shadow_rays = Vec::new();
    for j in 0..height {
        out.row_first_ray.push(counts.rays);
        rays.clear();
        rays.extend((0..width).map(|i| primary_ray(&scene.camera, i, j, width, height)));
        let row = j as usize * width as usize;
        let hits = trace(&rays, &mut counts, &|k| row + k)?;
        counts.primary_rays += rays.len() as u64;
        pending.clear();
        shadow_rays.clear();
        for (i, (ray, hit)) in rays.iter().zip(&hits).enumerate() {
            let Some(best) = hit else { continue };
            let pixel = j as usize * width as usize + i;
            counts.primary_hits += 1;
            let obj = &scene.objects[best.object as usize];
            let p = best.hit.point;
            let mut n = match obj.shape {
                Shape::Sphere { center, radius } => (p - center) / radius,
                Shape::Plane { normal, .. } => normal,
            };
            if n.dot(ray.dir) > 0.0 {
                n = -n;
            }
            out.depth[pixel] = Some(best.hit.t);
            out.object[pixel] = Some(best.object);
            out.color[pixel] = obj.finish.ambient * obj.pigment;
            let reflected = ray.dir - 2.0 * ray.dir.dot(n) * n;
            for (li, light) in scene.lights.iter().enumerate() {
                let to_light = light.position - p;
                let distance = to_light.length();
                if distance <= SHADOW_TOLERANCE {
                    continue;
                }
                let l = to_light / distance;
                let cos = n.dot(l);
                if cos < POV_EPSILON {
                    continue;
                }
                let diffuse = obj.finish.diffuse * cos * obj.pigment * light.color;
                let mut phong = DVec3::ZERO;
                let rl = reflected.dot(l);
                if obj.finish.phong > 0.0
                    && rl > 0.0
                    && (obj.finish.phong_size < 60.0 || rl > 0.0008)
                {
                    phong = obj.finish.phong * rl.powf(obj.finish.phong_size) * light.color;
                }
                shadow_rays.push(Ray {
                    origin: p + SHADOW_TOLERANCE * l,
                    dir: l,
                });
                pending.push(PendingLight {
                    pixel,
                    light: li,
                    distance,
                    diffuse,
                    phong,
                });
            }
        }
        if !shadow_rays.is_empty() {
            let blocks = trace(&shadow_rays, &mut counts, &|k| pending[k].pixel)?;
            counts.shadow_rays += shadow_rays.len() as u64;
            for (pl, block) in pending.iter().zip(&blocks) {
                let blocked = block.is_some_and(|b| b.hit.t < pl.distance - SHADOW_TOLERANCE);
                if blocked {
                    counts.shadow_rays_blocked += 1;
                } else {
                    debug_assert!(pl.light < scene.lights.len());
                    out.color[pl.pixel] += pl.diffuse + pl.phong;
                }
            }
        }
        progress(j + 1, height);
    }
    counts.pixels_touched_by_overflow = exceptions.iter().filter(|e| e.overflow()).count() as u64;
    counts.pixels_touched_by_invalid = exceptions.iter().filter(|e| e.invalid()).count() as u64;
    counts.pixels_touched_by_div_by_zero =
        exceptions.iter().filter(|e| e.div_by_zero()).count() as u64;
    out.exceptions = exceptions;
    out.counts = counts;
    out.max_abs_ray_origin = max_abs_ray_origin;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use modules::datapath::{Counters, Datapath};
    use modules::Algorithm;

    use super::*;
    use crate::scene::Camera;

    #[test]
    fn pixel_centres_follow_pov_ray() {
        let cam = Camera::default();
        // top-left pixel of a 4x2 image: x0 = 0.125 - 0.5, y0 = 0.5 - 0.25
        let r = primary_ray(&cam, 0, 0, 4, 2);
        let want = (DVec3::Z + (-0.375) * cam.right + 0.25 * cam.up).normalize();
        assert!((r.dir - want).length() < 1e-15);
    }

    #[test]
    fn nearest_hit_wins_and_ties_keep_the_first() {
        let shapes = [
            Shape::Sphere {
                center: DVec3::new(0.0, 0.0, 10.0),
                radius: 1.0,
            },
            Shape::Sphere {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 1.0,
            },
            Shape::Sphere {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 1.0,
            },
        ];
        let rays = [
            Ray::new(DVec3::ZERO, DVec3::Z),
            Ray::new(DVec3::ZERO, -DVec3::Z),
        ];
        let mut sw = SoftwareIntersector::new();
        sw.load(&shapes).unwrap();
        let a = sw.find_intersections(&rays);
        assert_eq!(a[0].map(|b| (b.object, b.hit.t)), Some((1, 4.0)));
        assert_eq!(a[1], None);
        assert_eq!(sw.intersection_tests(), 6);
        // The f64 datapath is bit-identical to the reference.
        let mut dp = DatapathIntersector::new(Datapath::new(
            modules::format::Format::F64,
            Algorithm::Robust,
        ));
        dp.load(&shapes).unwrap();
        assert_eq!(dp.find_intersections(&rays), a);
        assert_eq!(dp.counters(), Some(Counters::default()));
    }

    #[test]
    fn wrong_answer_count_is_an_error() {
        struct Short;
        impl Intersector for Short {
            fn load(&mut self, _: &[Shape]) -> Result<(), String> {
                Ok(())
            }
            fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
                vec![None; rays.len() - 1]
            }
        }
        let scene = crate::scene::parse_str("s.pov", "sphere { z*3, 1 }").unwrap();
        let err = render(
            &scene,
            &mut Short,
            &RenderOptions {
                width: 4,
                height: 2,
            },
            &mut |_, _| {},
        )
        .unwrap_err();
        assert_eq!(err, RenderError::AnswerCount { sent: 4, got: 3 });
    }

    #[test]
    fn srgb_matches_pov_ray_output() {
        // POV-Ray 3.7.0 writes background rgb <0.5, 0.2, 0.05> (assumed_gamma 1) as (188, 124, 63)
        // and, with assumed_gamma 2.2, as (128, 48, 5).
        let mut r = Render {
            width: 1,
            height: 1,
            color: vec![DVec3::new(0.5, 0.2, 0.05)],
            depth: vec![None],
            object: vec![None],
            exceptions: vec![PixelExceptions::default()],
            assumed_gamma: 1.0,
            max_abs_ray_origin: 0.0,
            counts: RenderCounts::default(),
            row_first_ray: vec![0],
        };
        assert_eq!(r.to_rgb8().get_pixel(0, 0).0, [188, 124, 63]);
        r.assumed_gamma = 2.2;
        assert_eq!(r.to_rgb8().get_pixel(0, 0).0, [128, 48, 5]);
    }
}
