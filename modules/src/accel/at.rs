//! The `At` fidelity: every module a process on the kernel, connected by FIFOs; every stage
//! transfer and unit operation a timed transaction (contention on shared units and
//! back-pressure through full FIFOs emerge from the run).
//!
//! The [`Link`] is two TLM target sockets, `top.link.down` and `top.link.up`, bound to the
//! host's (`top.host.link`) and the accelerator's (`top.accel.link`) initiator sockets: a
//! sender's `b_transport` serialises the message (one at a time per direction, at the link's
//! bandwidth) and annotates its delivery time; the receiver takes the message from its FIFO
//! (`top.accel.rx`, `top.accel.loader.rx`, `top.host.rx`) and waits until then. Processes (hierarchical names): `top.accel.loader` (`ShapeLoader`),
//! `top.accel` (`IntersectionAccelerator`: per ray, iterates the `ObjectCache` and feeds the
//! pipeline, one test per cycle, pushing each test's id into `top.accel.idfifo`),
//! `top.accel.pipe.s1` (stage 1, common to both paths: computes the datapath result once and
//! carries it), `top.accel.pipe[.<lane>].s2` .. `s5` (one lane for both paths, or one per
//! path; a test leaves from s5 or from the stage that decided its miss, into the completion
//! registers, notifying `top.accel.pipe.done`), `top.accel.collect` (takes the IdFifo's head
//! when its test is complete, keeps the least depth, answers after the ray's last object).

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use tlm::tlm::InitiatorSocket;
use tlm::trace::{Kind, Probe, Track, Value};
use tlm::{Event, Fifo, SimHandle, SimTime};

use super::cache::{IdEntry, IdFifo, ObjectCache};
use super::link::{transport, Link};
use super::pipe::{miss_stage, stage_times, Units};
use super::preset::{path_index, Micro};
use super::BestHit;
use crate::datapath::{Counters, Datapath, DpRay};
use crate::geom::{Hit, Ray, Shape};
use crate::Algorithm;

/// A message with its delivery time.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Timed<T> {
    pub msg: T,
    pub at: SimTime,
}

/// The answer for one ray.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Resp {
    pub seq: u64,
    pub best: Option<BestHit>,
}

/// A test entering stage 1: its number, the ray's slot in the ray registers, the cache slot.
#[derive(Clone, Copy, Debug)]
struct TestIn {
    test: u64,
    ray_slot: u32,
    cache_slot: u32,
}

/// A test in stages 2-5: its number (its datapath result, computed once at stage 1, waits in
/// the result registers under that number) and timing state. Small and `Copy`.
#[derive(Clone, Copy, Debug)]
struct Tok {
    test: u64,
    /// Cycle its current results are ready.
    ready: u64,
    /// Units whose results it still holds.
    used: u32,
    path: u8,
    miss_at: u8,
}

/// Ray registers: a ray is read by stage 1 at most a few rays after it was issued (the
/// pipeline input FIFO holds two tests), so eight slots are never overwritten early.
const RAY_SLOTS: usize = 8;

/// Run-time counts shared by the modules.
#[derive(Debug, Default)]
pub(crate) struct Counts {
    pub tests: Cell<u64>,
    pub rays: Cell<u64>,
    pub busy_cycles: Cell<u64>,
    inside: Cell<u32>,
    busy_from: Cell<u64>,
    pub counters: Cell<Counters>,
    pub mismatches: Cell<u64>,
    pub load_errors: Cell<u64>,
}

impl Counts {
    /// A ray entered the accelerator at cycle `c`.
    pub fn enter(&self, c: u64) {
        if self.inside.get() == 0 {
            self.busy_from.set(c);
        }
        self.inside.set(self.inside.get() + 1);
    }
    /// A ray's answer left at cycle `c`.
    pub fn leave(&self, c: u64) {
        let n = self.inside.get().saturating_sub(1);
        self.inside.set(n);
        if n == 0 {
            self.busy_cycles
                .set(self.busy_cycles.get() + (c - self.busy_from.get()));
        }
        self.rays.set(self.rays.get() + 1);
    }
    /// A ray busy from `a` to `done` (the `Lt` schedule), counting only new busy cycles.
    pub fn interval(&self, a: u64, done: u64) {
        let from = a.max(self.busy_from.get());
        if done > from {
            self.busy_cycles.set(self.busy_cycles.get() + (done - from));
        }
        self.busy_from.set(self.busy_from.get().max(done));
        self.rays.set(self.rays.get() + 1);
    }
    pub fn add(&self, c: Counters) {
        if c.any() {
            self.counters.set(self.counters.get() + c);
        }
    }
}

/// Fault injection (see [`super::Fault`]), resolved to indices.
#[derive(Clone, Debug, Default)]
pub(crate) struct Faults {
    pub stalled_fifo: Option<String>,
    pub mutant: Option<super::Mutant>,
}

/// What every process shares.
pub(crate) struct Ctx {
    pub h: SimHandle,
    pub period_ps: u64,
    pub dp: Datapath,
    pub algorithm: Algorithm,
    pub tolerance: f64,
    pub micro: Micro,
    pub units: Units,
    pub cache: ObjectCache,
    pub link: Link,
    pub host_link: InitiatorSocket<u32>,
    accel_link: InitiatorSocket<u32>,
    pub counts: Counts,
    pub faults: Faults,
    pub hung: Vec<Event>,
    pub stall: Event,
    probes: Probes,
    /// The ray registers (datapath format, and the host's `f64` ray for the miss classification).
    rays: RefCell<Vec<(DpRay, Ray)>>,
    /// Result registers, indexed by test number: at most `IdFifo` depth tests are in flight.
    results: RefCell<Vec<Option<Hit>>>,
    results_mask: u64,
    next_test: Cell<u64>,
    /// Completion registers (test number, ready cycle, units still held), same indexing: a
    /// test completes when its last stage (s5, or the stage that decided a miss) is done.
    done: RefCell<Vec<(u64, u64, u32)>>,
    done_ev: Event,
}

struct Probes {
    ray: Probe,
    object: Probe,
    best_t: Probe,
    hit: Probe,
    rays: Track,
    tests: Track,
}

impl Ctx {
    #[inline]
    fn cycle(&self) -> u64 {
        self.h.now().as_ps() / self.period_ps
    }
    /// Suspend until cycle `c` (no event if it is now).
    #[inline]
    async fn until(&self, c: u64) {
        let t = c * self.period_ps;
        let now = self.h.now().as_ps();
        if t > now {
            self.h.wait(SimTime::from_ps(t - now)).await;
        }
    }
    /// The first cycle boundary at or after `t`.
    #[inline]
    fn cycle_at_or_after(&self, t: SimTime) -> u64 {
        t.as_ps().div_ceil(self.period_ps)
    }
    /// A test leaves the pipeline (its result is ready at `tok.ready`).
    #[inline]
    fn complete(&self, tok: &Tok) {
        self.done.borrow_mut()[(tok.test & self.results_mask) as usize] =
            (tok.test, tok.ready, tok.used);
        self.done_ev.notify();
    }
    /// A result message through the accelerator's link socket: its delivery time.
    async fn send_up(&self) -> SimTime {
        match transport(
            &self.h,
            &self.accel_link,
            self.link.sizes.result_bits,
            SimTime::ZERO,
        )
        .await
        {
            Some(at) => at,
            None => {
                self.counts.mismatches.set(self.counts.mismatches.get() + 1);
                self.h.now()
            }
        }
    }
    async fn stall_if(&self, fifo: &str) {
        if self.faults.stalled_fifo.as_deref() == Some(fifo) {
            loop {
                self.stall.wait().await;
            }
        }
    }
}

/// The channels the host side uses.
pub(crate) struct AtPorts {
    pub rays_rx: Fifo<Timed<(u64, Ray)>>,
    pub shapes_rx: Fifo<Timed<(u32, Shape)>>,
    pub host_rx: Fifo<Timed<Resp>>,
    pub fifos: Vec<(String, usize)>,
    pub processes: Vec<String>,
}

fn state_probe(h: &SimHandle, name: &str) -> Probe {
    h.probe(&format!("{name}.state"), Kind::Str)
}

#[inline]
fn set_state(p: &Probe, s: &'static str) {
    if p.is_recording() {
        p.set(Value::Str(s.to_string()));
    }
}

/// Build the modules and spawn their processes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    h: &SimHandle,
    period_ps: u64,
    dp: Datapath,
    micro: Micro,
    cache_capacity: usize,
    id_fifo_capacity: usize,
    link: Link,
    stuck: Option<(u8, u64)>,
    faults: Faults,
) -> (Rc<Ctx>, AtPorts) {
    let unit_names: Vec<String> = micro.units.iter().map(|u| u.name.clone()).collect();
    let units = Units::new(&unit_names, Some(h), stuck);
    let hung = unit_names
        .iter()
        .map(|n| Event::new(h, &format!("{n}.done")))
        .collect();
    let algorithm = dp.algorithm();
    let tolerance = dp.bounds().parallel_tolerance;
    let (host_link, accel_link) = link.sockets(h);
    let pipelined = micro.spec.pipelined_stages;
    let lane_per_path = micro.spec.lane_per_path();
    let ctx = Rc::new(Ctx {
        h: h.clone(),
        period_ps,
        dp,
        algorithm,
        tolerance,
        units,
        cache: ObjectCache::new(cache_capacity, Some(h)),
        link,
        host_link,
        accel_link,
        counts: Counts::default(),
        faults,
        hung,
        stall: Event::new(h, "top.fault.stall"),
        rays: RefCell::new(Vec::new()),
        results: RefCell::new(vec![None; id_fifo_capacity.next_power_of_two()]),
        results_mask: id_fifo_capacity.next_power_of_two() as u64 - 1,
        next_test: Cell::new(0),
        done: RefCell::new(vec![(u64::MAX, 0, 0); id_fifo_capacity.next_power_of_two()]),
        done_ev: Event::new(h, "top.accel.pipe.done"),
        probes: Probes {
            ray: h.probe("top.accel.ray", Kind::Int),
            object: h.probe("top.accel.object", Kind::Int),
            best_t: h.probe("top.accel.best_t", Kind::Real),
            hit: h.probe("top.accel.hit", Kind::Bool),
            rays: h.track("top.accel.rays"),
            tests: h.track("top.accel.tests"),
        },
        micro,
    });
    let mut fifos: Vec<(String, usize)> = Vec::new();
    let mut processes: Vec<String> = Vec::new();
    let mut fifo = |name: &str, cap: usize| {
        fifos.push((name.to_string(), cap));
        (name.to_string(), cap)
    };

    // Receive FIFOs of the link's two ports (the Sce-Mi input pipes) and the host's.
    let (n, c) = fifo("top.accel.rx", 4);
    let rays_rx: Fifo<Timed<(u64, Ray)>> = Fifo::new(h, &n, c);
    let (n, c) = fifo("top.accel.loader.rx", 4);
    let shapes_rx: Fifo<Timed<(u32, Shape)>> = Fifo::new(h, &n, c);
    let (n, c) = fifo("top.host.rx", 64);
    let host_rx: Fifo<Timed<Resp>> = Fifo::new(h, &n, c);
    let (n, c) = fifo("top.accel.idfifo", id_fifo_capacity);
    let idfifo = Rc::new(IdFifo::new(h, &n, c));
    let (n, c) = fifo("top.accel.pipe.in", 2);
    let pipe_in: Fifo<TestIn> = Fifo::new(h, &n, c);
    // Lanes: one for both paths, or one per path in use.
    let lanes: Vec<(usize, String)> = if lane_per_path {
        (0..2)
            .filter(|&p| ctx.micro.paths[p])
            .map(|p| {
                let tag = if p == 0 { "sphere" } else { "plane" };
                (p, format!("top.accel.pipe.{tag}"))
            })
            .collect()
    } else {
        vec![(usize::MAX, "top.accel.pipe".to_string())]
    };
    // lane_of[path] = index into lanes.
    let mut lane_of = [0usize; 2];
    for (li, (p, _)) in lanes.iter().enumerate() {
        if *p != usize::MAX {
            lane_of[*p] = li;
        }
    }
    // Per lane: FIFOs into s2..s5; a test leaves from s5, or from the stage that decided it
    // misses (the seed's figure 10: the paths branch on hit or miss), into the completion
    // registers.
    let mut lane_inputs: Vec<Fifo<Tok>> = Vec::new();
    for (lp, lname) in &lanes {
        let paths: Vec<usize> = if *lp == usize::MAX {
            (0..2).filter(|&p| ctx.micro.paths[p]).collect()
        } else {
            vec![*lp]
        };
        // FIFO after stage s (0-based s = 0..4) holds 2 plus, for pipelined stages, the
        // tests inside that stage's units.
        let cap_after = |s: usize| -> usize {
            if !pipelined {
                return 2;
            }
            let depth = paths
                .iter()
                .map(|&p| {
                    ctx.micro.stages[p][s]
                        .steps
                        .iter()
                        .map(|st| st.iter().map(|o| o.latency_cycles).max().unwrap_or(0))
                        .sum::<u32>()
                })
                .max()
                .unwrap_or(0);
            2 + depth as usize
        };
        let mut stage_fifos: Vec<Fifo<Tok>> = Vec::new();
        for s in 1..5 {
            let (n, c) = fifo(&format!("{lname}.s{}.in", s + 1), cap_after(s - 1));
            stage_fifos.push(Fifo::new(h, &n, c));
        }
        lane_inputs.push(stage_fifos[0].clone());
        for s in 1..5 {
            let inp = stage_fifos[s - 1].clone();
            let outf = stage_fifos.get(s).cloned();
            let name = format!("{lname}.s{}", s + 1);
            processes.push(name.clone());
            spawn_stage(&ctx, &name, s, inp, outf, pipelined);
        }
    }

    // ShapeLoader: one cycle per shape, converted into the cache.
    {
        let (ctx, rx) = (ctx.clone(), shapes_rx.clone());
        processes.push("top.accel.loader".into());
        h.spawn_daemon("top.accel.loader", async move {
            ctx.stall_if("top.accel.loader.rx").await;
            loop {
                let m = rx.read().await;
                let a = ctx.cycle_at_or_after(m.at);
                ctx.until(a + 1).await;
                let mut c = Counters::default();
                let s = ctx.dp.load_shape(&m.msg.1, &mut c);
                ctx.counts.add(c);
                if ctx.cache.load(m.msg.0, s).is_err() {
                    ctx.counts.load_errors.set(ctx.counts.load_errors.get() + 1);
                }
            }
        });
    }
    // IntersectionAccelerator: issue one test per cycle.
    {
        let (ctx, rx, idf, pin, up) = (
            ctx.clone(),
            rays_rx.clone(),
            idfifo.clone(),
            pipe_in.clone(),
            host_rx.clone(),
        );
        processes.push("top.accel".into());
        h.spawn_daemon("top.accel", async move {
            ctx.stall_if("top.accel.rx").await;
            let one = SimTime::from_ps(ctx.period_ps);
            loop {
                let m = rx.read().await;
                let a = ctx.cycle_at_or_after(m.at);
                ctx.until(a + 1).await; // delivered at a, then the ray register
                let (seq, host_ray) = m.msg;
                ctx.counts.enter(a);
                if ctx.probes.ray.is_recording() {
                    ctx.probes.ray.set(Value::Int(seq as i64));
                    ctx.probes.rays.begin(&format!("ray {seq}"), seq);
                }
                let mut c = Counters::default();
                let ray = ctx.dp.load_ray(&host_ray, &mut c);
                ctx.counts.add(c);
                let ray_slot = (seq % RAY_SLOTS as u64) as u32;
                {
                    let mut regs = ctx.rays.borrow_mut();
                    if regs.len() < RAY_SLOTS {
                        regs.resize(RAY_SLOTS, (ray, host_ray));
                    }
                    regs[ray_slot as usize] = (ray, host_ray);
                }
                ctx.cache.reset();
                let n = ctx.cache.len();
                if n == 0 {
                    ctx.counts.leave(ctx.cycle());
                    if ctx.probes.ray.is_recording() {
                        ctx.probes.rays.end(seq);
                    }
                    let at = ctx.send_up().await;
                    up.write(Timed {
                        msg: Resp { seq, best: None },
                        at,
                    })
                    .await;
                    continue;
                }
                let mut k = 0;
                while let Some(e) = ctx.cache.get_next_object() {
                    k += 1;
                    let test = ctx.next_test.get();
                    ctx.next_test.set(test + 1);
                    let path = path_index(e.shape.tag()) as u8;
                    if ctx.probes.object.is_recording() {
                        ctx.probes.object.set(Value::Int(i64::from(e.id)));
                        ctx.probes
                            .tests
                            .begin(&format!("ray {seq} object {}", e.id), test_id(seq, e.id));
                    }
                    idf.push(IdEntry {
                        ray_seq: seq,
                        object: e.id,
                        test,
                        path,
                        last: k == n,
                    })
                    .await;
                    pin.write(TestIn {
                        test,
                        ray_slot,
                        cache_slot: (k - 1) as u32,
                    })
                    .await;
                    ctx.h.wait(one).await;
                }
            }
        });
    }
    // Stage 1: the datapath result, computed once and carried.
    {
        let (ctx, inp, outs) = (ctx.clone(), pipe_in.clone(), lane_inputs.clone());
        processes.push("top.accel.pipe.s1".into());
        h.spawn_daemon("top.accel.pipe.s1", async move {
            ctx.stall_if("top.accel.pipe.in").await;
            let state = state_probe(&ctx.h, "top.accel.pipe.s1");
            let mut free = 0u64;
            loop {
                set_state(&state, "idle");
                let t = inp.read().await;
                let now = ctx.cycle();
                let entry = now.max(free);
                ctx.until(entry).await;
                set_state(&state, "busy");
                let mut c = Counters::default();
                let (ray, host_ray) = ctx.rays.borrow()[t.ray_slot as usize];
                let Some(e) = ctx.cache.entry(t.cache_slot as usize) else {
                    ctx.counts.mismatches.set(ctx.counts.mismatches.get() + 1);
                    continue;
                };
                let hit = ctx.dp.intersect(&ray, &e.shape, &mut c);
                ctx.counts.add(c);
                let path = path_index(e.shape.tag());
                let miss_at = miss_stage(
                    &host_ray,
                    &e.host,
                    ctx.algorithm,
                    hit.is_some(),
                    ctx.tolerance,
                );
                let drop = ctx.faults.mutant.is_some()
                    && super::Mutant::drops(ctx.faults.mutant, t.cache_slot, ctx.cache.len());
                ctx.results.borrow_mut()[(t.test & ctx.results_mask) as usize] =
                    if drop { None } else { hit };
                let st = &ctx.micro.stages[path][0];
                let mut used = 0;
                let end = match stage_times(&ctx.units, st, 0, miss_at, entry, &mut used) {
                    Ok(e) => e,
                    Err(u) => hang(&ctx, &state, u).await,
                };
                let mut tok = Tok {
                    test: t.test,
                    ready: end,
                    used,
                    path: path as u8,
                    miss_at,
                };
                if pipelined {
                    free = entry + 1;
                } else {
                    ctx.until(end).await;
                    ctx.units.release(tok.used);
                    tok.used = 0;
                    free = end;
                }
                let out = &outs[if lane_per_path { lane_of[path] } else { 0 }];
                if out.is_full() {
                    set_state(&state, "stalled");
                }
                out.write(tok).await;
            }
        });
    }
    // Collector: IdFifo order, least depth, answer after the last object.
    {
        let (ctx, idf, up) = (ctx.clone(), idfifo.clone(), host_rx.clone());
        processes.push("top.accel.collect".into());
        h.spawn_daemon("top.accel.collect", async move {
            ctx.stall_if("top.accel.idfifo").await;
            let mut free = 0u64;
            let mut best: Option<BestHit> = None;
            let one = SimTime::from_ps(ctx.period_ps);
            loop {
                let id = idf.front().await;
                let slot = (id.test & ctx.results_mask) as usize;
                let (ready, used) = loop {
                    let d = ctx.done.borrow()[slot];
                    if d.0 == id.test {
                        break (d.1, d.2);
                    }
                    ctx.done_ev.wait().await;
                };
                let now = ctx.cycle();
                let entry = now.max(ready).max(free);
                ctx.until(entry).await;
                idf.pop();
                ctx.units.release(used);
                free = entry + 1;
                ctx.counts.tests.set(ctx.counts.tests.get() + 1);
                let hit = ctx.results.borrow()[(id.test & ctx.results_mask) as usize];
                if let Some(hit) = hit {
                    let keep =
                        |b: &BestHit| super::Mutant::keeps_best(ctx.faults.mutant, b.hit.t, hit.t);
                    if !matches!(best, Some(b) if keep(&b)) {
                        best = Some(BestHit {
                            object: id.object,
                            hit,
                        });
                    }
                }
                if ctx.probes.best_t.is_recording() {
                    ctx.probes.tests.end(test_id(id.ray_seq, id.object));
                    ctx.probes.hit.set(Value::Bool(best.is_some()));
                    if let Some(b) = best {
                        ctx.probes.best_t.set(Value::Real(b.hit.t));
                    }
                }
                if id.last {
                    ctx.h.wait(one).await; // compare register
                    ctx.counts.leave(ctx.cycle());
                    if ctx.probes.ray.is_recording() {
                        ctx.probes.rays.end(id.ray_seq);
                    }
                    let at = ctx.send_up().await;
                    up.write(Timed {
                        msg: Resp {
                            seq: id.ray_seq,
                            best: best.take(),
                        },
                        at,
                    })
                    .await;
                }
            }
        });
    }
    (
        ctx,
        AtPorts {
            rays_rx,
            shapes_rx,
            host_rx,
            fifos,
            processes,
        },
    )
}

#[inline]
fn test_id(seq: u64, object: u32) -> u64 {
    (seq << 20) ^ u64::from(object)
}

/// A unit hung by fault injection: wait for ever on its `done` event.
async fn hang(ctx: &Ctx, state: &Probe, unit: u8) -> u64 {
    if state.is_recording() {
        state.set(Value::Str("stuck".into()));
    }
    loop {
        ctx.hung[usize::from(unit)].wait().await;
    }
}

fn spawn_stage(
    ctx: &Rc<Ctx>,
    name: &str,
    s: usize,
    inp: Fifo<Tok>,
    out: Option<Fifo<Tok>>,
    pipelined: bool,
) {
    let ctx = ctx.clone();
    let in_name = inp.name();
    let state = state_probe(&ctx.h, name);
    ctx.h.clone().spawn_daemon(name, async move {
        ctx.stall_if(&in_name).await;
        let mut free = 0u64;
        loop {
            set_state(&state, "idle");
            let mut tok = inp.read().await;
            let now = ctx.cycle();
            let entry = now.max(tok.ready).max(free);
            ctx.until(entry).await;
            set_state(&state, "busy");
            ctx.units.release(tok.used);
            tok.used = 0;
            let st = &ctx.micro.stages[usize::from(tok.path)][s];
            let end = match stage_times(&ctx.units, st, s, tok.miss_at, entry, &mut tok.used) {
                Ok(e) => e,
                Err(u) => hang(&ctx, &state, u).await,
            };
            tok.ready = end;
            if pipelined {
                free = entry + 1;
            } else {
                ctx.until(end).await;
                ctx.units.release(tok.used);
                tok.used = 0;
                free = end;
            }
            let decided = tok.miss_at != 0 && s + 1 == usize::from(tok.miss_at);
            match &out {
                Some(out) if !decided => {
                    if out.is_full() {
                        set_state(&state, "stalled");
                    }
                    out.write(tok).await;
                }
                _ => ctx.complete(&tok),
            }
        }
    });
}

/// Results of a batch, filled by the host process.
pub(crate) type Results = Rc<RefCell<Vec<Option<BestHit>>>>;

/// One batch of rays for the host process.
pub(crate) struct HostBatch {
    pub rays: Vec<Ray>,
    pub base_seq: u64,
    pub window: usize,
    pub host_per_ray: SimTime,
    pub trace: Option<std::ops::Range<u64>>,
    pub results: Results,
}

/// The host of the seed's testbench: sends rays (at most `window` unanswered) through the
/// link's blocking transport, collects the answers. A run that ends with it blocked is a
/// deadlock.
pub(crate) fn spawn_host(h: &SimHandle, ctx: &Rc<Ctx>, ports: &AtPorts, b: HostBatch) {
    let (h2, ctx, tx, rx) = (
        h.clone(),
        ctx.clone(),
        ports.rays_rx.clone(),
        ports.host_rx.clone(),
    );
    h.spawn("top.host", async move {
        let n = b.rays.len();
        let (mut sent, mut recv) = (0usize, 0usize);
        // The host may go on at `ready` (its last answer delivered).
        let mut ready = h2.now();
        while recv < n {
            if sent < n && sent - recv < b.window {
                let g = b.base_seq + sent as u64;
                if b.trace.as_ref().is_some_and(|r| r.start == g) {
                    h2.set_recording(true);
                }
                let t = ready.max(h2.now()) + b.host_per_ray;
                let now = h2.now();
                if t > now {
                    h2.wait(t - now).await;
                }
                let Some(at) =
                    transport(&h2, &ctx.host_link, ctx.link.sizes.ray_bits, SimTime::ZERO).await
                else {
                    ctx.counts.mismatches.set(ctx.counts.mismatches.get() + 1);
                    return;
                };
                tx.write(Timed {
                    msg: (g, b.rays[sent]),
                    at,
                })
                .await;
                sent += 1;
            } else {
                let m = rx.read().await;
                ready = ready.max(m.at);
                let i = (m.msg.seq - b.base_seq) as usize;
                if let Some(slot) = b.results.borrow_mut().get_mut(i) {
                    *slot = m.msg.best;
                }
                recv += 1;
                if b.trace.as_ref().is_some_and(|r| m.msg.seq + 1 == r.end) {
                    h2.set_recording(false);
                }
            }
        }
        let now = h2.now();
        if ready > now {
            h2.wait(ready - now).await;
        }
    });
}

/// Send the scene's shapes through the link to the ShapeLoader.
pub(crate) fn spawn_load(h: &SimHandle, ctx: &Rc<Ctx>, ports: &AtPorts, shapes: &[Shape]) {
    let (h2, ctx, tx, shapes) = (
        h.clone(),
        ctx.clone(),
        ports.shapes_rx.clone(),
        shapes.to_vec(),
    );
    h.spawn("top.host.load", async move {
        for (i, &shape) in shapes.iter().enumerate() {
            let Some(at) = transport(
                &h2,
                &ctx.host_link,
                ctx.link.sizes.shape_bits,
                SimTime::ZERO,
            )
            .await
            else {
                ctx.counts.mismatches.set(ctx.counts.mismatches.get() + 1);
                return;
            };
            tx.write(Timed {
                msg: (i as u32, shape),
                at,
            })
            .await;
        }
    });
}
