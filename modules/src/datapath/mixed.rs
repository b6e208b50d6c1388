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
//! Triangles are tested as [`crate::datapath::triangle`] tests them (`textbook`, POV-Ray
//! 3.7's test; `robust`, the watertight one), a register per group of the triangle path
//! (`edge`; `rcp`, `shear`, `rel`, `sheared`, `uvw`, `det`, `z`; the table of
//! [`crate::arith::signals`]): comparisons and sign tests on exact products and sums
//! (`textbook`'s edge tests; `robust`'s edge functions and determinant) before any register
//! cuts them, as the uniform datapath decides them on its accumulator (test
//! `uniform_triangles_are_the_uniform_datapath`).
//!
//! Where a depth is beyond `t`'s range (a plane almost parallel to the ray, robust's `c/q` for
//! a small `q`) the divider's overflow is a miss (robust keeps `t1 = q`), as in the uniform
//! datapath, and is counted apart ([`crate::datapath::Outcome::overflows_discarded`]).

use glam::DVec3;

use crate::algorithm::Algorithm;
use crate::arith::counters::Counters;
use crate::datapath::registers::DpShapeKind;
use crate::datapath::triangle::TriangleSetup;
use crate::datapath::{Bounds, Outcome};
use crate::geom::{Hit, Ray, Shape, ShapeTag};

use crate::arith::signals::{Signal, SignalFormats, SIGNALS};

pub(crate) mod camera;
mod emulation;

pub use camera::MixedCamera;
pub use slab::MixedSlab;
pub mod slab;
mod sphere_plane;
mod triangle;

use emulation::{addsub, from_host, fx, fx3, host3, load3, mul, reg, stored, Ctx, Fx, Reg};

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

/// A shape in the datapath's registers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MixedShape {
    kind: ShapeRegs,
}

impl MixedShape {
    /// As the words of a [`crate::datapath::DpShape`] and the fraction bits beside them
    /// (`shape` twice for a sphere; `normal`, `shape` for a plane or a triangle).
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
            ShapeRegs::Triangle {
                p,
                normal,
                distance,
                axis,
                frac,
            } => (
                DpShapeKind::Triangle {
                    p: p.map(w),
                    normal: w(normal),
                    distance: distance as u64,
                    axis,
                },
                frac,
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
            DpShapeKind::Triangle {
                p,
                normal,
                distance,
                axis,
            } => ShapeRegs::Triangle {
                p: p.map(r),
                normal: r(normal),
                distance: distance as i64,
                axis,
                frac,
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
            ShapeRegs::Triangle { p, frac, .. } => Shape::Triangle {
                p1: host3(fx3(p[0], frac[1])),
                p2: host3(fx3(p[1], frac[1])),
                p3: host3(fx3(p[2], frac[1])),
            },
        }
    }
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
    /// The host's [`TriangleSetup`]: vertices and distance in `shape`, normal in `normal`.
    Triangle {
        p: [[i64; 3]; 3],
        normal: [i64; 3],
        distance: i64,
        axis: u8,
        frac: [u8; 2],
    },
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

    /// The same datapath with another parallel tolerance: `|N·D|` below it is parallel. It is
    /// a constant of the `den` group, so it is brought to that group's format (rounded to
    /// nearest, saturated).
    pub fn with_parallel_tolerance(self, parallel_tolerance: f64) -> MixedDatapath {
        let mut scratch = SignalCounters::default();
        let mut k = Ctx { c: &mut scratch };
        MixedDatapath {
            tolerance: from_host(parallel_tolerance, self.r(Signal::Den), &mut k),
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
            Shape::Triangle { p1, p2, p3 } => {
                let s = TriangleSetup::of(p1, p2, p3);
                ShapeRegs::Triangle {
                    p: s.p.map(|v| load3(v, sh, &mut k)),
                    normal: load3(s.normal, nr, &mut k),
                    distance: stored(from_host(s.distance, sh, &mut k)),
                    axis: s.axis,
                    frac: [nr.frac as u8, sh.frac as u8],
                }
            }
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
            ShapeRegs::Triangle {
                p,
                normal,
                distance,
                axis,
                frac,
            } => {
                let regs = triangle::TriangleFx {
                    p: p.map(|v| fx3(v, frac[1])),
                    normal: fx3(normal, frac[0]),
                    distance: fx(distance, frac[1]),
                    axis,
                };
                self.triangle(o, d, &regs, &mut k, &mut discarded)
                    .map(|t| (t, ShapeTag::Triangle))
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
}

#[cfg(test)]
mod tests;
