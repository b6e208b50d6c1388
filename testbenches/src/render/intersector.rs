//! What the renderer asks of an intersection engine, and the host-side engines: the f64
//! software path, the f64 path through a bounding volume hierarchy ([`BvhIntersector`]), and
//! the bit-true datapath ([`TestedIntersector`], generic over the per-object test
//! [`ObjectTest`]: one format, or a format per signal group) testing each ray against the
//! objects [`Candidates`] gives it: every object, or those the hierarchy's boxes let through.
//!
//! # Culling a format under test
//! With [`Culling::Hierarchy`] a ray goes through the format's test only against the objects
//! of the leaves whose boxes it meets ([`Bvh::reached`], at any depth: no depth bound, so the
//! set depends on neither the answers nor the order leaves are visited) and the unbounded
//! ones, in index order, the nearest kept by [`modules::accel::keep_nearest`]: on equal
//! depths the lowest index, [`modules::accel::keep_nearest_any_order`]'s answer, the loop over
//! every object's answer restricted to those objects. The hierarchy is built over the shapes
//! as the format loaded them (back in `f64`, [`ObjectTest::shape_to_host`]) and the ray as
//! the format holds it ([`ObjectTest::ray_to_host`]); its boxes are `f64` rounded outwards to
//! `f32` ([`modules::bvh`]), so a culled object's loaded shape does not meet the ray: a hit a
//! culled test would have given is the format's own error (a far-off spurious hit of a bad
//! format), which the culled engine does not see, and exceptions of culled tests are not
//! counted. In a good format the two give the same image and counters (a test checks it). If
//! the loaded shapes give no hierarchy (a radius rounded to zero) every object is tested.

use modules::accel::{keep_nearest, nearest_in_order};
use modules::bvh::{Bvh, TraversalCounts};
use modules::datapath::{
    reference, Counters, Datapath, DpCamera, DpRay, DpShape, RowOffset, REFERENCE_ALGORITHM,
};
use modules::geom::{Camera, Hit, Ray, Shape};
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

/// Which objects a datapath engine tests each ray against (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Culling {
    /// Every object, as an accelerator without a traversal unit does.
    #[default]
    Exhaustive,
    /// The objects of the hierarchy's leaves the ray reaches, and the unbounded ones.
    Hierarchy,
}

impl Culling {
    /// Its name in output (`exhaustive`, `hierarchy`).
    pub fn name(self) -> &'static str {
        match self {
            Culling::Exhaustive => "exhaustive",
            Culling::Hierarchy => "hierarchy",
        }
    }
}

/// The objects each ray is tested against ([`Culling`]), and the nearest hit among them: the
/// one place an engine's per-object loop lives.
#[derive(Clone, Debug, Default)]
pub struct Candidates {
    culling: Culling,
    objects: usize,
    bvh: Option<Bvh>,
    reached: Vec<u32>,
    counts: TraversalCounts,
}

impl Candidates {
    /// Candidates by `culling`; [`Candidates::load`] gives them the shapes.
    pub fn new(culling: Culling) -> Self {
        Candidates {
            culling,
            ..Candidates::default()
        }
    }

    /// Takes the engine's `objects` objects; with [`Culling::Hierarchy`] builds the hierarchy
    /// over `shapes()`, them as the engine holds them in `f64` (every object is tested if it
    /// cannot be built).
    pub fn load(&mut self, objects: usize, shapes: impl FnOnce() -> Vec<Shape>) {
        self.objects = objects;
        self.bvh = match self.culling {
            Culling::Exhaustive => None,
            Culling::Hierarchy => Bvh::build(&shapes()).ok(),
        };
    }

    /// How the loaded shapes are culled: [`Culling::Hierarchy`] only if it was asked for and
    /// built.
    pub fn culling(&self) -> Culling {
        if self.bvh.is_some() {
            Culling::Hierarchy
        } else {
            Culling::Exhaustive
        }
    }

    /// Box and object tests so far (each ray's objects tested; box tests with the hierarchy).
    pub fn counts(&self) -> TraversalCounts {
        self.counts
    }

    /// The nearest hit of a ray (`ray`: it in `f64`, asked for only with the hierarchy) by
    /// `test` (the hit of the object of that index) over the ray's candidates in index
    /// order, kept by [`keep_nearest`].
    pub fn nearest(
        &mut self,
        ray: impl FnOnce() -> Ray,
        mut test: impl FnMut(usize) -> Option<Hit>,
    ) -> Option<BestHit> {
        let Some(bvh) = &self.bvh else {
            self.counts.rays += 1;
            self.counts.object_tests += self.objects as u64;
            return nearest_in_order((0..self.objects).map(test));
        };
        bvh.reached(&ray(), &mut self.reached, &mut self.counts);
        let mut best = None;
        for &o in &self.reached {
            if let Some(hit) = test(o as usize) {
                keep_nearest(&mut best, o, hit);
            }
        }
        best
    }
}

/// A per-object intersect test in a number format, with its camera unit: what
/// [`TestedIntersector`] is generic over ([`Datapath`] in one format; the tuner's per-signal
/// datapath).
pub trait ObjectTest {
    /// A shape as the test holds it.
    type Shape: std::fmt::Debug;
    /// A ray as the test holds it.
    type Ray: std::fmt::Debug;
    /// A camera as the camera unit holds it.
    type Camera: Copy + std::fmt::Debug;
    /// Exceptions, as the test counts them.
    type Counters: Copy + Default + std::fmt::Debug;
    /// Converts a shape (its exceptions counted in `c`).
    fn load_shape(&self, shape: &Shape, c: &mut Self::Counters) -> Self::Shape;
    /// A loaded shape back in `f64` (exact).
    fn shape_to_host(shape: &Self::Shape) -> Shape;
    /// Converts a host ray.
    fn load_ray(&self, ray: &Ray, c: &mut Self::Counters) -> Self::Ray;
    /// A loaded ray back in `f64` (exact).
    fn ray_to_host(ray: &Self::Ray) -> Ray;
    /// The intersect test.
    fn intersect(
        &self,
        ray: &Self::Ray,
        shape: &Self::Shape,
        c: &mut Self::Counters,
    ) -> Option<Hit>;
    /// Loads a camera into the camera unit.
    fn load_camera(&self, camera: &Camera, c: &mut Self::Counters) -> Self::Camera;
    /// The camera unit's offset of image row `row`.
    fn camera_row(&self, camera: &Self::Camera, row: u32, c: &mut Self::Counters) -> RowOffset;
    /// The camera unit's primary ray of column `column` of the row at `y0`.
    fn camera_ray(
        &self,
        camera: &Self::Camera,
        y0: RowOffset,
        column: u32,
        c: &mut Self::Counters,
    ) -> Self::Ray;
    /// Adds `c` to `total`.
    fn add(total: &mut Self::Counters, c: &Self::Counters);
    /// All of `c`'s exceptions together.
    fn exceptions(c: &Self::Counters) -> Counters;
}

impl ObjectTest for Datapath {
    type Shape = DpShape;
    type Ray = DpRay;
    type Camera = DpCamera;
    type Counters = Counters;
    fn load_shape(&self, shape: &Shape, c: &mut Counters) -> DpShape {
        Datapath::load_shape(self, shape, c)
    }
    fn shape_to_host(shape: &DpShape) -> Shape {
        shape.to_host()
    }
    fn load_ray(&self, ray: &Ray, c: &mut Counters) -> DpRay {
        Datapath::load_ray(self, ray, c)
    }
    fn ray_to_host(ray: &DpRay) -> Ray {
        ray.to_host()
    }
    fn intersect(&self, ray: &DpRay, shape: &DpShape, c: &mut Counters) -> Option<Hit> {
        Datapath::intersect(self, ray, shape, c)
    }
    fn load_camera(&self, camera: &Camera, c: &mut Counters) -> DpCamera {
        Datapath::load_camera(self, camera, c)
    }
    fn camera_row(&self, camera: &DpCamera, row: u32, c: &mut Counters) -> RowOffset {
        Datapath::camera_row(self, camera, row, c)
    }
    fn camera_ray(&self, camera: &DpCamera, y0: RowOffset, column: u32, c: &mut Counters) -> DpRay {
        Datapath::camera_ray(self, camera, y0, column, c)
    }
    fn add(total: &mut Counters, c: &Counters) {
        *total += *c;
    }
    fn exceptions(c: &Counters) -> Counters {
        *c
    }
}

/// The bit-true datapath without the accelerator's timing: each shape converted once (the
/// ShapeLoader's rounding), each ray converted, each (ray, candidate) pair through
/// [`ObjectTest::intersect`] (every object by default; [`TestedIntersector::with_culling`]),
/// nearest hit by [`Candidates::nearest`]. Its answers are what any timed model in the same
/// format must give; exceptions are summed in [`Intersector::counters`]. With the camera
/// unit ([`TestedIntersector::with_camera_unit`]) the primary rays are the test's camera
/// unit's (the camera's conversion counted in the totals, a row's offset with its first ray);
/// other rays come from the host.
#[derive(Debug)]
pub struct TestedIntersector<T: ObjectTest> {
    test: T,
    shapes: Vec<T::Shape>,
    candidates: Candidates,
    counters: T::Counters,
    rays_with_exceptions: u64,
    last: Vec<Counters>,
    camera_unit: bool,
    camera: Option<(Camera, T::Camera)>,
}

/// The datapath in one format ([`TestedIntersector`] over [`Datapath`]).
pub type DatapathIntersector = TestedIntersector<Datapath>;

impl<T: ObjectTest> TestedIntersector<T> {
    /// An intersector for `test`, testing every object; [`Intersector::load`] converts the
    /// shapes.
    pub fn new(test: T) -> Self {
        TestedIntersector {
            test,
            shapes: Vec::new(),
            candidates: Candidates::default(),
            counters: T::Counters::default(),
            rays_with_exceptions: 0,
            last: Vec::new(),
            camera_unit: false,
            camera: None,
        }
    }

    /// The same, testing each ray against the candidates `culling` gives (module docs).
    pub fn with_culling(self, culling: Culling) -> Self {
        TestedIntersector {
            candidates: Candidates::new(culling),
            ..self
        }
    }

    /// The same, generating the primary rays in the camera unit.
    pub fn with_camera_unit(self) -> Self {
        TestedIntersector {
            camera_unit: true,
            ..self
        }
    }

    /// Rays whose conversion or tests counted an exception.
    pub fn rays_with_exceptions(&self) -> u64 {
        self.rays_with_exceptions
    }

    /// Exceptions so far, as the test counts them (per group for a per-signal test).
    pub fn test_counters(&self) -> T::Counters {
        self.counters
    }

    /// The candidates' culling and tests so far.
    pub fn candidates(&self) -> &Candidates {
        &self.candidates
    }

    fn nearest(&mut self, r: &T::Ray, c: &mut T::Counters) -> Option<BestHit> {
        let (test, shapes) = (&self.test, &self.shapes);
        self.candidates
            .nearest(|| T::ray_to_host(r), |k| test.intersect(r, &shapes[k], c))
    }

    /// Ends a ray: its exceptions `c` go to the totals and to the last batch's list.
    fn close(&mut self, c: &T::Counters) {
        let e = T::exceptions(c);
        if e.any() {
            self.rays_with_exceptions += 1;
        }
        T::add(&mut self.counters, c);
        self.last.push(e);
    }
}

impl<T: ObjectTest> Intersector for TestedIntersector<T> {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        let mut c = T::Counters::default();
        self.shapes = shapes
            .iter()
            .map(|s| self.test.load_shape(s, &mut c))
            .collect();
        T::add(&mut self.counters, &c);
        let loaded = &self.shapes;
        self.candidates.load(loaded.len(), || {
            loaded.iter().map(T::shape_to_host).collect()
        });
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.last.clear();
        rays.iter()
            .map(|ray| {
                let mut c = T::Counters::default();
                let r = self.test.load_ray(ray, &mut c);
                let best = self.nearest(&r, &mut c);
                self.close(&c);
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
                let mut c = T::Counters::default();
                let m = self.test.load_camera(camera, &mut c);
                T::add(&mut self.counters, &c);
                self.camera = Some((*camera, m));
                m
            }
        };
        let mut c = T::Counters::default();
        let y0 = self.test.camera_row(&cam, row, &mut c);
        (0..camera.width)
            .map(|i| {
                let r = self.test.camera_ray(&cam, y0, i, &mut c);
                let best = self.nearest(&r, &mut c);
                self.close(&c);
                c = T::Counters::default();
                best
            })
            .collect()
    }

    fn counters(&self) -> Option<Counters> {
        Some(T::exceptions(&self.counters))
    }

    fn take_ray_exceptions(&mut self) -> Option<Vec<Counters>> {
        Some(std::mem::take(&mut self.last))
    }
}
