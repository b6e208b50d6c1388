//! The node array as the accelerator's memory holds it: 32-byte nodes ([`Node`], [`NODE_BYTES`])
//! and boxes in `f32` rounded outwards from `f64` ([`Aabb`]).

use crate::arith::format::Format;
use crate::datapath::bounds::round_to_format;

/// Bytes per node in memory: two nodes per 64-byte burst or cache line.
pub const NODE_BYTES: usize = 32;

/// Bytes of a node cache line and of the memory's unit of transfer: two nodes.
pub const LINE_BYTES: u64 = 64;

/// Bytes per entry of the leaf object list (a little-endian `u32` object index).
pub const OBJECT_ENTRY_BYTES: usize = 4;

/// An axis-aligned box with `f32` corners held exactly as `f64` (the node's box).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Least corner.
    pub min: [f64; 3],
    /// Greatest corner.
    pub max: [f64; 3],
}

impl Aabb {
    /// The empty box (union identity).
    pub const EMPTY: Aabb = Aabb {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    /// The box of the real interval `[lo, hi]` on each axis, where `lo` and `hi` were computed
    /// in `f64` with one rounding each: each bound is moved one `f64` step outwards (the exact
    /// value lies within one step of the rounded one) and then rounded outwards to `f32`.
    pub fn outward(lo: [f64; 3], hi: [f64; 3]) -> Aabb {
        Aabb {
            min: lo.map(|v| f32_down(next_down(v))),
            max: hi.map(|v| f32_up(next_up(v))),
        }
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: std::array::from_fn(|a| self.min[a].min(other.min[a])),
            max: std::array::from_fn(|a| self.max[a].max(other.max[a])),
        }
    }

    /// Surface area (0 for the empty box): the SAH's weight.
    pub fn area(&self) -> f64 {
        let d: [f64; 3] = std::array::from_fn(|a| (self.max[a] - self.min[a]).max(0.0));
        2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0])
    }
}

/// One node: a box and either two children (interior) or a run of the leaf object list.
///
/// | bytes | field | interior node | leaf |
/// |---|---|---|---|
/// | 0..12 | `min` | 3 × `f32` LE (x, y, z) | same |
/// | 12..24 | `max` | 3 × `f32` LE | same |
/// | 24..28 | `index` | `u32` LE: the second child's node index (the first child is the next node) | `u32` LE: first entry in the object list |
/// | 28..30 | `count` | `u16` LE: 0 | `u16` LE: objects, 1 ..= [`super::MAX_LEAF`] |
/// | 30 | `axis` | split axis, 0 = x, 1 = y, 2 = z | 0 |
/// | 31 | — | 0 | 0 |
///
/// Nodes are in depth-first order, the root at index 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// The box of everything below (f32 values, held as f64).
    pub bounds: Aabb,
    /// Interior: second child's index; leaf: first object-list entry.
    pub index: u32,
    /// Objects in a leaf; 0 for an interior node.
    pub count: u16,
    /// Interior: split axis (0, 1, 2).
    pub axis: u8,
}

impl Node {
    /// Whether the node is a leaf.
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }

    /// The node's 32 bytes (see the layout table).
    pub fn to_bytes(&self) -> [u8; NODE_BYTES] {
        let mut b = [0u8; NODE_BYTES];
        let corners = self.bounds.min.iter().chain(&self.bounds.max);
        for (k, v) in corners.enumerate() {
            // Exact: the build keeps every corner an f32 value.
            b[4 * k..4 * k + 4].copy_from_slice(&(*v as f32).to_le_bytes());
        }
        b[24..28].copy_from_slice(&self.index.to_le_bytes());
        b[28..30].copy_from_slice(&self.count.to_le_bytes());
        b[30] = self.axis;
        b
    }

    /// A node from its 32 bytes (the inverse of [`Node::to_bytes`]).
    pub fn from_bytes(b: &[u8; NODE_BYTES]) -> Node {
        let f = |k: usize| f64::from(f32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]));
        Node {
            bounds: Aabb {
                min: [f(0), f(4), f(8)],
                max: [f(12), f(16), f(20)],
            },
            index: u32::from_le_bytes([b[24], b[25], b[26], b[27]]),
            count: u16::from_le_bytes([b[28], b[29]]),
            axis: b[30],
        }
    }
}

/// The next `f64` above `x` (`x` itself for NaN and +∞).
pub fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let b = x.to_bits();
    f64::from_bits(if x > 0.0 { b + 1 } else { b - 1 })
}

/// The next `f64` below `x` (`x` itself for NaN and −∞).
pub fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The greatest `f32` value `<= x`, as `f64` (−∞ below the `f32` range): the datapath's
/// outward rounding ([`round_to_format`]) to `f32`.
pub fn f32_down(x: f64) -> f64 {
    round_to_format(Format::F32, x, false)
}

/// The least `f32` value `>= x`, as `f64` (+∞ above the `f32` range).
pub fn f32_up(x: f64) -> f64 {
    round_to_format(Format::F32, x, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outward_rounding_holds_the_exact_interval() {
        // 0.1 + 0.2 rounds up in f64 to 0.30000000000000004; the f32 bounds enclose both it
        // and one f64 step around it.
        let lo = 0.1 - 0.2;
        let hi = 0.1 + 0.2;
        let b = Aabb::outward([lo; 3], [hi; 3]);
        assert!(b.min[0] < lo && b.max[0] > hi);
        assert_eq!(b.min[0], f64::from(b.min[0] as f32));
        assert_eq!(b.max[0], f64::from(b.max[0] as f32));
        // An f32 value still moves out by one f32 step (the f64 step goes first).
        let one = Aabb::outward([1.0; 3], [1.0; 3]);
        assert_eq!(one.max[0], f64::from(f32::from_bits(1.0f32.to_bits() + 1)));
        assert_eq!(one.min[0], f64::from(f32::from_bits(1.0f32.to_bits() - 1)));
        assert_eq!(next_up(0.0), f64::from_bits(1));
        assert_eq!(next_down(0.0), -f64::from_bits(1));
        assert_eq!(next_up(-1.0), -(1.0 - f64::EPSILON / 2.0));
        assert_eq!(f32_up(1e300), f64::INFINITY);
        assert_eq!(f32_down(-1e300), f64::NEG_INFINITY);
        assert_eq!(f32_down(1e300), f64::from(f32::MAX));
    }

    #[test]
    fn node_bytes_round_trip() {
        let n = Node {
            bounds: Aabb {
                min: [-1.5, 0.0, 2.25],
                max: [3.0, 4.5, 1e30f32 as f64],
            },
            index: 0x0102_0304,
            count: 3,
            axis: 0,
        };
        let b = n.to_bytes();
        assert_eq!(&b[0..4], &(-1.5f32).to_le_bytes());
        assert_eq!(&b[24..28], &[4, 3, 2, 1]);
        assert_eq!(&b[28..32], &[3, 0, 0, 0]);
        assert_eq!(Node::from_bytes(&b), n);
    }
}
