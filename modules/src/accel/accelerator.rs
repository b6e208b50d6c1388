//! [`Accelerator`]: elaboration for a scene (presets, fidelities, only the shape paths the
//! scene uses), scene loads, batches of rays and the figures of the runs so far.

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::rc::Rc;

use tlm::{Clock, SimTime, Simulation};

use crate::arith::counters::Counters;
use crate::arith::format::FormatChoice;
use crate::datapath::{Datapath, DpCamera, DpRay, DpShape};
use crate::geom::{Camera, Paths, Ray, Shape, ShapeTag};

use super::at::host::HostBatch;
use super::at::netlist::{self, AtTop, NetlistParams};
use super::config::{AccelConfig, Fault, Fidelity};
use super::counts::Counts;
use super::elaboration::{Elaboration, TraversalInfo};
use super::error::{ElabError, RunError};
use super::link::{self, MessageSizes};
use super::lt;
use super::messages::Results;
use super::microarch::{self, Micro};
use super::mutant::Mutant;
use super::nearest::{keep_nearest, BestHit};
use super::pipe::Units;
use super::traversal::engine::{self as trav, TravBatch, TravEngine, TravParams};
use super::triangles::triangle_path_supported;

mod checks;
mod stats;

pub(crate) enum Engine {
    Untimed {
        shapes: Vec<(u32, DpShape)>,
        counts: Counts,
        /// The camera as the camera unit holds it (ray generation on the accelerator).
        camera: Option<DpCamera>,
    },
    At {
        sim: Simulation,
        top: AtTop,
    },
    Lt {
        sim: Simulation,
        ctx: Rc<lt::LtCtx>,
    },
    /// A design with a BVH traversal unit, at any fidelity.
    Traversal(Box<TravEngine>),
}

/// The accelerator: one simulation, its modules, and its figures.
pub struct Accelerator {
    pub(crate) config: AccelConfig,
    pub(crate) dp: Datapath,
    pub(crate) micro: Micro,
    pub(crate) elab: Elaboration,
    pub(crate) engine: Engine,
    clock: Clock,
    pub(crate) next_seq: u64,
    pub(crate) e2e: SimTime,
    load: SimTime,
    pub(crate) activations: u64,
    /// The camera last sent to the camera unit.
    camera_sent: Option<Camera>,
}

fn paths_of(shapes: &[Shape]) -> Paths {
    Paths::of(shapes)
}

/// How many of `shapes` are of path `tag`.
fn count(shapes: &[Shape], tag: ShapeTag) -> usize {
    shapes.iter().filter(|s| s.tag() == tag).count()
}

impl Accelerator {
    /// Build the accelerator for `shapes` and load them through the ShapeLoader.
    pub fn elaborate(config: AccelConfig, shapes: &[Shape]) -> Result<Accelerator, ElabError> {
        checks::check_config(&config, shapes.len())?;
        let traversal = config.preset.traversal.is_some();
        let format = config
            .format
            .resolve(shapes, config.rays_bound, config.algorithm)?;
        let dp = Datapath::of(format, config.algorithm).with_t_range(config.t_min, f64::INFINITY);
        let paths = paths_of(shapes);
        triangle_path_supported(&config, format, paths)?;
        let device = config.preset.device();
        let micro = Micro::tuned(
            config.preset,
            format,
            config.algorithm,
            paths,
            device.dsp_kind,
        );
        let resources = micro.resources();
        let fits = resources.fits(device)
            && micro
                .traversal
                .as_ref()
                .is_none_or(|t| t.block_ram_kbits() <= u64::from(device.block_ram_kbits));
        if !fits && config.check_device {
            return Err(ElabError::DoesNotFit {
                preset: config.preset,
                multipliers: micro.multipliers(),
                resources,
                device,
            });
        }
        let clock = Clock::from_mhz(config.preset.nominal_clock_mhz());
        let id_bits = (usize::BITS - (config.cache_capacity - 1).leading_zeros()).max(1);
        let sizes = MessageSizes::of(format, id_bits);
        let sizes = if paths.has(ShapeTag::Triangle) {
            sizes.with_triangles(format, id_bits, config.algorithm)
        } else {
            sizes
        };
        let sizes = if micro.camera.is_some() {
            sizes.with_camera(format)
        } else {
            sizes
        };
        let id_fifo_capacity = config.id_fifo_capacity.unwrap_or(micro.spec.id_fifo_depth);
        let stuck = match &config.fault {
            Some(Fault::StuckUnit { unit, after_ops }) => {
                match micro.units.iter().position(|u| &u.name == unit) {
                    Some(i) => Some((i as u8, *after_ops)),
                    None => {
                        return Err(ElabError::UnknownFaultTarget {
                            name: unit.clone(),
                            available: micro.units.iter().map(|u| u.name.clone()).collect(),
                        })
                    }
                }
            }
            _ => None,
        };
        let period_ps = clock.period().as_ps();
        let link = link::Link::new(config.link, sizes);
        let mut load = SimTime::ZERO;
        let (engine, fifos, processes) = match config.fidelity {
            _ if traversal => {
                let mut c = Counters::default();
                let (e, l) = trav::elaborate(
                    &micro,
                    shapes,
                    TravParams {
                        fidelity: config.fidelity,
                        limits: config.limits,
                        delta_order: config.delta_order,
                        dp,
                        t_min: config.t_min,
                        period_ps,
                        link,
                        window: config.rays_in_flight,
                        quantum: config.lt_quantum,
                        mutant: match &config.fault {
                            Some(Fault::Mutant(m)) => Some(*m),
                            _ => None,
                        },
                        observe: config.observe,
                    },
                    &mut c,
                )?;
                e.shared.counts.add(c);
                load = l;
                let (fifos, processes) = if config.fidelity == Fidelity::At {
                    e.netlist(config.rays_in_flight)
                } else {
                    (Vec::new(), Vec::new())
                };
                (Engine::Traversal(Box::new(e)), fifos, processes)
            }
            Fidelity::Untimed => {
                let mut counts = Counts::default();
                let shapes = load_untimed(&dp, shapes, &mut counts);
                (
                    Engine::Untimed {
                        shapes,
                        counts,
                        camera: None,
                    },
                    Vec::new(),
                    Vec::new(),
                )
            }
            Fidelity::At => {
                let mut sim = Simulation::with_order(config.delta_order);
                sim.set_limits(config.limits);
                let h = sim.handle();
                let stalled_fifo = match &config.fault {
                    Some(Fault::StalledFifo { fifo }) => Some(fifo.clone()),
                    _ => None,
                };
                let mutant = match &config.fault {
                    Some(Fault::Mutant(m)) => Some(*m),
                    _ => None,
                };
                let top = netlist::build(
                    &h,
                    NetlistParams {
                        period_ps,
                        dp,
                        micro: Mutant::at_micro(mutant, &micro),
                        cache_capacity: config.cache_capacity,
                        id_fifo_capacity: Mutant::at_id_fifo(mutant, id_fifo_capacity),
                        link,
                        stuck,
                        stalled_fifo,
                        mutant,
                    },
                );
                if let Some(Fault::StalledFifo { fifo }) = &config.fault {
                    if !top.fifos.iter().any(|(n, _)| n == fifo) {
                        return Err(ElabError::UnknownFaultTarget {
                            name: fifo.clone(),
                            available: top.fifos.iter().map(|(n, _)| n.clone()).collect(),
                        });
                    }
                }
                top.host.spawn_load(&top.env, shapes);
                sim.run().map_err(|e| ElabError::Load(e.to_string()))?;
                if top.cache.len() != shapes.len() || top.env.counts.load_errors.get() > 0 {
                    return Err(ElabError::Load(format!(
                        "{} of {} objects reached the cache",
                        top.cache.len(),
                        shapes.len()
                    )));
                }
                load = sim.now();
                let (f, p) = (top.fifos.clone(), top.processes.clone());
                (Engine::At { sim, top }, f, p)
            }
            Fidelity::Lt => {
                let mut sim = Simulation::with_order(config.delta_order);
                sim.set_limits(config.limits);
                let mut counts = Counts::default();
                let loaded = load_untimed(&dp, shapes, &mut counts);
                // Shapes over the link, one cycle each in the loader.
                let mut t = SimTime::ZERO;
                for s in shapes {
                    let (_, at) = link
                        .down
                        .send(SimTime::ZERO, sizes.shape_message_bits(s.tag()));
                    let a = at.as_ps().div_ceil(period_ps);
                    t = t.max(SimTime::from_ps((a + 1) * period_ps));
                }
                let h = sim.handle();
                if t > SimTime::ZERO {
                    let h2 = h.clone();
                    h.spawn("top.host.load", async move { h2.wait(t).await });
                    sim.run().map_err(|e| ElabError::Load(e.to_string()))?;
                }
                load = sim.now();
                let ctx = Rc::new(lt::LtCtx {
                    period_ps,
                    dp,
                    shapes: RefCell::new(loaded),
                    model: RefCell::new(lt::Schedule::new(
                        Rc::new(micro.clone()),
                        id_fifo_capacity,
                    )),
                    link,
                    counts,
                    rx_reads: RefCell::new(VecDeque::new()),
                    camera: micro.camera.clone().map(|m| {
                        let names: Vec<String> = m.units.iter().map(|u| u.name.clone()).collect();
                        lt::LtCamera {
                            micro: m,
                            units: Units::new(&names, None, None),
                            loaded: RefCell::new(None),
                            previous: Cell::new(None),
                        }
                    }),
                });
                (Engine::Lt { sim, ctx }, Vec::new(), Vec::new())
            }
        };
        let elab = Elaboration {
            preset: config.preset,
            clock_mhz: config.preset.clock_mhz(),
            device,
            format: format.to_string(),
            format_auto: config.format_auto || matches!(config.format, FormatChoice::Auto),
            algorithm: config.algorithm.name(),
            fidelity: config.fidelity,
            link: config.link,
            messages: sizes,
            objects: shapes.len(),
            spheres: count(shapes, ShapeTag::Sphere),
            planes: count(shapes, ShapeTag::Plane),
            triangles: count(shapes, ShapeTag::Triangle),
            cache_capacity: config.cache_capacity,
            id_fifo_capacity,
            paths: paths.tags().map(ShapeTag::name).collect(),
            units: micro.all_units().cloned().collect(),
            multipliers: micro.multipliers(),
            dsp48e: resources.dsp,
            luts: resources.luts,
            flip_flops: resources.flip_flops,
            fit_per_device: microarch::fit_per_device(
                config.preset,
                format,
                config.algorithm,
                paths,
            ),
            fits,
            fifos,
            processes,
            traversal: match (&engine, &micro.traversal) {
                (Engine::Traversal(e), Some(t)) => Some(TraversalInfo {
                    spec: t.spec,
                    nodes: e.shared.loaded.borrow().nodes.len(),
                    image_bytes: e.shared.machine.borrow().t.image_bytes(),
                    block_ram_kbits: t.block_ram_kbits(),
                }),
                _ => None,
            },
        };
        Ok(Accelerator {
            config,
            dp,
            micro,
            elab,
            engine,
            clock,
            next_seq: 0,
            e2e: SimTime::ZERO,
            load,
            activations: 0,
            camera_sent: None,
        })
    }

    /// What was instantiated.
    pub fn elaboration(&self) -> &Elaboration {
        &self.elab
    }

    /// The datapath the accelerator's tests run (its format or formats, algorithm and depth
    /// bounds): a replica of it answers exactly as the model does.
    pub fn datapath(&self) -> Datapath {
        self.dp
    }

    /// The configuration.
    pub fn config(&self) -> &AccelConfig {
        &self.config
    }

    /// The clock cycles are converted with.
    pub fn clock(&self) -> Clock {
        self.clock
    }

    /// Replace the scene (the cache is cleared and reloaded through the ShapeLoader; simulated
    /// time goes on). The new scene must fit the cache and use only instantiated paths.
    pub fn load_scene(&mut self, shapes: &[Shape]) -> Result<(), ElabError> {
        self.check_scene(shapes)?;
        match &mut self.engine {
            Engine::Untimed {
                shapes: s, counts, ..
            } => {
                *s = load_untimed(&self.dp, shapes, counts);
            }
            Engine::At { sim, top } => {
                top.cache.clear();
                let t0 = sim.now();
                top.host.spawn_load(&top.env, shapes);
                sim.run().map_err(|e| ElabError::Load(e.to_string()))?;
                if top.cache.len() != shapes.len() {
                    return Err(ElabError::Load(format!(
                        "{} of {} objects reached the cache",
                        top.cache.len(),
                        shapes.len()
                    )));
                }
                self.load += sim.now() - t0;
            }
            Engine::Lt { ctx, .. } => {
                let mut counts = Counts::default();
                *ctx.shapes.borrow_mut() = load_untimed(&self.dp, shapes, &mut counts);
                ctx.counts.add(counts.counters.get());
            }
            Engine::Traversal(e) => {
                let mut c = Counters::default();
                self.load += e.reload(&self.micro, shapes, self.config.t_min, &mut c)?;
                e.shared.counts.add(c);
                if let Some(t) = &mut self.elab.traversal {
                    t.nodes = e.shared.loaded.borrow().nodes.len();
                    t.image_bytes = e.shared.machine.borrow().t.image_bytes();
                }
            }
        }
        self.set_scene_figures(shapes);
        Ok(())
    }

    /// The elaboration's object counts for a new scene.
    pub(crate) fn set_scene_figures(&mut self, shapes: &[Shape]) {
        self.elab.objects = shapes.len();
        self.elab.spheres = count(shapes, ShapeTag::Sphere);
        self.elab.planes = count(shapes, ShapeTag::Plane);
        self.elab.triangles = count(shapes, ShapeTag::Triangle);
    }

    /// Whether a new scene fits the ObjectCache and uses only instantiated paths.
    pub(crate) fn check_scene(&self, shapes: &[Shape]) -> Result<(), ElabError> {
        if self.micro.traversal.is_none() && shapes.len() > self.config.cache_capacity {
            return Err(ElabError::TooManyObjects {
                objects: shapes.len(),
                capacity: self.config.cache_capacity,
            });
        }
        let p = paths_of(shapes);
        for tag in ShapeTag::ALL {
            let i = microarch::path_index(tag);
            if p[i] && !self.micro.paths[i] {
                return Err(ElabError::MissingPath(tag));
            }
        }
        Ok(())
    }

    /// The nearest hit of each ray (`None`: no hit), in order. Simulated time advances.
    pub fn find_intersections(&mut self, rays: &[Ray]) -> Result<Vec<Option<BestHit>>, RunError> {
        if u32::try_from(rays.len()).is_err() {
            return Err(RunError::TooManyRays(rays.len()));
        }
        if matches!(self.engine, Engine::Traversal(_)) {
            return self.traverse(rays, None);
        }
        let base = self.next_seq;
        self.next_seq += rays.len() as u64;
        match &mut self.engine {
            Engine::Untimed { shapes, counts, .. } => {
                let mut c = Counters::default();
                let mut out = Vec::with_capacity(rays.len());
                for r in rays {
                    let ray = self.dp.load_ray(r, &mut c);
                    out.push(untimed_nearest(&self.dp, shapes, &ray, counts, &mut c));
                }
                counts.add(c);
                counts.rays.set(counts.rays.get() + rays.len() as u64);
                counts.tests_against(rays.len(), shapes);
                Ok(out)
            }
            Engine::At { sim, top } => {
                let results: Results = Rc::new(RefCell::new(vec![None; rays.len()]));
                let t0 = sim.now();
                top.host.spawn_batch(
                    &top.env,
                    HostBatch {
                        rays: rays.to_vec(),
                        base_seq: base,
                        window: self.config.rays_in_flight,
                        host_per_ray: self.config.link.host_per_ray(),
                        trace: self.config.trace_rays.clone(),
                        results: results.clone(),
                    },
                );
                run_at(
                    sim,
                    &top.env.counts,
                    t0,
                    &mut self.activations,
                    &mut self.e2e,
                )?;
                Ok(results.take())
            }
            Engine::Lt { sim, ctx } => {
                let results: Results = Rc::new(RefCell::new(vec![None; rays.len()]));
                let t0 = sim.now();
                lt::spawn_host(
                    &sim.handle(),
                    ctx,
                    lt::LtBatch {
                        rays: rays.to_vec(),
                        window: self.config.rays_in_flight,
                        host_per_ray: self.config.link.host_per_ray(),
                        quantum: self.config.lt_quantum,
                        results: results.clone(),
                    },
                );
                run_lt(sim, &ctx.counts, t0, &mut self.activations, &mut self.e2e)?;
                Ok(results.take())
            }
            Engine::Traversal(_) => Err(RunError::Model("answered by the traversal unit".into())),
        }
    }

    /// For each shadow ray, a hit nearer than its bound in `t_max`, if any. The traversal
    /// unit stops at the first such hit (the tree near child first, then the unbounded
    /// objects), so the object may differ from the nearest; the other designs answer the
    /// nearest hit, which the caller compares with the bound. Simulated time advances.
    pub fn find_shadow_intersections(
        &mut self,
        rays: &[Ray],
        t_max: &[f64],
    ) -> Result<Vec<Option<BestHit>>, RunError> {
        match &self.engine {
            Engine::Traversal(_) => {
                if t_max.len() != rays.len() {
                    return Err(RunError::Model(format!(
                        "{} rays but {} depth bounds",
                        rays.len(),
                        t_max.len()
                    )));
                }
                self.traverse(rays, Some(t_max))
            }
            _ => self.find_intersections(rays),
        }
    }

    /// A batch through the traversal unit.
    fn traverse(
        &mut self,
        rays: &[Ray],
        shadow: Option<&[f64]>,
    ) -> Result<Vec<Option<BestHit>>, RunError> {
        if u32::try_from(rays.len()).is_err() {
            return Err(RunError::TooManyRays(rays.len()));
        }
        let Engine::Traversal(e) = &mut self.engine else {
            return Err(RunError::Model("the design has no traversal unit".into()));
        };
        let base_seq = self.next_seq;
        self.next_seq += rays.len() as u64;
        let t0 = e.sim().map_or(SimTime::ZERO, Simulation::now);
        let (out, activations) = e.run(TravBatch {
            base_seq,
            trace: self.config.trace_rays.clone(),
            rays: rays.to_vec(),
            shadow: shadow.map(<[f64]>::to_vec),
            window: self.config.rays_in_flight,
            host_per_ray: self.config.link.host_per_ray(),
        })?;
        self.activations += activations;
        self.e2e += e.sim().map_or(SimTime::ZERO, Simulation::now) - t0;
        Ok(out)
    }

    /// Whether the design has a BVH traversal unit (`[traversal]`).
    pub fn has_traversal(&self) -> bool {
        matches!(self.engine, Engine::Traversal(_))
    }

    /// The exceptions the traversal unit counts for `ray` (its conversion, slab tests and
    /// object tests), by a replay of its walk that counts nothing else; `shadow`: the shadow
    /// ray's bound. `None` without a traversal unit.
    pub fn traversal_ray_counters(&self, ray: &Ray, shadow: Option<f64>) -> Option<Counters> {
        let Engine::Traversal(e) = &self.engine else {
            return None;
        };
        let mut c = Counters::default();
        let mut work = super::traversal::walk::RayWork::default();
        let mut w = super::traversal::WalkCounts::default();
        let _ = e
            .shared
            .loaded
            .borrow()
            .walk(ray, shadow, &mut work, &mut w, &mut c);
        Some(c)
    }

    /// Whether the design generates primary rays on the accelerator (a camera unit).
    pub fn generates_rays(&self) -> bool {
        self.micro.camera.is_some()
    }

    /// The nearest hit of each primary ray of row `row` (column order), generated by the
    /// camera unit from `camera` (ray generation on the accelerator). The camera is sent
    /// through the link before the first row and again only when it changes; each row is a
    /// row request, then the row's answers. Simulated time advances.
    pub fn find_primary_intersections(
        &mut self,
        camera: &Camera,
        row: u32,
    ) -> Result<Vec<Option<BestHit>>, RunError> {
        if self.micro.camera.is_none() {
            return Err(RunError::RayGeneration(format!(
                "design {} generates rays on the host (ray_generation = \"host\")",
                self.config.preset.name()
            )));
        }
        if camera.width == 0 || camera.height == 0 || row >= camera.height {
            return Err(RunError::RayGeneration(format!(
                "row {row} of a {}x{} image",
                camera.width, camera.height
            )));
        }
        let n = camera.width as usize;
        if self.camera_sent != Some(*camera) {
            self.send_camera(camera)?;
            self.camera_sent = Some(*camera);
        }
        let base = self.next_seq;
        self.next_seq += n as u64;
        match &mut self.engine {
            Engine::Untimed {
                shapes,
                counts,
                camera: loaded,
            } => {
                let Some(cam) = *loaded else {
                    return Err(RunError::Model("no camera loaded".into()));
                };
                let mut c = Counters::default();
                let y0 = self.dp.camera_row(&cam, row, &mut c);
                let mut out = Vec::with_capacity(n);
                for i in 0..camera.width {
                    let ray = self.dp.camera_ray(&cam, y0, i, &mut c);
                    out.push(untimed_nearest(&self.dp, shapes, &ray, counts, &mut c));
                }
                counts.add(c);
                counts.rays.set(counts.rays.get() + n as u64);
                counts.tests_against(n, shapes);
                Ok(out)
            }
            Engine::At { sim, top } => {
                let results: Results = Rc::new(RefCell::new(vec![None; n]));
                let t0 = sim.now();
                top.host.spawn_row(&top.env, row, n, base, results.clone());
                run_at(
                    sim,
                    &top.env.counts,
                    t0,
                    &mut self.activations,
                    &mut self.e2e,
                )?;
                Ok(results.take())
            }
            Engine::Traversal(_) => Err(RunError::RayGeneration(
                "the traversal unit takes its rays from the host".into(),
            )),
            Engine::Lt { sim, ctx } => {
                let results: Results = Rc::new(RefCell::new(vec![None; n]));
                let t0 = sim.now();
                lt::spawn_row(
                    &sim.handle(),
                    ctx,
                    lt::LtRow {
                        row,
                        quantum: self.config.lt_quantum,
                        results: results.clone(),
                    },
                );
                run_lt(sim, &ctx.counts, t0, &mut self.activations, &mut self.e2e)?;
                Ok(results.take())
            }
        }
    }

    /// The camera message through the link to the camera unit, which loads it.
    fn send_camera(&mut self, camera: &Camera) -> Result<(), RunError> {
        match &mut self.engine {
            Engine::Untimed {
                counts,
                camera: loaded,
                ..
            } => {
                let mut c = Counters::default();
                *loaded = Some(self.dp.load_camera(camera, &mut c));
                counts.add(c);
            }
            Engine::At { sim, top } => {
                let t0 = sim.now();
                top.host.spawn_camera(&top.env, *camera);
                self.activations += sim.run()?.activations;
                self.e2e += sim.now() - t0;
                if top.env.counts.mismatches.get() > 0 {
                    return Err(RunError::Model("the camera message failed".into()));
                }
            }
            Engine::Traversal(_) => {
                return Err(RunError::RayGeneration(
                    "the traversal unit has no camera unit".into(),
                ))
            }
            Engine::Lt { sim, ctx } => {
                let t0 = sim.now();
                let Some(t) = lt::load_camera(ctx, t0, camera) else {
                    return Err(RunError::Model("no camera unit".into()));
                };
                if t > t0 {
                    let h = sim.handle();
                    let h2 = h.clone();
                    h.spawn("top.host.camera", async move { h2.wait(t - t0).await });
                    self.activations += sim.run()?.activations;
                }
                self.e2e += sim.now() - t0;
            }
        }
        Ok(())
    }

    /// The kernel's trace recorder (probes, FIFO occupancies, slices), `At` and `Lt`.
    pub fn take_recorder(&self) -> Option<tlm::trace::Recorder> {
        match &self.engine {
            Engine::At { sim, .. } | Engine::Lt { sim, .. } => Some(sim.handle().take_recorder()),
            Engine::Traversal(e) => e.sim().map(|s| s.handle().take_recorder()),
            Engine::Untimed { .. } => None,
        }
    }

    /// The kernel handle (to switch recording, read probes), `At` and `Lt`.
    pub fn sim_handle(&self) -> Option<tlm::SimHandle> {
        match &self.engine {
            Engine::At { sim, .. } | Engine::Lt { sim, .. } => Some(sim.handle()),
            Engine::Traversal(e) => e.sim().map(Simulation::handle),
            Engine::Untimed { .. } => None,
        }
    }
}

fn load_untimed(dp: &Datapath, shapes: &[Shape], counts: &mut Counts) -> Vec<(u32, DpShape)> {
    let mut c = Counters::default();
    let v = shapes
        .iter()
        .enumerate()
        .map(|(i, s)| (i as u32, dp.load_shape(s, &mut c)))
        .collect();
    counts.add(c);
    v
}

/// The untimed datapath's answer for one loaded ray: every object tested, the nearest hit
/// kept (the one nearest-hit rule), overflows of discarded results counted.
fn untimed_nearest(
    dp: &Datapath,
    shapes: &[(u32, DpShape)],
    ray: &DpRay,
    counts: &Counts,
    c: &mut Counters,
) -> Option<BestHit> {
    let mut best: Option<BestHit> = None;
    for &(id, ref s) in shapes {
        let o = dp.intersect_outcome(ray, s, c);
        counts.discarded(o.overflows_discarded);
        if let Some(hit) = o.hit {
            keep_nearest(&mut best, id, hit);
        }
    }
    best
}

/// Runs the `Lt` simulation until the batch is answered: its activations and simulated time
/// added to the accelerator's; a failed link transport is a model error.
fn run_lt(
    sim: &mut Simulation,
    counts: &Counts,
    t0: SimTime,
    activations: &mut u64,
    e2e: &mut SimTime,
) -> Result<(), RunError> {
    *activations += sim.run()?.activations;
    *e2e += sim.now() - t0;
    if counts.mismatches.get() > 0 {
        return Err(RunError::Model("a link transport failed".into()));
    }
    Ok(())
}

/// Runs the `At` simulation until the batch is answered: its activations and simulated time
/// added to the accelerator's; a result matched to the wrong IdFifo entry (or a failed link
/// transport) is a model error.
fn run_at(
    sim: &mut Simulation,
    counts: &Counts,
    t0: SimTime,
    activations: &mut u64,
    e2e: &mut SimTime,
) -> Result<(), RunError> {
    *activations += sim.run()?.activations;
    *e2e += sim.now() - t0;
    match counts.mismatches.get() {
        0 => Ok(()),
        n => Err(RunError::Model(format!(
            "{n} results did not match their IdFifo entries or link transports failed"
        ))),
    }
}
