//! The design space a report sweeps: its axes, what stays fixed, its configurations in row
//! order, and the default image size.

use modules::accel::{Fidelity, LinkPreset, Preset};
use modules::format::FormatChoice;
use modules::Algorithm;
use serde::{Deserialize, Serialize};

use super::by_name;
use crate::job::JobConfig;

/// Primary tests (pixels x objects) above which `report` halves its default 320x240 size.
pub const DEFAULT_PRIMARY_TEST_BUDGET: u64 = 2_000_000;

/// The design space one report sweeps, and what stays fixed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// Scene name as given.
    pub scene: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Number formats.
    #[serde(with = "by_name::list")]
    pub formats: Vec<FormatChoice>,
    /// Ray-sphere algorithms.
    #[serde(with = "by_name::list")]
    pub algorithms: Vec<Algorithm>,
    /// Presets.
    #[serde(with = "by_name::list")]
    pub presets: Vec<Preset>,
    /// Fidelities.
    #[serde(with = "by_name::list")]
    pub fidelities: Vec<Fidelity>,
    /// Host link.
    #[serde(with = "by_name")]
    pub link: LinkPreset,
    /// Rays the host may have unanswered.
    pub rays_in_flight: usize,
}

/// One configuration of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Position in the sweep (its row).
    pub index: usize,
    /// Format.
    pub format: FormatChoice,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Preset.
    pub preset: Preset,
    /// Fidelity.
    pub fidelity: Fidelity,
}

impl Sweep {
    /// The full sweep of issue 7 on `scene` at `width` x `height`: formats f64, f32, q8.24,
    /// q16.16, q24.8, q32.32, auto; textbook and robust; seed-shared, seed-parallel, pipelined;
    /// at and lt; the Sce-Mi link and a blocking host (the seed's).
    pub fn new(scene: &str, width: u32, height: u32) -> Sweep {
        let p = |s: &str| s.parse::<FormatChoice>().expect("format name");
        Sweep {
            scene: scene.to_string(),
            width,
            height,
            formats: ["f64", "f32", "q8.24", "q16.16", "q24.8", "q32.32", "auto"]
                .into_iter()
                .map(p)
                .collect(),
            algorithms: vec![Algorithm::Textbook, Algorithm::Robust],
            presets: vec![Preset::SeedShared, Preset::SeedParallel, Preset::Pipelined],
            fidelities: vec![Fidelity::At, Fidelity::Lt],
            link: LinkPreset::Scemi,
            rays_in_flight: 1,
        }
    }

    /// Every configuration, in row order (algorithm, format, preset, fidelity).
    pub fn points(&self) -> Vec<Point> {
        let mut out = Vec::new();
        for &algorithm in &self.algorithms {
            for &format in &self.formats {
                for &preset in &self.presets {
                    for &fidelity in &self.fidelities {
                        out.push(Point {
                            index: out.len(),
                            format,
                            algorithm,
                            preset,
                            fidelity,
                        });
                    }
                }
            }
        }
        out
    }

    pub(super) fn job_config(&self, p: &Point) -> JobConfig {
        JobConfig {
            scene: self.scene.clone(),
            width: self.width,
            height: self.height,
            preset: p.preset,
            format: p.format,
            algorithm: p.algorithm,
            fidelity: p.fidelity,
            link: self.link,
            rays_in_flight: self.rays_in_flight,
            // A design space shows what does not fit too (the `fits` column says so).
            allow_unfit: true,
            ..JobConfig::default()
        }
    }
}

/// The default size for `objects`: 320x240, halved while pixels x objects exceeds the budget.
pub fn default_size(objects: usize) -> (u32, u32) {
    let (mut w, mut h) = (320u32, 240u32);
    while u64::from(w) * u64::from(h) * objects as u64 > DEFAULT_PRIMARY_TEST_BUDGET && w > 20 {
        w /= 2;
        h /= 2;
    }
    (w, h)
}
