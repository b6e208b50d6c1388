//! What an elaboration instantiated ([`Elaboration`], `rtaccel check`).

use std::fmt;

use serde::Serialize;

use super::config::Fidelity;
use super::design::{Design, TraversalSpec};
use super::link::{LinkParams, MessageSizes};
use super::microarch::{Device, UnitInfo};
use crate::arith::resources::Resources;

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// What an elaboration instantiated (`rtaccel check`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Elaboration {
    /// The design (a shipped preset or a design file).
    pub preset: Design,
    /// The preset's clock.
    pub clock_mhz: Option<f64>,
    /// Device.
    pub device: Device,
    /// Format (resolved).
    pub format: String,
    /// Whether the format came from `auto`.
    pub format_auto: bool,
    /// Algorithm.
    pub algorithm: &'static str,
    /// Fidelity.
    pub fidelity: Fidelity,
    /// Link.
    pub link: LinkParams,
    /// Message sizes.
    pub messages: MessageSizes,
    /// Objects loaded.
    pub objects: usize,
    /// Spheres among them.
    pub spheres: usize,
    /// Planes.
    pub planes: usize,
    /// Triangles (not listed when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub triangles: usize,
    /// ObjectCache slots.
    pub cache_capacity: usize,
    /// IdFifo depth.
    pub id_fifo_capacity: usize,
    /// Shape paths instantiated.
    pub paths: Vec<&'static str>,
    /// Units.
    pub units: Vec<UnitInfo>,
    /// Multipliers (sum over units).
    pub multipliers: u32,
    /// DSP48E slices.
    pub dsp48e: u32,
    /// LUTs of the units (estimate).
    pub luts: u32,
    /// Flip-flops of the units (estimate).
    pub flip_flops: u32,
    /// Whether they fit the device.
    pub fits: bool,
    /// The units counted on every part of the device library: `(part, resources, fits)`.
    pub fit_per_device: Vec<(Device, Resources, bool)>,
    /// FIFOs (name, depth), `At` only.
    pub fifos: Vec<(String, usize)>,
    /// Processes, `At` only.
    pub processes: Vec<String>,
    /// The traversal unit, for a design with one.
    pub traversal: Option<TraversalInfo>,
}

/// The traversal unit as elaborated for the scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TraversalInfo {
    /// The design's `[traversal]` table.
    pub spec: TraversalSpec,
    /// Nodes of the scene's hierarchy.
    pub nodes: usize,
    /// Bytes of the memory image (nodes and object records).
    pub image_bytes: u64,
    /// Block RAM of the node cache, stacks and ray queue, Kb.
    pub block_ram_kbits: u64,
}

impl fmt::Display for Elaboration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let clock = self
            .clock_mhz
            .map_or("no timing closure".into(), |c| format!("{c} MHz"));
        writeln!(
            f,
            "preset {} ({clock}) on {}: {} multipliers = {} of {} {}, {} of {} LUTs, {} of {} flip-flops, {}",
            self.preset,
            self.device.name,
            self.multipliers,
            self.dsp48e,
            self.device.dsp_slices,
            self.device.dsp_kind,
            self.luts,
            self.device.luts,
            self.flip_flops,
            self.device.flip_flops,
            if self.fits { "fits" } else { "does not fit" }
        )?;
        writeln!(
            f,
            "format {}{}, algorithm {}, fidelity {}",
            self.format,
            if self.format_auto { " (auto)" } else { "" },
            self.algorithm,
            self.fidelity
        )?;
        writeln!(
            f,
            "link {}: {} B/s per direction, {} per message, host {} per ray; messages: shape {} bits, ray {} bits, result {} bits",
            self.link.name,
            self.link.bytes_per_s,
            self.link.latency(),
            self.link.host_per_ray(),
            self.messages.shape_bits,
            self.messages.ray_bits,
            self.messages.result_bits
        )?;
        if let Some(t) = self.messages.triangle_bits {
            writeln!(f, "triangle messages {t} bits")?;
        }
        if let (Some(camera), Some(row)) = (self.messages.camera_bits, self.messages.row_bits) {
            writeln!(
                f,
                "camera unit top.accel.camera: camera message {camera} bits (sent once), row request {row} bits; no ray messages or host time for primary rays"
            )?;
        }
        let triangles = if self.triangles > 0 {
            format!(", {} triangles", self.triangles)
        } else {
            String::new()
        };
        match &self.traversal {
            None => writeln!(
                f,
                "objects {} ({} spheres, {} planes{triangles}) in top.accel.cache ({} slots); top.accel.idfifo depth {}",
                self.objects, self.spheres, self.planes, self.cache_capacity, self.id_fifo_capacity
            )?,
            Some(t) => {
                let s = &t.spec;
                let d = &s.dram;
                writeln!(
                    f,
                    "objects {} ({} spheres, {} planes{triangles}) in memory behind top.accel.trav: {} nodes, image {} bytes",
                    self.objects, self.spheres, self.planes, t.nodes, t.image_bytes
                )?;
                writeln!(
                    f,
                    "traversal: {} ray slots, stack {} entries, {} slab units, {} plane registers; node cache {} bytes, {}-way LRU, hit {} cycles; block RAM {} Kb",
                    s.ray_slots,
                    s.stack_depth,
                    s.slab_units,
                    s.unbounded_slots,
                    s.node_cache_bytes,
                    s.node_cache_ways,
                    s.node_cache_hit_cycles,
                    t.block_ram_kbits
                )?;
                writeln!(
                    f,
                    "memory {}: {} MHz, {}-byte bus, {}-byte bursts, {} clocks to the first beat, {:.1} GB/s peak",
                    d.name,
                    d.clock_mhz,
                    d.bus_bytes,
                    d.burst_bytes(),
                    d.access_cycles,
                    d.peak_bytes_per_s() / 1e9
                )?;
            }
        }
        writeln!(f, "paths: {}", self.paths.join(", "))?;
        writeln!(f, "units:")?;
        for u in &self.units {
            writeln!(
                f,
                "  {} {:?} ({}): latency {} cycles, II {}, {} multipliers ({} DSP48E, {} LUTs, {} flip-flops): {}",
                u.name,
                u.kind,
                u.build,
                u.latency_cycles,
                u.initiation_interval_cycles,
                u.multipliers,
                u.dsp48e,
                u.luts,
                u.flip_flops,
                u.ops.join(", ")
            )?;
        }
        writeln!(f, "fit on the device library:")?;
        for (p, r, fits) in &self.fit_per_device {
            let bram = self.traversal.as_ref().map_or(String::new(), |t| {
                format!(
                    ", {} of {} Kb block RAM",
                    t.block_ram_kbits, p.block_ram_kbits
                )
            });
            writeln!(
                f,
                "  {:<11} {} of {} {}, {} of {} LUTs, {} of {} flip-flops{bram}: {}",
                p.name,
                r.dsp,
                p.dsp_slices,
                p.dsp_kind,
                r.luts,
                p.luts,
                r.flip_flops,
                p.flip_flops,
                if *fits { "fits" } else { "does not fit" }
            )?;
        }
        if !self.fifos.is_empty() {
            writeln!(f, "fifos:")?;
            for (n, c) in &self.fifos {
                writeln!(f, "  {n} depth {c}")?;
            }
            writeln!(f, "processes: {}", self.processes.join(", "))?;
        }
        Ok(())
    }
}
