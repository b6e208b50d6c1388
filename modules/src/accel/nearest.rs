//! The nearest hit of a ray ([`BestHit`]) and the one rule that selects it: the least depth,
//! the first in cache order on ties (the collector's compare register). The `At` collector,
//! the `Lt` engine and the untimed loop all select through [`keep_nearest`].

use crate::geom::Hit;

/// The nearest hit of a ray: the object id (from the IdFifo) and the hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BestHit {
    /// Object id (load order).
    pub object: u32,
    /// Depth, point, shape tag.
    pub hit: Hit,
}

/// The collector's compare: `hit` of `object` replaces `best` only if it is strictly nearer,
/// so on equal depths the first object (cache order) stays.
///
/// ```
/// use glam::DVec3;
/// use modules::accel::{keep_nearest, BestHit};
/// use modules::geom::{Hit, ShapeTag};
///
/// let hit = |t| Hit { t, point: DVec3::ZERO, shape: ShapeTag::Sphere };
/// let mut best = None;
/// keep_nearest(&mut best, 0, hit(5.0));
/// keep_nearest(&mut best, 1, hit(5.0)); // a tie: the first stays
/// keep_nearest(&mut best, 2, hit(7.0));
/// assert_eq!(best.map(|b| b.object), Some(0));
/// keep_nearest(&mut best, 3, hit(2.0));
/// assert_eq!(best.map(|b| b.object), Some(3));
/// ```
#[inline]
pub fn keep_nearest(best: &mut Option<BestHit>, object: u32, hit: Hit) {
    if !matches!(best, Some(b) if b.hit.t <= hit.t) {
        *best = Some(BestHit { object, hit });
    }
}

/// [`keep_nearest`] over the hits of objects 0, 1, 2, ... in that order (`None`: a miss): the
/// nearest, the first on equal depths. The loop of an intersector that tests every object.
///
/// ```
/// use glam::DVec3;
/// use modules::accel::nearest_in_order;
/// use modules::geom::{Hit, ShapeTag};
///
/// let hit = |t| Some(Hit { t, point: DVec3::ZERO, shape: ShapeTag::Plane });
/// let best = nearest_in_order([hit(5.0), None, hit(2.0), hit(2.0)]);
/// assert_eq!(best.map(|b| b.object), Some(2));
/// assert_eq!(nearest_in_order([None, None]), None);
/// ```
pub fn nearest_in_order(hits: impl IntoIterator<Item = Option<Hit>>) -> Option<BestHit> {
    let mut best = None;
    for (i, hit) in hits.into_iter().enumerate() {
        if let Some(hit) = hit {
            keep_nearest(&mut best, i as u32, hit);
        }
    }
    best
}

/// The nearer of two hits whatever order they come in: the lower object index on equal
/// depths, so the result is [`keep_nearest`]'s over the objects in index order (the
/// hierarchy's walks visit objects out of order).
///
/// ```
/// use glam::DVec3;
/// use modules::accel::{keep_nearest_any_order, BestHit};
/// use modules::geom::{Hit, ShapeTag};
///
/// let hit = |object, t| BestHit { object, hit: Hit { t, point: DVec3::ZERO, shape: ShapeTag::Sphere } };
/// let mut best = None;
/// keep_nearest_any_order(&mut best, hit(3, 5.0));
/// keep_nearest_any_order(&mut best, hit(1, 5.0)); // a tie: the lower index wins
/// assert_eq!(best.map(|b| b.object), Some(1));
/// ```
#[inline]
pub fn keep_nearest_any_order(best: &mut Option<BestHit>, candidate: BestHit) {
    let better = match best {
        None => true,
        Some(b) => {
            candidate.hit.t < b.hit.t || (candidate.hit.t == b.hit.t && candidate.object < b.object)
        }
    };
    if better {
        *best = Some(candidate);
    }
}
