//! The traversal unit's protocol checks and coverage, as monitors on its trace with the
//! observation ports on (`AccelConfig::observe`): every ray answered once, the per-ray stack
//! within the design's depth with every spilled entry written to memory and read back from
//! where it was written, node-cache lines filled before their data is used and never served
//! once evicted, every memory request answered, no FIFO above its depth, nothing in flight at
//! the end.
//!
//! What they watch: `top.accel.rays` (a ray's slice: taken by a slot, answered), each slot's
//! `.state` (`setup`, `planes`, `node`, `leaf`, `spill`, `pop`, `refill`, `idle`) and
//! `.stack` (entries on chip and spilled), `top.accel.dram` (a slice per memory request:
//! `read line L`, `read records A+N`, `write stack slot K entry E`, `read stack slot K entry
//! E`), the node cache's `hit`, `use`, `fill` and `evict` probes (a line number each), the
//! boxes each node step hit (`top.accel.trav.boxes`), each leaf's size
//! (`top.accel.trav.leaf`) and every FIFO of the elaboration. The stack depth and slot count
//! come from the design (`Elaboration::traversal`), never from the run.

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::rc::Rc;

use modules::accel::Elaboration;
use tlm::trace::Value;
use tlm::SimTime;

use super::checks::Violation;
use super::coverage::Coverage;
use super::monitor::{Monitors, What};
use crate::testbench::RAY_TRACK;

/// The memory's slice track.
pub const DRAM_TRACK: &str = "top.accel.dram";

/// One ray slot as the checks follow it.
#[derive(Default)]
struct Slot {
    /// The ray it walks.
    ray: Option<u64>,
    /// Entries in memory, by the states (`spill` adds one, `refill` takes one).
    spilled: i64,
    /// Entries written to the slot's area and not read back.
    in_memory: BTreeSet<u64>,
    spills: u64,
    refills: u64,
    writes: u64,
    reads: u64,
    last: String,
    node_steps: u64,
    leaf_steps: u64,
}

/// A line of the node cache as the checks model it.
#[derive(Default)]
struct Line {
    present: bool,
    epoch: u64,
    /// Requests (epochs) whose data has not arrived.
    unfilled: VecDeque<u64>,
    /// Hits waiting for their use: the epoch whose data they need.
    hits: VecDeque<u64>,
}

#[derive(Default)]
struct State {
    stack_depth: i64,
    occupancy: BTreeMap<String, i64>,
    expected: BTreeSet<u64>,
    entered: BTreeSet<u64>,
    answered: u64,
    /// The ray whose slice began last: the next slot to enter `setup` takes it.
    taking: Option<u64>,
    slots: BTreeMap<u64, Slot>,
    dram: BTreeMap<u64, (SimTime, String)>,
    lines: BTreeMap<u64, Line>,
    fills: BTreeMap<(u64, u64), SimTime>,
    /// Uses to check at the end: line, epoch, time.
    uses: Vec<(u64, u64, SimTime)>,
    violations: Vec<Violation>,
}

impl State {
    fn fail(&mut self, check: &'static str, ray: Option<u64>, detail: String) {
        self.violations.push(Violation { check, ray, detail });
    }
}

/// The slot number of a `top.accel.trav.slotK.<probe>` name.
fn slot_of(name: &str) -> Option<u64> {
    name.strip_prefix("top.accel.trav.slot")?
        .split('.')
        .next()?
        .parse()
        .ok()
}

/// `write stack slot K entry E` / `read stack slot K entry E`: (write, K, E).
fn stack_request(what: &str) -> Option<(bool, u64, u64)> {
    let (write, rest) = if let Some(r) = what.strip_prefix("write stack slot ") {
        (true, r)
    } else {
        (false, what.strip_prefix("read stack slot ")?)
    };
    let (k, e) = rest.split_once(" entry ")?;
    Some((write, k.parse().ok()?, e.parse().ok()?))
}

fn int(o: &What<'_>) -> Option<i64> {
    match o {
        What::Value(Value::Int(v)) => Some(*v),
        _ => None,
    }
}

/// The traversal unit's checks of one elaboration, with its coverage.
#[derive(Clone)]
pub struct TraversalChecks(Rc<RefCell<State>>);

/// The coverage bins the traversal monitors hit, with what they count.
pub const TRAVERSAL_BINS: &[(&str, &str)] = &[
    ("trav.cache.hit", "a node-cache lookup hit"),
    ("trav.cache.miss", "a node-cache line read from memory"),
    (
        "trav.cache.pending_hit",
        "a hit on a line whose memory read is still in flight",
    ),
    ("trav.cache.evict", "a line evicted to make room"),
    (
        "trav.stack.full",
        "a ray's on-chip stack at the design's depth",
    ),
    ("trav.stack.spill", "a stack entry spilled to memory"),
    ("trav.stack.refill", "a spilled stack entry read back"),
    ("trav.children.both", "both children's boxes hit"),
    ("trav.children.one", "one child's box hit"),
    (
        "trav.children.none",
        "neither child's box hit: an empty subtree for the ray",
    ),
    (
        "trav.pop.dropped",
        "a popped entry beyond the nearest hit so far: dropped",
    ),
    ("trav.root.miss", "a ray missed the root's box"),
    (
        "trav.tree.empty",
        "a scene without bounded objects: no tree",
    ),
    ("trav.leaf.size1", "a leaf of 1 object"),
    ("trav.leaf.size2", "a leaf of 2 objects"),
    ("trav.leaf.size3", "a leaf of 3 objects"),
    ("trav.leaf.size4", "a leaf of 4 objects"),
    (
        "trav.dram.queued",
        "a memory request made while another was in flight",
    ),
];

impl TraversalChecks {
    /// Attach the checks and the coverage monitors for `elab` to `m`.
    pub fn attach(
        m: &mut Monitors,
        elab: &Elaboration,
        cov: &Rc<RefCell<Coverage>>,
    ) -> TraversalChecks {
        let info = elab.traversal.as_ref();
        let st = State {
            stack_depth: info.map_or(0, |t| t.spec.stack_depth as i64),
            ..State::default()
        };
        {
            let mut c = cov.borrow_mut();
            for (bin, what) in TRAVERSAL_BINS {
                c.declare(bin, what);
            }
        }
        let checks = TraversalChecks(Rc::new(RefCell::new(st)));
        for (name, depth) in elab.fifos.clone() {
            let s = checks.0.clone();
            m.on(&name, move |o| {
                let Some(v) = int(&o.what) else { return };
                let mut s = s.borrow_mut();
                s.occupancy.insert(o.name.to_string(), v);
                if v > depth as i64 {
                    s.fail(
                        "fifo-depth",
                        None,
                        format!("{} holds {v} at {}, its depth is {depth}", o.name, o.time),
                    );
                }
            });
        }
        let s = checks.0.clone();
        m.on(RAY_TRACK, move |o| {
            let mut s = s.borrow_mut();
            match o.what {
                What::Begin { id, .. } => {
                    if !s.expected.contains(&id) {
                        s.fail("answer-once", Some(id), "taken but never sent".into());
                    } else if !s.entered.insert(id) {
                        s.fail("answer-once", Some(id), "taken twice".into());
                    }
                    s.taking = Some(id);
                }
                What::End { id } => {
                    if !s.entered.remove(&id) {
                        s.fail("answer-once", Some(id), "answered without a slot".into());
                    } else if !s.expected.remove(&id) {
                        s.fail("answer-once", Some(id), "answered twice".into());
                    } else {
                        s.answered += 1;
                    }
                }
                What::Value(_) => {}
            }
        });
        let (s, cv) = (checks.0.clone(), cov.clone());
        m.on("top.accel.trav.slot*", move |o| {
            let Some(k) = slot_of(o.name) else { return };
            let mut s = s.borrow_mut();
            let depth = s.stack_depth;
            if o.name.ends_with(".stack") {
                let Some(v) = int(&o.what) else { return };
                let slot = s.slots.entry(k).or_default();
                let on_chip = v - slot.spilled;
                let ray = slot.ray;
                // A node step's push onto a full stack is followed by its spill (the next
                // step): the check waits for it.
                if on_chip > depth && slot.last != "node" {
                    s.fail(
                        "stack-depth",
                        ray,
                        format!(
                            "slot {k} holds {on_chip} stack entries on chip at {}, the design's \
                             depth is {depth}",
                            o.time
                        ),
                    );
                }
                if on_chip == depth && depth > 0 {
                    cv.borrow_mut().hit("trav.stack.full", 1);
                }
                return;
            }
            let What::Value(Value::Str(state)) = o.what else {
                return;
            };
            let state = state.as_str();
            if state == "setup" {
                let ray = s.taking.take();
                let slot = s.slots.entry(k).or_default();
                *slot = Slot {
                    ray,
                    ..Slot::default()
                };
            }
            let slot = s.slots.entry(k).or_default();
            let ray = slot.ray;
            let popped = matches!(slot.last.as_str(), "pop" | "refill");
            if popped && matches!(state, "pop" | "refill" | "idle" | "planes") {
                cv.borrow_mut().hit("trav.pop.dropped", 1);
            }
            let mut fail: Option<(&'static str, String)> = None;
            match state {
                "node" => slot.node_steps += 1,
                "leaf" => slot.leaf_steps += 1,
                "spill" => {
                    slot.spills += 1;
                    slot.spilled += 1;
                    cv.borrow_mut().hit("trav.stack.spill", 1);
                }
                "refill" => {
                    slot.refills += 1;
                    slot.spilled -= 1;
                    cv.borrow_mut().hit("trav.stack.refill", 1);
                    if slot.spilled < 0 {
                        fail = Some((
                            "stack-spill",
                            format!("slot {k} read back a stack entry it never spilled"),
                        ));
                    }
                }
                "idle" => {
                    if slot.ray.is_some() {
                        if slot.writes != slot.spills {
                            fail = Some((
                                "stack-spill",
                                format!(
                                    "slot {k} spilled {} stack entries and wrote {} to memory",
                                    slot.spills, slot.writes
                                ),
                            ));
                        } else if slot.reads != slot.refills {
                            fail = Some((
                                "stack-spill",
                                format!(
                                    "slot {k} refilled {} stack entries and read {} from memory",
                                    slot.refills, slot.reads
                                ),
                            ));
                        }
                        if slot.node_steps == 0 {
                            cv.borrow_mut().hit("trav.tree.empty", 1);
                        }
                        if slot.node_steps == 1 && slot.leaf_steps == 0 {
                            cv.borrow_mut().hit("trav.root.miss", 1);
                        }
                    }
                    slot.ray = None;
                }
                _ => {}
            }
            slot.last = state.to_string();
            if let Some((check, d)) = fail {
                s.fail(check, ray, d);
            }
        });
        let cv = cov.clone();
        m.on("top.accel.trav.boxes", move |o| {
            let bin = match int(&o.what) {
                Some(2) => "trav.children.both",
                Some(1) => "trav.children.one",
                _ => "trav.children.none",
            };
            cv.borrow_mut().hit(bin, 1);
        });
        let cv = cov.clone();
        m.on("top.accel.trav.leaf", move |o| {
            if let Some(n) = int(&o.what) {
                cv.borrow_mut().hit(&format!("trav.leaf.size{n}"), 1);
            }
        });
        let (s, cv) = (checks.0.clone(), cov.clone());
        m.on(DRAM_TRACK, move |o| {
            let mut s = s.borrow_mut();
            match o.what {
                What::Begin { name, id } => {
                    if !s.dram.is_empty() {
                        cv.borrow_mut().hit("trav.dram.queued", 1);
                    }
                    s.dram.insert(id, (o.time, name.to_string()));
                    if let Some(line) = name.strip_prefix("read line ") {
                        let Ok(line) = line.parse::<u64>() else {
                            return;
                        };
                        cv.borrow_mut().hit("trav.cache.miss", 1);
                        let l = s.lines.entry(line).or_default();
                        let again = l.present;
                        l.present = true;
                        l.epoch += 1;
                        let e = l.epoch;
                        l.unfilled.push_back(e);
                        if again {
                            s.fail(
                                "cache-fill",
                                None,
                                format!(
                                    "line {line} read from memory at {} while it is in the cache",
                                    o.time
                                ),
                            );
                        }
                    } else if let Some((write, k, e)) = stack_request(name) {
                        let slot = s.slots.entry(k).or_default();
                        let ray = slot.ray;
                        let bad = if write {
                            slot.writes += 1;
                            (!slot.in_memory.insert(e))
                                .then(|| format!("slot {k} overwrote stack entry {e} unread"))
                        } else {
                            slot.reads += 1;
                            let newest = slot.in_memory.last().copied();
                            if newest == Some(e) {
                                slot.in_memory.remove(&e);
                                None
                            } else {
                                Some(format!(
                                    "slot {k} read back stack entry {e}; its newest entry in \
                                     memory is {newest:?}"
                                ))
                            }
                        };
                        if let Some(d) = bad {
                            s.fail("stack-spill", ray, d);
                        }
                    }
                }
                What::End { id } => {
                    if s.dram.remove(&id).is_none() {
                        s.fail(
                            "dram-answer",
                            None,
                            format!("memory request {id} answered twice or never made"),
                        );
                    }
                }
                What::Value(_) => {}
            }
        });
        let (s, cv) = (checks.0.clone(), cov.clone());
        m.on("top.accel.trav.cache.*", move |o| {
            let Some(line) = int(&o.what).map(|v| v as u64) else {
                return;
            };
            let mut s = s.borrow_mut();
            let l = s.lines.entry(line).or_default();
            let bad = match o.name.rsplit('.').next() {
                Some("hit") => {
                    cv.borrow_mut().hit("trav.cache.hit", 1);
                    if !l.unfilled.is_empty() {
                        cv.borrow_mut().hit("trav.cache.pending_hit", 1);
                    }
                    let e = l.epoch;
                    l.hits.push_back(e);
                    (!l.present)
                        .then(|| format!("a hit on line {line} at {}, not in the cache", o.time))
                }
                Some("use") => match l.hits.pop_front() {
                    Some(e) => {
                        s.uses.push((line, e, o.time));
                        None
                    }
                    None => Some(format!("line {line} used at {} without a lookup", o.time)),
                },
                Some("fill") => match l.unfilled.pop_front() {
                    Some(e) => {
                        s.fills.insert((line, e), o.time);
                        None
                    }
                    None => Some(format!("line {line} filled at {} unrequested", o.time)),
                },
                Some("evict") => {
                    cv.borrow_mut().hit("trav.cache.evict", 1);
                    let was = l.present;
                    l.present = false;
                    (!was).then(|| format!("line {line} evicted at {}, not in the cache", o.time))
                }
                _ => None,
            };
            if let Some(d) = bad {
                s.fail("cache-fill", None, d);
            }
        });
        checks
    }

    /// A scene was loaded: the node cache starts empty with its image.
    pub fn scene(&self) {
        let mut s = self.0.borrow_mut();
        s.lines.clear();
        s.fills.clear();
    }

    /// Ray `seq` was sent.
    pub fn expect(&self, seq: u64) {
        self.0.borrow_mut().expected.insert(seq);
    }

    /// Rays answered so far.
    pub fn answered(&self) -> u64 {
        self.0.borrow().answered
    }

    /// At the end of a run (every record dispatched): every ray answered, every memory
    /// request answered, every FIFO empty, every hit's data in the cache by its use.
    pub fn finish(&self) {
        let mut s = self.0.borrow_mut();
        if let Some(&seq) = s.expected.iter().next() {
            let n = s.expected.len();
            s.fail(
                "in-flight",
                Some(seq),
                format!("{n} rays sent but never answered"),
            );
        }
        if let Some((&id, (t, what))) = s.dram.iter().next() {
            let d = format!("memory request {id} ({what}, made at {t}) never answered");
            s.fail("dram-answer", None, d);
        }
        let left: Vec<String> = s
            .occupancy
            .iter()
            .filter(|(_, &v)| v != 0)
            .map(|(n, v)| format!("{n} holds {v}"))
            .collect();
        if !left.is_empty() {
            s.fail("in-flight", None, format!("at the end {}", left.join(", ")));
        }
        let uses = std::mem::take(&mut s.uses);
        for (line, e, t) in uses {
            let bad = match s.fills.get(&(line, e)) {
                Some(&f) if f <= t => None,
                Some(&f) => Some(format!(
                    "line {line} served at {t}, its data arrived from memory at {f}"
                )),
                None => Some(format!("line {line} served at {t}, its data never arrived")),
            };
            if let Some(d) = bad {
                s.fail("cache-fill", None, d);
            }
        }
    }

    /// Every violation so far, in the order seen.
    pub fn violations(&self) -> Vec<Violation> {
        self.0.borrow().violations.clone()
    }
}
