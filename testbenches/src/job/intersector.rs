//! The accelerator model as the renderer's intersector, and a wall-clock timer around one.

use std::time::{Duration, Instant};

use modules::accel::Accelerator;
use modules::datapath::{Counters, Datapath, DpShape};
use modules::format::Format;
use modules::geom::{Ray, Shape};

use super::config::JobError;
use crate::render::{BestHit, Intersector};

/// The accelerator model as the renderer's [`Intersector`]: objects loaded once at
/// elaboration, every batch of rays through [`Accelerator::find_intersections`]. Per-ray
/// exception counts (for the pixels they touch) come from the same bit-true datapath in the
/// same format, computed only for batches in which the accelerator counted an exception, and
/// checked to add up to the accelerator's own counts.
pub struct AcceleratorIntersector {
    acc: Accelerator,
    loaded: Vec<Shape>,
    datapath: Datapath,
    dp_shapes: Vec<DpShape>,
    counters: Counters,
    last: Vec<Counters>,
    error: Option<JobError>,
    wall: Duration,
}

impl AcceleratorIntersector {
    /// Wraps an accelerator elaborated for `shapes`.
    pub fn new(acc: Accelerator, shapes: &[Shape]) -> Result<Self, JobError> {
        let format: Format = acc
            .elaboration()
            .format
            .parse()
            .map_err(|e| JobError::Attribution(format!("elaborated format: {e}")))?;
        let config = acc.config();
        let datapath =
            Datapath::new(format, config.algorithm).with_t_range(config.t_min, f64::INFINITY);
        let mut c = Counters::default();
        let dp_shapes = shapes
            .iter()
            .map(|s| datapath.load_shape(s, &mut c))
            .collect();
        let counters = acc.stats().counters;
        Ok(AcceleratorIntersector {
            acc,
            loaded: shapes.to_vec(),
            datapath,
            dp_shapes,
            counters,
            last: Vec::new(),
            error: None,
            wall: Duration::ZERO,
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

    /// Per-ray exceptions of `rays`, by the datapath replica.
    fn attribute(&self, rays: &[Ray]) -> Vec<Counters> {
        rays.iter()
            .map(|r| {
                let mut c = Counters::default();
                let ray = self.datapath.load_ray(r, &mut c);
                for s in &self.dp_shapes {
                    let _ = self.datapath.intersect(&ray, s, &mut c);
                }
                c
            })
            .collect()
    }
}

impl Intersector for AcceleratorIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        if shapes == self.loaded.as_slice() {
            return Ok(());
        }
        self.acc.load_scene(shapes).map_err(|e| e.to_string())?;
        let mut c = Counters::default();
        self.dp_shapes = shapes
            .iter()
            .map(|s| self.datapath.load_shape(s, &mut c))
            .collect();
        self.loaded = shapes.to_vec();
        self.counters = self.acc.stats().counters;
        Ok(())
    }

    /// Answers the batch; on a failed run (deadlock, limit) keeps the error and answers
    /// nothing, which stops the render.
    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.last.clear();
        if self.error.is_some() {
            return Vec::new();
        }
        let t = Instant::now();
        let answers = self.acc.find_intersections(rays);
        self.wall += t.elapsed();
        let answers = match answers {
            Ok(a) => a,
            Err(e) => {
                self.error = Some(JobError::Run(e));
                return Vec::new();
            }
        };
        let now = self.acc.stats().counters;
        let delta = Counters {
            overflows: now.overflows - self.counters.overflows,
            div_by_zero: now.div_by_zero - self.counters.div_by_zero,
            invalid: now.invalid - self.counters.invalid,
        };
        self.counters = now;
        if delta.any() {
            let per_ray = self.attribute(rays);
            let sum: Counters = per_ray.iter().copied().sum();
            if sum != delta {
                self.error = Some(JobError::Attribution(format!(
                    "a batch of {} rays counted {delta} in the accelerator but {sum} in the datapath",
                    rays.len()
                )));
                return Vec::new();
            }
            self.last = per_ray;
        } else {
            self.last = vec![Counters::default(); rays.len()];
        }
        answers
            .into_iter()
            .map(|a| {
                a.map(|b| BestHit {
                    object: b.object,
                    hit: b.hit,
                })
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

/// Measures wall time inside an intersector.
pub(super) struct Timed<'a> {
    pub(super) inner: &'a mut dyn Intersector,
    pub(super) wall: Duration,
}

impl Intersector for Timed<'_> {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        self.inner.load(shapes)
    }
    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        let t = Instant::now();
        let out = self.inner.find_intersections(rays);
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
