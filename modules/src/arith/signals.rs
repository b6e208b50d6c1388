//! The datapath's signal groups, a fixed-point word length per group ([`SignalFormats`]),
//! and the `tuned.toml` file that names them ([`TunedFormat`], [`parse_tuned`]).
//!
//! # Signal groups
//! Each group is a register (or a set of registers of one meaning) of the intersect test of
//! [`crate::datapath`]; a group holds one `qI.F` format, `I` integer bits (sign included) and
//! `F` fraction bits, `I >= 1`, `I + F <= 64`.
//!
//! | group | registers | sphere textbook | sphere robust | plane | triangle textbook | triangle robust |
//! |---|---|---|---|---|---|---|
//! | `origin` | ray origin `O` | yes | yes | yes | yes | yes |
//! | `dir` | ray direction `D` | yes | yes | yes | yes | yes |
//! | `shape` | sphere centre and radius, plane distance, triangle vertices and distance | yes | yes | yes | yes | yes |
//! | `normal` | plane normal `N`, triangle normal | | | yes | yes | (loaded) |
//! | `m` | `m = O − C` | yes | yes | | | |
//! | `b` | `b = m·D` (dot-product output), and `−b` | yes | yes | | | |
//! | `c` | `c = m·m − r²` | `W` bits | *wide* | | | |
//! | `disc` | `Δ` | `W` bits | *wide* | | | |
//! | `sqrt` | `s = √Δ` | yes | yes | | | |
//! | `v` | `v = m − b·D` | | yes | | | |
//! | `q` | `q = −b ∓ s` | | yes | | | |
//! | `den` | `N·D` (dot-product output) | | | yes | yes | |
//! | `num` | the depth's dividend: `dist − N·O`, `−(dist + N·O)`, `T` | | | *wide* | *wide* | *wide* |
//! | `t` | roots, quotients (`c/q`, `num/den`, `T/det`), `t_min`, `t_max` | yes | yes | yes | yes | yes |
//! | `point` | hit point `O + t·D` (and a textbook triangle's projected `(s, u)`) | yes | yes | yes | yes | yes |
//! | `edge` | the edge tests' differences `Pa − Pb`, `Pa − (s, u)` | | | | yes | |
//! | `rcp` | `Sz = 1/D.kz` (divider output) | | | | | yes |
//! | `shear` | `Sx = D.kx·Sz`, `Sy = D.ky·Sz` | | | | | yes |
//! | `rel` | `A, B, C = P − O` | | | | | yes |
//! | `sheared` | `Ax = A.kx − Sx·A.kz`, `Ay`, ... `Cy` | | | | | yes |
//! | `uvw` | edge functions `U`, `V`, `W`, truncated after their signs are taken | | | | | yes |
//! | `det` | `det = U + V + W`, truncated after its zero test | | | | | yes |
//! | `z` | `Sz·A.kz`, `Sz·B.kz`, `Sz·C.kz` | | | | | yes |
//!
//! The traversal unit's slab test ([`crate::datapath::slab`]) and the camera unit
//! ([`crate::datapath::camera`]) have groups of their own; the ray they read (the slab
//! test) or write (the camera) is in `origin` and `dir`:
//!
//! | group | registers | unit |
//! |---|---|---|
//! | `box` | a node's box bounds `lo`, `hi`, rounded outwards | traversal |
//! | `inv` | `1/D` per axis (divider output) | traversal |
//! | `slab` | the depths `(lo − o)·inv`, `(hi − o)·inv` (truncated, then widened), `t_near`, `t_far`; `t_min`, `t_max` | traversal |
//! | `camera` | the camera's `direction`, `right`, `up` (its `location` is the rays' `origin`) | camera |
//! | `pixel` | image width and height, the counters `i + ½`, `j + ½`, and `h − (j + ½)` | camera |
//! | `offset` | the screen offsets `x0`, `y0` | camera |
//! | `view` | `v = direction + x0·right + y0·up` | camera |
//! | `length` | `√(v·v)` | camera |
//! | `inv_length` | `1/√(v·v)` (the rays' `dir` is `v·inv_length`) | camera |
//!
//! The triangle steps are those of [`crate::datapath::triangle`]: the edge tests' products
//! (`textbook`) and the edge functions and their sum (`robust`) are compared exactly, at the
//! full width of their products, before any register cuts them.
//!
//! A *wide* group is an accumulator register, as the uniform datapath keeps it: a group
//! given as `qI.F` holds `2F` fraction bits in `2(I + F) + 2` bits (at most 128), so that a
//! uniform format's wide values are never cut.
//!
//! # `tuned.toml`
//! ```toml
//! [signals]
//! default = "q16.16"   # optional: every group not listed
//! origin = "q10.14"
//! dir = "q2.16"
//! ```
//! or a uniform format of [`Format`] (including floating point): `format = "f32"`. A
//! `[tune]` table (what `rtaccel tune` measured) is kept as information and not read.
//! Unknown keys, unknown groups, a missing group without `default`, integer bits below 1,
//! negative fraction bits and widths beyond 64 bits are errors located at
//! `file:line:column`.
//!
//! The groups from `edge` on (the triangle path's, the traversal unit's and the camera
//! unit's, added after the sphere and plane groups) are optional: a file without them (one
//! written before they existed) still reads.
//! A missing optional group takes `default` if the table has one, else the *nominal*
//! format of the groups given ([`SignalFormats::nominal`]: their one format if they all
//! have one supported fixed format, else `q16.16` if every one fits 32 bits, else
//! `q32.32`), the format such a file's datapath built every unit outside the sphere and
//! plane test in. So a file giving every group one format stays that uniform format, and
//! an older per-signal file runs the triangle path, the traversal unit and the camera in
//! the uniform format its other units had. `rtaccel tune` writes every group.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use serde::Deserialize;
use toml::Spanned;

use crate::algorithm::Algorithm;
use crate::arith::format::{FixedFormat, Format};
use crate::geom::Paths;

/// A signal group of the datapath (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Signal {
    /// Ray origin.
    Origin,
    /// Ray direction.
    Dir,
    /// Sphere centre and radius, plane distance.
    Shape,
    /// Plane normal.
    Normal,
    /// `O − C`.
    M,
    /// `m·D`.
    B,
    /// `m·m − r²`.
    C,
    /// The discriminant.
    Disc,
    /// Its square root.
    Sqrt,
    /// `m − b·D` (robust).
    V,
    /// `−b ∓ s` (robust).
    Q,
    /// `N·D`.
    Den,
    /// `dist − N·O`.
    Num,
    /// Depths: roots and quotients.
    T,
    /// The hit point.
    Point,
    /// `textbook` triangles: the edge tests' differences `Pa − Pb`, `Pa − (s, u)`.
    Edge,
    /// `robust` triangles: the reciprocal `Sz = 1/D.kz`.
    Rcp,
    /// `robust` triangles: the shear `Sx`, `Sy`.
    Shear,
    /// `robust` triangles: the vertices relative to the origin, `P − O`.
    Rel,
    /// `robust` triangles: the sheared vertex coordinates.
    Sheared,
    /// `robust` triangles: the edge functions `U`, `V`, `W` (truncated).
    Uvw,
    /// `robust` triangles: the determinant `U + V + W` (truncated).
    Det,
    /// `robust` triangles: the scaled vertex depths `Sz·A.kz`, ...
    Z,
    /// Traversal unit: a node's box bounds, rounded outwards.
    Box,
    /// Traversal unit: the reciprocal direction `1/D` per axis.
    Inv,
    /// Traversal unit: the slab depths `t1`, `t2` (truncated, widened), `t_near`, `t_far`
    /// and the slab unit's `t_min`, `t_max`.
    Slab,
    /// Camera unit: the camera's `direction`, `right` and `up`.
    Camera,
    /// Camera unit: the image width and height, the pixel counters `i + ½`, `j + ½` and
    /// `h − (j + ½)`.
    Pixel,
    /// Camera unit: the screen offsets `x0`, `y0`.
    Offset,
    /// Camera unit: the direction before normalising, `v = direction + x0·right + y0·up`.
    View,
    /// Camera unit: its length `√(v·v)`.
    Length,
    /// Camera unit: the reciprocal length `1/√(v·v)`.
    InvLength,
}

/// Number of signal groups.
pub const SIGNALS: usize = 32;

/// Which unit of the accelerator holds a group's registers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SignalUnit {
    /// The intersect test (sphere, plane and triangle paths).
    Test,
    /// The traversal unit's slab test.
    Traversal,
    /// The camera unit.
    Camera,
}

/// The groups every `[signals]` table must give (or cover by `default`): those of the
/// sphere and plane paths; the later ones are optional (module docs).
pub const REQUIRED_SIGNALS: usize = 15;

impl Signal {
    /// Every group, in the order of the module docs (and of `tuned.toml`).
    pub const ALL: [Signal; SIGNALS] = [
        Signal::Origin,
        Signal::Dir,
        Signal::Shape,
        Signal::Normal,
        Signal::M,
        Signal::B,
        Signal::C,
        Signal::Disc,
        Signal::Sqrt,
        Signal::V,
        Signal::Q,
        Signal::Den,
        Signal::Num,
        Signal::T,
        Signal::Point,
        Signal::Edge,
        Signal::Rcp,
        Signal::Shear,
        Signal::Rel,
        Signal::Sheared,
        Signal::Uvw,
        Signal::Det,
        Signal::Z,
        Signal::Box,
        Signal::Inv,
        Signal::Slab,
        Signal::Camera,
        Signal::Pixel,
        Signal::Offset,
        Signal::View,
        Signal::Length,
        Signal::InvLength,
    ];

    /// Its name in `tuned.toml`.
    pub const fn name(self) -> &'static str {
        match self {
            Signal::Origin => "origin",
            Signal::Dir => "dir",
            Signal::Shape => "shape",
            Signal::Normal => "normal",
            Signal::M => "m",
            Signal::B => "b",
            Signal::C => "c",
            Signal::Disc => "disc",
            Signal::Sqrt => "sqrt",
            Signal::V => "v",
            Signal::Q => "q",
            Signal::Den => "den",
            Signal::Num => "num",
            Signal::T => "t",
            Signal::Point => "point",
            Signal::Edge => "edge",
            Signal::Rcp => "rcp",
            Signal::Shear => "shear",
            Signal::Rel => "rel",
            Signal::Sheared => "sheared",
            Signal::Uvw => "uvw",
            Signal::Det => "det",
            Signal::Z => "z",
            Signal::Box => "box",
            Signal::Inv => "inv",
            Signal::Slab => "slab",
            Signal::Camera => "camera",
            Signal::Pixel => "pixel",
            Signal::Offset => "offset",
            Signal::View => "view",
            Signal::Length => "length",
            Signal::InvLength => "inv_length",
        }
    }

    /// The group named `s`.
    pub fn from_name(s: &str) -> Option<Signal> {
        Signal::ALL.into_iter().find(|g| g.name() == s)
    }

    /// Its index in [`Signal::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Whether the group is a wide (accumulator) register with `algorithm` (module docs).
    pub fn is_wide(self, algorithm: Algorithm) -> bool {
        match self {
            Signal::Num => true,
            Signal::C | Signal::Disc => algorithm == Algorithm::Robust,
            _ => false,
        }
    }

    /// The unit that holds the group's registers (`origin` and `dir` are the ray's, read by
    /// every unit; the camera unit writes them).
    pub const fn unit(self) -> SignalUnit {
        match self {
            Signal::Box | Signal::Inv | Signal::Slab => SignalUnit::Traversal,
            Signal::Camera
            | Signal::Pixel
            | Signal::Offset
            | Signal::View
            | Signal::Length
            | Signal::InvLength => SignalUnit::Camera,
            _ => SignalUnit::Test,
        }
    }

    /// Whether a `[signals]` table may leave the group out (module docs).
    pub const fn is_optional(self) -> bool {
        self.index() >= REQUIRED_SIGNALS
    }

    /// Whether the intersect test uses the group with `algorithm` on the shape paths in use
    /// (`[sphere, plane]` or [`Paths`]); the traversal and camera units' groups
    /// ([`Signal::unit`]) are not the test's (false).
    pub fn is_used(self, algorithm: Algorithm, paths: impl Into<Paths>) -> bool {
        let Paths([sphere, plane, triangle]) = paths.into();
        let textbook_tri = triangle && algorithm == Algorithm::Textbook;
        let robust_tri = triangle && algorithm == Algorithm::Robust;
        match self {
            Signal::Origin | Signal::Dir | Signal::Shape | Signal::T | Signal::Point => {
                sphere || plane || triangle
            }
            Signal::Normal | Signal::Den => plane || textbook_tri,
            Signal::Num => plane || triangle,
            Signal::M | Signal::B | Signal::C | Signal::Disc | Signal::Sqrt => sphere,
            Signal::V | Signal::Q => sphere && algorithm == Algorithm::Robust,
            Signal::Edge => textbook_tri,
            Signal::Rcp
            | Signal::Shear
            | Signal::Rel
            | Signal::Sheared
            | Signal::Uvw
            | Signal::Det
            | Signal::Z => robust_tri,
            Signal::Box
            | Signal::Inv
            | Signal::Slab
            | Signal::Camera
            | Signal::Pixel
            | Signal::Offset
            | Signal::View
            | Signal::Length
            | Signal::InvLength => false,
        }
    }
}

impl fmt::Display for Signal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Widest word a group may have.
pub const MAX_WIDTH: u32 = 64;

/// One group's fixed-point format `qI.F` (any `I >= 1`, `F >= 0`, `I + F <= 64`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SignalFormat {
    // At most 64 bits each (checked in `new`): bytes keep a description of every group small
    // enough to pass by value.
    int_bits: u8,
    frac_bits: u8,
}

/// Why a `qI.F` word length is refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SignalFormatError {
    /// Not `qI.F`.
    #[error("`{0}` is not a fixed-point format qI.F (for example q12.20)")]
    Syntax(String),
    /// `F < 0`.
    #[error("`{0}`: fraction bits must not be negative")]
    NegativeFraction(String),
    /// `I < 1`.
    #[error("`{0}`: needs at least 1 integer bit (the sign)")]
    NoSignBit(String),
    /// `I + F > 64`.
    #[error("`{text}`: {bits} bits, wider than the datapath's {MAX_WIDTH}-bit registers")]
    TooWide {
        /// As written.
        text: String,
        /// `I + F`.
        bits: i64,
    },
}

impl SignalFormat {
    /// `q{int_bits}.{frac_bits}`, checked.
    pub fn new(int_bits: u32, frac_bits: u32) -> Result<SignalFormat, SignalFormatError> {
        let text = format!("q{int_bits}.{frac_bits}");
        if int_bits < 1 {
            return Err(SignalFormatError::NoSignBit(text));
        }
        let bits = i64::from(int_bits) + i64::from(frac_bits);
        if bits > i64::from(MAX_WIDTH) {
            return Err(SignalFormatError::TooWide { text, bits });
        }
        Ok(SignalFormat {
            int_bits: int_bits as u8,
            frac_bits: frac_bits as u8,
        })
    }

    /// The format of a uniform fixed format.
    pub fn of_fixed(f: FixedFormat) -> SignalFormat {
        SignalFormat {
            int_bits: f.int_bits() as u8,
            frac_bits: f.frac_bits() as u8,
        }
    }

    /// Integer bits, sign included.
    pub const fn int_bits(self) -> u32 {
        self.int_bits as u32
    }

    /// Fraction bits.
    pub const fn frac_bits(self) -> u32 {
        self.frac_bits as u32
    }

    /// Word length `I + F`.
    pub const fn width(self) -> u32 {
        self.int_bits() + self.frac_bits()
    }

    /// The same integer bits with `frac_bits` fraction bits, kept within 64 bits.
    pub fn with_frac(self, frac_bits: u32) -> SignalFormat {
        SignalFormat {
            int_bits: self.int_bits,
            frac_bits: frac_bits.min(MAX_WIDTH - self.int_bits()) as u8,
        }
    }
}

impl fmt::Display for SignalFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "q{}.{}", self.int_bits, self.frac_bits)
    }
}

impl FromStr for SignalFormat {
    type Err = SignalFormatError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let syntax = || SignalFormatError::Syntax(s.to_string());
        let rest = s.trim().strip_prefix(['q', 'Q']).ok_or_else(syntax)?;
        let (i, f) = rest.split_once('.').ok_or_else(syntax)?;
        let i: i64 = i.parse().map_err(|_| syntax())?;
        let f: i64 = f.parse().map_err(|_| syntax())?;
        if f < 0 {
            return Err(SignalFormatError::NegativeFraction(s.to_string()));
        }
        if i < 1 {
            return Err(SignalFormatError::NoSignBit(s.to_string()));
        }
        if i + f > i64::from(MAX_WIDTH) {
            return Err(SignalFormatError::TooWide {
                text: s.to_string(),
                bits: i + f,
            });
        }
        Ok(SignalFormat {
            int_bits: i as u8,
            frac_bits: f as u8,
        })
    }
}

/// A format per signal group.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SignalFormats([SignalFormat; SIGNALS]);

impl SignalFormats {
    /// Every group in `f`.
    pub fn uniform(f: FixedFormat) -> SignalFormats {
        SignalFormats([SignalFormat::of_fixed(f); SIGNALS])
    }

    /// From one format per group, in [`Signal::ALL`]'s order.
    pub fn from_array(a: [SignalFormat; SIGNALS]) -> SignalFormats {
        SignalFormats(a)
    }

    /// The group's format.
    pub fn get(&self, s: Signal) -> SignalFormat {
        self.0[s.index()]
    }

    /// Sets the group's format.
    pub fn set(&mut self, s: Signal, f: SignalFormat) {
        self.0[s.index()] = f;
    }

    /// The uniform fixed format every group has, if they all have the same supported one.
    pub fn as_uniform(&self) -> Option<FixedFormat> {
        let f = self.0[0];
        if self.0.iter().any(|&g| g != f) {
            return None;
        }
        FixedFormat::new(f.int_bits(), f.frac_bits()).ok()
    }

    /// The widest group's word length.
    pub fn max_width(&self) -> u32 {
        self.0.iter().map(|f| f.width()).max().unwrap_or(0)
    }

    /// The one format of a uniform description, else the narrowest supported uniform format
    /// holding every group's width (`q16.16` up to 32 bits, else `q32.32`): a per-signal
    /// datapath's nominal format, and what a file's missing optional groups take (module
    /// docs). Units are built at their groups' widths instead (`Micro::tuned`).
    pub fn nominal(&self) -> FixedFormat {
        nominal_of(&self.0)
    }
}

/// [`SignalFormats::nominal`] of some groups' formats.
fn nominal_of(formats: &[SignalFormat]) -> FixedFormat {
    let uniform = formats.first().and_then(|&f| {
        if formats.iter().any(|&g| g != f) {
            return None;
        }
        FixedFormat::new(f.int_bits(), f.frac_bits()).ok()
    });
    let widest = formats.iter().map(|f| f.width()).max().unwrap_or(0);
    uniform.unwrap_or(if widest <= 32 {
        FixedFormat::Q16_16
    } else {
        FixedFormat::Q32_32
    })
}

/// What `--format FILE` names: a uniform format, or a format per signal group.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TunedFormat {
    /// One format for every register (`format = "f32"`).
    Uniform(Format),
    /// A fixed-point format per group (`[signals]`).
    Signals(SignalFormats),
}

impl TunedFormat {
    /// A uniform fixed format as per-group formats; other formats as they are.
    pub fn normalised(self) -> TunedFormat {
        match self {
            TunedFormat::Uniform(Format::Fixed(ff)) => {
                TunedFormat::Signals(SignalFormats::uniform(ff))
            }
            t => t,
        }
    }

    /// The word length of group `s`: the one format's, or the group's own. What the units and
    /// messages outside the intersect test are sized by, so that one format everywhere sizes
    /// them as that format does.
    pub fn width(&self, s: Signal) -> u32 {
        match self {
            TunedFormat::Uniform(f) => f.total_bits(),
            TunedFormat::Signals(g) => g.get(s).width(),
        }
    }

    /// The one format of a uniform description (per-group formats that are all one supported
    /// fixed format included).
    pub fn as_uniform(&self) -> Option<Format> {
        match self {
            TunedFormat::Uniform(f) => Some(*f),
            TunedFormat::Signals(s) => s.as_uniform().map(Format::Fixed),
        }
    }

    /// `tuned.toml` text for this description; `info` lines go in the `[tune]` table as
    /// `key = value` pairs (values are TOML already).
    pub fn to_toml(&self, header: &str, info: &[(String, String)]) -> String {
        let mut s = String::new();
        for line in header.lines() {
            s.push_str("# ");
            s.push_str(line);
            s.push('\n');
        }
        match self {
            TunedFormat::Uniform(f) => s.push_str(&format!("format = \"{f}\"\n")),
            TunedFormat::Signals(g) => {
                s.push_str("[signals]\n");
                for sig in Signal::ALL {
                    s.push_str(&format!("{} = \"{}\"\n", sig.name(), g.get(sig)));
                }
            }
        }
        if !info.is_empty() {
            s.push_str("\n[tune]\n");
            for (k, v) in info {
                s.push_str(&format!("{k} = {v}\n"));
            }
        }
        s
    }
}

impl fmt::Display for TunedFormat {
    /// `f32`, `q16.16`, or `origin=q10.14,dir=q2.16,...` (every group).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TunedFormat::Uniform(x) => x.fmt(f),
            TunedFormat::Signals(g) => {
                if let Some(u) = g.as_uniform() {
                    return u.fmt(f);
                }
                for (i, sig) in Signal::ALL.iter().enumerate() {
                    if i > 0 {
                        f.write_str(",")?;
                    }
                    write!(f, "{}={}", sig.name(), g.get(*sig))?;
                }
                Ok(())
            }
        }
    }
}

/// A `tuned.toml` that could not be read or says something the datapath cannot hold.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TunedFileError {
    /// The file could not be read.
    #[error("cannot read format file {path}: {reason}")]
    Io {
        /// Path as given.
        path: String,
        /// The reason.
        reason: String,
    },
    /// A problem at a place in the file.
    #[error("{file}:{line}:{column}: {message}")]
    At {
        /// File name as given.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (characters).
        column: usize,
        /// What is wrong.
        message: String,
    },
}

impl TunedFileError {
    fn at(file: &str, text: &str, span: Range<usize>, message: impl Into<String>) -> Self {
        let start = span.start.min(text.len());
        let before = &text[..start];
        let line = before.matches('\n').count() + 1;
        let column = before
            .rfind('\n')
            .map_or(before.chars().count(), |i| before[i + 1..].chars().count())
            + 1;
        TunedFileError::At {
            file: file.to_string(),
            line,
            column,
            message: message.into(),
        }
    }

    /// `(line, column)` of a located error.
    pub fn line_column(&self) -> Option<(usize, usize)> {
        match self {
            TunedFileError::At { line, column, .. } => Some((*line, *column)),
            TunedFileError::Io { .. } => None,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    format: Option<Spanned<String>>,
    signals: Option<Spanned<BTreeMap<Spanned<String>, Spanned<String>>>>,
    #[allow(dead_code)]
    tune: Option<toml::Value>,
}

/// Reads `text` (the contents of `file`) as a `tuned.toml` (module docs).
pub fn parse_tuned(file: &str, text: &str) -> Result<TunedFormat, TunedFileError> {
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        TunedFileError::at(file, text, span, e.message().trim().to_string())
    })?;
    match (raw.format, raw.signals) {
        (Some(f), None) => {
            let span = f.span();
            f.into_inner()
                .parse::<Format>()
                .map(TunedFormat::Uniform)
                .map_err(|e| TunedFileError::at(file, text, span, e.to_string()))
        }
        (Some(f), Some(_)) => Err(TunedFileError::at(
            file,
            text,
            f.span(),
            "give either `format` or a `[signals]` table, not both",
        )),
        (None, None) => Err(TunedFileError::at(
            file,
            text,
            0..0,
            "no `format` and no `[signals]` table",
        )),
        (None, Some(table)) => {
            let table_span = table.span();
            let entries = table.into_inner();
            let mut default = None;
            let mut given: [Option<SignalFormat>; SIGNALS] = [None; SIGNALS];
            for (k, v) in &entries {
                let f = v
                    .get_ref()
                    .parse::<SignalFormat>()
                    .map_err(|e| TunedFileError::at(file, text, v.span(), e.to_string()))?;
                if k.get_ref() == "default" {
                    default = Some(f);
                    continue;
                }
                let sig = Signal::from_name(k.get_ref()).ok_or_else(|| {
                    let known: Vec<&str> = Signal::ALL.iter().map(|s| s.name()).collect();
                    TunedFileError::at(
                        file,
                        text,
                        k.span(),
                        format!(
                            "unknown signal `{}` (known: {}, default)",
                            k.get_ref(),
                            known.join(", ")
                        ),
                    )
                })?;
                given[sig.index()] = Some(f);
            }
            let mut out = [SignalFormat {
                int_bits: 1,
                frac_bits: 0,
            }; SIGNALS];
            for sig in Signal::ALL.into_iter().filter(|s| !s.is_optional()) {
                out[sig.index()] = match (given[sig.index()], default) {
                    (Some(f), _) | (None, Some(f)) => f,
                    (None, None) => {
                        return Err(TunedFileError::at(
                            file,
                            text,
                            table_span,
                            format!("[signals] has no `{}` and no `default`", sig.name()),
                        ))
                    }
                };
            }
            // Optional groups: as given, else `default`, else the nominal format of the
            // groups given (module docs).
            let given_formats: Vec<SignalFormat> = Signal::ALL
                .into_iter()
                .filter_map(|s| {
                    if s.is_optional() {
                        given[s.index()]
                    } else {
                        Some(out[s.index()])
                    }
                })
                .collect();
            let nominal = SignalFormat::of_fixed(nominal_of(&given_formats));
            for sig in Signal::ALL.into_iter().filter(|s| s.is_optional()) {
                out[sig.index()] = given[sig.index()].or(default).unwrap_or(nominal);
            }
            Ok(TunedFormat::Signals(SignalFormats(out)))
        }
    }
}

/// Reads the `tuned.toml` at `path`.
pub fn read_tuned(path: &std::path::Path) -> Result<TunedFormat, TunedFileError> {
    let text = std::fs::read_to_string(path).map_err(|e| TunedFileError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    parse_tuned(&path.display().to_string(), &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> (usize, usize, String) {
        match parse_tuned("t.toml", text).unwrap_err() {
            TunedFileError::At {
                line,
                column,
                message,
                ..
            } => (line, column, message),
            e => panic!("{e}"),
        }
    }

    #[test]
    fn round_trip_and_default() {
        let mut g = SignalFormats::uniform(FixedFormat::Q16_16);
        g.set(Signal::Dir, SignalFormat::new(2, 16).unwrap());
        let t = TunedFormat::Signals(g);
        let text = t.to_toml("made by a test", &[("psnr_db".into(), "51.5".into())]);
        assert_eq!(parse_tuned("t.toml", &text).unwrap(), t);
        let short = "[signals]\ndefault = \"q16.16\"\ndir = \"q2.16\"\n";
        assert_eq!(parse_tuned("t.toml", short).unwrap(), t);
        assert_eq!(
            parse_tuned("t.toml", "format = \"f32\"").unwrap(),
            TunedFormat::Uniform(Format::F32)
        );
        let u = parse_tuned("t.toml", "[signals]\ndefault = \"q12.20\"").unwrap();
        assert_eq!(u.as_uniform(), Some("q12.20".parse().unwrap()));
    }

    #[test]
    fn optional_groups_default_to_the_nominal_format() {
        // A file of the sphere and plane groups only, as written before the triangle groups.
        let mut old = String::from("[signals]\n");
        for sig in Signal::ALL.into_iter().filter(|s| !s.is_optional()) {
            let f = if sig == Signal::Dir {
                "q2.16"
            } else {
                "q12.20"
            };
            old.push_str(&format!("{} = \"{f}\"\n", sig.name()));
        }
        let TunedFormat::Signals(g) = parse_tuned("t.toml", &old).unwrap() else {
            panic!("per-signal");
        };
        assert_eq!(g.get(Signal::Dir), "q2.16".parse().unwrap());
        // Every group within 32 bits and not one format: q16.16.
        assert_eq!(g.get(Signal::Uvw), "q16.16".parse().unwrap());
        let wide = old.replace("q12.20", "q24.20");
        let TunedFormat::Signals(g) = parse_tuned("t.toml", &wide).unwrap() else {
            panic!("per-signal");
        };
        assert_eq!(g.get(Signal::Edge), "q32.32".parse().unwrap());
        // One format everywhere stays that uniform format.
        let one = old.replace("q2.16", "q12.20");
        let u = parse_tuned("t.toml", &one).unwrap();
        assert_eq!(u.as_uniform(), Some("q12.20".parse().unwrap()));
        // `default` covers the optional groups too; a given one is kept.
        let d = parse_tuned(
            "t.toml",
            "[signals]\ndefault = \"q12.20\"\ndet = \"q30.10\"\n",
        )
        .unwrap();
        let TunedFormat::Signals(g) = d else {
            panic!("per-signal");
        };
        assert_eq!(g.get(Signal::Z), "q12.20".parse().unwrap());
        assert_eq!(g.get(Signal::Det), "q30.10".parse().unwrap());
        // A bad optional group is located as any other.
        let (l, c, m) = err(&format!("{old}uvw = \"q70.2\"\n"));
        assert_eq!((l, c), (REQUIRED_SIGNALS + 2, 7), "{m}");
    }

    #[test]
    fn bad_files_are_located() {
        let (l, c, m) = err("[signals]\ndefault = \"q16.16\"\nspeed = \"q2.16\"\n");
        assert_eq!((l, c), (3, 1), "{m}");
        assert!(m.contains("unknown signal `speed`"), "{m}");
        let (l, c, m) = err("[signals]\ndefault = \"q16.16\"\nt = \"q40.30\"\n");
        assert_eq!((l, c), (3, 5), "{m}");
        assert!(m.contains("70 bits"), "{m}");
        let (l, _, m) = err("[signals]\ndefault = \"q16.16\"\n\nm = \"q16.-2\"\n");
        assert_eq!(l, 4);
        assert!(m.contains("negative"), "{m}");
        let (l, _, m) = err("[signals]\nm = \"q16.16\"\n");
        assert_eq!(l, 1);
        assert!(m.contains("no `origin`"), "{m}");
        let (l, _, m) = err("colour = 3\n");
        assert_eq!(l, 1);
        assert!(m.contains("colour"), "{m}");
        let (l, _, m) = err("[signals]\ndefault = 16\n");
        assert_eq!(l, 2, "{m}");
        let (_, _, m) = err("[signals]\ndefault = \"q0.16\"\n");
        assert!(m.contains("integer bit"), "{m}");
        let (_, _, m) = err("format = \"q7.9\"\n");
        assert!(m.contains("q7.9"), "{m}");
    }
}
