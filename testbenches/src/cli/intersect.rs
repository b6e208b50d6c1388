//! `rtaccel intersect`: one ray-shape test through the datapath, printed as JSON.

use modules::datapath::{intersect_report, IntersectReport, DEPTH_TOLERANCE};
use modules::format::FormatChoice;
use modules::geom::{Ray, Shape};
use modules::tuning::{read_tuned, tuned_intersect_report, TunedFormat};
use modules::Algorithm;

use super::args::{parse_algorithm, parse_numbers};
use super::error::CliError;
use super::stdout::stdout;

/// `rtaccel intersect`: one test through the datapath.
#[derive(Debug, Clone, clap::Args)]
#[command(group(clap::ArgGroup::new("shape").required(true).args(["sphere", "plane"])))]
pub struct IntersectArgs {
    /// Number format (f64, f32, qI.F, auto from the ray and shape), or a tuned.toml file
    /// (a format per signal group, as `rtaccel tune` writes).
    #[arg(long, default_value = "f64", value_parser = parse_intersect_format)]
    pub format: IntersectFormat,
    /// Ray-sphere algorithm: textbook or robust.
    #[arg(long, default_value = "robust", value_parser = parse_algorithm)]
    pub algorithm: Algorithm,
    /// The ray: origin and direction OX,OY,OZ,DX,DY,DZ (the direction is normalised).
    #[arg(long, value_parser = parse_numbers::<6>, allow_hyphen_values = true)]
    pub ray: [f64; 6],
    /// A sphere CX,CY,CZ,R (R > 0).
    #[arg(long, value_parser = parse_numbers::<4>, allow_hyphen_values = true)]
    pub sphere: Option<[f64; 4]>,
    /// A plane NX,NY,NZ,D: points p with N·p = D (the normal is normalised).
    #[arg(long, value_parser = parse_numbers::<4>, allow_hyphen_values = true)]
    pub plane: Option<[f64; 4]>,
    /// Least depth that counts, scene units: a sphere root beyond it, a plane depth from it on
    /// (POV-Ray 3.7's rules); the default is POV-Ray 3.7's DEPTH_TOLERANCE. Rounded to the
    /// format so that the format accepts exactly the depths the host bound accepts.
    #[arg(long, default_value_t = DEPTH_TOLERANCE, value_parser = parse_t_min, allow_hyphen_values = true)]
    pub t_min: f64,
}

/// What `rtaccel intersect --format` names.
#[derive(Debug, Clone, PartialEq)]
pub enum IntersectFormat {
    /// A format name or `auto`.
    Choice(FormatChoice),
    /// A `tuned.toml` description.
    Tuned(TunedFormat),
}

/// `--format`: a format name, else a `tuned.toml` path (its errors at `file:line:column`).
fn parse_intersect_format(s: &str) -> Result<IntersectFormat, String> {
    match s.parse::<FormatChoice>() {
        Ok(c) => Ok(IntersectFormat::Choice(c)),
        Err(e) if !std::path::Path::new(s).is_file() => Err(e.to_string()),
        Err(_) => read_tuned(std::path::Path::new(s))
            .map(IntersectFormat::Tuned)
            .map_err(|e| e.to_string()),
    }
}

/// `--t-min`: a finite number of at least 0.
fn parse_t_min(text: &str) -> Result<f64, String> {
    let t: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("expected a number, found {text:?}"))?;
    if t.is_finite() && t >= 0.0 {
        Ok(t)
    } else {
        Err(format!(
            "the least depth must be finite and >= 0, found {text}"
        ))
    }
}

/// One test through the datapath (conversion of the shape and the ray included): the JSON
/// `rtaccel intersect` prints, its required keys (`hit`, `t`, `point`,
/// `shape`, the exception counts) followed by the resolved `format` and the
/// `algorithm`.
pub fn intersect_once(args: &IntersectArgs) -> Result<IntersectReport, CliError> {
    let [ox, oy, oz, dx, dy, dz] = args.ray;
    let dir = glam::DVec3::new(dx, dy, dz);
    if !(dir.length() > 0.0 && dir.length().is_finite()) {
        return Err(CliError::Usage(
            "--ray: the direction must be a non-zero vector".to_string(),
        ));
    }
    let ray = Ray::new(glam::DVec3::new(ox, oy, oz), dir);
    let shape = match (args.sphere, args.plane) {
        (Some([cx, cy, cz, r]), None) => {
            if r <= 0.0 {
                return Err(CliError::Usage(format!(
                    "--sphere: the radius must be > 0, found {r}"
                )));
            }
            Shape::Sphere {
                center: glam::DVec3::new(cx, cy, cz),
                radius: r,
            }
        }
        (None, Some([nx, ny, nz, d])) => {
            let n = glam::DVec3::new(nx, ny, nz);
            if !(n.length() > 0.0 && n.length().is_finite()) {
                return Err(CliError::Usage(
                    "--plane: the normal must be a non-zero vector".to_string(),
                ));
            }
            Shape::Plane {
                normal: n.normalize(),
                distance: d,
            }
        }
        _ => {
            return Err(CliError::Usage(
                "give exactly one of --sphere and --plane".to_string(),
            ))
        }
    };
    match &args.format {
        IntersectFormat::Choice(f) => {
            intersect_report(*f, args.algorithm, &ray, &shape, args.t_min)
                .map_err(|e| CliError::Usage(format!("--format {f}: {e}")))
        }
        IntersectFormat::Tuned(f) => {
            tuned_intersect_report(f, args.algorithm, &ray, &shape, args.t_min)
                .map_err(|e| CliError::Usage(format!("--format {f}: {e}")))
        }
    }
}

pub fn run_intersect(args: &IntersectArgs) -> Result<(), CliError> {
    let report = intersect_once(args)?;
    let json = serde_json::to_string(&report).map_err(|e| CliError::Failure(e.to_string()))?;
    stdout(&format!("{json}\n"))?;
    Ok(())
}
