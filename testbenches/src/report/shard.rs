//! Slices of a sweep: what one run (or one `--shard I/N` slice) produced, reading them back,
//! and joining them into the whole sweep.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::rows::{Row, WallRow};
use super::sweep::Sweep;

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
    /// The f64 software path's wall ns per test on this host, per algorithm.
    pub software_ns_per_test: BTreeMap<String, f64>,
}

/// Reads the slices in `dirs`: every `rows.json` and `shard-*.json`.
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
pub fn join_shards(shards: &[Shard]) -> Result<Shard, String> {
    let first = shards.first().ok_or("no rows to report")?;
    let sweep = first.sweep.clone();
    let n = sweep.points().len();
    let mut rows: Vec<Option<Row>> = vec![None; n];
    let mut wall: Vec<Option<WallRow>> = vec![None; n];
    let mut software = BTreeMap::new();
    for s in shards {
        if s.sweep != sweep {
            return Err(format!(
                "shard {}/{} is of another sweep (scene, size or sweep options differ)",
                s.shard.0, s.shard.1
            ));
        }
        for (r, w) in s.rows.iter().zip(&s.wall) {
            let slot = rows
                .get_mut(r.index)
                .ok_or(format!("row {} out of range", r.index))?;
            if slot.is_some() {
                return Err(format!("row {} is in two shards", r.index));
            }
            *slot = Some(r.clone());
            wall[r.index] = Some(w.clone());
        }
        for (k, v) in &s.software_ns_per_test {
            software.entry(k.clone()).or_insert(*v);
        }
    }
    let missing: Vec<usize> = (0..n).filter(|&i| rows[i].is_none()).collect();
    if !missing.is_empty() {
        return Err(format!(
            "{} of {n} rows missing (first: row {}): merge every shard",
            missing.len(),
            missing[0]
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
