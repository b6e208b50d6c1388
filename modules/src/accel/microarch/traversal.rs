//! The traversal unit of a design with a `[traversal]` table, elaborated for a format or a
//! format per signal group: its units (the reciprocal divider, the slab units), their
//! resources and timing, the block RAM of its node cache, stacks and ray queue, and the sizes
//! of what it reads from memory and the link (object records, shadow rays).
//!
//! Per group each unit is built at the widths its operations put on its ports, by the rule
//! of the intersect units ([`crate::tuning::cost`]): a product's two operand groups (the
//! wider on the wider port), a divider's quotient and divisor groups; on each port the
//! widest of the operations it serves. A register, a compare or a memory word takes the
//! width of the group it holds ([`crate::datapath::mixed`]'s slab test):
//!
//! | part | what | groups |
//! |---|---|---|
//! | `recip` | `1/d` per axis | quotient `inv`, divisor `dir` |
//! | `slabK` | `lo·inv`, `hi·inv` per axis (six products) | `box x inv` |
//! | `slabK` | the depths' subtractors, min/max and range compares (ten), the depths' registers (eight) | `slab` |
//! | stacks | an entry: the node (32 bits) and its entry depth | `slab` |
//! | ray queue | a ray and its depth bound (as a shadow ray's message), and a 32-bit id | three `origin`, three `dir`, `t` |
//! | object record | four words (a shape message's: a sphere's centre and radius, or a normal and a distance) and a 32-bit id | four `shape`, or three `normal` and one `shape`: the wider |
//!
//! (`o·inv` is the ray's, formed once with its reciprocals, not on the slab units.) With
//! every group in one fixed format these are that format's figures (test
//! `uniform_formats_elaborate_as_the_uniform_design`).

use crate::accel::design::{TraversalSpec, UnitBuild};
use crate::arith::resources::{self, DspKind};
use crate::arith::signals::{Signal, SignalFormats, TunedFormat};
use crate::bvh::LINE_BYTES;

use super::{built_at, group_ports, unit_resources_at, unit_timing_at, Groups};
use super::{UnitInfo, UnitKind};

/// Bits of one block RAM (36 Kb).
const BRAM_BITS: u64 = 36 * 1024;

/// The reciprocal divider's operation: `1/d`, quotient `inv`, divisor `dir`.
const RECIP: [Groups; 1] = [(Signal::Inv, Some(Signal::Dir))];

/// A slab unit's products: `lo·inv`, `hi·inv`.
const SLAB: [Groups; 1] = [(Signal::Box, Some(Signal::Inv))];

/// Bits of a shape message's four words, the words of an object record (module docs).
fn shape_words_bits(format: &TunedFormat) -> u32 {
    let w = |s: Signal| format.width(s);
    (4 * w(Signal::Shape)).max(3 * w(Signal::Normal) + w(Signal::Shape))
}

/// Bits of a ray and its depth bound: three `origin` words, three `dir`, one `t`.
fn bounded_ray_bits(format: &TunedFormat) -> u32 {
    let w = |s: Signal| format.width(s);
    3 * w(Signal::Origin) + 3 * w(Signal::Dir) + w(Signal::T)
}

/// Bytes of one object record in memory for `format`: four words (module docs) and a 32-bit
/// id, padded to a multiple of 16.
fn record_bytes(format: &TunedFormat) -> u64 {
    (u64::from(shape_words_bits(format)).div_ceil(8) + 4).next_multiple_of(16)
}

/// The traversal unit's units with their port widths per group (module docs), in the order
/// of [`TraversalMicro::units`].
pub(crate) fn traversal_unit_widths(
    spec: TraversalSpec,
    f: &SignalFormats,
) -> Vec<(String, (u32, u32))> {
    let mut widths = vec![(
        "top.accel.trav.recip".to_string(),
        group_ports(f, UnitKind::Divider, RECIP),
    )];
    let slab = group_ports(f, UnitKind::Scale, SLAB);
    widths.extend((0..spec.slab_units).map(|k| (format!("top.accel.trav.slab{k}"), slab)));
    widths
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
    /// Bytes of an object record in memory: four words (module docs) and a 32-bit id, padded
    /// to a multiple of 16.
    pub record_bytes: u64,
    /// Bits of a shadow ray's message (a ray and its depth bound), padded to 32-bit words.
    pub shadow_ray_bits: u32,
}

impl TraversalMicro {
    /// The traversal unit of `spec` in `format` (one format, or its parts at their groups'
    /// widths: module docs), resources on `dsp` slices.
    pub fn new(spec: TraversalSpec, format: TunedFormat, dsp: DspKind) -> TraversalMicro {
        let recip_at = built_at(&format, UnitKind::Divider, RECIP);
        let div = unit_timing_at(UnitKind::Divider, UnitBuild::Pipelined, recip_at);
        let dr = unit_resources_at(UnitKind::Divider, UnitBuild::Pipelined, recip_at, dsp);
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
        let slab_at = built_at(&format, UnitKind::Scale, SLAB);
        let depth = format.width(Signal::Slab);
        let scale = unit_timing_at(UnitKind::Scale, UnitBuild::Registered, slab_at);
        let slab_latency = u64::from(scale.latency_cycles) + 3;
        let slab_r = unit_resources_at(UnitKind::Scale, UnitBuild::Registered, slab_at, dsp)
            .times(2)
            + resources::comparator(depth).times(10)
            + resources::register(depth).times(8);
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
        let stack_bits = (spec.ray_slots * spec.stack_depth) as u64 * (32 + u64::from(depth));
        let ray = bounded_ray_bits(&format);
        let queue_bits = spec.ray_slots as u64 * (u64::from(ray) + 32);
        let bram_blocks = blocks(cache_bits) + blocks(stack_bits) + blocks(queue_bits);
        TraversalMicro {
            spec,
            units,
            bram_blocks,
            slab_latency,
            record_bytes: record_bytes(&format),
            shadow_ray_bits: ray.div_ceil(32) * 32,
        }
    }

    /// Block RAM in Kb.
    pub fn block_ram_kbits(&self) -> u64 {
        self.bram_blocks * 36
    }
}
