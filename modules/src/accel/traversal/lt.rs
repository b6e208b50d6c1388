//! The traversal unit at `Lt`: one host process, with no event per step. The ray slots' steps
//! go through the timing rule in time order all the same: a local queue of the slots' next
//! steps (a step's cycle, ties in the order the steps were queued, as the kernel's timed
//! notifications), so the node cache, the memory and the units see each request at its
//! cycle, as in `At`, whatever ray is ahead. The host's sends (its window waiting on the
//! answers back), the link's transfers and the ray queue are delay annotations on a local
//! time, and the kernel is synchronised once per quantum.

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};
use std::rc::Rc;

use tlm::{SimHandle, SimTime};

use crate::accel::lt::LtHost;
use crate::accel::nearest::BestHit;

use super::engine::{Shared, TravBatch};
use super::walk::RayWork;

/// A ray slot's walk in progress.
#[derive(Default)]
struct Slot {
    /// The ray's batch index and answer, while the slot holds one.
    ray: Option<(usize, Option<BestHit>)>,
    work: RayWork,
    /// The next step, and the first of its tests.
    step: usize,
    test: usize,
}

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
        let mut slot_free = shared.slot_free.take();
        let mut slots: Vec<Slot> = (0..slot_free.len()).map(|_| Slot::default()).collect();
        // Rays in the ray queue: (batch index, the cycle it is in the queue).
        let mut rayq: VecDeque<(usize, u64)> = VecDeque::new();
        // The slots' next steps: (cycle, order queued, slot).
        let mut steps: BinaryHeap<Reverse<(u64, u64, usize)>> = BinaryHeap::new();
        let mut queued = 0u64;
        let mut next = 0;
        loop {
            // Every ray whose send time is known goes out (in order: the link serialises them).
            while next < b.rays.len() && host.can_send() {
                let t = host.next_send(b.host_per_ray);
                let bits = if b.shadow.is_some() {
                    shared.shadow_ray_bits
                } else {
                    shared.link.sizes.ray_bits
                };
                let (sent, delivered) = shared.link.down.send(t, bits);
                host.free = sent;
                // In the ray queue at the cycle boundary at or after its delivery.
                rayq.push_back((next, delivered.as_ps().div_ceil(p)));
                next += 1;
                host.sync().await;
            }
            // Idle slots take the queue's rays, the slot free first (the lowest on ties).
            while let Some(&(i, a)) = rayq.front() {
                let Some((k, free)) = slot_free
                    .iter()
                    .copied()
                    .enumerate()
                    .filter(|&(k, _)| slots[k].ray.is_none())
                    .min_by_key(|&(k, f)| (f, k))
                else {
                    break;
                };
                rayq.pop_front();
                let s = &mut slots[k];
                let shadow = b.shadow.as_ref().map(|v| v[i]);
                let best = shared.walk(&b.rays[i], shadow, &mut s.work);
                s.ray = Some((i, best));
                (s.step, s.test) = (0, 0);
                steps.push(Reverse((a.max(free), queued, k)));
                queued += 1;
            }
            // The next step in time order.
            let Some(Reverse((c, _, k))) = steps.pop() else {
                break;
            };
            let s = &mut slots[k];
            if s.step == 0 {
                shared.counts.enter(c);
            }
            if let Some(&step) = s.work.steps.get(s.step) {
                let done = {
                    let mut m = shared.machine.borrow_mut();
                    m.prune(c.saturating_sub(1));
                    let mut tests = &s.work.tests[s.test..];
                    let before = tests.len();
                    let done = m.step(step, k, &mut tests, c);
                    s.test += before - tests.len();
                    done
                };
                // The next step, or the walk's end, when this step is done.
                s.step += 1;
                steps.push(Reverse((done, queued, k)));
                queued += 1;
                continue;
            }
            // The walk is done: the answer goes up the link; the slot takes its next ray the
            // cycle after.
            shared.counts.leave(c);
            let back = shared
                .link
                .up
                .send(SimTime::from_ps(c * p), shared.link.sizes.result_bits)
                .1;
            host.answered(back);
            if let Some(f) = slot_free.get_mut(k) {
                *f = c + 1;
            }
            if let Some((i, best)) = s.ray.take() {
                if let Some(r) = results.borrow_mut().get_mut(i) {
                    *r = best;
                }
            }
        }
        *shared.slot_free.borrow_mut() = slot_free;
        host.finish().await;
    });
}
