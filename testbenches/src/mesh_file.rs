//! Mesh files: Wavefront OBJ (read by the `tobj` crate) and PLY, ASCII and binary in either
//! byte order (read by the `ply-rs-bw` crate), into one [`Mesh`]: the vertices once and three
//! indices per triangle. Polygons of more than three vertices are fanned from their first
//! vertex (`0 1 2`, `0 2 3`, ...); triangles of zero area by POV-Ray's rule
//! ([`Shape::is_degenerate`]) are dropped with a warning naming the file, the face and its
//! line (or byte offset), as POV-Ray drops them from a mesh. Vertex normals given for every
//! corner (OBJ `vn`, PLY `nx ny nz`) make the triangles smooth (shaded as POV-Ray's
//! `smooth_triangle`); a triangle whose normals POV-Ray could not use is shaded flat, with a
//! warning.
//!
//! A model is rendered as a scene of its own ([`Mesh::scene`]): its triangles go to the
//! accelerator as [`Shape::Triangle`] objects of one mesh sharing its vertex and index arrays
//! with the [`Mesh`] (nothing copied per triangle) and one light grey texture, under a camera
//! and a point light placed by the model's bounds ([`Framing`]). `mesh2` writes the model as a
//! POV-Ray `mesh2` include and that scene as a `.pov`, so POV-Ray renders the same triangles.
//!
//! Bad input is an error naming the file and the line (the byte offset in binary PLY): an
//! index out of range, a coordinate that is NaN or infinite, a face of fewer than three
//! vertices, a truncated file, counts declared beyond what the file can hold (checked against
//! the file's size before anything is read for them). Nothing is allocated for a declared
//! count before its data is there.
//!
//! ```
//! use testbenches::mesh_file::{Mesh, MeshFormat};
//! let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 2 3 4\nf 1 2 5\n";
//! let mesh = Mesh::from_bytes("square.obj", MeshFormat::Obj, obj.as_bytes()).unwrap();
//! assert_eq!(*mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]); // the quad fanned
//! assert_eq!(mesh.dropped.len(), 1); // the collinear face 1
//! assert!(mesh.warnings()[0].starts_with("square.obj:7: warning: degenerate triangle (face 1)"));
//!
//! let err = Mesh::from_bytes("bad.obj", MeshFormat::Obj, b"v 0 0 0\nv 1 nan 0\n").unwrap_err();
//! assert!(err.to_string().starts_with("bad.obj:2: "), "{err}");
//! ```

mod mesh2;
mod obj;
mod ply;

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use glam::DVec3;
use modules::geom::Shape;

use crate::geometry::primitive::triangle::SmoothTriangle;
use crate::scene::{
    Camera, Finish, Interior, Light, ObjectFlags, Objects, PigmentDef, Projection, Rgb, Scene,
    TextureDef, TriangleMesh,
};

pub use mesh2::{identifier_for, is_identifier, write_mesh2, write_scene_pov};

/// Warnings printed one per dropped triangle up to this many; the rest are counted in one
/// line.
pub const MAX_LISTED_WARNINGS: usize = 20;

/// The grey of a model's texture: `pigment { color rgb 0.8 }` with POV-Ray's default finish.
pub const MODEL_GREY: f64 = 0.8;

/// Which reader a file goes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ.
    Obj,
    /// PLY (the header says ASCII or binary).
    Ply,
}

impl MeshFormat {
    /// The format of a file by its extension (`.obj`, `.ply`, any case), `None` for anything
    /// else (a POV-Ray scene).
    pub fn of_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(MeshFormat::Obj),
            "ply" => Some(MeshFormat::Ply),
            _ => None,
        }
    }
}

/// Where in a file something is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// A line (1-based) of a text file or of a PLY header.
    Line(u64),
    /// A byte offset (0-based) in a binary PLY file.
    Byte(u64),
}

/// A file that could not be read as a mesh.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct MeshError {
    /// The file as named.
    pub file: String,
    /// Where, when known.
    pub at: Option<Location>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Some(Location::Line(l)) => write!(f, "{}:{l}: {}", self.file, self.message),
            Some(Location::Byte(b)) => {
                write!(f, "{}: byte offset {b}: {}", self.file, self.message)
            }
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

/// A triangle dropped because it has no area.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dropped {
    /// The face it came from (0-based, in file order).
    pub face: usize,
    /// Its place in the face's fan (0 for a triangle).
    pub fan: usize,
    /// Triangles in the face's fan (1 for a triangle).
    pub fan_len: usize,
    /// Where the face is.
    pub at: Location,
}

/// A mesh read from a file: vertices once, triangles as indices into them.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// The file as named.
    pub file: String,
    /// What the file was, for messages: `OBJ`, `PLY ascii`, `PLY binary little endian`, ...
    pub kind: String,
    /// Vertex positions (shared with the scene made of the model, [`Mesh::scene`]).
    pub vertices: Arc<Vec<DVec3>>,
    /// Triangles, counter-clockwise as the file gives them; every index is below
    /// `vertices.len()` and none has zero area.
    pub triangles: Arc<Vec<[u32; 3]>>,
    /// Vertex normals (normalized), when the file gives one for every corner of every face
    /// (OBJ `vn` and `f v//vn`, PLY `nx ny nz`); empty otherwise.
    pub normals: Arc<Vec<DVec3>>,
    /// Per triangle, its corners' indices into `normals` (empty without normals). A triangle
    /// whose normals POV-Ray's `smooth_triangle` could not use (a zero one, or not all on one
    /// side of the triangle: POV-Ray never hits it) gets its face normal at all three corners,
    /// appended to `normals`, and is shaded flat.
    pub normal_indices: Arc<Vec<[u32; 3]>>,
    /// Triangles shaded flat for their normals.
    pub flat_shaded: usize,
    /// Faces (polygons) the file holds.
    pub faces: usize,
    /// Triangles dropped for zero area, in file order.
    pub dropped: Vec<Dropped>,
}

/// Polygons as a reader collects them, before the fan and the degenerate test.
#[derive(Debug, Default)]
pub(crate) struct Polygons {
    /// Vertex indices of every polygon, one after the other.
    pub indices: Vec<u32>,
    /// Where each polygon ends in `indices`.
    pub ends: Vec<usize>,
    /// Where each polygon is in the file.
    pub at: Vec<Location>,
    /// Normal indices of every polygon's corners, parallel to `indices`, while every polygon
    /// so far has them ([`Polygons::push_with_normals`]).
    pub normals: Vec<u32>,
    /// A polygon came without normals: the mesh is shaded flat.
    pub without_normals: bool,
}

impl Polygons {
    fn push_polygon(&mut self, poly: &[u32], at: Location) {
        self.indices.extend_from_slice(poly);
        self.ends.push(self.indices.len());
        self.at.push(at);
    }

    /// A polygon without normals.
    pub(crate) fn push(&mut self, poly: &[u32], at: Location) {
        self.push_polygon(poly, at);
        self.without_normals = true;
        self.normals = Vec::new();
    }

    /// A polygon whose corners have the normals `normals` (one per corner).
    pub(crate) fn push_with_normals(&mut self, poly: &[u32], normals: &[u32], at: Location) {
        if self.without_normals || normals.len() != poly.len() {
            return self.push(poly, at);
        }
        self.push_polygon(poly, at);
        self.normals.extend_from_slice(normals);
    }
}

impl Mesh {
    /// Reads a mesh file, by its extension.
    pub fn load(path: &Path) -> Result<Mesh, MeshError> {
        let file = path.display().to_string();
        let Some(format) = MeshFormat::of_path(path) else {
            return Err(MeshError {
                file,
                at: None,
                message: "not a mesh file (expected .obj or .ply)".to_string(),
            });
        };
        let io = |e: std::io::Error| MeshError {
            file: file.clone(),
            at: None,
            message: format!("cannot read: {e}"),
        };
        match format {
            MeshFormat::Obj => {
                let bytes = std::fs::read(path).map_err(io)?;
                Mesh::from_bytes(&file, format, &bytes)
            }
            MeshFormat::Ply => {
                let f = std::fs::File::open(path).map_err(io)?;
                let size = f.metadata().map_err(io)?.len();
                ply::read(&file, std::io::BufReader::new(f), size)
            }
        }
    }

    /// Reads a mesh from the bytes of a file named `file`.
    pub fn from_bytes(file: &str, format: MeshFormat, bytes: &[u8]) -> Result<Mesh, MeshError> {
        match format {
            MeshFormat::Obj => obj::read(file, bytes),
            MeshFormat::Ply => ply::read(file, std::io::Cursor::new(bytes), bytes.len() as u64),
        }
    }

    /// Builds the mesh from vertices and polygons: indices checked, polygons fanned,
    /// triangles of zero area dropped.
    pub(crate) fn build(
        file: &str,
        kind: String,
        vertices: Vec<DVec3>,
        polys: Polygons,
        normals: Vec<DVec3>,
    ) -> Result<Mesh, MeshError> {
        let err = |at, message: String| MeshError {
            file: file.to_string(),
            at: Some(at),
            message,
        };
        if u32::try_from(vertices.len()).is_err() {
            return Err(MeshError {
                file: file.to_string(),
                at: None,
                message: format!("{} vertices: at most 2^32 - 1", vertices.len()),
            });
        }
        let smooth = !polys.without_normals && !normals.is_empty();
        let mut normals: Vec<DVec3> = if smooth {
            // A zero or non-finite normal stays zero: its triangles are shaded flat.
            normals
                .iter()
                .map(|&n| {
                    if n.length() == 0.0 || !n.is_finite() {
                        DVec3::ZERO
                    } else {
                        n.normalize()
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut triangles = Vec::new();
        let mut normal_indices = Vec::new();
        let mut flat_shaded = 0;
        let mut dropped = Vec::new();
        let mut start = 0;
        for (face, (&end, &at)) in polys.ends.iter().zip(&polys.at).enumerate() {
            let poly = &polys.indices[start..end];
            let poly_normals = if smooth {
                &polys.normals[start..end]
            } else {
                &[]
            };
            start = end;
            if let Some(&bad) = poly_normals.iter().find(|&&i| i as usize >= normals.len()) {
                return Err(err(
                    at,
                    format!(
                        "face {face}: normal index {bad} out of range ({} normals)",
                        normals.len()
                    ),
                ));
            }
            if poly.len() < 3 {
                return Err(err(
                    at,
                    format!(
                        "face {face} has {} vertices; a face needs at least 3",
                        poly.len()
                    ),
                ));
            }
            if let Some(&bad) = poly.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(err(
                    at,
                    format!(
                        "face {face}: vertex index {bad} out of range ({} vertices)",
                        vertices.len()
                    ),
                ));
            }
            for fan in 0..poly.len() - 2 {
                let t = [poly[0], poly[fan + 1], poly[fan + 2]];
                let shape = Shape::Triangle {
                    p1: vertices[t[0] as usize],
                    p2: vertices[t[1] as usize],
                    p3: vertices[t[2] as usize],
                };
                if shape.is_degenerate() {
                    dropped.push(Dropped {
                        face,
                        fan,
                        fan_len: poly.len() - 2,
                        at,
                    });
                    continue;
                }
                triangles.push(t);
                if smooth {
                    let mut n = [0, fan + 1, fan + 2].map(|c| poly_normals[c]);
                    let p = t.map(|i| vertices[i as usize]);
                    if SmoothTriangle::new(p, n.map(|i| normals[i as usize])).degenerate() {
                        normals.push((p[0] - p[1]).cross(p[2] - p[1]).normalize());
                        n = [(normals.len() - 1) as u32; 3];
                        flat_shaded += 1;
                    }
                    normal_indices.push(n);
                }
            }
        }
        if u32::try_from(normals.len()).is_err() {
            return Err(MeshError {
                file: file.to_string(),
                at: None,
                message: format!("{} normals: at most 2^32 - 1", normals.len()),
            });
        }
        Ok(Mesh {
            file: file.to_string(),
            kind,
            vertices: Arc::new(vertices),
            triangles: Arc::new(triangles),
            normals: Arc::new(normals),
            normal_indices: Arc::new(normal_indices),
            flat_shaded,
            faces: polys.ends.len(),
            dropped,
        })
    }

    /// The warnings of the triangles dropped for zero area: one line each up to
    /// [`MAX_LISTED_WARNINGS`], then one line counting the rest.
    pub fn warnings(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .dropped
            .iter()
            .take(MAX_LISTED_WARNINGS)
            .map(|d| {
                let place = match d.at {
                    Location::Line(l) => format!("{}:{l}", self.file),
                    Location::Byte(b) => format!("{}: byte offset {b}", self.file),
                };
                let fan = if d.fan_len > 1 {
                    format!(", triangle {} of its fan of {}", d.fan, d.fan_len)
                } else {
                    String::new()
                };
                format!(
                    "{place}: warning: degenerate triangle (face {}{fan}) dropped from the mesh",
                    d.face
                )
            })
            .collect();
        if self.dropped.len() > MAX_LISTED_WARNINGS {
            out.push(format!(
                "{}: warning: {} more degenerate triangles dropped ({} in all)",
                self.file,
                self.dropped.len() - MAX_LISTED_WARNINGS,
                self.dropped.len()
            ));
        }
        if self.flat_shaded > 0 {
            out.push(format!(
                "{}: warning: {} triangles shaded flat: their vertex normals include a zero \
                 or non-finite one or are not all on one side of the triangle (POV-Ray's smooth_triangle \
                 would never be hit)",
                self.file, self.flat_shaded
            ));
        }
        out
    }

    /// The triangles as the accelerator's shapes, in order.
    pub fn shapes(&self) -> impl Iterator<Item = Shape> + '_ {
        self.triangles.iter().map(|t| Shape::Triangle {
            p1: self.vertices[t[0] as usize],
            p2: self.vertices[t[1] as usize],
            p3: self.vertices[t[2] as usize],
        })
    }

    /// The least and greatest coordinates of the triangles' vertices (`None` without
    /// triangles).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut it = self
            .triangles
            .iter()
            .flatten()
            .map(|&i| self.vertices[i as usize]);
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
    }

    /// Bytes the host keeps per triangle ([`Mesh::host_bytes`] over the triangles).
    pub fn host_bytes_per_triangle(&self) -> f64 {
        self.host_bytes() as f64 / self.triangles.len().max(1) as f64
    }

    /// Bytes the host keeps for the mesh: positions and normals (three `f64`s each), and
    /// three `u32` indices per triangle for its vertices and, with normals, for its normals.
    pub fn host_bytes(&self) -> usize {
        self.store().host_bytes()
    }

    /// The model's triangles as the scene's mesh store, sharing the model's arrays.
    pub fn store(&self) -> TriangleMesh {
        TriangleMesh::flat(self.vertices.clone(), self.triangles.clone())
            .with_normals(self.normals.clone(), self.normal_indices.clone())
    }

    /// The model as a scene for an image of `width` x `height` pixels: its triangles (one
    /// texture, [`MODEL_GREY`] with POV-Ray's default finish), the camera and light of
    /// [`Framing::of`]. An error when no triangle is left.
    pub fn scene(&self, width: u32, height: u32) -> Result<(Scene, Framing), MeshError> {
        let framing = Framing::of(self, width, height)?;
        let mut objects = Objects::default();
        objects.push_mesh(
            Arc::new(self.store()),
            0,
            Interior::default(),
            ObjectFlags::default(),
        );
        let scene = Scene {
            file: self.file.clone(),
            camera: framing.camera,
            lights: vec![Light::point(framing.light, Rgb::ONE)],
            objects,
            host_objects: Vec::new(),
            textures: vec![model_texture()],
            background: Rgb::ZERO,
            sky_sphere: Vec::new(),
            fog: None,
            assumed_gamma: 1.0,
            ambient_light: Rgb::ONE,
            max_trace_level: 5,
            adc_bailout: 1.0 / 255.0,
            version: 3.7,
            stand_ins: Vec::new(),
        };
        Ok((scene, framing))
    }
}

/// The texture of a model: `pigment { color rgb 0.8 }` and POV-Ray's default finish.
pub fn model_texture() -> TextureDef {
    TextureDef::Plain {
        pigment: PigmentDef::Solid([MODEL_GREY, MODEL_GREY, MODEL_GREY, 0.0, 0.0]),
        normal: None,
        finish: Finish::default(),
    }
}

/// How a model is framed: the camera looks along +z at the centre of the bounds of its
/// triangles, from `distance` = `radius / sin(a)`, where `radius` is half the bounds'
/// diagonal (the bounding sphere) and `a` is half the narrower of the image's two fields of
/// view; the vertical field of view is 45° (up `y`, right `x` times the image's aspect ratio,
/// direction `z` of length `0.5 / tan(22.5°)`), so the bounding sphere fills the image's
/// height (or its width, for an image taller than wide). One white point light at
/// `centre + distance * <-1, 1, -1>`: above, to the left and in front of the model, behind the
/// camera's shoulder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// Centre of the bounds.
    pub centre: DVec3,
    /// Half the bounds' diagonal.
    pub radius: f64,
    /// From the camera to the centre.
    pub distance: f64,
    /// The camera.
    pub camera: Camera,
    /// The light's position.
    pub light: DVec3,
}

impl Framing {
    /// The framing of `mesh` for a `width` x `height` image.
    pub fn of(mesh: &Mesh, width: u32, height: u32) -> Result<Framing, MeshError> {
        let Some((lo, hi)) = mesh.bounds() else {
            return Err(MeshError {
                file: mesh.file.clone(),
                at: None,
                message: format!(
                    "no triangles to render ({} faces, {} dropped for zero area)",
                    mesh.faces,
                    mesh.dropped.len()
                ),
            });
        };
        let centre = (lo + hi) * 0.5;
        let radius = (hi - lo).length() * 0.5;
        let aspect = f64::from(width.max(1)) / f64::from(height.max(1));
        // tan(22.5°) = √2 − 1, exactly as the square root rounds.
        let tan_v = std::f64::consts::SQRT_2 - 1.0;
        // The narrower half field of view's tangent (the horizontal one for a tall image).
        let tan_a = tan_v * aspect.min(1.0);
        let sin_a = tan_a / (1.0 + tan_a * tan_a).sqrt();
        let distance = radius / sin_a;
        let camera = Camera {
            location: centre - DVec3::Z * distance,
            direction: DVec3::Z * (0.5 / tan_v),
            right: DVec3::X * aspect,
            up: DVec3::Y,
            projection: Projection::Perspective,
        };
        let light = centre + DVec3::new(-1.0, 1.0, -1.0) * distance;
        Ok(Framing {
            centre,
            radius,
            distance,
            camera,
            light,
        })
    }

    /// The lines `render` and `check` print on stderr.
    pub fn describe(&self) -> String {
        let v = |v: DVec3| format!("<{}, {}, {}>", v.x + 0.0, v.y + 0.0, v.z + 0.0);
        format!(
            "framing: bounds centre {} radius {}; camera at {} looking along +z at the centre \
             (distance {}, 45° vertical field of view, right {}, up {})\n\
             framing: one point light, color rgb 1, at {}\n",
            v(self.centre),
            self.radius,
            v(self.camera.location),
            self.distance,
            v(self.camera.right),
            v(self.camera.up),
            v(self.light)
        )
    }
}

#[cfg(test)]
mod tests;
