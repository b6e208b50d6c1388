//! The register emulation of [`super::MixedDatapath`] (the module docs of
//! [`crate::datapath::mixed`]): values in an `i128` container with their fraction bits,
//! exact products and sums, registers that truncate and saturate, the divider and the
//! square root, each exception counted in its group.

use glam::DVec3;

use crate::arith::counters::Counters;
use crate::arith::signals::{Signal, SignalFormat};

use super::SignalCounters;

/// A register's shape: width and fraction bits (a group's, or its wide accumulator's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Reg {
    pub(super) width: u32,
    pub(super) frac: u32,
    pub(super) signal: Signal,
}

impl Reg {
    pub(super) fn max(self) -> i128 {
        if self.width >= 128 {
            i128::MAX
        } else {
            (1i128 << (self.width - 1)) - 1
        }
    }
    pub(super) fn min(self) -> i128 {
        if self.width >= 128 {
            i128::MIN
        } else {
            -(1i128 << (self.width - 1))
        }
    }
}

/// A value in the container: raw bits and fraction bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct Fx {
    pub(super) raw: i128,
    pub(super) frac: u32,
}

impl Fx {
    pub(super) const fn zero(frac: u32) -> Fx {
        Fx { raw: 0, frac }
    }
    pub(super) fn to_host(self) -> f64 {
        self.raw as f64 * (2f64).powi(-(self.frac as i32))
    }
}

/// The counters of one test, per group.
pub(super) struct Ctx<'a> {
    pub(super) c: &'a mut SignalCounters,
}

impl Ctx<'_> {
    pub(super) fn of(&mut self, s: Signal) -> &mut Counters {
        &mut self.c.0[s.index()]
    }
}

/// `x` with `frac` fraction bits: exact left shift (saturating, counted in `s`), or floor.
pub(super) fn align(x: Fx, frac: u32, s: Signal, k: &mut Ctx) -> Fx {
    if x.frac >= frac {
        let sh = x.frac - frac;
        let raw = if sh >= 127 {
            if x.raw < 0 {
                -1
            } else {
                0
            }
        } else {
            x.raw >> sh
        };
        Fx { raw, frac }
    } else {
        let sh = frac - x.frac;
        let limit = if sh >= 127 { 0 } else { i128::MAX >> sh };
        let raw = if x.raw == 0 {
            0
        } else if x.raw.unsigned_abs() > limit as u128 {
            k.of(s).overflows += 1;
            if x.raw < 0 {
                i128::MIN
            } else {
                i128::MAX
            }
        } else {
            x.raw << sh
        };
        Fx { raw, frac }
    }
}

/// `x` in register `r` (module docs: floor, saturate, counted).
pub(super) fn reg(x: Fx, r: Reg, k: &mut Ctx) -> Fx {
    let a = align(x, r.frac, r.signal, k);
    let raw = if a.raw > r.max() {
        k.of(r.signal).overflows += 1;
        r.max()
    } else if a.raw < r.min() {
        k.of(r.signal).overflows += 1;
        r.min()
    } else {
        a.raw
    };
    Fx { raw, frac: r.frac }
}

pub(super) fn mul(a: Fx, b: Fx) -> Fx {
    // Both at most 64 bits: the product fits.
    Fx {
        raw: a.raw * b.raw,
        frac: a.frac + b.frac,
    }
}

/// `a + sign·b` exact at the larger fraction (overflow of the container counted in `s`).
pub(super) fn addsub(a: Fx, b: Fx, subtract: bool, s: Signal, k: &mut Ctx) -> Fx {
    let frac = a.frac.max(b.frac);
    let (a, b) = (align(a, frac, s, k), align(b, frac, s, k));
    let r = if subtract {
        a.raw.checked_sub(b.raw)
    } else {
        a.raw.checked_add(b.raw)
    };
    let raw = r.unwrap_or_else(|| {
        k.of(s).overflows += 1;
        if subtract {
            a.raw.saturating_sub(b.raw)
        } else {
            a.raw.saturating_add(b.raw)
        }
    });
    Fx { raw, frac }
}

pub(super) fn dot_wide(a: [Fx; 3], b: [Fx; 3], s: Signal, k: &mut Ctx) -> Fx {
    let p0 = mul(a[0], b[0]);
    let p1 = mul(a[1], b[1]);
    let p2 = mul(a[2], b[2]);
    let x = addsub(p0, p1, false, s, k);
    addsub(x, p2, false, s, k)
}

pub(super) fn neg(x: Fx, r: Reg, k: &mut Ctx) -> Fx {
    reg(
        Fx {
            raw: x.raw.checked_neg().unwrap_or(i128::MAX),
            frac: x.frac,
        },
        r,
        k,
    )
}

pub(super) fn from_host(x: f64, r: Reg, k: &mut Ctx) -> Fx {
    if x.is_nan() {
        k.of(r.signal).invalid += 1;
        return Fx::zero(r.frac);
    }
    let scaled = (x * (2f64).powi(r.frac as i32)).round_ties_even();
    let top = (2f64).powi(r.width as i32 - 1);
    let raw = if scaled >= top {
        k.of(r.signal).overflows += 1;
        r.max()
    } else if scaled < -top {
        k.of(r.signal).overflows += 1;
        r.min()
    } else {
        scaled as i128
    };
    Fx { raw, frac: r.frac }
}

/// `n / d` into register `q` (module docs).
pub(super) fn div(n: Fx, d: Fx, q: Reg, k: &mut Ctx) -> Fx {
    if d.raw == 0 {
        if n.raw == 0 {
            k.of(q.signal).invalid += 1;
            return Fx::zero(q.frac);
        }
        k.of(q.signal).div_by_zero += 1;
        let raw = if n.raw < 0 { q.min() } else { q.max() };
        return Fx { raw, frac: q.frac };
    }
    let n = align(n, q.frac + d.frac, q.signal, k);
    let negative = (n.raw < 0) != (d.raw < 0);
    let mag = n.raw.unsigned_abs() / d.raw.unsigned_abs();
    let mag = i128::try_from(mag).unwrap_or(i128::MAX);
    reg(
        Fx {
            raw: if negative { -mag } else { mag },
            frac: q.frac,
        },
        q,
        k,
    )
}

/// `√a` into register `s` (module docs).
pub(super) fn sqrt(a: Fx, s: Reg, k: &mut Ctx) -> Fx {
    let a = align(a, 2 * s.frac, s.signal, k);
    if a.raw < 0 {
        k.of(s.signal).invalid += 1;
        return Fx::zero(s.frac);
    }
    let root = (a.raw as u128).isqrt() as i128;
    let raw = if root > s.max() {
        k.of(s.signal).overflows += 1;
        s.max()
    } else {
        root
    };
    Fx { raw, frac: s.frac }
}

pub(super) fn host3(v: [Fx; 3]) -> DVec3 {
    DVec3::new(v[0].to_host(), v[1].to_host(), v[2].to_host())
}

/// A register's value as stored between tests: at most [`crate::arith::signals::MAX_WIDTH`]
/// bits, so an `i64`, with its group's fraction bits beside it (kept compact: a ray or an
/// ObjectCache entry is copied through the model's FIFOs).
pub(super) fn stored(v: Fx) -> i64 {
    v.raw as i64
}

pub(super) fn fx(raw: i64, frac: u8) -> Fx {
    Fx {
        raw: i128::from(raw),
        frac: u32::from(frac),
    }
}

pub(super) fn fx3(raw: [i64; 3], frac: u8) -> [Fx; 3] {
    raw.map(|r| fx(r, frac))
}

/// A host vector into a ray or shape register (each component as [`from_host`]).
pub(super) fn load3(v: DVec3, r: Reg, k: &mut Ctx) -> [i64; 3] {
    [v.x, v.y, v.z].map(|x| stored(from_host(x, r, k)))
}

/// The register of group `s` in format `f` (not wide).
pub(super) fn plain(f: SignalFormat, s: Signal) -> Reg {
    Reg {
        width: f.width(),
        frac: f.frac_bits(),
        signal: s,
    }
}

/// `a` compared with `b`, exact (a comparator: nothing to count).
pub(super) fn cmp(a: Fx, b: Fx) -> std::cmp::Ordering {
    let frac = a.frac.max(b.frac);
    let mut scratch = SignalCounters::default();
    let mut k = Ctx { c: &mut scratch };
    let (x, y) = (
        align(a, frac, Signal::T, &mut k),
        align(b, frac, Signal::T, &mut k),
    );
    x.raw.cmp(&y.raw)
}
