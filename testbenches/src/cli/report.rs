//! `rtaccel report`: the arguments, the sweep or merge they ask for, progress on stderr.

use std::path::PathBuf;

use modules::accel::{Fidelity, LinkPreset, Preset};
use modules::format::FormatChoice;
use modules::Algorithm;

use super::args::{parse_one, parse_shard, parse_size, Size};
use super::error::CliError;
use crate::output;
use crate::report::{
    default_size, read_shards, render_report, run_sweep, write_report, Sweep,
    DEFAULT_PRIMARY_TEST_BUDGET,
};
use crate::scene::parse_file;

/// `rtaccel report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Scene file (not with --merge).
    #[arg(required_unless_present = "merge")]
    pub scene: Option<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Image size WxH (default 320x240, halved until pixels x objects is at most 2,000,000:
    /// many.pov's 251 objects give 80x60).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<Size>,
    /// Formats, comma-separated (default f64,f32,q8.24,q16.16,q24.8,q32.32,auto).
    #[arg(long, value_delimiter = ',', value_parser = parse_one::<FormatChoice>)]
    pub formats: Option<Vec<FormatChoice>>,
    /// Algorithms (default textbook,robust).
    #[arg(long, value_delimiter = ',', value_parser = parse_one::<Algorithm>)]
    pub algorithms: Option<Vec<Algorithm>>,
    /// Presets (default seed-shared,seed-parallel,pipelined).
    #[arg(long, value_delimiter = ',', value_parser = parse_one::<Preset>)]
    pub presets: Option<Vec<Preset>>,
    /// Fidelities (default at,lt; untimed allowed).
    #[arg(long, value_delimiter = ',', value_parser = parse_one::<Fidelity>)]
    pub fidelities: Option<Vec<Fidelity>>,
    /// Host link: scemi or pcie.
    #[arg(long, default_value = "scemi", value_parser = parse_one::<LinkPreset>)]
    pub link: LinkPreset,
    /// Rays the host may have unanswered.
    #[arg(long, default_value_t = 1)]
    pub rays_in_flight: usize,
    /// Worker threads, 1 to the machine's cores (default: all cores; more is clamped to the
    /// cores, 0 is refused); the files do not depend on it.
    #[arg(long, value_parser = super::args::parse_jobs)]
    pub jobs: Option<usize>,
    /// Run slice I of N (rows with index mod N = I) and write DIR/shard-I-of-N.json only.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Join the slices in these directories into the report in --out.
    #[arg(long, num_args = 1.., conflicts_with_all = ["scene", "shard"])]
    pub merge: Option<Vec<PathBuf>>,
}

/// Runs `rtaccel report`.
pub fn run_report(args: &ReportArgs) -> Result<(), CliError> {
    let fail = |e: String| CliError::Failure(e);
    if let Some(dirs) = &args.merge {
        let shards = read_shards(dirs).map_err(CliError::Usage)?;
        let report = render_report(&shards).map_err(CliError::Usage)?;
        write_report(&args.out, &report)
            .map_err(|e| fail(format!("{}: {e}", args.out.display())))?;
        eprintln!("merged {} slices into {}", shards.len(), args.out.display());
        return Ok(());
    }
    let path = args
        .scene
        .clone()
        .ok_or_else(|| CliError::Usage("a scene or --merge is needed".into()))?;
    let scene = parse_file(&path)?;
    let objects = scene.shapes().len();
    let (width, height) = match args.size {
        Some(s) => (s.width, s.height),
        None => {
            let (w, h) = default_size(objects);
            if (w, h) != (320, 240) {
                eprintln!("{objects} objects: default size {w}x{h} (pixels x objects <= {DEFAULT_PRIMARY_TEST_BUDGET}; --size to change)");
            }
            (w, h)
        }
    };
    let mut sweep = Sweep::new(&path.display().to_string(), width, height);
    if let Some(v) = &args.formats {
        sweep.formats = v.clone();
    }
    if let Some(v) = &args.algorithms {
        sweep.algorithms = v.clone();
    }
    if let Some(v) = &args.presets {
        sweep.presets = v.clone();
    }
    if let Some(v) = &args.fidelities {
        sweep.fidelities = v.clone();
    }
    sweep.link = args.link;
    sweep.rays_in_flight = args.rays_in_flight;
    let progress = |line: String| eprintln!("{line}");
    let shard = run_sweep(&scene, &sweep, args.shard, args.jobs, &progress).map_err(fail)?;
    match args.shard {
        Some((i, n)) => {
            let p = args.out.join(format!("shard-{i}-of-{n}.json"));
            output::write_json(&p, &shard).map_err(|e| fail(format!("{}: {e}", p.display())))?;
            eprintln!("wrote {}", p.display());
        }
        None => {
            let report = render_report(&[shard]).map_err(fail)?;
            write_report(&args.out, &report)
                .map_err(|e| fail(format!("{}: {e}", args.out.display())))?;
            eprintln!("wrote {}/report.md, report.csv, error-vs-speed.png, wall.md, wall.csv, speed-vs-timing-error.png", args.out.display());
        }
    }
    Ok(())
}
