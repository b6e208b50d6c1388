//! The hit point `O + t·D` in a format.

use crate::arith::counters::Counters;
use crate::arith::scalar::Scalar;

/// `O + t·D`, one multiply-add per component, truncated once.
#[inline]
pub fn point_at<S: Scalar>(o: [S; 3], d: [S; 3], t: S, c: &mut Counters) -> [S; 3] {
    [
        S::narrow(S::wide_add(o[0].widen(), t.mul_wide(d[0], c), c), c),
        S::narrow(S::wide_add(o[1].widen(), t.mul_wide(d[1], c), c), c),
        S::narrow(S::wide_add(o[2].widen(), t.mul_wide(d[2], c), c), c),
    ]
}
