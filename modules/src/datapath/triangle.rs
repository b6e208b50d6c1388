//! Ray-triangle in a format, `textbook` or `robust`, and the host's triangle setup.
//!
//! # `textbook`: POV-Ray 3.7's test (`triangle.cpp`)
//! The host sets the triangle up once in `f64` ([`TriangleSetup::of`], POV-Ray's
//! `Triangle::Compute_Triangle`): the unit normal `N` of `(P1 − P2) × (P3 − P2)`, the plane's
//! `dist = −N·P1`, the dominant axis (the largest `|N|` component, ties to the later axis as
//! POV-Ray's `max3_coordinate`), and `P1`, `P2` swapped where the projected winding asks for
//! it, so that the three edge tests below have one sign. A zero-length normal flags the
//! triangle degenerate: it never hits (the host drops it at load, [`crate::geom::Shape::is_degenerate`]).
//! The ShapeLoader stores vertices, normal, distance and axis. Per test, in the format:
//!
//! | step | operation | miss |
//! |---|---|---|
//! | 1 | `den = N·D` (dot) | s3: `|den|` below the parallel tolerance |
//! | 2 | `num = −(dist + N·O)` (dot, *wide*) | |
//! | 3 | `t = num / den` (divider) | s4: `t` outside `[t_min, t_max]` (or beyond the format) |
//! | 4 | `O + t·D` (scale): its two coordinates `(s, u)` off the dominant axis | |
//! | 5 | per edge `(Pa, Pb)` of `(P2, P1)`, `(P3, P2)`, `(P1, P3)`: `(Pa.i − s)·(Pa.j − Pb.j) < (Pa.j − u)·(Pa.i − Pb.i)` | s4: outside |
//!
//! The products of step 5 are compared at full width. Nothing here is watertight: a ray
//! through an edge shared by two triangles evaluates each triangle's edge from different
//! rounded operands (its own projection of its own depth), and may miss both.
//!
//! # `robust`: watertight (Woop, Benthin and Wald, JCGT 2(1), 2013)
//! Only the vertices are used. Per test, in the format:
//!
//! | step | operation | miss |
//! |---|---|---|
//! | 1 | `kz` = the axis of the largest `|D|` component, `kx`, `ky` the next two (swapped if `D.kz < 0`, keeping the winding) | |
//! | 2 | `Sz = 1 / D.kz` (divider), `Sx = D.kx·Sz`, `Sy = D.ky·Sz` (products) | |
//! | 3 | `A, B, C = P1, P2, P3 − O`; sheared `Ax = A.kx − Sx·A.kz`, `Ay = A.ky − Sy·A.kz`, likewise `B`, `C` | |
//! | 4 | edge functions `U = Cx·By − Cy·Bx`, `V = Ax·Cy − Ay·Cx`, `W = Bx·Ay − By·Ax` (*wide*); any exactly 0: all three again by [`Scalar::sub_products_refined`] | s3: signs differ |
//! | 5 | `det = U + V + W` | s3: `det = 0` (the ray in the triangle's plane) |
//! | 6 | `T = U·(Sz·A.kz) + V·(Sz·B.kz) + W·(Sz·C.kz)` (scale, dot, *wide*), `t = T / det` (divider) | s4: `t` outside `[t_min, t_max]` (or beyond the format) |
//!
//! The shear depends on the ray only (one reciprocal and two products, the same for every
//! triangle), a vertex's sheared coordinates on the ray and that vertex only, and an edge
//! function on its two vertices only: two triangles sharing an edge compute it from the same
//! operands, in the other order, and swapping the operands negates it exactly (fixed point:
//! the accumulator is exact; floats: round-to-nearest is symmetric). So a ray through a shared
//! edge or vertex of a closed mesh finds the same edge values on both sides, and one of the
//! triangles has every sign agreeing (a zero agrees with both): in every format it hits one or
//! more of them, never none, whatever the rounding of the shear or of the vertices. The signs
//! are decided on the accumulator; fixed point then truncates `U`, `V`, `W` and `det` to `W`
//! bits for the depth (a square of a length, so `auto` gives robust triangles the integer bits
//! of `96·R²`, see [`crate::format`]).
//!
//! Both count a depth from `t_min` on (POV-Ray's `Depth < DEPTH_TOLERANCE` misses).

use glam::DVec3;

use crate::algorithm::Algorithm;
use crate::arith::counters::Counters;
use crate::arith::scalar::Scalar;
use crate::arith::units::{dot3, dot3_wide};

use super::decision::Miss;

/// The dominant axis value of a degenerate triangle (it never hits).
pub const DEGENERATE_AXIS: u8 = 3;

/// A triangle as the host sets it up for the ShapeLoader (module docs): POV-Ray 3.7's
/// `Compute_Triangle` in `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleSetup {
    /// `P1`, `P2`, `P3`, with `P1` and `P2` swapped where POV-Ray swaps them.
    pub p: [DVec3; 3],
    /// Unit normal (zero for a degenerate triangle).
    pub normal: DVec3,
    /// `−N·P1`.
    pub distance: f64,
    /// Dominant axis of the normal (0 = x, 1 = y, 2 = z), [`DEGENERATE_AXIS`] if degenerate.
    pub axis: u8,
}

/// POV-Ray's `max3_coordinate`: `x > y ? (x > z ? X : Z) : (y > z ? Y : Z)`.
#[inline]
pub(crate) fn max3_axis<T: PartialOrd>(x: T, y: T, z: T) -> usize {
    if x > y {
        if x > z {
            0
        } else {
            2
        }
    } else if y > z {
        1
    } else {
        2
    }
}

/// The two axes off `axis`, in POV-Ray's order (x: `(y, z)`, y: `(x, z)`, z: `(x, y)`).
#[inline]
pub(crate) fn projection(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

impl TriangleSetup {
    /// The setup of triangle `p1, p2, p3` (module docs).
    pub fn of(p1: DVec3, p2: DVec3, p3: DVec3) -> TriangleSetup {
        let n = (p1 - p2).cross(p3 - p2);
        let len = n.length();
        if len == 0.0 {
            return TriangleSetup {
                p: [p1, p2, p3],
                normal: DVec3::ZERO,
                distance: 0.0,
                axis: DEGENERATE_AXIS,
            };
        }
        let normal = n / len;
        let distance = -normal.dot(p1);
        let axis = max3_axis(normal.x.abs(), normal.y.abs(), normal.z.abs());
        let (i, j) = projection(axis);
        let swap = (p2[i] - p3[i]) * (p2[j] - p1[j]) < (p2[j] - p3[j]) * (p2[i] - p1[i]);
        let p = if swap { [p2, p1, p3] } else { [p1, p2, p3] };
        TriangleSetup {
            p,
            normal,
            distance,
            axis: axis as u8,
        }
    }
}

/// A triangle's registers in format `S` (an ObjectCache entry).
#[derive(Clone, Copy, Debug)]
pub struct TriangleRegs<S> {
    /// The set-up vertices.
    pub p: [[S; 3]; 3],
    /// The unit normal (`textbook`).
    pub normal: [S; 3],
    /// `−N·P1` (`textbook`).
    pub distance: S,
    /// The normal's dominant axis, or [`DEGENERATE_AXIS`].
    pub axis: u8,
}

#[inline]
fn sub3<S: Scalar>(a: [S; 3], b: [S; 3], c: &mut Counters) -> [S; 3] {
    [a[0].sub(b[0], c), a[1].sub(b[1], c), a[2].sub(b[2], c)]
}

/// `t` from `num / den` against `[t_min, t_max]`: a quotient beyond the format is a miss whose
/// overflow is counted in `discarded` (as the plane's).
#[inline]
fn depth<S: Scalar>(
    num: S::Wide,
    den: S,
    t_min: S,
    t_max: S,
    c: &mut Counters,
    discarded: &mut u32,
) -> Result<S, Miss> {
    let before = c.overflows;
    let t = S::div_wide(num, den, c);
    if c.overflows != before {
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

/// Ray-triangle depth in format `S` (module docs), or why it missed; `t_min` is inclusive.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn triangle_t<S: Scalar>(
    algorithm: Algorithm,
    o: [S; 3],
    d: [S; 3],
    tri: &TriangleRegs<S>,
    tolerance: S,
    t_min: S,
    t_max: S,
    c: &mut Counters,
    discarded: &mut u32,
) -> Result<S, Miss> {
    match algorithm {
        Algorithm::Textbook => textbook(o, d, tri, tolerance, t_min, t_max, c, discarded),
        Algorithm::Robust => robust(o, d, &tri.p, t_min, t_max, c, discarded),
    }
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn textbook<S: Scalar>(
    o: [S; 3],
    d: [S; 3],
    tri: &TriangleRegs<S>,
    tolerance: S,
    t_min: S,
    t_max: S,
    c: &mut Counters,
    discarded: &mut u32,
) -> Result<S, Miss> {
    if tri.axis >= DEGENERATE_AXIS {
        return Err(Miss::Parallel);
    }
    let n = tri.normal;
    let den = dot3(n, d, c);
    if den.abs(c) < tolerance {
        return Err(Miss::Parallel);
    }
    let s = S::wide_add(tri.distance.widen(), dot3_wide(n, o, c), c);
    let num = S::wide_sub(S::ZERO.widen(), s, c);
    let t = depth(num, den, t_min, t_max, c, discarded)?;
    let (i, j) = projection(usize::from(tri.axis));
    let at = |k: usize, c: &mut Counters| {
        S::narrow(S::wide_add(o[k].widen(), t.mul_wide(d[k], c), c), c)
    };
    let (ps, pu) = (at(i, c), at(j, c));
    let [p1, p2, p3] = tri.p;
    for (a, b) in [(p2, p1), (p3, p2), (p1, p3)] {
        let lhs = a[i].sub(ps, c).mul_wide(a[j].sub(b[j], c), c);
        let rhs = a[j].sub(pu, c).mul_wide(a[i].sub(b[i], c), c);
        if S::wide_lt(lhs, rhs) {
            return Err(Miss::OutsideTriangle);
        }
    }
    Ok(t)
}

/// The ray's axes for the watertight test: `(kx, ky, kz)`.
#[inline]
pub(crate) fn ray_axes(neg_kz: bool, kz: usize) -> (usize, usize, usize) {
    let kx = (kz + 1) % 3;
    let ky = (kx + 1) % 3;
    if neg_kz {
        (ky, kx, kz)
    } else {
        (kx, ky, kz)
    }
}

#[inline]
fn robust<S: Scalar>(
    o: [S; 3],
    d: [S; 3],
    p: &[[S; 3]; 3],
    t_min: S,
    t_max: S,
    c: &mut Counters,
    discarded: &mut u32,
) -> Result<S, Miss> {
    let kz = {
        let mut s = Counters::default();
        max3_axis(d[0].abs(&mut s), d[1].abs(&mut s), d[2].abs(&mut s))
    };
    let (kx, ky, kz) = ray_axes(d[kz].is_negative(), kz);
    let one = S::from_host(1.0, c);
    let sz = one.div(d[kz], c);
    let sx = d[kx].mul(sz, c);
    let sy = d[ky].mul(sz, c);
    let rel = [sub3(p[0], o, c), sub3(p[1], o, c), sub3(p[2], o, c)];
    let shear = |v: [S; 3], c: &mut Counters| {
        (
            S::narrow(S::wide_sub(v[kx].widen(), sx.mul_wide(v[kz], c), c), c),
            S::narrow(S::wide_sub(v[ky].widen(), sy.mul_wide(v[kz], c), c), c),
        )
    };
    let (ax, ay) = shear(rel[0], c);
    let (bx, by) = shear(rel[1], c);
    let (cx, cy) = shear(rel[2], c);
    let zero = |x: S::Wide| !S::wide_is_negative(x) && !S::wide_is_positive(x);
    let mut u = S::sub_products(cx, by, cy, bx, c);
    let mut v = S::sub_products(ax, cy, ay, cx, c);
    let mut w = S::sub_products(bx, ay, by, ax, c);
    if zero(u) || zero(v) || zero(w) {
        u = S::sub_products_refined(cx, by, cy, bx, c);
        v = S::sub_products_refined(ax, cy, ay, cx, c);
        w = S::sub_products_refined(bx, ay, by, ax, c);
    }
    let neg = S::wide_is_negative(u) || S::wide_is_negative(v) || S::wide_is_negative(w);
    let pos = S::wide_is_positive(u) || S::wide_is_positive(v) || S::wide_is_positive(w);
    if neg && pos {
        return Err(Miss::OutsideEdges);
    }
    let det_w = S::wide_add(S::wide_add(u, v, c), w, c);
    if zero(det_w) {
        return Err(Miss::Parallel);
    }
    let det = S::narrow(det_w, c);
    let uvw = [S::narrow(u, c), S::narrow(v, c), S::narrow(w, c)];
    let z = [
        sz.mul(rel[0][kz], c),
        sz.mul(rel[1][kz], c),
        sz.mul(rel[2][kz], c),
    ];
    let num = dot3_wide(uvw, z, c);
    depth(num, det, t_min, t_max, c, discarded)
}

/// The `f64` reference of both tests (module docs), in plain `f64` with glam: the same steps
/// as [`triangle_t`] for `f64`, which is bit-identical to it.
pub(crate) fn reference_triangle(
    algorithm: Algorithm,
    o: DVec3,
    d: DVec3,
    setup: &TriangleSetup,
    tolerance: f64,
    t_min: f64,
    t_max: f64,
) -> Option<f64> {
    let in_range = |t: f64| (t >= t_min && t <= t_max).then_some(t);
    match algorithm {
        Algorithm::Textbook => {
            if setup.axis >= DEGENERATE_AXIS {
                return None;
            }
            let n = setup.normal;
            let den = n.dot(d);
            if den.abs() < tolerance {
                return None;
            }
            let t = in_range((0.0 - (setup.distance + n.dot(o))) / den)?;
            let (i, j) = projection(usize::from(setup.axis));
            let (s, u) = (o[i] + t * d[i], o[j] + t * d[j]);
            let [p1, p2, p3] = setup.p;
            for (a, b) in [(p2, p1), (p3, p2), (p1, p3)] {
                if (a[i] - s) * (a[j] - b[j]) < (a[j] - u) * (a[i] - b[i]) {
                    return None;
                }
            }
            Some(t)
        }
        Algorithm::Robust => {
            let kz = max3_axis(d.x.abs(), d.y.abs(), d.z.abs());
            let (kx, ky, kz) = ray_axes(d[kz] < 0.0, kz);
            let sz = 1.0 / d[kz];
            let (sx, sy) = (d[kx] * sz, d[ky] * sz);
            let rel = setup.p.map(|p| p - o);
            let sh = rel.map(|v| (v[kx] - sx * v[kz], v[ky] - sy * v[kz]));
            let [(ax, ay), (bx, by), (cx, cy)] = sh;
            let mut e = [cx * by - cy * bx, ax * cy - ay * cx, bx * ay - by * ax];
            if e.contains(&0.0) {
                let r = |a: f64, b: f64, c: f64, dd: f64| {
                    let (ab, cd) = (a * b, c * dd);
                    (ab - cd) + (a.mul_add(b, -ab) - c.mul_add(dd, -cd))
                };
                e = [r(cx, by, cy, bx), r(ax, cy, ay, cx), r(bx, ay, by, ax)];
            }
            let neg = e.iter().any(|&x| x < 0.0);
            let pos = e.iter().any(|&x| x > 0.0);
            if neg && pos {
                return None;
            }
            let det = e[0] + e[1] + e[2];
            if det == 0.0 {
                return None;
            }
            let z = rel.map(|v| sz * v[kz]);
            let num = e[0] * z[0] + e[1] * z[1] + e[2] * z[2];
            in_range(num / det)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn setup_follows_povray() {
        // Counter-clockwise in x-y seen from +z: N = (P1 − P2) × (P3 − P2) points to −z here.
        let s = TriangleSetup::of(DVec3::ZERO, DVec3::X, DVec3::Y);
        assert_eq!(s.axis, 2);
        assert_eq!(s.normal, DVec3::new(0.0, 0.0, -1.0));
        assert_eq!(s.distance, 0.0);
        // The winding test: (P2.x − P3.x)(P2.y − P1.y) = 1·0 < (P2.y − P3.y)(P2.x − P1.x) = −1·1
        // is false, so no swap.
        assert_eq!(s.p, [DVec3::ZERO, DVec3::X, DVec3::Y]);
        let t = TriangleSetup::of(DVec3::X, DVec3::ZERO, DVec3::Y);
        assert_eq!(t.p, [DVec3::ZERO, DVec3::X, DVec3::Y]);
        let d = TriangleSetup::of(DVec3::ZERO, DVec3::X, DVec3::X * 3.0);
        assert_eq!(d.axis, DEGENERATE_AXIS);
    }

    #[test]
    fn both_algorithms_hit_inside_and_miss_outside() {
        let setup = TriangleSetup::of(
            DVec3::new(-1.0, -1.0, 5.0),
            DVec3::new(1.0, -1.0, 5.0),
            DVec3::new(0.0, 1.0, 5.0),
        );
        for alg in Algorithm::ALL {
            let hit = reference_triangle(
                alg,
                DVec3::ZERO,
                DVec3::Z,
                &setup,
                1e-12,
                1e-6,
                f64::INFINITY,
            );
            assert_eq!(hit, Some(5.0), "{alg}");
            let o = DVec3::new(2.0, 0.0, 0.0);
            let miss = reference_triangle(alg, o, DVec3::Z, &setup, 1e-12, 1e-6, f64::INFINITY);
            assert_eq!(miss, None, "{alg}");
            let behind = reference_triangle(
                alg,
                DVec3::ZERO,
                -DVec3::Z,
                &setup,
                1e-12,
                1e-6,
                f64::INFINITY,
            );
            assert_eq!(behind, None, "{alg}");
        }
    }
}
