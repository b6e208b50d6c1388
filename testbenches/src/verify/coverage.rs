//! Functional coverage: named bins with hit counts, a table, and JSON
//! (`{"bins": {"<name>": {"hits": N, "description": "..."}}, "hit": H, "total": T}`).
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
        });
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
    /// Bins hit at least once.
    pub fn hit_bins(&self) -> usize {
        self.bins.values().filter(|b| b.hits > 0).count()
    }
    /// Hit bins over declared bins (0 with none).
    pub fn ratio(&self) -> f64 {
        if self.bins.is_empty() {
            0.0
        } else {
            self.hit_bins() as f64 / self.bins.len() as f64
        }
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
            let mark = if b.hits == 0 { "  <- not hit" } else { "" };
            let _ = writeln!(s, "{n:<w$}  {:>10}  {}{mark}", b.hits, b.description);
        }
        let _ = writeln!(
            s,
            "coverage: {} of {} bins hit ({:.1}%)",
            self.hit_bins(),
            self.len(),
            100.0 * self.ratio()
        );
        s
    }

    /// The JSON form.
    pub fn to_json(&self) -> serde_json::Value {
        let bins: serde_json::Map<String, serde_json::Value> = self
            .bins
            .iter()
            .map(|(n, b)| {
                (
                    n.clone(),
                    json!({"hits": b.hits, "description": b.description}),
                )
            })
            .collect();
        json!({"bins": bins, "hit": self.hit_bins(), "total": self.len()})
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
