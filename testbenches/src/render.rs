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

use glam::DVec3;
use image::RgbImage;
use modules::datapath::{reference, Counters, Datapath, DpShape};
use modules::geom::{Hit, Ray, Shape};
use modules::Algorithm;

use crate::scene::{Camera, Scene};

/// The nearest hit of one ray: which object (index into the loaded shapes) and where.
/// Same shape as `modules::accel::BestHit`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BestHit {
    /// Object index, in load order.
    pub object: u32,
    /// Depth, point and shape tag.
    pub hit: Hit,
}

/// What the renderer asks of an intersection engine: load the scene's shapes once, then answer
/// batches of rays with the nearest hit of each (one answer per ray, in order).
pub trait Intersector {
    /// Loads the shapes (object index = position). Called once per render, before any ray.
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String>;
    /// The nearest hit of each ray, `None` for a miss.
    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>>;
    /// Arithmetic exceptions counted so far (overflow, division by zero, invalid), if the
    /// intersector has a number format that can raise them.
    fn counters(&self) -> Option<Counters> {
        None
    }
    /// The exceptions each ray of the last [`Intersector::find_intersections`] call counted
    /// (conversion and tests; one entry per ray, in order), if the intersector has a number
    /// format that can raise them. The renderer marks the pixels those rays belong to.
    fn take_ray_exceptions(&mut self) -> Option<Vec<Counters>> {
        None
    }
}

/// POV-Ray's `SMALL_TOLERANCE`: a shadow ray ignores hits nearer than this to its surface point.
/// The renderer starts shadow rays this far along the light direction instead, so that an
/// accelerator with a coarse number format sees the same tolerance.
pub const SHADOW_TOLERANCE: f64 = 1.0e-3;

/// POV-Ray's `EPSILON`: a light with `N·L` below this is behind the surface (no shadow ray).
pub const POV_EPSILON: f64 = 1.0e-10;

/// The f64 software path: every ray against every shape through the one f64 reference test
/// ([`modules::datapath::reference`]), nearest hit wins (the first on ties, as the seed's
/// "better than the best" comparison).
#[derive(Debug)]
pub struct SoftwareIntersector {
    algorithm: Algorithm,
    shapes: Vec<Shape>,
    intersection_tests: u64,
}

impl Default for SoftwareIntersector {
    fn default() -> Self {
        Self::new()
    }
}

impl SoftwareIntersector {
    /// The f64 path with the `robust` ray-sphere algorithm; [`Intersector::load`] gives it shapes.
    pub fn new() -> Self {
        Self::with_algorithm(Algorithm::Robust)
    }

    /// The f64 path with a chosen ray-sphere algorithm.
    pub fn with_algorithm(algorithm: Algorithm) -> Self {
        SoftwareIntersector {
            algorithm,
            shapes: Vec::new(),
            intersection_tests: 0,
        }
    }

    /// Ray-shape tests performed so far.
    pub fn intersection_tests(&self) -> u64 {
        self.intersection_tests
    }
}

/// Keeps the least-depth hit, the first one on ties.
fn nearest<'a>(hits: impl Iterator<Item = (usize, Option<Hit>)> + 'a) -> Option<BestHit> {
    let mut best: Option<BestHit> = None;
    for (i, hit) in hits {
        if let Some(hit) = hit {
            if !matches!(best, Some(b) if b.hit.t <= hit.t) {
                best = Some(BestHit {
                    object: i as u32,
                    hit,
                });
            }
        }
    }
    best
}

impl Intersector for SoftwareIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        self.shapes = shapes.to_vec();
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.intersection_tests += rays.len() as u64 * self.shapes.len() as u64;
        let alg = self.algorithm;
        rays.iter()
            .map(|ray| {
                nearest(
                    self.shapes
                        .iter()
                        .enumerate()
                        .map(|(i, s)| (i, reference(ray, s, alg))),
                )
            })
            .collect()
    }
}

/// The bit-true datapath without the accelerator's timing: each shape converted once (the
/// ShapeLoader's rounding), each ray converted, every (ray, shape) pair through
/// [`Datapath::intersect`]. Its answers are what any timed model in the same format must give;
/// exceptions are summed in [`Intersector::counters`].
#[derive(Debug)]
pub struct DatapathIntersector {
    datapath: Datapath,
    shapes: Vec<DpShape>,
    counters: Counters,
    rays_with_exceptions: u64,
    last: Vec<Counters>,
}

impl DatapathIntersector {
    /// A datapath intersector; [`Intersector::load`] converts the shapes.
    pub fn new(datapath: Datapath) -> Self {
        DatapathIntersector {
            datapath,
            shapes: Vec::new(),
            counters: Counters::default(),
            rays_with_exceptions: 0,
            last: Vec::new(),
        }
    }

    /// Rays whose conversion or tests counted an exception.
    pub fn rays_with_exceptions(&self) -> u64 {
        self.rays_with_exceptions
    }
}

impl Intersector for DatapathIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        let mut c = Counters::default();
        self.shapes = shapes
            .iter()
            .map(|s| self.datapath.load_shape(s, &mut c))
            .collect();
        self.counters += c;
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.last.clear();
        rays.iter()
            .map(|ray| {
                let mut c = Counters::default();
                let r = self.datapath.load_ray(ray, &mut c);
                let dp = &self.datapath;
                let best = nearest(
                    self.shapes
                        .iter()
                        .enumerate()
                        .map(|(i, s)| (i, dp.intersect(&r, s, &mut c))),
                );
                if c.any() {
                    self.rays_with_exceptions += 1;
                }
                self.counters += c;
                self.last.push(c);
                best
            })
            .collect()
    }

    fn counters(&self) -> Option<Counters> {
        Some(self.counters)
    }

    fn take_ray_exceptions(&mut self) -> Option<Vec<Counters>> {
        Some(std::mem::take(&mut self.last))
    }
}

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

/// Work done, counted as the seed counts it: every ray is tested against every object.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RenderCounts {
    /// One per pixel.
    pub primary_rays: u64,
    /// One per lit primary hit per light (`N·L >= EPSILON`).
    pub shadow_rays: u64,
    /// `primary_rays + shadow_rays`.
    pub rays: u64,
    /// `rays x objects`.
    pub intersection_tests: u64,
    /// Primary rays that hit an object.
    pub primary_hits: u64,
    /// Shadow rays blocked before reaching their light.
    pub shadow_rays_blocked: u64,
    /// Answers dropped because their depth or point was not finite (counted as misses).
    pub non_finite_hits: u64,
    /// Pixels a ray of which (primary or shadow) counted a fixed-point overflow.
    pub pixels_touched_by_overflow: u64,
    /// Pixels a ray of which counted an invalid operation (NaN, 0/0, √ of a negative).
    pub pixels_touched_by_invalid: u64,
    /// Pixels a ray of which counted a division by zero.
    pub pixels_touched_by_div_by_zero: u64,
}

/// Exceptions that touched one pixel (any of its rays), as bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PixelExceptions(u8);

impl PixelExceptions {
    const OVERFLOW: u8 = 1;
    const DIV_BY_ZERO: u8 = 2;
    const INVALID: u8 = 4;

    /// Adds the exceptions `c` counted.
    pub fn add(&mut self, c: &Counters) {
        if c.overflows > 0 {
            self.0 |= Self::OVERFLOW;
        }
        if c.div_by_zero > 0 {
            self.0 |= Self::DIV_BY_ZERO;
        }
        if c.invalid > 0 {
            self.0 |= Self::INVALID;
        }
    }
    /// A ray of the pixel overflowed.
    pub fn overflow(self) -> bool {
        self.0 & Self::OVERFLOW != 0
    }
    /// A ray of the pixel divided by zero.
    pub fn div_by_zero(self) -> bool {
        self.0 & Self::DIV_BY_ZERO != 0
    }
    /// A ray of the pixel raised an invalid operation.
    pub fn invalid(self) -> bool {
        self.0 & Self::INVALID != 0
    }
    /// Any exception.
    pub fn any(self) -> bool {
        self.0 != 0
    }
}

/// A rendered frame: working-space colour, primary depth and object per pixel, and counts.
#[derive(Clone, Debug, PartialEq)]
pub struct Render {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Colour per pixel, row-major from the top-left, before clipping and gamma.
    pub color: Vec<DVec3>,
    /// Depth `t` of the primary hit per pixel.
    pub depth: Vec<Option<f64>>,
    /// Object index of the primary hit per pixel.
    pub object: Vec<Option<u32>>,
    /// Exceptions the pixel's rays counted (empty masks if the intersector reports none).
    pub exceptions: Vec<PixelExceptions>,
    /// Working gamma of the scene (`assumed_gamma`).
    pub assumed_gamma: f64,
    /// Largest |coordinate| of any ray origin sent (camera, shadow-ray starts): the `rays_bound`
    /// a number format must hold, known only after tracing (plane hits reach the horizon).
    pub max_abs_ray_origin: f64,
    /// Rays and tests.
    pub counts: RenderCounts,
    /// Per row, the index of its first primary ray among all rays sent (primary and shadow,
    /// in sending order): where a row starts in the accelerator's ray numbering.
    pub row_first_ray: Vec<u64>,
}

/// Why a render failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RenderError {
    /// The intersector refused the shapes.
    #[error("the intersector could not load the scene's {objects} objects: {reason}")]
    Load {
        /// Objects in the scene.
        objects: usize,
        /// The intersector's reason.
        reason: String,
    },
    /// The intersector answered a batch with the wrong number of results.
    #[error("the intersector answered {got} results for {sent} rays")]
    AnswerCount {
        /// Rays sent.
        sent: usize,
        /// Answers received.
        got: usize,
    },
    /// The intersector named an object that was not loaded.
    #[error("the intersector reported object {object}, but only {objects} were loaded")]
    BadObject {
        /// Reported index.
        object: u32,
        /// Loaded objects.
        objects: usize,
    },
    /// Zero-sized image.
    #[error("image size {width}x{height} is empty")]
    EmptyImage {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// Two renders of different sizes were compared.
    #[error("cannot compare a {0}x{1} render with a {2}x{3} one")]
    SizeMismatch(u32, u32, u32, u32),
}

/// The primary ray through the centre of pixel `(i, j)` (column, row from the top), as POV-Ray
/// 3.7's `TracePixel::CreateCameraRay` builds it for the perspective camera.
pub fn primary_ray(camera: &Camera, i: u32, j: u32, width: u32, height: u32) -> Ray {
    let (w, h) = (f64::from(width), f64::from(height));
    let x0 = (f64::from(i) + 0.5) / w - 0.5;
    let y0 = ((h - 1.0) - (f64::from(j) - 0.5)) / h - 0.5;
    Ray::new(
        camera.location,
        camera.direction + x0 * camera.right + y0 * camera.up,
    )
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

/// sRGB transfer function (linear -> encoded), IEC 61966-2-1.
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

impl Render {
    /// The 8-bit sRGB image POV-Ray 3.7 would write: each channel clipped to [0, 1], raised to
    /// `assumed_gamma` (working space to linear), sRGB-encoded, rounded to nearest.
    pub fn to_rgb8(&self) -> RgbImage {
        let g = self.assumed_gamma;
        let enc = |v: f64| -> u8 {
            let c = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
            let lin = if g == 1.0 { c } else { c.powf(g) };
            (srgb_encode(lin) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8
        };
        let mut img = RgbImage::new(self.width, self.height);
        for (px, c) in img.pixels_mut().zip(&self.color) {
            *px = image::Rgb([enc(c.x), enc(c.y), enc(c.z)]);
        }
        img
    }
}

/// How a render differs from a reference render of the same scene.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// PSNR of the 8-bit images in dB (all channels); `None` when identical (infinite).
    pub psnr_db: Option<f64>,
    /// Pixels whose 8-bit colour differs.
    pub pixels_differing: u64,
    /// Pixels where one render hit an object and the other did not, or hit another object.
    pub hit_mismatches: u64,
    /// Largest |depth - reference depth| over pixels where both hit the same object.
    pub max_abs_depth_error: f64,
    /// Mean |depth - reference depth| over those pixels; `None` if there are none.
    pub mean_abs_depth_error: Option<f64>,
    /// Pixels where both hit the same object (the depth errors are over these).
    pub pixels_hit_by_both: u64,
}

/// PSNR in dB of two 8-bit RGB images of equal size; `None` if they are identical.
pub fn psnr(a: &RgbImage, b: &RgbImage) -> Result<Option<f64>, RenderError> {
    if a.dimensions() != b.dimensions() {
        return Err(RenderError::SizeMismatch(
            a.width(),
            a.height(),
            b.width(),
            b.height(),
        ));
    }
    let mut sum = 0u64;
    for (p, q) in a.as_raw().iter().zip(b.as_raw()) {
        let d = i64::from(*p) - i64::from(*q);
        sum += (d * d) as u64;
    }
    if sum == 0 {
        return Ok(None);
    }
    let mse = sum as f64 / a.as_raw().len() as f64;
    Ok(Some(10.0 * (255.0f64 * 255.0 / mse).log10()))
}

/// Compares `test` with `reference` per pixel and draws the error map: black where the 8-bit
/// colours agree, red with brightness 96 + 16·(largest channel difference) (saturating) where they
/// differ, white where the primary rays hit different objects (or one missed).
pub fn compare(test: &Render, reference: &Render) -> Result<(Comparison, RgbImage), RenderError> {
    if (test.width, test.height) != (reference.width, reference.height) {
        return Err(RenderError::SizeMismatch(
            test.width,
            test.height,
            reference.width,
            reference.height,
        ));
    }
    let (a, b) = (test.to_rgb8(), reference.to_rgb8());
    let mut map = RgbImage::new(test.width, test.height);
    let mut cmp = Comparison {
        psnr_db: psnr(&a, &b)?,
        pixels_differing: 0,
        hit_mismatches: 0,
        max_abs_depth_error: 0.0,
        mean_abs_depth_error: None,
        pixels_hit_by_both: 0,
    };
    let mut depth_error_sum = 0.0;
    for (k, ((pa, pb), out)) in a.pixels().zip(b.pixels()).zip(map.pixels_mut()).enumerate() {
        let diff = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
        if test.object[k] != reference.object[k] {
            cmp.hit_mismatches += 1;
            *out = image::Rgb([255, 255, 255]);
        } else {
            if let (Some(t), Some(r)) = (test.depth[k], reference.depth[k]) {
                cmp.max_abs_depth_error = cmp.max_abs_depth_error.max((t - r).abs());
                depth_error_sum += (t - r).abs();
                cmp.pixels_hit_by_both += 1;
            }
            if diff > 0 {
                *out = image::Rgb([(96 + 16 * u32::from(diff)).min(255) as u8, 0, 0]);
            }
        }
        if diff > 0 {
            cmp.pixels_differing += 1;
        }
    }
    cmp.mean_abs_depth_error =
        (cmp.pixels_hit_by_both > 0).then(|| depth_error_sum / cmp.pixels_hit_by_both as f64);
    Ok((cmp, map))
}

#[cfg(test)]
mod tests {
    use super::*;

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
