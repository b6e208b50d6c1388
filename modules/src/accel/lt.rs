//! The `Lt` fidelity: the same modules' timing parameters, no per-stage events. A ray's
//! answer time follows from a reservation table of the units and the stages' next-free
//! cycles (the `At` model's rules, evaluated in closed form per test, without FIFO capacities;
//! a ray that finds the accelerator idle reuses the schedule of an earlier ray with the same
//! tests' signature); the link is the target's blocking transport with a delay annotation,
//! called inline; the host process runs ahead of the kernel by up to a quantum
//! (`tlm::tlm::QuantumKeeper`) and synchronises at batch ends.

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use tlm::tlm::QuantumKeeper;
use tlm::{SimHandle, SimTime};

use super::counts::Counts;
use super::link::Link;
use super::messages::Results;
use super::nearest::{keep_nearest, BestHit};
use super::pipe::{miss_stage, Reservations};
use super::preset::{path_index, Micro, OpT, StageT};
use crate::arith::counters::Counters;
use crate::datapath::{Datapath, DpShape};
use crate::geom::{Ray, Shape};

/// The schedule state of the accelerator.
#[derive(Debug)]
pub(crate) struct LtModel {
    micro: Micro,
    stages: Rc<[Vec<StageT>; 2]>,
    units: Vec<Reservations>,
    /// Next-free cycle of stage 1 and of each lane's stages 2-5.
    s1_free: u64,
    free: [[u64; 5]; 2],
    issue_free: u64,
    collect_free: u64,
    pub unit_ops: Vec<u64>,
    pub unit_wait: Vec<u64>,
    /// Schedules of rays that found the accelerator idle, by their tests' signature: from
    /// an idle state the schedule depends only on the signature, so it is computed once.
    memo: HashMap<Vec<(usize, u8)>, Memo>,
}

/// A memoised schedule, every time relative to the ray's start cycle.
#[derive(Debug)]
struct Memo {
    answer: u64,
    s1_free: u64,
    free: [[u64; 5]; 2],
    issue_free: u64,
    collect_free: u64,
    units: Vec<Vec<(u64, u64)>>,
    ops: Vec<u64>,
    waits: Vec<u64>,
}

/// At most this many memoised signatures (a scene of many objects has few distinct ones).
const MEMO_LIMIT: usize = 4096;

impl LtModel {
    pub fn new(micro: Micro) -> LtModel {
        let n = micro.units.len();
        LtModel {
            stages: Rc::new(micro.stages.clone()),
            micro,
            units: vec![Reservations::default(); n],
            s1_free: 0,
            free: [[0; 5]; 2],
            issue_free: 0,
            collect_free: 0,
            unit_ops: vec![0; n],
            unit_wait: vec![0; n],
            memo: HashMap::new(),
        }
    }

    /// The cycle after which nothing is reserved or busy.
    fn extent(&self) -> u64 {
        let mut e = self.s1_free.max(self.issue_free).max(self.collect_free);
        for lane in &self.free {
            for &f in lane {
                e = e.max(f);
            }
        }
        for r in &self.units {
            if let Some(&(_, b)) = r.0.last() {
                e = e.max(b);
            }
        }
        e
    }

    /// A ray arriving at cycle `arrival` with its tests `(path, miss_at)` in cache order:
    /// the cycle its answer leaves the accelerator.
    pub fn ray(&mut self, arrival: u64, tests: &[(usize, u8)]) -> u64 {
        let a = arrival.max(self.issue_free);
        if a < self.extent() {
            return self.schedule(a, tests);
        }
        if let Some(m) = self.memo.get(tests) {
            self.s1_free = a + m.s1_free;
            self.issue_free = a + m.issue_free;
            self.collect_free = a + m.collect_free;
            for (lane, rel) in self.free.iter_mut().zip(&m.free) {
                for (f, r) in lane.iter_mut().zip(rel) {
                    *f = a + r;
                }
            }
            for (u, rel) in self.units.iter_mut().zip(&m.units) {
                u.0.clear();
                u.0.extend(rel.iter().map(|&(s, e)| (a + s, a + e)));
            }
            for (o, d) in self.unit_ops.iter_mut().zip(&m.ops) {
                *o += d;
            }
            for (w, d) in self.unit_wait.iter_mut().zip(&m.waits) {
                *w += d;
            }
            return a + m.answer;
        }
        let (ops0, waits0) = (self.unit_ops.clone(), self.unit_wait.clone());
        let answer = self.schedule(a, tests);
        if self.memo.len() < MEMO_LIMIT {
            let rel = |x: u64| x.saturating_sub(a);
            let m = Memo {
                answer: answer - a,
                s1_free: rel(self.s1_free),
                free: self.free.map(|lane| lane.map(rel)),
                issue_free: rel(self.issue_free),
                collect_free: rel(self.collect_free),
                units: self
                    .units
                    .iter()
                    .map(|u| u.0.iter().map(|&(s, e)| (rel(s), rel(e))).collect())
                    .collect(),
                ops: self
                    .unit_ops
                    .iter()
                    .zip(&ops0)
                    .map(|(n, o)| n - o)
                    .collect(),
                waits: self
                    .unit_wait
                    .iter()
                    .zip(&waits0)
                    .map(|(n, o)| n - o)
                    .collect(),
            };
            self.memo.insert(tests.to_vec(), m);
        }
        answer
    }

    fn run_ops(&mut self, entry: u64, steps: &[Vec<OpT>]) -> u64 {
        let mut t = entry;
        for step in steps {
            let mut end = t;
            for op in step {
                let u = usize::from(op.unit);
                let start = self.units[u].reserve(t, u64::from(op.ii_cycles));
                self.unit_ops[u] += 1;
                self.unit_wait[u] += start - t;
                end = end.max(start + u64::from(op.latency_cycles));
            }
            t = end;
        }
        t
    }

    fn stage(&mut self, st: &StageT, s: usize, miss_at: u8, entry: u64) -> u64 {
        let skip = miss_at != 0 && s + 1 > usize::from(miss_at);
        let ops_end = if skip {
            entry
        } else {
            self.run_ops(entry, &st.steps)
        };
        ops_end.max(entry + u64::from(st.base_cycles))
    }

    /// The schedule of a ray starting at cycle `a` (at or after the issue is free).
    fn schedule(&mut self, a: u64, tests: &[(usize, u8)]) -> u64 {
        for r in &mut self.units {
            r.prune(a);
        }
        let pipelined = self.micro.spec.pipelined_stages;
        let lane_per_path = self.micro.spec.lane_per_path();
        let stages = self.stages.clone();
        let first_issue = a + 1; // the ray register
        let mut last_collect = a + 1;
        for (k, &(path, miss_at)) in tests.iter().enumerate() {
            let issue = first_issue + k as u64;
            let entry = issue.max(self.s1_free);
            let mut ready = self.stage(&stages[path][0], 0, miss_at, entry);
            self.s1_free = if pipelined { entry + 1 } else { ready };
            let lane = if lane_per_path { path } else { 0 };
            for s in 1..5 {
                let entry = ready.max(self.free[lane][s]);
                let end = self.stage(&stages[path][s], s, miss_at, entry);
                self.free[lane][s] = if pipelined { entry + 1 } else { end };
                ready = end;
                if miss_at != 0 && s + 1 == usize::from(miss_at) {
                    break; // a miss leaves from the stage that decided it
                }
            }
            let c = ready.max(self.collect_free);
            self.collect_free = c + 1;
            last_collect = c;
        }
        self.issue_free = first_issue + tests.len() as u64;
        if tests.is_empty() {
            return a + 1;
        }
        last_collect + 1
    }
}

/// One `Lt` batch.
pub(crate) struct LtBatch {
    pub rays: Vec<Ray>,
    pub window: usize,
    pub host_per_ray: SimTime,
    pub quantum: SimTime,
    pub results: Results,
}

/// Shared state of the `Lt` accelerator.
pub(crate) struct LtCtx {
    pub period_ps: u64,
    pub dp: Datapath,
    pub tolerance: f64,
    pub shapes: RefCell<Vec<(u32, DpShape, Shape)>>,
    pub model: RefCell<LtModel>,
    pub link: Link,
    pub counts: Counts,
}

/// The host process of an `Lt` batch: each ray's link transfers and accelerator latency
/// are delay annotations on a local time; the kernel is synchronised once per quantum.
pub(crate) fn spawn_host(h: &SimHandle, ctx: &Rc<LtCtx>, b: LtBatch) {
    let (h2, ctx) = (h.clone(), ctx.clone());
    h.spawn("top.host", async move {
        let p = ctx.period_ps;
        let n = b.rays.len();
        let mut qk = QuantumKeeper::new(&h2, b.quantum);
        let mut host_free = h2.now();
        // Answer times of the last `window` rays.
        let mut answered: std::collections::VecDeque<SimTime> = Default::default();
        let mut tests: Vec<(usize, u8)> = Vec::new();
        let shapes = ctx.shapes.borrow().clone();
        let sizes = ctx.link.sizes;
        for i in 0..n {
            let mut t = host_free;
            if answered.len() >= b.window {
                if let Some(a) = answered.pop_front() {
                    t = t.max(a);
                }
            }
            t += b.host_per_ray;
            host_free = t;
            // The link target's transport, called inline (the socket's boxed future would cost
            // as much as the rest of the ray; `At` goes through the sockets).
            let (_, arrival) = ctx.link.down.send(t, sizes.ray_bits);
            let mut c = Counters::default();
            let ray = ctx.dp.load_ray(&b.rays[i], &mut c);
            let host_ray = b.rays[i];
            tests.clear();
            let mut best: Option<BestHit> = None;
            for &(id, ref s, ref hs) in &shapes {
                let hit = ctx.dp.intersect(&ray, s, &mut c);
                let path = path_index(s.tag());
                tests.push((
                    path,
                    miss_stage(
                        &host_ray,
                        hs,
                        ctx.dp.algorithm(),
                        hit.is_some(),
                        ctx.tolerance,
                    ),
                ));
                if let Some(hit) = hit {
                    keep_nearest(&mut best, id, hit);
                }
            }
            ctx.counts.add(c);
            let a = arrival.as_ps().div_ceil(p);
            let done = ctx.model.borrow_mut().ray(a, &tests);
            ctx.counts.interval(a, done);
            ctx.counts
                .tests
                .set(ctx.counts.tests.get() + tests.len() as u64);
            let (_, back) = ctx
                .link
                .up
                .send(SimTime::from_ps(done * p), sizes.result_bits);
            answered.push_back(back);
            if let Some(slot) = b.results.borrow_mut().get_mut(i) {
                *slot = best;
            }
            if b.window <= 1 {
                host_free = host_free.max(back);
            }
            // Quantum keeper: run ahead of the kernel by at most one quantum.
            qk.set(host_free - h2.now());
            if qk.need_sync() {
                qk.sync().await;
            }
        }
        // Synchronise: the batch ends when the last answer is back.
        let end = answered
            .iter()
            .copied()
            .max()
            .unwrap_or(host_free)
            .max(host_free);
        let now = h2.now();
        if end > now {
            h2.wait(end - now).await;
        }
    });
}
