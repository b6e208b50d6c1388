//! The collector (`top.accel.collect`): takes the IdFifo's head when its test is complete,
//! one per cycle, keeps the nearest hit ([`keep_nearest`](crate::accel::keep_nearest), or a
//! mutant's variant of it), and one cycle after the ray's last object sends the
//! answer through the accelerator's link end.

use std::rc::Rc;

use tlm::trace::Value;
use tlm::Fifo;

use crate::accel::cache::IdFifo;
use crate::accel::messages::{Resp, Timed};
use crate::accel::mutant::Mutant;
use crate::accel::nearest::BestHit;
use crate::accel::pipe::Units;

use super::env::Env;
use super::link_end::LinkEnd;
use super::registers::{test_id, AccelProbes, TestRegisters};

/// The collector's ports.
pub(crate) struct Collector {
    /// The ids of the tests in flight, in issue order.
    pub idfifo: Rc<IdFifo>,
    /// Result and completion registers it reads.
    pub tests: Rc<TestRegisters>,
    /// The units whose results it takes (released then).
    pub units: Rc<Units>,
    /// The accelerator's link end and the host's receive FIFO.
    pub link: LinkEnd,
    pub answer: Fifo<Timed<Resp>>,
    pub result_bits: u32,
    pub probes: AccelProbes,
}

impl Collector {
    /// Spawn its process, `name`; `idfifo_name` is what a stalled-FIFO fault names.
    pub fn spawn(self, env: &Rc<Env>, name: &str, idfifo_name: &'static str) {
        let env = env.clone();
        env.h.clone().spawn_daemon(name, async move {
            env.stall_if(idfifo_name).await;
            let mut free = 0u64;
            let mut best: Option<BestHit> = None;
            let one = env.one_cycle();
            loop {
                let id = self.idfifo.front().await;
                let (ready, used) = self.tests.completed(id.test).await;
                let now = env.cycle();
                let entry = now.max(ready).max(free);
                env.until(entry).await;
                self.idfifo.pop();
                self.units.release(used);
                free = entry + 1;
                env.counts.test(usize::from(id.path));
                if let Some(hit) = self.tests.result(id.test) {
                    Mutant::keep(env.mutant, &mut best, id.object, hit);
                }
                if self.probes.best_t.is_recording() {
                    self.probes.tests.end(test_id(id.ray_seq, id.object));
                    self.probes.hit.set(Value::Bool(best.is_some()));
                    if let Some(b) = best {
                        self.probes.best_t.set(Value::Real(b.hit.t));
                    }
                }
                if id.last {
                    env.h.wait(one).await; // compare register
                    env.counts.leave(env.cycle());
                    if self.probes.ray.is_recording() {
                        self.probes.rays.end(id.ray_seq);
                    }
                    let at = self.link.send_counted(&env, self.result_bits).await;
                    self.answer
                        .write(Timed {
                            msg: Resp {
                                seq: id.ray_seq,
                                best: best.take(),
                            },
                            at,
                        })
                        .await;
                }
            }
        });
    }
}
