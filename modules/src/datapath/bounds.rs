//! Which hits count ([`Bounds`]): the depth range and the plane's parallel tolerance, in host
//! units, and how they become format values.
//!
//! # Depth tolerance
//! POV-Ray 3.7 counts a sphere root only beyond `DEPTH_TOLERANCE = 1.0e-6` (`spheres.cpp`,
//! `Sphere::All_Intersections`: `Depth > DEPTH_TOLERANCE`) and a plane depth from it on
//! (`planes.cpp`, `Plane::Intersect`: `Depth >= DEPTH_TOLERANCE`), in scene units.
//! [`Bounds::for_format`] takes that value as `t_min` ([`DEPTH_TOLERANCE`]); a host may set
//! another (a shadow ray from a surface uses a larger one).
//!
//! # Rounding to the format
//! A bound becomes a format value rounded so that the format's comparison accepts exactly
//! the format values the host comparison accepts: the sphere's exclusive `t > t_min` against
//! `t_min` rounded down (toward −∞), the plane's inclusive `t >= t_min` against `t_min`
//! rounded up (toward +∞), `t <= t_max` against `t_max` rounded down; a bound beyond the
//! format saturates (so `t_max = +inf` is the format's maximum). In `q16.16`, `1e-6` rounds
//! down to 0 and up to `2^-16`: both accept exactly the positive depths.

use crate::arith::format::Format;

/// POV-Ray 3.7's `DEPTH_TOLERANCE` (`spheres.cpp`, `planes.cpp`), scene units.
pub const DEPTH_TOLERANCE: f64 = 1.0e-6;

/// Which hits count, in host units: a sphere root in `(t_min, t_max]`, a plane depth in
/// `[t_min, t_max]`; planes with `|N·D| < parallel_tolerance` miss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Least depth ([`DEPTH_TOLERANCE`] by default): exclusive for spheres, inclusive for
    /// planes (POV-Ray 3.7's rules).
    pub t_min: f64,
    /// Greatest accepted depth (`+inf` by default; fixed formats saturate it to their maximum).
    pub t_max: f64,
    /// `|N·D|` below this is parallel.
    pub parallel_tolerance: f64,
}

impl Bounds {
    /// The defaults for `format`: `t_min` = [`DEPTH_TOLERANCE`], `t_max = +inf`, parallel
    /// tolerance `1e-12` (f64), `1e-6` (f32), `4·2^-F` (fixed `qI.F`: four units of the last
    /// place, above the rounding error of a dot product of two rounded unit vectors).
    pub fn for_format(format: Format) -> Bounds {
        let parallel_tolerance = match format {
            Format::F64 => 1e-12,
            Format::F32 => 1e-6,
            Format::Fixed(ff) => 4.0 * ff.resolution(),
        };
        Bounds {
            t_min: DEPTH_TOLERANCE,
            t_max: f64::INFINITY,
            parallel_tolerance,
        }
    }
}

/// `x` rounded to a value of `format` toward +∞ (`up`) or −∞, as an `f64` (exact); NaN and
/// infinities pass through, values beyond the format saturate when converted.
///
/// ```
/// use modules::datapath::bounds::round_to_format;
/// let q = "q16.16".parse().unwrap();
/// assert_eq!(round_to_format(q, 1e-6, false), 0.0);
/// assert_eq!(round_to_format(q, 1e-6, true), 2f64.powi(-16));
/// let f = "f32".parse().unwrap();
/// assert!(round_to_format(f, 1e-6, false) < 1e-6 && 1e-6 < round_to_format(f, 1e-6, true));
/// ```
pub fn round_to_format(format: Format, x: f64, up: bool) -> f64 {
    if !x.is_finite() {
        return x;
    }
    match format {
        Format::F64 => x,
        Format::F32 => {
            let y = x as f32;
            let yd = f64::from(y);
            if (up && yd < x) || (!up && yd > x) {
                f64::from(next_f32(y, up))
            } else {
                yd
            }
        }
        Format::Fixed(ff) => {
            let q = x / ff.resolution();
            (if up { q.ceil() } else { q.floor() }) * ff.resolution()
        }
    }
}

/// The neighbouring `f32` above (`up`) or below `y` (finite `y`).
fn next_f32(y: f32, up: bool) -> f32 {
    if y == 0.0 {
        let tiny = f32::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let b = y.to_bits();
    // Away from zero is one more in the magnitude bits.
    let away = (y > 0.0) == up;
    f32::from_bits(if away { b + 1 } else { b - 1 })
}
