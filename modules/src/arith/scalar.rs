//! The [`Scalar`] trait: one datapath number format, with every operation checked.
//!
//! Implemented for `f64`, `f32` and the `fixed` crate's `FixedI32<UF>` / `FixedI64<UF>` of
//! [`FixedFormat::ALL`](crate::format::FixedFormat::ALL). The intersection code is generic over
//! it and monomorphised once per format.
//!
//! # Fixed point: widths, rounding, exceptions
//! - Host conversion ([`Scalar::from_host`]): round to nearest, ties to even (the `fixed`
//!   crate's `checked_from_num`). Out of range: counted in `overflows`, saturated. NaN: counted
//!   in `invalid`, becomes 0. Values below `2^-(F+1)` round to 0 without a count (underflow).
//! - Adders and subtractors are `W` bits; a result out of range is counted and saturated.
//! - Products are exact: a `W x W` multiplier gives a `2W`-bit product with `2F` fractional
//!   bits (the DSP48E cascade's full product). The wide accumulator ([`Scalar::Wide`], an
//!   `i128` with `2F` fractional bits) sums products exactly; a sum beyond `i128` (possible only
//!   for 64-bit formats, when the result could not fit anyway) is counted and saturated.
//! - [`Scalar::narrow`] truncates the accumulator to `W` bits: drop `F` low bits (round toward
//!   −∞, an arithmetic shift), then range-check (counted, saturated).
//! - Division (`2W`-bit dividend with `2F` fractional bits over a `W`-bit divisor) works on
//!   the magnitudes and truncates toward zero; a quotient out of range is counted and
//!   saturated; `x/0` counts `div_by_zero` and gives ±max (the dividend's sign); `0/0` counts
//!   `invalid` and gives 0.
//! - Square root takes a `2W`-bit radicand with `2F` fractional bits (an accumulator value, or
//!   a `W`-bit value shifted left by `F`) and gives the floor of the exact root with `F`
//!   fractional bits; a negative radicand counts `invalid` and gives 0; a root above the
//!   format's maximum is counted and saturated.
//! - Both are bit-true to the hardware algorithms of [`crate::units`]: radix-2 restoring (and
//!   non-restoring) division produces exactly `floor(n / d)`, and the digit-by-digit square
//!   root exactly `floor(√x)`, on the raw bits. The datapath computes these with native
//!   integer division and `isqrt` (faster than stepping the recurrences bit by bit; see the
//!   `datapath_throughput` example); the tests `unsigned_division_is_integer_division`,
//!   `digit_sqrt_is_integer_sqrt` and `fixed_units_are_bit_true` check the recurrences, the
//!   datapath's results and exact big-integer arithmetic against each other.
//!
//! # Floating point
//! Every operation is one IEEE 754 operation in the format, round to nearest even; there is no
//! wider accumulator (`Wide = Self`) and no fused multiply-add. A finite operation with an
//! infinite result counts `overflows`, `x/0` counts `div_by_zero`, a NaN result from non-NaN
//! operands (and `sqrt` of a negative) counts `invalid`; the IEEE result (±inf, NaN) is returned.
//! Host conversion to `f32` rounds to nearest even (`as f32`).

use fixed::types::extra::{U12, U16, U20, U24, U28, U32, U36, U40, U44, U48, U8};
use fixed::{FixedI32, FixedI64};

use crate::arith::counters::Counters;
use crate::arith::format::{FixedFormat, FixedKind, Format};
use crate::arith::mutation::{self, ArithMutation};

/// A datapath number format. All operations count their exceptions in `c`.
pub trait Scalar: Copy + PartialOrd + std::fmt::Debug + Send + Sync + 'static {
    /// The wide accumulator that holds exact products (floats: `Self`).
    type Wide: Copy + std::fmt::Debug;
    /// The format this type implements.
    const FORMAT: Format;
    /// 0.
    const ZERO: Self;
    /// Largest finite value.
    const MAX: Self;

    /// From the host's `f64`, rounding to nearest (ties to even).
    fn from_host(x: f64, c: &mut Counters) -> Self;
    /// To the host's `f64` (exact for every format except `f64` itself, which is the identity).
    fn to_host(self) -> f64;
    /// The raw bit pattern, zero- or sign-extended to 64 bits (for [`DpRay`](crate::datapath::DpRay) storage).
    fn to_word(self) -> u64;
    /// Inverse of [`Scalar::to_word`].
    fn from_word(w: u64) -> Self;

    /// `self + o`.
    fn add(self, o: Self, c: &mut Counters) -> Self;
    /// `self − o`.
    fn sub(self, o: Self, c: &mut Counters) -> Self;
    /// `−self`.
    fn neg(self, c: &mut Counters) -> Self;
    /// `self < 0`.
    fn is_negative(self) -> bool;
    /// `self > 0`.
    fn is_positive(self) -> bool;

    /// `self` in the accumulator's scale.
    fn widen(self) -> Self::Wide;
    /// The full product `self · o`.
    fn mul_wide(self, o: Self, c: &mut Counters) -> Self::Wide;
    /// Accumulator `a + b`.
    fn wide_add(a: Self::Wide, b: Self::Wide, c: &mut Counters) -> Self::Wide;
    /// Accumulator `a − b`.
    fn wide_sub(a: Self::Wide, b: Self::Wide, c: &mut Counters) -> Self::Wide;
    /// Accumulator `< 0`.
    fn wide_is_negative(a: Self::Wide) -> bool;
    /// Accumulator `> 0`.
    fn wide_is_positive(a: Self::Wide) -> bool;
    /// Truncate the accumulator to the format.
    fn narrow(a: Self::Wide, c: &mut Counters) -> Self;
    /// `n / d` with a wide dividend.
    fn div_wide(n: Self::Wide, d: Self, c: &mut Counters) -> Self;
    /// `√a` of an accumulator value (the square-root unit's `2W`-bit radicand).
    fn sqrt_wide(a: Self::Wide, c: &mut Counters) -> Self;
    /// Accumulator `a < b` (a comparator on the accumulators; no subtraction, so nothing to
    /// count).
    fn wide_lt(a: Self::Wide, b: Self::Wide) -> bool;
    /// `a·b − c·d` again when [`Scalar::sub_products`] gave exactly 0: the watertight
    /// triangle test's fallback for an edge function on the edge (Woop, Benthin and Wald,
    /// JCGT 2013). Fixed point: the accumulator is exact already, so the same value. `f32`:
    /// the products and the difference in `f64` (exact products, one rounding), rounded back
    /// to `f32` (a sign kept, a magnitude below `f32`'s range a signed zero). `f64`:
    /// `(ab − cd) + (err(ab) − err(cd))` with the products' rounding errors by fused
    /// multiply-add (where `ab` and `cd` rounded equal, the exact difference of the errors,
    /// rounded once). The test recomputes all three edge functions when one is 0, as the
    /// paper does. Either way a zero's sign becomes that of the exact value, and swapping
    /// `(a, b)` with `(c, d)` negates the result exactly.
    #[inline]
    fn sub_products_refined(a: Self, b: Self, c: Self, d: Self, k: &mut Counters) -> Self::Wide {
        Self::sub_products(a, b, c, d, k)
    }

    /// `self · o`, truncated to the format.
    #[inline]
    fn mul(self, o: Self, c: &mut Counters) -> Self {
        Self::narrow(self.mul_wide(o, c), c)
    }
    /// `self / o`.
    #[inline]
    fn div(self, o: Self, c: &mut Counters) -> Self {
        Self::div_wide(self.widen(), o, c)
    }
    /// `√self` (the radicand widened, low bits zero).
    #[inline]
    fn sqrt(self, c: &mut Counters) -> Self {
        Self::sqrt_wide(self.widen(), c)
    }
    /// `a·b − c·d` in the accumulator (two multipliers and a subtractor: a 2x2 determinant).
    #[inline]
    fn sub_products(a: Self, b: Self, c: Self, d: Self, k: &mut Counters) -> Self::Wide {
        Self::wide_sub(a.mul_wide(b, k), c.mul_wide(d, k), k)
    }
    /// `|self|`.
    #[inline]
    fn abs(self, c: &mut Counters) -> Self {
        if self.is_negative() {
            self.neg(c)
        } else {
            self
        }
    }
}

macro_rules! float_scalar {
    ($t:ty, $fmt:expr, $from:expr, $to_word:expr, $from_word:expr, $refine:expr) => {
        impl Scalar for $t {
            type Wide = $t;
            const FORMAT: Format = $fmt;
            const ZERO: Self = 0.0;
            const MAX: Self = <$t>::MAX;

            #[inline]
            fn from_host(x: f64, c: &mut Counters) -> Self {
                if x.is_nan() {
                    c.invalid += 1;
                }
                let y: $t = $from(x);
                if x.is_finite() && y.is_infinite() {
                    c.overflows += 1;
                }
                y
            }
            #[inline]
            fn to_host(self) -> f64 {
                self as f64
            }
            #[inline]
            fn to_word(self) -> u64 {
                $to_word(self)
            }
            #[inline]
            fn from_word(w: u64) -> Self {
                $from_word(w)
            }
            #[inline]
            fn add(self, o: Self, c: &mut Counters) -> Self {
                check_float(self, o, self + o, c)
            }
            #[inline]
            fn sub(self, o: Self, c: &mut Counters) -> Self {
                check_float(self, o, self - o, c)
            }
            #[inline]
            fn neg(self, _c: &mut Counters) -> Self {
                -self
            }
            #[inline]
            fn is_negative(self) -> bool {
                self < 0.0
            }
            #[inline]
            fn is_positive(self) -> bool {
                self > 0.0
            }
            #[inline]
            fn widen(self) -> Self {
                self
            }
            #[inline]
            fn mul_wide(self, o: Self, c: &mut Counters) -> Self {
                check_float(self, o, self * o, c)
            }
            #[inline]
            fn wide_add(a: Self, b: Self, c: &mut Counters) -> Self {
                a.add(b, c)
            }
            #[inline]
            fn wide_sub(a: Self, b: Self, c: &mut Counters) -> Self {
                a.sub(b, c)
            }
            #[inline]
            fn wide_is_negative(a: Self) -> bool {
                a < 0.0
            }
            #[inline]
            fn wide_is_positive(a: Self) -> bool {
                a > 0.0
            }
            #[inline]
            fn narrow(a: Self, _c: &mut Counters) -> Self {
                a
            }
            #[inline]
            fn div_wide(n: Self, d: Self, c: &mut Counters) -> Self {
                if d == 0.0 {
                    if n == 0.0 || n.is_nan() {
                        c.invalid += 1;
                    } else {
                        c.div_by_zero += 1;
                    }
                    return n / d;
                }
                check_float(n, d, n / d, c)
            }
            #[inline]
            fn sqrt_wide(a: Self, c: &mut Counters) -> Self {
                let r = a.sqrt();
                if r.is_nan() && !a.is_nan() {
                    c.invalid += 1;
                }
                if mutation::active() == Some(ArithMutation::SqrtRoundsUp)
                    && r.is_finite()
                    && r.mul_add(r, -a) != 0.0
                {
                    // r > 0 (an inexact root): one more in the bits is the next value up.
                    return <$t>::from_bits(r.to_bits() + 1);
                }
                r
            }
            #[inline]
            fn wide_lt(a: Self, b: Self) -> bool {
                a < b
            }
            #[inline]
            fn sub_products_refined(a: Self, b: Self, c: Self, d: Self, _k: &mut Counters) -> Self {
                $refine(a, b, c, d)
            }
        }
    };
}

/// `f32`'s fallback: exact products in `f64`, one rounding, back to `f32`.
#[inline]
fn refine_f32(a: f32, b: f32, c: f32, d: f32) -> f32 {
    (f64::from(a) * f64::from(b) - f64::from(c) * f64::from(d)) as f32
}

/// `f64`'s fallback: `ab` and `cd` rounded equal (the difference was 0), so the exact
/// difference is the difference of their rounding errors, each exact by fused multiply-add.
#[inline]
fn refine_f64(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let (ab, cd) = (a * b, c * d);
    let (eab, ecd) = (a.mul_add(b, -ab), c.mul_add(d, -cd));
    (ab - cd) + (eab - ecd)
}

#[inline]
fn check_float<T: Into<f64> + Copy>(a: T, b: T, r: T, c: &mut Counters) -> T {
    let (a, b, rr) = (a.into(), b.into(), r.into());
    if rr.is_infinite() && a.is_finite() && b.is_finite() {
        c.overflows += 1;
    } else if rr.is_nan() && !a.is_nan() && !b.is_nan() {
        c.invalid += 1;
    }
    r
}

float_scalar!(
    f64,
    Format::F64,
    |x: f64| x,
    f64::to_bits,
    f64::from_bits,
    refine_f64
);
float_scalar!(
    f32,
    Format::F32,
    |x: f64| x as f32,
    |x: f32| x.to_bits() as u64,
    |w: u64| f32::from_bits(w as u32),
    refine_f32
);

/// Saturate an `i128` raw value into `W` bits, counting an overflow if needed.
#[inline]
fn clamp_raw(v: i128, min: i128, max: i128, c: &mut Counters) -> i128 {
    if v > max {
        c.overflows += 1;
        max
    } else if v < min {
        c.overflows += 1;
        min
    } else {
        v
    }
}

macro_rules! fixed_scalar {
    ($t:ty, $raw:ty, $kind:ident) => {
        impl Scalar for $t {
            type Wide = i128;
            const FORMAT: Format = Format::Fixed(FixedFormat {
                kind: FixedKind::$kind,
            });
            const ZERO: Self = <$t>::ZERO;
            const MAX: Self = <$t>::MAX;

            #[inline]
            fn from_host(x: f64, c: &mut Counters) -> Self {
                if x.is_nan() {
                    c.invalid += 1;
                    return <$t>::ZERO;
                }
                match <$t>::checked_from_num(x) {
                    Some(v) => v,
                    None => {
                        c.overflows += 1;
                        <$t>::saturating_from_num(x)
                    }
                }
            }
            #[inline]
            fn to_host(self) -> f64 {
                self.to_num::<f64>()
            }
            #[inline]
            fn to_word(self) -> u64 {
                self.to_bits() as i64 as u64
            }
            #[inline]
            fn from_word(w: u64) -> Self {
                <$t>::from_bits(w as i64 as $raw)
            }
            #[inline]
            fn add(self, o: Self, c: &mut Counters) -> Self {
                self.checked_add(o).unwrap_or_else(|| {
                    c.overflows += 1;
                    self.saturating_add(o)
                })
            }
            #[inline]
            fn sub(self, o: Self, c: &mut Counters) -> Self {
                self.checked_sub(o).unwrap_or_else(|| {
                    c.overflows += 1;
                    self.saturating_sub(o)
                })
            }
            #[inline]
            fn neg(self, c: &mut Counters) -> Self {
                self.checked_neg().unwrap_or_else(|| {
                    c.overflows += 1;
                    <$t>::MAX
                })
            }
            #[inline]
            fn is_negative(self) -> bool {
                self.to_bits() < 0
            }
            #[inline]
            fn is_positive(self) -> bool {
                self.to_bits() > 0
            }
            #[inline]
            fn widen(self) -> i128 {
                (self.to_bits() as i128) << <$t>::FRAC_NBITS
            }
            #[inline]
            fn mul_wide(self, o: Self, _c: &mut Counters) -> i128 {
                // W x W -> 2W bits: cannot overflow an i128 for W <= 64.
                (self.to_bits() as i128) * (o.to_bits() as i128)
            }
            #[inline]
            fn wide_add(a: i128, b: i128, c: &mut Counters) -> i128 {
                a.checked_add(b).unwrap_or_else(|| {
                    c.overflows += 1;
                    a.saturating_add(b)
                })
            }
            #[inline]
            fn wide_sub(a: i128, b: i128, c: &mut Counters) -> i128 {
                a.checked_sub(b).unwrap_or_else(|| {
                    c.overflows += 1;
                    a.saturating_sub(b)
                })
            }
            #[inline]
            fn wide_is_negative(a: i128) -> bool {
                a < 0
            }
            #[inline]
            fn wide_is_positive(a: i128) -> bool {
                a > 0
            }
            #[inline]
            fn narrow(a: i128, c: &mut Counters) -> Self {
                let v = clamp_raw(
                    a >> <$t>::FRAC_NBITS,
                    <$raw>::MIN as i128,
                    <$raw>::MAX as i128,
                    c,
                );
                <$t>::from_bits(v as $raw)
            }
            #[inline]
            fn div_wide(n: i128, d: Self, c: &mut Counters) -> Self {
                let d = d.to_bits() as i128;
                if d == 0 {
                    if n == 0 {
                        c.invalid += 1;
                        return <$t>::ZERO;
                    }
                    c.div_by_zero += 1;
                    return if n < 0 { <$t>::MIN } else { <$t>::MAX };
                }
                let neg = (n < 0) != (d < 0);
                // |d| <= 2^63 fits the divisor register; d != 0 was handled above.
                let q = n.unsigned_abs() / d.unsigned_abs();
                let mag = i128::try_from(q).unwrap_or(i128::MAX);
                let v = if neg { -mag } else { mag };
                <$t>::from_bits(clamp_raw(v, <$raw>::MIN as i128, <$raw>::MAX as i128, c) as $raw)
            }
            #[inline]
            fn wide_lt(a: i128, b: i128) -> bool {
                a < b
            }
            #[inline]
            fn sqrt_wide(a: i128, c: &mut Counters) -> Self {
                if a < 0 {
                    c.invalid += 1;
                    return <$t>::ZERO;
                }
                // The radicand has 2F fractional bits, so the root has F: no shift needed.
                let mut root = (a as u128).isqrt() as i128;
                if mutation::active() == Some(ArithMutation::SqrtRoundsUp) && root * root != a {
                    root += 1;
                }
                <$t>::from_bits(clamp_raw(root, 0, <$raw>::MAX as i128, c) as $raw)
            }
        }
    };
}

fixed_scalar!(FixedI32<U8>, i32, Q24_8);
fixed_scalar!(FixedI32<U12>, i32, Q20_12);
fixed_scalar!(FixedI32<U16>, i32, Q16_16);
fixed_scalar!(FixedI32<U20>, i32, Q12_20);
fixed_scalar!(FixedI32<U24>, i32, Q8_24);
fixed_scalar!(FixedI64<U16>, i64, Q48_16);
fixed_scalar!(FixedI64<U20>, i64, Q44_20);
fixed_scalar!(FixedI64<U24>, i64, Q40_24);
fixed_scalar!(FixedI64<U28>, i64, Q36_28);
fixed_scalar!(FixedI64<U32>, i64, Q32_32);
fixed_scalar!(FixedI64<U36>, i64, Q28_36);
fixed_scalar!(FixedI64<U40>, i64, Q24_40);
fixed_scalar!(FixedI64<U44>, i64, Q20_44);
fixed_scalar!(FixedI64<U48>, i64, Q16_48);

/// Run `$body` with the type alias `$S` bound to the [`Scalar`] type of format `$format`
/// (one `match` per call; the body is monomorphised per format).
macro_rules! with_scalar {
    ($format:expr, $S:ident => $body:expr) => {{
        use fixed::types::extra as e;
        use $crate::arith::format::{FixedKind as K, Format as F};
        match $format {
            F::F64 => {
                type $S = f64;
                $body
            }
            F::F32 => {
                type $S = f32;
                $body
            }
            F::Fixed(ff) => match ff.kind {
                K::Q24_8 => {
                    type $S = fixed::FixedI32<e::U8>;
                    $body
                }
                K::Q20_12 => {
                    type $S = fixed::FixedI32<e::U12>;
                    $body
                }
                K::Q16_16 => {
                    type $S = fixed::FixedI32<e::U16>;
                    $body
                }
                K::Q12_20 => {
                    type $S = fixed::FixedI32<e::U20>;
                    $body
                }
                K::Q8_24 => {
                    type $S = fixed::FixedI32<e::U24>;
                    $body
                }
                K::Q48_16 => {
                    type $S = fixed::FixedI64<e::U16>;
                    $body
                }
                K::Q44_20 => {
                    type $S = fixed::FixedI64<e::U20>;
                    $body
                }
                K::Q40_24 => {
                    type $S = fixed::FixedI64<e::U24>;
                    $body
                }
                K::Q36_28 => {
                    type $S = fixed::FixedI64<e::U28>;
                    $body
                }
                K::Q32_32 => {
                    type $S = fixed::FixedI64<e::U32>;
                    $body
                }
                K::Q28_36 => {
                    type $S = fixed::FixedI64<e::U36>;
                    $body
                }
                K::Q24_40 => {
                    type $S = fixed::FixedI64<e::U40>;
                    $body
                }
                K::Q20_44 => {
                    type $S = fixed::FixedI64<e::U44>;
                    $body
                }
                K::Q16_48 => {
                    type $S = fixed::FixedI64<e::U48>;
                    $body
                }
            },
        }
    }};
}
pub(crate) use with_scalar;

/// Code generic over [`Scalar`], run in a format chosen at run time: [`dispatch`] matches on
/// the format once and calls [`ScalarVisitor::visit`] monomorphised for its type.
pub trait ScalarVisitor {
    /// What the visit returns.
    type Output;
    /// Run with `S` the format's scalar type.
    fn visit<S: Scalar>(self) -> Self::Output;
}

/// Run `visitor` with the [`Scalar`] type of `format`.
///
/// ```
/// use modules::format::Format;
/// use modules::scalar::{dispatch, Scalar, ScalarVisitor};
///
/// struct Ulp;
/// impl ScalarVisitor for Ulp {
///     type Output = u64;
///     fn visit<S: Scalar>(self) -> u64 {
///         S::MAX.to_word()
///     }
/// }
/// assert_eq!(dispatch("q16.16".parse::<Format>().unwrap(), Ulp), i32::MAX as u64);
/// ```
pub fn dispatch<V: ScalarVisitor>(format: Format, visitor: V) -> V::Output {
    with_scalar!(format, S => visitor.visit::<S>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatch_matches_format() {
        for f in Format::all() {
            assert_eq!(with_scalar!(f, S => S::FORMAT), f);
        }
    }

    #[test]
    fn fixed_checked_ops_count_and_saturate() {
        type Q = FixedI32<U16>;
        let mut c = Counters::default();
        let big = Q::from_host(30000.0, &mut c);
        assert_eq!(c, Counters::default());
        assert_eq!(big.add(big, &mut c), Q::MAX);
        assert_eq!(c.overflows, 1);
        assert_eq!(Q::from_host(1e9, &mut c), Q::MAX);
        assert_eq!(Q::from_host(f64::NAN, &mut c), Q::ZERO);
        assert_eq!((c.overflows, c.invalid), (2, 1));
        assert_eq!(big.mul(big, &mut c), Q::MAX);
        assert_eq!(c.overflows, 3);
        assert_eq!(big.div(Q::ZERO, &mut c), Q::MAX);
        assert_eq!(Q::ZERO.div(Q::ZERO, &mut c), Q::ZERO);
        assert_eq!(Scalar::sqrt(Q::from_host(-4.0, &mut c), &mut c), Q::ZERO);
        assert_eq!(
            c,
            Counters {
                overflows: 3,
                div_by_zero: 1,
                invalid: 3
            }
        );
        assert_eq!(Q::MIN.neg(&mut c), Q::MAX);
        assert_eq!(c.overflows, 4);
    }

    #[test]
    fn fixed_rounding_is_stated() {
        type Q = FixedI32<U8>;
        let mut c = Counters::default();
        // Host conversion: nearest, ties to even (1/512 is half an ulp).
        assert_eq!(Q::from_host(1.0 / 512.0, &mut c).to_bits(), 0);
        assert_eq!(Q::from_host(3.0 / 512.0, &mut c).to_bits(), 2);
        assert_eq!(Q::from_host(0.7 / 256.0, &mut c).to_bits(), 1);
        // Products truncate toward −∞.
        let ulp = Q::from_bits(1);
        let half = Q::from_host(0.5, &mut c);
        assert_eq!(ulp.mul(half, &mut c).to_bits(), 0);
        assert_eq!(ulp.neg(&mut c).mul(half, &mut c).to_bits(), -1);
        // Division truncates toward zero: (-1 ulp) / 2 = 0.
        let two = Q::from_host(2.0, &mut c);
        assert_eq!(ulp.neg(&mut c).div(two, &mut c).to_bits(), 0);
        // sqrt(2) = 1.4142 -> floor(1.4142 · 256) = 362.
        assert_eq!(Scalar::sqrt(two, &mut c).to_bits(), 362);
        assert_eq!(c, Counters::default());
    }

    #[test]
    fn float_exceptions_counted() {
        let mut c = Counters::default();
        assert!(f32::from_host(1e300, &mut c).is_infinite());
        assert_eq!(c.overflows, 1);
        assert_eq!(1.0f32.div(0.0, &mut c), f32::INFINITY);
        assert!(Scalar::sqrt(-1.0f64, &mut c).is_nan());
        assert!(0.0f64.div(0.0, &mut c).is_nan());
        assert_eq!(
            c,
            Counters {
                overflows: 1,
                div_by_zero: 1,
                invalid: 2
            }
        );
        assert_eq!(f32::MAX.mul(2.0, &mut c), f32::INFINITY);
        assert_eq!(c.overflows, 2);
    }
}
