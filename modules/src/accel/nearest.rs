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
