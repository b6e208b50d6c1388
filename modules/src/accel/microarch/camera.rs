//! The camera unit (`top.accel.camera`) of a design generating rays on the accelerator,
//! elaborated for a format or a format per signal group: its dot-product unit, divider and
//! square root, their resources and timing, and the steps of a ray.
//!
//! Per group each unit is built at the widths its operations put on its ports, by the rule
//! of the intersect units ([`crate::tuning::cost`]): a product's two
//! operand groups (the wider on the wider port), a divider's quotient and divisor groups, a
//! root's root group; on each port the widest of the operations it serves
//! ([`crate::datapath::mixed`]'s camera steps):
//!
//! | unit | operation | operands |
//! |---|---|---|
//! | `dot` | `v = d + x0·r + y0·u` | `offset x camera` |
//! | `dot` | `v·v` | `view x view` |
//! | `dot` | `v·q`, the ray's direction | `view x inv_length` |
//! | `div` | `y0`, `x0` | quotient `offset`, divisor `pixel` |
//! | `div` | `q = 1/len` | quotient `inv_length`, divisor `length` |
//! | `sqrt` | `len = √(v·v)` | root `length` |
//!
//! With every group in one fixed format these are that format's units (test
//! `uniform_formats_elaborate_as_the_uniform_design`).

use crate::accel::design::{CameraSpec, UnitBuild};
use crate::arith::resources::DspKind;
use crate::arith::signals::{Signal, SignalFormats, TunedFormat};

use super::{built_at, group_ports, unit_resources_at, unit_timing_at, Groups};
use super::{OpT, UnitInfo, UnitKind};

/// One unit of the camera: its name under `top.accel.camera`, kind, and its operations
/// (as the elaboration lists them) with their operand groups (module docs).
struct CameraUnit {
    name: &'static str,
    kind: UnitKind,
    ops: &'static [(&'static str, Groups)],
}

/// `dot`, `div`, `sqrt`, in the order of [`CameraMicro::units`].
const UNITS: [CameraUnit; 3] = {
    use Signal as G;
    [
        CameraUnit {
            name: "dot",
            kind: UnitKind::DotProduct,
            ops: &[
                ("camera v = d + x0·r + y0·u", (G::Offset, Some(G::Camera))),
                ("camera v·v", (G::View, Some(G::View))),
                ("camera v·q", (G::View, Some(G::InvLength))),
            ],
        },
        CameraUnit {
            name: "div",
            kind: UnitKind::Divider,
            ops: &[
                ("camera y0", (G::Offset, Some(G::Pixel))),
                ("camera x0", (G::Offset, Some(G::Pixel))),
                ("camera q = 1/len", (G::InvLength, Some(G::Length))),
            ],
        },
        CameraUnit {
            name: "sqrt",
            kind: UnitKind::Sqrt,
            ops: &[("camera len = √(v·v)", (G::Length, None))],
        },
    ]
};

impl CameraUnit {
    fn groups(&self) -> impl Iterator<Item = Groups> + '_ {
        self.ops.iter().map(|(_, g)| *g)
    }
}

/// The camera unit's units with their port widths per group (module docs), in the order of
/// [`CameraMicro::units`].
pub(crate) fn camera_unit_widths(f: &SignalFormats) -> Vec<(String, (u32, u32))> {
    UNITS
        .iter()
        .map(|u| {
            let ports = group_ports(f, u.kind, u.groups());
            (format!("top.accel.camera.{}", u.name), ports)
        })
        .collect()
}

/// The camera unit as elaborated: its own units and the steps of a ray (a row's first ray
/// also computes the row's offset).
#[derive(Clone, Debug)]
pub(crate) struct CameraMicro {
    /// `top.accel.camera.dot`, `.div`, `.sqrt`.
    pub units: Vec<UnitInfo>,
    /// Steps of a row's first ray (`OpT::unit` indexes `units`).
    pub first: Vec<Vec<OpT>>,
    /// Steps of every other ray.
    pub next: Vec<Vec<OpT>>,
}

impl CameraMicro {
    /// The camera of `spec` in `format` (one format, or each unit at its groups' widths:
    /// module docs), resources on `dsp` slices.
    pub(super) fn new(spec: CameraSpec, format: TunedFormat, dsp: DspKind) -> CameraMicro {
        const DOT: u8 = 0;
        const DIV: u8 = 1;
        const SQRT: u8 = 2;
        let builds = [spec.dot_product, spec.divider, spec.sqrt];
        let mut timing = Vec::new();
        let units = UNITS
            .iter()
            .zip(builds)
            .map(|(c, build)| {
                let at = built_at(&format, c.kind, c.groups());
                let t = unit_timing_at(c.kind, build, at);
                timing.push(t);
                let r = unit_resources_at(c.kind, build, at, dsp);
                UnitInfo {
                    name: format!("top.accel.camera.{}", c.name),
                    kind: c.kind,
                    build: match build {
                        UnitBuild::Registered => "registered DSP48E",
                        b => b.id(),
                    }
                    .to_string(),
                    latency_cycles: t.latency_cycles,
                    initiation_interval_cycles: t.initiation_interval_cycles,
                    multipliers: c.kind.multipliers(),
                    dsp48e: r.dsp,
                    luts: r.luts,
                    flip_flops: r.flip_flops,
                    ops: c.ops.iter().map(|(o, _)| o.to_string()).collect(),
                }
            })
            .collect();
        let op = |unit: u8| OpT {
            unit,
            latency_cycles: timing[usize::from(unit)].latency_cycles,
            ii_cycles: timing[usize::from(unit)].initiation_interval_cycles,
        };
        // x0; the direction's three components; v·v; √; 1/len; the scale.
        let tail = vec![
            vec![op(DOT), op(DOT), op(DOT)],
            vec![op(DOT)],
            vec![op(SQRT)],
            vec![op(DIV)],
            vec![op(DOT)],
        ];
        let mut first = vec![vec![op(DIV), op(DIV)]];
        first.extend(tail.iter().cloned());
        let mut next = vec![vec![op(DIV)]];
        next.extend(tail);
        CameraMicro { units, first, next }
    }
}
