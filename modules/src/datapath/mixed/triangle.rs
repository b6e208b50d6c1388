//! The triangle test of [`MixedDatapath`]: the steps of [`crate::datapath::triangle`]
//! (`textbook`, POV-Ray 3.7's test; `robust`, the watertight one), a register per group
//! (the table of [`crate::arith::signals`]).
//!
//! Where the uniform datapath compares or tests the sign of an accumulator (the edge tests'
//! products, the edge functions, the determinant's zero test), this one does too, on the
//! exact value, before the register that truncates it for the depth. The constant 1 of the
//! reciprocal `Sz = 1/D.kz` is exact (no register).

use crate::algorithm::Algorithm;
use crate::arith::signals::Signal;
use crate::datapath::triangle::{max3_axis, projection, ray_axes, DEGENERATE_AXIS};
use crate::datapath::Miss;

use super::emulation::{addsub, cmp, div, dot_wide, mul, neg, reg, Ctx, Fx};
use super::MixedDatapath;

/// A triangle's registers: the host's setup (vertices and distance in `shape`, the normal
/// in `normal`).
pub(super) struct TriangleFx {
    pub(super) p: [[Fx; 3]; 3],
    pub(super) normal: [Fx; 3],
    pub(super) distance: Fx,
    pub(super) axis: u8,
}

/// `a == 0` in the container.
fn is_zero(a: Fx) -> bool {
    a.raw == 0
}

/// `a < b`, exact (a comparator: nothing to count).
fn lt(a: Fx, b: Fx) -> bool {
    cmp(a, b).is_lt()
}

impl MixedDatapath {
    /// Ray-triangle depth, or why it missed; `t_min` inclusive (as the plane's).
    pub(super) fn triangle(
        &self,
        o: [Fx; 3],
        d: [Fx; 3],
        tri: &TriangleFx,
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        match self.algorithm {
            Algorithm::Textbook => self.triangle_textbook(o, d, tri, k, discarded),
            Algorithm::Robust => self.triangle_robust(o, d, &tri.p, k, discarded),
        }
    }

    /// `num / den` into `t` against `[t_min, t_max]`: a quotient beyond `t` is a miss
    /// counted in `discarded` (as the plane's).
    fn triangle_depth(
        &self,
        num: Fx,
        den: Fx,
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        let before = k.of(Signal::T).overflows;
        let t = div(num, den, self.r(Signal::T), k);
        if k.of(Signal::T).overflows != before {
            k.of(Signal::T).overflows = before;
            *discarded += 1;
            return Err(Miss::DepthOutOfRange);
        }
        if t.raw >= self.t_min_plane.raw && t.raw <= self.t_max.raw {
            Ok(t)
        } else {
            Err(Miss::DepthOutOfRange)
        }
    }

    fn triangle_textbook(
        &self,
        o: [Fx; 3],
        d: [Fx; 3],
        tri: &TriangleFx,
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        use Signal as G;
        if tri.axis >= DEGENERATE_AXIS {
            return Err(Miss::Parallel);
        }
        let dr = self.r(G::Den);
        let den = reg(dot_wide(tri.normal, d, G::Den, k), dr, k);
        let abs = if den.raw < 0 { neg(den, dr, k) } else { den };
        if abs.raw < self.tolerance.raw {
            return Err(Miss::Parallel);
        }
        let s = addsub(
            tri.distance,
            dot_wide(tri.normal, o, G::Num, k),
            false,
            G::Num,
            k,
        );
        let num = reg(
            addsub(Fx::zero(s.frac), s, true, G::Num, k),
            self.r(G::Num),
            k,
        );
        let t = self.triangle_depth(num, den, k, discarded)?;
        let (i, j) = projection(usize::from(tri.axis));
        let pr = self.r(G::Point);
        let at = |a: usize, k: &mut Ctx| reg(addsub(o[a], mul(t, d[a]), false, G::Point, k), pr, k);
        let (ps, pu) = (at(i, k), at(j, k));
        let er = self.r(G::Edge);
        let diff = |a: Fx, b: Fx, k: &mut Ctx| reg(addsub(a, b, true, G::Edge, k), er, k);
        let [p1, p2, p3] = tri.p;
        for (a, b) in [(p2, p1), (p3, p2), (p1, p3)] {
            let lhs = mul(diff(a[i], ps, k), diff(a[j], b[j], k));
            let rhs = mul(diff(a[j], pu, k), diff(a[i], b[i], k));
            if lt(lhs, rhs) {
                return Err(Miss::OutsideTriangle);
            }
        }
        Ok(t)
    }

    fn triangle_robust(
        &self,
        o: [Fx; 3],
        d: [Fx; 3],
        p: &[[Fx; 3]; 3],
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        use Signal as G;
        let dr = self.r(G::Dir);
        // |D| as the uniform datapath's `abs`: −min is max (uncounted: a comparator's input).
        let abs = |x: Fx| {
            if x.raw < 0 {
                (-x.raw).min(dr.max())
            } else {
                x.raw
            }
        };
        let kz = max3_axis(abs(d[0]), abs(d[1]), abs(d[2]));
        let (kx, ky, kz) = ray_axes(d[kz].raw < 0, kz);
        let one = Fx { raw: 1, frac: 0 };
        let sz = div(one, d[kz], self.r(G::Rcp), k);
        let shr = self.r(G::Shear);
        let sx = reg(mul(d[kx], sz), shr, k);
        let sy = reg(mul(d[ky], sz), shr, k);
        let rr = self.r(G::Rel);
        let rel: [[Fx; 3]; 3] =
            p.map(|v| std::array::from_fn(|a| reg(addsub(v[a], o[a], true, G::Rel, k), rr, k)));
        let xr = self.r(G::Sheared);
        let shear = |v: [Fx; 3], k: &mut Ctx| {
            (
                reg(addsub(v[kx], mul(sx, v[kz]), true, G::Sheared, k), xr, k),
                reg(addsub(v[ky], mul(sy, v[kz]), true, G::Sheared, k), xr, k),
            )
        };
        let (ax, ay) = shear(rel[0], k);
        let (bx, by) = shear(rel[1], k);
        let (cx, cy) = shear(rel[2], k);
        let sub_products =
            |a: Fx, b: Fx, c: Fx, e: Fx, k: &mut Ctx| addsub(mul(a, b), mul(c, e), true, G::Uvw, k);
        let mut u = sub_products(cx, by, cy, bx, k);
        let mut v = sub_products(ax, cy, ay, cx, k);
        let mut w = sub_products(bx, ay, by, ax, k);
        if is_zero(u) || is_zero(v) || is_zero(w) {
            // The uniform datapath's fallback: the accumulator is exact, the same values.
            u = sub_products(cx, by, cy, bx, k);
            v = sub_products(ax, cy, ay, cx, k);
            w = sub_products(bx, ay, by, ax, k);
        }
        let neg_sign = u.raw < 0 || v.raw < 0 || w.raw < 0;
        let pos_sign = u.raw > 0 || v.raw > 0 || w.raw > 0;
        if neg_sign && pos_sign {
            return Err(Miss::OutsideEdges);
        }
        let det_w = addsub(addsub(u, v, false, G::Det, k), w, false, G::Det, k);
        if is_zero(det_w) {
            return Err(Miss::Parallel);
        }
        let det = reg(det_w, self.r(G::Det), k);
        let ur = self.r(G::Uvw);
        let uvw = [reg(u, ur, k), reg(v, ur, k), reg(w, ur, k)];
        let zr = self.r(G::Z);
        let z = [0, 1, 2].map(|i| reg(mul(sz, rel[i][kz]), zr, k));
        let num = reg(dot_wide(uvw, z, G::Num, k), self.r(G::Num), k);
        self.triangle_depth(num, det, k, discarded)
    }
}
