//! A triangle mesh stored once: vertex positions, vertex normals and three indices per
//! triangle, shared by every object that places it (`mesh`, `mesh2`, an OBJ or PLY model).
//!
//! A triangle with vertex normals is POV-Ray's `smooth_triangle`: the accelerator tests it as
//! a flat triangle (POV-Ray's smooth triangle is hit exactly where its flat one is) and the
//! host's shading interpolates its normals at the hit point as triangle.cpp does
//! ([`TriangleMesh::smooth_normal`]).
//!
//! A mesh is read through a [`MeshBuilder`], which shares equal vertices and normals:
//!
//! ```
//! use glam::DVec3;
//! use testbenches::scene::MeshBuilder;
//! let mut b = MeshBuilder::default();
//! let v = [DVec3::ZERO, DVec3::X, DVec3::Y].map(|p| b.vertex(p));
//! b.mesh.push_flat(v);
//! let n = [DVec3::Z, DVec3::Z, DVec3::new(0.0, 0.6, 0.8)].map(|p| b.normal(p));
//! b.mesh.push_smooth(v, n);
//! let m = b.finish();
//! assert_eq!((m.vertices.len(), m.len()), (3, 2)); // the vertices once
//! assert_eq!(m.smooth_normal(0, DVec3::splat(0.25)), None); // flat
//! let at_p3 = m.smooth_normal(1, DVec3::Y).unwrap();
//! assert!((at_p3 - DVec3::new(0.0, 0.6, 0.8)).length() < 1e-12);
//! ```

use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec3;
use modules::geom::Shape;

use crate::geometry::primitive::triangle::SmoothTriangle;
use crate::geometry::{Primitive, Transform};

/// The normal indices of a flat triangle in a mesh that has smooth ones.
const FLAT: [u32; 3] = [u32::MAX; 3];

/// Vertices, normals and triangles, each stored once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub vertices: Arc<Vec<DVec3>>,
    /// Triangles: indices into `vertices`, each below its length.
    pub triangles: Arc<Vec<[u32; 3]>>,
    /// Vertex normals (normalized where nonzero), for smooth triangles.
    pub normals: Arc<Vec<DVec3>>,
    /// Per triangle, its normals' indices into `normals` (`[u32::MAX; 3]` for a flat one);
    /// empty when no triangle is smooth.
    pub normal_indices: Arc<Vec<[u32; 3]>>,
}

/// A [`TriangleMesh`] being read: the index of each vertex position and normal stored so far,
/// so that equal ones (by their bits) are stored once, as POV-Ray's mesh parser shares them.
#[derive(Debug, Default)]
pub struct MeshBuilder {
    /// The mesh so far.
    pub mesh: TriangleMesh,
    index: HashMap<[u64; 3], u32>,
    normal_index: HashMap<[u64; 3], u32>,
}

fn key(p: DVec3) -> [u64; 3] {
    p.to_array().map(f64::to_bits)
}

impl MeshBuilder {
    /// The index of vertex position `p`, stored if it is new.
    pub fn vertex(&mut self, p: DVec3) -> u32 {
        let vertices = Arc::make_mut(&mut self.mesh.vertices);
        *self.index.entry(key(p)).or_insert_with(|| {
            vertices.push(p);
            (vertices.len() - 1) as u32
        })
    }

    /// The index of vertex normal `n` (normalized here, a zero one kept), stored if new.
    pub fn normal(&mut self, n: DVec3) -> u32 {
        let n = if n.length() == 0.0 { n } else { n.normalize() };
        let normals = Arc::make_mut(&mut self.mesh.normals);
        *self.normal_index.entry(key(n)).or_insert_with(|| {
            normals.push(n);
            (normals.len() - 1) as u32
        })
    }

    /// Adds a `triangle` or `smooth_triangle` (its vertices and normals stored once);
    /// `false` for any other primitive, which is not added.
    pub fn push_primitive(&mut self, p: &Primitive) -> bool {
        match *p {
            Primitive::Triangle { p1, p2, p3 } => {
                let v = [p1, p2, p3].map(|p| self.vertex(p));
                self.mesh.push_flat(v);
            }
            Primitive::SmoothTriangle {
                p1,
                n1,
                p2,
                n2,
                p3,
                n3,
            } => {
                let v = [p1, p2, p3].map(|p| self.vertex(p));
                let n = [n1, n2, n3].map(|n| self.normal(n));
                self.mesh.push_smooth(v, n);
            }
            _ => return false,
        }
        true
    }

    /// The mesh, its arrays trimmed to their lengths.
    pub fn finish(self) -> TriangleMesh {
        let mut m = self.mesh;
        Arc::make_mut(&mut m.vertices).shrink_to_fit();
        Arc::make_mut(&mut m.triangles).shrink_to_fit();
        m
    }
}

impl TriangleMesh {
    /// A mesh of flat triangles over `vertices` (every index below their count).
    pub fn flat(vertices: Arc<Vec<DVec3>>, triangles: Arc<Vec<[u32; 3]>>) -> TriangleMesh {
        TriangleMesh {
            vertices,
            triangles,
            ..TriangleMesh::default()
        }
    }

    /// The same with vertex normals: `normal_indices` one entry per triangle (every index
    /// below `normals`' count), or empty for none.
    pub fn with_normals(
        self,
        normals: Arc<Vec<DVec3>>,
        normal_indices: Arc<Vec<[u32; 3]>>,
    ) -> TriangleMesh {
        TriangleMesh {
            normals,
            normal_indices,
            ..self
        }
    }

    /// Triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// No triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Whether any triangle is smooth.
    pub fn is_smooth(&self) -> bool {
        !self.normal_indices.is_empty()
    }

    /// Adds a flat triangle.
    pub fn push_flat(&mut self, v: [u32; 3]) {
        Arc::make_mut(&mut self.triangles).push(v);
        if self.is_smooth() {
            Arc::make_mut(&mut self.normal_indices).push(FLAT);
        }
    }

    /// Adds a smooth triangle: vertices `v`, normals `n` (indices into `normals`).
    pub fn push_smooth(&mut self, v: [u32; 3], n: [u32; 3]) {
        if !self.is_smooth() {
            self.normal_indices = Arc::new(vec![FLAT; self.len()]);
        }
        Arc::make_mut(&mut self.triangles).push(v);
        Arc::make_mut(&mut self.normal_indices).push(n);
    }

    /// The vertex positions of triangle `k`.
    pub fn points(&self, k: usize) -> [DVec3; 3] {
        self.triangles[k].map(|i| self.vertices[i as usize])
    }

    /// The vertex normals of triangle `k`, if it is smooth.
    pub fn normals_of(&self, k: usize) -> Option<[DVec3; 3]> {
        let n = *self.normal_indices.get(k)?;
        (n != FLAT).then(|| n.map(|i| self.normals[i as usize]))
    }

    /// Triangle `k` as the accelerator's shape.
    pub fn shape(&self, k: usize) -> Shape {
        let [p1, p2, p3] = self.points(k);
        Shape::Triangle { p1, p2, p3 }
    }

    /// Triangle `k` as the host's primitive (a `smooth_triangle` if it has normals).
    pub fn primitive(&self, k: usize) -> Primitive {
        let [p1, p2, p3] = self.points(k);
        match self.normals_of(k) {
            Some([n1, n2, n3]) => Primitive::SmoothTriangle {
                p1,
                n1,
                p2,
                n2,
                p3,
                n3,
            },
            None => Primitive::Triangle { p1, p2, p3 },
        }
    }

    /// The shading normal of triangle `k` at its point `p`: the vertex normals interpolated
    /// as triangle.cpp `SmoothTriangle::Normal` does; `None` for a flat triangle.
    pub fn smooth_normal(&self, k: usize, p: DVec3) -> Option<DVec3> {
        let n = self.normals_of(k)?;
        Some(SmoothTriangle::with_normals(self.points(k), n).normal_at(p))
    }

    /// Whether POV-Ray never hits triangle `k`: no area ([`Shape::is_degenerate`]), or smooth
    /// with a zero vertex normal or vertex normals not all on one side of its plane.
    pub fn never_hit(&self, k: usize) -> bool {
        if self.shape(k).is_degenerate() {
            return true;
        }
        self.normals_of(k)
            .is_some_and(|n| SmoothTriangle::with_normals(self.points(k), n).degenerate())
    }

    /// The mesh under `t` (positions transformed, normals by the inverse transpose), as
    /// POV-Ray's transformed mesh is hit and shaded; triangles it never hits dropped.
    pub fn transformed(&self, t: Option<&Transform>) -> TriangleMesh {
        let mut m = self.clone();
        if let Some(t) = t {
            m.vertices = Arc::new(
                self.vertices
                    .iter()
                    .map(|&p| t.transform_point(p))
                    .collect(),
            );
            m.normals = Arc::new(
                self.normals
                    .iter()
                    .map(|&n| t.transform_normal(n))
                    .collect(),
            );
        }
        let keep: Vec<usize> = (0..m.len()).filter(|&k| !m.never_hit(k)).collect();
        if keep.len() < m.len() {
            m.triangles = Arc::new(keep.iter().map(|&k| m.triangles[k]).collect());
            if m.is_smooth() {
                m.normal_indices = Arc::new(keep.iter().map(|&k| m.normal_indices[k]).collect());
            }
        }
        m
    }

    /// Bytes the host keeps for the mesh: positions, normals and indices.
    pub fn host_bytes(&self) -> usize {
        let v = std::mem::size_of::<DVec3>();
        let i = std::mem::size_of::<[u32; 3]>();
        (self.vertices.len() + self.normals.len()) * v
            + (self.triangles.len() + self.normal_indices.len()) * i
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{parse_str, Entry};

    fn meshes(text: &str) -> Vec<Arc<TriangleMesh>> {
        let s = parse_str("t.pov", text).unwrap();
        assert!(
            s.host_objects.is_empty(),
            "every triangle the accelerator's"
        );
        s.objects
            .entries()
            .iter()
            .filter_map(|e| match e {
                Entry::Mesh(m) => Some(m.mesh.clone()),
                Entry::One(_) => None,
            })
            .collect()
    }

    #[test]
    fn a_mesh_stores_each_vertex_once_and_its_copies_share_it() {
        let m = meshes(
            "#declare M = mesh { triangle { 0, x, y } triangle { x, y, <1, 1, 0> } }\n\
             object { M } object { M } object { M translate z }",
        );
        assert_eq!(m.len(), 3);
        assert_eq!((m[0].vertices.len(), m[0].len()), (4, 2));
        assert!(
            Arc::ptr_eq(&m[0], &m[1]),
            "copies without a transform share the mesh"
        );
        assert!(!Arc::ptr_eq(&m[0], &m[2]));
        let moved = [DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)].map(|p| p + DVec3::Z);
        assert_eq!(m[2].points(1), moved);
        // mesh2 keeps its own arrays: vertices and indices as given.
        let m = meshes(
            "mesh2 { vertex_vectors { 4, 0, x, y, <1, 1, 0> } \
             face_indices { 2, <0, 1, 2>, <1, 3, 2> } }",
        );
        assert_eq!(m[0].vertices.len(), 4);
        assert_eq!(*m[0].triangles, vec![[0, 1, 2], [1, 3, 2]]);
        assert!(!m[0].is_smooth());
    }

    #[test]
    fn smooth_triangles_reach_the_accelerator_with_their_normals() {
        let s = parse_str(
            "t.pov",
            "smooth_triangle { 0, z, x, z, y, <0, 0.6, 0.8> }\n\
             mesh { triangle { 0, x, -y } smooth_triangle { 0, -z, x, -z, <0, 0, 5>, -z } }",
        )
        .unwrap();
        assert!(s.host_objects.is_empty());
        // The lone smooth triangle, then the mesh's flat one and its smooth one (the third
        // vertex makes the plane x-z; a normal along -z for every vertex is in the plane,
        // so POV-Ray never hits it: dropped).
        assert_eq!(s.objects.len(), 2);
        let n = s.objects.smooth_normal(0, DVec3::Y).unwrap();
        assert!((n - DVec3::new(0.0, 0.6, 0.8)).length() < 1e-12, "{n}");
        assert_eq!(s.objects.smooth_normal(1, DVec3::new(0.2, -0.2, 0.0)), None);
    }

    /// Interpolating the transformed normals is transforming the interpolated ones (the
    /// inverse transpose is linear and the barycentric weights are affine invariant), so a
    /// mesh placed under a non-uniform scale and a rotation shades as POV-Ray's transformed
    /// smooth triangle does (interpolation in object space, the normal transformed).
    #[test]
    fn a_transformed_smooth_mesh_shades_as_the_object_space_triangle() {
        let mut b = MeshBuilder::default();
        let v = [DVec3::ZERO, DVec3::X, DVec3::Y].map(|p| b.vertex(p));
        let n = [
            DVec3::Z,
            DVec3::new(0.3, 0.0, 1.0),
            DVec3::new(0.0, -0.4, 1.0),
        ]
        .map(|n| b.normal(n));
        b.mesh.push_smooth(v, n);
        let m = b.finish();
        let t = Transform::scale(DVec3::new(3.0, 0.5, 2.0))
            .then(&Transform::rotate(DVec3::new(20.0, 35.0, -10.0)))
            .then(&Transform::translate(DVec3::new(1.0, -2.0, 4.0)));
        let world = m.transformed(Some(&t));
        let host = SmoothTriangle::new(m.points(0), m.normals_of(0).unwrap());
        for p in [DVec3::new(0.2, 0.3, 0.0), DVec3::new(0.7, 0.1, 0.0)] {
            let want = t.transform_normal(host.normal_at(p)).normalize();
            let got = world.smooth_normal(0, t.transform_point(p)).unwrap();
            assert!((got - want).length() < 1e-12, "{got} against {want} at {p}");
        }
    }
}
