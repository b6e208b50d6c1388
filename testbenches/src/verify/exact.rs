//! The exact reference: the intersect test computed a second way, beside the datapath's own
//! arithmetic. Every operation of the test (the same steps: `modules::datapath::sphere_t`,
//! `plane_t`, `triangle_t` (textbook and watertight, from the host's `f64` setup as the
//! ShapeLoader loads it), `point_at`, generic over the format) runs on [`Exact<S>`], a [`Scalar`] whose
//! operations compute the exact result in rational or big-integer arithmetic and round it by
//! the format's own rule, without calling the format's implementation:
//!
//! - fixed `qI.F`: host values to nearest, ties to even; sums and products exact (saturated
//!   and counted beyond the range, as the hardware's adders); the accumulator narrowed by
//!   the floor of `x / 2^F`; quotients truncated toward zero; square roots the floor of the
//!   exact root;
//! - `f32`, `f64`: each operation's exact rational result rounded to nearest, ties to even,
//!   with IEEE 754's signed zeros, infinities and NaNs; the watertight triangle test's
//!   refined edge function as the format specifies it (`f32`: the exact difference rounded
//!   to `f64`, then to `f32`; `f64`: the products' rounding errors, each step rounded).
//!
//! A bug in the shared arithmetic (a mutant of [`modules::arith::mutation`]) changes the
//! timed model and the untimed golden model alike, so the scoreboard cannot see it; this
//! reference does not use that arithmetic and reports an `exact reference mismatch`.
//!
//! ```
//! use glam::DVec3;
//! use modules::datapath::Datapath;
//! use modules::geom::{Ray, Shape};
//! use modules::Algorithm;
//! use testbenches::verify::exact::ExactReference;
//!
//! let scene = [Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 }];
//! let dp = Datapath::new("q16.16".parse().unwrap(), Algorithm::Textbook);
//! let exact = ExactReference::new(&dp, &scene);
//! let ray = Ray::new(DVec3::new(0.3, 0.1, 0.0), DVec3::new(0.01, 0.02, 1.0));
//! let mut c = modules::datapath::Counters::default();
//! let dut = dp.test(&ray, &scene[0], &mut c);
//! assert_eq!(exact.test(&ray, &scene[0]).map(|h| h.t.to_bits()), dut.map(|h| h.t.to_bits()));
//! ```

use std::cmp::Ordering;
use std::marker::PhantomData;

use glam::DVec3;
use modules::accel::BestHit;
use modules::datapath::bounds::round_to_format;
use modules::datapath::{
    plane_t, point_at, sphere_t, triangle_t, Bounds, Counters, Datapath, TriangleRegs,
    TriangleSetup,
};
use modules::format::Format;
use modules::geom::{Hit, Ray, Shape, ShapeTag};
use modules::scalar::{dispatch, Scalar, ScalarVisitor};
use modules::Algorithm;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive, Zero};

/// A value of format `S::FORMAT`, with every operation computed exactly and rounded by the
/// format's rule (fixed: its raw integer; floats: the value's `f64` bits).
pub struct Exact<S> {
    w: u64,
    _s: PhantomData<S>,
}

/// [`Exact`]'s accumulator (fixed: the raw `2F`-bit integer; floats: the value's `f64` bits).
pub struct ExactWide<S> {
    w: i128,
    _s: PhantomData<S>,
}

impl<S> Clone for Exact<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for Exact<S> {}
impl<S> Clone for ExactWide<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for ExactWide<S> {}

impl<S: Scalar> std::fmt::Debug for Exact<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}({})", S::FORMAT, self.to_host())
    }
}
impl<S: Scalar> std::fmt::Debug for ExactWide<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} wide {}", S::FORMAT, self.w)
    }
}

/// Significand bits, least and greatest normal exponents of a float format.
fn float_params(f: Format) -> (u32, i64, i64) {
    match f {
        Format::F32 => (24, -126, 127),
        _ => (53, -1022, 1023),
    }
}

fn pow2(k: i64) -> BigInt {
    BigInt::from(1) << (k as usize)
}

/// `2^k` as an `f64` (`-1022 <= k <= 1023`).
fn pow2_f64(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// `m · 2^q` exactly (the value is representable).
fn scale(m: f64, q: i64) -> f64 {
    if q < -1022 {
        m * pow2_f64(q + 600) * pow2_f64(-600)
    } else if q > 1023 {
        m * pow2_f64(q - 600) * pow2_f64(600)
    } else {
        m * pow2_f64(q)
    }
}

/// `x` rounded to nearest, ties to even, in the float format of `p` significand bits and
/// normal exponents `emin..=emax` (±inf beyond); `neg` gives an exact zero's sign.
fn round_float(x: &BigRational, neg: bool, (p, emin, emax): (u32, i64, i64)) -> f64 {
    if x.is_zero() {
        return if neg { -0.0 } else { 0.0 };
    }
    let negative = x.is_negative();
    let n = x.numer().abs();
    let d = x.denom().abs();
    let mut e = n.bits() as i64 - d.bits() as i64;
    let below = if e >= 0 {
        n < (&d << (e as usize))
    } else {
        (&n << ((-e) as usize)) < d
    };
    if below {
        e -= 1;
    }
    let sign = if negative { -1.0 } else { 1.0 };
    if e > emax {
        return sign * f64::INFINITY;
    }
    let q = e.max(emin) - i64::from(p - 1);
    let (num, den) = if q < 0 {
        (n << ((-q) as usize), d)
    } else {
        (n, d << (q as usize))
    };
    let mut m = &num / &den;
    let twice: BigInt = (&num % &den) * 2u32;
    match twice.cmp(&den) {
        Ordering::Greater => m += 1,
        Ordering::Equal if (&m % 2u32) == BigInt::from(1) => m += 1,
        _ => {}
    }
    if m.bits() as i64 + q > emax + 1 {
        return sign * f64::INFINITY;
    }
    let m = m.to_u64().unwrap_or(u64::MAX) as f64;
    sign * scale(m, q)
}

/// The exact rational of a finite `f64`.
fn rat(x: f64) -> BigRational {
    BigRational::from_float(x).unwrap_or_default()
}

impl<S: Scalar> Exact<S> {
    fn of(w: u64) -> Self {
        Exact { w, _s: PhantomData }
    }
    fn fixed() -> Option<(u32, u32)> {
        match S::FORMAT {
            Format::Fixed(ff) => Some((ff.total_bits(), ff.frac_bits())),
            _ => None,
        }
    }
    fn raw(self) -> i64 {
        self.w as i64
    }
    fn float(self) -> f64 {
        f64::from_bits(self.w)
    }
    fn raw_range() -> (i128, i128) {
        let (w, _) = Self::fixed().unwrap_or((64, 0));
        (-(1i128 << (w - 1)), (1i128 << (w - 1)) - 1)
    }
    /// A fixed raw value, saturated (and counted) into the format.
    fn saturate(v: i128, c: &mut Counters) -> Self {
        let (lo, hi) = Self::raw_range();
        let v = if v > hi {
            c.overflows += 1;
            hi
        } else if v < lo {
            c.overflows += 1;
            lo
        } else {
            v
        };
        Self::of(v as i64 as u64)
    }
    /// A float result: `x` rounded, counted as the format counts (an infinite result of
    /// finite operands an overflow).
    fn float_of(x: &BigRational, neg_zero: bool, c: &mut Counters) -> Self {
        let r = round_float(x, neg_zero, float_params(S::FORMAT));
        if r.is_infinite() {
            c.overflows += 1;
        }
        Self::of(r.to_bits())
    }
    /// A float operation on special operands (an infinity or NaN): IEEE's result, computed
    /// in `f64` (exact for these) and rounded into the format; counted as the format does.
    fn special(a: f64, b: f64, r: f64, c: &mut Counters) -> Self {
        if r.is_nan() && !a.is_nan() && !b.is_nan() {
            c.invalid += 1;
        }
        let r = if S::FORMAT == Format::F32 {
            f64::from(r as f32)
        } else {
            r
        };
        Self::of(r.to_bits())
    }
    /// A float binary operation: exact `op` on the values, rounded; `zero_neg` the sign of
    /// an exact zero result.
    fn float_op(
        a: f64,
        b: f64,
        native: fn(f64, f64) -> f64,
        exact: fn(&BigRational, &BigRational) -> BigRational,
        zero_neg: bool,
        c: &mut Counters,
    ) -> Self {
        if !a.is_finite() || !b.is_finite() {
            return Self::special(a, b, native(a, b), c);
        }
        Self::float_of(&exact(&rat(a), &rat(b)), zero_neg, c)
    }
}

impl<S: Scalar> ExactWide<S> {
    fn of(w: i128) -> Self {
        ExactWide { w, _s: PhantomData }
    }
    fn float(self) -> f64 {
        f64::from_bits(self.w as u64)
    }
    fn from_float(x: Exact<S>) -> Self {
        Self::of(i128::from(x.w))
    }
    fn to_float(self) -> Exact<S> {
        Exact::of(self.w as u64)
    }
}

impl<S: Scalar> PartialEq for Exact<S> {
    fn eq(&self, o: &Self) -> bool {
        self.partial_cmp(o) == Some(Ordering::Equal)
    }
}

impl<S: Scalar> PartialOrd for Exact<S> {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        match Self::fixed() {
            Some(_) => Some(self.raw().cmp(&o.raw())),
            None => self.float().partial_cmp(&o.float()),
        }
    }
}

impl<S: Scalar> Scalar for Exact<S> {
    type Wide = ExactWide<S>;
    const FORMAT: Format = S::FORMAT;
    const ZERO: Self = Exact {
        w: 0,
        _s: PhantomData,
    };
    const MAX: Self = Exact {
        w: max_word(S::FORMAT),
        _s: PhantomData,
    };

    fn from_host(x: f64, c: &mut Counters) -> Self {
        if x.is_nan() {
            c.invalid += 1;
            return match Self::fixed() {
                Some(_) => Self::ZERO,
                None => Self::of(f64::NAN.to_bits()),
            };
        }
        match Self::fixed() {
            Some((_, f)) => {
                if x.is_infinite() {
                    c.overflows += 1;
                    let (lo, hi) = Self::raw_range();
                    return Self::of((if x > 0.0 { hi } else { lo }) as i64 as u64);
                }
                // Nearest, ties to even, of x·2^F (the scaling by a power of two is exact;
                // beyond i128 it saturates, beyond the format either way).
                let v = scale(x, i64::from(f)).round_ties_even();
                let r = if v >= 2f64.powi(126) {
                    i128::MAX
                } else if v <= -(2f64.powi(126)) {
                    i128::MIN
                } else {
                    v as i128
                };
                Self::saturate(r, c)
            }
            None => {
                if x.is_infinite() {
                    return Self::of(x.to_bits());
                }
                Self::float_of(&rat(x), x.is_sign_negative(), c)
            }
        }
    }
    fn to_host(self) -> f64 {
        match Self::fixed() {
            Some((_, f)) => round_float(
                &BigRational::new(self.raw().into(), pow2(i64::from(f))),
                false,
                (53, -1022, 1023),
            ),
            None => self.float(),
        }
    }
    fn to_word(self) -> u64 {
        self.w
    }
    fn from_word(w: u64) -> Self {
        Self::of(w)
    }
    fn add(self, o: Self, c: &mut Counters) -> Self {
        match Self::fixed() {
            Some(_) => Self::saturate(i128::from(self.raw()) + i128::from(o.raw()), c),
            None => {
                let (a, b) = (self.float(), o.float());
                let neg = a.is_sign_negative() && b.is_sign_negative();
                Self::float_op(a, b, |x, y| x + y, |x, y| x + y, neg, c)
            }
        }
    }
    fn sub(self, o: Self, c: &mut Counters) -> Self {
        match Self::fixed() {
            Some(_) => Self::saturate(i128::from(self.raw()) - i128::from(o.raw()), c),
            None => {
                let (a, b) = (self.float(), o.float());
                let neg = a.is_sign_negative() && !b.is_sign_negative();
                Self::float_op(a, b, |x, y| x - y, |x, y| x - y, neg, c)
            }
        }
    }
    fn neg(self, c: &mut Counters) -> Self {
        match Self::fixed() {
            Some(_) => {
                let (lo, hi) = Self::raw_range();
                if i128::from(self.raw()) == lo {
                    c.overflows += 1;
                    return Self::of(hi as i64 as u64);
                }
                Self::of((-self.raw()) as u64)
            }
            None => Self::of((-self.float()).to_bits()),
        }
    }
    fn is_negative(self) -> bool {
        match Self::fixed() {
            Some(_) => self.raw() < 0,
            None => self.float() < 0.0,
        }
    }
    fn is_positive(self) -> bool {
        match Self::fixed() {
            Some(_) => self.raw() > 0,
            None => self.float() > 0.0,
        }
    }
    fn widen(self) -> ExactWide<S> {
        match Self::fixed() {
            Some((_, f)) => ExactWide::of(i128::from(self.raw()) * (1i128 << f)),
            None => ExactWide::from_float(self),
        }
    }
    fn mul_wide(self, o: Self, c: &mut Counters) -> ExactWide<S> {
        match Self::fixed() {
            Some(_) => ExactWide::of(i128::from(self.raw()) * i128::from(o.raw())),
            None => {
                let (a, b) = (self.float(), o.float());
                let neg = a.is_sign_negative() != b.is_sign_negative();
                ExactWide::from_float(Self::float_op(a, b, |x, y| x * y, |x, y| x * y, neg, c))
            }
        }
    }
    fn wide_add(a: ExactWide<S>, b: ExactWide<S>, c: &mut Counters) -> ExactWide<S> {
        match Self::fixed() {
            Some(_) => ExactWide::of(wide_saturate(a.w.checked_add(b.w), a.w, c)),
            None => ExactWide::from_float(a.to_float().add(b.to_float(), c)),
        }
    }
    fn wide_sub(a: ExactWide<S>, b: ExactWide<S>, c: &mut Counters) -> ExactWide<S> {
        match Self::fixed() {
            Some(_) => ExactWide::of(wide_saturate(a.w.checked_sub(b.w), a.w, c)),
            None => ExactWide::from_float(a.to_float().sub(b.to_float(), c)),
        }
    }
    fn wide_is_negative(a: ExactWide<S>) -> bool {
        match Self::fixed() {
            Some(_) => a.w < 0,
            None => a.float() < 0.0,
        }
    }
    fn wide_is_positive(a: ExactWide<S>) -> bool {
        match Self::fixed() {
            Some(_) => a.w > 0,
            None => a.float() > 0.0,
        }
    }
    fn wide_lt(a: ExactWide<S>, b: ExactWide<S>) -> bool {
        match Self::fixed() {
            Some(_) => a.w < b.w,
            None => a.float() < b.float(),
        }
    }
    fn narrow(a: ExactWide<S>, c: &mut Counters) -> Self {
        match Self::fixed() {
            Some((_, f)) => {
                // The floor of a / 2^F (Euclid's quotient by a positive divisor).
                Self::saturate(a.w.div_euclid(1i128 << f), c)
            }
            None => a.to_float(),
        }
    }
    fn div_wide(n: ExactWide<S>, d: Self, c: &mut Counters) -> Self {
        match Self::fixed() {
            Some(_) => {
                if d.raw() == 0 {
                    if n.w == 0 {
                        c.invalid += 1;
                        return Self::ZERO;
                    }
                    c.div_by_zero += 1;
                    let (lo, hi) = Self::raw_range();
                    return Self::of((if n.w < 0 { lo } else { hi }) as i64 as u64);
                }
                // n has 2F fractional bits, d has F: the quotient's raw value is n / d,
                // truncated toward zero.
                let q = BigRational::new(n.w.into(), d.raw().into()).trunc();
                Self::saturate(q.to_integer().to_i128().unwrap_or(i128::MAX), c)
            }
            None => {
                let (a, b) = (n.float(), d.float());
                if b == 0.0 {
                    if a == 0.0 || a.is_nan() {
                        c.invalid += 1;
                    } else {
                        c.div_by_zero += 1;
                    }
                    return Self::special(f64::NAN, f64::NAN, a / b, c);
                }
                let neg = a.is_sign_negative() != b.is_sign_negative();
                Self::float_op(a, b, |x, y| x / y, |x, y| x / y, neg, c)
            }
        }
    }
    fn sub_products_refined(a: Self, b: Self, c: Self, d: Self, k: &mut Counters) -> ExactWide<S> {
        match Self::fixed() {
            // The accumulator is exact already: the same value.
            Some(_) => Self::sub_products(a, b, c, d, k),
            None => {
                let r = refined(S::FORMAT, [a.float(), b.float(), c.float(), d.float()]);
                ExactWide::from_float(Self::of(r.to_bits()))
            }
        }
    }
    fn sqrt_wide(a: ExactWide<S>, c: &mut Counters) -> Self {
        match Self::fixed() {
            Some(_) => {
                if a.w < 0 {
                    c.invalid += 1;
                    return Self::ZERO;
                }
                // The radicand has 2F fractional bits: the root's raw value is ⌊√a⌋.
                Self::saturate(BigInt::from(a.w).sqrt().to_i128().unwrap_or(i128::MAX), c)
            }
            None => {
                let x = a.float();
                if x.is_nan() || x == f64::INFINITY || x == 0.0 {
                    return Self::of(x.sqrt().to_bits());
                }
                if x < 0.0 {
                    c.invalid += 1;
                    return Self::of(f64::NAN.to_bits());
                }
                Self::of(exact_sqrt(x, float_params(S::FORMAT)).to_bits())
            }
        }
    }
}

/// Whether `x` is a zero of sign `neg`.
fn zero_of(x: f64, neg: bool) -> bool {
    x == 0.0 && x.is_sign_negative() == neg
}

/// The sign of the product `a·b` (its exact zero's sign too).
fn product_negative(a: f64, b: f64) -> bool {
    a.is_sign_negative() != b.is_sign_negative()
}

/// The watertight triangle test's refined `a·b − c·d` in a float format, each step exact and
/// rounded by the format's rule (what [`Scalar::sub_products_refined`] specifies): `f32`, the
/// exact difference of the exact products rounded to `f64`, then to `f32`; `f64`, `ab` and
/// `cd` rounded, their errors `a·b − ab` and `c·d − cd` rounded (a fused multiply-add's
/// single rounding), `(ab − cd) + (err(ab) − err(cd))` with each operation rounded. Special
/// operands (an infinity or NaN on the way) take IEEE's result, computed in `f64`.
fn refined(format: Format, [a, b, c, d]: [f64; 4]) -> f64 {
    let p64 = float_params(Format::F64);
    let native = |a: f64, b: f64, c: f64, d: f64| -> f64 {
        if format == Format::F32 {
            f64::from((a * b - c * d) as f32)
        } else {
            let (ab, cd) = (a * b, c * d);
            (ab - cd) + (a.mul_add(b, -ab) - c.mul_add(d, -cd))
        }
    };
    if ![a, b, c, d].iter().all(|x| x.is_finite()) {
        return native(a, b, c, d);
    }
    let (xab, xcd) = (rat(a) * rat(b), rat(c) * rat(d));
    // A product's exact zero keeps the sign IEEE gives it.
    let (nab, ncd) = (product_negative(a, b), product_negative(c, d));
    if format == Format::F32 {
        let zero_neg = xab.is_zero() && nab && xcd.is_zero() && !ncd;
        let r64 = round_float(&(xab - xcd), zero_neg, p64);
        return round_float(&rat(r64), r64.is_sign_negative(), float_params(Format::F32));
    }
    let ab = round_float(&xab, nab, p64);
    let cd = round_float(&xcd, ncd, p64);
    if !ab.is_finite() || !cd.is_finite() {
        return native(a, b, c, d);
    }
    // The errors: an exact zero is +0 (x + (−x) rounds to +0).
    let eab = round_float(&(xab - rat(ab)), false, p64);
    let ecd = round_float(&(xcd - rat(cd)), false, p64);
    let s1 = round_float(
        &(rat(ab) - rat(cd)),
        zero_of(ab, true) && zero_of(cd, false),
        p64,
    );
    let s2 = round_float(
        &(rat(eab) - rat(ecd)),
        zero_of(eab, true) && zero_of(ecd, false),
        p64,
    );
    if !s1.is_finite() || !s2.is_finite() {
        return s1 + s2;
    }
    round_float(
        &(rat(s1) + rat(s2)),
        zero_of(s1, true) && zero_of(s2, true),
        p64,
    )
}

/// The largest finite value's word: the raw maximum in fixed point, the `f64` bits of the
/// format's maximum in floating point.
const fn max_word(f: Format) -> u64 {
    match f {
        Format::Fixed(ff) => ((1i128 << (ff.total_bits() - 1)) - 1) as u64,
        // f32::MAX, exactly, as an f64.
        Format::F32 => 0x47EF_FFFF_E000_0000,
        Format::F64 => 0x7FEF_FFFF_FFFF_FFFF,
    }
}

/// An accumulator sum, or its saturation (counted) toward the sign of `a` when it is
/// beyond `i128` (both operands then have that sign).
fn wide_saturate(v: Option<i128>, a: i128, c: &mut Counters) -> i128 {
    v.unwrap_or_else(|| {
        c.overflows += 1;
        if a < 0 {
            i128::MIN
        } else {
            i128::MAX
        }
    })
}

/// The square root of a positive finite `x`, rounded to nearest (ties to even) in the
/// format of `params`.
fn exact_sqrt(x: f64, params: (u32, i64, i64)) -> f64 {
    let r = rat(x);
    // x = n / 2^k with k even.
    let (mut n, mut k) = (r.numer().clone(), r.denom().bits() as i64 - 1);
    if k < 0 {
        // An integer: make the exponent explicit.
        k = 0;
    }
    if k % 2 == 1 {
        n <<= 1usize;
        k += 1;
    }
    // Enough bits that the interval (R, R+1) holds no rounding boundary.
    let want = 2 * (i64::from(params.0) + 3);
    let j = ((want - n.bits() as i64) / 2 + 1).max(0);
    let big = &n << (2 * j as usize);
    let root = big.sqrt();
    let shift = k / 2 + j;
    let value = if &root * &root == big {
        BigRational::new(root, pow2(shift))
    } else {
        BigRational::new(root * 2 + 1, pow2(shift + 1))
    };
    round_float(&value, false, params)
}

/// The exact reference for one scene: the datapath's format, algorithm and bounds.
#[derive(Clone, Debug)]
pub struct ExactReference {
    format: Format,
    algorithm: Algorithm,
    bounds: Bounds,
    objects: Vec<Shape>,
}

struct Test<'a> {
    r: &'a ExactReference,
    ray: &'a Ray,
    shape: &'a Shape,
}

impl ScalarVisitor for Test<'_> {
    type Output = Option<Hit>;
    fn visit<S: Scalar>(self) -> Option<Hit> {
        self.r.test_as::<Exact<S>>(self.ray, self.shape)
    }
}

impl ExactReference {
    /// The reference for `dp`'s format, algorithm and bounds over `objects`.
    pub fn new(dp: &Datapath, objects: &[Shape]) -> ExactReference {
        ExactReference {
            format: dp.format(),
            algorithm: dp.algorithm(),
            bounds: dp.bounds(),
            objects: objects.to_vec(),
        }
    }

    /// The test of `ray` against `shape`, every operation exact and rounded by the format's
    /// rule.
    pub fn test(&self, ray: &Ray, shape: &Shape) -> Option<Hit> {
        dispatch(
            self.format,
            Test {
                r: self,
                ray,
                shape,
            },
        )
    }

    fn test_as<X: Scalar>(&self, ray: &Ray, shape: &Shape) -> Option<Hit> {
        let mut c = Counters::default();
        let v = |p: DVec3, c: &mut Counters| {
            [
                X::from_host(p.x, c),
                X::from_host(p.y, c),
                X::from_host(p.z, c),
            ]
        };
        let (o, d) = (v(ray.origin, &mut c), v(ray.dir, &mut c));
        let b = self.bounds;
        let f = self.format;
        let word = |x: f64| {
            let mut scratch = Counters::default();
            X::from_host(x, &mut scratch)
        };
        let t_max = word(round_to_format(f, b.t_max, false));
        let mut discarded = 0;
        let decided = match *shape {
            Shape::Sphere { center, radius } => sphere_t(
                self.algorithm,
                o,
                d,
                v(center, &mut c),
                X::from_host(radius, &mut c),
                word(round_to_format(f, b.t_min, false)),
                t_max,
                &mut c,
                &mut discarded,
            )
            .map(|t| (t, ShapeTag::Sphere)),
            Shape::Plane { normal, distance } => plane_t(
                o,
                d,
                v(normal, &mut c),
                X::from_host(distance, &mut c),
                word(b.parallel_tolerance),
                word(round_to_format(f, b.t_min, true)),
                t_max,
                &mut c,
                &mut discarded,
            )
            .map(|t| (t, ShapeTag::Plane)),
            Shape::Triangle { p1, p2, p3 } => {
                // The host's setup in f64 (POV-Ray's), its values loaded to nearest.
                let s = TriangleSetup::of(p1, p2, p3);
                let regs = TriangleRegs {
                    p: s.p.map(|p| v(p, &mut c)),
                    normal: v(s.normal, &mut c),
                    distance: X::from_host(s.distance, &mut c),
                    axis: s.axis,
                };
                triangle_t(
                    self.algorithm,
                    o,
                    d,
                    &regs,
                    word(b.parallel_tolerance),
                    word(round_to_format(f, b.t_min, true)),
                    t_max,
                    &mut c,
                    &mut discarded,
                )
                .map(|t| (t, ShapeTag::Triangle))
            }
        };
        decided.ok().map(|(t, tag)| {
            let p = point_at(o, d, t, &mut c);
            Hit {
                t: t.to_host(),
                point: DVec3::new(p[0].to_host(), p[1].to_host(), p[2].to_host()),
                shape: tag,
            }
        })
    }

    /// The nearest hit over every object (ties to the lower index, as the designs' rule).
    pub fn nearest(&self, ray: &Ray) -> Option<BestHit> {
        let mut best: Option<BestHit> = None;
        for (i, s) in self.objects.iter().enumerate() {
            if let Some(h) = self.test(ray, s) {
                if best.is_none_or(|b| h.t < b.hit.t) {
                    best = Some(BestHit {
                        object: i as u32,
                        hit: h,
                    });
                }
            }
        }
        best
    }

    /// Whether `answer` (of the golden model, for `ray`) is the reference's nearest hit, bit
    /// for bit.
    pub fn check_nearest(&self, ray: &Ray, answer: Option<BestHit>) -> Result<(), String> {
        let want = self.nearest(ray);
        same(answer, want)
    }

    /// Whether `answer` (of the traversal unit's golden model, for `ray`; `shadow` its
    /// bound) is the reference's test of the object it names, bit for bit (a hierarchy visits
    /// only some objects, so a miss is not compared).
    pub fn check_answer(
        &self,
        ray: &Ray,
        shadow: Option<f64>,
        answer: Option<BestHit>,
    ) -> Result<(), String> {
        let Some(a) = answer else { return Ok(()) };
        let Some(shape) = self.objects.get(a.object as usize) else {
            return Err(format!("object {} is not in the scene", a.object));
        };
        let want = self.test(ray, shape).map(|hit| BestHit {
            object: a.object,
            hit,
        });
        if let (Some(b), Some(w)) = (shadow, want) {
            if w.hit.t >= b {
                return Err(format!(
                    "the reference's depth {} of object {} is not below the shadow bound {b}",
                    w.hit.t, a.object
                ));
            }
        }
        same(answer, want)
    }
}

fn same(got: Option<BestHit>, want: Option<BestHit>) -> Result<(), String> {
    match super::scoreboard::bit_mismatch(got, want) {
        None => Ok(()),
        Some(d) => Err(d.replace("the golden model", "the exact reference")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_words_are_the_formats_maxima() {
        assert_eq!(f64::from_bits(max_word(Format::F32)), f64::from(f32::MAX));
        assert_eq!(f64::from_bits(max_word(Format::F64)), f64::MAX);
    }

    #[test]
    fn float_rounding_matches_the_hardware_on_simple_values() {
        let p32 = float_params(Format::F32);
        for x in [1.0f64, 0.1, 1e-40, 3.4e38, 1e39, -2.5, 1.0 / 3.0] {
            let r = round_float(&rat(x), false, p32);
            assert_eq!(r, f64::from(x as f32), "{x}");
        }
        for x in [2.0f64, 3.0, 1e-300, 0.5, 1e10] {
            assert_eq!(exact_sqrt(x, (53, -1022, 1023)), x.sqrt(), "{x}");
            assert_eq!(
                exact_sqrt(f64::from(x as f32), p32),
                f64::from((x as f32).sqrt()),
                "{x}"
            );
        }
    }
}
