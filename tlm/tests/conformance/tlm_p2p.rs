//! Upstream `tlm/p2p`: a loosely-timed initiator and a memory target, point to point, with
//! `b_transport` and delay annotation. BaseSocketLT binds the target's own interface,
//! RegisterSocketProcessLT and EndEventLT a target that registers its transport function
//! and an initiator that keeps an end event (unused by the transport): this crate's socket
//! takes the target as an object either way, and the logs are the same.

use std::cell::RefCell;
use std::rc::Rc;

use tlm::tlm::{
    BlockingTransport, Command, InitiatorSocket, TargetSocket, Transaction, TransportFuture,
};
use tlm::{Event, SimTime};

use crate::harness::{check, Sc};

/// A 400-byte memory answering writes in 10 ns and reads in 100 ns.
struct Memory {
    sc: Sc,
    mem: RefCell<Vec<u32>>,
}

impl BlockingTransport<u32> for Memory {
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<u32>,
        delay: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        Box::pin(async move {
            let a = txn.address;
            assert!(a < 400);
            let now = self.sc.now();
            let slot = (a / 4) as usize;
            if txn.command == Command::Write {
                let d = txn.payload;
                self.sc.line(format!(
                    "target: Received write request: A = {a:#x}, D = {d:#x} @ {now}"
                ));
                self.mem.borrow_mut()[slot] = d;
                *delay += SimTime::from_ns(10);
            } else {
                self.sc
                    .line(format!("target: Received read request: A = {a:#x} @ {now}"));
                txn.payload = self.mem.borrow()[slot];
                *delay += SimTime::from_ns(100);
            }
            txn.set_ok();
        })
    }
}

/// Five writes of 0..5 to consecutive words, then five reads back, waiting out each
/// annotated delay.
fn lt_test(golden: &str) {
    check(golden, |sim, sc| {
        let h = sim.handle();
        let target = Rc::new(Memory {
            sc: sc.clone(),
            mem: RefCell::new(vec![0; 100]),
        });
        let tsock = TargetSocket::new("target.socket", target);
        let isock: InitiatorSocket<u32> = InitiatorSocket::new("initiator.socket");
        isock.bind(&tsock);
        let s = sc.clone();
        let _end = Event::new(&h, "initiator.mEndEvent");
        sim.spawn("initiator.run", async move {
            const N: u64 = 5;
            for count in 0..2 * N {
                let now = s.now();
                let mut txn = if count < N {
                    s.line(format!(
                        "initiator: Send write request: A = {:#x}, D = {count:#x} @ {now}",
                        4 * count
                    ));
                    Transaction::write(4 * count, count as u32)
                } else {
                    s.line(format!(
                        "initiator: Send read request: A = {:#x} @ {now}",
                        4 * (count - N)
                    ));
                    Transaction::read(4 * (count - N), 0)
                };
                let mut t = SimTime::ZERO;
                isock.b_transport(&mut txn, &mut t).await.expect("bound");
                s.h.wait(t).await;
                let now = s.now();
                match (txn.is_ok(), txn.command) {
                    (false, _) => s.line(format!("initiator: Received error response @ {now}")),
                    (true, Command::Read) => s.line(format!(
                        "initiator: Received ok response: D = {:#x} @ {now}",
                        txn.payload
                    )),
                    (true, _) => s.line(format!("initiator: Received ok response @ {now}")),
                }
            }
            // Then waits on its (empty) static sensitivity forever.
            std::future::pending::<()>().await;
        });
        sc.start(sim);
        sc.stop_outside();
    });
}

#[test]
fn base_socket_lt() {
    lt_test("tlm/p2p/BaseSocketLT/golden/base_socket_LT.log");
}

#[test]
fn register_socket_process_lt() {
    lt_test("tlm/p2p/RegisterSocketProcessLT/golden/register_socket_process_LT.log");
}

#[test]
fn end_event_lt() {
    lt_test("tlm/p2p/EndEventLT/golden/end_event_LT.log");
}
