//! Microarchitectures as data: a design file (TOML) gives the clock, the lanes, each unit's kind,
//! build and operations (and so how units are shared), FIFO depths, ObjectCache slots, rays in
//! flight, the link, where rays are generated and the target device. The shipped presets are
//! the files of the repository's `designs/` folder, embedded in the binary and loaded by the
//! same code as a user's file.
//!
//! # The file
//! ```toml
//! name = "my-design"              # letters, digits, - _ .
//! description = "what it is"
//! clock_mhz = 64                  # the clock cycles turn into time at
//! timing_closure = true           # false: the design did not meet timing (clock is nominal)
//! device = "XC5VLX110T"           # a part of the device library
//! lanes = 2                       # 1: both shape paths share one lane of stages 2-5; 2: a lane each
//! pipelined_stages = false        # true: a stage accepts a new test every cycle
//! stage3_cycles = 2               # base cycles of stage 3 (the seed split it in two)
//! rays_in_flight = 1              # rays the host may have unanswered
//! ray_generation = "host"         # where primary rays are generated: host or accelerator
//! object_cache_slots = 256
//! id_fifo_depth = 8
//! # stage_fifo_depth = 2          # absent: 2, plus for pipelined stages the tests inside their units
//! # seed_dsp48e = 44              # the seed's own figure, for comparison
//!
//! [link]
//! preset = "scemi"                # or "pcie"; or bytes_per_s, latency_ns, host_per_ray_ns
//!
//! # [camera]                      # only with ray_generation = "accelerator" (defaults shown)
//! # dot_product = "combinational" # combinational or registered
//! # divider = "iterative"         # iterative or pipelined
//! # sqrt = "iterative"            # iterative or pipelined
//!
//! [provenance]                    # optional: "calibrated: ..." or "predicted: ..."
//! clock = "calibrated: the seed's synthesis (section 5)"
//!
//! [[unit]]
//! name = "sphere.dot0"            # under top.accel.pipe
//! kind = "dot_product"            # dot_product, multiplier, scale, divider, sqrt
//! build = "combinational"         # combinational or registered (multipliers); iterative or pipelined
//! ops = ["sphere.b", "sphere.vv", "sphere.point"]
//! # latency_cycles = 3            # override the latency derived from the format
//! # initiation_interval_cycles = 1
//! ```
//! Every operation of both shape paths and both algorithms is bound to exactly one unit of a
//! kind that performs it (a dot-product unit also performs the scale operations):
//!
//! | operation | what | kind |
//! |---|---|---|
//! | `plane.den`, `plane.num` | `N·D`, `N·O` | dot product |
//! | `plane.div` | `t = num / den` | divider |
//! | `plane.point`, `sphere.point` | `O + t·D` | scale |
//! | `sphere.b`, `sphere.mm` | `m·D`, `m·m` | dot product |
//! | `sphere.r2`, `sphere.b2` | `r²`, `b²` | multiplier |
//! | `sphere.v`, `sphere.vv` | `v = m − b·D`, `v·v` (robust) | scale, dot product |
//! | `sphere.sqrt` | `√Δ` | square root |
//! | `sphere.div` | `c / q` (robust) | divider |
//!
//! # The traversal unit
//! A `[traversal]` table (with `[traversal.dram]`) gives the design a BVH traversal unit
//! ([`TraversalSpec`], [`DramSpec`]; what it does: [`crate::accel::traversal`]): the scene is
//! held in memory behind a node cache, not in the ObjectCache, so its size is not bounded by
//! `object_cache_slots`. `designs/bvh.toml` is the shipped one.
//!
//! # Ray generation on the accelerator
//! With `ray_generation = "accelerator"` (the seed's section 6 proposal) the design gains a
//! camera unit, `top.accel.camera`, with three units of its own (`[camera]`):
//! `top.accel.camera.dot` (dot product), `top.accel.camera.div` (divider) and
//! `top.accel.camera.sqrt` (square root), whose timing and DSP slices, LUTs and flip-flops
//! come from the same rules as the pipeline's units and count in the design's totals. The
//! host sends the camera once (location, direction, right, up, image width and height: 14
//! words of the format) and then a row request (one 32-bit word) per row of primary rays; the
//! unit generates each ray of the row bit-true in the format
//! ([`crate::datapath::camera`]) and feeds it into `top.accel.rx`, the path the host's ray
//! messages take. Shadow rays are still the host's. The camera's timing
//! (the timing rule, `accel/pipe.rs`): a row request delivered at cycle `a` is taken at `a + 1`; ray
//! `k` of the row starts at the latest of `a + 1`, the start of ray `k − 1` plus one cycle
//! and the read of the message `top.accel.rx`'s depth earlier (it needs a free slot to
//! write into), runs its steps on its units (their reservation tables: a unit used twice per
//! ray with an initiation interval of `n` cycles bounds the camera to a ray every `2n`
//! cycles), and is delivered to the issue logic when its last step is done.
//!
//! Unknown keys, values out of range, a build that does not suit its kind, an operation bound
//! to a unit of the wrong kind or twice, more lanes than shape paths, a depth of 0 and an
//! unknown device are refused with the file, line, column and key ([`DesignError`]).
//!
//! ```
//! use modules::accel::Design;
//! let d = Design::preset("seed-parallel").unwrap();
//! assert_eq!((d.clock_mhz, d.lanes, d.stage3_cycles), (64.0, 2, 2));
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../designs/seed-parallel.toml")).unwrap();
//! let faster = Design::parse("mine.toml", &text.replace("clock_mhz = 64", "clock_mhz = 100")).unwrap();
//! assert_eq!(faster.clock_mhz, 100.0);
//! let bad = Design::parse("bad.toml", &text.replace("lanes = 2", "lanes = 3")).unwrap_err();
//! assert_eq!(bad.line_column(), Some((8, 9)));
//! assert!(bad.to_string().starts_with("bad.toml:8:9: lanes: 3 lanes but only 2 shape paths"));
//! ```

mod check;
mod error;
mod file;
mod shipped;

use std::fmt;
use std::hash::{Hash, Hasher};
use std::ops::Deref;
use std::path::Path;
use std::str::FromStr;
use std::sync::{Arc, Mutex, OnceLock};

use serde::{Serialize, Serializer};

pub use error::{DesignError, LocatedDesignError};

use super::link::LinkParams;
use super::microarch::{Device, Op, UnitKind};
use super::provenance::Provenance;
use crate::geom::ShapeTag;

/// How a unit is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum UnitBuild {
    /// Products (and their adder trees) complete within the stage's cycle (the seed's).
    Combinational,
    /// DSP48E with its A/B, M and P registers: a fast clock, several cycles of latency.
    Registered,
    /// A digit recurrence reusing one stage: accepts an operand every `steps` cycles.
    Iterative,
    /// A digit recurrence with a stage per step: accepts an operand every cycle.
    Pipelined,
}

impl UnitBuild {
    /// Its name in a design file.
    pub fn id(self) -> &'static str {
        match self {
            UnitBuild::Combinational => "combinational",
            UnitBuild::Registered => "registered",
            UnitBuild::Iterative => "iterative",
            UnitBuild::Pipelined => "pipelined",
        }
    }

    pub(crate) fn from_id(s: &str) -> Option<UnitBuild> {
        [
            UnitBuild::Combinational,
            UnitBuild::Registered,
            UnitBuild::Iterative,
            UnitBuild::Pipelined,
        ]
        .into_iter()
        .find(|b| b.id() == s.trim())
    }

    /// Whether it builds a divider or a square root.
    pub fn is_recurrence(self) -> bool {
        matches!(self, UnitBuild::Iterative | UnitBuild::Pipelined)
    }
}

/// Where primary rays are generated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RayGeneration {
    /// The host generates every ray and sends it through the link (the seed).
    Host,
    /// A camera unit on the accelerator (`top.accel.camera`) generates the primary rays from
    /// the camera, sent once (the seed's section 6); the host sends a row request per row of
    /// primary rays and still generates and sends the shadow rays (they start at hit points).
    Accelerator,
}

impl RayGeneration {
    /// `"host"` or `"accelerator"`.
    pub fn name(self) -> &'static str {
        match self {
            RayGeneration::Host => "host",
            RayGeneration::Accelerator => "accelerator",
        }
    }
}

/// The camera unit's own units (`[camera]`), for a design generating rays on the accelerator:
/// a dot-product unit (the direction's three components, `v·v` and the normalising scale), a
/// divider (the pixel and row offsets, `1/len`) and a square root (`len`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct CameraSpec {
    /// The dot-product unit: combinational or registered.
    pub dot_product: UnitBuild,
    /// The divider: iterative or pipelined.
    pub divider: UnitBuild,
    /// The square root: iterative or pipelined.
    pub sqrt: UnitBuild,
}

/// The BVH traversal unit of a design (`[traversal]`, see [`crate::accel::traversal`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TraversalSpec {
    /// Rays the unit holds at once (the ray queue's slots), each with its own stack.
    pub ray_slots: usize,
    /// Entries of each ray's on-chip stack; a deeper walk spills entries to memory.
    pub stack_depth: usize,
    /// Slab test units (1 to 16; each tests one box a cycle, an interior node has two).
    pub slab_units: usize,
    /// On-chip registers for unbounded objects (planes), tested with every ray.
    pub unbounded_slots: usize,
    /// Node cache capacity in bytes (BRAM), a power of two.
    pub node_cache_bytes: usize,
    /// Node cache associativity (ways per set, LRU replacement).
    pub node_cache_ways: usize,
    /// Cycles from a node cache lookup to its data on a hit.
    pub node_cache_hit_cycles: u64,
    /// Object records are read through the node cache (else straight from memory).
    pub cache_records: bool,
    /// The memory behind the node cache and holding the objects.
    pub dram: DramSpec,
}

/// A DRAM channel as the traversal unit sees it (see [`crate::accel::traversal`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DramSpec {
    /// Where the figures come from: `"xupv5-ddr2"` (the preset) or `"custom"`.
    pub name: &'static str,
    /// Memory clock, MHz (data moves on both edges).
    pub clock_mhz: f64,
    /// Data bus width, bytes.
    pub bus_bytes: u64,
    /// Beats per burst (two a clock).
    pub burst_beats: u64,
    /// Memory clocks from a request's command to its first data beat (controller, row
    /// activate, CAS latency; closed-page).
    pub access_cycles: u64,
}

impl DramSpec {
    /// The seed board's memory: the XUPV5-LX110T's 64-bit DDR2 SODIMM run as DDR2-400
    /// (200 MHz, 3.2 GB/s peak), bursts of 4 beats (32 bytes), closed page: tRCD 3 + CL 3
    /// memory clocks (15 ns each, the JEDEC DDR2-400 3-3-3 bin) plus 12 clocks assumed for the
    /// memory controller's command and read-data pipeline, 18 clocks (90 ns) to the first beat.
    pub const XUPV5_DDR2: DramSpec = DramSpec {
        name: "xupv5-ddr2",
        clock_mhz: 200.0,
        bus_bytes: 8,
        burst_beats: 4,
        access_cycles: 18,
    };

    /// Bytes per burst.
    pub fn burst_bytes(&self) -> u64 {
        self.bus_bytes * self.burst_beats
    }

    /// Peak bandwidth, bytes per second.
    pub fn peak_bytes_per_s(&self) -> f64 {
        self.clock_mhz * 1e6 * 2.0 * self.bus_bytes as f64
    }
}

/// Where three of a design's figures come from.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignProvenance {
    /// The clock.
    pub clock: (Provenance, String),
    /// The DSP48E count (the unit binding).
    pub dsp48e: (Provenance, String),
    /// Stage 3's cycles.
    pub stage3: (Provenance, String),
}

/// One unit of a design file.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitSpec {
    /// Hierarchical name (`top.accel.pipe.sphere.dot0`).
    pub name: String,
    /// What it is.
    pub kind: UnitKind,
    /// How it is built.
    pub build: UnitBuild,
    /// The operations it performs.
    pub(crate) ops: Vec<Op>,
    /// Latency override, cycles.
    pub latency_cycles: Option<u32>,
    /// Initiation interval override, cycles.
    pub initiation_interval_cycles: Option<u32>,
}

/// A checked design file.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSpec {
    /// Its name (`seed-parallel`).
    pub name: String,
    /// One line on what it is.
    pub description: String,
    /// The file it came from (`designs/NAME.toml` for a shipped one).
    pub origin: String,
    /// The file's text, as read.
    pub source_text: Arc<str>,
    /// The clock cycles turn into time at, MHz.
    pub clock_mhz: f64,
    /// Whether the design met timing at that clock (`seed-naive` did not).
    pub timing_closure: bool,
    /// The target part.
    pub device: Device,
    /// Lanes of stages 2-5: 1 (shared by both shape paths) or 2 (one per path).
    pub lanes: u32,
    /// A stage accepts a new test every cycle (its units are pipelined); otherwise a stage
    /// holds its test until its units finish (the seed: "one inhabiting each stage").
    pub pipelined_stages: bool,
    /// Base cycles of stage 3 (2: the seed's split critical stage).
    pub stage3_cycles: u32,
    /// Rays the host may have unanswered (1: the seed's blocking host).
    pub rays_in_flight: usize,
    /// Where primary rays are generated.
    pub ray_generation: RayGeneration,
    /// The camera unit (`Some` exactly when rays are generated on the accelerator).
    pub camera: Option<CameraSpec>,
    /// ObjectCache slots.
    pub object_cache_slots: usize,
    /// IdFifo depth.
    pub id_fifo_depth: usize,
    /// Depth of every stage FIFO (`None`: 2, plus for pipelined stages the tests inside them).
    pub stage_fifo_depth: Option<usize>,
    /// The seed's reported DSP48E figure (section 5), for comparison.
    pub seed_dsp48e: Option<u32>,
    /// The host link.
    pub link: LinkParams,
    /// Where its figures come from.
    pub provenance: DesignProvenance,
    /// Its units.
    pub units: Vec<UnitSpec>,
    /// The BVH traversal unit (`[traversal]`): objects in memory behind a node cache instead
    /// of the ObjectCache.
    pub traversal: Option<TraversalSpec>,
}

impl DesignSpec {
    /// Whether each shape path has its own lane of stages (two tests per stage).
    pub fn lane_per_path(&self) -> bool {
        self.lanes == 2
    }

    /// Whether the design has units for the shape path `tag`: always for spheres and planes
    /// (checked when the file is read), for triangles if it binds their operations (all of
    /// them or none).
    pub fn has_path(&self, tag: ShapeTag) -> bool {
        match tag {
            ShapeTag::Sphere | ShapeTag::Plane => true,
            ShapeTag::Triangle => self.units.iter().any(|u| u.ops.contains(&Op::TriDen)),
        }
    }

    /// The unit performing `op` (every operation is bound: checked when the file is read).
    pub(crate) fn unit_of(&self, op: Op) -> &UnitSpec {
        self.units
            .iter()
            .find(|u| u.ops.contains(&op))
            .expect("a checked design binds every operation")
    }
}

/// A design: a handle to a checked [`DesignSpec`], cheap to copy. Designs live for the whole
/// process (a run reads a handful of files), so the handle is a `'static` reference.
#[derive(Clone, Copy)]
pub struct Design(&'static DesignSpec);

impl Design {
    /// Parses and checks design file `text`; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Design, DesignError> {
        Ok(Design::intern(Design::parse_spec(file, text)?))
    }

    /// Parses and checks without keeping the design (for callers that only check).
    pub fn parse_spec(file: &str, text: &str) -> Result<DesignSpec, DesignError> {
        let text: Arc<str> = Arc::from(text);
        let raw: file::DesignFile = toml::from_str(&text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let key = text
                .get(span.clone())
                .filter(|k| {
                    !k.is_empty()
                        && k.chars()
                            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
                })
                .unwrap_or("toml")
                .to_string();
            let message = e.message().trim().replace('\n', "; ");
            LocatedDesignError::at(file, &text, span, key, message)
        })?;
        check::check(file, &text, raw)
    }

    /// Reads and checks the design file at `path`.
    pub fn load(path: &Path) -> Result<Design, DesignError> {
        let text = std::fs::read_to_string(path).map_err(|e| DesignError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Design::parse(&path.display().to_string(), &text)
    }

    /// The shipped design `name` (`seed-parallel`, ...).
    pub fn preset(name: &str) -> Result<Design, DesignError> {
        Design::shipped()
            .iter()
            .find(|d| d.name == name.trim())
            .copied()
            .ok_or_else(|| DesignError::UnknownPreset {
                name: name.to_string(),
                known: Design::shipped()
                    .iter()
                    .map(|d| d.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Every shipped design: the seed's three and ours first, then the design exploration.
    pub fn shipped() -> &'static [Design] {
        static SHIPPED: OnceLock<Vec<Design>> = OnceLock::new();
        SHIPPED.get_or_init(|| {
            shipped::FILES
                .iter()
                .map(|(file, text)| {
                    Design::parse(&format!("designs/{file}"), text)
                        .unwrap_or_else(|e| panic!("a shipped design file is invalid: {e}"))
                })
                .collect()
        })
    }

    /// The seed's presets and ours, in the seed's order (the first four shipped designs).
    pub fn presets() -> &'static [Design] {
        &Design::shipped()[..4]
    }

    /// `seed-naive`.
    pub fn seed_naive() -> Design {
        Design::shipped()[0]
    }
    /// `seed-shared`.
    pub fn seed_shared() -> Design {
        Design::shipped()[1]
    }
    /// `seed-parallel`, the seed as measured (the default).
    pub fn seed_parallel() -> Design {
        Design::shipped()[2]
    }
    /// `pipelined`.
    pub fn pipelined() -> Design {
        Design::shipped()[3]
    }

    fn intern(spec: DesignSpec) -> Design {
        // The same file read twice gives the same handle.
        static INTERNED: Mutex<Vec<&'static DesignSpec>> = Mutex::new(Vec::new());
        let mut all = INTERNED.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(d) = all
            .iter()
            .find(|d| d.origin == spec.origin && d.source_text == spec.source_text)
        {
            return Design(d);
        }
        let d: &'static DesignSpec = Box::leak(Box::new(spec));
        all.push(d);
        Design(d)
    }

    /// The design's name.
    pub fn name(self) -> &'static str {
        &self.0.name
    }

    /// Clock in MHz; `None` for a design that did not meet timing (`seed-naive`).
    pub fn clock_mhz(self) -> Option<f64> {
        self.0.timing_closure.then_some(self.0.clock_mhz)
    }

    /// The clock used to turn cycles into time (for `seed-naive`, the 60 MHz of its
    /// re-architected successor, so that its cycles compare).
    pub fn nominal_clock_mhz(self) -> f64 {
        self.0.clock_mhz
    }

    /// The FPGA the design targets.
    pub fn device(self) -> Device {
        self.0.device
    }

    /// The seed's reported multiplier figure (section 5), if any.
    pub fn seed_multipliers(self) -> Option<u32> {
        self.0.seed_dsp48e
    }

    /// The checked file.
    pub fn spec(self) -> &'static DesignSpec {
        self.0
    }
}

impl Deref for Design {
    type Target = DesignSpec;
    fn deref(&self) -> &DesignSpec {
        self.0
    }
}

impl PartialEq for Design {
    /// The same design: the same text (wherever it was read from).
    fn eq(&self, other: &Design) -> bool {
        std::ptr::eq(self.0, other.0) || self.0.source_text == other.0.source_text
    }
}

impl Eq for Design {}

impl Hash for Design {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.0.name.hash(state);
    }
}

impl fmt::Debug for Design {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Design({})", self.0.name)
    }
}

impl fmt::Display for Design {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0.name)
    }
}

impl Serialize for Design {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0.name)
    }
}

impl FromStr for Design {
    type Err = DesignError;
    /// A shipped design by name.
    fn from_str(s: &str) -> Result<Design, DesignError> {
        Design::preset(s)
    }
}

impl Default for Design {
    /// `seed-parallel`.
    fn default() -> Design {
        Design::seed_parallel()
    }
}
