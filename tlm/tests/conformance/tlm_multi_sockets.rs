//! Upstream `tlm/multi_sockets`: two approximately timed crossbar switches built on
//! multi-passthrough sockets connect six initiators (two AT, three LT, one temporally
//! decoupled LT) to six targets (two AT, one explicitly timed AT, two LT, one explicitly
//! timed LT behind the nb-to-b adapter); the second switch hangs off the first one's third
//! target link. Each initiator writes three words and reads them back; at the end both
//! switches print their status (pending queues and address map).
//!
//! ```text
//! AT_I1 --+                 +-- AT_T1          AT_I2 --+           +-- AT_T2
//! LT_I1 --+-- bus1 ---------+-- LT_T1          LT_I4 --+-- bus2 ---+-- LT_T2
//! LT_I2 --+                 +-- bus2 --------- (bus1) -+           +-- AT_T3
//! LT_I3 --+                                                        +-- LT_T3
//! ```
//!
//! A switch decodes the address of a request, masks it for the target, and serialises the
//! base protocol: one request in its request phase per target and one response in its
//! response phase per initiator, the others queued; every phase passes through one of its
//! two payload event queues ([`PeqWithCallback`]). A `b_transport` call is served by the
//! same non-blocking machinery: the switch runs the transaction's phases itself and wakes
//! the caller when its response ends.
//!
//! SystemC attaches the switch's routing record to the transaction as an instance-specific
//! extension drawn from a pool; here each switch keeps a table of the transactions in flight.
//! The C++ `b_transport` wrapper lends the caller's transaction to the non-blocking path
//! under a temporary memory manager and, when the response ends, waits until every other
//! holder has released it; here the switch sends a shared copy and writes it back into the
//! caller's transaction then (holders keep their own reference, so there is nothing to wait
//! for).

use std::cell::RefCell;
use std::collections::{BTreeMap, VecDeque};
use std::rc::{Rc, Weak};

use tlm::tlm::{
    BackwardTransport, BlockingTransport, Command, ForwardTransport, InitiatorSocket,
    MultiBackwardTransport, MultiBlockingTransport, MultiForwardTransport, MultiInitiatorSocket,
    MultiTargetSocket, Nb2bAdapter, PeqWithCallback, Phase, QuantumKeeper, SharedTxn, SyncStatus,
    TargetSocket, Transaction, TransportFuture,
};
use tlm::{Event, SimHandle, SimTime};

use crate::harness::{check, sc_time, Sc};

type Txn = SharedTxn<u32>;

/// Transactions per initiator: this many writes, then as many reads of the same words.
const TRANSACTIONS: u64 = 3;

// ---------------------------------------------------------------------------------------
// Logging shared by the models
// ---------------------------------------------------------------------------------------

/// An initiator's line for a new request.
fn log_start(sc: &Sc, name: &str, txn: &Transaction<u32>, when: &str) {
    let a = txn.address;
    if txn.command == Command::Write {
        sc.line(format!(
            "{name}: Send write request: A = {a:#x}, D = {:#x} @ {when}",
            txn.payload
        ));
    } else {
        sc.line(format!("{name}: Send read request: A = {a:#x} @ {when}"));
    }
}

/// An initiator's line for a completed transaction.
fn log_end(sc: &Sc, name: &str, txn: &Transaction<u32>, when: &str) {
    match (txn.is_ok(), txn.command) {
        (false, _) => sc.line(format!("{name}: Received error response @ {when}")),
        (true, Command::Read) => sc.line(format!(
            "{name}: Received ok response: D = {:#x} @ {when}",
            txn.payload
        )),
        (true, _) => sc.line(format!("{name}: Received ok response @ {when}")),
    }
}

/// The `count`-th transaction of an initiator at `base`: writes of `count` to consecutive
/// words, then reads of the same words.
fn nth_transaction(base: u64, count: u64) -> Transaction<u32> {
    if count < TRANSACTIONS {
        Transaction::write(base + 4 * count, count as u32)
    } else {
        Transaction::read(base + 4 * (count - TRANSACTIONS), 0)
    }
}

/// A target's 400-byte memory, word addressed.
struct Memory(RefCell<Vec<u32>>);

impl Memory {
    fn new() -> Memory {
        Memory(RefCell::new(vec![0; 100]))
    }
    fn slot(address: u64) -> usize {
        assert!(
            address < 400,
            "address {address:#x} outside the 400-byte memory"
        );
        (address / 4) as usize
    }
    fn load(&self, address: u64) -> u32 {
        self.0.borrow()[Self::slot(address)]
    }
    /// Log the request, then store its data (write) or load into it (read).
    fn serve(&self, sc: &Sc, name: &str, txn: &mut Transaction<u32>) {
        let (a, now) = (txn.address, sc.now());
        if txn.command == Command::Write {
            let d = txn.payload;
            sc.line(format!(
                "{name}: Received write request: A = {a:#x}, D = {d:#x} @ {now}"
            ));
            self.0.borrow_mut()[Self::slot(a)] = d;
        } else {
            sc.line(format!("{name}: Received read request: A = {a:#x} @ {now}"));
            txn.payload = self.load(a);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Initiators
// ---------------------------------------------------------------------------------------

/// SimpleATInitiator1 and SimpleATInitiator2: one request in its request phase at a time;
/// a response is accepted 10 ns after it begins, by a call of its own (1) or on the return
/// path of BEGIN_RESP (2).
struct AtInitiator {
    sc: Sc,
    name: String,
    base: u64,
    /// Complete responses on the return path (SimpleATInitiator2).
    return_path: bool,
    socket: RefCell<Option<InitiatorSocket<u32>>>,
    /// The transaction whose request phase the run thread waits to end.
    current: RefCell<Option<Txn>>,
    end_request_phase: Event,
    end_response_queue: RefCell<VecDeque<Txn>>,
    end_response: Event,
}

const INITIATOR_ACCEPT_DELAY: SimTime = SimTime::from_ns(10);

impl AtInitiator {
    fn new(sc: &Sc, name: &str, base: u64, return_path: bool) -> Rc<AtInitiator> {
        let ev = |e: &str| Event::new(&sc.h, &format!("{name}.{e}"));
        Rc::new(AtInitiator {
            sc: sc.clone(),
            name: name.to_string(),
            base,
            return_path,
            socket: RefCell::new(None),
            current: RefCell::new(None),
            end_request_phase: ev("mEndRequestPhase"),
            end_response_queue: RefCell::default(),
            end_response: ev("mEndResponseEvent"),
        })
    }

    fn socket(&self) -> InitiatorSocket<u32> {
        self.socket.borrow().clone().expect("socket bound")
    }

    fn log_end(&self, txn: &Txn) {
        log_end(&self.sc, &self.name, &txn.borrow(), &self.sc.now());
    }

    /// Queue `txn` for the end of its response phase.
    fn queue_end_response(&self, txn: &Txn) {
        let mut q = self.end_response_queue.borrow_mut();
        if q.is_empty() {
            self.end_response.notify_after(INITIATOR_ACCEPT_DELAY);
        }
        q.push_back(txn.clone());
    }

    async fn run(self: Rc<Self>) {
        let h = self.sc.h.clone();
        for count in 0..2 * TRANSACTIONS {
            let txn = Rc::new(RefCell::new(nth_transaction(self.base, count)));
            log_start(&self.sc, &self.name, &txn.borrow(), &self.sc.now());
            let (mut phase, mut t) = (Phase::BeginReq, SimTime::ZERO);
            let status = self
                .socket()
                .nb_transport_fw(&txn, &mut phase, &mut t)
                .expect("bound");
            if status == SyncStatus::Completed {
                h.wait(t).await;
                self.log_end(&txn);
                continue;
            }
            match phase {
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
                Phase::BeginResp => {
                    if t != SimTime::ZERO {
                        h.wait(t).await;
                    }
                    if self.return_path {
                        t += INITIATOR_ACCEPT_DELAY;
                        phase = Phase::EndResp;
                        self.socket()
                            .nb_transport_fw(&txn, &mut phase, &mut t)
                            .expect("bound");
                        self.log_end(&txn);
                    } else {
                        self.queue_end_response(&txn);
                    }
                }
                Phase::EndResp => panic!("{}: END_RESP returned for BEGIN_REQ", self.name),
            }
        }
        std::future::pending::<()>().await;
    }

    /// The end-of-response method (SimpleATInitiator1).
    fn on_end_response(&self) {
        let txn = self
            .end_response_queue
            .borrow_mut()
            .pop_front()
            .expect("a response to end");
        let (mut phase, mut t) = (Phase::EndResp, SimTime::ZERO);
        let r = self
            .socket()
            .nb_transport_fw(&txn, &mut phase, &mut t)
            .expect("bound");
        assert_eq!(
            (r, t),
            (SyncStatus::Completed, SimTime::ZERO),
            "{}",
            self.name
        );
        self.log_end(&txn);
        if !self.end_response_queue.borrow().is_empty() {
            self.end_response.notify_after(INITIATOR_ACCEPT_DELAY);
        }
    }
}

impl BackwardTransport<u32> for AtInitiator {
    fn nb_transport_bw(&self, txn: &Txn, phase: &mut Phase, t: &mut SimTime) -> SyncStatus {
        assert_eq!(*t, SimTime::ZERO, "{}: annotated backward call", self.name);
        match *phase {
            Phase::EndReq => {
                self.end_request_phase.notify_after(SimTime::ZERO);
                SyncStatus::Accepted
            }
            Phase::BeginResp => {
                let current = self.current.borrow().clone();
                if current.is_some_and(|c| Rc::ptr_eq(&c, txn)) {
                    self.end_request_phase.notify_after(SimTime::ZERO);
                }
                if self.return_path {
                    *t += INITIATOR_ACCEPT_DELAY;
                    *phase = Phase::EndResp;
                    self.log_end(txn);
                    return SyncStatus::Completed;
                }
                self.queue_end_response(txn);
                SyncStatus::Accepted
            }
            other => panic!("{}: {other:?} on the backward path", self.name),
        }
    }
}

/// SimpleLTInitiator1, 2 and 3: `b_transport`, then wait out the annotated delay.
async fn lt_initiator(sc: Sc, name: String, base: u64, socket: InitiatorSocket<u32>) {
    for count in 0..2 * TRANSACTIONS {
        let mut txn = nth_transaction(base, count);
        let mut t = SimTime::ZERO;
        log_start(&sc, &name, &txn, &sc.now());
        socket.b_transport(&mut txn, &mut t).await.expect("bound");
        sc.h.wait(t).await;
        log_end(&sc, &name, &txn, &sc.now());
    }
    std::future::pending::<()>().await;
}

/// CoreDecouplingLTInitiator: `b_transport` with the quantum keeper's local time (500 ns
/// quantum), synchronising when the quantum is used up.
async fn decoupled_initiator(sc: Sc, name: String, base: u64, socket: InitiatorSocket<u32>) {
    let mut qk = QuantumKeeper::new(&sc.h, SimTime::from_ns(500));
    let when = |qk: &QuantumKeeper| {
        format!(
            "{} ({} + {})",
            sc_time(qk.current_time()),
            sc.now(),
            sc_time(qk.local_time())
        )
    };
    for count in 0..2 * TRANSACTIONS {
        let mut txn = nth_transaction(base, count);
        log_start(&sc, &name, &txn, &when(&qk));
        let mut t = qk.local_time();
        socket.b_transport(&mut txn, &mut t).await.expect("bound");
        qk.set(t);
        if qk.need_sync() {
            sc.line("Sync'ing...");
            qk.sync().await;
        }
        log_end(&sc, &name, &txn, &when(&qk));
    }
    std::future::pending::<()>().await;
}

// ---------------------------------------------------------------------------------------
// Targets
// ---------------------------------------------------------------------------------------

const ACCEPT_DELAY: SimTime = SimTime::from_ns(25);
const RESPONSE_DELAY: SimTime = SimTime::from_ns(100);

/// SimpleATTarget1 and SimpleATTarget2: a request is accepted 25 ns after it arrives (after
/// the previous one is accepted), by a call of its own (1) or on the return path (2); the
/// response begins 100 ns after the request is accepted (after the previous response ends).
struct AtTarget {
    sc: Sc,
    name: String,
    /// Accept on the return path (SimpleATTarget2).
    return_path: bool,
    socket: RefCell<Option<TargetSocket<u32>>>,
    mem: Memory,
    end_request_queue: RefCell<VecDeque<Txn>>,
    end_request: Event,
    response_queue: RefCell<VecDeque<Txn>>,
    begin_response: Event,
    end_response: Event,
}

impl AtTarget {
    fn new(sc: &Sc, name: &str, return_path: bool) -> Rc<AtTarget> {
        let ev = |e: &str| Event::new(&sc.h, &format!("{name}.{e}"));
        let t = Rc::new(AtTarget {
            sc: sc.clone(),
            name: name.to_string(),
            return_path,
            socket: RefCell::new(None),
            mem: Memory::new(),
            end_request_queue: RefCell::default(),
            end_request: ev("mEndRequestEvent"),
            response_queue: RefCell::default(),
            begin_response: ev("mBeginResponseEvent"),
            end_response: ev("mEndResponseEvent"),
        });
        *t.socket.borrow_mut() = Some(TargetSocket::new_nb(
            &format!("{name}.socket"),
            t.clone() as Rc<dyn ForwardTransport<u32>>,
        ));
        let mut methods = vec![
            (
                "beginResponse",
                &t.begin_response,
                AtTarget::on_begin_response as fn(&AtTarget),
            ),
            ("endResponse", &t.end_response, AtTarget::on_end_response),
        ];
        if !return_path {
            methods.insert(0, ("endRequest", &t.end_request, AtTarget::on_end_request));
        }
        for (m, e, f) in methods {
            let tt = t.clone();
            sc.h.process(&format!("{name}.{m}"))
                .sensitive(e)
                .dont_initialize()
                .method(move || f(&tt));
        }
        t
    }

    fn socket(&self) -> TargetSocket<u32> {
        self.socket.borrow().clone().expect("socket created")
    }

    fn bw(&self, txn: &Txn, phase: Phase) -> (SyncStatus, SimTime) {
        let (mut phase, mut t) = (phase, SimTime::ZERO);
        let r = self
            .socket()
            .nb_transport_bw(txn, &mut phase, &mut t)
            .expect("bound");
        (r, t)
    }

    fn queue_response(&self, txn: &Txn, delay: SimTime) {
        let mut q = self.response_queue.borrow_mut();
        if q.is_empty() {
            self.begin_response.notify_after(delay);
        }
        q.push_back(txn.clone());
    }

    fn on_end_request(&self) {
        let txn = self
            .end_request_queue
            .borrow_mut()
            .pop_front()
            .expect("a request to accept");
        assert_eq!(
            self.bw(&txn, Phase::EndReq),
            (SyncStatus::Accepted, SimTime::ZERO),
            "{}",
            self.name
        );
        if !self.end_request_queue.borrow().is_empty() {
            self.end_request.notify_after(ACCEPT_DELAY);
        }
        self.queue_response(&txn, RESPONSE_DELAY);
    }

    fn on_begin_response(&self) {
        let txn = self
            .response_queue
            .borrow()
            .front()
            .cloned()
            .expect("a response to begin");
        {
            let mut t = txn.borrow_mut();
            t.set_ok();
            if t.command == Command::Read {
                t.payload = self.mem.load(t.address);
            }
        }
        if let (SyncStatus::Completed, t) = self.bw(&txn, Phase::BeginResp) {
            self.end_response.notify_after(t);
        }
    }

    fn on_end_response(&self) {
        let mut q = self.response_queue.borrow_mut();
        q.pop_front().expect("a response to end");
        if !q.is_empty() {
            self.begin_response.notify_after(RESPONSE_DELAY);
        }
    }
}

impl ForwardTransport<u32> for AtTarget {
    fn nb_transport_fw(&self, txn: &Txn, phase: &mut Phase, t: &mut SimTime) -> SyncStatus {
        match *phase {
            Phase::BeginReq => {
                self.mem.serve(&self.sc, &self.name, &mut txn.borrow_mut());
                if self.return_path {
                    *t += ACCEPT_DELAY;
                    *phase = Phase::EndReq;
                    self.queue_response(txn, *t + RESPONSE_DELAY);
                    return SyncStatus::Updated;
                }
                let mut q = self.end_request_queue.borrow_mut();
                if q.is_empty() {
                    self.end_request.notify_after(*t + ACCEPT_DELAY);
                }
                q.push_back(txn.clone());
                SyncStatus::Accepted
            }
            Phase::EndResp => {
                self.end_response.notify_after(*t);
                SyncStatus::Completed
            }
            other => panic!("{}: {other:?} on the forward path", self.name),
        }
    }
}

/// ExplicitATTarget: one transaction at a time; a write is accepted on the return path and
/// answered by its thread 50 ns after the annotated time, a read completes on the return
/// path with 100 ns annotated.
struct ExplicitAtTarget {
    sc: Sc,
    name: String,
    socket: RefCell<Option<TargetSocket<u32>>>,
    mem: Memory,
    response_event: Event,
    current: RefCell<Option<Txn>>,
}

impl ExplicitAtTarget {
    fn new(sc: &Sc, name: &str) -> Rc<ExplicitAtTarget> {
        let t = Rc::new(ExplicitAtTarget {
            sc: sc.clone(),
            name: name.to_string(),
            socket: RefCell::new(None),
            mem: Memory::new(),
            response_event: Event::new(&sc.h, &format!("{name}.mResponseEvent")),
            current: RefCell::new(None),
        });
        *t.socket.borrow_mut() = Some(TargetSocket::new_nb(
            &format!("{name}.socket"),
            t.clone() as Rc<dyn ForwardTransport<u32>>,
        ));
        t
    }

    async fn begin_response(self: Rc<Self>) {
        let h = self.sc.h.clone();
        loop {
            self.response_event.wait().await;
            {
                let txn = self.current.borrow().clone().expect("a transaction");
                let mut txn = txn.borrow_mut();
                txn.set_ok();
                assert_eq!(txn.command, Command::Write, "{}", self.name);
                txn.payload = self.mem.load(txn.address);
            }
            h.wait(SimTime::from_ns(50)).await;
            let txn = self.current.borrow().clone().expect("a transaction");
            let socket = self.socket.borrow().clone().expect("socket created");
            let (mut phase, mut t) = (Phase::BeginResp, SimTime::ZERO);
            let status = socket
                .nb_transport_bw(&txn, &mut phase, &mut t)
                .expect("bound");
            if status == SyncStatus::Completed {
                *self.current.borrow_mut() = None;
            }
        }
    }
}

impl ForwardTransport<u32> for ExplicitAtTarget {
    fn nb_transport_fw(&self, txn: &Txn, phase: &mut Phase, t: &mut SimTime) -> SyncStatus {
        match *phase {
            Phase::BeginReq => {
                assert!(
                    self.current.borrow().is_none(),
                    "{}: a second transaction in flight",
                    self.name
                );
                let mut tr = txn.borrow_mut();
                self.mem.serve(&self.sc, &self.name, &mut tr);
                if tr.command == Command::Write {
                    self.response_event.notify_after(*t);
                    *self.current.borrow_mut() = Some(txn.clone());
                    *phase = Phase::EndReq;
                    SyncStatus::Updated
                } else {
                    tr.set_ok();
                    *t += SimTime::from_ns(100);
                    SyncStatus::Completed
                }
            }
            Phase::EndResp => {
                *self.current.borrow_mut() = None;
                SyncStatus::Completed
            }
            other => panic!("{}: {other:?} on the forward path", self.name),
        }
    }
}

/// SimpleLTTarget1 and SimpleLTTarget2: writes annotate 10 ns, reads 100 ns; the
/// non-blocking path completes on the return path (the target never waits).
struct LtTarget {
    sc: Sc,
    name: String,
    mem: Memory,
}

impl LtTarget {
    fn socket(sc: &Sc, name: &str) -> TargetSocket<u32> {
        let t = Rc::new(LtTarget {
            sc: sc.clone(),
            name: name.to_string(),
            mem: Memory::new(),
        });
        TargetSocket::with_interfaces(&format!("{name}.socket"), Some(t.clone()), Some(t))
    }
    fn serve(&self, txn: &mut Transaction<u32>, t: &mut SimTime) {
        self.mem.serve(&self.sc, &self.name, txn);
        *t += SimTime::from_ns(if txn.command == Command::Write {
            10
        } else {
            100
        });
        txn.set_ok();
    }
}

impl BlockingTransport<u32> for LtTarget {
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<u32>,
        t: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        Box::pin(async move { self.serve(txn, t) })
    }
}

impl ForwardTransport<u32> for LtTarget {
    fn nb_transport_fw(&self, txn: &Txn, phase: &mut Phase, t: &mut SimTime) -> SyncStatus {
        assert_eq!(*phase, Phase::BeginReq, "{}", self.name);
        self.serve(&mut txn.borrow_mut(), t);
        SyncStatus::Completed
    }
}

/// ExplicitLTTarget: a write synchronises (waits out the annotation and 50 ns more), a read
/// annotates 100 ns. Blocking only: its socket serves the non-blocking path through the
/// nb-to-b adapter.
struct ExplicitLtTarget {
    sc: Sc,
    name: String,
    mem: Memory,
}

impl BlockingTransport<u32> for ExplicitLtTarget {
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<u32>,
        t: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        Box::pin(async move {
            self.mem.serve(&self.sc, &self.name, txn);
            if txn.command == Command::Write {
                self.sc.h.wait(*t + SimTime::from_ns(50)).await;
                *t = SimTime::ZERO;
                txn.payload = self.mem.load(txn.address);
            } else {
                *t += SimTime::from_ns(100);
            }
            txn.set_ok();
        })
    }
}

// ---------------------------------------------------------------------------------------
// The switch
// ---------------------------------------------------------------------------------------

/// The switch's address map (the upstream test's `SimpleAddressMap`): each range `[low,
/// high]` is two keys, `2 (low + 1) - 1` marking its start (value 255) and `2 (high + 1)`
/// its end (value: the target link); an address decodes to the first key at or above
/// `2 (address + 1)`, which must be an end.
#[derive(Default)]
struct AddressMap(BTreeMap<u64, u32>);

const RANGE_START: u32 = 255;

impl AddressMap {
    fn insert(&mut self, low: u64, high: u64, port: u32) {
        assert!(
            low <= high,
            "base address {low:#x} above high address {high:#x}"
        );
        assert!(port < RANGE_START, "only 255 targets can be mapped");
        // Like `std::map::insert`, an existing key keeps its value.
        self.0.entry(((low + 1) << 1) - 1).or_insert(RANGE_START);
        self.0.entry((high + 1) << 1).or_insert(port);
    }
    fn decode(&self, address: u64) -> Option<usize> {
        match self.0.range((address + 1) << 1..).next() {
            Some((_, &port)) if port != RANGE_START => Some(port as usize),
            _ => None,
        }
    }
    fn dump(&self, sc: &Sc) {
        sc.line("SimpleAddressMap: printing the sorted MAP:");
        for (&k, &v) in &self.0 {
            let key = if v == RANGE_START {
                ((k + 1) >> 1) - 1
            } else {
                (k >> 1) - 1
            };
            sc.line(format!("key: {:x}    value: {v} ", key as u32));
        }
    }
}

/// The switch's record of a transaction in flight (SystemC: an instance-specific extension).
struct Connection {
    txn: Txn,
    /// The target link the request goes to.
    fw_id: usize,
    /// The initiator link it came from.
    bw_id: usize,
    /// Whether the target has not ended the request yet (it may skip END_REQ).
    clear_req: bool,
    /// Whether the target completed the transaction on a return path.
    already_complete: bool,
}

/// MultiSocketSimpleSwitchAT: a crossbar through which initiators talk in parallel as long
/// as they address different targets; requests to a busy target and responses to a busy
/// initiator wait in order.
struct Switch {
    sc: Sc,
    name: String,
    target_socket: RefCell<Option<MultiTargetSocket<u32>>>,
    initiator_socket: RefCell<Option<MultiInitiatorSocket<u32>>>,
    map: RefCell<AddressMap>,
    masks: RefCell<Vec<u64>>,
    /// Per target link: requests in or waiting for their request phase.
    pending_reqs: RefCell<Vec<VecDeque<Txn>>>,
    /// Per initiator link: responses in or waiting for their response phase.
    pending_resps: RefCell<Vec<VecDeque<Txn>>>,
    connections: RefCell<Vec<Connection>>,
    /// Transactions of a `b_transport` call, with the event that ends the call.
    blocking_calls: RefCell<Vec<(Txn, Event)>>,
    bw_peq: PeqWithCallback<(Txn, Phase)>,
    fw_peq: PeqWithCallback<(Txn, Phase)>,
}

impl Switch {
    fn new(sc: &Sc, name: &str) -> Rc<Switch> {
        let h = &sc.h;
        let sw = Rc::new_cyclic(|me: &Weak<Switch>| {
            let (bw, fw) = (me.clone(), me.clone());
            Switch {
                sc: sc.clone(),
                name: name.to_string(),
                target_socket: RefCell::new(None),
                initiator_socket: RefCell::new(None),
                map: RefCell::default(),
                masks: RefCell::default(),
                pending_reqs: RefCell::default(),
                pending_resps: RefCell::default(),
                connections: RefCell::default(),
                blocking_calls: RefCell::default(),
                bw_peq: PeqWithCallback::new(h, &format!("{name}.m_bwPEQ"), move |(txn, phase)| {
                    if let Some(sw) = bw.upgrade() {
                        sw.bw_peq_cb(&txn, phase);
                    }
                }),
                fw_peq: PeqWithCallback::new(h, &format!("{name}.m_fwPEQ"), move |(txn, phase)| {
                    if let Some(sw) = fw.upgrade() {
                        sw.fw_peq_cb(&txn, phase);
                    }
                }),
            }
        });
        *sw.target_socket.borrow_mut() = Some(MultiTargetSocket::with_interfaces(
            &format!("{name}.target_socket"),
            Some(sw.clone()),
            Some(sw.clone()),
        ));
        *sw.initiator_socket.borrow_mut() = Some(MultiInitiatorSocket::new_nb(
            &format!("{name}.initiator_socket"),
            sw.clone(),
        ));
        sw
    }

    fn targ(&self) -> MultiTargetSocket<u32> {
        self.target_socket.borrow().clone().expect("switch alive")
    }
    fn init(&self) -> MultiInitiatorSocket<u32> {
        self.initiator_socket
            .borrow()
            .clone()
            .expect("switch alive")
    }

    /// A link for an initiator to bind to.
    fn initiator_link(&self) -> TargetSocket<u32> {
        self.targ().add_link()
    }

    /// Bind the next target link to `target`, serving addresses `low..=high`, masked with
    /// `mask` on the way.
    fn bind_target(&self, target: &TargetSocket<u32>, low: u64, high: u64, mask: u64) {
        let port = self.init().bind(target);
        self.map.borrow_mut().insert(low, high, port as u32);
        self.masks.borrow_mut().push(mask);
    }

    /// Size the queues once every link is bound.
    fn start_of_simulation(&self) {
        *self.pending_reqs.borrow_mut() = vec![VecDeque::new(); self.init().size()];
        *self.pending_resps.borrow_mut() = vec![VecDeque::new(); self.targ().size()];
    }

    /// Break the switch <-> socket cycles.
    fn unbind(&self) {
        self.target_socket.borrow_mut().take();
        self.initiator_socket.borrow_mut().take();
    }

    fn with_connection<R>(&self, txn: &Txn, f: impl FnOnce(&mut Connection) -> R) -> R {
        let mut conns = self.connections.borrow_mut();
        let c = conns
            .iter_mut()
            .find(|c| Rc::ptr_eq(&c.txn, txn))
            .unwrap_or_else(|| panic!("{}: a transaction it does not route", self.name));
        f(c)
    }

    fn blocking_call(&self, txn: &Txn) -> Option<Event> {
        self.blocking_calls
            .borrow()
            .iter()
            .find(|(t, _)| Rc::ptr_eq(t, txn))
            .map(|(_, e)| e.clone())
    }

    /// Send `phase` of `txn` to target link `port`; phases the target moves on come back
    /// through the backward queue.
    fn forward(&self, txn: &Txn, phase: &mut Phase, t: &mut SimTime, port: usize) {
        let status = self
            .init()
            .get(port)
            .nb_transport_fw(txn, phase, t)
            .expect("bound");
        match status {
            SyncStatus::Accepted | SyncStatus::Updated => {
                if *phase != Phase::BeginReq {
                    assert_ne!(*phase, Phase::EndResp, "{}", self.name);
                    self.bw_peq.notify((txn.clone(), *phase), *t);
                }
            }
            SyncStatus::Completed => {
                self.with_connection(txn, |c| c.already_complete = true);
                *phase = Phase::BeginResp;
                self.bw_peq.notify((txn.clone(), Phase::BeginResp), *t);
            }
        }
    }

    /// The backward queue: END_REQ frees the target for its next request; BEGIN_RESP goes
    /// to the initiator when its response path is free.
    fn bw_peq_cb(&self, txn: &Txn, phase: Phase) {
        let (fw_id, bw_id, clear_req) =
            self.with_connection(txn, |c| (c.fw_id, c.bw_id, c.clear_req));
        let mut p = phase;
        // One delay for the whole callback, as upstream: a request started here may
        // annotate it, and the backward call below then carries that annotation.
        let mut t = SimTime::ZERO;
        let blocking = self.blocking_call(txn);
        let mut call = blocking.is_none();
        if phase == Phase::EndReq || clear_req {
            let next = {
                let mut reqs = self.pending_reqs.borrow_mut();
                let q = &mut reqs[fw_id];
                let front = q.pop_front().expect("a pending request");
                assert!(Rc::ptr_eq(&front, txn), "{}: request order", self.name);
                q.front().cloned()
            };
            if let Some(next) = next {
                let mut ph = Phase::BeginReq;
                self.forward(&next, &mut ph, &mut t, fw_id);
            }
            self.with_connection(txn, |c| c.clear_req = false);
        }
        if phase == Phase::BeginResp {
            let mut resps = self.pending_resps.borrow_mut();
            resps[bw_id].push_back(txn.clone());
            call = resps[bw_id].len() == 1;
        }
        if call {
            if blocking.is_some() {
                self.fw_peq.notify((txn.clone(), Phase::EndResp), t);
            } else {
                let status = self
                    .targ()
                    .nb_transport_bw(bw_id, txn, &mut p, &mut t)
                    .expect("bound");
                if status == SyncStatus::Completed {
                    self.fw_peq.notify((txn.clone(), Phase::EndResp), t);
                }
            }
        }
    }

    /// The forward queue: BEGIN_REQ goes to the target when it is free; END_RESP ends the
    /// transaction and starts the initiator's next response.
    fn fw_peq_cb(&self, txn: &Txn, phase: Phase) {
        let (fw_id, bw_id) = self.with_connection(txn, |c| (c.fw_id, c.bw_id));
        let mut ph = phase;
        let mut t = SimTime::ZERO;
        if phase == Phase::BeginReq {
            txn.borrow_mut().address &= self.masks.borrow()[fw_id];
            let free = {
                let mut reqs = self.pending_reqs.borrow_mut();
                reqs[fw_id].push_back(txn.clone());
                reqs[fw_id].len() == 1
            };
            if free {
                self.forward(txn, &mut ph, &mut t, fw_id);
            }
            return;
        }
        // END_RESP
        let blocking = self.blocking_call(txn);
        let already_complete = {
            let mut conns = self.connections.borrow_mut();
            let i = conns
                .iter()
                .position(|c| Rc::ptr_eq(&c.txn, txn))
                .expect("routed");
            conns.remove(i).already_complete
        };
        if !already_complete {
            let status = self
                .init()
                .get(fw_id)
                .nb_transport_fw(txn, &mut ph, &mut t)
                .expect("bound");
            assert_eq!(status, SyncStatus::Completed, "{}", self.name);
        }
        let next = {
            let mut resps = self.pending_resps.borrow_mut();
            resps[bw_id].pop_front().expect("a pending response");
            resps[bw_id].front().cloned()
        };
        if let Some(next) = next {
            self.bw_peq.notify((next, Phase::BeginResp), t);
        }
        if let Some(done) = blocking {
            done.notify_after(t);
        }
    }

    fn dump_status(&self) {
        let sc = &self.sc;
        sc.line(format!("At {} status of {} is ", sc.now(), self.name));
        sc.line(format!(
            "  Number of connected initiators: {}",
            self.targ().size()
        ));
        sc.line(format!(
            "  Number of connected targets: {}",
            self.init().size()
        ));
        sc.line("  Pending requests:");
        for (i, q) in self.pending_reqs.borrow().iter().enumerate() {
            sc.line(format!(
                "    {} pending requests for target number {i}",
                q.len()
            ));
        }
        sc.line("  Pending responses:");
        for (i, q) in self.pending_resps.borrow().iter().enumerate() {
            sc.line(format!(
                "    {} pending responses for initiator number {i}",
                q.len()
            ));
        }
        sc.line("  The address map is:");
        self.map.borrow().dump(sc);
    }
}

impl MultiForwardTransport<u32> for Switch {
    fn nb_transport_fw(
        &self,
        from: usize,
        txn: &Txn,
        phase: &mut Phase,
        t: &mut SimTime,
    ) -> SyncStatus {
        self.fw_peq.notify((txn.clone(), *phase), *t);
        match *phase {
            Phase::BeginReq => {
                let address = txn.borrow().address;
                let fw_id = self.map.borrow().decode(address).unwrap_or_else(|| {
                    panic!(
                        "{}: address {address:#x} does not match any registered address range",
                        self.name
                    )
                });
                assert!(
                    !self
                        .connections
                        .borrow()
                        .iter()
                        .any(|c| Rc::ptr_eq(&c.txn, txn)),
                    "{}: a request already in flight",
                    self.name
                );
                self.connections.borrow_mut().push(Connection {
                    txn: txn.clone(),
                    fw_id,
                    bw_id: from,
                    clear_req: true,
                    already_complete: false,
                });
                SyncStatus::Accepted
            }
            Phase::EndResp => SyncStatus::Completed,
            other => panic!("{}: {other:?} on the forward path", self.name),
        }
    }
}

impl MultiBackwardTransport<u32> for Switch {
    fn nb_transport_bw(
        &self,
        _from: usize,
        txn: &Txn,
        phase: &mut Phase,
        t: &mut SimTime,
    ) -> SyncStatus {
        assert!(
            matches!(*phase, Phase::EndReq | Phase::BeginResp),
            "{}: Illegal phase received from target",
            self.name
        );
        self.bw_peq.notify((txn.clone(), *phase), *t);
        SyncStatus::Accepted
    }
}

impl MultiBlockingTransport<u32> for Switch {
    fn b_transport<'a>(
        &'a self,
        from: usize,
        txn: &'a mut Transaction<u32>,
        t: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        Box::pin(async move {
            let shared = Rc::new(RefCell::new(txn.clone()));
            let done = Event::new(&self.sc.h, &format!("{}.btag", self.name));
            self.blocking_calls
                .borrow_mut()
                .push((shared.clone(), done.clone()));
            let mut phase = Phase::BeginReq;
            MultiForwardTransport::nb_transport_fw(self, from, &shared, &mut phase, t);
            done.wait().await;
            self.blocking_calls
                .borrow_mut()
                .retain(|(s, _)| !Rc::ptr_eq(s, &shared));
            *txn = shared.borrow().clone();
        })
    }
}

// ---------------------------------------------------------------------------------------
// The test
// ---------------------------------------------------------------------------------------

#[test]
fn multi_sockets() {
    check("tlm/multi_sockets/golden/multi_sockets.log", |sim, sc| {
        let h: SimHandle = sim.handle();
        let bus1 = Switch::new(sc, "bus1");
        let bus2 = Switch::new(sc, "bus2");

        // Initiators, each with the base address of the target it talks to.
        let at_i1 = AtInitiator::new(sc, "AT_I1", 0x1000_0000, false);
        let at_i1_socket = InitiatorSocket::new_nb("AT_I1.socket", at_i1.clone());
        h.process("AT_I1.run").thread(at_i1.clone().run());
        let i = at_i1.clone();
        h.process("AT_I1.endResponse")
            .sensitive(&at_i1.end_response)
            .dont_initialize()
            .method(move || i.on_end_response());
        let lt_sockets: Vec<InitiatorSocket<u32>> = [
            ("LT_I1", 0x2000_0000),
            ("LT_I2", 0x3000_0000),
            ("LT_I3", 0x6000_0000),
        ]
        .into_iter()
        .map(|(n, base)| {
            let socket = InitiatorSocket::new(&format!("{n}.socket"));
            let run = lt_initiator(sc.clone(), n.to_string(), base, socket.clone());
            h.process(&format!("{n}.run")).thread(run);
            socket
        })
        .collect();
        let at_i2 = AtInitiator::new(sc, "AT_I2", 0x5000_0000, true);
        let at_i2_socket = InitiatorSocket::new_nb("AT_I2.socket", at_i2.clone());
        h.process("AT_I2.run").thread(at_i2.clone().run());
        let lt_i4_socket = InitiatorSocket::new("LT_I4.socket");
        h.process("LT_I4.run").thread(decoupled_initiator(
            sc.clone(),
            "LT_I4".to_string(),
            0x4000_0000,
            lt_i4_socket.clone(),
        ));

        // Targets.
        let at_t1 = AtTarget::new(sc, "AT_T1", false);
        let at_t2 = AtTarget::new(sc, "AT_T2", true);
        let at_t3 = ExplicitAtTarget::new(sc, "AT_T3");
        h.process("AT_T3.beginResponse")
            .thread(at_t3.clone().begin_response());
        let lt_t1 = LtTarget::socket(sc, "LT_T1");
        let lt_t2 = LtTarget::socket(sc, "LT_T2");
        let lt_t3 = Nb2bAdapter::target_socket(
            &h,
            "LT_T3.socket",
            Rc::new(ExplicitLtTarget {
                sc: sc.clone(),
                name: "LT_T3".to_string(),
                mem: Memory::new(),
            }),
        );

        // Bindings.
        at_i1_socket.bind(&bus1.initiator_link());
        for socket in &lt_sockets {
            socket.bind(&bus1.initiator_link());
        }
        at_i2_socket.bind(&bus2.initiator_link());
        lt_i4_socket.bind(&bus2.initiator_link());
        *at_i1.socket.borrow_mut() = Some(at_i1_socket);
        *at_i2.socket.borrow_mut() = Some(at_i2_socket);
        const MASK: u64 = 0xfff_ffff;
        bus1.bind_target(&at_t1.socket(), 0x1000_0000, 0x1000_ffff, MASK);
        bus1.bind_target(&lt_t1, 0x2000_0000, 0x2000_ffff, MASK);
        bus1.bind_target(&bus2.initiator_link(), 0x3000_0000, 0x6000_ffff, u64::MAX);
        bus2.bind_target(&at_t2.socket(), 0x5000_0000, 0x5000_ffff, MASK);
        bus2.bind_target(&lt_t2, 0x3000_0000, 0x3000_ffff, MASK);
        bus2.bind_target(
            &at_t3.socket.borrow().clone().expect("created"),
            0x6000_0000,
            0x6000_ffff,
            MASK,
        );
        bus2.bind_target(&lt_t3, 0x4000_0000, 0x4000_ffff, MASK);

        bus1.start_of_simulation();
        bus2.start_of_simulation();
        sc.start(sim);
        bus1.dump_status();
        bus2.dump_status();

        for sw in [&bus1, &bus2] {
            assert!(
                sw.connections.borrow().is_empty(),
                "{}: routes left",
                sw.name
            );
            sw.unbind();
        }
        at_i1.socket.borrow_mut().take();
        at_i2.socket.borrow_mut().take();
        at_t1.socket.borrow_mut().take();
        at_t2.socket.borrow_mut().take();
        at_t3.socket.borrow_mut().take();
    });
}
