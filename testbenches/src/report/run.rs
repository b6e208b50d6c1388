//! Running a sweep (or one `--shard I/N` slice of it): every configuration through the
//! accelerator model against one shared f64 reference per algorithm, in parallel on rayon,
//! collected in sweep order.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use modules::Algorithm;
use rayon::prelude::*;

use super::rows::{Figures, Row, WallRow};
use super::shard::Shard;
use super::sweep::{Point, Sweep};
use crate::job::{self, JobConfig};
use crate::render::Render;
use crate::scene::Scene;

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
