//! Arithmetic units of the intersect-test pipeline as plain functions, bit-true on raw bits,
//! with their timing and multiplier cost.
//!
//! - [`dot3`]: three-term dot product, three `W x W` multipliers summed at full width and
//!   truncated once (see [`crate::scalar`]).
//! - [`restoring_divide`]: radix-2 restoring division, one quotient bit per step;
//!   [`nonrestoring_divide`] gives the same quotient and remainder the way the Xilinx Divider
//!   Generator's radix-2 core does.
//! - [`digit_sqrt`]: digit-by-digit (restoring, radix-2) square root, one root bit per step.
//!
//! # Timing model and sources
//! [`Divider`], [`Sqrt`], [`DotProduct`] and [`Multiplier`] give a [`UnitTiming`] (latency and
//! initiation interval in clock cycles) for a [`Format`] and an [`Implementation`]. The
//! structure follows these Xilinx LogiCORE documents for Virtex-5 (document numbers given so the
//! figures can be checked; the constants marked *assumed* were not read from a table):
//!
//! - **Divider**: LogiCORE IP Divider Generator v3.0 (DS530, February 2011; supports
//!   Virtex-5): radix-2 non-restoring in the fabric (its high-radix option uses DSP slices),
//!   one quotient bit per stage, fully pipelined at 1 clock per division or folded to 2, 4 or 8
//!   clocks per division. Model: `steps` = quotient bits; pipelined latency `steps + 4`, II 1;
//!   iterative (one stage reused) latency `steps + 4`, II `steps`. The `+ 4` (input, sign
//!   handling and output registers) is *assumed*. Fixed `qI.F`: the quotient of the `2W`-bit
//!   dividend is `W` bits, so `steps = W`.
//! - **Floating point**: LogiCORE IP Floating-Point Operator v5.0 (DS335, March 2011; supports
//!   Virtex-5): divide and square root are digit recurrences over the significand; `steps` =
//!   24 (f32) or 53 (f64), latency `steps + 4` = 28 and 57 cycles, which is what we recall as
//!   DS335's maximum-latency figures (*assumed*, not re-read).
//! - **Square root**: LogiCORE IP CORDIC v4.0 (DS249, March 2011; supports Virtex-5),
//!   square-root function in the parallel (pipelined) or word-serial (iterative)
//!   architecture. We model the digit-by-digit recurrence, one root bit per stage: fixed
//!   `steps = W` (a `2W`-bit radicand with `2F` fractional bits gives a `W`-bit root), floats
//!   as the divider. Latency `steps + 4`, II 1 (pipelined) or `steps` (iterative); the `+ 4`
//!   is *assumed*.
//! - **Multiplier**: the DSP48E slice of Virtex-5 FPGA XtremeDSP Design Considerations
//!   (UG193 v3.5, 2012): a 25 x 18 two's-complement multiplier, a 48-bit
//!   post-adder/accumulator, a cascade (PCIN/PCOUT with a 17-bit shift), 550 MHz with its
//!   pipeline registers. A signed `a x b` product uses [`dsp48e_slices`]`(a, b)` slices: the
//!   25-bit port takes one signed 25-bit piece plus 24-bit unsigned pieces, the 18-bit port one
//!   signed 18-bit piece plus 17-bit unsigned pieces. Latency with AREG/BREG, MREG and PREG:
//!   3 cycles for one slice plus one per further cascaded slice (*assumed* from the cascade
//!   structure). Floats multiply significands (24 or 53 bits, unsigned) and add 3 cycles for
//!   exponent and normalisation (*assumed*). The seed's "64 multipliers" match the 64 DSP48E
//!   slices of an XC5VLX110T (*assumed*: the seed does not name its device).
//! - **Dot product**: three multipliers whose products are summed through the DSP48E
//!   post-adders: pipelined latency `multiplier + 2·adder` (adder = 1 cycle), II 1, 3
//!   multipliers; iterative (one multiplier, accumulating) latency `multiplier + 1 + 2·adder`,
//!   II 3, 1 multiplier. Floats use floating-point adders (11 cycles for f32, 14 for f64,
//!   *assumed*).
//!
//! Figures for every format are in the snapshot `modules_unit_timing.snap` (test
//! `unit_timing_table`); for q16.16, pipelined:
//!
//! ```
//! use modules::format::Format;
//! use modules::units::{Divider, DotProduct, Implementation, Sqrt, UnitTiming};
//! let q = "q16.16".parse::<Format>().unwrap();
//! let p = Implementation::Pipelined;
//! assert_eq!(Divider::new(q, p).timing(), UnitTiming { latency_cycles: 36, initiation_interval_cycles: 1 });
//! assert_eq!(Sqrt::new(q, p).timing(), UnitTiming { latency_cycles: 36, initiation_interval_cycles: 1 });
//! assert_eq!(DotProduct::new(q, p).timing().latency_cycles, 8);
//! assert_eq!(DotProduct::new(q, p).dsp48e_slices(), 12);
//! ```

use std::fmt;
use std::str::FromStr;

use crate::arith::counters::Counters;
use crate::arith::format::Format;
use crate::arith::scalar::Scalar;

/// Quotient and remainder of an unsigned division.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Division {
    /// `floor(dividend / divisor)`.
    pub quotient: u128,
    /// `dividend − quotient · divisor`.
    pub remainder: u128,
}

/// Radix-2 restoring division of `dividend` by `divisor`, one quotient bit per step from the
/// dividend's top set bit down (leading zero steps only produce zero quotient bits, so this
/// is bit-identical to a divider that steps through the full dividend width).
///
/// Each step shifts the partial remainder left by one, brings in the next dividend bit,
/// subtracts the divisor and restores (keeps the old remainder) if the result is negative.
/// Returns `None` for a zero divisor.
///
/// ```
/// use modules::units::restoring_divide;
/// let d = restoring_divide(1000, 7).unwrap();
/// assert_eq!((d.quotient, d.remainder), (142, 6));
/// assert!(restoring_divide(1, 0).is_none());
/// ```
#[inline]
pub fn restoring_divide(dividend: u128, divisor: u64) -> Option<Division> {
    if divisor == 0 {
        return None;
    }
    let d = divisor as u128;
    let steps = 128 - dividend.leading_zeros();
    let mut rem: u128 = 0; // < divisor <= 2^64 - 1, so the shift below cannot overflow
    let mut quo: u128 = 0;
    for i in (0..steps).rev() {
        rem = (rem << 1) | ((dividend >> i) & 1);
        let trial = rem.wrapping_sub(d);
        let ok = rem >= d;
        if ok {
            rem = trial;
        }
        quo = (quo << 1) | ok as u128;
    }
    Some(Division {
        quotient: quo,
        remainder: rem,
    })
}

/// Radix-2 non-restoring division: the partial remainder may go negative; each step adds or
/// subtracts the divisor by the remainder's sign, and one final correction restores a
/// negative remainder. Same result as [`restoring_divide`]. Returns `None` for a zero divisor.
pub fn nonrestoring_divide(dividend: u128, divisor: u64) -> Option<Division> {
    if divisor == 0 {
        return None;
    }
    let d = divisor as i128;
    let steps = 128 - dividend.leading_zeros();
    let mut rem: i128 = 0; // |rem| <= divisor < 2^64
    let mut quo: u128 = 0;
    for i in (0..steps).rev() {
        let bit = ((dividend >> i) & 1) as i128;
        rem = if rem >= 0 {
            ((rem << 1) | bit) - d
        } else {
            ((rem << 1) | bit) + d
        };
        quo = (quo << 1) | (rem >= 0) as u128;
    }
    if rem < 0 {
        rem += d;
    }
    Some(Division {
        quotient: quo,
        remainder: rem as u128,
    })
}

/// Root and remainder of an integer square root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SquareRoot {
    /// `floor(sqrt(radicand))`.
    pub root: u128,
    /// `radicand − root²`.
    pub remainder: u128,
}

/// Digit-by-digit (restoring, radix-2) square root: one root bit per step, consuming the
/// radicand two bits at a time from its top set pair. Each step brings down a bit pair,
/// tries subtracting `4·root + 1` and keeps the subtraction if non-negative.
///
/// ```
/// use modules::units::digit_sqrt;
/// let s = digit_sqrt(1_000_000_007);
/// assert_eq!((s.root, s.remainder), (31622, 1_000_000_007 - 31622 * 31622));
/// ```
#[inline]
pub fn digit_sqrt(radicand: u128) -> SquareRoot {
    let pairs = (128 - radicand.leading_zeros()).div_ceil(2);
    let mut rem: u128 = 0; // <= 2·root, below 2^65
    let mut root: u128 = 0;
    for i in (0..pairs).rev() {
        rem = (rem << 2) | ((radicand >> (2 * i)) & 3);
        let trial = (root << 2) | 1;
        root <<= 1;
        if rem >= trial {
            rem -= trial;
            root |= 1;
        }
    }
    SquareRoot {
        root,
        remainder: rem,
    }
}

/// Three-term dot product `a·b`: three full-width products summed exactly, truncated once.
///
/// ```
/// use modules::datapath::Counters;
/// use modules::units::dot3;
/// let mut c = Counters::default();
/// assert_eq!(dot3([1.0f64, 2.0, 3.0], [4.0, 5.0, 6.0], &mut c), 32.0);
/// ```
#[inline]
pub fn dot3<S: Scalar>(a: [S; 3], b: [S; 3], c: &mut Counters) -> S {
    S::narrow(dot3_wide(a, b, c), c)
}

/// [`dot3`] before truncation (the accumulator).
#[inline]
pub fn dot3_wide<S: Scalar>(a: [S; 3], b: [S; 3], c: &mut Counters) -> S::Wide {
    let p0 = a[0].mul_wide(b[0], c);
    let p1 = a[1].mul_wide(b[1], c);
    let p2 = a[2].mul_wide(b[2], c);
    let s = S::wide_add(p0, p1, c);
    S::wide_add(s, p2, c)
}

/// How a multi-cycle unit is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Implementation {
    /// One stage reused for every step: small, accepts a new operand every `steps` cycles.
    Iterative,
    /// One stage per step with registers between: accepts an operand every cycle.
    Pipelined,
}

impl Implementation {
    /// Both implementations.
    pub const ALL: [Implementation; 2] = [Implementation::Iterative, Implementation::Pipelined];

    /// `"iterative"` or `"pipelined"`.
    pub fn name(self) -> &'static str {
        match self {
            Implementation::Iterative => "iterative",
            Implementation::Pipelined => "pipelined",
        }
    }
}

impl fmt::Display for Implementation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Implementation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "iterative" => Ok(Implementation::Iterative),
            "pipelined" => Ok(Implementation::Pipelined),
            _ => Err(format!(
                "unknown implementation `{s}` (expected `iterative` or `pipelined`)"
            )),
        }
    }
}

/// Latency and initiation interval of a unit, in clock cycles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct UnitTiming {
    /// Cycles from operands in to result out.
    pub latency_cycles: u32,
    /// Cycles between successive operands accepted.
    pub initiation_interval_cycles: u32,
}

/// Register and control cycles around a digit recurrence (*assumed*, see the module docs).
pub const RECURRENCE_OVERHEAD_CYCLES: u32 = 4;
/// DSP48E latency with AREG/BREG, MREG and PREG (UG193).
pub const DSP48E_LATENCY_CYCLES: u32 = 3;
/// Extra cycles of a floating-point multiplier over its significand product (*assumed*).
pub const FLOAT_MULTIPLY_EXTRA_CYCLES: u32 = 3;

/// Floating-point adder latency (*assumed*: f32 11, f64 14 cycles).
fn float_add_latency_cycles(format: Format) -> u32 {
    match format {
        Format::F64 => 14,
        _ => 11,
    }
}

pub(crate) fn recurrence_timing(steps: u32, implementation: Implementation) -> UnitTiming {
    let latency_cycles = steps + RECURRENCE_OVERHEAD_CYCLES;
    let initiation_interval_cycles = match implementation {
        Implementation::Pipelined => 1,
        Implementation::Iterative => steps,
    };
    UnitTiming {
        latency_cycles,
        initiation_interval_cycles,
    }
}

/// Significand bits of a float format (`None` for fixed).
fn significand_bits(format: Format) -> Option<u32> {
    match format {
        Format::F64 => Some(53),
        Format::F32 => Some(24),
        Format::Fixed(_) => None,
    }
}

/// DSP48E slices (25 x 18 signed multipliers) for a signed `a_bits x b_bits` product.
///
/// ```
/// use modules::units::dsp48e_slices;
/// assert_eq!(dsp48e_slices(25, 18), 1);
/// assert_eq!(dsp48e_slices(32, 32), 4);
/// assert_eq!(dsp48e_slices(42, 35), 4);
/// assert_eq!(dsp48e_slices(64, 64), 12);
/// ```
pub fn dsp48e_slices(a_bits: u32, b_bits: u32) -> u32 {
    // Put the wider operand on the 25-bit port.
    let (a, b) = if a_bits >= b_bits {
        (a_bits, b_bits)
    } else {
        (b_bits, a_bits)
    };
    let pieces = |bits: u32, port: u32| 1 + bits.saturating_sub(port).div_ceil(port - 1);
    pieces(a, 25) * pieces(b, 18)
}

/// One `W x W` multiplier of a format (floats: the significand multiplier).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Multiplier {
    /// The format multiplied.
    pub format: Format,
}

impl Multiplier {
    /// The multiplier of `format`.
    pub fn new(format: Format) -> Multiplier {
        Multiplier { format }
    }

    /// Operand width at the DSP ports: `W` for fixed, the significand plus a sign bit for floats.
    pub fn operand_bits(&self) -> u32 {
        significand_bits(self.format).map_or(self.format.total_bits(), |s| s + 1)
    }

    /// Product width: `2W` for fixed (the full product, see [`crate::scalar`]).
    pub fn product_bits(&self) -> u32 {
        2 * self.operand_bits()
    }

    /// DSP48E slices for one product.
    pub fn dsp48e_slices(&self) -> u32 {
        dsp48e_slices(self.operand_bits(), self.operand_bits())
    }

    /// Always pipelined: latency 3 cycles plus one per further cascaded slice.
    pub fn timing(&self) -> UnitTiming {
        let extra = match self.format {
            Format::Fixed(_) => 0,
            _ => FLOAT_MULTIPLY_EXTRA_CYCLES,
        };
        UnitTiming {
            latency_cycles: DSP48E_LATENCY_CYCLES + self.dsp48e_slices() - 1 + extra,
            initiation_interval_cycles: 1,
        }
    }
}

/// The three-term dot-product unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DotProduct {
    /// The format.
    pub format: Format,
    /// Three multipliers (pipelined) or one reused (iterative).
    pub implementation: Implementation,
}

impl DotProduct {
    /// A dot-product unit.
    pub fn new(format: Format, implementation: Implementation) -> DotProduct {
        DotProduct {
            format,
            implementation,
        }
    }

    /// Multipliers (products computed in parallel).
    pub fn multipliers(&self) -> u32 {
        match self.implementation {
            Implementation::Pipelined => 3,
            Implementation::Iterative => 1,
        }
    }

    /// DSP48E slices: multipliers x slices per product.
    pub fn dsp48e_slices(&self) -> u32 {
        self.multipliers() * Multiplier::new(self.format).dsp48e_slices()
    }

    /// See the module docs.
    pub fn timing(&self) -> UnitTiming {
        let mul = Multiplier::new(self.format).timing().latency_cycles;
        let add = match self.format {
            Format::Fixed(_) => 1,
            f => float_add_latency_cycles(f),
        };
        match self.implementation {
            Implementation::Pipelined => UnitTiming {
                latency_cycles: mul + 2 * add,
                initiation_interval_cycles: 1,
            },
            // Products leave the multiplier on cycles mul, mul+1, mul+2; the accumulating
            // adder's loop makes the two additions sequential.
            Implementation::Iterative => UnitTiming {
                latency_cycles: mul + 1 + 2 * add,
                initiation_interval_cycles: 3,
            },
        }
    }
}

/// A radix-2 digit-recurrence unit: the divider ([`Divider`]) or the square root ([`Sqrt`]).
/// One result bit per step: `W` for fixed (the quotient of a `2W`-bit dividend, the root of a
/// `2W`-bit radicand), the significand for floats. No multipliers: subtractors and
/// multiplexers in the fabric.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Recurrence<K> {
    /// The format.
    pub format: Format,
    /// Iterative or pipelined.
    pub implementation: Implementation,
    kind: std::marker::PhantomData<K>,
}

/// The divider's recurrence (radix-2 non-restoring, DS530).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Quotient;

/// The square root's recurrence (digit by digit, DS249).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Root;

/// The divider unit (radix-2 digit recurrence).
pub type Divider = Recurrence<Quotient>;

/// The square-root unit (digit-by-digit recurrence).
pub type Sqrt = Recurrence<Root>;

impl<K> Recurrence<K> {
    /// A unit of `format` built as `implementation`.
    pub fn new(format: Format, implementation: Implementation) -> Recurrence<K> {
        Recurrence {
            format,
            implementation,
            kind: std::marker::PhantomData,
        }
    }

    /// Result bits produced, one per step.
    pub fn steps(&self) -> u32 {
        significand_bits(self.format).unwrap_or(self.format.total_bits())
    }

    /// No multipliers.
    pub fn multipliers(&self) -> u32 {
        0
    }

    /// See the module docs.
    pub fn timing(&self) -> UnitTiming {
        recurrence_timing(self.steps(), self.implementation)
    }
}

/// The timing of every unit of one format and implementation (what a timed pipeline needs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct UnitTimings {
    /// One `W x W` multiplier (always pipelined).
    pub multiplier: UnitTiming,
    /// The three-term dot product.
    pub dot_product: UnitTiming,
    /// The divider.
    pub divider: UnitTiming,
    /// The square root.
    pub sqrt: UnitTiming,
    /// DSP48E slices per `W x W` product.
    pub dsp48e_per_multiplier: u32,
}

impl UnitTimings {
    /// The units of `format` built as `implementation`.
    pub fn new(format: Format, implementation: Implementation) -> UnitTimings {
        UnitTimings {
            multiplier: Multiplier::new(format).timing(),
            dot_product: DotProduct::new(format, implementation).timing(),
            divider: Divider::new(format, implementation).timing(),
            sqrt: Sqrt::new(format, implementation).timing(),
            dsp48e_per_multiplier: Multiplier::new(format).dsp48e_slices(),
        }
    }
}

/// `W x W` products in each path of the intersect test, fully parallel (no sharing): the
/// accelerator's multiplier budget starts from these.
///
/// | path | products |
/// |---|---|
/// | sphere, textbook | `m·D` 3, `m·m` 3, `r²` 1, `b²` 1, point 3: 11 |
/// | sphere, robust | `m·D` 3, `b·D` 3, `v·v` 3, `r²` 1, `m·m` 3, point 3: 16 |
/// | plane | `N·D` 3, `N·O` 3, point 3: 9 |
/// | triangle, textbook | `N·D` 3, `N·O` 3, point 3, edge tests 6: 15 |
/// | triangle, robust | shear 2, sheared vertices 6, edge functions 6, `Sz·A.kz` 3, `T` 3, point 3: 23 |
pub fn intersect_products(
    tag: crate::geom::ShapeTag,
    algorithm: crate::algorithm::Algorithm,
) -> u32 {
    use crate::geom::ShapeTag;
    match (tag, algorithm) {
        (ShapeTag::Plane, _) => 9,
        (ShapeTag::Triangle, crate::algorithm::Algorithm::Textbook) => 15,
        (ShapeTag::Triangle, crate::algorithm::Algorithm::Robust) => 23,
        (ShapeTag::Sphere, crate::algorithm::Algorithm::Textbook) => 11,
        (ShapeTag::Sphere, crate::algorithm::Algorithm::Robust) => 16,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_exhaustive_division_and_root() {
        for n in 0u128..2048 {
            for d in 1u64..64 {
                let r = restoring_divide(n, d).unwrap();
                assert_eq!((r.quotient, r.remainder), (n / d as u128, n % d as u128));
                assert_eq!(nonrestoring_divide(n, d), Some(r));
            }
            let s = digit_sqrt(n);
            assert_eq!(s.root, n.isqrt());
            assert_eq!(s.remainder, n - s.root * s.root);
        }
        assert_eq!(nonrestoring_divide(5, 0), None);
    }

    #[test]
    fn extremes() {
        let r = restoring_divide(u128::MAX, u64::MAX).unwrap();
        assert_eq!(r.quotient, u128::MAX / u64::MAX as u128);
        assert_eq!(nonrestoring_divide(u128::MAX, u64::MAX), Some(r));
        assert_eq!(digit_sqrt(u128::MAX).root, u128::MAX.isqrt());
        assert_eq!(
            digit_sqrt(0),
            SquareRoot {
                root: 0,
                remainder: 0
            }
        );
    }
}
