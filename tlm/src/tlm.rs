//! TLM-2.0-style transport: transactions, sockets, blocking transport with delay annotation,
//! the quantum keeper (temporal decoupling), non-blocking transport with the four
//! base-protocol phases, and a payload event queue.
//!
//! Loosely timed (LT): an initiator calls [`InitiatorSocket::b_transport`]; the target adds
//! its latency to `delay` (and may also `wait`). The initiator either waits for `delay` after
//! each call, or keeps running ahead with a [`QuantumKeeper`] and synchronises once per
//! quantum (temporal decoupling).
//!
//! Approximately timed (AT): transactions travel as [`SharedTxn`] through
//! [`InitiatorSocket::nb_transport_fw`] / [`TargetSocket::nb_transport_bw`] with a [`Phase`];
//! each side usually defers work to its own process through a [`PayloadEventQueue`], or has
//! a [`PeqWithCallback`] call it back when each phase is due.
//!
//! ```
//! use std::rc::Rc;
//! use tlm::tlm::{BlockingTransport, InitiatorSocket, Transaction, TargetSocket, TransportFuture};
//! use tlm::{SimTime, Simulation};
//!
//! struct Memory;
//! impl BlockingTransport<u32> for Memory {
//!     fn b_transport<'a>(&'a self, txn: &'a mut Transaction<u32>, delay: &'a mut SimTime)
//!         -> TransportFuture<'a> {
//!         Box::pin(async move {
//!             txn.payload += 1;
//!             *delay += SimTime::from_ns(10);
//!             txn.set_ok();
//!         })
//!     }
//! }
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let target = TargetSocket::new("top.mem.socket", Rc::new(Memory));
//! let socket = InitiatorSocket::<u32>::new("top.cpu.socket");
//! socket.bind(&target);
//! sim.spawn("top.cpu", async move {
//!     let mut txn = Transaction::write(0x40, 41);
//!     let mut delay = SimTime::ZERO;
//!     socket.b_transport(&mut txn, &mut delay).await.unwrap();
//!     h.wait(delay).await;
//!     assert_eq!((txn.payload, h.now()), (42, SimTime::from_ns(10)));
//! });
//! sim.run().unwrap();
//! ```

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::fmt;
use std::future::Future;
use std::pin::Pin;
use std::rc::Rc;

use crate::event::Event;
use crate::kernel::SimHandle;
use crate::time::SimTime;

mod multi_socket;
mod nb2b_adapter;
mod peq_with_callback;

pub use multi_socket::{
    MultiBackwardTransport, MultiBlockingTransport, MultiForwardTransport, MultiInitiatorSocket,
    MultiTargetSocket,
};
pub use nb2b_adapter::Nb2bAdapter;
pub use peq_with_callback::PeqWithCallback;

/// What a transaction asks for (TLM-2.0 `tlm_command`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Command {
    /// Read from the target.
    Read,
    /// Write to the target.
    Write,
    /// Neither (a message carried by the payload).
    Ignore,
}

/// Outcome of a transaction (TLM-2.0 `tlm_response_status`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Response {
    /// Not yet answered.
    Incomplete,
    /// Done.
    Ok,
    /// The address is not served by the target.
    AddressError,
    /// The command is not supported.
    CommandError,
    /// Any other failure.
    GenericError,
}

/// A transaction, generic over its payload (TLM-2.0 generic payload, with `P` for the data).
#[derive(Clone, Debug, PartialEq)]
pub struct Transaction<P> {
    /// Identifier chosen by the initiator (for traces).
    pub id: u64,
    /// Command.
    pub command: Command,
    /// Target address.
    pub address: u64,
    /// Data.
    pub payload: P,
    /// Response status, set by the target.
    pub response: Response,
}

impl<P> Transaction<P> {
    /// A transaction with the given command, address and payload; response `Incomplete`.
    pub fn new(command: Command, address: u64, payload: P) -> Transaction<P> {
        Transaction {
            id: 0,
            command,
            address,
            payload,
            response: Response::Incomplete,
        }
    }
    /// A read of `address`; the target fills `payload`.
    pub fn read(address: u64, payload: P) -> Transaction<P> {
        Transaction::new(Command::Read, address, payload)
    }
    /// A write of `payload` to `address`.
    pub fn write(address: u64, payload: P) -> Transaction<P> {
        Transaction::new(Command::Write, address, payload)
    }
    /// Set the id (builder style).
    pub fn with_id(mut self, id: u64) -> Transaction<P> {
        self.id = id;
        self
    }
    /// Mark as successfully completed.
    pub fn set_ok(&mut self) {
        self.response = Response::Ok;
    }
    /// Whether the response is `Ok`.
    pub fn is_ok(&self) -> bool {
        self.response == Response::Ok
    }
}

/// A transaction shared between initiator and target across the phases of `nb_transport`.
pub type SharedTxn<P> = Rc<RefCell<Transaction<P>>>;

/// Base-protocol phases of `nb_transport`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Initiator -> target: request starts.
    BeginReq,
    /// Target -> initiator: request accepted (the initiator may send the next request).
    EndReq,
    /// Target -> initiator: response starts.
    BeginResp,
    /// Initiator -> target: response accepted.
    EndResp,
}

/// Return value of `nb_transport` (TLM-2.0 `tlm_sync_enum`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SyncStatus {
    /// The callee took the phase; it will answer later on the other path.
    Accepted,
    /// The callee moved the phase (and possibly the delay) on: read them back.
    Updated,
    /// The transaction is complete.
    Completed,
}

/// The future returned by [`BlockingTransport::b_transport`].
pub type TransportFuture<'a> = Pin<Box<dyn Future<Output = ()> + 'a>>;

/// A target's blocking transport (LT). Add the target's latency to `delay`; the target may
/// also await kernel futures.
pub trait BlockingTransport<P> {
    /// Serve `txn`, annotating `delay`.
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<P>,
        delay: &'a mut SimTime,
    ) -> TransportFuture<'a>;
    /// Serve `txn` at once if this target can, without suspending the caller: `true` when
    /// it did (then [`BlockingTransport::b_transport`] is not called), `false` (the default)
    /// when the call must go through `b_transport`. A target that never waits (a memory, a
    /// link that only annotates the delay) implements it so that
    /// [`InitiatorSocket::b_transport`] serves its calls without allocating the boxed
    /// future; its `b_transport` should do the same as this.
    fn b_transport_now(&self, _txn: &mut Transaction<P>, _delay: &mut SimTime) -> bool {
        false
    }
}

/// A target's forward non-blocking path (AT).
pub trait ForwardTransport<P> {
    /// Receive `phase` of `txn` with annotated `delay`.
    fn nb_transport_fw(
        &self,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus;
}

/// An initiator's backward non-blocking path (AT).
pub trait BackwardTransport<P> {
    /// Receive `phase` of `txn` with annotated `delay`.
    fn nb_transport_bw(
        &self,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus;
}

/// Why a socket call failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SocketError {
    /// The socket is not bound (or the peer has no interface of that kind).
    Unbound {
        /// The socket's hierarchical name.
        socket: String,
        /// The missing interface.
        interface: &'static str,
    },
}

impl fmt::Display for SocketError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SocketError::Unbound { socket, interface } => {
                write!(f, "socket {socket} has no bound {interface}")
            }
        }
    }
}

impl std::error::Error for SocketError {}

struct TargetInner<P> {
    name: String,
    blocking: Option<Rc<dyn BlockingTransport<P>>>,
    forward: Option<Rc<dyn ForwardTransport<P>>>,
    backward: RefCell<Option<Rc<dyn BackwardTransport<P>>>>,
}

/// A target socket: exposes a target's transport interfaces to one initiator socket.
/// Clones refer to the same socket.
pub struct TargetSocket<P> {
    inner: Rc<TargetInner<P>>,
}

impl<P> Clone for TargetSocket<P> {
    fn clone(&self) -> Self {
        TargetSocket {
            inner: self.inner.clone(),
        }
    }
}

impl<P: 'static> TargetSocket<P> {
    /// A socket for a blocking (LT) target.
    pub fn new(name: &str, target: Rc<dyn BlockingTransport<P>>) -> TargetSocket<P> {
        Self::with_interfaces(name, Some(target), None)
    }
    /// A socket for a non-blocking (AT) target.
    pub fn new_nb(name: &str, target: Rc<dyn ForwardTransport<P>>) -> TargetSocket<P> {
        Self::with_interfaces(name, None, Some(target))
    }
    /// A socket with either or both interfaces.
    pub fn with_interfaces(
        name: &str,
        blocking: Option<Rc<dyn BlockingTransport<P>>>,
        forward: Option<Rc<dyn ForwardTransport<P>>>,
    ) -> TargetSocket<P> {
        TargetSocket {
            inner: Rc::new(TargetInner {
                name: name.to_string(),
                blocking,
                forward,
                backward: RefCell::new(None),
            }),
        }
    }
    /// The socket's hierarchical name.
    pub fn name(&self) -> &str {
        &self.inner.name
    }
    /// Send `phase` of `txn` back to the bound initiator.
    pub fn nb_transport_bw(
        &self,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> Result<SyncStatus, SocketError> {
        let bw = self.inner.backward.borrow().clone();
        match bw {
            Some(bw) => Ok(bw.nb_transport_bw(txn, phase, delay)),
            None => Err(SocketError::Unbound {
                socket: self.inner.name.clone(),
                interface: "nb_transport_bw",
            }),
        }
    }
}

/// An initiator socket: calls the interfaces of the bound target socket.
/// Clones refer to the same socket.
pub struct InitiatorSocket<P> {
    name: Rc<str>,
    target: Rc<RefCell<Option<TargetSocket<P>>>>,
    backward: Rc<RefCell<Option<Rc<dyn BackwardTransport<P>>>>>,
}

impl<P> Clone for InitiatorSocket<P> {
    fn clone(&self) -> Self {
        InitiatorSocket {
            name: self.name.clone(),
            target: self.target.clone(),
            backward: self.backward.clone(),
        }
    }
}

impl<P: 'static> InitiatorSocket<P> {
    /// An unbound socket.
    pub fn new(name: &str) -> InitiatorSocket<P> {
        InitiatorSocket {
            name: Rc::from(name),
            target: Rc::new(RefCell::new(None)),
            backward: Rc::new(RefCell::new(None)),
        }
    }
    /// An unbound socket whose initiator serves the backward path (AT).
    pub fn new_nb(name: &str, initiator: Rc<dyn BackwardTransport<P>>) -> InitiatorSocket<P> {
        let s = Self::new(name);
        *s.backward.borrow_mut() = Some(initiator);
        s
    }
    /// The socket's hierarchical name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Bind to a target socket (replaces an earlier binding).
    pub fn bind(&self, target: &TargetSocket<P>) {
        *target.inner.backward.borrow_mut() = self.backward.borrow().clone();
        *self.target.borrow_mut() = Some(target.clone());
    }
    fn unbound(&self, interface: &'static str) -> SocketError {
        SocketError::Unbound {
            socket: self.name.to_string(),
            interface,
        }
    }
    /// Blocking transport through the bound target; the target adds its latency to `delay`
    /// (at once if the target serves it [`BlockingTransport::b_transport_now`]).
    pub async fn b_transport(
        &self,
        txn: &mut Transaction<P>,
        delay: &mut SimTime,
    ) -> Result<(), SocketError> {
        let target = self
            .target
            .borrow()
            .as_ref()
            .and_then(|t| t.inner.blocking.clone());
        match target {
            Some(t) => {
                if !t.b_transport_now(txn, delay) {
                    t.b_transport(txn, delay).await;
                }
                Ok(())
            }
            None => Err(self.unbound("b_transport")),
        }
    }
    /// Send `phase` of `txn` forward to the bound target.
    pub fn nb_transport_fw(
        &self,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> Result<SyncStatus, SocketError> {
        let fw = self
            .target
            .borrow()
            .as_ref()
            .and_then(|t| t.inner.forward.clone());
        match fw {
            Some(fw) => Ok(fw.nb_transport_fw(txn, phase, delay)),
            None => Err(self.unbound("nb_transport_fw")),
        }
    }
}

/// Temporal decoupling (TLM-2.0 `tlm_quantumkeeper`): an initiator accumulates a local time
/// offset ahead of the kernel and synchronises (waits) only when it exceeds the quantum.
///
/// ```
/// use tlm::tlm::QuantumKeeper;
/// use tlm::{SimTime, Simulation};
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// sim.spawn("top.cpu", async move {
///     let mut qk = QuantumKeeper::new(&h, SimTime::from_ns(100));
///     for _ in 0..25 {
///         qk.inc(SimTime::from_ns(10));
///         if qk.need_sync() {
///             qk.sync().await;
///         }
///     }
///     qk.sync().await;
///     assert_eq!(h.now(), SimTime::from_ns(250));
/// });
/// assert_eq!(sim.run().unwrap().activations, 4); // start + 2 quantum syncs + final sync
/// ```
pub struct QuantumKeeper {
    h: SimHandle,
    quantum: SimTime,
    local: SimTime,
    next_sync: SimTime,
}

impl QuantumKeeper {
    /// A keeper with the given global quantum; the first quantum boundary is the next
    /// multiple of `quantum` after now.
    pub fn new(h: &SimHandle, quantum: SimTime) -> QuantumKeeper {
        let mut qk = QuantumKeeper {
            h: h.clone(),
            quantum,
            local: SimTime::ZERO,
            next_sync: SimTime::ZERO,
        };
        qk.reset();
        qk
    }
    /// The quantum.
    pub fn quantum(&self) -> SimTime {
        self.quantum
    }
    /// Advance the local time offset.
    pub fn inc(&mut self, dt: SimTime) {
        self.local += dt;
    }
    /// Set the local time offset.
    pub fn set(&mut self, offset: SimTime) {
        self.local = offset;
    }
    /// The local time offset (ahead of the kernel).
    pub fn local_time(&self) -> SimTime {
        self.local
    }
    /// Kernel time plus the local offset.
    pub fn current_time(&self) -> SimTime {
        self.h.now() + self.local
    }
    /// Whether the local time has reached the next quantum boundary.
    pub fn need_sync(&self) -> bool {
        self.current_time() >= self.next_sync
    }
    /// Wait for the local offset, then reset it.
    pub async fn sync(&mut self) {
        let dt = self.local;
        self.h.wait(dt).await;
        self.reset();
    }
    /// Zero the local offset and compute the next quantum boundary.
    pub fn reset(&mut self) {
        self.local = SimTime::ZERO;
        let now = self.h.now().as_ps();
        let q = self.quantum.as_ps();
        self.next_sync = match now.checked_div(q) {
            None => self.h.now(),
            Some(n) => SimTime::from_ps((n + 1).saturating_mul(q)),
        };
    }
}

/// A payload event queue (TLM-2.0 `peq_with_get`): items notified with a delay come out of
/// [`get`](Self::get) at their time, in time order, ties in notification order.
pub struct PayloadEventQueue<T> {
    h: SimHandle,
    items: RefCell<BTreeMap<(SimTime, u64), T>>,
    seq: Cell<u64>,
    event: Event,
}

impl<T: 'static> PayloadEventQueue<T> {
    /// An empty queue.
    pub fn new(h: &SimHandle, name: &str) -> PayloadEventQueue<T> {
        PayloadEventQueue {
            h: h.clone(),
            items: RefCell::new(BTreeMap::new()),
            seq: Cell::new(0),
            event: Event::new(h, name),
        }
    }
    /// Deliver `item` after `delay`.
    pub fn notify(&self, item: T, delay: SimTime) {
        let t = self.h.now() + delay;
        let seq = self.seq.get();
        self.seq.set(seq + 1);
        self.items.borrow_mut().insert((t, seq), item);
        self.event.notify_after(delay);
    }
    /// Number of queued items.
    pub fn len(&self) -> usize {
        self.items.borrow().len()
    }
    /// Whether no item is queued.
    pub fn is_empty(&self) -> bool {
        self.items.borrow().is_empty()
    }
    /// The next item whose time has come, if any (non-blocking).
    pub fn try_get(&self) -> Option<T> {
        let mut items = self.items.borrow_mut();
        let first = items.first_entry()?;
        if first.key().0 > self.h.now() {
            return None;
        }
        Some(first.remove())
    }
    /// Wait for the next item.
    pub async fn get(&self) -> T {
        loop {
            if let Some(v) = self.try_get() {
                return v;
            }
            let next = self.items.borrow().keys().next().map(|k| k.0);
            if let Some(t) = next {
                self.event.notify_after(t - self.h.now());
            }
            self.event.wait().await;
        }
    }
}
