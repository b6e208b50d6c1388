//! [`Kernel`]: the kernel state shared by the simulation, its handles and channels, and its
//! operations (wake-ups, notifications, names, process creation, the update phase); the
//! channel traits the kernel calls back.

use std::cell::{Cell, RefCell};
use std::rc::{Rc, Weak};

use super::batch::{next_token, EVENT_MARK, FILL};
use super::control::{Control, Factory, ParkedTable};
use super::error::{Report, SimError};
use super::order::DeltaOrder;
use super::process::{
    Bodies, Body, ChanId, EventId, Meta, NameArena, ProcId, WaitOn, DYNAMIC, NO_EVENT, NO_GROUP,
    NO_PROC, SCHEDULED,
};
use super::scheduler::{EventData, Group, Pending, Sched};
use crate::time::SimTime;
use crate::trace::TraceState;

/// A channel with a request-update phase (signals).
pub(crate) trait Update {
    fn update(&self, k: &Kernel);
}

/// A channel that processes block on (FIFOs): it keeps its own waiters, which deadlock
/// reports read back, so that blocking costs no kernel bookkeeping.
pub(crate) trait Waiters {
    /// Every process blocked on the channel now, with what it waits for.
    fn waiters(&self, out: &mut Vec<(ProcId, WaitOn)>);
}

/// [`Kernel::urgent`] when set: no count of members left exceeds it.
pub(crate) const URGENT: usize = usize::MAX;

/// The kernel state shared by [`Simulation`], [`SimHandle`] and channels.
pub(crate) struct Kernel {
    /// Whether delta cycles run in [`DeltaOrder::Reference`] (else [`DeltaOrder::AsMade`]).
    pub(crate) reference: bool,
    pub(crate) now: Cell<SimTime>,
    pub(crate) delta: Cell<u64>,
    /// SystemC's delta count less the delta index (see `SimHandle::delta_count`): minus
    /// the delta cycles that started with nothing to run, plus the evaluation phases that
    /// started at the start of a run without a new delta index.
    pub(crate) count_adj: Cell<i64>,
    /// Set when a run ended between two delta cycles, with the delta index then: the
    /// completed phase counts until the next starts.
    pub(crate) between_at: Cell<Option<u64>>,
    /// Whether the first run has started (for an empty initialization phase).
    pub(crate) started: RefCell<bool>,
    /// Whether any method process exists (then evaluation phases run methods first).
    pub(crate) has_methods: Cell<bool>,
    /// Whether a run has started (elaboration is over).
    pub(crate) elaborated: Cell<bool>,
    pub(crate) epoch: Cell<u64>,
    /// The epoch of the last write to a signal that nobody listens to (such a write
    /// requests no update, but it is pending activity until the update phase).
    pub(crate) quiet_write: Cell<u64>,
    /// The epoch of the last evaluation phase that a time step started.
    pub(crate) timed_epoch: Cell<u64>,
    pub(crate) current: Cell<ProcId>,
    pub(crate) stop: Cell<bool>,
    pub(crate) sched: RefCell<Sched>,
    /// Process bodies by slot; borrowed for a whole run. A finished process's body is a
    /// stand-in (never run again: nothing can wake a finished process).
    pub(crate) tasks: RefCell<Bodies>,
    /// Processes created while `tasks` is borrowed, with their slots; moved into `tasks`
    /// before they run.
    pub(crate) spawned: RefCell<Vec<(ProcId, Body)>>,
    /// Whether `spawned` is non-empty.
    pub(crate) has_spawned: Cell<bool>,
    pub(crate) n_procs: Cell<u32>,
    /// Slots of threads that returned, reused by later processes (the last freed first).
    pub(crate) free_slots: RefCell<Vec<ProcId>>,
    /// Process names, in one arena (no allocation per process, so that process futures lie
    /// close together in memory).
    pub(crate) proc_names: RefCell<NameArena>,
    pub(crate) events: RefCell<Vec<EventData>>,
    pub(crate) event_names: RefCell<Vec<Rc<str>>>,
    pub(crate) chan_names: RefCell<Vec<Rc<str>>>,
    /// Channels that requested an update, each with its request stamp (see
    /// [`Kernel::update_stamp`]).
    pub(crate) updates: RefCell<Vec<(u64, Rc<dyn Update>)>>,
    /// The update list of the last update phase, kept for its allocation.
    pub(crate) updates_spare: RefCell<Vec<(u64, Rc<dyn Update>)>>,
    /// The next update request stamp.
    pub(crate) update_seq: Cell<u64>,
    /// Whether `updates` is out of stamp order (a channel joined it late, with the stamp of
    /// an earlier request).
    pub(crate) updates_unsorted: Cell<bool>,
    /// Channels that keep their waiters, for deadlock reports.
    pub(crate) blocking_channels: RefCell<Vec<Weak<dyn Waiters>>>,
    /// Whether `updates` is non-empty (checked without a borrow at each update phase).
    pub(crate) has_updates: Cell<bool>,
    /// Set with `has_updates`, `stop`, or a push to `Sched::runnable` during a run
    /// (immediate notifications, spawns): the end of an evaluation phase checks those three
    /// only when this is set.
    pub(crate) attention: Cell<bool>,
    pub(crate) run_activations: Cell<u64>,
    pub(crate) max_events: Cell<u64>,
    pub(crate) max_time: Cell<Option<SimTime>>,
    pub(crate) trace: TraceState,
    /// Per-process events and static sensitivity, created on first use.
    pub(crate) aux: RefCell<Vec<ProcAux>>,
    /// Process-control requests not applied yet.
    pub(crate) controls: RefCell<Vec<(ProcId, Control, ProcId)>>,
    /// Set ([`URGENT`]) with a control request or an immediate stop made during a run, else
    /// 0: the scheduler loop checks it after each activation, a method group's block loop
    /// in the compare that ends the loop (`members left > urgent`).
    pub(crate) urgent: Cell<usize>,
    /// An immediate stop was requested.
    pub(crate) stop_now: Cell<bool>,
    /// Whether `stop` stops immediately (SystemC `SC_STOP_IMMEDIATE`).
    pub(crate) stop_mode_immediate: Cell<bool>,
    pub(crate) parked: RefCell<ParkedTable>,
    pub(crate) factories: RefCell<Vec<Option<Factory>>>,
    /// The handler of warnings ([`Report`]).
    pub(crate) on_report: RefCell<Option<ReportHandler>>,
    /// An error found by a channel during the run (it stopped the run at once).
    pub(crate) fatal: RefCell<Option<SimError>>,
    /// The idle process stale wake-ups are redirected to, once created.
    pub(crate) idle: Cell<Option<ProcId>>,
}

/// The handler of [`Report`]s.
pub(crate) type ReportHandler = Rc<dyn Fn(&Report)>;

/// A process's lazily created events and its static sensitivity.
#[derive(Clone, Default)]
pub(crate) struct ProcAux {
    /// Notified when a time-out of the process's current wait elapses.
    pub(crate) timeout: Option<EventId>,
    /// Notified (immediately) when the process terminates.
    pub(crate) terminated: Option<EventId>,
    /// Notified (immediately) when the process is reset.
    pub(crate) reset: Option<EventId>,
    /// Static sensitivity of a thread (`wait_sensitive`) or a method (its `methods` lists).
    pub(crate) statics: Vec<EventId>,
}

impl Kernel {
    pub(crate) fn new(order: DeltaOrder) -> Kernel {
        Kernel {
            reference: order == DeltaOrder::Reference,
            now: Cell::new(SimTime::ZERO),
            delta: Cell::new(0),
            count_adj: Cell::new(0),
            between_at: Cell::new(None),
            started: RefCell::new(false),
            elaborated: Cell::new(false),
            has_methods: Cell::new(false),
            epoch: Cell::new(0),
            timed_epoch: Cell::new(u64::MAX),
            quiet_write: Cell::new(u64::MAX),
            current: Cell::new(NO_PROC),
            stop: Cell::new(false),
            sched: RefCell::default(),
            tasks: RefCell::default(),
            spawned: RefCell::default(),
            has_spawned: Cell::new(false),
            free_slots: RefCell::default(),
            n_procs: Cell::new(0),
            proc_names: RefCell::default(),
            events: RefCell::default(),
            event_names: RefCell::default(),
            chan_names: RefCell::default(),
            updates: RefCell::default(),
            updates_spare: RefCell::default(),
            update_seq: Cell::new(0),
            updates_unsorted: Cell::new(false),
            blocking_channels: RefCell::default(),
            has_updates: Cell::new(false),
            attention: Cell::new(false),
            run_activations: Cell::new(0),
            max_events: Cell::new(u64::MAX),
            max_time: Cell::new(None),
            trace: {
                let trace = TraceState::default();
                if order == DeltaOrder::Reference {
                    trace.set_reference();
                }
                trace
            },
            aux: RefCell::default(),
            controls: RefCell::default(),
            urgent: Cell::new(0),
            stop_now: Cell::new(false),
            stop_mode_immediate: Cell::new(false),
            parked: RefCell::default(),
            factories: RefCell::default(),
            idle: Cell::new(None),
            fatal: RefCell::new(None),
            on_report: RefCell::new(None),
        }
    }

    #[inline]
    pub(crate) fn now(&self) -> SimTime {
        self.now.get()
    }
    #[inline]
    pub(crate) fn delta(&self) -> u64 {
        self.delta.get()
    }
    /// Number of update phases so far: channels that update lazily compare it with the
    /// epoch of their last access.
    #[inline]
    pub(crate) fn epoch(&self) -> u64 {
        self.epoch.get()
    }

    /// The running process; panics when a kernel future is awaited outside a process.
    #[inline]
    pub(crate) fn current(&self) -> ProcId {
        let p = self.current.get();
        assert!(
            p != NO_PROC,
            "tlm: a kernel future (wait, Event::wait, Fifo::read/write) was polled outside a \
             simulation process; await it inside a process spawned on the Simulation"
        );
        p
    }

    pub(crate) fn current_name(&self) -> Option<String> {
        let p = self.current.get();
        (p != NO_PROC).then(|| self.proc_names.borrow().get(p).to_string())
    }

    pub(crate) fn set_waiting(&self, p: ProcId, w: WaitOn) {
        self.sched.borrow_mut().meta[p as usize].waiting = w;
    }

    /// A channel found `e`: stop the run at once and make it return `e`.
    pub(crate) fn fatal(&self, e: SimError) {
        self.fatal.borrow_mut().get_or_insert(e);
        self.stop_immediately();
    }

    /// Whether process `p` is a method.
    pub(crate) fn is_method(&self, p: ProcId) -> bool {
        self.sched.borrow().meta[p as usize].method
    }

    /// Register a channel whose waiters deadlock reports must list.
    pub(crate) fn add_blocking_channel(&self, ch: Weak<dyn Waiters>) {
        self.blocking_channels.borrow_mut().push(ch);
    }

    /// Wake thread process `p` in the coming update phase, with order key `key` (see
    /// [`Sched::update_wakes`]).
    #[inline]
    pub(crate) fn wake_in_update(&self, key: u64, p: ProcId) {
        self.sched.borrow_mut().push_update_wake(key, p);
    }

    /// Wake thread process `p` in the next delta cycle.
    #[inline]
    pub(crate) fn wake_next_delta(&self, p: ProcId) {
        self.sched.borrow_mut().next.words.push(p);
    }

    /// Wake thread process `p` after `dt` (next delta cycle if `dt` is zero).
    #[inline(always)]
    pub(crate) fn wake_after(&self, p: ProcId, dt: SimTime) {
        let mut s = self.sched.borrow_mut();
        if dt == SimTime::ZERO {
            s.next.words.push(p);
        } else {
            let t = self.now() + dt;
            s.timed.push_proc(t, p);
        }
    }

    #[inline]
    pub(crate) fn request_update(&self, ch: Rc<dyn Update>) {
        let stamp = self.update_stamp();
        self.updates.borrow_mut().push((stamp, ch));
        self.has_updates.set(true);
        self.attention.set(true);
    }

    /// A new update request stamp: requests are ordered by stamp in the update phase. A
    /// channel that may not need its update takes a stamp at the moment the reference
    /// kernel's channel would request it and joins the list later, if at all
    /// ([`Kernel::request_update_stamped`]).
    #[inline(always)]
    pub(crate) fn update_stamp(&self) -> u64 {
        let s = self.update_seq.get();
        self.update_seq.set(s + 1);
        s
    }

    /// Request an update with a stamp taken earlier by [`Kernel::update_stamp`].
    pub(crate) fn request_update_stamped(&self, stamp: u64, ch: Rc<dyn Update>) {
        let mut u = self.updates.borrow_mut();
        if u.last().is_some_and(|&(last, _)| last > stamp) {
            self.updates_unsorted.set(true);
        }
        u.push((stamp, ch));
        self.has_updates.set(true);
        self.attention.set(true);
    }

    // ---- names ----

    pub(crate) fn new_channel(&self, name: &str) -> ChanId {
        let mut names = self.chan_names.borrow_mut();
        let id = names.len() as ChanId;
        names.push(Rc::from(name));
        id
    }

    pub(crate) fn channel_name(&self, id: ChanId) -> Rc<str> {
        self.chan_names.borrow()[id as usize].clone()
    }

    // ---- events ----

    pub(crate) fn new_event(&self, name: &str) -> EventId {
        let mut evs = self.events.borrow_mut();
        let id = EventId::try_from(evs.len())
            .ok()
            .filter(|&id| id < EVENT_MARK)
            .expect("tlm: too many events (limit 2^31)");
        evs.push(EventData {
            waiters: Vec::new(),
            methods: Vec::new(),
            threads: Vec::new(),
            group: NO_GROUP,
            grouped: 0,
            pending: Pending::None,
            token: 0,
            delta_at: 0,
            stamp: 0,
        });
        self.event_names.borrow_mut().push(Rc::from(name));
        id
    }

    pub(crate) fn event_name(&self, id: EventId) -> Rc<str> {
        self.event_names.borrow()[id as usize].clone()
    }

    pub(crate) fn notify_immediate(&self, e: EventId) {
        let mut evs = self.events.borrow_mut();
        let mut s = self.sched.borrow_mut();
        if self.reference && evs[e as usize].pending == Pending::Delta {
            s.remove_delta(&mut evs, e);
        }
        let ev = &mut evs[e as usize];
        ev.pending = Pending::None;
        ev.token = next_token(ev.token);
        s.trigger(e, ev, self.delta.get(), self.current.get());
        self.attention.set(true);
        if let Some(m) = s.self_notified.take() {
            drop(s);
            drop(evs);
            let process = self.proc_names.borrow().get(m).to_string();
            self.report(Report::SelfNotificationIgnored { process });
        }
    }

    /// Pass `r` to the report handler, if any.
    pub(crate) fn report(&self, r: Report) {
        let handler = self.on_report.borrow().clone();
        if let Some(f) = handler {
            f(&r);
        }
    }

    /// Whether event `e` triggered in the current delta cycle (SystemC
    /// `sc_event::triggered`).
    pub(crate) fn event_triggered(&self, e: EventId) -> bool {
        self.events.borrow()[e as usize].stamp == self.delta.get() + 1
    }

    pub(crate) fn notify_delta(&self, e: EventId) {
        let mut evs = self.events.borrow_mut();
        let ev = &mut evs[e as usize];
        if ev.pending == Pending::Delta {
            return;
        }
        ev.token = next_token(ev.token);
        ev.pending = Pending::Delta;
        ev.delta_at = self.sched.borrow_mut().next.push_event(e, ev.token);
    }

    pub(crate) fn notify_after(&self, e: EventId, dt: SimTime) {
        if dt == SimTime::ZERO {
            return self.notify_delta(e);
        }
        let t = self.now() + dt;
        let mut evs = self.events.borrow_mut();
        let ev = &mut evs[e as usize];
        match ev.pending {
            Pending::Delta => return,
            Pending::Timed(t0) if t0 <= t => return,
            _ => {}
        }
        ev.token = next_token(ev.token);
        ev.pending = Pending::Timed(t);
        self.sched.borrow_mut().timed.push_event(t, e, ev.token);
    }

    pub(crate) fn cancel(&self, e: EventId) {
        let mut evs = self.events.borrow_mut();
        if self.reference && evs[e as usize].pending == Pending::Delta {
            self.sched.borrow_mut().remove_delta(&mut evs, e);
        }
        let ev = &mut evs[e as usize];
        if ev.pending != Pending::None {
            ev.pending = Pending::None;
            ev.token = next_token(ev.token);
        }
    }

    pub(crate) fn event_pending(&self, e: EventId) -> bool {
        self.events.borrow()[e as usize].pending != Pending::None
    }

    // ---- processes ----

    /// Add a process; it is runnable at once unless `dont_initialize`.
    pub(crate) fn add_process(&self, name: &str, body: Body, daemon: bool) -> ProcId {
        self.add_process_with(name, body, daemon, false)
    }

    /// Add a process in a free slot (the last freed) or a new one; it is runnable at once
    /// unless `dont_initialize`.
    pub(crate) fn add_process_with(
        &self,
        name: &str,
        body: Body,
        daemon: bool,
        dont_initialize: bool,
    ) -> ProcId {
        let method = matches!(body, Body::Method(_));
        let reused = self.free_slots.borrow_mut().pop();
        let id = match reused {
            Some(p) => {
                self.clear_slot(p);
                p
            }
            None => {
                let id = self.n_procs.get();
                assert!(id < FILL, "tlm: too many processes (limit 2^31 - 1)");
                self.n_procs.set(id + 1);
                id
            }
        };
        match self.tasks.try_borrow_mut() {
            Ok(mut tasks) => tasks.set(id, body),
            // Created from inside a process: the scheduler loop owns `tasks`.
            Err(_) => {
                self.spawned.borrow_mut().push((id, body));
                self.has_spawned.set(true);
                self.urgent.set(URGENT);
            }
        }
        self.proc_names.borrow_mut().set(id, name);
        if method {
            self.has_methods.set(true);
        }
        let mut s = self.sched.borrow_mut();
        let meta = Meta {
            flags: if method && !dont_initialize {
                SCHEDULED
            } else {
                0
            },
            method,
            done: false,
            daemon,
            waiting: WaitOn::Nothing,
            gen: 0,
            woke: NO_EVENT,
            and_left: 0,
            timeout: NO_EVENT,
            events_and_timeout: false,
            timed_out: false,
            static_waiting: false,
            sync_reset: false,
            group: NO_GROUP,
            group_index: 0,
            incarnation: 0,
        };
        if reused.is_some() {
            let m = &mut s.meta[id as usize];
            // The slot's wait generation goes on counting: waiter entries left by its
            // earlier processes stay stale.
            let gen = m.gen.wrapping_add(1);
            let incarnation = m.incarnation.wrapping_add(1);
            *m = Meta {
                gen,
                incarnation,
                ..meta
            };
        } else {
            s.meta.push(meta);
        }
        if !dont_initialize {
            if method {
                s.runnable_methods.push(id);
            } else {
                s.runnable.push(id);
            }
            self.attention.set(true);
        }
        id
    }

    /// Make method `p` statically sensitive to event `e` alone: a member of the event's
    /// method group while every method sensitive to `e` so far is one (and the group is not
    /// pending), else sensitive as any method.
    pub(crate) fn join_group(&self, p: ProcId, e: EventId) {
        let mut evs = self.events.borrow_mut();
        let mut s = self.sched.borrow_mut();
        let s = &mut *s;
        let ev = &mut evs[e as usize];
        let joins = ev.grouped as usize == ev.methods.len()
            && (ev.group == NO_GROUP || !s.groups[ev.group as usize].pending);
        if joins {
            if ev.group == NO_GROUP {
                ev.group = u32::try_from(s.groups.len()).expect("tlm: too many method groups");
                s.groups.push(Group {
                    event: e,
                    clean: true,
                    pending: false,
                });
            }
            let m = &mut s.meta[p as usize];
            m.group = ev.group;
            m.group_index = ev.grouped;
            if m.flags != 0 {
                s.groups[ev.group as usize].clean = false;
            }
            ev.grouped += 1;
        }
        ev.methods.push(p);
    }

    /// A thread returned: its slot is free for a later process.
    pub(crate) fn free_slot(&self, p: ProcId) {
        self.free_slots.borrow_mut().push(p);
    }

    /// Forget what slot `p`'s last process left (its static sensitivity, its gate, its
    /// factory, its per-process events) before a new process takes it.
    fn clear_slot(&self, p: ProcId) {
        let aux = {
            let mut aux = self.aux.borrow_mut();
            aux.get_mut(p as usize).map(std::mem::take)
        };
        if let Some(aux) = aux {
            let mut evs = self.events.borrow_mut();
            for e in aux.statics {
                evs[e as usize].threads.retain(|&q| q != p);
            }
        }
        let gate = self.parked.borrow_mut().remove(&p);
        drop(gate);
        if let Some(f) = self.factories.borrow_mut().get_mut(p as usize) {
            let old = f.take();
            drop(old);
        }
    }

    /// The slot of process `p`, or `None` if that process ended and a later one took the
    /// slot.
    #[inline]
    pub(crate) fn slot(&self, p: super::ProcessId) -> Option<ProcId> {
        let s = self.sched.borrow();
        (s.meta.get(p.slot as usize).map(|m| m.incarnation) == Some(p.inc)).then_some(p.slot)
    }

    /// The handle of the process in slot `p` now.
    #[inline]
    pub(crate) fn process_id(&self, p: ProcId) -> super::ProcessId {
        super::ProcessId {
            slot: p,
            inc: self.sched.borrow().meta[p as usize].incarnation,
        }
    }

    /// Called at the start of each activation of method `p`.
    #[inline(always)]
    pub(crate) fn method_started(&self, p: ProcId) {
        let mut s = self.sched.borrow_mut();
        let m = &mut s.meta[p as usize];
        // The trigger that ran it is consumed: a `next_trigger` of this activation starts a
        // new dynamic sensitivity (the previous one's stale entries are skipped).
        m.flags &= !(SCHEDULED | DYNAMIC);
        m.gen = m.gen.wrapping_add(1);
    }

    /// Apply channel updates until none is left: in request order, or in
    /// [`DeltaOrder::Reference`] the last requested first (as the reference kernel's update
    /// list, which each request joins at its head), the FIFO wake-ups of
    /// [`Sched::update_wakes`] taking their places among them (the scheduler loop makes the
    /// rest after this).
    pub(crate) fn update_phase(&self) {
        loop {
            let mut batch = {
                let spare = std::mem::take(&mut *self.updates_spare.borrow_mut());
                std::mem::replace(&mut *self.updates.borrow_mut(), spare)
            };
            self.has_updates.set(false);
            if batch.is_empty() {
                *self.updates_spare.borrow_mut() = batch;
                return;
            }
            if self.updates_unsorted.replace(false) {
                batch.sort_unstable_by_key(|&(stamp, _)| stamp);
            }
            if self.reference {
                for &(stamp, ref ch) in batch.iter().rev() {
                    {
                        let mut s = self.sched.borrow_mut();
                        if !s.update_wakes.is_empty() {
                            s.flush_update_wakes(Some(stamp));
                        }
                    }
                    ch.update(self);
                }
            } else {
                for (_, ch) in batch.iter() {
                    ch.update(self);
                }
            }
            batch.clear();
            *self.updates_spare.borrow_mut() = batch;
        }
    }
}
