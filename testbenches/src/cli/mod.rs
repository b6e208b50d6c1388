//! The `rtaccel` command line. Exit status: 0 success, 2 bad input or usage
//! (scene errors name file, line and column; too many objects for the cache names the file, the
//! limit and the option), 1 other failure (a deadlocked or bounded-out model run, an unwritable
//! output), 130 interrupted by SIGINT or SIGTERM (nothing written, no temporary file left).
//!
//! `rtaccel render` runs a [`crate::job`] ([`crate::job::run_job_streamed`]): the f64 software
//! path, then the accelerator model (every primary and shadow ray through
//! `Accelerator::find_intersections`) row by row beside the f64 path, each row compared as it is
//! made, so memory is the image and the error map (6 bytes a pixel) plus a row; a size whose
//! estimate exceeds the machine's available memory is refused (exit 2). Wave files stream to
//! temporary files as the model runs. The PNG, the error map, the stats JSON and the wave files
//! are renamed into place together at the end; SIGINT or SIGTERM before that removes the
//! temporary files and exits 130 with no output written.
//!
//! # Default format: `q16.16`, algorithm `textbook`
//! `--format` defaults to `q16.16`, the seed's 32-bit fixed point, not `auto`: `q16.16` is
//! what the seed's hardware had and what its DSP48E slices and ns per test were measured with,
//! it is the same design on every scene, and `auto` can choose a 64-bit format that does not
//! fit the seed's device, so the default job would fail (README.md's tables and
//! docs/tuning.md have the measured figures of `auto` on the committed scenes). `--algorithm`
//! defaults to the seed's `textbook` for the same reason (the summary compares like for like);
//! `robust` is more accurate at one multiplier fewer (docs/tuning.md).

mod args;
mod check;
mod error;
mod interrupt;
mod intersect;
mod load;
mod mesh2;
mod presets;
mod progress;
mod render;
mod report;
mod stdout;
mod summary;
mod tune;
mod verify;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use args::{
    job_config, parse_shard, parse_sim_time, parse_size, ModelArgs, Size, MAX_IMAGE_PIXELS,
    MAX_IMAGE_SIDE,
};
pub use check::{check_report, check_text, CheckArgs};
pub use error::{job_error, CliError};
pub use intersect::{intersect_once, IntersectArgs};
pub use load::{load_scene, Loaded};
pub use mesh2::Mesh2Args;
pub use presets::PresetsArgs;
pub use progress::RowProgress;
pub use render::{RenderArgs, DEFAULT_SCENE};
pub use report::ReportArgs;
pub use summary::summary;
pub use tune::{candidates_csv, parse_tuned_arg, TuneArgs};
pub use verify::VerifyArgs;

/// `rtaccel`: render POV-Ray scenes through the ray-tracing accelerator model.
#[derive(Debug, Parser)]
#[command(name = "rtaccel", version, about, long_about = None)]
pub struct Cli {
    /// What to do (default: `render` of scenes/seed.pov).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene through the accelerator model: PNG, error map against the f64 path,
    /// stats JSON, summary beside the seed's figures.
    Render(RenderArgs),
    /// Parse a scene and elaborate the accelerator for it: what it instantiates.
    Check(CheckArgs),
    /// List the presets: clock, multipliers, DSP48E slices, unit latencies and IIs, fit.
    Presets(PresetsArgs),
    /// One ray-shape test through the datapath; prints JSON.
    Intersect(IntersectArgs),
    /// Speed against error over formats, algorithms, presets and fidelities.
    Report(ReportArgs),
    /// Constrained-random regression: scoreboard against the golden model, protocol checks,
    /// coverage; `--mutant` runs it on a deliberately broken model.
    Verify(VerifyArgs),
    /// Per-signal word lengths for a scene: range analysis and an error-driven search under a
    /// PSNR target; writes tuned.toml, tune.csv (the Pareto front) and tune.png.
    Tune(TuneArgs),
    /// Write an OBJ or PLY model as a POV-Ray mesh2 include (and, with --scene, the scene
    /// rtaccel renders of it) so POV-Ray renders the same triangles.
    Mesh2(Mesh2Args),
}

/// Entry point of the binary: parses `args`, runs, prints errors with miette, returns the status.
pub fn main_with_args(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = e.exit_code();
            use std::io::Write;
            // Scene errors get miette's caret snippet; the others are plain lines (a deadlock
            // report lists one blocked process per line, unwrapped, for grep).
            let _ = match e {
                CliError::Scene(_) => writeln!(std::io::stderr(), "{:?}", miette::Report::new(e)),
                e => writeln!(std::io::stderr(), "error: {e}"),
            };
            ExitCode::from(code)
        }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => render::run_render(&default_render_args()?),
        Some(Command::Render(args)) => render::run_render(&args),
        Some(Command::Check(args)) => check::run_check(&args),
        Some(Command::Presets(args)) => presets::run_presets(&args),
        Some(Command::Intersect(args)) => intersect::run_intersect(&args),
        Some(Command::Report(args)) => report::run_report(&args),
        Some(Command::Verify(args)) => verify::run_verify(&args),
        Some(Command::Tune(args)) => tune::run_tune(&args),
        Some(Command::Mesh2(args)) => mesh2::run_mesh2(&args),
    }
}

/// `rtaccel render` with every default (what `rtaccel` with no arguments runs).
pub fn default_render_args() -> Result<RenderArgs, CliError> {
    match Cli::try_parse_from(["rtaccel", "render"]) {
        Ok(Cli {
            command: Some(Command::Render(args)),
        }) => Ok(args),
        Ok(_) => Err(CliError::Failure("default arguments".to_string())),
        Err(e) => Err(CliError::Failure(e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use modules::accel::{Design, Fidelity};
    use modules::Algorithm;
    use tlm::Limits;

    use super::*;
    use crate::job::{self, JobConfig};

    #[test]
    fn no_arguments_means_render_with_every_default() {
        let args = default_render_args().unwrap();
        assert_eq!(args.scene, None);
        let m = &args.model;
        assert_eq!((m.size.width, m.size.height), (320, 240));
        assert_eq!(m.preset, Design::seed_parallel());
        assert_eq!(m.format, job::DEFAULT_FORMAT);
        assert_eq!(m.algorithm, Algorithm::Textbook);
        assert_eq!((m.fidelity, m.link), (Fidelity::At, None));
        assert_eq!((m.rays_in_flight, m.cache_capacity), (None, None));
        // The CLI's defaults are the job's.
        let config = job_config(Path::new("scenes/seed.pov"), m, Limits::default(), None);
        assert_eq!(
            config,
            JobConfig {
                scene: "scenes/seed.pov".into(),
                // The CLI keeps `auto`'s searches beside its other default outputs.
                tune_cache: Some(super::args::AUTO_CACHE_DIR.into()),
                ..JobConfig::default()
            }
        );
    }
}
