//! The camera unit's datapath: primary rays generated in the format (the seed's section 6).
//!
//! The host sends the camera once ([`Datapath::load_camera`]: every vector and the image's
//! width and height converted to the format, as a shape is); the unit then builds each ray of
//! a row by the host's own formula (POV-Ray 3.7's perspective camera), every step a counted
//! operation of the format:
//!
//! | step | what | unit |
//! |---|---|---|
//! | row | `y0 = (h − (j + ½)) / h − ½` (once per row) | divider |
//! | pixel | `x0 = (i + ½) / w − ½` | divider |
//! | direction | `v = direction + x0·right + y0·up` per component (`1·d + x0·r + y0·u`, truncated once) | dot product |
//! | length | `v·v` (*wide*), `len = √(v·v)` | dot product, square root |
//! | normalise | `q = 1 / len`, `D = v·q` per component (truncated) | divider, scale |
//!
//! The origin is `location`. The pixel counters `i + ½`, `j + ½` enter the format exactly
//! (a format too narrow for the image size counts the overflow, as any conversion does). In
//! `f64` every step is the host's own IEEE operation in the host's order (glam's
//! `normalize` is `v · (1 / √(v·v))`), so the rays are bit-identical to the host's.
//!
//! A per-signal datapath ([`Datapath::per_signal`]) generates the rays with a format per
//! signal group (`camera`, `pixel`, `offset`, `view`, `length`, `inv_length`; the rays in
//! `origin` and `dir`), as [`crate::datapath::mixed`] emulates its registers.
//!
//! ```
//! use glam::DVec3;
//! use modules::datapath::{Counters, Datapath};
//! use modules::geom::{Camera, Ray};
//! use modules::Algorithm;
//!
//! let cam = Camera { location: DVec3::new(0.0, 1.0, -5.0), direction: DVec3::Z,
//!     right: DVec3::new(1.33, 0.0, 0.0), up: DVec3::Y, width: 4, height: 2 };
//! let dp = Datapath::new(modules::format::Format::F64, Algorithm::Robust);
//! let mut c = Counters::default();
//! let cam_dp = dp.load_camera(&cam, &mut c);
//! let y0 = dp.camera_row(&cam_dp, 0, &mut c);
//! let ray = dp.camera_ray(&cam_dp, y0, 1, &mut c).to_host();
//! let x0 = (1.0 + 0.5) / 4.0 - 0.5;
//! let y0 = ((2.0 - 1.0) - (0.0 - 0.5)) / 2.0 - 0.5;
//! assert_eq!(ray, Ray::new(cam.location, cam.direction + x0 * cam.right + y0 * cam.up));
//! assert!(!c.any());
//! ```

use crate::arith::counters::Counters;
use crate::arith::scalar::{with_scalar, Scalar};
use crate::geom::Camera;

use super::intersect::Datapath;
use super::mixed::camera::MixedCamera;
use super::mixed::SignalCounters;
use super::registers::{vec_of, words, DpRay};

/// The camera as the camera unit holds it (raw words of the format).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DpCamera {
    pub(crate) format: crate::arith::format::Format,
    pub(crate) location: [u64; 3],
    pub(crate) direction: [u64; 3],
    pub(crate) right: [u64; 3],
    pub(crate) up: [u64; 3],
    pub(crate) width_word: u64,
    pub(crate) height_word: u64,
    /// The pixel counters' limits.
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// Loaded by a per-signal datapath: the fraction bits of `origin` (the location),
    /// `camera` (the vectors) and `pixel` (width and height); the words hold the groups'
    /// values ([`crate::datapath::mixed`]).
    pub(crate) signal_fracs: Option<[u8; 3]>,
}

impl DpCamera {
    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
}

/// A row's offset `y0` (a word of the format), computed once per row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RowOffset(pub(crate) u64);

impl Datapath {
    /// Convert the camera message (every value rounded to nearest, out-of-range values
    /// counted and saturated, NaN counted as invalid).
    pub fn load_camera(&self, cam: &Camera, c: &mut Counters) -> DpCamera {
        if let Some(m) = self.mixed() {
            let mut sc = SignalCounters::default();
            let r = m.load_camera(cam, &mut sc);
            *c += sc.total();
            let w = |v: [i64; 3]| v.map(|x| x as u64);
            return DpCamera {
                format: self.format(),
                location: w(r.location),
                direction: w(r.direction),
                right: w(r.right),
                up: w(r.up),
                width_word: r.width as u64,
                height_word: r.height as u64,
                width: cam.width,
                height: cam.height,
                signal_fracs: Some(m.camera_fracs()),
            };
        }
        with_scalar!(self.format(), S => DpCamera {
            format: self.format(),
            location: words::<S>(cam.location, c),
            direction: words::<S>(cam.direction, c),
            right: words::<S>(cam.right, c),
            up: words::<S>(cam.up, c),
            width_word: S::from_host(f64::from(cam.width), c).to_word(),
            height_word: S::from_host(f64::from(cam.height), c).to_word(),
            width: cam.width,
            height: cam.height,
            signal_fracs: None,
        })
    }

    /// Row `j`'s offset `y0 = (h − (j + ½)) / h − ½`.
    pub fn camera_row(&self, cam: &DpCamera, j: u32, c: &mut Counters) -> RowOffset {
        if let Some(m) = self.mixed() {
            let mut sc = SignalCounters::default();
            let y0 = m.camera_row(&regs_of(cam), j, &mut sc);
            *c += sc.total();
            return y0;
        }
        with_scalar!(self.format(), S => {
            let h = S::from_word(cam.height_word);
            let half = S::from_host(0.5, c);
            let row = h.sub(S::from_host(f64::from(j) + 0.5, c), c);
            RowOffset(row.div(h, c).sub(half, c).to_word())
        })
    }

    /// The primary ray of column `i` in the row of offset `y0`, in the datapath's format.
    pub fn camera_ray(&self, cam: &DpCamera, y0: RowOffset, i: u32, c: &mut Counters) -> DpRay {
        if let Some(m) = self.mixed() {
            let mut sc = SignalCounters::default();
            let r = m.camera_ray(&regs_of(cam), y0, i, &mut sc);
            *c += sc.total();
            let (origin, dir, fracs) = r.to_words();
            return DpRay {
                format: self.format(),
                origin,
                dir,
                signal_fracs: Some(fracs),
            };
        }
        with_scalar!(self.format(), S => camera_ray_as::<S>(cam, y0, i, c))
    }
}

/// A per-signal camera's registers from its words.
fn regs_of(cam: &DpCamera) -> MixedCamera {
    let i = |v: [u64; 3]| v.map(|x| x as i64);
    MixedCamera {
        location: i(cam.location),
        direction: i(cam.direction),
        right: i(cam.right),
        up: i(cam.up),
        width: cam.width_word as i64,
        height: cam.height_word as i64,
    }
}

fn camera_ray_as<S: Scalar>(cam: &DpCamera, y0: RowOffset, i: u32, c: &mut Counters) -> DpRay {
    let w = S::from_word(cam.width_word);
    let half = S::from_host(0.5, c);
    let one = S::from_host(1.0, c);
    let x0 = S::from_host(f64::from(i) + 0.5, c).div(w, c).sub(half, c);
    let y0 = S::from_word(y0.0);
    let (d, r, u) = (
        vec_of::<S>(cam.direction),
        vec_of::<S>(cam.right),
        vec_of::<S>(cam.up),
    );
    let v: [S; 3] = std::array::from_fn(|k| {
        let a = S::wide_add(d[k].widen(), x0.mul_wide(r[k], c), c);
        S::narrow(S::wide_add(a, y0.mul_wide(u[k], c), c), c)
    });
    let vv = S::wide_add(
        S::wide_add(v[0].mul_wide(v[0], c), v[1].mul_wide(v[1], c), c),
        v[2].mul_wide(v[2], c),
        c,
    );
    let len = S::sqrt_wide(vv, c);
    let q = one.div(len, c);
    let dir: [S; 3] = std::array::from_fn(|k| v[k].mul(q, c));
    DpRay {
        format: cam.format,
        origin: cam.location,
        dir: dir.map(S::to_word),
        signal_fracs: None,
    }
}
