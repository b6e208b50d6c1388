//! Why a command failed, its message and its exit status: 2 for bad input or usage, 130 when
//! interrupted (SIGINT, SIGTERM), 1 for any other failure.

use std::path::Path;

use modules::accel::{does_not_fit, ElabError, RunError};
use tlm::{Limit, SimError};

use crate::job::{JobConfig, JobError};
use crate::render::RenderError;
use crate::scene::SceneError;
use crate::waves::WaveError;

/// Why a command failed; decides the exit status.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum CliError {
    /// Bad scene (exit 2).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Scene(#[from] SceneError),
    /// Bad usage or input other than the scene text (exit 2).
    #[error("{0}")]
    Usage(String),
    /// Anything else (exit 1).
    #[error("{0}")]
    Failure(String),
    /// Stopped by SIGINT or SIGTERM before its outputs were written (exit 130, 128 + SIGINT).
    #[error("interrupted: no output was written")]
    Interrupted,
}

impl CliError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Scene(_) | CliError::Usage(_) => 2,
            CliError::Failure(_) => 1,
            CliError::Interrupted => 130,
        }
    }
}

/// The CLI's message and exit status for a failed job.
pub fn job_error(scene: &Path, config: &JobConfig, e: JobError) -> CliError {
    let file = scene.display();
    match e {
        JobError::Elab(ElabError::TooManyObjects { objects, capacity }) => {
            CliError::Usage(format!(
                "{file}: the scene has {objects} objects but the ObjectCache holds {capacity} \
             (the limit, --cache-capacity {capacity}); raise it with --cache-capacity {objects}, \
             or use --preset bvh (a BVH traversal unit with the scene in memory)"
            ))
        }
        JobError::Elab(e @ ElabError::TooManyUnbounded { .. }) => {
            CliError::Usage(format!("{file}: {e}"))
        }
        JobError::Elab(ElabError::DoesNotFit {
            preset,
            multipliers,
            resources,
            device,
        }) => CliError::Usage(format!(
            "{}; pass --allow-unfit to simulate it anyway",
            does_not_fit(preset, multipliers, &resources, &device)
        )),
        JobError::Elab(ElabError::Format(e)) => {
            CliError::Usage(format!("{file}: --format {}: {e}", config.format))
        }
        JobError::Elab(e @ (ElabError::UnknownFaultTarget { .. } | ElabError::Config(_))) => {
            CliError::Usage(e.to_string())
        }
        JobError::Elab(e) => CliError::Failure(format!("{file}: elaboration failed: {e}")),
        JobError::Run(RunError::Sim(SimError::Deadlock { at, blocked })) => {
            let mut m = format!(
                "{file}: the accelerator model deadlocked at {at} (preset {}, {} blocked processes):",
                config.preset,
                blocked.len()
            );
            for b in &blocked {
                m.push_str(&format!("\n  {b}"));
            }
            CliError::Failure(m)
        }
        JobError::Run(RunError::Sim(SimError::LimitReached { at, limit })) => {
            let (what, option) = match limit {
                Limit::MaxTime(t) => (format!("the simulated-time bound {t}"), "--max-sim-time"),
                Limit::MaxEvents(n) => (
                    format!("the bound of {n} process activations in one batch"),
                    "--max-events",
                ),
            };
            CliError::Failure(format!(
                "{file}: a simulation run reached {what} at {at} and was stopped; raise {option} \
                 if the run needs more"
            ))
        }
        JobError::Render(e @ RenderError::EmptyImage { .. }) => CliError::Usage(e.to_string()),
        e => CliError::Failure(format!("{file}: {e}")),
    }
}

/// Bad wave options are usage errors (exit 2); failing to write them is not (exit 1).
pub fn wave_error(e: WaveError) -> CliError {
    match e {
        WaveError::Io { .. } | WaveError::NoRecorder => CliError::Failure(e.to_string()),
        e => CliError::Usage(e.to_string()),
    }
}

pub fn io_error(what: &Path, e: std::io::Error) -> CliError {
    CliError::Failure(format!("cannot write {}: {e}", what.display()))
}
