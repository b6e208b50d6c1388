//! How to build the accelerator: [`AccelConfig`], its [`Fidelity`] and [`Fault`] injection.

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use serde::Serialize;
use tlm::{DeltaOrder, Limits, SimTime};

use crate::algorithm::Algorithm;
use crate::arith::format::{FixedFormat, Format, FormatChoice};
use crate::datapath::DEPTH_TOLERANCE;

use super::design::Design;
use super::link::LinkParams;
use super::mutant::Mutant;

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
    pub preset: Design,
    /// Datapath format (`auto` resolves from the scene and `rays_bound`).
    pub format: FormatChoice,
    /// Ray-sphere algorithm.
    pub algorithm: Algorithm,
    /// Timing fidelity.
    pub fidelity: Fidelity,
    /// Host link (the design's unless set).
    pub link: LinkParams,
    /// Rays the host may have unanswered (the design's unless set; 1: the seed's host,
    /// blocking on each).
    pub rays_in_flight: usize,
    /// ObjectCache slots (the design's unless set; the seed: 256).
    pub cache_capacity: usize,
    /// IdFifo depth (`None`: the design's, 8 for the seed's designs, 64 for `pipelined`).
    pub id_fifo_capacity: Option<usize>,
    /// Kernel limits for each run.
    pub limits: Limits,
    /// Least depth (the host's tolerance): a sphere root counts beyond it, a plane depth from
    /// it on ([`DEPTH_TOLERANCE`], POV-Ray 3.7's, by default; see [`crate::datapath::bounds`]).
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
    /// `format` was chosen by a search for `auto` (the CLI's `--format auto`): the
    /// elaboration says so.
    pub format_auto: bool,
    /// The kernel's order within a delta cycle. Cycles, answers and stats are the same in
    /// either (shared units are arbitrated by test age, not by process order); traces differ
    /// only in the order of records within a delta cycle.
    pub delta_order: DeltaOrder,
    /// Observation ports for monitors (`At`, the traversal unit): its memory requests (a
    /// slice each on `top.accel.dram`, from the request to its answer), the node cache's hits,
    /// uses, fills and evictions, the boxes each node step hit and each leaf's size are
    /// recorded when recording is on. Off, none of these probes is declared and nothing
    /// changes; on, a run lasts until the last memory answer (a spill's write may end after
    /// the last ray's answer).
    pub observe: bool,
}

impl AccelConfig {
    /// The defaults with `preset`: q16.16, textbook, `At`, and the design's link, rays in
    /// flight and ObjectCache slots.
    pub fn new(preset: Design) -> AccelConfig {
        AccelConfig {
            preset,
            format: FormatChoice::Exact(Format::Fixed(FixedFormat::Q16_16)),
            algorithm: Algorithm::Textbook,
            fidelity: Fidelity::At,
            link: preset.link,
            rays_in_flight: preset.rays_in_flight,
            cache_capacity: preset.object_cache_slots,
            id_fifo_capacity: None,
            limits: Limits::default(),
            t_min: DEPTH_TOLERANCE,
            rays_bound: 0.0,
            check_device: true,
            lt_quantum: SimTime::from_us(100),
            trace_rays: None,
            fault: None,
            format_auto: false,
            delta_order: DeltaOrder::AsMade,
            observe: false,
        }
    }
}

impl Default for AccelConfig {
    fn default() -> Self {
        AccelConfig::new(Design::seed_parallel())
    }
}
