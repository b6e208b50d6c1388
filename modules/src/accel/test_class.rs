//! The design's view of each ray-object test: its datapath result, the stage whose branch
//! decided a miss (the datapath's own decision,
//! [`Datapath::intersect_outcome`](crate::datapath::Datapath::intersect_outcome)), and the
//! least cycles the design's stages and units can take for it. Testbenches use it for
//! functional coverage (hits, misses at s3 and at s4 per shape path) and for the least
//! latency a ray may show (a protocol check): it is computed from the design as elaborated
//! (presets and unit data sheets), never from a run, so a model faster than its design is
//! caught.
//!
//! ```
//! use glam::DVec3;
//! use modules::accel::{AccelConfig, Accelerator, Design};
//! use modules::geom::{Ray, Shape};
//!
//! let scene = [
//!     Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 },
//!     Shape::Plane { normal: DVec3::Y, distance: -1.0 },
//! ];
//! let acc = Accelerator::elaborate(AccelConfig::new(Design::seed_parallel()), &scene).unwrap();
//! let ray = Ray::new(DVec3::ZERO, DVec3::Z);
//! let c = acc.test_classes(&ray);
//! assert_eq!((c[0].miss_at, c[1].miss_at), (0, 3)); // a hit; the plane is parallel
//! // s1 1 + s2 1 + s3 2 + √ 36 + s5 1 = 41 for the sphere's hit; two tests issue in 2 cycles.
//! assert_eq!((c[0].min_cycles, acc.min_ray_cycles(&ray)), (41, 43));
//! ```

use crate::arith::counters::Counters;
use crate::datapath::DpShape;
use crate::geom::{Hit, Ray, ShapeTag};

use super::accelerator::{Accelerator, Engine};
use super::microarch::path_index;
use super::pipe::stage_cycles;

/// One ray-object test as the design decides and times it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestClass {
    /// Object id (load order).
    pub object: u32,
    /// Its shape path.
    pub tag: ShapeTag,
    /// The datapath's result.
    pub hit: Option<Hit>,
    /// 0 for a hit, else the stage that decided the miss (3 or 4).
    pub miss_at: u8,
    /// Least cycles from stage 1's entry to the result (no contention, no back-pressure).
    pub min_cycles: u64,
}

impl Accelerator {
    /// Every test of `ray` against the loaded objects, in cache order.
    pub fn test_classes(&self, ray: &Ray) -> Vec<TestClass> {
        let objects: Vec<(u32, DpShape)> = match &self.engine {
            Engine::At { top, .. } => (0..top.cache.len())
                .filter_map(|i| top.cache.entry(i))
                .map(|e| (e.id, e.shape))
                .collect(),
            Engine::Lt { ctx, .. } => ctx.shapes.borrow().clone(),
            Engine::Untimed { shapes, .. } => shapes.clone(),
            // The objects in the traversal unit's memory; a ray tests only some of them.
            Engine::Traversal(e) => {
                let l = e.shared.loaded.borrow();
                let mut v: Vec<(u32, DpShape)> =
                    l.records.iter().chain(&l.unbounded).copied().collect();
                v.sort_by_key(|(id, _)| *id);
                v
            }
        };
        let mut c = Counters::default();
        let dray = self.dp.load_ray(ray, &mut c);
        objects
            .iter()
            .map(|(id, shape)| {
                let out = self.dp.intersect_outcome(&dray, shape, &mut c);
                let miss_at = out.miss_stage();
                let path = path_index(shape.tag());
                let last = if miss_at == 0 {
                    5
                } else {
                    usize::from(miss_at)
                };
                let min_cycles = self.micro.stages[path]
                    .iter()
                    .take(last)
                    .map(stage_cycles)
                    .sum();
                TestClass {
                    object: *id,
                    tag: shape.tag(),
                    hit: out.hit,
                    miss_at,
                    min_cycles,
                }
            })
            .collect()
    }

    /// The least cycles the design can take for `ray`, from its first test's issue to its
    /// answer (what `top.accel.rays` slices measure): one issue per test, the slowest test's
    /// least latency, the collector's cycle. 0 with no object loaded.
    pub fn min_ray_cycles(&self, ray: &Ray) -> u64 {
        let c = self.test_classes(ray);
        match c.iter().map(|t| t.min_cycles).max() {
            Some(m) => c.len() as u64 + m,
            None => 0,
        }
    }
}

impl Accelerator {
    /// The stage (1 to 5) where a hit on `tag`'s path spends the most cycles in the design
    /// (the first of equals); `None` if the path is not instantiated. Back-pressure can fill
    /// the FIFOs up to this stage, not those after it.
    pub fn slowest_stage(&self, tag: ShapeTag) -> Option<u8> {
        let path = path_index(tag);
        if !self.micro.paths[path] {
            return None;
        }
        let cycles: Vec<u64> = self.micro.stages[path].iter().map(stage_cycles).collect();
        let most = cycles.iter().copied().max()?;
        cycles
            .iter()
            .position(|&c| c == most)
            .and_then(|i| u8::try_from(i + 1).ok())
    }

    /// Per stage (1 to 5, index 0 to 4) of `tag`'s path: whether every test spends exactly
    /// one cycle there as the design binds it (one step at most, each operation of latency
    /// and initiation interval 1, no unit twice in the step, a base of one cycle); `None` if
    /// the path is not instantiated.
    pub fn one_cycle_stages(&self, tag: ShapeTag) -> Option<[bool; 5]> {
        let path = path_index(tag);
        if !self.micro.paths[path] {
            return None;
        }
        let st = &self.micro.stages[path];
        Some(std::array::from_fn(|s| {
            st.get(s).is_some_and(|st| {
                let distinct = st.steps.iter().all(|step| {
                    step.iter()
                        .enumerate()
                        .all(|(i, o)| step[..i].iter().all(|p| p.unit != o.unit))
                });
                st.steps.len() <= 1
                    && distinct
                    && st
                        .steps
                        .iter()
                        .flatten()
                        .all(|o| o.latency_cycles == 1 && o.ii_cycles <= 1)
                    && stage_cycles(st) == 1
            })
        }))
    }

    /// The least cycles of a hit on `tag`'s path through stages 1 to 5 (no contention, no
    /// back-pressure); `None` if the path is not instantiated.
    pub fn path_cycles(&self, tag: ShapeTag) -> Option<u64> {
        let path = path_index(tag);
        self.micro.paths[path].then(|| self.micro.stages[path].iter().map(stage_cycles).sum())
    }

    /// Where the pipeline's unit `unit` (its index in [`Accelerator::elaboration`]'s units)
    /// serves the shape paths in use: `(path, stage 1 to 5, operations of one step on it)`
    /// for each step that uses it. Empty for a unit outside the pipeline (camera, traversal).
    pub fn unit_stage_uses(&self, unit: usize) -> Vec<(ShapeTag, u8, usize)> {
        let mut out = Vec::new();
        for tag in ShapeTag::ALL {
            let path = path_index(tag);
            if !self.micro.paths[path] {
                continue;
            }
            for (s, st) in self.micro.stages[path].iter().enumerate() {
                for step in &st.steps {
                    let n = step.iter().filter(|o| usize::from(o.unit) == unit).count();
                    if n > 0 {
                        out.push((tag, (s + 1) as u8, n));
                    }
                }
            }
        }
        out
    }
}
