//! What every module of the `At` netlist shares: the kernel handle and the clock (cycle
//! arithmetic), the run-time counts, fault injection (mutants included), and the `.state` probes of stages.

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll};

use tlm::trace::{Kind, Probe, Value};
use tlm::{Event, SimHandle, SimTime, Wait};

use crate::accel::counts::Counts;
use crate::accel::mutant::Mutant;

/// The clock, the counts and the injected faults of one elaboration.
pub(crate) struct Env {
    pub h: SimHandle,
    pub period_ps: u64,
    pub counts: Counts,
    /// Fault injection: the FIFO whose reader never reads it.
    stalled_fifo: Option<String>,
    /// Never notified: what a stalled reader waits on (`top.fault.stall`).
    stall: Event,
    /// Per unit, `<unit>.done`: what a stage waits on when its unit hangs (never notified).
    hung: Vec<Event>,
    /// Fault injection: a deliberate bug in stage 1 or the collector.
    pub mutant: Option<Mutant>,
}

impl Env {
    pub fn new(
        h: &SimHandle,
        period_ps: u64,
        stalled_fifo: Option<String>,
        stall: Event,
        hung: Vec<Event>,
        mutant: Option<Mutant>,
    ) -> Env {
        Env {
            h: h.clone(),
            period_ps,
            counts: Counts::default(),
            stalled_fifo,
            stall,
            hung,
            mutant,
        }
    }
    /// The current cycle.
    #[inline]
    pub fn cycle(&self) -> u64 {
        self.h.now().as_ps() / self.period_ps
    }
    /// One clock period.
    #[inline]
    pub fn one_cycle(&self) -> SimTime {
        SimTime::from_ps(self.period_ps)
    }
    /// Suspend until cycle `c` (no event if it is now). A plain future, not an `async fn`:
    /// the stages await it several times per test, mostly when it is already ready.
    #[inline]
    pub fn until(&self, c: u64) -> Until<'_> {
        let t = c * self.period_ps;
        let now = self.h.now().as_ps();
        Until((t > now).then(|| self.h.wait(SimTime::from_ps(t - now))))
    }
    /// The first cycle boundary at or after `t`.
    #[inline]
    pub fn cycle_at_or_after(&self, t: SimTime) -> u64 {
        t.as_ps().div_ceil(self.period_ps)
    }
    /// Fault injection: the reader of `fifo` never reads it.
    pub async fn stall_if(&self, fifo: &str) {
        if self.stalled_fifo.as_deref() == Some(fifo) {
            loop {
                self.stall.wait().await;
            }
        }
    }
    /// A unit hung by fault injection: wait for ever on its `done` event.
    pub async fn hang(&self, state: &Probe, unit: u8) -> u64 {
        if state.is_recording() {
            state.set(Value::Str("stuck".into()));
        }
        loop {
            self.hung[usize::from(unit)].wait().await;
        }
    }
}

/// A stage's `<name>.state` probe (`idle`, `busy`, `stalled`, `stuck`).
pub(crate) fn state_probe(h: &SimHandle, name: &str) -> Probe {
    h.probe(&format!("{name}.state"), Kind::Str)
}

#[inline]
pub(crate) fn set_state(p: &Probe, s: &'static str) {
    if p.is_recording() {
        p.set(Value::Str(s.to_string()));
    }
}

/// Future returned by [`Env::until`]: ready at once, or the kernel's timed wait.
#[must_use = "futures do nothing unless awaited"]
pub(crate) struct Until<'a>(Option<Wait<'a>>);

impl Future for Until<'_> {
    type Output = ();
    #[inline(always)]
    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        match &mut self.0 {
            None => Poll::Ready(()),
            Some(w) => Pin::new(w).poll(cx),
        }
    }
}
