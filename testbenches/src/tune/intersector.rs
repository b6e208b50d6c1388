//! The engines the tuner renders with: the per-signal datapath ([`MixedIntersector`]) and the
//! f64 reference that also records every signal's range ([`ObservingIntersector`]).

use modules::accel::keep_nearest;
use modules::datapath::{reference, Counters, DEPTH_TOLERANCE, REFERENCE_ALGORITHM};
use modules::geom::{Ray, Shape};
use modules::tuning::{MixedDatapath, MixedShape, Ranges, SignalCounters};
use modules::Algorithm;

use crate::render::{BestHit, Intersector};

/// The bit-true datapath with a format per signal group, untimed: each shape converted once,
/// every (ray, shape) pair through [`MixedDatapath::intersect`], nearest hit by
/// [`keep_nearest`]; exceptions summed per group.
#[derive(Debug)]
pub struct MixedIntersector {
    datapath: MixedDatapath,
    shapes: Vec<MixedShape>,
    counters: SignalCounters,
    last: Vec<Counters>,
}

impl MixedIntersector {
    /// An intersector for `datapath`; [`Intersector::load`] converts the shapes.
    pub fn new(datapath: MixedDatapath) -> Self {
        MixedIntersector {
            datapath,
            shapes: Vec::new(),
            counters: SignalCounters::default(),
            last: Vec::new(),
        }
    }

    /// Exceptions so far, per group.
    pub fn signal_counters(&self) -> SignalCounters {
        self.counters
    }
}

impl Intersector for MixedIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        let mut c = SignalCounters::default();
        self.shapes = shapes
            .iter()
            .map(|s| self.datapath.load_shape(s, &mut c))
            .collect();
        self.counters.add(&c);
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.last.clear();
        rays.iter()
            .map(|ray| {
                let mut c = SignalCounters::default();
                let r = self.datapath.load_ray(ray, &mut c);
                let mut best = None;
                for (i, s) in self.shapes.iter().enumerate() {
                    if let Some(hit) = self.datapath.intersect(&r, s, &mut c) {
                        keep_nearest(&mut best, i as u32, hit);
                    }
                }
                self.counters.add(&c);
                self.last.push(c.total());
                best
            })
            .collect()
    }

    fn counters(&self) -> Option<Counters> {
        Some(self.counters.total())
    }

    fn take_ray_exceptions(&mut self) -> Option<Vec<Counters>> {
        Some(std::mem::take(&mut self.last))
    }
}

/// The f64 reference path ([`reference`](fn@modules::datapath::reference) with
/// [`REFERENCE_ALGORITHM`], as [`crate::render::SoftwareIntersector`]) that also observes each
/// (ray, shape) test's signal ranges for `algorithm` ([`Ranges::observe`]): one pass gives the
/// reference image and the range analysis.
#[derive(Debug)]
pub struct ObservingIntersector {
    algorithm: Algorithm,
    shapes: Vec<Shape>,
    ranges: Ranges,
}

impl ObservingIntersector {
    /// Observing for the datapath's `algorithm`.
    pub fn new(algorithm: Algorithm) -> Self {
        ObservingIntersector {
            algorithm,
            shapes: Vec::new(),
            ranges: Ranges::default(),
        }
    }

    /// What it observed.
    pub fn ranges(&self) -> Ranges {
        self.ranges
    }
}

impl Intersector for ObservingIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        self.shapes = shapes.to_vec();
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        rays.iter()
            .map(|ray| {
                let mut best = None;
                for (i, s) in self.shapes.iter().enumerate() {
                    self.ranges.observe(ray, s, self.algorithm, DEPTH_TOLERANCE);
                    if let Some(hit) = reference(ray, s, REFERENCE_ALGORITHM) {
                        keep_nearest(&mut best, i as u32, hit);
                    }
                }
                best
            })
            .collect()
    }
}
