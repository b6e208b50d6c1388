//! [`JoinAll`]: wait until every process of a set has terminated (SystemC `sc_join`,
//! `SC_FORK` ... `SC_JOIN`).

use std::cell::RefCell;
use std::rc::Rc;

use crate::kernel::{ProcessId, SimHandle};

/// A set of processes to wait for. Clones refer to the same set.
///
/// ```
/// use tlm::{JoinAll, SimTime, Simulation};
/// use std::{cell::Cell, rc::Rc};
///
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let done_at = Rc::new(Cell::new(SimTime::ZERO));
/// let (hh, d) = (h.clone(), done_at.clone());
/// sim.spawn("top.parent", async move {
///     let join = JoinAll::new(&hh);
///     for ns in [3, 1, 2] {
///         let h2 = hh.clone();
///         join.add(hh.spawn(&format!("top.child{ns}"), async move {
///             h2.wait(SimTime::from_ns(ns)).await;
///         }));
///     }
///     join.wait().await;                       // SC_FORK ... SC_JOIN
///     d.set(hh.now());
/// });
/// sim.run().unwrap();
/// assert_eq!(done_at.get(), SimTime::from_ns(3));
/// ```
#[derive(Clone)]
pub struct JoinAll {
    h: SimHandle,
    procs: Rc<RefCell<Vec<ProcessId>>>,
}

impl JoinAll {
    /// An empty set.
    pub fn new(h: &SimHandle) -> JoinAll {
        JoinAll {
            h: h.clone(),
            procs: Rc::default(),
        }
    }
    /// Add process `p` to the set.
    pub fn add(&self, p: ProcessId) {
        self.procs.borrow_mut().push(p);
    }
    /// Processes of the set still running.
    pub fn remaining(&self) -> usize {
        let procs = self.procs.borrow();
        procs.iter().filter(|&&p| !self.h.is_done(p)).count()
    }
    /// Wait until every process of the set has terminated (woken by the last termination).
    pub async fn wait(&self) {
        let procs = self.procs.borrow().clone();
        for p in procs {
            self.h.join(p).await;
        }
    }
    /// From a thread with static sensitivity (a clocked thread): wait on it at least once,
    /// and on until every process of the set has terminated (SystemC `wait_clocked`,
    /// `SC_CJOIN`).
    pub async fn wait_clocked(&self) {
        loop {
            self.h.wait_sensitive().await;
            if self.remaining() == 0 {
                return;
            }
        }
    }
}
