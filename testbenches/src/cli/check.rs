//! `rtaccel check`: what a scene needs and the accelerator elaborated for it.

use std::path::{Path, PathBuf};

use modules::Algorithm;
use tlm::Limits;

use modules::accel::Elaboration;

use super::args::{job_config, ModelArgs};
use super::error::{job_error, CliError};
use super::load::load_scene;
use super::stdout::stdout;
use crate::job::{self, JobConfig};
use crate::mesh_file::Mesh;
use crate::scene::Scene;

/// `rtaccel check`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// Scene file, or an OBJ or PLY model (by its extension), framed as `render` frames it.
    pub scene: PathBuf,
    /// The accelerator to elaborate (`--size` sets the f64 pass that measures how far ray
    /// origins reach, for `--format auto`).
    #[command(flatten)]
    pub model: ModelArgs,
}

pub fn run_check(args: &CheckArgs) -> Result<(), CliError> {
    let loaded = load_scene(&args.scene, &args.model)?;
    let config = job_config(&args.scene, &args.model, Limits::default(), None);
    let text = check_text(&args.scene, &loaded.scene, loaded.mesh.as_ref(), &config)?;
    stdout(&text)
}

/// What `rtaccel check` prints: the scene's needs, then the accelerator elaborated for it
/// (shape paths, cache, resolved format, units, multipliers), and for a model the bytes a
/// triangle takes on the host and in the modeled memory. The ray-origin bound for `auto`
/// comes from an f64 pass at the configured size, as `render` measures it.
pub fn check_text(
    path: &Path,
    scene: &Scene,
    mesh: Option<&Mesh>,
    config: &JobConfig,
) -> Result<String, CliError> {
    let mut t = check_report(&path.display().to_string(), scene);
    match mesh {
        Some(mesh) => t.push_str(&mesh_host_text(mesh)),
        None => t.push_str(&scene_meshes_text(scene)),
    }
    let (reference, _) = job::render_reference(scene, config, &mut |_, _, _| {})
        .map_err(|e| job_error(path, config, e))?;
    let bound = job::rays_bound(scene, &reference);
    t.push_str(&format!(
        "ray origins at {}x{} (f64 pass): max |coordinate| {bound}\n",
        config.width, config.height
    ));
    for alg in Algorithm::ALL {
        let auto = modules::format::auto_format(&scene.shapes(), bound, alg)
            .map_or_else(|e| format!("none fits ({e})"), |f| f.to_string());
        t.push_str(&format!(
            "range rule ({alg}) for the measured ray origins: {auto}\n"
        ));
    }
    let acc = job::elaborate(scene, config, bound).map_err(|e| job_error(path, config, e))?;
    t.push_str("elaboration:\n");
    t.push_str(&acc.elaboration().to_string());
    let triangles = scene.needs().triangles;
    if triangles > 0 {
        t.push_str(&mesh_memory_text(triangles, acc.elaboration()));
    }
    Ok(t)
}

/// The meshes of a scene on the host: each stored once (positions, normals, indices), and
/// the bytes per triangle; nothing for a scene without meshes.
pub fn scene_meshes_text(scene: &Scene) -> String {
    let (mut meshes, mut tris, mut verts, mut normals, mut bytes) = (0, 0, 0, 0, 0);
    for m in scene.objects.meshes() {
        meshes += 1;
        tris += m.mesh.len();
        verts += m.mesh.vertices.len();
        normals += m.mesh.normals.len();
        bytes += m.mesh.host_bytes();
    }
    if meshes == 0 {
        return String::new();
    }
    format!(
        "meshes: {meshes}, stored once: {tris} triangles, {verts} vertices, {normals} normals, \
         {bytes} B: {:.2} B per triangle on the host (8-byte coordinates, 4-byte indices)\n",
        bytes as f64 / tris as f64
    )
}

/// The model's figures on the host: its store, vertices and indices, per triangle.
pub fn mesh_host_text(mesh: &Mesh) -> String {
    let vb = std::mem::size_of::<glam::DVec3>();
    let ib = std::mem::size_of::<[u32; 3]>();
    let normals = if mesh.normals.is_empty() {
        String::new()
    } else {
        format!(
            " + {} normals x {vb} B + {} triangles x {ib} B of normal indices",
            mesh.normals.len(),
            mesh.normal_indices.len()
        )
    };
    format!(
        "model: {} ({}): {} vertices, {} faces, {} triangles ({} of zero area dropped)\n\
         bytes per triangle on the host: {:.2} (the mesh store: {} vertices x {vb} B + {} \
         triangles x {ib} B of indices{normals} = {} B)\n",
        mesh.file,
        mesh.kind,
        mesh.vertices.len(),
        mesh.faces,
        mesh.triangles.len(),
        mesh.dropped.len(),
        mesh.host_bytes_per_triangle(),
        mesh.vertices.len(),
        mesh.triangles.len(),
        mesh.host_bytes(),
    )
}

/// The triangles' figures in the modeled memory: the triangle's record (its shape message, the
/// setup the datapath's format and algorithm need, as the ObjectCache slot holds it), and for
/// a design with a traversal unit the memory image per triangle.
pub fn mesh_memory_text(triangles: usize, e: &Elaboration) -> String {
    let mut t = String::new();
    if let Some(bits) = e.messages.triangle_bits {
        t.push_str(&format!(
            "bytes per triangle in the modeled memory: {} (the triangle record of format {}, \
             algorithm {}: {bits} bits, as the link carries it and an ObjectCache slot holds it)\n",
            bits / 8,
            e.format,
            e.algorithm
        ));
    }
    if let Some(tr) = &e.traversal {
        t.push_str(&format!(
            "bytes per triangle in the traversal unit's memory image: {:.2} ({} B of nodes and \
             object records over {} triangles)\n",
            tr.image_bytes as f64 / triangles.max(1) as f64,
            tr.image_bytes,
            triangles
        ));
    }
    t
}

/// The text `rtaccel check` prints.
pub fn check_report(name: &str, scene: &Scene) -> String {
    let n = scene.needs();
    let c = &scene.camera;
    // `+ 0.0` prints -0 as 0.
    let v = |v: glam::DVec3| format!("<{}, {}, {}>", v.x + 0.0, v.y + 0.0, v.z + 0.0);
    let mut paths = Vec::new();
    if n.spheres > 0 {
        paths.push("ray-sphere");
    }
    if n.planes > 0 {
        paths.push("ray-plane");
    }
    if n.triangles > 0 {
        paths.push("ray-triangle");
    }
    let mut t = String::new();
    t.push_str(&format!("scene: {name}\n"));
    let triangles = if n.triangles > 0 {
        format!(", triangles {}", n.triangles)
    } else {
        String::new()
    };
    t.push_str(&format!(
        "objects: {} (spheres {}, planes {}{triangles})\n",
        n.objects, n.spheres, n.planes
    ));
    t.push_str(&format!(
        "shape paths needed: {}\n",
        if paths.is_empty() {
            "none".to_string()
        } else {
            paths.join(", ")
        }
    ));
    t.push_str(&format!(
        "object cache slots needed: {} (the seed's cache holds 256)\n",
        n.objects
    ));
    t.push_str(&format!(
        "lights: {} (one shadow ray per lit hit and light)\n",
        n.lights
    ));
    t.push_str(&format!(
        "camera: location {} direction {} right {} up {}\n",
        v(c.location),
        v(c.direction),
        v(c.right),
        v(c.up)
    ));
    t.push_str(&format!(
        "coordinate range: shapes max |coordinate| {}, ray origins (camera, lights) max |coordinate| {}\n",
        n.shape_max_abs_coordinate, n.ray_origin_max_abs_coordinate
    ));
    for alg in Algorithm::ALL {
        let auto =
            modules::format::auto_format(&scene.shapes(), n.ray_origin_max_abs_coordinate, alg)
                .map_or_else(|e| format!("none fits ({e})"), |f| f.to_string());
        t.push_str(&format!(
            "range rule ({alg}; --format auto measures instead, rtaccel tune): {auto}\n"
        ));
    }
    t.push_str(&format!("assumed_gamma: {}\n", scene.assumed_gamma));
    t
}
