//! The traversal unit of a design with a `[traversal]` table, elaborated for a format: its
//! units (the reciprocal divider, the slab units), their resources, and the block RAM of its
//! node cache, stacks and ray queue.

use crate::accel::design::TraversalSpec;
use crate::accel::timing::{self, Implementation, MultiplierStyle};
use crate::arith::format::Format;
use crate::arith::resources::{self, Build, DspKind};
use crate::bvh::LINE_BYTES;

use super::{UnitInfo, UnitKind};

/// Bits of one block RAM (36 Kb).
const BRAM_BITS: u64 = 36 * 1024;

/// Bytes of one object record in memory for `format`: four words and a 32-bit id, padded to a
/// multiple of 16.
pub fn record_bytes(format: Format) -> u64 {
    (4 * u64::from(format.total_bits()) / 8 + 4).next_multiple_of(16)
}

/// The traversal unit as elaborated for a format: its units and on-chip memories.
#[derive(Clone, Debug)]
pub(crate) struct TraversalMicro {
    pub spec: TraversalSpec,
    /// `top.accel.trav.recip`, then `slab0`, `slab1`.
    pub units: Vec<UnitInfo>,
    /// Block RAMs (36 Kb) of the node cache, the stacks and the ray queue.
    pub bram_blocks: u64,
    /// The slab test's latency, cycles.
    pub slab_latency: u64,
}

impl TraversalMicro {
    pub fn new(spec: TraversalSpec, format: Format, dsp: DspKind) -> TraversalMicro {
        let w = format.total_bits();
        let div = timing::divider(format, Implementation::Pipelined);
        let dr = resources::divider(format, Build::Pipelined);
        let mut units = vec![UnitInfo {
            name: "top.accel.trav.recip".into(),
            kind: UnitKind::Divider,
            build: "pipelined".into(),
            latency_cycles: div.latency_cycles,
            initiation_interval_cycles: div.initiation_interval_cycles,
            multipliers: 0,
            dsp48e: dr.dsp,
            luts: dr.luts,
            flip_flops: dr.flip_flops,
            ops: vec!["trav 1/d".into()],
        }];
        // A box: lo·inv and hi·inv on each axis (six products; o·inv is the ray's, formed
        // with its reciprocals), the subtractions, min/max per axis and the range compares.
        let scale = timing::scale3(format, MultiplierStyle::Registered);
        let slab_latency = u64::from(scale.latency_cycles) + 3;
        let slab_r = resources::scale3(format, dsp, Build::Registered).times(2)
            + resources::comparator(w).times(10)
            + resources::register(w).times(8);
        for k in 0..spec.slab_units {
            units.push(UnitInfo {
                name: format!("top.accel.trav.slab{k}"),
                kind: UnitKind::Scale,
                build: "registered DSP48E".into(),
                latency_cycles: slab_latency as u32,
                initiation_interval_cycles: 1,
                multipliers: 6,
                dsp48e: slab_r.dsp,
                luts: slab_r.luts,
                flip_flops: slab_r.flip_flops,
                ops: vec!["trav box".into()],
            });
        }
        let blocks = |bits: u64| bits.div_ceil(BRAM_BITS);
        let lines = spec.node_cache_bytes as u64 / LINE_BYTES;
        let cache_bits = lines * (LINE_BYTES * 8 + 32);
        let stack_bits = (spec.ray_slots * spec.stack_depth) as u64 * (32 + u64::from(w));
        let queue_bits = spec.ray_slots as u64 * (7 * u64::from(w) + 32);
        let bram_blocks = blocks(cache_bits) + blocks(stack_bits) + blocks(queue_bits);
        TraversalMicro {
            spec,
            units,
            bram_blocks,
            slab_latency,
        }
    }

    /// Block RAM in Kb.
    pub fn block_ram_kbits(&self) -> u64 {
        self.bram_blocks * 36
    }
}
