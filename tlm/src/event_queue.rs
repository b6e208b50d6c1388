//! [`EventQueue`]: an event that keeps every notification (SystemC `sc_event_queue`).

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::rc::Rc;

use crate::event::Event;
use crate::kernel::SimHandle;
use crate::time::SimTime;

/// An event queue: unlike an [`Event`], which keeps at most one pending notification, it
/// keeps them all; its [`event`](EventQueue::event) triggers once for each, notifications
/// for the same time in successive delta cycles. Clones refer to the same queue.
///
/// ```
/// use tlm::{EventQueue, SimTime, Simulation};
/// use std::{cell::RefCell, rc::Rc};
///
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let q = EventQueue::new(&h, "top.irq");
/// let seen = Rc::new(RefCell::new(Vec::new()));
/// let (hh, s) = (h.clone(), seen.clone());
/// h.process("top.handler").sensitive(q.event()).dont_initialize().method(move || {
///     s.borrow_mut().push(hh.now().as_ps() / 1_000);
/// });
/// q.notify_after(SimTime::from_ns(5));
/// q.notify_after(SimTime::from_ns(2));
/// q.notify_after(SimTime::from_ns(5));
/// sim.run().unwrap();
/// assert_eq!(*seen.borrow(), [2, 5, 5]);
/// ```
#[derive(Clone)]
pub struct EventQueue {
    inner: Rc<Inner>,
}

struct Inner {
    h: SimHandle,
    e: Event,
    /// Pending notification times, earliest first.
    times: RefCell<BinaryHeap<Reverse<SimTime>>>,
}

impl EventQueue {
    /// An empty queue; `name` names its event.
    pub fn new(h: &SimHandle, name: &str) -> EventQueue {
        let inner = Rc::new(Inner {
            h: h.clone(),
            e: Event::new(h, name),
            times: RefCell::default(),
        });
        // Each trigger consumes the earliest time and notifies the next one.
        let q = inner.clone();
        h.process(&format!("{name}.fire"))
            .sensitive(&inner.e)
            .dont_initialize()
            .method(move || {
                let mut times = q.times.borrow_mut();
                if times.pop().is_none() {
                    return; // cancelled
                }
                if let Some(&Reverse(next)) = times.peek() {
                    q.e.notify_after(next - q.h.now());
                }
            });
        EventQueue { inner }
    }
    /// Add a notification after `dt` (in the next delta cycle if zero).
    pub fn notify_after(&self, dt: SimTime) {
        let t = self.inner.h.now() + dt;
        let mut times = self.inner.times.borrow_mut();
        if times.peek().is_none_or(|&Reverse(first)| t < first) {
            self.inner.e.notify_after(dt);
        }
        times.push(Reverse(t));
    }
    /// Drop every pending notification.
    pub fn cancel_all(&self) {
        self.inner.times.borrow_mut().clear();
        self.inner.e.cancel();
    }
    /// The event that triggers for each notification.
    pub fn event(&self) -> &Event {
        &self.inner.e
    }
}
