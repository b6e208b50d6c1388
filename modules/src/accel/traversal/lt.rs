//! The traversal unit at `Lt`: one host process; each ray's link transfers, slot and steps
//! are scheduled whole through the timing rule in arrival order (delay annotations on a local
//! time), and the kernel is synchronised once per quantum.

use std::cell::RefCell;
use std::rc::Rc;

use tlm::{SimHandle, SimTime};

use crate::accel::lt::LtHost;
use crate::accel::nearest::BestHit;

use super::engine::{Shared, TravBatch};
use super::walk::RayWork;

/// Spawns the batch's host process.
pub(crate) fn spawn_host(
    h: &SimHandle,
    shared: &Rc<Shared>,
    b: TravBatch,
    quantum: SimTime,
    results: Rc<RefCell<Vec<Option<BestHit>>>>,
) {
    let (h2, shared) = (h.clone(), shared.clone());
    h.spawn("top.host", async move {
        let p = shared.machine.borrow().t.period_ps;
        let mut host = LtHost::new(&h2, quantum, b.window);
        let mut work = RayWork::default();
        let mut slot_free = shared.slot_free.take();
        for (i, ray) in b.rays.iter().enumerate() {
            let t = host.next_send(b.host_per_ray);
            let shadow = b.shadow.as_ref().map(|s| s[i]);
            let bits = if shadow.is_some() {
                shared.shadow_ray_bits
            } else {
                shared.link.sizes.ray_bits
            };
            let (sent, delivered) = shared.link.down.send(t, bits);
            host.free = sent;
            // In the ray queue at the next cycle; the slot that frees first takes it.
            let a = delivered.as_ps().div_ceil(p) + 1;
            let (k, free) = slot_free
                .iter()
                .copied()
                .enumerate()
                .min_by_key(|&(k, f)| (f, k))
                .unwrap_or((0, 0));
            let start = a.max(free);
            let best = shared.walk(ray, shadow, &mut work);
            let mut c = start;
            {
                let mut m = shared.machine.borrow_mut();
                m.prune(a.saturating_sub(1));
                let mut tests: &[(usize, u8)] = &work.tests;
                for &step in &work.steps {
                    c = m.step(step, k, &mut tests, c);
                }
            }
            if let Some(f) = slot_free.get_mut(k) {
                *f = c + 1;
            }
            shared.counts.interval(start, c);
            let back = shared
                .link
                .up
                .send(SimTime::from_ps(c * p), shared.link.sizes.result_bits)
                .1;
            host.answered(back);
            if let Some(slot) = results.borrow_mut().get_mut(i) {
                *slot = best;
            }
            host.sync().await;
        }
        *shared.slot_free.borrow_mut() = slot_free;
        host.finish().await;
    });
}
