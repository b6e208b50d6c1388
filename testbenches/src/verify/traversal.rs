//! The regression of a design with a BVH traversal unit (`rtaccel verify --preset bvh`):
//! seeded scenes for a hierarchy ([`Stimulus::bvh_scene`]) and primary and shadow rays
//! through the traversal unit with its observation ports on, every answer on the scoreboard
//! (bit for bit against the untimed golden model, and against the exact reference), the
//! traversal unit's protocol checks and coverage on the trace ([`TraversalChecks`]).
//!
//! Scenes come in sessions of two of one kind, the second loaded into the same accelerator
//! (a new memory image, the node cache empty); each session draws the host's rays in flight
//! ([`WINDOWS`]). Each scene's rays are two
//! thirds primary rays, then one third shadow rays (from a ray's origin or a sphere's surface
//! to a light, bounded by its distance).

use std::cell::RefCell;
use std::rc::Rc;

use modules::accel::{Accelerator, BestHit, Fidelity};
use modules::bvh::Bvh;
use modules::format::{Format, FormatChoice};
use modules::geom::{Ray, Shape};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use super::checks::Violation;
use super::coverage::Coverage;
use super::exact::ExactReference;
use super::monitor::Monitors;
use super::random::{ShadowRay, Stimulus, SLIVER_FIRST_GAP, SLIVER_HALF_LENGTH};
use super::regression::{
    declare_counter_bins, exact_mismatch, Failure, VerifyConfig, VerifyError, VerifyReport,
    RAYS_PER_SCENE,
};
use super::scoreboard::{bit_mismatch, counters_mismatch, Accuracy, Scoreboard};
use super::traversal_checks::{TraversalChecks, TRAVERSAL_BINS};

/// The host's rays in flight a session draws from.
pub const WINDOWS: [usize; 4] = [1, 8, 64, 256];

fn v(check: &'static str, ray: Option<u64>, detail: String) -> Violation {
    Violation { check, ray, detail }
}

/// Whether `format` holds a sliver scene ([`super::random::BvhSceneKind::Slivers`]): floating point, or a fixed
/// format whose range holds its coordinates (twice [`SLIVER_HALF_LENGTH`]) and whose
/// resolution is a sixteenth of its least gap ([`SLIVER_FIRST_GAP`]) or finer.
pub fn slivers_fit(format: Format) -> bool {
    match format {
        Format::Fixed(f) => {
            f.max_value() >= 2.0 * SLIVER_HALF_LENGTH
                && 2f64.powi(-(f.frac_bits() as i32)) <= SLIVER_FIRST_GAP / 16.0
        }
        _ => true,
    }
}

/// The reason the stack bins cannot be hit in `format`, if they cannot.
fn stack_unreachable(format: Format, depth: usize) -> Option<String> {
    (!slivers_fit(format)).then(|| {
        format!(
            "a stack deeper than the design's {depth} entries needs a hierarchy of more than \
             {depth} levels with both children hit at each; the binned SAH splits that \
             unevenly only for objects shrinking about sqrt(n)-fold a level (beyond \
             {format}'s range) or for thin triangles at growing gaps (the sliver scene: \
             coordinates to {} and gaps from {SLIVER_FIRST_GAP}, beyond {format}'s range or \
             resolution)",
            2.0 * SLIVER_HALF_LENGTH
        )
    })
}

/// Run the regression on a design with a traversal unit.
pub(super) fn run(cfg: &VerifyConfig) -> Result<VerifyReport, VerifyError> {
    let FormatChoice::Exact(format) = cfg.format else {
        return Err(VerifyError::Config(
            "verify checks one format (f64, f32, qI.F)".into(),
        ));
    };
    let depth = cfg.preset.traversal.as_ref().map_or(0, |t| t.stack_depth);
    let deep = !matches!(format, Format::Fixed(_));
    let slivers = slivers_fit(format);
    let mut stim = Stimulus::new(cfg.seed, cfg.constraints.clone());
    let mut rng = Pcg64::seed_from_u64(cfg.seed ^ 0x05ee_d0f5_cee5);
    let cov = Rc::new(RefCell::new(Coverage::new()));
    {
        let mut c = cov.borrow_mut();
        // Every session draws triangle scenes in turn (`BvhSceneKind::Mesh`).
        declare_counter_bins(&mut c, format, cfg.algorithm == modules::Algorithm::Robust);
        c.declare(
            "hit.inside_origin",
            "the nearest hit is a sphere around the origin",
        );
        c.declare("hit.tie", "the answer's object has an exact duplicate");
        c.declare(
            "trav.origin_in_root_box",
            "a ray starting inside the root's box",
        );
        c.declare(
            "trav.origin_in_leaf_box",
            "a ray starting inside a leaf's box",
        );
        c.declare("shadow.blocked", "a shadow ray found a hit below its bound");
        c.declare("shadow.clear", "a shadow ray found nothing below its bound");
        c.declare(
            "shadow.first_hit",
            "a shadow ray stopped at a hit that is not the nearest",
        );
        for (bin, what) in TRAVERSAL_BINS {
            c.declare(bin, what);
        }
        ignore_unreachable(&mut c, format, depth);
    }
    let mut report = VerifyReport {
        rays: 0,
        tests: 0,
        scenes: 0,
        records: 0,
        coverage: Coverage::new(),
        accuracy: Accuracy::default(),
        failure: None,
    };
    let mut scene_index = 0usize;
    let mut session = 0usize;
    let mut done = 0usize;
    while done < cfg.rays && report.failure.is_none() {
        let first = stim.bvh_scene(session, deep, slivers);
        session += 1;
        let window = WINDOWS[rng.random_range(0..WINDOWS.len())];
        let mut s = Session::new(cfg, &first.objects, window, &cov)?;
        for k in 0..2 {
            if done >= cfg.rays {
                break;
            }
            let scene = if k == 0 {
                first.clone()
            } else {
                let next = stim.bvh_scene_like(&first);
                s.load(&next.objects)?;
                next
            };
            let n = RAYS_PER_SCENE.min(cfg.rays - done);
            let shadows = n / 3;
            let rays = stim.bvh_rays(scene.kind, &scene.objects, n - shadows);
            let sh = stim.shadow_rays(scene.kind, &scene.objects, shadows);
            let base = s.next_seq;
            let r = s.scene(&scene.objects, &rays, &sh, &mut report);
            report.scenes += 1;
            if let Err(mut f) = r {
                let i = f
                    .ray
                    .and_then(|seq| seq.checked_sub(base))
                    .map(|i| i as usize);
                let ray = i.and_then(|i| {
                    rays.get(i).copied().or_else(|| {
                        i.checked_sub(rays.len())
                            .and_then(|j| sh.get(j))
                            .map(|s| s.0)
                    })
                });
                f.ray = i.map(|i| (done + i) as u64);
                report.failure = Some(Failure {
                    violation: f,
                    ray,
                    scene: scene_index,
                    seed: cfg.seed,
                    design: cfg.design(),
                    reproducer: cfg.reproducer(done + n),
                });
                break;
            }
            done += n;
            scene_index += 1;
        }
        report.records += s.monitors.dispatched();
        report.accuracy.add(&s.sb.accuracy());
    }
    report.coverage = cov.borrow().clone();
    Ok(report)
}

/// One accelerator with its golden model, exact reference and monitors.
struct Session {
    dut: Accelerator,
    sb: Scoreboard,
    exact: ExactReference,
    monitors: Monitors,
    checks: Option<TraversalChecks>,
    cov: Rc<RefCell<Coverage>>,
    /// The sequence number of the next ray sent to the model.
    next_seq: u64,
}

impl Session {
    fn new(
        cfg: &VerifyConfig,
        objects: &[Shape],
        window: usize,
        cov: &Rc<RefCell<Coverage>>,
    ) -> Result<Session, VerifyError> {
        let mut config = cfg.accel_config();
        config.rays_in_flight = window;
        config.observe = true;
        let dut = Accelerator::elaborate(config.clone(), objects).map_err(VerifyError::Elab)?;
        let sb = Scoreboard::new(&config, objects).map_err(VerifyError::Elab)?;
        let exact = ExactReference::new(&dut.datapath(), objects);
        let mut monitors = Monitors::new();
        let mut checks = None;
        if let Some(h) = dut.sim_handle().filter(|_| cfg.fidelity == Fidelity::At) {
            h.set_recording(true);
            checks = Some(TraversalChecks::attach(
                &mut monitors,
                dut.elaboration(),
                cov,
            ));
        }
        Ok(Session {
            dut,
            sb,
            exact,
            monitors,
            checks,
            cov: cov.clone(),
            next_seq: 0,
        })
    }

    /// Load the next scene into the model, the golden model and the exact reference.
    fn load(&mut self, objects: &[Shape]) -> Result<(), VerifyError> {
        self.sb.load_scene(objects).map_err(VerifyError::Elab)?;
        self.dut.load_scene(objects).map_err(VerifyError::Elab)?;
        self.exact = ExactReference::new(&self.dut.datapath(), objects);
        self.dispatch();
        if let Some(c) = &self.checks {
            c.finish();
            c.scene();
        }
        Ok(())
    }

    fn dispatch(&mut self) {
        if let (Some(h), Some(_)) = (self.dut.sim_handle(), &self.checks) {
            self.monitors.dispatch(&h.take_recorder());
        }
    }

    /// Drive `rays` and `shadows` through the model; `Err` at the first failure (its `ray` a
    /// sequence number).
    fn scene(
        &mut self,
        objects: &[Shape],
        rays: &[Ray],
        shadows: &[ShadowRay],
        report: &mut VerifyReport,
    ) -> Result<(), Violation> {
        let before = self.dut.stats();
        let (srays, bounds): (Vec<Ray>, Vec<f64>) = shadows.iter().copied().unzip();
        let mut want = self
            .sb
            .golden(rays)
            .map_err(|e| v("golden", None, e.to_string()))?;
        want.extend(
            self.sb
                .golden_shadow(&srays, &bounds)
                .map_err(|e| v("golden", None, e.to_string()))?,
        );
        let base = self.next_seq;
        let n = rays.len() + shadows.len();
        if let Some(c) = &self.checks {
            for i in 0..n {
                c.expect(base + i as u64);
            }
        }
        let mut got = self
            .dut
            .find_intersections(rays)
            .map_err(|e| v("run", None, e.to_string()))?;
        got.extend(
            self.dut
                .find_shadow_intersections(&srays, &bounds)
                .map_err(|e| v("run", None, e.to_string()))?,
        );
        self.next_seq += n as u64;
        self.dispatch();
        let after = self.dut.stats();
        self.cover(objects, rays, shadows, &want, &before, &after);
        report.rays += n as u64;
        report.tests += after.intersection_tests - before.intersection_tests;
        if let Some(c) = &self.checks {
            c.finish();
            if let Some(first) = c.violations().into_iter().next() {
                return Err(first);
            }
        }
        for i in 0..n {
            if let Some(d) = bit_mismatch(got[i], want[i]) {
                return Err(v("scoreboard", Some(base + i as u64), d));
            }
        }
        for (i, r) in rays.iter().enumerate() {
            if let Some(d) = exact_mismatch(self.exact.check_answer(r, None, want[i])) {
                return Err(v("exact-reference", Some(base + i as u64), d));
            }
            self.sb.measure(r, want[i]);
        }
        for (i, (r, b)) in shadows.iter().enumerate() {
            let k = rays.len() + i;
            if let Some(d) = exact_mismatch(self.exact.check_answer(r, Some(*b), want[k])) {
                return Err(v("exact-reference", Some(base + k as u64), d));
            }
        }
        if let Some(d) = counters_mismatch(after.counters, self.sb.counters()) {
            return Err(v("scoreboard-counters", None, d));
        }
        Ok(())
    }

    /// Coverage of the stimulus and the answers.
    fn cover(
        &mut self,
        objects: &[Shape],
        rays: &[Ray],
        shadows: &[ShadowRay],
        want: &[Option<BestHit>],
        before: &modules::accel::AccelStats,
        after: &modules::accel::AccelStats,
    ) {
        let boxes: Vec<(bool, modules::bvh::Aabb)> = Bvh::build(objects)
            .map(|b| {
                b.nodes()
                    .iter()
                    .enumerate()
                    .filter(|(i, n)| *i == 0 || n.is_leaf())
                    .map(|(i, n)| (i == 0, n.bounds))
                    .collect()
            })
            .unwrap_or_default();
        let inside = |p: glam::DVec3, b: &modules::bvh::Aabb| {
            (0..3).all(|a| b.min[a] <= p[a] && p[a] <= b.max[a])
        };
        let origins = rays.iter().chain(shadows.iter().map(|s| &s.0));
        let mut c = self.cov.borrow_mut();
        for r in origins {
            for (root, b) in &boxes {
                if inside(r.origin, b) {
                    let bin = if *root {
                        "trav.origin_in_root_box"
                    } else {
                        "trav.origin_in_leaf_box"
                    };
                    c.hit(bin, 1);
                }
            }
        }
        for (i, r) in rays.iter().enumerate() {
            let Some(w) = want[i] else { continue };
            let shape = objects.get(w.object as usize);
            if let Some(Shape::Sphere { center, radius }) = shape {
                if (r.origin - *center).length() < *radius {
                    c.hit("hit.inside_origin", 1);
                }
            }
            let twins = objects.iter().filter(|o| Some(*o) == shape).count();
            if twins > 1 {
                c.hit("hit.tie", 1);
            }
        }
        for (i, (r, b)) in shadows.iter().enumerate() {
            match want[rays.len() + i] {
                None => c.hit("shadow.clear", 1),
                Some(w) => {
                    c.hit("shadow.blocked", 1);
                    let nearest = self.sb.reference_nearest(r);
                    if nearest.is_some_and(|n| n.object != w.object && n.hit.t < *b) {
                        c.hit("shadow.first_hit", 1);
                    }
                }
            }
        }
        let (a, b) = (after.counters, before.counters);
        c.hit("counters.overflow", a.overflows - b.overflows);
        c.hit("counters.div_by_zero", a.div_by_zero - b.div_by_zero);
        c.hit("counters.invalid", a.invalid - b.invalid);
    }
}

/// Ignore the stack bins in `format` for a stack of `depth` when no scene reaches them.
fn ignore_unreachable(c: &mut Coverage, format: Format, depth: usize) {
    if let Some(r) = stack_unreachable(format, depth) {
        for bin in ["trav.stack.full", "trav.stack.spill", "trav.stack.refill"] {
            c.ignore(bin, &r);
        }
    }
}
