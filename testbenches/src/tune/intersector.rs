//! The engines the tuner renders with: the per-signal datapath ([`MixedIntersector`]), one
//! format with the camera unit's primary rays ([`CameraIntersector`]), and the f64 reference
//! that also records every signal's range ([`ObservingIntersector`]).

use modules::accel::nearest_in_order;
use modules::datapath::{
    reference, Counters, Datapath, DpCamera, DpShape, DEPTH_TOLERANCE, REFERENCE_ALGORITHM,
};
use modules::geom::{Camera, Ray, Shape};
use modules::tuning::{MixedCamera, MixedDatapath, MixedRay, MixedShape, Ranges, SignalCounters};
use modules::Algorithm;

use crate::render::{BestHit, Intersector};

/// The bit-true datapath with a format per signal group, untimed: each shape converted once,
/// every (ray, shape) pair through [`MixedDatapath::intersect`], nearest hit by
/// [`modules::accel::keep_nearest`]; exceptions summed per group. With the camera unit
/// ([`MixedIntersector::with_camera_unit`]) the primary rays are the per-signal camera's
/// (the camera's conversion counted in the totals, a row's offset with its first ray).
#[derive(Debug)]
pub struct MixedIntersector {
    datapath: MixedDatapath,
    shapes: Vec<MixedShape>,
    counters: SignalCounters,
    last: Vec<Counters>,
    camera_unit: bool,
    camera: Option<(Camera, MixedCamera)>,
}

impl MixedIntersector {
    /// An intersector for `datapath`; [`Intersector::load`] converts the shapes.
    pub fn new(datapath: MixedDatapath) -> Self {
        MixedIntersector {
            datapath,
            shapes: Vec::new(),
            counters: SignalCounters::default(),
            last: Vec::new(),
            camera_unit: false,
            camera: None,
        }
    }

    /// The same, generating the primary rays in the camera unit.
    pub fn with_camera_unit(self) -> Self {
        MixedIntersector {
            camera_unit: true,
            ..self
        }
    }

    /// Exceptions so far, per group.
    pub fn signal_counters(&self) -> SignalCounters {
        self.counters
    }

    fn nearest(&mut self, r: &MixedRay, c: &mut SignalCounters) -> Option<BestHit> {
        nearest_in_order(self.shapes.iter().map(|s| self.datapath.intersect(r, s, c)))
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
                let best = self.nearest(&r, &mut c);
                self.counters.add(&c);
                self.last.push(c.total());
                best
            })
            .collect()
    }

    fn find_primary_intersections(
        &mut self,
        camera: &Camera,
        row: u32,
        rays: &[Ray],
    ) -> Vec<Option<BestHit>> {
        if !self.camera_unit {
            return self.find_intersections(rays);
        }
        self.last.clear();
        let cam = match self.camera {
            Some((c, m)) if c == *camera => m,
            _ => {
                let mut c = SignalCounters::default();
                let m = self.datapath.load_camera(camera, &mut c);
                self.counters.add(&c);
                self.camera = Some((*camera, m));
                m
            }
        };
        let mut c = SignalCounters::default();
        let y0 = self.datapath.camera_row(&cam, row, &mut c);
        (0..camera.width)
            .map(|i| {
                let r = self.datapath.camera_ray(&cam, y0, i, &mut c);
                let best = self.nearest(&r, &mut c);
                self.counters.add(&c);
                self.last.push(c.total());
                c = SignalCounters::default();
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

/// The bit-true datapath in one format with the camera unit's primary rays
/// ([`Datapath::camera_ray`]; other rays from the host), untimed, as
/// [`crate::render::DatapathIntersector`] otherwise.
#[derive(Debug)]
pub struct CameraIntersector {
    datapath: Datapath,
    shapes: Vec<DpShape>,
    counters: Counters,
    last: Vec<Counters>,
    camera: Option<(Camera, DpCamera)>,
}

impl CameraIntersector {
    /// An intersector for `datapath`; [`Intersector::load`] converts the shapes.
    pub fn new(datapath: Datapath) -> Self {
        CameraIntersector {
            datapath,
            shapes: Vec::new(),
            counters: Counters::default(),
            last: Vec::new(),
            camera: None,
        }
    }

    fn nearest(&self, r: &modules::datapath::DpRay, c: &mut Counters) -> Option<BestHit> {
        nearest_in_order(self.shapes.iter().map(|s| self.datapath.intersect(r, s, c)))
    }
}

impl Intersector for CameraIntersector {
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
                let best = self.nearest(&r, &mut c);
                self.counters += c;
                self.last.push(c);
                best
            })
            .collect()
    }

    fn find_primary_intersections(
        &mut self,
        camera: &Camera,
        row: u32,
        _rays: &[Ray],
    ) -> Vec<Option<BestHit>> {
        self.last.clear();
        let cam = match self.camera {
            Some((c, d)) if c == *camera => d,
            _ => {
                let mut c = Counters::default();
                let d = self.datapath.load_camera(camera, &mut c);
                self.counters += c;
                self.camera = Some((*camera, d));
                d
            }
        };
        let mut c = Counters::default();
        let y0 = self.datapath.camera_row(&cam, row, &mut c);
        (0..camera.width)
            .map(|i| {
                let r = self.datapath.camera_ray(&cam, y0, i, &mut c);
                let best = self.nearest(&r, &mut c);
                self.counters += c;
                self.last.push(c);
                c = Counters::default();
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

/// The f64 reference path ([`reference`](fn@modules::datapath::reference) with
/// [`REFERENCE_ALGORITHM`], as [`crate::render::SoftwareIntersector`]) that also observes each
/// (ray, shape) test's signal ranges for `algorithm` ([`Ranges::observe`]), each ray's
/// reciprocals and each shape's bounds as the traversal unit would hold them
/// ([`Ranges::observe_ray`], [`Ranges::observe_bounds`]): one pass gives the reference image
/// and the range analysis.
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
        for s in shapes {
            self.ranges.observe_bounds(s);
        }
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        rays.iter()
            .map(|ray| {
                self.ranges.observe_ray(ray);
                nearest_in_order(self.shapes.iter().map(|s| {
                    self.ranges.observe(ray, s, self.algorithm, DEPTH_TOLERANCE);
                    reference(ray, s, REFERENCE_ALGORITHM)
                }))
            })
            .collect()
    }
}
