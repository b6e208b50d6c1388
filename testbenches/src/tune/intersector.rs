//! The engines the tuner renders with: the per-signal datapath ([`MixedIntersector`], the
//! generic [`TestedIntersector`] over [`MixedDatapath`]; the uniform formats go through
//! [`crate::render::DatapathIntersector`]), and the f64 reference that also records every
//! signal's range ([`ObservingIntersector`]). Each tests a ray against the objects its
//! [`Culling`] gives (every object, or those the hierarchy's boxes let through).

use modules::datapath::{reference, Counters, RowOffset, DEPTH_TOLERANCE, REFERENCE_ALGORITHM};
use modules::geom::{Camera, Hit, Ray, Shape};
use modules::tuning::{MixedCamera, MixedDatapath, MixedRay, MixedShape, Ranges, SignalCounters};
use modules::Algorithm;

use crate::render::{BestHit, Candidates, Culling, Intersector, ObjectTest, TestedIntersector};

/// The bit-true datapath with a format per signal group, untimed: each shape converted once,
/// each (ray, candidate) pair through [`MixedDatapath::intersect`], nearest hit by
/// [`crate::render::Candidates::nearest`]; exceptions summed per group
/// ([`TestedIntersector::test_counters`]). With the camera unit
/// ([`TestedIntersector::with_camera_unit`]) the primary rays are the per-signal camera's.
pub type MixedIntersector = TestedIntersector<MixedDatapath>;

impl ObjectTest for MixedDatapath {
    type Shape = MixedShape;
    type Ray = MixedRay;
    type Camera = MixedCamera;
    type Counters = SignalCounters;
    fn load_shape(&self, shape: &Shape, c: &mut SignalCounters) -> MixedShape {
        MixedDatapath::load_shape(self, shape, c)
    }
    fn shape_to_host(shape: &MixedShape) -> Shape {
        shape.to_host()
    }
    fn load_ray(&self, ray: &Ray, c: &mut SignalCounters) -> MixedRay {
        MixedDatapath::load_ray(self, ray, c)
    }
    fn ray_to_host(ray: &MixedRay) -> Ray {
        ray.to_host()
    }
    fn intersect(&self, ray: &MixedRay, shape: &MixedShape, c: &mut SignalCounters) -> Option<Hit> {
        MixedDatapath::intersect(self, ray, shape, c)
    }
    fn load_camera(&self, camera: &Camera, c: &mut SignalCounters) -> MixedCamera {
        MixedDatapath::load_camera(self, camera, c)
    }
    fn camera_row(&self, camera: &MixedCamera, row: u32, c: &mut SignalCounters) -> RowOffset {
        MixedDatapath::camera_row(self, camera, row, c)
    }
    fn camera_ray(
        &self,
        camera: &MixedCamera,
        y0: RowOffset,
        column: u32,
        c: &mut SignalCounters,
    ) -> MixedRay {
        MixedDatapath::camera_ray(self, camera, y0, column, c)
    }
    fn add(total: &mut SignalCounters, c: &SignalCounters) {
        total.add(c);
    }
    fn exceptions(c: &SignalCounters) -> Counters {
        c.total()
    }
}

/// The f64 reference path ([`reference`](fn@modules::datapath::reference) with
/// [`REFERENCE_ALGORITHM`], as [`crate::render::SoftwareIntersector`]) that also observes each
/// (ray, candidate) test's signal ranges for `algorithm` ([`Ranges::observe`]), each ray's
/// reciprocals and each shape's bounds as the traversal unit would hold them
/// ([`Ranges::observe_ray`], [`Ranges::observe_bounds`]): one pass gives the reference image
/// and the range analysis. With [`Culling::Hierarchy`] only the pairs the hierarchy lets
/// through are observed (the image is the same: the f64 test's hits lie in their boxes).
#[derive(Debug)]
pub struct ObservingIntersector {
    algorithm: Algorithm,
    shapes: Vec<Shape>,
    candidates: Candidates,
    ranges: Ranges,
}

impl ObservingIntersector {
    /// Observing for the datapath's `algorithm`, every (ray, object) pair.
    pub fn new(algorithm: Algorithm) -> Self {
        ObservingIntersector {
            algorithm,
            shapes: Vec::new(),
            candidates: Candidates::default(),
            ranges: Ranges::default(),
        }
    }

    /// The same, observing the pairs `culling` lets through.
    pub fn with_culling(self, culling: Culling) -> Self {
        ObservingIntersector {
            candidates: Candidates::new(culling),
            ..self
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
        self.candidates.load(shapes.len(), || shapes.to_vec());
        Ok(())
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        rays.iter()
            .map(|ray| {
                self.ranges.observe_ray(ray);
                let (shapes, ranges, alg) = (&self.shapes, &mut self.ranges, self.algorithm);
                self.candidates.nearest(
                    || *ray,
                    |k| {
                        ranges.observe(ray, &shapes[k], alg, DEPTH_TOLERANCE);
                        reference(ray, &shapes[k], REFERENCE_ALGORITHM)
                    },
                )
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use modules::datapath::Datapath;
    use modules::format::Format;
    use modules::tuning::{Signal, SignalFormat, SignalFormats};

    use super::*;
    use crate::render::{render, Render, RenderOptions};
    use crate::scene::{parse_file, Scene};

    fn scene(name: &str) -> Scene {
        parse_file(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../scenes")
                .join(name),
        )
        .unwrap()
    }

    const SIZE: RenderOptions = RenderOptions {
        width: 40,
        height: 30,
    };

    /// Renders with `ix` and returns the image, the exceptions and the objects tested.
    fn run<T: ObjectTest>(
        s: &Scene,
        ix: TestedIntersector<T>,
    ) -> (Render, T::Counters, Culling, u64) {
        let mut ix = ix;
        let r = render(s, &mut ix, &SIZE, &mut |_, _| {}).unwrap();
        let c = ix.candidates();
        (r, ix.test_counters(), c.culling(), c.counts().object_tests)
    }

    fn same_both_ways<T: ObjectTest + Clone>(what: &str, s: &Scene, test: T, camera: bool)
    where
        T::Counters: PartialEq,
    {
        let make = |culling| {
            let ix = TestedIntersector::new(test.clone()).with_culling(culling);
            if camera {
                ix.with_camera_unit()
            } else {
                ix
            }
        };
        let (ra, ca, cull_a, na) = run(s, make(Culling::Exhaustive));
        let (rb, cb, cull_b, nb) = run(s, make(Culling::Hierarchy));
        assert_eq!(
            (cull_a, cull_b),
            (Culling::Exhaustive, Culling::Hierarchy),
            "{what}"
        );
        assert!(ra == rb, "{what}: the images differ");
        assert!(ca == cb, "{what}: exceptions {ca:?} and {cb:?}");
        assert!(
            nb < na,
            "{what}: {nb} tests with the hierarchy, {na} without"
        );
    }

    /// A good per-signal format: 40 fraction bits everywhere, integer bits varying by group.
    fn good_signals() -> SignalFormats {
        SignalFormats::from_array(
            Signal::ALL
                .map(|s| SignalFormat::new(if s == Signal::Dir { 4 } else { 16 }, 40).unwrap()),
        )
    }

    #[test]
    fn the_hierarchy_gives_the_exhaustive_image_and_counters_in_a_good_format() {
        for name in ["mesh.pov", "spheres.pov", "seed.pov"] {
            let s = scene(name);
            for camera in [false, true] {
                let uniform: Format = "q32.32".parse().unwrap();
                same_both_ways(
                    &format!("{name} q32.32 camera {camera}"),
                    &s,
                    Datapath::new(uniform, Algorithm::Robust),
                    camera,
                );
                same_both_ways(
                    &format!("{name} per-signal camera {camera}"),
                    &s,
                    MixedDatapath::new(good_signals(), Algorithm::Robust),
                    camera,
                );
            }
        }
    }

    #[test]
    fn the_observing_reference_is_the_same_through_the_hierarchy() {
        let s = scene("mesh.pov");
        let mut a = ObservingIntersector::new(Algorithm::Robust);
        let mut b = ObservingIntersector::new(Algorithm::Robust).with_culling(Culling::Hierarchy);
        let ra = render(&s, &mut a, &SIZE, &mut |_, _| {}).unwrap();
        let rb = render(&s, &mut b, &SIZE, &mut |_, _| {}).unwrap();
        assert!(ra == rb, "the reference images differ");
    }
}
