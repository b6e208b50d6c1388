//! The scheduler loop (evaluate, update, delta notification, time advance), run figures and
//! teardown.

use std::cell::Cell;
use std::task::{Context, Waker};

use super::batch::Batch;
use super::calls::{BlockCx, GroupCalls};
use super::error::{Limit, RunStats, SimError};
use super::process::{finished, join_group_calls, Bodies, ProcId, NO_PROC};
use super::scheduler::{Sched, BLOCK_MARK};
use super::state::Kernel;
use super::time_queue::{TimeQueue, NO_SECOND, SINGLE};
use crate::time::SimTime;

/// Marks the kernel as outside any process when dropped.
/// How a run ends (besides running out of notifications, a stop or a limit).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum RunStyle {
    /// At `until`, after running what is due then.
    Until,
    /// At `until`, with what is due then triggered but not run (SystemC `sc_start(t)`).
    Duration,
    /// As `Duration`, but time stays at the last activity when nothing is due by `until`
    /// (SystemC `SC_EXIT_ON_STARVATION`).
    DurationStarving,
    /// After one delta cycle (SystemC `sc_start(SC_ZERO_TIME)`).
    OneDelta,
}

/// How [`Kernel::phases`] ended.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ended {
    /// Out of notifications (a deadlock if a non-daemon is blocked).
    Done,
    /// By a stop, or at the end time.
    Stopped,
    /// Hand over to the general loop.
    Restart,
}

struct ResetCurrent<'a>(&'a Cell<ProcId>);

impl Drop for ResetCurrent<'_> {
    fn drop(&mut self) {
        self.0.set(NO_PROC);
    }
}

impl Kernel {
    /// The scheduler loop. The loop owns the run list it works through (`cur`), so running
    /// the next process needs no borrow; processes made runnable in the same evaluation
    /// phase (immediate notifications, spawns) go to `Sched::runnable`, taken when `cur` is
    /// done. The end of an evaluation phase, the update phase, the delta notification phase
    /// and time advance happen inside one `Sched` borrow (released only to run channel
    /// updates, which may notify events).
    pub(crate) fn run(&self, until: Option<SimTime>) -> Result<RunStats, SimError> {
        self.run_styled(until, RunStyle::Until)
    }

    /// [`Kernel::run`] in one of the [`RunStyle`]s.
    pub(crate) fn run_styled(
        &self,
        until: Option<SimTime>,
        style: RunStyle,
    ) -> Result<RunStats, SimError> {
        self.stop.set(false);
        if !self.elaborated.replace(true) {
            // Delta notifications made during elaboration trigger in the initialization
            // phase (after every process is made runnable), as in SystemC.
            let mut s = self.sched.borrow_mut();
            // Processes disabled during elaboration are not initialized; such a thread
            // waits on its static sensitivity, as with `dont_initialize`.
            let Sched {
                meta,
                runnable,
                runnable_methods,
                ..
            } = &mut *s;
            let mut held = Vec::new();
            runnable_methods.retain(|&p| {
                let m = &mut meta[p as usize];
                if m.disabled() {
                    m.set_scheduled(false);
                }
                !m.disabled()
            });
            runnable.retain(|&p| {
                let m = &mut meta[p as usize];
                if m.disabled() {
                    held.push(p);
                }
                !m.disabled()
            });
            if !held.is_empty() {
                drop(s);
                for p in held {
                    let statics = self
                        .aux
                        .borrow()
                        .get(p as usize)
                        .is_some_and(|a| !a.statics.is_empty());
                    if statics {
                        self.wait_static(p);
                    }
                }
                s = self.sched.borrow_mut();
            }
            if s.next.has_events {
                let mut batch = std::mem::take(&mut s.next);
                s.merge_batch(&mut batch, &self.events, self.delta.get(), self.reference);
                s.next = batch;
            }
        }
        {
            let s = self.sched.borrow();
            let none_runnable = s.runnable.is_empty() && s.runnable_methods.is_empty();
            if !std::mem::replace(&mut *self.started.borrow_mut(), true) && none_runnable {
                // An empty initialization phase does not count in SystemC's delta count.
                self.count_adj.set(self.count_adj.get() - 1);
            }
            if self.between_at.get() == Some(self.delta.get()) && !none_runnable {
                // A run resumed with runnable processes starts a new evaluation phase
                // without a new delta index.
                self.count_adj.set(self.count_adj.get() + 1);
                self.between_at.set(None);
            }
        }
        let start_delta = self.delta.get();
        let max_events = self.max_events.get();
        // Activations left before the limit (counted down: one check per activation).
        let mut left = max_events;
        let outcome = loop {
            // The plain loop serves runs without methods and styles; it hands over to the
            // general one if a method appears.
            let general = style != RunStyle::Until || self.has_methods.get();
            let r = match (general, self.reference) {
                (true, false) => self.phases::<true, false>(until, style, &mut left),
                (false, false) => self.phases::<false, false>(until, style, &mut left),
                (true, true) => self.phases::<true, true>(until, style, &mut left),
                (false, true) => self.phases::<false, true>(until, style, &mut left),
            };
            match r {
                Ok(Ended::Restart) => continue,
                r => break r,
            }
        };
        self.run_activations.set(max_events - left);
        self.stop.set(false);
        if let Some(e) = self.fatal.borrow_mut().take() {
            return Err(e);
        }
        if outcome? == Ended::Done {
            let blocked = self.blocked();
            if blocked.iter().any(|b| !b.daemon) {
                return Err(SimError::Deadlock {
                    at: self.now(),
                    blocked,
                });
            }
        }
        Ok(self.stats(start_delta))
    }

    /// The scheduler loop proper; `GENERAL` with methods (each evaluation phase alternates
    /// passes of methods and threads) or a run style other than [`RunStyle::Until`];
    /// `REFERENCE` in [`DeltaOrder::Reference`](crate::DeltaOrder). Out of line: each
    /// variant is a function of its own, so that the general loop's code does not weigh on
    /// the plain loop's register allocation.
    #[inline(never)]
    fn phases<const GENERAL: bool, const REFERENCE: bool>(
        &self,
        until: Option<SimTime>,
        style: RunStyle,
        left_out: &mut u64,
    ) -> Result<Ended, SimError> {
        let one_delta = style == RunStyle::OneDelta;
        // The notifications at `until` are triggered but their processes run next time.
        let hold_at_until = matches!(style, RunStyle::Duration | RunStyle::DurationStarving);
        // Time does not move to `until` when nothing is due by then.
        let starving = style == RunStyle::DurationStarving;
        let waker = Waker::noop();
        let mut cx = Context::from_waker(waker);
        let max_events = self.max_events.get();
        let mut left = *left_out;
        let horizon = until
            .unwrap_or(SimTime::MAX)
            .min(self.max_time.get().unwrap_or(SimTime::MAX));
        // Process futures stay borrowed for the whole run (spawns go to `spawned`).
        let mut tasks = self.tasks.borrow_mut();
        let mut spare = Batch::default();
        // The members of the method group whose block runs.
        let mut block: Vec<ProcId> = Vec::new();
        // With method processes, each evaluation phase alternates passes over the runnable
        // methods and the runnable threads (SystemC's order); `cur` is then filled by
        // `Sched::next_pass`. Without methods, `cur` is simply the whole run list.
        let mut methods_next = true;
        // Whether `cur` is a pass of methods (run by `Kernel::run_methods`).
        let mut methods_pass = false;
        let mut cur: Vec<ProcId> = if GENERAL && self.has_methods.get() {
            Vec::new()
        } else {
            std::mem::take(&mut self.sched.borrow_mut().runnable)
        };
        let _outside = ResetCurrent(&self.current);
        let mut pos = 0usize;
        // Whether the run ended by stop() or by reaching `until` (then it is no deadlock).
        let mut stopped = false;
        let mut restart = false;
        // Whether the run ended between two delta cycles (see `Kernel::delta_count`).
        let mut between = false;
        let outcome: Result<(), SimError> = 'run: loop {
            if GENERAL
                && methods_pass
                && self.run_methods(&mut tasks, &mut cur, &mut pos, &mut left, &mut block)
            {
                self.current.set(NO_PROC);
                if self.apply_controls(&mut tasks, &mut cur, pos) {
                    stopped = true;
                    break 'run Ok(());
                }
            }
            let p = match cur.get(pos) {
                Some(&p) => {
                    pos += 1;
                    p
                }
                None => {
                    // (Processes spawned by an activation are installed right after it:
                    // a spawn during a run sets `urgent`.)
                    let mut s = self.sched.borrow_mut();
                    pos = 0;
                    let with_methods = GENERAL && self.has_methods.get();
                    if !GENERAL && self.has_methods.get() {
                        // A method was created: continue in the general loop.
                        restart = true;
                        break 'run Ok(());
                    }
                    // Whether the end of this phase needs more than the plain path.
                    let special = GENERAL;
                    if with_methods {
                        if s.next_pass(&mut cur, &mut methods_next) {
                            methods_pass = !methods_next;
                            continue;
                        }
                        methods_pass = false;
                    } else if self.attention.get() && !s.runnable.is_empty() {
                        // Made runnable during this evaluation phase (`attention` stays set:
                        // updates or a stop may be pending as well).
                        std::mem::swap(&mut cur, &mut s.runnable);
                        s.runnable.clear();
                        continue;
                    }
                    // Update phase.
                    self.epoch.set(self.epoch.get() + 1);
                    if self.attention.get() {
                        self.attention.set(false);
                        if self.has_updates.get() {
                            drop(s);
                            self.update_phase();
                            s = self.sched.borrow_mut();
                        }
                        if self.stop.get() {
                            stopped = true;
                            cur.clear();
                            between = true;
                            if !s.update_wakes.is_empty() {
                                s.flush_update_wakes(None);
                            }
                            self.update_seq.set(0);
                            break 'run Ok(());
                        }
                    }
                    let s = &mut *s;
                    // Delta notification phase.
                    let delta_cycle = if REFERENCE {
                        self.reference_delta(s, &mut cur, &mut spare)
                    } else if !s.next.words.is_empty() {
                        // The notifications trigger in the order they were made.
                        self.delta.set(self.delta.get() + 1);
                        if s.next.has_events {
                            std::mem::swap(&mut spare, &mut s.next);
                            s.start_batch(
                                &mut cur,
                                &mut spare,
                                &self.events,
                                self.delta.get(),
                                false,
                            );
                            self.count_if_empty(cur.is_empty() && s.runnable_methods.is_empty());
                        } else {
                            s.take_next(&mut cur);
                        }
                        true
                    } else {
                        false
                    };
                    if delta_cycle {
                        if special {
                            if with_methods {
                                s.start_passes(&mut cur);
                                methods_next = true;
                            }
                            if one_delta {
                                stopped = true;
                                break 'run Ok(());
                            }
                        }
                        continue;
                    }
                    if special && one_delta {
                        stopped = true;
                        cur.clear();
                        between = true;
                        break 'run Ok(());
                    }
                    // Timed notification phase.
                    let Some(t) = s.timed.times.next_time() else {
                        if let Some(u) = until.filter(|_| !starving) {
                            if u > self.now() {
                                self.now.set(u);
                            }
                        }
                        cur.clear();
                        between = true;
                        break 'run Ok(());
                    };
                    if t > horizon {
                        cur.clear();
                        if let Some(u) = until.filter(|&u| t > u) {
                            if !starving {
                                self.now.set(u);
                            }
                            stopped = true;
                            between = true;
                            break 'run Ok(());
                        }
                        between = true;
                        break 'run Err(SimError::LimitReached {
                            at: self.now(),
                            limit: Limit::MaxTime(horizon),
                        });
                    }
                    // `next_time` left the earliest entry at the end of `near`.
                    let (_, tag) = s.timed.times.near.pop().expect("a pending time");
                    self.now.set(t);
                    self.delta.set(self.delta.get() + 1);
                    self.timed_epoch.set(self.epoch.get());
                    if tag.is_inline() {
                        cur.clear();
                        cur.push(tag.a & !SINGLE);
                        if tag.b != NO_SECOND {
                            cur.push(tag.b);
                        }
                        if !special {
                            continue;
                        }
                    } else {
                        let b = tag.a as usize;
                        let slab = &mut s.timed.slab;
                        if slab.batches[b].has_events {
                            let mut batch = std::mem::take(&mut slab.batches[b]);
                            s.start_batch(
                                &mut cur,
                                &mut batch,
                                &self.events,
                                self.delta.get(),
                                false,
                            );
                            s.timed.slab.batches[b] = batch;
                            self.count_if_empty(cur.is_empty() && s.runnable_methods.is_empty());
                        } else {
                            std::mem::swap(&mut cur, &mut slab.batches[b].words);
                            slab.batches[b].words.clear();
                        }
                        s.timed.slab.free.push(tag.a);
                        if !special {
                            continue;
                        }
                    }
                    if with_methods {
                        s.start_passes(&mut cur);
                        methods_next = true;
                    }
                    if hold_at_until && Some(t) == until {
                        stopped = true;
                        break 'run Ok(());
                    }
                    continue;
                }
            };
            let Some(l) = left.checked_sub(1) else {
                pos -= 1;
                break 'run Err(SimError::LimitReached {
                    at: self.now(),
                    limit: Limit::MaxEvents(max_events),
                });
            };
            left = l;
            let i = p as usize;
            let returned = if !GENERAL {
                // No method exists: every body is a thread's future (or a stand-in).
                let fut = match tasks.threads.get_mut(i) {
                    Some(fut) => fut,
                    None => {
                        self.install_spawned(&mut tasks);
                        &mut tasks.threads[i]
                    }
                };
                // No user code runs between activations, so `current` is reset only when
                // the loop ends (by `_outside`, also on unwinding).
                self.current.set(p);
                fut.as_mut().poll(&mut cx).is_ready()
            } else {
                if i >= tasks.len() {
                    self.install_spawned(&mut tasks);
                }
                self.current.set(p);
                if let Some(f) = tasks.method(i) {
                    self.method_started(p);
                    f.call();
                    false
                } else if tasks.is_held(i) {
                    self.run_held_method(p);
                    false
                } else {
                    tasks.threads[i].as_mut().poll(&mut cx).is_ready()
                }
            };
            if returned {
                self.thread_returned(&mut tasks, p);
            }
            if self.urgent.get() != 0 {
                self.current.set(NO_PROC);
                if self.apply_controls(&mut tasks, &mut cur, pos) {
                    stopped = true;
                    break 'run Ok(());
                }
                if !GENERAL && self.has_methods.get() {
                    // A method was created (and made runnable now): continue in the general
                    // loop.
                    restart = true;
                    break 'run Ok(());
                }
            }
        };
        {
            // Give what is left of the run list back (a run ended by the activation limit),
            // with no block marker left.
            if GENERAL || self.has_methods.get() {
                self.expand_blocks(&mut cur, pos);
            }
            let mut s = self.sched.borrow_mut();
            if pos < cur.len() {
                // By kind, each in order: what is left of `cur` first.
                let rest = cur.split_off(pos);
                let Sched {
                    meta,
                    runnable,
                    runnable_methods,
                    ..
                } = &mut *s;
                let (mut methods, mut threads): (Vec<ProcId>, Vec<ProcId>) =
                    rest.into_iter().partition(|&p| meta[p as usize].method);
                methods.append(runnable_methods);
                threads.append(runnable);
                *runnable_methods = methods;
                *runnable = threads;
            }
        }
        drop(tasks);
        *left_out = left;
        if !restart {
            self.between_at.set(between.then(|| self.delta.get()));
        }
        outcome?;
        Ok(if restart {
            Ended::Restart
        } else if stopped {
            Ended::Stopped
        } else {
            Ended::Done
        })
    }

    /// Thread `p` returned: it is done and its slot free; its future is dropped outside
    /// any process (`current_process()` is `None`).
    #[inline(never)]
    fn thread_returned(&self, tasks: &mut Bodies, p: ProcId) {
        self.current.set(NO_PROC);
        self.sched.borrow_mut().meta[p as usize].done = true;
        let old = std::mem::replace(&mut tasks.threads[p as usize], finished());
        drop(old);
        if let Some(te) = self.terminated_event_if_any(p) {
            self.notify_immediate(te);
        }
        self.free_slot(p);
    }

    /// Run the methods of `cur` from `pos` on, until its end, a process that is not a plain
    /// method, the activation limit (`left`) or a process-control request (returns `true`
    /// then: the caller applies it); the scheduler loop's activation, specialised. A block
    /// marker runs its group's members ([`Kernel::run_block`]).
    #[inline(always)]
    fn run_methods(
        &self,
        tasks: &mut Bodies,
        cur: &mut Vec<ProcId>,
        pos: &mut usize,
        left: &mut u64,
        block: &mut Vec<ProcId>,
    ) -> bool {
        while let Some(&p) = cur.get(*pos) {
            if *left == 0 {
                return false;
            }
            if p & BLOCK_MARK != 0 {
                if self.run_block(tasks, p & !BLOCK_MARK, cur, pos, left, block) {
                    return true;
                }
                continue;
            }
            let Some(f) = tasks.method(p as usize) else {
                return false;
            };
            *pos += 1;
            *left -= 1;
            self.current.set(p);
            self.method_started(p);
            f.call();
            if self.urgent.get() != 0 {
                return true;
            }
        }
        false
    }

    /// Run the block of method group `g` (its marker at `cur[pos]`): every member, the last
    /// registered first, with no flag to update (they were clean when the block was
    /// queued). With fewer activations `left` than members, or when a process-control
    /// request comes (returns `true`), the members still to run replace the marker in `cur`
    /// one by one ([`Sched::expand_block`]).
    fn run_block(
        &self,
        tasks: &mut Bodies,
        g: u32,
        cur: &mut Vec<ProcId>,
        pos: &mut usize,
        left: &mut u64,
        block: &mut Vec<ProcId>,
    ) -> bool {
        if self.has_spawned.get() {
            self.install_spawned(tasks);
        }
        // The members' calls are in the group's table (contiguous), as far as `n`.
        let n = {
            let s = self.sched.borrow();
            let evs = self.events.borrow();
            let ev = &evs[s.groups[g as usize].event as usize];
            let n = ev.grouped as usize;
            if tasks.groups.get(g as usize).map_or(0, GroupCalls::len) < n {
                // Members joined since the block last ran: their calls move into the
                // group's table.
                block.clear();
                block.extend_from_slice(&ev.methods[..n]);
            }
            n
        };
        let Bodies {
            groups,
            methods,
            member,
            ..
        } = &mut *tasks;
        if groups.get(g as usize).map_or(0, GroupCalls::len) < n {
            join_group_calls(groups, methods, member, g, block);
        }
        let table = &mut groups[g as usize];
        debug_assert_eq!(table.len(), n);
        if (n as u64) > *left {
            let members = table.procs(n);
            self.expand_block_at(g, &members, cur, *pos);
            return false;
        }
        *left -= n as u64;
        *pos += 1;
        // The last registered first, each closure called directly ([`GroupCalls::run`]);
        // the members not run yet are the first `rest`.
        let held = |p| self.run_held_member(p);
        let rest = table.run(&BlockCx {
            current: &self.current,
            urgent: &self.urgent,
            held: &held,
        });
        if self.urgent.get() != 0 {
            // The members still to run go one by one, before the rest of `cur`.
            *left += rest as u64;
            *pos -= 1;
            let members = table.procs(rest);
            self.expand_block_at(g, &members, cur, *pos);
            return true;
        }
        let mut s = self.sched.borrow_mut();
        s.groups[g as usize].pending = false;
        s.pending_blocks -= 1;
        false
    }

    /// A member of a running block whose call is held (a suspended or killed method): its
    /// activation as the scheduler loop makes it, scheduled as the trigger would have left
    /// it.
    #[cold]
    #[inline(never)]
    fn run_held_member(&self, p: ProcId) {
        {
            let mut s = self.sched.borrow_mut();
            s.meta[p as usize].set_scheduled(true);
            s.flags_set(p);
        }
        self.run_held_method(p);
    }

    /// Replace the block marker of group `g` at `cur[at]` by its members `members`, the last
    /// registered first, each scheduled.
    #[cold]
    #[inline(never)]
    fn expand_block_at(&self, g: u32, members: &[ProcId], cur: &mut Vec<ProcId>, at: usize) {
        let mut expanded = Vec::with_capacity(members.len());
        self.sched
            .borrow_mut()
            .expand_block(g, members, &mut expanded);
        cur.splice(at..at + 1, expanded);
    }

    /// Expand every pending block marker of `cur[pos..]` and of the runnable methods into
    /// its members (before process control, which takes processes one by one, and at the
    /// end of a run).
    pub(crate) fn expand_blocks(&self, cur: &mut Vec<ProcId>, pos: usize) {
        if self.sched.borrow().pending_blocks == 0 {
            return;
        }
        let mut s = self.sched.borrow_mut();
        let evs = self.events.borrow();
        let s = &mut *s;
        let expand = |s: &mut Sched, list: &[ProcId], out: &mut Vec<ProcId>| {
            for &p in list {
                if p & BLOCK_MARK == 0 {
                    out.push(p);
                    continue;
                }
                let g = p & !BLOCK_MARK;
                let ev = &evs[s.groups[g as usize].event as usize];
                s.expand_block(g, &ev.methods[..ev.grouped as usize], out);
            }
        };
        let mut out = Vec::with_capacity(cur.len() - pos);
        expand(s, &cur[pos..], &mut out);
        cur.truncate(pos);
        cur.append(&mut out);
        let methods = std::mem::take(&mut s.runnable_methods);
        expand(s, &methods, &mut out);
        s.runnable_methods = out;
    }

    /// The delta notification phase in [`DeltaOrder::Reference`](crate::DeltaOrder): the
    /// update phase's FIFO wake-ups in key order, then the evaluation phase's notifications
    /// from the last made to the first, into `cur` (exhausted). Returns whether a delta
    /// cycle starts (out of line: the other order's loop stays small).
    #[inline(never)]
    fn reference_delta(&self, s: &mut Sched, cur: &mut Vec<ProcId>, spare: &mut Batch) -> bool {
        // Request stamps order the requests of one update phase only.
        self.update_seq.set(0);
        if s.next.words.is_empty() && s.update_wakes.is_empty() {
            return false;
        }
        self.delta.set(self.delta.get() + 1);
        if s.update_wakes_alone() {
            // Only the update phase's wake-ups: they run in key order.
            s.take_update_wakes(cur);
            return true;
        }
        if !s.update_wakes.is_empty() {
            s.flush_update_wakes(None);
        }
        if s.next.has_events {
            std::mem::swap(spare, &mut s.next);
            s.start_batch(cur, spare, &self.events, self.delta.get(), true);
            self.count_if_empty(cur.is_empty() && s.runnable_methods.is_empty());
        } else {
            // The reference kernel triggers delta notifications from the last made to the
            // first.
            std::mem::swap(cur, &mut s.next.words);
            s.next.words.clear();
            if cur.len() > 1 {
                cur.reverse();
            }
        }
        true
    }

    /// A phase that starts with no process to run (its notifications woke nobody) does
    /// not count in SystemC's delta count.
    #[cold]
    fn count_if_empty(&self, empty: bool) {
        if empty {
            self.count_adj.set(self.count_adj.get() - 1);
        }
    }

    pub(crate) fn stats(&self, start_delta: u64) -> RunStats {
        RunStats {
            end_time: self.now(),
            activations: self.run_activations.get(),
            delta_cycles: self.delta.get() - start_delta,
        }
    }

    /// Break the reference cycles kernel -> process futures / pending updates -> kernel.
    pub(crate) fn clear(&self) {
        let tasks = std::mem::take(&mut *self.tasks.borrow_mut());
        drop(tasks);
        let parked = std::mem::take(&mut *self.parked.borrow_mut());
        drop(parked);
        let factories = std::mem::take(&mut *self.factories.borrow_mut());
        drop(factories);
        let handler = self.on_report.borrow_mut().take();
        drop(handler);
        let spawned = std::mem::take(&mut *self.spawned.borrow_mut());
        drop(spawned);
        let updates = std::mem::take(&mut *self.updates.borrow_mut());
        drop(updates);
        self.blocking_channels.borrow_mut().clear();
        {
            let mut s = self.sched.borrow_mut();
            for m in s.meta.iter_mut() {
                m.done = true;
            }
            s.runnable.clear();
            s.runnable_methods.clear();
            s.next = Batch::default();
            s.timed = TimeQueue::default();
            s.update_wakes.clear();
            s.update_keys.clear();
        }
        for ev in self.events.borrow_mut().iter_mut() {
            ev.waiters.clear();
            ev.methods.clear();
        }
        self.trace.clear();
    }
}
