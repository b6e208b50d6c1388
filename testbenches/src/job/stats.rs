//! The `--stats` figures of a job, the seed's figures beside them, and the wall-clock ones.

use serde::Serialize;

/// The seed's intersection tests for its 320x240 plane-and-sphere scene.
pub const SEED_INTERSECTION_TESTS: u64 = 280_916;
/// The seed's software time per test on a Pentium D 2.8 GHz, ns.
pub const SEED_SOFTWARE_NS_PER_TEST: f64 = 525.0;
/// The seed's accelerator time per test (simulated cycles x 1/64 MHz), ns.
pub const SEED_ACCELERATOR_NS_PER_TEST: f64 = 363.0;

/// The seed's figures, carried in the stats so a reader sees them beside the model's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedFigures {
    /// Tests of the seed's 320x240 scene.
    pub intersection_tests: u64,
    /// Software (Pentium D 2.8 GHz) ns per test.
    pub software_ns_per_test: f64,
    /// Accelerator ns per test (64 MHz).
    pub accelerator_ns_per_test: f64,
}

impl Default for SeedFigures {
    fn default() -> Self {
        SeedFigures {
            intersection_tests: SEED_INTERSECTION_TESTS,
            software_ns_per_test: SEED_SOFTWARE_NS_PER_TEST,
            accelerator_ns_per_test: SEED_ACCELERATOR_NS_PER_TEST,
        }
    }
}

/// Wall-clock figures of this host (differ between runs; everything else does not).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WallStats {
    /// Wall time inside the accelerator model (its `find_intersections` calls), s.
    pub sim_wall_s: f64,
    /// Wall time of elaboration (building the modules, loading the scene), s.
    pub elaborate_wall_s: f64,
    /// Wall time inside the f64 software path's intersection calls, s.
    pub software_wall_s: f64,
    /// The f64 software path's wall time per test on this host, ns (the seed: 525).
    pub software_ns_per_test: Option<f64>,
    /// Wall time of the whole job, s.
    pub total_wall_s: f64,
}

/// The stats JSON's name of the one f64 reference ([`JobStats::reference`]): `f64` and
/// [`modules::datapath::REFERENCE_ALGORITHM`].
pub fn reference_name() -> String {
    format!("f64 {}", modules::datapath::REFERENCE_ALGORITHM)
}

/// The `--stats` JSON: the required keys first (in the order README.md lists them), then the model's other figures.
/// `clock_mhz` is `null` for a preset without timing closure (`seed-naive`: its cycles are
/// converted at 60 MHz), `ns_per_test` and `end_to_end_ns_per_test` are `null` at the
/// `untimed` fidelity, `psnr_db_vs_f64` is `null` when the images are identical (infinite
/// PSNR). Wall-clock figures: `sim_wall_s` (contract) and `wall`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JobStats {
    /// Scene file as given.
    pub scene: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Accelerator preset.
    pub preset: String,
    /// Datapath format (resolved, e.g. `q16.16` for `auto`).
    pub format: String,
    /// Ray-sphere algorithm.
    pub algorithm: String,
    /// The preset's clock, MHz.
    pub clock_mhz: Option<f64>,
    /// Primary + shadow rays sent to the accelerator.
    pub rays: u64,
    /// Ray-object tests the accelerator performed (rays x objects, as the seed counts).
    pub intersection_tests: u64,
    /// Accelerator cycles with a ray inside.
    pub cycles: u64,
    /// Accelerator time per test: cycles x clock period / tests, ns (the seed's measure).
    pub ns_per_test: Option<f64>,
    /// Wall time of the model simulation, s.
    pub sim_wall_s: f64,
    /// PSNR of the model's image against the f64 reference's, dB (`null`: identical).
    pub psnr_db_vs_f64: Option<f64>,
    /// Pixels whose 8-bit colour differs from the f64 path's.
    pub pixels_differing_vs_f64: u64,
    /// Largest |primary depth - f64 depth| where both hit the same object, scene units.
    pub max_abs_depth_error: f64,
    /// Fixed-point overflows (loading and tests).
    pub overflows: u64,
    /// Multipliers the instantiated units use.
    pub multipliers: u32,
    /// Simulated time of host + link + accelerator per test, ns.
    pub end_to_end_ns_per_test: Option<f64>,
    /// The busier link direction's busy time over the simulated time.
    pub link_utilisation: f64,
    /// The reference every `*_vs_f64` and depth-error figure is measured against, the same for
    /// every configuration: `"f64 textbook"` (the f64 software path with POV-Ray 3.7's sphere
    /// test, [`modules::datapath::REFERENCE_ALGORITHM`]).
    pub reference: String,
    /// Requested format (`auto` or the format itself).
    pub format_requested: String,
    /// Fidelity.
    pub fidelity: String,
    /// Link preset.
    pub link: String,
    /// Rays the host may have unanswered.
    pub rays_in_flight: usize,
    /// ObjectCache slots.
    pub cache_capacity: usize,
    /// Objects in the scene.
    pub objects: usize,
    /// Shape paths instantiated.
    pub paths: Vec<String>,
    /// DSP slices of the units (DSP48E 25 x 18, or the device's kind).
    pub dsp48e: u32,
    /// LUTs of the units (estimate; sources in the modules' `arith::resources`).
    pub luts: u32,
    /// Flip-flops of the units (estimate).
    pub flip_flops: u32,
    /// Target device.
    pub device: String,
    /// DSP slices on the device.
    pub device_dsp48e: u32,
    /// LUTs on the device.
    pub device_luts: u32,
    /// Flip-flops on the device.
    pub device_flip_flops: u32,
    /// Whether the DSP slices, LUTs and flip-flops all fit the device.
    pub fits: bool,
    /// Divisions by zero (loading and tests).
    pub div_by_zero: u64,
    /// Invalid operations (loading and tests).
    pub invalid: u64,
    /// Overflows of values a test then discarded (a rejected plane depth, robust's `c/q` when
    /// the other root is taken): they changed no answer and are not in `overflows`.
    pub overflows_discarded: u64,
    /// Pixels a ray of which (primary or shadow) counted an overflow.
    pub pixels_touched_by_overflow: u64,
    /// Pixels a ray of which counted an invalid operation.
    pub pixels_touched_by_invalid: u64,
    /// Pixels a ray of which counted a division by zero.
    pub pixels_touched_by_div_by_zero: u64,
    /// Primary rays (one per pixel).
    pub primary_rays: u64,
    /// Shadow rays.
    pub shadow_rays: u64,
    /// Primary rays that hit an object (model).
    pub primary_hits: u64,
    /// Pixels whose primary ray hit another object than on the f64 path, or hit where it
    /// missed, or missed where it hit.
    pub misclassified_primary_hits: u64,
    /// Mean |primary depth - f64 depth| where both hit the same object, scene units.
    pub mean_abs_depth_error: Option<f64>,
    /// Cycles per test.
    pub cycles_per_test: Option<f64>,
    /// Simulated time of all batches, ns.
    pub end_to_end_ns: f64,
    /// Simulated time of loading the scene, ns.
    pub load_ns: f64,
    /// Messages over the link (both directions).
    pub link_messages: u64,
    /// Bytes over the link (both directions).
    pub link_bytes: u64,
    /// Kernel process activations (simulation cost, deterministic).
    pub kernel_activations: u64,
    /// Largest |coordinate| of a ray origin sent, scene units (what `auto` must hold).
    pub max_abs_ray_origin: f64,
    /// Ray-box tests of the traversal unit (0 for the ObjectCache designs).
    pub box_tests: u64,
    /// The accelerator's ray-object tests by shape path (they add up to `intersection_tests`).
    pub tests_by_shape: modules::accel::TestsByShape,
    /// Ray-object tests done on the host (every ray against each object the accelerator has
    /// no path for; 0 when the design has every shape of the scene).
    pub host_tests: u64,
    /// The host's primitive tests by shape (`box`, `cylinder`, ...; inside CSG each
    /// primitive tested counts).
    pub host_tests_by_shape: std::collections::BTreeMap<String, u64>,
    /// Rays by kind: primary, shadow (with their continuations through transparent
    /// objects), reflected, refracted.
    pub rays_by_kind: RaysByKind,
    /// `intersection_tests / (intersection_tests + host_tests)` (`null` without tests).
    pub accelerated_share: Option<f64>,
    /// Appearance features rendered with a stand-in (`--stand-in`), one line each.
    pub stand_ins: Vec<String>,
    /// Node reads of the traversal unit.
    pub node_fetches: u64,
    /// Node cache hits over lookups (`null` without a traversal unit, or untimed).
    pub node_cache_hit_rate: Option<f64>,
    /// Bytes between the traversal unit and its memory.
    pub dram_bytes: u64,
    /// Accelerator time per ray: busy cycles x clock period / rays, ns (`null` untimed).
    pub ns_per_ray: Option<f64>,
    /// What `--format auto`'s search chose (present only when the job asked for `auto`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub format_search: Option<FormatSearch>,
    /// The seed's figures.
    pub seed: SeedFigures,
    /// Wall-clock figures (not deterministic).
    pub wall: WallStats,
}

/// Rays the renderer cast, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RaysByKind {
    /// One per pixel.
    pub primary: u64,
    /// Towards lights (area lights: one per sample).
    pub shadow: u64,
    /// Reflected (`finish { reflection }`).
    pub reflected: u64,
    /// Refracted or transmitted (filter, transmit).
    pub refracted: u64,
}

/// `--format auto`'s choice: which candidate of the search, and whether it meets the target
/// (if not, no candidate did on this design and it is the most accurate that fits).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormatSearch {
    /// The candidate's label (`tuned`, `q16.16`, ...; docs/tuning.md).
    pub candidate: String,
    /// Whether it meets the target on the job's image.
    pub meets_target: bool,
    /// The target, dB against the f64 reference.
    pub target_psnr_db: f64,
}

impl JobStats {
    /// The stats as JSON without the wall-clock figures (`sim_wall_s`, `wall`): identical bytes
    /// on every run of the same job.
    pub fn deterministic_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or_default();
        if let Some(m) = v.as_object_mut() {
            m.remove("sim_wall_s");
            m.remove("wall");
        }
        v
    }
}
