//! `tlm`: a SystemC-like discrete-event kernel with a TLM-2.0-style transport layer and
//! deterministic traces.
//!
//! # Tutorial
//!
//! A [`Simulation`] owns the kernel. Processes are `async` blocks (SystemC `SC_THREAD`) that
//! suspend on [`SimHandle::wait`], [`Event::wait`] and blocking channel operations; method
//! processes ([`SimHandle::method`], `SC_METHOD`) are callbacks with a sensitivity list.
//! Every process, channel and event has a hierarchical name (`top.accel.cache`).
//!
//! ```
//! use tlm::{Fifo, SimTime, Simulation};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let link: Fifo<u32> = Fifo::new(&h, "top.link", 2);
//!
//! let (tx, hp) = (link.clone(), h.clone());
//! sim.spawn("top.producer", async move {
//!     for i in 0..3 {
//!         tx.write(i).await;              // blocks while the FIFO is full
//!         hp.wait(SimTime::from_ns(10)).await;
//!     }
//! });
//! let (rx, hc) = (link.clone(), h.clone());
//! sim.spawn_daemon("top.consumer", async move {
//!     loop {
//!         let v = rx.read().await;        // blocks while the FIFO is empty
//!         println!("{} got {v}", hc.now());
//!     }
//! });
//! let stats = sim.run().unwrap();          // daemons idle on a read are not a deadlock
//! assert_eq!(stats.end_time, SimTime::from_ns(30));
//! ```
//!
//! A run that ends with a non-daemon process blocked is a [`SimError::Deadlock`] naming each
//! blocked process and what it waits on:
//!
//! ```
//! use tlm::{Fifo, SimError, Simulation};
//! let mut sim = Simulation::new();
//! let f: Fifo<u8> = Fifo::new(&sim.handle(), "top.empty", 1);
//! sim.spawn("top.reader", async move { f.read().await; });
//! let Err(SimError::Deadlock { blocked, .. }) = sim.run() else { panic!() };
//! assert_eq!((blocked[0].process.as_str(), blocked[0].waiting_on.as_str()), ("top.reader", "top.empty"));
//! ```
//!
//! `run()` may be called again after spawning processes or writing into FIFOs from outside
//! ([`Fifo::try_write`]); this is how a host drives a model batch by batch.
//!
//! ## Events, signals and methods
//!
//! ```
//! use tlm::{Event, Signal, SimTime, Simulation};
//! use std::{cell::Cell, rc::Rc};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let start = Event::new(&h, "top.start");
//! let level = Signal::new(&h, "top.level", 0u32);
//! let seen = Rc::new(Cell::new(0));
//!
//! // SC_METHOD: runs once at the start, then on each change of `level`.
//! let (l, s) = (level.clone(), seen.clone());
//! sim.method("top.monitor", [level.changed()], move || s.set(l.read()));
//!
//! let (e, l, hh) = (start.clone(), level.clone(), h.clone());
//! sim.spawn("top.driver", async move {
//!     e.wait().await;                       // woken by the timed notification below
//!     l.write(7);                           // visible after the update phase
//!     hh.wait(SimTime::ZERO).await;         // next delta cycle
//!     assert_eq!(l.read(), 7);
//! });
//! start.notify_after(SimTime::from_ns(5));
//! sim.run().unwrap();
//! assert_eq!((seen.get(), sim.now()), (7, SimTime::from_ns(5)));
//! ```
//!
//! ## Hierarchical names, tracing and waveforms
//!
//! [`Scope`] builds names; probes ([`SimHandle::probe`]), FIFO occupancy and slice tracks
//! ([`SimHandle::track`]) are recorded while recording is on, and the [`trace::Recorder`]
//! writes them as text, VCD, a GTKWave save file, Perfetto JSON or `tracing` events.
//!
//! ```
//! use tlm::trace::{Kind, Value};
//! use tlm::{Scope, SimTime, Simulation};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let cache = Scope::root("top").child("accel").child("cache");
//! let index = h.probe(&cache.name("index"), Kind::Int);
//! let tests = h.track(&cache.path());
//! h.set_recording(true);
//! let hh = h.clone();
//! sim.spawn(&cache.name("walk"), async move {
//!     for i in 0..3 {
//!         tests.begin(&format!("object {i}"), i);
//!         index.set(Value::Int(i as i64));
//!         hh.wait(SimTime::from_ns(10)).await;
//!         tests.end(i);
//!     }
//! });
//! sim.run().unwrap();
//! let rec = h.recorder();
//! assert!(rec.to_text().starts_with("0 ps d0 top.accel.cache begin #0 \"object 0\"\n"));
//! let vcd = rec.to_vcd();
//! assert!(vcd.contains("$scope module cache $end") && vcd.contains("$timescale 1 ps $end"));
//! let gtkw = rec.to_gtkw("waves.vcd");
//! assert!(gtkw.contains("\ntop.accel.cache.index\n"));
//! assert!(rec.to_perfetto().contains("\"name\": \"object 1\""));
//! ```
//!
//! ## Transaction-level modelling
//!
//! [`tlm`](mod@tlm) has TLM-2.0-style transactions, sockets, `b_transport` with delay
//! annotation, a quantum keeper for temporal decoupling and `nb_transport` with the four
//! base-protocol phases and a payload event queue. The examples `lt_initiator` and
//! `at_backpressure` are the classic LT (with and without temporal decoupling) and AT
//! (with back-pressure) initiators, run as tests.
//!
//! # Scheduling and ordering contract
//!
//! One simulation cycle is: **evaluate** (run every runnable process, in the order the
//! processes became runnable; immediate notifications make waiters runnable in this same
//! phase) -> **update** (channels that requested it apply their writes, in request order:
//! [`Signal`] values; a [`Fifo`] applies its reads and writes on its first access after the
//! update phase, with the same effect as `sc_fifo::update`) -> **delta notification** (delta
//! notifications made in the evaluate and update phases, in the order they were made, make
//! processes runnable for the next delta cycle; a FIFO read or write that unblocks a waiting
//! peer is such a notification, made at the moment of the operation) -> if nothing became
//! runnable, **advance time** to the earliest timed notification; notifications for the same
//! time fire in the order they were made.
//! When an event triggers, methods statically sensitive to it become runnable first (in
//! creation order), then the processes waiting on it (in the order they started waiting).
//! Nothing depends on addresses, hashing or wall time, so two runs of the same model produce
//! byte-identical traces.
//!
//! A process awaits one kernel future at a time: combinators that poll several kernel futures
//! at once (`join!`, `select!`) are not supported.
//!
//! # Performance
//!
//! Single-threaded; kernel state behind a few `RefCell`s, no `unsafe`. A wait allocates
//! nothing: run lists are vectors of process ids swapped whole between phases, and the
//! scheduler loop owns the list it works through (running the next process takes no borrow).
//! The timed queue has one entry per distinct pending time in a short sorted list (later
//! times spill to a `BTreeMap`, so many distinct times stay O(log n)); a time with one or two
//! wake-ups holds them inline, more go to a recycled id vector. A FIFO counts its reads and
//! writes per evaluation phase instead of joining an update list, wakes its blocked peer by
//! pushing its id to the next delta cycle's run list, and keeps its own waiters for deadlock
//! reports. See `BENCHMARKS.md` for figures against SystemC 2.3.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod barrier;
mod clock;
mod event;
mod event_list;
mod event_queue;
mod fifo;
mod join;
mod kernel;
mod mutex;
mod process_control;
mod scope;
mod semaphore;
mod signal;
mod spawn;
mod time;
pub mod tlm;
pub mod trace;

pub use barrier::Barrier;
pub use clock::{ClockBuilder, ClockSignal};
pub use event::{Event, EventWait};
pub use event_list::{EventAndList, EventOrList, ListWait, WaitTarget};
pub use event_queue::EventQueue;
pub use fifo::{Fifo, FifoRead, FifoWrite};
pub use join::JoinAll;
pub use kernel::{
    Blocked, BlockedOn, Limit, Limits, ProcessId, RunStats, SimError, SimHandle, Simulation, Wait,
};
pub use mutex::Mutex;
pub use process_control::StopMode;
pub use scope::Scope;
pub use semaphore::Semaphore;
pub use signal::{Signal, WriterPolicy};
pub use spawn::{Join, ProcessBuilder, StaticWait};
pub use time::{Clock, SimTime};
