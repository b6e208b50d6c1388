//! Dynamic sensitivity: a process waiting on one event, on any of several events, with a
//! time-out, or on its static sensitivity; `next_trigger` for methods; the per-process
//! time-out and termination events.

use super::process::{EventId, Meta, ProcId, WaitOn};
use super::state::{Kernel, ProcAux};
use crate::time::SimTime;

/// An event's waiter list is pruned of stale entries (or-list members that another event
/// already woke) when it reaches a power of two at least this long, so that an event that
/// never triggers does not accumulate entries.
const PRUNE_FROM: usize = 16;

/// Add `(p, gen)` to an event's waiter list `w`, first pruning its stale entries when it
/// has reached a power of two of at least [`PRUNE_FROM`] (`meta`: every process's flags).
#[inline(always)]
fn add_waiter(w: &mut Vec<(ProcId, u32)>, meta: &[Meta], p: ProcId, gen: u32) {
    if w.len() >= PRUNE_FROM && w.len().is_power_of_two() {
        w.retain(|&(q, g)| meta[q as usize].gen == g);
    }
    w.push((p, gen));
}

/// Which per-process event.
#[derive(Clone, Copy)]
pub(crate) enum ProcEvent {
    Timeout,
    Terminated,
    Reset,
}

impl Kernel {
    fn with_aux<R>(&self, p: ProcId, f: impl FnOnce(&mut ProcAux) -> R) -> R {
        let mut aux = self.aux.borrow_mut();
        let i = p as usize;
        if aux.len() <= i {
            aux.resize(i + 1, ProcAux::default());
        }
        f(&mut aux[i])
    }

    /// The time-out or termination event of process `p`, created on first use.
    pub(crate) fn proc_event(&self, p: ProcId, which: ProcEvent) -> EventId {
        let existing = self.with_aux(p, |a| match which {
            ProcEvent::Timeout => a.timeout,
            ProcEvent::Terminated => a.terminated,
            ProcEvent::Reset => a.reset,
        });
        if let Some(e) = existing {
            return e;
        }
        let name = self.proc_names.borrow().get(p).to_string();
        let e = match which {
            ProcEvent::Timeout => self.new_event(&format!("{name}.timeout")),
            ProcEvent::Terminated => self.new_event(&format!("{name}.terminated")),
            ProcEvent::Reset => self.new_event(&format!("{name}.reset")),
        };
        self.with_aux(p, |a| match which {
            ProcEvent::Timeout => a.timeout = Some(e),
            ProcEvent::Terminated => a.terminated = Some(e),
            ProcEvent::Reset => a.reset = Some(e),
        });
        if let ProcEvent::Timeout = which {
            self.sched.borrow_mut().meta[p as usize].timeout = e;
        }
        e
    }

    /// [`Kernel::proc_event`] of the process `p` names; for a process that ended and whose
    /// slot a later process took, an event that never triggers.
    pub(crate) fn proc_event_of(&self, p: super::ProcessId, which: ProcEvent) -> EventId {
        match self.slot(p) {
            Some(slot) => self.proc_event(slot, which),
            None => self.new_event("tlm.ended_process"),
        }
    }

    /// Notify (immediately) the reset event of `p`, if one was asked for.
    pub(crate) fn notify_reset_event(&self, p: ProcId) {
        let e = self.aux.borrow().get(p as usize).and_then(|a| a.reset);
        if let Some(e) = e {
            self.notify_immediate(e);
        }
    }

    /// The termination event of `p` if one was asked for.
    pub(crate) fn terminated_event_if_any(&self, p: ProcId) -> Option<EventId> {
        self.aux.borrow().get(p as usize).and_then(|a| a.terminated)
    }

    /// Register process `p` as waiting on event `e` (what [`crate::Event::wait`] asks for):
    /// [`Kernel::wait_on_list`]'s registration for one event and no time-out, with the
    /// scheduler state borrowed once. Returns the wait generation: the wait is over once
    /// [`Kernel::wait_over`] says so.
    #[inline]
    pub(crate) fn wait_on_one(&self, p: ProcId, e: EventId) -> u32 {
        let mut s = self.sched.borrow_mut();
        let s = &mut *s;
        let m = &mut s.meta[p as usize];
        m.and_left = 0;
        m.events_and_timeout = false;
        m.waiting = WaitOn::Event(e);
        let gen = m.gen;
        add_waiter(
            &mut self.events.borrow_mut()[e as usize].waiters,
            &s.meta,
            p,
            gen,
        );
        gen
    }

    /// Register process `p` as waiting on an or-list of `events` (`all` false) or an
    /// and-list (`all`: the wait ends once every event has triggered) and, with `timeout`,
    /// on its time-out event notified after that delay. Returns the wait generation.
    pub(crate) fn wait_on_list(
        &self,
        p: ProcId,
        events: &[EventId],
        all: bool,
        timeout: Option<SimTime>,
    ) -> u32 {
        let n = if all { events.len() as u32 } else { 0 };
        {
            let mut s = self.sched.borrow_mut();
            let m = &mut s.meta[p as usize];
            m.and_left = n;
            m.events_and_timeout = timeout.is_some() && !events.is_empty();
        }
        let te = timeout.map(|dt| {
            let te = self.proc_event(p, ProcEvent::Timeout);
            self.cancel(te);
            self.notify_after(te, dt);
            te
        });
        self.register(p, events, te)
    }

    fn register(&self, p: ProcId, events: &[EventId], te: Option<EventId>) -> u32 {
        let gen = self.sched.borrow().meta[p as usize].gen;
        {
            let mut evs = self.events.borrow_mut();
            let s = self.sched.borrow();
            for &e in events.iter().chain(te.iter()) {
                add_waiter(&mut evs[e as usize].waiters, &s.meta, p, gen);
            }
        }
        let on = events.first().or(te.as_ref()).copied();
        self.set_waiting(p, on.map_or(WaitOn::Nothing, WaitOn::Event));
        gen
    }

    /// Poll an event wait: register it with `register` on the first poll (recording the
    /// process and its wait generation in `armed`), then ready once it is over.
    pub(crate) fn poll_wait(
        &self,
        armed: &mut Option<(ProcId, u32)>,
        register: impl FnOnce(&Kernel, ProcId) -> u32,
    ) -> std::task::Poll<()> {
        use std::task::Poll;
        match *armed {
            Some((p, gen)) => match self.wait_over(p, gen) {
                Some(_) => Poll::Ready(()),
                None => Poll::Pending,
            },
            None => {
                let p = self.current();
                *armed = Some((p, register(self, p)));
                Poll::Pending
            }
        }
    }

    /// Whether the wait of `p` registered with generation `gen` is over (an event of it
    /// triggered); `Some(event)` names the event that ended it.
    pub(crate) fn wait_over(&self, p: ProcId, gen: u32) -> Option<EventId> {
        let s = self.sched.borrow();
        let m = &s.meta[p as usize];
        (m.gen != gen).then_some(m.woke)
    }

    /// End the wait of `p` that used a time-out (cancel it if still pending) and tell whether
    /// the time-out ended it.
    pub(crate) fn finish_timeout(&self, p: ProcId, woke: EventId) -> bool {
        let te = self.proc_event(p, ProcEvent::Timeout);
        if woke == te {
            return true;
        }
        self.cancel(te);
        false
    }

    /// Set the static sensitivity of thread `p` (what [`Kernel::wait_static`] uses for
    /// `wait_sensitive`).
    pub(crate) fn set_static(&self, p: ProcId, events: Vec<EventId>) {
        {
            let mut evs = self.events.borrow_mut();
            for &e in &events {
                evs[e as usize].threads.push(p);
            }
        }
        self.with_aux(p, |a| a.statics = events);
    }

    /// Thread `p` waits on its static sensitivity; returns the wait generation (see
    /// [`Kernel::wait_over`]).
    pub(crate) fn wait_static(&self, p: ProcId) -> u32 {
        let first = self
            .aux
            .borrow()
            .get(p as usize)
            .and_then(|a| a.statics.first().copied());
        let mut s = self.sched.borrow_mut();
        let m = &mut s.meta[p as usize];
        assert!(
            first.is_some(),
            "tlm: wait_sensitive from a thread without static sensitivity"
        );
        m.static_waiting = true;
        m.and_left = 0;
        m.waiting = first.map_or(WaitOn::Nothing, WaitOn::Event);
        m.gen
    }

    /// `next_trigger` of method `p`: its next activation comes from one of `events` (or the
    /// time-out), not from its static sensitivity. A later call in the same activation
    /// replaces this one.
    pub(crate) fn next_trigger(
        &self,
        p: ProcId,
        events: &[EventId],
        all: bool,
        timeout: Option<SimTime>,
    ) {
        {
            let mut s = self.sched.borrow_mut();
            let m = &mut s.meta[p as usize];
            assert!(m.method, "tlm: next_trigger called from a thread process");
            m.gen = m.gen.wrapping_add(1);
            m.set_dynamic(true);
            s.flags_set(p);
        }
        self.wait_on_list(p, events, all, timeout);
    }

    /// `next_trigger()` of method `p`: back to its static sensitivity.
    pub(crate) fn next_trigger_static(&self, p: ProcId) {
        let te = {
            let mut s = self.sched.borrow_mut();
            let m = &mut s.meta[p as usize];
            m.gen = m.gen.wrapping_add(1);
            m.set_dynamic(false);
            m.and_left = 0;
            m.timeout
        };
        if te != super::process::NO_EVENT {
            self.cancel(te);
        }
    }

    /// Whether the last wake-up of `p` came from its time-out event (SystemC
    /// `timed_out()`).
    pub(crate) fn timed_out(&self, p: ProcId) -> bool {
        let s = self.sched.borrow();
        let m = &s.meta[p as usize];
        m.timed_out
    }
}
