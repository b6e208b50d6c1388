//! Mutants: deliberate bugs in the modeled behaviour, so that a testbench can prove its
//! checks would catch a real bug. Three kinds ([`MutantTarget`]):
//! - the ObjectCache designs' `At` modules (a comparison, a stage, a unit's timing, a FIFO's
//!   depth) and the traversal unit's `At` model (its walk, node cache, stack), injected like a
//!   [`Fault`](super::Fault) (`Fault::Mutant`);
//! - the shared arithmetic ([`crate::arith::mutation`]), which every fidelity and the golden
//!   model use alike: switched on for the thread ([`Mutant::arith`]), not as a fault.
//!
//! Each changes what the modules do; the [`Elaboration`](super::Elaboration) and the design
//! figures ([`Accelerator::test_classes`](super::Accelerator::test_classes)) keep describing
//! the design as specified, as a data sheet would. [`Mutant::applies_to`] says which designs a
//! mutant can change.
//!
//! ```
//! use modules::accel::{Design, Mutant};
//! assert_eq!(Mutant::ALL.len(), 9);
//! assert_eq!("tie-keeps-later".parse::<Mutant>(), Ok(Mutant::TieKeepsLater));
//! let bvh: Design = "bvh".parse().unwrap();
//! assert!(Mutant::FarChildSkipped.applies_to(bvh));
//! assert!(!Mutant::FarChildSkipped.applies_to(Design::seed_parallel()));
//! ```

use std::fmt;
use std::str::FromStr;

use crate::arith::mutation::ArithMutation;
use crate::geom::Hit;

use super::design::Design;

use super::microarch::{Micro, UnitKind};
use super::nearest::{keep_nearest, BestHit};

/// What a mutant changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MutantTarget {
    /// The `At` modules of the ObjectCache designs.
    ObjectCache,
    /// The traversal unit's `At` model.
    Traversal,
    /// The shared arithmetic (every fidelity and the golden model).
    Arithmetic,
}

/// A deliberate bug in the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mutant {
    /// The collector keeps the later object on a tie between equal depths (it should keep
    /// the first in cache order: `<=` became `<`).
    TieKeepsLater,
    /// Stage 1 drops the result of the test of the ObjectCache's last slot: the test is
    /// timed as before, but the collector sees a miss.
    DropLastTest,
    /// The square root (or, in a design without one, the divider) is one cycle short of its
    /// latency.
    ShortUnit,
    /// The IdFifo is one entry deeper than the design says.
    DeepIdFifo,
    /// The traversal unit enters the near child and forgets the far one when both boxes are
    /// hit (nothing is pushed).
    FarChildSkipped,
    /// The node cache serves a line whose memory read is still in flight at its hit latency,
    /// without waiting for the data (the way's old contents).
    StaleNodeLine,
    /// A second miss on a line whose memory read is in flight asks memory again instead of
    /// waiting for the first read's data (no miss merging).
    UnmergedMiss,
    /// A push onto a full stack drops its oldest entry instead of writing it to memory: the
    /// spill is announced, nothing is written, and the entry is never read back.
    LostSpill,
    /// The shared square root rounds an inexact root up ([`ArithMutation::SqrtRoundsUp`]).
    SqrtRoundsUp,
}

impl Mutant {
    /// Every mutant, in listing order.
    pub const ALL: [Mutant; 9] = [
        Mutant::TieKeepsLater,
        Mutant::DropLastTest,
        Mutant::ShortUnit,
        Mutant::DeepIdFifo,
        Mutant::FarChildSkipped,
        Mutant::StaleNodeLine,
        Mutant::UnmergedMiss,
        Mutant::LostSpill,
        Mutant::SqrtRoundsUp,
    ];

    /// The name `rtaccel verify --mutant` takes.
    pub fn name(self) -> &'static str {
        match self {
            Mutant::TieKeepsLater => "tie-keeps-later",
            Mutant::DropLastTest => "drop-last-test",
            Mutant::ShortUnit => "short-unit",
            Mutant::DeepIdFifo => "deep-idfifo",
            Mutant::FarChildSkipped => "far-child-skipped",
            Mutant::StaleNodeLine => "stale-node-line",
            Mutant::UnmergedMiss => "unmerged-miss",
            Mutant::LostSpill => "lost-spill",
            Mutant::SqrtRoundsUp => "sqrt-rounds-up",
        }
    }

    /// One line on what it breaks.
    pub fn description(self) -> &'static str {
        match self {
            Mutant::TieKeepsLater => "the collector keeps the later object on a tie of depths",
            Mutant::DropLastTest => "stage 1 drops the result of the ObjectCache's last slot",
            Mutant::ShortUnit => "the square root (else the divider) is one cycle short",
            Mutant::DeepIdFifo => "the IdFifo is one entry deeper than the design",
            Mutant::FarChildSkipped => "the traversal unit forgets the far child",
            Mutant::StaleNodeLine => "the node cache serves a line before its data arrived",
            Mutant::UnmergedMiss => "a miss on a line in flight reads memory again",
            Mutant::LostSpill => "a spilled stack entry is dropped, not written to memory",
            Mutant::SqrtRoundsUp => "the shared square root rounds an inexact root up",
        }
    }

    /// What it changes.
    pub fn target(self) -> MutantTarget {
        match self {
            Mutant::TieKeepsLater
            | Mutant::DropLastTest
            | Mutant::ShortUnit
            | Mutant::DeepIdFifo => MutantTarget::ObjectCache,
            Mutant::FarChildSkipped
            | Mutant::StaleNodeLine
            | Mutant::UnmergedMiss
            | Mutant::LostSpill => MutantTarget::Traversal,
            Mutant::SqrtRoundsUp => MutantTarget::Arithmetic,
        }
    }

    /// Whether the mutant changes something `design` has (the traversal unit's mutants need
    /// a `[traversal]` table, the ObjectCache's need none; the arithmetic's apply to all).
    pub fn applies_to(self, design: Design) -> bool {
        match self.target() {
            MutantTarget::ObjectCache => design.traversal.is_none(),
            MutantTarget::Traversal => design.traversal.is_some(),
            MutantTarget::Arithmetic => true,
        }
    }

    /// The mutants that apply to `design`, in listing order.
    pub fn for_design(design: Design) -> Vec<Mutant> {
        Mutant::ALL
            .into_iter()
            .filter(|m| m.applies_to(design))
            .collect()
    }

    /// The arithmetic mutation to switch on ([`crate::arith::mutation::with_mutation`]) for
    /// an arithmetic mutant.
    pub fn arith(self) -> Option<ArithMutation> {
        match self {
            Mutant::SqrtRoundsUp => Some(ArithMutation::SqrtRoundsUp),
            _ => None,
        }
    }

    /// The collector's selection: [`keep_nearest`], except that with
    /// [`Mutant::TieKeepsLater`] a hit at the best hit's depth replaces it.
    #[inline]
    pub(crate) fn keep(this: Option<Mutant>, best: &mut Option<BestHit>, object: u32, hit: Hit) {
        if this == Some(Mutant::TieKeepsLater) && matches!(best, Some(b) if b.hit.t == hit.t) {
            *best = Some(BestHit { object, hit });
        } else {
            keep_nearest(best, object, hit);
        }
    }

    /// Whether stage 1 drops the test of cache slot `slot` of `len`.
    #[inline]
    pub(crate) fn drops(this: Option<Mutant>, slot: u32, len: usize) -> bool {
        this == Some(Mutant::DropLastTest) && slot as usize + 1 == len
    }

    /// The microarchitecture the `At` modules run (the design's, or the mutated one).
    pub(crate) fn at_micro(this: Option<Mutant>, micro: &Micro) -> Micro {
        let mut m = micro.clone();
        if this != Some(Mutant::ShortUnit) {
            return m;
        }
        let pick = |k: UnitKind| m.units.iter().position(|u| u.kind == k);
        let Some(unit) = pick(UnitKind::Sqrt).or_else(|| pick(UnitKind::Divider)) else {
            return m;
        };
        for path in m.stages.iter_mut() {
            for st in path.iter_mut() {
                for step in st.steps.iter_mut() {
                    for op in step.iter_mut() {
                        if usize::from(op.unit) == unit && op.latency_cycles > 1 {
                            op.latency_cycles -= 1;
                        }
                    }
                }
            }
        }
        m
    }

    /// The IdFifo depth the `At` modules get for the design's `depth`.
    pub(crate) fn at_id_fifo(this: Option<Mutant>, depth: usize) -> usize {
        if this == Some(Mutant::DeepIdFifo) {
            depth + 1
        } else {
            depth
        }
    }
}

impl fmt::Display for Mutant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Mutant {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Mutant::ALL
            .into_iter()
            .find(|m| m.name() == s.trim())
            .ok_or_else(|| {
                let names: Vec<&str> = Mutant::ALL.iter().map(|m| m.name()).collect();
                format!("unknown mutant `{s}` (one of: {})", names.join(", "))
            })
    }
}
