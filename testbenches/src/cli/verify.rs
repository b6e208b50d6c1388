//! `rtaccel verify`: the constrained-random regression of [`crate::verify`] (scoreboard,
//! exact reference, protocol checks, coverage), on the design or on a mutant; and
//! `--merge-coverage`, several runs' coverage in one. Exit 0 when every check passes, 1 at
//! the first failure (printed with its reproducer), 2 on bad arguments.

use std::path::{Path, PathBuf};

use modules::accel::{Design, Fidelity, Mutant};
use modules::format::FormatChoice;
use modules::Algorithm;

use super::args::{parse_algorithm, parse_design_file, parse_fidelity, parse_format, parse_preset};
use super::error::CliError;
use super::stdout::stdout;
use crate::output::{write_atomic, write_json};
use crate::verify::{self, Coverage, VerifyConfig, VerifyError};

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
    /// Also write the coverage as an LCOV tracefile (for genhtml) to this file, with the
    /// listing of the bins it refers to beside it (FILE with `.bins.txt`).
    #[arg(long, value_name = "FILE")]
    pub lcov: Option<PathBuf>,
    /// Merge the coverage JSON files of several runs into --out (and --lcov) instead of
    /// running: hits summed, a bin ignored only if every run ignored it.
    #[arg(long, value_name = "FILE", num_args = 1.., conflicts_with_all = ["mutant", "list_mutants", "coverage"])]
    pub merge_coverage: Vec<PathBuf>,
    /// Where --merge-coverage writes the merged JSON.
    #[arg(long, value_name = "FILE", requires = "merge_coverage")]
    pub out: Option<PathBuf>,
    /// Run on a mutated model (see --list-mutants); the regression should fail.
    #[arg(long, value_name = "NAME", value_parser = parse_mutant)]
    pub mutant: Option<Mutant>,
    /// Print the names of the mutants that apply to the design, one per line, and exit.
    #[arg(long)]
    pub list_mutants: bool,
}

fn parse_mutant(s: &str) -> Result<Mutant, String> {
    s.parse::<Mutant>()
}

pub fn run_verify(args: &VerifyArgs) -> Result<(), CliError> {
    let design = args.design.unwrap_or(args.preset);
    if args.list_mutants {
        let names: String = Mutant::for_design(design)
            .iter()
            .map(|m| format!("{m}\n"))
            .collect();
        return stdout(&names);
    }
    if !args.merge_coverage.is_empty() {
        return merge(args);
    }
    let FormatChoice::Exact(format) = args.format else {
        return Err(CliError::Usage(
            "verify checks one format (f64, f32, qI.F): --format auto searches per scene and \
             a per-signal tuned.toml has no scoreboard model"
                .into(),
        ));
    };
    let cfg = VerifyConfig {
        algorithm: args.algorithm,
        fidelity: args.fidelity,
        seed: args.seed,
        rays: usize::try_from(args.rays).map_err(|e| CliError::Usage(e.to_string()))?,
        mutant: args.mutant,
        ..VerifyConfig::with_format(design, format)
    };
    let report = verify::run(&cfg).map_err(|e| match e {
        VerifyError::Config(m) => CliError::Usage(m),
        VerifyError::Elab(e) => CliError::Usage(format!("{}: {e}", cfg.design())),
    })?;
    write_coverage(
        &report.coverage,
        args.coverage.as_deref(),
        args.lcov.as_deref(),
    )?;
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

/// Write `cov` as JSON to `json` and as an LCOV tracefile to `lcov` (with its listing).
fn write_coverage(
    cov: &Coverage,
    json: Option<&Path>,
    lcov: Option<&Path>,
) -> Result<(), CliError> {
    let fail = |p: &Path, e: std::io::Error| CliError::Failure(format!("{}: {e}", p.display()));
    if let Some(path) = json {
        write_json(path, &cov.to_json()).map_err(|e| fail(path, e))?;
    }
    if let Some(path) = lcov {
        let listing = path.with_extension("bins.txt");
        let name = listing
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let text = |t: String| move |w: &mut dyn std::io::Write| w.write_all(t.as_bytes());
        write_atomic(&listing, text(cov.listing())).map_err(|e| fail(&listing, e))?;
        write_atomic(path, text(cov.to_lcov(&name))).map_err(|e| fail(path, e))?;
    }
    Ok(())
}

/// `--merge-coverage A.json B.json ... --out C.json [--lcov C.info]`.
fn merge(args: &VerifyArgs) -> Result<(), CliError> {
    if args.out.is_none() && args.lcov.is_none() {
        return Err(CliError::Usage(
            "--merge-coverage writes --out FILE (JSON) or --lcov FILE".into(),
        ));
    }
    let mut total = Coverage::new();
    for path in &args.merge_coverage {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
        let c = Coverage::from_json(&v)
            .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
        total.merge(&c);
    }
    write_coverage(&total, args.out.as_deref(), args.lcov.as_deref())?;
    stdout(&format!(
        "merged {} coverage files\n{}",
        args.merge_coverage.len(),
        total.table()
    ))
}
