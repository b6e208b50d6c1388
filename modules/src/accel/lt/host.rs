//! The `Lt` host's window and clock ([`LtHost`]): rays it may have unanswered, its local time
//! running ahead of the kernel by at most a quantum, and the batch's end.

use std::collections::VecDeque;

use tlm::tlm::QuantumKeeper;
use tlm::{SimHandle, SimTime};

/// One batch's host: when it is free, the answer times its window still waits on, its
/// quantum keeper.
pub(crate) struct LtHost {
    h: SimHandle,
    qk: QuantumKeeper,
    window: usize,
    /// When the host can send its next ray (before the window and its time per ray).
    pub free: SimTime,
    /// Rays sent.
    sent: usize,
    /// Answers back (in the order they come back) that no send has waited on yet.
    answered: VecDeque<SimTime>,
}

impl LtHost {
    /// A host free now, with `window` rays in flight at most (at least one).
    pub fn new(h: &SimHandle, quantum: SimTime, window: usize) -> LtHost {
        LtHost {
            h: h.clone(),
            qk: QuantumKeeper::new(h, quantum),
            window: window.max(1),
            free: h.now(),
            sent: 0,
            answered: VecDeque::new(),
        }
    }

    /// Whether the next ray's send time is known: the window has room, or the answer that
    /// makes room is back.
    #[inline]
    pub fn can_send(&self) -> bool {
        self.sent < self.window || !self.answered.is_empty()
    }

    /// When the next ray goes out: the host free and a window slot free (with the window
    /// full, the answer that frees a slot back: the oldest not yet waited on), plus the host's
    /// time per ray.
    #[inline]
    pub fn next_send(&mut self, host_per_ray: SimTime) -> SimTime {
        let mut t = self.free;
        if self.sent >= self.window {
            if let Some(a) = self.answered.pop_front() {
                t = t.max(a);
            }
        }
        self.sent += 1;
        t + host_per_ray
    }

    /// A ray's answer is back at `back` (answers come in the order they are back); a
    /// blocking host (a window of 1) waits for it.
    #[inline]
    pub fn answered(&mut self, back: SimTime) {
        self.answered.push_back(back);
        if self.window <= 1 {
            self.free = self.free.max(back);
        }
    }

    /// Synchronise with the kernel once the local time is a quantum ahead.
    #[inline]
    pub async fn sync(&mut self) {
        self.qk.set(self.free - self.h.now());
        if self.qk.need_sync() {
            self.qk.sync().await;
        }
    }

    /// The batch ends when its last answer is back.
    pub async fn finish(self) {
        let end = self
            .answered
            .iter()
            .copied()
            .max()
            .unwrap_or(self.free)
            .max(self.free);
        let now = self.h.now();
        if end > now {
            self.h.wait(end - now).await;
        }
    }
}
