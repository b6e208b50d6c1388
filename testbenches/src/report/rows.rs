//! The rows of a report: one configuration's deterministic figures, its wall-clock figures,
//! and the job path's figures to check them against.

use serde::{Deserialize, Serialize};

use super::exact;
use crate::job;

/// The deterministic figures of one configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// The format the datapath ran (`auto` resolved).
    pub format_resolved: String,
    /// Clock, MHz (`None`: no timing closure).
    #[serde(deserialize_with = "exact::opt_f64")]
    pub clock_mhz: Option<f64>,
    /// Rays through the accelerator.
    pub rays: u64,
    /// Intersection tests.
    pub intersection_tests: u64,
    /// Accelerator cycles with a ray inside.
    pub cycles: u64,
    /// Cycles per test.
    #[serde(deserialize_with = "exact::opt_f64")]
    pub cycles_per_test: Option<f64>,
    /// Modeled accelerator ns per test (the seed's measure).
    #[serde(deserialize_with = "exact::opt_f64")]
    pub ns_per_test: Option<f64>,
    /// Modeled host + link + accelerator ns per test.
    #[serde(deserialize_with = "exact::opt_f64")]
    pub end_to_end_ns_per_test: Option<f64>,
    /// Multipliers instantiated.
    pub multipliers: u32,
    /// DSP48E slices.
    pub dsp48e: u32,
    /// LUTs of the units (estimate).
    #[serde(default)]
    pub luts: u32,
    /// Flip-flops of the units (estimate).
    #[serde(default)]
    pub flip_flops: u32,
    /// Whether the DSP slices, LUTs and flip-flops fit the design's device.
    pub fits: bool,
    /// The busier link direction's busy time over the simulated time.
    #[serde(deserialize_with = "exact::f64")]
    pub link_utilisation: f64,
    /// PSNR against f64, dB (`None`: identical).
    #[serde(deserialize_with = "exact::opt_f64")]
    pub psnr_db: Option<f64>,
    /// Pixels in the image.
    pub pixels: u64,
    /// Pixels whose 8-bit colour differs from f64's.
    pub pixels_differing: u64,
    /// Largest |Δt| of primary hits on the same object, scene units.
    #[serde(deserialize_with = "exact::f64")]
    pub max_abs_dt: f64,
    /// Mean |Δt| of those.
    #[serde(deserialize_with = "exact::opt_f64")]
    pub mean_abs_dt: Option<f64>,
    /// Primary rays hitting another object than f64's (or hitting where it missed, or missing).
    pub misclassified_hits: u64,
    /// Fixed-point overflows.
    pub overflows: u64,
    /// Divisions by zero.
    pub div_by_zero: u64,
    /// Invalid operations.
    pub invalid: u64,
    /// Pixels a ray of which overflowed.
    pub pixels_touched_by_overflow: u64,
    /// Kernel process activations (the simulation's cost, deterministic).
    pub kernel_activations: u64,
    /// Ray-box tests of the traversal unit (0 for the ObjectCache designs).
    #[serde(default)]
    pub box_tests: u64,
    /// Node reads of the traversal unit.
    #[serde(default)]
    pub node_fetches: u64,
    /// Node cache hits over lookups (`None`: no traversal unit, or untimed).
    #[serde(default, deserialize_with = "exact::opt_f64")]
    pub node_cache_hit_rate: Option<f64>,
    /// Bytes between the traversal unit and its memory.
    #[serde(default)]
    pub dram_bytes: u64,
    /// Accelerator ns per ray (`None`: untimed).
    #[serde(default, deserialize_with = "exact::opt_f64")]
    pub ns_per_ray: Option<f64>,
}

/// One row of the sweep: the configuration and its figures, or why it could not run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Position in the sweep.
    pub index: usize,
    /// The design (a shipped preset or a design file).
    pub preset: String,
    /// Requested format.
    pub format: String,
    /// Algorithm.
    pub algorithm: String,
    /// Fidelity.
    pub fidelity: String,
    /// Figures, or the error message.
    pub result: Result<Figures, String>,
}

/// Wall-clock figures of one row (differ between runs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallRow {
    /// Position in the sweep.
    pub index: usize,
    /// Wall time inside the accelerator model, s.
    #[serde(deserialize_with = "exact::f64")]
    pub sim_wall_s: f64,
    /// Wall time of the configuration (elaboration, render, comparison), s.
    #[serde(deserialize_with = "exact::f64")]
    pub total_wall_s: f64,
}

/// The model's figures of one configuration as [`crate::job::run_job`] reports them (used by
/// the tests to check the sweep against the job path).
pub fn figures_of_job(stats: &job::JobStats) -> (u64, u64, Option<f64>, u64, f64, u64) {
    (
        stats.intersection_tests,
        stats.cycles,
        stats.ns_per_test,
        stats.pixels_differing_vs_f64,
        stats.max_abs_depth_error,
        stats.misclassified_primary_hits,
    )
}

impl Figures {
    /// The figures of a job's stats.
    pub fn of_job(s: &job::JobStats) -> Figures {
        Figures {
            format_resolved: s.format.clone(),
            clock_mhz: s.clock_mhz,
            rays: s.rays,
            intersection_tests: s.intersection_tests,
            cycles: s.cycles,
            cycles_per_test: s.cycles_per_test,
            ns_per_test: s.ns_per_test,
            end_to_end_ns_per_test: s.end_to_end_ns_per_test,
            multipliers: s.multipliers,
            dsp48e: s.dsp48e,
            luts: s.luts,
            flip_flops: s.flip_flops,
            fits: s.fits,
            link_utilisation: s.link_utilisation,
            psnr_db: s.psnr_db_vs_f64,
            pixels: u64::from(s.width) * u64::from(s.height),
            pixels_differing: s.pixels_differing_vs_f64,
            max_abs_dt: s.max_abs_depth_error,
            mean_abs_dt: s.mean_abs_depth_error,
            misclassified_hits: s.misclassified_primary_hits,
            overflows: s.overflows,
            div_by_zero: s.div_by_zero,
            invalid: s.invalid,
            pixels_touched_by_overflow: s.pixels_touched_by_overflow,
            kernel_activations: s.kernel_activations,
            box_tests: s.box_tests,
            node_fetches: s.node_fetches,
            node_cache_hit_rate: s.node_cache_hit_rate,
            dram_bytes: s.dram_bytes,
            ns_per_ray: s.ns_per_ray,
        }
    }

    /// The same tuple as [`figures_of_job`].
    pub fn key_figures(&self) -> (u64, u64, Option<f64>, u64, f64, u64) {
        (
            self.intersection_tests,
            self.cycles,
            self.ns_per_test,
            self.pixels_differing,
            self.max_abs_dt,
            self.misclassified_hits,
        )
    }
}
