//! One render job through the accelerator model: what `rtaccel render` runs and what
//! `rtaccel report` sweeps.
//!
//! [`run_job`] renders the scene twice: through the f64 software path (the reference, and the
//! measure of how far ray origins reach, which `--format auto` needs), then through the
//! accelerator model with an [`AcceleratorIntersector`]: the scene's objects are loaded once
//! through the ShapeLoader at elaboration, and every primary and shadow ray goes through
//! [`Accelerator::find_intersections`], a row of primary rays and then that row's shadow rays
//! per batch. It compares the two images and fills [`JobStats`] with the `--stats` JSON's
//! required keys (listed in README.md) and the model's other figures.
//!
//! [`run_job_streamed`] gives the same figures and images without keeping either render
//! whole (what `rtaccel render` runs): bounded memory at any size.
//!
//! It is pure: no printing, no files. The deterministic figures (everything in [`JobStats`]
//! except `sim_wall_s` and the `wall` section) are the same, bit for bit, on every run of the
//! same scene and configuration; the wall-clock figures are measured and kept apart in
//! [`WallStats`].
//!
//! ```
//! use testbenches::job::{run_job, JobConfig};
//! use testbenches::scene::parse_str;
//!
//! let scene = parse_str("s.pov", "camera { location <0,1,-4> look_at 0 }
//!     light_source { <3,5,-4> color rgb 1 }
//!     sphere { 0, 1 pigment { color rgb <1,0.5,0> } } plane { y, -1 pigment { color rgb 0.7 } }").unwrap();
//! let config = JobConfig { width: 16, height: 12, ..JobConfig::default() };
//! let job = run_job(&scene, &config).unwrap();
//! let s = &job.stats;
//! assert_eq!((s.preset.as_str(), s.rays), ("seed-parallel", s.primary_rays + s.shadow_rays));
//! assert_eq!(s.intersection_tests, s.rays * 2);
//! assert!(s.cycles > 0 && s.ns_per_test.unwrap() > 0.0);
//! // The model's image is close to the f64 path's.
//! assert!(s.psnr_db_vs_f64.map_or(true, |db| db > 30.0), "{s:?}");
//! ```

mod config;
mod intersector;
mod stats;

use std::ops::Range;
use std::time::{Duration, Instant};

use image::RgbImage;
use modules::accel::{AccelStats, Accelerator, Elaboration};
use modules::format::FormatChoice;

use crate::tune::auto::AutoChoice;

use crate::render::{
    compare, encode_row, render, BvhIntersector, Comparison, Intersector, Render, RenderCounts,
    RenderError, RenderSummary, RowComparison, RowRenderer, SoftwareIntersector,
};
use crate::scene::Scene;

pub use config::{JobConfig, JobError, Pass, DEFAULT_FORMAT};
pub use intersector::AcceleratorIntersector;
use intersector::Timed;
pub use stats::{
    reference_name, FormatSearch, JobStats, RaysByKind, SeedFigures, WallStats,
    SEED_ACCELERATOR_NS_PER_TEST, SEED_INTERSECTION_TESTS, SEED_SOFTWARE_NS_PER_TEST,
};

/// What a job produced.
pub struct JobOutcome {
    /// The model's render.
    pub render: Render,
    /// The f64 software path's render.
    pub reference: Render,
    /// The comparison of the two.
    pub comparison: Comparison,
    /// Per-pixel error map (see [`crate::render::compare`]).
    pub error_map: RgbImage,
    /// The figures.
    pub stats: JobStats,
    /// The accelerator's own figures.
    pub accel_stats: AccelStats,
    /// The accelerator after the run (elaboration, recorder for waveforms).
    pub accelerator: Accelerator,
}

/// The bound on ray-origin coordinates `auto` must hold: the f64 pass's measure, or the camera
/// and lights if that is larger.
pub fn rays_bound(scene: &Scene, reference: &Render) -> f64 {
    reference
        .max_abs_ray_origin
        .max(scene.needs().ray_origin_max_abs_coordinate)
}

/// The f64 reference render of `scene` (the software path with
/// [`modules::datapath::REFERENCE_ALGORITHM`], whatever `config.algorithm` is: one reference
/// for every configuration) and its wall time inside the intersector.
pub fn render_reference(
    scene: &Scene,
    config: &JobConfig,
    progress: &mut dyn FnMut(Pass, u32, u32),
) -> Result<(Render, Duration), JobError> {
    let mut sw = reference_intersector(config);
    let mut timed = Timed {
        inner: sw.as_mut(),
        wall: Duration::ZERO,
    };
    let r = render(scene, &mut timed, &config.render_options(), &mut |d, n| {
        progress(Pass::Reference, d, n)
    })
    .map_err(JobError::Render)?;
    Ok((r, timed.wall))
}

/// The f64 reference's engine: the brute-force software path, or for a design with a
/// traversal unit the same `f64` test through the host's hierarchy ([`BvhIntersector`]),
/// whose answers are the brute force's (`modules::bvh`) at a scene size the brute force
/// cannot reach.
fn reference_intersector(config: &JobConfig) -> Box<dyn Intersector> {
    if config.preset.traversal.is_some() {
        Box::new(BvhIntersector::new())
    } else {
        Box::new(SoftwareIntersector::new())
    }
}

/// Elaborates the accelerator for `scene` (objects loaded through the ShapeLoader).
pub fn elaborate(
    scene: &Scene,
    config: &JobConfig,
    rays_bound: f64,
) -> Result<Accelerator, JobError> {
    elaborate_searched(scene, config, rays_bound).map(|(acc, _)| acc)
}

/// [`elaborate`], with what `auto`'s search chose when the job asked for `auto`.
pub fn elaborate_searched(
    scene: &Scene,
    config: &JobConfig,
    rays_bound: f64,
) -> Result<(Accelerator, Option<AutoChoice>), JobError> {
    let mut accel = config.accel_config(rays_bound);
    let mut searched = None;
    if config.format == FormatChoice::Auto {
        let search = crate::tune::auto::search_config(
            config.render_options(),
            config.preset,
            config.algorithm,
        );
        let choice = crate::tune::auto::resolve(scene, &search, config.tune_cache.as_deref())
            .map_err(JobError::Auto)?;
        accel.format = choice.format.into();
        accel.format_auto = true;
        searched = Some(choice);
    }
    let acc = Accelerator::elaborate(accel, &scene.shapes()).map_err(JobError::Elab)?;
    if config.record && config.trace_rays.is_none() {
        if let Some(h) = acc.sim_handle() {
            h.set_recording(true);
        }
    }
    Ok((acc, searched))
}

/// Runs the job (see the module docs).
pub fn run_job(scene: &Scene, config: &JobConfig) -> Result<JobOutcome, JobError> {
    run_job_with_progress(scene, config, &mut |_, _, _| {})
}

/// [`run_job`], calling `progress(pass, rows_done, rows)` after each row of each pass.
pub fn run_job_with_progress(
    scene: &Scene,
    config: &JobConfig,
    progress: &mut dyn FnMut(Pass, u32, u32),
) -> Result<JobOutcome, JobError> {
    let started = Instant::now();
    let (reference, software_wall) = render_reference(scene, config, progress)?;
    run_model(scene, config, reference, software_wall, started, progress)
}

/// [`run_job_with_progress`] that records the rays `window(reference)` picks once the f64
/// reference is rendered (`config.trace_rays` is replaced): a window placed in the image, such
/// as [`crate::waves::centre_row_rays`], needs the reference's ray numbering.
pub fn run_job_with_trace_window(
    scene: &Scene,
    config: &JobConfig,
    window: &dyn Fn(&Render) -> Range<u64>,
    progress: &mut dyn FnMut(Pass, u32, u32),
) -> Result<JobOutcome, JobError> {
    let started = Instant::now();
    let (reference, software_wall) = render_reference(scene, config, progress)?;
    let config = JobConfig {
        trace_rays: Some(window(&reference)),
        ..config.clone()
    };
    run_model(scene, &config, reference, software_wall, started, progress)
}

/// [`run_job`] with the f64 reference already rendered (a sweep renders it once per scene and
/// size, for every algorithm): `reference` and its wall time `reference_wall` must come from
/// [`render_reference`] with the same size as `config`.
pub fn run_job_with_reference(
    scene: &Scene,
    config: &JobConfig,
    reference: Render,
    reference_wall: Duration,
    progress: &mut dyn FnMut(Pass, u32, u32),
) -> Result<JobOutcome, JobError> {
    run_model(
        scene,
        config,
        reference,
        reference_wall,
        Instant::now(),
        progress,
    )
}

fn run_model(
    scene: &Scene,
    config: &JobConfig,
    reference: Render,
    software_wall: Duration,
    started: Instant,
    progress: &mut dyn FnMut(Pass, u32, u32),
) -> Result<JobOutcome, JobError> {
    let bound = rays_bound(scene, &reference);
    let t = Instant::now();
    let (acc, searched) = elaborate_searched(scene, config, bound)?;
    let elaborate_wall = t.elapsed();
    // The shapes only for the intersector's fingerprint: not kept through the render.
    let mut ai = AcceleratorIntersector::new(acc, &scene.shapes())?;
    let rendered = render(scene, &mut ai, &config.render_options(), &mut |d, n| {
        progress(Pass::Accelerator, d, n)
    });
    if let Some(e) = ai.take_error() {
        return Err(e);
    }
    let test = rendered.map_err(JobError::Render)?;
    let sim_wall = ai.wall();
    let accelerator = ai.into_accelerator();
    let (comparison, error_map) = compare(&test, &reference).map_err(JobError::Render)?;
    let walls = Walls {
        sim: sim_wall,
        elaborate: elaborate_wall,
        software: software_wall,
        started,
    };
    let (mut stats, a) = figures(
        config,
        &accelerator,
        (&test.counts, test.max_abs_ray_origin),
        &comparison,
        &reference.counts,
        walls,
        searched.as_ref(),
    );
    stats.stand_ins = scene.stand_ins.clone();
    Ok(JobOutcome {
        render: test,
        reference,
        comparison,
        error_map,
        stats,
        accel_stats: a,
        accelerator,
    })
}

/// Which rays to trace, from the f64 pass's figures (see [`run_job_streamed`]).
pub type TraceWindow = dyn Fn(&RenderSummary) -> Range<u64>;

/// What [`run_job_streamed`] produced: the images and the figures, no per-pixel render.
pub struct StreamedJob {
    /// The model's render as the 8-bit sRGB image written to the PNG.
    pub image: RgbImage,
    /// Per-pixel error map (see [`crate::render::compare`]).
    pub error_map: RgbImage,
    /// The comparison with the f64 path.
    pub comparison: Comparison,
    /// The f64 path's figures (counts, ray numbering).
    pub reference: RenderSummary,
    /// The figures.
    pub stats: JobStats,
    /// The accelerator's own figures.
    pub accel_stats: AccelStats,
    /// The accelerator after the run (elaboration, recorder for waveforms).
    pub accelerator: Accelerator,
}

/// Bytes a pixel that [`run_job_streamed`] keeps for the whole run: the model's 8-bit image
/// and the error map (3 bytes each). Everything else is a row or a table per row.
pub const STREAMED_BYTES_PER_PIXEL: u64 = 6;

/// [`run_job_with_trace_window`] (or [`run_job_with_progress`] when `window` is `None`) in
/// bounded memory: the images are made a row at a time and no render is kept whole.
///
/// The f64 path runs twice: once ahead of the model, for the ray-origin bound `auto` needs,
/// the ray numbering a window needs and its wall time, then row by row beside the model, each
/// row compared as it is made. The figures are [`run_job`]'s, bit for bit (the wall-clock
/// ones apart; `software_wall_s` is the first f64 pass's). `on_elaborated` sees the
/// accelerator before its first ray (to stream its trace to files). `stop()` is asked after every row;
/// when it answers `true` the job ends early with `Ok(None)`.
///
/// ```
/// use testbenches::job::{run_job, run_job_streamed, JobConfig};
/// use testbenches::scene::parse_str;
/// let scene = parse_str("s.pov", "camera { location <0,1,-4> look_at 0 }
///     light_source { <3,5,-4> color rgb 1 } sphere { 0, 1 }").unwrap();
/// let config = JobConfig { width: 16, height: 12, ..JobConfig::default() };
/// let whole = run_job(&scene, &config).unwrap();
/// let streamed = run_job_streamed(&scene, &config, None, &mut |_| {}, &mut |_, _, _| {}, &|| false)
///     .unwrap()
///     .unwrap();
/// assert_eq!(streamed.image, whole.render.to_rgb8());
/// assert_eq!(streamed.stats.deterministic_json(), whole.stats.deterministic_json());
/// ```
pub fn run_job_streamed(
    scene: &Scene,
    config: &JobConfig,
    window: Option<&TraceWindow>,
    on_elaborated: &mut dyn FnMut(&Accelerator),
    progress: &mut dyn FnMut(Pass, u32, u32),
    stop: &dyn Fn() -> bool,
) -> Result<Option<StreamedJob>, JobError> {
    let started = Instant::now();
    let opts = config.render_options();
    let (width, height) = (opts.width, opts.height);
    let mut sw = reference_intersector(config);
    let mut timed = Timed {
        inner: sw.as_mut(),
        wall: Duration::ZERO,
    };
    let mut rows = RowRenderer::new(scene, &mut timed, &opts).map_err(JobError::Render)?;
    while let Some(row) = rows.next_row().map_err(JobError::Render)? {
        progress(Pass::Reference, row.index + 1, height);
        if stop() {
            return Ok(None);
        }
    }
    let reference = rows.finish();
    let software_wall = timed.wall;
    let windowed;
    let config = match window {
        Some(window) => {
            windowed = JobConfig {
                trace_rays: Some(window(&reference)),
                ..config.clone()
            };
            &windowed
        }
        None => config,
    };
    let bound = reference
        .max_abs_ray_origin
        .max(scene.needs().ray_origin_max_abs_coordinate);
    let t = Instant::now();
    let (acc, searched) = elaborate_searched(scene, config, bound)?;
    let elaborate_wall = t.elapsed();
    on_elaborated(&acc);
    // The shapes only for the intersector's fingerprint: not kept through the render.
    let mut ai = AcceleratorIntersector::new(acc, &scene.shapes())?;
    let mut image = RgbImage::new(width, height);
    let mut cmp = RowComparison::new(width, height);
    let row_bytes = width as usize * 3;
    let mut reference_row = vec![0u8; row_bytes];
    let mut sw = reference_intersector(config);
    let mut reference_rows =
        RowRenderer::new(scene, sw.as_mut(), &opts).map_err(JobError::Render)?;
    let gamma = scene.assumed_gamma;
    let mut stopped = false;
    let rendered: Result<RenderSummary, RenderError> = (|| {
        let mut test_rows = RowRenderer::new(scene, &mut ai, &opts)?;
        while let Some(t) = test_rows.next_row()? {
            let Some(r) = reference_rows.next_row()? else {
                return Err(RenderError::SizeMismatch(width, height, width, t.index));
            };
            let at = t.index as usize * row_bytes;
            let test_row = &mut image.as_mut()[at..at + row_bytes];
            encode_row(t.color, gamma, test_row);
            encode_row(r.color, gamma, &mut reference_row);
            cmp.add_row(
                test_row,
                t.object,
                t.depth,
                &reference_row,
                r.object,
                r.depth,
            );
            progress(Pass::Accelerator, t.index + 1, height);
            if stop() {
                stopped = true;
                break;
            }
        }
        Ok(test_rows.finish())
    })();
    if let Some(e) = ai.take_error() {
        return Err(e);
    }
    let test = rendered.map_err(JobError::Render)?;
    if stopped {
        return Ok(None);
    }
    let sim_wall = ai.wall();
    let accelerator = ai.into_accelerator();
    let (comparison, error_map) = cmp.finish();
    let walls = Walls {
        sim: sim_wall,
        elaborate: elaborate_wall,
        software: software_wall,
        started,
    };
    let (mut stats, a) = figures(
        config,
        &accelerator,
        (&test.counts, test.max_abs_ray_origin),
        &comparison,
        &reference.counts,
        walls,
        searched.as_ref(),
    );
    stats.stand_ins = scene.stand_ins.clone();
    Ok(Some(StreamedJob {
        image,
        error_map,
        comparison,
        reference,
        stats,
        accel_stats: a,
        accelerator,
    }))
}

/// The f64 path's wall time per intersection test.
fn software_ns_per_test(wall: Duration, reference: &RenderCounts) -> Option<f64> {
    let tests = reference.intersection_tests;
    (tests > 0).then(|| wall.as_secs_f64() * 1e9 / tests as f64)
}

/// The wall times of a job's passes.
struct Walls {
    sim: Duration,
    elaborate: Duration,
    software: Duration,
    started: Instant,
}

/// The `--stats` figures and the accelerator's own of a finished job: `test` is the model
/// render's counts and largest ray-origin coordinate, `reference_counts` the f64 pass's.
fn figures(
    config: &JobConfig,
    accelerator: &Accelerator,
    test: (&RenderCounts, f64),
    comparison: &Comparison,
    reference_counts: &RenderCounts,
    w: Walls,
    searched: Option<&AutoChoice>,
) -> (JobStats, AccelStats) {
    let wall = WallStats {
        sim_wall_s: w.sim.as_secs_f64(),
        elaborate_wall_s: w.elaborate.as_secs_f64(),
        software_wall_s: w.software.as_secs_f64(),
        software_ns_per_test: software_ns_per_test(w.software, reference_counts),
        total_wall_s: w.started.elapsed().as_secs_f64(),
    };
    let a = accelerator.stats();
    let mut stats = job_stats(config, accelerator, &a, test.0, test.1, comparison, wall);
    stats.format_search = searched.map(|c| FormatSearch {
        candidate: c.label.clone(),
        meets_target: c.met,
        target_psnr_db: c.target_psnr_db,
    });
    (stats, a)
}

/// The `--stats` figures of a job whose model render counted `counts`.
fn job_stats(
    config: &JobConfig,
    accelerator: &Accelerator,
    a: &AccelStats,
    counts: &RenderCounts,
    max_abs_ray_origin: f64,
    comparison: &Comparison,
    wall: WallStats,
) -> JobStats {
    let e: &Elaboration = accelerator.elaboration();
    JobStats {
        scene: config.scene.clone(),
        width: config.width,
        height: config.height,
        preset: a.preset.to_string(),
        format: a.format.clone(),
        algorithm: a.algorithm.to_string(),
        clock_mhz: a.clock_mhz,
        rays: a.rays,
        intersection_tests: a.intersection_tests,
        cycles: a.cycles,
        ns_per_test: a.ns_per_test,
        sim_wall_s: wall.sim_wall_s,
        psnr_db_vs_f64: comparison.psnr_db,
        pixels_differing_vs_f64: comparison.pixels_differing,
        max_abs_depth_error: comparison.max_abs_depth_error,
        overflows: a.counters.overflows,
        multipliers: a.multipliers,
        end_to_end_ns_per_test: a.end_to_end_ns_per_test,
        link_utilisation: a.link_utilisation,
        reference: reference_name(),
        format_requested: config.format.to_string(),
        fidelity: a.fidelity.to_string(),
        link: a.link.to_string(),
        rays_in_flight: config.rays_in_flight,
        cache_capacity: config.cache_capacity,
        objects: e.objects,
        paths: e.paths.iter().map(|p| p.to_string()).collect(),
        dsp48e: a.dsp48e,
        luts: a.luts,
        flip_flops: a.flip_flops,
        device: a.device.name.to_string(),
        device_dsp48e: a.device.dsp_slices,
        device_luts: a.device.luts,
        device_flip_flops: a.device.flip_flops,
        fits: a.fits,
        div_by_zero: a.counters.div_by_zero,
        invalid: a.counters.invalid,
        overflows_discarded: a.overflows_discarded,
        pixels_touched_by_overflow: counts.pixels_touched_by_overflow,
        pixels_touched_by_invalid: counts.pixels_touched_by_invalid,
        pixels_touched_by_div_by_zero: counts.pixels_touched_by_div_by_zero,
        primary_rays: counts.primary_rays,
        shadow_rays: counts.shadow_rays,
        primary_hits: counts.primary_hits,
        misclassified_primary_hits: comparison.hit_mismatches,
        mean_abs_depth_error: comparison.mean_abs_depth_error,
        cycles_per_test: a.cycles_per_test,
        end_to_end_ns: a.end_to_end_ns,
        load_ns: a.load_ns,
        link_messages: a.link_messages,
        link_bytes: a.link_bytes,
        kernel_activations: a.kernel_activations,
        box_tests: a.box_tests,
        tests_by_shape: a.tests_by_shape,
        host_tests: counts.host_tests,
        host_tests_by_shape: counts
            .host_tests_by_shape
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(k, n)| (k.to_string(), n))
            .collect(),
        rays_by_kind: RaysByKind {
            primary: counts.primary_rays,
            shadow: counts.shadow_rays,
            reflected: counts.reflected_rays,
            refracted: counts.refracted_rays,
        },
        accelerated_share: {
            let all = a.intersection_tests + counts.host_tests;
            (all > 0).then(|| a.intersection_tests as f64 / all as f64)
        },
        stand_ins: Vec::new(),
        node_fetches: a.node_fetches,
        node_cache_hit_rate: a.node_cache_hit_rate,
        dram_bytes: a.dram_bytes,
        ns_per_ray: a.ns_per_ray,
        max_abs_ray_origin,
        format_search: None,
        seed: SeedFigures::default(),
        wall,
    }
}

#[cfg(test)]
mod tests {
    use modules::accel::{ElabError, Fault, Fidelity};

    use super::*;
    use crate::scene::parse_str;

    const SCENE: &str = "camera { location <0,1,-4> look_at 0 }
        light_source { <3,5,-4> color rgb 1 }
        sphere { 0, 1 pigment { color rgb <1,0.5,0> } } plane { y, -1 pigment { color rgb 0.7 } }";

    fn small() -> JobConfig {
        JobConfig {
            width: 12,
            height: 9,
            ..JobConfig::default()
        }
    }

    #[test]
    fn every_ray_goes_through_the_accelerator() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        let job = run_job(&scene, &small()).unwrap();
        let s = &job.stats;
        assert_eq!(s.rays, job.render.counts.rays);
        assert_eq!(s.intersection_tests, job.render.counts.intersection_tests);
        assert_eq!(s.primary_rays, 12 * 9);
        assert_eq!(job.accel_stats.rays, s.primary_rays + s.shadow_rays);
        assert_eq!(s.objects, 2);
        assert_eq!(s.paths, ["sphere", "plane"]);
        assert_eq!((s.multipliers, s.dsp48e), (11, 44));
        assert_eq!(s.clock_mhz, Some(64.0));
        assert!(s.end_to_end_ns_per_test.unwrap() > s.ns_per_test.unwrap());
        // Objects crossed the link once (at elaboration), then one message per ray each way.
        assert_eq!(s.link_messages, 2 * s.rays + 2);
    }

    #[test]
    fn deterministic_figures_repeat_exactly() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        let a = run_job(&scene, &small()).unwrap();
        let b = run_job(&scene, &small()).unwrap();
        assert_eq!(a.stats.deterministic_json(), b.stats.deterministic_json());
        assert_eq!(a.render, b.render);
    }

    #[test]
    fn the_streamed_job_gives_the_whole_job_s_images_and_figures() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        for (fidelity, format) in [
            (Fidelity::At, "q16.16"),
            (Fidelity::Lt, "q8.24"),
            (Fidelity::Untimed, "q8.24"),
            (Fidelity::Untimed, "auto"),
        ] {
            let config = JobConfig {
                fidelity,
                format: format.parse().unwrap(),
                ..small()
            };
            let whole = run_job(&scene, &config).unwrap();
            let mut elaborated = 0;
            let mut rows = 0;
            let streamed = run_job_streamed(
                &scene,
                &config,
                None,
                &mut |_| elaborated += 1,
                &mut |_, _, _| rows += 1,
                &|| false,
            )
            .unwrap()
            .unwrap();
            let ctx = format!("{fidelity} {format}");
            assert_eq!((elaborated, rows), (1, 2 * 9), "{ctx}");
            assert_eq!(streamed.image, whole.render.to_rgb8(), "{ctx}");
            assert_eq!(streamed.error_map, whole.error_map, "{ctx}");
            assert_eq!(streamed.comparison, whole.comparison, "{ctx}");
            assert_eq!(
                streamed.stats.deterministic_json(),
                whole.stats.deterministic_json(),
                "{ctx}"
            );
        }
        // Overflow pixels counted row by row as over the whole frame.
        let config = JobConfig {
            format: "q8.24".parse().unwrap(),
            ..small()
        };
        let streamed = run_job_streamed(
            &scene,
            &config,
            None,
            &mut |_| {},
            &mut |_, _, _| {},
            &|| false,
        )
        .unwrap()
        .unwrap();
        assert!(streamed.stats.pixels_touched_by_overflow > 0);
    }

    #[test]
    fn a_stopped_streamed_job_ends_early_with_nothing() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        let rows = std::cell::Cell::new(0);
        let out = run_job_streamed(
            &scene,
            &small(),
            None,
            &mut |_| {},
            &mut |_, _, _| rows.set(rows.get() + 1),
            &|| rows.get() >= 12,
        )
        .unwrap();
        assert!(out.is_none());
        assert_eq!(rows.get(), 12, "stopped at the row it was asked to");
    }

    #[test]
    fn a_reused_reference_gives_the_same_figures() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        let config = small();
        let (reference, wall) = render_reference(&scene, &config, &mut |_, _, _| {}).unwrap();
        let a = run_job(&scene, &config).unwrap();
        let b =
            run_job_with_reference(&scene, &config, reference, wall, &mut |_, _, _| {}).unwrap();
        assert_eq!(a.stats.deterministic_json(), b.stats.deterministic_json());
    }

    #[test]
    fn fidelities_answer_the_same() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        let at = run_job(&scene, &small()).unwrap();
        for fidelity in [Fidelity::Lt, Fidelity::Untimed] {
            let other = run_job(
                &scene,
                &JobConfig {
                    fidelity,
                    ..small()
                },
            )
            .unwrap();
            assert_eq!(other.render.color, at.render.color, "{fidelity}");
        }
    }

    #[test]
    fn overflowing_format_marks_the_pixels_it_touched() {
        // q8.24 holds |x| < 128: the plane's far hits overflow, the near sphere does not.
        let scene = parse_str("s.pov", SCENE).unwrap();
        let mut touched_at_each = Vec::new();
        for fidelity in [Fidelity::Untimed, Fidelity::Lt, Fidelity::At] {
            let config = JobConfig {
                format: "q8.24".parse().unwrap(),
                fidelity,
                ..small()
            };
            let job = run_job(&scene, &config).unwrap();
            let s = &job.stats;
            assert!(s.overflows > 0, "{fidelity}: {s:?}");
            let touched = job
                .render
                .exceptions
                .iter()
                .filter(|e| e.overflow())
                .count() as u64;
            assert_eq!(s.pixels_touched_by_overflow, touched);
            assert!(touched > 0 && touched < 12 * 9, "{fidelity}: {touched}");
            touched_at_each.push((s.overflows, touched));
        }
        assert!(
            touched_at_each.windows(2).all(|w| w[0] == w[1]),
            "{touched_at_each:?}"
        );
    }

    #[test]
    fn deadlock_is_an_error_naming_the_blocked_processes() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        let config = JobConfig {
            fault: Some(Fault::StalledFifo {
                fifo: "top.accel.idfifo".to_string(),
            }),
            ..small()
        };
        let err = match run_job(&scene, &config) {
            Err(e) => e,
            Ok(_) => panic!("a stalled IdFifo must deadlock"),
        };
        let msg = err.to_string();
        assert!(matches!(err, JobError::Run(_)), "{msg}");
        assert!(
            msg.contains("deadlock") && msg.contains("top.accel"),
            "{msg}"
        );
    }

    #[test]
    fn too_many_objects_is_an_elaboration_error() {
        let scene = parse_str("s.pov", SCENE).unwrap();
        let config = JobConfig {
            cache_capacity: 1,
            ..small()
        };
        assert!(matches!(
            run_job(&scene, &config),
            Err(JobError::Elab(ElabError::TooManyObjects {
                objects: 2,
                capacity: 1
            }))
        ));
    }
}
