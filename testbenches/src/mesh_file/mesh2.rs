//! A mesh as a POV-Ray `mesh2` include, and its framed scene as a `.pov` that includes it.
//! Numbers are written as Rust's shortest round-trip form (`{:?}`: `0.1`, `-0.0`, `1e-7`),
//! which POV-Ray's and rtaccel's float literals read back to the same `f64`, so the include
//! parses back to the same triangles bit for bit.

use std::io::{self, Write};
use std::path::Path;

use glam::DVec3;

use super::{Framing, Mesh, MODEL_GREY};

/// POV-Ray identifiers are letters, digits and underscores, starting with a letter; this
/// length keeps them within every POV-Ray version's limit.
const MAX_IDENTIFIER: usize = 40;

/// The identifier a model is declared as: its file name's stem in capitals, any other
/// character than a letter, digit or underscore made `_`, `MESH_` in front when it does not
/// start with a letter (POV-Ray's keywords are lower case, so no capital name is one).
///
/// ```
/// use std::path::Path;
/// use testbenches::mesh_file::identifier_for;
/// assert_eq!(identifier_for(Path::new("models/bunny-res2.ply")), "BUNNY_RES2");
/// assert_eq!(identifier_for(Path::new("3d.obj")), "MESH_3D");
/// ```
pub fn identifier_for(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let mut id: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if !id.starts_with(|c: char| c.is_ascii_alphabetic()) {
        id.insert_str(0, "MESH_");
    }
    id.truncate(MAX_IDENTIFIER);
    id
}

/// Is `name` a POV-Ray identifier rtaccel writes (letters, digits, underscores, a letter
/// first, at most 40 characters, no lower-case letter so that it is no keyword)?
pub fn is_identifier(name: &str) -> bool {
    name.len() <= MAX_IDENTIFIER
        && name.starts_with(|c: char| c.is_ascii_alphabetic())
        && name
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

fn vector(v: DVec3) -> String {
    format!("<{:?}, {:?}, {:?}>", v.x, v.y, v.z)
}

/// Writes `#declare NAME = mesh2 { vertex_vectors {...} face_indices {...} }` for `mesh`
/// (with `normal_vectors` and `normal_indices` when it has normals), after a comment naming
/// `source` (the model's file name).
pub fn write_mesh2(w: &mut dyn Write, mesh: &Mesh, name: &str, source: &str) -> io::Result<()> {
    writeln!(
        w,
        "// {name}: {} vertices, {} triangles, written by rtaccel mesh2 from {source} ({}, {} \
         faces; {} triangles of zero area dropped)",
        mesh.vertices.len(),
        mesh.triangles.len(),
        mesh.kind,
        mesh.faces,
        mesh.dropped.len()
    )?;
    writeln!(w, "#declare {name} = mesh2 {{")?;
    writeln!(w, "  vertex_vectors {{")?;
    write!(w, "    {}", mesh.vertices.len())?;
    for v in mesh.vertices.iter() {
        write!(w, ",\n    {}", vector(*v))?;
    }
    writeln!(w, "\n  }}")?;
    if !mesh.normals.is_empty() {
        writeln!(w, "  normal_vectors {{")?;
        write!(w, "    {}", mesh.normals.len())?;
        for n in mesh.normals.iter() {
            write!(w, ",\n    {}", vector(*n))?;
        }
        writeln!(w, "\n  }}")?;
    }
    indices(w, "face_indices", &mesh.triangles)?;
    if !mesh.normal_indices.is_empty() {
        indices(w, "normal_indices", &mesh.normal_indices)?;
    }
    writeln!(w, "}}")
}

/// `NAME { N, <a, b, c>, ... }`.
fn indices(w: &mut dyn Write, name: &str, list: &[[u32; 3]]) -> io::Result<()> {
    writeln!(w, "  {name} {{")?;
    write!(w, "    {}", list.len())?;
    for [a, b, c] in list {
        write!(w, ",\n    <{a}, {b}, {c}>")?;
    }
    writeln!(w, "\n  }}")
}

/// Writes the scene `rtaccel render` makes of the model, for a `width` x `height` image:
/// `#include`s `include` and places `name` with the model's texture under the framing's
/// camera and light.
pub fn write_scene_pov(
    w: &mut dyn Write,
    framing: &Framing,
    include: &str,
    name: &str,
    source: &str,
    width: u32,
    height: u32,
) -> io::Result<()> {
    let c = &framing.camera;
    writeln!(
        w,
        "// {source} as rtaccel renders it, written by rtaccel mesh2; the camera is framed for \
         a {width}x{height} image (+W{width} +H{height}): bounds centre {}, radius {:?}, \
         distance {:?}",
        vector(framing.centre),
        framing.radius,
        framing.distance
    )?;
    writeln!(w, "#version 3.7;")?;
    writeln!(w, "global_settings {{ assumed_gamma 1.0 }}")?;
    writeln!(w, "#include \"{include}\"")?;
    writeln!(w, "camera {{")?;
    writeln!(w, "  perspective")?;
    writeln!(w, "  location {}", vector(c.location))?;
    writeln!(w, "  direction {}", vector(c.direction))?;
    writeln!(w, "  right {}", vector(c.right))?;
    writeln!(w, "  up {}", vector(c.up))?;
    writeln!(w, "}}")?;
    writeln!(
        w,
        "light_source {{ {} color rgb <1, 1, 1> }}",
        vector(framing.light)
    )?;
    writeln!(
        w,
        "object {{ {name} texture {{ pigment {{ color rgb <{g:?}, {g:?}, {g:?}> }} }} }}",
        g = MODEL_GREY
    )
}
