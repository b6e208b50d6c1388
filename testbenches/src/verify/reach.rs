//! The bins of an ObjectCache design that no legal input reaches, and why, computed from the
//! design as elaborated (its stages, units, FIFO depths and IdFifo depth), never from a run:
//!
//! - back-pressure on a design whose stages are all pipelined and whose every unit serves one
//!   operation with an initiation interval of one cycle: each stage takes a test every cycle,
//!   as fast as the issue sends them, so no stage waits and no stage FIFO fills;
//! - back-pressure on a FIFO that could fill only with more tests in flight than the IdFifo
//!   holds ids: when the stages from the FIFO's reader up to the lane's first slower stage
//!   each take one cycle a test, the FIFO is full only when every FIFO and stage register from
//!   it to that slower stage holds a test (the count is in the reason);
//! - the IdFifo full on such a design when its depth is above the slowest path's cycles (an
//!   id leaves it as its test completes, one is issued a cycle);
//! - contention on a shared unit whose operations (for the design's algorithm and the shape
//!   paths in use) all sit in one step of one stage, one each, on a design whose stages hold
//!   one test at a time: no two operations ever want it at once.
//!
//! ```
//! use modules::accel::{AccelConfig, Accelerator, Design};
//! use modules::geom::Shape;
//! use glam::DVec3;
//! use testbenches::verify::coverage::Coverage;
//! use testbenches::verify::reach::ignore_unreachable;
//!
//! let scene = [Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 }];
//! let acc = Accelerator::elaborate(AccelConfig::new("pipelined".parse().unwrap()), &scene).unwrap();
//! let mut c = Coverage::new();
//! c.declare("backpressure.top.accel.pipe.in", "the stage FIFO full");
//! ignore_unreachable(&mut c, &acc);
//! assert!(c.bin("backpressure.top.accel.pipe.in").unwrap().ignored.is_some());
//! ```

use modules::accel::Accelerator;
use modules::geom::ShapeTag;

use super::checks::ID_FIFO;
use super::coverage::Coverage;

/// Declare ignored, with its reason, every declared bin of `acc`'s back-pressure, IdFifo and
/// contention that no legal input reaches (module docs). `acc` must be elaborated for every
/// shape path the regression's scenes use (a lane left out changes what can fill).
pub fn ignore_unreachable(c: &mut Coverage, acc: &Accelerator) {
    let elab = acc.elaboration();
    let units = &elab.units;
    let uses: Vec<Vec<(ShapeTag, u8, usize)>> =
        (0..units.len()).map(|i| acc.unit_stage_uses(i)).collect();
    let pipelined = acc.config().preset.pipelined_stages;
    let pipeline_units: Vec<usize> = (0..units.len()).filter(|&i| !uses[i].is_empty()).collect();
    let never_waits = pipelined
        && pipeline_units.iter().all(|&i| {
            units[i].initiation_interval_cycles <= 1 && uses[i].len() == 1 && uses[i][0].2 == 1
        });
    let backpressure: Vec<String> = c
        .bins()
        .filter_map(|(n, _)| n.strip_prefix("backpressure.").map(str::to_string))
        .collect();
    let depth = elab.id_fifo_capacity;
    let slowest = ShapeTag::ALL
        .into_iter()
        .filter_map(|t| acc.path_cycles(t))
        .max()
        .unwrap_or(0) as usize;
    if never_waits && c.bin("idfifo.full").is_some() && slowest + 2 < depth {
        c.ignore(
            "idfifo.full",
            &format!(
                "no stage waits (every stage pipelined, every unit one operation at an \
                 initiation interval of 1 cycle), so an id stays in the IdFifo for its test's \
                 {slowest} cycles through the stages at most (the slowest path's hit), plus the \
                 ray register's and the collector's cycle, while the issue adds one id a \
                 cycle: at most {} ids, fewer than its {depth}",
                slowest + 2
            ),
        );
    }
    for fifo in backpressure {
        let bin = format!("backpressure.{fifo}");
        if never_waits {
            c.ignore(
                &bin,
                "every stage is pipelined and each unit serves one operation with an \
                 initiation interval of 1 cycle: every stage takes a test each cycle, as fast \
                 as the issue sends them, so no stage waits and no stage FIFO fills",
            );
            continue;
        }
        if let Some(need) = tests_to_fill(acc, &fifo) {
            if need > depth {
                c.ignore(
                    &bin,
                    &format!(
                        "the stages from this FIFO's reader to the lane's first slower stage \
                         take one cycle a test, so it is full only when every FIFO and stage \
                         register from it to that stage holds a test: {need} tests in \
                         flight, more than the {depth} ids the IdFifo ({ID_FIFO}) holds"
                    ),
                );
            }
        }
    }
    if !pipelined {
        for (i, u) in units.iter().enumerate() {
            let bin = format!("contention.{}", u.name);
            if c.bin(&bin).is_none() || uses[i].is_empty() {
                continue;
            }
            let stage = uses[i][0].1;
            let lane = lane_of(acc, uses[i][0].0);
            if uses[i]
                .iter()
                .all(|&(t, s, n)| s == stage && n == 1 && lane_of(acc, t) == lane)
            {
                c.ignore(
                    &bin,
                    &format!(
                        "for the {} algorithm every operation of this unit is in stage s{stage} \
                         of one lane, one a step, and a stage holds one test at a time: no two \
                         operations want it at once",
                        acc.datapath().algorithm().name()
                    ),
                );
            }
        }
    }
}

/// The lane (its FIFO name prefix) of `tag`'s path.
fn lane_of(acc: &Accelerator, tag: ShapeTag) -> String {
    if acc.config().preset.spec().lane_per_path() {
        format!("top.accel.pipe.{}", tag.name())
    } else {
        "top.accel.pipe".to_string()
    }
}

/// The FIFO's capacity in `acc`'s elaboration.
fn capacity(acc: &Accelerator, fifo: &str) -> Option<usize> {
    acc.elaboration()
        .fifos
        .iter()
        .find(|(n, _)| n == fifo)
        .map(|(_, c)| *c)
}

/// The least tests in flight that fill `fifo` (`top.accel.pipe.in` or a lane's `sK.in`), when
/// the stages from its reader up to the lane's first stage slower than one cycle (for any of
/// its paths) take one cycle each: its capacity and, for every stage from its reader to that
/// stage, the stage's register and the capacity of the FIFO into the next (the slower stage
/// itself holds a test and its input FIFO is full). `None` when no such bound holds.
fn tests_to_fill(acc: &Accelerator, fifo: &str) -> Option<usize> {
    let cap = capacity(acc, fifo)?;
    if fifo == "top.accel.pipe.in" {
        // Stage 1 (one cycle, common to the lanes) holds one test, writing into a lane's s2.in.
        let lanes: Vec<String> = ShapeTag::ALL
            .into_iter()
            .filter(|t| acc.one_cycle_stages(*t).is_some())
            .map(|t| format!("{}.s2.in", lane_of(acc, t)))
            .collect();
        let least = lanes
            .iter()
            .map(|l| tests_to_fill(acc, l))
            .collect::<Option<Vec<usize>>>()?
            .into_iter()
            .min()?;
        return Some(cap + 1 + least);
    }
    let (lane, k) = fifo
        .strip_suffix(".in")
        .and_then(|r| r.rsplit_once(".s"))
        .and_then(|(l, k)| Some((l.to_string(), k.parse::<usize>().ok()?)))?;
    let paths: Vec<[bool; 5]> = ShapeTag::ALL
        .into_iter()
        .filter(|t| lane_of(acc, *t) == lane)
        .filter_map(|t| acc.one_cycle_stages(t))
        .collect();
    if paths.is_empty() {
        return None;
    }
    // The first stage from k on that is not one cycle for some path: the bottleneck.
    let slower = (k..=5).find(|&j| paths.iter().any(|p| !p[j - 1]))?;
    let mut need = cap;
    for j in k..slower {
        need += 1 + capacity(acc, &format!("{lane}.s{}.in", j + 1))?;
    }
    // The slower stage's register.
    Some(need + 1)
}
