//! What the traversal unit does for one ray, bit-true in the datapath's format: the walk of
//! the hierarchy as loaded ([`LoadedBvh`]), its answer, and the list of its steps
//! ([`Step`]) that the timing rule turns into cycles.

use crate::accel::mutant::Mutant;
use crate::accel::nearest::{keep_nearest_any_order, BestHit};
use crate::arith::counters::Counters;
use crate::bvh::{Bvh, Node, LINE_BYTES, NODE_BYTES};
use crate::datapath::slab::{SlabBox, SlabCounts, SlabUnit};
use crate::datapath::{Datapath, DpShape};
use crate::geom::{Ray, Shape};

/// One step of a ray's walk, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Step {
    /// The ray is loaded and the divider forms its reciprocals (`count`: non-parallel axes).
    Setup { reciprocals: u8 },
    /// `count` tests of the on-chip unbounded objects (planes), the next of [`RayWork::tests`].
    Unbounded { count: u16 },
    /// The root's node read and its box tested.
    Root,
    /// An interior node's two children read (both ports of the node cache) and their boxes
    /// tested; `hits`: how many of the two boxes the ray meets.
    Children { a: u32, b: u32, hits: u8 },
    /// A leaf's object records read from memory (`entry`: the first of the leaf's run of the
    /// object list) and `count` tests issued (the next of [`RayWork::tests`]) of its `size`
    /// objects (fewer when a shadow ray stops at a hit).
    Leaf { entry: u32, count: u16, size: u16 },
    /// The far child pushed on a full stack: its oldest entry written to memory, as spilled
    /// entry `entry` of the slot's area (0 the oldest).
    Spill { entry: u16 },
    /// A node popped from the on-chip stack; `refill`: spilled entry `entry` (the newest in
    /// memory) is read back into the slot it frees.
    Pop { refill: bool, entry: u16 },
}

/// A ray's walk: its steps, and the shape path and deciding stage of each object test.
#[derive(Clone, Debug, Default)]
pub(crate) struct RayWork {
    pub steps: Vec<Step>,
    /// The stack's occupancy after each step.
    pub depths: Vec<u16>,
    /// Per ray-object test, in issue order: (shape path, 0 for a hit else the stage that
    /// decided the miss).
    pub tests: Vec<(usize, u8)>,
    /// Deepest stack occupancy (on-chip and spilled).
    pub max_stack: usize,
}

impl RayWork {
    fn push(&mut self, step: Step, depth: usize) {
        self.steps.push(step);
        self.depths.push(u16::try_from(depth).unwrap_or(u16::MAX));
    }
}

/// Work of walks, summed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WalkCounts {
    /// Rays walked.
    pub rays: u64,
    /// Ray-box tests.
    pub box_tests: u64,
    /// Node reads (the root and each child read).
    pub node_fetches: u64,
    /// Ray-object tests (leaves and unbounded objects).
    pub object_tests: u64,
    /// Of [`WalkCounts::object_tests`], the unbounded objects'.
    pub unbounded_tests: u64,
    /// Stack entries spilled to memory.
    pub spills: u64,
    /// Deepest stack occupancy of any ray.
    pub max_stack: u64,
}

/// The hierarchy as the accelerator holds it: node boxes loaded into the slab unit's format
/// (rounded outwards), objects loaded as the ShapeLoader loads them, in the object list's
/// order (memory order), the unbounded objects in their on-chip registers.
#[derive(Clone, Debug)]
pub(crate) struct LoadedBvh {
    pub slab: SlabUnit,
    pub dp: Datapath,
    pub nodes: Vec<Node>,
    pub boxes: Vec<SlabBox>,
    /// The object list's entries: (object id, loaded shape).
    pub records: Vec<(u32, DpShape)>,
    pub unbounded: Vec<(u32, DpShape)>,
    pub stack_depth: usize,
    /// A traversal mutant of the `At` model ([`Mutant::FarChildSkipped`],
    /// [`Mutant::LostSpill`] change the walk).
    pub mutant: Option<Mutant>,
}

/// One object test of a walk: the test, its record in the work, its counts.
type TestFn<'a> =
    dyn FnMut(u32, &DpShape, &mut RayWork, &mut WalkCounts, &mut Counters) -> Option<BestHit> + 'a;

impl LoadedBvh {
    /// Loads `bvh` (built over `shapes`) for `dp` and `slab`; conversions counted in `c`.
    pub fn load(
        bvh: &Bvh,
        shapes: &[Shape],
        dp: Datapath,
        slab: SlabUnit,
        stack_depth: usize,
        c: &mut Counters,
    ) -> LoadedBvh {
        let boxes = bvh
            .nodes()
            .iter()
            .map(|n| slab.load_box(&n.bounds, c))
            .collect();
        let load = |o: u32, c: &mut Counters| (o, dp.load_shape(&shapes[o as usize], c));
        let records = bvh.objects().iter().map(|&o| load(o, c)).collect();
        let unbounded = bvh.unbounded().iter().map(|&o| load(o, c)).collect();
        LoadedBvh {
            slab,
            dp,
            nodes: bvh.nodes().to_vec(),
            boxes,
            records,
            unbounded,
            stack_depth,
            mutant: None,
        }
    }

    /// The walk of `ray`: the nearest hit (`shadow = None`), or for a shadow ray the first hit
    /// found below `shadow` (the tree near child first, then the unbounded objects). Steps go
    /// to `work`, exceptions to `c`, discarded overflows are returned with the answer.
    pub fn walk(
        &self,
        ray: &Ray,
        shadow: Option<f64>,
        work: &mut RayWork,
        counts: &mut WalkCounts,
        c: &mut Counters,
    ) -> (Option<BestHit>, u32) {
        work.steps.clear();
        work.depths.clear();
        work.tests.clear();
        work.max_stack = 0;
        counts.rays += 1;
        let mut discarded = 0u32;
        let dray = self.dp.load_ray(ray, c);
        let mut sc = SlabCounts::default();
        let sray = self.slab.load_ray(ray, c, &mut sc);
        work.push(
            Step::Setup {
                reciprocals: sc.reciprocals as u8,
            },
            0,
        );
        let mut best: Option<BestHit> = None;
        let mut test = |id: u32,
                        shape: &DpShape,
                        work: &mut RayWork,
                        counts: &mut WalkCounts,
                        c: &mut Counters|
         -> Option<BestHit> {
            counts.object_tests += 1;
            let out = self.dp.intersect_outcome(&dray, shape, c);
            discarded += out.overflows_discarded;
            work.tests.push((
                crate::accel::microarch::path_index(shape.tag()),
                out.miss_stage(),
            ));
            out.hit.map(|hit| BestHit { object: id, hit })
        };
        let unbounded = |best: &mut Option<BestHit>,
                         work: &mut RayWork,
                         counts: &mut WalkCounts,
                         c: &mut Counters,
                         test: &mut TestFn<'_>| {
            let mut n = 0u16;
            for (id, s) in &self.unbounded {
                n += 1;
                counts.unbounded_tests += 1;
                if let Some(h) = test(*id, s, work, counts, c) {
                    match shadow {
                        None => keep_nearest_any_order(best, h),
                        Some(t_max) if h.hit.t < t_max => {
                            *best = Some(h);
                            break;
                        }
                        Some(_) => {}
                    }
                }
            }
            if n > 0 {
                work.push(Step::Unbounded { count: n }, 0);
            }
        };
        if shadow.is_none() {
            unbounded(&mut best, work, counts, c, &mut test);
        }
        let bound = |b: &Option<BestHit>| match shadow {
            Some(t) => t,
            None => b.map_or(f64::INFINITY, |b| b.hit.t),
        };
        let mut found = false;
        if !self.nodes.is_empty() {
            work.push(Step::Root, 0);
            counts.node_fetches += 1;
            counts.box_tests += 1;
            let mut n = SlabCounts::default();
            if let Some(t_root) = self.slab.test(&sray, &self.boxes[0], c, &mut n) {
                // The on-chip stack holds `stack_depth` entries; older ones are spilled.
                let mut stack: Vec<(u32, f64)> = Vec::new();
                let mut at = (0u32, t_root);
                'walk: loop {
                    let (index, t_enter) = at;
                    let node = &self.nodes[index as usize];
                    if t_enter <= bound(&best) {
                        if node.is_leaf() {
                            let first = node.index as usize;
                            let mut k = 0u16;
                            for e in first..first + node.count as usize {
                                let (id, ref s) = self.records[e];
                                k += 1;
                                if let Some(h) = test(id, s, work, counts, c) {
                                    match shadow {
                                        None => keep_nearest_any_order(&mut best, h),
                                        Some(t_max) if h.hit.t < t_max => {
                                            best = Some(h);
                                            found = true;
                                        }
                                        Some(_) => {}
                                    }
                                }
                                if found {
                                    break;
                                }
                            }
                            work.push(
                                Step::Leaf {
                                    entry: node.index,
                                    count: k,
                                    size: node.count,
                                },
                                stack.len(),
                            );
                            if found {
                                break 'walk;
                            }
                        } else {
                            let (a, b) = (index + 1, node.index);
                            counts.node_fetches += 2;
                            counts.box_tests += 2;
                            let ta = self.slab.test(&sray, &self.boxes[a as usize], c, &mut n);
                            let tb = self.slab.test(&sray, &self.boxes[b as usize], c, &mut n);
                            let hits = u8::from(ta.is_some()) + u8::from(tb.is_some());
                            work.push(Step::Children { a, b, hits }, stack.len());
                            let next = match (ta, tb) {
                                (Some(ta), Some(tb)) => {
                                    let (near, far) = if tb < ta {
                                        ((b, tb), (a, ta))
                                    } else {
                                        ((a, ta), (b, tb))
                                    };
                                    if self.mutant != Some(Mutant::FarChildSkipped) {
                                        stack.push(far);
                                    }
                                    if let Some(d) = work.depths.last_mut() {
                                        *d = stack.len() as u16;
                                    }
                                    if stack.len() > self.stack_depth {
                                        let entry = stack.len() - self.stack_depth - 1;
                                        if self.mutant == Some(Mutant::LostSpill) {
                                            // The oldest entry is dropped, not written.
                                            stack.remove(0);
                                        }
                                        work.push(
                                            Step::Spill {
                                                entry: u16::try_from(entry).unwrap_or(u16::MAX),
                                            },
                                            stack.len(),
                                        );
                                        counts.spills += 1;
                                    }
                                    work.max_stack = work.max_stack.max(stack.len());
                                    Some(near)
                                }
                                (Some(ta), None) => Some((a, ta)),
                                (None, Some(tb)) => Some((b, tb)),
                                (None, None) => None,
                            };
                            if let Some(next) = next {
                                at = next;
                                continue;
                            }
                        }
                    }
                    let Some(top) = stack.pop() else {
                        break;
                    };
                    // The on-chip part holds the newest `stack_depth` entries.
                    let refill = stack.len() >= self.stack_depth;
                    work.push(
                        Step::Pop {
                            refill,
                            entry: if refill {
                                u16::try_from(stack.len() - self.stack_depth).unwrap_or(u16::MAX)
                            } else {
                                0
                            },
                        },
                        stack.len(),
                    );
                    at = top;
                }
            }
        }
        if shadow.is_some() && !found {
            unbounded(&mut best, work, counts, c, &mut test);
        }
        counts.max_stack = counts.max_stack.max(work.max_stack as u64);
        (best, discarded)
    }
}

/// The memory line holding node `index`.
pub(crate) fn node_line(index: u32) -> u64 {
    u64::from(index) * NODE_BYTES as u64 / LINE_BYTES
}
