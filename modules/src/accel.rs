//! The seed's accelerator as connected TLM modules (seed report, sections 3-5).
//!
//! ```text
//! host ─shape msgs─> top.link.down ─> top.accel.loader ─> ObjectCache (top.accel.cache)
//! host ─ray msgs──> top.link.down ─> top.accel ──(ray, object)──> top.accel.pipe.s1 ─> s2..s5
//!                                     │  pushes ids ─> top.accel.idfifo          (per lane)
//!                                     └ top.accel.collect <── results ───────────────┘
//!                                          └─ least depth after the last object ─> top.link.up ─> host
//! ```
//!
//! [`Accelerator::elaborate`] builds what a scene needs (only the shape paths it uses, the
//! cache loaded through the `ShapeLoader`, `auto` resolved) for a [`Preset`] and a
//! [`Fidelity`]; [`Accelerator::find_intersections`] answers batches of rays with the nearest
//! hit of each, simulated time advancing across calls; [`Accelerator::stats`] gives cycles,
//! tests, time per test, link figures and the multiplier count of the instantiated units.
//!
//! ```
//! use glam::DVec3;
//! use modules::accel::{AccelConfig, Accelerator, Fidelity, Preset};
//! use modules::geom::{Ray, Shape};
//!
//! let scene = [
//!     Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 },
//!     Shape::Plane { normal: DVec3::Y, distance: -1.0 },
//! ];
//! let config = AccelConfig::new(Preset::SeedParallel);
//! let mut acc = Accelerator::elaborate(config.clone(), &scene).unwrap();
//! let hits = acc.find_intersections(&[Ray::new(DVec3::ZERO, DVec3::Z)]).unwrap();
//! assert_eq!((hits[0].unwrap().object, hits[0].unwrap().hit.t), (0, 8.0));
//! // The plane is parallel to the ray (a miss at s3); the sphere's square root sets the time:
//! // ray register 1 + s1 1 + s2 1 + s3 2 + √ 36 + s5 1 + second result 1 + answer 1 = 44.
//! let s = acc.stats();
//! assert_eq!((s.intersection_tests, s.cycles, s.multipliers, s.dsp48e), (2, 44, 11, 44));
//! // The same answers at every fidelity.
//! let mut lt = Accelerator::elaborate(AccelConfig { fidelity: Fidelity::Lt, ..config }, &scene).unwrap();
//! assert_eq!(lt.find_intersections(&[Ray::new(DVec3::ZERO, DVec3::Z)]).unwrap(), hits);
//! assert_eq!(lt.stats().cycles, 44);
//! ```
//!
//! # Cycle accounting
//! A ray delivered by the link at time `T` enters at cycle `a = ceil(T / period)`; the ray
//! register takes one cycle; test `k` (cache order) is issued at `a + 1 + k`; stage 1 takes
//! one cycle; stages 2-5 take their base cycles or their units' latencies (see [`preset`]);
//! a missing test leaves from the stage that decided it (s3, or s4 for a depth out of
//! range); the collector takes results in issue order, one per cycle, and answers one cycle
//! after the last one.
//! `cycles` sums, over time, the cycles in which at least one ray is inside the accelerator:
//! with a host that blocks on each ray (the seed), the sum of the rays' latencies.
//! `ns_per_test = cycles x period / tests`, the seed's measure.
//!
//! # Multipliers against the seed (q16.16, textbook, a plane and a sphere)
//! Each multiplier of a 32-bit format takes 4 DSP48E slices (25 x 18): `seed-naive` has 20
//! multipliers (80 slices: more than the XC5VLX110T's 64, so it does not fit; the seed saw all
//! 64 instantiated and no timing closure), `seed-shared` 8 (32 slices, the seed's 32),
//! `seed-parallel` 11 (44, the seed's 44). The seed's counts are DSP48E slices.
//!
//! # Figures (the seed workload, `examples/accel_bench.rs`, BENCHMARKS.md, "Model")
//! `scenes/seed.pov` at 320x240 ([`workload::seed`]): 280,112 tests (the seed: 280,916), q16.16
//! textbook, host blocking on each ray, Sce-Mi link:
//!
//! | preset | cycles / test | ns / test | end-to-end ns / test |
//! |---|---:|---:|---:|
//! | `seed-shared` (60 MHz) | 22.790 | 379.8 | 5079.9 |
//! | `seed-parallel` (64 MHz) | 22.225 | **347.3** (the seed: 363, −4.3%) | 5050.4 |
//! | `pipelined` (200 MHz) | 26.397 | 132.0 | 4832.0 |
//!
//! `Lt` gives the same cycles as `At` on this workload (0.000%); simulation wall time
//! `At` / `Untimed` 11.4x, `Lt` / `Untimed` 2.0x (least of 5 rounds on a shared 2-core
//! machine; 8-19x and 1.5-2.9x seen under load). Every calibrated parameter and its
//! source: BENCHMARKS.md, "Calibrated parameters and their sources".
//!
//! # Fidelities
//! - [`Fidelity::At`]: the modules as processes (see `at.rs`): every stage transfer a FIFO
//!   write, every unit operation a reservation of the unit's issue slots and a timed wait;
//!   shared units contend (first come, in the kernel's evaluation order), full FIFOs stall
//!   their writers, a full IdFifo stops the issue.
//! - [`Fidelity::Lt`]: the same stage programs and unit timings evaluated per test with
//!   reservation tables (older tests first), FIFO capacities ignored; the link is a blocking
//!   transport with delay annotation; the host runs ahead by up to [`AccelConfig::lt_quantum`]
//!   (`tlm::tlm::QuantumKeeper`). Where stages share a unit and a scene has many objects the
//!   arbitration order can make `At` a cycle slower per conflict.
//! - [`Fidelity::Untimed`]: the datapath alone: same answers, no time.
//!
//! The datapath result of a test is computed once (stage 1, or the untimed loop) by
//! [`Datapath::intersect`]; the timing only decides when it leaves.
//!
//! # Tracing and faults (`At`)
//! Probes (recorded when the kernel records; [`AccelConfig::trace_rays`] limits recording to
//! rays `A..B`): every FIFO's occupancy, `<unit>.busy`, `<stage>.state` (`idle`, `busy`,
//! `stalled`, `stuck`), `top.accel.cache.index`, `top.accel.ray`, `top.accel.object`,
//! `top.accel.best_t`, `top.accel.hit`; slices per ray on `top.accel.rays` and per
//! ray-object test on `top.accel.tests` (Perfetto). [`Fault`] hangs a unit or stalls a FIFO's
//! reader: the batch then fails with [`tlm::SimError::Deadlock`], naming each blocked process
//! and what it waits on.
#![allow(clippy::module_name_repetitions)]

mod at;
mod cache;
mod host_port;
mod link;
mod lt;
mod mutant;
mod pipe;
pub mod preset;
mod test_class;
pub mod timing;
pub mod workload;

use std::cell::RefCell;
use std::fmt;
use std::ops::Range;
use std::rc::Rc;
use std::str::FromStr;

use serde::Serialize;
use tlm::{Clock, Limits, SimError, SimTime, Simulation};

pub use cache::{CacheEntry, CacheFull, ObjectCache};
pub use host_port::{Answer, HostPort};
pub use link::{LinkParams, LinkPreset, MessageSizes};
pub use mutant::Mutant;
pub use preset::{presets, Device, Preset, PresetError, PresetInfo, UnitInfo, UnitKind};
pub use test_class::TestClass;

use crate::datapath::{Counters, Datapath, DpShape};
use crate::format::{FixedFormat, Format, FormatChoice, FormatError};
use crate::geom::{Hit, Ray, Shape, ShapeTag};
use crate::Algorithm;
use preset::Micro;

/// Timing fidelity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Fidelity {
    /// Approximately timed: every stage transfer and unit operation a timed transaction.
    At,
    /// Loosely timed: a ray's latency from the timing parameters, a quantum keeper.
    Lt,
    /// The datapath alone, no kernel, no time.
    Untimed,
}

impl Fidelity {
    /// `"at"`, `"lt"` or `"untimed"`.
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::At => "at",
            Fidelity::Lt => "lt",
            Fidelity::Untimed => "untimed",
        }
    }
}

impl fmt::Display for Fidelity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Fidelity {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "at" => Ok(Fidelity::At),
            "lt" => Ok(Fidelity::Lt),
            "untimed" => Ok(Fidelity::Untimed),
            _ => Err(format!(
                "unknown fidelity `{s}` (expected `at`, `lt` or `untimed`)"
            )),
        }
    }
}

/// Fault injection (`At` only), to see how a hung model is reported.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Fault {
    /// The unit (hierarchical name, e.g. `top.accel.pipe.sphere.sqrt`) completes `after_ops`
    /// operations, then hangs: the stage using it waits for ever on `<unit>.done`.
    StuckUnit {
        /// Unit name.
        unit: String,
        /// Operations completed before it hangs.
        after_ops: u64,
    },
    /// The process reading this FIFO (e.g. `top.accel.idfifo`) never reads it.
    StalledFifo {
        /// FIFO name.
        fifo: String,
    },
    /// A deliberate bug in the modeled behaviour (see [`Mutant`]).
    Mutant(Mutant),
}

/// How to build the accelerator.
#[derive(Clone, Debug, PartialEq)]
pub struct AccelConfig {
    /// Microarchitecture.
    pub preset: Preset,
    /// Datapath format (`auto` resolves from the scene and `rays_bound`).
    pub format: FormatChoice,
    /// Ray-sphere algorithm.
    pub algorithm: Algorithm,
    /// Timing fidelity.
    pub fidelity: Fidelity,
    /// Host link.
    pub link: LinkPreset,
    /// Rays the host may have unanswered (1: the seed's host, blocking on each).
    pub rays_in_flight: usize,
    /// ObjectCache slots (the seed: 256).
    pub cache_capacity: usize,
    /// IdFifo depth (`None`: the preset's, 8 for the seed's designs, 64 for `pipelined`).
    pub id_fifo_capacity: Option<usize>,
    /// Kernel limits for each run.
    pub limits: Limits,
    /// Least accepted depth (the host's tolerance).
    pub t_min: f64,
    /// Bound on `|ray origin coordinate|`, for `auto`.
    pub rays_bound: f64,
    /// Refuse a preset whose DSP48E slices exceed its device.
    pub check_device: bool,
    /// `Lt` quantum: how far the host may run ahead of the kernel.
    pub lt_quantum: SimTime,
    /// Record traces only while rays `A..B` (global ray indices) are in flight (`At`).
    pub trace_rays: Option<Range<u64>>,
    /// Fault injection (`At`).
    pub fault: Option<Fault>,
}

impl AccelConfig {
    /// The defaults with `preset`: q16.16, textbook, `At`, Sce-Mi, 1 ray in flight, 256 slots.
    pub fn new(preset: Preset) -> AccelConfig {
        AccelConfig {
            preset,
            format: FormatChoice::Exact(Format::Fixed(FixedFormat::Q16_16)),
            algorithm: Algorithm::Textbook,
            fidelity: Fidelity::At,
            link: LinkPreset::Scemi,
            rays_in_flight: 1,
            cache_capacity: 256,
            id_fifo_capacity: None,
            limits: Limits::default(),
            t_min: 0.0,
            rays_bound: 0.0,
            check_device: true,
            lt_quantum: SimTime::from_us(100),
            trace_rays: None,
            fault: None,
        }
    }
}

impl Default for AccelConfig {
    fn default() -> Self {
        AccelConfig::new(Preset::SeedParallel)
    }
}

/// The nearest hit of a ray: the object id (from the IdFifo) and the hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BestHit {
    /// Object id (load order).
    pub object: u32,
    /// Depth, point, shape tag.
    pub hit: Hit,
}

/// Why elaboration failed.
#[derive(Clone, Debug, PartialEq)]
pub enum ElabError {
    /// More objects than ObjectCache slots.
    TooManyObjects {
        /// Objects in the scene.
        objects: usize,
        /// Slots.
        capacity: usize,
    },
    /// The preset's DSP48E slices exceed its device.
    DoesNotFit {
        /// Preset.
        preset: Preset,
        /// Multipliers instantiated.
        multipliers: u32,
        /// DSP48E slices needed.
        dsp48e: u32,
        /// The device.
        device: Device,
    },
    /// `auto` could not pick a format.
    Format(FormatError),
    /// A new scene needs a shape path the elaboration did not instantiate.
    MissingPath(ShapeTag),
    /// A fault names no unit or FIFO of the elaboration.
    UnknownFaultTarget {
        /// The name given.
        name: String,
        /// The names available.
        available: Vec<String>,
    },
    /// A configuration value out of range.
    Config(String),
    /// Loading the scene did not finish.
    Load(String),
}

impl fmt::Display for ElabError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ElabError::TooManyObjects { objects, capacity } => write!(
                f,
                "the scene has {objects} objects but the ObjectCache has {capacity} slots; \
                 raise the limit with AccelConfig::cache_capacity (--cache-capacity {objects})"
            ),
            ElabError::DoesNotFit {
                preset,
                multipliers,
                dsp48e,
                device,
            } => write!(
                f,
                "preset {preset} does not fit the {}: its {multipliers} multipliers need \
                 {dsp48e} DSP48E slices, the device has {} (set AccelConfig::check_device = \
                 false to simulate it anyway)",
                device.name, device.dsp48e
            ),
            ElabError::Format(e) => write!(f, "{e}"),
            ElabError::MissingPath(t) => write!(
                f,
                "the new scene has a {} but this accelerator was elaborated without a {} path; \
                 elaborate again for this scene",
                t.name(),
                t.name()
            ),
            ElabError::UnknownFaultTarget { name, available } => write!(
                f,
                "fault injection names `{name}`, which is not in this elaboration (one of: {})",
                available.join(", ")
            ),
            ElabError::Config(m) => f.write_str(m),
            ElabError::Load(m) => write!(f, "loading the scene failed: {m}"),
        }
    }
}

impl std::error::Error for ElabError {}

impl From<FormatError> for ElabError {
    fn from(e: FormatError) -> Self {
        ElabError::Format(e)
    }
}

/// Why a batch failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunError {
    /// The kernel's error (a deadlock names every blocked process and what it waits on).
    Sim(SimError),
    /// The model broke an invariant (a result matched to the wrong IdFifo entry).
    Model(String),
    /// Too many rays in one batch (ids are 32-bit in the link messages).
    TooManyRays(usize),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Sim(e) => write!(f, "{e}"),
            RunError::Model(m) => write!(f, "model error: {m}"),
            RunError::TooManyRays(n) => write!(f, "a batch of {n} rays is too large"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<SimError> for RunError {
    fn from(e: SimError) -> Self {
        RunError::Sim(e)
    }
}

/// Figures of an accelerator so far (all batches).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AccelStats {
    /// Preset name.
    pub preset: &'static str,
    /// Fidelity.
    pub fidelity: &'static str,
    /// Format (resolved).
    pub format: String,
    /// Algorithm.
    pub algorithm: &'static str,
    /// Link preset.
    pub link: &'static str,
    /// The preset's clock (`None`: no timing closure).
    pub clock_mhz: Option<f64>,
    /// The clock cycles are converted with.
    pub nominal_clock_mhz: f64,
    /// Rays answered.
    pub rays: u64,
    /// Ray-object tests.
    pub intersection_tests: u64,
    /// Accelerator cycles with a ray inside (see the module docs).
    pub cycles: u64,
    /// `cycles / intersection_tests`.
    pub cycles_per_test: Option<f64>,
    /// `cycles x period`, ns.
    pub accel_busy_ns: f64,
    /// The seed's measure: `cycles x period / tests`, ns.
    pub ns_per_test: Option<f64>,
    /// Simulated time of all batches (host, link and accelerator), ns.
    pub end_to_end_ns: f64,
    /// `end_to_end_ns / tests`.
    pub end_to_end_ns_per_test: Option<f64>,
    /// Simulated time of loading the scene, ns.
    pub load_ns: f64,
    /// Link busy (serialising) time, host to accelerator, ns.
    pub link_down_busy_ns: f64,
    /// Link busy time, accelerator to host, ns.
    pub link_up_busy_ns: f64,
    /// The busier direction's busy time over the simulated time.
    pub link_utilisation: f64,
    /// Messages over the link (both directions).
    pub link_messages: u64,
    /// Bytes over the link (both directions).
    pub link_bytes: u64,
    /// Datapath exceptions (loading included).
    pub counters: Counters,
    /// Multipliers of the instantiated units.
    pub multipliers: u32,
    /// Their DSP48E slices.
    pub dsp48e: u32,
    /// The seed's figure for the preset.
    pub seed_multipliers: Option<u32>,
    /// Target device.
    pub device: Device,
    /// Whether the slices fit the device.
    pub fits: bool,
    /// Simulated time now, ns.
    pub sim_time_ns: f64,
    /// Per unit: operations and cycles lost waiting for it (contention).
    pub units: Vec<UnitStats>,
    /// Kernel process activations in the batches (simulation cost).
    pub kernel_activations: u64,
}

/// Use of one unit module.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct UnitStats {
    /// Hierarchical name.
    pub name: String,
    /// Operations performed.
    pub ops: u64,
    /// Cycles operations waited for the unit to be free (contention, initiation interval).
    pub contention_cycles: u64,
}

/// What an elaboration instantiated (`rtaccel check`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Elaboration {
    /// Preset.
    pub preset: Preset,
    /// The preset's clock.
    pub clock_mhz: Option<f64>,
    /// Device.
    pub device: Device,
    /// Format (resolved).
    pub format: String,
    /// Whether the format came from `auto`.
    pub format_auto: bool,
    /// Algorithm.
    pub algorithm: &'static str,
    /// Fidelity.
    pub fidelity: Fidelity,
    /// Link.
    pub link: LinkParams,
    /// Message sizes.
    pub messages: MessageSizes,
    /// Objects loaded.
    pub objects: usize,
    /// Spheres and planes among them.
    pub spheres: usize,
    /// Planes.
    pub planes: usize,
    /// ObjectCache slots.
    pub cache_capacity: usize,
    /// IdFifo depth.
    pub id_fifo_capacity: usize,
    /// Shape paths instantiated.
    pub paths: Vec<&'static str>,
    /// Units.
    pub units: Vec<UnitInfo>,
    /// Multipliers (sum over units).
    pub multipliers: u32,
    /// DSP48E slices.
    pub dsp48e: u32,
    /// Whether they fit the device.
    pub fits: bool,
    /// FIFOs (name, depth), `At` only.
    pub fifos: Vec<(String, usize)>,
    /// Processes, `At` only.
    pub processes: Vec<String>,
}

impl fmt::Display for Elaboration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let clock = self
            .clock_mhz
            .map_or("no timing closure".into(), |c| format!("{c} MHz"));
        writeln!(
            f,
            "preset {} ({clock}) on {}: {} multipliers = {} of {} DSP48E, {}",
            self.preset,
            self.device.name,
            self.multipliers,
            self.dsp48e,
            self.device.dsp48e,
            if self.fits { "fits" } else { "does not fit" }
        )?;
        writeln!(
            f,
            "format {}{}, algorithm {}, fidelity {}",
            self.format,
            if self.format_auto { " (auto)" } else { "" },
            self.algorithm,
            self.fidelity
        )?;
        writeln!(
            f,
            "link {}: {} B/s per direction, {} per message, host {} per ray; messages: shape {} bits, ray {} bits, result {} bits",
            self.link.name,
            self.link.bytes_per_s,
            self.link.latency(),
            self.link.host_per_ray(),
            self.messages.shape_bits,
            self.messages.ray_bits,
            self.messages.result_bits
        )?;
        writeln!(
            f,
            "objects {} ({} spheres, {} planes) in top.accel.cache ({} slots); top.accel.idfifo depth {}",
            self.objects, self.spheres, self.planes, self.cache_capacity, self.id_fifo_capacity
        )?;
        writeln!(f, "paths: {}", self.paths.join(", "))?;
        writeln!(f, "units:")?;
        for u in &self.units {
            writeln!(
                f,
                "  {} {:?} ({}): latency {} cycles, II {}, {} multipliers ({} DSP48E): {}",
                u.name,
                u.kind,
                u.build,
                u.latency_cycles,
                u.initiation_interval_cycles,
                u.multipliers,
                u.dsp48e,
                u.ops.join(", ")
            )?;
        }
        if !self.fifos.is_empty() {
            writeln!(f, "fifos:")?;
            for (n, c) in &self.fifos {
                writeln!(f, "  {n} depth {c}")?;
            }
            writeln!(f, "processes: {}", self.processes.join(", "))?;
        }
        Ok(())
    }
}

enum Engine {
    Untimed {
        shapes: Vec<(u32, DpShape)>,
        counts: at::Counts,
    },
    At {
        sim: Simulation,
        ctx: Rc<at::Ctx>,
        ports: at::AtPorts,
    },
    Lt {
        sim: Simulation,
        ctx: Rc<lt::LtCtx>,
    },
}

/// The accelerator: one simulation, its modules, and its figures.
pub struct Accelerator {
    config: AccelConfig,
    dp: Datapath,
    micro: Micro,
    elab: Elaboration,
    engine: Engine,
    clock: Clock,
    next_seq: u64,
    e2e: SimTime,
    load: SimTime,
    activations: u64,
}

fn paths_of(shapes: &[Shape]) -> [bool; 2] {
    [
        shapes.iter().any(|s| s.tag() == ShapeTag::Sphere),
        shapes.iter().any(|s| s.tag() == ShapeTag::Plane),
    ]
}

impl Accelerator {
    /// Build the accelerator for `shapes` and load them through the ShapeLoader.
    pub fn elaborate(config: AccelConfig, shapes: &[Shape]) -> Result<Accelerator, ElabError> {
        if config.rays_in_flight == 0 {
            return Err(ElabError::Config(
                "rays_in_flight must be at least 1".into(),
            ));
        }
        if config.cache_capacity == 0 {
            return Err(ElabError::Config(
                "cache_capacity must be at least 1".into(),
            ));
        }
        if let Some(d) = config.id_fifo_capacity {
            if d == 0 || d > 1 << 20 {
                return Err(ElabError::Config(format!(
                    "id_fifo_capacity must be between 1 and {} (got {d})",
                    1 << 20
                )));
            }
        }
        if shapes.len() > config.cache_capacity {
            return Err(ElabError::TooManyObjects {
                objects: shapes.len(),
                capacity: config.cache_capacity,
            });
        }
        if config.fault.is_some() && config.fidelity != Fidelity::At {
            return Err(ElabError::Config(
                "fault injection needs the `at` fidelity".into(),
            ));
        }
        let format = config
            .format
            .resolve(shapes, config.rays_bound, config.algorithm)?;
        let dp = Datapath::new(format, config.algorithm).with_t_range(config.t_min, f64::INFINITY);
        let paths = paths_of(shapes);
        let micro = Micro::new(config.preset, format, config.algorithm, paths);
        let device = config.preset.device();
        let fits = micro.dsp48e() <= device.dsp48e;
        if !fits && config.check_device {
            return Err(ElabError::DoesNotFit {
                preset: config.preset,
                multipliers: micro.multipliers(),
                dsp48e: micro.dsp48e(),
                device,
            });
        }
        let clock = Clock::from_mhz(config.preset.nominal_clock_mhz());
        let id_bits = (usize::BITS - (config.cache_capacity - 1).leading_zeros()).max(1);
        let sizes = MessageSizes::new(format, id_bits);
        let id_fifo_capacity = config
            .id_fifo_capacity
            .unwrap_or(micro.spec.id_fifo_capacity);
        let stuck = match &config.fault {
            Some(Fault::StuckUnit { unit, after_ops }) => {
                match micro.units.iter().position(|u| &u.name == unit) {
                    Some(i) => Some((i as u8, *after_ops)),
                    None => {
                        return Err(ElabError::UnknownFaultTarget {
                            name: unit.clone(),
                            available: micro.units.iter().map(|u| u.name.clone()).collect(),
                        })
                    }
                }
            }
            _ => None,
        };
        let period_ps = clock.period().as_ps();
        let link = link::Link::new(config.link, sizes);
        let mut load = SimTime::ZERO;
        let (engine, fifos, processes) = match config.fidelity {
            Fidelity::Untimed => {
                let mut counts = at::Counts::default();
                let shapes = load_untimed(&dp, shapes, &mut counts);
                (Engine::Untimed { shapes, counts }, Vec::new(), Vec::new())
            }
            Fidelity::At => {
                let mut sim = Simulation::new();
                sim.set_limits(config.limits);
                let h = sim.handle();
                let mutant = match &config.fault {
                    Some(Fault::Mutant(m)) => Some(*m),
                    _ => None,
                };
                let faults = at::Faults {
                    stalled_fifo: match &config.fault {
                        Some(Fault::StalledFifo { fifo }) => Some(fifo.clone()),
                        _ => None,
                    },
                    mutant,
                };
                let (ctx, ports) = at::build(
                    &h,
                    period_ps,
                    dp,
                    Mutant::at_micro(mutant, &micro),
                    config.cache_capacity,
                    Mutant::at_id_fifo(mutant, id_fifo_capacity),
                    link,
                    stuck,
                    faults,
                );
                if let Some(Fault::StalledFifo { fifo }) = &config.fault {
                    if !ports.fifos.iter().any(|(n, _)| n == fifo) {
                        return Err(ElabError::UnknownFaultTarget {
                            name: fifo.clone(),
                            available: ports.fifos.iter().map(|(n, _)| n.clone()).collect(),
                        });
                    }
                }
                at::spawn_load(&h, &ctx, &ports, shapes);
                sim.run().map_err(|e| ElabError::Load(e.to_string()))?;
                if ctx.cache.len() != shapes.len() || ctx.counts.load_errors.get() > 0 {
                    return Err(ElabError::Load(format!(
                        "{} of {} objects reached the cache",
                        ctx.cache.len(),
                        shapes.len()
                    )));
                }
                load = sim.now();
                let (f, p) = (ports.fifos.clone(), ports.processes.clone());
                (Engine::At { sim, ctx, ports }, f, p)
            }
            Fidelity::Lt => {
                let mut sim = Simulation::new();
                sim.set_limits(config.limits);
                let mut counts = at::Counts::default();
                let loaded = load_untimed(&dp, shapes, &mut counts);
                // Shapes over the link, one cycle each in the loader.
                let mut t = SimTime::ZERO;
                for _ in shapes {
                    let (_, at) = link.down.send(SimTime::ZERO, sizes.shape_bits);
                    let a = at.as_ps().div_ceil(period_ps);
                    t = t.max(SimTime::from_ps((a + 1) * period_ps));
                }
                let h = sim.handle();
                if t > SimTime::ZERO {
                    let h2 = h.clone();
                    h.spawn("top.host.load", async move { h2.wait(t).await });
                    sim.run().map_err(|e| ElabError::Load(e.to_string()))?;
                }
                load = sim.now();
                let ctx = Rc::new(lt::LtCtx {
                    period_ps,
                    dp,
                    tolerance: dp.bounds().parallel_tolerance,
                    shapes: RefCell::new(with_host(loaded)),
                    model: RefCell::new(lt::LtModel::new(micro.clone())),
                    link,
                    counts,
                });
                (Engine::Lt { sim, ctx }, Vec::new(), Vec::new())
            }
        };
        let elab = Elaboration {
            preset: config.preset,
            clock_mhz: config.preset.clock_mhz(),
            device,
            format: format.to_string(),
            format_auto: matches!(config.format, FormatChoice::Auto),
            algorithm: config.algorithm.name(),
            fidelity: config.fidelity,
            link: config.link.params(),
            messages: sizes,
            objects: shapes.len(),
            spheres: shapes
                .iter()
                .filter(|s| s.tag() == ShapeTag::Sphere)
                .count(),
            planes: shapes.iter().filter(|s| s.tag() == ShapeTag::Plane).count(),
            cache_capacity: config.cache_capacity,
            id_fifo_capacity,
            paths: [ShapeTag::Sphere, ShapeTag::Plane]
                .into_iter()
                .filter(|t| paths[preset::path_index(*t)])
                .map(ShapeTag::name)
                .collect(),
            units: micro.units.clone(),
            multipliers: micro.multipliers(),
            dsp48e: micro.dsp48e(),
            fits,
            fifos,
            processes,
        };
        Ok(Accelerator {
            config,
            dp,
            micro,
            elab,
            engine,
            clock,
            next_seq: 0,
            e2e: SimTime::ZERO,
            load,
            activations: 0,
        })
    }

    /// What was instantiated.
    pub fn elaboration(&self) -> &Elaboration {
        &self.elab
    }

    /// The configuration.
    pub fn config(&self) -> &AccelConfig {
        &self.config
    }

    /// The clock cycles are converted with.
    pub fn clock(&self) -> Clock {
        self.clock
    }

    /// Replace the scene (the cache is cleared and reloaded through the ShapeLoader; simulated
    /// time goes on). The new scene must fit the cache and use only instantiated paths.
    pub fn load_scene(&mut self, shapes: &[Shape]) -> Result<(), ElabError> {
        if shapes.len() > self.config.cache_capacity {
            return Err(ElabError::TooManyObjects {
                objects: shapes.len(),
                capacity: self.config.cache_capacity,
            });
        }
        let p = paths_of(shapes);
        for tag in [ShapeTag::Sphere, ShapeTag::Plane] {
            let i = preset::path_index(tag);
            if p[i] && !self.micro.paths[i] {
                return Err(ElabError::MissingPath(tag));
            }
        }
        match &mut self.engine {
            Engine::Untimed { shapes: s, counts } => {
                *s = load_untimed(&self.dp, shapes, counts);
            }
            Engine::At { sim, ctx, ports } => {
                ctx.cache.clear();
                let t0 = sim.now();
                at::spawn_load(&sim.handle(), ctx, ports, shapes);
                sim.run().map_err(|e| ElabError::Load(e.to_string()))?;
                if ctx.cache.len() != shapes.len() {
                    return Err(ElabError::Load(format!(
                        "{} of {} objects reached the cache",
                        ctx.cache.len(),
                        shapes.len()
                    )));
                }
                self.load += sim.now() - t0;
            }
            Engine::Lt { ctx, .. } => {
                let mut counts = at::Counts::default();
                *ctx.shapes.borrow_mut() = with_host(load_untimed(&self.dp, shapes, &mut counts));
                ctx.counts.add(counts.counters.get());
            }
        }
        self.elab.objects = shapes.len();
        self.elab.spheres = shapes
            .iter()
            .filter(|s| s.tag() == ShapeTag::Sphere)
            .count();
        self.elab.planes = shapes.len() - self.elab.spheres;
        Ok(())
    }

    /// The nearest hit of each ray (`None`: no hit), in order. Simulated time advances.
    pub fn find_intersections(&mut self, rays: &[Ray]) -> Result<Vec<Option<BestHit>>, RunError> {
        if u32::try_from(rays.len()).is_err() {
            return Err(RunError::TooManyRays(rays.len()));
        }
        let base = self.next_seq;
        self.next_seq += rays.len() as u64;
        match &mut self.engine {
            Engine::Untimed { shapes, counts } => {
                let mut c = Counters::default();
                let mut out = Vec::with_capacity(rays.len());
                for r in rays {
                    let ray = self.dp.load_ray(r, &mut c);
                    let mut best: Option<BestHit> = None;
                    for &(id, ref s) in shapes.iter() {
                        if let Some(hit) = self.dp.intersect(&ray, s, &mut c) {
                            if !matches!(best, Some(b) if b.hit.t <= hit.t) {
                                best = Some(BestHit { object: id, hit });
                            }
                        }
                    }
                    out.push(best);
                }
                counts.add(c);
                counts.rays.set(counts.rays.get() + rays.len() as u64);
                counts
                    .tests
                    .set(counts.tests.get() + (rays.len() * shapes.len()) as u64);
                Ok(out)
            }
            Engine::At { sim, ctx, ports } => {
                let results: at::Results = Rc::new(RefCell::new(vec![None; rays.len()]));
                let t0 = sim.now();
                at::spawn_host(
                    &sim.handle(),
                    ctx,
                    ports,
                    at::HostBatch {
                        rays: rays.to_vec(),
                        base_seq: base,
                        window: self.config.rays_in_flight,
                        host_per_ray: self.config.link.params().host_per_ray(),
                        trace: self.config.trace_rays.clone(),
                        results: results.clone(),
                    },
                );
                self.activations += sim.run()?.activations;
                self.e2e += sim.now() - t0;
                if ctx.counts.mismatches.get() > 0 {
                    return Err(RunError::Model(format!(
                        "{} results did not match their IdFifo entries or link transports failed",
                        ctx.counts.mismatches.get()
                    )));
                }
                Ok(results.take())
            }
            Engine::Lt { sim, ctx } => {
                let results: at::Results = Rc::new(RefCell::new(vec![None; rays.len()]));
                let t0 = sim.now();
                lt::spawn_host(
                    &sim.handle(),
                    ctx,
                    lt::LtBatch {
                        rays: rays.to_vec(),
                        window: self.config.rays_in_flight,
                        host_per_ray: self.config.link.params().host_per_ray(),
                        quantum: self.config.lt_quantum,
                        results: results.clone(),
                    },
                );
                self.activations += sim.run()?.activations;
                self.e2e += sim.now() - t0;
                if ctx.counts.mismatches.get() > 0 {
                    return Err(RunError::Model("a link transport failed".into()));
                }
                Ok(results.take())
            }
        }
    }

    /// Figures so far.
    pub fn stats(&self) -> AccelStats {
        let period_ns = self.clock.period().as_ps() as f64 / 1000.0;
        let (counts, link, now) = match &self.engine {
            Engine::Untimed { counts, .. } => (counts, None, SimTime::ZERO),
            Engine::At { sim, ctx, .. } => (&ctx.counts, Some(&ctx.link), sim.now()),
            Engine::Lt { sim, ctx } => (&ctx.counts, Some(&ctx.link), sim.now()),
        };
        let tests = counts.tests.get();
        let cycles = counts.busy_cycles.get();
        let timed = link.is_some();
        let per_test = |x: f64| (timed && tests > 0).then(|| x / tests as f64);
        let e2e_ns = self.e2e.as_ns_f64();
        let (down, up, msgs, bytes) = link.map_or((0.0, 0.0, 0, 0), |l| {
            (
                l.down.busy().as_ns_f64(),
                l.up.busy().as_ns_f64(),
                l.down.messages() + l.up.messages(),
                l.down.bytes() + l.up.bytes(),
            )
        });
        let now_ns = now.as_ns_f64();
        let units = self
            .micro
            .units
            .iter()
            .enumerate()
            .map(|(i, u)| {
                let (ops, contention_cycles) = match &self.engine {
                    Engine::At { ctx, .. } => {
                        let c = ctx.units.counts(i);
                        (c.ops, c.wait_cycles)
                    }
                    Engine::Lt { ctx, .. } => {
                        let m = ctx.model.borrow();
                        (m.unit_ops[i], m.unit_wait[i])
                    }
                    Engine::Untimed { .. } => (0, 0),
                };
                UnitStats {
                    name: u.name.clone(),
                    ops,
                    contention_cycles,
                }
            })
            .collect();
        AccelStats {
            units,
            kernel_activations: self.activations,
            preset: self.config.preset.name(),
            fidelity: self.config.fidelity.name(),
            format: self.elab.format.clone(),
            algorithm: self.config.algorithm.name(),
            link: self.config.link.name(),
            clock_mhz: self.config.preset.clock_mhz(),
            nominal_clock_mhz: self.config.preset.nominal_clock_mhz(),
            rays: counts.rays.get(),
            intersection_tests: tests,
            cycles,
            cycles_per_test: per_test(cycles as f64),
            accel_busy_ns: cycles as f64 * period_ns,
            ns_per_test: per_test(cycles as f64 * period_ns),
            end_to_end_ns: e2e_ns,
            end_to_end_ns_per_test: per_test(e2e_ns),
            load_ns: self.load.as_ns_f64(),
            link_down_busy_ns: down,
            link_up_busy_ns: up,
            link_utilisation: if now_ns > 0.0 {
                down.max(up) / now_ns
            } else {
                0.0
            },
            link_messages: msgs,
            link_bytes: bytes,
            counters: counts.counters.get(),
            multipliers: self.elab.multipliers,
            dsp48e: self.elab.dsp48e,
            seed_multipliers: self.config.preset.seed_multipliers(),
            device: self.elab.device,
            fits: self.elab.fits,
            sim_time_ns: now_ns,
        }
    }

    /// The kernel's trace recorder (probes, FIFO occupancies, slices), `At` and `Lt`.
    pub fn take_recorder(&self) -> Option<tlm::trace::Recorder> {
        match &self.engine {
            Engine::At { sim, .. } | Engine::Lt { sim, .. } => Some(sim.handle().take_recorder()),
            Engine::Untimed { .. } => None,
        }
    }

    /// The kernel handle (to switch recording, read probes), `At` and `Lt`.
    pub fn sim_handle(&self) -> Option<tlm::SimHandle> {
        match &self.engine {
            Engine::At { sim, .. } | Engine::Lt { sim, .. } => Some(sim.handle()),
            Engine::Untimed { .. } => None,
        }
    }
}

fn load_untimed(dp: &Datapath, shapes: &[Shape], counts: &mut at::Counts) -> Vec<(u32, DpShape)> {
    let mut c = Counters::default();
    let v = shapes
        .iter()
        .enumerate()
        .map(|(i, s)| (i as u32, dp.load_shape(s, &mut c)))
        .collect();
    counts.add(c);
    v
}

fn with_host(v: Vec<(u32, DpShape)>) -> Vec<(u32, DpShape, Shape)> {
    v.into_iter().map(|(i, s)| (i, s, s.to_host())).collect()
}
