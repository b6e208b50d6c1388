//! [`Barrier`]: threads wait until a given number of them have arrived (the `sc_barrier`
//! of the SystemC dynamic-process examples).

use std::cell::Cell;
use std::rc::Rc;

use crate::event::Event;
use crate::kernel::SimHandle;
use crate::time::SimTime;

/// A barrier for `n` arrivals. Clones refer to the same barrier.
///
/// [`wait`](Barrier::wait) blocks until the `n`-th arrival, which releases everyone in the
/// next delta cycle (itself included).
///
/// ```
/// use tlm::{Barrier, SimTime, Simulation};
/// use std::{cell::RefCell, rc::Rc};
///
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let b = Barrier::new(&h, "top.sync", 2);
/// let log = Rc::new(RefCell::new(Vec::new()));
/// for (name, ns) in [("early", 1), ("late", 4)] {
///     let (b, hh, l) = (b.clone(), h.clone(), log.clone());
///     sim.spawn(&format!("top.{name}"), async move {
///         hh.wait(SimTime::from_ns(ns)).await;
///         b.wait().await;
///         l.borrow_mut().push(format!("{name} at {}", hh.now()));
///     });
/// }
/// sim.run().unwrap();
/// assert_eq!(*log.borrow(), ["early at 4 ns", "late at 4 ns"]);
/// ```
#[derive(Clone)]
pub struct Barrier {
    left: Rc<Cell<u32>>,
    released: Event,
}

impl Barrier {
    /// A barrier for `n` arrivals.
    pub fn new(h: &SimHandle, name: &str, n: u32) -> Barrier {
        Barrier {
            left: Rc::new(Cell::new(n)),
            released: Event::new(h, &format!("{name}.released")),
        }
    }
    /// Arrive and wait for the others.
    pub async fn wait(&self) {
        let left = self.left.get().saturating_sub(1);
        self.left.set(left);
        if left == 0 {
            self.released.notify_after(SimTime::ZERO);
        }
        self.released.wait().await;
    }
}
