//! The DRAM channel behind the node cache and holding the object records: one request at a
//! time on the command bus, `access_cycles` memory clocks from a request to its first data
//! beat (closed page: every request pays the row activate), its bursts back to back on the
//! data bus, requests served in arrival order. Banks, refresh and write-to-read turnaround
//! are not modeled: the figures are a lower bound on a real controller's latency.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::accel::design::DramSpec;

/// The channel's state and counts.
#[derive(Clone, Debug)]
pub(crate) struct Dram {
    clock_ps: u64,
    burst_bytes: u64,
    burst_ps: u64,
    access_ps: u64,
    cmd_free: u64,
    bus_free: u64,
    outstanding: BinaryHeap<Reverse<u64>>,
    pub requests: u64,
    pub bytes: u64,
    pub max_queue: u64,
}

impl Dram {
    pub fn new(spec: &DramSpec) -> Dram {
        let clock_ps = (1e6 / spec.clock_mhz).round() as u64;
        Dram {
            clock_ps,
            burst_bytes: spec.burst_bytes(),
            burst_ps: clock_ps * spec.burst_beats / 2,
            access_ps: clock_ps * spec.access_cycles,
            cmd_free: 0,
            bus_free: 0,
            outstanding: BinaryHeap::new(),
            requests: 0,
            bytes: 0,
            max_queue: 0,
        }
    }

    /// A request for `bytes` at byte address `addr` made at `t_ps`: when its last beat has
    /// arrived (a read) or been written, picoseconds.
    pub fn request(&mut self, t_ps: u64, addr: u64, bytes: u64) -> u64 {
        let first = addr / self.burst_bytes;
        let last = (addr + bytes.max(1) - 1) / self.burst_bytes;
        let bursts = last - first + 1;
        // The memory clock edge at or after the request.
        let t = t_ps.div_ceil(self.clock_ps) * self.clock_ps;
        let start = t.max(self.cmd_free);
        let data = bursts * self.burst_ps;
        self.cmd_free = start + data;
        let first_beat = (start + self.access_ps).max(self.bus_free);
        self.bus_free = first_beat + data;
        let done = self.bus_free;
        while self.outstanding.peek().is_some_and(|r| r.0 <= t_ps) {
            self.outstanding.pop();
        }
        self.outstanding.push(Reverse(done));
        self.max_queue = self.max_queue.max(self.outstanding.len() as u64);
        self.requests += 1;
        self.bytes += bursts * self.burst_bytes;
        done
    }

    /// Requests not yet answered at `t_ps` (the queue's occupancy).
    pub fn queue_at(&mut self, t_ps: u64) -> u64 {
        while self.outstanding.peek().is_some_and(|r| r.0 <= t_ps) {
            self.outstanding.pop();
        }
        self.outstanding.len() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latency_and_bandwidth_of_the_seed_boards_memory() {
        let mut d = Dram::new(&DramSpec::XUPV5_DDR2);
        // 5 ns clock: 90 ns to the first beat, 10 ns a 32-byte burst.
        assert_eq!(d.request(0, 0, 64), 110_000);
        // Back to back: the second request's command waits for the first's 20 ns.
        assert_eq!(d.request(0, 64, 64), 130_000);
        // A request straddling a burst boundary costs two bursts.
        assert_eq!(d.request(1_000_000, 24, 16), 1_000_000 + 110_000);
        assert_eq!((d.requests, d.bytes), (3, 192));
        assert_eq!(d.max_queue, 2);
        assert_eq!(d.queue_at(120_000), 1);
        // Peak: 8 bytes a beat, two beats a clock at 200 MHz.
        assert_eq!(DramSpec::XUPV5_DDR2.peak_bytes_per_s(), 3.2e9);
    }
}
