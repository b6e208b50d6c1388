//! `tlm`: a SystemC-like discrete-event kernel with a TLM-2.0-style transport layer and
//! deterministic traces.
//!
//! # Tutorial
//!
//! A [`Simulation`] owns the kernel. Processes are `async` blocks (SystemC `SC_THREAD`) that
//! suspend on [`SimHandle::wait`], [`Event::wait`] and blocking channel operations; method
//! processes ([`SimHandle::method`], `SC_METHOD`) are plain calls with a sensitivity list,
//! run to completion on each activation (no future, no stack of their own).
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
//! ## Method processes
//!
//! A method ([`ProcessBuilder::method`]) is statically sensitive to events, a signal's value
//! change ([`Signal::changed`]) or a clock's edges ([`ClockSignal::posedge_event`],
//! [`ClockSignal::negedge_event`]); it runs once at the start unless `dont_initialize`, then
//! at most once per evaluation phase in which its sensitivity triggers. `next_trigger`
//! ([`SimHandle::next_trigger`], [`SimHandle::next_trigger_after`],
//! [`SimHandle::next_trigger_timeout`]) replaces the static sensitivity for the next
//! activation only; [`SimHandle::next_trigger_static`] goes back to it. Its signal writes
//! take effect in the update phase, as a thread's do.
//!
//! ```
//! use tlm::{ClockSignal, Signal, SimTime, Simulation};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let clk = ClockSignal::new(&h, "top.clk", SimTime::from_ns(10));
//! let count = Signal::new(&h, "top.count", 0u32);
//! let (c, hh) = (count.clone(), h.clone());
//! h.process("top.counter").sensitive(&clk.posedge_event()).dont_initialize().method(move || {
//!     c.write(c.read() + 1);              // visible after the update phase
//!     if c.read() == 3 {                  // still the value before the write
//!         hh.stop();
//!     }
//! });
//! sim.run().unwrap();
//! assert_eq!((count.read(), sim.now()), (4, SimTime::from_ns(30)));
//! ```
//!
//! ## Processes in bounded memory
//!
//! A thread that returns frees its kernel slot for a later process, so a model that keeps
//! spawning short-lived processes runs in the memory of those alive at once (the `churn`
//! example). A [`ProcessId`] names a slot and its incarnation: the handle of a process that
//! ended stays [done](SimHandle::is_done), and process control on it does nothing, even once
//! another process took the slot. A killed process keeps its slot.
//!
//! ```
//! use tlm::{SimTime, Simulation};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let hh = h.clone();
//! sim.spawn("top.parent", async move {
//!     let h2 = hh.clone();
//!     let first = hh.spawn("top.first", async move { h2.wait(SimTime::from_ns(1)).await });
//!     hh.join(first).await;
//!     let h2 = hh.clone();
//!     let second = hh.spawn("top.second", async move { h2.wait(SimTime::from_ns(5)).await });
//!     hh.kill(first);                     // a stale handle: reaches nothing
//!     assert!(hh.is_done(first) && !hh.is_done(second));
//!     hh.join(second).await;
//! });
//! assert_eq!(sim.run().unwrap().end_time, SimTime::from_ns(6));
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
//! annotation (and `b_transport_now` for a target that never waits: its calls are served
//! without a boxed future), a quantum keeper for temporal decoupling and `nb_transport` with the four
//! base-protocol phases and a payload event queue; multi-passthrough sockets
//! ([`tlm::MultiTargetSocket`], [`tlm::MultiInitiatorSocket`]: one socket, many links, the
//! owner told the index of the link each call comes through) for interconnects, and the
//! nb-to-b adapter ([`tlm::Nb2bAdapter`]) that serves the non-blocking protocol for a
//! blocking-only target, and a payload event queue that calls its owner back when each
//! item is due ([`tlm::PeqWithCallback`], TLM-2.0 `peq_with_cb_and_phase`). The examples `lt_initiator` and
//! `at_backpressure` are the classic LT (with and without temporal decoupling) and AT
//! (with back-pressure) initiators, run as tests.
//!
//! ## SystemC's kernel features
//!
//! - **Event lists and time-outs** ([`EventOrList`], [`EventAndList`],
//!   [`SimHandle::wait_timeout`], [`Event::triggered`], [`SimHandle::timed_out`]):
//!   `(&a | &b).wait().await` is SystemC's `wait(a | b)`, `(&a & &b).wait().await` its
//!   `wait(a & b)`, `h.wait_timeout(t, &e).await` its `wait(t, e)` (the output tells whether
//!   the time-out came first). A process awaits its kernel futures one at a time; event
//!   lists and time-outs are how it waits on several things at once.
//! - **Static and dynamic sensitivity** ([`ProcessBuilder`], [`SimHandle::process`]):
//!   `sensitive`, `dont_initialize`, [`SimHandle::wait_sensitive`] (SystemC `wait()`),
//!   [`SimHandle::next_trigger`] and its timed forms for methods.
//! - **Process control** ([`SimHandle::kill`], `reset`, `suspend`, `resume`, `disable`,
//!   `enable`, `sync_reset_on`, [`SimHandle::suspend_self`], [`SimHandle::yield_now`]), resettable threads with
//!   synchronous and asynchronous reset signals ([`ProcessBuilder::resettable`],
//!   [`ProcessBuilder::resettable_method`], [`ProcessBuilder::reset_signal`],
//!   [`ProcessBuilder::async_reset_signal`]), reset events ([`SimHandle::reset_event`]),
//!   termination events and joins ([`SimHandle::terminated_event`], [`SimHandle::join`], [`JoinAll`]),
//!   [`Barrier`].
//! - **Channels**: [`ClockSignal`] (`sc_clock`), `bool` [`Signal`] edge events,
//!   [`Fifo::data_read_event`] and [`Fifo::data_written_event`],
//!   [`Signal::new_buffer`] (`sc_buffer`), [`WriterPolicy`], [`SignalVec`]
//!   (`sc_vector<sc_signal<T>>`), [`EventQueue`]
//!   (`sc_event_queue`), [`Mutex`] (`sc_mutex`), [`Semaphore`] (`sc_semaphore`).
//! - **Reports**: [`Simulation::set_report_handler`] receives the kernel's warnings
//!   ([`Report`]).
//! - **Run control**: [`SimHandle::pause`] (`sc_pause`), [`Simulation::run_for`] (`sc_start(t)`, `sc_start(SC_ZERO_TIME)` for
//!   one delta cycle), [`Simulation::run_for_exit_on_starvation`], [`StopMode`]
//!   (`sc_set_stop_mode`), [`SimHandle::delta_count`] (`sc_delta_count`), the
//!   pending-activity queries ([`Simulation::time_to_pending_activity`]).
//!
//! # Scheduling and ordering contract
//!
//! It follows the reference implementation of SystemC wherever its regression logs show an
//! order (see [Conformance](#conformance-with-the-systemc-regression-suite)). IEEE 1666
//! leaves the order of the processes of one delta cycle to the implementation; a
//! simulation runs in one of two [`DeltaOrder`]s ([`Simulation::with_order`]):
//! [`DeltaOrder::AsMade`] (the default, the fastest) or [`DeltaOrder::Reference`] (the
//! reference implementation's, in which every ported regression log is reproduced; of the
//! ported tests only `tlm/multi_sockets` differs in `AsMade`). They differ only in the
//! update and delta notification phases below.
//!
//! One simulation cycle is: **evaluate** -> **update** -> **delta notification** -> (if
//! nothing became runnable) **advance time**.
//!
//! - **Evaluate**: if method processes exist, the phase runs in passes: every runnable
//!   method, then every runnable thread, then the methods made runnable meanwhile, and so
//!   on until none is runnable; each pass in the order its processes became runnable (a
//!   model without methods has one list, in that order). Immediate notifications make
//!   waiters runnable in this same phase, except the notifying process itself.
//! - **Update**: the channels that requested an update apply it; an update requested by
//!   another update runs in a further round of the same phase. A [`Signal`] requests its
//!   update at its first write of the evaluation phase. A [`Fifo`] applies its reads and
//!   writes on its first access after the update phase, with the same effect as
//!   `sc_fifo::update`; its data events ([`Fifo::data_read_event`] after a phase with
//!   reads, then [`Fifo::data_written_event`] after one with writes) are delta
//!   notifications of its update.
//!   - `AsMade`: in request order. A FIFO read or write that unblocks a waiting peer wakes
//!     it at that moment, a delta notification (the peer runs in the next delta cycle).
//!   - `Reference`: the last requested first (the reference kernel's update list, which
//!     each request joins at its head). A FIFO has the place of its first read or write of
//!     the phase (where `sc_fifo` requests its update), and its update wakes the blocked
//!     writers after a phase with reads, then the blocked readers after one with writes
//!     (a blocked peer registered then, or a process that blocked on it after a write
//!     (read) of the same phase), each kind in the order an event wakes its waiters
//!     (below), before the trigger of the data event; a FIFO without data events hands
//!     the kernel these wake-ups at the read or write, keyed to take the same place.
//! - **Delta notification**: the delta notifications of the evaluation and update phases
//!   make processes runnable for the next delta cycle; a process's `wait(SimTime::ZERO)`
//!   is one, made when it suspends. Delta notifications made before the first run trigger
//!   in the initialization phase, in the same order.
//!   - `AsMade`: in the order they were made; a cancelled one ([`Event::cancel`], or an
//!     immediate [`Event::notify`] of the event) is skipped.
//!   - `Reference`: those of the evaluation phase, then those of the update phase, trigger
//!     from the last made to the first, as the reference kernel triggers its delta-event
//!     list: so the update phase's trigger first, channel by channel in the order of their
//!     update requests (each channel's own last made first: a `bool` signal's edge event
//!     before its value-changed event), then the evaluation phase's, the last made first.
//!     A cancelled one is removed as the reference kernel removes it: the last delta
//!     notification made takes its place in the order.
//! - **Advance time** to the earliest timed notification; notifications for the same time
//!   fire in the order they were made.
//!
//! When an event triggers, processes become runnable in this order: methods statically
//! sensitive to it (latest registered first), methods waiting on it, threads statically
//! sensitive to it and waiting on their static sensitivity (latest registered first),
//! threads waiting on it; waiters of one kind in the order the reference kernel's
//! swap-removal visits them (the one that started waiting first, then the others from the
//! last). A disabled process is not triggered (the time-out of its wait ends the wait without
//! running it). Process-control requests take effect when the requesting process next
//! suspends, before any other process runs; a reset or resumed process runs right after
//! the requesting one ([`SimHandle::yield_now`] lets the requester continue after it in the
//! same evaluation phase, as SystemC's immediate `reset()` does).
//! Nothing depends on addresses, hashing or wall time, so two runs of the same model produce
//! byte-identical traces.
//!
//! # Performance
//!
//! Single-threaded; kernel state behind a few `RefCell`s, no `unsafe`. A wait allocates
//! nothing: run lists are vectors of process ids swapped whole between phases, and the
//! scheduler loop owns the list it works through (running the next process takes no borrow).
//! The process bodies are two tables: every process's future (a thread's, or a stand-in),
//! which is all a model of threads alone reads (an activation is one indirect call), and
//! the methods' calls. A method's activation is a call through its boxed closure; the
//! runnable methods and threads wait in separate lists, so an evaluation phase's passes are
//! swaps, and a pass of methods runs in a loop of its own. The methods statically sensitive
//! to one event and to nothing else (made so at their creation, in a row) form the event's
//! method group: while none of them is scheduled, waits on a `next_trigger` or is disabled,
//! the event's trigger queues the whole group as one block entry, and the loop runs its
//! members from the last registered to the first (the order the trigger would have queued
//! them in) with no flag to set or clear per member. A clock edge's registers cost no call
//! through a pointer: the members' closures move, unboxed, into the group's own table when
//! its block first runs, in runs of consecutive members whose closures have one type (the
//! closures of one `method(move || ...)` expression in a loop are one type), and the block
//! walks each run from its end with a direct call, which the compiler inlines into the loop
//! (a suspended or killed member splits its run around it). Anything that needs the members one by one (a member notifying its own event
//! during the block, a process-control request, the activation limit, the end of a run)
//! expands the block into its members first, so the order and the semantics are those of
//! methods triggered one by one (tested against exactly that). A [`Signal`] keeps the value
//! before its last write and the value written, with the epoch of the write: a read picks
//! one by comparing epochs, and until its value-changed event exists (someone asked for
//! [`Signal::changed`] or the edge events) a write requests no update at all (nothing could
//! observe the notification); until then a write by the process recorded as the signal's
//! writer takes one compare (the running process against the quiet writer) before the
//! values, and the epoch compare comes before the values' borrow. A [`SignalVec`] keeps N
//! signals' current and next values in one table (no borrow per access): a read is a load,
//! a write a compare of the element's writer and of the vector's request flag before the
//! store, and its one update request per delta cycle moves every element's next value.
//! The loop is generic over the model's needs: without method processes and in plain runs it
//! has no pass splitting and no run-style checks, and each [`DeltaOrder`] has its own loop.
//! The timed queue has one entry per distinct
//! pending time in a short sorted list (later times spill to a `BTreeMap`, so many distinct
//! times stay O(log n)); a time with one or two wake-ups holds them inline, more go to a
//! recycled id vector. A FIFO counts its reads and writes per evaluation phase (it joins the
//! update list only when it has data events) and keeps its own waiters for deadlock
//! reports. In `AsMade` without recording or data events it wakes a blocked peer by pushing
//! its id to the next delta cycle's run list; otherwise (one check per operation, which
//! recording needs anyway) its operations take an out-of-line path: in `Reference` it takes
//! an update request stamp at its first access of a phase and hands its wake-ups with an
//! order key to a list that the update phase makes delta notifications of (no update call,
//! no intermediate event). See `BENCHMARKS.md` for figures against SystemC 2.3 (and what
//! `Reference` costs).
//!
//! # Conformance with the SystemC regression suite
//!
//! The test target `conformance` (`tests/conformance/`) ports tests of the reference
//! implementation's regression suite (its `tests/` folder) to this crate: each rebuilds the
//! model with this API, prints what the C++ test prints, and compares the log with the
//! upstream golden log, kept unchanged under `tests/conformance/` at its upstream path, after
//! the normalisation of the upstream script `verify.pl` (the log is cut to the part from the
//! line `SystemC Simulation` to before `End of SystemC Simulation`, `In file:` lines are
//! blanked, carriage returns dropped, and lines are compared ignoring white space). SystemC's
//! report messages are printed by the harness in SystemC's format: stops, warnings and
//! errors from what the runs return and the kernel reports ([`Report`],
//! [`SimError::MultipleDrivers`]), deprecation notes where the C++ test calls a deprecated
//! function. Of the 287 upstream tests with a golden log in `systemc/kernel`,
//! `systemc/communication`, `systemc/1666-2011-compliance` and `tlm`, 93 are ported, and all
//! 93 pass in [`DeltaOrder::Reference`] (each test also runs in [`DeltaOrder::AsMade`],
//! where all but `tlm/multi_sockets` give the golden log too):
//!
//! | upstream folder | tests | ported | passing | left out, and why |
//! |---|---|---|---|---|
//! | kernel/sc_event | 15 | 11 | 11 | test03 (E521 report on a C++ subclass's update), test13-15 (C++ `sc_event` naming and kind strings) |
//! | kernel/dynamic_processes | 19 | 7 | 7 | `sc_spawn` of C++ functions with return values, `sc_spawn_options` printing, C++ exception tests |
//! | kernel/process_control | 16 | 7 | 7 | `throw_it` and `method_reset_throw` (C++ exceptions), suspend_resume/test2 (a suspended process triggered is made runnable and held, which counts a delta cycle SystemC does not), the long corner-case tests |
//! | kernel/reset_signal_is | 5 | 3 | 3 | test01 (sensitivity order set by port binding across modules), test05 (mixed async resets of spawned methods) |
//! | kernel/sc_sensitive | 5 | 2 | 2 | C++ `sensitive <<` misuse errors, `sc_event_finder` |
//! | kernel/sc_start, sc_stop, sc_simcontext | 9 | 6 | 6 | time overflow report, `sc_simcontext` dump |
//! | kernel (sc_time, sc_module, sc_object, names, callbacks, ...) | 62 | 0 | 0 | C++-only APIs: time formatting variants, module and object hierarchy, name generation, attributes, phase callbacks, version macros |
//! | communication/sc_prim_channel | 20 | 16 | 16 | test05, 08, 15, 16: and-lists with a time-out whose log depends on the order the reference's timed-event heap returns notifications due at the same time |
//! | communication/sc_signal | 24 | 6 | 6 | data-type signals (`sc_logic`, `sc_lv`, big integers), port registration errors |
//! | communication/sc_fifo | 6 | 6 | 6 | |
//! | communication/sc_clock | 4 | 2 | 2 | test01-02 (deprecated C++ constructor overloads) |
//! | communication/sc_buffer, sc_event_queue | 3 | 2 | 2 | sc_buffer test02 (`sc_buffer` with edge events in a reset) |
//! | communication/sc_mutex, sc_semaphore | 6 | 5 | 5 | sc_semaphore test03 (a multi-file C++ module) |
//! | communication (ports, exports, resolved signals, policies, ...) | 31 | 0 | 0 | C++ port/export binding, resolved and `sc_lv` signals, `sc_vector` |
//! | 1666-2011-compliance | 41 | 12 | 12 | ported: event_list, immed_self_notif, suspend_resume, disable_enable, kill_reset, proc_ctrl, proc_ctrl_priority, proc_ctrl_timeout, sc_delta_count (with `sc_pause`), stepwise_simulation, sync_reset, async_reset; left out: `sc_vector`, verbosity, version macros, `sc_process_handle` ordering, elaboration-phase callbacks and simulation status (`sc_pause` test), the other process-control tests (`proc_ctrl_elab`, `proc_ctrl_immed`, the `*_bug` tests: method kills, `throw_it`, `reset_event`), which need C++ exceptions or process-control forms this crate does not model |
//! | tlm/p2p | 7 | 6 | 6 | HierarchicalSocket (socket binding through the module hierarchy, C++ wrapper modules) |
//! | tlm/nb2b_adapter | 1 | 1 | 1 | |
//! | tlm/multi_sockets | 1 | 1 | 1 | (in `AsMade` two requests notified in one delta cycle reach their targets in the other order) |
//! | tlm (bus, bus_dmi, static_extensions, ...) | 12 | 0 | 0 | generic-payload extensions, DMI, endianness conversion, the bus models, `tlm_fifo` and socket-interface tests, the hierarchical-binding bug tests |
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
mod signal_vec;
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
    Blocked, BlockedOn, DeltaOrder, Limit, Limits, ProcessId, Report, RunStats, SimError,
    SimHandle, Simulation, Wait,
};
pub use mutex::Mutex;
pub use process_control::StopMode;
pub use scope::Scope;
pub use semaphore::Semaphore;
pub use signal::{Signal, WriterPolicy};
pub use signal_vec::SignalVec;
pub use spawn::{Join, ProcessBuilder, StaticWait};
pub use time::{Clock, SimTime};
