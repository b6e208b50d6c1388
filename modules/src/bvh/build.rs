//! The binned SAH build (see the module docs for the constants and the rules).

use crate::geom::Shape;

use super::node::{Aabb, Node};
use super::{Bvh, BvhError, BINS, COST_OBJECT, COST_TRAVERSAL, MAX_LEAF, SAH_DEPTH};

/// A bounded object during the build: its box and centroid.
#[derive(Clone, Copy)]
struct Item {
    object: u32,
    bounds: Aabb,
    centroid: [f64; 3],
}

/// Builds the hierarchy (see [`Bvh::build`]).
pub(super) fn build(shapes: &[Shape]) -> Result<Bvh, BvhError> {
    if u32::try_from(shapes.len()).is_err() {
        return Err(BvhError::TooManyObjects {
            objects: shapes.len(),
        });
    }
    let mut items = Vec::with_capacity(shapes.len());
    let mut unbounded = Vec::new();
    for (k, s) in shapes.iter().enumerate() {
        let object = k as u32;
        match object_box(object, s)? {
            Some((bounds, centroid)) => items.push(Item {
                object,
                bounds,
                centroid,
            }),
            None => unbounded.push(object),
        }
    }
    let mut b = Builder {
        nodes: Vec::with_capacity(2 * items.len() / MAX_LEAF + 1),
        objects: Vec::with_capacity(items.len()),
        depth: 0,
    };
    if !items.is_empty() {
        b.node(&mut items, 0);
    }
    Ok(Bvh {
        nodes: b.nodes,
        objects: b.objects,
        unbounded,
        shapes: shapes.to_vec(),
        depth: b.depth,
    })
}

/// Object `object`'s box and centroid, `None` for an unbounded one (a plane); an error for a
/// non-finite coordinate or a radius that is not positive.
pub(super) fn object_box(object: u32, s: &Shape) -> Result<Option<(Aabb, [f64; 3])>, BvhError> {
    match *s {
        Shape::Sphere { center, radius } => {
            if !(center.is_finite() && radius.is_finite()) {
                return Err(BvhError::NonFinite { object });
            }
            if radius <= 0.0 {
                return Err(BvhError::BadRadius { object, radius });
            }
            let c = center.to_array();
            let b = Aabb::outward(c.map(|v| v - radius), c.map(|v| v + radius));
            Ok(Some((b, c)))
        }
        Shape::Plane { normal, distance } => {
            if !(normal.is_finite() && distance.is_finite()) {
                return Err(BvhError::NonFinite { object });
            }
            Ok(None)
        }
        Shape::Triangle { p1, p2, p3 } => {
            if !(p1.is_finite() && p2.is_finite() && p3.is_finite()) {
                return Err(BvhError::NonFinite { object });
            }
            let (lo, hi) = (p1.min(p2).min(p3), p1.max(p2).max(p3));
            let b = Aabb::outward(lo.to_array(), hi.to_array());
            Ok(Some((b, ((lo + hi) * 0.5).to_array())))
        }
    }
}

/// The axis along which the centres of boxes `a` and `b` lie farthest apart (the lowest on
/// ties): an interior node's split axis when another builder chose the split.
pub(super) fn widest_axis_of_centres(a: &Aabb, b: &Aabb) -> usize {
    let d = |k: usize| ((a.min[k] + a.max[k]) - (b.min[k] + b.max[k])).abs();
    let mut best = 0;
    for k in 1..3 {
        if d(k) > d(best) {
            best = k;
        }
    }
    best
}

struct Builder {
    nodes: Vec<Node>,
    objects: Vec<u32>,
    depth: usize,
}

/// Where to split a node's items: the first `left` of them (after partitioning) go left.
enum Split {
    Leaf,
    /// Items whose centroid falls in a bin below `plane` on `axis` go left.
    Binned {
        axis: usize,
        plane: usize,
    },
    /// The first half by centroid on `axis` goes left.
    Median {
        axis: usize,
    },
}

impl Builder {
    /// Emits the node for `items` at `depth` (and its subtree, depth first); returns its index.
    fn node(&mut self, items: &mut [Item], depth: usize) -> u32 {
        self.depth = self.depth.max(depth);
        let bounds = items
            .iter()
            .fold(Aabb::EMPTY, |acc, it| acc.union(&it.bounds));
        let at = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            index: 0,
            count: 0,
            axis: 0,
        });
        let split = choose_split(items, &bounds, depth);
        let mid = match split {
            Split::Leaf => {
                self.nodes[at].index = self.objects.len() as u32;
                self.nodes[at].count = items.len() as u16;
                self.objects.extend(items.iter().map(|it| it.object));
                return at as u32;
            }
            Split::Binned { axis, plane } => {
                let (lo, scale) = bin_mapping(items, axis);
                stable_partition(items, |it| bin_of(it.centroid[axis], lo, scale) < plane)
            }
            Split::Median { axis } => {
                items.sort_by(|a, b| {
                    a.centroid[axis]
                        .total_cmp(&b.centroid[axis])
                        .then(a.object.cmp(&b.object))
                });
                items.len() / 2
            }
        };
        let axis = match split {
            Split::Binned { axis, .. } | Split::Median { axis } => axis,
            Split::Leaf => unreachable!("returned above"),
        };
        let (left, right) = items.split_at_mut(mid);
        self.node(left, depth + 1);
        let second = self.node(right, depth + 1);
        self.nodes[at].index = second;
        self.nodes[at].axis = axis as u8;
        at as u32
    }
}

/// The axis of the largest centroid extent (the lowest on ties) and that extent.
fn widest_axis(items: &[Item]) -> (usize, f64) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for it in items {
        for a in 0..3 {
            lo[a] = lo[a].min(it.centroid[a]);
            hi[a] = hi[a].max(it.centroid[a]);
        }
    }
    let mut best = (0, hi[0] - lo[0]);
    for a in 1..3 {
        if hi[a] - lo[a] > best.1 {
            best = (a, hi[a] - lo[a]);
        }
    }
    best
}

/// The centroid range's least value on `axis` and the scale mapping it onto [0, BINS).
fn bin_mapping(items: &[Item], axis: usize) -> (f64, f64) {
    let (lo, hi) = items
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), it| {
            (l.min(it.centroid[axis]), h.max(it.centroid[axis]))
        });
    (lo, BINS as f64 / (hi - lo))
}

fn bin_of(c: f64, lo: f64, scale: f64) -> usize {
    (((c - lo) * scale) as usize).min(BINS - 1)
}

fn choose_split(items: &[Item], bounds: &Aabb, depth: usize) -> Split {
    let n = items.len();
    if n == 1 {
        return Split::Leaf;
    }
    let (axis, extent) = widest_axis(items);
    if extent <= 0.0 {
        // Every centroid in one point: no plane separates them.
        return if n <= MAX_LEAF {
            Split::Leaf
        } else {
            Split::Median { axis }
        };
    }
    if depth >= SAH_DEPTH {
        return if n <= MAX_LEAF {
            Split::Leaf
        } else {
            Split::Median { axis }
        };
    }
    let parent = bounds.area();
    let mut best: Option<(f64, usize, usize)> = None;
    for a in 0..3 {
        let (lo, scale) = bin_mapping(items, a);
        if !(scale.is_finite() && scale > 0.0) {
            continue;
        }
        let mut count = [0usize; BINS];
        let mut boxes = [Aabb::EMPTY; BINS];
        for it in items {
            let k = bin_of(it.centroid[a], lo, scale);
            count[k] += 1;
            boxes[k] = boxes[k].union(&it.bounds);
        }
        // Sweep from the right: area × count of bins plane..BINS.
        let mut right = [(0.0f64, 0usize); BINS];
        let (mut acc, mut acc_n) = (Aabb::EMPTY, 0);
        for k in (1..BINS).rev() {
            acc = acc.union(&boxes[k]);
            acc_n += count[k];
            right[k] = (acc.area(), acc_n);
        }
        let (mut acc, mut acc_n) = (Aabb::EMPTY, 0);
        for plane in 1..BINS {
            acc = acc.union(&boxes[plane - 1]);
            acc_n += count[plane - 1];
            let (ra, rn) = right[plane];
            if acc_n == 0 || rn == 0 {
                continue;
            }
            let cost = COST_TRAVERSAL
                + COST_OBJECT * (acc.area() * acc_n as f64 + ra * rn as f64) / parent;
            match best {
                Some((c, _, _)) if c <= cost => {}
                _ => best = Some((cost, a, plane)),
            }
        }
    }
    match best {
        Some((cost, axis, plane)) if n > MAX_LEAF || cost < COST_OBJECT * n as f64 => {
            Split::Binned { axis, plane }
        }
        Some(_) => Split::Leaf,
        // The extreme centroids fall in bins 0 and BINS − 1, so a plane always separates.
        None if n <= MAX_LEAF => Split::Leaf,
        None => Split::Median { axis },
    }
}

/// Moves the items for which `left` holds to the front, keeping the order on both sides;
/// returns how many there are.
fn stable_partition(items: &mut [Item], left: impl Fn(&Item) -> bool) -> usize {
    let (l, r): (Vec<Item>, Vec<Item>) = items.iter().partition(|it| left(it));
    let mid = l.len();
    for (dst, src) in items.iter_mut().zip(l.into_iter().chain(r)) {
        *dst = src;
    }
    mid
}
