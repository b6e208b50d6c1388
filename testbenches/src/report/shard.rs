//! Slices of a sweep: what one run (or one `--shard I/N` slice) produced, reading them back,
//! and joining them into the whole sweep.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::rows::{Row, WallRow};
use super::sweep::{Point, Sweep};

/// What one run of the sweep (or one slice) produced: the `rows.json` / `shard-I-of-N.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    /// The sweep.
    pub sweep: Sweep,
    /// This slice: rows with `index % n == i`.
    pub shard: (usize, usize),
    /// Rows of this slice, in index order.
    pub rows: Vec<Row>,
    /// Wall figures of those rows.
    pub wall: Vec<WallRow>,
    /// The f64 reference's wall ns per test on this host, by its algorithm's name.
    #[serde(deserialize_with = "super::exact::map_f64")]
    pub software_ns_per_test: BTreeMap<String, f64>,
}

/// Reads the slices in `dirs`: every `rows.json` and `shard-*.json` (not the result store's
/// files, which are in a folder of their own).
pub fn read_shards(dirs: &[PathBuf]) -> Result<Vec<Shard>, String> {
    let mut out = Vec::new();
    for d in dirs {
        let mut names: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| format!("{}: {e}", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                n == "rows.json" || (n.starts_with("shard-") && n.ends_with(".json"))
            })
            .collect();
        names.sort();
        if names.is_empty() {
            return Err(format!("{}: no rows.json or shard-*.json", d.display()));
        }
        for p in names {
            let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            let s: Shard =
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
            out.push(s);
        }
    }
    Ok(out)
}

/// Joins slices of one sweep into the whole sweep: each row exactly once, in index order.
/// Every slice must be of the same sweep (scene file hash, rtaccel version, size and axes: what
/// differs is named), and a configuration no slice has is named with the slice that runs it.
pub fn join_shards(shards: &[Shard]) -> Result<Shard, String> {
    let first = shards.first().ok_or("no rows to report")?;
    let sweep = first.sweep.clone();
    let points = sweep.points();
    let n = points.len();
    let mut rows: Vec<Option<Row>> = vec![None; n];
    let mut wall: Vec<Option<WallRow>> = vec![None; n];
    let mut from: Vec<(usize, usize)> = vec![(0, 0); n];
    let mut software = BTreeMap::new();
    for s in shards {
        if s.sweep != sweep {
            return Err(format!(
                "shard {}/{} is of another sweep than shard {}/{}: {}",
                s.shard.0,
                s.shard.1,
                first.shard.0,
                first.shard.1,
                s.sweep.differences(&sweep).join("; ")
            ));
        }
        for (r, w) in s.rows.iter().zip(&s.wall) {
            let slot = rows
                .get_mut(r.index)
                .ok_or(format!("row {} out of range", r.index))?;
            if slot.is_some() {
                let (i, k) = from[r.index];
                return Err(format!(
                    "row {} ({}) is in two shards, {i}/{k} and {}/{}: merge the shards of one run",
                    r.index,
                    describe(&points[r.index]),
                    s.shard.0,
                    s.shard.1
                ));
            }
            *slot = Some(r.clone());
            wall[r.index] = Some(w.clone());
            from[r.index] = s.shard;
        }
        for (k, v) in &s.software_ns_per_test {
            software.entry(k.clone()).or_insert(*v);
        }
    }
    let missing: Vec<usize> = (0..n).filter(|&i| rows[i].is_none()).collect();
    if !missing.is_empty() {
        // The slice count of the shards given: the slice that runs each missing row.
        let count = first.shard.1;
        const NAMED: usize = 12;
        let mut names: Vec<String> = missing
            .iter()
            .take(NAMED)
            .map(|&i| {
                format!(
                    "row {i} {} (shard {}/{count})",
                    describe(&points[i]),
                    i % count
                )
            })
            .collect();
        if missing.len() > NAMED {
            names.push(format!("and {} more", missing.len() - NAMED));
        }
        return Err(format!(
            "{} of {n} rows missing: {}; merge every shard",
            missing.len(),
            names.join(", ")
        ));
    }
    Ok(Shard {
        sweep,
        shard: (0, 1),
        rows: rows.into_iter().flatten().collect(),
        wall: wall.into_iter().flatten().collect(),
        software_ns_per_test: software,
    })
}

/// A configuration as the report's columns name it: preset, format, algorithm, fidelity.
fn describe(p: &Point) -> String {
    format!("{} {} {} {}", p.preset, p.format, p.algorithm, p.fidelity)
}
