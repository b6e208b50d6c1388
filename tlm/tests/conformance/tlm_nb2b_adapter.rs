//! Upstream `tlm/nb2b_adapter`: two approximately timed initiators send 5001 random reads
//! and writes each through a route-through interconnect of multi-passthrough sockets to two
//! blocking-only targets behind the nb-to-b adapter; the initiators' payload event queue
//! and the interconnect's per-instance routing record (SystemC's instance-specific
//! extension, here a table of the transactions in flight) are exercised too. The test
//! prints nothing after its banner unless a check fails.
//!
//! The C++ initiators draw from the C library's `rand()`; this port draws from one seeded
//! PCG generator shared the same way. A transaction owns its data word (the C++ one points
//! into the initiator's array), and the memory manager is the reference count of the shared
//! transaction.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use tlm::tlm::{
    BackwardTransport, BlockingTransport, Command, InitiatorSocket, MultiBackwardTransport,
    MultiBlockingTransport, MultiForwardTransport, MultiInitiatorSocket, MultiTargetSocket,
    Nb2bAdapter, PayloadEventQueue, Phase, SharedTxn, SyncStatus, TargetSocket, Transaction,
    TransportFuture,
};
use tlm::{Event, SimHandle, SimTime};

use crate::harness::{check, Sc};

const SEED: u64 = 0x6e62_3262;
const TRANSACTIONS: usize = 5000;

/// The C library's `rand()` as the test uses it: a non-negative `int`.
type Rand = Rc<RefCell<Pcg64>>;

fn rand(r: &Rand) -> u32 {
    r.borrow_mut().random_range(0..=i32::MAX as u32)
}

/// A delay in picoseconds, cubically biased towards short ones, up to 9.7 ns.
fn rand_ps(r: &Rand) -> SimTime {
    let n = (rand(r) % 100) as u64;
    SimTime::from_ps(n * n * n / 100)
}

struct Initiator {
    sc: Sc,
    name: String,
    rand: Rand,
    socket: RefCell<Option<InitiatorSocket<i32>>>,
    request_in_progress: RefCell<Option<SharedTxn<i32>>>,
    end_request: Event,
    peq: PayloadEventQueue<(SharedTxn<i32>, Phase)>,
    previous_time: Cell<SimTime>,
    completed: Cell<usize>,
}

impl Initiator {
    fn socket(&self) -> InitiatorSocket<i32> {
        self.socket.borrow().clone().expect("bound")
    }

    fn fatal(&self, msg: &str) -> ! {
        panic!("{}: Fatal: TLM-2: {msg} (seed {SEED:#x})", self.name)
    }

    async fn thread_process(self: Rc<Self>, h: SimHandle) {
        let mut txn = Transaction::write(0, 0);
        let mut delay = SimTime::ZERO;
        self.socket()
            .b_transport(&mut txn, &mut delay)
            .await
            .expect("bound");
        self.check_transaction(&txn);
        for _ in 0..TRANSACTIONS {
            let adr = rand(&self.rand);
            let command = if rand(&self.rand).is_multiple_of(2) {
                Command::Read
            } else {
                Command::Write
            };
            let data = if command == Command::Write {
                adr as i32
            } else {
                0
            };
            let txn = Rc::new(RefCell::new(Transaction::new(command, adr as u64, data)));
            if self.request_in_progress.borrow().is_some() {
                self.end_request.wait().await;
            }
            *self.request_in_progress.borrow_mut() = Some(txn.clone());
            let mut phase = Phase::BeginReq;
            let mut delay = rand_ps(&self.rand);
            let status = self
                .socket()
                .nb_transport_fw(&txn, &mut phase, &mut delay)
                .expect("bound");
            self.previous_time.set(h.now() + delay);
            match status {
                SyncStatus::Updated => self.peq.notify((txn, phase), delay),
                SyncStatus::Completed => {
                    *self.request_in_progress.borrow_mut() = None;
                    self.check_transaction(&txn.borrow());
                }
                SyncStatus::Accepted => {}
            }
            h.wait(rand_ps(&self.rand)).await;
        }
    }

    /// The payload event queue's callback.
    fn peq_cb(&self, txn: SharedTxn<i32>, phase: Phase) {
        let current = self
            .request_in_progress
            .borrow()
            .as_ref()
            .is_some_and(|t| Rc::ptr_eq(t, &txn));
        if phase == Phase::EndReq || (current && phase == Phase::BeginResp) {
            *self.request_in_progress.borrow_mut() = None;
            self.end_request.notify();
        } else if phase == Phase::BeginReq || phase == Phase::EndResp {
            self.fatal("Illegal transaction phase received by initiator");
        }
        if phase == Phase::BeginResp {
            self.check_transaction(&txn.borrow());
            let mut fw_phase = Phase::EndResp;
            let mut delay = rand_ps(&self.rand);
            self.socket()
                .nb_transport_fw(&txn, &mut fw_phase, &mut delay)
                .expect("bound");
            self.previous_time.set(self.sc.h.now() + delay);
        }
    }

    fn check_transaction(&self, txn: &Transaction<i32>) {
        if !txn.is_ok() {
            panic!(
                "{}: Error: TLM-2: Transaction returned with error, response status = {:?} (seed {SEED:#x})",
                self.name, txn.response
            );
        }
        if txn.command == Command::Read {
            assert_eq!(
                txn.payload,
                -(txn.address as i32),
                "{}: read of {:#x} (seed {SEED:#x})",
                self.name,
                txn.address
            );
        }
        self.completed.set(self.completed.get() + 1);
    }
}

impl BackwardTransport<i32> for Initiator {
    fn nb_transport_bw(
        &self,
        txn: &SharedTxn<i32>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        let at = self.sc.h.now() + *delay;
        if at < self.previous_time.get() {
            self.fatal("nb_transport_bw called with decreasing timing annotation");
        }
        self.previous_time.set(at);
        self.peq.notify((txn.clone(), *phase), *delay);
        SyncStatus::Accepted
    }
}

/// Routes link `i` of its target socket to link `(i + offset) % n` of its initiator socket,
/// and responses back by the record of where each transaction came from.
struct Interconnect {
    offset: usize,
    targ_socket: RefCell<Option<MultiTargetSocket<i32>>>,
    init_socket: RefCell<Option<MultiInitiatorSocket<i32>>>,
    /// The link each transaction in flight came through.
    routes: RefCell<Vec<(SharedTxn<i32>, usize)>>,
}

impl Interconnect {
    fn init(&self) -> MultiInitiatorSocket<i32> {
        self.init_socket.borrow().clone().expect("created")
    }
    fn route(&self, from: usize) -> InitiatorSocket<i32> {
        let init = self.init();
        init.get((from + self.offset) % init.size())
    }
    fn forget(&self, txn: &SharedTxn<i32>) {
        self.routes
            .borrow_mut()
            .retain(|(t, _)| !Rc::ptr_eq(t, txn));
    }
}

impl MultiBlockingTransport<i32> for Interconnect {
    fn b_transport<'a>(
        &'a self,
        from: usize,
        txn: &'a mut Transaction<i32>,
        delay: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        Box::pin(async move {
            self.route(from)
                .b_transport(txn, delay)
                .await
                .expect("bound");
        })
    }
}

impl MultiForwardTransport<i32> for Interconnect {
    fn nb_transport_fw(
        &self,
        from: usize,
        txn: &SharedTxn<i32>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        if *phase == Phase::BeginReq {
            self.routes.borrow_mut().push((txn.clone(), from));
        }
        let status = self
            .route(from)
            .nb_transport_fw(txn, phase, delay)
            .expect("bound");
        if status == SyncStatus::Completed {
            self.forget(txn);
        }
        status
    }
}

impl MultiBackwardTransport<i32> for Interconnect {
    fn nb_transport_bw(
        &self,
        _from: usize,
        txn: &SharedTxn<i32>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        let back = self
            .routes
            .borrow()
            .iter()
            .find(|(t, _)| Rc::ptr_eq(t, txn))
            .map(|&(_, from)| from)
            .expect("a response for a transaction the interconnect did not route");
        let targ = self.targ_socket.borrow().clone().expect("created");
        let status = targ
            .nb_transport_bw(back, txn, phase, delay)
            .expect("bound");
        if status == SyncStatus::Completed {
            self.forget(txn);
        }
        status
    }
}

/// Answers a read of address `a` with `-a`; checks that a write carries its address.
struct Target;

impl BlockingTransport<i32> for Target {
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<i32>,
        _delay: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        Box::pin(async move {
            match txn.command {
                Command::Read => txn.payload = -(txn.address as i32),
                Command::Write => assert_eq!(
                    txn.payload as u32 as u64, txn.address,
                    "write data (seed {SEED:#x})"
                ),
                Command::Ignore => {}
            }
            txn.set_ok();
        })
    }
}

#[test]
fn nb2b_adapter() {
    check("tlm/nb2b_adapter/golden/nb2b_adapter.log", |sim, sc| {
        sc.line(
            "Unit test for nb2b adapter, PEQ, and instance-specific extensions. Should remain silent",
        );
        let h = sim.handle();
        let rand: Rand = Rc::new(RefCell::new(Pcg64::seed_from_u64(SEED)));
        let initiators: Vec<Rc<Initiator>> = (1..=2)
            .map(|k| {
                let name = format!("top.initiator{k}");
                Rc::new(Initiator {
                    sc: sc.clone(),
                    rand: rand.clone(),
                    socket: RefCell::new(None),
                    request_in_progress: RefCell::new(None),
                    end_request: Event::new(&h, &format!("{name}.end_request_event")),
                    peq: PayloadEventQueue::new(&h, &format!("{name}.m_peq")),
                    previous_time: Cell::new(SimTime::ZERO),
                    completed: Cell::new(0),
                    name,
                })
            })
            .collect();
        let interconnect = Rc::new(Interconnect {
            offset: 1,
            targ_socket: RefCell::new(None),
            init_socket: RefCell::new(None),
            routes: RefCell::default(),
        });
        let targ = MultiTargetSocket::with_interfaces(
            "top.interconnect.targ_socket",
            Some(interconnect.clone()),
            Some(interconnect.clone()),
        );
        let init =
            MultiInitiatorSocket::new_nb("top.interconnect.init_socket", interconnect.clone());
        *interconnect.targ_socket.borrow_mut() = Some(targ.clone());
        *interconnect.init_socket.borrow_mut() = Some(init.clone());
        for i in &initiators {
            let socket = InitiatorSocket::new_nb(&format!("{}.socket", i.name), i.clone());
            socket.bind(&targ.add_link());
            *i.socket.borrow_mut() = Some(socket);
        }
        let targets: Vec<TargetSocket<i32>> = (1..=2)
            .map(|k| {
                Nb2bAdapter::target_socket(&h, &format!("top.target{k}.socket"), Rc::new(Target))
            })
            .collect();
        for t in &targets {
            init.bind(t);
        }
        // end_of_elaboration
        if targ.size() != init.size() {
            sc.report(
                "Error: TLM-2: #initiators != #targets in Interconnect",
                false,
            );
        }
        for i in &initiators {
            sim.spawn(
                &format!("{}.thread_process", i.name),
                i.clone().thread_process(h.clone()),
            );
            let i = i.clone();
            sim.spawn_daemon(&format!("{}.m_peq", i.name), async move {
                loop {
                    let (txn, phase) = i.peq.get().await;
                    i.peq_cb(txn, phase);
                }
            });
        }
        sc.start(sim);
        for i in &initiators {
            assert_eq!(
                i.completed.get(),
                TRANSACTIONS + 1,
                "{} completed (seed {SEED:#x})",
                i.name
            );
        }
        assert!(interconnect.routes.borrow().is_empty(), "routes left over");
    });
}
