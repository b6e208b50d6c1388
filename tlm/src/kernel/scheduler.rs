//! [`Sched`]: the hot scheduler state (process flags, run lists, delta and timed
//! notifications) and event state, with the trigger rule.

use std::cell::RefCell;

use super::batch::{Batch, EVENT_MARK, FILL};
use super::process::{EventId, Meta, ProcId, NO_GROUP, NO_PROC, SCHEDULED};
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
    /// Methods statically sensitive to the event, in registration order; the first
    /// [`EventData::grouped`] form the event's method group.
    pub(crate) methods: Vec<ProcId>,
    /// The event's method group ([`NO_GROUP`] if none).
    pub(crate) group: u32,
    /// How many of `methods` (the first) are in the group.
    pub(crate) grouped: u32,
    /// Threads statically sensitive to the event, in registration order.
    pub(crate) threads: Vec<ProcId>,
    pub(crate) pending: Pending,
    pub(crate) token: u32,
    /// With a delta notification pending: the index of its first word in `Sched::next`.
    pub(crate) delta_at: u32,
    /// One more than the delta count at the last trigger (0: never triggered).
    pub(crate) stamp: u64,
}

/// A method group: the methods statically sensitive to one event and to nothing else (the
/// first of [`EventData::methods`], made so at their creation). While none of them is
/// scheduled, waits on a `next_trigger` or is disabled (`clean`), the event's trigger makes
/// them all runnable by one block marker ([`BLOCK_MARK`] with the group's index) in the run
/// list: the scheduler loop runs the members from the last registered to the first, as the
/// trigger would have queued them, and sets no flag for them (`pending` stands for their
/// `SCHEDULED` flags until the block ran). Anything that needs the members one by one (a
/// process-control request, the activation limit, the end of a run) first expands the
/// block into its members ([`Sched::expand_block`]).
pub(crate) struct Group {
    /// The event whose `methods` hold the members.
    pub(crate) event: EventId,
    /// No member had a flag set since this was last checked.
    pub(crate) clean: bool,
    /// A block marker of the group is in a run list, or its block is running: the members
    /// that have not run in it are scheduled.
    pub(crate) pending: bool,
}

/// The high bit of a run list entry that stands for a method group's block.
pub(crate) const BLOCK_MARK: u32 = EVENT_MARK;

/// Hot scheduler state, behind one `RefCell` so that each kernel operation borrows once.
#[derive(Default)]
pub(crate) struct Sched {
    pub(crate) meta: Vec<Meta>,
    /// Method processes made runnable for the current (or the first) evaluation phase and
    /// not yet taken by the scheduler loop, in order (they run in passes before the
    /// threads).
    pub(crate) runnable_methods: Vec<ProcId>,
    /// Thread processes made runnable for the current (or, outside a run, the first) evaluation
    /// phase and not yet taken by the scheduler loop, in order. During a run the loop owns
    /// the list it is working through and takes this one when it is done with it, so that
    /// running the next process needs no borrow.
    pub(crate) runnable: Vec<ProcId>,
    /// Notifications for the next delta cycle.
    pub(crate) next: Batch,
    pub(crate) timed: TimeQueue,
    /// A method that notified an event it is statically sensitive to, immediately (to
    /// report).
    pub(crate) self_notified: Option<ProcId>,
    /// Scratch list of [`Sched::wake_waiters`].
    pub(crate) scratch: Vec<(ProcId, u32)>,
    /// Wake-ups that the update phase makes (FIFO peers woken by this phase's reads and
    /// writes), in the order they were made.
    pub(crate) update_wakes: Vec<ProcId>,
    /// The order key of each of `update_wakes`: the update request stamp of its channel in
    /// the high bits ([`UPDATE_KEY_SHIFT`]), its place among the channel's own
    /// notifications below.
    pub(crate) update_keys: Vec<u64>,
    /// Whether `update_keys` is out of order.
    pub(crate) update_wakes_unsorted: bool,
    /// Method groups by index.
    pub(crate) groups: Vec<Group>,
    /// How many groups are pending.
    pub(crate) pending_blocks: u32,
}

/// What a trigger does with one waiter entry ([`Sched::sort_waiter`]).
enum Waiter {
    /// Kept for a later trigger (the running process, or a disabled one).
    Kept,
    /// Dropped: stale, or a disabled process's time-out.
    Gone,
    /// Woken (and consumed).
    Live,
}

/// The update request stamp's shift in an [`Sched::update_keys`] key.
pub(crate) const UPDATE_KEY_SHIFT: u32 = 24;

impl Sched {
    /// Trigger event `id` (its data `ev`) in delta cycle `delta`, in the reference kernel's
    /// order: methods statically sensitive to it (latest registered first; unless a
    /// `next_trigger` overrides their static sensitivity), methods waiting on it, threads
    /// statically sensitive to it and waiting on their static sensitivity (latest
    /// registered first), threads waiting on it. Waiters of one kind are taken as the
    /// reference's swap-removal visits them: the first, then the others from the last.
    /// The running process (`current`, [`NO_PROC`] between phases) is never made runnable
    /// by its own immediate notification (its entries stay).
    #[inline]
    pub(crate) fn trigger(&mut self, id: EventId, ev: &mut EventData, delta: u64, current: ProcId) {
        ev.stamp = delta + 1;
        if !ev.methods.is_empty() {
            let (block, rest) = ev.methods.split_at(ev.grouped as usize);
            if !rest.is_empty() {
                self.trigger_methods(rest, current);
            }
            if !block.is_empty() {
                self.trigger_group(ev.group, block, current);
            }
        }
        if ev.threads.is_empty() {
            match ev.waiters.len() {
                0 => return,
                1 => return self.wake_only_waiter(id, ev, current),
                _ => {}
            }
        }
        let mut waiters = std::mem::take(&mut ev.waiters);
        self.wake_waiters(id, &waiters, true, current, &mut ev.waiters);
        for &t in ev.threads.iter().rev() {
            let meta = &mut self.meta[t as usize];
            if meta.static_waiting && !meta.done && !meta.disabled() && t != current {
                meta.static_waiting = false;
                meta.gen = meta.gen.wrapping_add(1);
                meta.woke = id;
                meta.timed_out = false;
                self.runnable.push(t);
            }
        }
        self.wake_waiters(id, &waiters, false, current, &mut ev.waiters);
        waiters.clear();
        if ev.waiters.is_empty() {
            // Keep the allocation.
            ev.waiters = waiters;
        }
    }

    /// Make the methods statically sensitive to a triggering event runnable (`methods` in
    /// registration order, taken from the last), unless scheduled already, waiting on a
    /// `next_trigger` or disabled.
    #[inline]
    fn trigger_methods(&mut self, methods: &[ProcId], current: ProcId) {
        self.runnable_methods.reserve(methods.len());
        for &m in methods.iter().rev() {
            let meta = &mut self.meta[m as usize];
            if meta.flags == 0 {
                if m == current {
                    // IEEE 1666-2011: ignored, with a warning.
                    self.self_notified = Some(m);
                    continue;
                }
                meta.flags = SCHEDULED;
                let g = meta.group;
                if g != NO_GROUP {
                    self.groups[g as usize].clean = false;
                }
                self.runnable_methods.push(m);
            }
        }
    }

    /// Trigger the members of method group `g` (`block`, in registration order): by one
    /// block marker when the group is clean and the running process is none of them, else
    /// one by one ([`Sched::trigger_group_slow`]).
    #[inline(always)]
    fn trigger_group(&mut self, g: u32, block: &[ProcId], current: ProcId) {
        let group = &self.groups[g as usize];
        if group.clean
            && !group.pending
            && (current == NO_PROC || self.meta[current as usize].group != g)
        {
            self.push_block(g);
        } else {
            self.trigger_group_slow(g, block, current);
        }
    }

    #[inline(always)]
    fn push_block(&mut self, g: u32) {
        self.groups[g as usize].pending = true;
        self.pending_blocks += 1;
        self.runnable_methods.push(BLOCK_MARK | g);
    }

    /// [`Sched::trigger_group`] when the group is pending, not known to be clean or the
    /// running process is a member.
    #[inline(never)]
    fn trigger_group_slow(&mut self, g: u32, block: &[ProcId], current: ProcId) {
        let member = current != NO_PROC && self.meta[current as usize].group == g;
        let group = &self.groups[g as usize];
        if group.pending {
            // Its members not run yet are scheduled; the block started only if the running
            // process is a member (blocks run to their end), and then the members
            // registered after it ran already and are triggered as any method.
            if member {
                let at = self.meta[current as usize].group_index as usize;
                self.trigger_methods(&block[at..], current);
            }
            return;
        }
        if !group.clean && block.iter().all(|&m| self.meta[m as usize].flags == 0) {
            self.groups[g as usize].clean = true;
        }
        if self.groups[g as usize].clean && !member {
            self.push_block(g);
        } else {
            self.trigger_methods(block, current);
        }
    }

    /// Method `p`'s flags were set: its group (if any) is no longer known to be clean.
    #[inline(always)]
    pub(crate) fn flags_set(&mut self, p: ProcId) {
        let g = self.meta[p as usize].group;
        if g != NO_GROUP {
            self.groups[g as usize].clean = false;
        }
    }

    /// The members of pending group `g` (`block`, in registration order) as run list
    /// entries, the last registered first, each scheduled; the group is no longer pending.
    pub(crate) fn expand_block(&mut self, g: u32, block: &[ProcId], out: &mut Vec<ProcId>) {
        let group = &mut self.groups[g as usize];
        debug_assert!(group.pending);
        group.pending = false;
        group.clean = false;
        self.pending_blocks -= 1;
        for &m in block.iter().rev() {
            self.meta[m as usize].set_scheduled(true);
            out.push(m);
        }
    }

    /// [`Sched::trigger`]'s waiters when the event has one and no statically sensitive
    /// threads (the common case): the two passes of [`Sched::wake_waiters`] on one entry,
    /// without the scratch list.
    #[inline]
    fn wake_only_waiter(&mut self, id: EventId, ev: &mut EventData, current: ProcId) {
        let (p, gen) = ev.waiters[0];
        match self.sort_waiter(id, p, gen, current) {
            Waiter::Kept => {}
            Waiter::Gone => ev.waiters.clear(),
            Waiter::Live => {
                ev.waiters.clear();
                self.wake_waiter(id, p, gen);
            }
        }
    }

    /// Wake the live waiters of one kind (methods or threads) from `list`, in swap-removal
    /// order; entries of the running process go to `keep`.
    fn wake_waiters(
        &mut self,
        id: EventId,
        list: &[(ProcId, u32)],
        methods: bool,
        current: ProcId,
        keep: &mut Vec<(ProcId, u32)>,
    ) {
        let mut live = std::mem::take(&mut self.scratch);
        for &(p, gen) in list {
            if self.meta[p as usize].method != methods {
                continue;
            }
            match self.sort_waiter(id, p, gen, current) {
                Waiter::Kept => keep.push((p, gen)),
                Waiter::Gone => {}
                Waiter::Live => live.push((p, gen)),
            }
        }
        let n = live.len();
        for k in 0..n {
            let (p, gen) = live[if k == 0 { 0 } else { n - k }];
            self.wake_waiter(id, p, gen);
        }
        live.clear();
        self.scratch = live;
    }

    /// What the trigger of event `id` does with the waiter entry `(p, gen)`: drops it if
    /// stale (its wait is over, or the process finished), ends the wait of a disabled
    /// process at its time-out without running it (it falls back on its static
    /// sensitivity), keeps it for the running process or a disabled one, else wakes it.
    #[inline(always)]
    fn sort_waiter(&mut self, id: EventId, p: ProcId, gen: u32, current: ProcId) -> Waiter {
        let meta = &mut self.meta[p as usize];
        if meta.gen != gen || meta.done {
            return Waiter::Gone;
        }
        if meta.disabled() && id == meta.timeout {
            meta.gen = gen.wrapping_add(1);
            meta.set_dynamic(false);
            meta.and_left = 0;
            return Waiter::Gone;
        }
        if p == current || meta.disabled() {
            return Waiter::Kept;
        }
        Waiter::Live
    }

    /// Wake live waiter `p` (wait generation `gen`) by event `id`; its entry is consumed.
    #[inline(always)]
    fn wake_waiter(&mut self, id: EventId, p: ProcId, gen: u32) {
        let meta = &mut self.meta[p as usize];
        if meta.and_left > 1 && id != meta.timeout {
            // An and-list with other events still to trigger.
            meta.and_left -= 1;
            return;
        }
        meta.and_left = 0;
        meta.timed_out = id == meta.timeout && meta.events_and_timeout;
        meta.gen = gen.wrapping_add(1);
        meta.woke = id;
        if meta.method {
            meta.set_dynamic(false);
            if meta.scheduled() {
                return;
            }
            meta.set_scheduled(true);
            self.flags_set(p);
            self.runnable_methods.push(p);
            return;
        }
        self.runnable.push(p);
    }

    /// Make the processes of a batch with event notifications runnable (after those
    /// already in `runnable`): from its last entry to its first (`reverse`, the delta
    /// notification phase, as the reference kernel triggers its delta events) or in
    /// notification order (timed notifications); leaves the batch empty.
    #[inline(never)]
    pub(crate) fn merge_batch(
        &mut self,
        batch: &mut Batch,
        events: &RefCell<Vec<EventData>>,
        delta: u64,
        reverse: bool,
    ) {
        let mut evs = events.borrow_mut();
        let words = std::mem::take(&mut batch.words);
        let mut fire = |s: &mut Sched, id: u32, token: u32| {
            let ev = &mut evs[id as usize];
            if ev.token == token && ev.pending != Pending::None {
                ev.pending = Pending::None;
                s.trigger(id, ev, delta, NO_PROC);
            }
        };
        if reverse {
            let mut i = words.len();
            while i > 0 {
                i -= 1;
                let w = words[i];
                if i > 0 && words[i - 1] & EVENT_MARK != 0 {
                    i -= 1;
                    fire(self, words[i] & !EVENT_MARK, w);
                } else if w != FILL {
                    self.runnable.push(w);
                }
            }
        } else {
            let mut it = words.iter();
            while let Some(&w) = it.next() {
                if w & EVENT_MARK == 0 {
                    if w != FILL {
                        self.runnable.push(w);
                    }
                    continue;
                }
                let &token = it.next().expect("event marker is followed by its token");
                fire(self, w & !EVENT_MARK, token);
            }
        }
        batch.words = words;
        batch.words.clear();
        batch.has_events = false;
    }

    /// With method processes: fill `cur` (exhausted) with the next pass of the evaluation
    /// phase, the runnable methods if `methods_next` (else the runnable threads), in order;
    /// if there are none, the other kind. Returns whether `cur` got any.
    #[inline]
    pub(crate) fn next_pass(&mut self, cur: &mut Vec<ProcId>, methods_next: &mut bool) -> bool {
        cur.clear();
        for _ in 0..2 {
            let want_method = *methods_next;
            *methods_next = !want_method;
            let list = if want_method {
                &mut self.runnable_methods
            } else {
                &mut self.runnable
            };
            if !list.is_empty() {
                std::mem::swap(cur, list);
                return true;
            }
        }
        false
    }

    /// With method processes: a new evaluation phase starts with the threads of `cur` (the
    /// triggered methods are in `runnable_methods` already).
    #[inline]
    pub(crate) fn start_passes(&mut self, cur: &mut Vec<ProcId>) {
        if self.runnable.is_empty() {
            std::mem::swap(cur, &mut self.runnable);
        } else {
            self.runnable.append(cur);
        }
    }

    /// Start the next evaluation phase from `batch` (emptied): its processes go to `cur`
    /// (exhausted), from its last entry to its first if `reverse` (see
    /// [`Sched::merge_batch`]); by a swap when the batch has no event notification.
    #[inline(always)]
    pub(crate) fn start_batch(
        &mut self,
        cur: &mut Vec<ProcId>,
        batch: &mut Batch,
        events: &RefCell<Vec<EventData>>,
        delta: u64,
        reverse: bool,
    ) {
        if batch.has_events {
            self.merge_batch(batch, events, delta, reverse);
            std::mem::swap(cur, &mut self.runnable);
            self.runnable.clear();
        } else {
            std::mem::swap(cur, &mut batch.words);
            batch.words.clear();
            if reverse {
                cur.reverse();
            }
        }
    }

    /// The next delta cycle's wake-ups (a batch without event notifications) as the run
    /// list `cur` (exhausted).
    #[inline(never)]
    pub(crate) fn take_next(&mut self, cur: &mut Vec<ProcId>) {
        std::mem::swap(cur, &mut self.next.words);
        self.next.words.clear();
    }

    /// Add a wake-up of `p` that the update phase makes, with its order `key` (see
    /// [`Sched::update_keys`]).
    #[inline(always)]
    pub(crate) fn push_update_wake(&mut self, key: u64, p: ProcId) {
        if self.update_keys.last().is_some_and(|&last| last > key) {
            self.update_wakes_unsorted = true;
        }
        self.update_keys.push(key);
        self.update_wakes.push(p);
    }

    /// Whether the update phase's wake-ups make the whole next delta cycle, in key order
    /// (no channel update and no other delta notification is pending): the scheduler loop
    /// then runs them as they are ([`Sched::take_update_wakes`]).
    #[inline(always)]
    pub(crate) fn update_wakes_alone(&self) -> bool {
        self.next.words.is_empty() && !self.update_wakes_unsorted
    }

    /// The update phase's wake-ups as the next run list (`cur`, exhausted), when
    /// [`Sched::update_wakes_alone`]: the lowest key first, as the delta notification phase
    /// would trigger them from [`Sched::flush_update_wakes`]'s order.
    #[inline(always)]
    pub(crate) fn take_update_wakes(&mut self, cur: &mut Vec<ProcId>) {
        std::mem::swap(cur, &mut self.update_wakes);
        self.update_wakes.clear();
        self.update_keys.clear();
    }

    /// Make the update phase's wake-ups of channels with a request stamp above `above`
    /// (all with `None`) as delta notifications, the greatest key first: the channels'
    /// updates run the last requested first.
    #[inline(always)]
    pub(crate) fn flush_update_wakes(&mut self, above: Option<u64>) {
        if above.is_none() && self.update_wakes.len() == 1 {
            self.next.words.push(self.update_wakes[0]);
            self.update_wakes.clear();
            self.update_keys.clear();
            return;
        }
        self.flush_update_wakes_sorted(above);
    }

    #[inline(never)]
    fn flush_update_wakes_sorted(&mut self, above: Option<u64>) {
        if std::mem::take(&mut self.update_wakes_unsorted) {
            let mut both: Vec<(u64, ProcId)> = self
                .update_keys
                .iter()
                .copied()
                .zip(self.update_wakes.iter().copied())
                .collect();
            both.sort_unstable_by_key(|&(key, _)| key);
            self.update_keys.clear();
            self.update_wakes.clear();
            for (key, p) in both {
                self.update_keys.push(key);
                self.update_wakes.push(p);
            }
        }
        while let Some(&key) = self.update_keys.last() {
            if above.is_some_and(|stamp| key >> UPDATE_KEY_SHIFT <= stamp) {
                break;
            }
            self.update_keys.pop();
            let p = self.update_wakes.pop().expect("a wake-up for each key");
            self.next.words.push(p);
        }
    }

    /// Drop the pending delta notification of event `ev` from the next delta cycle's batch
    /// (the reference kernel's swap-removal: the batch's last entry takes its place).
    pub(crate) fn remove_delta(&mut self, evs: &mut [EventData], ev: EventId) {
        let at = evs[ev as usize].delta_at;
        if let Some((moved, to)) = self.next.swap_remove_event(at) {
            evs[moved as usize].delta_at = to;
        }
    }
}
