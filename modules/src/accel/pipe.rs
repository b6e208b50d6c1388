//! The one timing rule of `IntersectTest`, used by the `At` processes and the `Lt` schedule
//! alike: the unit modules' reservation tables (issue slots, busy flag, operation counts),
//! the time a stage takes ([`stage_times`]), when a stage takes its next test
//! ([`next_free`]), from which stage a test leaves ([`leaves_after`]), and the issue and
//! collect constants.
//!
//! # Arbitration
//! A unit grants issue slots in the order requests reach its reservation table; a request
//! takes the first free slots at or after the cycle it asks for (so a request reserved ahead
//! never blocks an earlier one that fits before it). `At` makes requests in simulated-time
//! order, same-cycle requests on a shared unit oldest test first
//! ([`crate::accel::at::arbiter`], whatever order the kernel runs the stages in); `Lt` makes
//! them test by test, oldest test first. Where a younger test's earlier request and an older
//! test's later one overlap on a shared unit (robust's stage 3 reserves its second step
//! ahead), `At` serves the earlier request, `Lt` the older test: the one difference of
//! semantics between them (measured in the crate docs, pinned by a property test).

use std::cell::{Cell, RefCell};

use tlm::trace::{Kind, Probe, Value};
use tlm::SimHandle;

use super::microarch::{OpT, StageT};

/// Depth of the link's receive FIFOs into the accelerator (`top.accel.rx`, `.loader.rx`).
pub(crate) const RX_DEPTH: usize = 4;
/// Depth of the host's receive FIFO (`top.host.rx`).
pub(crate) const HOST_RX_DEPTH: usize = 64;
/// Depth of the pipeline's input FIFO (`top.accel.pipe.in`).
pub(crate) const PIPE_IN_DEPTH: usize = 2;

/// The ray register: a ray delivered at cycle `a` issues its first test at `a + 1`.
pub(crate) const RAY_REGISTER_CYCLES: u64 = 1;
/// The collector takes one result per cycle.
pub(crate) const COLLECT_CYCLES: u64 = 1;
/// The compare register: a ray's answer leaves one cycle after its last result is taken.
pub(crate) const ANSWER_CYCLES: u64 = 1;

/// State of one unit module (`DotProduct`, `Divider`, `Sqrt`, multiplier): it accepts an
/// operation at `next_free` at the earliest (its initiation interval after the last one).
pub(crate) struct UnitState {
    slots: RefCell<Reservations>,
    inflight: Cell<u32>,
    ops: Cell<u64>,
    wait_cycles: Cell<u64>,
    busy: Option<Probe>,
}

/// All unit modules of an elaboration.
pub(crate) struct Units {
    u: Vec<UnitState>,
    /// Fault injection: (unit, operations it completes before it hangs).
    stuck: Option<(u8, u64)>,
    /// Requests come in time order (`At`): each forgets the slots before it. Otherwise
    /// (`Lt`) the caller prunes with [`Units::prune`] where no later request can reach.
    prune_on_request: bool,
}

/// Per-unit figures after a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct UnitCounts {
    pub ops: u64,
    pub wait_cycles: u64,
}

impl Units {
    /// `names` of the units; probes `<name>.busy` when `h` is given (`At`: requests in time
    /// order); without `h` (`Lt`) the caller prunes.
    pub fn new(names: &[String], h: Option<&SimHandle>, stuck: Option<(u8, u64)>) -> Units {
        Units {
            u: names
                .iter()
                .map(|n| UnitState {
                    slots: RefCell::new(Reservations::default()),
                    inflight: Cell::new(0),
                    ops: Cell::new(0),
                    wait_cycles: Cell::new(0),
                    busy: h.map(|h| h.probe(&format!("{n}.busy"), Kind::Bool)),
                })
                .collect(),
            stuck,
            prune_on_request: h.is_some(),
        }
    }

    /// Forget every slot that ends at or before `before`.
    pub fn prune(&self, before: u64) {
        for u in &self.u {
            u.slots.borrow_mut().prune(before);
        }
    }

    /// Every unit's slots and counts, times relative to `a` (slots are all after `a`).
    pub fn snapshot(&self, a: u64) -> Vec<(Vec<(u64, u64)>, UnitCounts)> {
        self.u
            .iter()
            .map(|u| {
                let slots = u
                    .slots
                    .borrow()
                    .0
                    .iter()
                    .map(|&(s, e)| (s - a, e - a))
                    .collect();
                let c = UnitCounts {
                    ops: u.ops.get(),
                    wait_cycles: u.wait_cycles.get(),
                };
                (slots, c)
            })
            .collect()
    }

    /// Replace the slots by `snap`'s shifted to `a`.
    pub fn restore_slots(&self, a: u64, snap: &[(Vec<(u64, u64)>, UnitCounts)]) {
        for (u, (slots, _)) in self.u.iter().zip(snap) {
            let mut r = u.slots.borrow_mut();
            r.0.clear();
            r.0.extend(slots.iter().map(|&(s, e)| (a + s, a + e)));
        }
    }

    pub fn counts(&self, i: usize) -> UnitCounts {
        let u = &self.u[i];
        UnitCounts {
            ops: u.ops.get(),
            wait_cycles: u.wait_cycles.get(),
        }
    }

    /// Run a stage's steps from cycle `entry`: each operation starts at the first cycle its
    /// unit can accept it (a shared unit's contention costs cycles here: the unit's issue
    /// slots are a reservation table, so a later step reserved ahead does not block an
    /// earlier request), steps in sequence, operations of a step in parallel. Marks the
    /// units in `used`. Returns the cycle the last result is ready, or `Err(unit)` if an
    /// injected fault hangs that unit.
    #[inline]
    pub fn run(&self, entry: u64, steps: &[Vec<OpT>], used: &mut u32) -> Result<u64, u8> {
        let mut t = entry;
        for step in steps {
            let mut end = t;
            for op in step {
                let u = &self.u[op.unit as usize];
                if let Some((su, after)) = self.stuck {
                    if su == op.unit && u.ops.get() >= after {
                        return Err(su);
                    }
                }
                let ii = u64::from(op.ii_cycles);
                let start = {
                    let mut r = u.slots.borrow_mut();
                    if self.prune_on_request {
                        r.prune(entry);
                    }
                    r.reserve(t, ii)
                };
                u.ops.set(u.ops.get() + 1);
                u.wait_cycles.set(u.wait_cycles.get() + (start - t));
                end = end.max(start + u64::from(op.latency_cycles));
                let bit = 1u32 << (op.unit & 31);
                if *used & bit == 0 {
                    *used |= bit;
                    u.inflight.set(u.inflight.get() + 1);
                    if let Some(p) = &u.busy {
                        if p.is_recording() {
                            p.set(Value::Bool(true));
                        }
                    }
                }
            }
            t = end;
        }
        Ok(t)
    }

    /// Mark the units in `mask` in `used` (in flight, busy) without reserving them: a
    /// request the arbiter grants later ([`crate::accel::at::arbiter`]).
    #[inline]
    pub fn mark(&self, mask: u32, used: &mut u32) {
        let mut m = mask & !*used;
        *used |= mask;
        while m != 0 {
            let u = &self.u[m.trailing_zeros() as usize];
            m &= m - 1;
            u.inflight.set(u.inflight.get() + 1);
            if let Some(p) = &u.busy {
                if p.is_recording() {
                    p.set(Value::Bool(true));
                }
            }
        }
    }

    /// The results of the units in `used` have been taken.
    #[inline]
    pub fn release(&self, used: u32) {
        let mut m = used;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let u = &self.u[i];
            let n = u.inflight.get().saturating_sub(1);
            u.inflight.set(n);
            if n == 0 {
                if let Some(p) = &u.busy {
                    if p.is_recording() {
                        p.set(Value::Bool(false));
                    }
                }
            }
        }
    }
}

/// The cycle a test's results leave a stage it entered at `entry` (stage index `s`, 0-based;
/// `miss_at` the stage that decided its miss, 0 for a hit): the stage's units run its steps
/// unless the test was decided at an earlier stage; at least the stage's base cycles. `Err`
/// names a unit hung by fault injection.
#[inline]
pub(crate) fn stage_times(
    units: &Units,
    st: &StageT,
    s: usize,
    miss_at: u8,
    entry: u64,
    used: &mut u32,
) -> Result<u64, u8> {
    let skip = miss_at != 0 && s + 1 > usize::from(miss_at);
    let ops_end = if skip {
        entry
    } else {
        units.run(entry, &st.steps, used)?
    };
    Ok(ops_end.max(entry + u64::from(st.base_cycles)))
}

/// A stage's least cycles: its steps in sequence (each its slowest operation), at least its
/// base cycles (what [`stage_times`] gives with no contention).
pub(crate) fn stage_cycles(st: &StageT) -> u64 {
    let ops: u64 = st
        .steps
        .iter()
        .map(|s| s.iter().map(|o| u64::from(o.latency_cycles)).max())
        .map(Option::unwrap_or_default)
        .sum();
    ops.max(u64::from(st.base_cycles))
}

/// When a stage that took a test at `entry`, done at `end`, can take the next one, and when
/// it goes on (hands the test on): a pipelined stage takes one per cycle and goes on at once;
/// otherwise it holds the test until its units finish.
#[inline]
pub(crate) fn next_free(pipelined: bool, entry: u64, end: u64) -> (u64, u64) {
    if pipelined {
        (entry + 1, entry)
    } else {
        (end, end)
    }
}

/// Whether a test decided at stage `miss_at` (0: a hit) leaves the pipeline after stage `s`
/// (0-based): from the stage that decided its miss, else after s5.
#[inline]
pub(crate) fn leaves_after(miss_at: u8, s: usize) -> bool {
    (miss_at != 0 && s + 1 == usize::from(miss_at)) || s == 4
}

/// The camera unit's rule (ray generation on the accelerator), `At` and `Lt` alike: a row
/// request delivered at cycle `a` is taken at `a + 1` ([`RAY_REGISTER_CYCLES`]); ray `k` of
/// the row starts at [`camera_start`] and runs its steps on the camera's own units (their
/// reservation tables, requests in start order); it is delivered to the issue logic when its
/// last step is done (the cycle returned).
#[inline]
pub(crate) fn camera_ray(units: &Units, steps: &[Vec<OpT>], start: u64) -> u64 {
    units.prune(start);
    let mut used = 0;
    // No fault is injected into the camera's units.
    let end = units.run(start, steps, &mut used).unwrap_or(start);
    units.release(used);
    end
}

/// When the camera starts a ray: not before the row request is taken (`taken`), a cycle after
/// the previous ray's start (`previous`, `None` for the first ray since elaboration), and not
/// before `slot`, the cycle the `top.accel.rx` slot it will write was freed (the read of the
/// message that FIFO's depth earlier).
#[inline]
pub(crate) fn camera_start(taken: u64, previous: Option<u64>, slot: u64) -> u64 {
    taken.max(previous.map_or(0, |p| p + 1)).max(slot)
}

/// A unit's reserved issue slots `[start, end)`, sorted and disjoint.
#[derive(Debug, Default, Clone)]
pub(crate) struct Reservations(pub Vec<(u64, u64)>);

impl Reservations {
    /// The first cycle at or after `t` with `ii` free cycles; reserves them. Touching
    /// reservations are kept as one interval (the free gaps, all a request can see, are the
    /// same), so a busy run is one entry however many operations filled it.
    #[inline]
    pub fn reserve(&mut self, t: u64, ii: u64) -> u64 {
        match self.0.last_mut() {
            None => {
                self.0.push((t, t + ii));
                return t;
            }
            Some(last) if last.1 <= t => {
                if last.1 == t {
                    last.1 = t + ii;
                } else {
                    self.0.push((t, t + ii));
                }
                return t;
            }
            Some(_) => {}
        }
        // Slots are sorted and disjoint, so their ends are sorted: skip those ending by `t`.
        let first = self.0.partition_point(|&(_, b)| b <= t);
        let mut s = t;
        let mut at = first;
        for &(a, b) in &self.0[first..] {
            if a >= s + ii {
                break;
            }
            s = b;
            at += 1;
        }
        let end = s + ii;
        let joins_prev = at > 0 && self.0[at - 1].1 == s;
        let joins_next = at < self.0.len() && self.0[at].0 == end;
        match (joins_prev, joins_next) {
            (true, true) => {
                self.0[at - 1].1 = self.0[at].1;
                self.0.remove(at);
            }
            (true, false) => self.0[at - 1].1 = end,
            (false, true) => self.0[at].0 = s,
            (false, false) => self.0.insert(at, (s, end)),
        }
        s
    }
    /// The cycle [`Reservations::reserve`] would give, without reserving it.
    #[inline]
    pub fn earliest(&self, t: u64, ii: u64) -> u64 {
        let first = self.0.partition_point(|&(_, b)| b <= t);
        let mut s = t;
        for &(a, b) in &self.0[first..] {
            if a >= s + ii {
                break;
            }
            s = b;
        }
        s
    }
    /// Forget slots that end at or before `before` (no request can reach them).
    #[inline]
    pub fn prune(&mut self, before: u64) {
        let n = self.0.partition_point(|&(_, b)| b <= before);
        if n > 0 {
            self.0.drain(..n);
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    use super::Reservations;

    /// The reservation table against a cycle-by-cycle occupancy map: the same first fit for
    /// random requests (seeded), whatever the order they come in.
    #[test]
    fn reservations_match_an_occupancy_map() {
        for seed in 0..20u64 {
            let mut rng = Pcg64::seed_from_u64(seed);
            let mut table = Reservations::default();
            let mut busy = vec![false; 16_384];
            for i in 0..300 {
                let t = rng.random_range(0..1500u64);
                let ii = rng.random_range(1..40u64);
                let want = (t..)
                    .find(|&s| (s..s + ii).all(|c| !busy[c as usize]))
                    .unwrap();
                for c in want..want + ii {
                    busy[c as usize] = true;
                }
                assert_eq!(table.earliest(t, ii), want, "seed {seed}, request {i}");
                assert_eq!(table.reserve(t, ii), want, "seed {seed}, request {i}");
                assert!(
                    table.0.windows(2).all(|w| w[0].1 < w[1].0),
                    "seed {seed}: sorted, disjoint, touching ones joined: {:?}",
                    table.0
                );
            }
        }
    }
}
