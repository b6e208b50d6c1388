//! The traversal unit at `At`: the host's send and receive processes, the link's receive end
//! (`top.accel.trav.rx`), the ray queue (`top.accel.trav.rayq`) and one process per ray slot
//! (`top.accel.trav.slotK`), each walking its ray step by step through the timing rule at
//! the simulated time, so units, node cache and memory see requests in time order.

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::rc::Rc;

use tlm::trace::{Kind, Probe, Track, Value};
use tlm::{Event, Fifo, SimHandle, SimTime};

use crate::accel::at::env::{set_state, state_probe};
use crate::accel::nearest::BestHit;
use crate::geom::Ray;

use super::engine::{Shared, TravBatch};
use super::walk::{RayWork, Step};
use super::Obs;

/// The process that records the observation ports' future observations at their times.
pub(crate) const OBSERVER: &str = "top.accel.trav.observer";

/// The observation ports (`AccelConfig::observe`): probes, the memory's slice track, and the
/// observations waiting for their time.
struct Observer {
    h: SimHandle,
    dram: Track,
    hit: Probe,
    used: Probe,
    fill: Probe,
    evict: Probe,
    boxes: Probe,
    leaf: Probe,
    pending: RefCell<BTreeMap<(u64, u64), Obs>>,
    seq: Cell<u64>,
    wake: Event,
}

impl Observer {
    fn new(h: &SimHandle) -> Rc<Observer> {
        let o = Rc::new(Observer {
            h: h.clone(),
            dram: h.track("top.accel.dram"),
            hit: h.probe("top.accel.trav.cache.hit", Kind::Int),
            used: h.probe("top.accel.trav.cache.use", Kind::Int),
            fill: h.probe("top.accel.trav.cache.fill", Kind::Int),
            evict: h.probe("top.accel.trav.cache.evict", Kind::Int),
            boxes: h.probe("top.accel.trav.boxes", Kind::Int),
            leaf: h.probe("top.accel.trav.leaf", Kind::Int),
            pending: RefCell::new(BTreeMap::new()),
            seq: Cell::new(0),
            wake: Event::new(h, "top.accel.trav.observer.wake"),
        });
        let me = o.clone();
        h.spawn_daemon(OBSERVER, async move {
            loop {
                me.wake.wait().await;
                let now = me.h.now().as_ps();
                loop {
                    let first = me.pending.borrow().first_key_value().map(|(k, _)| *k);
                    match first {
                        Some(k) if k.0 <= now => {
                            let obs = me.pending.borrow_mut().remove(&k);
                            if let Some(obs) = obs {
                                me.record(&obs);
                            }
                        }
                        Some(k) => {
                            me.wake.notify_after(SimTime::from_ps(k.0 - now));
                            break;
                        }
                        None => break,
                    }
                }
            }
        });
        o
    }

    fn record(&self, o: &Obs) {
        match o {
            Obs::DramBegin { id, what } => self.dram.begin(what, *id),
            Obs::DramEnd { id } => self.dram.end(*id),
            Obs::Hit { line } => self.hit.set(Value::Int(*line as i64)),
            Obs::Use { line } => self.used.set(Value::Int(*line as i64)),
            Obs::Fill { line } => self.fill.set(Value::Int(*line as i64)),
            Obs::Evict { line } => self.evict.set(Value::Int(*line as i64)),
        }
    }

    /// Observations of a step made at `now`: recorded now, or when their time comes.
    fn accept(&self, now: u64, obs: Vec<(u64, Obs)>) {
        let mut first = None;
        for (ps, o) in obs {
            if ps <= now {
                self.record(&o);
            } else {
                let seq = self.seq.get();
                self.seq.set(seq + 1);
                self.pending.borrow_mut().insert((ps, seq), o);
                first = Some(first.map_or(ps, |f: u64| f.min(ps)));
            }
        }
        if let Some(ps) = first {
            // An earlier pending notification wins (SystemC's rule), so the daemon wakes at
            // the first observation due.
            self.wake.notify_after(SimTime::from_ps(ps - now));
        }
    }

    /// A step's own figures: the boxes a node step hit, a leaf's size.
    fn step(&self, step: Step) {
        match step {
            Step::Children { hits, .. } => self.boxes.set(Value::Int(i64::from(hits))),
            Step::Leaf { size, .. } => self.leaf.set(Value::Int(i64::from(size))),
            _ => {}
        }
    }
}

/// A ray message: its batch index, the ray, its shadow bound, when it is delivered.
#[derive(Clone)]
struct RayMsg {
    seq: u64,
    index: usize,
    ray: Ray,
    shadow: Option<f64>,
    delivered: SimTime,
}

/// An answer on its way up: global index, batch index, answer, when it is delivered to the
/// host.
type AnswerMsg = (u64, usize, Option<BestHit>, SimTime);

/// A slot's probes.
struct SlotProbes {
    state: Probe,
    stack: Probe,
}

/// The netlist's channels and probes.
pub(crate) struct TravAt {
    h: SimHandle,
    link_in: Fifo<RayMsg>,
    answers: Fifo<AnswerMsg>,
    credits: Fifo<()>,
    /// Rays of the trace window answered so far.
    traced: Rc<std::cell::Cell<u64>>,
}

impl TravAt {
    /// Builds the processes and channels for `slots` ray slots.
    pub fn build(h: &SimHandle, shared: &Rc<Shared>, period_ps: u64, window: usize) -> TravAt {
        let slots = shared.slots;
        let link_in: Fifo<RayMsg> = Fifo::new(h, "top.accel.trav.link", window.max(1));
        let rayq: Fifo<RayMsg> = Fifo::new(h, "top.accel.trav.rayq", slots);
        let answers: Fifo<AnswerMsg> = Fifo::new(h, "top.host.rx", window.max(1));
        let credits: Fifo<()> = Fifo::new(h, "top.host.window", window.max(1));
        let hits = h.probe("top.accel.trav.cache.hits", Kind::Int);
        let misses = h.probe("top.accel.trav.cache.misses", Kind::Int);
        let queue = h.probe("top.accel.dram.queue", Kind::Int);
        let rays = h.track("top.accel.rays");
        let observer = shared.observe.then(|| Observer::new(h));
        // The link's receive end: a delivered message enters the ray queue at the next cycle.
        {
            let (h2, link_in, rayq) = (h.clone(), link_in.clone(), rayq.clone());
            h.spawn_daemon("top.accel.trav.rx", async move {
                loop {
                    let m = link_in.read().await;
                    let at = m.delivered.as_ps().div_ceil(period_ps) * period_ps;
                    let now = h2.now().as_ps();
                    if at > now {
                        h2.wait(SimTime::from_ps(at - now)).await;
                    }
                    rayq.write(m).await;
                }
            });
        }
        for k in 0..slots {
            let name = format!("top.accel.trav.slot{k}");
            let probes = SlotProbes {
                state: state_probe(h, &name),
                stack: h.probe(&format!("{name}.stack"), Kind::Int),
            };
            let (h2, shared, rayq, answers) =
                (h.clone(), shared.clone(), rayq.clone(), answers.clone());
            let (hits, misses, queue, rays) =
                (hits.clone(), misses.clone(), queue.clone(), rays.clone());
            let observer = observer.clone();
            h.spawn_daemon(&name, async move {
                let mut work = RayWork::default();
                let until = |c: u64| {
                    let t = c * period_ps;
                    let now = h2.now().as_ps();
                    SimTime::from_ps(t.saturating_sub(now))
                };
                loop {
                    set_state(&probes.state, "idle");
                    let m = rayq.read().await;
                    let c0 = h2.now().as_ps().div_ceil(period_ps);
                    shared.counts.enter(c0);
                    if h2.is_recording() {
                        rays.begin(&format!("ray {}", m.seq), m.seq);
                    }
                    let best = shared.walk(&m.ray, m.shadow, &mut work);
                    let mut tests: &[(usize, u8)] = &work.tests;
                    for (&step, &depth) in work.steps.iter().zip(&work.depths) {
                        let c = h2.now().as_ps().div_ceil(period_ps);
                        let (done, obs) = {
                            let mut machine = shared.machine.borrow_mut();
                            machine.prune(c.saturating_sub(1));
                            let done = machine.step(step, k, &mut tests, c);
                            if hits.is_recording() {
                                hits.set(Value::Int(machine.cache.hits as i64));
                                misses.set(Value::Int(machine.cache.misses as i64));
                                let q = machine.dram.queue_at(c * period_ps);
                                queue.set(Value::Int(q as i64));
                            }
                            (done, machine.take_obs())
                        };
                        if let Some(o) = observer.as_ref().filter(|_| h2.is_recording()) {
                            o.accept(h2.now().as_ps(), obs);
                        }
                        if probes.state.is_recording() {
                            set_state(&probes.state, state_of(step));
                            probes.stack.set(Value::Int(i64::from(depth)));
                            if let Some(o) = &observer {
                                o.step(step);
                            }
                        }
                        let dt = until(done);
                        if dt > SimTime::ZERO {
                            h2.wait(dt).await;
                        }
                    }
                    let c = h2.now().as_ps().div_ceil(period_ps);
                    shared.counts.leave(c);
                    if h2.is_recording() {
                        rays.end(m.seq);
                    }
                    let (_, delivered) =
                        shared.link.up.send(h2.now(), shared.link.sizes.result_bits);
                    answers.write((m.seq, m.index, best, delivered)).await;
                    // The slot takes its next ray the cycle after.
                    h2.wait(SimTime::from_ps(period_ps)).await;
                }
            });
        }
        TravAt {
            h: h.clone(),
            link_in,
            answers,
            credits,
            traced: Rc::new(std::cell::Cell::new(0)),
        }
    }

    /// The host's processes for one batch: `top.host.send` (a ray per window credit, the
    /// host's time per ray, the link's serialisation) and `top.host.recv` (each answer at its
    /// delivery, a credit back).
    pub fn spawn_batch(
        &self,
        shared: &Rc<Shared>,
        b: TravBatch,
        results: Rc<RefCell<Vec<Option<BestHit>>>>,
    ) {
        let n = b.rays.len();
        let base = b.base_seq;
        let trace = b.trace.clone();
        {
            let (h2, shared, link_in, credits) = (
                self.h.clone(),
                shared.clone(),
                self.link_in.clone(),
                self.credits.clone(),
            );
            self.h.spawn("top.host.send", async move {
                for (i, ray) in b.rays.into_iter().enumerate() {
                    credits.write(()).await;
                    if b.trace.as_ref().is_some_and(|r| r.start == base + i as u64) {
                        h2.set_recording(true);
                    }
                    if b.host_per_ray > SimTime::ZERO {
                        h2.wait(b.host_per_ray).await;
                    }
                    let shadow = b.shadow.as_ref().map(|s| s[i]);
                    let bits = if shadow.is_some() {
                        shared.shadow_ray_bits
                    } else {
                        shared.link.sizes.ray_bits
                    };
                    let (sent, delivered) = shared.link.down.send(h2.now(), bits);
                    link_in
                        .write(RayMsg {
                            seq: base + i as u64,
                            index: i,
                            ray,
                            shadow,
                            delivered,
                        })
                        .await;
                    let now = h2.now();
                    if sent > now {
                        h2.wait(sent - now).await;
                    }
                }
            });
        }
        let (h2, answers, credits) = (self.h.clone(), self.answers.clone(), self.credits.clone());
        let traced = self.traced.clone();
        self.h.spawn("top.host.recv", async move {
            for _ in 0..n {
                let (seq, i, best, delivered) = answers.read().await;
                // Recording stops when the window's last ray is answered (answers come back
                // out of order: counted).
                if let Some(r) = trace.as_ref().filter(|r| r.contains(&seq)) {
                    traced.set(traced.get() + 1);
                    if traced.get() == r.end - r.start {
                        h2.set_recording(false);
                    }
                }
                let now = h2.now();
                if delivered > now {
                    h2.wait(delivered - now).await;
                }
                if let Some(slot) = results.borrow_mut().get_mut(i) {
                    *slot = best;
                }
                credits.read().await;
            }
        });
    }
}

/// A step's name on the slot's `.state` probe.
fn state_of(step: Step) -> &'static str {
    match step {
        Step::Setup { .. } => "setup",
        Step::Unbounded { .. } => "planes",
        Step::Root | Step::Children { .. } => "node",
        Step::Leaf { .. } => "leaf",
        Step::Spill { .. } => "spill",
        Step::Pop { refill: true, .. } => "refill",
        Step::Pop { refill: false, .. } => "pop",
    }
}
