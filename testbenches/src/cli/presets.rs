//! `rtaccel presets`: each preset's clock, multipliers, slices, latencies and fit.

use modules::accel::presets;
use modules::format::Format;
use modules::Algorithm;

use super::args::{parse_algorithm, parse_exact_format};
use super::error::CliError;
use super::stdout::stdout;

/// `rtaccel presets`.
#[derive(Debug, Clone, clap::Args)]
pub struct PresetsArgs {
    /// Number format the figures are for.
    #[arg(long, default_value = "q16.16", value_parser = parse_exact_format)]
    pub format: Format,
    /// Ray-sphere algorithm the figures are for.
    #[arg(long, default_value = "textbook", value_parser = parse_algorithm)]
    pub algorithm: Algorithm,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run_presets(args: &PresetsArgs) -> Result<(), CliError> {
    let list = presets(args.format, args.algorithm);
    if args.json {
        let json =
            serde_json::to_string_pretty(&list).map_err(|e| CliError::Failure(e.to_string()))?;
        return stdout(&format!("{json}\n"));
    }
    let mut t = format!(
        "presets, figures for a plane-and-sphere scene in {} {} (latencies and IIs in cycles):\n",
        args.format, args.algorithm
    );
    for p in &list {
        t.push_str(&p.to_string());
    }
    stdout(&t)
}
