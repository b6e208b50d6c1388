//! Process control (IEEE 1666-2011 `sc_process_handle`): kill, reset, suspend, resume,
//! disable, enable; resettable threads and methods with synchronous and asynchronous reset
//! signals; reset events; the stop mode.
//!
//! A request on another process takes effect before any other process runs: the running
//! process finishes its activation (up to its next `.await`), then the kernel applies the
//! request. A killed process's future is dropped (its destructors run) and its termination
//! event is notified. A reset drops the future, builds a new one from the process's factory
//! ([`ProcessBuilder::resettable`]) and runs it in the current evaluation phase. A suspended
//! process does not run; if it was made runnable meanwhile, it runs when resumed, in the
//! evaluation phase of the resume. A disabled process is not made runnable by events (its
//! static or dynamic sensitivity, time-outs of waits on events included; the waits stay
//! registered); an activation already due still runs, a plain timed wait (`wait(dt)`) still
//! ends, and enabling it does not make it runnable. A process disabled before the first run
//! is not initialized: it first runs when enabled and triggered. A reset (explicit, by a
//! reset signal, or on resuming under `sync_reset_on`) notifies the process's
//! [`SimHandle::reset_event`] immediately; an asynchronous reset resets a disabled process
//! too. A method suspended with a trigger pending runs on its resume.
//!
//! ```
//! use tlm::{SimTime, Simulation};
//! use std::{cell::RefCell, rc::Rc};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let log = Rc::new(RefCell::new(Vec::new()));
//! let (hh, l) = (h.clone(), log.clone());
//! let ticker = h.process("top.ticker").resettable(move || {
//!     let (hh, l) = (hh.clone(), l.clone());
//!     async move {
//!         l.borrow_mut().push(format!("start at {}", hh.now()));
//!         loop {
//!             hh.wait(SimTime::from_ns(10)).await;
//!             l.borrow_mut().push(format!("tick at {}", hh.now()));
//!         }
//!     }
//! });
//! let hh = h.clone();
//! sim.spawn("top.ctrl", async move {
//!     hh.wait(SimTime::from_ns(15)).await;
//!     hh.suspend(ticker);                    // the tick due at 20 ns waits for the resume
//!     hh.wait(SimTime::from_ns(10)).await;
//!     hh.resume(ticker);                     // 25 ns: the tick runs now
//!     hh.wait(SimTime::from_ns(1)).await;
//!     hh.reset(ticker);                      // 26 ns: starts over
//!     hh.wait(SimTime::from_ns(20)).await;
//!     hh.kill(ticker);                       // 46 ns
//! });
//! sim.run().unwrap();
//! assert_eq!(
//!     *log.borrow(),
//!     ["start at 0 ps", "tick at 10 ns", "tick at 25 ns", "start at 26 ns", "tick at 36 ns"]
//! );
//! ```

use std::cell::RefCell;
use std::future::Future;
use std::pin::Pin;
use std::rc::Rc;
use std::task::{Context, Poll};

use crate::kernel::{Control, ProcessId, SimHandle};
use crate::signal::Signal;
use crate::spawn::ProcessBuilder;

/// What [`SimHandle::stop`] does (SystemC `sc_set_stop_mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StopMode {
    /// The current evaluation phase and its update phase complete, then the run returns
    /// (`SC_STOP_FINISH_DELTA`).
    #[default]
    FinishDelta,
    /// No other process runs after the one that stops (`SC_STOP_IMMEDIATE`).
    Immediate,
}

impl SimHandle {
    /// Set what [`stop`](Self::stop) does.
    pub fn set_stop_mode(&self, mode: StopMode) {
        self.k.stop_mode_immediate.set(mode == StopMode::Immediate);
    }
    /// Kill process `p`: it never runs again; its termination event is notified.
    pub fn kill(&self, p: ProcessId) {
        self.k.control(p, Control::Kill);
    }
    /// Reset process `p` (created with [`ProcessBuilder::resettable`]): it starts over from a
    /// new future, in the current evaluation phase.
    pub fn reset(&self, p: ProcessId) {
        self.k.control(p, Control::Reset);
    }
    /// Suspend process `p`: it does not run until resumed; a wake-up meanwhile is kept.
    pub fn suspend(&self, p: ProcessId) {
        self.k.control(p, Control::Suspend);
    }
    /// Resume process `p`; it runs now if it was woken while suspended.
    pub fn resume(&self, p: ProcessId) {
        self.k.control(p, Control::Resume);
    }
    /// Disable process `p`: events no longer trigger it (see the module docs).
    pub fn disable(&self, p: ProcessId) {
        self.k.control(p, Control::Disable);
    }
    /// Enable process `p` again.
    pub fn enable(&self, p: ProcessId) {
        self.k.control(p, Control::Enable);
    }
    /// From a thread: let the process-control requests it made take effect now, and run
    /// on in the same evaluation phase right after the processes they made runnable (a
    /// reset target, a resumed process) have run. SystemC's `reset()`, `resume()` and
    /// `kill()` behave so on their own.
    pub async fn yield_now(&self) {
        let p = self
            .current_process_id()
            .expect("tlm: yield_now outside a process");
        self.k.control(p, Control::Yield);
        suspend_once().await;
    }
    /// From a thread: suspend itself; the future completes once another process resumes
    /// it (SystemC's `suspend()` on the calling process).
    pub async fn suspend_self(&self) {
        let p = self
            .current_process_id()
            .expect("tlm: suspend_self outside a process");
        self.suspend(p);
        suspend_once().await;
    }
    /// Turn synchronous reset of resettable thread `p` on: each time it resumes, it starts
    /// over (SystemC `sync_reset_on`).
    pub fn sync_reset_on(&self, p: ProcessId) {
        if let Some(p) = self.k.slot(p) {
            self.k.sched.borrow_mut().meta[p as usize].sync_reset = true;
        }
    }
    /// Turn synchronous reset of `p` off (SystemC `sync_reset_off`).
    pub fn sync_reset_off(&self, p: ProcessId) {
        if let Some(p) = self.k.slot(p) {
            self.k.sched.borrow_mut().meta[p as usize].sync_reset = false;
        }
    }
    /// Whether `p` is suspended.
    pub fn is_suspended(&self, p: ProcessId) -> bool {
        self.k.slot(p).is_some_and(|p| self.k.is_parked(p, false))
    }
    /// Whether `p` is disabled.
    pub fn is_disabled(&self, p: ProcessId) -> bool {
        self.k.slot(p).is_some_and(|p| self.k.is_parked(p, true))
    }
}

/// A future that suspends the process once: the kernel wakes it (a resume, a yield).
fn suspend_once() -> impl Future<Output = ()> {
    let mut first = true;
    std::future::poll_fn(move |_| {
        if std::mem::take(&mut first) {
            Poll::Pending
        } else {
            Poll::Ready(())
        }
    })
}

/// The level of a reset signal that resets.
#[derive(Clone)]
struct ResetSignal {
    signal: Signal<bool>,
    active: bool,
    asynchronous: bool,
}

/// A resettable thread's future: the current incarnation, restarted from the factory when
/// the process resumes with a synchronous reset signal active.
struct Resettable<F: Future<Output = ()>> {
    h: SimHandle,
    make: Rc<dyn Fn() -> F>,
    cur: Pin<Box<F>>,
    resets: Rc<RefCell<Vec<ResetSignal>>>,
    started: bool,
}

impl<F: Future<Output = ()>> Future for Resettable<F> {
    type Output = ();
    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        let this = &mut *self;
        let signal_reset = this
            .resets
            .borrow()
            .iter()
            .any(|r| r.signal.read() == r.active);
        let p = this.h.k.current();
        if this.started && (signal_reset || this.h.k.sync_reset_active(p)) {
            this.cur = Box::pin((this.make)());
            this.h.k.notify_reset_event(p);
        }
        this.started = true;
        this.cur.as_mut().poll(cx)
    }
}

impl ProcessBuilder<'_> {
    /// Reset the thread synchronously while `signal` is at level `active` (SystemC
    /// `reset_signal_is`): when it resumes with the signal active, it starts over instead.
    /// For [`resettable`](Self::resettable) threads and
    /// [`resettable_method`](Self::resettable_method)s.
    pub fn reset_signal(mut self, signal: &Signal<bool>, active: bool) -> Self {
        self.resets.push((signal.clone(), active, false));
        self
    }
    /// Reset the thread when `signal` takes level `active`, and synchronously while it is at
    /// that level (SystemC `async_reset_signal_is`).
    pub fn async_reset_signal(mut self, signal: &Signal<bool>, active: bool) -> Self {
        self.resets.push((signal.clone(), active, true));
        self
    }
    /// Create a resettable thread: `make` builds its future at the start and on each reset.
    pub fn resettable<F, M>(self, make: M) -> ProcessId
    where
        F: Future<Output = ()> + 'static,
        M: Fn() -> F + 'static,
    {
        let h = self.handle().clone();
        let make: Rc<dyn Fn() -> F> = Rc::new(make);
        let resets: Vec<ResetSignal> = self
            .resets
            .iter()
            .map(|(signal, active, asynchronous)| ResetSignal {
                signal: signal.clone(),
                active: *active,
                asynchronous: *asynchronous,
            })
            .collect();
        let resets = Rc::new(RefCell::new(resets));
        let fut = Resettable {
            h: h.clone(),
            make: make.clone(),
            cur: Box::pin(make()),
            resets: resets.clone(),
            started: false,
        };
        let p = self.thread(fut);
        let factory_make = make.clone();
        let factory_resets = resets.clone();
        let hh = h.clone();
        h.k.set_factory(
            p.slot,
            Box::new(move || {
                Box::pin(Resettable {
                    h: hh.clone(),
                    make: factory_make.clone(),
                    cur: Box::pin(factory_make()),
                    resets: factory_resets.clone(),
                    started: false,
                })
            }),
        );
        watch_async_resets(&h, p, &resets.borrow());
        p
    }
    /// Create a method process (SC_METHOD) with reset signals: each asynchronous one
    /// resets it (runs it now, its dynamic sensitivity cleared) when it takes its active
    /// level. A method triggered while a reset signal is active simply runs, which is what
    /// a reset of a method does, so synchronous reset signals change nothing.
    ///
    /// ```
    /// use tlm::{Signal, SimTime, Simulation};
    /// use std::{cell::RefCell, rc::Rc};
    ///
    /// let mut sim = Simulation::new();
    /// let h = sim.handle();
    /// let reset = Signal::new(&h, "top.reset", false);
    /// let log = Rc::new(RefCell::new(Vec::new()));
    /// let (l, hh) = (log.clone(), h.clone());
    /// let m = h
    ///     .process("top.m")
    ///     .dont_initialize()
    ///     .async_reset_signal(&reset, true)
    ///     .resettable_method(move || l.borrow_mut().push(format!("m at {}", hh.now())));
    /// let (l, hh) = (log.clone(), h.clone());
    /// h.process("top.on_reset")
    ///     .sensitive(&h.reset_event(m))
    ///     .dont_initialize()
    ///     .method(move || l.borrow_mut().push(format!("reset seen at {}", hh.now())));
    /// let hh = h.clone();
    /// sim.spawn("top.ctrl", async move {
    ///     hh.wait(SimTime::from_ns(5)).await;
    ///     reset.write(true);
    /// });
    /// sim.run().unwrap();
    /// assert_eq!(*log.borrow(), ["m at 5 ns", "reset seen at 5 ns"]);
    /// ```
    pub fn resettable_method<F: FnMut() + 'static>(self, f: F) -> ProcessId {
        let h = self.handle().clone();
        let resets: Vec<ResetSignal> = self
            .resets
            .iter()
            .map(|(signal, active, asynchronous)| ResetSignal {
                signal: signal.clone(),
                active: *active,
                asynchronous: *asynchronous,
            })
            .collect();
        let p = self.method(f);
        watch_async_resets(&h, p, &resets);
        p
    }
}

/// Asynchronous resets of `p`: a method watches each signal.
fn watch_async_resets(h: &SimHandle, p: ProcessId, resets: &[ResetSignal]) {
    for r in resets.iter().filter(|r| r.asynchronous) {
        let (hh, sig, active) = (h.clone(), r.signal.clone(), r.active);
        let name = format!("{}.async_reset", h.process_name(p));
        h.process(&name)
            .sensitive(r.signal.changed())
            .dont_initialize()
            .method(move || {
                if sig.read() == active {
                    hh.reset(p);
                }
            });
    }
}
