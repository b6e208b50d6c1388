//! `IntersectTest`'s stages as modules: stage 1 (`top.accel.pipe.s1`, common to both paths:
//! reads the ray and the cache entry, computes the bit-true datapath result once and carries
//! the test to the lane of its shape path) and stages 2-5 (`top.accel.pipe[.<lane>].s2` ..
//! `s5`: each reserves its units by the stage timing rule; a test leaves from s5, or from the
//! stage that decided its miss, into the completion registers).

use std::rc::Rc;

use tlm::Fifo;

use crate::accel::cache::ObjectCache;
use crate::accel::microarch::{path_index, Micro, PATHS};
use crate::accel::mutant::Mutant;
use crate::accel::pipe::{leaves_after, next_free, Units};
use crate::arith::counters::Counters;
use crate::datapath::Datapath;

use super::arbiter::{Arbiter, Request, Reservation};
use super::env::{set_state, state_probe, Env};
use super::registers::{RayRegisters, TestRegisters};
use super::tokens::{TestIn, Tok};

/// Stage 1's ports.
pub(crate) struct Stage1 {
    /// Tests from the issue logic (`top.accel.pipe.in`).
    pub input: Fifo<TestIn>,
    /// The lanes' stage-2 input FIFOs.
    pub lanes: Vec<Fifo<Tok>>,
    /// Per path, its lane's index in `lanes`.
    pub lane_of: [usize; PATHS],
    pub rays: Rc<RayRegisters>,
    pub cache: Rc<ObjectCache>,
    /// The result registers it writes.
    pub tests: Rc<TestRegisters>,
    pub units: Rc<Units>,
    pub arbiter: Rc<Arbiter>,
    pub micro: Rc<Micro>,
    pub dp: Datapath,
}

impl Stage1 {
    /// Spawn its process, `name`.
    pub fn spawn(self, env: &Rc<Env>, name: &'static str) {
        let env = env.clone();
        env.h.clone().spawn_daemon(name, async move {
            env.stall_if(&self.input.name()).await;
            let state = state_probe(&env.h, name);
            let pipelined = self.micro.spec.pipelined_stages;
            let lane_per_path = self.micro.spec.lane_per_path();
            let mut free = 0u64;
            loop {
                set_state(&state, "idle");
                let t = self.input.read().await;
                let now = env.cycle();
                let entry = now.max(free);
                env.until(entry).await;
                set_state(&state, "busy");
                let mut c = Counters::default();
                let ray = self.rays.read(t.ray_slot);
                let Some(e) = self.cache.entry(t.cache_slot as usize) else {
                    env.counts.mismatch();
                    continue;
                };
                let out = self.dp.intersect_outcome(&ray, &e.shape, &mut c);
                env.counts.add_outcome(c, &out);
                let path = path_index(e.shape.tag());
                let miss_at = out.miss_stage();
                let dropped = env.mutant.is_some()
                    && Mutant::drops(env.mutant, t.cache_slot, self.cache.len());
                self.tests
                    .set_result(t.test, if dropped { None } else { out.hit });
                let mut used = 0;
                let who = Arbiter::process(0, 0);
                let r = Request {
                    entry,
                    test: t.test,
                    path: path as u8,
                    s: 0,
                    miss_at,
                    who,
                };
                let times = match self.arbiter.reserve(r, &mut used) {
                    Reservation::Now(times) => times,
                    Reservation::At(at) => {
                        env.until(at).await;
                        self.arbiter.grant(who, at)
                    }
                };
                let end = match times {
                    Ok(e) => e,
                    Err(u) => env.hang(&state, u).await,
                };
                let mut tok = Tok {
                    test: t.test,
                    ready: end,
                    used,
                    path: path as u8,
                    miss_at,
                };
                let go_on;
                (free, go_on) = next_free(pipelined, entry, end);
                if !pipelined {
                    env.until(go_on).await;
                    hand_on(&self.units, &mut tok.used);
                }
                let out = &self.lanes[if lane_per_path { self.lane_of[path] } else { 0 }];
                if out.is_full() {
                    set_state(&state, "stalled");
                }
                out.write(tok).await;
            }
        });
    }
}

/// The ports of stage `s + 1` (`s` = 1..4) of a lane.
pub(crate) struct Stage {
    /// 0-based stage index.
    pub s: usize,
    /// Its input FIFO (`<lane>.s<s+1>.in`).
    pub input: Fifo<Tok>,
    /// The next stage's input; `None` for s5 (tests leave into the completion registers).
    pub output: Option<Fifo<Tok>>,
    /// The completion registers it writes when a test leaves.
    pub tests: Rc<TestRegisters>,
    pub units: Rc<Units>,
    pub arbiter: Rc<Arbiter>,
    /// Its lane's index (for the arbiter's process numbering).
    pub lane: usize,
    pub micro: Rc<Micro>,
}

impl Stage {
    /// Spawn its process, `name` (the `.state` probe is declared now).
    pub fn spawn(self, env: &Rc<Env>, name: &str) {
        let env = env.clone();
        let in_name = self.input.name();
        let state = state_probe(&env.h, name);
        env.h.clone().spawn_daemon(name, async move {
            env.stall_if(&in_name).await;
            let pipelined = self.micro.spec.pipelined_stages;
            let s = self.s;
            let mut free = 0u64;
            loop {
                set_state(&state, "idle");
                let mut tok = self.input.read().await;
                let now = env.cycle();
                let entry = now.max(tok.ready).max(free);
                env.until(entry).await;
                set_state(&state, "busy");
                self.units.release(tok.used);
                tok.used = 0;
                let who = Arbiter::process(self.lane, s);
                let r = Request {
                    entry,
                    test: tok.test,
                    path: tok.path,
                    s: s as u8,
                    miss_at: tok.miss_at,
                    who,
                };
                let times = match self.arbiter.reserve(r, &mut tok.used) {
                    Reservation::Now(times) => times,
                    Reservation::At(at) => {
                        env.until(at).await;
                        self.arbiter.grant(who, at)
                    }
                };
                let end = match times {
                    Ok(e) => e,
                    Err(u) => env.hang(&state, u).await,
                };
                tok.ready = end;
                let go_on;
                (free, go_on) = next_free(pipelined, entry, end);
                if !pipelined {
                    env.until(go_on).await;
                    hand_on(&self.units, &mut tok.used);
                }
                match &self.output {
                    Some(out) if !leaves_after(tok.miss_at, s) => {
                        if out.is_full() {
                            set_state(&state, "stalled");
                        }
                        out.write(tok).await;
                    }
                    _ => self.tests.complete(tok.test, tok.ready, tok.used),
                }
            }
        });
    }
}

/// A stage that held its test until its units finished hands their results on: the units
/// in `used` are released (the stage waited until [`next_free`]'s hand-on cycle).
#[inline]
fn hand_on(units: &Units, used: &mut u32) {
    units.release(*used);
    *used = 0;
}
