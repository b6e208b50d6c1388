//! Run limits, run figures and errors: [`Limits`], [`Limit`], [`RunStats`], [`SimError`],
//! [`Blocked`].

use std::fmt;

use crate::time::SimTime;

/// Limits on one call of [`Simulation::run`](crate::Simulation::run) / [`Simulation::run_until`](crate::Simulation::run_until).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Limits {
    /// Fail with [`SimError::LimitReached`] instead of advancing past this time.
    pub max_time: Option<SimTime>,
    /// Fail with [`SimError::LimitReached`] after this many process activations in one run.
    pub max_events: Option<u64>,
}

/// Which limit was reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// [`Limits::max_time`]: the next event lies after this time.
    MaxTime(SimTime),
    /// [`Limits::max_events`]: this many activations ran.
    MaxEvents(u64),
}

/// What a blocked process waits for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlockedOn {
    /// A read of an empty FIFO.
    Read,
    /// A write into a full FIFO.
    Write,
    /// An event.
    Event,
}

/// A process found blocked when a run ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Blocked {
    /// Hierarchical name of the process.
    pub process: String,
    /// Name of the channel or event it waits on.
    pub waiting_on: String,
    /// The blocking operation.
    pub op: BlockedOn,
    /// Whether the process is a daemon (idle rather than deadlocked).
    pub daemon: bool,
}

impl fmt::Display for Blocked {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.op {
            BlockedOn::Read => "reading FIFO",
            BlockedOn::Write => "writing FIFO",
            BlockedOn::Event => "waiting on event",
        };
        let d = if self.daemon { " (daemon)" } else { "" };
        write!(f, "{}{} {} {}", self.process, d, what, self.waiting_on)
    }
}

/// Why a run failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SimError {
    /// No notification is left but non-daemon processes are blocked. `blocked` lists every
    /// blocked process (daemons too), in creation order.
    Deadlock {
        /// Time at which the simulation ran out of notifications.
        at: SimTime,
        /// The blocked processes and what each waits on.
        blocked: Vec<Blocked>,
    },
    /// A second process wrote a signal whose writer policy allows one writer
    /// ([`WriterPolicy::OneWriter`](crate::WriterPolicy::OneWriter)); the run stopped
    /// at the write, which had no effect.
    MultipleDrivers {
        /// Simulated time of the second write.
        at: SimTime,
        /// The signal's name.
        signal: String,
        /// The signal's kind (`sc_signal`, `sc_buffer`).
        signal_kind: &'static str,
        /// The first writer, and whether it is a method process.
        first: (String, bool),
        /// The second writer, and whether it is a method process.
        second: (String, bool),
    },
    /// A [`Limits`] bound was reached; the simulation can be resumed.
    LimitReached {
        /// Simulated time when the limit hit.
        at: SimTime,
        /// The limit.
        limit: Limit,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Deadlock { at, blocked } => {
                write!(f, "deadlock at {at}: ")?;
                for (i, b) in blocked.iter().enumerate() {
                    if i > 0 {
                        f.write_str("; ")?;
                    }
                    write!(f, "{b}")?;
                }
                Ok(())
            }
            SimError::MultipleDrivers {
                at,
                signal,
                first,
                second,
                ..
            } => write!(
                f,
                "signal {signal} has more than one driver: {} and {} (at {at})",
                first.0, second.0
            ),
            SimError::LimitReached { at, limit } => match limit {
                Limit::MaxTime(t) => write!(f, "time limit {t} reached at {at}"),
                Limit::MaxEvents(n) => write!(f, "limit of {n} activations reached at {at}"),
            },
        }
    }
}

impl std::error::Error for SimError {}

/// A warning the kernel reports while the simulation goes on (see
/// [`Simulation::set_report_handler`](crate::Simulation::set_report_handler)).
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Report {
    /// A method notified, immediately, an event it is statically sensitive to: IEEE
    /// 1666-2011 has it not run again for that (SystemC warning W536).
    SelfNotificationIgnored {
        /// The method's name.
        process: String,
    },
}

/// Figures of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunStats {
    /// Simulated time when the run returned.
    pub end_time: SimTime,
    /// Process activations (thread resumptions and method calls) in this run.
    pub activations: u64,
    /// Delta cycles in this run.
    pub delta_cycles: u64,
}
