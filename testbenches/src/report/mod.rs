//! The report library behind `rtaccel report`: speed against error over the design space
//! (formats x algorithms x presets x fidelities), as `report.md`, `report.csv` and PNG plots.
//! It parses no arguments and prints nothing (the command line is [`crate::cli`]'s).
//!
//! Every configuration is a render job through the accelerator model
//! ([`crate::job::run_job_with_reference`]) against the one f64 reference, rendered once and
//! shared by every configuration of every algorithm ([`crate::job::render_reference`]).
//! Configurations run in parallel (rayon); results
//! are collected in sweep order, so the deterministic files (`report.md`, `report.csv`,
//! `error-vs-speed.png`) are byte-identical whatever `--jobs`, and whether the sweep ran in one
//! go or in `--shard I/N` slices joined by `--merge`. Wall-clock figures (simulated tests per
//! wall second) live apart in `wall.md`, `wall.csv` and `speed-vs-timing-error.png`.
//!
//! A slice run with a [`Store`] ([`run_sweep_stored`]) keeps each configuration's result in a
//! file named by the SHA-256 of what it depends on, as soon as it is done, and a re-run skips
//! the complete ones; [`join_shards`] refuses slices of different sweeps (scene file hash,
//! rtaccel version, size, axes) and names the missing configurations.
//!
//! ```
//! use testbenches::report::{run_sweep, render_report, Sweep};
//! use testbenches::scene::parse_str;
//!
//! let scene = parse_str("s.pov", "camera { location <0,1,-4> look_at 0 }
//!     light_source { <3,5,-4> color rgb 1 }
//!     sphere { 0, 1 pigment { color rgb <1,0.5,0> } } plane { y, -1 pigment { color rgb 0.7 } }").unwrap();
//! let sweep = Sweep {
//!     formats: vec!["f64".parse().unwrap(), "q16.16".parse().unwrap()],
//!     presets: vec!["seed-parallel".parse().unwrap()],
//!     ..Sweep::new("s.pov", 16, 12)
//! };
//! let shard = run_sweep(&scene, &sweep, None, Some(1), &mut |_| {}).unwrap();
//! let report = render_report(&[shard]).unwrap();
//! assert!(report.csv.starts_with("source,"));
//! assert_eq!(report.rows.len(), 2 * 2 * 2); // 2 formats x 2 algorithms x 1 preset x 2 fidelities
//! ```

mod by_name;
pub mod contention;
pub mod csv;
mod exact;
pub mod metrics;
pub mod plot;
pub mod rows;
pub mod run;
pub mod seed;
pub mod shard;
pub mod store;
pub mod sweep;
pub mod table;
pub mod wall;

use std::collections::BTreeMap;
use std::path::Path;

use image::RgbImage;

use crate::output;

pub use metrics::{lt_errors, pareto_front};
pub use rows::{figures_of_job, Figures, Row, WallRow};
pub use run::{run_sweep, run_sweep_stored, Tally};
pub use shard::{join_shards, read_shards, Shard};
pub use store::{sha256_hex, Store};
pub use sweep::{default_size, Point, Sweep, DEFAULT_PRIMARY_TEST_BUDGET, VERSION};
pub use table::command_line;

/// A rendered report: the files' contents.
pub struct Report {
    /// The sweep.
    pub sweep: Sweep,
    /// Every row, in index order.
    pub rows: Vec<Row>,
    /// Row indices on the Pareto front (modeled ns per test against pixels differing, `at`).
    pub pareto: Vec<usize>,
    /// lt's cycle error against at, %, by row index (lt rows whose at row ran).
    pub lt_cycle_error_pct: BTreeMap<usize, f64>,
    /// `report.md`.
    pub markdown: String,
    /// `report.csv`.
    pub csv: String,
    /// `error-vs-speed.png`.
    pub error_plot: RgbImage,
    /// `wall.md` (not deterministic).
    pub wall_markdown: String,
    /// `wall.csv` (not deterministic).
    pub wall_csv: String,
    /// `speed-vs-timing-error.png` (not deterministic).
    pub speed_plot: RgbImage,
    /// `rows.json`: the sweep, rows and wall figures, to merge again.
    pub rows_json: String,
}

/// Joins slices of one sweep (each row exactly once) and renders the report. The rows go
/// through their JSON form first, so a report from slices read back from files is the same,
/// byte for byte, as one from an unsharded run.
pub fn render_report(shards: &[Shard]) -> Result<Report, String> {
    let whole = join_shards(shards)?;
    let sweep = whole.sweep.clone();
    // Through JSON, so every route to a report sees the same numbers.
    let rows_json = serde_json::to_string_pretty(&whole).map_err(|e| e.to_string())? + "\n";
    let whole: Shard = serde_json::from_str(&rows_json).map_err(|e| e.to_string())?;
    let rows = whole.rows;
    let lt_cycle_error_pct = lt_errors(&rows);
    let pareto = pareto_front(&rows);
    let csv = csv::render_csv(&rows, &pareto, &lt_cycle_error_pct)?;
    let markdown = table::render_markdown(&sweep, &rows, &pareto, &lt_cycle_error_pct);
    let error_plot = plot::plot_error_vs_speed(&sweep, &rows, &pareto)?;
    let (wall_markdown, wall_csv) = wall::render_wall(
        &sweep,
        &rows,
        &whole.wall,
        &whole.software_ns_per_test,
        &lt_cycle_error_pct,
    );
    let speed_plot =
        plot::plot_speed_vs_timing_error(&sweep, &rows, &whole.wall, &lt_cycle_error_pct)?;
    Ok(Report {
        sweep,
        rows,
        pareto,
        lt_cycle_error_pct,
        markdown,
        csv,
        error_plot,
        wall_markdown,
        wall_csv,
        speed_plot,
        rows_json,
    })
}

/// Writes the report's files into `dir` (each atomically).
pub fn write_report(dir: &Path, r: &Report) -> std::io::Result<()> {
    let text =
        |name: &str, s: &str| output::write_atomic(&dir.join(name), |w| w.write_all(s.as_bytes()));
    text("report.md", &r.markdown)?;
    text("report.csv", &r.csv)?;
    output::write_png(&dir.join("error-vs-speed.png"), &r.error_plot)?;
    text("wall.md", &r.wall_markdown)?;
    text("wall.csv", &r.wall_csv)?;
    output::write_png(&dir.join("speed-vs-timing-error.png"), &r.speed_plot)?;
    text("rows.json", &r.rows_json)
}
