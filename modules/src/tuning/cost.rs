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
//! | triangle `N·D` | `normal x dir` | | triangle `N·O` | `normal x origin` |
//! | triangle edge tests (`textbook`) | `edge x edge` | | triangle `num/den` | quotient `t`, divisor `den` (`textbook`) or `det` (`robust`) |
//! | triangle `1/D.kz` | quotient `rcp`, divisor `dir` | | triangle `Sx, Sy` | `dir x rcp` |
//! | triangle sheared `A, B, C` | `shear x rel` | | triangle `U, V, W` | `sheared x sheared` |
//! | triangle `Sz·A.kz` | `rcp x rel` | | triangle `T` | `uvw x z` |
//!
//! A unit serving several operations takes, on each multiplier port, the widest operand any
//! of them puts there (the wider operand of a product on the wider port); a divider the
//! widest quotient and divisor; a root the widest root. Its resources are then
//! [`crate::arith::resources`]' rules at those widths ([`fixed_multiplier_ab`],
//! [`fixed_dot_product_ab`], [`fixed_scale3_ab`], [`fixed_divider_ab`], [`fixed_sqrt`]),
//! and so is its timing (a product's DSP48E cascade, a recurrence's steps:
//! [`Micro::tuned`]).
//!
//! The units beyond the stage programs follow the same rule over their own operations and
//! groups: the camera unit's dot product, divider and root (`v = d + x0·r + y0·u`: `offset x
//! camera`; `v·v`: `view x view`; `v·q`: `view x inv_length`; `x0`, `y0`: quotient `offset`,
//! divisor `pixel`; `1/len`: quotient `inv_length`, divisor `length`; `√(v·v)`: root
//! `length`), and the traversal unit's reciprocal divider (quotient `inv`, divisor `dir`) and
//! slab units (products `box x inv`; their subtractors, compares and registers at `slab`'s
//! width), whose block RAM takes the widths of the words it holds (a stack entry's depth in
//! `slab`, a queued ray in `origin`, `dir` and `t`). With every group in one format these are
//! the design's figures for that format (tests `uniform_costs_the_uniform_design`,
//! `uniform_formats_elaborate_as_the_uniform_design`).

use crate::accel::design::Design;
use crate::accel::microarch::{unit_widths, Micro};
use crate::algorithm::Algorithm;
use crate::arith::resources::Resources;
#[cfg(doc)]
use crate::arith::resources::{
    fixed_divider_ab, fixed_dot_product_ab, fixed_multiplier_ab, fixed_scale3_ab, fixed_sqrt,
};

use crate::arith::format::Format;
use crate::arith::signals::{SignalFormats, TunedFormat};
use crate::geom::Paths;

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

/// Each unit the design instantiates for `algorithm` and the paths in use
/// (`[sphere, plane]` or [`Paths`]), with its widths and resources (module docs): the stage
/// programs' units in the order of first use, then the camera's and the traversal unit's.
/// These are the units of [`Micro::tuned`].
pub fn tuned_units(
    design: Design,
    formats: &SignalFormats,
    algorithm: Algorithm,
    paths: impl Into<Paths>,
) -> Vec<UnitCost> {
    let paths = paths.into();
    let micro = Micro::tuned(
        design,
        TunedFormat::Signals(*formats),
        algorithm,
        paths,
        design.device.dsp_kind,
    );
    let widths = unit_widths(design.spec(), formats, algorithm, paths);
    micro
        .all_units()
        .map(|u| UnitCost {
            name: u.name.clone(),
            kind: u.kind.id(),
            widths: widths
                .iter()
                .find(|(n, _)| *n == u.name)
                .map_or((0, 0), |(_, w)| *w),
            resources: Resources {
                dsp: u.dsp48e,
                luts: u.luts,
                flip_flops: u.flip_flops,
            },
        })
        .collect()
}

/// The design's DSP slices, LUTs and flip-flops with `formats` (sum of [`tuned_units`]).
pub fn tuned_resources(
    design: Design,
    formats: &SignalFormats,
    algorithm: Algorithm,
    paths: impl Into<Paths>,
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
    paths: impl Into<Paths>,
) -> Resources {
    crate::accel::microarch::Micro::new(design, format, algorithm, paths).resources()
}

/// The resources of a `tuned.toml` description.
pub fn format_resources(
    design: Design,
    format: &TunedFormat,
    algorithm: Algorithm,
    paths: impl Into<Paths>,
) -> Resources {
    let paths = paths.into();
    match format {
        TunedFormat::Uniform(f) => uniform_resources(design, *f, algorithm, paths),
        TunedFormat::Signals(g) => tuned_resources(design, g, algorithm, paths),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith::format::FixedFormat;
    use crate::arith::resources::{dsp_slices, fixed_multiplier_ab, Build, DspKind};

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
    fn uniform_times_the_uniform_design() {
        for &design in Design::shipped() {
            for ff in FixedFormat::ALL {
                for alg in Algorithm::ALL {
                    let paths = [true, true];
                    let dsp = design.device.dsp_kind;
                    let want = Micro::new(design, Format::Fixed(ff), alg, paths);
                    let got = Micro::tuned(
                        design,
                        TunedFormat::Signals(SignalFormats::uniform(ff)),
                        alg,
                        paths,
                        dsp,
                    );
                    let timing = |m: &Micro| {
                        m.all_units()
                            .map(|u| {
                                (
                                    u.name.clone(),
                                    u.latency_cycles,
                                    u.initiation_interval_cycles,
                                )
                            })
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(
                        timing(&got),
                        timing(&want),
                        "{} {ff} {alg}",
                        design.spec().name
                    );
                    assert_eq!(got.stages, want.stages, "{} {ff} {alg}", design.spec().name);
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
