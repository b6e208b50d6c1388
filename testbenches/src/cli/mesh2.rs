//! `rtaccel mesh2`: an OBJ or PLY model as a POV-Ray `mesh2` include, and optionally the scene
//! `rtaccel render` makes of it as a `.pov` that includes it.

use std::path::{Path, PathBuf};

use super::args::{parse_size, Size};
use super::error::CliError;
use super::load::{load_mesh, mesh_error};
use super::render::default_output;
use super::stdout::stdout;
use crate::mesh_file::{self, identifier_for, is_identifier, Framing, MeshFormat};
use crate::output::Staged;

/// `rtaccel mesh2`.
#[derive(Debug, Clone, clap::Args)]
pub struct Mesh2Args {
    /// The model: an OBJ or PLY file (ASCII or binary).
    pub model: PathBuf,
    /// The include file to write (default out/<model>.inc).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the scene rtaccel renders of the model (its camera, light and texture) as a
    /// POV-Ray scene that includes the include file.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// The identifier declared (default: the model's file name in capitals, e.g. BUNNY for
    /// bunny.ply).
    #[arg(long, value_parser = parse_identifier)]
    pub name: Option<String>,
    /// The image size WxH the scene's camera is framed for (its aspect ratio).
    #[arg(long, default_value = "320x240", value_parser = parse_size)]
    pub size: Size,
}

fn parse_identifier(s: &str) -> Result<String, String> {
    if is_identifier(s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "`{s}` is not an identifier rtaccel writes: capital letters, digits and \
             underscores, a letter first, at most 40 characters"
        ))
    }
}

/// The `#include` string of `inc` seen from a scene written at `pov`: its file name when both
/// are in one folder, else its absolute path.
fn include_name(inc: &Path, pov: &Path) -> String {
    let dir = |p: &Path| {
        p.parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf()
    };
    let same = match (std::path::absolute(dir(inc)), std::path::absolute(dir(pov))) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    match (same, inc.file_name()) {
        (true, Some(name)) => name.to_string_lossy().into_owned(),
        _ => std::path::absolute(inc)
            .unwrap_or_else(|_| inc.to_path_buf())
            .display()
            .to_string(),
    }
}

pub fn run_mesh2(args: &Mesh2Args) -> Result<(), CliError> {
    if MeshFormat::of_path(&args.model).is_none() {
        return Err(CliError::Usage(format!(
            "{}: not a mesh file (expected .obj or .ply)",
            args.model.display()
        )));
    }
    let mesh = load_mesh(&args.model)?;
    let (width, height) = (args.size.width, args.size.height);
    let framing = Framing::of(&mesh, width, height).map_err(mesh_error)?;
    let name = args
        .name
        .clone()
        .unwrap_or_else(|| identifier_for(&args.model));
    let source = args
        .model
        .file_name()
        .map_or_else(|| mesh.file.clone(), |n| n.to_string_lossy().into_owned());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_output(&args.model, ".inc"));
    let fail = |p: &Path, e: std::io::Error| {
        CliError::Failure(format!("cannot write {}: {e}", p.display()))
    };
    let mut staged = Staged::default();
    staged
        .stage(&out, |w| mesh_file::write_mesh2(w, &mesh, &name, &source))
        .map_err(|e| fail(&out, e))?;
    if let Some(pov) = &args.scene {
        eprint!("{}", framing.describe());
        let include = include_name(&out, pov);
        staged
            .stage(pov, |w| {
                mesh_file::write_scene_pov(w, &framing, &include, &name, &source, width, height)
            })
            .map_err(|e| fail(pov, e))?;
    }
    let wrote = staged
        .commit()
        .map_err(|e| CliError::Failure(format!("cannot write the outputs: {e}")))?;
    let wrote: Vec<String> = wrote.iter().map(|p| p.display().to_string()).collect();
    stdout(&format!(
        "{name}: {} vertices, {} triangles\nwrote {}\n",
        mesh.vertices.len(),
        mesh.triangles.len(),
        wrote.join(", ")
    ))
}
