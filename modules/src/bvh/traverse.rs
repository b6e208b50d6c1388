//! The software `f64` traversal: nearest hit (near child first) and first hit below a depth
//! (shadow rays), counting ray-box and ray-object tests.

use crate::accel::{keep_nearest_any_order, BestHit};
use crate::algorithm::Algorithm;
use crate::datapath::reference;
use crate::geom::Ray;

use super::node::Aabb;
use super::{Bvh, STACK_DEPTH};

/// Ray-box and ray-object tests of traversals, summed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalCounts {
    /// Rays traversed.
    pub rays: u64,
    /// Ray-box tests (the root's and each visited interior node's two children).
    pub box_tests: u64,
    /// Ray-object tests (leaf objects and the unbounded list).
    pub object_tests: u64,
    /// Of [`TraversalCounts::object_tests`], those of the unbounded list (planes).
    pub unbounded_tests: u64,
}

impl std::ops::AddAssign for TraversalCounts {
    fn add_assign(&mut self, o: Self) {
        self.rays += o.rays;
        self.box_tests += o.box_tests;
        self.object_tests += o.object_tests;
        self.unbounded_tests += o.unbounded_tests;
    }
}

/// `1 + 2·γ₃` (γₙ = nε/(1 − nε), ε = 2⁻⁵³): the slab test's far depth is scaled by it, so the
/// three roundings of each slab depth never cut a box the exact ray enters (Pharr, Jakob and
/// Humphreys, "Physically Based Rendering", 3rd ed., 3.9.2).
const FAR_SCALE: f64 = 1.0 + 2.0 * (3.0 * f64::EPSILON / 2.0) / (1.0 - 3.0 * f64::EPSILON / 2.0);

/// A ray prepared for slab tests.
struct SlabRay {
    origin: [f64; 3],
    inv: [f64; 3],
}

impl SlabRay {
    fn new(ray: &Ray) -> Self {
        SlabRay {
            origin: ray.origin.to_array(),
            inv: ray.dir.to_array().map(|d| 1.0 / d),
        }
    }

    /// The depth at which the ray enters `b` (0 if it starts inside), if it meets `b` in
    /// `[0, t_max]` (`t_max` widened by [`FAR_SCALE`] too, so a hit at `t_max` keeps its box
    /// for the tie rule). A `0·∞` slab depth (origin on a slab plane, direction parallel to it) is
    /// NaN and does not narrow the interval: the ray runs in the closed box's face.
    fn enter(&self, b: &Aabb, t_max: f64) -> Option<f64> {
        let (mut near, mut far) = (0.0f64, t_max * FAR_SCALE);
        for a in 0..3 {
            let t0 = (b.min[a] - self.origin[a]) * self.inv[a];
            let t1 = (b.max[a] - self.origin[a]) * self.inv[a];
            let (lo, hi) = if t0 > t1 { (t1, t0) } else { (t0, t1) };
            let hi = hi * FAR_SCALE;
            if lo > near {
                near = lo;
            }
            if hi < far {
                far = hi;
            }
        }
        (near <= far).then_some(near)
    }
}

impl Bvh {
    /// The nearest hit of `ray` (the unbounded objects first, so their depth prunes the tree),
    /// identical to testing every object with [`reference`](fn@reference) in index order.
    pub fn nearest(
        &self,
        ray: &Ray,
        algorithm: Algorithm,
        counts: &mut TraversalCounts,
    ) -> Option<BestHit> {
        counts.rays += 1;
        let mut best = None;
        for &o in &self.unbounded {
            counts.object_tests += 1;
            counts.unbounded_tests += 1;
            if let Some(hit) = reference(ray, &self.shapes[o as usize], algorithm) {
                keep_nearest_any_order(&mut best, BestHit { object: o, hit });
            }
        }
        let bound = |b: &Option<BestHit>| b.map_or(f64::INFINITY, |b| b.hit.t);
        let t_max = bound(&best);
        self.walk(
            ray,
            counts,
            &mut |objects, counts| {
                for &o in objects {
                    counts.object_tests += 1;
                    if let Some(hit) = reference(ray, &self.shapes[o as usize], algorithm) {
                        keep_nearest_any_order(&mut best, BestHit { object: o, hit });
                    }
                }
                Walk::Continue(bound(&best))
            },
            t_max,
        );
        best
    }

    /// A hit of `ray` nearer than `t_max`, if any: the first found (the tree near child first,
    /// then the unbounded objects), for a shadow ray, which only asks whether something lies
    /// between its origin and the light. `Some` exactly when the nearest hit has `t < t_max`.
    pub fn first_hit_below(
        &self,
        ray: &Ray,
        t_max: f64,
        algorithm: Algorithm,
        counts: &mut TraversalCounts,
    ) -> Option<BestHit> {
        counts.rays += 1;
        let mut found = None;
        let test = |o: u32, counts: &mut TraversalCounts| {
            counts.object_tests += 1;
            reference(ray, &self.shapes[o as usize], algorithm)
                .filter(|h| h.t < t_max)
                .map(|hit| BestHit { object: o, hit })
        };
        self.walk(
            ray,
            counts,
            &mut |objects, counts| {
                for &o in objects {
                    if let Some(b) = test(o, counts) {
                        found = Some(b);
                        return Walk::Stop;
                    }
                }
                Walk::Continue(t_max)
            },
            t_max,
        );
        if found.is_some() {
            return found;
        }
        self.unbounded.iter().find_map(|&o| {
            counts.unbounded_tests += 1;
            test(o, counts)
        })
    }

    /// Every object `ray` could hit, in index order, into `out` (cleared first): the objects of
    /// each leaf whose box the ray meets at any depth `t >= 0` (no depth bound, so the set does
    /// not depend on what a test answers or on the order leaves are visited) and the unbounded
    /// objects. Each object is in one leaf, so `out` holds no repeats. Box tests are counted,
    /// and `out`'s objects as object tests. An engine that tests these objects and keeps the
    /// nearest hit with [`keep_nearest`](crate::accel::keep_nearest) in this order gives the
    /// answer of the loop over every object whenever no object outside `out` has a hit (which
    /// for an exact test holds: such an object's box, which holds the object, is not met).
    ///
    /// ```
    /// use glam::DVec3;
    /// use modules::bvh::{Bvh, TraversalCounts};
    /// use modules::geom::{Ray, Shape};
    ///
    /// let mut shapes: Vec<Shape> = (0..100)
    ///     .map(|k| Shape::Sphere { center: DVec3::new(k as f64 * 3.0, 0.0, 10.0), radius: 1.0 })
    ///     .collect();
    /// shapes.push(Shape::Plane { normal: DVec3::Y, distance: -1.0 });
    /// let bvh = Bvh::build(&shapes).unwrap();
    /// let (mut out, mut c) = (Vec::new(), TraversalCounts::default());
    /// bvh.reached(&Ray::new(DVec3::new(30.0, 0.0, 0.0), DVec3::Z), &mut out, &mut c);
    /// assert!(out.contains(&10) && out.contains(&100) && out.len() <= 5, "{out:?}");
    /// assert!(out.windows(2).all(|w| w[0] < w[1]));
    /// ```
    pub fn reached(&self, ray: &Ray, out: &mut Vec<u32>, counts: &mut TraversalCounts) {
        out.clear();
        counts.rays += 1;
        self.walk(
            ray,
            counts,
            &mut |objects, _| {
                out.extend_from_slice(objects);
                Walk::Continue(f64::INFINITY)
            },
            f64::INFINITY,
        );
        out.extend_from_slice(&self.unbounded);
        out.sort_unstable();
        counts.object_tests += out.len() as u64;
        counts.unbounded_tests += self.unbounded.len() as u64;
    }

    /// Depth-first, near child first, with a stack of [`STACK_DEPTH`] entries; `leaf` is given
    /// each reached leaf's objects and answers the new depth bound or stop.
    fn walk(
        &self,
        ray: &Ray,
        counts: &mut TraversalCounts,
        leaf: &mut dyn FnMut(&[u32], &mut TraversalCounts) -> Walk,
        t_max: f64,
    ) {
        let Some(root) = self.nodes.first() else {
            return;
        };
        let r = SlabRay::new(ray);
        let mut t_max = t_max;
        counts.box_tests += 1;
        let Some(t_root) = r.enter(&root.bounds, t_max) else {
            return;
        };
        let mut stack = [(0u32, 0.0f64); STACK_DEPTH];
        let mut top = 0usize;
        let mut at = (0u32, t_root);
        loop {
            let (index, t_enter) = at;
            let node = &self.nodes[index as usize];
            // A node pushed earlier may lie beyond a hit found since.
            if t_enter <= t_max * FAR_SCALE {
                if node.is_leaf() {
                    let first = node.index as usize;
                    match leaf(&self.objects[first..first + node.count as usize], counts) {
                        Walk::Stop => return,
                        Walk::Continue(t) => t_max = t,
                    }
                } else {
                    let (a, b) = (index + 1, node.index);
                    counts.box_tests += 2;
                    let ta = r.enter(&self.nodes[a as usize].bounds, t_max);
                    let tb = r.enter(&self.nodes[b as usize].bounds, t_max);
                    match (ta, tb) {
                        (Some(ta), Some(tb)) => {
                            let (near, far) = if tb < ta {
                                ((b, tb), (a, ta))
                            } else {
                                ((a, ta), (b, tb))
                            };
                            // The build keeps the depth below STACK_DEPTH (module docs).
                            stack[top] = far;
                            top += 1;
                            at = near;
                            continue;
                        }
                        (Some(ta), None) => {
                            at = (a, ta);
                            continue;
                        }
                        (None, Some(tb)) => {
                            at = (b, tb);
                            continue;
                        }
                        (None, None) => {}
                    }
                }
            }
            if top == 0 {
                return;
            }
            top -= 1;
            at = stack[top];
        }
    }
}

/// What a leaf visit tells the walk.
enum Walk {
    /// Go on, with this depth bound.
    Continue(f64),
    /// Done.
    Stop,
}
