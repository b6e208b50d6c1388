//! [`Mutex`]: a mutual-exclusion channel with `sc_mutex` semantics.

use std::cell::Cell;

use crate::event::Event;
use crate::kernel::{ProcessId, SimHandle};

/// A mutex owned by at most one process (SystemC `sc_mutex`). Clones refer to the same
/// mutex.
///
/// [`lock`](Mutex::lock) waits while another process owns it; [`unlock`](Mutex::unlock) by
/// the owner frees it and notifies the waiters immediately (they compete again for it, the
/// first to run wins).
///
/// ```
/// use tlm::{Mutex, SimTime, Simulation};
/// use std::{cell::RefCell, rc::Rc};
///
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let m = Mutex::new(&h, "top.bus_lock");
/// let log = Rc::new(RefCell::new(Vec::new()));
/// for (name, hold) in [("a", 3), ("b", 1)] {
///     let (m, hh, l) = (m.clone(), h.clone(), log.clone());
///     sim.spawn(&format!("top.{name}"), async move {
///         m.lock().await;
///         l.borrow_mut().push(format!("{name} owns at {}", hh.now()));
///         hh.wait(SimTime::from_ns(hold)).await;
///         assert!(m.unlock());
///     });
/// }
/// sim.run().unwrap();
/// assert_eq!(*log.borrow(), ["a owns at 0 ps", "b owns at 3 ns"]);
/// ```
#[derive(Clone)]
pub struct Mutex {
    h: SimHandle,
    owner: std::rc::Rc<Cell<Option<ProcessId>>>,
    free: Event,
}

impl Mutex {
    /// A free mutex.
    pub fn new(h: &SimHandle, name: &str) -> Mutex {
        Mutex {
            h: h.clone(),
            owner: Default::default(),
            free: Event::new(h, &format!("{name}.free")),
        }
    }
    /// Take the mutex, waiting while another process owns it (at once if the caller owns
    /// it already).
    pub async fn lock(&self) {
        let me = self.me();
        if self.owner.get() == Some(me) {
            return;
        }
        while self.owner.get().is_some() {
            self.free.wait().await;
        }
        self.owner.set(Some(me));
    }
    /// Take the mutex if it is free (or the caller owns it); `false` if another owns it.
    pub fn try_lock(&self) -> bool {
        let me = self.me();
        match self.owner.get() {
            Some(o) if o != me => false,
            _ => {
                self.owner.set(Some(me));
                true
            }
        }
    }
    /// Free the mutex; `false` (and nothing happens) unless the caller owns it.
    pub fn unlock(&self) -> bool {
        if self.owner.get() != Some(self.me()) {
            return false;
        }
        self.owner.set(None);
        self.free.notify();
        true
    }
    /// Whether a process owns the mutex.
    pub fn is_locked(&self) -> bool {
        self.owner.get().is_some()
    }
    fn me(&self) -> ProcessId {
        self.h
            .current_process_id()
            .expect("tlm: Mutex used outside a process")
    }
}
