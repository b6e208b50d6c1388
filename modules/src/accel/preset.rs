//! The seed's three microarchitectures and ours, as presets; the elaborated microarchitecture
//! (units, lanes, stage programs) for a format, an algorithm and the shape paths a scene uses.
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
//! A test that misses at s3 (or s4) leaves the pipeline from that stage (the seed's figure
//! 10: the paths branch on hit or miss); the collector still takes results in issue order.
//!
//! # Presets
//! | preset | clock | multipliers | stages | units |
//! |---|---|---|---|---|
//! | `seed-naive` | none (did not meet timing) | one unit per operation | one test per stage | combinational products, iterative divider and root |
//! | `seed-shared` | 60 MHz | two dot-product units and two multipliers shared by both paths | one test per stage | same |
//! | `seed-parallel` | 64 MHz | the sphere path's own (two dots, two multipliers), the plane path's one dot unit | a plane and a sphere test per stage (two lanes); s3 split in two | same |
//! | `pipelined` | 200 MHz (stated) | one unit per operation | a new test every cycle per lane | registered DSP48E, pipelined divider and root |

use std::fmt;
use std::str::FromStr;

use serde::Serialize;

use super::provenance::{preset_figures, Figure};
use super::timing::{self, Implementation, MultiplierStyle, UnitTiming};
use crate::algorithm::Algorithm;
use crate::arith::format::Format;
use crate::geom::ShapeTag;

/// A preset microarchitecture (contract names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Preset {
    /// The seed's first design: a unit per operation; 64 multipliers, did not meet timing.
    #[serde(rename = "seed-naive")]
    SeedNaive,
    /// The seed's second design: multipliers shared between the shape tests, 60 MHz, 32.
    #[serde(rename = "seed-shared")]
    SeedShared,
    /// The seed's third design: deeper pipeline, two shape tests in parallel, 64 MHz, 44.
    #[serde(rename = "seed-parallel")]
    SeedParallel,
    /// Ours: registered multipliers, pipelined units, one test per cycle.
    #[serde(rename = "pipelined")]
    Pipelined,
}

impl Preset {
    /// Every preset, in the seed's order.
    pub const ALL: [Preset; 4] = [
        Preset::SeedNaive,
        Preset::SeedShared,
        Preset::SeedParallel,
        Preset::Pipelined,
    ];

    /// The contract name (`seed-naive`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Preset::SeedNaive => "seed-naive",
            Preset::SeedShared => "seed-shared",
            Preset::SeedParallel => "seed-parallel",
            Preset::Pipelined => "pipelined",
        }
    }

    pub(crate) fn spec(self) -> PresetSpec {
        let seed = |clock_mhz, sharing, s3_cycles| PresetSpec {
            clock_mhz,
            device: XC5VLX110T,
            style: MultiplierStyle::Combinational,
            recurrences: Implementation::Iterative,
            sharing,
            pipelined_stages: false,
            s3_cycles,
            id_fifo_capacity: 8,
        };
        match self {
            Preset::SeedNaive => seed(None, Sharing::PerOperation, 1),
            Preset::SeedShared => seed(Some(60.0), Sharing::Shared, 1),
            Preset::SeedParallel => seed(Some(64.0), Sharing::PerPath, 2),
            Preset::Pipelined => PresetSpec {
                clock_mhz: Some(200.0),
                device: XC5VSX95T,
                style: MultiplierStyle::Registered,
                recurrences: Implementation::Pipelined,
                sharing: Sharing::PerOperation,
                pipelined_stages: true,
                s3_cycles: 1,
                id_fifo_capacity: 64,
            },
        }
    }

    /// The seed's reported multiplier figure (section 5), if any.
    pub fn seed_multipliers(self) -> Option<u32> {
        match self {
            Preset::SeedNaive => Some(64),
            Preset::SeedShared => Some(32),
            Preset::SeedParallel => Some(44),
            Preset::Pipelined => None,
        }
    }

    /// Clock frequency in MHz; `None` for a design that did not meet timing (`seed-naive`).
    pub fn clock_mhz(self) -> Option<f64> {
        self.spec().clock_mhz
    }

    /// The clock used to turn cycles into time: the preset's, or for `seed-naive` (no timing
    /// closure) the 60 MHz of its re-architected successor, so that its cycles compare.
    pub fn nominal_clock_mhz(self) -> f64 {
        self.clock_mhz().unwrap_or(60.0)
    }

    /// The FPGA the preset targets.
    pub fn device(self) -> Device {
        self.spec().device
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A preset name that is not one of [`Preset::ALL`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown preset `{0}` (expected seed-naive, seed-shared, seed-parallel or pipelined)")]
pub struct PresetError(pub String);

impl FromStr for Preset {
    type Err = PresetError;
    fn from_str(s: &str) -> Result<Self, PresetError> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s.trim())
            .ok_or_else(|| PresetError(s.to_string()))
    }
}

/// An FPGA and its multiplier budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Device {
    /// Part name.
    pub name: &'static str,
    /// DSP48E slices (25 x 18 multipliers) on the part.
    pub dsp48e: u32,
}

/// The seed's part: Virtex-5 LX110T (XUPV5 board), 64 DSP48E slices (DS100): the "64
/// multipliers" of section 5 are all of them.
pub const XC5VLX110T: Device = Device {
    name: "XC5VLX110T",
    dsp48e: 64,
};

/// A DSP-rich Virtex-5 for the pipelined design: SX95T, 640 DSP48E slices (DS100).
pub const XC5VSX95T: Device = Device {
    name: "XC5VSX95T",
    dsp48e: 640,
};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sharing {
    /// A unit per operation.
    PerOperation,
    /// Units shared by both paths; one test per stage.
    Shared,
    /// Each path its own units and its own lane.
    PerPath,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct PresetSpec {
    pub clock_mhz: Option<f64>,
    pub device: Device,
    pub style: MultiplierStyle,
    pub recurrences: Implementation,
    pub sharing: Sharing,
    /// A stage accepts a new test every cycle (its units are pipelined); otherwise a stage
    /// holds its test until its units finish (the seed: "one inhabiting each stage").
    pub pipelined_stages: bool,
    /// Cycles of stage 3 (2 = the seed's split critical stage).
    pub s3_cycles: u32,
    pub id_fifo_capacity: usize,
}

impl PresetSpec {
    /// Whether each path has its own lane of stages (two tests per stage).
    pub fn lane_per_path(&self) -> bool {
        self.sharing == Sharing::PerPath || self.pipelined_stages
    }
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
}

impl UnitKind {
    /// Multipliers the unit instantiates.
    pub fn multipliers(self) -> u32 {
        match self {
            UnitKind::DotProduct | UnitKind::Scale => 3,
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
}

impl Op {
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
        }
    }
    /// The unit kind that performs it, as a private unit.
    fn kind(self) -> UnitKind {
        match self {
            Op::PlaneDen | Op::PlaneNum | Op::SphereB | Op::SphereMm | Op::SphereVv => {
                UnitKind::DotProduct
            }
            Op::SphereR2 | Op::SphereB2 => UnitKind::Multiplier,
            Op::PlanePoint | Op::SpherePoint | Op::SphereV => UnitKind::Scale,
            Op::PlaneDiv | Op::SphereDiv => UnitKind::Divider,
            Op::SphereSqrt => UnitKind::Sqrt,
        }
    }
    /// Private unit name, under the path.
    fn private_name(self) -> &'static str {
        match self {
            Op::PlaneDen => "dot_den",
            Op::PlaneNum => "dot_num",
            Op::PlaneDiv => "div",
            Op::PlanePoint => "point",
            Op::SphereB => "dot_b",
            Op::SphereMm => "dot_mm",
            Op::SphereR2 => "mul_r2",
            Op::SphereB2 => "mul_b2",
            Op::SphereV => "scale_v",
            Op::SphereVv => "dot_vv",
            Op::SphereSqrt => "sqrt",
            Op::SphereDiv => "div",
            Op::SpherePoint => "point",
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
    }
}

/// Which unit performs `op` of path `tag` (name and kind), per the preset's sharing.
fn unit_for(sharing: Sharing, tag: ShapeTag, op: Op) -> (String, UnitKind) {
    let path = tag.name();
    match sharing {
        Sharing::PerOperation => (
            format!("top.accel.pipe.{path}.{}", op.private_name()),
            op.kind(),
        ),
        Sharing::Shared => {
            let (n, k) = match op {
                Op::PlaneDen | Op::SphereB | Op::SphereVv | Op::PlanePoint | Op::SpherePoint => {
                    ("dot0", UnitKind::DotProduct)
                }
                Op::PlaneNum | Op::SphereMm | Op::SphereV => ("dot1", UnitKind::DotProduct),
                Op::SphereR2 => ("mul0", UnitKind::Multiplier),
                Op::SphereB2 => ("mul1", UnitKind::Multiplier),
                Op::PlaneDiv | Op::SphereDiv => ("div", UnitKind::Divider),
                Op::SphereSqrt => ("sqrt", UnitKind::Sqrt),
            };
            (format!("top.accel.pipe.{n}"), k)
        }
        Sharing::PerPath => {
            let (n, k) = match op {
                Op::PlaneDen | Op::PlaneNum | Op::PlanePoint => ("dot0", UnitKind::DotProduct),
                Op::SphereB | Op::SphereVv | Op::SpherePoint => ("dot0", UnitKind::DotProduct),
                Op::SphereMm | Op::SphereV => ("dot1", UnitKind::DotProduct),
                Op::SphereR2 => ("mul0", UnitKind::Multiplier),
                Op::SphereB2 => ("mul1", UnitKind::Multiplier),
                Op::PlaneDiv | Op::SphereDiv => ("div", UnitKind::Divider),
                Op::SphereSqrt => ("sqrt", UnitKind::Sqrt),
            };
            (format!("top.accel.pipe.{path}.{n}"), k)
        }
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
    /// DSP48E slices for those multipliers in the format.
    pub dsp48e: u32,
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
    pub spec: PresetSpec,
    pub units: Vec<UnitInfo>,
    /// Per path (index `path_index`): stages s1..s5.
    pub stages: [Vec<StageT>; 2],
    pub paths: [bool; 2],
}

/// Index of a path in per-path arrays.
#[inline]
pub(crate) fn path_index(tag: ShapeTag) -> usize {
    match tag {
        ShapeTag::Sphere => 0,
        ShapeTag::Plane => 1,
    }
}

fn op_timing(op: Op, spec: &PresetSpec, format: Format) -> UnitTiming {
    match op.kind() {
        UnitKind::DotProduct => timing::dot_product(format, spec.style),
        UnitKind::Multiplier => timing::multiplier(format, spec.style),
        UnitKind::Scale => timing::scale3(format, spec.style),
        UnitKind::Divider => timing::divider(format, spec.recurrences),
        UnitKind::Sqrt => timing::sqrt(format, spec.recurrences),
    }
}

impl Micro {
    /// Elaborate `preset` for the paths in use.
    pub fn new(preset: Preset, format: Format, algorithm: Algorithm, paths: [bool; 2]) -> Micro {
        let spec = preset.spec();
        let mut units: Vec<UnitInfo> = Vec::new();
        let mut stages: [Vec<StageT>; 2] = [Vec::new(), Vec::new()];
        for tag in [ShapeTag::Sphere, ShapeTag::Plane] {
            let pi = path_index(tag);
            if !paths[pi] {
                continue;
            }
            for (s, steps) in program(tag, algorithm).iter().enumerate() {
                let base_cycles = if s == 2 { spec.s3_cycles } else { 1 };
                let mut st = StageT {
                    base_cycles,
                    steps: Vec::new(),
                };
                for step in steps.iter() {
                    let mut ops = Vec::new();
                    for &op in step.iter() {
                        let (name, kind) = unit_for(spec.sharing, tag, op);
                        let idx = match units.iter().position(|u| u.name == name) {
                            Some(i) => i,
                            None => {
                                let build = match kind {
                                    UnitKind::Divider | UnitKind::Sqrt => {
                                        spec.recurrences.name().to_string()
                                    }
                                    _ => match spec.style {
                                        MultiplierStyle::Combinational => "combinational",
                                        MultiplierStyle::Registered => "registered DSP48E",
                                    }
                                    .to_string(),
                                };
                                let multipliers = kind.multipliers();
                                units.push(UnitInfo {
                                    name,
                                    kind,
                                    build,
                                    latency_cycles: op_timing(op, &spec, format).latency_cycles,
                                    initiation_interval_cycles: op_timing(op, &spec, format)
                                        .initiation_interval_cycles,
                                    multipliers,
                                    dsp48e: multipliers * timing::multiplier_dsp48e(format),
                                    ops: Vec::new(),
                                });
                                units.len() - 1
                            }
                        };
                        units[idx].ops.push(format!("{} {}", tag.name(), op.name()));
                        let t = op_timing(op, &spec, format);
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
            stages,
            paths,
        }
    }

    /// The lanes of stages 2-5: one per shape path in use, or one for both (the paths it
    /// serves and its hierarchical name).
    pub fn lanes(&self) -> Vec<(Vec<usize>, String)> {
        if self.spec.lane_per_path() {
            (0..2)
                .filter(|&p| self.paths[p])
                .map(|p| {
                    let tag = if p == 0 { "sphere" } else { "plane" };
                    (vec![p], format!("top.accel.pipe.{tag}"))
                })
                .collect()
        } else {
            vec![(
                (0..2).filter(|&p| self.paths[p]).collect(),
                "top.accel.pipe".to_string(),
            )]
        }
    }

    /// Depth of the FIFO after stage `s` (0-based) of a lane serving `paths`: 2, plus for
    /// pipelined stages the tests inside that stage's units.
    pub fn stage_fifo_depth(&self, paths: &[usize], s: usize) -> usize {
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

    /// Multipliers instantiated (sum over units).
    pub fn multipliers(&self) -> u32 {
        self.units.iter().map(|u| u.multipliers).sum()
    }

    /// DSP48E slices instantiated.
    pub fn dsp48e(&self) -> u32 {
        self.units.iter().map(|u| u.dsp48e).sum()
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
    /// DSP48E slices of those multipliers.
    pub dsp48e: u32,
    /// The seed's multiplier figure (section 5).
    pub seed_multipliers: Option<u32>,
    /// Whether the DSP48E slices fit the device.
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
            format!("does not fit ({} DSP48E available)", self.device.dsp48e)
        };
        writeln!(
            f,
            "{}: {clock}, {} multipliers = {} DSP48E in {} {}{seed}; {fits} on {}",
            self.name, self.multipliers, self.dsp48e, self.format, self.algorithm, self.device.name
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
/// let dsp: Vec<u32> = list.iter().map(|p| p.dsp48e).collect();
/// // 32 and 44 are calibrated (the unit sharing was chosen to give the seed's counts); 80 is
/// // predicted (the seed: 64, all of the device, did not fit).
/// assert_eq!(dsp, [80, 32, 44, 80]);
/// assert!(!list[0].fits && list[1].fits);
/// ```
pub fn presets(format: Format, algorithm: Algorithm) -> Vec<PresetInfo> {
    Preset::ALL
        .into_iter()
        .map(|p| {
            let m = Micro::new(p, format, algorithm, [true, true]);
            PresetInfo {
                name: p.name(),
                clock_mhz: p.clock_mhz(),
                device: p.device(),
                format: format.to_string(),
                algorithm: algorithm.name(),
                multipliers: m.multipliers(),
                dsp48e: m.dsp48e(),
                seed_multipliers: p.seed_multipliers(),
                fits: m.dsp48e() <= p.device().dsp48e,
                figures: preset_figures(p, m.dsp48e()),
                units: m.units,
            }
        })
        .collect()
}
