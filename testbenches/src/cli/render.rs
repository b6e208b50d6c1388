//! `rtaccel render`: the arguments, the job they describe, the files it writes and the summary.

use std::io::Write;
use std::path::{Path, PathBuf};

use modules::accel::{Accelerator, Fault, Fidelity};
use tlm::{Limits, SimTime};

use super::args::{job_config, parse_sim_time, parse_stall_fifo, parse_stuck_unit, ModelArgs};
use super::error::{io_error, job_error, wave_error, CliError};
use super::interrupt;
use super::load::load_scene;
use super::progress::RowProgress;
use super::stdout::stdout;
use super::summary::summary;
use crate::job::{self, Pass};
use crate::output::{self, Staged};
use crate::render::RenderSummary;
use crate::waves::{
    centre_row_rays_in, parse_ray_range, WaveError, WaveOptions, WaveStreams, DEFAULT_TRACE_RAYS,
    DEFAULT_TRACE_RAY_COUNT,
};

/// Default scene, relative to the working directory.
pub const DEFAULT_SCENE: &str = "scenes/seed.pov";

/// `rtaccel render`.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// Scene file (default scenes/seed.pov), or an OBJ or PLY model (by its extension),
    /// rendered framed by its bounds under one light.
    pub scene: Option<PathBuf>,
    /// The accelerator.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output PNG (default out/<scene>.png).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Error map PNG against the f64 path (default out/<scene>-error.png).
    #[arg(long)]
    pub error_map: Option<PathBuf>,
    /// Stats JSON (default out/<scene>.json).
    #[arg(long)]
    pub stats: Option<PathBuf>,
    /// Bound the simulated time (from the start of the job), e.g. 500us, 20ms (units ps, ns,
    /// us, ms, s).
    #[arg(long, value_parser = parse_sim_time)]
    pub max_sim_time: Option<SimTime>,
    /// Bound each simulation run (one batch: a row's primary rays, or its shadow rays) in
    /// kernel process activations.
    #[arg(long)]
    pub max_events: Option<u64>,
    /// Fault injection: the unit UNIT hangs after OPS operations (default 0), e.g.
    /// top.accel.pipe.sphere.sqrt@10 (needs --fidelity at).
    #[arg(long, value_name = "UNIT[@OPS]", value_parser = parse_stuck_unit, conflicts_with = "stall_fifo")]
    pub stuck_unit: Option<Fault>,
    /// Fault injection: the process reading FIFO never reads it, e.g. top.accel.idfifo
    /// (needs --fidelity at).
    #[arg(long, value_name = "FIFO", value_parser = parse_stall_fifo)]
    pub stall_fifo: Option<Fault>,
    /// Waveform file (VCD) of the traced rays.
    #[arg(long)]
    pub vcd: Option<PathBuf>,
    /// Waveform file (FST: the VCD's signals and changes, compressed) of the traced rays.
    #[arg(long)]
    pub fst: Option<PathBuf>,
    /// GTKWave save file for the VCD (needs --vcd).
    #[arg(long)]
    pub gtkw: Option<PathBuf>,
    /// Perfetto / Chrome trace JSON (simulated time) of the traced rays.
    #[arg(long)]
    pub perfetto: Option<PathBuf>,
    /// Which rays the wave and trace files cover: A..B, A..=B or N. Default: 4 rays at the
    /// middle of the image's centre row, which reach the scene's objects (the first rays are
    /// the top row, mostly sky); rays are numbered in sending order, primary rays of each row
    /// then its shadow rays, as the f64 pass counts them.
    #[arg(long, value_parser = parse_ray_range)]
    pub trace_rays: Option<std::ops::Range<u64>>,
}

/// The scene path: as given, or scenes/seed.pov (found from the working directory, else from the
/// source tree this binary was built from, so `cargo run` works from anywhere in the checkout).
pub fn scene_path(arg: &Option<PathBuf>) -> PathBuf {
    match arg {
        Some(p) => p.clone(),
        None => {
            let local = PathBuf::from(DEFAULT_SCENE);
            if local.exists() {
                local
            } else {
                let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
                manifest.parent().unwrap_or(manifest).join(DEFAULT_SCENE)
            }
        }
    }
}

pub fn default_output(scene: &Path, suffix: &str) -> PathBuf {
    let stem = scene
        .file_stem()
        .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("out").join(format!("{stem}{suffix}"))
}

pub fn run_render(args: &RenderArgs) -> Result<(), CliError> {
    let path = scene_path(&args.scene);
    let scene = load_scene(&path, &args.model)?.scene;
    for line in &scene.stand_ins {
        eprintln!("stand-in: {line}");
    }
    let limits = Limits {
        max_time: args.max_sim_time,
        max_events: args.max_events,
    };
    let fault = args.stuck_unit.clone().or_else(|| args.stall_fifo.clone());
    if fault.is_some() && args.model.fidelity != Fidelity::At {
        return Err(CliError::Usage(format!(
            "--stuck-unit and --stall-fifo need --fidelity at (got {})",
            args.model.fidelity
        )));
    }
    let mut config = job_config(&path, &args.model, limits, fault);
    let waves = WaveOptions {
        vcd: args.vcd.clone(),
        fst: args.fst.clone(),
        gtkw: args.gtkw.clone(),
        perfetto: args.perfetto.clone(),
        trace_rays: args.trace_rays.clone().unwrap_or(DEFAULT_TRACE_RAYS),
    };
    if waves.is_active() {
        // The wave options' own checks (fidelity, --gtkw without --vcd, empty range) on the
        // accelerator configuration this job builds.
        let mut accel = config.accel_config(0.0);
        waves.apply(&mut accel).map_err(wave_error)?;
        config.trace_rays = accel.trace_rays;
    } else if args.trace_rays.is_some() {
        return Err(CliError::Usage(
            "--trace-rays selects the rays of --vcd, --fst, --gtkw or --perfetto; give one of them"
                .to_string(),
        ));
    }
    let estimate = memory_estimate(config.width, config.height);
    check_memory(config.width, config.height, estimate, mem_available())?;
    interrupt::install().map_err(CliError::Failure)?;
    let mut progress = RowProgress::new(config.height)?;
    let mut current: Option<Pass> = None;
    let mut on_row = |pass: Pass, done: u32, _| {
        if current != Some(pass) {
            progress.start(pass.name());
            current = Some(pass);
        }
        progress.tick(done);
    };
    let window = |reference: &RenderSummary| centre_row_rays_in(reference, DEFAULT_TRACE_RAY_COUNT);
    let window: Option<&job::TraceWindow> =
        (waves.is_active() && args.trace_rays.is_none()).then_some(&window);
    let mut streams: Option<Result<WaveStreams, WaveError>> = None;
    let mut on_elaborated = |acc: &Accelerator| {
        if waves.is_active() {
            streams = Some(waves.start(acc));
        }
    };
    let outcome = job::run_job_streamed(
        &scene,
        &config,
        window,
        &mut on_elaborated,
        &mut on_row,
        &interrupt::interrupted,
    );
    progress.finish();
    let outcome = outcome
        .map_err(|e| job_error(&path, &config, e))?
        .ok_or(CliError::Interrupted)?;
    if let Some(s) = &outcome.stats.format_search {
        let _ = writeln!(
            std::io::stderr(),
            "format auto: {} ({}){}",
            outcome.stats.format,
            s.candidate,
            if s.meets_target {
                format!(", meets {} dB", s.target_psnr_db)
            } else {
                format!(
                    ": no candidate meets {} dB on this design; the most accurate that fits",
                    s.target_psnr_db
                )
            }
        );
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_output(&path, ".png"));
    let err_map = args
        .error_map
        .clone()
        .unwrap_or_else(|| default_output(&path, "-error.png"));
    let stats_path = args
        .stats
        .clone()
        .unwrap_or_else(|| default_output(&path, ".json"));
    let mut staged = Staged::default();
    staged
        .stage(&out, |w| output::png(w, &outcome.image))
        .map_err(|e| io_error(&out, e))?;
    staged
        .stage(&err_map, |w| output::png(w, &outcome.error_map))
        .map_err(|e| io_error(&err_map, e))?;
    staged
        .stage(&stats_path, |w| output::json(w, &outcome.stats))
        .map_err(|e| io_error(&stats_path, e))?;
    if let Some(streams) = streams {
        streams
            .map_err(wave_error)?
            .stage(&mut staged)
            .map_err(wave_error)?;
    }
    if interrupt::interrupted() {
        return Err(CliError::Interrupted);
    }
    let wrote = staged
        .commit()
        .map_err(|e| CliError::Failure(format!("cannot write the outputs: {e}")))?;
    let wrote: Vec<String> = wrote.iter().map(|p| p.display().to_string()).collect();
    stdout(&format!(
        "{}wrote {}\n",
        summary(&outcome.stats),
        wrote.join(", ")
    ))
}

/// Bytes `rtaccel render` keeps for a `width` x `height` image: the image and the error map
/// (the rows it works on and the tables per row are small beside them).
pub fn memory_estimate(width: u32, height: u32) -> u64 {
    u64::from(width) * u64::from(height) * job::STREAMED_BYTES_PER_PIXEL
}

/// The memory available to a new process (`MemAvailable` of `/proc/meminfo`), in bytes; `None`
/// where there is no such file (other systems than Linux: the check is skipped).
pub fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line
        .trim_start_matches("MemAvailable:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    kb.checked_mul(1024)
}

/// Refuses (exit 2) a render whose `estimate` exceeds the `available` memory.
pub fn check_memory(
    width: u32,
    height: u32,
    estimate: u64,
    available: Option<u64>,
) -> Result<(), CliError> {
    const MIB: u64 = 1024 * 1024;
    match available {
        Some(avail) if estimate > avail => Err(CliError::Usage(format!(
            "--size {width}x{height} needs an estimated {} MiB ({} bytes a pixel: the image and \
             the error map), more than the {} MiB this machine has available (MemAvailable); \
             choose a smaller --size",
            estimate.div_ceil(MIB),
            job::STREAMED_BYTES_PER_PIXEL,
            avail / MIB
        ))),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_render_larger_than_memory_is_refused_with_the_figure() {
        let estimate = memory_estimate(8192, 8192);
        assert_eq!(estimate, 8192 * 8192 * 6);
        let err = check_memory(8192, 8192, estimate, Some(100 * 1024 * 1024)).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        let msg = err.to_string();
        assert!(msg.contains("384 MiB") && msg.contains("100 MiB"), "{msg}");
        assert!(check_memory(8192, 8192, estimate, Some(estimate)).is_ok());
        assert!(check_memory(8192, 8192, estimate, None).is_ok());
        #[cfg(target_os = "linux")]
        assert!(mem_available().is_some_and(|m| m > 0));
    }
}
