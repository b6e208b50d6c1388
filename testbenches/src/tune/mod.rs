//! The word-length search behind `rtaccel tune` (docs/tuning.md): integer bits per signal
//! group from range analysis, fraction bits from measured error, DSP slices then LUTs
//! minimised under a PSNR target (and a bound on misclassified pixels), checked against the
//! uniform formats. A library: no printing; files only in [`auto`]'s cache, in the directory
//! its caller names.
//!
//! # The search ([`tune`])
//! 1. One f64 pass at the requested size renders the reference and observes every signal's
//!    range over all primary and shadow rays ([`ObservingIntersector`]); with the static
//!    bounds this gives each group's integer bits ([`modules::tuning::ranges`]).
//! 2. Every group in use starts with [`START_FRAC_BITS`] fraction bits (fewer if 64 bits
//!    would be exceeded). On the search image (default half the size in each direction, with
//!    its own f64 reference) each group in the order of [`Signal::ALL`] gets the fewest
//!    fraction bits (binary search) that keep the search image within the target plus
//!    [`SEARCH_MARGIN_DB`], the others as they are; then groups are lowered one bit at a time
//!    while that holds, until nothing changes (at most [`MAX_PASSES`] passes).
//! 3. The result is confirmed on the full image; while it misses the target every group
//!    gets one more fraction bit (at most [`MAX_CONFIRM_STEPS`] times). Then, on the full
//!    image and against the target itself, passes (at most [`MAX_PASSES`]) of two moves
//!    while anything changes: each group narrowed to the widest of [`DSP_EDGES`] below its
//!    width where that takes fewer DSP slices and still meets the target; then each group
//!    lowered by one fraction bit where the target holds. The search image only narrows the
//!    start.
//!    If even the start misses the target, the start (the most precise) is kept.
//! 4. Candidates measured on the full image: the result (`tuned`), the search image's result
//!    (`search`, if different), the result with every group's fraction bits moved by
//!    [`LADDER`], and the uniform formats
//!    [`UNIFORM_CANDIDATES`]. The choice is the cheapest that meets the target and fits the
//!    device: fewest DSP slices, then LUTs, then flip-flops, then the higher PSNR. If none
//!    meets the target, the most accurate that fits (else the most accurate), and
//!    [`TuneOutcome::met`] is false.
//!
//! The groups searched are those the scene's shape paths use and, on a design with a camera
//! unit (and a perspective camera), the camera unit's: every render of the search then
//! takes its primary rays from the camera unit in the description measured (the uniform
//! candidates too), so the camera's groups are chosen by the error they make. The traversal
//! unit's groups (`box`, `inv`, `slab`) cannot change an image (its slab test is
//! conservative: it never drops a box the exact test meets, and the hit is the intersect
//! test's), so no render can judge them: on a design with a traversal unit each takes the
//! integer bits of range analysis (the boxes' bounds, the rays' reciprocals up to
//! [`modules::tuning::ranges::INV_BOUND`] beyond which the divider saturates conservatively,
//! the depths seen) and fraction bits up to [`TRAVERSAL_WORD_BITS`], and the traversal unit
//! is costed at their widths ([`modules::tuning::cost`]).
//!
//! With [`TuneConfig::per_signal`] false steps 2 and 3 are skipped and the candidates are
//! the uniform formats.
//!
//! # Culling
//! A measure tests each ray through the format under test against every object
//! ([`Culling::Exhaustive`]) or only against the objects of the leaves of a hierarchy over
//! the loaded shapes that the ray reaches ([`Culling::Hierarchy`], the rule in
//! [`crate::render`]'s intersector docs: nearest by `keep_nearest` over them in index order,
//! on equal depths the lowest index, whatever order the leaves are found in). The boxes are
//! `f64` rounded outwards, so a culled test cannot give a correct hit: what culling drops is
//! a hit that lies outside its loaded shape's box (a bad format's spurious far-off hit) and
//! the exceptions of culled tests. [`TuneConfig::culling`]: on a design with a traversal unit
//! the hierarchy always (that is what its hardware does: an object whose leaf box the ray
//! misses is never tested); on a design without one, every object up to
//! [`EXHAUSTIVE_MAX_OBJECTS`] objects (what the hardware does, and cheap), the hierarchy
//! beyond (a mesh of hundreds of triangles; `rtaccel tune` says so). On `mesh.pov` the
//! choice of `seed-parallel` is the same both ways (a test checks it). The range
//! analysis observes the pairs the design tests: with a traversal unit the hierarchy's
//! (narrower ranges than every pair: a ray far from a sphere never reaches its intersect
//! test), else every pair, whatever the culling of the measures
//! ([`TuneConfig::observed_culling`]).
//!
//! Every step is deterministic: same scene, size, design, algorithm and target, same result.

pub mod auto;
mod intersector;
pub mod plot;

use modules::accel::Design;
use modules::arith::resources::Resources;
use modules::datapath::{Counters, Datapath};
use modules::format::{coordinate_range, Format};
use modules::geom::{Camera, Paths, Shape};
use modules::tuning::{
    format_resources, int_bits, static_bounds, MixedDatapath, Ranges, Signal, SignalCounters,
    SignalFormat, SignalFormats, SignalUnit, TunedFormat, SIGNALS,
};
use modules::Algorithm;
use rayon::prelude::*;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::sync::{LazyLock, Mutex};

use crate::render::{
    compare, render, Culling, DatapathIntersector, Intersector as _, Render, RenderOptions,
};
use crate::scene::Scene;

pub use intersector::{MixedIntersector, ObservingIntersector};

/// Fraction bits every group starts the search with.
pub const START_FRAC_BITS: u32 = 40;
/// PSNR margin the search image must keep above the target, dB.
pub const SEARCH_MARGIN_DB: f64 = 1.0;
/// Passes of step 2.
pub const MAX_PASSES: usize = 4;
/// Extra fraction bits step 3 may add.
pub const MAX_CONFIRM_STEPS: u32 = 8;
/// Word lengths where a DSP48E or DSP48E2 tiling changes (the 25 / 27-bit and 18-bit signed
/// ports and one more piece of each), widest first: step 3's DSP moves.
pub const DSP_EDGES: [u32; 6] = [51, 42, 35, 27, 25, 18];
/// Fraction-bit offsets of the Pareto ladder (step 4).
pub const LADDER: [i32; 5] = [-3, -2, -1, 2, 4];
/// The uniform formats every search is compared with.
pub const UNIFORM_CANDIDATES: [&str; 6] = ["f32", "q8.24", "q12.20", "q16.16", "q20.12", "q24.8"];
/// Word length of the traversal unit's groups (`box`, `inv`, `slab`): their integer bits
/// from range analysis, the rest fraction bits (module docs).
pub const TRAVERSAL_WORD_BITS: u32 = 32;
/// [`TuneConfig::exhaustive_max_objects`]'s default: most objects a scene may have for a
/// design without a traversal unit to be measured by testing every ray against every object,
/// as the design does (module docs, "Culling"); the shipped scenes of up to five objects stay
/// exhaustive, meshes (hundreds) do not.
pub const EXHAUSTIVE_MAX_OBJECTS: usize = 64;
/// The version of the measure's rule (culling, module docs) in the search's key
/// ([`auto::search_key`]): bumped when a measure of the same description may change, so that
/// stored results of the old rule are searched again. 1: every object always; 2: culling.
pub const MEASURE_RULE: u32 = 2;
/// Default PSNR target against the f64 reference, dB.
pub const DEFAULT_TARGET_PSNR_DB: f64 = 50.0;

/// What to tune for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TuneConfig {
    /// The image the result is confirmed on.
    pub size: RenderOptions,
    /// The image the search renders.
    pub search_size: RenderOptions,
    /// The design whose units are costed.
    pub design: Design,
    /// The ray-sphere algorithm.
    pub algorithm: Algorithm,
    /// PSNR target against the f64 reference, dB.
    pub target_psnr_db: f64,
    /// Most pixels whose primary ray may hit another object than the reference's (or miss);
    /// `None`: no bound.
    pub max_misclassified: Option<u64>,
    /// Search per-signal formats (steps 2-3); false: only the uniform candidates.
    pub per_signal: bool,
    /// Most objects a scene may have to be measured by testing every ray against every
    /// object on a design without a traversal unit (module docs, "Culling"); `usize::MAX`:
    /// always.
    pub exhaustive_max_objects: usize,
}

impl TuneConfig {
    /// Defaults for `size`: search at half the size (rounded up), `seed-parallel`, robust,
    /// 50 dB, no bound on misclassified pixels.
    pub fn new(size: RenderOptions) -> TuneConfig {
        TuneConfig {
            size,
            search_size: RenderOptions {
                width: size.width.div_ceil(2),
                height: size.height.div_ceil(2),
            },
            design: Design::seed_parallel(),
            algorithm: Algorithm::Robust,
            target_psnr_db: DEFAULT_TARGET_PSNR_DB,
            max_misclassified: None,
            per_signal: true,
            exhaustive_max_objects: EXHAUSTIVE_MAX_OBJECTS,
        }
    }

    /// [`TuneConfig::new`] for `design` (per-signal formats on every design: its camera
    /// unit and traversal unit included).
    pub fn for_design(size: RenderOptions, design: Design) -> TuneConfig {
        TuneConfig {
            design,
            ..TuneConfig::new(size)
        }
    }

    /// Whether the design generates the primary rays in its camera unit (the search renders
    /// them so, module docs).
    pub fn camera_unit(&self) -> bool {
        self.design.spec().camera.is_some()
    }

    /// Whether the design has a traversal unit (its groups are set by rule, module docs).
    pub fn traversal_unit(&self) -> bool {
        self.design.spec().traversal.is_some()
    }

    /// Which objects each ray of a measure is tested against in a scene of `objects` objects
    /// (module docs, "Culling"): through the hierarchy on a design with a traversal unit or
    /// beyond [`TuneConfig::exhaustive_max_objects`] objects, else every object.
    pub fn culling(&self, objects: usize) -> Culling {
        if self.traversal_unit() || objects > self.exhaustive_max_objects {
            Culling::Hierarchy
        } else {
            Culling::Exhaustive
        }
    }

    /// Which (ray, object) pairs the range analysis observes (module docs, "Culling"): those
    /// the hierarchy lets through on a design with a traversal unit (the only pairs its
    /// intersect units see), else every pair, as the design tests them.
    pub fn observed_culling(&self) -> Culling {
        if self.traversal_unit() {
            Culling::Hierarchy
        } else {
            Culling::Exhaustive
        }
    }
}

/// How one description did on one image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measure {
    /// PSNR against the f64 reference, dB (`+inf` when identical).
    pub psnr_db: f64,
    /// Pixels hit differently from the reference.
    pub misclassified: u64,
    /// Exceptions counted.
    pub exceptions: Counters,
    /// The same per signal group (per-signal descriptions only).
    pub per_signal: Option<SignalCounters>,
}

/// One measured description.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// What it is (`tuned`, `tuned-2`, `q16.16`, ...).
    pub label: String,
    /// The description.
    pub format: TunedFormat,
    /// The design's resources with it.
    pub resources: Resources,
    /// On the full image.
    pub measure: Measure,
    /// Whether it meets the target.
    pub meets: bool,
    /// Whether the design fits its device with it.
    pub fits: bool,
    /// Whether it is on the Pareto front of the candidates (DSP slices, LUTs, PSNR).
    pub pareto: bool,
}

/// What [`tune`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneOutcome {
    /// The candidates of step 4, in the order measured.
    pub candidates: Vec<Candidate>,
    /// Index of the choice in `candidates`.
    pub choice: usize,
    /// Whether the choice meets the target.
    pub met: bool,
    /// Observed ranges (full image).
    pub ranges: Ranges,
    /// Integer bits per group (the rule of [`modules::tuning::ranges`]).
    pub int_bits: [u32; SIGNALS],
    /// Groups the scene's paths use.
    pub used: Vec<Signal>,
    /// Renders of the search image.
    pub search_evaluations: u32,
    /// Renders of the full image in step 3.
    pub full_evaluations: u32,
    /// Which objects each measured ray was tested against ([`TuneConfig::culling`]).
    pub culling: Culling,
    /// Which pairs the range analysis observed ([`TuneConfig::observed_culling`]).
    pub observed: Culling,
}

impl TuneOutcome {
    /// The chosen candidate.
    pub fn chosen(&self) -> &Candidate {
        &self.candidates[self.choice]
    }
}

/// Which shape paths `shapes` use.
pub fn paths_of(shapes: &[Shape]) -> Paths {
    Paths::of(shapes)
}

/// Measures already made by this process, by scene content, description, algorithm and size:
/// a render is deterministic, and searches for several designs of one scene (a report's
/// `auto` rows) measure mostly the same descriptions.
type MeasureKey = ([u8; 32], TunedFormat, Algorithm, bool, Culling, u32, u32);
static MEASURED: LazyLock<Mutex<HashMap<MeasureKey, Measure>>> =
    LazyLock::new(|| Mutex::new(HashMap::new()));

/// SHA-256 of a scene's content as parsed (every camera, light, object and setting; not its
/// file name): what the memo here and `auto`'s cache key a scene by.
pub fn scene_digest(scene: &Scene) -> [u8; 32] {
    let content = Scene {
        file: String::new(),
        ..scene.clone()
    };
    Sha256::digest(format!("{content:?}").as_bytes()).into()
}

/// Renders `scene` at `size` with `format` and compares with `reference` (which must be the
/// f64 reference of `scene` at `size`, as [`reference_and_ranges`] renders it); with
/// `camera_unit` the primary rays are the camera unit's in `format`; each ray is tested
/// against the objects `culling` gives ([`TuneConfig::culling`]).
pub fn measure(
    scene: &Scene,
    format: &TunedFormat,
    algorithm: Algorithm,
    camera_unit: bool,
    culling: Culling,
    size: RenderOptions,
    reference: &Render,
) -> Result<Measure, String> {
    let key: MeasureKey = (
        scene_digest(scene),
        *format,
        algorithm,
        camera_unit,
        culling,
        size.width,
        size.height,
    );
    if let Some(m) = MEASURED.lock().ok().and_then(|m| m.get(&key).copied()) {
        return Ok(m);
    }
    let m = measure_uncached(
        scene,
        format,
        algorithm,
        camera_unit,
        culling,
        size,
        reference,
    )?;
    if let Ok(mut map) = MEASURED.lock() {
        map.insert(key, m);
    }
    Ok(m)
}

fn measure_uncached(
    scene: &Scene,
    format: &TunedFormat,
    algorithm: Algorithm,
    camera_unit: bool,
    culling: Culling,
    size: RenderOptions,
    reference: &Render,
) -> Result<Measure, String> {
    let uniform = match format.normalised() {
        TunedFormat::Signals(g) => match g.as_uniform() {
            // The uniform datapath (faster; the same bits, see `uniform_is_the_uniform_datapath`).
            Some(ff) => Format::Fixed(ff),
            None => {
                let mut ix =
                    MixedIntersector::new(MixedDatapath::new(g, algorithm)).with_culling(culling);
                if camera_unit {
                    ix = ix.with_camera_unit();
                }
                let test =
                    render(scene, &mut ix, &size, &mut |_, _| {}).map_err(|e| e.to_string())?;
                let (cmp, _) = compare(&test, reference).map_err(|e| e.to_string())?;
                return Ok(Measure {
                    psnr_db: cmp.psnr_db.unwrap_or(f64::INFINITY),
                    misclassified: cmp.hit_mismatches,
                    exceptions: ix.test_counters().total(),
                    per_signal: Some(ix.test_counters()),
                });
            }
        },
        TunedFormat::Uniform(f) => f,
    };
    let mut ix = DatapathIntersector::new(Datapath::new(uniform, algorithm)).with_culling(culling);
    if camera_unit {
        ix = ix.with_camera_unit();
    }
    let test = render(scene, &mut ix, &size, &mut |_, _| {}).map_err(|e| e.to_string())?;
    let exceptions = ix.counters().unwrap_or_default();
    let (cmp, _) = compare(&test, reference).map_err(|e| e.to_string())?;
    Ok(Measure {
        psnr_db: cmp.psnr_db.unwrap_or(f64::INFINITY),
        misclassified: cmp.hit_mismatches,
        exceptions,
        per_signal: None,
    })
}

/// The f64 reference of `scene` at `size` and the ranges it observed for `algorithm` over the
/// (ray, object) pairs `culling` lets through.
pub fn reference_and_ranges(
    scene: &Scene,
    algorithm: Algorithm,
    culling: Culling,
    size: RenderOptions,
) -> Result<(Render, Ranges), String> {
    let mut obs = ObservingIntersector::new(algorithm).with_culling(culling);
    let r = render(scene, &mut obs, &size, &mut |_, _| {}).map_err(|e| e.to_string())?;
    Ok((r, obs.ranges()))
}

fn pixels(s: RenderOptions) -> u64 {
    u64::from(s.width) * u64::from(s.height)
}

/// The search's state: what it renders against and how it judges.
/// Judges descriptions on the full image with the config's own target.
struct Judge<'a> {
    scene: &'a Scene,
    config: &'a TuneConfig,
    culling: Culling,
    reference: &'a Render,
    evaluations: u32,
}

impl Judge<'_> {
    fn meets(&mut self, f: &SignalFormats) -> Result<bool, String> {
        self.evaluations += 1;
        let m = measure(
            self.scene,
            &TunedFormat::Signals(*f),
            self.config.algorithm,
            self.config.camera_unit(),
            self.culling,
            self.config.size,
            self.reference,
        )?;
        Ok(meets(self.config, &m))
    }
}

struct Search<'a> {
    scene: &'a Scene,
    config: &'a TuneConfig,
    culling: Culling,
    reference: Render,
    misclassified_bound: Option<u64>,
    evaluations: u32,
}

impl Search<'_> {
    fn passes(&mut self, f: &SignalFormats) -> Result<bool, String> {
        self.evaluations += 1;
        let m = measure(
            self.scene,
            &TunedFormat::Signals(*f),
            self.config.algorithm,
            self.config.camera_unit(),
            self.culling,
            self.config.search_size,
            &self.reference,
        )?;
        Ok(m.psnr_db >= self.config.target_psnr_db + SEARCH_MARGIN_DB
            && self
                .misclassified_bound
                .is_none_or(|n| m.misclassified <= n))
    }
}

fn with_frac(f: &SignalFormats, s: Signal, frac: u32) -> SignalFormats {
    let mut g = *f;
    g.set(s, f.get(s).with_frac(frac));
    g
}

fn shifted(f: &SignalFormats, used: &[Signal], by: i32) -> SignalFormats {
    let mut g = *f;
    for &s in used {
        let x = f.get(s);
        let frac = (x.frac_bits() as i32 + by).max(0) as u32;
        g.set(s, x.with_frac(frac));
    }
    g
}

/// Whether `m` meets the config's target.
pub fn meets(config: &TuneConfig, m: &Measure) -> bool {
    m.psnr_db >= config.target_psnr_db
        && config
            .max_misclassified
            .is_none_or(|n| m.misclassified <= n)
}

/// Runs the search (module docs).
pub fn tune(scene: &Scene, config: &TuneConfig) -> Result<TuneOutcome, String> {
    let shapes = scene.shapes();
    let paths = paths_of(&shapes);
    let alg = config.algorithm;
    let culling = config.culling(shapes.len());
    let (full_ref, mut ranges) =
        reference_and_ranges(scene, alg, config.observed_culling(), config.size)?;
    let (search_ref, _) = reference_and_ranges(scene, alg, culling, config.search_size)?;
    // The camera unit's rays (a perspective camera: the renderer asks an engine for a row's
    // primary rays only then).
    let camera_rays =
        config.camera_unit() && scene.camera.projection == crate::scene::Projection::Perspective;
    if camera_rays {
        let c = &scene.camera;
        ranges.observe_camera(&Camera {
            location: c.location,
            direction: c.direction,
            right: c.right,
            up: c.up,
            width: config.size.width,
            height: config.size.height,
        });
    }
    if config.traversal_unit() {
        ranges.observe_slab_depths();
    }
    let rays_bound = full_ref
        .max_abs_ray_origin
        .max(scene.needs().ray_origin_max_abs_coordinate);
    let range = coordinate_range(&shapes, rays_bound).map_err(|e| e.to_string())?;
    let ib = int_bits(&ranges, &static_bounds(range, alg, paths), alg);
    let used: Vec<Signal> = Signal::ALL
        .into_iter()
        .filter(|s| s.is_used(alg, paths) || (camera_rays && s.unit() == SignalUnit::Camera))
        .collect();
    let traversal = config.traversal_unit();
    let start = SignalFormats::from_array(Signal::ALL.map(|s| {
        let i = ib[s.index()];
        let frac = if used.contains(&s) {
            START_FRAC_BITS.min(64 - i)
        } else if traversal && s.unit() == SignalUnit::Traversal {
            TRAVERSAL_WORD_BITS.saturating_sub(i)
        } else {
            0
        };
        SignalFormat::new(i, frac).expect("integer bits within 1..=64")
    }));
    let bound = config.max_misclassified.map(|n| {
        // The same share of the search image's pixels.
        n * pixels(config.search_size) / pixels(config.size).max(1)
    });
    let mut search = Search {
        scene,
        config,
        culling,
        reference: search_ref,
        misclassified_bound: bound,
        evaluations: 0,
    };
    let mut cur = start;
    if config.per_signal && search.passes(&cur)? {
        // Binary search per group, then single-bit steps until nothing changes.
        for &s in &used {
            let (mut lo, mut hi) = (0u32, cur.get(s).frac_bits());
            while lo < hi {
                let mid = (lo + hi) / 2;
                if search.passes(&with_frac(&cur, s, mid))? {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            cur = with_frac(&cur, s, hi);
        }
        for _ in 1..MAX_PASSES {
            let mut changed = false;
            for &s in &used {
                let f = cur.get(s).frac_bits();
                if f > 0 && search.passes(&with_frac(&cur, s, f - 1))? {
                    cur = with_frac(&cur, s, f - 1);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
    // Step 3: confirm on the full image (adding bits while it misses), then lower groups
    // one bit at a time while the full image still meets the target.
    let mut full = Judge {
        scene,
        config,
        culling,
        reference: &full_ref,
        evaluations: 0,
    };
    let mut confirmed = None;
    for extra in 0..=MAX_CONFIRM_STEPS {
        if !config.per_signal {
            break;
        }
        let f = shifted(&cur, &used, extra as i32);
        if full.meets(&f)? {
            confirmed = Some(f);
            break;
        }
    }
    let dsp_of = |f: &SignalFormats| {
        format_resources(config.design, &TunedFormat::Signals(*f), alg, paths).dsp
    };
    let tuned = match confirmed {
        Some(mut f) => {
            for _ in 0..MAX_PASSES {
                let mut changed = false;
                // DSP slices first: a group narrowed to a port boundary, where that saves
                // slices.
                for &s in &used {
                    let g = f.get(s);
                    for &edge in &DSP_EDGES {
                        if edge >= g.width() || edge <= g.int_bits() {
                            continue;
                        }
                        let c = with_frac(&f, s, edge - g.int_bits());
                        if dsp_of(&c) < dsp_of(&f) && full.meets(&c)? {
                            f = c;
                            changed = true;
                            break;
                        }
                    }
                }
                for &s in &used {
                    let b = f.get(s).frac_bits();
                    if b > 0 && full.meets(&with_frac(&f, s, b - 1))? {
                        f = with_frac(&f, s, b - 1);
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            f
        }
        // Nothing meets it: the most precise start.
        None => start,
    };
    let full_evaluations = full.evaluations;
    // Step 4: the candidates, measured in parallel (each render is deterministic and the
    // list keeps its order).
    let mut list: Vec<(String, TunedFormat)> = Vec::new();
    if config.per_signal {
        list.push(("tuned".to_string(), TunedFormat::Signals(tuned)));
        if cur != tuned {
            list.push(("search".to_string(), TunedFormat::Signals(cur)));
        }
    }
    for by in LADDER.into_iter().filter(|_| config.per_signal) {
        let f = TunedFormat::Signals(shifted(&tuned, &used, by));
        if list.iter().any(|(_, g)| *g == f) {
            continue;
        }
        let label = if by < 0 {
            format!("ladder{by}")
        } else {
            format!("ladder+{by}")
        };
        list.push((label, f));
    }
    for name in UNIFORM_CANDIDATES {
        let f: Format = name
            .parse()
            .map_err(|e: modules::format::FormatError| e.to_string())?;
        list.push((name.to_string(), TunedFormat::Uniform(f)));
    }
    let device = config.design.device;
    let mut candidates = list
        .into_par_iter()
        .map(|(label, format)| {
            let m = measure(
                scene,
                &format,
                alg,
                config.camera_unit(),
                culling,
                config.size,
                &full_ref,
            )?;
            let resources = format_resources(config.design, &format, alg, paths);
            Ok(Candidate {
                label,
                format,
                resources,
                measure: m,
                meets: meets(config, &m),
                fits: resources.fits(device),
                pareto: false,
            })
        })
        .collect::<Result<Vec<Candidate>, String>>()?;
    mark_pareto(&mut candidates);
    let (choice, met) = choose(&candidates);
    Ok(TuneOutcome {
        candidates,
        choice,
        met,
        ranges,
        int_bits: ib,
        used,
        search_evaluations: search.evaluations,
        full_evaluations,
        culling,
        observed: config.observed_culling(),
    })
}

fn key(c: &Candidate) -> (u32, u32, u32) {
    (c.resources.dsp, c.resources.luts, c.resources.flip_flops)
}

/// Marks the candidates no other beats in DSP slices, LUTs and PSNR at once.
fn mark_pareto(cs: &mut [Candidate]) {
    let flags: Vec<bool> = cs
        .iter()
        .map(|a| {
            !cs.iter().any(|b| {
                let le = b.resources.dsp <= a.resources.dsp
                    && b.resources.luts <= a.resources.luts
                    && b.measure.psnr_db >= a.measure.psnr_db;
                let lt = b.resources.dsp < a.resources.dsp
                    || b.resources.luts < a.resources.luts
                    || b.measure.psnr_db > a.measure.psnr_db;
                le && lt
            })
        })
        .collect();
    for (c, f) in cs.iter_mut().zip(flags) {
        c.pareto = f;
    }
}

/// Step 4's choice (module docs) and whether it meets the target.
fn choose(cs: &[Candidate]) -> (usize, bool) {
    let best_meeting = cs
        .iter()
        .enumerate()
        .filter(|(_, c)| c.meets && c.fits)
        .min_by(|(i, a), (j, b)| {
            key(a)
                .cmp(&key(b))
                .then(b.measure.psnr_db.total_cmp(&a.measure.psnr_db))
                .then(i.cmp(j))
        });
    if let Some((i, _)) = best_meeting {
        return (i, true);
    }
    let most_accurate = |fit_only: bool| {
        cs.iter()
            .enumerate()
            .filter(|(_, c)| c.fits || !fit_only)
            .max_by(|(i, a), (j, b)| {
                a.measure
                    .psnr_db
                    .total_cmp(&b.measure.psnr_db)
                    .then(key(b).cmp(&key(a)))
                    .then(j.cmp(i))
            })
            .map(|(i, _)| i)
    };
    (
        most_accurate(true).or(most_accurate(false)).unwrap_or(0),
        false,
    )
}
