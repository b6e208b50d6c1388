//! The figures of an accelerator ([`AccelStats`], [`UnitStats`]).

use serde::Serialize;

use crate::arith::counters::Counters;

use super::microarch::Device;
use crate::geom::ShapeTag;

/// Figures of an accelerator so far (all batches).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AccelStats {
    /// Design name.
    pub preset: &'static str,
    /// Fidelity.
    pub fidelity: &'static str,
    /// Format (resolved).
    pub format: String,
    /// Algorithm.
    pub algorithm: &'static str,
    /// Link preset.
    pub link: &'static str,
    /// The preset's clock (`None`: no timing closure).
    pub clock_mhz: Option<f64>,
    /// The clock cycles are converted with.
    pub nominal_clock_mhz: f64,
    /// Rays answered.
    pub rays: u64,
    /// Ray-object tests.
    pub intersection_tests: u64,
    /// Accelerator cycles with a ray inside (see the module docs).
    pub cycles: u64,
    /// `cycles / intersection_tests`.
    pub cycles_per_test: Option<f64>,
    /// `cycles x period`, ns.
    pub accel_busy_ns: f64,
    /// The seed's measure: `cycles x period / tests`, ns.
    pub ns_per_test: Option<f64>,
    /// Simulated time of all batches (host, link and accelerator), ns.
    pub end_to_end_ns: f64,
    /// `end_to_end_ns / tests`.
    pub end_to_end_ns_per_test: Option<f64>,
    /// Simulated time of loading the scene, ns.
    pub load_ns: f64,
    /// Link busy (serialising) time, host to accelerator, ns.
    pub link_down_busy_ns: f64,
    /// Link busy time, accelerator to host, ns.
    pub link_up_busy_ns: f64,
    /// The busier direction's busy time over the simulated time.
    pub link_utilisation: f64,
    /// Messages over the link (both directions).
    pub link_messages: u64,
    /// Bytes over the link (both directions).
    pub link_bytes: u64,
    /// Datapath exceptions (loading included) that can have changed a result.
    pub counters: Counters,
    /// Overflows on values a test then discarded (a plane depth or robust's `c/q` beyond the
    /// format's range), which change no result; not in `counters`.
    pub overflows_discarded: u64,
    /// Multipliers of the instantiated units.
    pub multipliers: u32,
    /// Their DSP48E slices.
    pub dsp48e: u32,
    /// LUTs of the instantiated units (estimate, [`crate::arith::resources`]).
    pub luts: u32,
    /// Flip-flops of the instantiated units (estimate).
    pub flip_flops: u32,
    /// The seed's figure for the preset.
    pub seed_multipliers: Option<u32>,
    /// Target device.
    pub device: Device,
    /// Whether the slices fit the device.
    pub fits: bool,
    /// Simulated time now, ns.
    pub sim_time_ns: f64,
    /// Per unit: operations and cycles lost waiting for it (contention).
    pub units: Vec<UnitStats>,
    /// Ray-box tests (the traversal unit; 0 for the ObjectCache designs).
    pub box_tests: u64,
    /// Node reads by the traversal unit.
    pub node_fetches: u64,
    /// Node cache hits over lookups (`null` without a traversal unit or untimed).
    pub node_cache_hit_rate: Option<f64>,
    /// Bytes moved between the traversal unit and its memory (bursts, reads and writes).
    pub dram_bytes: u64,
    /// Accelerator time per ray: busy cycles x clock period / rays, ns (`null` untimed).
    pub ns_per_ray: Option<f64>,
    /// The traversal unit's other figures (`None` without one).
    pub traversal: Option<TraversalStats>,
    /// Kernel process activations in the batches (simulation cost).
    pub kernel_activations: u64,
    /// [`AccelStats::intersection_tests`] per shape path.
    pub tests_by_shape: TestsByShape,
}

/// Ray-object tests per shape path (they add up to the tests).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct TestsByShape {
    /// Ray-sphere tests.
    pub sphere: u64,
    /// Ray-plane tests.
    pub plane: u64,
    /// Ray-triangle tests.
    pub triangle: u64,
}

impl TestsByShape {
    /// The tests of path `tag`.
    pub fn get(&self, tag: ShapeTag) -> u64 {
        match tag {
            ShapeTag::Sphere => self.sphere,
            ShapeTag::Plane => self.plane,
            ShapeTag::Triangle => self.triangle,
        }
    }

    /// All of them.
    pub fn total(&self) -> u64 {
        self.sphere + self.plane + self.triangle
    }
}

/// Use of one unit module.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct UnitStats {
    /// Hierarchical name.
    pub name: String,
    /// Operations performed.
    pub ops: u64,
    /// Cycles operations waited for the unit to be free (contention, initiation interval).
    pub contention_cycles: u64,
}

/// The traversal unit's figures beyond the common keys.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TraversalStats {
    /// Ray-object tests of unbounded objects (planes), of `intersection_tests`.
    pub unbounded_tests: u64,
    /// Stack entries spilled to memory.
    pub stack_spills: u64,
    /// Deepest stack occupancy of any ray.
    pub max_stack: u64,
    /// Node cache hits and misses (timed fidelities).
    pub node_cache_hits: u64,
    /// Node cache misses.
    pub node_cache_misses: u64,
    /// Memory requests.
    pub dram_requests: u64,
    /// Most memory requests outstanding at once.
    pub dram_max_queue: u64,
    /// Block RAM of the node cache, stacks and ray queue, Kb.
    pub block_ram_kbits: u64,
    /// Bytes of the memory image the host sent (nodes and object records).
    pub image_bytes: u64,
}
