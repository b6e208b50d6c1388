//! Run-time counts every fidelity keeps ([`Counts`]): rays, tests, busy cycles, datapath
//! exceptions, model errors.

use std::cell::Cell;

use crate::arith::counters::Counters;
use crate::datapath::{DpShape, Outcome};

use super::microarch::{path_index, PATHS};

/// Run-time counts shared by the modules.
#[derive(Debug, Default)]
pub(crate) struct Counts {
    pub tests: Cell<u64>,
    /// Tests per shape path ([`crate::geom::ShapeTag::index`]).
    pub tests_by_shape: [Cell<u64>; PATHS],
    pub rays: Cell<u64>,
    pub busy_cycles: Cell<u64>,
    inside: Cell<u32>,
    busy_from: Cell<u64>,
    pub counters: Cell<Counters>,
    /// Overflows on values a test then discarded (see [`Outcome::overflows_discarded`]).
    pub overflows_discarded: Cell<u64>,
    pub mismatches: Cell<u64>,
    pub load_errors: Cell<u64>,
}

impl Counts {
    /// One test of path index `path` done.
    #[inline]
    pub fn test(&self, path: usize) {
        self.tests.set(self.tests.get() + 1);
        let c = &self.tests_by_shape[path];
        c.set(c.get() + 1);
    }
    /// Tests done, each `(path index, stage)`.
    #[inline]
    pub fn tests_of(&self, tests: &[(usize, u8)]) {
        for &(path, _) in tests {
            self.test(path);
        }
    }
    /// `rays` rays each tested against every one of `shapes`.
    pub fn tests_against(&self, rays: usize, shapes: &[(u32, DpShape)]) {
        self.tests
            .set(self.tests.get() + (rays * shapes.len()) as u64);
        for (_, s) in shapes {
            let c = &self.tests_by_shape[path_index(s.tag())];
            c.set(c.get() + rays as u64);
        }
    }
    /// A ray entered the accelerator at cycle `c`.
    pub fn enter(&self, c: u64) {
        if self.inside.get() == 0 {
            self.busy_from.set(c);
        }
        self.inside.set(self.inside.get() + 1);
    }
    /// A ray's answer left at cycle `c`.
    pub fn leave(&self, c: u64) {
        let n = self.inside.get().saturating_sub(1);
        self.inside.set(n);
        if n == 0 {
            self.busy_cycles
                .set(self.busy_cycles.get() + (c - self.busy_from.get()));
        }
        self.rays.set(self.rays.get() + 1);
    }
    /// A ray busy from `a` to `done` (the `Lt` schedule), counting only new busy cycles.
    pub fn interval(&self, a: u64, done: u64) {
        let from = a.max(self.busy_from.get());
        if done > from {
            self.busy_cycles.set(self.busy_cycles.get() + (done - from));
        }
        self.busy_from.set(self.busy_from.get().max(done));
        self.rays.set(self.rays.get() + 1);
    }
    /// Datapath exceptions of a test or a conversion.
    pub fn add(&self, c: Counters) {
        if c.any() {
            self.counters.set(self.counters.get() + c);
        }
    }
    /// A test's exceptions and its discarded overflows.
    #[inline]
    pub fn add_outcome(&self, c: Counters, out: &Outcome) {
        self.add(c);
        self.discarded(out.overflows_discarded);
    }
    /// Overflows on values tests then discarded.
    #[inline]
    pub fn discarded(&self, n: u32) {
        if n > 0 {
            self.overflows_discarded
                .set(self.overflows_discarded.get() + u64::from(n));
        }
    }
    /// A link transport failed or a result did not match its IdFifo entry.
    pub fn mismatch(&self) {
        self.mismatches.set(self.mismatches.get() + 1);
    }
}
