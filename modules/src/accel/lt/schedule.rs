//! The `Lt` schedule: the pipeline's timing in closed form, test by test in issue order, by
//! the same rules as the `At` processes ([`crate::accel::pipe`]): the units' reservation
//! tables, each stage's next-free cycle and hand-on rule, the issue and collect rules, and
//! back-pressure: every bounded FIFO of the `At` netlist (the IdFifo, `top.accel.pipe.in`,
//! each lane's `sN.in`) holds its tokens' read cycles in a ring of its depth, and a write
//! waits for the read of the token its depth earlier, as a blocked `At` writer does.
//!
//! A ray that finds the accelerator idle reuses the schedule of an earlier ray with the same
//! tests' signature (from an idle state the schedule depends only on the signature). The
//! reused state is not copied: the schedule points at the memo and its arrival cycle, counts
//! the memo's use (its unit counts are added when they are read), and builds the state from
//! it only when a ray arrives before the accelerator is idle again (with a blocking host,
//! never).

use std::rc::Rc;

use rustc_hash::FxHashMap;

use crate::accel::microarch::{Micro, PATHS};
use crate::accel::pipe::{
    leaves_after, next_free, stage_times, UnitCounts, Units, ANSWER_CYCLES, COLLECT_CYCLES,
    PIPE_IN_DEPTH, RAY_REGISTER_CYCLES,
};

/// A stage process's state: when it can take its next test, when it goes on reading.
#[derive(Clone, Copy, Debug, Default)]
struct StageState {
    free: u64,
    loop_ready: u64,
}

/// The bounded FIFOs: ring 0 the IdFifo, 1 `pipe.in`, `2 + 4·lane + s` lane's `s(s+2).in`.
/// Each holds the read cycles of its last `depth` tokens, from `offset` in [`State::reads`].
#[derive(Clone, Copy, Debug)]
struct RingDesc {
    offset: usize,
    depth: usize,
}

const IDFIFO: usize = 0;
const PIPE_IN: usize = 1;

#[inline]
fn lane_fifo(lane: usize, s: usize) -> usize {
    2 + 4 * lane + s
}

/// Everything the schedule carries from test to test (cycles).
#[derive(Debug, Default)]
struct State {
    /// The issue logic goes on (reads the next ray, pushes the next test) at this cycle.
    issue_ready: u64,
    collect_free: u64,
    s1: StageState,
    /// Per lane: stages s2..s5.
    lanes: Vec<[StageState; 4]>,
    /// Every ring's read cycles.
    reads: Vec<u64>,
    /// Per ring: the slot of its next token.
    next: Vec<usize>,
}

impl Clone for State {
    fn clone(&self) -> State {
        State {
            lanes: self.lanes.clone(),
            reads: self.reads.clone(),
            next: self.next.clone(),
            ..*self
        }
    }
    /// In place, reusing the vectors (a memoised schedule is restored once per ray).
    fn clone_from(&mut self, o: &State) {
        self.issue_ready = o.issue_ready;
        self.collect_free = o.collect_free;
        self.s1 = o.s1;
        self.lanes.clone_from(&o.lanes);
        self.reads.clone_from(&o.reads);
        self.next.clone_from(&o.next);
    }
}

impl State {
    fn shift(&mut self, f: impl Fn(u64) -> u64 + Copy) {
        self.issue_ready = f(self.issue_ready);
        self.collect_free = f(self.collect_free);
        let st = |s: &mut StageState| {
            s.free = f(s.free);
            s.loop_ready = f(s.loop_ready);
        };
        st(&mut self.s1);
        for lane in &mut self.lanes {
            lane.iter_mut().for_each(st);
        }
        for r in &mut self.reads {
            *r = f(*r);
        }
    }
}

/// The rings' layout and the operations on them.
#[derive(Clone, Debug)]
struct Rings(Vec<RingDesc>);

impl Rings {
    /// The cycle ring `i`'s next token can be written: the read of the token `depth` earlier.
    #[inline]
    fn space(&self, st: &State, i: usize) -> u64 {
        st.reads[self.0[i].offset + st.next[i]]
    }
    /// Ring `i`'s next token was read at `r`.
    #[inline]
    fn read(&self, st: &mut State, i: usize, r: u64) {
        let d = self.0[i];
        st.reads[d.offset + st.next[i]] = r;
        st.next[i] += 1;
        if st.next[i] == d.depth {
            st.next[i] = 0;
        }
    }
}

/// A memoised schedule: the state after the ray and its answer, relative to its arrival.
#[derive(Debug)]
struct Memo {
    answer: u64,
    state: State,
    units: Vec<(Vec<(u64, u64)>, UnitCounts)>,
    /// What one schedule of this signature adds to each unit's counts.
    delta: Vec<UnitCounts>,
    /// Rays that reused it.
    uses: u64,
}

/// Where the schedule's state is: in `state` and the units' tables, or still that of memo
/// `index` shifted to `base` (not yet built).
#[derive(Clone, Copy, Debug)]
enum Current {
    Live,
    Memo { index: usize, base: u64 },
}

/// At most this many memoised signatures (a scene of many objects has few distinct ones).
const MEMO_LIMIT: usize = 4096;

/// The schedule state of the accelerator.
pub(crate) struct Schedule {
    micro: Rc<Micro>,
    pub units: Units,
    lane_of: [usize; PATHS],
    rings: Rings,
    state: State,
    /// The canonical idle state (every ring empty, every time 0).
    idle: State,
    /// No time of the state is later than this.
    busy_until: u64,
    /// Memo index by the tests' signature.
    memo: FxHashMap<Vec<u8>, usize>,
    memos: Vec<Memo>,
    current: Current,
    key: Vec<u8>,
    /// The signature and memo of the last hit (runs of rays share one).
    last_hit: Option<(Vec<u8>, usize)>,
}

impl Schedule {
    /// The schedule of `micro` with the `At` netlist's FIFO depths: the IdFifo's
    /// `id_fifo_capacity`, `pipe.in`'s, each lane's `sN.in` ([`Micro::stage_fifo_depth`]).
    pub fn new(micro: Rc<Micro>, id_fifo_capacity: usize) -> Schedule {
        let lanes: Vec<Vec<usize>> = micro.lanes().into_iter().map(|(p, _)| p).collect();
        let names: Vec<String> = micro.units.iter().map(|u| u.name.clone()).collect();
        let mut lane_of = [0usize; PATHS];
        for (li, paths) in lanes.iter().enumerate() {
            for &p in paths {
                lane_of[p] = li;
            }
        }
        let mut depths = vec![id_fifo_capacity, PIPE_IN_DEPTH];
        for paths in &lanes {
            depths.extend((0..4).map(|s| micro.stage_fifo_depth(paths, s)));
        }
        let mut offset = 0;
        let rings = Rings(
            depths
                .iter()
                .map(|&d| {
                    let r = RingDesc {
                        offset,
                        depth: d.max(1),
                    };
                    offset += r.depth;
                    r
                })
                .collect(),
        );
        let idle = State {
            lanes: vec![[StageState::default(); 4]; lanes.len()],
            reads: vec![0; offset],
            next: vec![0; rings.0.len()],
            ..State::default()
        };
        Schedule {
            units: Units::new(&names, None, None),
            micro,
            lane_of,
            rings,
            state: idle.clone(),
            idle,
            busy_until: 0,
            memo: FxHashMap::default(),
            memos: Vec::new(),
            current: Current::Live,
            key: Vec::new(),
            last_hit: None,
        }
    }

    /// Unit `i`'s operations and contention cycles so far (memo reuses included).
    pub fn unit_counts(&self, i: usize) -> UnitCounts {
        let mut c = self.units.counts(i);
        for m in &self.memos {
            c.ops += m.uses * m.delta[i].ops;
            c.wait_cycles += m.uses * m.delta[i].wait_cycles;
        }
        c
    }

    /// The cycle from which the issue logic reads the next ray.
    pub fn issue_ready(&self) -> u64 {
        match self.current {
            Current::Live => self.state.issue_ready,
            Current::Memo { index, base } => base + self.memos[index].state.issue_ready,
        }
    }

    /// Build the state a memo hit left pointed at.
    fn materialise(&mut self) {
        if let Current::Memo { index, base } = self.current {
            let m = &self.memos[index];
            self.state.clone_from(&m.state);
            self.state.shift(|x| base + x);
            self.units.restore_slots(base, &m.units);
            self.current = Current::Live;
        }
    }

    /// A ray delivered at cycle `arrival` with its tests `(path, decided stage)` in cache
    /// order: the cycle its answer leaves the accelerator.
    pub fn ray(&mut self, arrival: u64, tests: &[(usize, u8)]) -> u64 {
        let a = arrival;
        if a < self.busy_until {
            self.materialise();
            let answer = self.schedule(a, tests);
            self.busy_until = self.busy_until.max(answer);
            return answer;
        }
        // Idle: the schedule depends only on the tests' signature.
        self.key.clear();
        self.key
            .extend(tests.iter().map(|&(p, m)| (p as u8) << 4 | m));
        let hit = match &self.last_hit {
            Some((k, i)) if *k == self.key => Some(*i),
            _ => self.memo.get(&self.key).copied(),
        };
        if let Some(index) = hit {
            if !matches!(&self.last_hit, Some((_, i)) if *i == index) {
                self.last_hit = Some((self.key.clone(), index));
            }
            let m = &mut self.memos[index];
            m.uses += 1;
            self.current = Current::Memo { index, base: a };
            self.busy_until = a + m.answer;
            return a + m.answer;
        }
        // Every slot of the stale state ends before `a` (the accelerator is idle): the idle
        // state replaces it whole.
        self.current = Current::Live;
        self.state.clone_from(&self.idle);
        self.units.prune(a);
        let units_before: Vec<UnitCounts> =
            self.units.snapshot(a).into_iter().map(|u| u.1).collect();
        let answer = self.schedule(a, tests);
        self.busy_until = answer;
        if self.memos.len() < MEMO_LIMIT {
            let mut state = self.state.clone();
            state.shift(|x| x.saturating_sub(a));
            let units = self.units.snapshot(a);
            let delta = units
                .iter()
                .zip(&units_before)
                .map(|((_, c), b)| UnitCounts {
                    ops: c.ops - b.ops,
                    wait_cycles: c.wait_cycles - b.wait_cycles,
                })
                .collect();
            let m = Memo {
                answer: answer - a,
                state,
                units,
                delta,
                uses: 0,
            };
            self.memo.insert(self.key.clone(), self.memos.len());
            self.memos.push(m);
        }
        answer
    }

    /// The schedule of a ray delivered at cycle `a`.
    fn schedule(&mut self, a: u64, tests: &[(usize, u8)]) -> u64 {
        // The ray register, or the issue logic still busy with the previous ray: no request
        // of this ray or a later one comes before `t`, so earlier slots can go.
        let mut t = (a + RAY_REGISTER_CYCLES).max(self.state.issue_ready);
        self.units.prune(t);
        let micro = self.micro.clone();
        let pipelined = micro.spec.pipelined_stages;
        let lane_per_path = micro.spec.lane_per_path();
        let st = &mut self.state;
        let units = &self.units;
        let rings = &self.rings;
        if tests.is_empty() {
            st.issue_ready = t;
            return t;
        }
        let mut last = t;
        for &(path, miss_at) in tests {
            // Issue: the id into the IdFifo, the test into pipe.in, then the next cycle.
            let push = t.max(rings.space(st, IDFIFO));
            let write = push.max(rings.space(st, PIPE_IN));
            t = write + 1;
            // Stage 1.
            let read = write.max(st.s1.loop_ready);
            rings.read(st, PIPE_IN, read);
            let entry = read.max(st.s1.free);
            let mut used = 0;
            let stages = &micro.stages[path];
            let mut ready =
                stage_times(units, &stages[0], 0, miss_at, entry, &mut used).unwrap_or(entry);
            let (free, go_on) = next_free(pipelined, entry, ready);
            st.s1.free = free;
            let lane = if lane_per_path { self.lane_of[path] } else { 0 };
            let mut written = go_on.max(rings.space(st, lane_fifo(lane, 0)));
            st.s1.loop_ready = written;
            // Stages 2-5.
            #[allow(clippy::needless_range_loop)] // s is the stage index of the rules too
            for s in 1..5 {
                let read = written.max(st.lanes[lane][s - 1].loop_ready);
                rings.read(st, lane_fifo(lane, s - 1), read);
                let entry = read.max(ready).max(st.lanes[lane][s - 1].free);
                let end =
                    stage_times(units, &stages[s], s, miss_at, entry, &mut used).unwrap_or(entry);
                let (free, go_on) = next_free(pipelined, entry, end);
                ready = end;
                let stage = &mut st.lanes[lane][s - 1];
                stage.free = free;
                if leaves_after(miss_at, s) {
                    stage.loop_ready = go_on;
                    break;
                }
                written = go_on.max(rings.space(st, lane_fifo(lane, s)));
                st.lanes[lane][s - 1].loop_ready = written;
            }
            // The collector, in issue order; it pops the IdFifo then.
            let c = st.collect_free.max(ready).max(push);
            rings.read(st, IDFIFO, c);
            st.collect_free = c + COLLECT_CYCLES;
            last = c;
        }
        st.issue_ready = t;
        last + ANSWER_CYCLES
    }
}
