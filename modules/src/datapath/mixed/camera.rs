//! The camera unit with a format per signal group: the steps of
//! [`crate::datapath::camera`], the camera's `location` in `origin`, its `direction`,
//! `right` and `up` in `camera`, the image size and pixel counters in `pixel`, the offsets
//! in `offset`, `v` in `view`, `√(v·v)` in `length`, its reciprocal in `inv_length`, the
//! ray's direction in `dir`. The constants ½ and 1 are exact (no register). With one format
//! everywhere these are the uniform unit's rays (test `uniform_camera_is_the_uniform_camera`).

use crate::arith::signals::Signal;
use crate::datapath::camera::RowOffset;
use crate::geom::Camera;

use super::emulation::{addsub, div, dot_wide, from_host, fx, fx3, load3, mul, reg, sqrt, stored};
use super::emulation::{Ctx, Fx};
use super::{MixedDatapath, MixedRay, SignalCounters};

/// The camera in the camera unit's registers (per signal group).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MixedCamera {
    pub(crate) location: [i64; 3],
    pub(crate) direction: [i64; 3],
    pub(crate) right: [i64; 3],
    pub(crate) up: [i64; 3],
    pub(crate) width: i64,
    pub(crate) height: i64,
}

const HALF: Fx = Fx { raw: 1, frac: 1 };
const ONE: Fx = Fx { raw: 1, frac: 0 };

impl MixedDatapath {
    /// The fraction bits of `origin`, `camera` and `pixel`.
    pub(crate) fn camera_fracs(&self) -> [u8; 3] {
        [Signal::Origin, Signal::Camera, Signal::Pixel].map(|s| self.r(s).frac as u8)
    }

    /// Converts the camera message (each value as a shape's).
    pub fn load_camera(&self, cam: &Camera, c: &mut SignalCounters) -> MixedCamera {
        let mut k = Ctx { c };
        let (o, v, p) = (
            self.r(Signal::Origin),
            self.r(Signal::Camera),
            self.r(Signal::Pixel),
        );
        MixedCamera {
            location: load3(cam.location, o, &mut k),
            direction: load3(cam.direction, v, &mut k),
            right: load3(cam.right, v, &mut k),
            up: load3(cam.up, v, &mut k),
            width: stored(from_host(f64::from(cam.width), p, &mut k)),
            height: stored(from_host(f64::from(cam.height), p, &mut k)),
        }
    }

    /// Row `j`'s offset `y0 = (h − (j + ½)) / h − ½` (in `offset`).
    pub fn camera_row(&self, cam: &MixedCamera, j: u32, c: &mut SignalCounters) -> RowOffset {
        let mut k = Ctx { c };
        let (pr, or) = (self.r(Signal::Pixel), self.r(Signal::Offset));
        let h = fx(cam.height, pr.frac as u8);
        let jj = from_host(f64::from(j) + 0.5, pr, &mut k);
        let row = reg(addsub(h, jj, true, Signal::Pixel, &mut k), pr, &mut k);
        let q = div(row, h, or, &mut k);
        RowOffset(stored(reg(
            addsub(q, HALF, true, Signal::Offset, &mut k),
            or,
            &mut k,
        )) as u64)
    }

    /// The primary ray of column `i` in the row of offset `y0`.
    pub fn camera_ray(
        &self,
        cam: &MixedCamera,
        y0: RowOffset,
        i: u32,
        c: &mut SignalCounters,
    ) -> MixedRay {
        use Signal as G;
        let mut k = Ctx { c };
        let (pr, or, cr) = (self.r(G::Pixel), self.r(G::Offset), self.r(G::Camera));
        let w = fx(cam.width, pr.frac as u8);
        let ii = from_host(f64::from(i) + 0.5, pr, &mut k);
        let x0 = div(ii, w, or, &mut k);
        let x0 = reg(addsub(x0, HALF, true, G::Offset, &mut k), or, &mut k);
        let y0 = fx(y0.0 as i64, or.frac as u8);
        let (d, r, u) = (
            fx3(cam.direction, cr.frac as u8),
            fx3(cam.right, cr.frac as u8),
            fx3(cam.up, cr.frac as u8),
        );
        let vr = self.r(G::View);
        let v: [Fx; 3] = std::array::from_fn(|a| {
            let s = addsub(d[a], mul(x0, r[a]), false, G::View, &mut k);
            reg(addsub(s, mul(y0, u[a]), false, G::View, &mut k), vr, &mut k)
        });
        let len = sqrt(dot_wide(v, v, G::Length, &mut k), self.r(G::Length), &mut k);
        let q = div(ONE, len, self.r(G::InvLength), &mut k);
        let dr = self.r(G::Dir);
        let dir = v.map(|x| stored(reg(mul(x, q), dr, &mut k)));
        MixedRay::from_words(
            cam.location.map(|x| x as u64),
            dir.map(|x| x as u64),
            [self.r(G::Origin).frac as u8, dr.frac as u8],
        )
    }
}
