//! Unit timing and multiplier cost for the accelerator's unit modules: an adapter over
//! [`crate::units`] (the arithmetic's figures and sources: DS530 divider, DS249 square root,
//! UG193 DSP48E), plus the seed's combinational multipliers.
//!
//! | unit | registered (ours) | combinational (the seed) |
//! |---|---|---|
//! | multiplier | [`units::Multiplier::timing`] (DSP48E A/B, M, P registers; cascade) | 1 cycle |
//! | dot product | [`units::DotProduct::timing`] (pipelined) | 1 cycle |
//! | scale `O + t·D` | multiplier + one adder (1 cycle fixed; f32 11, f64 14 assumed) | 1 cycle |
//! | cross product (three `a·b − c·d`) | as scale: the six products in parallel, one subtractor | 1 cycle |
//! | divider, square root | [`units::Divider::timing`], [`units::Sqrt::timing`] for the implementation | same |
//!
//! *Combinational*: the seed's products finish within the stage's clock cycle; that is what
//! held it to 60-64 MHz ("a number of computationally intensive operations" in stage 3,
//! section 4.3). The divider and square root are multi-cycle in every preset (section 4.3:
//! "stages separated by multi-cycle computational blocks").

use serde::Serialize;

use crate::arith::format::Format;
use crate::arith::units;
pub use crate::arith::units::{dsp48e_slices, Implementation, UnitTiming};

/// How multipliers and their adders are clocked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MultiplierStyle {
    /// No pipeline registers: a product (and its adder tree) completes in one (slow) cycle.
    Combinational,
    /// DSP48E with its A/B, M and P registers: fast clock, several cycles of latency.
    Registered,
}

const ONE_CYCLE: UnitTiming = UnitTiming {
    latency_cycles: 1,
    initiation_interval_cycles: 1,
};

/// DSP48E slices of one `W x W` multiplier of `format`.
///
/// ```
/// use modules::accel::timing::multiplier_dsp48e;
/// assert_eq!(multiplier_dsp48e("q16.16".parse().unwrap()), 4);
/// ```
pub fn multiplier_dsp48e(format: Format) -> u32 {
    units::Multiplier::new(format).dsp48e_slices()
}

/// One multiplier.
pub fn multiplier(format: Format, style: MultiplierStyle) -> UnitTiming {
    match style {
        MultiplierStyle::Combinational => ONE_CYCLE,
        MultiplierStyle::Registered => units::Multiplier::new(format).timing(),
    }
}

/// Three multipliers and an adder tree.
pub fn dot_product(format: Format, style: MultiplierStyle) -> UnitTiming {
    match style {
        MultiplierStyle::Combinational => ONE_CYCLE,
        MultiplierStyle::Registered => {
            units::DotProduct::new(format, Implementation::Pipelined).timing()
        }
    }
}

/// Three multipliers and one adder per component (`O + t·D`, `m − b·D`).
pub fn scale3(format: Format, style: MultiplierStyle) -> UnitTiming {
    match style {
        MultiplierStyle::Combinational => ONE_CYCLE,
        MultiplierStyle::Registered => {
            let add = match format {
                Format::F64 => 14,
                Format::F32 => 11,
                Format::Fixed(_) => 1,
            };
            UnitTiming {
                latency_cycles: units::Multiplier::new(format).timing().latency_cycles + add,
                initiation_interval_cycles: 1,
            }
        }
    }
}

/// Six multipliers and one subtractor per determinant (a cross product, a triangle's edge
/// functions): the products in parallel, so [`scale3`]'s timing.
pub fn cross3(format: Format, style: MultiplierStyle) -> UnitTiming {
    scale3(format, style)
}

/// A fixed-point product unit with an `a`-bit and a `b`-bit operand (a per-signal datapath's
/// multiplier, dot product or `O + t·D` unit): a `W x W` unit's rules at the DSP48E tiling of
/// `a x b`, so `a = b = W` is [`multiplier`], [`dot_product`], [`scale3`] of `qI.F` with
/// `I + F = W`.
///
/// ```
/// use modules::accel::timing::{dot_product, fixed_product_ab, MultiplierStyle, ProductUnit};
/// let q = "q16.16".parse().unwrap();
/// let r = MultiplierStyle::Registered;
/// assert_eq!(fixed_product_ab(ProductUnit::DotProduct, 32, 32, r), dot_product(q, r));
/// assert_eq!(fixed_product_ab(ProductUnit::DotProduct, 24, 17, r).latency_cycles, 5);
/// ```
pub fn fixed_product_ab(unit: ProductUnit, a: u32, b: u32, style: MultiplierStyle) -> UnitTiming {
    match style {
        MultiplierStyle::Combinational => ONE_CYCLE,
        MultiplierStyle::Registered => {
            let mul = units::DSP48E_LATENCY_CYCLES + dsp48e_slices(a, b) - 1;
            UnitTiming {
                latency_cycles: mul
                    + match unit {
                        ProductUnit::Multiplier => 0,
                        ProductUnit::DotProduct => 2,
                        ProductUnit::Scale | ProductUnit::Cross => 1,
                    },
                initiation_interval_cycles: 1,
            }
        }
    }
}

/// Which product unit [`fixed_product_ab`] times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProductUnit {
    /// One multiplier.
    Multiplier,
    /// Three multipliers and an adder tree.
    DotProduct,
    /// Three multipliers and one adder per component.
    Scale,
    /// Six multipliers and one subtractor per determinant.
    Cross,
}

/// A fixed-point recurrence (divider or square root) producing `bits` result bits, one per
/// step: the divider and root of `qI.F` with `I + F = bits`.
pub fn fixed_recurrence(bits: u32, implementation: Implementation) -> UnitTiming {
    units::recurrence_timing(bits, implementation)
}

/// The divider.
pub fn divider(format: Format, implementation: Implementation) -> UnitTiming {
    units::Divider::new(format, implementation).timing()
}

/// The square root.
pub fn sqrt(format: Format, implementation: Implementation) -> UnitTiming {
    units::Sqrt::new(format, implementation).timing()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn q16_16_figures() {
        let q: Format = "q16.16".parse().unwrap();
        assert_eq!(
            divider(q, Implementation::Iterative),
            UnitTiming {
                latency_cycles: 36,
                initiation_interval_cycles: 32
            }
        );
        assert_eq!(sqrt(q, Implementation::Pipelined).latency_cycles, 36);
        assert_eq!(multiplier_dsp48e(q), 4);
        assert_eq!(multiplier(q, MultiplierStyle::Registered).latency_cycles, 6);
        assert_eq!(
            dot_product(q, MultiplierStyle::Registered).latency_cycles,
            8
        );
        assert_eq!(scale3(q, MultiplierStyle::Registered).latency_cycles, 7);
        assert_eq!(scale3(q, MultiplierStyle::Combinational).latency_cycles, 1);
    }
}
