//! `IntersectTest`'s shared machinery: the unit modules' state (next-free cycle, busy flag,
//! operation counts) and the timing rule of a stage, used by the `At` stage processes and by
//! the `Lt` schedule alike.

use std::cell::{Cell, RefCell};

use glam::DVec3;
use tlm::trace::{Kind, Probe, Value};
use tlm::SimHandle;

use super::preset::{OpT, StageT};
use crate::algorithm::Algorithm;
use crate::geom::{Ray, Shape};

/// State of one unit module (`DotProduct`, `Divider`, `Sqrt`, multiplier): it accepts an
/// operation at `next_free` at the earliest (its initiation interval after the last one).
pub(crate) struct UnitState {
    slots: RefCell<Reservations>,
    inflight: Cell<u32>,
    ops: Cell<u64>,
    wait_cycles: Cell<u64>,
    busy: Option<Probe>,
}

/// All unit modules of an elaboration.
pub(crate) struct Units {
    u: Vec<UnitState>,
    /// Fault injection: (unit, operations it completes before it hangs).
    stuck: Option<(u8, u64)>,
}

/// Per-unit figures after a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct UnitCounts {
    pub ops: u64,
    pub wait_cycles: u64,
}

impl Units {
    /// `names` of the units; probes `<name>.busy` when `h` is given.
    pub fn new(names: &[String], h: Option<&SimHandle>, stuck: Option<(u8, u64)>) -> Units {
        Units {
            u: names
                .iter()
                .map(|n| UnitState {
                    slots: RefCell::new(Reservations::default()),
                    inflight: Cell::new(0),
                    ops: Cell::new(0),
                    wait_cycles: Cell::new(0),
                    busy: h.map(|h| h.probe(&format!("{n}.busy"), Kind::Bool)),
                })
                .collect(),
            stuck,
        }
    }

    pub fn counts(&self, i: usize) -> UnitCounts {
        let u = &self.u[i];
        UnitCounts {
            ops: u.ops.get(),
            wait_cycles: u.wait_cycles.get(),
        }
    }

    /// Run a stage's steps from cycle `entry`: each operation starts at the first cycle its
    /// unit can accept it (a shared unit's contention costs cycles here: the unit's issue
    /// slots are a reservation table, so a later step reserved ahead does not block an
    /// earlier request), steps in sequence, operations of a step in parallel. Marks the
    /// units in `used`. Returns the cycle the last result is ready, or `Err(unit)` if an
    /// injected fault hangs that unit.
    #[inline]
    pub fn run(&self, entry: u64, steps: &[Vec<OpT>], used: &mut u32) -> Result<u64, u8> {
        let mut t = entry;
        for step in steps {
            let mut end = t;
            for op in step {
                let u = &self.u[op.unit as usize];
                if let Some((su, after)) = self.stuck {
                    if su == op.unit && u.ops.get() >= after {
                        return Err(su);
                    }
                }
                let ii = u64::from(op.ii_cycles);
                let start = {
                    let mut r = u.slots.borrow_mut();
                    r.prune(entry);
                    r.reserve(t, ii)
                };
                u.ops.set(u.ops.get() + 1);
                u.wait_cycles.set(u.wait_cycles.get() + (start - t));
                end = end.max(start + u64::from(op.latency_cycles));
                let bit = 1u32 << (op.unit & 31);
                if *used & bit == 0 {
                    *used |= bit;
                    u.inflight.set(u.inflight.get() + 1);
                    if let Some(p) = &u.busy {
                        if p.is_recording() {
                            p.set(Value::Bool(true));
                        }
                    }
                }
            }
            t = end;
        }
        Ok(t)
    }

    /// The results of the units in `used` have been taken.
    #[inline]
    pub fn release(&self, used: u32) {
        let mut m = used;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let u = &self.u[i];
            let n = u.inflight.get().saturating_sub(1);
            u.inflight.set(n);
            if n == 0 {
                if let Some(p) = &u.busy {
                    if p.is_recording() {
                        p.set(Value::Bool(false));
                    }
                }
            }
        }
    }
}

/// Cycle a test leaves a stage and the stage's next-free cycle, for a test entering at
/// `entry` (stage index `s`, 0-based, `miss_at` the stage whose decision made it a miss).
#[inline]
pub(crate) fn stage_times(
    units: &Units,
    st: &StageT,
    s: usize,
    miss_at: u8,
    entry: u64,
    used: &mut u32,
) -> Result<u64, u8> {
    let skip = miss_at != 0 && s + 1 > usize::from(miss_at);
    let ops_end = if skip {
        entry
    } else {
        units.run(entry, &st.steps, used)?
    };
    Ok(ops_end.max(entry + u64::from(st.base_cycles)))
}

/// The stage at which a missing test's fate was decided (3 or 4; 0 for a hit): misses at
/// stage 3 skip the square root / divider and the point, misses at 4 skip the point. The
/// decision is replayed in `f64` on the host's ray and the loaded (rounded) shape: it only
/// times the test (a ray within rounding of the boundary may be timed as the other kind of
/// miss), the result is always the bit-true datapath's.
pub(crate) fn miss_stage(
    r: &Ray,
    shape: &Shape,
    algorithm: Algorithm,
    hit: bool,
    tolerance: f64,
) -> u8 {
    if hit {
        return 0;
    }
    match *shape {
        Shape::Sphere { center, radius } => {
            let m: DVec3 = r.origin - center;
            let b = m.dot(r.dir);
            let c = m.dot(m) - radius * radius;
            let disc = match algorithm {
                Algorithm::Textbook => b * b - c,
                Algorithm::Robust => {
                    let v = m - b * r.dir;
                    radius * radius - v.dot(v)
                }
            };
            if (c > 0.0 && b > 0.0) || disc < 0.0 {
                3
            } else {
                4
            }
        }
        Shape::Plane { normal, .. } => {
            if normal.dot(r.dir).abs() < tolerance {
                3
            } else {
                4
            }
        }
    }
}

/// A unit's reserved issue slots `[start, end)`, sorted and disjoint.
#[derive(Debug, Default, Clone)]
pub(crate) struct Reservations(pub Vec<(u64, u64)>);

impl Reservations {
    /// The first cycle at or after `t` with `ii` free cycles; reserves them.
    #[inline]
    pub fn reserve(&mut self, t: u64, ii: u64) -> u64 {
        let after_all = match self.0.last() {
            None => true,
            Some(&(_, b)) => b <= t,
        };
        if after_all {
            self.0.push((t, t + ii));
            return t;
        }
        let mut s = t;
        for &(a, b) in &self.0 {
            if b <= s {
                continue;
            }
            if a >= s + ii {
                break;
            }
            s = b;
        }
        let at = self.0.partition_point(|&(a, _)| a < s);
        self.0.insert(at, (s, s + ii));
        s
    }
    /// Forget slots that end at or before `before` (no request can reach them).
    #[inline]
    pub fn prune(&mut self, before: u64) {
        let n = self.0.iter().take_while(|&&(_, b)| b <= before).count();
        if n > 0 {
            self.0.drain(..n);
        }
    }
}
