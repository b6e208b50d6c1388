//! The register files the pipeline's modules share: the ray registers (written by the issue
//! logic, read by stage 1), the result registers (written by stage 1, read by the collector)
//! and the completion registers (written by the stage a test leaves from, read by the
//! collector, with the `top.accel.pipe.done` event).

use std::cell::RefCell;

use tlm::trace::{Kind, Probe, Track};
use tlm::{Event, SimHandle};

use crate::datapath::DpRay;
use crate::geom::Hit;

/// Ray registers: a ray is read by stage 1 at most a few rays after it was issued (the
/// pipeline input FIFO holds two tests), so eight slots are never overwritten early.
pub(crate) const RAY_SLOTS: usize = 8;

/// The ray registers (datapath format).
#[derive(Default)]
pub(crate) struct RayRegisters(RefCell<Vec<DpRay>>);

impl RayRegisters {
    /// Write slot `slot`.
    pub fn write(&self, slot: u32, ray: DpRay) {
        let mut regs = self.0.borrow_mut();
        if regs.len() < RAY_SLOTS {
            regs.resize(RAY_SLOTS, ray);
        }
        regs[slot as usize] = ray;
    }
    /// Read slot `slot`.
    #[inline]
    pub fn read(&self, slot: u32) -> DpRay {
        self.0.borrow()[slot as usize]
    }
}

/// A test's completion: its number, the cycle its last result is ready, the units whose
/// results it still holds.
pub(crate) type Completion = (u64, u64, u32);

/// Result and completion registers, indexed by test number modulo a power of two at least
/// the IdFifo's depth (at most that many tests are in flight).
pub(crate) struct TestRegisters {
    results: RefCell<Vec<Option<Hit>>>,
    done: RefCell<Vec<Completion>>,
    mask: u64,
    done_ev: Event,
}

impl TestRegisters {
    /// Registers for `in_flight` tests; declares `top.accel.pipe.done`.
    pub fn new(h: &SimHandle, in_flight: usize) -> TestRegisters {
        let n = in_flight.next_power_of_two();
        TestRegisters {
            results: RefCell::new(vec![None; n]),
            done: RefCell::new(vec![(u64::MAX, 0, 0); n]),
            mask: n as u64 - 1,
            done_ev: Event::new(h, "top.accel.pipe.done"),
        }
    }
    #[inline]
    fn slot(&self, test: u64) -> usize {
        (test & self.mask) as usize
    }
    /// Stage 1 stores a test's datapath result.
    #[inline]
    pub fn set_result(&self, test: u64, hit: Option<Hit>) {
        self.results.borrow_mut()[self.slot(test)] = hit;
    }
    /// The collector reads it.
    #[inline]
    pub fn result(&self, test: u64) -> Option<Hit> {
        self.results.borrow()[self.slot(test)]
    }
    /// A test leaves the pipeline (its result is ready at `ready`).
    #[inline]
    pub fn complete(&self, test: u64, ready: u64, used: u32) {
        self.done.borrow_mut()[self.slot(test)] = (test, ready, used);
        self.done_ev.notify();
    }
    /// Wait until `test` has completed: (ready cycle, units held).
    pub async fn completed(&self, test: u64) -> (u64, u32) {
        let slot = self.slot(test);
        loop {
            let d = self.done.borrow()[slot];
            if d.0 == test {
                return (d.1, d.2);
            }
            self.done_ev.wait().await;
        }
    }
}

/// The accelerator's probes and slice tracks (`top.accel.ray`, `.object`, `.best_t`, `.hit`;
/// `top.accel.rays`, `top.accel.tests`).
#[derive(Clone)]
pub(crate) struct AccelProbes {
    pub ray: Probe,
    pub object: Probe,
    pub best_t: Probe,
    pub hit: Probe,
    pub rays: Track,
    pub tests: Track,
}

impl AccelProbes {
    pub fn new(h: &SimHandle) -> AccelProbes {
        AccelProbes {
            ray: h.probe("top.accel.ray", Kind::Int),
            object: h.probe("top.accel.object", Kind::Int),
            best_t: h.probe("top.accel.best_t", Kind::Real),
            hit: h.probe("top.accel.hit", Kind::Bool),
            rays: h.track("top.accel.rays"),
            tests: h.track("top.accel.tests"),
        }
    }
}

/// The slice id of a ray-object test on `top.accel.tests`.
#[inline]
pub(crate) fn test_id(seq: u64, object: u32) -> u64 {
    (seq << 20) ^ u64::from(object)
}
