//! The datapath's registers: a ray ([`DpRay`]) and a shape ([`DpShape`], an ObjectCache entry)
//! as raw words of the format, and the conversions between words, scalars and host values.

use glam::DVec3;

use crate::arith::counters::Counters;
use crate::arith::format::Format;
use crate::arith::scalar::{with_scalar, Scalar};
use crate::geom::{Ray, Shape, ShapeTag};

use super::mixed::{MixedRay, MixedShape};
use super::triangle::{TriangleRegs, TriangleSetup};

/// A ray in the datapath's format (raw register words), or in a format per signal group (a
/// per-signal [`crate::datapath::Datapath`]: the words hold the groups' values and
/// `signal_fracs` their fraction bits, so a ray is as small either way).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DpRay {
    pub(crate) format: Format,
    pub(crate) origin: [u64; 3],
    pub(crate) dir: [u64; 3],
    /// Per group: the fraction bits of `origin` and `dir`.
    pub(crate) signal_fracs: Option<[u8; 2]>,
}

impl DpRay {
    /// The format the ray was loaded in.
    pub fn format(&self) -> Format {
        self.format
    }

    /// The ray as the datapath holds it, back in host `f64` (exact).
    pub fn to_host(&self) -> Ray {
        if let Some(f) = self.signal_fracs {
            return MixedRay::from_words(self.origin, self.dir, f).to_host();
        }
        with_scalar!(self.format, S => Ray {
            origin: host3::<S>(self.origin),
            dir: host3::<S>(self.dir),
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum DpShapeKind {
    Sphere {
        center: [u64; 3],
        radius: u64,
    },
    Plane {
        normal: [u64; 3],
        distance: u64,
    },
    /// The host's [`TriangleSetup`]: vertices, normal, distance, dominant axis.
    Triangle {
        p: [[u64; 3]; 3],
        normal: [u64; 3],
        distance: u64,
        axis: u8,
    },
}

/// A shape in the datapath's format (an ObjectCache entry).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DpShape {
    pub(crate) format: Format,
    pub(crate) kind: DpShapeKind,
    /// Loaded by a per-signal datapath: the fraction bits of the words (`shape` twice for a
    /// sphere; `normal`, `shape` for a plane or a triangle).
    pub(crate) signal_fracs: Option<[u8; 2]>,
}

impl DpShape {
    /// Which shape path tests it.
    pub fn tag(&self) -> ShapeTag {
        match self.kind {
            DpShapeKind::Sphere { .. } => ShapeTag::Sphere,
            DpShapeKind::Plane { .. } => ShapeTag::Plane,
            DpShapeKind::Triangle { .. } => ShapeTag::Triangle,
        }
    }

    /// The format the shape was loaded in.
    pub fn format(&self) -> Format {
        self.format
    }

    /// The shape as the datapath holds it, back in host `f64` (exact; a triangle's vertices
    /// in the order of its [`TriangleSetup`]).
    pub fn to_host(&self) -> Shape {
        if let Some(f) = self.signal_fracs {
            return MixedShape::from_words(self.kind, f).to_host();
        }
        with_scalar!(self.format, S => match self.kind {
            DpShapeKind::Sphere { center, radius } => Shape::Sphere {
                center: host3::<S>(center),
                radius: S::from_word(radius).to_host(),
            },
            DpShapeKind::Plane { normal, distance } => Shape::Plane {
                normal: host3::<S>(normal),
                distance: S::from_word(distance).to_host(),
            },
            DpShapeKind::Triangle { p, .. } => Shape::Triangle {
                p1: host3::<S>(p[0]),
                p2: host3::<S>(p[1]),
                p3: host3::<S>(p[2]),
            },
        })
    }
}

#[inline]
pub(crate) fn words<S: Scalar>(v: DVec3, c: &mut Counters) -> [u64; 3] {
    [
        S::from_host(v.x, c).to_word(),
        S::from_host(v.y, c).to_word(),
        S::from_host(v.z, c).to_word(),
    ]
}

#[inline]
pub(crate) fn vec_of<S: Scalar>(w: [u64; 3]) -> [S; 3] {
    [S::from_word(w[0]), S::from_word(w[1]), S::from_word(w[2])]
}

pub(crate) fn host3<S: Scalar>(w: [u64; 3]) -> DVec3 {
    let v = vec_of::<S>(w);
    DVec3::new(v[0].to_host(), v[1].to_host(), v[2].to_host())
}

/// A triangle's ObjectCache words in format `S` (the ShapeLoader: the host's setup rounded to
/// nearest, as every value it loads).
pub(crate) fn triangle_words<S: Scalar>(
    p1: DVec3,
    p2: DVec3,
    p3: DVec3,
    c: &mut Counters,
) -> DpShapeKind {
    let s = TriangleSetup::of(p1, p2, p3);
    DpShapeKind::Triangle {
        p: s.p.map(|v| words::<S>(v, c)),
        normal: words::<S>(s.normal, c),
        distance: S::from_host(s.distance, c).to_word(),
        axis: s.axis,
    }
}

/// The registers of a triangle's words.
#[inline]
pub(crate) fn triangle_regs<S: Scalar>(
    p: [[u64; 3]; 3],
    normal: [u64; 3],
    distance: u64,
    axis: u8,
) -> TriangleRegs<S> {
    TriangleRegs {
        p: p.map(vec_of::<S>),
        normal: vec_of::<S>(normal),
        distance: S::from_word(distance),
        axis,
    }
}
