//! [`MixedDatapath`]: the intersect test of [`crate::datapath`] with a fixed-point format per
//! signal group ([`SignalFormats`]), bit-true, with exceptions counted per group.
//!
//! # Emulation
//! The `fixed` crate has whole-container types only, so a group of `W` bits with `F` fraction
//! bits is held in an `i128` raw value with its fraction bits alongside. Every operation is
//! exact in the container, and each value is brought to its group's format where the hardware
//! has that group's register:
//! - **Host conversion** (ray and shape registers): round to nearest, ties to even, as the
//!   uniform datapath's `checked_from_num`; out of range saturates and counts `overflows`,
//!   NaN counts `invalid` and gives 0.
//! - **Products** are exact (`Wa x Wb` bits, `Fa + Fb` fraction bits); sums and differences
//!   align their operands to the larger fraction (a left shift, exact) and add exactly.
//! - **A register of group `g`** (`qI.F`): drop fraction bits beyond `F` (arithmetic shift:
//!   round toward −∞, the uniform datapath's truncation), then saturate to `I + F` bits,
//!   counting `overflows` in `g`. A value with fewer fraction bits is shifted left (exact).
//!   A wide group (`c`, `disc` with `robust`, `num`) keeps `2F` fraction bits in
//!   `2(I + F) + 2` bits.
//! - **Divider** into group `t`: the dividend is brought to `F_t + F_divisor` fraction bits
//!   (floor), the magnitudes divided (truncation toward zero), the quotient saturated to
//!   `t`'s width; `x/0` counts `div_by_zero` (±max, the dividend's sign), `0/0` `invalid`.
//! - **Square root** into group `sqrt`: the radicand is brought to `2·F_sqrt` fraction bits
//!   (floor); a negative radicand counts `invalid` and gives 0; the root is the floor of the
//!   exact root, saturated to the group's width.
//! - **Comparisons** are between values of one group (`t` against `t_min`, `t_max`; `|N·D|`
//!   against the parallel tolerance `4·2^-F_den`, as [`crate::datapath::Bounds::for_format`]).
//!   The robust root `t1 = q` is converted from `q` to `t` (a register of `t`, counted).
//!
//! With every group in one supported format `qI.F` these are exactly the uniform datapath's
//! operations, so the results and the counters' totals are the same (test
//! `uniform_is_the_uniform_datapath`).
//!
//! Triangles are held (their vertices in `shape`) but not tested per signal group: a test
//! counts `invalid` in `t` and misses, and the accelerator refuses per-signal formats for a
//! scene with triangles (give one format).
//!
//! Where a depth is beyond `t`'s range (a plane almost parallel to the ray, robust's `c/q` for
//! a small `q`) the divider's overflow is a miss (robust keeps `t1 = q`), as in the uniform
//! datapath, and is counted apart ([`crate::datapath::Outcome::overflows_discarded`]).

use glam::DVec3;

use crate::algorithm::Algorithm;
use crate::arith::counters::Counters;
use crate::datapath::registers::DpShapeKind;
use crate::datapath::{Bounds, Miss, Outcome};
use crate::geom::{Hit, Ray, Shape, ShapeTag};

use crate::arith::signals::{Signal, SignalFormats, SIGNALS};

/// Exceptions counted per signal group.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SignalCounters(pub [Counters; SIGNALS]);

impl SignalCounters {
    /// The group's counters.
    pub fn get(&self, s: Signal) -> Counters {
        self.0[s.index()]
    }

    /// All groups together.
    pub fn total(&self) -> Counters {
        let mut t = Counters::default();
        for c in &self.0 {
            t += *c;
        }
        t
    }

    /// Adds `o` group by group.
    pub fn add(&mut self, o: &SignalCounters) {
        for (a, b) in self.0.iter_mut().zip(o.0.iter()) {
            *a += *b;
        }
    }
}

/// A register's shape: width and fraction bits (a group's, or its wide accumulator's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Reg {
    width: u32,
    frac: u32,
    signal: Signal,
}

impl Reg {
    fn max(self) -> i128 {
        if self.width >= 128 {
            i128::MAX
        } else {
            (1i128 << (self.width - 1)) - 1
        }
    }
    fn min(self) -> i128 {
        if self.width >= 128 {
            i128::MIN
        } else {
            -(1i128 << (self.width - 1))
        }
    }
}

/// A value in the container: raw bits and fraction bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Fx {
    raw: i128,
    frac: u32,
}

impl Fx {
    const fn zero(frac: u32) -> Fx {
        Fx { raw: 0, frac }
    }
    fn to_host(self) -> f64 {
        self.raw as f64 * (2f64).powi(-(self.frac as i32))
    }
}

/// The counters of one test, per group.
struct Ctx<'a> {
    c: &'a mut SignalCounters,
}

impl Ctx<'_> {
    fn of(&mut self, s: Signal) -> &mut Counters {
        &mut self.c.0[s.index()]
    }
}

/// `x` with `frac` fraction bits: exact left shift (saturating, counted in `s`), or floor.
fn align(x: Fx, frac: u32, s: Signal, k: &mut Ctx) -> Fx {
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
fn reg(x: Fx, r: Reg, k: &mut Ctx) -> Fx {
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

fn mul(a: Fx, b: Fx) -> Fx {
    // Both at most 64 bits: the product fits.
    Fx {
        raw: a.raw * b.raw,
        frac: a.frac + b.frac,
    }
}

/// `a + sign·b` exact at the larger fraction (overflow of the container counted in `s`).
fn addsub(a: Fx, b: Fx, subtract: bool, s: Signal, k: &mut Ctx) -> Fx {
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

fn dot_wide(a: [Fx; 3], b: [Fx; 3], s: Signal, k: &mut Ctx) -> Fx {
    let p0 = mul(a[0], b[0]);
    let p1 = mul(a[1], b[1]);
    let p2 = mul(a[2], b[2]);
    let x = addsub(p0, p1, false, s, k);
    addsub(x, p2, false, s, k)
}

fn neg(x: Fx, r: Reg, k: &mut Ctx) -> Fx {
    reg(
        Fx {
            raw: x.raw.checked_neg().unwrap_or(i128::MAX),
            frac: x.frac,
        },
        r,
        k,
    )
}

fn from_host(x: f64, r: Reg, k: &mut Ctx) -> Fx {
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
fn div(n: Fx, d: Fx, q: Reg, k: &mut Ctx) -> Fx {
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
fn sqrt(a: Fx, s: Reg, k: &mut Ctx) -> Fx {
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

/// A shape in the datapath's registers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MixedShape {
    kind: ShapeRegs,
}

impl MixedShape {
    /// As the words of a [`crate::datapath::DpShape`] and the fraction bits beside them
    /// (`shape` twice for a sphere; `normal`, `shape` for a plane).
    pub(crate) fn to_words(self) -> (DpShapeKind, [u8; 2]) {
        let w = |v: [i64; 3]| v.map(|x| x as u64);
        match self.kind {
            ShapeRegs::Sphere {
                center,
                radius,
                frac,
            } => (
                DpShapeKind::Sphere {
                    center: w(center),
                    radius: radius as u64,
                },
                [frac, frac],
            ),
            ShapeRegs::Plane {
                normal,
                distance,
                frac,
            } => (
                DpShapeKind::Plane {
                    normal: w(normal),
                    distance: distance as u64,
                },
                frac,
            ),
            ShapeRegs::Triangle { p, frac } => (
                DpShapeKind::Triangle {
                    p: p.map(w),
                    normal: [0; 3],
                    distance: 0,
                    axis: super::triangle::DEGENERATE_AXIS,
                },
                [frac, frac],
            ),
        }
    }

    /// The inverse of [`MixedShape::to_words`].
    pub(crate) fn from_words(kind: DpShapeKind, frac: [u8; 2]) -> MixedShape {
        let r = |v: [u64; 3]| v.map(|w| w as i64);
        let kind = match kind {
            DpShapeKind::Sphere { center, radius } => ShapeRegs::Sphere {
                center: r(center),
                radius: radius as i64,
                frac: frac[0],
            },
            DpShapeKind::Plane { normal, distance } => ShapeRegs::Plane {
                normal: r(normal),
                distance: distance as i64,
                frac,
            },
            DpShapeKind::Triangle { p, .. } => ShapeRegs::Triangle {
                p: p.map(r),
                frac: frac[0],
            },
        };
        MixedShape { kind }
    }

    /// Which shape path tests it.
    pub fn tag(&self) -> ShapeTag {
        match self.kind {
            ShapeRegs::Sphere { .. } => ShapeTag::Sphere,
            ShapeRegs::Plane { .. } => ShapeTag::Plane,
            ShapeRegs::Triangle { .. } => ShapeTag::Triangle,
        }
    }

    /// The shape as the registers hold it, back in host `f64` (exact up to `f64`'s 53 bits).
    pub fn to_host(&self) -> Shape {
        match self.kind {
            ShapeRegs::Sphere {
                center,
                radius,
                frac,
            } => Shape::Sphere {
                center: host3(fx3(center, frac)),
                radius: fx(radius, frac).to_host(),
            },
            ShapeRegs::Plane {
                normal,
                distance,
                frac,
            } => Shape::Plane {
                normal: host3(fx3(normal, frac[0])),
                distance: fx(distance, frac[1]).to_host(),
            },
            ShapeRegs::Triangle { p, frac } => Shape::Triangle {
                p1: host3(fx3(p[0], frac)),
                p2: host3(fx3(p[1], frac)),
                p3: host3(fx3(p[2], frac)),
            },
        }
    }
}

fn host3(v: [Fx; 3]) -> DVec3 {
    DVec3::new(v[0].to_host(), v[1].to_host(), v[2].to_host())
}

/// A register's value as stored between tests: at most [`crate::arith::signals::MAX_WIDTH`]
/// bits, so an `i64`, with its group's fraction bits beside it (kept compact: a ray or an
/// ObjectCache entry is copied through the model's FIFOs).
fn stored(v: Fx) -> i64 {
    v.raw as i64
}

fn fx(raw: i64, frac: u8) -> Fx {
    Fx {
        raw: i128::from(raw),
        frac: u32::from(frac),
    }
}

fn fx3(raw: [i64; 3], frac: u8) -> [Fx; 3] {
    raw.map(|r| fx(r, frac))
}

/// A host vector into a ray or shape register (each component as [`from_host`]).
fn load3(v: DVec3, r: Reg, k: &mut Ctx) -> [i64; 3] {
    [v.x, v.y, v.z].map(|x| stored(from_host(x, r, k)))
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum ShapeRegs {
    /// Centre and radius, both in `shape`.
    Sphere {
        center: [i64; 3],
        radius: i64,
        frac: u8,
    },
    /// Normal in `normal`, distance in `shape`.
    Plane {
        normal: [i64; 3],
        distance: i64,
        frac: [u8; 2],
    },
    /// Vertices in `shape` (held, not tested: the module docs).
    Triangle { p: [[i64; 3]; 3], frac: u8 },
}

/// A ray in the datapath's registers (`origin`, `dir`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MixedRay {
    origin: [i64; 3],
    dir: [i64; 3],
    frac: [u8; 2],
}

impl MixedRay {
    /// As the words of a [`crate::datapath::DpRay`]: each register's value (at most 64 bits)
    /// as a word, and the fraction bits of `origin` and `dir`.
    pub(crate) fn to_words(self) -> ([u64; 3], [u64; 3], [u8; 2]) {
        (
            self.origin.map(|x| x as u64),
            self.dir.map(|x| x as u64),
            self.frac,
        )
    }

    /// The inverse of [`MixedRay::to_words`].
    pub(crate) fn from_words(origin: [u64; 3], dir: [u64; 3], frac: [u8; 2]) -> MixedRay {
        MixedRay {
            origin: origin.map(|w| w as i64),
            dir: dir.map(|w| w as i64),
            frac,
        }
    }

    /// The ray as the registers hold it, back in host `f64`.
    pub fn to_host(&self) -> Ray {
        Ray {
            origin: host3(fx3(self.origin, self.frac[0])),
            dir: host3(fx3(self.dir, self.frac[1])),
        }
    }
}

/// The intersect test with a format per signal group (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MixedDatapath {
    formats: SignalFormats,
    algorithm: Algorithm,
    regs: [Reg; SIGNALS],
    t_min_sphere: Fx,
    t_min_plane: Fx,
    t_max: Fx,
    tolerance: Fx,
}

impl MixedDatapath {
    /// The datapath for `formats` and `algorithm`, with the default depth bounds
    /// (`t_min` = [`crate::datapath::DEPTH_TOLERANCE`], `t_max = +inf`) and the parallel
    /// tolerance `4·2^-F_den`.
    pub fn new(formats: SignalFormats, algorithm: Algorithm) -> MixedDatapath {
        let regs = Signal::ALL.map(|s| {
            let f = formats.get(s);
            if s.is_wide(algorithm) {
                Reg {
                    width: (2 * f.width() + 2).min(128),
                    frac: 2 * f.frac_bits(),
                    signal: s,
                }
            } else {
                Reg {
                    width: f.width(),
                    frac: f.frac_bits(),
                    signal: s,
                }
            }
        });
        let mut scratch = SignalCounters::default();
        let mut k = Ctx { c: &mut scratch };
        let t = regs[Signal::T.index()];
        let den = regs[Signal::Den.index()];
        let b = Bounds::for_format(crate::arith::format::Format::F64);
        let res = (2f64).powi(-(t.frac as i32));
        let round = |x: f64, up: bool| {
            if !x.is_finite() {
                x
            } else {
                let q = x / res;
                (if up { q.ceil() } else { q.floor() }) * res
            }
        };
        let tolerance = 4.0 * (2f64).powi(-(den.frac as i32));
        MixedDatapath {
            formats,
            algorithm,
            regs,
            t_min_sphere: from_host(round(b.t_min, false), t, &mut k),
            t_min_plane: from_host(round(b.t_min, true), t, &mut k),
            t_max: from_host(round(b.t_max, false), t, &mut k),
            tolerance: from_host(tolerance, den, &mut k),
        }
    }

    /// The same datapath accepting sphere roots beyond `t_min` and plane depths from it on
    /// (rounded to `t`'s grid as [`crate::datapath::Datapath::with_t_range`] does).
    pub fn with_t_min(self, t_min: f64) -> MixedDatapath {
        let t = self.r(Signal::T);
        let res = (2f64).powi(-(t.frac as i32));
        let mut scratch = SignalCounters::default();
        let mut k = Ctx { c: &mut scratch };
        let (down, up) = if t_min.is_finite() {
            ((t_min / res).floor() * res, (t_min / res).ceil() * res)
        } else {
            (t_min, t_min)
        };
        MixedDatapath {
            t_min_sphere: from_host(down, t, &mut k),
            t_min_plane: from_host(up, t, &mut k),
            ..self
        }
    }

    /// The formats.
    pub fn formats(&self) -> SignalFormats {
        self.formats
    }

    /// The ray-sphere algorithm.
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    fn r(&self, s: Signal) -> Reg {
        self.regs[s.index()]
    }

    /// Converts a host shape into its registers (`shape`, `normal`).
    pub fn load_shape(&self, shape: &Shape, c: &mut SignalCounters) -> MixedShape {
        let mut k = Ctx { c };
        let sh = self.r(Signal::Shape);
        let nr = self.r(Signal::Normal);
        let kind = match *shape {
            Shape::Sphere { center, radius } => ShapeRegs::Sphere {
                center: load3(center, sh, &mut k),
                radius: stored(from_host(radius, sh, &mut k)),
                frac: sh.frac as u8,
            },
            Shape::Plane { normal, distance } => ShapeRegs::Plane {
                normal: load3(normal, nr, &mut k),
                distance: stored(from_host(distance, sh, &mut k)),
                frac: [nr.frac as u8, sh.frac as u8],
            },
            Shape::Triangle { p1, p2, p3 } => ShapeRegs::Triangle {
                p: [p1, p2, p3].map(|v| load3(v, sh, &mut k)),
                frac: sh.frac as u8,
            },
        };
        MixedShape { kind }
    }

    /// Converts a host ray into its registers (`origin`, `dir`).
    pub fn load_ray(&self, ray: &Ray, c: &mut SignalCounters) -> MixedRay {
        let mut k = Ctx { c };
        let (o, d) = (self.r(Signal::Origin), self.r(Signal::Dir));
        MixedRay {
            origin: load3(ray.origin, o, &mut k),
            dir: load3(ray.dir, d, &mut k),
            frac: [o.frac as u8, d.frac as u8],
        }
    }

    /// The intersect test, with where it was decided.
    pub fn intersect_outcome(
        &self,
        ray: &MixedRay,
        shape: &MixedShape,
        c: &mut SignalCounters,
    ) -> Outcome {
        let mut k = Ctx { c };
        let mut discarded = 0;
        let o = fx3(ray.origin, ray.frac[0]);
        let d = fx3(ray.dir, ray.frac[1]);
        let decided = match shape.kind {
            ShapeRegs::Sphere {
                center,
                radius,
                frac,
            } => self
                .sphere(
                    o,
                    d,
                    fx3(center, frac),
                    fx(radius, frac),
                    &mut k,
                    &mut discarded,
                )
                .map(|t| (t, ShapeTag::Sphere)),
            ShapeRegs::Plane {
                normal,
                distance,
                frac,
            } => self
                .plane(
                    o,
                    d,
                    fx3(normal, frac[0]),
                    fx(distance, frac[1]),
                    &mut k,
                    &mut discarded,
                )
                .map(|t| (t, ShapeTag::Plane)),
            ShapeRegs::Triangle { .. } => {
                // Not modeled per signal group (module docs): counted invalid, a miss.
                k.of(Signal::T).invalid += 1;
                Err(Miss::Parallel)
            }
        };
        let hit = decided.map(|(t, tag)| {
            let pr = self.r(Signal::Point);
            let p: [Fx; 3] = std::array::from_fn(|i| {
                let s = addsub(o[i], mul(t, d[i]), false, Signal::Point, &mut k);
                reg(s, pr, &mut k)
            });
            Hit {
                t: t.to_host(),
                point: DVec3::new(p[0].to_host(), p[1].to_host(), p[2].to_host()),
                shape: tag,
            }
        });
        Outcome::of(hit, discarded)
    }

    /// The intersect test's hit.
    pub fn intersect(
        &self,
        ray: &MixedRay,
        shape: &MixedShape,
        c: &mut SignalCounters,
    ) -> Option<Hit> {
        self.intersect_outcome(ray, shape, c).hit
    }

    fn pick(&self, t0: Fx, t1: Fx) -> Result<Fx, Miss> {
        let (lo, hi) = if t1.raw < t0.raw { (t1, t0) } else { (t0, t1) };
        let (tmin, tmax) = (self.t_min_sphere.raw, self.t_max.raw);
        if lo.raw > tmin && lo.raw <= tmax {
            Ok(lo)
        } else if hi.raw > tmin && hi.raw <= tmax {
            Ok(hi)
        } else {
            Err(Miss::DepthOutOfRange)
        }
    }

    fn sphere(
        &self,
        o: [Fx; 3],
        d: [Fx; 3],
        center: [Fx; 3],
        r: Fx,
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        use Signal as G;
        let mr = self.r(G::M);
        let m: [Fx; 3] = std::array::from_fn(|i| {
            let x = addsub(o[i], center[i], true, G::M, k);
            reg(x, mr, k)
        });
        let b = reg(dot_wide(m, d, G::B, k), self.r(G::B), k);
        let r2 = mul(r, r);
        let tr = self.r(G::T);
        match self.algorithm {
            Algorithm::Textbook => {
                let mm = dot_wide(m, m, G::C, k);
                let cc = reg(addsub(mm, r2, true, G::C, k), self.r(G::C), k);
                if cc.raw > 0 && b.raw > 0 {
                    return Err(Miss::OutsidePointingAway);
                }
                let disc = reg(addsub(mul(b, b), cc, true, G::Disc, k), self.r(G::Disc), k);
                if disc.raw < 0 {
                    return Err(Miss::NegativeDiscriminant);
                }
                let s = sqrt(disc, self.r(G::Sqrt), k);
                let nb = neg(b, self.r(G::B), k);
                let t0 = reg(addsub(nb, s, true, G::T, k), tr, k);
                let t1 = reg(addsub(nb, s, false, G::T, k), tr, k);
                self.pick(t0, t1)
            }
            Algorithm::Robust => {
                let vr = self.r(G::V);
                let v: [Fx; 3] = std::array::from_fn(|i| {
                    let x = addsub(m[i], mul(b, d[i]), true, G::V, k);
                    reg(x, vr, k)
                });
                let vv = dot_wide(v, v, G::Disc, k);
                let disc = reg(addsub(r2, vv, true, G::Disc, k), self.r(G::Disc), k);
                if disc.raw < 0 {
                    return Err(Miss::NegativeDiscriminant);
                }
                let mm = dot_wide(m, m, G::C, k);
                let cw = reg(addsub(mm, r2, true, G::C, k), self.r(G::C), k);
                if cw.raw > 0 && b.raw > 0 {
                    return Err(Miss::OutsidePointingAway);
                }
                let s = sqrt(disc, self.r(G::Sqrt), k);
                let qr = self.r(G::Q);
                let nb = neg(b, self.r(G::B), k);
                let q = reg(addsub(nb, s, b.raw >= 0, G::Q, k), qr, k);
                if q.raw == 0 {
                    let z = Fx::zero(tr.frac);
                    return self.pick(z, z);
                }
                let t1 = reg(q, tr, k);
                let before = k.of(G::T).overflows;
                let t0 = div(cw, q, tr, k);
                if k.of(G::T).overflows != before {
                    // As the uniform datapath: c/q beyond t's range, only t1 = q counts.
                    k.of(G::T).overflows = before;
                    *discarded += 1;
                    return self.pick(t1, t1);
                }
                self.pick(t0, t1)
            }
        }
    }

    fn plane(
        &self,
        o: [Fx; 3],
        d: [Fx; 3],
        normal: [Fx; 3],
        distance: Fx,
        k: &mut Ctx,
        discarded: &mut u32,
    ) -> Result<Fx, Miss> {
        use Signal as G;
        let dr = self.r(G::Den);
        let den = reg(dot_wide(normal, d, G::Den, k), dr, k);
        let abs = if den.raw < 0 { neg(den, dr, k) } else { den };
        if abs.raw < self.tolerance.raw {
            return Err(Miss::Parallel);
        }
        let no = dot_wide(normal, o, G::Num, k);
        let num = reg(addsub(distance, no, true, G::Num, k), self.r(G::Num), k);
        let before = k.of(G::T).overflows;
        let t = div(num, den, self.r(G::T), k);
        if k.of(G::T).overflows != before {
            k.of(G::T).overflows = before;
            *discarded += 1;
            return Err(Miss::DepthOutOfRange);
        }
        if t.raw >= self.t_min_plane.raw && t.raw <= self.t_max.raw {
            Ok(t)
        } else {
            Err(Miss::DepthOutOfRange)
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    use super::*;
    use crate::arith::format::{FixedFormat, Format};
    use crate::datapath::Datapath;

    fn random_unit(rng: &mut Pcg64) -> DVec3 {
        loop {
            let v = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let l = v.length();
            if l > 0.1 && l < 1.0 {
                return v / l;
            }
        }
    }

    /// Every uniform fixed format, both algorithms, seeded random rays and shapes (near and
    /// far, some overflowing the narrow formats): the same hits, misses and counter totals as
    /// the uniform datapath.
    #[test]
    fn uniform_is_the_uniform_datapath() {
        let seed = 0x7u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut with_exceptions = 0;
        let mut hits = 0;
        for ff in FixedFormat::ALL {
            for alg in Algorithm::ALL {
                let dp = Datapath::new(Format::Fixed(ff), alg);
                let mx = MixedDatapath::new(SignalFormats::uniform(ff), alg);
                for i in 0..400 {
                    let scale: f64 = [1.0, 30.0, 300.0, 5000.0][i % 4];
                    let ray = Ray::new(
                        DVec3::new(
                            rng.random_range(-scale..scale),
                            rng.random_range(-scale..scale),
                            rng.random_range(-scale..scale),
                        ),
                        random_unit(&mut rng),
                    );
                    let shape = if rng.random_bool(0.5) {
                        let aim = ray.origin + ray.dir * rng.random_range(0.0..scale * 2.0);
                        Shape::Sphere {
                            center: aim
                                + DVec3::new(
                                    rng.random_range(-1.0..1.0),
                                    rng.random_range(-1.0..1.0),
                                    rng.random_range(-1.0..1.0),
                                ),
                            radius: rng.random_range(0.1..scale.max(2.0)),
                        }
                    } else {
                        Shape::Plane {
                            normal: random_unit(&mut rng),
                            distance: rng.random_range(-scale..scale),
                        }
                    };
                    let mut c = Counters::default();
                    let want = dp.test_outcome(&ray, &shape, &mut c);
                    let mut g = SignalCounters::default();
                    let (r, s) = (mx.load_ray(&ray, &mut g), mx.load_shape(&shape, &mut g));
                    let got = mx.intersect_outcome(&r, &s, &mut g);
                    with_exceptions += usize::from(c.any());
                    hits += usize::from(want.hit.is_some());
                    assert_eq!(
                        (got, g.total()),
                        (want, c),
                        "seed {seed:#x}, {ff} {alg}, case {i}: {ray:?} {shape:?}"
                    );
                }
            }
        }
        // The cases reach both hits and counted exceptions.
        assert!(
            with_exceptions > 100 && hits > 1000,
            "{with_exceptions} {hits}"
        );
    }

    /// Seeded random word lengths (1 to 64 bits) and random rays and shapes at any scale:
    /// never a panic, every hit's depth and point finite and within `t`'s and `point`'s
    /// ranges.
    #[test]
    fn random_word_lengths_are_safe() {
        use crate::arith::signals::SignalFormat;
        let seed = 0x51u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        for case in 0..300 {
            let f = SignalFormats::from_array(Signal::ALL.map(|_| {
                let i = rng.random_range(1..=40u32);
                let frac = rng.random_range(0..=64 - i);
                SignalFormat::new(i, frac).unwrap()
            }));
            let alg = Algorithm::ALL[case % 2];
            let mx = MixedDatapath::new(f, alg);
            let scale = [1e-3, 1.0, 1e3, 1e9][case % 4];
            let ray = Ray::new(
                DVec3::new(
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                    rng.random_range(-scale..scale),
                ),
                random_unit(&mut rng),
            );
            let shape = if case % 3 == 0 {
                Shape::Plane {
                    normal: random_unit(&mut rng),
                    distance: rng.random_range(-scale..scale),
                }
            } else {
                Shape::Sphere {
                    center: ray.origin + ray.dir * rng.random_range(0.0..2.0 * scale),
                    radius: rng.random_range(0.0..scale),
                }
            };
            let mut g = SignalCounters::default();
            let (r, s) = (mx.load_ray(&ray, &mut g), mx.load_shape(&shape, &mut g));
            if let Some(h) = mx.intersect(&r, &s, &mut g) {
                let lim = |s: Signal| (2f64).powi(f.get(s).int_bits() as i32 - 1);
                assert!(
                    h.t.is_finite() && h.t.abs() <= lim(Signal::T),
                    "seed {seed:#x}, case {case}: {f:?} {h:?}"
                );
                assert!(
                    h.point.abs().max_element() <= lim(Signal::Point),
                    "seed {seed:#x}, case {case}: {f:?} {h:?}"
                );
            }
        }
    }

    #[test]
    fn narrow_groups_count_where_they_saturate() {
        let mut f = SignalFormats::uniform(FixedFormat::Q16_16);
        f.set(
            Signal::M,
            crate::arith::signals::SignalFormat::new(4, 12).unwrap(),
        );
        let mx = MixedDatapath::new(f, Algorithm::Robust);
        let mut g = SignalCounters::default();
        let ray = mx.load_ray(&Ray::new(DVec3::ZERO, DVec3::Z), &mut g);
        let near = mx.load_shape(
            &Shape::Sphere {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 1.0,
            },
            &mut g,
        );
        assert_eq!(mx.intersect(&ray, &near, &mut g).unwrap().t, 4.0);
        assert_eq!(g.total(), Counters::default());
        // m = -20 does not fit q4.12 ([-8, 8)): counted in `m`, nowhere else.
        let far = mx.load_shape(
            &Shape::Sphere {
                center: DVec3::new(0.0, 0.0, 20.0),
                radius: 1.0,
            },
            &mut g,
        );
        let _ = mx.intersect(&ray, &far, &mut g);
        assert_eq!(g.get(Signal::M).overflows, 1);
        assert_eq!(g.total().overflows, 1);
    }
}
