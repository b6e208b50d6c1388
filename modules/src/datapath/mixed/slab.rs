//! The traversal unit's slab test with a format per signal group ([`MixedSlab`]): the
//! steps of [`crate::datapath::slab`] (fixed point), the ray in `origin` and `dir`, the
//! box in `box`, the reciprocals in `inv`, the depths in `slab`.
//!
//! The fixed-point widening of [`crate::datapath::slab`] holds with a format per group: the
//! divider truncates `inv` toward zero (`0 <= |1/d| − |inv| < 2^-F_inv`), the depth
//! `P = (lo − o)·inv` is exact in the container and truncated once into `slab`
//! (`t̃ <= P < t̃ + 2^-F_slab`), and `|t − P| < |lo − o|·2^-F_inv` is fewer than
//! `m = ⌈|lo − o|·2^(F_slab − F_inv)⌉` units of `slab` (the exact difference's raw bits
//! shifted: `F_slab − F_inv − F_d` places, `F_d` its fraction bits, rounding up). With one
//! format `qI.F` everywhere this is the uniform unit's `m = ⌈|lo − o|⌉` ulps, and the whole
//! test is the uniform unit's (test `uniform_slab_is_the_uniform_slab`).

use std::cmp::Ordering;

use crate::arith::signals::{Signal, SignalFormats};
use crate::bvh::Aabb;
use crate::geom::Ray;

use super::emulation::{addsub, cmp, div, from_host, fx, load3, mul, plain, reg, Ctx, Fx, Reg};
use super::SignalCounters;

/// The slab unit with a format per signal group and its depth range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MixedSlab {
    formats: SignalFormats,
    t_min: Fx,
    t_max: Fx,
}

/// A ray in the slab unit's registers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct SlabRayRegs {
    pub origin: [i64; 3],
    pub dir: [i64; 3],
    pub inv: [i64; 3],
    pub parallel: [bool; 3],
    pub inv_saturated: [bool; 3],
    pub reciprocals: u8,
}

impl MixedSlab {
    /// A unit accepting boxes met in `[t_min, t_max]`, the bounds rounded outwards onto
    /// `slab`'s grid (`t_min` down, `t_max` up) and saturated there (configuration: not
    /// counted).
    pub fn new(formats: SignalFormats, t_min: f64, t_max: f64) -> MixedSlab {
        let r = plain(formats.get(Signal::Slab), Signal::Slab);
        let mut scratch = SignalCounters::default();
        let mut k = Ctx { c: &mut scratch };
        MixedSlab {
            formats,
            t_min: from_host(grid(t_min, r.frac, false), r, &mut k),
            t_max: from_host(grid(t_max, r.frac, true), r, &mut k),
        }
    }

    /// The formats.
    pub fn formats(&self) -> SignalFormats {
        self.formats
    }

    fn r(&self, s: Signal) -> Reg {
        plain(self.formats.get(s), s)
    }

    /// The fraction bits of `origin`, `dir`, `inv` and `box`.
    pub(crate) fn fracs(&self) -> [u8; 4] {
        [Signal::Origin, Signal::Dir, Signal::Inv, Signal::Box]
            .map(|s| self.formats.get(s).frac_bits() as u8)
    }

    /// The depth range as held, in host `f64`.
    pub fn t_range(&self) -> (f64, f64) {
        (self.t_min.to_host(), self.t_max.to_host())
    }

    /// Loads a host ray and forms its reciprocals.
    pub(crate) fn load_ray(&self, ray: &Ray, c: &mut SignalCounters) -> SlabRayRegs {
        let mut k = Ctx { c };
        let (or, dr, ir) = (
            self.r(Signal::Origin),
            self.r(Signal::Dir),
            self.r(Signal::Inv),
        );
        let origin = load3(ray.origin, or, &mut k);
        let dir = load3(ray.dir, dr, &mut k);
        let mut out = SlabRayRegs {
            origin,
            dir,
            inv: [0; 3],
            parallel: [false; 3],
            inv_saturated: [false; 3],
            reciprocals: 0,
        };
        let one = Fx { raw: 1, frac: 0 };
        for (a, &d) in dir.iter().enumerate() {
            if d == 0 {
                out.parallel[a] = true;
                continue;
            }
            out.reciprocals += 1;
            let before = k.of(Signal::Inv).overflows;
            let q = div(one, fx(d, dr.frac as u8), ir, &mut k);
            out.inv_saturated[a] = k.of(Signal::Inv).overflows != before;
            out.inv[a] = q.raw as i64;
        }
        out
    }

    /// Loads a host box, its bounds rounded outwards onto `box`'s grid.
    pub(crate) fn load_box(&self, b: &Aabb, c: &mut SignalCounters) -> ([i64; 3], [i64; 3]) {
        let mut k = Ctx { c };
        let r = self.r(Signal::Box);
        let mut outward = |x: f64, up: bool| {
            let g = grid(x, r.frac, up);
            if x.is_finite() && g.is_infinite() {
                // As the uniform unit: the rounding itself left the range (counted), and
                // the conversion counts again.
                k.of(Signal::Box).overflows += 1;
            }
            from_host(g, r, &mut k).raw as i64
        };
        (
            b.min.map(|x| outward(x, false)),
            b.max.map(|x| outward(x, true)),
        )
    }

    /// The slab test: `Some(t_near)` if the ray may meet the box within the depth range.
    pub(crate) fn test(
        &self,
        ray: &SlabRayRegs,
        lo: [i64; 3],
        hi: [i64; 3],
        c: &mut SignalCounters,
    ) -> Option<f64> {
        let mut k = Ctx { c };
        let [fo, fd, fi, fb] = self.fracs();
        let sr = self.r(Signal::Slab);
        let (lowest, highest) = (sr.min(), sr.max());
        let (mut near, mut far) = (lowest, highest);
        for a in 0..3 {
            let o = fx(ray.origin[a], fo);
            let (l, h) = (fx(lo[a], fb), fx(hi[a], fb));
            if ray.parallel[a] {
                if cmp(l, o) != Ordering::Greater && cmp(o, h) != Ordering::Greater {
                    continue;
                }
                return None;
            }
            let d = fx(ray.dir[a], fd);
            let inv = fx(ray.inv[a], fi);
            let sat = ray.inv_saturated[a];
            let (l1, u1) = self.interval(l, o, d, inv, sat, &mut k);
            let (l2, u2) = self.interval(h, o, d, inv, sat, &mut k);
            near = near.max(l1.min(l2));
            far = far.min(u1.max(u2));
        }
        (near <= far && far >= self.t_min.raw && near <= self.t_max.raw).then(|| {
            Fx {
                raw: near,
                frac: sr.frac,
            }
            .to_host()
        })
    }

    /// The raw `slab` interval `[t⁻, t⁺]` holding the exact depth `(bound − o)/d` (the
    /// module docs).
    fn interval(
        &self,
        bound: Fx,
        o: Fx,
        d: Fx,
        inv: Fx,
        inv_saturated: bool,
        k: &mut Ctx,
    ) -> (i128, i128) {
        let order = cmp(bound, o);
        if order == Ordering::Equal {
            return (0, 0);
        }
        let positive = (order == Ordering::Greater) == (d.raw > 0);
        let sr = self.r(Signal::Slab);
        let (lowest, highest) = (sr.min(), sr.max());
        let t = reg(
            addsub(mul(bound, inv), mul(o, inv), true, Signal::Slab, k),
            sr,
            k,
        )
        .raw;
        // The exact difference (both at most 64 bits: no count).
        let mut scratch = SignalCounters::default();
        let diff = addsub(bound, o, true, Signal::Slab, &mut Ctx { c: &mut scratch });
        let e = i64::from(sr.frac) - i64::from(inv.frac) - i64::from(diff.frac);
        let mag = diff.raw.unsigned_abs();
        let m = if e >= 0 {
            let m = mag.checked_shl(e as u32).filter(|v| v >> e == mag);
            m.map_or(i128::MAX, |v| i128::try_from(v).unwrap_or(i128::MAX))
        } else {
            let sh = (-e) as u32;
            let m = if sh >= 127 {
                u128::from(mag != 0)
            } else {
                (mag + (1u128 << sh) - 1) >> sh
            };
            i128::try_from(m).unwrap_or(i128::MAX)
        };
        let (l, u) = if positive {
            (
                t,
                if inv_saturated {
                    highest
                } else {
                    t.saturating_add(m)
                },
            )
        } else {
            (
                if inv_saturated {
                    lowest
                } else {
                    t.saturating_sub(m)
                },
                t,
            )
        };
        (l.clamp(lowest, highest), u.clamp(lowest, highest))
    }
}

/// `x` rounded onto the grid of `frac` fraction bits toward +∞ (`up`) or −∞, as
/// [`crate::datapath::bounds::round_to_format`] rounds to a fixed format.
fn grid(x: f64, frac: u32, up: bool) -> f64 {
    if !x.is_finite() {
        return x;
    }
    let res = (2f64).powi(-(frac as i32));
    let q = x / res;
    (if up { q.ceil() } else { q.floor() }) * res
}
