//! `tune.png`: PSNR against DSP slices of every candidate the search measured on the full
//! image, in the report's plot style (1100 x 720, white, sans-serif captions): the Pareto
//! front filled, the other candidates as rings, uniform formats in grey, per-signal ones in
//! blue, the choice in red, the target as a dashed line. Identical images (infinite PSNR)
//! are drawn at the top of the axis.

use image::RgbImage;
use plotters::prelude::*;

use super::{Candidate, TuneOutcome};

const SIZE: (u32, u32) = (1100, 720);
const UNIFORM: RGBColor = RGBColor(0x99, 0x99, 0x99);
const TUNED: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
const CHOICE: RGBColor = RGBColor(0xd6, 0x27, 0x28);

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws the plot for `outcome` (`caption`: scene, size, design and algorithm).
pub fn plot_tune(outcome: &TuneOutcome, target_db: f64, caption: &str) -> Result<RgbImage, String> {
    let cs = &outcome.candidates;
    let finite_max = cs
        .iter()
        .map(|c| c.measure.psnr_db)
        .filter(|p| p.is_finite())
        .fold(target_db, f64::max);
    let y_top = (finite_max + 10.0).ceil();
    let y_of = |c: &Candidate| c.measure.psnr_db.min(y_top);
    let y_lo = cs.iter().map(y_of).fold(target_db, f64::min).min(target_db) - 5.0;
    let x_hi = cs.iter().map(|c| c.resources.dsp).max().unwrap_or(1) as f64 * 1.15 + 1.0;
    let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(56)
            .y_label_area_size(72)
            .build_cartesian_2d(0.0..x_hi, y_lo.floor()..y_top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("DSP48E slices")
            .y_desc("PSNR against f64 (dB)")
            .draw()
            .map_err(err)?;
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, target_db), (x_hi, target_db)],
                8,
                6,
                BLACK.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("target {target_db} dB"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
        for (i, c) in cs.iter().enumerate() {
            let colour = if i == outcome.choice {
                CHOICE
            } else if matches!(c.format, modules::tuning::TunedFormat::Uniform(_)) {
                UNIFORM
            } else {
                TUNED
            };
            let xy = (c.resources.dsp as f64, y_of(c));
            let style = if c.pareto {
                colour.filled()
            } else {
                colour.stroke_width(2)
            };
            chart
                .draw_series([Circle::new(xy, 6, style)])
                .map_err(err)?;
            chart
                .draw_series([Text::new(
                    format!("{} ({} LUTs)", c.label, c.resources.luts),
                    (xy.0, xy.1),
                    ("sans-serif", 14).into_font().color(&colour),
                )])
                .map_err(err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    RgbImage::from_raw(SIZE.0, SIZE.1, buf).ok_or_else(|| "plot buffer size".to_string())
}
