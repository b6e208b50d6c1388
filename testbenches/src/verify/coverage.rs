//! Functional coverage: named bins with hit counts, a table, and JSON
//! (`{"bins": {"<name>": {"hits": N, "description": "...", "ignored": "REASON"}}, "hit": H,
//! "ignored": I, "total": T}`; `ignored` only on an ignored bin). A bin is *ignored* (UVM's
//! `ignore_bins`) when no legal input reaches it; its reason says why, and it does not count
//! towards closure ([`Coverage::closed`]). Runs merge ([`Coverage::merge`], from JSON with
//! [`Coverage::from_json`]), and [`Coverage::to_lcov`] writes the bins as an LCOV tracefile
//! over a listing of them ([`Coverage::listing`]), for LCOV's `genhtml` or any viewer of
//! LCOV data.
//!
//! [`Coverage::attach`] adds the bins a design's trace can hit (IdFifo full, back-pressure on
//! each stage FIFO, each unit busy, each link message kind, the cache rewound after a scene
//! load) as monitors; the regression adds the bins of the answers (each shape path's hit,
//! miss at s3 and at s4, inside-origin hits, ties, datapath exceptions, shared units'
//! contention).
//!
//! ```
//! use testbenches::verify::coverage::Coverage;
//! let mut c = Coverage::new();
//! c.declare("path.sphere.hit", "a sphere test hit");
//! c.declare("hit.tie", "equal depths");
//! c.hit("path.sphere.hit", 3);
//! assert_eq!((c.hit_bins(), c.len()), (1, 2));
//! assert!(c.table().contains("path.sphere.hit"));
//! assert_eq!(c.to_json()["bins"]["path.sphere.hit"]["hits"], 3);
//! c.ignore("hit.tie", "no scene has two objects");
//! assert!(c.closed());
//! let mut total = Coverage::from_json(&c.to_json()).unwrap();
//! total.merge(&c);
//! assert_eq!(total.bin("path.sphere.hit").unwrap().hits, 6);
//! // Line 2 of the listing (bins by name: `hit.tie`, ignored, has no data).
//! assert!(total.to_lcov("cov.bins").contains("DA:2,6\nLH:1\nLF:1\n"));
//! ```

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::rc::Rc;

use modules::accel::Accelerator;
use modules::geom::ShapeTag;
use serde_json::json;
use tlm::trace::Value;

use super::checks::ID_FIFO;
use super::monitor::{Monitors, What};

/// One bin.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Bin {
    /// Times hit.
    pub hits: u64,
    /// What it counts.
    pub description: String,
    /// Why no legal input reaches it, when it is ignored.
    pub ignored: Option<String>,
}

/// Coverage bins by name (sorted).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Coverage {
    bins: BTreeMap<String, Bin>,
    /// Set when a scene was loaded into an accelerator that had answered rays: the next
    /// rewind of `top.accel.cache.index` is a reset between scenes.
    reload_pending: bool,
    reset_armed: bool,
}

/// The link FIFO each message kind lands in.
pub const LINK_KINDS: [(&str, &str); 3] = [
    ("link.shape", "top.accel.loader.rx"),
    ("link.ray", "top.accel.rx"),
    ("link.result", "top.host.rx"),
];

impl Coverage {
    /// No bins.
    pub fn new() -> Coverage {
        Coverage::default()
    }
    /// Declare a bin (kept if it exists).
    pub fn declare(&mut self, name: &str, description: &str) {
        self.bins.entry(name.to_string()).or_insert_with(|| Bin {
            hits: 0,
            description: description.to_string(),
            ignored: None,
        });
    }
    /// Declare bin `name` ignored: no legal input reaches it, for `reason`.
    pub fn ignore(&mut self, name: &str, reason: &str) {
        self.bins.entry(name.to_string()).or_default().ignored = Some(reason.to_string());
    }
    /// Count `n` hits of a declared bin (an undeclared one is declared).
    pub fn hit(&mut self, name: &str, n: u64) {
        self.bins.entry(name.to_string()).or_default().hits += n;
    }
    /// A bin.
    pub fn bin(&self, name: &str) -> Option<&Bin> {
        self.bins.get(name)
    }
    /// Every bin, sorted by name.
    pub fn bins(&self) -> impl Iterator<Item = (&str, &Bin)> {
        self.bins.iter().map(|(n, b)| (n.as_str(), b))
    }
    /// Bins declared.
    pub fn len(&self) -> usize {
        self.bins.len()
    }
    /// Whether no bin is declared.
    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }
    /// Bins hit at least once, ignored bins left out.
    pub fn hit_bins(&self) -> usize {
        self.bins
            .values()
            .filter(|b| b.hits > 0 && b.ignored.is_none())
            .count()
    }
    /// Bins declared ignored.
    pub fn ignored_bins(&self) -> usize {
        self.bins.values().filter(|b| b.ignored.is_some()).count()
    }
    /// Bins that count: declared and not ignored.
    pub fn coverable(&self) -> usize {
        self.len() - self.ignored_bins()
    }
    /// Hit bins over the bins that count (0 with none).
    pub fn ratio(&self) -> f64 {
        if self.coverable() == 0 {
            0.0
        } else {
            self.hit_bins() as f64 / self.coverable() as f64
        }
    }
    /// Whether every bin that counts was hit.
    pub fn closed(&self) -> bool {
        self.hit_bins() == self.coverable()
    }
    /// The bins that count and were not hit.
    pub fn holes(&self) -> Vec<&str> {
        self.bins
            .iter()
            .filter(|(_, b)| b.hits == 0 && b.ignored.is_none())
            .map(|(n, _)| n.as_str())
            .collect()
    }
    /// Ignored bins that were hit anyway (their reason is wrong).
    pub fn ignored_but_hit(&self) -> Vec<&str> {
        self.bins
            .iter()
            .filter(|(_, b)| b.hits > 0 && b.ignored.is_some())
            .map(|(n, _)| n.as_str())
            .collect()
    }

    /// Add `other`'s runs: hits summed bin by bin; a bin stays ignored only if every run
    /// declaring it ignored it (a run where it could be reached makes it count).
    pub fn merge(&mut self, other: &Coverage) {
        for (n, b) in &other.bins {
            match self.bins.get_mut(n) {
                Some(mine) => {
                    mine.hits += b.hits;
                    if b.ignored.is_none() {
                        mine.ignored = None;
                    }
                    if mine.description.is_empty() {
                        mine.description.clone_from(&b.description);
                    }
                }
                None => {
                    self.bins.insert(n.clone(), b.clone());
                }
            }
        }
    }

    /// Read the JSON form ([`Coverage::to_json`]).
    pub fn from_json(v: &serde_json::Value) -> Result<Coverage, String> {
        let bins = v
            .get("bins")
            .and_then(serde_json::Value::as_object)
            .ok_or("no `bins` object")?;
        let mut c = Coverage::new();
        for (n, b) in bins {
            let hits = b
                .get("hits")
                .and_then(serde_json::Value::as_u64)
                .ok_or_else(|| format!("bin `{n}`: no `hits` count"))?;
            let description = b
                .get("description")
                .and_then(serde_json::Value::as_str)
                .unwrap_or_default()
                .to_string();
            let ignored = match b.get("ignored") {
                None => None,
                Some(r) => Some(
                    r.as_str()
                        .ok_or_else(|| format!("bin `{n}`: `ignored` is not a reason"))?
                        .to_string(),
                ),
            };
            c.bins.insert(
                n.clone(),
                Bin {
                    hits,
                    description,
                    ignored,
                },
            );
        }
        Ok(c)
    }

    /// The listing the LCOV tracefile refers to: one bin a line (line `k` the `k`-th bin by
    /// name), its name and what it counts, or why it is ignored.
    pub fn listing(&self) -> String {
        let mut s = String::new();
        for (n, b) in &self.bins {
            match &b.ignored {
                Some(r) => {
                    let _ = writeln!(s, "{n}  // ignored: {r}");
                }
                None => {
                    let _ = writeln!(s, "{n}  // {}", b.description);
                }
            }
        }
        s
    }

    /// An LCOV tracefile (`genhtml`'s input) over the listing `source` (a path as the viewer
    /// will find it, [`Coverage::listing`]'s text): each bin that counts is a line with its
    /// hits (`DA:`), ignored bins are lines without data; `LH`/`LF` are the bins hit and the
    /// bins that count.
    pub fn to_lcov(&self, source: &str) -> String {
        let mut s = String::from(
            "TN:rtaccel_verify
",
        );
        let _ = writeln!(s, "SF:{source}");
        for (k, b) in self.bins.values().enumerate() {
            if b.ignored.is_none() {
                let _ = writeln!(s, "DA:{},{}", k + 1, b.hits);
            }
        }
        let _ = writeln!(s, "LH:{}", self.hit_bins());
        let _ = writeln!(s, "LF:{}", self.coverable());
        s.push_str("end_of_record\n");
        s
    }
    /// A scene is about to be reloaded into the same accelerator.
    pub fn scene_reloaded(&mut self) {
        self.reload_pending = true;
    }

    /// The table: one bin per line, hits, and the bins hit.
    pub fn table(&self) -> String {
        let w = self.bins.keys().map(String::len).max().unwrap_or(3).max(3);
        let mut s = String::new();
        let _ = writeln!(s, "{:<w$}  {:>10}  what", "bin", "hits");
        for (n, b) in &self.bins {
            let mark = match (&b.ignored, b.hits) {
                (Some(r), 0) => format!("  (ignored: {r})"),
                (Some(r), _) => format!("  <- ignored but hit (ignored: {r})"),
                (None, 0) => "  <- not hit".to_string(),
                (None, _) => String::new(),
            };
            let _ = writeln!(s, "{n:<w$}  {:>10}  {}{mark}", b.hits, b.description);
        }
        let _ = writeln!(
            s,
            "coverage: {} of {} bins hit ({:.1}%), {} ignored",
            self.hit_bins(),
            self.coverable(),
            100.0 * self.ratio(),
            self.ignored_bins()
        );
        s
    }

    /// The JSON form.
    pub fn to_json(&self) -> serde_json::Value {
        let bins: serde_json::Map<String, serde_json::Value> = self
            .bins
            .iter()
            .map(|(n, b)| {
                let mut v = json!({"hits": b.hits, "description": b.description});
                if let Some(r) = &b.ignored {
                    v["ignored"] = json!(r);
                }
                (n.clone(), v)
            })
            .collect();
        json!({
            "bins": bins,
            "hit": self.hit_bins(),
            "ignored": self.ignored_bins(),
            "total": self.len()
        })
    }

    /// Declare the bins of `acc`'s trace and attach their monitors to `m`. Back-pressure
    /// bins: `top.accel.pipe.in` and each lane's stage FIFOs up to its slowest stage
    /// ([`Accelerator::slowest_stage`]); the FIFOs after it cannot fill.
    pub fn attach(cov: &Rc<RefCell<Coverage>>, m: &mut Monitors, acc: &Accelerator) {
        let elab = acc.elaboration();
        let mut c = cov.borrow_mut();
        c.declare(
            "idfifo.full",
            "top.accel.idfifo at the design's depth: the issue stops",
        );
        let stage_fifo = |name: &str| -> bool {
            if name == "top.accel.pipe.in" {
                return true;
            }
            let Some(rest) = name.strip_prefix("top.accel.pipe.") else {
                return false;
            };
            let Some(stage) = rest
                .strip_suffix(".in")
                .and_then(|r| r.rsplit('.').next())
                .and_then(|s| s.strip_prefix('s'))
                .and_then(|n| n.parse::<u8>().ok())
            else {
                return false;
            };
            let tags: Vec<ShapeTag> = if rest.starts_with("sphere.") {
                vec![ShapeTag::Sphere]
            } else if rest.starts_with("plane.") {
                vec![ShapeTag::Plane]
            } else {
                vec![ShapeTag::Sphere, ShapeTag::Plane]
            };
            tags.iter()
                .filter_map(|t| acc.slowest_stage(*t))
                .any(|slowest| stage <= slowest)
        };
        for (name, _) in &elab.fifos {
            if stage_fifo(name) {
                c.declare(
                    &format!("backpressure.{name}"),
                    "the stage FIFO full: its writer stalls",
                );
            }
        }
        for u in &elab.units {
            c.declare(&format!("busy.{}", u.name), "the unit held a result");
        }
        for (bin, _) in LINK_KINDS {
            c.declare(bin, "a message of this kind crossed the link");
        }
        c.declare(
            "cache.reset_between_scenes",
            "top.accel.cache.index rewound to 0 for a ray after a scene reload",
        );
        drop(c);
        let depth = elab.id_fifo_capacity as i64;
        for (name, cap) in elab.fifos.clone() {
            let cov = cov.clone();
            let full_bin = if name == ID_FIFO {
                Some(("idfifo.full".to_string(), depth))
            } else if stage_fifo(&name) {
                Some((format!("backpressure.{name}"), cap as i64))
            } else {
                None
            };
            let link_bin = LINK_KINDS.iter().find(|(_, f)| *f == name).map(|(b, _)| *b);
            let mut last = 0i64;
            m.on(&name, move |o| {
                let What::Value(Value::Int(v)) = o.what else {
                    return;
                };
                let mut c = cov.borrow_mut();
                if let Some((bin, full)) = &full_bin {
                    if *v >= *full && last < *full {
                        c.hit(bin, 1);
                    }
                }
                if let Some(bin) = link_bin {
                    if *v > last {
                        c.hit(bin, (*v - last) as u64);
                    }
                }
                last = *v;
            });
        }
        for u in &elab.units {
            let cov = cov.clone();
            let bin = format!("busy.{}", u.name);
            m.on(&format!("{}.busy", u.name), move |o| {
                if let What::Value(Value::Bool(true)) = o.what {
                    cov.borrow_mut().hit(&bin, 1);
                }
            });
        }
        let cov2 = cov.clone();
        m.on("top.accel.ray", move |_| {
            // A ray entered: its rewind of the cache index comes next.
            let mut c = cov2.borrow_mut();
            if c.reload_pending {
                c.reload_pending = false;
                c.reset_armed = true;
            }
        });
        let cov3 = cov.clone();
        m.on("top.accel.cache.index", move |o| {
            let mut c = cov3.borrow_mut();
            if c.reset_armed {
                if let What::Value(Value::Int(0)) = o.what {
                    c.reset_armed = false;
                    c.hit("cache.reset_between_scenes", 1);
                }
            }
        });
    }
}
