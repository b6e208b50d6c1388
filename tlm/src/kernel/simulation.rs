//! [`Simulation`]: owns the kernel; spawning, limits and runs.

use std::future::Future;
use std::rc::Rc;

use super::error::{Blocked, Limits, RunStats, SimError};
use super::handle::{ProcessId, SimHandle};
use super::state::Kernel;
use crate::event::Event;
use crate::time::SimTime;

/// A simulation: owns the kernel, its processes and channels.
pub struct Simulation {
    h: SimHandle,
}

impl Default for Simulation {
    fn default() -> Self {
        Simulation::new()
    }
}

impl Simulation {
    /// An empty simulation at time zero.
    pub fn new() -> Simulation {
        Simulation {
            h: SimHandle {
                k: Rc::new(Kernel::new()),
            },
        }
    }
    /// A handle for processes and channel constructors.
    pub fn handle(&self) -> SimHandle {
        self.h.clone()
    }
    /// Current simulated time.
    pub fn now(&self) -> SimTime {
        self.h.now()
    }
    /// See [`SimHandle::spawn`].
    pub fn spawn<F: Future<Output = ()> + 'static>(&self, name: &str, fut: F) -> ProcessId {
        self.h.spawn(name, fut)
    }
    /// See [`SimHandle::spawn_daemon`].
    pub fn spawn_daemon<F: Future<Output = ()> + 'static>(&self, name: &str, fut: F) -> ProcessId {
        self.h.spawn_daemon(name, fut)
    }
    /// See [`SimHandle::method`].
    pub fn method<'a, F: FnMut() + 'static>(
        &self,
        name: &str,
        sensitivity: impl IntoIterator<Item = &'a Event>,
        f: F,
    ) -> ProcessId {
        self.h.method(name, sensitivity, f)
    }
    /// Set the limits that apply to each later run.
    pub fn set_limits(&mut self, limits: Limits) {
        self.h.k.max_time.set(limits.max_time);
        self.h
            .k
            .max_events
            .set(limits.max_events.unwrap_or(u64::MAX));
    }
    /// Run until no notification is left or a process calls [`SimHandle::stop`].
    ///
    /// Can be called again after spawning processes or writing into FIFOs from outside.
    pub fn run(&mut self) -> Result<RunStats, SimError> {
        self.h.k.run(None)
    }
    /// Like [`run`](Self::run), but process no notification later than `t`; time is then `t`
    /// (unless stopped earlier).
    pub fn run_until(&mut self, t: SimTime) -> Result<RunStats, SimError> {
        self.h.k.run(Some(t))
    }
    /// Every process that is blocked now on a FIFO or an event.
    pub fn blocked(&self) -> Vec<Blocked> {
        self.h.k.blocked()
    }
}

impl Drop for Simulation {
    fn drop(&mut self) {
        self.h.k.clear();
    }
}
