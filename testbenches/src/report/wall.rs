//! `wall.md` and `wall.csv`: the wall-clock figures of a run (not deterministic).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::rows::{Row, WallRow};
use super::sweep::Sweep;
use crate::numbers::{fixed as opt, group_digits};

pub fn render_wall(
    sweep: &Sweep,
    rows: &[Row],
    wall: &[WallRow],
    software: &BTreeMap<String, f64>,
    lt: &BTreeMap<usize, f64>,
) -> (String, String) {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Simulation speed: {} at {}x{}\n",
        sweep.scene, sweep.width, sweep.height
    );
    let _ = writeln!(
        md,
        "Wall-clock figures of this run (they differ between runs and machines; the deterministic \
         figures are in [report.md](report.md)). Simulated tests per wall second: intersection \
         tests over the wall time inside the accelerator model. Configurations ran in parallel, \
         so each competes with the others for the cores.\n"
    );
    let _ = writeln!(
        md,
        "![simulation speed against timing error](speed-vs-timing-error.png)\n"
    );
    for (a, ns) in software {
        let _ = writeln!(md, "- f64 software path ({a}) on this host: {ns:.1} ns per test (the seed: 525 ns on a Pentium D 2.8 GHz)");
    }
    md.push_str("\n| preset | format | algorithm | fidelity | sim wall s | simulated tests / wall s | lt cycle error % |\n|---|---|---|---|---:|---:|---:|\n");
    let mut csv = String::from("index,preset,format,algorithm,fidelity,sim_wall_s,total_wall_s,simulated_tests_per_wall_s\n");
    for (r, w) in rows.iter().zip(wall) {
        let tps = match &r.result {
            Ok(f) if w.sim_wall_s > 0.0 => Some(f.intersection_tests as f64 / w.sim_wall_s),
            _ => None,
        };
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.6},{:.6},{}",
            r.index,
            r.preset,
            r.format,
            r.algorithm,
            r.fidelity,
            w.sim_wall_s,
            w.total_wall_s,
            opt(tps, 0)
        );
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.3} | {} | {} |",
            r.preset,
            r.format,
            r.algorithm,
            r.fidelity,
            w.sim_wall_s,
            tps.map_or("-".into(), |v| group_digits(v.round() as u64)),
            lt.get(&r.index)
                .map_or(String::new(), |v| format!("{v:+.3}"))
        );
    }
    (md, csv)
}
