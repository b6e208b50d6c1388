//! [`Simulation`]: owns the kernel; spawning, limits and runs.

use std::future::Future;
use std::rc::Rc;

use super::error::{Blocked, Limits, Report, RunStats, SimError};
use super::handle::{ProcessId, SimHandle};
use super::order::DeltaOrder;
use super::run_loop::RunStyle;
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
    /// An empty simulation at time zero, in the default [`DeltaOrder`].
    pub fn new() -> Simulation {
        Simulation::with_order(DeltaOrder::default())
    }
    /// An empty simulation at time zero whose delta cycles run in `order`.
    ///
    /// ```
    /// use tlm::{DeltaOrder, Simulation};
    /// let sim = Simulation::with_order(DeltaOrder::Reference);
    /// assert_eq!(sim.delta_order(), DeltaOrder::Reference);
    /// ```
    pub fn with_order(order: DeltaOrder) -> Simulation {
        Simulation {
            h: SimHandle {
                k: Rc::new(Kernel::new(order)),
            },
        }
    }
    /// The order its delta cycles run in.
    pub fn delta_order(&self) -> DeltaOrder {
        if self.h.k.reference {
            DeltaOrder::Reference
        } else {
            DeltaOrder::AsMade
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
    /// Pass the kernel's warnings ([`Report`]) to `f` as they happen (none are reported
    /// without a handler).
    pub fn set_report_handler(&mut self, f: impl Fn(&Report) + 'static) {
        *self.h.k.on_report.borrow_mut() = Some(std::rc::Rc::new(f));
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
    /// Run for `dt` as SystemC's `sc_start(dt)` does: notifications earlier than `now + dt`
    /// run; those due at `now + dt` are triggered, and their processes run at the start of
    /// the next run; time is then `now + dt` (unless stopped earlier). `run_for(ZERO)`
    /// runs one delta cycle (evaluation, update, delta notification) and leaves the
    /// processes it made runnable for the next run.
    ///
    /// ```
    /// use tlm::{SimTime, Simulation};
    /// use std::{cell::Cell, rc::Rc};
    /// let mut sim = Simulation::new();
    /// let h = sim.handle();
    /// let ticks = Rc::new(Cell::new(0));
    /// let (hh, t) = (h.clone(), ticks.clone());
    /// sim.spawn("top.ticker", async move {
    ///     loop {
    ///         hh.wait(SimTime::from_ns(10)).await;
    ///         t.set(t.get() + 1);
    ///     }
    /// });
    /// sim.run_for(SimTime::from_ns(20)).unwrap();
    /// assert_eq!((sim.now(), ticks.get()), (SimTime::from_ns(20), 1)); // the 20 ns tick waits
    /// sim.run_for(SimTime::ZERO).unwrap();
    /// assert_eq!((sim.now(), ticks.get()), (SimTime::from_ns(20), 2));
    /// ```
    pub fn run_for(&mut self, dt: SimTime) -> Result<RunStats, SimError> {
        let until = self.now() + dt;
        if dt == SimTime::ZERO {
            self.h.k.run_styled(Some(until), RunStyle::OneDelta)
        } else {
            self.h.k.run_styled(Some(until), RunStyle::Duration)
        }
    }
    /// Like [`run_for`](Self::run_for), but when nothing is due by `now + dt`, time stays
    /// at the last activity instead of moving to `now + dt` (SystemC `sc_start(t,
    /// SC_EXIT_ON_STARVATION)`).
    pub fn run_for_exit_on_starvation(&mut self, dt: SimTime) -> Result<RunStats, SimError> {
        let until = self.now() + dt;
        if dt == SimTime::ZERO {
            self.h.k.run_styled(Some(until), RunStyle::OneDelta)
        } else {
            self.h.k.run_styled(Some(until), RunStyle::DurationStarving)
        }
    }
    /// Whether anything is due in the current delta cycle or the next one (runnable
    /// processes, pending channel updates, delta notifications): SystemC
    /// `sc_pending_activity_at_current_time`.
    pub fn pending_activity_at_current_time(&self) -> bool {
        let k = &self.h.k;
        let s = k.sched.borrow();
        !s.runnable.is_empty()
            || !s.runnable_methods.is_empty()
            || !s.next.words.is_empty()
            || !s.update_wakes.is_empty()
            || k.has_updates.get()
            || k.quiet_write.get() == k.epoch()
    }
    /// Whether channel updates or delta notifications are pending (what the next delta
    /// cycle has even with no runnable process).
    pub fn pending_delta_activity(&self) -> bool {
        let k = &self.h.k;
        let s = k.sched.borrow();
        !s.next.words.is_empty()
            || !s.update_wakes.is_empty()
            || k.has_updates.get()
            || k.quiet_write.get() == k.epoch()
    }
    /// The time until the next activity: zero if some is due now, the time to the earliest
    /// timed notification otherwise, `None` if nothing is pending (SystemC
    /// `sc_time_to_pending_activity`).
    pub fn time_to_pending_activity(&self) -> Option<SimTime> {
        if self.pending_activity_at_current_time() {
            return Some(SimTime::ZERO);
        }
        let k = &self.h.k;
        let t = k.sched.borrow_mut().timed.times.next_time();
        t.map(|t| t - k.now())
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
