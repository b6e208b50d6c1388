//! Ray-plane depth in a format (`N·p = dist`, see [`crate::datapath`]).

use crate::arith::counters::Counters;
use crate::arith::scalar::Scalar;
use crate::arith::units::{dot3, dot3_wide};

/// Ray-plane depth in format `S`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn plane_t<S: Scalar>(
    o: [S; 3],
    d: [S; 3],
    normal: [S; 3],
    distance: S,
    tolerance: S,
    t_min: S,
    t_max: S,
    c: &mut Counters,
) -> Option<S> {
    let den = dot3(normal, d, c);
    if den.abs(c) < tolerance {
        return None;
    }
    let num = S::wide_sub(distance.widen(), dot3_wide(normal, o, c), c);
    let before = c.overflows;
    let t = S::div_wide(num, den, c);
    // The divider's overflow flag: |t| beyond the format, so beyond any t_max it can hold.
    (c.overflows == before && t >= t_min && t <= t_max).then_some(t)
}
