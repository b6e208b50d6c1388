//! Raw records: what the parser read, every value with its source span, before validation.

use glam::DVec3;

use super::description::{Light, Rgb};
use super::error::Span;

/// A value and where it came from.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sp<T> {
    pub v: T,
    pub span: Span,
}

/// Expression values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Value {
    Float(f64),
    Vector(DVec3),
    Color(DVec3),
}

impl Value {
    pub(super) fn type_name(&self) -> &'static str {
        match self {
            Value::Float(_) => "a number",
            Value::Vector(_) => "a vector",
            Value::Color(_) => "a color",
        }
    }
}

#[derive(Debug, Default)]
pub(crate) struct RawCamera {
    pub(super) keyword: Option<Span>,
    pub(super) location: Option<Sp<DVec3>>,
    pub(super) look_at: Option<Sp<DVec3>>,
    pub(super) angle: Option<Sp<f64>>,
    pub(super) right: Option<Sp<DVec3>>,
    pub(super) up: Option<Sp<DVec3>>,
    pub(super) sky: Option<Sp<DVec3>>,
    pub(super) direction: Option<Sp<DVec3>>,
}

#[derive(Debug)]
pub(crate) enum RawShape {
    Sphere {
        center: Sp<DVec3>,
        radius: Sp<f64>,
    },
    Plane {
        normal: Sp<DVec3>,
        distance: Sp<f64>,
    },
}

#[derive(Debug, Default)]
pub(crate) struct RawFinish {
    pub(super) ambient: Option<Sp<Rgb>>,
    pub(super) diffuse: Option<Sp<f64>>,
    pub(super) phong: Option<Sp<f64>>,
    pub(super) phong_size: Option<Sp<f64>>,
}

#[derive(Debug)]
pub(crate) struct RawObject {
    pub(super) shape: RawShape,
    pub(super) pigment: Option<Sp<Rgb>>,
    pub(super) finish: RawFinish,
}

/// The parse result before validation.
#[derive(Debug, Default)]
pub(crate) struct RawScene {
    pub(super) gamma: Option<Sp<f64>>,
    pub(super) camera: RawCamera,
    pub(super) lights: Vec<Light>,
    pub(super) objects: Vec<RawObject>,
    pub(super) background: Option<Sp<Rgb>>,
}
