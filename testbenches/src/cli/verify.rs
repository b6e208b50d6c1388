//! `rtaccel verify`: the constrained-random regression of [`crate::verify`] (scoreboard,
//! protocol checks, coverage), on the design or on a mutant. Exit 0 when every check
//! passes, 1 at the first failure (printed with its reproducer), 2 on bad arguments.

use std::path::PathBuf;

use modules::accel::{Design, Fidelity, Mutant};
use modules::format::FormatChoice;
use modules::Algorithm;

use super::args::{parse_algorithm, parse_design_file, parse_fidelity, parse_format, parse_preset};
use super::error::CliError;
use super::stdout::stdout;
use crate::output::write_json;
use crate::verify::{self, VerifyConfig, VerifyError};

/// `rtaccel verify`.
#[derive(Debug, Clone, clap::Args)]
pub struct VerifyArgs {
    /// Design preset: a shipped design (`rtaccel presets` lists them).
    #[arg(long, default_value = "seed-parallel", value_parser = parse_preset)]
    pub preset: Design,
    /// A design file (TOML) instead of a preset.
    #[arg(long, value_name = "FILE", value_parser = parse_design_file, conflicts_with = "preset")]
    pub design: Option<Design>,
    /// Datapath number format (f64, f32, qI.F).
    #[arg(long, default_value = "q16.16", value_parser = parse_format)]
    pub format: FormatChoice,
    /// Ray-sphere algorithm: textbook or robust.
    #[arg(long, default_value = "textbook", value_parser = parse_algorithm)]
    pub algorithm: Algorithm,
    /// The timed model on the scoreboard: at (every monitor) or lt (scoreboard only).
    #[arg(long, default_value = "at", value_parser = parse_fidelity)]
    pub fidelity: Fidelity,
    /// Seed of the scenes, rays and host windows.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Rays in all.
    #[arg(long, default_value_t = 3000, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub rays: u64,
    /// Write the coverage bins as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub coverage: Option<PathBuf>,
    /// Run on a mutated model (see --list-mutants); the regression should fail.
    #[arg(long, value_name = "NAME", value_parser = parse_mutant)]
    pub mutant: Option<Mutant>,
    /// Print the mutants' names, one per line, and exit.
    #[arg(long)]
    pub list_mutants: bool,
}

fn parse_mutant(s: &str) -> Result<Mutant, String> {
    s.parse::<Mutant>()
}

pub fn run_verify(args: &VerifyArgs) -> Result<(), CliError> {
    if args.list_mutants {
        let names: String = Mutant::ALL.iter().map(|m| format!("{m}\n")).collect();
        return stdout(&names);
    }
    let FormatChoice::Exact(format) = args.format else {
        return Err(CliError::Usage(
            "verify checks one format (f64, f32, qI.F): --format auto searches per scene and \
             a per-signal tuned.toml has no scoreboard model"
                .into(),
        ));
    };
    let design = args.design.unwrap_or(args.preset);
    if design.traversal.is_some() {
        return Err(CliError::Usage(format!(
            "design {design} has a traversal unit: verify's monitors and checks are written for \
             the ObjectCache designs' IdFifo and collector; render the design (its answers are \
             checked against the f64 reference) or verify an ObjectCache design"
        )));
    }
    let cfg = VerifyConfig {
        algorithm: args.algorithm,
        fidelity: args.fidelity,
        seed: args.seed,
        rays: usize::try_from(args.rays).map_err(|e| CliError::Usage(e.to_string()))?,
        mutant: args.mutant,
        ..VerifyConfig::with_format(args.design.unwrap_or(args.preset), format)
    };
    let report = verify::run(&cfg).map_err(|e| match e {
        VerifyError::Config(m) => CliError::Usage(m),
        VerifyError::Elab(e) => CliError::Usage(format!("{}: {e}", cfg.design())),
    })?;
    if let Some(path) = &args.coverage {
        write_json(path, &report.coverage.to_json())
            .map_err(|e| CliError::Failure(format!("{}: {e}", path.display())))?;
    }
    let a = report.accuracy;
    let mut out = format!(
        "verify {} seed {}: {} rays, {} tests, {} scenes, {} trace records monitored\n",
        cfg.design(),
        cfg.seed,
        report.rays,
        report.tests,
        report.scenes,
        report.records
    );
    out += &report.coverage.table();
    out += &format!(
        "accuracy against f64 (error, not a bug): {} of {} rays hit the reference's object; \
         depth error mean {:.3e}, max {:.3e}\n",
        a.same_object,
        a.rays,
        a.mean_depth_error(),
        a.max_depth_error
    );
    match report.failure {
        Some(f) => {
            stdout(&out)?;
            Err(CliError::Failure(f.to_string()))
        }
        None => {
            out += "PASS: every answer matched the golden model and every protocol check held\n";
            stdout(&out)
        }
    }
}
