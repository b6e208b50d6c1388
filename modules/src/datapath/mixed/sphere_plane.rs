//! The sphere and plane tests of [`MixedDatapath`] (the steps of
//! [`crate::datapath::sphere`] and [`crate::datapath::plane`], a register per group).

use crate::algorithm::Algorithm;
use crate::arith::signals::Signal;
use crate::datapath::Miss;

use super::emulation::{addsub, div, dot_wide, mul, neg, reg, sqrt, Ctx, Fx};
use super::MixedDatapath;

impl MixedDatapath {
    pub(super) fn pick(&self, t0: Fx, t1: Fx) -> Result<Fx, Miss> {
        let (lo, hi) = if t1.raw < t0.raw { (t1, t0) } else { (t0, t1) };
        let (tmin, tmax) = (self.t_min_sphere.raw, self.t_max.raw);
        if lo.raw > tmin && lo.raw <= tmax {
            Ok(lo)
        } else if hi.raw > tmin && hi.raw <= tmax {
            Ok(hi)
        } else {
            Err(Miss::DepthOutOfRange)
        }
    }

    pub(super) fn sphere(
        &self,
        o: [Fx; 3],
        d: [Fx; 3],
        center: [Fx; 3],
        r: Fx,
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        use Signal as G;
        let mr = self.r(G::M);
        let m: [Fx; 3] = std::array::from_fn(|i| {
            let x = addsub(o[i], center[i], true, G::M, k);
            reg(x, mr, k)
        });
        let b = reg(dot_wide(m, d, G::B, k), self.r(G::B), k);
        let r2 = mul(r, r);
        let tr = self.r(G::T);
        match self.algorithm {
            Algorithm::Textbook => {
                let mm = dot_wide(m, m, G::C, k);
                let cc = reg(addsub(mm, r2, true, G::C, k), self.r(G::C), k);
                if cc.raw > 0 && b.raw > 0 {
                    return Err(Miss::OutsidePointingAway);
                }
                let disc = reg(addsub(mul(b, b), cc, true, G::Disc, k), self.r(G::Disc), k);
                if disc.raw < 0 {
                    return Err(Miss::NegativeDiscriminant);
                }
                let s = sqrt(disc, self.r(G::Sqrt), k);
                let nb = neg(b, self.r(G::B), k);
                let t0 = reg(addsub(nb, s, true, G::T, k), tr, k);
                let t1 = reg(addsub(nb, s, false, G::T, k), tr, k);
                self.pick(t0, t1)
            }
            Algorithm::Robust => {
                let vr = self.r(G::V);
                let v: [Fx; 3] = std::array::from_fn(|i| {
                    let x = addsub(m[i], mul(b, d[i]), true, G::V, k);
                    reg(x, vr, k)
                });
                let vv = dot_wide(v, v, G::Disc, k);
                let disc = reg(addsub(r2, vv, true, G::Disc, k), self.r(G::Disc), k);
                if disc.raw < 0 {
                    return Err(Miss::NegativeDiscriminant);
                }
                let mm = dot_wide(m, m, G::C, k);
                let cw = reg(addsub(mm, r2, true, G::C, k), self.r(G::C), k);
                if cw.raw > 0 && b.raw > 0 {
                    return Err(Miss::OutsidePointingAway);
                }
                let s = sqrt(disc, self.r(G::Sqrt), k);
                let qr = self.r(G::Q);
                let nb = neg(b, self.r(G::B), k);
                let q = reg(addsub(nb, s, b.raw >= 0, G::Q, k), qr, k);
                if q.raw == 0 {
                    let z = Fx::zero(tr.frac);
                    return self.pick(z, z);
                }
                let t1 = reg(q, tr, k);
                let before = k.of(G::T).overflows;
                let t0 = div(cw, q, tr, k);
                if k.of(G::T).overflows != before {
                    // As the uniform datapath: c/q beyond t's range, only t1 = q counts.
                    k.of(G::T).overflows = before;
                    *discarded += 1;
                    return self.pick(t1, t1);
                }
                self.pick(t0, t1)
            }
        }
    }

    pub(super) fn plane(
        &self,
        o: [Fx; 3],
        d: [Fx; 3],
        normal: [Fx; 3],
        distance: Fx,
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        use Signal as G;
        let dr = self.r(G::Den);
        let den = reg(dot_wide(normal, d, G::Den, k), dr, k);
        let abs = if den.raw < 0 { neg(den, dr, k) } else { den };
        if abs.raw < self.tolerance.raw {
            return Err(Miss::Parallel);
        }
        let no = dot_wide(normal, o, G::Num, k);
        let num = reg(addsub(distance, no, true, G::Num, k), self.r(G::Num), k);
        let before = k.of(G::T).overflows;
        let t = div(num, den, self.r(G::T), k);
        if k.of(G::T).overflows != before {
            k.of(G::T).overflows = before;
            *discarded += 1;
            return Err(Miss::DepthOutOfRange);
        }
        if t.raw >= self.t_min_plane.raw && t.raw <= self.t_max.raw {
            Ok(t)
        } else {
            Err(Miss::DepthOutOfRange)
        }
    }
}
