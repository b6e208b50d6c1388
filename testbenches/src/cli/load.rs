//! The scene a command line names: a POV-Ray scene, or, by the extension `.obj` or `.ply`, a
//! model read by [`crate::mesh_file`] and framed as a scene of its own (its framing and any
//! dropped triangles told on stderr).

use std::path::Path;

use super::args::ModelArgs;
use super::error::CliError;
use crate::mesh_file::{Mesh, MeshError, MeshFormat};
use crate::scene::{parse_file_with, Scene};

/// A scene, and the mesh it was made of when the file was a model.
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// The model, for an OBJ or PLY file.
    pub mesh: Option<Mesh>,
}

/// A bad mesh file is bad input (exit 2).
pub fn mesh_error(e: MeshError) -> CliError {
    CliError::Usage(e.to_string())
}

/// Reads the model at `path` and prints its warnings on stderr.
pub fn load_mesh(path: &Path) -> Result<Mesh, CliError> {
    let mesh = Mesh::load(path).map_err(mesh_error)?;
    for w in mesh.warnings() {
        eprintln!("{w}");
    }
    eprintln!(
        "model: {} ({}): {} vertices, {} faces, {} triangles ({} of zero area dropped)",
        mesh.file,
        mesh.kind,
        mesh.vertices.len(),
        mesh.faces,
        mesh.triangles.len(),
        mesh.dropped.len()
    );
    Ok(mesh)
}

/// The scene at `path` for the image size and parse options of `model`.
pub fn load_scene(path: &Path, model: &ModelArgs) -> Result<Loaded, CliError> {
    if MeshFormat::of_path(path).is_none() {
        return Ok(Loaded {
            scene: parse_file_with(path, &model.parse_options())?,
            mesh: None,
        });
    }
    let mesh = load_mesh(path)?;
    let (scene, framing) = mesh
        .scene(model.size.width, model.size.height)
        .map_err(mesh_error)?;
    eprint!("{}", framing.describe());
    Ok(Loaded {
        scene,
        mesh: Some(mesh),
    })
}
