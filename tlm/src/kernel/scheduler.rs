//! [`Sched`]: the hot scheduler state (process flags, run lists, delta and timed
//! notifications) and event state, with the trigger rule.

use std::cell::RefCell;

use super::batch::{Batch, EVENT_MARK};
use super::process::{EventId, Meta, ProcId, NO_PROC};
use super::time_queue::TimeQueue;
use crate::time::SimTime;

#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pending {
    None,
    Delta,
    Timed(SimTime),
}

pub(crate) struct EventData {
    /// Processes waiting on the event (dynamic sensitivity), each with the wait generation
    /// it registered with (see [`Meta::gen`]).
    pub(crate) waiters: Vec<(ProcId, u32)>,
    /// Methods statically sensitive to the event, in creation order.
    pub(crate) methods: Vec<ProcId>,
    pub(crate) pending: Pending,
    pub(crate) token: u32,
    /// One more than the delta count at the last trigger (0: never triggered).
    pub(crate) stamp: u64,
}

/// Hot scheduler state, behind one `RefCell` so that each kernel operation borrows once.
#[derive(Default)]
pub(crate) struct Sched {
    pub(crate) meta: Vec<Meta>,
    /// Processes made runnable for the current (or, outside a run, the first) evaluation
    /// phase and not yet taken by the scheduler loop, in order. During a run the loop owns
    /// the list it is working through and takes this one when it is done with it, so that
    /// running the next process needs no borrow.
    pub(crate) runnable: Vec<ProcId>,
    /// Notifications for the next delta cycle.
    pub(crate) next: Batch,
    pub(crate) timed: TimeQueue,
}

impl Sched {
    /// Trigger event `id` (its data `ev`) in delta cycle `delta`: methods statically
    /// sensitive to it become runnable first (unless a `next_trigger` overrides their static
    /// sensitivity), then its current waiters, in the order they started waiting.
    /// The running process (`current`, [`NO_PROC`] between phases) is never made runnable
    /// by its own immediate notification.
    #[inline]
    pub(crate) fn trigger(&mut self, id: EventId, ev: &mut EventData, delta: u64, current: ProcId) {
        ev.stamp = delta + 1;
        for &m in &ev.methods {
            let meta = &mut self.meta[m as usize];
            if !meta.scheduled && !meta.dynamic && m != current {
                meta.scheduled = true;
                self.runnable.push(m);
            }
        }
        for &(p, gen) in &ev.waiters {
            let meta = &mut self.meta[p as usize];
            if meta.gen != gen || meta.done || p == current {
                continue;
            }
            if meta.and_left > 1 && id != meta.timeout {
                // An and-list with other events still to trigger (this entry is consumed).
                meta.and_left -= 1;
                continue;
            }
            meta.and_left = 0;
            meta.timed_out = id == meta.timeout && meta.events_and_timeout;
            meta.gen = gen.wrapping_add(1);
            meta.woke = id;
            if meta.method {
                meta.dynamic = false;
                if meta.scheduled {
                    continue;
                }
                meta.scheduled = true;
            }
            self.runnable.push(p);
        }
        ev.waiters.clear();
    }

    /// Make the processes of a batch with event notifications runnable, in notification order
    /// (after those already in `runnable`); leaves the batch empty.
    #[inline(never)]
    pub(crate) fn merge_batch(
        &mut self,
        batch: &mut Batch,
        events: &RefCell<Vec<EventData>>,
        delta: u64,
    ) {
        let mut evs = events.borrow_mut();
        let mut words = batch.words.drain(..);
        while let Some(w) = words.next() {
            if w & EVENT_MARK == 0 {
                self.runnable.push(w);
                continue;
            }
            let token = words.next().expect("event marker is followed by its token");
            let id = w & !EVENT_MARK;
            let ev = &mut evs[id as usize];
            if ev.token == token && ev.pending != Pending::None {
                ev.pending = Pending::None;
                self.trigger(id, ev, delta, NO_PROC);
            }
        }
        batch.has_events = false;
    }

    /// With method processes: fill `cur` with the next pass of the evaluation phase, the
    /// runnable methods if `methods_next` (else the runnable threads), taken from
    /// `runnable` in order; if there are none, the other kind. Returns whether `cur` got
    /// any.
    pub(crate) fn next_pass(&mut self, cur: &mut Vec<ProcId>, methods_next: &mut bool) -> bool {
        for _ in 0..2 {
            let want_method = *methods_next;
            *methods_next = !want_method;
            cur.clear();
            let Sched { meta, runnable, .. } = self;
            runnable.retain(|&p| {
                if meta[p as usize].method == want_method {
                    cur.push(p);
                    false
                } else {
                    true
                }
            });
            if !cur.is_empty() {
                return true;
            }
        }
        false
    }

    /// Start the next evaluation phase from `batch` (emptied): its processes go to `cur`
    /// (exhausted), by a swap when the batch has no event notification.
    #[inline(always)]
    pub(crate) fn start_batch(
        &mut self,
        cur: &mut Vec<ProcId>,
        batch: &mut Batch,
        events: &RefCell<Vec<EventData>>,
        delta: u64,
    ) {
        if batch.has_events {
            self.merge_batch(batch, events, delta);
            std::mem::swap(cur, &mut self.runnable);
            self.runnable.clear();
        } else {
            std::mem::swap(cur, &mut batch.words);
            batch.words.clear();
        }
    }
}
