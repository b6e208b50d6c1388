//! Running a sweep (or one `--shard I/N` slice of it): every configuration through the
//! accelerator model against the one shared f64 reference (whatever the configuration's
//! algorithm: [`modules::datapath::REFERENCE_ALGORITHM`]), in parallel on rayon,
//! collected in sweep order; with a [`Store`], each result kept as it is done and a re-run
//! skipping what is there.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use modules::datapath::REFERENCE_ALGORITHM;
use rayon::prelude::*;

use super::rows::{Figures, Row, WallRow};
use super::shard::Shard;
use super::store::{Key, Lookup, Outcome, ReferenceTiming, Store};
use super::sweep::{Point, Sweep};
use crate::job::{self, JobConfig};
use crate::render::Render;
use crate::scene::Scene;

/// How many configurations of a slice a run computed, and how many it found complete in its
/// store and skipped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Configurations run through the model.
    pub computed: usize,
    /// Configurations read back from the store.
    pub skipped: usize,
}

/// Runs the rows of `sweep` in slice `shard` = (i, n) (all rows if `None`) on `jobs` threads
/// (all cores if `None`); `progress` receives one line per finished configuration.
pub fn run_sweep(
    scene: &Scene,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
    jobs: Option<usize>,
    progress: &(dyn Fn(String) + Sync),
) -> Result<Shard, String> {
    run(scene, sweep, shard, jobs, None, progress).map(|(s, _)| s)
}

/// Runs slice `shard` of `sweep` as [`run_sweep`] does, keeping every configuration's result in
/// `store` as soon as it is done: a configuration whose complete result is already there is
/// read back instead of run again, so a re-run of a killed slice computes only what is
/// missing. The sweep must name its scene's hash ([`Sweep::scene_sha256`]): it is part of
/// every result's name. Returns the slice and the count of computed and skipped
/// configurations.
pub fn run_sweep_stored(
    scene: &Scene,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
    jobs: Option<usize>,
    store: &Store,
    progress: &(dyn Fn(String) + Sync),
) -> Result<(Shard, Tally), String> {
    if sweep.scene_sha256.is_empty() {
        return Err("a stored sweep needs its scene file's SHA-256 (Sweep::scene_sha256)".into());
    }
    run(scene, sweep, shard, jobs, Some(store), progress)
}

fn run(
    scene: &Scene,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
    jobs: Option<usize>,
    store: Option<&Store>,
    progress: &(dyn Fn(String) + Sync),
) -> Result<(Shard, Tally), String> {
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
    // What the store already holds, complete.
    let mut stored: BTreeMap<usize, Outcome> = BTreeMap::new();
    let mut software_ns_per_test = BTreeMap::new();
    // The one f64 reference every configuration is compared with, whatever its algorithm.
    let reference_key = REFERENCE_ALGORITHM.to_string();
    if let Some(store) = store {
        for p in &points {
            match store.load::<Outcome>(&Key::of_point(sweep, p)) {
                Lookup::Found(o) => {
                    stored.insert(p.index, o);
                }
                Lookup::Absent => {}
                Lookup::Unusable(why) => progress(format!("{why}: running it again")),
            }
        }
        if let Lookup::Found(t) =
            store.load::<ReferenceTiming>(&Key::of_reference(sweep, &reference_key))
        {
            software_ns_per_test.insert(reference_key.clone(), t.software_ns_per_test);
        }
    }
    let todo: Vec<&Point> = points
        .iter()
        .filter(|p| !stored.contains_key(&p.index))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    // The reference is rendered if a configuration is to run or its timing is not stored.
    let need_reference = !todo.is_empty() || !software_ns_per_test.contains_key(&reference_key);
    pool.install(|| {
        let reference = if need_reference {
            let config = JobConfig {
                algorithm: REFERENCE_ALGORITHM,
                ..sweep.job_config(&first)
            };
            let (render, wall) = job::render_reference(scene, &config, &mut |_, _, _| {})
                .map_err(|e| format!("{}: {e}", job::reference_name()))?;
            let tests = render.counts.intersection_tests.max(1);
            let ns = wall.as_secs_f64() * 1e9 / tests as f64;
            if !software_ns_per_test.contains_key(&reference_key) {
                software_ns_per_test.insert(reference_key.clone(), ns);
                if let Some(store) = store {
                    let key = Key::of_reference(sweep, &reference_key);
                    let timing = ReferenceTiming {
                        software_ns_per_test: ns,
                    };
                    store
                        .save(&key, &timing)
                        .map_err(|e| format!("{}: {e}", store.path(&key).display()))?;
                }
            }
            Some(render)
        } else {
            None
        };
        let done = AtomicUsize::new(0);
        let total = todo.len();
        let fresh: Vec<(usize, Outcome)> = todo
            .par_iter()
            .map(|p| {
                let reference = reference.as_ref().expect("rendered when a point is to run");
                let started = Instant::now();
                let (result, sim_wall_s) = run_point(scene, &sweep.job_config(p), reference);
                let outcome = Outcome {
                    result,
                    sim_wall_s,
                    total_wall_s: started.elapsed().as_secs_f64(),
                };
                // Stored as soon as it is done: a killed run keeps it.
                if let Some(store) = store {
                    let key = Key::of_point(sweep, p);
                    store
                        .save(&key, &outcome)
                        .map_err(|e| format!("{}: {e}", store.path(&key).display()))?;
                }
                let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(format!(
                    "[{k}/{total}] {} {} {} {}: {}",
                    p.preset,
                    p.format,
                    p.algorithm,
                    p.fidelity,
                    match &outcome.result {
                        Ok(f) => format!(
                            "{} ns/test, {} pixels differ",
                            f.ns_per_test.map_or("-".into(), |v| format!("{v:.1}")),
                            f.pixels_differing
                        ),
                        Err(e) => format!("error: {e}"),
                    }
                ));
                Ok((p.index, outcome))
            })
            .collect::<Result<_, String>>()?;
        let tally = Tally {
            computed: fresh.len(),
            skipped: stored.len(),
        };
        stored.extend(fresh);
        let (rows, wall) = points
            .iter()
            .map(|p| {
                let o = stored
                    .remove(&p.index)
                    .expect("every point ran or was stored");
                let row = Row {
                    index: p.index,
                    preset: p.preset.to_string(),
                    format: p.format.to_string(),
                    algorithm: p.algorithm.to_string(),
                    fidelity: p.fidelity.to_string(),
                    result: o.result,
                };
                let wall = WallRow {
                    index: p.index,
                    sim_wall_s: o.sim_wall_s,
                    total_wall_s: o.total_wall_s,
                };
                (row, wall)
            })
            .unzip();
        let shard = Shard {
            sweep: sweep.clone(),
            shard: (si, sn),
            rows,
            wall,
            software_ns_per_test,
        };
        Ok((shard, tally))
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
