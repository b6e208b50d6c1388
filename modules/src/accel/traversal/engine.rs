//! The traversal unit's engine at each fidelity: the state every fidelity shares (the loaded
//! hierarchy, the counts, the timing rule's machine, the link) and the untimed loop.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use tlm::{DeltaOrder, Limits, SimTime, Simulation};

use crate::accel::config::Fidelity;
use crate::accel::counts::Counts;
use crate::accel::error::ElabError;
use crate::accel::link::Link;
use crate::accel::microarch::Micro;
use crate::accel::mutant::Mutant;
use crate::accel::nearest::BestHit;
use crate::arith::counters::Counters;
use crate::bvh::Bvh;
use crate::datapath::slab::SlabUnit;
use crate::datapath::Datapath;
use crate::geom::{Ray, Shape};

use super::walk::{LoadedBvh, RayWork, WalkCounts};
use super::{at, lt, Machine, Timing};

/// Bytes per link message of the memory image the host sends at a scene load.
const IMAGE_CHUNK_BYTES: u64 = 4096;

/// What [`elaborate`] needs besides the shapes.
pub(crate) struct TravParams {
    pub fidelity: Fidelity,
    pub limits: Limits,
    /// The kernel's order within a delta cycle.
    pub delta_order: DeltaOrder,
    pub dp: Datapath,
    pub t_min: f64,
    pub period_ps: u64,
    pub link: Link,
    pub window: usize,
    pub quantum: SimTime,
    /// A traversal mutant (`At` only).
    pub mutant: Option<Mutant>,
    /// Observation ports on (`At`).
    pub observe: bool,
}

/// What a load needs besides the shapes.
#[derive(Clone, Copy)]
struct LoadParams {
    dp: Datapath,
    t_min: f64,
    period_ps: u64,
    mutant: Option<Mutant>,
    observe: bool,
}

/// The hierarchy over `shapes`, loaded for the datapath, and the timing rule's machine.
fn load(
    micro: &Micro,
    shapes: &[Shape],
    lp: LoadParams,
    c: &mut Counters,
) -> Result<(LoadedBvh, Machine), ElabError> {
    let LoadParams {
        dp,
        t_min,
        period_ps,
        mutant,
        observe,
    } = lp;
    let Some(tm) = &micro.traversal else {
        return Err(ElabError::Config("the design has no traversal unit".into()));
    };
    let bvh = Bvh::build(shapes).map_err(|e| ElabError::Config(format!("hierarchy: {e}")))?;
    if bvh.unbounded().len() > tm.spec.unbounded_slots {
        return Err(ElabError::TooManyUnbounded {
            objects: bvh.unbounded().len(),
            slots: tm.spec.unbounded_slots,
        });
    }
    let slab = SlabUnit::for_datapath(&dp, t_min, f64::INFINITY);
    let mut loaded = LoadedBvh::load(&bvh, shapes, dp, slab, tm.spec.stack_depth, c);
    loaded.mutant = mutant;
    let timing = Timing::new(
        micro,
        tm,
        period_ps,
        bvh.nodes().len() as u64,
        bvh.objects().len() as u64,
    );
    let machine = Machine::new(timing, &tm.spec, micro.units.len(), mutant, observe);
    Ok((loaded, machine))
}

/// Sends the memory image (nodes, records; the unbounded objects as shape messages) through
/// the link from `t0`: when the last byte is delivered.
fn send_image(shared: &Shared, t0: SimTime, unbounded: usize) -> SimTime {
    let bytes = shared.machine.borrow().t.image_bytes();
    let mut last = t0;
    let mut sent = 0;
    while sent < bytes {
        let n = IMAGE_CHUNK_BYTES.min(bytes - sent);
        last = last.max(shared.link.down.send(t0, (n * 8) as u32).1);
        sent += n;
    }
    for _ in 0..unbounded {
        last = last.max(shared.link.down.send(t0, shared.link.sizes.shape_bits).1);
    }
    last
}

/// Builds the traversal unit's engine for `shapes` and loads them: the engine and the load's
/// simulated time.
pub(crate) fn elaborate(
    micro: &Micro,
    shapes: &[Shape],
    p: TravParams,
    c: &mut Counters,
) -> Result<(TravEngine, SimTime), ElabError> {
    let at = p.fidelity == Fidelity::At;
    let lp = LoadParams {
        dp: p.dp,
        t_min: p.t_min,
        period_ps: p.period_ps,
        mutant: p.mutant.filter(|_| at),
        observe: p.observe && at,
    };
    let (loaded, machine) = load(micro, shapes, lp, c)?;
    let slots = micro.traversal.as_ref().map_or(1, |t| t.spec.ray_slots);
    let unbounded = loaded.unbounded.len();
    let shadow_ray_bits = micro.traversal.as_ref().map_or(0, |t| t.shadow_ray_bits);
    let shared = Rc::new(Shared {
        loaded: RefCell::new(loaded),
        counts: Counts::default(),
        walk: Cell::new(WalkCounts::default()),
        machine: RefCell::new(machine),
        link: p.link,
        shadow_ray_bits,
        slots,
        slot_free: RefCell::new(vec![0; slots]),
        mutant: lp.mutant,
        observe: lp.observe,
    });
    let mode = match p.fidelity {
        Fidelity::Untimed => Mode::Untimed,
        Fidelity::At => {
            let mut sim = Simulation::with_order(p.delta_order);
            sim.set_limits(p.limits);
            let top = at::TravAt::build(&sim.handle(), &shared, p.period_ps, p.window);
            Mode::At { sim, top }
        }
        Fidelity::Lt => {
            let mut sim = Simulation::with_order(p.delta_order);
            sim.set_limits(p.limits);
            Mode::Lt {
                sim,
                quantum: p.quantum,
            }
        }
    };
    let mut engine = TravEngine { shared, mode };
    let load = engine.wait_for_image(unbounded)?;
    Ok((engine, load))
}

/// What every fidelity shares.
pub(crate) struct Shared {
    pub loaded: RefCell<LoadedBvh>,
    pub counts: Counts,
    pub walk: Cell<WalkCounts>,
    pub machine: RefCell<Machine>,
    pub link: Link,
    /// Bits of a shadow ray's message (a ray and its depth bound).
    pub shadow_ray_bits: u32,
    /// Ray slots.
    pub slots: usize,
    /// `Lt`: the cycle each slot takes its next ray.
    pub slot_free: RefCell<Vec<u64>>,
    /// The traversal mutant (`At`).
    pub mutant: Option<Mutant>,
    /// Observation ports on (`At`).
    pub observe: bool,
}

impl Shared {
    /// The walk of one ray: its answer, steps in `work`, counts kept.
    pub fn walk(&self, ray: &Ray, shadow: Option<f64>, work: &mut RayWork) -> Option<BestHit> {
        let mut c = Counters::default();
        let mut w = self.walk.get();
        let (best, discarded) = self.loaded.borrow().walk(ray, shadow, work, &mut w, &mut c);
        self.walk.set(w);
        self.counts.add(c);
        self.counts.discarded(discarded);
        self.counts.tests_of(&work.tests);
        best
    }
}

/// The engine of one fidelity.
pub(crate) enum Mode {
    Untimed,
    At { sim: Simulation, top: at::TravAt },
    Lt { sim: Simulation, quantum: SimTime },
}

/// The traversal unit's engine.
pub(crate) struct TravEngine {
    pub shared: Rc<Shared>,
    pub mode: Mode,
}

/// One batch of rays: each with its shadow bound (`None`: the nearest hit).
pub(crate) struct TravBatch {
    /// Global index of the first ray.
    pub base_seq: u64,
    /// Record traces only while rays of this global range are in flight (`At`).
    pub trace: Option<std::ops::Range<u64>>,
    pub rays: Vec<Ray>,
    pub shadow: Option<Vec<f64>>,
    pub window: usize,
    pub host_per_ray: SimTime,
}

impl TravEngine {
    /// Answers a batch; returns the answers and the kernel activations it took.
    pub fn run(&mut self, b: TravBatch) -> Result<(Vec<Option<BestHit>>, u64), tlm::SimError> {
        let shared = self.shared.clone();
        match &mut self.mode {
            Mode::Untimed => {
                let mut work = RayWork::default();
                let out = b
                    .rays
                    .iter()
                    .enumerate()
                    .map(|(i, r)| {
                        let best = shared.walk(r, b.shadow.as_ref().map(|s| s[i]), &mut work);
                        shared.counts.rays.set(shared.counts.rays.get() + 1);
                        best
                    })
                    .collect();
                Ok((out, 0))
            }
            Mode::At { sim, top } => {
                let results = Rc::new(RefCell::new(vec![None; b.rays.len()]));
                top.spawn_batch(&shared, b, results.clone());
                let a = sim.run()?.activations;
                Ok((results.take(), a))
            }
            Mode::Lt { sim, quantum } => {
                let results = Rc::new(RefCell::new(vec![None; b.rays.len()]));
                lt::spawn_host(&sim.handle(), &shared, b, *quantum, results.clone());
                let a = sim.run()?.activations;
                Ok((results.take(), a))
            }
        }
    }

    /// Replaces the scene: a new hierarchy, its image sent through the link (simulated time
    /// goes on; the node cache starts empty). Returns the load's simulated time.
    pub fn reload(
        &mut self,
        micro: &Micro,
        shapes: &[Shape],
        t_min: f64,
        c: &mut Counters,
    ) -> Result<SimTime, ElabError> {
        let (dp, period_ps) = {
            let l = self.shared.loaded.borrow();
            (l.dp, self.shared.machine.borrow().t.period_ps)
        };
        let lp = LoadParams {
            dp,
            t_min,
            period_ps,
            mutant: self.shared.mutant,
            observe: self.shared.observe,
        };
        let (loaded, machine) = load(micro, shapes, lp, c)?;
        let unbounded = loaded.unbounded.len();
        *self.shared.loaded.borrow_mut() = loaded;
        *self.shared.machine.borrow_mut() = machine;
        self.wait_for_image(unbounded)
    }

    /// The image's transfer at the timed fidelities, run on the kernel: its simulated time.
    fn wait_for_image(&mut self, unbounded: usize) -> Result<SimTime, ElabError> {
        let shared = self.shared.clone();
        let Some(sim) = self.sim_mut() else {
            return Ok(SimTime::ZERO);
        };
        let t0 = sim.now();
        let done = send_image(&shared, t0, unbounded);
        if done > t0 {
            let h = sim.handle();
            let h2 = h.clone();
            h.spawn("top.host.load", async move { h2.wait(done - t0).await });
            sim.run().map_err(|e| ElabError::Load(e.to_string()))?;
        }
        Ok(sim.now() - t0)
    }

    fn sim_mut(&mut self) -> Option<&mut Simulation> {
        match &mut self.mode {
            Mode::Untimed => None,
            Mode::At { sim, .. } | Mode::Lt { sim, .. } => Some(sim),
        }
    }

    /// The `At` netlist's FIFOs (name, depth) and processes.
    pub fn netlist(&self, window: usize) -> (Vec<(String, usize)>, Vec<String>) {
        let w = window.max(1);
        let fifos = vec![
            ("top.accel.trav.link".to_string(), w),
            ("top.accel.trav.rayq".to_string(), self.shared.slots),
            ("top.host.rx".to_string(), w),
            ("top.host.window".to_string(), w),
        ];
        let mut processes = vec!["top.accel.trav.rx".to_string()];
        processes.extend((0..self.shared.slots).map(|k| format!("top.accel.trav.slot{k}")));
        if self.shared.observe {
            processes.push(at::OBSERVER.to_string());
        }
        processes.push("top.host.send".into());
        processes.push("top.host.recv".into());
        (fifos, processes)
    }

    /// The simulation, at the timed fidelities.
    pub fn sim(&self) -> Option<&Simulation> {
        match &self.mode {
            Mode::Untimed => None,
            Mode::At { sim, .. } | Mode::Lt { sim, .. } => Some(sim),
        }
    }

    /// Whether the fidelity keeps time.
    pub fn timed(&self) -> bool {
        !matches!(self.mode, Mode::Untimed)
    }
}
