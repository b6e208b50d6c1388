//! [`Semaphore`]: a counting semaphore with `sc_semaphore` semantics.

use std::cell::Cell;
use std::rc::Rc;

use crate::event::Event;
use crate::kernel::SimHandle;

/// A counting semaphore (SystemC `sc_semaphore`). Clones refer to the same semaphore.
///
/// [`wait`](Semaphore::wait) takes one unit, waiting while none is left;
/// [`post`](Semaphore::post) gives one back and notifies the waiters immediately.
///
/// ```
/// use tlm::{Semaphore, SimTime, Simulation};
/// use std::{cell::RefCell, rc::Rc};
///
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let ports = Semaphore::new(&h, "top.ports", 2);
/// let log = Rc::new(RefCell::new(Vec::new()));
/// for i in 0..3 {
///     let (s, hh, l) = (ports.clone(), h.clone(), log.clone());
///     sim.spawn(&format!("top.user{i}"), async move {
///         s.wait().await;
///         l.borrow_mut().push(format!("user{i} at {}", hh.now()));
///         hh.wait(SimTime::from_ns(5)).await;
///         s.post();
///     });
/// }
/// sim.run().unwrap();
/// assert_eq!(*log.borrow(), ["user0 at 0 ps", "user1 at 0 ps", "user2 at 5 ns"]);
/// assert_eq!(ports.value(), 2);
/// ```
#[derive(Clone)]
pub struct Semaphore {
    value: Rc<Cell<i64>>,
    free: Event,
}

impl Semaphore {
    /// A semaphore with `value` units.
    pub fn new(h: &SimHandle, name: &str, value: i64) -> Semaphore {
        Semaphore {
            value: Rc::new(Cell::new(value)),
            free: Event::new(h, &format!("{name}.free")),
        }
    }
    /// Take one unit, waiting while none is left.
    pub async fn wait(&self) {
        while self.value.get() <= 0 {
            self.free.wait().await;
        }
        self.value.set(self.value.get() - 1);
    }
    /// Take one unit if one is left; `false` otherwise.
    pub fn try_wait(&self) -> bool {
        if self.value.get() <= 0 {
            return false;
        }
        self.value.set(self.value.get() - 1);
        true
    }
    /// Give one unit back.
    pub fn post(&self) {
        self.value.set(self.value.get() + 1);
        self.free.notify();
    }
    /// The channel kind, as SystemC names it.
    pub fn kind(&self) -> &'static str {
        "sc_semaphore"
    }
    /// The units left.
    pub fn value(&self) -> i64 {
        self.value.get()
    }
}
