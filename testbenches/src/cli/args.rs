//! The arguments every command shares and the value types and parsers of all of them: image
//! size, accelerator model, simulated time, fault injection, number lists, shards.

use std::path::{Path, PathBuf};

use modules::accel::{Design, Fault, Fidelity, LinkPreset};
use modules::format::{Format, FormatChoice};
use modules::Algorithm;
use tlm::{Limits, SimTime};

use crate::job::JobConfig;

/// Largest accepted image side, pixels.
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// Largest accepted image, pixels.
pub const MAX_IMAGE_PIXELS: u64 = 64 * 1024 * 1024;

/// How to build the accelerator (shared by `render` and `check`).
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// Image size WxH.
    #[arg(long, default_value = "320x240", value_parser = parse_size)]
    pub size: Size,
    /// Accelerator preset: a shipped design (seed-naive, seed-shared, seed-parallel, pipelined,
    /// and the design exploration: `rtaccel presets` lists them).
    #[arg(long, default_value = "seed-parallel", value_parser = parse_preset)]
    pub preset: Design,
    /// A design file (TOML, the format of the shipped designs/*.toml) instead of a preset.
    #[arg(long, value_name = "FILE", value_parser = parse_design_file, conflicts_with = "preset")]
    pub design: Option<Design>,
    /// Datapath number format: f64, f32, qI.F (q16.16, q8.24, q12.20, ...), a tuned.toml file
    /// (one format or one per signal group), or auto: `rtaccel tune`'s search for this scene,
    /// size, design and algorithm at 50 dB, cached in out/tune-auto.
    #[arg(long, default_value = "q16.16", value_parser = parse_format)]
    pub format: FormatChoice,
    /// Ray-sphere algorithm: textbook (the seed's) or robust.
    #[arg(long, default_value = "textbook", value_parser = parse_algorithm)]
    pub algorithm: Algorithm,
    /// Timing fidelity: at (approximately timed), lt (loosely timed) or untimed.
    #[arg(long, default_value = "at", value_parser = parse_fidelity)]
    pub fidelity: Fidelity,
    /// Host link: scemi (the seed's Sce-Mi bridge) or pcie (a lean PCIe link) [default: the
    /// design's; scemi for the seed's designs].
    #[arg(long, value_parser = parse_link)]
    pub link: Option<LinkPreset>,
    /// Rays the host may have unanswered [default: the design's; 1 for the seed's designs, a
    /// host blocking on each ray].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_048_576))]
    pub rays_in_flight: Option<u32>,
    /// ObjectCache slots [default: the design's; 256 for the seed's designs].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_048_576))]
    pub cache_capacity: Option<u32>,
    /// Simulate a preset whose DSP48E slices exceed its device (seed-naive) instead of refusing.
    #[arg(long)]
    pub allow_unfit: bool,
    /// A folder searched for `#include` files after the scene's own (repeatable; POV-Ray's +L),
    /// before the `Library_Path` entries of POV-Ray's configuration files.
    #[arg(long = "library-path", value_name = "DIR")]
    pub library_path: Vec<PathBuf>,
    /// Render unsupported appearance features (a pattern, media, radiosity, photons, focal
    /// blur) with a documented stand-in, each listed on stderr and in the stats (`stand_ins`),
    /// instead of stopping; geometry is never approximated.
    #[arg(long)]
    pub stand_in: bool,
}

impl ModelArgs {
    /// How the scene is parsed for this job: its library path, stand-ins and image size.
    pub fn parse_options(&self) -> crate::scene::ParseOptions {
        crate::scene::ParseOptions {
            library_paths: self.library_path.clone(),
            povray_ini: true,
            image_width: self.size.width,
            image_height: self.size.height,
            stand_in: self.stand_in,
            max_tokens: crate::scene::DEFAULT_MAX_TOKENS,
        }
    }
}

pub fn parse_format(s: &str) -> Result<FormatChoice, String> {
    match s.parse::<FormatChoice>() {
        Ok(f) => Ok(f),
        Err(e) if !Path::new(s).is_file() => Err(e.to_string()),
        // A tuned.toml: one format, or one per signal group.
        Err(_) => modules::tuning::read_tuned(Path::new(s))
            .map(FormatChoice::from)
            .map_err(|e| e.to_string()),
    }
}

pub fn parse_algorithm(s: &str) -> Result<Algorithm, String> {
    s.parse::<Algorithm>().map_err(|e| e.to_string())
}

pub fn parse_preset(s: &str) -> Result<Design, String> {
    s.parse::<Design>().map_err(|e| e.to_string())
}

/// `--design FILE`: the file read and checked (errors name the file, line, column and key).
pub fn parse_design_file(s: &str) -> Result<Design, String> {
    Design::load(Path::new(s)).map_err(|e| e.to_string())
}

impl ModelArgs {
    /// The design: `--design FILE`, else `--preset NAME`.
    pub fn design(&self) -> Design {
        self.design.unwrap_or(self.preset)
    }
}

pub fn parse_fidelity(s: &str) -> Result<Fidelity, String> {
    s.parse::<Fidelity>()
}

pub fn parse_link(s: &str) -> Result<LinkPreset, String> {
    s.parse::<LinkPreset>()
}

/// Parses a simulated time `<integer><unit>` (`ps`, `ns`, `us`, `ms`, `s`), e.g. `500us`.
pub fn parse_sim_time(s: &str) -> Result<SimTime, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !c.is_ascii_digit())
        .ok_or_else(|| format!("`{s}` has no unit (ps, ns, us, ms or s), e.g. 500us"))?;
    let (n, unit) = t.split_at(split);
    let n: u64 = n
        .parse()
        .map_err(|_| format!("`{s}` is not <integer><unit>, e.g. 500us"))?;
    let scale: u64 = match unit.trim() {
        "ps" => 1,
        "ns" => 1_000,
        "us" => 1_000_000,
        "ms" => 1_000_000_000,
        "s" => 1_000_000_000_000,
        u => {
            return Err(format!(
                "unknown time unit `{u}` in `{s}` (ps, ns, us, ms or s)"
            ))
        }
    };
    n.checked_mul(scale)
        .map(SimTime::from_ps)
        .ok_or_else(|| format!("`{s}` is too large"))
}

pub fn parse_stuck_unit(s: &str) -> Result<Fault, String> {
    let (unit, ops) = match s.split_once('@') {
        Some((u, n)) => (
            u,
            n.trim()
                .parse::<u64>()
                .map_err(|_| format!("`{n}` is not a number of operations (UNIT@OPS)"))?,
        ),
        None => (s, 0),
    };
    if unit.trim().is_empty() {
        return Err("the unit name is empty (UNIT[@OPS])".to_string());
    }
    Ok(Fault::StuckUnit {
        unit: unit.trim().to_string(),
        after_ops: ops,
    })
}

pub fn parse_stall_fifo(s: &str) -> Result<Fault, String> {
    if s.trim().is_empty() {
        return Err("the FIFO name is empty".to_string());
    }
    Ok(Fault::StalledFifo {
        fifo: s.trim().to_string(),
    })
}

/// Parses `N` comma-separated finite numbers.
pub fn parse_numbers<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated numbers, found {}",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .trim()
            .parse()
            .map_err(|_| format!("`{p}` is not a number"))?;
        if !v.is_finite() {
            return Err(format!("`{p}` is not finite"));
        }
        *o = v;
    }
    Ok(out)
}

pub fn parse_exact_format(s: &str) -> Result<Format, String> {
    s.parse::<Format>().map_err(|e| e.to_string())
}

/// Image size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Default for Size {
    fn default() -> Self {
        Size {
            width: 320,
            height: 240,
        }
    }
}

/// Parses `WxH`, rejecting zero and absurd sizes.
pub fn parse_size(s: &str) -> Result<Size, String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WxH (for example 320x240)"))?;
    let parse = |v: &str, what: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("{what} `{v}` is not a whole number of pixels"))
    };
    let (width, height) = (parse(w, "width")?, parse(h, "height")?);
    if width == 0 || height == 0 {
        return Err(format!("image size {width}x{height} is empty"));
    }
    if width > MAX_IMAGE_SIDE
        || height > MAX_IMAGE_SIDE
        || u64::from(width) * u64::from(height) > MAX_IMAGE_PIXELS
    {
        return Err(format!(
            "image size {width}x{height} is too large (at most {MAX_IMAGE_SIDE} per side and {MAX_IMAGE_PIXELS} pixels)"
        ));
    }
    Ok(Size { width, height })
}

/// The job a `render` or `check` command line describes.
/// Where `--format auto` keeps its searches (relative to the working directory, beside the
/// other default outputs).
pub const AUTO_CACHE_DIR: &str = "out/tune-auto";

pub fn job_config(
    scene: &Path,
    model: &ModelArgs,
    limits: Limits,
    fault: Option<Fault>,
) -> JobConfig {
    JobConfig {
        scene: scene.display().to_string(),
        width: model.size.width,
        height: model.size.height,
        preset: model.design(),
        format: model.format,
        algorithm: model.algorithm,
        fidelity: model.fidelity,
        link: model.link.map_or(model.design().link, |l| l.params()),
        rays_in_flight: model
            .rays_in_flight
            .map_or(model.design().rays_in_flight, |n| n as usize),
        cache_capacity: model
            .cache_capacity
            .map_or(model.design().object_cache_slots, |n| n as usize),
        limits,
        fault,
        trace_rays: None,
        record: false,
        allow_unfit: model.allow_unfit,
        tune_cache: Some(AUTO_CACHE_DIR.into()),
    }
}

pub fn parse_one<T: std::str::FromStr>(s: &str) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    s.trim().parse::<T>().map_err(|e| format!("`{s}`: {e}"))
}

/// `--jobs N`: worker threads, 1 to this machine's cores. `0` is refused; more than the cores
/// is clamped to the cores (more threads than cores would only share them).
pub fn parse_jobs(s: &str) -> Result<usize, String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    jobs_within(s, cores)
}

/// [`parse_jobs`] on a machine with `cores` cores.
pub fn jobs_within(s: &str, cores: usize) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|e| format!("`{s}` is not a thread count ({e}); expected 1 to {cores}"))?;
    if n == 0 {
        return Err(format!(
            "0 threads would run nothing; expected 1 to {cores} (this machine's cores)"
        ));
    }
    Ok(n.min(cores))
}

/// `--shard I/N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}` is not I/N (for example 0/4)"))?;
    let (i, n): (usize, usize) = (
        i.trim()
            .parse()
            .map_err(|_| format!("shard index `{i}` is not a number"))?,
        n.trim()
            .parse()
            .map_err(|_| format!("shard count `{n}` is not a number"))?,
    );
    if n == 0 || i >= n {
        return Err(format!("shard {i}/{n}: need 0 <= I < N"));
    }
    Ok((i, n))
}

#[cfg(test)]
mod tests {

    #[test]
    fn jobs_are_one_to_the_cores() {
        assert_eq!(jobs_within("1", 2), Ok(1));
        assert_eq!(jobs_within("2", 2), Ok(2));
        assert_eq!(jobs_within("64", 2), Ok(2));
        assert!(jobs_within("0", 2).unwrap_err().contains("1 to 2"));
        assert!(jobs_within("x", 4)
            .unwrap_err()
            .contains("not a thread count"));
        assert!(parse_jobs("1").is_ok());
    }

    use super::*;

    #[test]
    fn sim_times_need_a_unit_and_fit() {
        assert_eq!(parse_sim_time("500us"), Ok(SimTime::from_us(500)));
        assert_eq!(parse_sim_time("20ms"), Ok(SimTime::from_ps(20_000_000_000)));
        assert_eq!(parse_sim_time("3 ns"), Ok(SimTime::from_ns(3)));
        assert_eq!(parse_sim_time("7ps"), Ok(SimTime::from_ps(7)));
        for bad in ["5", "us", "5 weeks", "-5us", "99999999999s", ""] {
            assert!(parse_sim_time(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn faults_parse_from_their_options() {
        assert_eq!(
            parse_stuck_unit("top.accel.pipe.sphere.sqrt@10"),
            Ok(Fault::StuckUnit {
                unit: "top.accel.pipe.sphere.sqrt".into(),
                after_ops: 10
            })
        );
        assert_eq!(
            parse_stuck_unit("top.accel.pipe.plane.div"),
            Ok(Fault::StuckUnit {
                unit: "top.accel.pipe.plane.div".into(),
                after_ops: 0
            })
        );
        assert!(parse_stuck_unit("u@").is_err() && parse_stuck_unit("@1").is_err());
        assert_eq!(
            parse_stall_fifo("top.accel.idfifo"),
            Ok(Fault::StalledFifo {
                fifo: "top.accel.idfifo".into()
            })
        );
        assert!(parse_stall_fifo(" ").is_err());
    }
}
