//! The ray-box slab test in the datapath's formats ([`SlabUnit`]), conservative: it never
//! reports a miss for a box the exact slab test says the ray meets.
//!
//! # Per ray (once, [`SlabUnit::load_ray`])
//! The origin and direction are loaded as [`Datapath::load_ray`](super::Datapath::load_ray)
//! loads them (nearest, counted). The divider forms `inv_a = 1 / d_a` for each axis
//! ([`Scalar::div_wide`] of one, counted in [`Counters`] and in
//! [`SlabCounts::reciprocals`]); an axis with `d_a = 0` in the format is *parallel*: no
//! division, and its test is `lo_a <= o_a <= hi_a`.
//!
//! # Per box ([`SlabUnit::load_box`], [`SlabUnit::test`])
//! The host `f64` bounds are rounded *outwards* into the format (`lo` toward −∞, `hi` toward
//! +∞), so the loaded box holds the host box. A bound beyond the format's range is counted in
//! `overflows`; fixed formats saturate it to the format's extreme (the one case where the
//! loaded box can be smaller than the host's), floats round it outwards to ±∞. A NaN bound is
//! counted `invalid` and the box misses every ray.
//!
//! For each non-parallel axis the unit forms `t1 = (lo − o)·inv`, `t2 = (hi − o)·inv`, widens
//! each into an interval `[t⁻, t⁺]` that holds the exact depth `(lo − o)/d` (below), and
//! takes `t_near = max_a min(t1⁻, t2⁻)`, `t_far = min_a max(t1⁺, t2⁺)`. The box is hit iff
//! `t_near <= t_far && t_far >= t_min && t_near <= t_max`; the unit returns `t_near`, a lower
//! bound of the exact entry depth (`−∞`, or the fixed format's minimum, when every axis is
//! parallel), and counts the test in [`SlabCounts::box_tests`]. `t_min` is rounded down and
//! `t_max` up into the format (saturated, not counted: configuration), again outwards.
//!
//! # Widening in fixed point (`qI.F`, one ulp `u = 2^-F`)
//! The divider truncates toward zero, so `inv` has the sign of `1/d` and
//! `0 <= |1/d| − |inv| < u`. The depth is computed as the multiply-subtract
//! `lo·inv − o·inv` in the wide accumulator (exact: `P = (lo − o)·inv`, no `W`-bit difference
//! to overflow; a 64-bit format's extreme sum saturates, as its result would) and truncated once: `t̃ <= P < t̃ + u`. The exact depth is
//! `t = (lo − o)/d`, so `P` lies between 0 and `t` and
//! `|t − P| = |lo − o|·(|1/d| − |inv|) < |lo − o|·u`, i.e. fewer than `m = ⌈|lo − o|⌉` ulps
//! (the difference's integer part rounded up: a right shift by `F` of the exact `W+1`-bit
//! difference). The sign of `t` is that of `(lo − o)·d`, known without error, so the margin
//! is one-sided. `t⁻` is a true lower bound of `t`; `t⁺` need only reach `⌊t⌋`, the greatest
//! format value `<= t`, because everything it is compared with (another axis's `t⁻`, and
//! `t_min` rounded down) is a format value `<= t` whenever the exact test hits:
//! - `t > 0`: `t⁻ = t̃` (`t̃ <= P <= t`), `t⁺ = t̃ + m·u` (`t < P + m·u < t̃ + (m + 1)·u`);
//! - `t < 0`: `t⁻ = t̃ − m·u` (`t > P − m·u >= t̃ − m·u`), `t⁺ = t̃` (`t <= P < t̃ + u`);
//! - `lo = o`: `t = 0` exactly.
//!
//! A reciprocal that overflowed (`|1/d|` above the format's maximum: `|d| < 2^-(I−1)`) is
//! saturated with `|inv| < |1/d|`; `P` still lies between 0 and `t`, so the bound toward zero
//! holds and the other side becomes the format's extreme. Every result saturates at the
//! format's range; saturation is monotone and `t_min`, `t_max` are in range, so an exact hit of
//! the depths stays a hit of the saturated ones.
//!
//! # Widening in floating point (unit roundoff `ε`: `2^-53` f64, `2^-24` f32)
//! `inv = 1/d` is correctly rounded, with relative error at most `ε`, or `4ε` when it is
//! subnormal (`|1/d| >= 1/MAX`, the subnormal spacing is `2^-1074` resp. `2^-149`, and
//! `2^-1075·2^1024 = 4·2^-53`, `2^-150·2^128 = 4·2^-24`); `s = lo − o` and `t̃ = s·inv`
//! each add one rounding (`ε`; a subtraction is exact when it underflows, a product adds an
//! absolute `λ/2`, `λ` the least subnormal). Hence `|t̃ − t| <= ((1+4ε)(1+ε)² − 1)|t| + λ/2`,
//! and so `|t − t̃| < 6.1ε·|t̃| + λ` — the `γ`-style bound with the reciprocal's
//! one-ulp error counted four times. The unit widens by `e = |t̃|·G + 4λ` with
//! `G = 32ε` (`2^-48` f64, `2^-19` f32; a power of two, so `|t̃|·G` is exact but for
//! underflow): `t± = t̃ ± e`, each rounded to nearest. Even after the roundings of `e` and of
//! `t̃ ± e`, the widening exceeds `6.1ε·|t̃| + λ` by far (`e·(1 − ε) − ε·|t̃| > 30ε·|t̃| + 3λ`).
//! Special cases: a difference `lo − o` or reciprocal that overflowed to ±∞ (counted), or a
//! bound that is ±∞, leaves only the sign of `t` known: the interval is `[0, +∞]` or
//! `[−∞, 0]`; a product that overflowed (`|t| >= MAX·(1 − 6.1ε)`) becomes
//! `[MAX·(1 − G), +∞]` (or its negative).
//!
//! ```
//! use modules::bvh::Aabb;
//! use modules::datapath::slab::{SlabCounts, SlabUnit};
//! use modules::datapath::Counters;
//! use modules::format::Format;
//! use modules::geom::Ray;
//! use glam::DVec3;
//!
//! let unit = SlabUnit::new("q16.16".parse::<Format>().unwrap());
//! let (mut c, mut n) = (Counters::default(), SlabCounts::default());
//! // Along +x and +y at 45°, z parallel: enters the unit box at its edge x = 0, y = 0.
//! let ray = Ray { origin: DVec3::new(-1.0, -1.0, 0.5), dir: DVec3::new(0.5, 0.5, 0.0) };
//! let r = unit.load_ray(&ray, &mut c, &mut n);
//! let b = unit.load_box(&Aabb { min: [0.0; 3], max: [1.0; 3] }, &mut c);
//! let t = unit.test(&r, &b, &mut c, &mut n).unwrap();
//! assert!(t <= 2.0 && t > 1.99); // exact entry depth 2, widened by a few ulps
//! // A z-parallel ray above the box misses without a division.
//! let above = Ray { origin: DVec3::new(0.5, 0.5, 1.5), dir: DVec3::new(1.0, 0.0, 0.0) };
//! let r2 = unit.load_ray(&above, &mut c, &mut n);
//! assert_eq!(unit.test(&r2, &b, &mut c, &mut n), None);
//! assert_eq!((n.reciprocals, n.box_tests), (3, 2));
//! assert!(!c.any());
//! ```

use crate::arith::counters::Counters;
use crate::arith::format::Format;
use crate::arith::scalar::{with_scalar, Scalar};
use crate::bvh::Aabb;
use crate::geom::Ray;

use crate::arith::signals::SignalFormats;

use super::bounds::round_to_format;
use super::intersect::Datapath;
use super::mixed::slab::{MixedSlab, SlabRayRegs};
use super::mixed::SignalCounters;
use super::registers::{host3, vec_of, words};

/// Work done by the slab unit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SlabCounts {
    /// Rays loaded.
    pub rays: u64,
    /// Reciprocals formed by the divider (one per non-parallel axis of a loaded ray).
    pub reciprocals: u64,
    /// Box tests run.
    pub box_tests: u64,
    /// Box tests that reported a hit.
    pub hits: u64,
}

/// A ray prepared for slab tests: origin, reciprocal direction and parallel axes, as raw
/// register words of the format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SlabRay {
    format: Format,
    origin: [u64; 3],
    dir: [u64; 3],
    inv: [u64; 3],
    parallel: [bool; 3],
    /// The divider saturated the reciprocal (`|1/d|` beyond the format).
    inv_saturated: [bool; 3],
    /// A loaded value is NaN or infinite (floats only): every box misses.
    unusable: bool,
    /// Loaded by a per-signal unit: the fraction bits of `origin`, `dir` and `inv` (the
    /// words hold the groups' values).
    signal_fracs: Option<[u8; 3]>,
}

impl SlabRay {
    /// The format the ray was loaded in.
    pub fn format(&self) -> Format {
        self.format
    }

    /// The ray as the unit holds it (origin and direction, not normalised), in host `f64`
    /// (exact).
    pub fn to_host(&self) -> Ray {
        if let Some([fo, fd, _]) = self.signal_fracs {
            return Ray {
                origin: signal_host3(self.origin, fo).into(),
                dir: signal_host3(self.dir, fd).into(),
            };
        }
        with_scalar!(self.format, S => Ray {
            origin: host3::<S>(self.origin),
            dir: host3::<S>(self.dir),
        })
    }

    /// The reciprocals as held (0 on a parallel axis), in host `f64` (exact).
    pub fn inv_to_host(&self) -> [f64; 3] {
        if let Some([_, _, fi]) = self.signal_fracs {
            return signal_host3(self.inv, fi);
        }
        with_scalar!(self.format, S => host3::<S>(self.inv).to_array())
    }

    /// Which axes are parallel (direction component 0 in the format).
    pub fn parallel(&self) -> [bool; 3] {
        self.parallel
    }
}

/// A box in the format, its host bounds rounded outwards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SlabBox {
    format: Format,
    lo: [u64; 3],
    hi: [u64; 3],
    unusable: bool,
    /// Loaded by a per-signal unit: the fraction bits of `box`.
    signal_frac: Option<u8>,
}

impl SlabBox {
    /// The format the box was loaded in.
    pub fn format(&self) -> Format {
        self.format
    }

    /// The box as the unit holds it, in host `f64` (exact; a float bound beyond the format
    /// is ±∞).
    pub fn to_host(&self) -> Aabb {
        if let Some(f) = self.signal_frac {
            return Aabb {
                min: signal_host3(self.lo, f),
                max: signal_host3(self.hi, f),
            };
        }
        with_scalar!(self.format, S => Aabb {
            min: host3::<S>(self.lo).to_array(),
            max: host3::<S>(self.hi).to_array(),
        })
    }
}

/// The slab test unit in one format, with its depth range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlabUnit {
    format: Format,
    t_min: u64,
    t_max: u64,
    /// A format per signal group instead (then `format` is only nominal).
    signals: Option<MixedSlab>,
}

impl SlabUnit {
    /// A unit accepting boxes met in `[0, +∞]` (fixed formats: up to their maximum).
    pub fn new(format: Format) -> SlabUnit {
        SlabUnit::with_t_range(format, 0.0, f64::INFINITY)
    }

    /// A unit accepting boxes met in `[t_min, t_max]`, the bounds rounded outwards into the
    /// format (`t_min` down, `t_max` up) and saturated there.
    pub fn with_t_range(format: Format, t_min: f64, t_max: f64) -> SlabUnit {
        let mut scratch = Counters::default();
        let (t_min, t_max) = with_scalar!(format, S => (
            S::from_host(round_to_format(format, t_min, false), &mut scratch).to_word(),
            S::from_host(round_to_format(format, t_max, true), &mut scratch).to_word(),
        ));
        SlabUnit {
            format,
            t_min,
            t_max,
            signals: None,
        }
    }

    /// A unit with a format per signal group ([`MixedSlab`]; `box`, `inv`, `slab`, the ray in
    /// `origin` and `dir`), [`SlabUnit::format`] the nominal
    /// ([`SignalFormats::nominal`]), accepting boxes met in `[t_min, t_max]`.
    pub fn per_signal(formats: SignalFormats, t_min: f64, t_max: f64) -> SlabUnit {
        SlabUnit {
            signals: Some(MixedSlab::new(formats, t_min, t_max)),
            ..SlabUnit::with_t_range(Format::Fixed(formats.nominal()), t_min, t_max)
        }
    }

    /// The unit of `dp`'s formats: one format, or one per signal group.
    pub fn for_datapath(dp: &Datapath, t_min: f64, t_max: f64) -> SlabUnit {
        match dp.signal_formats() {
            Some(f) => SlabUnit::per_signal(f, t_min, t_max),
            None => SlabUnit::with_t_range(dp.format(), t_min, t_max),
        }
    }

    /// The per-signal formats, if this is a per-signal unit.
    pub fn signal_formats(&self) -> Option<SignalFormats> {
        self.signals.map(|m| m.formats())
    }

    /// The format.
    pub fn format(&self) -> Format {
        self.format
    }

    /// The depth range as held, in host `f64` (exact).
    pub fn t_range(&self) -> (f64, f64) {
        if let Some(m) = &self.signals {
            return m.t_range();
        }
        with_scalar!(self.format, S => (
            S::from_word(self.t_min).to_host(),
            S::from_word(self.t_max).to_host(),
        ))
    }

    /// Load a host ray and form its reciprocals (see the module docs).
    pub fn load_ray(&self, ray: &Ray, c: &mut Counters, n: &mut SlabCounts) -> SlabRay {
        n.rays += 1;
        if let Some(m) = &self.signals {
            let mut sc = SignalCounters::default();
            let r = m.load_ray(ray, &mut sc);
            *c += sc.total();
            n.reciprocals += u64::from(r.reciprocals);
            let [fo, fd, fi, _] = m.fracs();
            let w = |v: [i64; 3]| v.map(|x| x as u64);
            return SlabRay {
                format: self.format,
                origin: w(r.origin),
                dir: w(r.dir),
                inv: w(r.inv),
                parallel: r.parallel,
                inv_saturated: r.inv_saturated,
                unusable: false,
                signal_fracs: Some([fo, fd, fi]),
            };
        }
        with_scalar!(self.format, S => load_ray_in::<S>(ray, c, n))
    }

    /// Load a host box, rounding its bounds outwards (see the module docs).
    pub fn load_box(&self, b: &Aabb, c: &mut Counters) -> SlabBox {
        let format = self.format;
        let unusable = b.min.iter().chain(&b.max).any(|x| x.is_nan());
        if let Some(m) = &self.signals {
            let mut sc = SignalCounters::default();
            let (lo, hi) = m.load_box(b, &mut sc);
            *c += sc.total();
            let w = |v: [i64; 3]| v.map(|x| x as u64);
            return SlabBox {
                format,
                lo: w(lo),
                hi: w(hi),
                unusable,
                signal_frac: Some(m.fracs()[3]),
            };
        }
        let (lo, hi) = with_scalar!(format, S => (
            b.min.map(|x| outward::<S>(x, false, c)),
            b.max.map(|x| outward::<S>(x, true, c)),
        ));
        SlabBox {
            format,
            lo,
            hi,
            unusable,
            signal_frac: None,
        }
    }

    /// The slab test: `Some(t_near)` (a lower bound of the exact entry depth) if the ray may
    /// meet the box within the depth range, `None` if it certainly does not. A ray or box
    /// loaded in another format counts `invalid` and misses.
    pub fn test(
        &self,
        ray: &SlabRay,
        b: &SlabBox,
        c: &mut Counters,
        n: &mut SlabCounts,
    ) -> Option<f64> {
        n.box_tests += 1;
        let per_signal = self.signals.map(|m| m.fracs());
        let ray_fracs = ray.signal_fracs;
        let matches = match per_signal {
            Some([o, d, i, bf]) => ray_fracs == Some([o, d, i]) && b.signal_frac == Some(bf),
            None => ray_fracs.is_none() && b.signal_frac.is_none(),
        };
        if ray.format != self.format || b.format != self.format || !matches {
            c.invalid += 1;
            return None;
        }
        if ray.unusable || b.unusable {
            return None;
        }
        if let Some(m) = &self.signals {
            let mut sc = SignalCounters::default();
            let i = |v: [u64; 3]| v.map(|x| x as i64);
            let regs = SlabRayRegs {
                origin: i(ray.origin),
                dir: i(ray.dir),
                inv: i(ray.inv),
                parallel: ray.parallel,
                inv_saturated: ray.inv_saturated,
                reciprocals: 0,
            };
            let t = m.test(&regs, i(b.lo), i(b.hi), &mut sc);
            *c += sc.total();
            if t.is_some() {
                n.hits += 1;
            }
            return t;
        }
        let t = with_scalar!(self.format, S => self.test_in::<S>(ray, b, c).map(S::to_host));
        if t.is_some() {
            n.hits += 1;
        }
        t
    }

    fn test_in<S: Scalar>(&self, ray: &SlabRay, b: &SlabBox, c: &mut Counters) -> Option<S> {
        let o = vec_of::<S>(ray.origin);
        let d = vec_of::<S>(ray.dir);
        let inv = vec_of::<S>(ray.inv);
        let lo = vec_of::<S>(b.lo);
        let hi = vec_of::<S>(b.hi);
        let (lowest, highest) = extremes::<S>();
        let (mut near, mut far) = (lowest, highest);
        for a in 0..3 {
            if ray.parallel[a] {
                if lo[a] <= o[a] && o[a] <= hi[a] {
                    continue;
                }
                return None;
            }
            let sat = ray.inv_saturated[a];
            let (l1, u1) = depth_interval::<S>(lo[a], o[a], d[a], inv[a], sat, c);
            let (l2, u2) = depth_interval::<S>(hi[a], o[a], d[a], inv[a], sat, c);
            let (l, u) = (min(l1, l2), max(u1, u2));
            near = max(near, l);
            far = min(far, u);
        }
        let (t_min, t_max) = (S::from_word(self.t_min), S::from_word(self.t_max));
        (near <= far && far >= t_min && near <= t_max).then_some(near)
    }
}

fn min<S: Scalar>(a: S, b: S) -> S {
    if b < a {
        b
    } else {
        a
    }
}

fn max<S: Scalar>(a: S, b: S) -> S {
    if b > a {
        b
    } else {
        a
    }
}

/// The least and greatest values of the format (floats: ±∞).
fn extremes<S: Scalar>() -> (S, S) {
    match S::FORMAT {
        Format::Fixed(_) => (S::from_word(fixed_min::<S>() as u64), S::MAX),
        _ => {
            let mut scratch = Counters::default();
            (
                S::from_host(f64::NEG_INFINITY, &mut scratch),
                S::from_host(f64::INFINITY, &mut scratch),
            )
        }
    }
}

fn raw<S: Scalar>(x: S) -> i128 {
    x.to_word() as i64 as i128
}

fn fixed_min<S: Scalar>() -> i128 {
    -raw(S::MAX) - 1
}

/// A host bound rounded outwards into `S` (`up`: toward +∞), counted when beyond the range.
fn outward<S: Scalar>(x: f64, up: bool, c: &mut Counters) -> u64 {
    let r = round_to_format(S::FORMAT, x, up);
    let v = S::from_host(r, c);
    if x.is_finite() && r.is_infinite() {
        // Floats: beyond the range, rounded outwards to ±∞ (from_host does not count it).
        c.overflows += 1;
    }
    v.to_word()
}

fn load_ray_in<S: Scalar>(ray: &Ray, c: &mut Counters, n: &mut SlabCounts) -> SlabRay {
    let origin = words::<S>(ray.origin, c);
    let dir = words::<S>(ray.dir, c);
    let o = vec_of::<S>(origin);
    let d = vec_of::<S>(dir);
    let unusable = o.iter().chain(&d).any(|x| !x.to_host().is_finite());
    let mut parallel = [false; 3];
    let mut inv_saturated = [false; 3];
    let mut inv = [S::ZERO.to_word(); 3];
    let one = S::from_host(1.0, c);
    for a in 0..3 {
        if unusable {
            break;
        }
        if d[a] == S::ZERO {
            parallel[a] = true;
            continue;
        }
        n.reciprocals += 1;
        let before = c.overflows;
        let q = S::div_wide(one.widen(), d[a], c);
        inv_saturated[a] = c.overflows != before;
        inv[a] = q.to_word();
    }
    SlabRay {
        format: S::FORMAT,
        origin,
        dir,
        inv,
        parallel,
        inv_saturated,
        unusable,
        signal_fracs: None,
    }
}

/// A per-signal unit's words (values of at most 64 bits) with `frac` fraction bits, in host
/// `f64`.
fn signal_host3(w: [u64; 3], frac: u8) -> [f64; 3] {
    w.map(|x| x as i64 as f64 * (2f64).powi(-i32::from(frac)))
}

/// The interval `[t⁻, t⁺]` holding the exact depth `(bound − o)/d` (module docs).
fn depth_interval<S: Scalar>(
    bound: S,
    o: S,
    d: S,
    inv: S,
    inv_saturated: bool,
    c: &mut Counters,
) -> (S, S) {
    if bound == o {
        return (S::ZERO, S::ZERO);
    }
    // The exact depth's sign: that of (bound − o)·d.
    let positive = (bound > o) == d.is_positive();
    match S::FORMAT {
        Format::Fixed(ff) => {
            let (lowest, highest) = (fixed_min::<S>(), raw(S::MAX));
            let t = S::narrow(
                S::wide_sub(bound.mul_wide(inv, c), o.mul_wide(inv, c), c),
                c,
            );
            let t = raw(t);
            let diff = raw(bound) - raw(o);
            let f = ff.frac_bits();
            let m = (diff.unsigned_abs() as i128 + (1i128 << f) - 1) >> f;
            let (l, u) = if positive {
                (t, if inv_saturated { highest } else { t + m })
            } else {
                (if inv_saturated { lowest } else { t - m }, t)
            };
            let clamp = |v: i128| S::from_word(v.clamp(lowest, highest) as i64 as u64);
            (clamp(l), clamp(u))
        }
        _ => {
            let (lowest, highest) = extremes::<S>();
            let half_line = if positive {
                (S::ZERO, highest)
            } else {
                (lowest, S::ZERO)
            };
            if !bound.to_host().is_finite() || inv_saturated {
                return half_line;
            }
            let s = bound.sub(o, c);
            if !s.to_host().is_finite() {
                return half_line;
            }
            let t = s.mul(inv, c);
            // The widening's own arithmetic saturates by design: not counted.
            let mut w = Counters::default();
            let g = S::from_host(
                if S::FORMAT == Format::F32 {
                    2f64.powi(-19)
                } else {
                    2f64.powi(-48)
                },
                &mut w,
            );
            if !t.to_host().is_finite() {
                let big = S::MAX.sub(S::MAX.mul(g, &mut w), &mut w);
                return if positive {
                    (big, highest)
                } else {
                    (lowest, big.neg(&mut w))
                };
            }
            let e = t.abs(&mut w).mul(g, &mut w).add(S::from_word(4), &mut w);
            (t.sub(e, &mut w), t.add(e, &mut w))
        }
    }
}
