//! Upstream `tlm/p2p`: initiators and memory targets, point to point: loosely timed with
//! `b_transport` and delay annotation, temporally decoupled with a quantum keeper
//! (CoreDecoupling), approximately timed with `nb_transport` (SimpleAT, SimpleAT_TA). BaseSocketLT binds the target's own interface,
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

mod simple_at {
    //! SimpleAT and SimpleAT_TA: the approximately-timed base protocol. The target accepts
    //! a request 25 ns after it arrives and answers 100 ns after accepting it, one response
    //! at a time; the initiator sends the next request once the previous one is accepted and
    //! ends each response 10 ns after it begins. In SimpleAT every phase is a call of its
    //! own; in SimpleAT_TA the target accepts on the return path of BEGIN_REQ (END_REQ,
    //! annotated) and the initiator completes on the return path of BEGIN_RESP.

    use std::cell::RefCell;
    use std::collections::VecDeque;
    use std::rc::Rc;

    use tlm::tlm::{
        BackwardTransport, Command, ForwardTransport, InitiatorSocket, Phase, SharedTxn,
        SyncStatus, TargetSocket, Transaction,
    };
    use tlm::{Event, SimHandle, SimTime};

    use crate::harness::{check, Sc};

    const ACCEPT_DELAY: SimTime = SimTime::from_ns(25);
    const RESPONSE_DELAY: SimTime = SimTime::from_ns(100);
    const END_RESPONSE_DELAY: SimTime = SimTime::from_ns(10);

    struct Target {
        sc: Sc,
        /// Accept on the return path (SimpleAT_TA).
        return_path: bool,
        socket: RefCell<Option<TargetSocket<u32>>>,
        mem: RefCell<Vec<u32>>,
        end_request_queue: RefCell<VecDeque<SharedTxn<u32>>>,
        end_request: Event,
        response_queue: RefCell<VecDeque<SharedTxn<u32>>>,
        begin_response: Event,
        end_response: Event,
    }

    impl ForwardTransport<u32> for Target {
        fn nb_transport_fw(
            &self,
            txn: &SharedTxn<u32>,
            phase: &mut Phase,
            delay: &mut SimTime,
        ) -> SyncStatus {
            match *phase {
                Phase::BeginReq => {
                    let mut t = txn.borrow_mut();
                    let a = t.address;
                    assert!(a < 400);
                    let now = self.sc.now();
                    if t.command == Command::Write {
                        let d = t.payload;
                        self.sc.line(format!(
                            "target: Received write request: A = {a:#x}, D = {d:#x} @ {now}"
                        ));
                        self.mem.borrow_mut()[(a / 4) as usize] = d;
                    } else {
                        self.sc
                            .line(format!("target: Received read request: A = {a:#x} @ {now}"));
                        t.payload = self.mem.borrow()[(a / 4) as usize];
                    }
                    if self.return_path {
                        *delay += ACCEPT_DELAY;
                        *phase = Phase::EndReq;
                        let mut q = self.response_queue.borrow_mut();
                        if q.is_empty() {
                            self.begin_response.notify_after(*delay + RESPONSE_DELAY);
                        }
                        q.push_back(txn.clone());
                        return SyncStatus::Updated;
                    }
                    let mut q = self.end_request_queue.borrow_mut();
                    if q.is_empty() {
                        self.end_request.notify_after(*delay + ACCEPT_DELAY);
                    }
                    q.push_back(txn.clone());
                    SyncStatus::Accepted
                }
                Phase::EndResp => {
                    self.end_response.notify_after(*delay);
                    SyncStatus::Completed
                }
                other => panic!("target got {other:?}"),
            }
        }
    }

    impl Target {
        fn bw(&self, txn: &SharedTxn<u32>, phase: Phase) -> (SyncStatus, SimTime) {
            let socket = self.socket.borrow().clone().expect("socket set");
            let (mut phase, mut t) = (phase, SimTime::ZERO);
            let r = socket
                .nb_transport_bw(txn, &mut phase, &mut t)
                .expect("bound");
            (r, t)
        }
        fn on_end_request(&self) {
            let txn = self
                .end_request_queue
                .borrow_mut()
                .pop_front()
                .expect("queued");
            assert_eq!(
                self.bw(&txn, Phase::EndReq),
                (SyncStatus::Accepted, SimTime::ZERO)
            );
            if !self.end_request_queue.borrow().is_empty() {
                self.end_request.notify_after(ACCEPT_DELAY);
            }
            let mut q = self.response_queue.borrow_mut();
            if q.is_empty() {
                self.begin_response.notify_after(RESPONSE_DELAY);
            }
            q.push_back(txn);
        }
        fn on_begin_response(&self) {
            let txn = self
                .response_queue
                .borrow()
                .front()
                .cloned()
                .expect("queued");
            {
                let mut t = txn.borrow_mut();
                t.set_ok();
                if t.command == Command::Read {
                    t.payload = self.mem.borrow()[(t.address / 4) as usize];
                }
            }
            if let (SyncStatus::Completed, t) = self.bw(&txn, Phase::BeginResp) {
                self.end_response.notify_after(t);
            }
        }
        fn on_end_response(&self) {
            let mut q = self.response_queue.borrow_mut();
            q.pop_front().expect("queued");
            if !q.is_empty() {
                self.begin_response.notify_after(RESPONSE_DELAY);
            }
        }
    }

    struct Initiator {
        sc: Sc,
        /// Complete responses on the return path (SimpleAT_TA).
        return_path: bool,
        socket: RefCell<Option<InitiatorSocket<u32>>>,
        current: RefCell<Option<SharedTxn<u32>>>,
        end_request_phase: Event,
        end_response_queue: RefCell<VecDeque<SharedTxn<u32>>>,
        end_response: Event,
    }

    impl BackwardTransport<u32> for Initiator {
        fn nb_transport_bw(
            &self,
            txn: &SharedTxn<u32>,
            phase: &mut Phase,
            delay: &mut SimTime,
        ) -> SyncStatus {
            assert_eq!(*delay, SimTime::ZERO);
            match *phase {
                Phase::EndReq => self.end_request_phase.notify_after(SimTime::ZERO),
                Phase::BeginResp => {
                    let current = self.current.borrow().clone();
                    if current.is_some_and(|c| Rc::ptr_eq(&c, txn)) {
                        self.end_request_phase.notify_after(SimTime::ZERO);
                    }
                    if self.return_path {
                        *delay += END_RESPONSE_DELAY;
                        *phase = Phase::EndResp;
                        self.log_end(&txn.borrow());
                        return SyncStatus::Completed;
                    }
                    let mut q = self.end_response_queue.borrow_mut();
                    if q.is_empty() {
                        self.end_response.notify_after(END_RESPONSE_DELAY);
                    }
                    q.push_back(txn.clone());
                }
                other => panic!("initiator got {other:?}"),
            }
            SyncStatus::Accepted
        }
    }

    impl Initiator {
        fn log_end(&self, txn: &Transaction<u32>) {
            let now = self.sc.now();
            match (txn.is_ok(), txn.command) {
                (false, _) => self
                    .sc
                    .line(format!("initiator: Received error response @ {now}")),
                (true, Command::Read) => self.sc.line(format!(
                    "initiator: Received ok response: D = {:#x} @ {now}",
                    txn.payload
                )),
                (true, _) => self
                    .sc
                    .line(format!("initiator: Received ok response @ {now}")),
            }
        }
        fn on_end_response(&self) {
            let txn = self
                .end_response_queue
                .borrow_mut()
                .pop_front()
                .expect("queued");
            let socket = self.socket.borrow().clone().expect("socket set");
            let (mut phase, mut t) = (Phase::EndResp, SimTime::ZERO);
            let r = socket
                .nb_transport_fw(&txn, &mut phase, &mut t)
                .expect("bound");
            assert_eq!((r, t), (SyncStatus::Completed, SimTime::ZERO));
            self.log_end(&txn.borrow());
            if !self.end_response_queue.borrow().is_empty() {
                self.end_response.notify_after(END_RESPONSE_DELAY);
            }
        }
        async fn run(self: Rc<Self>, h: SimHandle) {
            const N: u64 = 5;
            for count in 0..2 * N {
                let now = self.sc.now();
                let txn = if count < N {
                    self.sc.line(format!(
                        "initiator: Send write request: A = {:#x}, D = {count:#x} @ {now}",
                        4 * count
                    ));
                    Transaction::write(4 * count, count as u32)
                } else {
                    self.sc.line(format!(
                        "initiator: Send read request: A = {:#x} @ {now}",
                        4 * (count - N)
                    ));
                    Transaction::read(4 * (count - N), 0)
                };
                let txn = Rc::new(RefCell::new(txn));
                let socket = self.socket.borrow().clone().expect("socket set");
                let (mut phase, mut t) = (Phase::BeginReq, SimTime::ZERO);
                match socket
                    .nb_transport_fw(&txn, &mut phase, &mut t)
                    .expect("bound")
                {
                    SyncStatus::Completed => {
                        h.wait(t).await;
                        self.log_end(&txn.borrow());
                    }
                    _ => match phase {
                        Phase::BeginReq => {
                            *self.current.borrow_mut() = Some(txn.clone());
                            self.end_request_phase.wait().await;
                            *self.current.borrow_mut() = None;
                        }
                        Phase::EndReq => {
                            if t != SimTime::ZERO {
                                h.wait(t).await;
                            }
                        }
                        other => panic!("initiator: phase {other:?} after BEGIN_REQ"),
                    },
                }
            }
            std::future::pending::<()>().await;
        }
    }

    #[test]
    fn simple_at() {
        at_test("tlm/p2p/SimpleAT/golden/simple_AT.log", false);
    }

    #[test]
    fn simple_at_ta() {
        at_test("tlm/p2p/SimpleAT_TA/golden/simple_AT_TA.log", true);
    }

    fn at_test(golden: &str, return_path: bool) {
        check(golden, |sim, sc| {
            let h = sim.handle();
            let ev = |n: &str| Event::new(&h, n);
            let target = Rc::new(Target {
                sc: sc.clone(),
                return_path,
                socket: RefCell::new(None),
                mem: RefCell::new(vec![0; 100]),
                end_request_queue: RefCell::default(),
                end_request: ev("target.mEndRequestEvent"),
                response_queue: RefCell::default(),
                begin_response: ev("target.mBeginResponseEvent"),
                end_response: ev("target.mEndResponseEvent"),
            });
            let initiator = Rc::new(Initiator {
                sc: sc.clone(),
                return_path,
                socket: RefCell::new(None),
                current: RefCell::new(None),
                end_request_phase: ev("initiator.mEndRequestPhase"),
                end_response_queue: RefCell::default(),
                end_response: ev("initiator.mEndResponseEvent"),
            });
            let tsock = TargetSocket::new_nb("target.socket", target.clone());
            let isock = InitiatorSocket::new_nb("initiator.socket", initiator.clone());
            isock.bind(&tsock);
            *target.socket.borrow_mut() = Some(tsock);
            *initiator.socket.borrow_mut() = Some(isock);
            sim.spawn("initiator.run", initiator.clone().run(h.clone()));
            let i = initiator.clone();
            h.process("initiator.endResponse")
                .sensitive(&initiator.end_response)
                .dont_initialize()
                .method(move || i.on_end_response());
            for (name, e, f) in [
                (
                    "target.endRequest",
                    &target.end_request,
                    Target::on_end_request as fn(&Target),
                ),
                (
                    "target.beginResponse",
                    &target.begin_response,
                    Target::on_begin_response,
                ),
                (
                    "target.endResponse",
                    &target.end_response,
                    Target::on_end_response,
                ),
            ] {
                let t = target.clone();
                h.process(name)
                    .sensitive(e)
                    .dont_initialize()
                    .method(move || f(&t));
            }
            sc.start(sim);
            sc.stop_outside();
            // Break the socket <-> endpoint cycles.
            target.socket.borrow_mut().take();
            initiator.socket.borrow_mut().take();
        });
    }
}

/// An explicitly timed target: a write synchronises (waits out the annotation and 50 ns
/// more), a read adds 100 ns to the annotation.
struct ExplicitMemory {
    sc: Sc,
    mem: RefCell<Vec<u32>>,
}

impl BlockingTransport<u32> for ExplicitMemory {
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
                self.sc.h.wait(*delay + SimTime::from_ns(50)).await;
                *delay = SimTime::ZERO;
                txn.payload = self.mem.borrow()[slot];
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

/// CoreDecoupling: a temporally decoupled initiator with a 500 ns quantum keeper, ten
/// writes and ten reads.
#[test]
fn core_decoupling() {
    check(
        "tlm/p2p/CoreDecoupling/golden/core_decoupling.log",
        |sim, sc| {
            let target = Rc::new(ExplicitMemory {
                sc: sc.clone(),
                mem: RefCell::new(vec![0; 100]),
            });
            let tsock = TargetSocket::new("target.socket", target);
            let isock: InitiatorSocket<u32> = InitiatorSocket::new("initiator.socket");
            isock.bind(&tsock);
            let s = sc.clone();
            sim.spawn("initiator.run", async move {
                let mut qk = tlm::tlm::QuantumKeeper::new(&s.h, SimTime::from_ns(500));
                let when = |qk: &tlm::tlm::QuantumKeeper| {
                    use crate::harness::sc_time;
                    format!(
                        "{} ({} + {})",
                        sc_time(qk.current_time()),
                        s.now(),
                        sc_time(qk.local_time())
                    )
                };
                const N: u64 = 10;
                for count in 0..2 * N {
                    let mut txn = if count < N {
                        s.line(format!(
                            "initiator: Send write request: A = {:#x}, D = {count:#x} @ {}",
                            4 * count,
                            when(&qk)
                        ));
                        Transaction::write(4 * count, count as u32)
                    } else {
                        s.line(format!(
                            "initiator: Send read request: A = {:#x} @ {}",
                            4 * (count - N),
                            when(&qk)
                        ));
                        Transaction::read(4 * (count - N), 0)
                    };
                    let mut t = qk.local_time();
                    isock.b_transport(&mut txn, &mut t).await.expect("bound");
                    qk.set(t);
                    if qk.need_sync() {
                        s.line("Sync'ing...");
                        qk.sync().await;
                    }
                    let at = when(&qk);
                    match (txn.is_ok(), txn.command) {
                        (false, _) => s.line(format!("initiator: Received error response @ {at}")),
                        (true, Command::Read) => s.line(format!(
                            "initiator: Received ok response: D = {:#x} @ {at}",
                            txn.payload
                        )),
                        (true, _) => s.line(format!("initiator: Received ok response @ {at}")),
                    }
                }
                std::future::pending::<()>().await;
            });
            sc.start(sim);
            sc.stop_outside();
        },
    );
}
