//! [`ClockSignal`]: a clock channel (SystemC `sc_clock`), a `bool` [`Signal`] driven by the
//! kernel with a period, a duty cycle, a start time and the first edge's direction.
//!
//! At the start time the clock takes its first edge (rising if `posedge_first`, else
//! falling), then alternates: high for `period * duty_cycle`, low for the rest. Like
//! SystemC's, each edge is written by an internal method process and becomes visible after
//! the update phase: processes sensitive to [`ClockSignal::posedge_event`] run in the delta
//! cycle after the clock's edge method. An edge at time zero happens in the initialization
//! phase.
//!
//! ```
//! use tlm::{ClockSignal, SimTime, Simulation};
//! use std::{cell::RefCell, rc::Rc};
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let clk = ClockSignal::builder(&h, "top.clk").period(SimTime::from_ns(10)).build();
//! let rises = Rc::new(RefCell::new(Vec::new()));
//! let (hh, r) = (h.clone(), rises.clone());
//! h.process("top.counter").sensitive(&clk.posedge_event()).dont_initialize().method(move || {
//!     r.borrow_mut().push(hh.now().as_ps() / 1_000);
//! });
//! sim.run_for(SimTime::from_ns(37)).unwrap();
//! assert_eq!(*rises.borrow(), [0, 10, 20, 30]);
//! assert!(!clk.read()); // low from 35 ns (high for 5 ns of each 10)
//! ```

use std::rc::Rc;

use crate::event::Event;
use crate::kernel::SimHandle;
use crate::signal::{Signal, WriterPolicy};
use crate::time::SimTime;

/// A clock channel. Clones refer to the same clock.
#[derive(Clone)]
pub struct ClockSignal {
    inner: Rc<ClockInner>,
}

struct ClockInner {
    signal: Signal<bool>,
    period: SimTime,
    duty_cycle: f64,
    start_time: SimTime,
    posedge_first: bool,
}

/// Options of a [`ClockSignal`]; defaults: period 1 ns, duty cycle 0.5, start time 0,
/// rising edge first.
#[must_use = "a builder does nothing until `build` is called"]
pub struct ClockBuilder<'a> {
    h: &'a SimHandle,
    name: String,
    period: SimTime,
    duty_cycle: f64,
    start_time: SimTime,
    posedge_first: bool,
}

impl ClockBuilder<'_> {
    /// The period (must be above zero).
    pub fn period(mut self, period: SimTime) -> Self {
        self.period = period;
        self
    }
    /// The fraction of the period the clock is high; outside (0, 1) it is 0.5, as in
    /// SystemC.
    pub fn duty_cycle(mut self, duty_cycle: f64) -> Self {
        self.duty_cycle = duty_cycle;
        self
    }
    /// The time of the first edge.
    pub fn start_time(mut self, start_time: SimTime) -> Self {
        self.start_time = start_time;
        self
    }
    /// Whether the first edge rises (the clock starts low) or falls (it starts high).
    pub fn posedge_first(mut self, posedge_first: bool) -> Self {
        self.posedge_first = posedge_first;
        self
    }
    /// Create the clock and its two edge processes.
    pub fn build(self) -> ClockSignal {
        assert!(
            self.period > SimTime::ZERO,
            "tlm: clock {} needs a period above zero",
            self.name
        );
        let duty = if self.duty_cycle > 0.0 && self.duty_cycle < 1.0 {
            self.duty_cycle
        } else {
            0.5
        };
        let high = SimTime::from_ps((self.period.as_ps() as f64 * duty).round() as u64);
        let low = self.period - high;
        let h = self.h;
        let name = &self.name;
        // Written by the two edge processes (the policy check is for user writers).
        let signal = Signal::with_policy(h, name, !self.posedge_first, WriterPolicy::ManyWriters);
        let next_pos = Event::new(h, &format!("{name}.next_posedge"));
        let next_neg = Event::new(h, &format!("{name}.next_negedge"));
        let (sig, neg) = (signal.clone(), next_neg.clone());
        h.process(&format!("{name}_posedge_action"))
            .sensitive(&next_pos)
            .dont_initialize()
            .method(move || {
                neg.notify_after(high);
                sig.write(true);
            });
        let (sig, pos) = (signal.clone(), next_pos.clone());
        h.process(&format!("{name}_negedge_action"))
            .sensitive(&next_neg)
            .dont_initialize()
            .method(move || {
                pos.notify_after(low);
                sig.write(false);
            });
        let first = if self.posedge_first {
            next_pos
        } else {
            next_neg
        };
        first.notify_after(self.start_time);
        ClockSignal {
            inner: Rc::new(ClockInner {
                signal,
                period: self.period,
                duty_cycle: duty,
                start_time: self.start_time,
                posedge_first: self.posedge_first,
            }),
        }
    }
}

impl ClockSignal {
    /// Start building a clock named `name`.
    pub fn builder<'a>(h: &'a SimHandle, name: &str) -> ClockBuilder<'a> {
        ClockBuilder {
            h,
            name: name.to_string(),
            period: SimTime::from_ns(1),
            duty_cycle: 0.5,
            start_time: SimTime::ZERO,
            posedge_first: true,
        }
    }
    /// A clock with period `period` and the defaults otherwise.
    pub fn new(h: &SimHandle, name: &str, period: SimTime) -> ClockSignal {
        Self::builder(h, name).period(period).build()
    }
    /// The clock's name.
    pub fn name(&self) -> &str {
        self.inner.signal.name()
    }
    /// The period.
    pub fn period(&self) -> SimTime {
        self.inner.period
    }
    /// The duty cycle in force (0.5 if the one given was outside (0, 1)).
    pub fn duty_cycle(&self) -> f64 {
        self.inner.duty_cycle
    }
    /// The time of the first edge.
    pub fn start_time(&self) -> SimTime {
        self.inner.start_time
    }
    /// Whether the first edge rises.
    pub fn posedge_first(&self) -> bool {
        self.inner.posedge_first
    }
    /// The current level.
    pub fn read(&self) -> bool {
        self.inner.signal.read()
    }
    /// The clock as a `bool` signal (to read, or to wait on its events).
    pub fn signal(&self) -> &Signal<bool> {
        &self.inner.signal
    }
    /// Notified after each rising edge.
    pub fn posedge_event(&self) -> Event {
        self.inner.signal.posedge_event()
    }
    /// Notified after each falling edge.
    pub fn negedge_event(&self) -> Event {
        self.inner.signal.negedge_event()
    }
    /// Notified after each edge.
    pub fn changed(&self) -> &Event {
        self.inner.signal.changed()
    }
}
