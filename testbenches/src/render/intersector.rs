//! What the renderer asks of an intersection engine, and the host-side engines: the f64
//! software path, the bit-true datapath in one number format, and the f64 path through a
//! bounding volume hierarchy ([`BvhIntersector`]).

use modules::accel::nearest_in_order;
use modules::bvh::{Bvh, TraversalCounts};
use modules::datapath::{reference, Counters, Datapath, DpShape, REFERENCE_ALGORITHM};
use modules::geom::{Ray, Shape};
use modules::Algorithm;

/// The nearest hit of one ray: which object (index into the loaded shapes) and where; every
/// engine selects it with [`modules::accel::keep_nearest`], the collector's one rule.
pub use modules::accel::BestHit;

/// What the renderer asks of an intersection engine: load the scene's shapes once, then answer
/// batches of rays with the nearest hit of each (one answer per ray, in order).
pub trait Intersector {
    /// Loads the shapes (object index = position). Called once per render, before any ray.
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String>;
    /// The nearest hit of each ray, `None` for a miss.
    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>>;
    /// The nearest hit of each primary ray of row `row` of the image `camera` describes;
    /// `rays` are the host's own primary rays of that row (f64, column order). An engine
    /// that generates primary rays itself (a camera unit on the accelerator) answers for its
    /// rays; by default the host's rays are sent through
    /// [`Intersector::find_intersections`].
    fn find_primary_intersections(
        &mut self,
        camera: &modules::geom::Camera,
        row: u32,
        rays: &[Ray],
    ) -> Vec<Option<BestHit>> {
        let _ = (camera, row);
        self.find_intersections(rays)
    }
    /// The answers to a batch of shadow rays: ray `k` is blocked when the answer is a hit
    /// with `t < t_max[k]` (the light's distance less the tolerance). An engine may answer
    /// any hit below `t_max[k]` (the first it finds) instead of the nearest; by default the
    /// rays go through [`Intersector::find_intersections`] (the nearest hit).
    fn find_shadow_intersections(&mut self, rays: &[Ray], t_max: &[f64]) -> Vec<Option<BestHit>> {
        let _ = t_max;
        self.find_intersections(rays)
    }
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
    /// The f64 path with the reference's ray-sphere algorithm
    /// ([`modules::datapath::REFERENCE_ALGORITHM`], POV-Ray 3.7's): the reference image every
    /// error figure is measured against. [`Intersector::load`] gives it shapes.
    pub fn new() -> Self {
        Self::with_algorithm(REFERENCE_ALGORITHM)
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

impl Intersector for SoftwareIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        self.shapes = shapes.to_vec();
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.intersection_tests += rays.len() as u64 * self.shapes.len() as u64;
        let alg = self.algorithm;
        rays.iter()
            .map(|ray| nearest_in_order(self.shapes.iter().map(|s| reference(ray, s, alg))))
            .collect()
    }
}

/// Ray-box and ray-object tests of a [`BvhIntersector`], by kind of ray.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BvhCounts {
    /// Primary rays ([`Intersector::find_primary_intersections`]).
    pub primary: TraversalCounts,
    /// Shadow rays ([`Intersector::find_shadow_intersections`]: first hit below the light).
    pub shadow: TraversalCounts,
    /// Other rays ([`Intersector::find_intersections`]: nearest hit).
    pub other: TraversalCounts,
}

impl BvhCounts {
    /// All rays together.
    pub fn total(&self) -> TraversalCounts {
        let mut t = self.primary;
        t += self.shadow;
        t += self.other;
        t
    }
}

/// The f64 software path through a bounding volume hierarchy ([`modules::bvh`]): the same
/// nearest hit as [`SoftwareIntersector`] for every ray, a hit below the light for shadow
/// rays (the first found), with far fewer ray-object tests; it counts them ([`BvhCounts`]).
#[derive(Debug)]
pub struct BvhIntersector {
    algorithm: Algorithm,
    bvh: Option<Bvh>,
    counts: BvhCounts,
}

impl Default for BvhIntersector {
    fn default() -> Self {
        Self::new()
    }
}

impl BvhIntersector {
    /// With the reference's ray-sphere algorithm, as [`SoftwareIntersector::new`].
    pub fn new() -> Self {
        Self::with_algorithm(REFERENCE_ALGORITHM)
    }

    /// With a chosen ray-sphere algorithm.
    pub fn with_algorithm(algorithm: Algorithm) -> Self {
        BvhIntersector {
            algorithm,
            bvh: None,
            counts: BvhCounts::default(),
        }
    }

    /// The hierarchy of the loaded shapes.
    pub fn bvh(&self) -> Option<&Bvh> {
        self.bvh.as_ref()
    }

    /// Tests so far.
    pub fn counts(&self) -> BvhCounts {
        self.counts
    }

    fn nearest_all(&mut self, rays: &[Ray], primary: bool) -> Vec<Option<BestHit>> {
        let Some(bvh) = &self.bvh else {
            return vec![None; rays.len()];
        };
        let counts = if primary {
            &mut self.counts.primary
        } else {
            &mut self.counts.other
        };
        rays.iter()
            .map(|r| bvh.nearest(r, self.algorithm, counts))
            .collect()
    }
}

impl Intersector for BvhIntersector {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        self.bvh = None;
        self.bvh = Some(Bvh::build(shapes).map_err(|e| e.to_string())?);
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.nearest_all(rays, false)
    }

    fn find_primary_intersections(
        &mut self,
        _camera: &modules::geom::Camera,
        _row: u32,
        rays: &[Ray],
    ) -> Vec<Option<BestHit>> {
        self.nearest_all(rays, true)
    }

    fn find_shadow_intersections(&mut self, rays: &[Ray], t_max: &[f64]) -> Vec<Option<BestHit>> {
        let Some(bvh) = &self.bvh else {
            return vec![None; rays.len()];
        };
        let counts = &mut self.counts.shadow;
        rays.iter()
            .zip(t_max)
            .map(|(r, &t)| bvh.first_hit_below(r, t, self.algorithm, counts))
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
                let best =
                    nearest_in_order(self.shapes.iter().map(|s| dp.intersect(&r, s, &mut c)));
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
