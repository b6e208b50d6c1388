//! `report.csv`: one serde-derived record per row, then the seed's rows, written with the
//! `csv` crate (header from the field names, quoting where a field needs it).

use std::collections::BTreeMap;

use serde::{Serialize, Serializer};

use super::metrics::error_pct;
use super::rows::Row;
use super::seed::seed_rows;

/// A figure written with `D` decimals.
#[derive(Clone, Copy, Debug)]
pub struct Fixed<const D: usize>(pub f64);

impl<const D: usize> Serialize for Fixed<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&format_args!("{:.prec$}", self.0, prec = D))
    }
}

/// A figure written in scientific notation with six decimals (`1.234567e-5`).
#[derive(Clone, Copy, Debug)]
pub struct Sci6(pub f64);

impl Serialize for Sci6 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&format_args!("{:.6e}", self.0))
    }
}

/// One record of `report.csv` (the header is the field names, in this order). A model row
/// fills what its run measured; a failed row fills the configuration and `error`; a seed row
/// fills what the seed's report gives.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CsvRecord {
    /// `model`, or the seed row's label.
    pub source: String,
    /// Row index (model rows).
    pub index: Option<usize>,
    /// Design (`software` for the seed's software figures).
    pub preset: String,
    /// Requested format.
    pub format: Option<String>,
    /// Format the datapath ran.
    pub format_resolved: Option<String>,
    /// Algorithm.
    pub algorithm: Option<String>,
    /// Fidelity.
    pub fidelity: Option<String>,
    /// Why the row could not run.
    pub error: Option<String>,
    /// Clock, MHz.
    pub clock_mhz: Option<Fixed<1>>,
    /// Intersection tests.
    pub intersection_tests: Option<u64>,
    /// Accelerator cycles.
    pub cycles: Option<u64>,
    /// Cycles per test.
    pub cycles_per_test: Option<Fixed<4>>,
    /// Modeled accelerator ns per test.
    pub ns_per_test: Option<Fixed<3>>,
    /// Modeled host + link + accelerator ns per test.
    pub end_to_end_ns_per_test: Option<Fixed<3>>,
    /// Multipliers.
    pub multipliers: Option<u32>,
    /// DSP48E slices.
    pub dsp48e: Option<u32>,
    /// LUTs (estimate).
    pub luts: Option<u32>,
    /// Flip-flops (estimate).
    pub flip_flops: Option<u32>,
    /// Whether the DSP slices, LUTs and flip-flops fit the device.
    pub fits: Option<bool>,
    /// Link utilisation (0..1).
    pub link_utilisation: Option<Fixed<6>>,
    /// PSNR against f64, dB (empty: identical).
    pub psnr_db_vs_f64: Option<Fixed<3>>,
    /// Pixels differing from f64.
    pub pixels_differing_vs_f64: Option<u64>,
    /// Those pixels, % of the image.
    pub pixels_differing_pct: Option<Fixed<4>>,
    /// Largest |Δt| of primary hits on the same object.
    pub max_abs_dt: Option<Sci6>,
    /// Mean |Δt| of those.
    pub mean_abs_dt: Option<Sci6>,
    /// Primary rays hitting another object than f64's.
    pub misclassified_hits: Option<u64>,
    /// Fixed-point overflows.
    pub overflows: Option<u64>,
    /// Divisions by zero.
    pub div_by_zero: Option<u64>,
    /// Invalid operations.
    pub invalid: Option<u64>,
    /// Pixels a ray of which overflowed.
    pub pixels_touched_by_overflow: Option<u64>,
    /// lt's cycles against at's, %.
    pub lt_cycle_error_vs_at_pct: Option<Fixed<4>>,
    /// Kernel process activations.
    pub kernel_activations: Option<u64>,
    /// Ray-box tests (traversal unit).
    pub box_tests: Option<u64>,
    /// Node reads (traversal unit).
    pub node_fetches: Option<u64>,
    /// Node cache hit rate (traversal unit, timed).
    pub node_cache_hit_rate: Option<Fixed<6>>,
    /// Bytes to and from the traversal unit's memory.
    pub dram_bytes: Option<u64>,
    /// Accelerator ns per ray.
    pub ns_per_ray: Option<Fixed<3>>,
    /// On the Pareto front.
    pub pareto: Option<bool>,
}

/// The records of `report.csv`: every row, then the seed's.
pub fn csv_records(rows: &[Row], pareto: &[usize], lt: &BTreeMap<usize, f64>) -> Vec<CsvRecord> {
    let mut out: Vec<CsvRecord> = rows
        .iter()
        .map(|r| {
            let config = CsvRecord {
                source: "model".into(),
                index: Some(r.index),
                preset: r.preset.clone(),
                format: Some(r.format.clone()),
                algorithm: Some(r.algorithm.clone()),
                fidelity: Some(r.fidelity.clone()),
                ..CsvRecord::default()
            };
            match &r.result {
                Ok(f) => CsvRecord {
                    format_resolved: Some(f.format_resolved.clone()),
                    clock_mhz: f.clock_mhz.map(Fixed),
                    intersection_tests: Some(f.intersection_tests),
                    cycles: Some(f.cycles),
                    cycles_per_test: f.cycles_per_test.map(Fixed),
                    ns_per_test: f.ns_per_test.map(Fixed),
                    end_to_end_ns_per_test: f.end_to_end_ns_per_test.map(Fixed),
                    multipliers: Some(f.multipliers),
                    dsp48e: Some(f.dsp48e),
                    luts: Some(f.luts),
                    flip_flops: Some(f.flip_flops),
                    fits: Some(f.fits),
                    link_utilisation: Some(Fixed(f.link_utilisation)),
                    psnr_db_vs_f64: f.psnr_db.map(Fixed),
                    pixels_differing_vs_f64: Some(f.pixels_differing),
                    pixels_differing_pct: Some(Fixed(error_pct(f))),
                    max_abs_dt: Some(Sci6(f.max_abs_dt)),
                    mean_abs_dt: f.mean_abs_dt.map(Sci6),
                    misclassified_hits: Some(f.misclassified_hits),
                    overflows: Some(f.overflows),
                    div_by_zero: Some(f.div_by_zero),
                    invalid: Some(f.invalid),
                    pixels_touched_by_overflow: Some(f.pixels_touched_by_overflow),
                    lt_cycle_error_vs_at_pct: lt.get(&r.index).copied().map(Fixed),
                    kernel_activations: Some(f.kernel_activations),
                    box_tests: Some(f.box_tests),
                    node_fetches: Some(f.node_fetches),
                    node_cache_hit_rate: f.node_cache_hit_rate.map(Fixed),
                    dram_bytes: Some(f.dram_bytes),
                    ns_per_ray: f.ns_per_ray.map(Fixed),
                    pareto: Some(pareto.contains(&r.index)),
                    ..config
                },
                Err(e) => CsvRecord {
                    error: Some(e.clone()),
                    ..config
                },
            }
        })
        .collect();
    out.extend(
        seed_rows()
            .into_iter()
            .map(|(label, preset, clock, tests, ns, dsp)| CsvRecord {
                source: label.into(),
                preset: preset.into(),
                clock_mhz: clock.map(Fixed),
                intersection_tests: tests,
                ns_per_test: ns.map(Fixed),
                dsp48e: dsp,
                ..CsvRecord::default()
            }),
    );
    out
}

/// `report.csv`'s text.
pub fn render_csv(
    rows: &[Row],
    pareto: &[usize],
    lt: &BTreeMap<usize, f64>,
) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for record in csv_records(rows, pareto, lt) {
        w.serialize(record).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}
