//! Number formats of the datapath, chosen at run time by name, and the `auto` rule.
//!
//! | name | storage | range | resolution |
//! |---|---|---|---|
//! | `f64` | IEEE 754 binary64 | ±1.8e308 | 53-bit significand |
//! | `f32` | IEEE 754 binary32 | ±3.4e38 | 24-bit significand |
//! | `qI.F` | two's complement, `I + F` bits (`I` includes the sign) | `[-2^(I-1), 2^(I-1))` | `2^-F` |
//!
//! Fixed formats are the `fixed` crate's `FixedI32<UF>` (`I + F = 32`) and `FixedI64<UF>`
//! (`I + F = 64`); see [`FixedFormat::ALL`] for the list.
//!
//! # The `auto` rule
//! [`auto_format`] picks the narrowest fixed format that holds the scene and the intermediate
//! values of the chosen algorithm, with guard bits:
//!
//! 1. `R` = the largest of: `|centre coordinate| + radius` over spheres, `|distance|` over planes,
//!    `|vertex coordinate|` over triangles, and the bound on `|ray origin coordinate|` (at
//!    least 1).
//! 2. The largest intermediate the algorithm keeps in a `W`-bit register (see
//!    [`crate::datapath`]): `textbook` stores `c = m·m − r²` and `b²`, up to
//!    `V = 12·R²` (`|m| ≤ 2√3·R`); `robust` stores only lengths (`m`, `b`, `m − b·D`,
//!    `q = −b ∓ √Δ`, `t`), up to `V = 4.5·R` (`|q| ≤ |m| + r < 4.5·R`), because it keeps
//!    `r² − |m − b·D|²` and `c` in the wide accumulator. Planes add nothing squared; a plane
//!    depth beyond the format's range (a ray nearly parallel to it) overflows the divider, is
//!    counted and misses. Triangles: `textbook` (POV-Ray's) keeps lengths (a unit normal, the
//!    plane's distance, depths and projected differences) in `W` bits; `robust`
//!    (watertight) keeps its edge functions and determinant, areas of the sheared triangle,
//!    in `W` bits: up to `V = 96·R²` (`|sheared coordinate| ≤ 4·R`, three edges of two
//!    products), whichever algorithm's sphere rule is larger.
//! 3. Integer bits `I = 1 (sign) + ceil(log2 V) + 2 (guard)`, at least 2.
//! 4. The first format of [`FixedFormat::ALL`] (32-bit formats first, then most fractional bits
//!    first) with at least `I` integer bits and at least 8 fractional bits; else an error.
//!
//! ```
//! use modules::format::{auto_format, Format, FormatChoice};
//! use modules::geom::Shape;
//! use modules::Algorithm;
//! use glam::DVec3;
//!
//! let f: FormatChoice = "q16.16".parse().unwrap();
//! assert_eq!(f.to_string(), "q16.16");
//! let scene = [Shape::Sphere { center: DVec3::new(0.0, 1.0, 5.0), radius: 1.0 }];
//! // R = max(1 + 5, 10) = 10. Textbook: 12·R² = 1200 < 2^11, I = 1 + 11 + 2 = 14 -> q16.16.
//! assert_eq!(auto_format(&scene, 10.0, Algorithm::Textbook).unwrap().to_string(), "q16.16");
//! // Robust: 4.5·R = 45 < 2^6, I = 9 -> q12.20, four more fractional bits.
//! assert_eq!(auto_format(&scene, 10.0, Algorithm::Robust).unwrap(), "q12.20".parse::<Format>().unwrap());
//! ```

use super::signals::{SignalFormats, TunedFormat};
use std::fmt;
use std::str::FromStr;

use crate::algorithm::Algorithm;
use crate::geom::Shape;

/// A datapath number format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// IEEE binary64.
    F64,
    /// IEEE binary32.
    F32,
    /// Two's complement fixed point.
    Fixed(FixedFormat),
}

/// The fixed formats this crate instantiates (one monomorphised datapath each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum FixedKind {
    Q24_8,
    Q20_12,
    Q16_16,
    Q12_20,
    Q8_24,
    Q48_16,
    Q44_20,
    Q40_24,
    Q36_28,
    Q32_32,
    Q28_36,
    Q24_40,
    Q20_44,
    Q16_48,
}

impl FixedKind {
    const fn bits(self) -> (u32, u32) {
        match self {
            FixedKind::Q24_8 => (24, 8),
            FixedKind::Q20_12 => (20, 12),
            FixedKind::Q16_16 => (16, 16),
            FixedKind::Q12_20 => (12, 20),
            FixedKind::Q8_24 => (8, 24),
            FixedKind::Q48_16 => (48, 16),
            FixedKind::Q44_20 => (44, 20),
            FixedKind::Q40_24 => (40, 24),
            FixedKind::Q36_28 => (36, 28),
            FixedKind::Q32_32 => (32, 32),
            FixedKind::Q28_36 => (28, 36),
            FixedKind::Q24_40 => (24, 40),
            FixedKind::Q20_44 => (20, 44),
            FixedKind::Q16_48 => (16, 48),
        }
    }
}

/// A fixed-point format `qI.F`: `int_bits` (including the sign) plus `frac_bits`.
///
/// Only the formats of [`FixedFormat::ALL`] exist (each is a monomorphised datapath), so a
/// `FixedFormat` value is always supported: build one with [`FixedFormat::new`] or by parsing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FixedFormat {
    pub(crate) kind: FixedKind,
}

impl FixedFormat {
    /// `q16.16` (`FixedI32<U16>`).
    pub const Q16_16: FixedFormat = FixedFormat {
        kind: FixedKind::Q16_16,
    };
    /// `q24.8` (`FixedI32<U8>`).
    pub const Q24_8: FixedFormat = FixedFormat {
        kind: FixedKind::Q24_8,
    };
    /// `q8.24` (`FixedI32<U24>`).
    pub const Q8_24: FixedFormat = FixedFormat {
        kind: FixedKind::Q8_24,
    };
    /// `q32.32` (`FixedI64<U32>`).
    pub const Q32_32: FixedFormat = FixedFormat {
        kind: FixedKind::Q32_32,
    };

    /// Every supported fixed format, in `auto`'s order of preference: 32-bit formats before
    /// 64-bit ones, and within a width the most fractional bits first.
    pub const ALL: [FixedFormat; 14] = [
        FixedFormat {
            kind: FixedKind::Q8_24,
        },
        FixedFormat {
            kind: FixedKind::Q12_20,
        },
        FixedFormat {
            kind: FixedKind::Q16_16,
        },
        FixedFormat {
            kind: FixedKind::Q20_12,
        },
        FixedFormat {
            kind: FixedKind::Q24_8,
        },
        FixedFormat {
            kind: FixedKind::Q16_48,
        },
        FixedFormat {
            kind: FixedKind::Q20_44,
        },
        FixedFormat {
            kind: FixedKind::Q24_40,
        },
        FixedFormat {
            kind: FixedKind::Q28_36,
        },
        FixedFormat {
            kind: FixedKind::Q32_32,
        },
        FixedFormat {
            kind: FixedKind::Q36_28,
        },
        FixedFormat {
            kind: FixedKind::Q40_24,
        },
        FixedFormat {
            kind: FixedKind::Q44_20,
        },
        FixedFormat {
            kind: FixedKind::Q48_16,
        },
    ];

    /// The format `q{int_bits}.{frac_bits}`, if supported.
    pub fn new(int_bits: u32, frac_bits: u32) -> Result<FixedFormat, FormatError> {
        FixedFormat::ALL
            .iter()
            .copied()
            .find(|f| f.int_bits() == int_bits && f.frac_bits() == frac_bits)
            .ok_or(FormatError::UnsupportedFixed {
                int_bits,
                frac_bits,
            })
    }

    /// Integer bits, sign included.
    pub const fn int_bits(self) -> u32 {
        self.kind.bits().0
    }

    /// Fractional bits.
    pub const fn frac_bits(self) -> u32 {
        self.kind.bits().1
    }

    /// Register width `W = int_bits + frac_bits` (32 or 64).
    pub const fn total_bits(self) -> u32 {
        self.int_bits() + self.frac_bits()
    }

    /// Largest representable value, `2^(I-1) − 2^-F`.
    pub fn max_value(self) -> f64 {
        (2f64).powi(self.int_bits() as i32 - 1) - self.resolution()
    }

    /// One unit in the last place, `2^-F`.
    pub fn resolution(self) -> f64 {
        (2f64).powi(-(self.frac_bits() as i32))
    }
}

impl fmt::Display for FixedFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "q{}.{}", self.int_bits(), self.frac_bits())
    }
}

impl Format {
    /// Register width in bits.
    pub fn total_bits(self) -> u32 {
        match self {
            Format::F64 => 64,
            Format::F32 => 32,
            Format::Fixed(ff) => ff.total_bits(),
        }
    }

    /// Every format the datapath supports: `f64`, `f32`, then [`FixedFormat::ALL`].
    pub fn all() -> impl Iterator<Item = Format> {
        [Format::F64, Format::F32]
            .into_iter()
            .chain(FixedFormat::ALL.iter().copied().map(Format::Fixed))
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Format::F64 => f.write_str("f64"),
            Format::F32 => f.write_str("f32"),
            Format::Fixed(ff) => ff.fmt(f),
        }
    }
}

/// A format name that did not parse, or an `auto` choice that found no format.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FormatError {
    /// Not `f64`, `f32`, `qI.F` or `auto`.
    #[error("unknown format `{0}` (expected one of: {list})", list = supported_list())]
    Unknown(String),
    /// A `qI.F` this crate does not instantiate.
    #[error("unsupported fixed format q{int_bits}.{frac_bits} (supported: {list})", list = supported_list())]
    UnsupportedFixed {
        /// Requested integer bits.
        int_bits: u32,
        /// Requested fractional bits.
        frac_bits: u32,
    },
    /// `auto` needs more integer bits than the widest format has.
    #[error(
        "auto: coordinate range {range} needs {int_bits_needed} integer bits, more than q48.16 has"
    )]
    NoFormatFits {
        /// Integer bits the rule asked for.
        int_bits_needed: u32,
        /// Coordinate range `R` the rule measured.
        range: f64,
    },
    /// The scene or ray bound holds a NaN or infinity.
    #[error("auto: scene holds a NaN or infinite coordinate")]
    NonFinite,
}

fn supported_list() -> String {
    let mut s = String::from("f64, f32");
    for ff in FixedFormat::ALL {
        s.push_str(", ");
        s.push_str(&ff.to_string());
    }
    s.push_str(", auto");
    s
}

impl FromStr for Format {
    type Err = FormatError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        match t.to_ascii_lowercase().as_str() {
            "f64" => return Ok(Format::F64),
            "f32" => return Ok(Format::F32),
            _ => {}
        }
        let unknown = || FormatError::Unknown(s.to_string());
        let rest = t.strip_prefix(['q', 'Q']).ok_or_else(unknown)?;
        let (i, f) = rest.split_once('.').ok_or_else(unknown)?;
        let i: u32 = i.parse().map_err(|_| unknown())?;
        let f: u32 = f.parse().map_err(|_| unknown())?;
        FixedFormat::new(i, f).map(Format::Fixed)
    }
}

/// A format as a library user names it: a format, a format per signal group, or `auto`
/// (resolved per scene by the range rule [`auto_format`]; the CLI's `--format auto` is the
/// measured search of `rtaccel tune` instead, which resolves to one of the other two).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FormatChoice {
    /// A named format.
    Exact(Format),
    /// A fixed-point format per signal group (a `tuned.toml`).
    Signals(SignalFormats),
    /// Chosen from the scene by [`auto_format`].
    Auto,
}

impl FormatChoice {
    /// The format to use for `shapes` (rays' origins bounded by `rays_bound`): one format, or
    /// a format per group (per-group formats that are all one supported format are that format).
    pub fn resolve(
        self,
        shapes: &[Shape],
        rays_bound: f64,
        algorithm: Algorithm,
    ) -> Result<TunedFormat, FormatError> {
        match self {
            FormatChoice::Exact(f) => Ok(TunedFormat::Uniform(f)),
            FormatChoice::Signals(s) => Ok(match s.as_uniform() {
                Some(u) => TunedFormat::Uniform(Format::Fixed(u)),
                None => TunedFormat::Signals(s),
            }),
            FormatChoice::Auto => {
                auto_format(shapes, rays_bound, algorithm).map(TunedFormat::Uniform)
            }
        }
    }
}

impl From<TunedFormat> for FormatChoice {
    fn from(t: TunedFormat) -> FormatChoice {
        match t {
            TunedFormat::Uniform(f) => FormatChoice::Exact(f),
            TunedFormat::Signals(s) => FormatChoice::Signals(s),
        }
    }
}

impl fmt::Display for FormatChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FormatChoice::Exact(x) => x.fmt(f),
            FormatChoice::Signals(s) => TunedFormat::Signals(*s).fmt(f),
            FormatChoice::Auto => f.write_str("auto"),
        }
    }
}

impl FromStr for FormatChoice {
    type Err = FormatError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.trim().eq_ignore_ascii_case("auto") {
            Ok(FormatChoice::Auto)
        } else {
            s.parse().map(FormatChoice::Exact)
        }
    }
}

/// The coordinate range `R` of the `auto` rule (step 1 of the module docs).
pub fn coordinate_range(shapes: &[Shape], rays_bound: f64) -> Result<f64, FormatError> {
    if rays_bound.is_nan() {
        return Err(FormatError::NonFinite);
    }
    let mut r = rays_bound.abs().max(1.0);
    for s in shapes {
        let e = match *s {
            Shape::Sphere { center, radius } => center.abs().max_element() + radius.abs(),
            Shape::Plane { distance, .. } => distance.abs(),
            Shape::Triangle { p1, p2, p3 } => p1.abs().max(p2.abs()).max(p3.abs()).max_element(),
        };
        if !e.is_finite() {
            return Err(FormatError::NonFinite);
        }
        r = r.max(e);
    }
    if r.is_finite() {
        Ok(r)
    } else {
        Err(FormatError::NonFinite)
    }
}

/// Integer bits (sign included) the `auto` rule asks for (steps 2 and 3 of the module docs).
pub fn int_bits_needed(range: f64, algorithm: Algorithm) -> u32 {
    let v = match algorithm {
        Algorithm::Textbook => 12.0 * range * range,
        Algorithm::Robust => 4.5 * range,
    };
    let log2 = v.log2().ceil().max(0.0) as u32;
    (1 + log2 + 2).max(2)
}

/// [`int_bits_needed`] for a scene with triangles (step 2 of the module docs): `robust`'s
/// edge functions and determinant are squares in `W` bits (up to `V = 96·R²`), `textbook`'s
/// triangle keeps lengths only (within its sphere's `12·R²`).
pub fn int_bits_needed_with_triangles(range: f64, algorithm: Algorithm) -> u32 {
    let base = int_bits_needed(range, algorithm);
    match algorithm {
        Algorithm::Textbook => base,
        Algorithm::Robust => {
            let log2 = (96.0 * range * range).log2().ceil().max(0.0) as u32;
            base.max((1 + log2 + 2).max(2))
        }
    }
}

/// The narrowest fixed format for a scene; see the module docs for the rule.
pub fn auto_format(
    shapes: &[Shape],
    rays_bound: f64,
    algorithm: Algorithm,
) -> Result<Format, FormatError> {
    let range = coordinate_range(shapes, rays_bound)?;
    let triangles = shapes.iter().any(|s| matches!(s, Shape::Triangle { .. }));
    let need = if triangles {
        int_bits_needed_with_triangles(range, algorithm)
    } else {
        int_bits_needed(range, algorithm)
    };
    FixedFormat::ALL
        .iter()
        .copied()
        .find(|f| f.int_bits() >= need && f.frac_bits() >= 8)
        .map(Format::Fixed)
        .ok_or(FormatError::NoFormatFits {
            int_bits_needed: need,
            range,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for f in Format::all() {
            let s = f.to_string();
            assert_eq!(s.parse::<Format>().unwrap(), f, "{s}");
            assert_eq!(s.parse::<FormatChoice>().unwrap(), FormatChoice::Exact(f));
        }
        assert_eq!("auto".parse::<FormatChoice>().unwrap(), FormatChoice::Auto);
        assert_eq!(FormatChoice::Auto.to_string(), "auto");
    }

    #[test]
    fn bad_names_are_errors() {
        assert!(matches!(
            "q7.9".parse::<Format>(),
            Err(FormatError::UnsupportedFixed { .. })
        ));
        assert!(matches!(
            "f16".parse::<Format>(),
            Err(FormatError::Unknown(_))
        ));
        assert!(matches!(
            "q16".parse::<Format>(),
            Err(FormatError::Unknown(_))
        ));
        assert!("auto".parse::<Format>().is_err());
        let msg = "q7.9".parse::<Format>().unwrap_err().to_string();
        assert!(msg.contains("q16.16") && msg.contains("q7.9"), "{msg}");
    }

    #[test]
    fn widths_and_ranges() {
        for ff in FixedFormat::ALL {
            assert!(ff.total_bits() == 32 || ff.total_bits() == 64);
        }
        assert_eq!(FixedFormat::Q16_16.max_value(), 32768.0 - 1.0 / 65536.0);
        assert_eq!(FixedFormat::Q24_8.resolution(), 1.0 / 256.0);
    }

    #[test]
    fn auto_grows_with_range() {
        use glam::DVec3;
        let at = |d: f64| {
            [Shape::Sphere {
                center: DVec3::new(0.0, 0.0, d),
                radius: 1.0,
            }]
        };
        let t = |d: f64, a| auto_format(&at(d), 0.0, a).unwrap().to_string();
        // R = 101: 12·R² = 122412 < 2^17 -> I = 20.
        assert_eq!(t(100.0, Algorithm::Textbook), "q20.12");
        // R = 101: 4.5·R = 454.5 < 2^9 -> I = 12.
        assert_eq!(t(100.0, Algorithm::Robust), "q12.20");
        assert_eq!(t(1e4, Algorithm::Textbook), "q36.28");
        assert_eq!(t(1e4, Algorithm::Robust), "q20.12");
        assert!(matches!(
            auto_format(&at(1e12), 0.0, Algorithm::Textbook),
            Err(FormatError::NoFormatFits { .. })
        ));
        assert_eq!(
            auto_format(&at(f64::NAN), 0.0, Algorithm::Robust),
            Err(FormatError::NonFinite)
        );
    }
}
