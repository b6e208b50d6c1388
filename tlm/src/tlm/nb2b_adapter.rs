//! The nb-to-b adapter (the adapter of TLM-2.0's `simple_target_socket` for a target that
//! registers only `b_transport`): a target socket that serves the non-blocking base
//! protocol for a blocking target.
//!
//! `BEGIN_REQ` through `nb_transport_fw` with delay `d` is accepted; after `d` a worker
//! thread calls the target's `b_transport`, waits out the annotated delay, waits until no
//! earlier response is in progress, then sends `BEGIN_RESP` on the backward path (no
//! `END_REQ`: the response ends the request). Unless the initiator completes the response
//! at once (`TLM_COMPLETED`, or `TLM_UPDATED` with `END_RESP`), it is in progress until the
//! initiator's `END_RESP` (answered `TLM_COMPLETED`). Each transaction in flight has its own
//! worker, so blocking calls of different transactions overlap; idle workers are reused.
//! The target works on a copy of the transaction, written back when `b_transport` returns.
//! `b_transport` through the socket calls the target directly.
//!
//! ```
//! use std::{cell::RefCell, rc::Rc};
//! use tlm::tlm::{
//!     BackwardTransport, BlockingTransport, InitiatorSocket, Nb2bAdapter, Phase, SharedTxn,
//!     SyncStatus, Transaction, TransportFuture,
//! };
//! use tlm::{SimHandle, SimTime, Simulation};
//!
//! struct Memory;
//! impl BlockingTransport<u32> for Memory {
//!     fn b_transport<'a>(&'a self, txn: &'a mut Transaction<u32>, delay: &'a mut SimTime)
//!         -> TransportFuture<'a> {
//!         Box::pin(async move {
//!             txn.payload = 7;
//!             *delay += SimTime::from_ns(10);
//!             txn.set_ok();
//!         })
//!     }
//! }
//! /// Records each backward call and completes the response at once.
//! struct Cpu(SimHandle, RefCell<Vec<(Phase, SimTime, u32)>>);
//! impl BackwardTransport<u32> for Cpu {
//!     fn nb_transport_bw(&self, txn: &SharedTxn<u32>, phase: &mut Phase, _: &mut SimTime)
//!         -> SyncStatus {
//!         self.1.borrow_mut().push((*phase, self.0.now(), txn.borrow().payload));
//!         *phase = Phase::EndResp;
//!         SyncStatus::Updated
//!     }
//! }
//!
//! let mut sim = Simulation::new();
//! let h = sim.handle();
//! let target = Nb2bAdapter::target_socket(&h, "top.mem.socket", Rc::new(Memory));
//! let cpu = Rc::new(Cpu(h.clone(), RefCell::default()));
//! let socket = InitiatorSocket::new_nb("top.cpu.socket", cpu.clone());
//! socket.bind(&target);
//! let txn = Rc::new(RefCell::new(Transaction::read(0x40, 0)));
//! let (mut phase, mut delay) = (Phase::BeginReq, SimTime::from_ns(5));
//! let status = socket.nb_transport_fw(&txn, &mut phase, &mut delay).unwrap();
//! assert_eq!(status, SyncStatus::Accepted);
//! sim.run().unwrap();
//! // b_transport at 5 ns, its 10 ns waited out, then the response.
//! assert_eq!(*cpu.1.borrow(), [(Phase::BeginResp, SimTime::from_ns(15), 7)]);
//! ```

use std::cell::{Cell, RefCell};
use std::rc::{Rc, Weak};

use super::{
    BlockingTransport, ForwardTransport, Phase, SharedTxn, SyncStatus, TargetInner, TargetSocket,
};
use crate::event::Event;
use crate::kernel::SimHandle;
use crate::time::SimTime;

/// What the adapter's workers share.
struct Shared<P> {
    h: SimHandle,
    name: String,
    target: Rc<dyn BlockingTransport<P>>,
    /// The socket, for the backward path.
    socket: Weak<TargetInner<P>>,
    response_in_progress: Cell<bool>,
    end_response: Event,
}

/// One worker thread: triggered by `start`, serves `txn`, idle while `txn` is `None`.
struct Worker<P> {
    start: Event,
    txn: RefCell<Option<SharedTxn<P>>>,
}

/// The forward path of a target socket made by [`Nb2bAdapter::target_socket`].
pub struct Nb2bAdapter<P> {
    shared: Rc<Shared<P>>,
    workers: RefCell<Vec<Rc<Worker<P>>>>,
}

impl<P: Clone + 'static> Nb2bAdapter<P> {
    /// A target socket named `name` for blocking `target`: `b_transport` calls it directly,
    /// `nb_transport_fw` goes through the adapter (see the module docs).
    pub fn target_socket(
        h: &SimHandle,
        name: &str,
        target: Rc<dyn BlockingTransport<P>>,
    ) -> TargetSocket<P> {
        let inner = Rc::new_cyclic(|socket: &Weak<TargetInner<P>>| {
            let adapter = Nb2bAdapter {
                shared: Rc::new(Shared {
                    h: h.clone(),
                    name: name.to_string(),
                    target: target.clone(),
                    socket: socket.clone(),
                    response_in_progress: Cell::new(false),
                    end_response: Event::new(h, &format!("{name}.end_response")),
                }),
                workers: RefCell::new(Vec::new()),
            };
            TargetInner {
                name: name.to_string(),
                blocking: Some(target),
                forward: Some(Rc::new(adapter) as Rc<dyn ForwardTransport<P>>),
                backward: RefCell::new(None),
            }
        });
        TargetSocket { inner }
    }

    /// An idle worker, or a new one.
    fn idle_worker(&self) -> Rc<Worker<P>> {
        if let Some(w) = self
            .workers
            .borrow()
            .iter()
            .find(|w| w.txn.borrow().is_none())
        {
            return w.clone();
        }
        let s = &self.shared;
        let name = format!("{}.nb2b_thread_{}", s.name, self.workers.borrow().len());
        let w = Rc::new(Worker {
            start: Event::new(&s.h, &format!("{name}.start")),
            txn: RefCell::new(None),
        });
        let (shared, worker) = (s.clone(), w.clone());
        s.h.process(&name)
            .sensitive(&w.start)
            .dont_initialize()
            .daemon()
            .thread(async move {
                loop {
                    serve(&shared, &worker).await;
                    shared.h.wait_sensitive().await;
                }
            });
        self.workers.borrow_mut().push(w.clone());
        w
    }
}

/// One transaction of a worker: the blocking call, then the response.
async fn serve<P: Clone + 'static>(s: &Shared<P>, w: &Worker<P>) {
    let txn = w
        .txn
        .borrow()
        .clone()
        .expect("nb2b worker started without a transaction");
    let mut local = txn.borrow().clone();
    let mut delay = SimTime::ZERO;
    s.target.b_transport(&mut local, &mut delay).await;
    *txn.borrow_mut() = local;
    s.h.wait(delay).await;
    while s.response_in_progress.get() {
        s.end_response.wait().await;
    }
    let (mut phase, mut delay) = (Phase::BeginResp, SimTime::ZERO);
    let socket = TargetSocket {
        inner: s
            .socket
            .upgrade()
            .expect("nb2b adapter outlived its socket"),
    };
    let status = socket
        .nb_transport_bw(&txn, &mut phase, &mut delay)
        .unwrap_or_else(|e| panic!("nb2b adapter: {e}"));
    let done = status == SyncStatus::Completed
        || (status == SyncStatus::Updated && phase == Phase::EndResp);
    if !done {
        s.response_in_progress.set(true);
    }
    *w.txn.borrow_mut() = None;
}

impl<P: Clone + 'static> ForwardTransport<P> for Nb2bAdapter<P> {
    fn nb_transport_fw(
        &self,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        match phase {
            Phase::BeginReq => {
                let w = self.idle_worker();
                *w.txn.borrow_mut() = Some(txn.clone());
                w.start.notify_after(*delay);
                SyncStatus::Accepted
            }
            Phase::EndResp => {
                self.shared.response_in_progress.set(false);
                self.shared.end_response.notify_after(*delay);
                SyncStatus::Completed
            }
            Phase::EndReq | Phase::BeginResp => panic!(
                "nb2b adapter of {}: phase {phase:?} on the forward path",
                self.shared.name
            ),
        }
    }
}
