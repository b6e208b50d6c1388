//! The accelerator model as the renderer's intersector, and a wall-clock timer around one.

use std::cell::{OnceCell, RefCell};
use std::time::{Duration, Instant};

use sha2::{Digest, Sha256};

use modules::accel::Accelerator;
use modules::accel::RunError;
use modules::datapath::DpCamera;
use modules::datapath::{Counters, Datapath, DpShape};
use modules::geom::{Camera, Ray, Shape};

use super::config::JobError;
use crate::render::{BestHit, Intersector};

/// The accelerator model as the renderer's [`Intersector`]: objects loaded once at
/// elaboration, every batch of rays through [`Accelerator::find_intersections`]. Per-ray
/// exception counts (for the pixels they touch) come from the same bit-true datapath in the
/// same format, computed only for batches in which the accelerator counted an exception, and
/// checked to add up to the accelerator's own counts.
pub struct AcceleratorIntersector {
    acc: Accelerator,
    /// What was loaded: the shapes' count and SHA-256 ([`fingerprint`]), not a copy of them.
    loaded: (usize, [u8; 32]),
    datapath: Datapath,
    /// The shapes in the datapath's format, for the replica's per-ray exceptions: converted
    /// when first needed (a design with a traversal unit replays its own walks instead).
    dp_shapes: OnceCell<Vec<DpShape>>,
    /// The shapes as loaded, until `dp_shapes` is made from them.
    pending: RefCell<Option<Vec<Shape>>>,
    counters: Counters,
    last: Vec<Counters>,
    error: Option<JobError>,
    wall: Duration,
    /// The camera sent to the camera unit, as the replica converted it.
    camera: Option<(Camera, DpCamera)>,
    /// The replica's counts for the camera's conversion, not yet matched.
    camera_counters: Counters,
}

impl AcceleratorIntersector {
    /// Wraps an accelerator elaborated for `shapes`.
    pub fn new(acc: Accelerator, shapes: &[Shape]) -> Result<Self, JobError> {
        let datapath = acc.datapath();
        let counters = acc.stats().counters;
        let pending = needs_replica(&acc).then(|| shapes.to_vec());
        Ok(AcceleratorIntersector {
            acc,
            loaded: fingerprint(shapes),
            datapath,
            dp_shapes: OnceCell::new(),
            pending: RefCell::new(pending),
            counters,
            last: Vec::new(),
            error: None,
            wall: Duration::ZERO,
            camera: None,
            camera_counters: Counters::default(),
        })
    }

    /// The error that stopped the render, if any.
    pub fn take_error(&mut self) -> Option<JobError> {
        self.error.take()
    }

    /// Wall time inside the accelerator.
    pub fn wall(&self) -> Duration {
        self.wall
    }

    /// The accelerator.
    pub fn into_accelerator(self) -> Accelerator {
        self.acc
    }

    /// Per-ray exceptions of row `row`'s primary rays as the camera unit generates them, by
    /// the datapath replica (the row's offset counted with its first ray).
    fn attribute_row(&self, camera: &DpCamera, row: u32) -> Vec<Counters> {
        let mut y0c = Counters::default();
        let y0 = self.datapath.camera_row(camera, row, &mut y0c);
        (0..camera.width())
            .map(|i| {
                let mut c = if i == 0 { y0c } else { Counters::default() };
                let ray = self.datapath.camera_ray(camera, y0, i, &mut c);
                for s in self.dp_shapes() {
                    let _ = self.datapath.intersect(&ray, s, &mut c);
                }
                c
            })
            .collect()
    }

    /// The loaded shapes in the datapath's format (converted on first use; the conversion's
    /// counts are the ShapeLoader's, already in the accelerator's).
    fn dp_shapes(&self) -> &[DpShape] {
        self.dp_shapes.get_or_init(|| {
            let mut c = Counters::default();
            self.pending
                .borrow_mut()
                .take()
                .unwrap_or_default()
                .iter()
                .map(|s| self.datapath.load_shape(s, &mut c))
                .collect()
        })
    }

    /// The accelerator's counters since the last call.
    fn take_delta(&mut self) -> Counters {
        let now = self.acc.stats().counters;
        let delta = Counters {
            overflows: now.overflows - self.counters.overflows,
            div_by_zero: now.div_by_zero - self.counters.div_by_zero,
            invalid: now.invalid - self.counters.invalid,
        };
        self.counters = now;
        delta
    }

    /// Checks a batch's per-ray exceptions against the accelerator's and keeps them.
    fn keep_exceptions(
        &mut self,
        n: usize,
        delta: Counters,
        per_ray: impl FnOnce(&Self) -> Vec<Counters>,
    ) -> bool {
        if delta.any() {
            let per_ray = per_ray(self);
            let sum: Counters = per_ray.iter().copied().sum();
            if sum != delta {
                self.error = Some(JobError::Attribution(format!(
                    "a batch of {n} rays counted {delta} in the accelerator but {sum} in the datapath",
                )));
                return false;
            }
            self.last = per_ray;
        } else {
            self.last = vec![Counters::default(); n];
        }
        true
    }

    /// A batch through the accelerator (`shadow`: the shadow rays' bounds, for the traversal
    /// unit), its exceptions attributed to its rays; a failed run keeps the error and answers
    /// nothing.
    fn answer(&mut self, rays: &[Ray], shadow: Option<&[f64]>) -> Vec<Option<BestHit>> {
        self.last.clear();
        if self.error.is_some() {
            return Vec::new();
        }
        let t = Instant::now();
        let answers = match shadow {
            None => self.acc.find_intersections(rays),
            Some(t_max) => self.acc.find_shadow_intersections(rays, t_max),
        };
        self.wall += t.elapsed();
        let answers = match answers {
            Ok(a) => a,
            Err(e) => {
                self.error = Some(JobError::Run(e));
                return Vec::new();
            }
        };
        let delta = self.take_delta();
        if !self.keep_exceptions(rays.len(), delta, |me| me.attribute(rays, shadow)) {
            return Vec::new();
        }
        answers
    }

    /// Per-ray exceptions of `rays`, by the datapath replica (the traversal unit's own replay
    /// of each walk for a design with one; `shadow`: the shadow rays' bounds).
    fn attribute(&self, rays: &[Ray], shadow: Option<&[f64]>) -> Vec<Counters> {
        if self.acc.has_traversal() {
            return rays
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    self.acc
                        .traversal_ray_counters(r, shadow.map(|s| s[i]))
                        .unwrap_or_default()
                })
                .collect();
        }
        rays.iter()
            .map(|r| {
                let mut c = Counters::default();
                let ray = self.datapath.load_ray(r, &mut c);
                for s in self.dp_shapes() {
                    let _ = self.datapath.intersect(&ray, s, &mut c);
                }
                c
            })
            .collect()
    }
}

impl Intersector for AcceleratorIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        let print = fingerprint(shapes);
        if print == self.loaded {
            return Ok(());
        }
        self.acc.load_scene(shapes).map_err(|e| e.to_string())?;
        self.dp_shapes = OnceCell::new();
        *self.pending.borrow_mut() = needs_replica(&self.acc).then(|| shapes.to_vec());
        self.loaded = print;
        self.counters = self.acc.stats().counters;
        Ok(())
    }

    /// Answers the batch; on a failed run (deadlock, limit) keeps the error and answers
    /// nothing, which stops the render.
    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.answer(rays, None)
    }

    /// Shadow rays with their bounds: the traversal unit stops at a first hit below the
    /// bound; the other designs answer the nearest hit.
    fn find_shadow_intersections(&mut self, rays: &[Ray], t_max: &[f64]) -> Vec<Option<BestHit>> {
        let shadow = self.acc.has_traversal().then_some(t_max);
        self.answer(rays, shadow)
    }

    /// With ray generation on the accelerator, the camera unit's rays (the camera sent once,
    /// its conversion counted apart from any ray); otherwise the host's `rays`.
    fn find_primary_intersections(
        &mut self,
        camera: &Camera,
        row: u32,
        rays: &[Ray],
    ) -> Vec<Option<BestHit>> {
        if !self.acc.generates_rays() {
            return self.find_intersections(rays);
        }
        self.last.clear();
        if self.error.is_some() {
            return Vec::new();
        }
        if self.camera.as_ref().map(|(c, _)| c) != Some(camera) {
            let mut c = Counters::default();
            let dp = self.datapath.load_camera(camera, &mut c);
            self.camera = Some((*camera, dp));
            self.camera_counters = c;
        }
        let t = Instant::now();
        let answers = self.acc.find_primary_intersections(camera, row);
        self.wall += t.elapsed();
        let answers = match answers {
            Ok(a) => a,
            Err(e) => {
                self.error = Some(JobError::Run(e));
                return Vec::new();
            }
        };
        // The camera's own conversion (counted when it was sent) belongs to no ray.
        let mut delta = self.take_delta();
        let cc = std::mem::take(&mut self.camera_counters);
        if delta.overflows < cc.overflows
            || delta.div_by_zero < cc.div_by_zero
            || delta.invalid < cc.invalid
        {
            self.error = Some(JobError::Run(RunError::Model(format!(
                "the camera's conversion counted {cc} in the datapath but the accelerator counted {delta}"
            ))));
            return Vec::new();
        }
        delta.overflows -= cc.overflows;
        delta.div_by_zero -= cc.div_by_zero;
        delta.invalid -= cc.invalid;
        let Some((_, dpc)) = self.camera else {
            return Vec::new();
        };
        if !self.keep_exceptions(answers.len(), delta, |me| me.attribute_row(&dpc, row)) {
            return Vec::new();
        }
        answers
    }

    fn counters(&self) -> Option<Counters> {
        Some(self.counters)
    }

    fn take_ray_exceptions(&mut self) -> Option<Vec<Counters>> {
        Some(std::mem::take(&mut self.last))
    }
}

/// Measures wall time inside an intersector.
pub(super) struct Timed<'a> {
    pub(super) inner: &'a mut dyn Intersector,
    pub(super) wall: Duration,
}

impl Intersector for Timed<'_> {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        self.inner.load(shapes)
    }
    fn find_primary_intersections(
        &mut self,
        camera: &Camera,
        row: u32,
        rays: &[Ray],
    ) -> Vec<Option<BestHit>> {
        let t = Instant::now();
        let out = self.inner.find_primary_intersections(camera, row, rays);
        self.wall += t.elapsed();
        out
    }
    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        let t = Instant::now();
        let out = self.inner.find_intersections(rays);
        self.wall += t.elapsed();
        out
    }
    fn find_shadow_intersections(&mut self, rays: &[Ray], t_max: &[f64]) -> Vec<Option<BestHit>> {
        let t = Instant::now();
        let out = self.inner.find_shadow_intersections(rays, t_max);
        self.wall += t.elapsed();
        out
    }
    fn counters(&self) -> Option<Counters> {
        self.inner.counters()
    }
    fn take_ray_exceptions(&mut self) -> Option<Vec<Counters>> {
        self.inner.take_ray_exceptions()
    }
}

/// Whether per-ray exceptions need the shapes in the datapath's format: every design but one
/// whose traversal unit replays its own walks (and whose primary rays come from the host).
fn needs_replica(acc: &Accelerator) -> bool {
    !acc.has_traversal() || acc.generates_rays()
}

/// The shapes' count and the SHA-256 of their coordinates' bits, in order (what
/// [`AcceleratorIntersector`] remembers of a load instead of a copy).
fn fingerprint(shapes: &[Shape]) -> (usize, [u8; 32]) {
    let mut h = Sha256::new();
    for s in shapes {
        let (tag, words): (u8, Vec<f64>) = match *s {
            Shape::Sphere { center, radius } => (0, vec![center.x, center.y, center.z, radius]),
            Shape::Plane { normal, distance } => (1, vec![normal.x, normal.y, normal.z, distance]),
            Shape::Triangle { p1, p2, p3 } => (
                2,
                vec![p1.x, p1.y, p1.z, p2.x, p2.y, p2.z, p3.x, p3.y, p3.z],
            ),
        };
        h.update([tag]);
        for w in words {
            h.update(w.to_bits().to_le_bytes());
        }
    }
    (shapes.len(), h.finalize().into())
}
