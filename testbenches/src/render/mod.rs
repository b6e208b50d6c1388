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
mod lighting;
mod rows;
mod surface;

use crate::scene::Scene;

pub use camera::primary_ray;
pub use compare::RowComparison;
pub use compare::{compare, psnr, Comparison};
pub use frame::{
    encode_rgb8, encode_row, srgb_encode, PixelExceptions, Render, RenderCounts, RenderError,
};
pub use intersector::{
    BestHit, BvhCounts, BvhIntersector, Candidates, Culling, DatapathIntersector, Intersector,
    ObjectTest, SoftwareIntersector, TestedIntersector,
};
pub use rows::{RenderSummary, Row, RowRenderer};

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

/// Renders `scene` through `intersector`; `progress(rows_done, rows)` is called after each row.
/// The whole frame is kept; [`RowRenderer`] gives the rows one at a time instead.
pub fn render(
    scene: &Scene,
    intersector: &mut dyn Intersector,
    opts: &RenderOptions,
    progress: &mut dyn FnMut(u32, u32),
) -> Result<Render, RenderError> {
    let mut rows = RowRenderer::new(scene, intersector, opts)?;
    let pixels = opts.width as usize * opts.height as usize;
    let mut out = Render {
        width: opts.width,
        height: opts.height,
        color: Vec::with_capacity(pixels),
        depth: Vec::with_capacity(pixels),
        object: Vec::with_capacity(pixels),
        exceptions: Vec::with_capacity(pixels),
        assumed_gamma: scene.assumed_gamma,
        max_abs_ray_origin: 0.0,
        counts: RenderCounts::default(),
        row_first_ray: Vec::new(),
    };
    while let Some(row) = rows.next_row()? {
        out.color.extend_from_slice(row.color);
        out.depth.extend_from_slice(row.depth);
        out.object.extend_from_slice(row.object);
        out.exceptions.extend_from_slice(row.exceptions);
        progress(row.index + 1, opts.height);
    }
    let summary = rows.finish();
    out.max_abs_ray_origin = summary.max_abs_ray_origin;
    out.counts = summary.counts;
    out.row_first_ray = summary.row_first_ray;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use modules::datapath::{Counters, Datapath};
    use modules::Algorithm;

    use glam::DVec3;
    use modules::geom::{Ray, Shape};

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
