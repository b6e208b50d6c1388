//! [`SimHandle`] (the handle processes and channels hold), [`ProcessId`] and the [`Wait`]
//! future.

use std::future::Future;
use std::pin::Pin;
use std::rc::Rc;
use std::task::{Context, Poll};

use super::calls::Closure;
use super::process::{Body, ProcId};
use super::state::Kernel;
use crate::event::Event;
use crate::time::SimTime;

/// Identifies a process of a [`Simulation`](crate::Simulation): its slot in the kernel's
/// tables and the slot's incarnation. A thread that returned frees its slot for a later
/// process; a handle to it stays valid and is told apart from the slot's later process (it
/// is [done](SimHandle::is_done); process control on it does nothing).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct ProcessId {
    pub(crate) slot: ProcId,
    pub(crate) inc: u32,
}

/// A cheap, clonable handle to the kernel, for use inside processes and channel constructors.
#[derive(Clone)]
pub struct SimHandle {
    pub(crate) k: Rc<Kernel>,
}

impl SimHandle {
    /// Current simulated time.
    #[inline]
    pub fn now(&self) -> SimTime {
        self.k.now()
    }
    /// Number of delta cycles (evaluate phases after the first) since the simulation began.
    #[inline]
    pub fn delta(&self) -> u64 {
        self.k.delta()
    }
    /// Number of evaluation phases in which at least one process ran, since the simulation
    /// began (SystemC `sc_delta_count`). Unlike [`delta`](Self::delta), an evaluation phase
    /// that only fires notifications nobody waits for does not count.
    #[inline]
    pub fn delta_count(&self) -> u64 {
        let d = self.k.delta.get();
        let between = i64::from(self.k.between_at.get() == Some(d));
        (d as i64 + self.k.count_adj.get() + between).max(0) as u64
    }
    /// Ask the kernel to stop: the current evaluation phase and its update phase complete,
    /// then `run` returns; pending notifications stay queued for the next `run`.
    ///
    /// With [`StopMode::Immediate`](crate::StopMode::Immediate), no other process runs after
    /// the calling one suspends, and the update phase is skipped.
    pub fn stop(&self) {
        if self.k.stop_mode_immediate.get() && self.k.current.get() != super::NO_PROC {
            self.k.stop_immediately();
            return;
        }
        self.k.stop.set(true);
        self.k.attention.set(true);
    }
    /// Pause the simulation (SystemC `sc_pause`): the run returns after the current delta
    /// cycle, whatever the stop mode; the next run continues where it left off.
    pub fn pause(&self) {
        self.k.stop.set(true);
        self.k.attention.set(true);
    }
    /// Suspend the calling process for `dt`; `wait(SimTime::ZERO)` resumes in the next delta
    /// cycle (SystemC `wait(SC_ZERO_TIME)`).
    #[inline]
    pub fn wait(&self, dt: SimTime) -> Wait<'_> {
        Wait {
            k: &self.k,
            dt,
            armed: false,
        }
    }
    /// Spawn a thread-like process (SC_THREAD); it runs first in the current or next
    /// evaluation phase. Returns its id.
    pub fn spawn<F: Future<Output = ()> + 'static>(&self, name: &str, fut: F) -> ProcessId {
        let p = self.k.add_process(name, Body::Thread(Box::pin(fut)), false);
        self.k.process_id(p)
    }
    /// Spawn a server process: blocked on a read or an event when a run ends, it is idle,
    /// not deadlocked.
    pub fn spawn_daemon<F: Future<Output = ()> + 'static>(&self, name: &str, fut: F) -> ProcessId {
        let p = self.k.add_process(name, Body::Thread(Box::pin(fut)), true);
        self.k.process_id(p)
    }
    /// A method-like process (SC_METHOD): `f` runs once in the first evaluation phase, then
    /// each time one of the `sensitivity` events triggers (at most once per evaluation phase).
    pub fn method<'a, F: FnMut() + 'static>(
        &self,
        name: &str,
        sensitivity: impl IntoIterator<Item = &'a Event>,
        f: F,
    ) -> ProcessId {
        let ids: Vec<u32> = sensitivity.into_iter().map(|e| e.id).collect();
        self.add_method(name, ids, false, f)
    }

    pub(crate) fn add_method<F: FnMut() + 'static>(
        &self,
        name: &str,
        sensitivity: Vec<u32>,
        dont_initialize: bool,
        f: F,
    ) -> ProcessId {
        // A method is a plain call: the kernel runs it to completion on each activation.
        let id = self.k.add_process_with(
            name,
            Body::Method(Box::new(Closure(f))),
            true,
            dont_initialize,
        );
        if let [e] = sensitivity[..] {
            self.k.join_group(id, e);
        } else {
            let mut evs = self.k.events.borrow_mut();
            for &e in &sensitivity {
                evs[e as usize].methods.push(id);
            }
        }
        self.k.process_id(id)
    }
    /// The hierarchical name of a process (empty for a thread that returned and whose slot
    /// a later process took).
    pub fn process_name(&self, p: ProcessId) -> String {
        match self.k.slot(p) {
            Some(slot) => self.k.proc_names.borrow().get(slot).to_string(),
            None => String::new(),
        }
    }
    /// The name of the running process, or `None` outside processes.
    pub fn current_process(&self) -> Option<String> {
        self.k.current_name()
    }
    /// The running process, or `None` outside processes.
    pub fn current_process_id(&self) -> Option<ProcessId> {
        let p = self.k.current.get();
        (p != super::NO_PROC).then(|| self.k.process_id(p))
    }
    /// Whether process `p` has finished (returned or killed).
    pub fn is_done(&self, p: ProcessId) -> bool {
        match self.k.slot(p) {
            Some(slot) => self.k.sched.borrow().meta[slot as usize].done,
            None => true,
        }
    }
}

/// Future returned by [`SimHandle::wait`].
#[must_use = "futures do nothing unless awaited"]
pub struct Wait<'a> {
    k: &'a Kernel,
    dt: SimTime,
    armed: bool,
}

impl Future for Wait<'_> {
    type Output = ();
    #[inline(always)]
    fn poll(mut self: Pin<&mut Self>, _cx: &mut Context<'_>) -> Poll<()> {
        if self.armed {
            return Poll::Ready(());
        }
        self.k.wake_after(self.k.current(), self.dt);
        self.armed = true;
        Poll::Pending
    }
}
