//! Event lists (SystemC `sc_event_or_list`, `sc_event_and_list`) and waits with a time-out.
//!
//! `&a | &b` is an or-list: a wait on it ends when any of its events triggers. `&a & &b` is
//! an and-list: a wait on it ends once every event has triggered (in any delta cycles, each
//! at least once since the wait began). [`SimHandle::wait_timeout`] (SystemC
//! `wait(t, e)`) also ends when the delay elapses and tells which came first.
//!
//! ```
//! use tlm::{Event, SimTime, Simulation};
//! use std::{cell::RefCell, rc::Rc};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let (a, b) = (Event::new(&h, "top.a"), Event::new(&h, "top.b"));
//! let log = Rc::new(RefCell::new(Vec::new()));
//! let (a2, b2, h2, l) = (a.clone(), b.clone(), h.clone(), log.clone());
//! sim.spawn("top.waiter", async move {
//!     (&a2 | &b2).wait().await;                 // b fires first, at 2 ns
//!     l.borrow_mut().push((h2.now(), b2.triggered()));
//!     (&a2 & &b2).wait().await;                 // both again: a at 5 ns, b at 7 ns
//!     l.borrow_mut().push((h2.now(), a2.triggered()));
//!     let timed_out = h2.wait_timeout(SimTime::from_ns(1), &a2).await;
//!     l.borrow_mut().push((h2.now(), timed_out));
//! });
//! let (a3, b3, h3) = (a.clone(), b.clone(), h.clone());
//! sim.spawn("top.driver", async move {
//!     b3.notify_after(SimTime::from_ns(2));
//!     h3.wait(SimTime::from_ns(5)).await;
//!     a3.notify();
//!     b3.notify_after(SimTime::from_ns(2));
//! });
//! sim.run().unwrap();
//! let ns = SimTime::from_ns;
//! assert_eq!(*log.borrow(), [(ns(2), true), (ns(7), false), (ns(8), true)]);
//! ```

use std::future::Future;
use std::ops::{BitAnd, BitAndAssign, BitOr, BitOrAssign};
use std::pin::Pin;
use std::task::{Context, Poll};

use crate::event::Event;
use crate::kernel::{EventId, ProcId, SimHandle};
use crate::time::SimTime;

/// Events a wait ends on when any of them triggers (`&a | &b | &c`).
#[derive(Clone)]
pub struct EventOrList {
    h: SimHandle,
    ids: Vec<EventId>,
}

/// Events a wait ends on once all of them have triggered (`&a & &b & &c`).
#[derive(Clone)]
pub struct EventAndList {
    h: SimHandle,
    ids: Vec<EventId>,
}

/// The constructor and size queries both list kinds share.
macro_rules! list_basics {
    ($list:ident) => {
        impl $list {
            /// A list of one event.
            pub fn new(e: &Event) -> $list {
                $list {
                    h: e.h.clone(),
                    ids: vec![e.id],
                }
            }
            /// The number of events in the list (an event given twice counts once).
            pub fn len(&self) -> usize {
                self.ids.len()
            }
            /// Whether the list is empty (never: a list is made from at least one event).
            pub fn is_empty(&self) -> bool {
                self.ids.is_empty()
            }
        }
    };
}

list_basics!(EventOrList);
list_basics!(EventAndList);

impl EventOrList {
    /// Suspend the calling process until one of the events triggers.
    pub fn wait(&self) -> ListWait<'_> {
        ListWait::new(&self.h, &self.ids, false, None)
    }
}

impl EventAndList {
    /// Suspend the calling process until every event has triggered.
    pub fn wait(&self) -> ListWait<'_> {
        ListWait::new(&self.h, &self.ids, true, None)
    }
}

fn push_unique(ids: &mut Vec<EventId>, id: EventId) {
    if !ids.contains(&id) {
        ids.push(id);
    }
}

impl BitOr for &Event {
    type Output = EventOrList;
    fn bitor(self, rhs: &Event) -> EventOrList {
        EventOrList::new(self) | rhs
    }
}

impl BitOr<&Event> for EventOrList {
    type Output = EventOrList;
    fn bitor(mut self, rhs: &Event) -> EventOrList {
        push_unique(&mut self.ids, rhs.id);
        self
    }
}

impl BitAnd for &Event {
    type Output = EventAndList;
    fn bitand(self, rhs: &Event) -> EventAndList {
        EventAndList::new(self) & rhs
    }
}

impl BitAnd<&Event> for EventAndList {
    type Output = EventAndList;
    fn bitand(mut self, rhs: &Event) -> EventAndList {
        push_unique(&mut self.ids, rhs.id);
        self
    }
}

impl BitOr<&EventOrList> for EventOrList {
    type Output = EventOrList;
    fn bitor(mut self, rhs: &EventOrList) -> EventOrList {
        for &id in &rhs.ids {
            push_unique(&mut self.ids, id);
        }
        self
    }
}

impl BitOr<EventOrList> for EventOrList {
    type Output = EventOrList;
    fn bitor(self, rhs: EventOrList) -> EventOrList {
        self | &rhs
    }
}

impl BitOr<EventOrList> for &Event {
    type Output = EventOrList;
    fn bitor(self, rhs: EventOrList) -> EventOrList {
        EventOrList::new(self) | &rhs
    }
}

impl BitOrAssign<&Event> for EventOrList {
    fn bitor_assign(&mut self, rhs: &Event) {
        push_unique(&mut self.ids, rhs.id);
    }
}

impl BitAnd<&EventAndList> for EventAndList {
    type Output = EventAndList;
    fn bitand(mut self, rhs: &EventAndList) -> EventAndList {
        for &id in &rhs.ids {
            push_unique(&mut self.ids, id);
        }
        self
    }
}

impl BitAnd<EventAndList> for EventAndList {
    type Output = EventAndList;
    fn bitand(self, rhs: EventAndList) -> EventAndList {
        self & &rhs
    }
}

impl BitAnd<EventAndList> for &Event {
    type Output = EventAndList;
    fn bitand(self, rhs: EventAndList) -> EventAndList {
        EventAndList::new(self) & &rhs
    }
}

impl BitAndAssign<&Event> for EventAndList {
    fn bitand_assign(&mut self, rhs: &Event) {
        push_unique(&mut self.ids, rhs.id);
    }
}

impl From<&Event> for EventOrList {
    fn from(e: &Event) -> EventOrList {
        EventOrList::new(e)
    }
}

impl From<&Event> for EventAndList {
    fn from(e: &Event) -> EventAndList {
        EventAndList::new(e)
    }
}

/// What a wait with a time-out ([`SimHandle::wait_timeout`]) can wait on: an event, an
/// or-list or an and-list.
pub trait WaitTarget {
    /// The events, and whether all of them must trigger.
    #[doc(hidden)]
    fn events(&self) -> (Vec<u32>, bool);
    /// Calls `f` with the events and whether all must trigger, without allocating where
    /// the target holds them already (one event).
    #[doc(hidden)]
    fn with_events(&self, f: &mut dyn FnMut(&[u32], bool)) {
        let (ids, all) = self.events();
        f(&ids, all)
    }
}

impl WaitTarget for Event {
    fn events(&self) -> (Vec<u32>, bool) {
        (vec![self.id], false)
    }
    fn with_events(&self, f: &mut dyn FnMut(&[u32], bool)) {
        f(&[self.id], false)
    }
}

impl WaitTarget for EventOrList {
    fn events(&self) -> (Vec<u32>, bool) {
        (self.ids.clone(), false)
    }
}

impl WaitTarget for EventAndList {
    fn events(&self) -> (Vec<u32>, bool) {
        (self.ids.clone(), true)
    }
}

impl<T: WaitTarget + ?Sized> WaitTarget for &T {
    fn events(&self) -> (Vec<u32>, bool) {
        (**self).events()
    }
    fn with_events(&self, f: &mut dyn FnMut(&[u32], bool)) {
        (**self).with_events(f)
    }
}

impl SimHandle {
    /// Suspend the calling process until `target` is satisfied or `dt` has elapsed
    /// (SystemC `wait(t, e)`); the output is `true` when the time-out came first.
    pub fn wait_timeout(&self, dt: SimTime, target: impl WaitTarget) -> ListWait<'_> {
        let (ids, all) = target.events();
        ListWait::new(self, &ids, all, Some(dt))
    }
}

/// Future of a wait on an event list, possibly with a time-out; its output is `true` when
/// the time-out ended the wait.
#[must_use = "futures do nothing unless awaited"]
pub struct ListWait<'a> {
    h: &'a SimHandle,
    /// Events still to wait for (all of them, for an or-list).
    ids: Vec<EventId>,
    all: bool,
    timeout: Option<SimTime>,
    /// The process and its wait generation once registered.
    armed: Option<(ProcId, u32)>,
}

impl<'a> ListWait<'a> {
    fn new(h: &'a SimHandle, ids: &[EventId], all: bool, timeout: Option<SimTime>) -> Self {
        ListWait {
            h,
            ids: ids.to_vec(),
            all,
            timeout,
            armed: None,
        }
    }
}

impl Future for ListWait<'_> {
    type Output = bool;
    fn poll(mut self: Pin<&mut Self>, _cx: &mut Context<'_>) -> Poll<bool> {
        let k = &self.h.k;
        let p = match self.armed {
            None => k.current(),
            Some((p, gen)) => {
                let Some(woke) = k.wait_over(p, gen) else {
                    return Poll::Pending;
                };
                if self.timeout.is_some() && k.finish_timeout(p, woke) {
                    return Poll::Ready(true);
                }
                return Poll::Ready(false);
            }
        };
        let gen = k.wait_on_list(p, &self.ids, self.all, self.timeout);
        self.armed = Some((p, gen));
        Poll::Pending
    }
}
