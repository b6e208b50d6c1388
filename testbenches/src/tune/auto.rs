//! `--format auto`: the search of [`super::tune`] for a job (its scene, image size, design
//! and algorithm; the default 50 dB target), cached by content so that a re-run is cheap.
//!
//! The cache is one JSON file per search in the directory the caller names (the CLI's
//! `out/tune-auto/`), named by the SHA-256 of the search's key: the rtaccel version, the
//! scene's content (every camera, light, object and setting as parsed, not its file name),
//! the sizes, the design file's text, the algorithm, the target and how a measure culls
//! ([`super::MEASURE_RULE`] and the culling of the measures and of the range analysis), so a
//! result of an older measure is never read back. A file whose key differs
//! (a hash collision, a hand edit) or does not parse is searched again and replaced; files
//! are written whole and renamed, so concurrent runs see either no file or a complete one.
//!
//! ```
//! use modules::accel::Design;
//! use testbenches::render::RenderOptions;
//! use testbenches::scene::parse_str;
//! use testbenches::tune::auto::{search_config, resolve};
//!
//! let scene = parse_str("ball.pov", "camera { location <0,0,-5> look_at <0,0,0> }
//!     light_source { <5,5,-5> color rgb 1 } sphere { <0,0,0>, 1 pigment { rgb 1 } }").unwrap();
//! let size = RenderOptions { width: 16, height: 12 };
//! let config = search_config(size, Design::seed_parallel(), modules::Algorithm::Robust);
//! let dir = std::env::temp_dir().join(format!("rtaccel-auto-doc-{}", std::process::id()));
//! let first = resolve(&scene, &config, Some(&dir)).unwrap();
//! let again = resolve(&scene, &config, Some(&dir)).unwrap();
//! assert!(!first.cached && again.cached);
//! assert_eq!(first.format, again.format);
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use modules::accel::Design;
use modules::tuning::{parse_tuned, TunedFormat};
use modules::Algorithm;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::{scene_digest, tune, TuneConfig, MEASURE_RULE};
use crate::render::RenderOptions;
use crate::scene::Scene;

/// What `auto` resolved to.
#[derive(Clone, Debug, PartialEq)]
pub struct AutoChoice {
    /// The description chosen (per signal group, or a uniform format).
    pub format: TunedFormat,
    /// Its label among the search's candidates (`tuned`, `q16.16`, ...).
    pub label: String,
    /// Whether it meets the target (else: the most accurate candidate that fits).
    pub met: bool,
    /// Its PSNR against the f64 reference on the job's image, dB.
    pub psnr_db: f64,
    /// The target, dB.
    pub target_psnr_db: f64,
    /// Read from the cache rather than searched.
    pub cached: bool,
    /// The cache file, if a cache directory was given.
    pub cache_file: Option<PathBuf>,
}

impl AutoChoice {
    /// One line for the user: what was chosen and whether it meets the target.
    pub fn describe(&self) -> String {
        let psnr = if self.psnr_db.is_infinite() {
            "identical to the f64 reference".to_string()
        } else {
            format!("{:.2} dB", self.psnr_db)
        };
        let verdict = if self.met {
            format!("meets {} dB", self.target_psnr_db)
        } else {
            format!(
                "no candidate meets {} dB on this design: the most accurate that fits",
                self.target_psnr_db
            )
        };
        let source = match (&self.cache_file, self.cached) {
            (Some(f), true) => format!(", cached in {}", f.display()),
            (Some(f), false) => format!(", searched, cached in {}", f.display()),
            (None, _) => ", searched".to_string(),
        };
        format!(
            "format auto: {} ({}; {psnr}, {verdict}{source})",
            self.format, self.label
        )
    }
}

/// The search `auto` runs for a job at `size` on `design` with `algorithm`: the defaults of
/// [`TuneConfig::for_design`] (search image half the size each way, 50 dB).
pub fn search_config(size: RenderOptions, design: Design, algorithm: Algorithm) -> TuneConfig {
    TuneConfig {
        algorithm,
        ..TuneConfig::for_design(size, design)
    }
}

#[derive(Serialize, Deserialize)]
struct Stored {
    key: String,
    tuned_toml: String,
    label: String,
    met: bool,
    psnr_db: Option<f64>,
}

/// The search's key (module docs).
pub fn search_key(scene: &Scene, config: &TuneConfig) -> String {
    let sha = |b: &[u8]| format!("{:x}", Sha256::digest(b));
    let content: String = scene_digest(scene)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    format!(
        "rtaccel {}\nscene content sha256 {}\nsize {}x{}\nsearch size {}x{}\ndesign {} sha256 {}\n\
         per signal {}\nalgorithm {}\ntarget psnr db {:?}\nmax misclassified {:?}\n\
         measure rule {} culling {} observed {}\n",
        env!("CARGO_PKG_VERSION"),
        content,
        config.size.width,
        config.size.height,
        config.search_size.width,
        config.search_size.height,
        config.design.name(),
        sha(config.design.spec().source_text.as_bytes()),
        config.per_signal,
        config.algorithm,
        config.target_psnr_db,
        config.max_misclassified,
        MEASURE_RULE,
        config.culling(scene.shapes().len()).name(),
        config.observed_culling().name(),
    )
}

fn read_cached(file: &Path, key: &str) -> Option<AutoChoice> {
    let text = std::fs::read_to_string(file).ok()?;
    let stored: Stored = serde_json::from_str(&text).ok()?;
    if stored.key != key {
        return None;
    }
    let format = parse_tuned(&file.display().to_string(), &stored.tuned_toml).ok()?;
    Some(AutoChoice {
        format,
        label: stored.label,
        met: stored.met,
        // JSON has no infinity: an identical image is stored as null.
        psnr_db: stored.psnr_db.unwrap_or(f64::INFINITY),
        target_psnr_db: 0.0,
        cached: true,
        cache_file: Some(file.to_path_buf()),
    })
}

/// Searches already made by this process, by key (a sweep resolves `auto` once per design
/// and algorithm, whatever its other axes).
static SEARCHED: Mutex<BTreeMap<String, AutoChoice>> = Mutex::new(BTreeMap::new());

/// `auto` for `scene`: this process's earlier result for the same search, else the cached
/// result in `cache_dir` if it holds this search's, else the search (stored there when a
/// directory is given).
pub fn resolve(
    scene: &Scene,
    config: &TuneConfig,
    cache_dir: Option<&Path>,
) -> Result<AutoChoice, String> {
    let key = search_key(scene, config);
    if let Some(c) = SEARCHED.lock().ok().and_then(|m| m.get(&key).cloned()) {
        if c.cache_file.is_some() || cache_dir.is_none() {
            return Ok(AutoChoice { cached: true, ..c });
        }
    }
    let choice = resolve_uncached(scene, config, cache_dir, &key)?;
    if let Ok(mut m) = SEARCHED.lock() {
        m.insert(key, choice.clone());
    }
    Ok(choice)
}

fn resolve_uncached(
    scene: &Scene,
    config: &TuneConfig,
    cache_dir: Option<&Path>,
    key: &str,
) -> Result<AutoChoice, String> {
    let key = key.to_string();
    let file = cache_dir.map(|d| {
        let h = format!("{:x}", Sha256::digest(key.as_bytes()));
        d.join(format!("{}.json", &h[..16]))
    });
    if let Some(f) = &file {
        if let Some(mut c) = read_cached(f, &key) {
            c.target_psnr_db = config.target_psnr_db;
            return Ok(c);
        }
    }
    let outcome = tune(scene, config)?;
    let chosen = outcome.chosen();
    let choice = AutoChoice {
        format: chosen.format,
        label: chosen.label.clone(),
        met: outcome.met,
        psnr_db: chosen.measure.psnr_db,
        target_psnr_db: config.target_psnr_db,
        cached: false,
        cache_file: file.clone(),
    };
    if let (Some(dir), Some(f)) = (cache_dir, &file) {
        let stored = Stored {
            key,
            tuned_toml: choice.format.to_toml("rtaccel --format auto", &[]),
            label: choice.label.clone(),
            met: choice.met,
            psnr_db: choice.psnr_db.is_finite().then_some(choice.psnr_db),
        };
        let text = serde_json::to_string_pretty(&stored).map_err(|e| e.to_string())?;
        let write = || -> std::io::Result<()> {
            std::fs::create_dir_all(dir)?;
            let tmp = f.with_extension(format!("json.{}.tmp", std::process::id()));
            std::fs::write(&tmp, text.as_bytes())?;
            std::fs::rename(&tmp, f)
        };
        write().map_err(|e| format!("{}: {e}", f.display()))?;
    }
    Ok(choice)
}
