//! `speed-vs-timing-error.png`: simulation speed against lt's timing error (not deterministic).

use std::collections::BTreeMap;

use image::RgbImage;
use plotters::prelude::*;

use super::chart::{chart_on, draw_legend, draw_plot, draw_preset_series, err, log_range, Marker};
use crate::report::rows::{Row, WallRow};
use crate::report::sweep::Sweep;

/// Simulated tests per wall second (log) against lt's cycle error against at (at: 0).
pub fn plot_speed_vs_timing_error(
    sweep: &Sweep,
    rows: &[Row],
    wall: &[WallRow],
    lt: &BTreeMap<usize, f64>,
) -> Result<RgbImage, String> {
    let pts: Vec<(&Row, f64, f64)> = rows
        .iter()
        .zip(wall)
        .filter_map(|(r, w)| {
            let f = r.result.as_ref().ok()?;
            if w.sim_wall_s <= 0.0 {
                return None;
            }
            let err = match r.fidelity.as_str() {
                "at" => 0.0,
                "lt" => lt.get(&r.index)?.abs(),
                _ => 100.0,
            };
            Some((r, err, f.intersection_tests as f64 / w.sim_wall_s))
        })
        .collect();
    let xmax = pts.iter().map(|p| p.1).fold(0.0, f64::max);
    let xmax = if xmax < 1.0 { 1.0 } else { xmax * 1.1 };
    let (y0, y1) = log_range(
        pts.iter().map(|p| p.2).fold(f64::INFINITY, f64::min) / 1.5,
        pts.iter().map(|p| p.2).fold(1.0, f64::max) * 1.5,
    );
    draw_plot(|root| {
        let caption = format!(
            "Simulation speed against timing error: {} at {}x{}",
            sweep.scene, sweep.width, sweep.height
        );
        let mut chart = chart_on(root, caption, 100)
            .build_cartesian_2d(-xmax * 0.05..xmax, (y0..y1).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("|cycles - at's cycles| / at's cycles, % (at: 0 by definition)")
            .y_desc("simulated intersection tests per wall second (log)")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(err)?;
        if pts
            .iter()
            .filter(|p| p.0.fidelity == "lt")
            .all(|p| p.1 == 0.0)
        {
            chart
                .draw_series([Text::new(
                    "lt's cycles equal at's in every configuration here (error 0 %)".to_string(),
                    (xmax * 0.05, y1 / 2.5),
                    ("sans-serif", 16),
                )])
                .map_err(err)?;
        }
        let variants = [
            ("at", Marker::Ring),
            ("lt", Marker::Triangle),
            ("untimed", Marker::Triangle),
        ];
        draw_preset_series(&mut chart, &pts, |r| &r.fidelity, &variants)?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}
