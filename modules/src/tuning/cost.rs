//! What a design costs with a format per signal group: each unit's DSP slices, LUTs and
//! flip-flops from the widths of the operands it takes ([`tuned_resources`]).
//!
//! Each operation of the design's stage programs ([`crate::accel::microarch`]) reads two
//! groups (or, for a divider, writes `t` from a divisor group; a square root writes `sqrt`):
//!
//! | operation | operands | | operation | operands |
//! |---|---|---|---|---|
//! | plane `N·D` | `normal x dir` | | sphere `m·D` | `m x dir` |
//! | plane `N·O` | `normal x origin` | | sphere `m·m` | `m x m` |
//! | plane `t = num/den` | quotient `t`, divisor `den` | | sphere `r²` | `shape x shape` |
//! | `O + t·D` | `t x dir` | | sphere `b²` | `b x b` |
//! | sphere `m − b·D` | `b x dir` | | sphere `v·v` | `v x v` |
//! | sphere `√Δ` | root `sqrt` | | sphere `c/q` | quotient `t`, divisor `q` |
//!
//! A unit serving several operations takes, on each multiplier port, the widest operand any
//! of them puts there (the wider operand of a product on the wider port); a divider the
//! widest quotient and divisor. Its resources are then
//! [`crate::arith::resources`]' rules at those widths ([`fixed_multiplier_ab`],
//! [`fixed_dot_product_ab`], [`fixed_scale3_ab`], [`fixed_divider_ab`], [`fixed_sqrt`]). A
//! camera unit (designs generating rays on the accelerator) is built at the widest group's
//! width; any other unit of the design beyond the stage programs (a traversal unit's) is
//! counted as the design elaborates it in the narrowest supported fixed format holding every
//! group (`q16.16` up to 32 bits, else `q32.32`). With every group in one format these are the design's figures for that format
//! (test `uniform_costs_the_uniform_design`).

use crate::accel::design::{Design, UnitBuild, UnitSpec};
use crate::accel::microarch::{Op, UnitKind};
use crate::algorithm::Algorithm;
use crate::arith::resources::{
    fixed_divider_ab, fixed_dot_product_ab, fixed_multiplier_ab, fixed_scale3_ab, fixed_sqrt,
    Build, DspKind, Resources,
};

use super::signals::{Signal, SignalFormats, TunedFormat};
use crate::arith::format::{FixedFormat, Format};

/// One unit's widths and resources.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct UnitCost {
    /// Hierarchical name.
    pub name: String,
    /// Its kind (`dot_product`, ...).
    pub kind: &'static str,
    /// Multiplier ports `(wide, narrow)`, or divider `(quotient, divisor)`, or root `(root, 0)`.
    pub widths: (u32, u32),
    /// Its resources.
    pub resources: Resources,
}

/// The operations a path runs with `algorithm` (the stage programs).
fn ops(sphere: bool, plane: bool, algorithm: Algorithm) -> Vec<Op> {
    let mut v = Vec::new();
    if sphere {
        v.extend([Op::SphereB, Op::SphereMm, Op::SphereR2]);
        match algorithm {
            Algorithm::Textbook => v.extend([Op::SphereB2, Op::SphereSqrt]),
            Algorithm::Robust => {
                v.extend([Op::SphereV, Op::SphereVv, Op::SphereSqrt, Op::SphereDiv])
            }
        }
        v.push(Op::SpherePoint);
    }
    if plane {
        v.extend([Op::PlaneDen, Op::PlaneNum, Op::PlaneDiv, Op::PlanePoint]);
    }
    v
}

/// The operand widths of `op`: a product's `(a, b)`, a divider's `(quotient, divisor)`, a
/// root's `(root, 0)`.
fn operands(op: Op, f: &SignalFormats) -> (u32, u32) {
    use Signal as G;
    let w = |s: Signal| f.get(s).width();
    match op {
        Op::PlaneDen => (w(G::Normal), w(G::Dir)),
        Op::PlaneNum => (w(G::Normal), w(G::Origin)),
        Op::PlaneDiv => (w(G::T), w(G::Den)),
        Op::PlanePoint | Op::SpherePoint => (w(G::T), w(G::Dir)),
        Op::SphereB => (w(G::M), w(G::Dir)),
        Op::SphereMm => (w(G::M), w(G::M)),
        Op::SphereR2 => (w(G::Shape), w(G::Shape)),
        Op::SphereB2 => (w(G::B), w(G::B)),
        Op::SphereV => (w(G::B), w(G::Dir)),
        Op::SphereVv => (w(G::V), w(G::V)),
        Op::SphereSqrt => (w(G::Sqrt), 0),
        Op::SphereDiv => (w(G::T), w(G::Q)),
    }
}

fn build_of(b: UnitBuild) -> Build {
    match b {
        UnitBuild::Combinational => Build::Combinational,
        UnitBuild::Registered => Build::Registered,
        UnitBuild::Iterative => Build::Iterative,
        UnitBuild::Pipelined => Build::Pipelined,
    }
}

fn unit_cost(kind: UnitKind, build: UnitBuild, (a, b): (u32, u32), dsp: DspKind) -> Resources {
    let build = build_of(build);
    match kind {
        UnitKind::DotProduct => fixed_dot_product_ab(a, b, dsp, build),
        UnitKind::Multiplier => fixed_multiplier_ab(a, b, dsp, build),
        UnitKind::Scale => fixed_scale3_ab(a, b, dsp, build),
        UnitKind::Divider => fixed_divider_ab(a, b, build),
        UnitKind::Sqrt => fixed_sqrt(a, build),
    }
}

/// Each unit the design instantiates for `algorithm` and the paths in use
/// (`paths = [sphere, plane]`), with its widths and resources (module docs), in the order the
/// units are first used; then the camera unit's.
pub fn tuned_units(
    design: Design,
    formats: &SignalFormats,
    algorithm: Algorithm,
    paths: [bool; 2],
) -> Vec<UnitCost> {
    let spec = design.spec();
    let dsp = design.device.dsp_kind;
    let mut found: Vec<(&UnitSpec, (u32, u32))> = Vec::new();
    for op in ops(paths[0], paths[1], algorithm) {
        let unit = spec.unit_of(op);
        let (a, b) = operands(op, formats);
        let ab = if unit.kind.is_recurrence() {
            (a, b)
        } else {
            (a.max(b), a.min(b))
        };
        match found.iter_mut().find(|(u, _)| u.name == unit.name) {
            Some((_, w)) => *w = (w.0.max(ab.0), w.1.max(ab.1)),
            None => found.push((unit, ab)),
        }
    }
    let mut out: Vec<UnitCost> = found
        .into_iter()
        .map(|(u, widths)| UnitCost {
            name: u.name.clone(),
            kind: u.kind.id(),
            widths,
            resources: unit_cost(u.kind, u.build, widths, dsp),
        })
        .collect();
    // Units beyond the stage programs and the camera (a design's other units, such as a
    // traversal unit's): the elaborated design's own figures in the narrowest supported
    // fixed format holding every group (exact for a uniform description).
    let bound = formats
        .as_uniform()
        .unwrap_or(if formats.max_width() <= 32 {
            FixedFormat::Q16_16
        } else {
            FixedFormat::Q32_32
        });
    let micro = crate::accel::microarch::Micro::new(design, Format::Fixed(bound), algorithm, paths);
    let others: Vec<UnitCost> = micro
        .all_units()
        .filter(|u| {
            !u.name.starts_with("top.accel.camera.") && out.iter().all(|c| c.name != u.name)
        })
        .map(|u| UnitCost {
            name: u.name.clone(),
            kind: u.kind.id(),
            widths: (bound.total_bits(), bound.total_bits()),
            resources: Resources {
                dsp: u.dsp48e,
                luts: u.luts,
                flip_flops: u.flip_flops,
            },
        })
        .collect();
    if let Some(cam) = spec.camera {
        let w = formats.max_width();
        for (n, kind, build, widths) in [
            ("dot", UnitKind::DotProduct, cam.dot_product, (w, w)),
            ("div", UnitKind::Divider, cam.divider, (w, w)),
            ("sqrt", UnitKind::Sqrt, cam.sqrt, (w, 0)),
        ] {
            out.push(UnitCost {
                name: format!("top.accel.camera.{n}"),
                kind: kind.id(),
                widths,
                resources: unit_cost(kind, build, widths, dsp),
            });
        }
    }
    out.extend(others);
    out
}

/// The design's DSP slices, LUTs and flip-flops with `formats` (sum of [`tuned_units`]).
pub fn tuned_resources(
    design: Design,
    formats: &SignalFormats,
    algorithm: Algorithm,
    paths: [bool; 2],
) -> Resources {
    tuned_units(design, formats, algorithm, paths)
        .iter()
        .map(|u| u.resources)
        .sum()
}

/// The design's resources in one format of [`Format`] (floating point included), for the paths
/// in use: the elaborated design's own figures.
pub fn uniform_resources(
    design: Design,
    format: Format,
    algorithm: Algorithm,
    paths: [bool; 2],
) -> Resources {
    crate::accel::microarch::Micro::new(design, format, algorithm, paths).resources()
}

/// The resources of a `tuned.toml` description.
pub fn format_resources(
    design: Design,
    format: &TunedFormat,
    algorithm: Algorithm,
    paths: [bool; 2],
) -> Resources {
    match format {
        TunedFormat::Uniform(f) => uniform_resources(design, *f, algorithm, paths),
        TunedFormat::Signals(g) => tuned_resources(design, g, algorithm, paths),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::microarch::Micro;
    use crate::arith::resources::dsp_slices;

    #[test]
    fn uniform_costs_the_uniform_design() {
        for &design in Design::shipped() {
            for ff in FixedFormat::ALL {
                for alg in Algorithm::ALL {
                    for paths in [[true, true], [true, false], [false, true]] {
                        let want = Micro::new(design, Format::Fixed(ff), alg, paths).resources();
                        let got = tuned_resources(design, &SignalFormats::uniform(ff), alg, paths);
                        assert_eq!(got, want, "{} {ff} {alg} {paths:?}", design.spec().name);
                    }
                }
            }
        }
    }

    #[test]
    fn a_24_by_17_product_takes_one_slice() {
        assert_eq!(dsp_slices(DspKind::Dsp48e, 24, 17), 1);
        assert_eq!(
            fixed_multiplier_ab(24, 17, DspKind::Dsp48e, Build::Combinational).dsp,
            1
        );
        assert_eq!(
            fixed_multiplier_ab(26, 17, DspKind::Dsp48e, Build::Combinational).dsp,
            2
        );
    }
}
