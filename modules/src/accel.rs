//! The seed's accelerator as connected TLM modules (seed report, sections 3-5).
//!
//! ```text
//! host ─shape msgs─> top.link.down ─> top.accel.loader ─> ObjectCache (top.accel.cache)
//! host ─ray msgs──> top.link.down ─> top.accel ──(ray, object)──> top.accel.pipe.s1 ─> s2..s5
//!                                     │  pushes ids ─> top.accel.idfifo          (per lane)
//!                                     └ top.accel.collect <── results ───────────────┘
//!                                          └─ least depth after the last object ─> top.link.up ─> host
//! ```
//!
//! [`Accelerator::elaborate`] builds what a scene needs (only the shape paths it uses, the
//! cache loaded through the `ShapeLoader`, `auto` resolved) for a [`Design`] and a
//! [`Fidelity`]; [`Accelerator::find_intersections`] answers batches of rays with the nearest
//! hit of each, simulated time advancing across calls; [`Accelerator::stats`] gives cycles,
//! tests, time per test, link figures and the multiplier count of the instantiated units.
//!
//! ```
//! use glam::DVec3;
//! use modules::accel::{AccelConfig, Accelerator, Fidelity, Design};
//! use modules::geom::{Ray, Shape};
//!
//! let scene = [
//!     Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 },
//!     Shape::Plane { normal: DVec3::Y, distance: -1.0 },
//! ];
//! let config = AccelConfig::new(Design::seed_parallel());
//! let mut acc = Accelerator::elaborate(config.clone(), &scene).unwrap();
//! let hits = acc.find_intersections(&[Ray::new(DVec3::ZERO, DVec3::Z)]).unwrap();
//! assert_eq!((hits[0].unwrap().object, hits[0].unwrap().hit.t), (0, 8.0));
//! // The plane is parallel to the ray (a miss at s3); the sphere's square root sets the time:
//! // ray register 1 + s1 1 + s2 1 + s3 2 + √ 36 + s5 1 + second result 1 + answer 1 = 44.
//! let s = acc.stats();
//! assert_eq!((s.intersection_tests, s.cycles, s.multipliers, s.dsp48e), (2, 44, 11, 44));
//! // The same answers at every fidelity.
//! let mut lt = Accelerator::elaborate(AccelConfig { fidelity: Fidelity::Lt, ..config }, &scene).unwrap();
//! assert_eq!(lt.find_intersections(&[Ray::new(DVec3::ZERO, DVec3::Z)]).unwrap(), hits);
//! assert_eq!(lt.stats().cycles, 44);
//! ```
//!
//! # Cycle accounting
//! A ray delivered by the link at time `T` enters at cycle `a = ceil(T / period)`; the ray
//! register takes one cycle; test `k` (cache order) is issued at `a + 1 + k`; stage 1 takes
//! one cycle; stages 2-5 take their base cycles or their units' latencies (see [`microarch`]);
//! a missing test leaves from the stage that decided it (s3, or s4 for a depth out of
//! range); the collector takes results in issue order, one per cycle, and answers one cycle
//! after the last one.
//! `cycles` sums, over time, the cycles in which at least one ray is inside the accelerator:
//! with a host that blocks on each ray (the seed), the sum of the rays' latencies.
//! `ns_per_test = cycles x period / tests`, the seed's measure.
//!
//! # Multipliers against the seed (q16.16, textbook, a plane and a sphere)
//! Each multiplier of a 32-bit format takes 4 DSP48E slices (25 x 18): `seed-naive` has 20
//! multipliers (80 slices: more than the XC5VLX110T's 64, so it does not fit; the seed saw all
//! 64 instantiated and no timing closure), `seed-shared` 8 (32 slices, the seed's 32),
//! `seed-parallel` 11 (44, the seed's 44). The seed's counts are DSP48E slices. The 32 and 44
//! are *calibrated*: the unit sharing was chosen to reproduce them; the 80 is *predicted*.
//! [`provenance`] labels every figure of a preset and of the links, with its inputs
//! ([`PresetInfo::figures`], printed by `rtaccel presets`); the tests that pin the 32 and 44
//! say so.
//!
//! # Figures (the seed workload, `examples/accel_bench.rs`)
//! `scenes/seed.pov` at 320x240 ([`workload::seed`]), q16.16 textbook, host blocking on each
//! ray, Sce-Mi link: cycles and ns per test of each preset are *predicted* (computed from the
//! calibrated inputs of [`provenance`]); README.md's generated tables list them, and
//! BENCHMARKS.md the simulation wall time of each fidelity, measured side by side.
//!
//! # Fidelities
//! - [`Fidelity::At`]: the modules as processes (see `at.rs`): every stage transfer a FIFO
//!   write, every unit operation a reservation of the unit's issue slots and a timed wait;
//!   shared units contend, full FIFOs stall their writers, a full IdFifo stops the issue.
//! - [`Fidelity::Lt`]: the same rules (`pipe.rs`: stage programs, unit reservation tables,
//!   stage hand-on, issue and collect) evaluated test by test in closed form, with every
//!   bounded FIFO of the `At` netlist as back-pressure (`lt/schedule.rs`); the link is a
//!   blocking transport with delay annotation; the host runs ahead by up to
//!   [`AccelConfig::lt_quantum`] (`tlm::tlm::QuantumKeeper`).
//! - [`Fidelity::Untimed`]: the datapath alone: same answers, no time.
//!
//! The datapath decides each test once (stage 1, the `Lt` engine, or the untimed loop) with
//! [`Datapath::intersect_outcome`](crate::datapath::Datapath::intersect_outcome): the result and the stage whose branch decided it, from
//! the format's own values; the timing of both fidelities uses that stage. Every fidelity
//! keeps the nearest hit with [`keep_nearest`].
//!
//! *Arbitration.* A unit grants issue slots in the order requests reach its reservation
//! table, each the first free slots at or after the cycle it asks for. `At` requests in
//! simulated-time order, same-cycle requests on a shared unit the older test first (its
//! arbiter, so the kernel's [`tlm::DeltaOrder`] changes nothing); `Lt` test by test, the
//! older test first. With every other rule and every FIFO shared, they can differ only on a
//! unit two stages share (the dot product units of `seed-shared` and `seed-parallel`; a
//! divider or square root serves one stage, in test order either way), and only where a
//! request is made ahead: `robust`'s stage 3 reserves `v·v` a cycle ahead, at its entry, so in
//! `At` a younger test can take a slot an older test's stage 5 asks for in the next cycle,
//! which `Lt` gives the older test. The test `lt_cycles_follow_at_on_random_contention_workloads`
//! holds `Lt`'s cycles within 5% of `At`'s on seeded random contention workloads; README.md's
//! generated contention table gives the difference on `scenes/many.pov` (`seed-shared` and
//! `seed-parallel`, 1, 8 and 64 rays in flight, Sce-Mi and PCIe).
//!
//! # Tracing and faults (`At`)
//! Probes (recorded when the kernel records; [`AccelConfig::trace_rays`] limits recording to
//! rays `A..B`): every FIFO's occupancy, `<unit>.busy`, `<stage>.state` (`idle`, `busy`,
//! `stalled`, `stuck`), `top.accel.cache.index`, `top.accel.ray`, `top.accel.object`,
//! `top.accel.best_t`, `top.accel.hit`; slices per ray on `top.accel.rays` and per
//! ray-object test on `top.accel.tests` (Perfetto). [`Fault`] hangs a unit or stalls a FIFO's
//! reader: the batch then fails with [`tlm::SimError::Deadlock`], naming each blocked process
//! and what it waits on.
#![allow(clippy::module_name_repetitions)]

mod accelerator;
mod at;
mod cache;
mod config;
mod counts;
pub mod design;
mod elaboration;
mod error;
mod host_port;
mod link;
mod lt;
mod messages;
pub mod microarch;
mod mutant;
mod nearest;
mod pipe;
pub mod provenance;
mod stats;
mod test_class;
pub mod timing;
pub mod traversal;
mod triangles;
pub mod workload;

pub use accelerator::Accelerator;
pub use cache::{CacheEntry, CacheFull, ObjectCache};
pub use config::{AccelConfig, Fault, Fidelity};
pub use design::{
    CameraSpec, Design, DesignError, DesignSpec, DramSpec, LocatedDesignError, RayGeneration,
    TraversalSpec, UnitBuild,
};
pub use elaboration::{Elaboration, TraversalInfo};
pub use error::{does_not_fit, ElabError, RunError};
pub use host_port::{Answer, HostPort};
pub use link::{LinkParams, LinkPreset, MessageSizes};
pub use microarch::{design_info, presets, Device, PresetInfo, UnitInfo, UnitKind};
pub use mutant::{Mutant, MutantTarget};
pub use nearest::{keep_nearest, keep_nearest_any_order, nearest_in_order, BestHit};
pub use stats::{AccelStats, TestsByShape, TraversalStats, UnitStats};
pub use test_class::TestClass;
