//! The kernel: processes, the evaluate/update/delta/timed loop, run control and errors.
//!
//! Layers, each module using only those above it: `order` (the delta order), `calls` (a
//! method's call, and a method group's table of calls in runs of one closure type),
//! `process` (ids, flags, names), `batch`
//! (notification batches), `time_queue` (pending times), `scheduler` (run lists, event
//! state, the trigger rule), `state` (the shared `Kernel` and its operations), `waiting` (dynamic sensitivity), then
//! `error`, `deadlock`, `run_loop`, `handle` and `simulation` (the public API).

mod batch;
mod calls;
mod control;
mod deadlock;
mod error;
mod handle;
mod order;
mod process;
mod run_loop;
mod scheduler;
mod simulation;
mod state;
mod time_queue;
mod waiting;

pub(crate) use control::Control;
pub use error::{Blocked, BlockedOn, Limit, Limits, Report, RunStats, SimError};
pub use handle::{ProcessId, SimHandle, Wait};
pub use order::DeltaOrder;
pub(crate) use process::{Body, ChanId, EventId, ProcId, WaitOn, NO_PROC};
pub(crate) use scheduler::UPDATE_KEY_SHIFT;
pub use simulation::Simulation;
pub(crate) use state::{Kernel, Update, Waiters};
pub(crate) use waiting::ProcEvent;
