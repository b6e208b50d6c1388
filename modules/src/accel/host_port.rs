//! The host side of the `At` model as a port a testbench's own processes drive: rays go
//! through the host's initiator socket `top.host.link` (the link's serialisation and
//! latency, as the built-in host) into `top.accel.rx`, answers come back from `top.host.rx`
//! at their delivery time; a new scene's shapes go through the same socket to the
//! ShapeLoader (`top.accel.loader.rx`) after [`Accelerator::clear_scene`].
//! [`Accelerator::find_intersections`] and [`Accelerator::load_scene`] are the closed
//! drivers built on the same channels; do not run them and a testbench's host at once.
//!
//! ```
//! use glam::DVec3;
//! use modules::accel::{AccelConfig, Accelerator, Design};
//! use modules::geom::{Ray, Shape};
//!
//! let scene = [Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 }];
//! let mut acc = Accelerator::elaborate(AccelConfig::new(Design::seed_parallel()), &scene).unwrap();
//! let (port, seqs) = acc.host_port(2).unwrap();
//! let h = acc.sim_handle().unwrap();
//! let answers = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
//! let (p, out) = (port.clone(), answers.clone());
//! h.spawn("top.tb.stimulus", async move {
//!     for (seq, dir) in seqs.zip([DVec3::Z, DVec3::X]) {
//!         p.send_ray(seq, Ray::new(DVec3::ZERO, dir)).await.unwrap();
//!         let a = p.receive().await;
//!         out.borrow_mut().push(a);
//!     }
//! });
//! acc.run_processes().unwrap();
//! let a = answers.borrow();
//! assert_eq!((a[0].best.map(|b| b.object), a[1].best), (Some(0), None));
//! assert!(a[0].delivered < a[1].delivered);
//! ```

use std::ops::Range;
use std::rc::Rc;

use tlm::{RunStats, SimTime};

use crate::geom::{Ray, Shape};

use super::accelerator::{Accelerator, Engine};
use super::at::env::Env;
use super::at::host::Host;
use super::error::{ElabError, RunError};
use super::messages::{RayIn, Timed};
use super::nearest::BestHit;

/// One answer as the host receives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    /// The ray's sequence number (as sent).
    pub seq: u64,
    /// Its nearest hit.
    pub best: Option<BestHit>,
    /// When the answer reached the host.
    pub delivered: SimTime,
}

/// The accelerator's host-side channels, for testbench processes (`At`).
#[derive(Clone)]
pub struct HostPort {
    env: Rc<Env>,
    host: Host,
}

impl HostPort {
    /// Send ray `seq` through `top.host.link`; returns once the link took it (the message
    /// then waits in `top.accel.rx` until its delivery time). `Err` if the transport failed.
    pub async fn send_ray(&self, seq: u64, ray: Ray) -> Result<(), RunError> {
        let at = self
            .host
            .link
            .send(&self.env, self.host.sizes.ray_bits)
            .await
            .ok_or_else(|| RunError::Model(format!("the link refused ray {seq}")))?;
        self.host
            .rays_tx
            .write(Timed {
                msg: (seq, RayIn::Host(ray)),
                at,
            })
            .await;
        Ok(())
    }

    /// Send object `id` of a new scene through `top.host.link` to the ShapeLoader, which
    /// converts it into the next ObjectCache slot a cycle after its delivery. Send a scene's
    /// objects in id order, after [`Accelerator::clear_scene`].
    pub async fn send_shape(&self, id: u32, shape: Shape) -> Result<(), RunError> {
        let at = self
            .host
            .link
            .send(&self.env, self.host.sizes.shape_message_bits(shape.tag()))
            .await
            .ok_or_else(|| RunError::Model(format!("the link refused object {id}")))?;
        self.host
            .shapes_tx
            .write(Timed {
                msg: (id, shape),
                at,
            })
            .await;
        Ok(())
    }

    /// The next answer from `top.host.rx`, returned at its delivery time.
    pub async fn receive(&self) -> Answer {
        let m = self.host.rx.read().await;
        let h = &self.env.h;
        let now = h.now();
        if m.at > now {
            h.wait(m.at - now).await;
        }
        Answer {
            seq: m.msg.seq,
            best: m.msg.best,
            delivered: m.at.max(now),
        }
    }
}

impl Accelerator {
    /// The host port and `rays` fresh sequence numbers (`At` only; `None` otherwise).
    pub fn host_port(&mut self, rays: usize) -> Option<(HostPort, Range<u64>)> {
        let Engine::At { top, .. } = &self.engine else {
            return None;
        };
        let port = HostPort {
            env: top.env.clone(),
            host: top.host.clone(),
        };
        let base = self.next_seq;
        self.next_seq += rays as u64;
        Some((port, base..self.next_seq))
    }

    /// Start a scene load a testbench process drives (`At`): `shapes` must fit the
    /// ObjectCache and use only instantiated paths; the cache is cleared. Then send each
    /// shape with [`HostPort::send_shape`] and run; [`Accelerator::loaded_objects`] counts
    /// what reached the cache.
    pub fn clear_scene(&mut self, shapes: &[Shape]) -> Result<(), ElabError> {
        let Engine::At { top, .. } = &self.engine else {
            return Err(ElabError::Config(
                "a testbench-driven scene load needs the `at` fidelity".into(),
            ));
        };
        let cache = top.cache.clone();
        self.check_scene(shapes)?;
        cache.clear();
        self.set_scene_figures(shapes);
        Ok(())
    }

    /// Objects in the ObjectCache now (`At`; the loaded scene's size otherwise).
    pub fn loaded_objects(&self) -> usize {
        match &self.engine {
            Engine::At { top, .. } => top.cache.len(),
            _ => self.elab.objects,
        }
    }

    /// Run the kernel until every process the testbench spawned is done (`At`, `Lt`).
    pub fn run_processes(&mut self) -> Result<RunStats, RunError> {
        let (sim, mismatches) = match &mut self.engine {
            Engine::At { sim, top } => (sim, &top.env.counts.mismatches),
            Engine::Lt { sim, ctx } => (sim, &ctx.counts.mismatches),
            Engine::Untimed { .. } => {
                return Err(RunError::Model("the untimed fidelity has no kernel".into()))
            }
            Engine::Traversal(_) => {
                return Err(RunError::Model(
                    "testbench processes drive the ObjectCache designs' host link".into(),
                ))
            }
        };
        let t0 = sim.now();
        let stats = sim.run()?;
        self.activations += stats.activations;
        self.e2e += sim.now() - t0;
        if mismatches.get() > 0 {
            return Err(RunError::Model(format!(
                "{} results did not match their IdFifo entries or link transports failed",
                mismatches.get()
            )));
        }
        Ok(stats)
    }
}
