//! Where the datapath decided a test: a hit runs every stage; a miss leaves the pipeline from
//! the stage whose branch made it a miss (the seed's figure 10). The branch is the one the
//! format's own values took (an overflowed or misclassified value branches as the hardware
//! would), and it is what the timing of every fidelity uses.

use serde::Serialize;

use crate::geom::Hit;

/// Why a test missed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Miss {
    /// Stage 3: the discriminant is negative (the ray passes the sphere).
    NegativeDiscriminant,
    /// Stage 3: the origin is outside the sphere and the ray points away (`c > 0`, `b > 0`).
    OutsidePointingAway,
    /// Stage 3: the ray is parallel to the plane (`|N·D|` below the tolerance), or to the
    /// triangle's plane (`textbook`: the same test; `robust`: the determinant `U + V + W` is
    /// 0), or the triangle is degenerate.
    Parallel,
    /// Stage 3: the ray passes outside the triangle (`robust`: the edge functions' signs
    /// differ).
    OutsideEdges,
    /// Stage 4: the hit point's projection is outside the triangle (`textbook`: after the
    /// depth, as POV-Ray 3.7 tests it).
    OutsideTriangle,
    /// Stage 4: no root (sphere) or depth (plane) in the accepted range; a plane depth (or
    /// robust's `c/q`) beyond the format's range is out of range too.
    DepthOutOfRange,
}

impl Miss {
    /// The stage (3 or 4) whose branch decided the miss.
    pub fn stage(self) -> u8 {
        match self {
            Miss::DepthOutOfRange | Miss::OutsideTriangle => 4,
            _ => 3,
        }
    }
}

/// The datapath's answer for one test, with where it was decided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The hit, if any.
    pub hit: Option<Hit>,
    /// Why it missed (`None` for a hit).
    pub miss: Option<Miss>,
    /// Overflows on a value the test then discarded, counted apart from
    /// [`Counters::overflows`](crate::arith::counters::Counters::overflows): a plane depth
    /// beyond the format's range (the plane is beyond any depth the format holds, so the miss
    /// is the format's answer) or robust's `c/q` beyond it (only `q` can be the depth). They
    /// change no result.
    pub overflows_discarded: u32,
}

impl Outcome {
    /// The outcome of a decided test: the hit, or the miss and where it was decided.
    #[inline]
    pub fn of(decided: Result<Hit, Miss>, overflows_discarded: u32) -> Outcome {
        match decided {
            Ok(hit) => Outcome {
                hit: Some(hit),
                miss: None,
                overflows_discarded,
            },
            Err(miss) => Outcome {
                hit: None,
                miss: Some(miss),
                overflows_discarded,
            },
        }
    }

    /// The stage whose decision ends the test: 0 for a hit (it leaves after stage 5), else 3
    /// or 4.
    #[inline]
    pub fn miss_stage(&self) -> u8 {
        self.miss.map_or(0, Miss::stage)
    }
}
