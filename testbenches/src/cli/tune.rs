//! `rtaccel tune`: per-signal word lengths for a scene ([`crate::tune`]), written as
//! `tuned.toml` (the choice), `tune.csv` (every candidate measured on the full image, the
//! Pareto front marked) and `tune.png`; or, with `--format FILE`, one description measured.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use modules::accel::Design;
use modules::accel::Fidelity;
use modules::format::{FixedFormat, Format};
use modules::tuning::{format_resources, read_tuned, Signal, TunedFormat};
use modules::Algorithm;

use super::args::{parse_algorithm, parse_design_file, parse_preset, parse_size, Size};
use super::error::{job_error, CliError};
use super::render::scene_path;
use super::stdout::stdout;
use crate::job::{self, JobConfig};
use crate::output::{self, Staged};
use crate::render::{Culling, RenderOptions};
use crate::scene::parse_file;
use crate::tune::{
    self, measure, meets, paths_of, reference_and_ranges, TuneConfig, TuneOutcome,
    DEFAULT_TARGET_PSNR_DB,
};

/// `rtaccel tune`.
#[derive(Debug, Clone, clap::Args)]
pub struct TuneArgs {
    /// Scene file (default scenes/seed.pov).
    pub scene: Option<PathBuf>,
    /// Image size WxH the result is confirmed on (and ranges observed at).
    #[arg(long, default_value = "320x240", value_parser = parse_size)]
    pub size: Size,
    /// Image size WxH the search renders [default: half the size in each direction].
    #[arg(long, value_parser = parse_size)]
    pub search_size: Option<Size>,
    /// Accelerator preset whose units are costed.
    #[arg(long, default_value = "seed-parallel", value_parser = parse_preset)]
    pub preset: Design,
    /// A design file instead of a preset.
    #[arg(long, value_name = "FILE", value_parser = parse_design_file, conflicts_with = "preset")]
    pub design: Option<Design>,
    /// Ray-sphere algorithm: robust (default here: it keeps squares in the accumulator) or
    /// textbook.
    #[arg(long, default_value = "robust", value_parser = parse_algorithm)]
    pub algorithm: Algorithm,
    /// PSNR target against the f64 reference, dB.
    #[arg(long, default_value_t = DEFAULT_TARGET_PSNR_DB)]
    pub target_psnr: f64,
    /// Most pixels whose primary ray may hit another object than the f64 reference's [default:
    /// no bound].
    #[arg(long)]
    pub max_misclassified: Option<u64>,
    /// Output directory [default: out/tune-SCENE, SCENE the file name without .pov].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Measure this tuned.toml (or a format name) on the scene instead of searching.
    #[arg(long, value_name = "FILE")]
    pub format: Option<String>,
    /// Search again even if the output directory holds this search's result (same scene
    /// content, sizes, design, algorithm, target and rtaccel version: tune.key).
    #[arg(long)]
    pub rerun: bool,
}

fn size(s: Size) -> RenderOptions {
    RenderOptions {
        width: s.width,
        height: s.height,
    }
}

/// A `--format` value: a format name, else a tuned.toml path.
pub fn parse_tuned_arg(s: &str) -> Result<TunedFormat, CliError> {
    if let Ok(f) = s.parse::<modules::format::Format>() {
        return Ok(TunedFormat::Uniform(f));
    }
    read_tuned(Path::new(s)).map_err(|e| CliError::Usage(e.to_string()))
}

fn psnr_text(p: f64) -> String {
    if p.is_finite() {
        format!("{p:.2}")
    } else {
        "inf".to_string()
    }
}

/// `rtaccel tune`.
pub fn run_tune(args: &TuneArgs) -> Result<(), CliError> {
    let path = scene_path(&args.scene);
    let scene = parse_file(&path)?;
    if !(args.target_psnr.is_finite() && args.target_psnr > 0.0) {
        return Err(CliError::Usage(format!(
            "--target-psnr {}: expected a positive number of dB",
            args.target_psnr
        )));
    }
    let design = args.design.unwrap_or(args.preset);
    let mut config = TuneConfig::for_design(size(args.size), design);
    if let Some(s) = args.search_size {
        config.search_size = size(s);
    }
    config.algorithm = args.algorithm;
    config.target_psnr_db = args.target_psnr;
    config.max_misclassified = args.max_misclassified;
    let mut out = String::new();
    let w = |out: &mut String, s: String| -> Result<(), CliError> {
        out.push_str(&s);
        out.push('\n');
        Ok(())
    };
    let what = format!(
        "{} at {}x{} ({}, {})",
        path.display(),
        args.size.width,
        args.size.height,
        design.name(),
        args.algorithm
    );
    if let Some(f) = &args.format {
        let format = parse_tuned_arg(f)?;
        let culling = config.culling(scene.shapes().len());
        let (reference, _) = reference_and_ranges(&scene, args.algorithm, culling, config.size)
            .map_err(CliError::Failure)?;
        let m = measure(
            &scene,
            &format,
            args.algorithm,
            config.camera_unit(),
            culling,
            config.size,
            &reference,
        )
        .map_err(CliError::Failure)?;
        let r = format_resources(design, &format, args.algorithm, paths_of(&scene.shapes()));
        w(&mut out, format!("measure {what}: {format}"))?;
        if let Some(note) = culling_note(&config, scene.shapes().len()) {
            w(&mut out, note)?;
        }
        w(
            &mut out,
            format!(
                "PSNR {} dB, misclassified {}, DSP48E {}, LUTs {}, flip-flops {}, overflows {}, \
                 div-by-zero {}, invalid {}; {} the {} dB target",
                psnr_text(m.psnr_db),
                m.misclassified,
                r.dsp,
                r.luts,
                r.flip_flops,
                m.exceptions.overflows,
                m.exceptions.div_by_zero,
                m.exceptions.invalid,
                if meets(&config, &m) {
                    "meets"
                } else {
                    "misses"
                },
                args.target_psnr
            ),
        )?;
        if let Some(per) = &m.per_signal {
            for sig in Signal::ALL {
                let c = per.get(sig);
                if c.any() {
                    w(
                        &mut out,
                        format!(
                            "  {sig}: overflows {}, div-by-zero {}, invalid {}",
                            c.overflows, c.div_by_zero, c.invalid
                        ),
                    )?;
                }
            }
        }
        return stdout(&out);
    }
    let dir = args.out.clone().unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from("out").join(format!("tune-{stem}"))
    });
    // What the result depends on (the scene's content, sizes, design, algorithm, target and
    // rtaccel version), as `auto`'s cache keys it.
    let key = tune::auto::search_key(&scene, &config);
    if !args.rerun {
        if let Some(text) = cached(&dir, &key) {
            let _ = writeln!(
                std::io::stderr(),
                "tune: {} holds this search's result (tune.key); --rerun searches again",
                dir.display()
            );
            return stdout(&text);
        }
    }
    let started = Instant::now();
    let outcome = tune::tune(&scene, &config).map_err(CliError::Failure)?;
    let wall = started.elapsed();
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Failure(format!("{}: {e}", dir.display())))?;
    let chosen = outcome.chosen();
    // The `at` model's time per test with the choice and with q16.16 (predicted: each unit
    // timed at its widths).
    let at_ns = |f: &TunedFormat| -> Result<Option<f64>, CliError> {
        let job = JobConfig {
            scene: path.display().to_string(),
            width: args.size.width,
            height: args.size.height,
            format: (*f).into(),
            algorithm: args.algorithm,
            fidelity: Fidelity::At,
            allow_unfit: true,
            ..JobConfig::new(design)
        };
        let run = job::run_job(&scene, &job).map_err(|e| job_error(&path, &job, e))?;
        Ok(run.stats.ns_per_test)
    };
    let q16 = TunedFormat::Uniform(Format::Fixed(FixedFormat::Q16_16));
    let (ns_choice, ns_q16) = (at_ns(&chosen.format)?, at_ns(&q16)?);
    let mut info = tuned_info(&path, args, &config, &outcome);
    if let Some(ns) = ns_choice {
        info.push(("ns_per_test".to_string(), format!("{ns:?}")));
    }
    let toml = chosen.format.to_toml(
        &format!(
            "rtaccel tune {what}: the cheapest description meeting {} dB (docs/tuning.md)",
            args.target_psnr
        ),
        &info,
    );
    let csv = candidates_csv(&outcome);
    let caption = format!("rtaccel tune: {what}");
    let png =
        tune::plot::plot_tune(&outcome, args.target_psnr, &caption).map_err(CliError::Failure)?;
    w(
        &mut out,
        format!(
            "tune {what}: target {} dB{}",
            args.target_psnr,
            args.max_misclassified
                .map_or(String::new(), |n| format!(", at most {n} misclassified"))
        ),
    )?;
    let bits: Vec<String> = outcome
        .used
        .iter()
        .map(|s| format!("{s} {}", outcome.int_bits[s.index()]))
        .collect();
    w(&mut out, format!("integer bits: {}", bits.join(", ")))?;
    if let Some(note) = culling_note(&config, scene.shapes().len()) {
        w(&mut out, note)?;
    }
    w(
        &mut out,
        format!(
            "{:<10} {:>6} {:>7} {:>7} {:>8} {:>6}  {}",
            "candidate", "DSP48E", "LUTs", "FFs", "PSNR dB", "miscl", "meets pareto"
        ),
    )?;
    for (i, c) in outcome.candidates.iter().enumerate() {
        w(
            &mut out,
            format!(
                "{:<10} {:>6} {:>7} {:>7} {:>8} {:>6}  {:<5} {}{}",
                c.label,
                c.resources.dsp,
                c.resources.luts,
                c.resources.flip_flops,
                psnr_text(c.measure.psnr_db),
                c.measure.misclassified,
                if c.meets { "yes" } else { "no" },
                if c.pareto { "yes" } else { "no" },
                if i == outcome.choice {
                    "  <- choice"
                } else {
                    ""
                }
            ),
        )?;
    }
    let verdict = if outcome.met {
        "meets the target".to_string()
    } else {
        "no candidate meets the target: the most accurate that fits".to_string()
    };
    w(
        &mut out,
        format!("choice: {} ({verdict}): {}", chosen.label, chosen.format),
    )?;
    let ns_text = |ns: Option<f64>| ns.map_or("-".to_string(), |v| format!("{v:.1}"));
    w(
        &mut out,
        format!(
            "ns per test (at model, predicted): {} with the choice, {} with q16.16",
            ns_text(ns_choice),
            ns_text(ns_q16)
        ),
    )?;
    if let TunedFormat::Signals(g) = &chosen.format {
        for u in modules::tuning::tuned_units(design, g, args.algorithm, paths_of(&scene.shapes()))
        {
            w(
                &mut out,
                format!(
                    "  {} ({}, {} x {}): DSP48E {}, LUTs {}, flip-flops {}",
                    u.name,
                    u.kind,
                    u.widths.0,
                    u.widths.1,
                    u.resources.dsp,
                    u.resources.luts,
                    u.resources.flip_flops
                ),
            )?;
        }
    }
    w(
        &mut out,
        format!(
            "wrote {}, {}, {}",
            dir.join("tuned.toml").display(),
            dir.join("tune.csv").display(),
            dir.join("tune.png").display()
        ),
    )?;
    let io = |e: std::io::Error| CliError::Failure(format!("{}: {e}", dir.display()));
    let mut staged = Staged::default();
    staged
        .stage(&dir.join("tuned.toml"), |f| f.write_all(toml.as_bytes()))
        .map_err(io)?;
    staged
        .stage(&dir.join("tune.csv"), |f| f.write_all(csv.as_bytes()))
        .map_err(io)?;
    staged
        .stage(&dir.join("tune.png"), |f| output::png(f, &png))
        .map_err(io)?;
    staged
        .stage(&dir.join("tune.txt"), |f| f.write_all(out.as_bytes()))
        .map_err(io)?;
    staged
        .stage(&dir.join("tune.key"), |f| f.write_all(key.as_bytes()))
        .map_err(io)?;
    staged.commit().map_err(io)?;
    let _ = writeln!(
        std::io::stderr(),
        "tune: {} renders of {}x{} searched, {} of {}x{} refined, {:.2} s wall",
        outcome.search_evaluations,
        config.search_size.width,
        config.search_size.height,
        outcome.full_evaluations,
        config.size.width,
        config.size.height,
        wall.as_secs_f64()
    );
    stdout(&out)
}

/// What the output says when the measures cull through the hierarchy (docs/tuning.md,
/// "Culling"): nothing when every ray meets every object.
fn culling_note(config: &TuneConfig, objects: usize) -> Option<String> {
    match config.culling(objects) {
        Culling::Exhaustive => None,
        Culling::Hierarchy if config.traversal_unit() => Some(
            "culling: each ray is tested against the objects whose leaf boxes it reaches, as \
             the traversal unit does (ranges observed over those pairs)"
                .to_string(),
        ),
        Culling::Hierarchy => Some(format!(
            "culling: {objects} objects (more than {}): each ray is tested against the objects \
             whose leaf boxes it reaches, though this design tests every object: a hit a format \
             gives outside an object's box is not seen (ranges observed over every pair)",
            tune::EXHAUSTIVE_MAX_OBJECTS
        )),
    }
}

/// The stored summary when `dir` holds a complete result of the search `key` names.
fn cached(dir: &Path, key: &str) -> Option<String> {
    let stored = std::fs::read_to_string(dir.join("tune.key")).ok()?;
    if stored != key {
        return None;
    }
    if !["tuned.toml", "tune.csv", "tune.png"]
        .iter()
        .all(|f| dir.join(f).is_file())
    {
        return None;
    }
    std::fs::read_to_string(dir.join("tune.txt")).ok()
}

fn tuned_info(
    path: &Path,
    args: &TuneArgs,
    config: &TuneConfig,
    outcome: &TuneOutcome,
) -> Vec<(String, String)> {
    let c = outcome.chosen();
    let q = |s: &str| format!("{s:?}");
    let mut v = vec![
        ("scene".to_string(), q(&path.display().to_string())),
        (
            "size".to_string(),
            q(&format!("{}x{}", args.size.width, args.size.height)),
        ),
        (
            "search_size".to_string(),
            q(&format!(
                "{}x{}",
                config.search_size.width, config.search_size.height
            )),
        ),
        ("design".to_string(), q(config.design.name())),
        ("algorithm".to_string(), q(&config.algorithm.to_string())),
        (
            "target_psnr_db".to_string(),
            format!("{:?}", config.target_psnr_db),
        ),
        ("choice".to_string(), q(&c.label)),
        ("met".to_string(), outcome.met.to_string()),
        ("psnr_db".to_string(), q(&psnr_text(c.measure.psnr_db))),
        (
            "misclassified".to_string(),
            c.measure.misclassified.to_string(),
        ),
        ("dsp48e".to_string(), c.resources.dsp.to_string()),
        ("luts".to_string(), c.resources.luts.to_string()),
        ("flip_flops".to_string(), c.resources.flip_flops.to_string()),
    ];
    let unused: Vec<&str> = Signal::ALL
        .iter()
        .filter(|s| !outcome.used.contains(s))
        .map(|s| s.name())
        .collect();
    v.push((
        "unused_signals".to_string(),
        format!(
            "[{}]",
            unused.iter().map(|s| q(s)).collect::<Vec<_>>().join(", ")
        ),
    ));
    v
}

/// `tune.csv`: one row per candidate measured on the full image.
pub fn candidates_csv(outcome: &TuneOutcome) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record([
        "candidate",
        "format",
        "dsp48e",
        "luts",
        "flip_flops",
        "psnr_db",
        "misclassified",
        "overflows",
        "div_by_zero",
        "invalid",
        "meets",
        "fits",
        "pareto",
        "chosen",
    ]);
    for (i, c) in outcome.candidates.iter().enumerate() {
        let m = &c.measure;
        let _ = w.write_record([
            c.label.clone(),
            c.format.to_string(),
            c.resources.dsp.to_string(),
            c.resources.luts.to_string(),
            c.resources.flip_flops.to_string(),
            psnr_text(m.psnr_db),
            m.misclassified.to_string(),
            m.exceptions.overflows.to_string(),
            m.exceptions.div_by_zero.to_string(),
            m.exceptions.invalid.to_string(),
            c.meets.to_string(),
            c.fits.to_string(),
            c.pareto.to_string(),
            (i == outcome.choice).to_string(),
        ]);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}
