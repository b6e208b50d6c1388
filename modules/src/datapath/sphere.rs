//! Ray-sphere depth in a format, `textbook` or `robust` (steps in [`crate::datapath`]), and
//! the root selection both use: POV-Ray 3.7's rule (`spheres.cpp`, `Sphere::All_Intersections`:
//! a root counts if `Depth > DEPTH_TOLERANCE && Depth < MAX_DISTANCE`), so a root at
//! `t_min` does not count: a ray leaving the sphere from its surface misses, one entering
//! from the surface hits the far side.

use crate::algorithm::Algorithm;
use crate::arith::counters::Counters;
use crate::arith::scalar::Scalar;
use crate::arith::units::{dot3, dot3_wide};

use super::decision::Miss;

#[inline]
fn sub3<S: Scalar>(a: [S; 3], b: [S; 3], c: &mut Counters) -> [S; 3] {
    [a[0].sub(b[0], c), a[1].sub(b[1], c), a[2].sub(b[2], c)]
}

/// The least of two roots in `(t_min, t_max]` (NaN roots never qualify).
#[inline]
pub(crate) fn pick<S: Scalar>(t0: S, t1: S, t_min: S, t_max: S) -> Result<S, Miss> {
    let (lo, hi) = if t1 < t0 { (t1, t0) } else { (t0, t1) };
    if lo > t_min && lo <= t_max {
        Ok(lo)
    } else if hi > t_min && hi <= t_max {
        Ok(hi)
    } else {
        Err(Miss::DepthOutOfRange)
    }
}

/// Ray-sphere depth in format `S` (see the module docs for the steps), or why it missed;
/// `t_min` is exclusive. `discarded` counts overflows of values the test then drops (robust's
/// `c/q` beyond the format's range), which are not counted in `c`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn sphere_t<S: Scalar>(
    algorithm: Algorithm,
    o: [S; 3],
    d: [S; 3],
    center: [S; 3],
    r: S,
    t_min: S,
    t_max: S,
    c: &mut Counters,
    discarded: &mut u32,
) -> Result<S, Miss> {
    let m = sub3(o, center, c);
    let b = dot3(m, d, c);
    let r2 = r.mul_wide(r, c);
    match algorithm {
        Algorithm::Textbook => {
            let cc = S::narrow(S::wide_sub(dot3_wide(m, m, c), r2, c), c);
            if cc.is_positive() && b.is_positive() {
                return Err(Miss::OutsidePointingAway);
            }
            let disc = S::narrow(S::wide_sub(b.mul_wide(b, c), cc.widen(), c), c);
            if disc.is_negative() {
                return Err(Miss::NegativeDiscriminant);
            }
            let s = disc.sqrt(c);
            let nb = b.neg(c);
            pick(nb.sub(s, c), nb.add(s, c), t_min, t_max)
        }
        Algorithm::Robust => {
            let v = [
                S::narrow(S::wide_sub(m[0].widen(), b.mul_wide(d[0], c), c), c),
                S::narrow(S::wide_sub(m[1].widen(), b.mul_wide(d[1], c), c), c),
                S::narrow(S::wide_sub(m[2].widen(), b.mul_wide(d[2], c), c), c),
            ];
            let disc_w = S::wide_sub(r2, dot3_wide(v, v, c), c);
            if S::wide_is_negative(disc_w) {
                return Err(Miss::NegativeDiscriminant);
            }
            let c_w = S::wide_sub(dot3_wide(m, m, c), r2, c);
            if S::wide_is_positive(c_w) && b.is_positive() {
                return Err(Miss::OutsidePointingAway);
            }
            let s = S::sqrt_wide(disc_w, c);
            let nb = b.neg(c);
            let q = if b.is_negative() {
                nb.add(s, c)
            } else {
                nb.sub(s, c)
            };
            if q == S::ZERO {
                // b = 0 and Δ = 0: the origin is on the sphere, tangent; both roots are 0 (never
                // beyond a t_min >= 0).
                return pick(S::ZERO, S::ZERO, t_min, t_max);
            }
            let before = c.overflows;
            let t0 = S::div_wide(c_w, q, c);
            if c.overflows != before {
                // t0 beyond the format's range: only t1 = q can be in range; the overflow
                // changes no result, so it is counted apart.
                c.overflows = before;
                *discarded += 1;
                return pick(q, q, t_min, t_max);
            }
            pick(t0, q, t_min, t_max)
        }
    }
}
