//! The accelerator's figures so far ([`Accelerator::stats`]), gathered from the engine of its
//! fidelity: counts, link, units, the traversal unit's walk, cache and memory, the design.

use tlm::{SimTime, Simulation};

use crate::accel::stats::{AccelStats, TestsByShape, TraversalStats, UnitStats};
use crate::geom::ShapeTag;

use super::{Accelerator, Engine};

impl Accelerator {
    /// Figures so far.
    pub fn stats(&self) -> AccelStats {
        let period_ns = self.clock.period().as_ps() as f64 / 1000.0;
        let (counts, link, now) = match &self.engine {
            Engine::Untimed { counts, .. } => (counts, None, SimTime::ZERO),
            Engine::At { sim, top } => (&top.env.counts, Some(&top.link), sim.now()),
            Engine::Lt { sim, ctx } => (&ctx.counts, Some(&ctx.link), sim.now()),
            Engine::Traversal(e) => (
                &e.shared.counts,
                e.timed().then_some(&e.shared.link),
                e.sim().map_or(SimTime::ZERO, Simulation::now),
            ),
        };
        let tests = counts.tests.get();
        let cycles = counts.busy_cycles.get();
        let timed = link.is_some();
        let per_test = |x: f64| (timed && tests > 0).then(|| x / tests as f64);
        let e2e_ns = self.e2e.as_ns_f64();
        let (down, up, msgs, bytes) = link.map_or((0.0, 0.0, 0, 0), |l| {
            (
                l.down.busy().as_ns_f64(),
                l.up.busy().as_ns_f64(),
                l.down.messages() + l.up.messages(),
                l.down.bytes() + l.up.bytes(),
            )
        });
        let now_ns = now.as_ns_f64();
        let units = self
            .micro
            .units
            .iter()
            .enumerate()
            .map(|(i, u)| {
                let (ops, contention_cycles) = match &self.engine {
                    Engine::At { top, .. } => {
                        let c = top.units.counts(i);
                        (c.ops, c.wait_cycles)
                    }
                    Engine::Lt { ctx, .. } => {
                        let c = ctx.model.borrow().unit_counts(i);
                        (c.ops, c.wait_cycles)
                    }
                    // Operations per unit; waits are the lanes', not tracked per unit.
                    Engine::Traversal(e) => (
                        e.timed()
                            .then(|| e.shared.machine.borrow().unit_ops.get(i).copied())
                            .flatten()
                            .unwrap_or(0),
                        0,
                    ),
                    Engine::Untimed { .. } => (0, 0),
                };
                UnitStats {
                    name: u.name.clone(),
                    ops,
                    contention_cycles,
                }
            })
            .collect::<Vec<_>>();
        let trav = match &self.engine {
            Engine::Traversal(e) => {
                let w = e.shared.walk.get();
                let m = e.shared.machine.borrow();
                let timed = e.timed();
                Some((
                    w.box_tests,
                    w.node_fetches,
                    if timed { m.cache.hit_rate() } else { None },
                    m.dram.bytes,
                    TraversalStats {
                        unbounded_tests: w.unbounded_tests,
                        stack_spills: w.spills,
                        max_stack: w.max_stack,
                        node_cache_hits: m.cache.hits,
                        node_cache_misses: m.cache.misses,
                        dram_requests: m.dram.requests,
                        dram_max_queue: m.dram.max_queue,
                        block_ram_kbits: self
                            .micro
                            .traversal
                            .as_ref()
                            .map_or(0, |t| t.block_ram_kbits()),
                        image_bytes: m.t.image_bytes(),
                    },
                ))
            }
            _ => None,
        };
        let mut units = units;
        if let (true, Engine::Traversal(t)) = (timed, &self.engine) {
            let m = t.shared.machine.borrow();
            if let Some(tm) = &self.micro.traversal {
                for (k, u) in tm.units.iter().enumerate() {
                    let ops = if k == 0 {
                        m.recip_ops
                    } else {
                        m.slab_ops.get(k - 1).copied().unwrap_or(0)
                    };
                    units.push(UnitStats {
                        name: u.name.clone(),
                        ops,
                        contention_cycles: 0,
                    });
                }
            }
        }
        if let Some(cm) = &self.micro.camera {
            for (i, u) in cm.units.iter().enumerate() {
                let c = match &self.engine {
                    Engine::At { top, .. } => top.camera_units.as_ref().map(|x| x.counts(i)),
                    Engine::Lt { ctx, .. } => ctx.camera.as_ref().map(|x| x.units.counts(i)),
                    Engine::Untimed { .. } | Engine::Traversal(_) => None,
                }
                .unwrap_or_default();
                units.push(UnitStats {
                    name: u.name.clone(),
                    ops: c.ops,
                    contention_cycles: c.wait_cycles,
                });
            }
        }
        AccelStats {
            units,
            kernel_activations: self.activations,
            preset: self.config.preset.name(),
            fidelity: self.config.fidelity.name(),
            format: self.elab.format.clone(),
            algorithm: self.config.algorithm.name(),
            link: self.config.link.name,
            clock_mhz: self.config.preset.clock_mhz(),
            nominal_clock_mhz: self.config.preset.nominal_clock_mhz(),
            rays: counts.rays.get(),
            intersection_tests: tests,
            tests_by_shape: TestsByShape {
                sphere: counts.tests_by_shape[ShapeTag::Sphere.index()].get(),
                plane: counts.tests_by_shape[ShapeTag::Plane.index()].get(),
                triangle: counts.tests_by_shape[ShapeTag::Triangle.index()].get(),
            },
            cycles,
            cycles_per_test: per_test(cycles as f64),
            accel_busy_ns: cycles as f64 * period_ns,
            ns_per_test: per_test(cycles as f64 * period_ns),
            end_to_end_ns: e2e_ns,
            end_to_end_ns_per_test: per_test(e2e_ns),
            load_ns: self.load.as_ns_f64(),
            link_down_busy_ns: down,
            link_up_busy_ns: up,
            link_utilisation: if now_ns > 0.0 {
                down.max(up) / now_ns
            } else {
                0.0
            },
            link_messages: msgs,
            link_bytes: bytes,
            counters: counts.counters.get(),
            overflows_discarded: counts.overflows_discarded.get(),
            multipliers: self.elab.multipliers,
            dsp48e: self.elab.dsp48e,
            luts: self.elab.luts,
            flip_flops: self.elab.flip_flops,
            seed_multipliers: self.config.preset.seed_multipliers(),
            device: self.elab.device,
            fits: self.elab.fits,
            sim_time_ns: now_ns,
            box_tests: trav.as_ref().map_or(0, |t| t.0),
            node_fetches: trav.as_ref().map_or(0, |t| t.1),
            node_cache_hit_rate: trav.as_ref().and_then(|t| t.2),
            dram_bytes: trav.as_ref().map_or(0, |t| t.3),
            ns_per_ray: (timed && counts.rays.get() > 0)
                .then(|| cycles as f64 * period_ns / counts.rays.get() as f64),
            traversal: trav.map(|t| t.4),
        }
    }
}
