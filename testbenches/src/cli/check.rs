//! `rtaccel check`: what a scene needs and the accelerator elaborated for it.

use std::path::{Path, PathBuf};

use modules::Algorithm;
use tlm::Limits;

use super::args::{job_config, ModelArgs};
use super::error::{job_error, CliError};
use super::stdout::stdout;
use crate::job::{self, JobConfig};
use crate::scene::{parse_file_with, Scene};

/// `rtaccel check`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// The accelerator to elaborate (`--size` sets the f64 pass that measures how far ray
    /// origins reach, for `--format auto`).
    #[command(flatten)]
    pub model: ModelArgs,
}

pub fn run_check(args: &CheckArgs) -> Result<(), CliError> {
    let scene = parse_file_with(&args.scene, &args.model.parse_options())?;
    let config = job_config(&args.scene, &args.model, Limits::default(), None);
    let text = check_text(&args.scene, &scene, &config)?;
    stdout(&text)
}

/// What `rtaccel check` prints: the scene's needs, then the accelerator elaborated for it
/// (shape paths, cache, resolved format, units, multipliers). The ray-origin bound for `auto`
/// comes from an f64 pass at the configured size, as `render` measures it.
pub fn check_text(path: &Path, scene: &Scene, config: &JobConfig) -> Result<String, CliError> {
    let mut t = check_report(&path.display().to_string(), scene);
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
    Ok(t)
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
    let mut t = String::new();
    t.push_str(&format!("scene: {name}\n"));
    t.push_str(&format!(
        "objects: {} (spheres {}, planes {})\n",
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
