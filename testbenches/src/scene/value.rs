//! The values of the scene language: what an expression yields and what an identifier holds.

use std::cell::RefCell;
use std::rc::Rc;

use super::description::{
    Camera, ColorMapDef, Finish, Interior, Light, NormalDef, PigmentDef, TextureDef,
};
use super::error::Span;
use super::parsed::ObjectDef;
use crate::geometry::Transform;

/// Largest number of elements an array may have (all dimensions together): a scene that asks
/// for more is an error, not an allocation.
pub(crate) const MAX_ARRAY_ELEMENTS: usize = 1 << 24;

/// A float, vector or colour: up to five components. Vectors have 2 to 5 (`<u,v>`,
/// `<x,y,z>`, `<x,y,z,t>`, 5); colours always 5 (red, green, blue, filter, transmit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Num {
    pub v: [f64; 5],
    /// 1 for a float, 2 to 5 for a vector.
    pub n: u8,
    pub color: bool,
}

impl Num {
    pub fn float(f: f64) -> Num {
        Num {
            v: [f, 0.0, 0.0, 0.0, 0.0],
            n: 1,
            color: false,
        }
    }

    pub fn vec3(x: f64, y: f64, z: f64) -> Num {
        Num {
            v: [x, y, z, 0.0, 0.0],
            n: 3,
            color: false,
        }
    }

    pub fn color(v: [f64; 5]) -> Num {
        Num {
            v,
            n: 5,
            color: true,
        }
    }

    pub fn is_float(&self) -> bool {
        self.n == 1 && !self.color
    }

    /// This value with `n` components: a float is promoted to every component (POV-Ray's rule);
    /// a shorter vector is padded with zeros.
    pub fn promote(&self, n: u8) -> Num {
        if self.n >= n {
            return *self;
        }
        let mut v = self.v;
        if self.n == 1 {
            for c in v.iter_mut().take(n as usize).skip(1) {
                *c = self.v[0];
            }
        }
        Num {
            v,
            n,
            color: self.color,
        }
    }
}

/// A macro: where its body starts, its parameters, and where it was declared.
#[derive(Debug)]
pub(crate) struct Macro {
    pub name: Rc<str>,
    pub params: Vec<Rc<str>>,
    /// The tokens of the file the macro is declared in, and the position of its body.
    pub file_tokens: Rc<Vec<super::lexer::Token>>,
    pub body: usize,
    pub span: Span,
}

/// An array of any dimensions, elements in row-major order, `None` until assigned.
#[derive(Debug)]
pub(crate) struct Array {
    pub dims: Vec<usize>,
    pub data: Vec<Option<Value>>,
}

/// What an identifier holds or an expression yields.
#[derive(Clone, Debug)]
pub(crate) enum Value {
    Num(Num),
    Str(Rc<str>),
    Array(Rc<RefCell<Array>>),
    Object(Rc<ObjectDef>),
    Texture(Rc<TextureDef>),
    Pigment(Rc<PigmentDef>),
    Finish(Rc<Finish>),
    Normal(Rc<NormalDef>),
    Interior(Rc<Interior>),
    Material(Rc<(Option<TextureDef>, Option<Interior>)>),
    ColorMap(Rc<ColorMapDef>),
    Transform(Rc<Transform>),
    Camera(Rc<Camera>),
    SkySphere(Rc<Vec<PigmentDef>>),
    Light(Rc<Light>),
    Macro(Rc<Macro>),
    /// A construct parsed only so the scene can name it (a function, a spline): using it is
    /// an error naming the construct.
    Unsupported(&'static str),
}

impl Value {
    /// How an error message names the value's type.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Num(n) if n.color => "a color",
            Value::Num(n) if n.n == 1 => "a float",
            Value::Num(_) => "a vector",
            Value::Str(_) => "a string",
            Value::Array(_) => "an array",
            Value::Object(_) => "an object",
            Value::Texture(_) => "a texture",
            Value::Pigment(_) => "a pigment",
            Value::Finish(_) => "a finish",
            Value::Normal(_) => "a normal",
            Value::Interior(_) => "an interior",
            Value::Material(_) => "a material",
            Value::ColorMap(_) => "a color_map",
            Value::Transform(_) => "a transform",
            Value::Camera(_) => "a camera",
            Value::SkySphere(_) => "a sky_sphere",
            Value::Light(_) => "a light_source",
            Value::Macro(_) => "a macro",
            Value::Unsupported(what) => what,
        }
    }
}
