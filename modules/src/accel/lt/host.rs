//! The `Lt` host's window and clock ([`LtHost`]): rays it may have unanswered, its local time
//! running ahead of the kernel by at most a quantum, and the batch's end.

use std::collections::VecDeque;

use tlm::tlm::QuantumKeeper;
use tlm::{SimHandle, SimTime};

/// One batch's host: when it is free, the answer times of its last `window` rays, its
/// quantum keeper.
pub(crate) struct LtHost {
    h: SimHandle,
    qk: QuantumKeeper,
    window: usize,
    /// When the host can send its next ray (before the window and its time per ray).
    pub free: SimTime,
    answered: VecDeque<SimTime>,
}

impl LtHost {
    /// A host free now, with `window` rays in flight at most.
    pub fn new(h: &SimHandle, quantum: SimTime, window: usize) -> LtHost {
        LtHost {
            h: h.clone(),
            qk: QuantumKeeper::new(h, quantum),
            window,
            free: h.now(),
            answered: VecDeque::new(),
        }
    }

    /// When the next ray goes out: the host free and a window slot free (the oldest
    /// unanswered ray's answer back), plus the host's time per ray.
    #[inline]
    pub fn next_send(&mut self, host_per_ray: SimTime) -> SimTime {
        let mut t = self.free;
        if self.answered.len() >= self.window {
            if let Some(a) = self.answered.pop_front() {
                t = t.max(a);
            }
        }
        t + host_per_ray
    }

    /// A ray's answer is back at `back`; a blocking host (a window of 1) waits for it.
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
