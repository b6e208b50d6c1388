//! A hierarchy whose shape another builder chose ([`Bvh::from_topology`]): the tree's nodes and
//! leaves as given, laid out and boxed as [`Bvh::build`] lays out and boxes its own, so both
//! are walked by the same traversal and their test counts compare the builders alone.

use crate::geom::Shape;

use super::build::{object_box, widest_axis_of_centres};
use super::node::{Aabb, Node};
use super::{Bvh, BvhError, STACK_DEPTH};

/// One node of a hierarchy's shape, as [`Bvh::from_topology`] takes it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TopologyNode {
    /// Two children, by index into the node slice.
    Interior {
        /// The child laid out first (next to its parent).
        left: u32,
        /// The other child.
        right: u32,
    },
    /// A leaf's objects, by index into the shapes.
    Leaf {
        /// Object indices (at least one).
        objects: Vec<u32>,
    },
}

/// Builds the hierarchy of `nodes` (the tree below `nodes[root]`) over `shapes`.
pub(super) fn from_topology(
    shapes: &[Shape],
    nodes: &[TopologyNode],
    root: u32,
) -> Result<Bvh, BvhError> {
    if u32::try_from(shapes.len()).is_err() {
        return Err(BvhError::TooManyObjects {
            objects: shapes.len(),
        });
    }
    let bad = |reason: String| Err(BvhError::Topology { reason });
    let mut boxes = Vec::with_capacity(shapes.len());
    let mut unbounded = Vec::new();
    for (k, s) in shapes.iter().enumerate() {
        let b = object_box(k as u32, s)?;
        if b.is_none() {
            unbounded.push(k as u32);
        }
        boxes.push(b.map(|(b, _)| b));
    }
    let bounded = boxes.iter().filter(|b| b.is_some()).count();
    let mut out: Vec<Node> = Vec::with_capacity(nodes.len());
    let mut objects = Vec::with_capacity(bounded);
    let mut depth = 0;
    if bounded == 0 && !nodes.is_empty() {
        return bad(format!("{} nodes but no bounded object", nodes.len()));
    }
    if bounded > 0 {
        let mut seen_node = vec![false; nodes.len()];
        let mut seen_object = vec![false; shapes.len()];
        // (topology node, depth, the emitted interior node whose second child it is).
        let mut stack = vec![(root, 0usize, None::<usize>)];
        while let Some((t, d, parent)) = stack.pop() {
            let Some(node) = nodes.get(t as usize) else {
                return bad(format!("node {t} does not exist ({} nodes)", nodes.len()));
            };
            if std::mem::replace(&mut seen_node[t as usize], true) {
                return bad(format!("node {t} is reached twice"));
            }
            if d >= STACK_DEPTH {
                return bad(format!(
                    "node {t} is at depth {d}; the traversal's stack holds {STACK_DEPTH}"
                ));
            }
            depth = depth.max(d);
            if let Some(p) = parent {
                out[p].index = out.len() as u32;
            }
            let at = out.len();
            out.push(Node {
                bounds: Aabb::EMPTY,
                index: 0,
                count: 0,
                axis: 0,
            });
            match node {
                TopologyNode::Interior { left, right } => {
                    stack.push((*right, d + 1, Some(at)));
                    stack.push((*left, d + 1, None));
                }
                TopologyNode::Leaf { objects: list } => {
                    let Ok(count) = u16::try_from(list.len()) else {
                        return bad(format!("leaf {t} holds {} objects", list.len()));
                    };
                    if count == 0 {
                        return bad(format!("leaf {t} is empty"));
                    }
                    out[at].index = objects.len() as u32;
                    out[at].count = count;
                    for &o in list {
                        let Some(b) = boxes.get(o as usize) else {
                            return bad(format!("leaf {t}: object {o} does not exist"));
                        };
                        let Some(b) = b else {
                            return bad(format!("leaf {t}: object {o} is unbounded (a plane)"));
                        };
                        if std::mem::replace(&mut seen_object[o as usize], true) {
                            return bad(format!("object {o} is in the tree twice"));
                        }
                        out[at].bounds = out[at].bounds.union(b);
                        objects.push(o);
                    }
                }
            }
        }
        if objects.len() < bounded {
            let missing = (0..shapes.len())
                .find(|&k| boxes[k].is_some() && !seen_object[k])
                .unwrap_or(0);
            return bad(format!(
                "object {missing} is in no leaf ({} of {bounded} bounded objects placed)",
                objects.len()
            ));
        }
        // Children follow their parent: boxes bottom up.
        for i in (0..out.len()).rev() {
            if !out[i].is_leaf() {
                let (a, b) = (out[i + 1].bounds, out[out[i].index as usize].bounds);
                out[i].bounds = a.union(&b);
                out[i].axis = widest_axis_of_centres(&a, &b) as u8;
            }
        }
    }
    Ok(Bvh {
        nodes: out,
        objects,
        unbounded,
        shapes: shapes.to_vec(),
        depth,
    })
}
