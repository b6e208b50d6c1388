//! [`Event`]: immediate, delta and timed notification, cancel, wait.

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll};

use crate::kernel::{EventId, ProcId, SimHandle};
use crate::time::SimTime;

/// An event (SystemC `sc_event`). Clones refer to the same event.
///
/// At most one notification is pending at a time: a delta notification overrides a timed one,
/// an earlier timed notification overrides a later one, and an immediate notification cancels
/// whatever is pending (SystemC rules).
#[derive(Clone)]
pub struct Event {
    pub(crate) h: SimHandle,
    pub(crate) id: EventId,
}

impl Event {
    /// A new event with a hierarchical name (used in deadlock reports).
    pub fn new(h: &SimHandle, name: &str) -> Event {
        Event {
            h: h.clone(),
            id: h.k.new_event(name),
        }
    }
    /// The event's name.
    pub fn name(&self) -> String {
        self.h.k.event_name(self.id).to_string()
    }
    /// Immediate notification: waiting processes become runnable in the current evaluation
    /// phase. Cancels a pending notification.
    pub fn notify(&self) {
        self.h.k.notify_immediate(self.id);
    }
    /// Delta notification: waiters run in the next delta cycle.
    pub fn notify_delta(&self) {
        self.h.k.notify_delta(self.id);
    }
    /// Timed notification after `dt` (a delta notification if `dt` is zero).
    pub fn notify_after(&self, dt: SimTime) {
        self.h.k.notify_after(self.id, dt);
    }
    /// Cancel a pending delta or timed notification.
    pub fn cancel(&self) {
        self.h.k.cancel(self.id);
    }
    /// Whether a delta or timed notification is pending.
    pub fn is_pending(&self) -> bool {
        self.h.k.event_pending(self.id)
    }
    /// Suspend the calling process until the event triggers.
    pub fn wait(&self) -> EventWait<'_> {
        EventWait {
            ev: self,
            armed: None,
        }
    }
    /// Whether the event triggered in the current delta cycle (SystemC
    /// `sc_event::triggered`): after a wait on an or-list, tells which events woke it.
    pub fn triggered(&self) -> bool {
        self.h.k.event_triggered(self.id)
    }
}

/// Future returned by [`Event::wait`].
#[must_use = "futures do nothing unless awaited"]
pub struct EventWait<'a> {
    ev: &'a Event,
    /// The process and its wait generation once registered.
    armed: Option<(ProcId, u32)>,
}

impl Future for EventWait<'_> {
    type Output = ();
    fn poll(mut self: Pin<&mut Self>, _cx: &mut Context<'_>) -> Poll<()> {
        let this = &mut *self;
        let id = this.ev.id;
        this.ev
            .h
            .k
            .poll_wait(&mut this.armed, |k, p| k.wait_on_one(p, id))
    }
}
