//! Which hits count ([`Bounds`]): the depth range and the plane's parallel tolerance, in host
//! units.

use crate::arith::format::Format;

/// Which hits count, in host units: `t` in `[t_min, t_max]`; planes with `|N·D| <
/// parallel_tolerance` miss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Least accepted depth (0 by default; a shadow ray from a surface uses a small epsilon).
    pub t_min: f64,
    /// Greatest accepted depth (`+inf` by default; fixed formats saturate it to their maximum).
    pub t_max: f64,
    /// `|N·D|` below this is parallel.
    pub parallel_tolerance: f64,
}

impl Bounds {
    /// The defaults for `format`: `t` in `[0, +inf]`, parallel tolerance `1e-12` (f64), `1e-6`
    /// (f32), `4·2^-F` (fixed `qI.F`: four units of the last place, above the rounding error
    /// of a dot product of two rounded unit vectors).
    pub fn for_format(format: Format) -> Bounds {
        let parallel_tolerance = match format {
            Format::F64 => 1e-12,
            Format::F32 => 1e-6,
            Format::Fixed(ff) => 4.0 * ff.resolution(),
        };
        Bounds {
            t_min: 0.0,
            t_max: f64::INFINITY,
            parallel_tolerance,
        }
    }
}
