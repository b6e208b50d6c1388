//! The BVH traversal unit (`top.accel.trav`): a design with a `[traversal]` table keeps the
//! scene in memory behind a node cache instead of testing every ray against its ObjectCache,
//! and walks the hierarchy [`crate::bvh`] builds on the host.
//!
//! # Modules
//! - **Memory image.** The host builds the hierarchy and sends it through the link once (load
//!   time modeled as the link's transfer of every byte): the nodes (32 bytes each,
//!   [`crate::bvh::Node`]) from address 0, then the object records in the object list's order
//!   (each object's four words in the format, or in their groups' widths with a format per
//!   group, and its 32-bit id, padded to a multiple of 16 bytes: 32 bytes in 32-bit formats;
//!   the traversal unit's elaboration), then each ray slot's stack spill area. Unbounded
//!   objects (planes) go to on-chip registers (`unbounded_slots` of them).
//! - **Ray queue** (`top.accel.trav.rayq`): rays from the link wait here for one of
//!   `ray_slots` slots; each slot walks one ray, so up to `ray_slots` rays hide each other's
//!   memory latency.
//! - **Walk** (per slot, bit-true in the datapath's format): the divider forms the direction's
//!   reciprocals once per ray (a pipelined divider of the unit's own,
//!   `top.accel.trav.recip`); the unbounded objects are tested first (a primary ray) or last
//!   (a shadow ray); the root's box is tested; at an interior node both children are read
//!   (the node cache's two BRAM ports) and their boxes tested by the slab units
//!   (`top.accel.trav.slab0`, `slab1`, ...: [`crate::datapath::slab`], each box on the unit
//!   free first; bounds rounded outwards so
//!   no hit is lost); the nearer child is entered, the farther pushed with its entry depth
//!   (and dropped when popped beyond the nearest hit so far); a leaf's object records are read
//!   from memory and its objects tested through the IntersectTest pipeline (the design's
//!   stages, its lanes' reservation tables). A shadow ray stops at its first hit below its
//!   light. Ties go to the lower object index, so the nearest hit is the brute-force loop's
//!   whenever the box tests keep every object the datapath would hit.
//! - **Stack**: `stack_depth` entries per slot on chip; a push onto a full stack spills its
//!   oldest entry to the slot's area in memory (a write), and a pop that leaves a spilled
//!   entry behind reads one back (a read): the answer never changes, only the time.
//! - **Node cache**: `node_cache_bytes` of 64-byte lines (two nodes, or two 32-byte object
//!   records), `node_cache_ways` ways, LRU; a hit costs `node_cache_hit_cycles`; a miss reads
//!   the line from memory; a second miss on a line already requested waits for the same data.
//!   With `cache_records` (the default) a leaf's records are read through it too, line by
//!   line; without, straight from memory in one request.
//! - **Memory** ([`crate::accel::DramSpec`]): one channel, requests in arrival order, a
//!   closed-page access latency to the first beat, bursts back to back on the data bus.
//!
//! # Timing (the rule both timed fidelities apply)
//! A ray taken by a slot at cycle `a`: `Setup` issues its reciprocals on the divider (one per
//! cycle from `a`, its initiation interval) and is done at the last one's result; `Root` and
//! `Children` look their lines up at the step's cycle (`hit_cycles` on a hit, else the memory's
//! answer, rounded up to a cycle, plus one to write the line), then reserve a slab unit per box (the one free first)
//! (one box per unit per cycle) and are done `slab latency` after the last issue; `Leaf` reads
//! its records (through the cache line by line, or one memory request for the leaf's run)
//! and issues one test per record on its
//! lane from the cycle the data is in, done when the slowest test's result is (each test's
//! least latency through the design's stages up to the stage that decided it, as
//! [`crate::accel::TestClass::min_cycles`]), plus the compare; `Unbounded` issues its tests at
//! once; `Pop` is a cycle (with `refill`, the memory's answer); `Spill` writes without waiting.
//! The answer goes up the link when the last step is done; the slot takes its next ray the
//! cycle after (a ray delivered by the link is in the ray queue at the first cycle boundary
//! at or after its delivery). Units, cache and memory must see the requests in time order:
//! the memory serves them in the order they come and the cache's lines are allocated, filled
//! and evicted in that order, so a ray's whole walk booked ahead of the next ray's would queue
//! the next ray's requests behind all of its own. `At` runs every slot as a process; `Lt`
//! runs the slots' steps from one local queue in time order (ties in the order they were
//! queued, as the kernel's timed notifications), with no event per step and the host's
//! quantum keeper: the same requests at the same cycles, but for the order of steps due in
//! one cycle.

pub(crate) mod at;
pub(crate) mod dram;
pub(crate) mod engine;
pub(crate) mod lt;
pub(crate) mod node_cache;
pub(crate) mod walk;

use crate::accel::design::TraversalSpec;
use crate::accel::microarch::{Micro, TraversalMicro, PATHS};
use crate::accel::mutant::Mutant;
use crate::accel::pipe::Reservations;
use crate::bvh::LINE_BYTES;

use dram::Dram;
use node_cache::{Lookup, NodeCache};
use walk::Step;

pub use walk::WalkCounts;

/// Figures the timing rule needs, fixed at elaboration.
#[derive(Clone, Debug)]
pub(crate) struct Timing {
    pub period_ps: u64,
    pub recip_latency: u64,
    pub recip_ii: u64,
    pub slab_latency: u64,
    pub hit_cycles: u64,
    /// Least cycles of a test, by path and deciding stage (0: a hit, else 3 or 4).
    pub test_cycles: [[u64; 5]; PATHS],
    /// Lane of each path (0, or 1 for planes with a lane per path).
    pub lane_of: [usize; PATHS],
    /// A lane's initiation interval (1 with pipelined stages).
    pub lane_ii: u64,
    pub record_bytes: u64,
    /// Object records are read through the node cache (else straight from memory).
    pub cache_records: bool,
    pub objects_base: u64,
    pub stacks_base: u64,
    /// The pipeline units (indices into the design's units) a test of each path and deciding
    /// stage uses, one entry per operation.
    pub test_units: [[Vec<u8>; 5]; PATHS],
}

impl Timing {
    /// For `micro`'s stages and lanes, `tm`'s units and record size, over `nodes` nodes and
    /// `records` object records.
    pub fn new(
        micro: &Micro,
        tm: &TraversalMicro,
        period_ps: u64,
        nodes: u64,
        records: u64,
    ) -> Timing {
        let cycles = |path: usize, last: usize| -> u64 {
            micro.stages[path]
                .iter()
                .take(last)
                .map(crate::accel::pipe::stage_cycles)
                .sum()
        };
        let mut test_cycles = [[0u64; 5]; PATHS];
        let mut test_units: [[Vec<u8>; 5]; PATHS] = Default::default();
        for p in 0..PATHS {
            for m in 0..5 {
                let last = if m == 0 { 5 } else { m };
                test_cycles[p][m] = cycles(p, last);
                test_units[p][m] = micro.stages[p]
                    .iter()
                    .take(last)
                    .flat_map(|st| st.steps.iter().flatten().map(|o| o.unit))
                    .collect();
            }
        }
        let lane_ii = if micro.spec.pipelined_stages {
            1
        } else {
            (0..PATHS)
                .flat_map(|p| micro.stages[p].iter())
                .map(crate::accel::pipe::stage_cycles)
                .max()
                .unwrap_or(1)
        };
        let record = tm.record_bytes;
        let objects_base = (nodes * 32).next_multiple_of(LINE_BYTES);
        let stacks_base = (objects_base + records * record).next_multiple_of(LINE_BYTES);
        Timing {
            period_ps,
            recip_latency: u64::from(tm.units[0].latency_cycles),
            recip_ii: u64::from(tm.units[0].initiation_interval_cycles),
            slab_latency: tm.slab_latency,
            hit_cycles: tm.spec.node_cache_hit_cycles,
            test_cycles,
            lane_of: std::array::from_fn(|p| if micro.spec.lane_per_path() { p } else { 0 }),
            lane_ii,
            record_bytes: record,
            cache_records: tm.spec.cache_records,
            objects_base,
            stacks_base,
            test_units,
        }
    }

    /// Bytes of the memory image (nodes and records; the stacks' areas are not sent).
    pub fn image_bytes(&self) -> u64 {
        self.stacks_base
    }
}

/// What the observation ports see (`AccelConfig::observe`), each at its time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Obs {
    /// Memory request `id` made (what it reads or writes).
    DramBegin { id: u64, what: String },
    /// Memory request `id` answered (its last beat read or written).
    DramEnd { id: u64 },
    /// A node-cache lookup hit `line`.
    Hit { line: u64 },
    /// The data of a hit on `line` used.
    Use { line: u64 },
    /// `line`'s data arrived from memory.
    Fill { line: u64 },
    /// `line` evicted to make room.
    Evict { line: u64 },
}

/// The shared state the timing rule books: units, lanes, node cache, memory.
#[derive(Clone, Debug)]
pub(crate) struct Machine {
    pub t: Timing,
    recip: Reservations,
    slabs: Vec<Reservations>,
    lanes: [Reservations; PATHS],
    pub cache: NodeCache,
    pub dram: Dram,
    /// Operations per pipeline unit (the design's units, in order).
    pub unit_ops: Vec<u64>,
    /// Reciprocals formed, and box tests per slab unit.
    pub recip_ops: u64,
    pub slab_ops: Vec<u64>,
    /// A traversal mutant of the `At` model ([`Mutant::StaleNodeLine`],
    /// [`Mutant::UnmergedMiss`], [`Mutant::LostSpill`] change the machine).
    mutant: Option<Mutant>,
    /// Observations not yet taken (`Some` when observing), with their times in picoseconds.
    obs: Option<Vec<(u64, Obs)>>,
    requests: u64,
}

impl Machine {
    pub fn new(
        t: Timing,
        spec: &TraversalSpec,
        units: usize,
        mutant: Option<Mutant>,
        observe: bool,
    ) -> Machine {
        Machine {
            mutant,
            obs: observe.then(Vec::new),
            requests: 0,
            unit_ops: vec![0; units],
            recip_ops: 0,
            slab_ops: vec![0; spec.slab_units],
            t,
            recip: Reservations::default(),
            slabs: vec![Reservations::default(); spec.slab_units],
            lanes: Default::default(),
            cache: NodeCache::new(
                spec.node_cache_bytes,
                LINE_BYTES as usize,
                spec.node_cache_ways,
            ),
            dram: Dram::new(&spec.dram),
        }
    }

    /// The observations made since the last call (none when not observing).
    pub fn take_obs(&mut self) -> Vec<(u64, Obs)> {
        self.obs.as_mut().map(std::mem::take).unwrap_or_default()
    }

    fn note(&mut self, ps: u64, o: impl FnOnce() -> Obs) {
        if let Some(v) = &mut self.obs {
            v.push((ps, o()));
        }
    }

    /// A memory request at `t_ps` (see [`Dram::request`]), observed as `what`.
    fn request(&mut self, t_ps: u64, addr: u64, bytes: u64, what: impl FnOnce() -> String) -> u64 {
        let done = self.dram.request(t_ps, addr, bytes);
        let id = self.requests;
        self.requests += 1;
        self.note(t_ps, || Obs::DramBegin { id, what: what() });
        self.note(done, || Obs::DramEnd { id });
        done
    }

    /// Forget unit reservations ending by cycle `before` (no step starts before it).
    pub fn prune(&mut self, before: u64) {
        self.recip.prune(before);
        for s in &mut self.slabs {
            s.prune(before);
        }
        for l in &mut self.lanes {
            l.prune(before);
        }
    }

    /// The first cycle at or after `ps`.
    fn cycle_of(&self, ps: u64) -> u64 {
        ps.div_ceil(self.t.period_ps)
    }

    /// Reads node `index`'s line at cycle `c`: the cycle its data is in.
    fn read_node(&mut self, index: u32, c: u64) -> u64 {
        self.read_line(walk::node_line(index), c)
    }

    /// Reads memory line `line` through the cache at cycle `c`: the cycle its data is in.
    fn read_line(&mut self, line: u64, c: u64) -> u64 {
        let p = self.t.period_ps;
        let look = match self.cache.lookup(line) {
            Lookup::Hit { ready_ps }
                if self.mutant == Some(Mutant::UnmergedMiss) && ready_ps > c * p =>
            {
                Lookup::Miss { evicted: None }
            }
            l => l,
        };
        match look {
            Lookup::Hit { ready_ps } => {
                let d = if self.mutant == Some(Mutant::StaleNodeLine) {
                    c + self.t.hit_cycles
                } else {
                    (c + self.t.hit_cycles).max(self.cycle_of(ready_ps))
                };
                self.note(c * p, || Obs::Hit { line });
                self.note(d * p, || Obs::Use { line });
                d
            }
            Lookup::Miss { evicted } => {
                if let Some(e) = evicted {
                    self.note(c * p, || Obs::Evict { line: e });
                }
                let done = self.request(c * p, line * LINE_BYTES, LINE_BYTES, || {
                    format!("read line {line}")
                });
                self.cache.filled(line, done);
                self.note(done, || Obs::Fill { line });
                self.cycle_of(done) + 1
            }
        }
    }

    /// Box tests on the slab units from cycle `c`, each on the unit free first (the lowest
    /// on ties): the cycle their results are in.
    fn boxes(&mut self, n: usize, c: u64) -> u64 {
        let mut last = c;
        for _ in 0..n {
            let unit = (0..self.slabs.len())
                .min_by_key(|&u| (self.slabs[u].earliest(c, 1), u))
                .unwrap_or(0);
            self.slab_ops[unit] += 1;
            last = last.max(self.slabs[unit].reserve(c, 1));
        }
        last + self.t.slab_latency
    }

    /// `tests` issued on their lanes from cycle `c`: the cycle the last result is compared.
    fn tests(&mut self, tests: &[(usize, u8)], c: u64) -> u64 {
        let mut done = c;
        for &(path, miss) in tests {
            let lane = self.t.lane_of[path];
            let s = self.lanes[lane].reserve(c, self.t.lane_ii);
            let m = usize::from(miss).min(4);
            done = done.max(s + self.t.test_cycles[path][m]);
            for &u in &self.t.test_units[path][m] {
                if let Some(n) = self.unit_ops.get_mut(usize::from(u)) {
                    *n += 1;
                }
            }
        }
        done + 1
    }

    /// Runs `step` of slot `slot` from cycle `c`; `tests` is the ray's remaining tests (the
    /// step's are taken from its front). Returns the cycle the step is done.
    pub fn step(&mut self, step: Step, slot: usize, tests: &mut &[(usize, u8)], c: u64) -> u64 {
        let mut take = |n: usize| {
            let (now, rest) = tests.split_at(n.min(tests.len()));
            *tests = rest;
            now
        };
        match step {
            Step::Setup { reciprocals } => {
                let mut last = c;
                self.recip_ops += u64::from(reciprocals);
                for _ in 0..reciprocals {
                    last = self.recip.reserve(c, self.t.recip_ii);
                }
                if reciprocals == 0 {
                    c + 1
                } else {
                    last + self.t.recip_latency
                }
            }
            Step::Unbounded { count } => {
                let now = take(usize::from(count));
                self.tests(now, c)
            }
            Step::Root => {
                let d = self.read_node(0, c);
                self.boxes(1, d)
            }
            Step::Children { a, b, .. } => {
                let d = self.read_node(a, c).max(self.read_node(b, c));
                self.boxes(2, d)
            }
            Step::Leaf { entry, count, .. } => {
                let now = take(usize::from(count));
                let addr = self.t.objects_base + u64::from(entry) * self.t.record_bytes;
                let bytes = u64::from(count) * self.t.record_bytes;
                let d = if self.t.cache_records {
                    let (first, last) = (addr / LINE_BYTES, (addr + bytes - 1) / LINE_BYTES);
                    (first..=last)
                        .map(|line| self.read_line(line, c))
                        .max()
                        .unwrap_or(c)
                } else {
                    let done = self.request(c * self.t.period_ps, addr, bytes, || {
                        format!("read records {addr:#x}+{bytes}")
                    });
                    self.cycle_of(done)
                };
                self.tests(now, d)
            }
            Step::Spill { entry } => {
                if self.mutant != Some(Mutant::LostSpill) {
                    let addr = self.stack_entry(slot, entry);
                    self.request(c * self.t.period_ps, addr, 8, || {
                        format!("write stack slot {slot} entry {entry}")
                    });
                }
                c + 1
            }
            Step::Pop { refill, entry } => {
                if refill {
                    let addr = self.stack_entry(slot, entry);
                    let done = self.request(c * self.t.period_ps, addr, 8, || {
                        format!("read stack slot {slot} entry {entry}")
                    });
                    self.cycle_of(done).max(c + 1)
                } else {
                    c + 1
                }
            }
        }
    }
}

impl Machine {
    /// The memory address of spilled entry `entry` of slot `slot` (8 bytes an entry, 4 KiB a
    /// slot's area).
    fn stack_entry(&self, slot: usize, entry: u16) -> u64 {
        self.t.stacks_base + slot as u64 * STACK_AREA_BYTES + u64::from(entry) * 8
    }
}

/// Bytes of each ray slot's stack spill area.
const STACK_AREA_BYTES: u64 = 4096;
