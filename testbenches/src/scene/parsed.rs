//! An object as parsed, before it is placed in the scene: its kind (a primitive, a mesh, CSG,
//! a light inside CSG), its transforms so far, its texture already placed, its interior and
//! modifiers.

use std::sync::Arc;

use super::description::{Interior, Light, ObjectFlags, TextureDef};
use super::error::Span;
use super::material::transform_texture;
use super::mesh::TriangleMesh;
use crate::geometry::{Primitive, Transform};

/// The CSG operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CsgOp {
    Union,
    Merge,
    Intersection,
    Difference,
}

/// What an object is.
#[derive(Clone, Debug)]
pub(crate) enum ObjKind {
    Primitive(Primitive),
    /// `mesh`/`mesh2`: triangles stored once, shared by every copy of the object.
    Mesh(Arc<TriangleMesh>),
    Csg(CsgOp, Vec<ObjectDef>),
    Light(Light),
}

/// An object before it is placed in the scene.
#[derive(Clone, Debug)]
pub(crate) struct ObjectDef {
    pub kind: ObjKind,
    /// From the object's space to its parent's (all transforms so far, in order).
    pub transform: Option<Transform>,
    /// Already placed in the parent's space.
    pub texture: Option<TextureDef>,
    pub interior: Option<Interior>,
    pub inverse: bool,
    pub clipped_by: Vec<ObjectDef>,
    pub bounded_by: Option<Box<ObjectDef>>,
    pub flags: ObjectFlags,
    /// Where the object's statement starts.
    pub span: Span,
}

impl ObjectDef {
    pub(crate) fn new(kind: ObjKind, span: Span) -> ObjectDef {
        ObjectDef {
            kind,
            transform: None,
            texture: None,
            interior: None,
            inverse: false,
            clipped_by: Vec::new(),
            bounded_by: None,
            flags: ObjectFlags::default(),
            span,
        }
    }

    /// Applies a transform after everything so far.
    pub fn transform(&mut self, t: &Transform) {
        self.transform = Some(match &self.transform {
            Some(old) => old.then(t),
            None => *t,
        });
        if let Some(tex) = &mut self.texture {
            transform_texture(tex, t);
        }
    }
}
