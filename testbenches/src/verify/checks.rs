//! Protocol checks as monitors: every ray answered once and in issue order, no FIFO above
//! its depth, the IdFifo never above the design's depth, no ray faster than the design's
//! least latency, nothing left in flight at the end.
//!
//! They watch the trace (see [`super::monitor`]): `top.accel.rays` slices (a ray's entry
//! and answer), every FIFO's occupancy, `top.accel.tests` slices. The depths and the least
//! latency come from the design ([`Elaboration`], `Accelerator::min_ray_cycles`), never
//! from the run.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt;
use std::rc::Rc;

use modules::accel::Elaboration;
use tlm::trace::Value;
use tlm::SimTime;

use super::monitor::{Monitors, What};
use crate::testbench::{RAY_TRACK, TEST_TRACK};

/// The name of the IdFifo (its depth is checked against the design's).
pub const ID_FIFO: &str = "top.accel.idfifo";

/// A failed check.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Violation {
    /// Which check (`answer-order`, `fifo-depth`, `idfifo-depth`, `min-latency`,
    /// `in-flight`, `scoreboard`, ...).
    pub check: &'static str,
    /// The ray (global sequence number), when one is to blame.
    pub ray: Option<u64>,
    /// What was seen.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.ray {
            Some(r) => write!(f, "{} failed at ray {r}: {}", self.check, self.detail),
            None => write!(f, "{} failed: {}", self.check, self.detail),
        }
    }
}

#[derive(Default)]
struct State {
    period_ps: u64,
    id_fifo_depth: usize,
    depths: BTreeMap<String, usize>,
    occupancy: BTreeMap<String, i64>,
    /// Rays expected (sequence number, least cycles), not yet answered.
    expected: BTreeMap<u64, u64>,
    entered: BTreeMap<u64, SimTime>,
    last_entered: Option<u64>,
    last_answered: Option<u64>,
    open_tests: BTreeMap<u64, SimTime>,
    answered: u64,
    violations: Vec<Violation>,
}

impl State {
    fn fail(&mut self, check: &'static str, ray: Option<u64>, detail: String) {
        self.violations.push(Violation { check, ray, detail });
    }
}

/// The protocol checks of one elaboration.
#[derive(Clone)]
pub struct ProtocolChecks(Rc<RefCell<State>>);

impl ProtocolChecks {
    /// Attach the checks for `elab` (clock period `period`) to `m`.
    pub fn attach(m: &mut Monitors, elab: &Elaboration, period: SimTime) -> ProtocolChecks {
        let st = State {
            period_ps: period.as_ps(),
            id_fifo_depth: elab.id_fifo_capacity,
            depths: elab.fifos.iter().cloned().collect(),
            ..State::default()
        };
        let checks = ProtocolChecks(Rc::new(RefCell::new(st)));
        for (name, _) in &elab.fifos {
            let s = checks.0.clone();
            let n = name.clone();
            m.on(name, move |o| {
                let What::Value(Value::Int(v)) = o.what else {
                    return;
                };
                let mut s = s.borrow_mut();
                s.occupancy.insert(n.clone(), *v);
                let v = usize::try_from(*v).unwrap_or(usize::MAX);
                if n == ID_FIFO {
                    if v > s.id_fifo_depth {
                        let d = s.id_fifo_depth;
                        let ray = s.last_entered;
                        s.fail(
                            "idfifo-depth",
                            ray,
                            format!("{n} holds {v} ids at {}, the design's depth is {d}", o.time),
                        );
                    }
                } else if let Some(&d) = s.depths.get(&n) {
                    if v > d {
                        let ray = s.last_entered;
                        s.fail(
                            "fifo-depth",
                            ray,
                            format!("{n} holds {v} at {}, its depth is {d}", o.time),
                        );
                    }
                }
            });
        }
        let s = checks.0.clone();
        m.on(RAY_TRACK, move |o| {
            let mut s = s.borrow_mut();
            match o.what {
                What::Begin { id, .. } => {
                    if !s.expected.contains_key(&id) {
                        s.fail("answer-once", Some(id), "entered but never sent".into());
                    } else if s.entered.contains_key(&id) {
                        s.fail("answer-once", Some(id), "entered twice".into());
                    }
                    if s.last_entered.is_some_and(|l| l >= id) {
                        let l = s.last_entered;
                        s.fail(
                            "answer-order",
                            Some(id),
                            format!("entered after ray {l:?}: not in issue order"),
                        );
                    }
                    s.last_entered = Some(id);
                    s.entered.insert(id, o.time);
                }
                What::End { id } => {
                    let Some(t0) = s.entered.remove(&id) else {
                        s.fail("answer-once", Some(id), "answered without entering".into());
                        return;
                    };
                    if s.last_answered.is_some_and(|l| l >= id) {
                        let l = s.last_answered;
                        s.fail(
                            "answer-order",
                            Some(id),
                            format!("answered after ray {l:?}: not in issue order"),
                        );
                    }
                    s.last_answered = Some(id);
                    s.answered += 1;
                    let cycles = (o.time - t0).as_ps() / s.period_ps;
                    match s.expected.remove(&id) {
                        Some(min) if cycles < min => s.fail(
                            "min-latency",
                            Some(id),
                            format!(
                                "{cycles} cycles from its first test to its answer; the design \
                                 needs at least {min}"
                            ),
                        ),
                        Some(_) => {}
                        None => s.fail("answer-once", Some(id), "answered twice".into()),
                    }
                }
                What::Value(_) => {}
            }
        });
        let s = checks.0.clone();
        m.on(TEST_TRACK, move |o| {
            let mut s = s.borrow_mut();
            match o.what {
                What::Begin { id, .. } => {
                    s.open_tests.insert(id, o.time);
                }
                What::End { id } => {
                    s.open_tests.remove(&id);
                }
                What::Value(_) => {}
            }
        });
        checks
    }

    /// Ray `seq` was sent; the design answers it in at least `min_cycles`.
    pub fn expect(&self, seq: u64, min_cycles: u64) {
        self.0.borrow_mut().expected.insert(seq, min_cycles);
    }

    /// Rays answered so far.
    pub fn answered(&self) -> u64 {
        self.0.borrow().answered
    }

    /// At the end of a run (every record dispatched): nothing may be left in flight.
    pub fn finish(&self) {
        let mut s = self.0.borrow_mut();
        if let Some((&seq, _)) = s.expected.iter().next() {
            let n = s.expected.len();
            s.fail(
                "in-flight",
                Some(seq),
                format!("{n} rays sent but never answered"),
            );
        }
        if let Some((&id, &t)) = s.open_tests.iter().next() {
            let ray = id >> 20;
            s.fail(
                "in-flight",
                Some(ray),
                format!("a test opened at {t} never completed"),
            );
        }
        let left: Vec<String> = s
            .occupancy
            .iter()
            .filter(|(_, &v)| v != 0)
            .map(|(n, v)| format!("{n} holds {v}"))
            .collect();
        if !left.is_empty() {
            let ray = s.last_entered;
            s.fail("in-flight", ray, format!("at the end {}", left.join(", ")));
        }
    }

    /// Every violation so far, in the order seen.
    pub fn violations(&self) -> Vec<Violation> {
        self.0.borrow().violations.clone()
    }
}
