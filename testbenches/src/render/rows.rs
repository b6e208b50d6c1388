//! The renderer one row at a time: a row of primary rays, then that row's shadow rays, shaded
//! into the row's colours, depths, objects and exceptions. Only one row is kept, so a caller
//! that folds the rows into what it needs (an 8-bit image, a comparison) renders any size in
//! the memory of its own buffers.

use glam::DVec3;
use modules::geom::{Ray, Shape};

use super::camera::primary_ray;
use super::frame::{PixelExceptions, RenderCounts, RenderError};
use super::intersector::{BestHit, Intersector};
use super::{RenderOptions, POV_EPSILON, SHADOW_TOLERANCE};
use crate::scene::Scene;

/// A shading step waiting for its shadow ray's answer.
struct PendingLight {
    /// Column of the pixel in the row.
    column: usize,
    distance: f64,
    diffuse: DVec3,
    phong: DVec3,
}

/// One rendered row (borrowed from the [`RowRenderer`] until the next row).
#[derive(Debug)]
pub struct Row<'a> {
    /// Row index from the top.
    pub index: u32,
    /// Colour per pixel, before clipping and gamma.
    pub color: &'a [DVec3],
    /// Depth `t` of the primary hit per pixel.
    pub depth: &'a [Option<f64>],
    /// Object index of the primary hit per pixel.
    pub object: &'a [Option<u32>],
    /// Exceptions the pixel's rays counted.
    pub exceptions: &'a [PixelExceptions],
}

/// What a whole render leaves besides its pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSummary {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// See [`super::Render::max_abs_ray_origin`].
    pub max_abs_ray_origin: f64,
    /// Rays and tests.
    pub counts: RenderCounts,
    /// See [`super::Render::row_first_ray`].
    pub row_first_ray: Vec<u64>,
}

/// Renders a scene row by row (see the module docs).
///
/// ```
/// use testbenches::render::{render, RenderOptions, RowRenderer, SoftwareIntersector};
/// use testbenches::scene::parse_str;
/// let scene = parse_str("s.pov", "camera { location <0,0,-3> look_at 0 }
///     light_source { <5,5,-5> color rgb 1 } sphere { 0, 1 }").unwrap();
/// let opts = RenderOptions { width: 8, height: 6 };
/// let whole = render(&scene, &mut SoftwareIntersector::new(), &opts, &mut |_, _| {}).unwrap();
/// let mut sw = SoftwareIntersector::new();
/// let mut rows = RowRenderer::new(&scene, &mut sw, &opts).unwrap();
/// while let Some(row) = rows.next_row().unwrap() {
///     let at = row.index as usize * 8;
///     assert_eq!(row.color, &whole.color[at..at + 8]);
/// }
/// assert_eq!(rows.finish().counts, whole.counts);
/// ```
pub struct RowRenderer<'s, 'i> {
    scene: &'s Scene,
    shapes: Vec<Shape>,
    intersector: &'i mut dyn Intersector,
    width: u32,
    height: u32,
    next: u32,
    max_abs_ray_origin: f64,
    counts: RenderCounts,
    row_first_ray: Vec<u64>,
    rays: Vec<Ray>,
    shadow_rays: Vec<Ray>,
    pending: Vec<PendingLight>,
    color: Vec<DVec3>,
    depth: Vec<Option<f64>>,
    object: Vec<Option<u32>>,
    exceptions: Vec<PixelExceptions>,
}

impl<'s, 'i> RowRenderer<'s, 'i> {
    /// Loads the scene's shapes into `intersector`, ready for row 0.
    pub fn new(
        scene: &'s Scene,
        intersector: &'i mut dyn Intersector,
        opts: &RenderOptions,
    ) -> Result<Self, RenderError> {
        let (width, height) = (opts.width, opts.height);
        if width == 0 || height == 0 {
            return Err(RenderError::EmptyImage { width, height });
        }
        let shapes = scene.shapes();
        intersector
            .load(&shapes)
            .map_err(|reason| RenderError::Load {
                objects: shapes.len(),
                reason,
            })?;
        let w = width as usize;
        Ok(RowRenderer {
            scene,
            shapes,
            intersector,
            width,
            height,
            next: 0,
            max_abs_ray_origin: 0.0,
            counts: RenderCounts::default(),
            row_first_ray: Vec::with_capacity(height as usize),
            rays: Vec::with_capacity(w),
            shadow_rays: Vec::new(),
            pending: Vec::new(),
            color: Vec::with_capacity(w),
            depth: Vec::with_capacity(w),
            object: Vec::with_capacity(w),
            exceptions: Vec::with_capacity(w),
        })
    }

    /// Traces a batch; `column_of(k)` is the column of the pixel ray `k` belongs to.
    fn trace(
        &mut self,
        shadow: bool,
        column_of: &dyn Fn(&[PendingLight], usize) -> usize,
    ) -> Result<Vec<Option<BestHit>>, RenderError> {
        let rays = if shadow {
            &self.shadow_rays
        } else {
            &self.rays
        };
        let objects = self.shapes.len();
        for r in rays {
            self.max_abs_ray_origin = self.max_abs_ray_origin.max(r.origin.abs().max_element());
        }
        let answers = if shadow {
            let t_max: Vec<f64> = self
                .pending
                .iter()
                .map(|pl| pl.distance - SHADOW_TOLERANCE)
                .collect();
            self.intersector.find_shadow_intersections(rays, &t_max)
        } else {
            let c = &self.scene.camera;
            let camera = modules::geom::Camera {
                location: c.location,
                direction: c.direction,
                right: c.right,
                up: c.up,
                width: self.width,
                height: self.height,
            };
            self.intersector
                .find_primary_intersections(&camera, self.next, rays)
        };
        if answers.len() != rays.len() {
            return Err(RenderError::AnswerCount {
                sent: rays.len(),
                got: answers.len(),
            });
        }
        if let Some(per_ray) = self.intersector.take_ray_exceptions() {
            if per_ray.len() != rays.len() {
                return Err(RenderError::AnswerCount {
                    sent: rays.len(),
                    got: per_ray.len(),
                });
            }
            for (k, c) in per_ray.iter().enumerate() {
                if c.any() {
                    self.exceptions[column_of(&self.pending, k)].add(c);
                }
            }
        }
        let counts = &mut self.counts;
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
    }

    /// Renders the next row; `None` after the last.
    pub fn next_row(&mut self) -> Result<Option<Row<'_>>, RenderError> {
        if self.next == self.height {
            return Ok(None);
        }
        let (j, width, height) = (self.next, self.width, self.height);
        let scene = self.scene;
        let w = width as usize;
        self.row_first_ray.push(self.counts.rays);
        self.rays.clear();
        self.rays
            .extend((0..width).map(|i| primary_ray(&scene.camera, i, j, width, height)));
        self.color.clear();
        self.color.resize(w, scene.background);
        self.depth.clear();
        self.depth.resize(w, None);
        self.object.clear();
        self.object.resize(w, None);
        self.exceptions.clear();
        self.exceptions.resize(w, PixelExceptions::default());
        let hits = self.trace(false, &|_, k| k)?;
        self.counts.primary_rays += w as u64;
        self.pending.clear();
        self.shadow_rays.clear();
        for (i, (ray, hit)) in self.rays.iter().zip(&hits).enumerate() {
            let Some(best) = hit else { continue };
            self.counts.primary_hits += 1;
            let obj = &scene.objects[best.object as usize];
            let p = best.hit.point;
            let mut n = match obj.shape {
                Shape::Sphere { center, radius } => (p - center) / radius,
                Shape::Plane { normal, .. } => normal,
                Shape::Triangle { p1, p2, p3 } => (p1 - p2).cross(p3 - p2).normalize(),
            };
            if n.dot(ray.dir) > 0.0 {
                n = -n;
            }
            self.depth[i] = Some(best.hit.t);
            self.object[i] = Some(best.object);
            self.color[i] = obj.finish.ambient * obj.pigment;
            let reflected = ray.dir - 2.0 * ray.dir.dot(n) * n;
            for light in &scene.lights {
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
                self.shadow_rays.push(Ray {
                    origin: p + SHADOW_TOLERANCE * l,
                    dir: l,
                });
                self.pending.push(PendingLight {
                    column: i,
                    distance,
                    diffuse,
                    phong,
                });
            }
        }
        if !self.shadow_rays.is_empty() {
            let blocks = self.trace(true, &|pending, k| pending[k].column)?;
            self.counts.shadow_rays += self.shadow_rays.len() as u64;
            for (pl, block) in self.pending.iter().zip(&blocks) {
                let blocked = block.is_some_and(|b| b.hit.t < pl.distance - SHADOW_TOLERANCE);
                if blocked {
                    self.counts.shadow_rays_blocked += 1;
                } else {
                    self.color[pl.column] += pl.diffuse + pl.phong;
                }
            }
        }
        let counts = &mut self.counts;
        for e in &self.exceptions {
            counts.pixels_touched_by_overflow += u64::from(e.overflow());
            counts.pixels_touched_by_invalid += u64::from(e.invalid());
            counts.pixels_touched_by_div_by_zero += u64::from(e.div_by_zero());
        }
        self.next += 1;
        Ok(Some(Row {
            index: j,
            color: &self.color,
            depth: &self.depth,
            object: &self.object,
            exceptions: &self.exceptions,
        }))
    }

    /// The figures of the rows rendered so far (all of them once [`next_row`](Self::next_row)
    /// has returned `None`).
    pub fn finish(self) -> RenderSummary {
        RenderSummary {
            width: self.width,
            height: self.height,
            max_abs_ray_origin: self.max_abs_ray_origin,
            counts: self.counts,
            row_first_ray: self.row_first_ray,
        }
    }
}
