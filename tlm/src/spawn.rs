//! [`ProcessBuilder`]: processes with static sensitivity and spawn options (SystemC
//! `sensitive <<`, `dont_initialize`, `sc_spawn` with `sc_spawn_options`), static waits,
//! `next_trigger`, termination events and joins.
//!
//! ```
//! use tlm::{Event, SimTime, Simulation};
//! use std::{cell::RefCell, rc::Rc};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let tick = Event::new(&h, "top.tick");
//! let log = Rc::new(RefCell::new(Vec::new()));
//! // SC_THREAD with `sensitive << tick; dont_initialize();`: `wait_sensitive` is `wait()`.
//! let (hh, l) = (h.clone(), log.clone());
//! let worker = h.process("top.worker").sensitive(&tick).dont_initialize().thread(async move {
//!     l.borrow_mut().push(format!("tick at {}", hh.now()));
//!     hh.wait_sensitive().await;
//!     l.borrow_mut().push(format!("tick at {}", hh.now()));
//! });
//! // SC_METHOD with dynamic sensitivity: `next_trigger` replaces the static list once.
//! let (hh, l) = (h.clone(), log.clone());
//! h.process("top.poller").method(move || {
//!     l.borrow_mut().push(format!("poll at {}", hh.now()));
//!     if hh.now() < SimTime::from_ns(3) {
//!         hh.next_trigger_after(SimTime::from_ns(3));
//!     }
//! });
//! let (hh, t, l) = (h.clone(), tick.clone(), log.clone());
//! sim.spawn("top.driver", async move {
//!     t.notify_after(SimTime::from_ns(1));
//!     hh.wait(SimTime::from_ns(2)).await;
//!     t.notify();
//!     hh.join(worker).await;                    // SystemC sc_join / wait(handle.terminated_event())
//!     l.borrow_mut().push(format!("joined at {}", hh.now()));
//! });
//! sim.run().unwrap();
//! assert_eq!(
//!     *log.borrow(),
//!     ["poll at 0 ps", "tick at 1 ns", "tick at 2 ns", "joined at 2 ns", "poll at 3 ns"]
//! );
//! ```

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll};

use crate::event::Event;
use crate::event_list::WaitTarget;
use crate::kernel::{Body, ProcEvent, ProcessId, SimHandle};
use crate::signal::Signal;
use crate::time::SimTime;

/// Options of a process to create ([`SimHandle::process`]).
#[must_use = "a builder does nothing until `thread` or `method` is called"]
pub struct ProcessBuilder<'a> {
    h: &'a SimHandle,
    name: String,
    sensitivity: Vec<u32>,
    dont_initialize: bool,
    daemon: bool,
    /// Reset signals: the signal, its active level, whether asynchronous.
    pub(crate) resets: Vec<(Signal<bool>, bool, bool)>,
}

impl<'a> ProcessBuilder<'a> {
    pub(crate) fn handle(&self) -> &'a SimHandle {
        self.h
    }
    /// Add `e` to the static sensitivity.
    pub fn sensitive(mut self, e: &Event) -> Self {
        if !self.sensitivity.contains(&e.id) {
            self.sensitivity.push(e.id);
        }
        self
    }
    /// Add every event of `events` to the static sensitivity.
    pub fn sensitive_to<'e>(mut self, events: impl IntoIterator<Item = &'e Event>) -> Self {
        for e in events {
            self = self.sensitive(e);
        }
        self
    }
    /// Do not make the process runnable at creation: it first runs when its static
    /// sensitivity triggers (SystemC `dont_initialize`).
    pub fn dont_initialize(mut self) -> Self {
        self.dont_initialize = true;
        self
    }
    /// A thread blocked when a run ends is idle, not deadlocked ([`SimHandle::spawn_daemon`]).
    pub fn daemon(mut self) -> Self {
        self.daemon = true;
        self
    }
    /// Create a thread process (SC_THREAD); [`SimHandle::wait_sensitive`] waits on its static
    /// sensitivity.
    pub fn thread<F: Future<Output = ()> + 'static>(self, fut: F) -> ProcessId {
        let k = &self.h.k;
        let id = k.add_process_with(
            &self.name,
            Body::Thread(Box::pin(fut)),
            self.daemon,
            self.dont_initialize,
        );
        if !self.sensitivity.is_empty() {
            k.set_static(id, self.sensitivity);
            if self.dont_initialize {
                // A thread that has not run yet waits on its static sensitivity.
                k.wait_static(id);
            }
        }
        k.process_id(id)
    }
    /// Create a method process (SC_METHOD) statically sensitive to the events given.
    pub fn method<F: FnMut() + 'static>(self, f: F) -> ProcessId {
        self.h
            .add_method(&self.name, self.sensitivity, self.dont_initialize, f)
    }
}

impl SimHandle {
    /// Start building a process named `name` (static sensitivity, `dont_initialize`).
    pub fn process(&self, name: &str) -> ProcessBuilder<'_> {
        ProcessBuilder {
            h: self,
            name: name.to_string(),
            sensitivity: Vec::new(),
            dont_initialize: false,
            daemon: false,
            resets: Vec::new(),
        }
    }
    /// Suspend the calling thread until an event of its static sensitivity triggers
    /// (SystemC `wait()`).
    pub fn wait_sensitive(&self) -> StaticWait<'_> {
        StaticWait {
            h: self,
            armed: None,
        }
    }
    /// Like [`wait_sensitive`](Self::wait_sensitive), `n` times (SystemC `wait(n)`).
    pub async fn wait_sensitive_n(&self, n: u32) {
        for _ in 0..n {
            self.wait_sensitive().await;
        }
    }
    /// From a method: its next activation comes from `target` (one event, an or-list or an
    /// and-list),
    /// not from its static sensitivity (SystemC `next_trigger(e)`). A later call in the
    /// same activation replaces this one.
    pub fn next_trigger(&self, target: impl WaitTarget) {
        target.with_events(&mut |ids, all| self.k.next_trigger(self.k.current(), ids, all, None));
    }
    /// From a method: its next activation comes from its static sensitivity again, undoing
    /// an earlier `next_trigger` of this activation (SystemC `next_trigger()`).
    pub fn next_trigger_static(&self) {
        self.k.next_trigger_static(self.k.current());
    }
    /// From a method: its next activation comes after `dt` (SystemC `next_trigger(t)`).
    pub fn next_trigger_after(&self, dt: SimTime) {
        self.k.next_trigger(self.k.current(), &[], false, Some(dt));
    }
    /// From a method: its next activation comes from `target` or after `dt`, whichever is
    /// first (SystemC `next_trigger(t, e)`).
    pub fn next_trigger_timeout(&self, dt: SimTime, target: impl WaitTarget) {
        target
            .with_events(&mut |ids, all| self.k.next_trigger(self.k.current(), ids, all, Some(dt)));
    }
    /// Whether the calling process's last activation came from the time-out of its wait or
    /// `next_trigger` (SystemC `timed_out()`).
    pub fn timed_out(&self) -> bool {
        self.k.timed_out(self.k.current())
    }
    /// The event notified (immediately) when process `p` terminates (SystemC
    /// `sc_process_handle::terminated_event`).
    pub fn terminated_event(&self, p: ProcessId) -> Event {
        Event {
            h: self.clone(),
            id: self.k.proc_event_of(p, ProcEvent::Terminated),
        }
    }
    /// The event notified (immediately) each time process `p` is reset: by
    /// [`reset`](Self::reset), by a reset signal, or on resuming while synchronous reset is
    /// on (SystemC `sc_process_handle::reset_event`).
    pub fn reset_event(&self, p: ProcessId) -> Event {
        Event {
            h: self.clone(),
            id: self.k.proc_event_of(p, ProcEvent::Reset),
        }
    }
    /// Suspend the calling process until process `p` has terminated (at once if it has).
    pub fn join(&self, p: ProcessId) -> Join<'_> {
        Join {
            h: self,
            p,
            wait: None,
        }
    }
}

/// Future returned by [`SimHandle::wait_sensitive`].
#[must_use = "futures do nothing unless awaited"]
pub struct StaticWait<'a> {
    h: &'a SimHandle,
    armed: Option<(u32, u32)>,
}

impl Future for StaticWait<'_> {
    type Output = ();
    fn poll(mut self: Pin<&mut Self>, _cx: &mut Context<'_>) -> Poll<()> {
        let this = &mut *self;
        this.h.k.poll_wait(&mut this.armed, |k, p| k.wait_static(p))
    }
}

/// Future returned by [`SimHandle::join`].
#[must_use = "futures do nothing unless awaited"]
pub struct Join<'a> {
    h: &'a SimHandle,
    p: ProcessId,
    wait: Option<Pin<Box<dyn Future<Output = ()> + 'a>>>,
}

impl Future for Join<'_> {
    type Output = ();
    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        if self.wait.is_none() {
            if self.h.is_done(self.p) {
                return Poll::Ready(());
            }
            let ev = self.h.terminated_event(self.p);
            self.wait = Some(Box::pin(async move { ev.wait().await }));
        }
        self.wait.as_mut().expect("set above").as_mut().poll(cx)
    }
}
