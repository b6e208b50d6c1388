//! Blocking transport through sockets: a target that serves at once
//! (`BlockingTransport::b_transport_now`) and one that suspends the caller.

use std::cell::Cell;
use std::rc::Rc;

use tlm::tlm::{BlockingTransport, InitiatorSocket, TargetSocket, Transaction, TransportFuture};
use tlm::{SimHandle, SimTime, Simulation};

/// Adds 1 to the payload and 10 ns to the delay; `now` says whether it serves at once.
struct Adder {
    h: SimHandle,
    now: bool,
    /// Calls of `b_transport` (the boxed, suspending path).
    boxed: Cell<u32>,
}

impl BlockingTransport<u32> for Adder {
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<u32>,
        delay: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        self.boxed.set(self.boxed.get() + 1);
        Box::pin(async move {
            // A target on this path may wait: it does, for 1 ns.
            self.h.wait(SimTime::from_ns(1)).await;
            txn.payload += 1;
            *delay += SimTime::from_ns(10);
            txn.set_ok();
        })
    }
    fn b_transport_now(&self, txn: &mut Transaction<u32>, delay: &mut SimTime) -> bool {
        if self.now {
            txn.payload += 1;
            *delay += SimTime::from_ns(10);
            txn.set_ok();
        }
        self.now
    }
}

/// Three transports from one process: (payloads, delay, boxed calls, activations, end).
fn three_calls(now: bool) -> (Vec<u32>, SimTime, u32, u64, SimTime) {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let target = Rc::new(Adder {
        h: h.clone(),
        now,
        boxed: Cell::new(0),
    });
    let t = TargetSocket::new("top.mem.socket", target.clone());
    let socket = InitiatorSocket::<u32>::new("top.cpu.socket");
    socket.bind(&t);
    let out = Rc::new(std::cell::RefCell::new((Vec::new(), SimTime::ZERO)));
    let o = out.clone();
    sim.spawn("top.cpu", async move {
        let mut delay = SimTime::ZERO;
        for v in [1, 10, 100] {
            let mut txn = Transaction::write(0x40, v);
            socket.b_transport(&mut txn, &mut delay).await.unwrap();
            assert!(txn.is_ok());
            o.borrow_mut().0.push(txn.payload);
        }
        o.borrow_mut().1 = delay;
    });
    let stats = sim.run().unwrap();
    let (payloads, delay) = out.borrow().clone();
    (
        payloads,
        delay,
        target.boxed.get(),
        stats.activations,
        sim.now(),
    )
}

#[test]
fn a_target_that_serves_at_once_does_not_suspend_the_caller() {
    let (payloads, delay, boxed, activations, end) = three_calls(true);
    assert_eq!(payloads, [2, 11, 101]);
    assert_eq!(delay, SimTime::from_ns(30));
    assert_eq!(boxed, 0, "b_transport must not be called");
    assert_eq!(activations, 1);
    assert_eq!(end, SimTime::ZERO);
}

#[test]
fn other_targets_are_served_through_b_transport() {
    let (payloads, delay, boxed, activations, end) = three_calls(false);
    assert_eq!(payloads, [2, 11, 101]);
    assert_eq!(delay, SimTime::from_ns(30));
    assert_eq!(boxed, 3);
    assert_eq!(activations, 4); // the start, then after each of the target's waits
    assert_eq!(end, SimTime::from_ns(3));
}
