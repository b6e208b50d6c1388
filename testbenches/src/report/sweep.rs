//! The design space a report sweeps and its run: every configuration through the accelerator
//! model against one shared f64 reference per algorithm, in parallel, collected in sweep order.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use modules::accel::{Fidelity, LinkPreset, Preset};
use modules::format::FormatChoice;
use modules::Algorithm;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::by_name;
use super::rows::{Figures, Row, WallRow};
use super::shard::Shard;
use crate::job::{self, JobConfig};
use crate::render::Render;
use crate::scene::Scene;

/// Primary tests (pixels x objects) above which `report` halves its default 320x240 size.
pub const DEFAULT_PRIMARY_TEST_BUDGET: u64 = 2_000_000;

/// The design space one report sweeps, and what stays fixed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// Scene name as given.
    pub scene: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Number formats.
    #[serde(with = "by_name::list")]
    pub formats: Vec<FormatChoice>,
    /// Ray-sphere algorithms.
    #[serde(with = "by_name::list")]
    pub algorithms: Vec<Algorithm>,
    /// Presets.
    #[serde(with = "by_name::list")]
    pub presets: Vec<Preset>,
    /// Fidelities.
    #[serde(with = "by_name::list")]
    pub fidelities: Vec<Fidelity>,
    /// Host link.
    #[serde(with = "by_name")]
    pub link: LinkPreset,
    /// Rays the host may have unanswered.
    pub rays_in_flight: usize,
}

/// One configuration of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Position in the sweep (its row).
    pub index: usize,
    /// Format.
    pub format: FormatChoice,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Preset.
    pub preset: Preset,
    /// Fidelity.
    pub fidelity: Fidelity,
}

impl Sweep {
    /// The full sweep of issue 7 on `scene` at `width` x `height`: formats f64, f32, q8.24,
    /// q16.16, q24.8, q32.32, auto; textbook and robust; seed-shared, seed-parallel, pipelined;
    /// at and lt; the Sce-Mi link and a blocking host (the seed's).
    pub fn new(scene: &str, width: u32, height: u32) -> Sweep {
        let p = |s: &str| s.parse::<FormatChoice>().expect("format name");
        Sweep {
            scene: scene.to_string(),
            width,
            height,
            formats: ["f64", "f32", "q8.24", "q16.16", "q24.8", "q32.32", "auto"]
                .into_iter()
                .map(p)
                .collect(),
            algorithms: vec![Algorithm::Textbook, Algorithm::Robust],
            presets: vec![Preset::SeedShared, Preset::SeedParallel, Preset::Pipelined],
            fidelities: vec![Fidelity::At, Fidelity::Lt],
            link: LinkPreset::Scemi,
            rays_in_flight: 1,
        }
    }

    /// Every configuration, in row order (algorithm, format, preset, fidelity).
    pub fn points(&self) -> Vec<Point> {
        let mut out = Vec::new();
        for &algorithm in &self.algorithms {
            for &format in &self.formats {
                for &preset in &self.presets {
                    for &fidelity in &self.fidelities {
                        out.push(Point {
                            index: out.len(),
                            format,
                            algorithm,
                            preset,
                            fidelity,
                        });
                    }
                }
            }
        }
        out
    }

    fn job_config(&self, p: &Point) -> JobConfig {
        JobConfig {
            scene: self.scene.clone(),
            width: self.width,
            height: self.height,
            preset: p.preset,
            format: p.format,
            algorithm: p.algorithm,
            fidelity: p.fidelity,
            link: self.link,
            rays_in_flight: self.rays_in_flight,
            // A design space shows what does not fit too (the `fits` column says so).
            allow_unfit: true,
            ..JobConfig::default()
        }
    }
}

/// The default size for `objects`: 320x240, halved while pixels x objects exceeds the budget.
pub fn default_size(objects: usize) -> (u32, u32) {
    let (mut w, mut h) = (320u32, 240u32);
    while u64::from(w) * u64::from(h) * objects as u64 > DEFAULT_PRIMARY_TEST_BUDGET && w > 20 {
        w /= 2;
        h /= 2;
    }
    (w, h)
}

/// The f64 reference render and its wall ns per test, or why it failed.
type ReferenceRun = Result<(Render, f64), String>;

/// Runs the rows of `sweep` in slice `shard` = (i, n) (all rows if `None`) on `jobs` threads
/// (all cores if `None`); `progress` receives one line per finished configuration.
pub fn run_sweep(
    scene: &Scene,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
    jobs: Option<usize>,
    progress: &(dyn Fn(String) + Sync),
) -> Result<Shard, String> {
    let (si, sn) = shard.unwrap_or((0, 1));
    if sn == 0 || si >= sn {
        return Err(format!("shard {si}/{sn}: need 0 <= I < N"));
    }
    let first = sweep.points().into_iter().next().ok_or(
        "the sweep is empty (a list of formats, algorithms, presets or fidelities is empty)",
    )?;
    let points: Vec<Point> = sweep
        .points()
        .into_iter()
        .filter(|p| p.index % sn == si)
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    let algorithms: Vec<Algorithm> = sweep
        .algorithms
        .iter()
        .copied()
        .filter(|a| points.iter().any(|p| p.algorithm == *a))
        .collect();
    pool.install(|| {
        // The f64 reference: once per algorithm, shared by every configuration.
        let references: Vec<(Algorithm, ReferenceRun)> = algorithms
            .par_iter()
            .map(|&a| {
                let config = JobConfig {
                    algorithm: a,
                    ..sweep.job_config(&first)
                };
                let r = job::render_reference(scene, &config, &mut |_, _, _| {})
                    .map(|(r, wall)| {
                        let tests = r.counts.intersection_tests.max(1);
                        (r, wall.as_secs_f64() * 1e9 / tests as f64)
                    })
                    .map_err(|e| e.to_string());
                (a, r)
            })
            .collect();
        let mut refs = BTreeMap::new();
        let mut software_ns_per_test = BTreeMap::new();
        for (a, r) in references {
            let (render, ns) = r.map_err(|e| format!("f64 reference ({a}): {e}"))?;
            software_ns_per_test.insert(a.to_string(), ns);
            refs.insert(a.to_string(), render);
        }
        let done = AtomicUsize::new(0);
        let total = points.len();
        let results: Vec<(Row, WallRow)> = points
            .par_iter()
            .map(|p| {
                let reference = &refs[&p.algorithm.to_string()];
                let started = Instant::now();
                let (result, sim_wall_s) = run_point(scene, &sweep.job_config(p), reference);
                let row = Row {
                    index: p.index,
                    preset: p.preset.to_string(),
                    format: p.format.to_string(),
                    algorithm: p.algorithm.to_string(),
                    fidelity: p.fidelity.to_string(),
                    result,
                };
                let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(format!(
                    "[{k}/{total}] {} {} {} {}: {}",
                    row.preset,
                    row.format,
                    row.algorithm,
                    row.fidelity,
                    match &row.result {
                        Ok(f) => format!(
                            "{} ns/test, {} pixels differ",
                            f.ns_per_test.map_or("-".into(), |v| format!("{v:.1}")),
                            f.pixels_differing
                        ),
                        Err(e) => format!("error: {e}"),
                    }
                ));
                let wall = WallRow {
                    index: p.index,
                    sim_wall_s,
                    total_wall_s: started.elapsed().as_secs_f64(),
                };
                (row, wall)
            })
            .collect();
        let (rows, wall) = results.into_iter().unzip();
        Ok(Shard {
            sweep: sweep.clone(),
            shard: (si, sn),
            rows,
            wall,
            software_ns_per_test,
        })
    })
}

/// One configuration against a shared f64 reference (a [`job::run_job_with_reference`] of it):
/// its figures, and the wall seconds inside the model.
fn run_point(
    scene: &Scene,
    config: &JobConfig,
    reference: &Render,
) -> (Result<Figures, String>, f64) {
    match job::run_job_with_reference(
        scene,
        config,
        reference.clone(),
        Duration::ZERO,
        &mut |_, _, _| {},
    ) {
        Ok(job) => (Ok(Figures::of_job(&job.stats)), job.stats.sim_wall_s),
        Err(e) => (Err(e.to_string()), 0.0),
    }
}
