//! Arbitration of the units that several stage processes share (`At`): on a shared unit the
//! requests of one cycle are served oldest test first (the lowest issue number), so who
//! wins depends on the tests and not on the order the kernel runs the stage processes in
//! within a delta cycle ([`tlm::DeltaOrder`]).
//!
//! A stage whose units no other stage process uses, or whose sharers can only hold younger
//! tests (a lane keeps its tests in order; stage 1 holds the youngest of all), reserves at
//! once ([`crate::accel::pipe::stage_times`]), after the deferred requests of earlier
//! cycles. Any other stage hands its request to the [`Arbiter`], marks its units busy,
//! waits until it would end without contention (at least a cycle: every stage has base
//! cycles) and takes its grant: the first grant at or after a cycle's end serves every
//! request of the cycles before it, sorted by (cycle, test). Each unit's reservation table
//! so sees its requests in time order, the oldest test first within a cycle, as `Lt` makes
//! them; a grant later than the wait costs the stage one more activation.

use std::cell::RefCell;
use std::rc::Rc;

use crate::accel::microarch::{Micro, PATHS};
use crate::accel::pipe::{stage_times, Reservations, Units};

/// One deferred request: stage `s` (0-based) of `path` for test `test`, entered at `entry`,
/// made by stage process `who` ([`Arbiter::process`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Request {
    pub entry: u64,
    pub test: u64,
    pub path: u8,
    pub s: u8,
    pub miss_at: u8,
    pub who: u16,
}

/// How a stage's units are reserved ([`Arbiter::reserve`]).
pub(crate) enum Reservation {
    /// At once: the cycle the results are ready, or the unit an injected fault hung.
    Now(Result<u64, u8>),
    /// By the arbiter: take the grant at this cycle.
    At(u64),
}

/// The arbiter of one elaboration's shared units.
pub(crate) struct Arbiter {
    units: Rc<Units>,
    micro: Rc<Micro>,
    /// Per path and stage, whether its requests wait for the arbiter.
    defers: [Vec<bool>; PATHS],
    /// Per path and stage, whether its operations touch a shared unit.
    shared: [Vec<bool>; PATHS],
    /// Per path and stage, its cycles without contention.
    least: [Vec<u64>; PATHS],
    /// Per path and stage, the units its operations use (bit `unit`).
    masks: [Vec<u32>; PATHS],
    /// Requests not granted yet.
    pending: RefCell<Vec<Request>>,
    /// Per stage process, its last grant: the cycle its results are ready, or the unit an
    /// injected fault hung.
    grants: RefCell<Vec<Result<u64, u8>>>,
}

impl Arbiter {
    /// The arbiter of `micro`'s stages on `units`. A unit is shared when operations of two
    /// stage processes use it: stage 1 is one process, stages 2-5 one process per stage and
    /// lane (`micro.lanes()`).
    pub fn new(units: Rc<Units>, micro: Rc<Micro>) -> Arbiter {
        let lanes = micro.lanes();
        let lane_of = |path: usize| {
            lanes
                .iter()
                .position(|(paths, _)| paths.contains(&path))
                .unwrap_or(0)
        };
        // The stage processes using each unit.
        let mut users: Vec<Vec<(usize, usize)>> = vec![Vec::new(); micro.units.len()];
        for (path, stages) in micro.stages.iter().enumerate() {
            if !micro.paths[path] {
                continue;
            }
            for (s, st) in stages.iter().enumerate() {
                let process = if s == 0 { (0, 0) } else { (lane_of(path), s) };
                for op in st.steps.iter().flatten() {
                    let u = &mut users[usize::from(op.unit)];
                    if !u.contains(&process) {
                        u.push(process);
                    }
                }
            }
        }
        // Whether stage process `q` may hold a test older than stage `s` of `path`'s: a later
        // stage of the same lane (a lane keeps its tests in order), any stage 2-5 of another
        // lane; stage 1 holds the youngest test of all.
        let older = |path: usize, s: usize, q: (usize, usize)| {
            q.1 > 0 && (s == 0 || q.0 != lane_of(path) || q.1 > s)
        };
        let table = |pred: &dyn Fn(usize, usize, (usize, usize)) -> bool| {
            std::array::from_fn(|path| {
                micro.stages[path]
                    .iter()
                    .enumerate()
                    .map(|(s, st)| {
                        let me = if s == 0 { (0, 0) } else { (lane_of(path), s) };
                        micro.paths[path]
                            && st.steps.iter().flatten().any(|op| {
                                users[usize::from(op.unit)]
                                    .iter()
                                    .any(|&q| q != me && pred(path, s, q))
                            })
                    })
                    .collect()
            })
        };
        // A request waits for the arbiter when a process that may hold an older test
        // shares one of its units; otherwise it is the oldest of its cycle on those units
        // and reserves at once, after the pending requests of earlier cycles.
        let defers = table(&older);
        let shared = table(&|_, _, _| true);
        // The cycles a stage takes when no other request contends with it (the least its
        // grant can give): its steps on empty reservation tables.
        let least = std::array::from_fn(|path| {
            micro.stages[path]
                .iter()
                .map(|st| {
                    let mut tables = vec![Reservations::default(); micro.units.len()];
                    let mut t = 0;
                    for step in &st.steps {
                        let mut end = t;
                        for op in step {
                            let table = &mut tables[usize::from(op.unit)];
                            let start = table.reserve(t, u64::from(op.ii_cycles));
                            end = end.max(start + u64::from(op.latency_cycles));
                        }
                        t = end;
                    }
                    t.max(u64::from(st.base_cycles))
                })
                .collect()
        });
        let masks = std::array::from_fn(|path| {
            micro.stages[path]
                .iter()
                .map(|st| {
                    st.steps
                        .iter()
                        .flatten()
                        .fold(0u32, |m, op| m | 1 << (op.unit & 31))
                })
                .collect()
        });
        let processes = 1 + 4 * lanes.len().max(1);
        Arbiter {
            units,
            micro,
            defers,
            shared,
            least,
            masks,
            pending: RefCell::new(Vec::new()),
            grants: RefCell::new(vec![Ok(0); processes]),
        }
    }

    /// The index of stage `s`'s process in lane `lane` (stage 1: 0), for [`Arbiter::request`].
    pub fn process(lane: usize, s: usize) -> u16 {
        if s == 0 {
            0
        } else {
            (1 + 4 * lane + (s - 1)) as u16
        }
    }

    /// Reserve request `r`'s units (marked in `used`): at once when it is the oldest that
    /// may ask for them ([`Reservation::Now`], the cycle its results are ready), else by the
    /// arbiter ([`Reservation::At`]: wait until that cycle, then [`Arbiter::grant`]).
    #[inline(always)]
    pub fn reserve(&self, r: Request, used: &mut u32) -> Reservation {
        let s = usize::from(r.s);
        if self.defers(r.path, s, r.miss_at) {
            return Reservation::At(self.request(r, used));
        }
        self.before_immediate(r.path, s, r.entry);
        let st = &self.micro.stages[usize::from(r.path)][s];
        Reservation::Now(stage_times(&self.units, st, s, r.miss_at, r.entry, used))
    }

    /// Whether stage `s` of `path` waits for the arbiter (it touches a shared unit and the
    /// test was not decided before it).
    #[inline]
    fn defers(&self, path: u8, s: usize, miss_at: u8) -> bool {
        let skip = miss_at != 0 && s + 1 > usize::from(miss_at);
        !skip && self.defers[usize::from(path)][s]
    }

    /// Before stage `s` of `path` reserves at once at cycle `now`: serve the requests of
    /// earlier cycles on the units it shares (they come first in time order).
    #[inline]
    fn before_immediate(&self, path: u8, s: usize, now: u64) {
        if self.shared[usize::from(path)][s] && !self.pending.borrow().is_empty() {
            self.serve(now);
        }
    }

    /// Hand the arbiter request `r`; marks the stage's units in `used` (busy from now, as an
    /// immediate reservation marks them). Returns the cycle to take the grant at: the
    /// stage's end without contention (at least the next cycle, when this cycle's requests
    /// are all in).
    fn request(&self, r: Request, used: &mut u32) -> u64 {
        let (path, s) = (usize::from(r.path), usize::from(r.s));
        self.units.mark(self.masks[path][s], used);
        self.pending.borrow_mut().push(r);
        r.entry + self.least[path][s]
    }

    /// The grant of process `who`'s request, made in a cycle before `now`: serves first
    /// every pending request of the cycles before `now`, by (cycle, test).
    pub fn grant(&self, who: u16, now: u64) -> Result<u64, u8> {
        {
            // The common case: its request is the only one pending.
            let mut pending = self.pending.borrow_mut();
            if let [r] = pending[..] {
                if r.who == who && r.entry < now {
                    pending.clear();
                    drop(pending);
                    return self.times(r);
                }
            }
        }
        self.serve(now);
        self.grants.borrow()[usize::from(who)]
    }

    /// The cycle request `r`'s results are ready (its units reserved now), or the unit an
    /// injected fault hung.
    fn times(&self, r: Request) -> Result<u64, u8> {
        let st = &self.micro.stages[usize::from(r.path)][usize::from(r.s)];
        // The units are marked already (`request`); `used` only keeps them marked.
        let mut used = u32::MAX;
        stage_times(
            &self.units,
            st,
            usize::from(r.s),
            r.miss_at,
            r.entry,
            &mut used,
        )
    }

    fn serve(&self, now: u64) {
        let mut pending = self.pending.borrow_mut();
        let n = match pending.len() {
            0 => return,
            // The common case: one request, nothing to sort.
            1 if pending[0].entry >= now => return,
            1 => 1,
            _ => {
                pending.sort_unstable_by_key(|r| (r.entry, r.test));
                pending.partition_point(|r| r.entry < now)
            }
        };
        let mut grants = self.grants.borrow_mut();
        for r in pending.drain(..n) {
            grants[usize::from(r.who)] = self.times(r);
        }
    }
}
