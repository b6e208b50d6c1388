//! Multi-passthrough sockets (TLM-2.0 `multi_passthrough_initiator_socket` and
//! `multi_passthrough_target_socket`): one socket bound to many peers, whose owner is told
//! the index of the link each call comes through. Interconnects (buses, routers) are built
//! from them.
//!
//! A [`MultiTargetSocket`] hands out one [`TargetSocket`] per bound initiator
//! ([`MultiTargetSocket::add_link`]); calls through link `i` reach the owner's
//! [`MultiBlockingTransport`] / [`MultiForwardTransport`] with index `i`, and
//! [`MultiTargetSocket::nb_transport_bw`] answers through link `i`. A
//! [`MultiInitiatorSocket`] binds to many target sockets ([`MultiInitiatorSocket::bind`]);
//! its owner calls through link `i` ([`MultiInitiatorSocket::get`]) and receives the
//! backward path of link `i` with index `i` ([`MultiBackwardTransport`]). Binding a multi
//! initiator socket to a multi target socket is `init.bind(&target.add_link())`.
//!
//! ```
//! use std::rc::Rc;
//! use tlm::tlm::{
//!     BlockingTransport, InitiatorSocket, MultiBlockingTransport, MultiInitiatorSocket,
//!     MultiTargetSocket, TargetSocket, Transaction, TransportFuture,
//! };
//! use tlm::{SimTime, Simulation};
//!
//! /// Memory `k` adds `k` to what it is given.
//! struct Memory(u32);
//! impl BlockingTransport<u32> for Memory {
//!     fn b_transport<'a>(&'a self, txn: &'a mut Transaction<u32>, delay: &'a mut SimTime)
//!         -> TransportFuture<'a> {
//!         Box::pin(async move {
//!             txn.payload += self.0;
//!             *delay += SimTime::from_ns(10);
//!             txn.set_ok();
//!         })
//!     }
//! }
//! /// A router: the top address bit selects the target; it tags the payload with the
//! /// index of the initiator it came from.
//! struct Router(MultiInitiatorSocket<u32>);
//! impl MultiBlockingTransport<u32> for Router {
//!     fn b_transport<'a>(&'a self, from: usize, txn: &'a mut Transaction<u32>,
//!         delay: &'a mut SimTime) -> TransportFuture<'a> {
//!         Box::pin(async move {
//!             txn.payload += 100 * from as u32;
//!             let to = (txn.address >> 31) as usize;
//!             self.0.get(to).b_transport(txn, delay).await.unwrap();
//!         })
//!     }
//! }
//!
//! let mut sim = Simulation::new();
//! let router = Rc::new(Router(MultiInitiatorSocket::new("top.router.init")));
//! let targ = MultiTargetSocket::new("top.router.targ", router.clone());
//! for k in [1, 2] {
//!     router.0.bind(&TargetSocket::new(&format!("top.mem{k}.socket"), Rc::new(Memory(k))));
//! }
//! let cpus: Vec<InitiatorSocket<u32>> = (0..2)
//!     .map(|i| InitiatorSocket::new(&format!("top.cpu{i}.socket")))
//!     .collect();
//! for cpu in &cpus {
//!     cpu.bind(&targ.add_link());
//! }
//! assert_eq!((targ.size(), router.0.size()), (2, 2));
//! let cpu1 = cpus[1].clone();
//! sim.spawn("top.cpu1", async move {
//!     let mut txn = Transaction::write(0x8000_0000, 0);
//!     let mut delay = SimTime::ZERO;
//!     cpu1.b_transport(&mut txn, &mut delay).await.unwrap();
//!     assert_eq!((txn.payload, delay), (102, SimTime::from_ns(10)));
//! });
//! sim.run().unwrap();
//! ```

use std::cell::RefCell;
use std::rc::Rc;

use super::{
    BackwardTransport, BlockingTransport, ForwardTransport, InitiatorSocket, Phase, SharedTxn,
    SocketError, SyncStatus, TargetSocket, Transaction, TransportFuture,
};
use crate::time::SimTime;

/// The blocking transport of a multi target socket's owner: `from` is the index of the
/// link the call came through.
pub trait MultiBlockingTransport<P> {
    /// Serve `txn` arriving through link `from`, annotating `delay`.
    fn b_transport<'a>(
        &'a self,
        from: usize,
        txn: &'a mut Transaction<P>,
        delay: &'a mut SimTime,
    ) -> TransportFuture<'a>;
}

/// The forward non-blocking path of a multi target socket's owner.
pub trait MultiForwardTransport<P> {
    /// Receive `phase` of `txn` through link `from` with annotated `delay`.
    fn nb_transport_fw(
        &self,
        from: usize,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus;
}

/// The backward non-blocking path of a multi initiator socket's owner.
pub trait MultiBackwardTransport<P> {
    /// Receive `phase` of `txn` through link `from` with annotated `delay`.
    fn nb_transport_bw(
        &self,
        from: usize,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus;
}

/// Link `index` of a multi socket: forwards a call to the owner with the index.
struct Link<T: ?Sized> {
    index: usize,
    owner: Rc<T>,
}

impl<P> BlockingTransport<P> for Link<dyn MultiBlockingTransport<P>> {
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<P>,
        delay: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        self.owner.b_transport(self.index, txn, delay)
    }
}

impl<P> ForwardTransport<P> for Link<dyn MultiForwardTransport<P>> {
    fn nb_transport_fw(
        &self,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        self.owner.nb_transport_fw(self.index, txn, phase, delay)
    }
}

impl<P> BackwardTransport<P> for Link<dyn MultiBackwardTransport<P>> {
    fn nb_transport_bw(
        &self,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        self.owner.nb_transport_bw(self.index, txn, phase, delay)
    }
}

struct MultiTargetInner<P> {
    name: String,
    blocking: Option<Rc<dyn MultiBlockingTransport<P>>>,
    forward: Option<Rc<dyn MultiForwardTransport<P>>>,
    links: RefCell<Vec<TargetSocket<P>>>,
}

/// A target socket many initiator sockets bind to, each through its own link
/// ([`add_link`](Self::add_link)). Clones refer to the same socket.
pub struct MultiTargetSocket<P> {
    inner: Rc<MultiTargetInner<P>>,
}

impl<P> Clone for MultiTargetSocket<P> {
    fn clone(&self) -> Self {
        MultiTargetSocket {
            inner: self.inner.clone(),
        }
    }
}

impl<P: 'static> MultiTargetSocket<P> {
    /// A socket for a blocking (LT) owner.
    pub fn new(name: &str, owner: Rc<dyn MultiBlockingTransport<P>>) -> MultiTargetSocket<P> {
        Self::with_interfaces(name, Some(owner), None)
    }
    /// A socket for a non-blocking (AT) owner.
    pub fn new_nb(name: &str, owner: Rc<dyn MultiForwardTransport<P>>) -> MultiTargetSocket<P> {
        Self::with_interfaces(name, None, Some(owner))
    }
    /// A socket with either or both interfaces.
    pub fn with_interfaces(
        name: &str,
        blocking: Option<Rc<dyn MultiBlockingTransport<P>>>,
        forward: Option<Rc<dyn MultiForwardTransport<P>>>,
    ) -> MultiTargetSocket<P> {
        MultiTargetSocket {
            inner: Rc::new(MultiTargetInner {
                name: name.to_string(),
                blocking,
                forward,
                links: RefCell::new(Vec::new()),
            }),
        }
    }
    /// The socket's hierarchical name.
    pub fn name(&self) -> &str {
        &self.inner.name
    }
    /// A new link, for one initiator socket to bind to: calls through it reach the owner
    /// with the link's index (the number of links before it). Its name is the socket's
    /// with the index appended (`bus.target_socket[2]`).
    pub fn add_link(&self) -> TargetSocket<P> {
        let index = self.size();
        let blocking = self
            .inner
            .blocking
            .clone()
            .map(|owner| Rc::new(Link { index, owner }) as Rc<dyn BlockingTransport<P>>);
        let forward = self
            .inner
            .forward
            .clone()
            .map(|owner| Rc::new(Link { index, owner }) as Rc<dyn ForwardTransport<P>>);
        let link = TargetSocket::with_interfaces(
            &format!("{}[{index}]", self.inner.name),
            blocking,
            forward,
        );
        self.inner.links.borrow_mut().push(link.clone());
        link
    }
    /// Number of links (bound initiators).
    pub fn size(&self) -> usize {
        self.inner.links.borrow().len()
    }
    /// Link `index`.
    ///
    /// # Panics
    /// If there is no such link.
    pub fn get(&self, index: usize) -> TargetSocket<P> {
        self.inner.links.borrow()[index].clone()
    }
    /// Send `phase` of `txn` back through link `index` to the initiator bound there.
    pub fn nb_transport_bw(
        &self,
        index: usize,
        txn: &SharedTxn<P>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> Result<SyncStatus, SocketError> {
        let link = self.inner.links.borrow().get(index).cloned();
        match link {
            Some(link) => link.nb_transport_bw(txn, phase, delay),
            None => Err(SocketError::Unbound {
                socket: format!("{}[{index}]", self.inner.name),
                interface: "nb_transport_bw",
            }),
        }
    }
}

struct MultiInitiatorInner<P> {
    name: String,
    backward: Option<Rc<dyn MultiBackwardTransport<P>>>,
    links: RefCell<Vec<InitiatorSocket<P>>>,
}

/// An initiator socket bound to many target sockets, one link each
/// ([`bind`](Self::bind)). Clones refer to the same socket.
pub struct MultiInitiatorSocket<P> {
    inner: Rc<MultiInitiatorInner<P>>,
}

impl<P> Clone for MultiInitiatorSocket<P> {
    fn clone(&self) -> Self {
        MultiInitiatorSocket {
            inner: self.inner.clone(),
        }
    }
}

impl<P: 'static> MultiInitiatorSocket<P> {
    /// An unbound socket (blocking transport only).
    pub fn new(name: &str) -> MultiInitiatorSocket<P> {
        Self::with_backward(name, None)
    }
    /// An unbound socket whose owner serves the backward path (AT).
    pub fn new_nb(name: &str, owner: Rc<dyn MultiBackwardTransport<P>>) -> MultiInitiatorSocket<P> {
        Self::with_backward(name, Some(owner))
    }
    fn with_backward(
        name: &str,
        backward: Option<Rc<dyn MultiBackwardTransport<P>>>,
    ) -> MultiInitiatorSocket<P> {
        MultiInitiatorSocket {
            inner: Rc::new(MultiInitiatorInner {
                name: name.to_string(),
                backward,
                links: RefCell::new(Vec::new()),
            }),
        }
    }
    /// The socket's hierarchical name.
    pub fn name(&self) -> &str {
        &self.inner.name
    }
    /// Bind a new link to `target`; returns the link's index. The backward path of the
    /// link reaches the owner with that index.
    pub fn bind(&self, target: &TargetSocket<P>) -> usize {
        let index = self.size();
        let name = format!("{}[{index}]", self.inner.name);
        let link = match &self.inner.backward {
            Some(owner) => {
                let bw = Rc::new(Link {
                    index,
                    owner: owner.clone(),
                });
                InitiatorSocket::new_nb(&name, bw)
            }
            None => InitiatorSocket::new(&name),
        };
        link.bind(target);
        self.inner.links.borrow_mut().push(link);
        index
    }
    /// Number of links (bound targets).
    pub fn size(&self) -> usize {
        self.inner.links.borrow().len()
    }
    /// Link `index`, to call through (SystemC `socket[index]->...`).
    ///
    /// # Panics
    /// If there is no such link.
    pub fn get(&self, index: usize) -> InitiatorSocket<P> {
        self.inner.links.borrow()[index].clone()
    }
}
