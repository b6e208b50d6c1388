//! From the file's schema to a [`DesignSpec`]: every value checked, every refusal located.

use std::ops::Range;
use std::sync::Arc;

use toml::Spanned;

use super::error::{DesignError, LocatedDesignError};
use super::file::{CameraFile, DesignFile, DramFile, LinkFile, TraversalFile, UnitFile};
use super::{
    CameraSpec, DesignProvenance, DesignSpec, DramSpec, RayGeneration, TraversalSpec, UnitBuild,
    UnitSpec,
};
use crate::accel::link::{LinkParams, LinkPreset};
use crate::accel::microarch::{device_named, device_names, Op, UnitKind};
use crate::accel::provenance::Provenance;

/// Largest accepted count for depths, slots and rays in flight.
pub const MAX_COUNT: i64 = 1 << 20;
/// Largest accepted unit latency or initiation interval, cycles.
pub const MAX_CYCLES: i64 = 10_000;
/// Largest accepted clock, MHz.
pub const MAX_CLOCK_MHZ: f64 = 5_000.0;

struct Ctx<'a> {
    file: &'a str,
    text: &'a Arc<str>,
}

impl Ctx<'_> {
    fn err(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        msg: impl Into<String>,
    ) -> DesignError {
        LocatedDesignError::at(self.file, self.text, span, key, msg)
    }

    /// An integer in `lo..=hi`.
    fn count(&self, v: &Spanned<i64>, key: &str, lo: i64, hi: i64) -> Result<u64, DesignError> {
        let n = *v.get_ref();
        if n < lo || n > hi {
            return Err(self.err(
                v.span(),
                key,
                format!("{n} is out of range (expected {lo} to {hi})"),
            ));
        }
        Ok(n as u64)
    }

    fn opt_count(
        &self,
        v: &Option<Spanned<i64>>,
        key: &str,
        lo: i64,
        hi: i64,
        default: u64,
    ) -> Result<u64, DesignError> {
        v.as_ref()
            .map_or(Ok(default), |v| self.count(v, key, lo, hi))
    }

    fn provenance(
        &self,
        v: &Option<Spanned<String>>,
        key: &str,
        default: (Provenance, &str),
    ) -> Result<(Provenance, String), DesignError> {
        let Some(v) = v else {
            return Ok((default.0, default.1.to_string()));
        };
        let s = v.get_ref();
        let (p, rest) = s.split_once(':').unwrap_or((s, ""));
        let p = match p.trim() {
            "calibrated" => Provenance::Calibrated,
            "predicted" => Provenance::Predicted,
            _ => {
                return Err(self.err(
                    v.span(),
                    key,
                    "expected \"calibrated: <inputs>\" or \"predicted: <inputs>\"",
                ))
            }
        };
        Ok((p, rest.trim().to_string()))
    }
}

/// Checks a parsed file; `file` names it in errors.
pub(crate) fn check(file: &str, text: &Arc<str>, f: DesignFile) -> Result<DesignSpec, DesignError> {
    let cx = Ctx { file, text };
    let name = f.name.get_ref().trim().to_string();
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.')
    {
        return Err(cx.err(
            f.name.span(),
            "name",
            "a design name is letters, digits, `-`, `_` or `.`, and not empty",
        ));
    }
    let clock_mhz = *f.clock_mhz.get_ref();
    if !(clock_mhz.is_finite() && clock_mhz > 0.0 && clock_mhz <= MAX_CLOCK_MHZ) {
        return Err(cx.err(
            f.clock_mhz.span(),
            "clock_mhz",
            format!(
                "{clock_mhz} is not a clock (expected more than 0, at most {MAX_CLOCK_MHZ} MHz)"
            ),
        ));
    }
    let device = device_named(f.device.get_ref()).ok_or_else(|| {
        cx.err(
            f.device.span(),
            "device",
            format!(
                "unknown device `{}` (one of: {})",
                f.device.get_ref(),
                device_names().join(", ")
            ),
        )
    })?;
    let lanes = *f.lanes.get_ref();
    if lanes > 2 {
        return Err(cx.err(
            f.lanes.span(),
            "lanes",
            format!("{lanes} lanes but only 2 shape paths (sphere, plane): expected 1 (both paths share a lane) or 2 (a lane per path)"),
        ));
    }
    let lanes = cx.count(&f.lanes, "lanes", 1, 2)? as u32;
    let stage3_cycles = cx.opt_count(&f.stage3_cycles, "stage3_cycles", 1, 64, 1)? as u32;
    let rays_in_flight = cx.opt_count(&f.rays_in_flight, "rays_in_flight", 1, MAX_COUNT, 1)?;
    let object_cache_slots = cx.opt_count(
        &f.object_cache_slots,
        "object_cache_slots",
        1,
        MAX_COUNT,
        256,
    )?;
    let id_fifo_depth = cx.opt_count(&f.id_fifo_depth, "id_fifo_depth", 1, MAX_COUNT, 8)?;
    let stage_fifo_depth = match &f.stage_fifo_depth {
        Some(v) => Some(cx.count(v, "stage_fifo_depth", 1, 4096)? as usize),
        None => None,
    };
    let seed_dsp48e = match &f.seed_dsp48e {
        Some(v) => Some(cx.count(v, "seed_dsp48e", 0, MAX_COUNT)? as u32),
        None => None,
    };
    let ray_generation = match &f.ray_generation {
        None => RayGeneration::Host,
        Some(v) => match v.get_ref().as_str() {
            "host" => RayGeneration::Host,
            "accelerator" => RayGeneration::Accelerator,
            other => {
                return Err(cx.err(
                    v.span(),
                    "ray_generation",
                    format!("unknown ray generation `{other}` (expected `host` or `accelerator`)"),
                ))
            }
        },
    };
    let camera = camera(&cx, ray_generation, &f.camera)?;
    let link = match &f.link {
        None => LinkPreset::Scemi.params(),
        Some(l) => link(&cx, l)?,
    };
    let prov = f.provenance.as_ref();
    let provenance = DesignProvenance {
        clock: cx.provenance(
            &prov.and_then(|p| p.clock.clone()),
            "provenance.clock",
            (Provenance::Calibrated, "stated in the design file"),
        )?,
        dsp48e: cx.provenance(
            &prov.and_then(|p| p.dsp48e.clone()),
            "provenance.dsp48e",
            (
                Provenance::Predicted,
                "the design file's unit binding, DSP48E per multiplier (UG193)",
            ),
        )?,
        stage3: cx.provenance(
            &prov.and_then(|p| p.stage3.clone()),
            "provenance.stage3",
            (
                Provenance::Calibrated,
                if stage3_cycles > 1 {
                    "stated in the design file"
                } else {
                    "one cycle, as every other stage"
                },
            ),
        )?,
    };
    let units = units(&cx, &f.unit)?;
    let traversal = match &f.traversal {
        Some(t) => Some(traversal(&cx, t, ray_generation)?),
        None => None,
    };
    Ok(DesignSpec {
        name,
        description: f.description.unwrap_or_default(),
        origin: file.to_string(),
        source_text: text.clone(),
        clock_mhz,
        timing_closure: f.timing_closure.unwrap_or(true),
        device,
        lanes,
        pipelined_stages: f.pipelined_stages.unwrap_or(false),
        stage3_cycles,
        rays_in_flight: rays_in_flight as usize,
        ray_generation,
        camera,
        object_cache_slots: object_cache_slots as usize,
        id_fifo_depth: id_fifo_depth as usize,
        stage_fifo_depth,
        seed_dsp48e,
        link,
        provenance,
        units,
        traversal,
    })
}

/// `[traversal]`: counts in range, a power-of-two cache of whole sets of 64-byte lines.
fn traversal(
    cx: &Ctx<'_>,
    t: &Spanned<TraversalFile>,
    generation: RayGeneration,
) -> Result<TraversalSpec, DesignError> {
    if generation != RayGeneration::Host {
        return Err(cx.err(
            t.span(),
            "traversal",
            "the traversal unit takes its rays from the host (ray_generation = \"host\")",
        ));
    }
    let f = t.get_ref();
    let ray_slots = cx.count(&f.ray_slots, "traversal.ray_slots", 1, 4096)? as usize;
    let stack_depth = cx.count(&f.stack_depth, "traversal.stack_depth", 1, 4096)? as usize;
    let slab_units = cx.opt_count(&f.slab_units, "traversal.slab_units", 1, 16, 2)? as usize;
    let unbounded_slots =
        cx.opt_count(&f.unbounded_slots, "traversal.unbounded_slots", 0, 1024, 16)? as usize;
    let line = crate::bvh::LINE_BYTES as i64;
    let node_cache_bytes = cx.count(
        &f.node_cache_bytes,
        "traversal.node_cache_bytes",
        line,
        1 << 30,
    )?;
    let node_cache_ways = cx.count(&f.node_cache_ways, "traversal.node_cache_ways", 1, 64)?;
    if !node_cache_bytes.is_power_of_two()
        || node_cache_bytes % (node_cache_ways * line as u64) != 0
    {
        return Err(cx.err(
            f.node_cache_bytes.span(),
            "traversal.node_cache_bytes",
            format!(
                "{node_cache_bytes} bytes is not a power of two holding whole sets of \
                 {node_cache_ways} lines of {line} bytes"
            ),
        ));
    }
    let node_cache_hit_cycles = cx.opt_count(
        &f.node_cache_hit_cycles,
        "traversal.node_cache_hit_cycles",
        1,
        64,
        2,
    )?;
    let dram = match &f.dram {
        None => DramSpec::XUPV5_DDR2,
        Some(d) => dram(cx, d)?,
    };
    Ok(TraversalSpec {
        ray_slots,
        stack_depth,
        slab_units,
        unbounded_slots,
        node_cache_bytes: node_cache_bytes as usize,
        node_cache_ways: node_cache_ways as usize,
        node_cache_hit_cycles,
        cache_records: f.cache_records.unwrap_or(true),
        dram,
    })
}

/// `[traversal.dram]`: `preset = "xupv5-ddr2"` (its figures may be overridden) or every figure.
fn dram(cx: &Ctx<'_>, d: &Spanned<DramFile>) -> Result<DramSpec, DesignError> {
    let f = d.get_ref();
    let base = match &f.preset {
        Some(p) if p.get_ref() == DramSpec::XUPV5_DDR2.name => Some(DramSpec::XUPV5_DDR2),
        Some(p) => {
            return Err(cx.err(
                p.span(),
                "traversal.dram.preset",
                format!(
                    "unknown memory `{}` (expected `{}`)",
                    p.get_ref(),
                    DramSpec::XUPV5_DDR2.name
                ),
            ))
        }
        None => None,
    };
    let all = f.clock_mhz.is_some()
        && f.bus_bytes.is_some()
        && f.burst_beats.is_some()
        && f.access_cycles.is_some();
    if base.is_none() && !all {
        return Err(cx.err(
            d.span(),
            "traversal.dram",
            "a memory is `preset = \"xupv5-ddr2\"` (its figures may be overridden), or all of \
             clock_mhz, bus_bytes, burst_beats and access_cycles",
        ));
    }
    let mut m = base.unwrap_or(DramSpec {
        name: "custom",
        ..DramSpec::XUPV5_DDR2
    });
    if let Some(v) = &f.clock_mhz {
        let c = *v.get_ref();
        if !(c.is_finite() && c > 0.0 && c <= MAX_CLOCK_MHZ) {
            return Err(cx.err(
                v.span(),
                "traversal.dram.clock_mhz",
                format!("{c} is not a clock (expected more than 0, at most {MAX_CLOCK_MHZ} MHz)"),
            ));
        }
        m.clock_mhz = c;
        m.name = "custom";
    }
    if let Some(v) = &f.bus_bytes {
        m.bus_bytes = cx.count(v, "traversal.dram.bus_bytes", 1, 1024)?;
        m.name = "custom";
    }
    if let Some(v) = &f.burst_beats {
        m.burst_beats = cx.count(v, "traversal.dram.burst_beats", 1, 64)?;
        if m.burst_beats % 2 != 0 {
            return Err(cx.err(
                v.span(),
                "traversal.dram.burst_beats",
                format!(
                    "{} beats: a burst is a whole number of clocks (even)",
                    m.burst_beats
                ),
            ));
        }
        m.name = "custom";
    }
    if let Some(v) = &f.access_cycles {
        m.access_cycles = cx.count(v, "traversal.dram.access_cycles", 0, 10_000)?;
        m.name = "custom";
    }
    Ok(m)
}

/// The camera unit's builds: `[camera]` only with ray generation on the accelerator; absent,
/// the seed's builds (combinational products, iterative divider and root).
fn camera(
    cx: &Ctx<'_>,
    generation: RayGeneration,
    f: &Option<Spanned<CameraFile>>,
) -> Result<Option<CameraSpec>, DesignError> {
    if generation == RayGeneration::Host {
        if let Some(c) = f {
            return Err(cx.err(
                c.span(),
                "camera",
                "a camera unit is built only with ray_generation = \"accelerator\"",
            ));
        }
        return Ok(None);
    }
    let build = |v: Option<&Spanned<String>>,
                 key: &str,
                 recurrence: bool,
                 default: UnitBuild|
     -> Result<UnitBuild, DesignError> {
        let Some(v) = v else { return Ok(default) };
        let expected = if recurrence {
            "iterative or pipelined"
        } else {
            "combinational or registered"
        };
        match UnitBuild::from_id(v.get_ref()) {
            Some(b) if b.is_recurrence() == recurrence => Ok(b),
            _ => Err(cx.err(
                v.span(),
                key,
                format!("unknown build `{}` (expected {expected})", v.get_ref()),
            )),
        }
    };
    let c = f.as_ref().map(|c| c.get_ref());
    Ok(Some(CameraSpec {
        dot_product: build(
            c.and_then(|c| c.dot_product.as_ref()),
            "camera.dot_product",
            false,
            UnitBuild::Combinational,
        )?,
        divider: build(
            c.and_then(|c| c.divider.as_ref()),
            "camera.divider",
            true,
            UnitBuild::Iterative,
        )?,
        sqrt: build(
            c.and_then(|c| c.sqrt.as_ref()),
            "camera.sqrt",
            true,
            UnitBuild::Iterative,
        )?,
    }))
}

fn link(cx: &Ctx<'_>, l: &Spanned<LinkFile>) -> Result<LinkParams, DesignError> {
    let lf = l.get_ref();
    let base = match &lf.preset {
        Some(p) => Some(
            p.get_ref()
                .parse::<LinkPreset>()
                .map_err(|e| cx.err(p.span(), "link.preset", e))?,
        ),
        None => None,
    };
    let custom = [&lf.bytes_per_s, &lf.latency_ns, &lf.host_per_ray_ns];
    if base.is_none() && custom.iter().any(|c| c.is_none()) {
        return Err(cx.err(
            l.span(),
            "link",
            "a link is `preset = \"scemi\"` or `\"pcie\"` (its figures may be overridden), or all of bytes_per_s, latency_ns and host_per_ray_ns",
        ));
    }
    let mut p = base.map_or(
        LinkParams {
            name: "custom",
            bytes_per_s: 0,
            latency_ns: 0,
            host_per_ray_ns: 0,
        },
        |b| b.params(),
    );
    if let Some(v) = &lf.bytes_per_s {
        p.bytes_per_s = cx.count(v, "link.bytes_per_s", 1, 1 << 40)?;
        p.name = "custom";
    }
    if let Some(v) = &lf.latency_ns {
        p.latency_ns = cx.count(v, "link.latency_ns", 0, 1_000_000_000)?;
        p.name = "custom";
    }
    if let Some(v) = &lf.host_per_ray_ns {
        p.host_per_ray_ns = cx.count(v, "link.host_per_ray_ns", 0, 1_000_000_000)?;
        p.name = "custom";
    }
    Ok(p)
}

fn units(cx: &Ctx<'_>, files: &[Spanned<UnitFile>]) -> Result<Vec<UnitSpec>, DesignError> {
    let mut units: Vec<UnitSpec> = Vec::new();
    let mut bound: Vec<(Op, usize)> = Vec::new();
    for (i, uf) in files.iter().enumerate() {
        let u = uf.get_ref();
        let key = |k: &str| format!("unit[{i}].{k}");
        let rel = u.name.get_ref().trim();
        let valid = !rel.is_empty()
            && rel
                .split('.')
                .all(|p| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
        if !valid {
            return Err(cx.err(
                u.name.span(),
                key("name"),
                "a unit name is dot-separated parts of letters, digits and `_` (it is placed under top.accel.pipe)",
            ));
        }
        let name = format!("top.accel.pipe.{rel}");
        if units.iter().any(|x| x.name == name) {
            return Err(cx.err(
                u.name.span(),
                key("name"),
                format!("a second unit named `{rel}`"),
            ));
        }
        let kind = UnitKind::from_id(u.kind.get_ref()).ok_or_else(|| {
            cx.err(
                u.kind.span(),
                key("kind"),
                format!(
                    "unknown unit kind `{}` (one of: {})",
                    u.kind.get_ref(),
                    UnitKind::ALL.map(|k| k.id()).join(", ")
                ),
            )
        })?;
        let build = UnitBuild::from_id(u.build.get_ref()).ok_or_else(|| {
            cx.err(
                u.build.span(),
                key("build"),
                format!(
                    "unknown build `{}` (expected combinational, registered, iterative or pipelined)",
                    u.build.get_ref()
                ),
            )
        })?;
        if build.is_recurrence() != kind.is_recurrence() {
            let expected = if kind.is_recurrence() {
                "iterative or pipelined"
            } else {
                "combinational or registered"
            };
            return Err(cx.err(
                u.build.span(),
                key("build"),
                format!(
                    "a {} unit is built {expected}, not {}",
                    kind.id(),
                    build.id()
                ),
            ));
        }
        let latency_cycles = match &u.latency_cycles {
            Some(v) => Some(cx.count(v, &key("latency_cycles"), 1, MAX_CYCLES)? as u32),
            None => None,
        };
        let initiation_interval_cycles = match &u.initiation_interval_cycles {
            Some(v) => Some(cx.count(v, &key("initiation_interval_cycles"), 1, MAX_CYCLES)? as u32),
            None => None,
        };
        if u.ops.get_ref().is_empty() {
            return Err(cx.err(u.ops.span(), key("ops"), "the unit performs no operation"));
        }
        let mut ops = Vec::new();
        for (j, o) in u.ops.get_ref().iter().enumerate() {
            let okey = format!("unit[{i}].ops[{j}]");
            let op = Op::from_id(o.get_ref()).ok_or_else(|| {
                cx.err(
                    o.span(),
                    &okey,
                    format!(
                        "unknown operation `{}` (one of: {})",
                        o.get_ref(),
                        Op::ALL.map(|o| o.id()).join(", ")
                    ),
                )
            })?;
            if !kind.performs(op.kind()) {
                return Err(cx.err(
                    o.span(),
                    &okey,
                    format!(
                        "`{}` needs a {} unit; `{rel}` is a {}",
                        op.id(),
                        op.kind().id(),
                        kind.id()
                    ),
                ));
            }
            if let Some((_, other)) = bound.iter().find(|(b, _)| *b == op) {
                return Err(cx.err(
                    o.span(),
                    &okey,
                    format!(
                        "`{}` is already bound to unit `{}`",
                        op.id(),
                        files[*other].get_ref().name.get_ref()
                    ),
                ));
            }
            bound.push((op, i));
            ops.push(op);
        }
        units.push(UnitSpec {
            name,
            kind,
            build,
            ops,
            latency_cycles,
            initiation_interval_cycles,
        });
    }
    let is_bound = |o: &Op| bound.iter().any(|(b, _)| b == o);
    // The triangle path is optional: all of its operations bound, or none.
    let triangles = Op::TRIANGLE.iter().any(is_bound);
    let unbound: Vec<&str> = Op::ALL
        .iter()
        .filter(|o| !is_bound(o) && (triangles || !Op::TRIANGLE.contains(o)))
        .map(|o| o.id())
        .collect();
    if !unbound.is_empty() {
        let span = files.last().map_or(0..0, |u| u.span());
        return Err(cx.err(
            span,
            "unit",
            format!("no unit performs {} (every operation of the sphere and plane paths, for both algorithms, is bound to a unit; so is every triangle operation if any is)", unbound.join(", ")),
        ));
    }
    Ok(units)
}
