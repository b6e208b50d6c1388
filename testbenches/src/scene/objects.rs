//! The objects the accelerator tests, in source order: single shapes, and meshes whose
//! triangles are each one object but are stored once ([`TriangleMesh`]), with the mesh's
//! texture, interior and flags once.
//!
//! An object's index is its place in the scene's order (a mesh's triangles are consecutive),
//! the id the accelerator answers with; [`Objects::get`] finds the entry holding it by a
//! binary search over the entries' first ids.
//!
//! ```
//! use std::sync::Arc;
//! use glam::DVec3;
//! use modules::geom::Shape;
//! use testbenches::scene::{Interior, MeshBuilder, Object, ObjectFlags, Objects};
//! let ball = Object {
//!     shape: Shape::Sphere { center: DVec3::ZERO, radius: 1.0 },
//!     texture: 0,
//!     interior: Interior::default(),
//!     flags: ObjectFlags::default(),
//! };
//! let mut m = MeshBuilder::default();
//! let v = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE].map(|p| m.vertex(p));
//! m.mesh.push_flat([v[0], v[1], v[2]]);
//! m.mesh.push_flat([v[1], v[2], v[3]]);
//! let mut objects = Objects::default();
//! objects.push(ball);
//! objects.push_mesh(Arc::new(m.finish()), 1, Interior::default(), ObjectFlags::default());
//! objects.push(ball);
//! assert_eq!(objects.len(), 4);
//! assert_eq!(objects.get(2).unwrap().shape, Shape::Triangle { p1: DVec3::Y, p2: DVec3::Z, p3: DVec3::ONE });
//! assert_eq!(objects.get(2).unwrap().texture, 1);
//! assert_eq!(objects.get(3), Some(ball));
//! assert_eq!(objects.get(4), None);
//! ```

use std::sync::Arc;

use glam::DVec3;
use modules::geom::Shape;

use super::mesh::TriangleMesh;

/// `interior { ... }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interior {
    /// Index of refraction (default 1: no bending).
    pub ior: f64,
    /// `fade_distance` (0: no fading).
    pub fade_distance: f64,
    /// `fade_power` (0: no fading).
    pub fade_power: f64,
    /// `fade_color`, RGB (default black).
    pub fade_color: DVec3,
}

impl Default for Interior {
    fn default() -> Self {
        Interior {
            ior: 1.0,
            fade_distance: 0.0,
            fade_power: 0.0,
            fade_color: DVec3::ZERO,
        }
    }
}

/// Object flags that shading and shadows read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjectFlags {
    /// `no_shadow`: casts no shadow.
    pub no_shadow: bool,
    /// `no_image`: invisible to primary rays.
    pub no_image: bool,
    /// `no_reflection`: invisible to reflected rays.
    pub no_reflection: bool,
    /// `double_illuminate`: lit from both sides.
    pub double_illuminate: bool,
    /// `hollow`.
    pub hollow: bool,
}

/// One object the accelerator tests: its shape, and its surface for the host's shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Object {
    /// Geometry, in the accelerator's host-side form.
    pub shape: Shape,
    /// Index into [`crate::scene::Scene::textures`].
    pub texture: u32,
    /// Refraction and fading inside the object.
    pub interior: Interior,
    /// Shadow and visibility flags.
    pub flags: ObjectFlags,
}

/// A mesh placed in the scene: its triangles and what they share.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshObject {
    /// The triangles, stored once.
    pub mesh: Arc<TriangleMesh>,
    /// Index into the scene's textures.
    pub texture: u32,
    /// Refraction and fading inside the mesh.
    pub interior: Interior,
    /// Shadow and visibility flags.
    pub flags: ObjectFlags,
}

/// An entry of [`Objects`].
#[derive(Clone, Debug, PartialEq)]
pub enum Entry {
    /// One object.
    One(Object),
    /// A mesh: one object per triangle.
    Mesh(MeshObject),
}

impl Entry {
    fn len(&self) -> usize {
        match self {
            Entry::One(_) => 1,
            Entry::Mesh(m) => m.mesh.len(),
        }
    }
}

/// The accelerator's objects of a scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Objects {
    entries: Vec<Entry>,
    /// The first object id of each entry.
    starts: Vec<usize>,
    len: usize,
}

impl Objects {
    /// Objects (a mesh counts its triangles).
    pub fn len(&self) -> usize {
        self.len
    }

    /// No objects.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds one object.
    pub fn push(&mut self, o: Object) {
        self.push_entry(Entry::One(o));
    }

    /// Adds a mesh's triangles (nothing for an empty mesh).
    pub fn push_mesh(
        &mut self,
        mesh: Arc<TriangleMesh>,
        texture: u32,
        interior: Interior,
        flags: ObjectFlags,
    ) {
        if !mesh.is_empty() {
            self.push_entry(Entry::Mesh(MeshObject {
                mesh,
                texture,
                interior,
                flags,
            }));
        }
    }

    fn push_entry(&mut self, e: Entry) {
        self.starts.push(self.len);
        self.len += e.len();
        self.entries.push(e);
    }

    /// The entries in order: objects and meshes.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The entry holding object `i` and `i`'s place in it.
    fn locate(&self, i: usize) -> Option<(&Entry, usize)> {
        if i >= self.len {
            return None;
        }
        let e = self.starts.partition_point(|&s| s <= i) - 1;
        Some((&self.entries[e], i - self.starts[e]))
    }

    /// Object `i` (a mesh triangle's shape made from the mesh's vertices).
    pub fn get(&self, i: usize) -> Option<Object> {
        Some(match self.locate(i)? {
            (Entry::One(o), _) => *o,
            (Entry::Mesh(m), k) => Object {
                shape: m.mesh.shape(k),
                texture: m.texture,
                interior: m.interior,
                flags: m.flags,
            },
        })
    }

    /// The shading normal of object `i` at its point `p` when it is a smooth triangle of a
    /// mesh (its vertex normals interpolated); `None` for every other object.
    pub fn smooth_normal(&self, i: usize, p: DVec3) -> Option<DVec3> {
        match self.locate(i)? {
            (Entry::Mesh(m), k) => m.mesh.smooth_normal(k, p),
            (Entry::One(_), _) => None,
        }
    }

    /// Every object in order.
    pub fn iter(&self) -> impl Iterator<Item = Object> + '_ {
        self.entries.iter().flat_map(|e| {
            let (one, mesh) = match e {
                Entry::One(o) => (Some(*o), None),
                Entry::Mesh(m) => (None, Some(m)),
            };
            one.into_iter().chain(mesh.into_iter().flat_map(|m| {
                (0..m.mesh.len()).map(move |k| Object {
                    shape: m.mesh.shape(k),
                    texture: m.texture,
                    interior: m.interior,
                    flags: m.flags,
                })
            }))
        })
    }

    /// Every object's shape in order.
    pub fn shapes(&self) -> impl Iterator<Item = Shape> + '_ {
        self.iter().map(|o| o.shape)
    }

    /// The meshes.
    pub fn meshes(&self) -> impl Iterator<Item = &MeshObject> + '_ {
        self.entries.iter().filter_map(|e| match e {
            Entry::Mesh(m) => Some(m),
            Entry::One(_) => None,
        })
    }
}

impl FromIterator<Object> for Objects {
    fn from_iter<I: IntoIterator<Item = Object>>(iter: I) -> Self {
        let mut o = Objects::default();
        for x in iter {
            o.push(x);
        }
        o
    }
}

impl<const N: usize> From<[Object; N]> for Objects {
    fn from(a: [Object; N]) -> Self {
        a.into_iter().collect()
    }
}

impl From<Vec<Object>> for Objects {
    fn from(v: Vec<Object>) -> Self {
        v.into_iter().collect()
    }
}
