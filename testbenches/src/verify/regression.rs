//! The regression `rtaccel verify` runs: seeded constrained-random scenes and rays driven by
//! a testbench process through the accelerator's host port, every answer on the
//! scoreboard, the protocol checks and the coverage monitors on the trace, until the first
//! failure (with the one-line command that reproduces it) or the last ray.
//!
//! Scenes come in sessions of two: the second is loaded into the same accelerator (the
//! ObjectCache cleared and reloaded). Each scene gets [`RAYS_PER_SCENE`] rays (the last one
//! what is left), drawn from the seed alone: `--rays N` only truncates the sequence, so a
//! failure at ray `k` reproduces with any `--rays` above `k`.

use std::cell::RefCell;
use std::fmt;
use std::rc::Rc;

use modules::accel::{
    AccelConfig, Accelerator, Answer, Design, ElabError, Fault, Fidelity, Mutant, MutantTarget,
    RunError,
};
use modules::arith::mutation::with_mutation;
use modules::format::{Format, FormatChoice};
use modules::geom::{Ray, Shape};
use modules::Algorithm;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use super::checks::{ProtocolChecks, Violation};
use super::coverage::Coverage;
use super::exact::ExactReference;
use super::monitor::Monitors;
use super::random::{Constraints, Stimulus};
use super::scoreboard::{bit_mismatch, counters_mismatch, Accuracy, Scoreboard};

/// Rays per scene.
pub const RAYS_PER_SCENE: usize = 150;
/// Most rays the testbench's host keeps unanswered (drawn per scene from 1 to this).
pub const MAX_WINDOW: usize = 4;

/// What to verify.
#[derive(Clone, Debug, PartialEq)]
pub struct VerifyConfig {
    /// Design preset.
    pub preset: Design,
    /// Datapath format.
    pub format: FormatChoice,
    /// Ray-sphere algorithm.
    pub algorithm: Algorithm,
    /// The timed model on the scoreboard: `At` (with every monitor) or `Lt` (scoreboard and
    /// coverage of the answers only: it records no trace).
    pub fidelity: Fidelity,
    /// Seed of every random choice.
    pub seed: u64,
    /// Rays in all.
    pub rays: usize,
    /// Run on a mutated model (`At`).
    pub mutant: Option<Mutant>,
    /// Limits on the stimulus.
    pub constraints: Constraints,
}

impl VerifyConfig {
    /// The defaults for `preset`: q16.16, textbook, `At`, seed 7, 3000 rays, the stimulus
    /// constraints for q16.16 ([`Constraints::for_format`]).
    pub fn new(preset: Design) -> VerifyConfig {
        VerifyConfig::with_format(preset, Format::Fixed(modules::format::FixedFormat::Q16_16))
    }

    /// The defaults for `preset` in `format`.
    pub fn with_format(preset: Design, format: Format) -> VerifyConfig {
        VerifyConfig {
            preset,
            format: FormatChoice::Exact(format),
            algorithm: Algorithm::Textbook,
            fidelity: Fidelity::At,
            seed: 7,
            rays: 3000,
            mutant: None,
            constraints: Constraints::for_format(format),
        }
    }

    /// The design in one line.
    pub fn design(&self) -> String {
        let mut s = format!(
            "preset {}, format {}, algorithm {}, fidelity {}",
            self.preset,
            self.format,
            self.algorithm.name(),
            self.fidelity
        );
        if let Some(m) = self.mutant {
            s += &format!(", mutant {m}");
        }
        s
    }

    /// The command that reruns this regression up to ray `upto` (exclusive).
    pub fn reproducer(&self, upto: usize) -> String {
        let mut s = format!(
            "rtaccel verify --preset {} --format {} --algorithm {} --seed {} --rays {}",
            self.preset,
            self.format,
            self.algorithm.name(),
            self.seed,
            upto
        );
        if self.fidelity != Fidelity::At {
            s += &format!(" --fidelity {}", self.fidelity);
        }
        if let Some(m) = self.mutant {
            s += &format!(" --mutant {m}");
        }
        s
    }

    pub(crate) fn accel_config(&self) -> AccelConfig {
        let mut c = AccelConfig::new(self.preset);
        c.format = self.format;
        c.algorithm = self.algorithm;
        c.fidelity = self.fidelity;
        c.check_device = false;
        c.rays_in_flight = MAX_WINDOW;
        c.rays_bound = self.constraints.far.max(self.constraints.extent) * 1.5;
        c.fault = self
            .mutant
            .filter(|m| m.target() != MutantTarget::Arithmetic)
            .map(Fault::Mutant);
        c
    }
}

/// The first failed check, with what reproduces it.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// The check and what it saw.
    pub violation: Violation,
    /// The ray (its origin and direction), when one is to blame.
    pub ray: Option<Ray>,
    /// The scene (index) it happened in.
    pub scene: usize,
    /// The seed.
    pub seed: u64,
    /// The design.
    pub design: String,
    /// One command that reproduces it.
    pub reproducer: String,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "FAIL {}", self.violation)?;
        if let Some(r) = self.ray {
            writeln!(
                f,
                "  ray: origin {:?} dir {:?}",
                r.origin.to_array(),
                r.dir.to_array()
            )?;
        }
        writeln!(
            f,
            "  scene {}, seed {}, {}",
            self.scene, self.seed, self.design
        )?;
        write!(f, "  reproduce: {}", self.reproducer)
    }
}

/// What a regression did.
#[derive(Clone, Debug)]
pub struct VerifyReport {
    /// Rays driven and compared.
    pub rays: u64,
    /// Ray-object tests.
    pub tests: u64,
    /// Scenes.
    pub scenes: usize,
    /// Trace records the monitors saw.
    pub records: u64,
    /// Coverage.
    pub coverage: Coverage,
    /// The golden model against `f64`.
    pub accuracy: Accuracy,
    /// The first failure, if any.
    pub failure: Option<Failure>,
}

/// Why a regression could not start (bad arguments).
#[derive(Clone, Debug, PartialEq)]
pub enum VerifyError {
    /// The design could not be elaborated.
    Elab(ElabError),
    /// A configuration the regression does not support.
    Config(String),
}

impl fmt::Display for VerifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VerifyError::Elab(e) => write!(f, "{e}"),
            VerifyError::Config(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for VerifyError {}

/// Run the regression: [`super::traversal`]'s for a design with a traversal unit, else the
/// ObjectCache designs'. An arithmetic mutant is switched on for the run
/// ([`modules::arith::mutation`]), in the model and the golden model alike.
pub fn run(cfg: &VerifyConfig) -> Result<VerifyReport, VerifyError> {
    if let Some(m) = cfg.mutant {
        if !m.applies_to(cfg.preset) {
            let names: Vec<&str> = Mutant::for_design(cfg.preset)
                .iter()
                .map(|m| m.name())
                .collect();
            return Err(VerifyError::Config(format!(
                "mutant {m} does not apply to design {} (its mutants: {})",
                cfg.preset.name(),
                names.join(", ")
            )));
        }
    }
    with_mutation(cfg.mutant.and_then(Mutant::arith), || {
        if cfg.preset.traversal.is_some() {
            check_config(cfg)?;
            super::traversal::run(cfg)
        } else {
            run_object_cache(cfg)
        }
    })
}

fn check_config(cfg: &VerifyConfig) -> Result<(), VerifyError> {
    if cfg.fidelity == Fidelity::Untimed {
        return Err(VerifyError::Config(
            "the scoreboard compares a timed model (at or lt) with the untimed golden model".into(),
        ));
    }
    if cfg
        .mutant
        .is_some_and(|m| m.target() != MutantTarget::Arithmetic)
        && cfg.fidelity != Fidelity::At
    {
        return Err(VerifyError::Config("mutants need the `at` fidelity".into()));
    }
    Ok(())
}

/// The bins of the datapath's exception counters, with the ones no legal input reaches in
/// `format` ignored; `robust_triangles`: the scenes have triangles and the design runs the
/// watertight test.
pub(crate) fn declare_counter_bins(c: &mut Coverage, format: Format, robust_triangles: bool) {
    c.declare("counters.overflow", "datapath overflows counted");
    c.declare("counters.div_by_zero", "datapath divisions by zero counted");
    c.declare("counters.invalid", "datapath invalid operations counted");
    c.ignore(
        "counters.div_by_zero",
        "every divisor is checked before the divider: an axis with d = 0 is parallel (no \
         reciprocal), a plane or textbook triangle with |N.D| below the parallel tolerance \
         (above 0 in every format) misses first, the robust sphere test decides q = 0 without \
         dividing, the watertight triangle test divides by D's largest component (never 0) \
         and by a det decided non-zero first (fixed point narrows a positive det below one \
         unit to 0, but then its edge functions narrow to 0 too: 0/0, invalid)",
    );
    if let (Format::Fixed(_), false) = (format, robust_triangles) {
        c.ignore(
            "counters.invalid",
            "in fixed point only a NaN input counts invalid (a negative discriminant is \
             decided before the square root, 0/0 never reaches the divider), and the host's \
             rays and shapes are finite",
        );
    }
}

/// An exact reference's verdict as a scoreboard detail.
pub(crate) fn exact_mismatch(r: Result<(), String>) -> Option<String> {
    r.err().map(|d| format!("exact reference mismatch: {d}"))
}

fn run_object_cache(cfg: &VerifyConfig) -> Result<VerifyReport, VerifyError> {
    if cfg.fidelity == Fidelity::Untimed {
        return Err(VerifyError::Config(
            "the scoreboard compares a timed model (at or lt) with the untimed golden model".into(),
        ));
    }
    check_config(cfg)?;
    let FormatChoice::Exact(format) = cfg.format else {
        return Err(VerifyError::Config(
            "verify checks one format (f64, f32, qI.F)".into(),
        ));
    };
    let mut constraints = cfg.constraints.clone();
    if constraints.crowd_objects == 0 {
        // A crowd holds more tests than the IdFifo: the issue stops, stages back-pressure.
        constraints.crowd_objects = cfg.preset.id_fifo_depth + MAX_WINDOW;
    }
    let mut stim = Stimulus::new(cfg.seed, constraints);
    let mut rng = Pcg64::seed_from_u64(cfg.seed ^ 0x05ee_d0f5_cee5);
    let cov = Rc::new(RefCell::new(Coverage::new()));
    declare_answer_bins(&mut cov.borrow_mut(), format);
    let mut camera_scene: Option<Vec<Shape>> = None;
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
    let mut done = 0usize;
    while done < cfg.rays && report.failure.is_none() {
        let first = stim.scene(scene_index);
        if camera_scene.is_none() && first.objects.len() > 1 {
            camera_scene = Some(first.objects.clone());
        }
        let mut s = Session::new(cfg, &first.objects, &cov)?;
        // The session numbers its rays from 0: ray `seq` is global ray `start + seq`.
        let start = done as u64;
        for k in 0..2 {
            if done >= cfg.rays {
                break;
            }
            let objects = if k == 0 {
                first.objects.clone()
            } else {
                let next = stim.scene_like(scene_index, &first.objects);
                cov.borrow_mut().scene_reloaded();
                if let Some(v) = s.load(&next.objects)? {
                    report.failure = Some(Failure {
                        violation: v,
                        ray: None,
                        scene: scene_index,
                        seed: cfg.seed,
                        design: cfg.design(),
                        reproducer: cfg.reproducer(done + 1),
                    });
                    break;
                }
                next.objects
            };
            let n = RAYS_PER_SCENE.min(cfg.rays - done);
            let window = rng.random_range(1..=MAX_WINDOW);
            let rays = stim.rays(&objects, n);
            let r = s.scene(&objects, &rays, window, &mut report);
            report.scenes += 1;
            if let Err(mut v) = r {
                let ray = v
                    .ray
                    .and_then(|seq| seq.checked_sub(s.base))
                    .and_then(|i| rays.get(i as usize).copied());
                v.ray = v.ray.map(|seq| start + seq);
                report.failure = Some(Failure {
                    violation: v,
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
    if let Some(objects) = camera_scene.filter(|_| report.failure.is_none()) {
        if let Err(v) = camera_rows(cfg, &objects, &cov, &mut report)? {
            report.failure = Some(Failure {
                violation: v,
                ray: None,
                scene: report.scenes,
                seed: cfg.seed,
                design: cfg.design(),
                reproducer: cfg.reproducer(cfg.rays),
            });
        }
    }
    // What no legal input reaches, on the design with both shape paths the scenes use.
    let probe = [
        Shape::Sphere {
            center: glam::DVec3::new(0.0, 0.0, 10.0),
            radius: 1.0,
        },
        Shape::Plane {
            normal: glam::DVec3::Y,
            distance: -1.0,
        },
    ];
    let probe = Accelerator::elaborate(cfg.accel_config(), &probe).map_err(VerifyError::Elab)?;
    super::reach::ignore_unreachable(&mut cov.borrow_mut(), &probe);
    report.coverage = cov.borrow().clone();
    Ok(report)
}

/// The camera image the regression renders on a design that generates its primary rays
/// (`CAMERA_WIDTH` by `CAMERA_ROWS`, looking down `+z` at the origin from `z = -40`).
pub const CAMERA_WIDTH: u32 = 24;
/// Rows of that image.
pub const CAMERA_ROWS: u32 = 3;

/// On a design with a camera unit: rows of primary rays generated on the accelerator (the
/// camera message, then a row request per row) through the timed model with the coverage
/// monitors on, every answer against the golden model's own rows, bit for bit. `Ok(Err)` is
/// a failed check; nothing happens on a design whose host generates the rays.
fn camera_rows(
    cfg: &VerifyConfig,
    objects: &[Shape],
    cov: &Rc<RefCell<Coverage>>,
    report: &mut VerifyReport,
) -> Result<Result<(), Violation>, VerifyError> {
    let config = cfg.accel_config();
    let mut dut = Accelerator::elaborate(config.clone(), objects).map_err(VerifyError::Elab)?;
    if !dut.generates_rays() {
        return Ok(Ok(()));
    }
    let mut golden = Accelerator::elaborate(
        AccelConfig {
            fidelity: Fidelity::Untimed,
            fault: None,
            ..config
        },
        objects,
    )
    .map_err(VerifyError::Elab)?;
    let mut monitors = Monitors::new();
    if let Some(h) = dut.sim_handle() {
        h.set_recording(true);
        Coverage::attach(cov, &mut monitors, &dut);
    }
    let camera = modules::geom::Camera {
        location: glam::DVec3::new(0.0, 0.0, -40.0),
        direction: glam::DVec3::new(0.0, 0.0, 1.0),
        right: glam::DVec3::new(4.0 / 3.0, 0.0, 0.0),
        up: glam::DVec3::new(0.0, 1.0, 0.0),
        width: CAMERA_WIDTH,
        height: CAMERA_ROWS,
    };
    let before = dut.stats();
    for row in 0..CAMERA_ROWS {
        let got = dut
            .find_primary_intersections(&camera, row)
            .map_err(|e| v("run", None, e.to_string()));
        let want = golden
            .find_primary_intersections(&camera, row)
            .map_err(|e| v("golden", None, e.to_string()));
        let (got, want) = match (got, want) {
            (Ok(g), Ok(w)) => (g, w),
            (Err(e), _) | (_, Err(e)) => return Ok(Err(e)),
        };
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            if let Some(d) = bit_mismatch(*g, *w) {
                return Ok(Err(v(
                    "scoreboard",
                    None,
                    format!("camera row {row} pixel {i}: {d}"),
                )));
            }
        }
        report.rays += u64::from(CAMERA_WIDTH);
    }
    if let Some(h) = dut.sim_handle() {
        monitors.dispatch(&h.take_recorder());
    }
    report.records += monitors.dispatched();
    let after = dut.stats();
    report.tests += after.intersection_tests - before.intersection_tests;
    let mut c = cov.borrow_mut();
    for (u, b) in after.units.iter().zip(&before.units) {
        let bin = format!("contention.{}", u.name);
        if c.bin(&bin).is_some() {
            c.hit(&bin, u.contention_cycles - b.contention_cycles);
        }
        // The camera unit's units have no busy probe on the trace: their operations count.
        if u.name.starts_with("top.accel.camera.") {
            c.hit(&format!("busy.{}", u.name), u.ops - b.ops);
        }
    }
    if let Some(d) = counters_mismatch(after.counters, golden.stats().counters) {
        return Ok(Err(v(
            "scoreboard-counters",
            None,
            format!("camera rows: {d}"),
        )));
    }
    Ok(Ok(()))
}

fn declare_answer_bins(c: &mut Coverage, format: Format) {
    for path in ["sphere", "plane"] {
        c.declare(&format!("path.{path}.hit"), "a test of this shape path hit");
        c.declare(
            &format!("path.{path}.miss_s3"),
            "a test missed, decided at s3 (discriminant, parallel)",
        );
        c.declare(
            &format!("path.{path}.miss_s4"),
            "a test missed, decided at s4 (depth out of range)",
        );
    }
    c.declare(
        "hit.inside_origin",
        "the nearest hit is a sphere around the origin",
    );
    c.declare("hit.tie", "two objects hit at the same depth (bits)");
    declare_counter_bins(c, format, false);
}

/// One accelerator with its golden model and monitors, for a scene and its reload.
struct Session {
    dut: Accelerator,
    sb: Scoreboard,
    exact: ExactReference,
    monitors: Monitors,
    checks: Option<ProtocolChecks>,
    cov: Rc<RefCell<Coverage>>,
    /// First sequence number of the current scene.
    base: u64,
    shared_units: Vec<usize>,
}

fn v(check: &'static str, ray: Option<u64>, detail: String) -> Violation {
    Violation { check, ray, detail }
}

impl Session {
    fn new(
        cfg: &VerifyConfig,
        objects: &[Shape],
        cov: &Rc<RefCell<Coverage>>,
    ) -> Result<Session, VerifyError> {
        let config = cfg.accel_config();
        let dut = Accelerator::elaborate(config.clone(), objects).map_err(VerifyError::Elab)?;
        let sb = Scoreboard::new(&config, objects).map_err(VerifyError::Elab)?;
        let exact = ExactReference::new(&dut.datapath(), objects);
        let mut monitors = Monitors::new();
        let mut checks = None;
        if let Some(h) = dut.sim_handle().filter(|_| cfg.fidelity == Fidelity::At) {
            h.set_recording(true);
            let elab = dut.elaboration();
            checks = Some(ProtocolChecks::attach(
                &mut monitors,
                elab,
                dut.clock().period(),
            ));
            Coverage::attach(cov, &mut monitors, &dut);
        }
        let shared_units: Vec<usize> = dut
            .elaboration()
            .units
            .iter()
            .enumerate()
            .filter(|(_, u)| u.ops.len() > 1)
            .map(|(i, _)| i)
            .collect();
        {
            let mut c = cov.borrow_mut();
            for &i in &shared_units {
                c.declare(
                    &format!("contention.{}", dut.elaboration().units[i].name),
                    "an operation waited for this shared unit",
                );
            }
        }
        Ok(Session {
            dut,
            sb,
            exact,
            monitors,
            checks,
            cov: cov.clone(),
            base: 0,
            shared_units,
        })
    }

    /// Load the next scene: through the host port by a testbench process (`At`), or the
    /// closed `load_scene` (`Lt`); and into the golden model.
    /// `Ok(Some(_))`: the load ran but failed a check.
    fn load(&mut self, objects: &[Shape]) -> Result<Option<Violation>, VerifyError> {
        self.sb.load_scene(objects).map_err(VerifyError::Elab)?;
        self.exact = ExactReference::new(&self.dut.datapath(), objects);
        if self.checks.is_none() {
            return match self.dut.load_scene(objects) {
                Ok(()) => Ok(None),
                Err(e @ ElabError::Load(_)) => Ok(Some(v("scene-load", None, e.to_string()))),
                Err(e) => Err(VerifyError::Elab(e)),
            };
        }
        self.dut.clear_scene(objects).map_err(VerifyError::Elab)?;
        let (port, _) = self.dut.host_port(0).expect("At");
        let h = self.dut.sim_handle().expect("At");
        let shapes = objects.to_vec();
        h.spawn("top.tb.load", async move {
            for (i, s) in shapes.into_iter().enumerate() {
                if port.send_shape(i as u32, s).await.is_err() {
                    return;
                }
            }
        });
        let run = self.dut.run_processes();
        self.dispatch();
        Ok(match run {
            Ok(_) if self.dut.loaded_objects() == objects.len() => None,
            Ok(_) => Some(v(
                "scene-load",
                None,
                format!(
                    "{} of {} objects reached the ObjectCache",
                    self.dut.loaded_objects(),
                    objects.len()
                ),
            )),
            Err(e) => Some(v("scene-load", None, e.to_string())),
        })
    }

    fn dispatch(&mut self) {
        if let (Some(h), Some(_)) = (self.dut.sim_handle(), &self.checks) {
            self.monitors.dispatch(&h.take_recorder());
        }
    }

    /// Drive `rays` in `objects`, at most `window` unanswered; `Err` at the first failure.
    fn scene(
        &mut self,
        objects: &[Shape],
        rays: &[Ray],
        window: usize,
        report: &mut VerifyReport,
    ) -> Result<(), Violation> {
        let before = self.dut.stats();
        let want = self
            .sb
            .golden(rays)
            .map_err(|e| v("golden", None, e.to_string()))?;
        let (got, base) = match &self.checks {
            Some(_) => self.drive(rays, window)?,
            None => {
                let got = self
                    .dut
                    .find_intersections(rays)
                    .map_err(|e| v("run", None, e.to_string()))?;
                (got, 0)
            }
        };
        self.base = base;
        let after = self.dut.stats();
        // Coverage of the answers.
        {
            let mut c = self.cov.borrow_mut();
            for (i, r) in rays.iter().enumerate() {
                let classes = self.dut.test_classes(r);
                for t in &classes {
                    let bin = match t.miss_at {
                        0 => "hit",
                        3 => "miss_s3",
                        _ => "miss_s4",
                    };
                    c.hit(&format!("path.{}.{bin}", t.tag.name()), 1);
                }
                if let Some(w) = want[i] {
                    let ties = classes
                        .iter()
                        .filter(|t| t.hit.is_some_and(|h| h.t.to_bits() == w.hit.t.to_bits()))
                        .count();
                    if ties > 1 {
                        c.hit("hit.tie", 1);
                    }
                    if let Some(Shape::Sphere { center, radius }) = objects.get(w.object as usize) {
                        if (r.origin - *center).length() < *radius {
                            c.hit("hit.inside_origin", 1);
                        }
                    }
                }
            }
            let (a, b) = (after.counters, before.counters);
            c.hit("counters.overflow", a.overflows - b.overflows);
            c.hit("counters.div_by_zero", a.div_by_zero - b.div_by_zero);
            c.hit("counters.invalid", a.invalid - b.invalid);
            for &i in &self.shared_units {
                let u = &after.units[i];
                let waited = u.contention_cycles - before.units[i].contention_cycles;
                c.hit(&format!("contention.{}", u.name), waited);
            }
        }
        report.rays += rays.len() as u64;
        report.tests += after.intersection_tests - before.intersection_tests;
        // The protocol checks saw the trace in `drive`.
        if let Some(checks) = &self.checks {
            if let Some(first) = checks.violations().into_iter().next() {
                return Err(first);
            }
        }
        for (i, r) in rays.iter().enumerate() {
            if let Some(d) = bit_mismatch(got[i], want[i]) {
                return Err(v("scoreboard", Some(base + i as u64), d));
            }
            if let Some(d) = exact_mismatch(self.exact.check_nearest(r, want[i])) {
                return Err(v("exact-reference", Some(base + i as u64), d));
            }
            self.sb.measure(r, want[i]);
        }
        if let Some(d) = counters_mismatch(after.counters, self.sb.counters()) {
            return Err(v("scoreboard-counters", None, d));
        }
        Ok(())
    }

    /// The testbench's own host process: sends each ray through the host port (at most
    /// `window` unanswered), receives the answers, checks their order.
    fn drive(
        &mut self,
        rays: &[Ray],
        window: usize,
    ) -> Result<(Vec<Option<modules::accel::BestHit>>, u64), Violation> {
        let checks = self.checks.clone().expect("At");
        let (port, seqs) = self
            .dut
            .host_port(rays.len())
            .ok_or_else(|| v("run", None, "no host port".into()))?;
        let base = seqs.start;
        for (i, r) in rays.iter().enumerate() {
            checks.expect(base + i as u64, self.dut.min_ray_cycles(r));
        }
        let h = self.dut.sim_handle().expect("At");
        let answers: Rc<RefCell<Vec<Answer>>> = Rc::new(RefCell::new(Vec::new()));
        let failed: Rc<RefCell<Option<Violation>>> = Rc::new(RefCell::new(None));
        let (out, bad, rays_v) = (answers.clone(), failed.clone(), rays.to_vec());
        h.spawn("top.tb.host", async move {
            let n = rays_v.len();
            let (mut sent, mut recv) = (0usize, 0usize);
            while recv < n {
                if sent < n && sent - recv < window {
                    if let Err(e) = port.send_ray(base + sent as u64, rays_v[sent]).await {
                        *bad.borrow_mut() = Some(v("run", Some(base + sent as u64), e.to_string()));
                        return;
                    }
                    sent += 1;
                } else {
                    let a = port.receive().await;
                    let expect = base + recv as u64;
                    if a.seq != expect && bad.borrow().is_none() {
                        *bad.borrow_mut() = Some(v(
                            "answer-order",
                            Some(expect),
                            format!("the host received ray {}'s answer in its place", a.seq),
                        ));
                    }
                    out.borrow_mut().push(a);
                    recv += 1;
                }
            }
        });
        let run = self.dut.run_processes();
        self.dispatch();
        checks.finish();
        if let Err(e) = run {
            let e: RunError = e;
            return Err(v("run", None, e.to_string()));
        }
        if let Some(f) = failed.borrow_mut().take() {
            return Err(f);
        }
        let answers = answers.borrow();
        let mut got = vec![None; rays.len()];
        for a in answers.iter() {
            if let Some(slot) = a
                .seq
                .checked_sub(base)
                .and_then(|i| got.get_mut(i as usize))
            {
                *slot = a.best;
            }
        }
        Ok((got, base))
    }
}
