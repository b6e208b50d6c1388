//! `report.md`: the table of every row beside the seed's, and the Pareto front.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::metrics::error_pct;
use super::rows::{Figures, Row};
use super::seed::seed_rows;
use super::sweep::Sweep;
use crate::numbers::{fixed as opt, group_digits, sci};

/// The command that reproduces the sweep.
pub fn command_line(sweep: &Sweep) -> String {
    let join = |v: Vec<String>| v.join(",");
    let shipped = sweep
        .presets
        .iter()
        .all(|d| modules::accel::Design::preset(d.name()).is_ok_and(|p| p == *d));
    let designs = if shipped {
        format!(
            "--presets {}",
            join(sweep.presets.iter().map(|f| f.to_string()).collect())
        )
    } else {
        format!(
            "--designs {}",
            join(sweep.presets.iter().map(|f| f.origin.clone()).collect())
        )
    };
    let mut s = format!(
        "rtaccel report {} --size {}x{} --formats {} --algorithms {} {designs} --fidelities {}",
        sweep.scene,
        sweep.width,
        sweep.height,
        join(sweep.formats.iter().map(|f| f.to_string()).collect()),
        join(sweep.algorithms.iter().map(|f| f.to_string()).collect()),
        join(sweep.fidelities.iter().map(|f| f.to_string()).collect()),
    );
    if let Some(l) = sweep.link {
        s.push_str(&format!(" --link {l}"));
    }
    if let Some(n) = sweep.rays_in_flight {
        s.push_str(&format!(" --rays-in-flight {n}"));
    }
    s
}

pub fn render_markdown(
    sweep: &Sweep,
    rows: &[Row],
    pareto: &[usize],
    lt: &BTreeMap<usize, f64>,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Speed against error: {} at {}x{}\n",
        sweep.scene, sweep.width, sweep.height
    );
    let _ = writeln!(s, "Regenerate: `{} --out DIR`\n", command_line(sweep));
    let _ = writeln!(
        s,
        "Every row renders the scene through the accelerator model and compares it with the one f64 \
         reference ({}, the same for every row). `ns/test` is the accelerator's modeled time per test \
         (cycles x clock period / tests, the seed's measure); `e2e ns/test` adds the {} link and \
         the host. |Δt| is over primary rays hitting the same object as f64, in scene units; \
         `misclass.` counts primary rays hitting another object (or hitting where f64 missed, or \
         missing). `lt err` is lt's cycles against at's. ★: on the Pareto front of ns/test \
         against pixels differing (at rows that fit their device). LUTs are the units' estimate. Simulated tests per wall second are in \
         [wall.md](wall.md). Seed rows quote the seed report (its DSP48E slice counts).\n",
        crate::job::reference_name(),
        sweep
            .link
            .map_or("design's".to_string(), |l| l.to_string())
    );
    let _ = writeln!(s, "![error against modeled speed](error-vs-speed.png)\n");
    s.push_str("| | preset | format | algorithm | fid. | MHz | tests | cycles | cycles/test | ns/test | e2e ns/test | mult. | DSP48E | LUTs | link util. | PSNR dB | px differing | max \\|Δt\\| | mean \\|Δt\\| | misclass. | overflows | lt err % |\n");
    s.push_str("|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        let star = if pareto.contains(&r.index) { "★" } else { "" };
        let fmt = match &r.result {
            // A format per signal group is long: the table names it, report.csv and
            // rows.json give every group.
            Ok(f) if f.format_resolved.contains('=') => format!("{} (per signal)", r.format),
            Ok(f) if f.format_resolved != r.format => {
                format!("{} ({})", r.format, f.format_resolved)
            }
            _ => r.format.clone(),
        };
        match &r.result {
            Ok(f) => {
                let _ = writeln!(
                    s,
                    "| {star} | {} | {fmt} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}{} | {} | {:.1}% | {} | {} | {} | {} | {} | {} | {} |",
                    r.preset,
                    r.algorithm,
                    r.fidelity,
                    f.clock_mhz.map_or("none".into(), |v| format!("{v}")),
                    group_digits(f.intersection_tests),
                    group_digits(f.cycles),
                    opt(f.cycles_per_test, 3),
                    opt(f.ns_per_test, 1),
                    opt(f.end_to_end_ns_per_test, 1),
                    f.multipliers,
                    f.dsp48e,
                    if f.fits { "" } else { " (does not fit)" },
                    group_digits(u64::from(f.luts)),
                    f.link_utilisation * 100.0,
                    f.psnr_db.map_or("∞".into(), |v| format!("{v:.1}")),
                    group_digits(f.pixels_differing),
                    sci(f.max_abs_dt),
                    f.mean_abs_dt.map_or("-".into(), sci),
                    group_digits(f.misclassified_hits),
                    group_digits(f.overflows),
                    lt.get(&r.index).map_or(String::new(), |v| format!("{v:+.3}")),
                );
            }
            Err(e) => {
                let _ = writeln!(
                    s,
                    "| | {} | {fmt} | {} | {} | error: {} ||||||||||||||||",
                    r.preset,
                    r.algorithm,
                    r.fidelity,
                    e.replace('|', "\\|").replace('\n', " ")
                );
            }
        }
    }
    for (label, preset, clock, tests, ns, dsp) in seed_rows() {
        let _ = writeln!(
            s,
            "| {label} | {preset} | | | | {} | {} | | | {} | | | {} | | | | | | | | | |",
            clock.map_or(String::new(), |v| format!("{v}")),
            tests.map_or(String::new(), group_digits),
            opt(ns, 1),
            dsp.map_or(String::new(), |d| d.to_string()),
        );
    }
    let traversal: Vec<(&Row, &Figures)> = rows
        .iter()
        .filter_map(|r| r.result.as_ref().ok().map(|f| (r, f)))
        .filter(|(_, f)| f.box_tests > 0)
        .collect();
    if !traversal.is_empty() {
        s.push_str(
            "\nTraversal unit (rows of designs with one): tests and node reads per ray, the node \
             cache's hit rate, memory bytes per ray and the accelerator's ns per ray.\n\n",
        );
        s.push_str("| preset | format | algorithm | fid. | rays | box tests / ray | object tests / ray | node reads / ray | node cache hits | DRAM bytes / ray | ns/ray |\n");
        s.push_str("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
        for (r, f) in traversal {
            let per = |n: u64| {
                if f.rays == 0 {
                    "-".to_string()
                } else {
                    format!("{:.2}", n as f64 / f.rays as f64)
                }
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.preset,
                r.format,
                r.algorithm,
                r.fidelity,
                group_digits(f.rays),
                per(f.box_tests),
                per(f.intersection_tests),
                per(f.node_fetches),
                f.node_cache_hit_rate
                    .map_or("-".into(), |v| format!("{:.1}%", v * 100.0)),
                per(f.dram_bytes),
                opt(f.ns_per_ray, 1),
            );
        }
    }
    s.push_str("\nPareto front (at, fastest first):\n\n");
    let mut front: Vec<&Row> = rows.iter().filter(|r| pareto.contains(&r.index)).collect();
    front.sort_by(|a, b| {
        let ns = |r: &Row| {
            r.result
                .as_ref()
                .ok()
                .and_then(|f| f.ns_per_test)
                .unwrap_or(0.0)
        };
        ns(a).total_cmp(&ns(b)).then(a.index.cmp(&b.index))
    });
    for r in front {
        if let Ok(f) = &r.result {
            let _ = writeln!(
                s,
                "- {} {} {}: {} ns/test, {} pixels differing ({:.2}%)",
                r.preset,
                r.format,
                r.algorithm,
                opt(f.ns_per_test, 1),
                group_digits(f.pixels_differing),
                error_pct(f)
            );
        }
    }
    s
}
