//! The renderer one row at a time. A row's rays go out in generations, each one batch through
//! the [`Intersector`] (the accelerator's objects) and through the host's objects (f64): the
//! primary rays, then the shadow rays of that generation's hits, then their reflected and
//! refracted rays, until `max_trace_level` or `adc_bailout` stops them. Only one row is kept,
//! so a caller that folds the rows into what it needs (an 8-bit image, a comparison) renders
//! any size in the memory of its own buffers.

use glam::DVec3;
use modules::geom::{Ray, Shape};

use super::camera::primary_ray;
use super::frame::{PixelExceptions, RenderCounts, RenderError};
use super::intersector::{BestHit, Intersector};
use super::lighting::{self, LitPoint};
use super::surface::{may_transmit, pigment_color, surface};
use super::{RenderOptions, POV_EPSILON, SHADOW_TOLERANCE};
use crate::geometry::{self as geo, ShapeTests};
use crate::scene::{Interior, Projection, Scene, TextureDef};

/// Every answer's object id is checked against the scene's objects where it arrives
/// ([`RenderError::BadObject`]).
const CHECKED: &str = "an object id checked on arrival";

/// What a ray of a generation was cast for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Primary,
    Reflected,
    Refracted,
}

/// A ray waiting for its answer: the pixel it adds to and how much.
#[derive(Clone, Copy, Debug)]
struct Task {
    column: usize,
    weight: DVec3,
    level: u32,
    kind: Kind,
    /// The interior the ray travels through (fading), if inside an object.
    inside: Option<Interior>,
}

/// A light's contribution waiting for its shadow ray's answer.
#[derive(Clone, Copy, Debug)]
struct PendingLight {
    /// Column of the pixel in the row.
    column: usize,
    /// Distance to the light along the ray.
    distance: f64,
    /// What the pixel gains when the light is not blocked (already weighted).
    contribution: DVec3,
}

/// The nearest hit of a ray over the accelerator's and the host's objects.
#[derive(Clone, Copy, Debug)]
struct SceneHit {
    t: f64,
    point: DVec3,
    /// The outward normal (not yet facing the ray).
    normal: DVec3,
    /// Object index: the accelerator's objects first, then the host's.
    object: u32,
    texture: u32,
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
    /// Object index of the primary hit per pixel (the accelerator's objects first, then the
    /// host's).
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
    /// Objects loaded into the intersector (the shapes themselves are not kept).
    objects: usize,
    intersector: &'i mut dyn Intersector,
    width: u32,
    height: u32,
    next: u32,
    max_abs_ray_origin: f64,
    counts: RenderCounts,
    host_tests: ShapeTests,
    row_first_ray: Vec<u64>,
    /// Whether each accelerated object's texture may let light through.
    transmits: Vec<bool>,
    scratch: Vec<geo::Intersection>,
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
        let objects = shapes.len();
        intersector
            .load(&shapes)
            .map_err(|reason| RenderError::Load { objects, reason })?;
        drop(shapes);
        let w = width as usize;
        let transmits = scene
            .textures
            .iter()
            .map(may_transmit)
            .collect::<Vec<bool>>();
        Ok(RowRenderer {
            scene,
            objects,
            intersector,
            width,
            height,
            next: 0,
            max_abs_ray_origin: 0.0,
            counts: RenderCounts::default(),
            host_tests: ShapeTests::default(),
            row_first_ray: Vec::with_capacity(height as usize),
            transmits,
            scratch: Vec::new(),
            color: Vec::with_capacity(w),
            depth: Vec::with_capacity(w),
            object: Vec::with_capacity(w),
            exceptions: Vec::with_capacity(w),
        })
    }

    /// Sends a batch to the intersector; `columns[k]` is the pixel ray `k` belongs to.
    fn accelerate(
        &mut self,
        rays: &[Ray],
        columns: &[usize],
        call: Call<'_>,
    ) -> Result<Vec<Option<BestHit>>, RenderError> {
        let objects = self.objects;
        for r in rays {
            self.max_abs_ray_origin = self.max_abs_ray_origin.max(r.origin.abs().max_element());
        }
        let answers = match call {
            Call::Shadow(t_max) => self.intersector.find_shadow_intersections(rays, t_max),
            Call::Primary => {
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
            }
            Call::Any => self.intersector.find_intersections(rays),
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
                    self.exceptions[columns[k]].add(c);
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

    /// The nearest hit over both sets of objects, given the accelerator's answer.
    fn nearest(
        &mut self,
        ray: &Ray,
        accel: Option<BestHit>,
        primary: bool,
        kind: Kind,
    ) -> Option<SceneHit> {
        let scene = self.scene;
        let mut best = accel.map(|b| {
            let o = scene.objects.get(b.object as usize).expect(CHECKED);
            let normal = match o.shape {
                Shape::Sphere { center, radius } => (b.hit.point - center) / radius,
                Shape::Plane { normal, .. } => normal,
                Shape::Triangle { p1, p2, p3 } => scene
                    .objects
                    .smooth_normal(b.object as usize, b.hit.point)
                    .unwrap_or_else(|| (p1 - p2).cross(p3 - p2).normalize()),
            };
            SceneHit {
                t: b.hit.t,
                point: b.hit.point,
                normal,
                object: b.object,
                texture: o.texture,
            }
        });
        if scene.host_objects.is_empty() {
            return best;
        }
        let gray = geo::Ray {
            origin: ray.origin,
            dir: ray.dir,
        };
        let limit = best.map_or(geo::MAX_DISTANCE, |b| b.t);
        let mut t_max = limit;
        for (k, h) in scene.host_objects.iter().enumerate() {
            if (primary && h.flags.no_image) || (kind == Kind::Reflected && h.flags.no_reflection) {
                continue;
            }
            self.counts.host_tests += 1;
            if let Some(i) = h.solid.nearest_with(
                &gray,
                geo::MIN_ISECT_DEPTH,
                t_max,
                &mut self.host_tests,
                &mut self.scratch,
            ) {
                if i.t < t_max {
                    t_max = i.t;
                    best = Some(SceneHit {
                        t: i.t,
                        point: i.point,
                        normal: i.normal,
                        object: (scene.objects.len() + k) as u32,
                        texture: i.texture.unwrap_or(h.texture),
                    });
                }
            }
        }
        best
    }

    /// The first host object that blocks a shadow ray before `t_max`.
    fn host_blocker(&mut self, ray: &Ray, t_max: f64) -> Option<SceneHit> {
        let scene = self.scene;
        let gray = geo::Ray {
            origin: ray.origin,
            dir: ray.dir,
        };
        let mut best: Option<SceneHit> = None;
        let mut limit = t_max;
        for (k, h) in scene.host_objects.iter().enumerate() {
            if h.flags.no_shadow {
                continue;
            }
            self.counts.host_tests += 1;
            self.scratch.clear();
            h.solid
                .all_intersections(&gray, &mut self.scratch, &mut self.host_tests);
            for i in &self.scratch {
                if i.no_shadow || i.t < geo::MIN_ISECT_DEPTH || i.t >= limit {
                    continue;
                }
                limit = i.t;
                best = Some(SceneHit {
                    t: i.t,
                    point: i.point,
                    normal: i.normal,
                    object: (scene.objects.len() + k) as u32,
                    texture: i.texture.unwrap_or(h.texture),
                });
            }
        }
        best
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
        self.color.clear();
        self.color.resize(w, DVec3::ZERO);
        self.depth.clear();
        self.depth.resize(w, None);
        self.object.clear();
        self.object.resize(w, None);
        self.exceptions.clear();
        self.exceptions.resize(w, PixelExceptions::default());

        let mut rays: Vec<Ray> = (0..width)
            .map(|i| primary_ray(&scene.camera, i, j, width, height))
            .collect();
        let mut tasks: Vec<Task> = (0..w)
            .map(|column| Task {
                column,
                weight: DVec3::ONE,
                level: 1,
                kind: Kind::Primary,
                inside: None,
            })
            .collect();
        self.counts.primary_rays += w as u64;
        let mut first = true;
        while !tasks.is_empty() {
            let columns: Vec<usize> = tasks.iter().map(|t| t.column).collect();
            let call = if first && scene.camera.projection == Projection::Perspective {
                Call::Primary
            } else {
                Call::Any
            };
            let answers = self.accelerate(&rays, &columns, call)?;
            let mut shadow_rays = Vec::new();
            let mut pending = Vec::new();
            let mut next_rays = Vec::new();
            let mut next_tasks = Vec::new();
            for (k, (ray, task)) in rays.iter().zip(&tasks).enumerate() {
                let hit = self.nearest(ray, answers[k], task.kind == Kind::Primary, task.kind);
                let mut weight = task.weight;
                let Some(hit) = hit else {
                    let mut bg = self.background(ray);
                    if let Some(f) = scene.fog {
                        // At infinite depth only the fog's filter and transmit let the
                        // background through.
                        let fog = DVec3::new(f.color[0], f.color[1], f.color[2]);
                        let (fil, tr) = (f.color[3], f.color[4]);
                        bg = (1.0 - fil - tr) * fog + bg * (fil * fog + DVec3::splat(tr));
                    }
                    if first {
                        self.color[task.column] = bg;
                    } else {
                        self.color[task.column] += weight * bg;
                    }
                    continue;
                };
                if let Some(int) = task.inside {
                    weight *= lighting::fade(&int, hit.t);
                }
                if let Some(f) = scene.fog {
                    // POV-Ray's constant fog: a share k = exp(-t / distance) of the colour
                    // behind comes through, the rest is the fog's own colour, whose filter
                    // and transmit let the light behind through as well.
                    let k = (-hit.t / f.distance).exp();
                    let fog = DVec3::new(f.color[0], f.color[1], f.color[2]);
                    let (fil, tr) = (f.color[3], f.color[4]);
                    self.color[task.column] += weight * (1.0 - k) * (1.0 - fil - tr) * fog;
                    weight *= DVec3::splat(k) + (1.0 - k) * (fil * fog + DVec3::splat(tr));
                }
                if first {
                    self.counts.primary_hits += 1;
                    self.depth[task.column] = Some(hit.t);
                    self.object[task.column] = Some(hit.object);
                }
                self.shade(
                    ray,
                    task,
                    weight,
                    &hit,
                    &mut shadow_rays,
                    &mut pending,
                    &mut next_rays,
                    &mut next_tasks,
                );
            }
            self.shadows(shadow_rays, pending)?;
            rays = next_rays;
            tasks = next_tasks;
            first = false;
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

    /// The colour of a ray that hits nothing: the sky sphere, else the background.
    fn background(&self, ray: &Ray) -> DVec3 {
        let scene = self.scene;
        if scene.sky_sphere.is_empty() {
            return scene.background;
        }
        let mut c = DVec3::ZERO;
        let mut through = 1.0;
        for p in scene.sky_sphere.iter().rev() {
            let s = pigment_color(p, ray.dir);
            let op = 1.0 - (s[3] + s[4]).clamp(0.0, 1.0);
            c += through * op * DVec3::new(s[0], s[1], s[2]);
            through *= 1.0 - op;
        }
        c + through * scene.background
    }

    /// Shades one hit: ambient and emission now, lights after their shadow rays, reflected
    /// and refracted rays into the next generation.
    #[allow(clippy::too_many_arguments)]
    fn shade(
        &mut self,
        ray: &Ray,
        task: &Task,
        weight: DVec3,
        hit: &SceneHit,
        shadow_rays: &mut Vec<Ray>,
        pending: &mut Vec<PendingLight>,
        next_rays: &mut Vec<Ray>,
        next_tasks: &mut Vec<Task>,
    ) {
        let scene = self.scene;
        let tex: &TextureDef = &scene.textures[hit.texture as usize];
        let mut n = hit.normal;
        let entering = n.dot(ray.dir) < 0.0;
        if !entering {
            n = -n;
        }
        let s = surface(tex, hit.point, n);
        let mut sn = s.normal;
        if sn.dot(ray.dir) > 0.0 {
            sn = -sn;
        }
        let lit = LitPoint {
            normal: sn,
            eye: ray.dir,
            color: s.color,
            finish: s.finish,
            legacy: scene.version < 3.7,
        };
        let col = task.column;
        let local = lit.emitted(scene.ambient_light);
        if task.kind == Kind::Primary && weight == DVec3::ONE {
            self.color[col] = local;
        } else {
            self.color[col] += weight * local;
        }
        for light in &scene.lights {
            let Some(toward) = lighting::toward(light, hit.point) else {
                continue;
            };
            let Some(c) = lit.lit_by(&toward) else {
                continue;
            };
            let c = if weight == DVec3::ONE { c } else { weight * c };
            if light.shadowless {
                self.color[col] += c;
                continue;
            }
            if light.area.is_none() {
                shadow_rays.push(Ray {
                    origin: hit.point + SHADOW_TOLERANCE * toward.dir,
                    dir: toward.dir,
                });
                pending.push(PendingLight {
                    column: col,
                    distance: toward.distance,
                    contribution: c,
                });
                continue;
            }
            // An area light: the centre lights the point, its grid decides the shadow.
            let targets = lighting::shadow_targets(light, hit.point);
            let share = c / targets.len() as f64;
            for target in targets {
                let to = target - hit.point;
                let distance = to.length();
                if distance <= SHADOW_TOLERANCE {
                    self.color[col] += share;
                    continue;
                }
                let dir = to / distance;
                shadow_rays.push(Ray {
                    origin: hit.point + SHADOW_TOLERANCE * dir,
                    dir,
                });
                pending.push(PendingLight {
                    column: col,
                    distance,
                    contribution: share,
                });
            }
        }
        if task.level >= scene.max_trace_level {
            return;
        }
        let object_interior = self.interior_of(hit.object);
        // Reflection.
        let reflec = lit.reflectivity(object_interior.ior);
        if reflec.max_element() > 0.0 {
            let wr = weight * reflec;
            if wr.max_element() > scene.adc_bailout {
                let d = ray.dir - 2.0 * ray.dir.dot(sn) * sn;
                next_rays.push(Ray::new(hit.point + SHADOW_TOLERANCE * d.normalize(), d));
                self.counts.reflected_rays += 1;
                next_tasks.push(Task {
                    column: col,
                    weight: wr,
                    level: task.level + 1,
                    kind: Kind::Reflected,
                    inside: task.inside,
                });
            }
        }
        // Transmission (filter and transmit), refracted by the interior's ior.
        let tc = lit.transmitted();
        if tc.max_element() > 0.0 {
            let mut wt = weight * tc;
            if s.finish.conserve_energy {
                wt *= (DVec3::ONE - reflec).min(DVec3::ONE);
            }
            if wt.max_element() > scene.adc_bailout {
                let (eta, inside_after) = if entering {
                    (1.0 / object_interior.ior, Some(object_interior))
                } else {
                    (object_interior.ior, None)
                };
                let d = ray.dir;
                let cos_i = -d.dot(sn);
                let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
                let (dir, inside) = if object_interior.ior == 1.0 {
                    (d, inside_after)
                } else if k < 0.0 {
                    // Total internal reflection: the transmitted share is reflected.
                    (d + 2.0 * cos_i * sn, task.inside)
                } else {
                    (eta * d + (eta * cos_i - k.sqrt()) * sn, inside_after)
                };
                let dir = dir.normalize();
                next_rays.push(Ray::new(hit.point + SHADOW_TOLERANCE * dir, dir));
                self.counts.refracted_rays += 1;
                next_tasks.push(Task {
                    column: col,
                    weight: wt,
                    level: task.level + 1,
                    kind: Kind::Refracted,
                    inside,
                });
            }
        }
    }

    fn interior_of(&self, object: u32) -> Interior {
        let scene = self.scene;
        let i = object as usize;
        if i < scene.objects.len() {
            scene.objects.get(i).expect(CHECKED).interior
        } else {
            scene.host_objects[i - scene.objects.len()].interior
        }
    }

    /// Traces shadow rays until each reaches its light or an opaque object; transparent
    /// objects on the way filter the light by their transmitted colour.
    fn shadows(
        &mut self,
        mut rays: Vec<Ray>,
        mut pending: Vec<PendingLight>,
    ) -> Result<(), RenderError> {
        let scene = self.scene;
        let mut first = true;
        while !rays.is_empty() {
            let columns: Vec<usize> = pending.iter().map(|p| p.column).collect();
            let t_max: Vec<f64> = pending
                .iter()
                .map(|p| p.distance - SHADOW_TOLERANCE)
                .collect();
            let blocks = self.accelerate(&rays, &columns, Call::Shadow(&t_max))?;
            if first {
                self.counts.shadow_rays += rays.len() as u64;
            }
            let mut next_rays = Vec::new();
            let mut next_pending = Vec::new();
            for (k, (pl, block)) in pending.iter().zip(&blocks).enumerate() {
                let ray = rays[k];
                let limit = pl.distance - SHADOW_TOLERANCE;
                let mut blocker = block.filter(|b| b.hit.t < limit).and_then(|b| {
                    let o = scene.objects.get(b.object as usize).expect(CHECKED);
                    (!o.flags.no_shadow).then_some(SceneHit {
                        t: b.hit.t,
                        point: b.hit.point,
                        normal: DVec3::ZERO,
                        object: b.object,
                        texture: o.texture,
                    })
                });
                if !scene.host_objects.is_empty() {
                    let lim = blocker.map_or(limit, |b| b.t);
                    if let Some(h) = self.host_blocker(&ray, lim) {
                        blocker = Some(h);
                    }
                }
                match blocker {
                    None => self.color[pl.column] += pl.contribution,
                    Some(b) => {
                        self.counts.shadow_rays_blocked += 1;
                        if !self.transmits[b.texture as usize] {
                            continue;
                        }
                        let tex = &scene.textures[b.texture as usize];
                        let s = surface(tex, b.point, DVec3::Y);
                        let through = DVec3::new(s.color[0], s.color[1], s.color[2]) * s.color[3]
                            + DVec3::splat(s.color[4]);
                        let c = pl.contribution * through;
                        if c.max_element() <= scene.adc_bailout * 1.0e-3 {
                            continue;
                        }
                        next_rays.push(Ray {
                            origin: b.point + SHADOW_TOLERANCE * ray.dir,
                            dir: ray.dir,
                        });
                        next_pending.push(PendingLight {
                            column: pl.column,
                            distance: pl.distance - b.t - SHADOW_TOLERANCE,
                            contribution: c,
                        });
                    }
                }
            }
            rays = next_rays;
            pending = next_pending;
            first = false;
        }
        Ok(())
    }

    /// The figures of the rows rendered so far (all of them once [`next_row`](Self::next_row)
    /// has returned `None`).
    pub fn finish(self) -> RenderSummary {
        let mut counts = self.counts;
        counts.host_tests_by_shape = self.host_tests;
        RenderSummary {
            width: self.width,
            height: self.height,
            max_abs_ray_origin: self.max_abs_ray_origin,
            counts,
            row_first_ray: self.row_first_ray,
        }
    }
}

/// Which intersector call a batch goes through.
enum Call<'a> {
    Primary,
    Any,
    Shadow(&'a [f64]),
}

/// POV-Ray's `EPSILON` below which a light is behind the surface.
pub(crate) const LIGHT_EPSILON: f64 = POV_EPSILON;
