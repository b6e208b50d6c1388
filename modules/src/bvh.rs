//! A bounding volume hierarchy over the scene's shapes, built on the host: the node array a
//! traversal unit will read from the accelerator's memory, and a software `f64` traversal
//! whose answers are the brute-force loop's ([`reference`](fn@crate::datapath::reference) on every object,
//! nearest wins, the first on ties).
//!
//! # Build
//! Binned surface-area heuristic over the bounded objects (spheres, triangles): at each node each
//! axis along which the centroids spread is cut into [`BINS`] equal bins and the [`BINS`]` − 1`
//! planes between them are costed as
//! `COST_TRAVERSAL + COST_OBJECT · (A_L·N_L + A_R·N_R) / A` (`A` surface areas, `N` object
//! counts; [`COST_TRAVERSAL`] = 2, [`COST_OBJECT`] = 1: a visited interior node costs a ray-box
//! test of each child, and a ray-box test and a ray-sphere test are about the same few
//! multiply-adds, so the cost counts tests). The cheapest plane of the three axes wins (the lower
//! axis, then the lower plane, on equal costs); a node of at most [`MAX_LEAF`] objects becomes a
//! leaf when `COST_OBJECT · N` is no more than that. A node whose centroids all coincide is a
//! leaf if it fits, else split at the median in object order along the axis of the widest
//! centroid extent; below depth [`SAH_DEPTH`] every split is such a median, so no leaf is
//! deeper than `SAH_DEPTH + 30` for up to 2³² objects and the traversal's stack of
//! [`STACK_DEPTH`] entries cannot overflow. Partitions are stable and every decision is a
//! deterministic `f64` computation: the same shapes give the same node array, byte for byte.
//!
//! Unbounded objects (planes) are not in the tree: they are kept in a short list
//! ([`Bvh::unbounded`]) tested with every ray.
//!
//! # Boxes
//! A sphere's box is `C ± r` computed in `f64`, each bound moved one `f64` step outwards (the
//! exact `C ± r` lies within it) and rounded outwards to `f32`, the node's format; a node's box
//! is the union of its objects' boxes (exact). The slab test scales its far depth by
//! `1 + 2γ₃` so its own rounding never loses a box the ray enters. Residual: the reference
//! sphere test rounds too, and may report a hit for a ray that misses the exact sphere by a
//! few ulps of `|O − C|²/r` (a grazing ray); such a hit can lie outside the exact box. The
//! randomised tests (`modules/tests/bvh.rs`, the scene test in `testbenches`) find none.
//! A triangle's box is its vertices' least and greatest coordinates (exact in `f64`), moved
//! out and rounded to `f32` as a sphere's, its centroid the box's centre. A triangle hit
//! lies in the triangle's plane within the test's rounding, so the same residual applies
//! (a hit a few ulps outside an edge that is on the box).
//!
//! # Memory layout
//! [`Bvh::node_bytes`]: [`Bvh::nodes`] as consecutive 32-byte [`Node`]s ([`NODE_BYTES`]; the
//! table is on [`Node`]), depth-first, the root first, an interior node's first child next
//! to it. [`Bvh::object_bytes`]: the leaf object list, one little-endian `u32` object index
//! per entry ([`OBJECT_ENTRY_BYTES`]); a leaf's objects are a contiguous run of it.
//!
//! # Traversal
//! [`Bvh::nearest`]: the unbounded list first (its nearest depth prunes the tree), then the
//! tree depth first, testing both children's boxes of an interior node and visiting the nearer
//! entry first, the other pushed with its entry depth on a stack of [`STACK_DEPTH`] entries
//! and dropped when popped beyond the nearest hit so far. [`Bvh::first_hit_below`] is the
//! shadow ray's: it stops at the first hit nearer than the light (tree first, then the
//! unbounded list). [`Bvh::reached`] lists, in index order, every object a ray could hit:
//! those of each leaf whose box it meets at any depth, and the unbounded ones (for an engine
//! whose own test decides the nearest hit). All count ray-box and ray-object tests
//! ([`TraversalCounts`]).
//!
//! ```
//! use glam::DVec3;
//! use modules::bvh::{Bvh, TraversalCounts};
//! use modules::geom::{Ray, Shape};
//! use modules::Algorithm;
//!
//! let mut shapes: Vec<Shape> = (0..100)
//!     .map(|k| Shape::Sphere { center: DVec3::new(k as f64 * 3.0, 0.0, 10.0), radius: 1.0 })
//!     .collect();
//! shapes.push(Shape::Plane { normal: DVec3::Y, distance: -1.0 });
//! let bvh = Bvh::build(&shapes).unwrap();
//! assert_eq!(bvh.unbounded(), &[100]);
//! let mut c = TraversalCounts::default();
//! let hit = bvh.nearest(&Ray::new(DVec3::new(30.0, 0.0, 0.0), DVec3::Z), Algorithm::Textbook, &mut c);
//! assert_eq!(hit.map(|b| (b.object, b.hit.t)), Some((10, 9.0)));
//! assert!(c.object_tests < 10 && c.box_tests < 30, "{c:?}");
//! ```

mod build;
mod node;
mod topology;
mod traverse;

use crate::geom::Shape;

pub use node::{
    f32_down, f32_up, next_down, next_up, Aabb, Node, LINE_BYTES, NODE_BYTES, OBJECT_ENTRY_BYTES,
};
pub use topology::TopologyNode;
pub use traverse::TraversalCounts;

/// Centroid bins per split.
pub const BINS: usize = 32;
/// Most objects in a leaf.
pub const MAX_LEAF: usize = 4;
/// SAH cost of visiting an interior node: its two children's ray-box tests.
pub const COST_TRAVERSAL: f64 = 2.0;
/// SAH cost of one ray-object test.
pub const COST_OBJECT: f64 = 1.0;
/// Depth from which splits are object medians (see the module docs).
pub const SAH_DEPTH: usize = 32;
/// Entries of the traversal stack (more than the deepest interior path the build makes).
pub const STACK_DEPTH: usize = 64;

/// Why a hierarchy could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BvhError {
    /// A coordinate, radius, normal or distance is NaN or infinite.
    #[error("object {object} has a non-finite coordinate")]
    NonFinite {
        /// Object index.
        object: u32,
    },
    /// A sphere's radius is not positive.
    #[error("object {object} is a sphere of radius {radius}; the radius must be > 0")]
    BadRadius {
        /// Object index.
        object: u32,
        /// The radius.
        radius: f64,
    },
    /// A tree given to [`Bvh::from_topology`] is not one: a node reached twice or missing, an
    /// object in no leaf or in two, an empty leaf, an unbounded object in a leaf, a leaf too
    /// deep for the traversal's stack.
    #[error("not a hierarchy over the objects: {reason}")]
    Topology {
        /// What is wrong.
        reason: String,
    },
    /// More objects than a `u32` index holds.
    #[error("{objects} objects; at most 2^32 - 1 can be indexed")]
    TooManyObjects {
        /// Objects given.
        objects: usize,
    },
}

/// The box [`Bvh::build`] gives a shape (see the module docs), `None` for an unbounded one (a
/// plane); an error for a non-finite coordinate or a radius that is not positive.
pub fn object_bounds(shape: &Shape) -> Result<Option<Aabb>, BvhError> {
    Ok(build::object_box(0, shape)?.map(|(b, _)| b))
}

/// A built hierarchy (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    nodes: Vec<Node>,
    objects: Vec<u32>,
    unbounded: Vec<u32>,
    shapes: Vec<Shape>,
    depth: usize,
}

impl Bvh {
    /// Builds the hierarchy over `shapes` (object index = position).
    pub fn build(shapes: &[Shape]) -> Result<Bvh, BvhError> {
        build::build(shapes)
    }

    /// The hierarchy over `shapes` whose tree another builder chose: `nodes[root]` and the
    /// nodes below it, every bounded object (sphere, triangle) in exactly one leaf, no
    /// unbounded one (planes go to [`Bvh::unbounded`] as in [`Bvh::build`]); the nodes laid
    /// out depth first, `left` next to its parent, boxed as [`Bvh::build`] boxes its own, an
    /// interior node's axis the one its children's centres lie farthest apart on. Leaves may
    /// hold more than [`MAX_LEAF`] objects; no leaf may be [`STACK_DEPTH`] levels deep. With
    /// no bounded object, `nodes` must be empty.
    ///
    /// ```
    /// use glam::DVec3;
    /// use modules::bvh::{Bvh, TopologyNode};
    /// use modules::geom::Shape;
    /// let shapes: Vec<Shape> = (0..3)
    ///     .map(|k| Shape::Sphere { center: DVec3::new(k as f64 * 3.0, 0.0, 0.0), radius: 1.0 })
    ///     .collect();
    /// let tree = [
    ///     TopologyNode::Interior { left: 1, right: 2 },
    ///     TopologyNode::Leaf { objects: vec![2] },
    ///     TopologyNode::Leaf { objects: vec![0, 1] },
    /// ];
    /// let bvh = Bvh::from_topology(&shapes, &tree, 0).unwrap();
    /// assert_eq!(bvh.objects(), &[2, 0, 1]);
    /// assert_eq!((bvh.nodes()[0].index, bvh.nodes()[0].axis), (2, 0));
    /// let twice = [TopologyNode::Leaf { objects: vec![0, 1, 2, 2] }];
    /// assert!(Bvh::from_topology(&shapes, &twice, 0).is_err());
    /// ```
    pub fn from_topology(
        shapes: &[Shape],
        nodes: &[TopologyNode],
        root: u32,
    ) -> Result<Bvh, BvhError> {
        topology::from_topology(shapes, nodes, root)
    }

    /// The nodes, depth first, root first (empty when there are no bounded objects).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The leaf object list (object indices; leaves hold runs of it).
    pub fn objects(&self) -> &[u32] {
        &self.objects
    }

    /// The unbounded objects (planes), tested with every ray, in index order.
    pub fn unbounded(&self) -> &[u32] {
        &self.unbounded
    }

    /// The shapes the hierarchy was built over.
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// Depth of the deepest leaf (the root is at depth 0).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The node array as memory holds it: [`NODE_BYTES`] bytes per node.
    pub fn node_bytes(&self) -> Vec<u8> {
        self.nodes.iter().flat_map(|n| n.to_bytes()).collect()
    }

    /// The leaf object list as memory holds it: [`OBJECT_ENTRY_BYTES`] bytes per entry.
    pub fn object_bytes(&self) -> Vec<u8> {
        self.objects.iter().flat_map(|o| o.to_le_bytes()).collect()
    }
}
