//! `error-vs-speed.png`: image error against modeled speed, the seed's figures as references,
//! each point named by its format, and the Pareto front.

use image::RgbImage;
use plotters::coord::combinators::LogCoord;
use plotters::prelude::*;

use super::chart::{
    chart_on, draw_legend, draw_plot, draw_preset_series, err, log_range, Chart, Marker,
};
use super::labels::place_labels;
use crate::job::{SEED_ACCELERATOR_NS_PER_TEST, SEED_SOFTWARE_NS_PER_TEST};
use crate::report::metrics::error_pct;
use crate::report::rows::Row;
use crate::report::sweep::Sweep;

/// The plot's log-log chart.
type LogChart<'a> = Chart<'a, LogCoord<f64>, LogCoord<f64>>;

/// The axes: x (ns per test) and y (% of pixels differing) ranges, and the floor on which
/// images identical to f64's are drawn (a tenth of the smallest non-zero error).
struct Axes {
    x: (f64, f64),
    y: (f64, f64),
    floor: f64,
}

impl Axes {
    /// Ranges that hold every point (errors as measured) and the seed's two figures.
    fn of(pts: &[(&Row, f64, f64)]) -> Axes {
        let nonzero = pts
            .iter()
            .map(|p| p.2)
            .filter(|&e| e > 0.0)
            .fold(f64::INFINITY, f64::min);
        let floor = if nonzero.is_finite() {
            nonzero / 10.0
        } else {
            1e-3
        };
        let x = log_range(
            pts.iter()
                .map(|p| p.1)
                .fold(f64::INFINITY, f64::min)
                .min(SEED_ACCELERATOR_NS_PER_TEST)
                * 0.8,
            pts.iter()
                .map(|p| p.1)
                .fold(0.0, f64::max)
                .max(SEED_SOFTWARE_NS_PER_TEST)
                * 1.25,
        );
        let y = log_range(
            floor * 0.5,
            pts.iter().map(|p| p.2).fold(floor, f64::max) * 2.0,
        );
        Axes { x, y, floor }
    }
}

/// Modeled error (pixels differing from f64, log) against modeled ns per test (log), `at`
/// rows, colour by preset, marker by algorithm, format named at each point, front as a line.
pub fn plot_error_vs_speed(
    sweep: &Sweep,
    rows: &[Row],
    pareto: &[usize],
) -> Result<RgbImage, String> {
    let measured: Vec<(&Row, f64, f64)> = rows
        .iter()
        .filter(|r| r.fidelity == "at")
        .filter_map(|r| {
            let f = r.result.as_ref().ok()?;
            Some((r, f.ns_per_test?, error_pct(f)))
        })
        .collect();
    let axes = Axes::of(&measured);
    // Points as drawn: errors of 0 on the floor.
    let pts: Vec<(&Row, f64, f64)> = measured
        .iter()
        .map(|&(r, x, e)| (r, x, e.max(axes.floor)))
        .collect();
    let ((x0, x1), (y0, y1)) = (axes.x, axes.y);
    draw_plot(|root| {
        let caption = format!(
            "Image error against modeled speed: {} at {}x{} (fidelity at)",
            sweep.scene, sweep.width, sweep.height
        );
        let mut chart = chart_on(root, caption, 90)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("modeled accelerator time per intersection test, ns (log)")
            .y_desc("pixels differing from f64, % of image (log)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| {
                if *v < 0.01 {
                    format!("{v:.0e}")
                } else {
                    format!("{v}")
                }
            })
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(err)?;
        draw_references(&mut chart, &axes)?;
        let variants = [("textbook", Marker::Disc), ("robust", Marker::Triangle)];
        draw_preset_series(&mut chart, &pts, |r| &r.algorithm, &variants)?;
        draw_format_names(&mut chart, &pts)?;
        draw_front(&mut chart, &pts, pareto)?;
        draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)
    })
}

/// The floor (identical to f64) and the seed's accelerator and software figures as
/// vertical references.
fn draw_references(chart: &mut LogChart<'_>, axes: &Axes) -> Result<(), String> {
    let ((x0, x1), (y0, y1), floor) = (axes.x, axes.y, axes.floor);
    chart
        .draw_series(LineSeries::new([(x0, floor), (x1, floor)], BLACK.mix(0.25)))
        .map_err(err)?;
    chart
        .draw_series([Text::new(
            "identical to f64 (0 pixels) drawn on this line".to_string(),
            (x0 * 1.05, floor * 1.15),
            ("sans-serif", 14).into_font().color(&BLACK.mix(0.6)),
        )])
        .map_err(err)?;
    for (ns, label) in [
        (SEED_ACCELERATOR_NS_PER_TEST, "seed accelerator: 363 ns"),
        (SEED_SOFTWARE_NS_PER_TEST, "seed software: 525 ns"),
    ] {
        chart
            .draw_series(DashedLineSeries::new(
                [(ns, y0), (ns, y1)],
                6,
                4,
                BLACK.mix(0.5).into(),
            ))
            .map_err(err)?;
        chart
            .draw_series([Text::new(
                label.to_string(),
                (ns * 1.01, y0 * 1.3),
                ("sans-serif", 14),
            )])
            .map_err(err)?;
    }
    Ok(())
}

/// The format names of the points, one label per position (formats at one position joined
/// by commas), in order of error then speed.
fn format_names(pts: &[(&Row, f64, f64)]) -> Vec<(f64, f64, String)> {
    let mut named: Vec<(f64, f64, String)> = Vec::new();
    for p in pts {
        let fmt = match &p.0.result {
            Ok(f) if f.format_resolved != p.0.format => {
                format!("{}={}", p.0.format, f.format_resolved)
            }
            _ => p.0.format.clone(),
        };
        let (px, py) = (p.1, p.2);
        match named
            .iter_mut()
            .find(|n| (n.0 / px - 1.0).abs() < 0.004 && n.1 == py)
        {
            Some(n) if !n.2.split(", ").any(|s| s == fmt) => n.2 = format!("{}, {fmt}", n.2),
            Some(_) => {}
            None => named.push((px, py, fmt)),
        }
    }
    named.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    named
}

/// Draws the format names where they overlap neither each other nor the markers.
fn draw_format_names(chart: &mut LogChart<'_>, pts: &[(&Row, f64, f64)]) -> Result<(), String> {
    let named = format_names(pts);
    let markers: Vec<(i32, i32)> = pts
        .iter()
        .map(|p| chart.backend_coord(&(p.1, p.2)))
        .collect();
    let anchors: Vec<((i32, i32), usize)> = named
        .iter()
        .map(|(px, py, text)| (chart.backend_coord(&(*px, *py)), text.chars().count()))
        .collect();
    let offsets = place_labels(&anchors, &markers);
    for ((px, py, text), offset) in named.into_iter().zip(offsets) {
        chart
            .draw_series([EmptyElement::at((px, py)) + Text::new(text, offset, ("sans-serif", 13))])
            .map_err(err)?;
    }
    Ok(())
}

/// The Pareto front as a staircase from the fastest point, its points ringed.
fn draw_front(
    chart: &mut LogChart<'_>,
    pts: &[(&Row, f64, f64)],
    pareto: &[usize],
) -> Result<(), String> {
    let mut front: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| pareto.contains(&p.0.index))
        .map(|p| (p.1, p.2))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut steps = Vec::new();
    for (k, &(x, y)) in front.iter().enumerate() {
        if k > 0 {
            steps.push((x, front[k - 1].1));
        }
        steps.push((x, y));
    }
    chart
        .draw_series(LineSeries::new(steps, BLACK.stroke_width(2)))
        .map_err(err)?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(
            front
                .iter()
                .map(|&xy| Circle::new(xy, 10, BLACK.stroke_width(2))),
        )
        .map_err(err)?;
    Ok(())
}
