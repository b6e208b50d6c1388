//! The design file's schema as `toml` reads it: every value kept with its byte span so that
//! [`super::check`] can name the line and column of what it refuses. Unknown keys are refused
//! by `toml` itself (`deny_unknown_fields`), with their span.

use serde::Deserialize;
use toml::Spanned;

/// A design file's top-level table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DesignFile {
    pub name: Spanned<String>,
    #[serde(default)]
    pub description: Option<String>,
    pub clock_mhz: Spanned<f64>,
    #[serde(default)]
    pub timing_closure: Option<bool>,
    pub device: Spanned<String>,
    pub lanes: Spanned<i64>,
    #[serde(default)]
    pub pipelined_stages: Option<bool>,
    #[serde(default)]
    pub stage3_cycles: Option<Spanned<i64>>,
    #[serde(default)]
    pub rays_in_flight: Option<Spanned<i64>>,
    #[serde(default)]
    pub ray_generation: Option<Spanned<String>>,
    #[serde(default)]
    pub object_cache_slots: Option<Spanned<i64>>,
    #[serde(default)]
    pub id_fifo_depth: Option<Spanned<i64>>,
    #[serde(default)]
    pub stage_fifo_depth: Option<Spanned<i64>>,
    #[serde(default)]
    pub seed_dsp48e: Option<Spanned<i64>>,
    #[serde(default)]
    pub link: Option<Spanned<LinkFile>>,
    #[serde(default)]
    pub camera: Option<Spanned<CameraFile>>,
    #[serde(default)]
    pub provenance: Option<ProvenanceFile>,
    #[serde(default)]
    pub unit: Vec<Spanned<UnitFile>>,
    #[serde(default)]
    pub traversal: Option<Spanned<TraversalFile>>,
}

/// `[link]`: a preset, or custom figures (over a preset's, or all three).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LinkFile {
    #[serde(default)]
    pub preset: Option<Spanned<String>>,
    #[serde(default)]
    pub bytes_per_s: Option<Spanned<i64>>,
    #[serde(default)]
    pub latency_ns: Option<Spanned<i64>>,
    #[serde(default)]
    pub host_per_ray_ns: Option<Spanned<i64>>,
}

/// `[provenance]`: `"calibrated: why"` or `"predicted: from what"` per figure.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ProvenanceFile {
    #[serde(default)]
    pub clock: Option<Spanned<String>>,
    #[serde(default)]
    pub dsp48e: Option<Spanned<String>>,
    #[serde(default)]
    pub stage3: Option<Spanned<String>>,
}

/// One `[[unit]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct UnitFile {
    pub name: Spanned<String>,
    pub kind: Spanned<String>,
    pub build: Spanned<String>,
    pub ops: Spanned<Vec<Spanned<String>>>,
    #[serde(default)]
    pub latency_cycles: Option<Spanned<i64>>,
    #[serde(default)]
    pub initiation_interval_cycles: Option<Spanned<i64>>,
}

/// `[camera]`: how the camera unit's own units are built (with `ray_generation = "accelerator"`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraFile {
    #[serde(default)]
    pub dot_product: Option<Spanned<String>>,
    #[serde(default)]
    pub divider: Option<Spanned<String>>,
    #[serde(default)]
    pub sqrt: Option<Spanned<String>>,
}

/// `[traversal]`: the BVH traversal unit, its node cache and its memory.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TraversalFile {
    pub ray_slots: Spanned<i64>,
    pub stack_depth: Spanned<i64>,
    #[serde(default)]
    pub slab_units: Option<Spanned<i64>>,
    #[serde(default)]
    pub unbounded_slots: Option<Spanned<i64>>,
    pub node_cache_bytes: Spanned<i64>,
    pub node_cache_ways: Spanned<i64>,
    #[serde(default)]
    pub node_cache_hit_cycles: Option<Spanned<i64>>,
    #[serde(default)]
    pub cache_records: Option<bool>,
    #[serde(default)]
    pub dram: Option<Spanned<DramFile>>,
}

/// `[traversal.dram]`: the memory behind the node cache (a preset, or its figures).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DramFile {
    #[serde(default)]
    pub preset: Option<Spanned<String>>,
    #[serde(default)]
    pub clock_mhz: Option<Spanned<f64>>,
    #[serde(default)]
    pub bus_bytes: Option<Spanned<i64>>,
    #[serde(default)]
    pub burst_beats: Option<Spanned<i64>>,
    #[serde(default)]
    pub access_cycles: Option<Spanned<i64>>,
}
