//! Ray-plane depth in a format (`N·p = dist`, see [`crate::datapath`]).

use crate::arith::counters::Counters;
use crate::arith::scalar::Scalar;
use crate::arith::units::{dot3, dot3_wide};

use super::decision::Miss;

/// Ray-plane depth in format `S`, or why it missed. POV-Ray 3.7's rule (`planes.cpp`,
/// `Plane::Intersect`: a depth counts if `Depth >= DEPTH_TOLERANCE && Depth <= MAX_DISTANCE`):
/// `t_min` is inclusive. A quotient beyond the format's range is a miss whose overflow is
/// counted in `discarded`, not in `c`: the plane is beyond any depth the format holds.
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
    discarded: &mut u32,
) -> Result<S, Miss> {
    let den = dot3(normal, d, c);
    if den.abs(c) < tolerance {
        return Err(Miss::Parallel);
    }
    let num = S::wide_sub(distance.widen(), dot3_wide(normal, o, c), c);
    let before = c.overflows;
    let t = S::div_wide(num, den, c);
    if c.overflows != before {
        // The divider's overflow flag: |t| beyond the format, so beyond any t_max it holds.
        c.overflows = before;
        *discarded += 1;
        return Err(Miss::DepthOutOfRange);
    }
    if t >= t_min && t <= t_max {
        Ok(t)
    } else {
        Err(Miss::DepthOutOfRange)
    }
}
