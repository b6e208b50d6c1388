//! The host of the seed's testbench (`top.host`, `top.host.load`): sends rays (at most
//! `window` unanswered) and shapes through its link end and collects the answers from
//! `top.host.rx`.

use std::rc::Rc;

use tlm::{Fifo, SimTime};

use crate::accel::link::MessageSizes;
use crate::accel::messages::{Resp, Results, Timed};
use crate::geom::{Ray, Shape};

use super::env::Env;
use super::link_end::LinkEnd;

/// One batch of rays for the host process.
pub(crate) struct HostBatch {
    pub rays: Vec<Ray>,
    pub base_seq: u64,
    pub window: usize,
    pub host_per_ray: SimTime,
    pub trace: Option<std::ops::Range<u64>>,
    pub results: Results,
}

/// The host's ports.
#[derive(Clone)]
pub(crate) struct Host {
    /// Its link end (`top.host.link`, bound to `top.link.down`).
    pub link: LinkEnd,
    /// Where the link delivers rays (`top.accel.rx`) and shapes (`top.accel.loader.rx`).
    pub rays_tx: Fifo<Timed<(u64, Ray)>>,
    pub shapes_tx: Fifo<Timed<(u32, Shape)>>,
    /// Answers from the accelerator (`top.host.rx`).
    pub rx: Fifo<Timed<Resp>>,
    pub sizes: MessageSizes,
}

impl Host {
    /// Spawn `top.host` for one batch. A run that ends with it blocked is a deadlock.
    pub fn spawn_batch(&self, env: &Rc<Env>, b: HostBatch) {
        let (env, host) = (env.clone(), self.clone());
        env.h.clone().spawn("top.host", async move {
            let h = &env.h;
            let n = b.rays.len();
            let (mut sent, mut recv) = (0usize, 0usize);
            // The host may go on at `ready` (its last answer delivered).
            let mut ready = h.now();
            while recv < n {
                if sent < n && sent - recv < b.window {
                    let g = b.base_seq + sent as u64;
                    if b.trace.as_ref().is_some_and(|r| r.start == g) {
                        h.set_recording(true);
                    }
                    let t = ready.max(h.now()) + b.host_per_ray;
                    let now = h.now();
                    if t > now {
                        h.wait(t - now).await;
                    }
                    let Some(at) = host.link.send(&env, host.sizes.ray_bits).await else {
                        env.counts.mismatch();
                        return;
                    };
                    host.rays_tx
                        .write(Timed {
                            msg: (g, b.rays[sent]),
                            at,
                        })
                        .await;
                    sent += 1;
                } else {
                    let m = host.rx.read().await;
                    ready = ready.max(m.at);
                    let i = (m.msg.seq - b.base_seq) as usize;
                    if let Some(slot) = b.results.borrow_mut().get_mut(i) {
                        *slot = m.msg.best;
                    }
                    recv += 1;
                    if b.trace.as_ref().is_some_and(|r| m.msg.seq + 1 == r.end) {
                        h.set_recording(false);
                    }
                }
            }
            let now = h.now();
            if ready > now {
                h.wait(ready - now).await;
            }
        });
    }

    /// Spawn `top.host.load`: the scene's shapes through the link to the ShapeLoader.
    pub fn spawn_load(&self, env: &Rc<Env>, shapes: &[Shape]) {
        let (env, host, shapes) = (env.clone(), self.clone(), shapes.to_vec());
        env.h.clone().spawn("top.host.load", async move {
            for (i, &shape) in shapes.iter().enumerate() {
                let Some(at) = host.link.send(&env, host.sizes.shape_bits).await else {
                    env.counts.mismatch();
                    return;
                };
                host.shapes_tx
                    .write(Timed {
                        msg: (i as u32, shape),
                        at,
                    })
                    .await;
            }
        });
    }
}
