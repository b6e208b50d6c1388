//! What a job renders and how it models the accelerator; why a job fails; its passes.

use std::ops::Range;

use modules::accel::{AccelConfig, Design, ElabError, Fault, Fidelity, LinkParams, RunError};
use modules::format::{Format, FormatChoice};
use modules::Algorithm;
use tlm::Limits;

use crate::render::{RenderError, RenderOptions};

/// The default number format of a job: `q16.16`, the seed's 32-bit fixed point (see the CLI
/// docs for why it is the default rather than `auto`).
pub const DEFAULT_FORMAT: FormatChoice =
    FormatChoice::Exact(Format::Fixed(modules::format::FixedFormat::Q16_16));

/// What to render and how to model the accelerator.
#[derive(Clone, Debug, PartialEq)]
pub struct JobConfig {
    /// Scene name for the stats (the file as given).
    pub scene: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Microarchitecture.
    pub preset: Design,
    /// Datapath format: one format, one per signal group, or `auto`, which runs `rtaccel
    /// tune`'s search for the job's scene, size, design and algorithm ([`crate::tune::auto`]).
    pub format: FormatChoice,
    /// Ray-sphere algorithm of the model (the f64 reference always uses
    /// [`modules::datapath::REFERENCE_ALGORITHM`]).
    pub algorithm: Algorithm,
    /// Timing fidelity.
    pub fidelity: Fidelity,
    /// Host link.
    pub link: LinkParams,
    /// Rays the host may have unanswered (1: the seed's blocking host).
    pub rays_in_flight: usize,
    /// ObjectCache slots (the seed: 256).
    pub cache_capacity: usize,
    /// Bounds of each simulation run (simulated time, process activations).
    pub limits: Limits,
    /// Fault injection (`at` only).
    pub fault: Option<Fault>,
    /// Record traces only while rays `A..B` are in flight (`None`: no recording unless
    /// [`JobConfig::record`]).
    pub trace_rays: Option<Range<u64>>,
    /// Record the whole run (probes, FIFO occupancy, slices) when `trace_rays` is `None`.
    pub record: bool,
    /// Simulate a preset whose DSP48E slices exceed its device (`seed-naive`) instead of
    /// refusing it.
    pub allow_unfit: bool,
    /// Where `auto`'s searches are kept ([`crate::tune::auto`]; `None`: searched every time).
    pub tune_cache: Option<std::path::PathBuf>,
}

impl Default for JobConfig {
    /// The default job: `seed-parallel` (Sce-Mi, one ray in flight, 256 cache slots), q16.16,
    /// textbook (the seed's), `at`, 320x240.
    fn default() -> Self {
        JobConfig::new(Design::seed_parallel())
    }
}

impl JobConfig {
    /// The default job on `design`, with its link, rays in flight and ObjectCache slots.
    pub fn new(design: Design) -> Self {
        JobConfig {
            scene: "scene".to_string(),
            width: 320,
            height: 240,
            preset: design,
            format: DEFAULT_FORMAT,
            algorithm: Algorithm::Textbook,
            fidelity: Fidelity::At,
            link: design.link,
            rays_in_flight: design.rays_in_flight,
            cache_capacity: design.object_cache_slots,
            limits: Limits::default(),
            fault: None,
            trace_rays: None,
            record: false,
            allow_unfit: false,
            tune_cache: None,
        }
    }

    /// The render size.
    pub fn render_options(&self) -> RenderOptions {
        RenderOptions {
            width: self.width,
            height: self.height,
        }
    }

    /// The accelerator configuration for a scene whose ray origins reach `rays_bound`.
    pub fn accel_config(&self, rays_bound: f64) -> AccelConfig {
        AccelConfig {
            format: self.format,
            algorithm: self.algorithm,
            fidelity: self.fidelity,
            link: self.link,
            rays_in_flight: self.rays_in_flight,
            cache_capacity: self.cache_capacity,
            limits: self.limits,
            rays_bound,
            check_device: !self.allow_unfit,
            trace_rays: self.trace_rays.clone(),
            fault: self.fault.clone(),
            ..AccelConfig::new(self.preset)
        }
    }
}

/// Why a job failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The accelerator could not be elaborated for the scene (too many objects, preset does not
    /// fit, no format fits, unknown fault target, bad configuration).
    #[error("{0}")]
    Elab(ElabError),
    /// `--format auto`'s search failed (or its cache could not be written).
    #[error("format auto: {0}")]
    Auto(String),
    /// A simulation run failed (deadlock naming the blocked processes, a limit reached, a
    /// model invariant broken).
    #[error("{0}")]
    Run(RunError),
    /// The renderer failed (empty image, bad answers).
    #[error("{0}")]
    Render(RenderError),
    /// The per-ray exception counts of a batch did not add up to the accelerator's.
    #[error("model error: {0}")]
    Attribution(String),
}

/// Which pass a progress callback reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// The f64 software path.
    Reference,
    /// The accelerator model.
    Accelerator,
}

impl Pass {
    /// `"f64 reference"` or `"accelerator"`.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Reference => "f64 reference",
            Pass::Accelerator => "accelerator",
        }
    }
}
