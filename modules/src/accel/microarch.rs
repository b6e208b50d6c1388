//! The elaborated microarchitecture of a [`Design`] (units, lanes, stage programs) for a
//! format, an algorithm and the shape paths a scene uses.
//!
//! # Stage programs (the seed's figure 10)
//! Stage 1 is common (reads the cache entry and the ray, `m = O − C`); stages 2-5 per path:
//!
//! | stage | plane | sphere `textbook` | sphere `robust` |
//! |---|---|---|---|
//! | s2 | `N·D`, `N·O` (dot products) | `m·D`, `m·m` (dots), `r²` (multiplier) | same |
//! | s3 | `dist − N·O`; parallel? miss | `c`, `b²` (multiplier), `Δ`; miss? | `v = m − b·D` (scale), then `v·v` (dot); miss? |
//! | s4 | `t = num / den` (divider); `t` out of range: miss | `√Δ` (square root) | `√Δ`, then `c / q` (divider) |
//! | s5 | `O + t·D` (scale) | `O + t·D` (scale) | `O + t·D` (scale) |
//!
//! The triangle path (`triangle.*` operations in a design file, all of them or none):
//!
//! | stage | triangle `textbook` (POV-Ray 3.7) | triangle `robust` (watertight) |
//! |---|---|---|
//! | s2 | `N·D`, `N·O` (dot products) | `1/D.kz` (divider), then `Sx, Sy` (scale), then the sheared `A, B, C` (cross product) |
//! | s3 | `−(dist + N·O)`; parallel? miss | edge functions `U, V, W` (cross product); signs differ or `det = 0`? miss |
//! | s4 | `t = num / den` (divider), then `O + t·D` (scale), then the three edge tests (cross product); out of range or outside: miss | `Sz·A.kz` (scale), then `T` (dot), then `T / det` (divider); out of range: miss |
//! | s5 | (the point is s4's) | `O + t·D` (scale) |
//!
//! A cross-product unit is six multipliers and three subtractors (three `a·b − c·d`); its
//! timing is the scale unit's. A scene with triangles on a design that binds no triangle
//! operation is refused ([`crate::accel::ElabError::NoUnitsFor`]); a design with
//! `lanes = 2` has a lane per shape path in use (three with triangles).
//!
//! A test that misses at s3 (or s4) leaves the pipeline from that stage (the seed's figure
//! 10: the paths branch on hit or miss); the collector still takes results in issue order.
//!
//! # The shipped presets (`designs/*.toml`)
//! | preset | clock | multipliers | stages | units |
//! |---|---|---|---|---|
//! | `seed-naive` | none (did not meet timing) | one unit per operation | one test per stage | combinational products, iterative divider and root |
//! | `seed-shared` | 60 MHz | two dot-product units and two multipliers shared by both paths | one test per stage | same |
//! | `seed-parallel` | 64 MHz | the sphere path's own (two dots, two multipliers), the plane path's one dot unit | a plane and a sphere test per stage (two lanes); s3 split in two | same |
//! | `pipelined` | 200 MHz (stated) | one unit per operation | a new test every cycle per lane | registered DSP48E, pipelined divider and root |

mod camera;
#[cfg(test)]
mod tests;
mod traversal;

use std::fmt;

use serde::Serialize;

use super::design::{Design, DesignSpec, UnitBuild, UnitSpec};
use super::provenance::{preset_figures, Figure};
use super::timing::{self, Implementation, MultiplierStyle, UnitTiming};
use crate::algorithm::Algorithm;
use crate::arith::format::Format;
use crate::arith::resources::{
    self, fixed_cross3_ab, fixed_divider_ab, fixed_dot_product_ab, fixed_multiplier_ab,
    fixed_scale3_ab, fixed_sqrt, Build, DspKind, Part, Resources,
};
use crate::arith::signals::{Signal, SignalFormats, TunedFormat};
use crate::geom::{Paths, ShapeTag};

pub(crate) use camera::CameraMicro;
pub(crate) use traversal::TraversalMicro;

/// A part of the device library ([`crate::arith::resources::PARTS`]).
pub type Device = &'static Part;

/// The device library's part `name` (case-insensitive).
pub fn device_named(name: &str) -> Option<Device> {
    resources::part(name)
}

/// The device library's part names.
pub fn device_names() -> Vec<&'static str> {
    resources::part_names()
}

/// Kinds of unit module.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitKind {
    /// Three multipliers and an adder tree (`DotProduct`); also scales a vector.
    DotProduct,
    /// One multiplier.
    Multiplier,
    /// Three multipliers and adders: `O + t·D` or `m − b·D`.
    Scale,
    /// `Divider`.
    Divider,
    /// `Sqrt`.
    Sqrt,
    /// Six multipliers and three subtractors: three 2x2 determinants `a·b − c·d` (a cross
    /// product, a triangle's edge functions or its sheared vertices).
    CrossProduct,
}

impl UnitKind {
    /// Every kind.
    pub const ALL: [UnitKind; 6] = [
        UnitKind::DotProduct,
        UnitKind::Multiplier,
        UnitKind::Scale,
        UnitKind::Divider,
        UnitKind::Sqrt,
        UnitKind::CrossProduct,
    ];

    /// Its name in a design file (`dot_product`, ...).
    pub fn id(self) -> &'static str {
        match self {
            UnitKind::DotProduct => "dot_product",
            UnitKind::Multiplier => "multiplier",
            UnitKind::Scale => "scale",
            UnitKind::Divider => "divider",
            UnitKind::Sqrt => "sqrt",
            UnitKind::CrossProduct => "cross_product",
        }
    }

    /// The kind named `s` in a design file.
    pub fn from_id(s: &str) -> Option<UnitKind> {
        UnitKind::ALL.into_iter().find(|k| k.id() == s.trim())
    }

    /// Whether a unit of this kind performs an operation of kind `op` (a dot-product unit
    /// also scales a vector).
    pub fn performs(self, op: UnitKind) -> bool {
        self == op || (self == UnitKind::DotProduct && op == UnitKind::Scale)
    }

    /// A divider or a square root (a digit recurrence).
    pub fn is_recurrence(self) -> bool {
        matches!(self, UnitKind::Divider | UnitKind::Sqrt)
    }

    /// Multipliers the unit instantiates.
    pub fn multipliers(self) -> u32 {
        match self {
            UnitKind::DotProduct | UnitKind::Scale => 3,
            UnitKind::CrossProduct => 6,
            UnitKind::Multiplier => 1,
            UnitKind::Divider | UnitKind::Sqrt => 0,
        }
    }
}

/// Operations of the stage programs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Op {
    PlaneDen,
    PlaneNum,
    PlaneDiv,
    PlanePoint,
    SphereB,
    SphereMm,
    SphereR2,
    SphereB2,
    SphereV,
    SphereVv,
    SphereSqrt,
    SphereDiv,
    SpherePoint,
    TriDen,
    TriNum,
    TriInside,
    TriRcp,
    TriShear,
    TriXy,
    TriEdges,
    TriZ,
    TriT,
    TriDiv,
    TriPoint,
}

impl Op {
    /// The triangle path's operations (both algorithms): a design binds all of them or none
    /// (then it has no triangle path).
    pub const TRIANGLE: [Op; 11] = [
        Op::TriDen,
        Op::TriNum,
        Op::TriInside,
        Op::TriRcp,
        Op::TriShear,
        Op::TriXy,
        Op::TriEdges,
        Op::TriZ,
        Op::TriT,
        Op::TriDiv,
        Op::TriPoint,
    ];

    /// Every operation of every path and both algorithms.
    pub const ALL: [Op; 24] = [
        Op::PlaneDen,
        Op::PlaneNum,
        Op::PlaneDiv,
        Op::PlanePoint,
        Op::SphereB,
        Op::SphereMm,
        Op::SphereR2,
        Op::SphereB2,
        Op::SphereV,
        Op::SphereVv,
        Op::SphereSqrt,
        Op::SphereDiv,
        Op::SpherePoint,
        Op::TriDen,
        Op::TriNum,
        Op::TriInside,
        Op::TriRcp,
        Op::TriShear,
        Op::TriXy,
        Op::TriEdges,
        Op::TriZ,
        Op::TriT,
        Op::TriDiv,
        Op::TriPoint,
    ];

    /// Its name in a design file (`plane.den`, ...).
    pub fn id(self) -> &'static str {
        match self {
            Op::PlaneDen => "plane.den",
            Op::PlaneNum => "plane.num",
            Op::PlaneDiv => "plane.div",
            Op::PlanePoint => "plane.point",
            Op::SphereB => "sphere.b",
            Op::SphereMm => "sphere.mm",
            Op::SphereR2 => "sphere.r2",
            Op::SphereB2 => "sphere.b2",
            Op::SphereV => "sphere.v",
            Op::SphereVv => "sphere.vv",
            Op::SphereSqrt => "sphere.sqrt",
            Op::SphereDiv => "sphere.div",
            Op::SpherePoint => "sphere.point",
            Op::TriDen => "triangle.den",
            Op::TriNum => "triangle.num",
            Op::TriInside => "triangle.inside",
            Op::TriRcp => "triangle.rcp",
            Op::TriShear => "triangle.shear",
            Op::TriXy => "triangle.xy",
            Op::TriEdges => "triangle.edges",
            Op::TriZ => "triangle.z",
            Op::TriT => "triangle.t",
            Op::TriDiv => "triangle.div",
            Op::TriPoint => "triangle.point",
        }
    }

    /// The operation named `s` in a design file.
    pub fn from_id(s: &str) -> Option<Op> {
        Op::ALL.into_iter().find(|o| o.id() == s.trim())
    }

    fn name(self) -> &'static str {
        match self {
            Op::PlaneDen => "N·D",
            Op::PlaneNum => "N·O",
            Op::PlaneDiv => "num/den",
            Op::PlanePoint => "O+t·D",
            Op::SphereB => "m·D",
            Op::SphereMm => "m·m",
            Op::SphereR2 => "r²",
            Op::SphereB2 => "b²",
            Op::SphereV => "m−b·D",
            Op::SphereVv => "v·v",
            Op::SphereSqrt => "√Δ",
            Op::SphereDiv => "c/q",
            Op::SpherePoint => "O+t·D",
            Op::TriDen => "N·D",
            Op::TriNum => "N·O",
            Op::TriInside => "edge tests",
            Op::TriRcp => "1/D.kz",
            Op::TriShear => "Sx,Sy",
            Op::TriXy => "sheared A,B,C",
            Op::TriEdges => "U,V,W",
            Op::TriZ => "Sz·A.kz",
            Op::TriT => "T",
            Op::TriDiv => "num/den",
            Op::TriPoint => "O+t·D",
        }
    }
    /// The unit kind that performs it, as a private unit.
    pub(crate) fn kind(self) -> UnitKind {
        match self {
            Op::PlaneDen
            | Op::PlaneNum
            | Op::SphereB
            | Op::SphereMm
            | Op::SphereVv
            | Op::TriDen
            | Op::TriNum
            | Op::TriT => UnitKind::DotProduct,
            Op::SphereR2 | Op::SphereB2 => UnitKind::Multiplier,
            Op::PlanePoint
            | Op::SpherePoint
            | Op::SphereV
            | Op::TriShear
            | Op::TriZ
            | Op::TriPoint => UnitKind::Scale,
            Op::PlaneDiv | Op::SphereDiv | Op::TriRcp | Op::TriDiv => UnitKind::Divider,
            Op::SphereSqrt => UnitKind::Sqrt,
            Op::TriInside | Op::TriXy | Op::TriEdges => UnitKind::CrossProduct,
        }
    }
}

/// Steps of one stage: steps run in sequence, the operations of a step in parallel.
type Program = [&'static [&'static [Op]]; 5];

fn program(tag: ShapeTag, algorithm: Algorithm) -> Program {
    const NONE: &[&[Op]] = &[];
    match (tag, algorithm) {
        (ShapeTag::Plane, _) => [
            NONE,
            &[&[Op::PlaneDen, Op::PlaneNum]],
            NONE,
            &[&[Op::PlaneDiv]],
            &[&[Op::PlanePoint]],
        ],
        (ShapeTag::Sphere, Algorithm::Textbook) => [
            NONE,
            &[&[Op::SphereB, Op::SphereMm, Op::SphereR2]],
            &[&[Op::SphereB2]],
            &[&[Op::SphereSqrt]],
            &[&[Op::SpherePoint]],
        ],
        (ShapeTag::Sphere, Algorithm::Robust) => [
            NONE,
            &[&[Op::SphereB, Op::SphereMm, Op::SphereR2]],
            &[&[Op::SphereV], &[Op::SphereVv]],
            &[&[Op::SphereSqrt], &[Op::SphereDiv]],
            &[&[Op::SpherePoint]],
        ],
        (ShapeTag::Triangle, Algorithm::Textbook) => [
            NONE,
            &[&[Op::TriDen, Op::TriNum]],
            NONE,
            &[&[Op::TriDiv], &[Op::TriPoint], &[Op::TriInside]],
            NONE,
        ],
        (ShapeTag::Triangle, Algorithm::Robust) => [
            NONE,
            &[&[Op::TriRcp], &[Op::TriShear], &[Op::TriXy]],
            &[&[Op::TriEdges]],
            &[&[Op::TriZ], &[Op::TriT], &[Op::TriDiv]],
            &[&[Op::TriPoint]],
        ],
    }
}

/// One unit module as elaborated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UnitInfo {
    /// Hierarchical name (`top.accel.pipe.sphere.sqrt`).
    pub name: String,
    /// What it is.
    pub kind: UnitKind,
    /// Iterative or pipelined (recurrence units), or how its multipliers are clocked.
    pub build: String,
    /// Latency of its principal operation, cycles.
    pub latency_cycles: u32,
    /// Initiation interval, cycles.
    pub initiation_interval_cycles: u32,
    /// Multipliers it instantiates.
    pub multipliers: u32,
    /// DSP slices for those multipliers (and, for floating point, the adders) in the format,
    /// on the device's DSP kind.
    pub dsp48e: u32,
    /// LUTs (estimate, [`crate::arith::resources`]).
    pub luts: u32,
    /// Flip-flops (estimate).
    pub flip_flops: u32,
    /// Operations it performs (`"plane N·D"`, ...).
    pub ops: Vec<String>,
}

/// An operation bound to a unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct OpT {
    pub unit: u8,
    pub latency_cycles: u32,
    pub ii_cycles: u32,
}

/// A stage of a path: base cycles and steps of bound operations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct StageT {
    pub base_cycles: u32,
    pub steps: Vec<Vec<OpT>>,
}

/// The elaborated microarchitecture.
#[derive(Clone, Debug)]
pub(crate) struct Micro {
    pub spec: &'static DesignSpec,
    pub units: Vec<UnitInfo>,
    /// The camera unit, for a design generating rays on the accelerator.
    pub camera: Option<CameraMicro>,
    /// Per path (index `path_index`): stages s1..s5.
    pub stages: [Vec<StageT>; PATHS],
    pub paths: [bool; PATHS],
    /// The BVH traversal unit, for a design with a `[traversal]` table.
    pub traversal: Option<TraversalMicro>,
}

/// `paths` without those `spec` has no units for (a design may leave out the triangle path;
/// the accelerator refuses a scene that needs it, [`crate::accel::ElabError::NoUnitsFor`]).
pub(crate) fn supported(paths: Paths, spec: &DesignSpec) -> Paths {
    let mut p = paths;
    p.0[ShapeTag::Triangle.index()] &= spec.has_path(ShapeTag::Triangle);
    p
}

/// Shape paths: per-path arrays have this many entries.
pub(crate) const PATHS: usize = 3;

/// Index of a path in per-path arrays.
#[inline]
pub(crate) fn path_index(tag: ShapeTag) -> usize {
    tag.index()
}

/// The timing of `op` on `unit`: from the operation's kind, the unit's build and the format,
/// unless the design file overrides it.
fn op_timing(op: Op, unit: &UnitSpec, format: Format) -> UnitTiming {
    overridden(
        unit,
        unit_timing_at(op.kind(), unit.build, BuiltAt::Format(format)),
    )
}

/// How a build makes its products and its recurrences.
fn styles(build: UnitBuild) -> (MultiplierStyle, Implementation) {
    let style = match build {
        UnitBuild::Registered => MultiplierStyle::Registered,
        _ => MultiplierStyle::Combinational,
    };
    let recurrence = match build {
        UnitBuild::Pipelined => Implementation::Pipelined,
        _ => Implementation::Iterative,
    };
    (style, recurrence)
}

/// `t`, unless the design file overrides the unit's latency or initiation interval.
fn overridden(unit: &UnitSpec, t: UnitTiming) -> UnitTiming {
    UnitTiming {
        latency_cycles: unit.latency_cycles.unwrap_or(t.latency_cycles),
        initiation_interval_cycles: unit
            .initiation_interval_cycles
            .unwrap_or(t.initiation_interval_cycles),
    }
}

fn build_of(b: UnitBuild) -> Build {
    match b {
        UnitBuild::Combinational => Build::Combinational,
        UnitBuild::Registered => Build::Registered,
        UnitBuild::Iterative => Build::Iterative,
        UnitBuild::Pipelined => Build::Pipelined,
    }
}

/// What a unit is built at: one format's rules (floating point included), or a fixed-point
/// unit's rules at the port widths its operations' signal groups give ([`port_widths`],
/// [`group_ports`]: the rule of [`crate::tuning::cost`]). A fixed format `qI.F` and the ports
/// `(I + F, I + F)` give the same figures (tests `uniform_costs_the_uniform_design`,
/// `uniform_times_the_uniform_design`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BuiltAt {
    /// One format.
    Format(Format),
    /// A product's `(wide, narrow)` ports, a divider's `(quotient, divisor)`, a root's
    /// `(root, 0)`.
    Ports((u32, u32)),
}

/// The timing of an operation of `kind` on a unit of `build` built at `at` (before any
/// override of the design file): a product's DSP48E cascade, a recurrence's steps (one per
/// result bit).
fn unit_timing_at(kind: UnitKind, build: UnitBuild, at: BuiltAt) -> UnitTiming {
    let (style, recurrence) = styles(build);
    match at {
        BuiltAt::Format(format) => match kind {
            UnitKind::DotProduct => timing::dot_product(format, style),
            UnitKind::Multiplier => timing::multiplier(format, style),
            UnitKind::Scale => timing::scale3(format, style),
            UnitKind::Divider => timing::divider(format, recurrence),
            UnitKind::Sqrt => timing::sqrt(format, recurrence),
            UnitKind::CrossProduct => timing::cross3(format, style),
        },
        BuiltAt::Ports((a, b)) => {
            let product = |p| timing::fixed_product_ab(p, a, b, style);
            match kind {
                UnitKind::DotProduct => product(timing::ProductUnit::DotProduct),
                UnitKind::Multiplier => product(timing::ProductUnit::Multiplier),
                UnitKind::Scale => product(timing::ProductUnit::Scale),
                UnitKind::CrossProduct => product(timing::ProductUnit::Cross),
                UnitKind::Divider | UnitKind::Sqrt => timing::fixed_recurrence(a, recurrence),
            }
        }
    }
}

/// A unit's DSP slices, LUTs and flip-flops: of `kind` and `build`, built at `at`, on `dsp`
/// slices.
fn unit_resources_at(kind: UnitKind, build: UnitBuild, at: BuiltAt, dsp: DspKind) -> Resources {
    let build = build_of(build);
    match at {
        BuiltAt::Format(format) => match kind {
            UnitKind::DotProduct => resources::dot_product(format, dsp, build),
            UnitKind::Multiplier => resources::multiplier(format, dsp, build),
            UnitKind::Scale => resources::scale3(format, dsp, build),
            UnitKind::Divider => resources::divider(format, build),
            UnitKind::Sqrt => resources::sqrt(format, build),
            UnitKind::CrossProduct => resources::cross3(format, dsp, build),
        },
        BuiltAt::Ports((a, b)) => match kind {
            UnitKind::DotProduct => fixed_dot_product_ab(a, b, dsp, build),
            UnitKind::Multiplier => fixed_multiplier_ab(a, b, dsp, build),
            UnitKind::Scale => fixed_scale3_ab(a, b, dsp, build),
            UnitKind::Divider => fixed_divider_ab(a, b, build),
            UnitKind::Sqrt => fixed_sqrt(a, build),
            UnitKind::CrossProduct => fixed_cross3_ab(a, b, dsp, build),
        },
    }
}

/// The operand widths of `op` with a format per signal group and `algorithm`: a product's
/// `(a, b)`, a divider's `(quotient, divisor)`, a root's `(root, 0)` (the table in
/// [`crate::tuning::cost`]).
pub(crate) fn operand_widths(op: Op, f: &SignalFormats, algorithm: Algorithm) -> (u32, u32) {
    use Signal as G;
    let w = |s: Signal| f.get(s).width();
    match op {
        Op::PlaneDen | Op::TriDen => (w(G::Normal), w(G::Dir)),
        Op::PlaneNum | Op::TriNum => (w(G::Normal), w(G::Origin)),
        Op::PlaneDiv => (w(G::T), w(G::Den)),
        Op::PlanePoint | Op::SpherePoint | Op::TriPoint => (w(G::T), w(G::Dir)),
        Op::SphereB => (w(G::M), w(G::Dir)),
        Op::SphereMm => (w(G::M), w(G::M)),
        Op::SphereR2 => (w(G::Shape), w(G::Shape)),
        Op::SphereB2 => (w(G::B), w(G::B)),
        Op::SphereV => (w(G::B), w(G::Dir)),
        Op::SphereVv => (w(G::V), w(G::V)),
        Op::SphereSqrt => (w(G::Sqrt), 0),
        Op::SphereDiv => (w(G::T), w(G::Q)),
        Op::TriInside => (w(G::Edge), w(G::Edge)),
        Op::TriDiv => match algorithm {
            Algorithm::Textbook => (w(G::T), w(G::Den)),
            Algorithm::Robust => (w(G::T), w(G::Det)),
        },
        Op::TriRcp => (w(G::Rcp), w(G::Dir)),
        Op::TriShear => (w(G::Dir), w(G::Rcp)),
        Op::TriXy => (w(G::Shear), w(G::Rel)),
        Op::TriEdges => (w(G::Sheared), w(G::Sheared)),
        Op::TriZ => (w(G::Rcp), w(G::Rel)),
        Op::TriT => (w(G::Uvw), w(G::Z)),
    }
}

/// Operand widths `(a, b)` ([`operand_widths`]) as a unit of `kind` takes them: a product's
/// wider operand on the wider (25- or 27-bit) port; a recurrence's as they are.
fn ordered(kind: UnitKind, (a, b): (u32, u32)) -> (u32, u32) {
    if kind.is_recurrence() {
        (a, b)
    } else {
        (a.max(b), a.min(b))
    }
}

/// `op`'s widths as a unit of `kind` takes them ([`ordered`]).
pub(crate) fn port_widths(
    kind: UnitKind,
    op: Op,
    f: &SignalFormats,
    algorithm: Algorithm,
) -> (u32, u32) {
    ordered(kind, operand_widths(op, f, algorithm))
}

/// Ports `w` widened to hold an operation's ports `ab` too: on each port the wider.
fn widen((w0, w1): (u32, u32), (a, b): (u32, u32)) -> (u32, u32) {
    (w0.max(a), w1.max(b))
}

/// An operation's operand groups, for the units outside the stage programs (the camera
/// unit's, the traversal unit's): a product's two, a divider's quotient and divisor, a
/// root's root (and `None`).
pub(crate) type Groups = (Signal, Option<Signal>);

/// The ports of a unit of `kind` serving operations of operand groups `ops` with a format
/// per group: each operation's widths [`ordered`], and on each port the widest any of them
/// puts there, as [`stage_unit_widths`] builds the stage programs' units.
pub(crate) fn group_ports(
    f: &SignalFormats,
    kind: UnitKind,
    ops: impl IntoIterator<Item = Groups>,
) -> (u32, u32) {
    let w = |g: Option<Signal>| g.map_or(0, |g| f.get(g).width());
    ops.into_iter()
        .map(|(a, b)| ordered(kind, (w(Some(a)), w(b))))
        .fold((0, 0), widen)
}

/// What a unit of `kind` serving operations of operand groups `ops` is built at in `format`:
/// one format's rules, or per group the ports [`group_ports`] gives.
pub(crate) fn built_at(
    format: &TunedFormat,
    kind: UnitKind,
    ops: impl IntoIterator<Item = Groups>,
) -> BuiltAt {
    match format {
        TunedFormat::Uniform(f) => BuiltAt::Format(*f),
        TunedFormat::Signals(s) => BuiltAt::Ports(group_ports(s, kind, ops)),
    }
}

/// Each unit of the stage programs (for `algorithm` and the paths in use) with its port
/// widths, the widest any of its operations puts there, in the order of first use.
pub(crate) fn stage_unit_widths(
    spec: &'static DesignSpec,
    f: &SignalFormats,
    algorithm: Algorithm,
    paths: Paths,
) -> Vec<(&'static str, (u32, u32))> {
    let paths = supported(paths, spec);
    let mut widths: Vec<(&'static str, (u32, u32))> = Vec::new();
    for tag in ShapeTag::ALL {
        if !paths[path_index(tag)] {
            continue;
        }
        for &op in program(tag, algorithm)
            .iter()
            .flat_map(|st| st.iter())
            .flat_map(|step| step.iter())
        {
            let unit = spec.unit_of(op);
            let ab = port_widths(unit.kind, op, f, algorithm);
            match widths.iter_mut().find(|(n, _)| *n == unit.name) {
                Some((_, w)) => *w = widen(*w, ab),
                None => widths.push((unit.name.as_str(), ab)),
            }
        }
    }
    widths
}

/// Every unit of `spec` with its port widths with a format per group, in the order of
/// [`Micro::all_units`]: the stage programs' ([`stage_unit_widths`]), then the camera
/// unit's and the traversal unit's (their module docs).
pub(crate) fn unit_widths(
    spec: &'static DesignSpec,
    f: &SignalFormats,
    algorithm: Algorithm,
    paths: Paths,
) -> Vec<(String, (u32, u32))> {
    let mut widths: Vec<(String, (u32, u32))> = stage_unit_widths(spec, f, algorithm, paths)
        .into_iter()
        .map(|(n, w)| (n.to_string(), w))
        .collect();
    if spec.camera.is_some() {
        widths.extend(camera::camera_unit_widths(f));
    }
    if let Some(t) = spec.traversal {
        widths.extend(traversal::traversal_unit_widths(t, f));
    }
    widths
}

impl Micro {
    /// Elaborate `design` for the paths in use.
    pub fn new(
        design: Design,
        format: Format,
        algorithm: Algorithm,
        paths: impl Into<Paths>,
    ) -> Micro {
        Micro::on(design, format, algorithm, paths, design.device.dsp_kind)
    }

    /// Elaborate `design` with its units' resources counted on `dsp` slices.
    pub fn on(
        design: Design,
        format: Format,
        algorithm: Algorithm,
        paths: impl Into<Paths>,
        dsp: DspKind,
    ) -> Micro {
        Micro::tuned(design, TunedFormat::Uniform(format), algorithm, paths, dsp)
    }

    /// Elaborate `design` in one format or with a format per signal group. Per group, each
    /// unit is built at the widest operands its operations put on its ports
    /// ([`crate::tuning::cost`]), which sets its resources and its timing (a product's
    /// DSP48E cascade, a recurrence's steps): the stage programs' units, the camera unit's
    /// ([`camera`]) and the traversal unit's, whose block RAM and memory records are sized
    /// by their groups' words too ([`traversal`]). Every group in one fixed format gives that
    /// format's figures (tests `uniform_costs_the_uniform_design`,
    /// `uniform_times_the_uniform_design`, `uniform_formats_elaborate_as_the_uniform_design`).
    pub fn tuned(
        design: Design,
        format: TunedFormat,
        algorithm: Algorithm,
        paths: impl Into<Paths>,
        dsp: DspKind,
    ) -> Micro {
        let spec = design.spec();
        let paths = supported(paths.into(), spec);
        let tuned = format;
        let signals = match format {
            TunedFormat::Signals(s) => Some(s),
            TunedFormat::Uniform(_) => None,
        };
        let format = match format {
            TunedFormat::Uniform(f) => f,
            TunedFormat::Signals(s) => Format::Fixed(s.nominal()),
        };
        let widths = match &signals {
            Some(s) => stage_unit_widths(spec, s, algorithm, paths),
            None => Vec::new(),
        };
        let unit_widths = |unit: &UnitSpec| {
            widths
                .iter()
                .find(|(n, _)| *n == unit.name)
                .map(|(_, w)| *w)
        };
        let mut units: Vec<UnitInfo> = Vec::new();
        let mut stages: [Vec<StageT>; PATHS] = Default::default();
        for tag in ShapeTag::ALL {
            let pi = path_index(tag);
            if !paths[pi] {
                continue;
            }
            for (s, steps) in program(tag, algorithm).iter().enumerate() {
                let base_cycles = if s == 2 { spec.stage3_cycles } else { 1 };
                let mut st = StageT {
                    base_cycles,
                    steps: Vec::new(),
                };
                for step in steps.iter() {
                    let mut ops = Vec::new();
                    for &op in step.iter() {
                        let unit = spec.unit_of(op);
                        let at = unit_widths(unit).map(BuiltAt::Ports);
                        let t = match at {
                            Some(at) => overridden(unit, unit_timing_at(unit.kind, unit.build, at)),
                            None => op_timing(op, unit, format),
                        };
                        let idx = match units.iter().position(|u| u.name == unit.name) {
                            Some(i) => i,
                            None => {
                                let build = match unit.build {
                                    UnitBuild::Registered => "registered DSP48E",
                                    b => b.id(),
                                }
                                .to_string();
                                let multipliers = unit.kind.multipliers();
                                let at = at.unwrap_or(BuiltAt::Format(format));
                                let r = unit_resources_at(unit.kind, unit.build, at, dsp);
                                units.push(UnitInfo {
                                    name: unit.name.clone(),
                                    kind: unit.kind,
                                    build,
                                    latency_cycles: t.latency_cycles,
                                    initiation_interval_cycles: t.initiation_interval_cycles,
                                    multipliers,
                                    dsp48e: r.dsp,
                                    luts: r.luts,
                                    flip_flops: r.flip_flops,
                                    ops: Vec::new(),
                                });
                                units.len() - 1
                            }
                        };
                        units[idx].ops.push(format!("{} {}", tag.name(), op.name()));
                        ops.push(OpT {
                            unit: u8::try_from(idx).expect("fewer than 256 units"),
                            latency_cycles: t.latency_cycles,
                            ii_cycles: t.initiation_interval_cycles,
                        });
                    }
                    st.steps.push(ops);
                }
                stages[pi].push(st);
            }
        }
        Micro {
            spec,
            units,
            camera: spec.camera.map(|c| CameraMicro::new(c, tuned, dsp)),
            stages,
            paths: paths.0,
            traversal: spec.traversal.map(|t| TraversalMicro::new(t, tuned, dsp)),
        }
    }

    /// The lanes of stages 2-5: one per shape path in use, or one for all (the paths it
    /// serves and its hierarchical name).
    pub fn lanes(&self) -> Vec<(Vec<usize>, String)> {
        if self.spec.lane_per_path() {
            ShapeTag::ALL
                .into_iter()
                .filter(|t| self.paths[path_index(*t)])
                .map(|t| (vec![path_index(t)], format!("top.accel.pipe.{}", t.name())))
                .collect()
        } else {
            vec![(
                (0..PATHS).filter(|&p| self.paths[p]).collect(),
                "top.accel.pipe".to_string(),
            )]
        }
    }

    /// Depth of the FIFO after stage `s` (0-based) of a lane serving `paths`: 2, plus for
    /// pipelined stages the tests inside that stage's units.
    pub fn stage_fifo_depth(&self, paths: &[usize], s: usize) -> usize {
        if let Some(d) = self.spec.stage_fifo_depth {
            return d;
        }
        if !self.spec.pipelined_stages {
            return 2;
        }
        let depth = paths
            .iter()
            .map(|&p| {
                self.stages[p][s]
                    .steps
                    .iter()
                    .map(|st| st.iter().map(|o| o.latency_cycles).max().unwrap_or(0))
                    .sum::<u32>()
            })
            .max()
            .unwrap_or(0);
        2 + depth as usize
    }

    /// Every unit: the pipeline's, then the camera unit's, then the traversal unit's.
    pub fn all_units(&self) -> impl Iterator<Item = &UnitInfo> {
        self.units
            .iter()
            .chain(self.camera.iter().flat_map(|c| c.units.iter()))
            .chain(self.traversal.iter().flat_map(|t| t.units.iter()))
    }

    /// Multipliers instantiated (sum over units).
    pub fn multipliers(&self) -> u32 {
        self.all_units().map(|u| u.multipliers).sum()
    }

    /// DSP slices instantiated.
    pub fn dsp48e(&self) -> u32 {
        self.all_units().map(|u| u.dsp48e).sum()
    }

    /// DSP slices, LUTs and flip-flops of the units.
    pub fn resources(&self) -> Resources {
        self.all_units()
            .map(|u| Resources {
                dsp: u.dsp48e,
                luts: u.luts,
                flip_flops: u.flip_flops,
            })
            .sum()
    }
}

/// A preset as `rtaccel presets` lists it (figures for a plane-and-sphere scene).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PresetInfo {
    /// Contract name.
    pub name: &'static str,
    /// Clock in MHz (`None`: did not meet timing).
    pub clock_mhz: Option<f64>,
    /// Target part and its DSP48E budget.
    pub device: Device,
    /// Format of the listed figures.
    pub format: String,
    /// Algorithm of the listed figures.
    pub algorithm: &'static str,
    /// Multipliers of the instantiated units (plane and sphere paths).
    pub multipliers: u32,
    /// DSP slices of those multipliers.
    pub dsp48e: u32,
    /// LUTs of the units (estimate).
    pub luts: u32,
    /// Flip-flops of the units (estimate).
    pub flip_flops: u32,
    /// The seed's multiplier figure (section 5).
    pub seed_multipliers: Option<u32>,
    /// Whether the DSP slices, LUTs and flip-flops all fit the device.
    pub fits: bool,
    /// Each unit with its latency and initiation interval.
    pub units: Vec<UnitInfo>,
    /// Its figures, each calibrated or predicted, with their inputs.
    pub figures: Vec<Figure>,
}

impl fmt::Display for PresetInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let clock = self
            .clock_mhz
            .map_or("no timing closure".to_string(), |c| format!("{c} MHz"));
        let seed = self
            .seed_multipliers
            .map_or(String::new(), |s| format!(", seed: {s}"));
        let fits = if self.fits {
            "fits".to_string()
        } else {
            format!(
                "does not fit ({} {}, {} LUTs, {} flip-flops available)",
                self.device.dsp_slices,
                self.device.dsp_kind,
                self.device.luts,
                self.device.flip_flops
            )
        };
        writeln!(
            f,
            "{}: {clock}, {} multipliers = {} DSP48E, {} LUTs, {} flip-flops in {} {}{seed}; {fits} on {}",
            self.name,
            self.multipliers,
            self.dsp48e,
            self.luts,
            self.flip_flops,
            self.format,
            self.algorithm,
            self.device.name
        )?;
        for u in &self.units {
            writeln!(
                f,
                "  {:<32} {:<12} {:<18} latency {:>2} cycles, II {:>2}, {} multipliers",
                u.name,
                format!("{:?}", u.kind),
                u.build,
                u.latency_cycles,
                u.initiation_interval_cycles,
                u.multipliers
            )?;
        }
        for fig in &self.figures {
            writeln!(
                f,
                "  {} {} = {} ({})",
                fig.provenance.name(),
                fig.name,
                fig.value,
                fig.inputs
            )?;
        }
        Ok(())
    }
}

/// Every preset for a plane-and-sphere scene in `format` with `algorithm` (`rtaccel presets`
/// uses the seed's `q16.16`, `textbook`).
///
/// ```
/// use modules::accel::presets;
/// use modules::Algorithm;
/// let list = presets("q16.16".parse().unwrap(), Algorithm::Textbook);
/// let dsp: Vec<u32> = list[..4].iter().map(|p| p.dsp48e).collect();
/// // 32 and 44 are calibrated (the unit sharing was chosen to give the seed's counts); 80 is
/// // predicted (the seed: 64, all of the device, did not fit).
/// assert_eq!(dsp, [80, 32, 44, 80]);
/// assert!(!list[0].fits && list[1].fits);
/// ```
pub fn presets(format: Format, algorithm: Algorithm) -> Vec<PresetInfo> {
    Design::shipped()
        .iter()
        .map(|&d| design_info(d, format, algorithm))
        .collect()
}

/// The design's units counted on every part of the device library: `(part, resources, fits)`.
pub fn fit_per_device(
    d: Design,
    format: TunedFormat,
    algorithm: Algorithm,
    paths: impl Into<Paths>,
) -> Vec<(Device, Resources, bool)> {
    let paths = paths.into();
    resources::PARTS
        .iter()
        .map(|p| {
            let m = Micro::tuned(d, format, algorithm, paths, p.dsp_kind);
            let r = m.resources();
            let bram = m
                .traversal
                .as_ref()
                .is_none_or(|t| t.block_ram_kbits() <= u64::from(p.block_ram_kbits));
            (p, r, r.fits(p) && bram)
        })
        .collect()
}

/// What `rtaccel presets` lists for one design.
pub fn design_info(d: Design, format: Format, algorithm: Algorithm) -> PresetInfo {
    let m = Micro::new(d, format, algorithm, [true, true]);
    let r = m.resources();
    PresetInfo {
        name: d.name(),
        clock_mhz: d.clock_mhz(),
        device: d.device(),
        format: format.to_string(),
        algorithm: algorithm.name(),
        multipliers: m.multipliers(),
        dsp48e: r.dsp,
        luts: r.luts,
        flip_flops: r.flip_flops,
        seed_multipliers: d.seed_multipliers(),
        fits: r.fits(d.device()),
        figures: preset_figures(d, m.dsp48e()),
        units: m.all_units().cloned().collect(),
    }
}
