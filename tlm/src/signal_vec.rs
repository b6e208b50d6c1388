//! [`SignalVec`]: N request-update signals stored flat (SystemC `sc_vector<sc_signal<T>>`).

use std::cell::{Cell, OnceCell};
use std::rc::Rc;

use crate::event::Event;
use crate::kernel::{Kernel, ProcId, SimError, SimHandle, Update, NO_PROC};
use crate::signal::WriterPolicy;

/// N signals with request-update semantics in one channel (SystemC
/// `sc_vector<sc_signal<T>>`): element `i` behaves as a [`Signal`](crate::Signal) of its own
/// ([`write`](SignalVec::write) takes effect in the update phase, the last write of an
/// evaluation phase wins, its value-changed event is notified for the next delta cycle when
/// the value changed), but the values lie in one table and the vector makes at most one
/// update request per delta cycle, whatever the number of elements written.
///
/// Element `i`'s value-changed event ([`value_changed_event`](SignalVec::value_changed_event))
/// and the vector's ([`changed`](SignalVec::changed), notified once in a delta cycle after an
/// update that changed any element: static sensitivity to the whole vector) are made on first
/// use; until then an update only moves the values.
///
/// Delta cycles are those of N separate signals: every process sees the same values in the
/// same delta cycles. One difference: the update of all the elements written in an
/// evaluation phase takes the place of the vector's first write among the phase's update
/// requests, and notifies the elements' events in index order (separate signals notify in
/// the order of their first writes), which can change the order of the processes they wake
/// within the next delta cycle.
///
/// ```
/// use tlm::{SignalVec, SimTime, Simulation};
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let v = SignalVec::new(&h, "top.q", 4, 0u32);
/// let seen = std::rc::Rc::new(std::cell::Cell::new(0));
/// // A method sensitive to element 2 alone.
/// let (v2, s) = (v.clone(), seen.clone());
/// h.process("top.watch")
///     .sensitive(v.value_changed_event(2))
///     .dont_initialize()
///     .method(move || s.set(v2.read(2)));
/// let (v3, h2) = (v.clone(), h.clone());
/// sim.spawn("top.driver", async move {
///     v3.write(2, 7);
///     v3.write(3, 9);
///     assert_eq!((v3.read(2), v3.new_value(2)), (0, 7)); // the old value until the update
///     h2.wait(SimTime::ZERO).await;
///     assert_eq!((v3.read(2), v3.read(3)), (7, 9));
/// });
/// sim.run().unwrap();
/// assert_eq!(seen.get(), 7);
/// ```
pub struct SignalVec<T> {
    inner: Rc<VecInner<T>>,
}

impl<T> Clone for SignalVec<T> {
    fn clone(&self) -> Self {
        SignalVec {
            inner: self.inner.clone(),
        }
    }
}

/// One element: its value, the value its pending write applies (equal to `cur` when no
/// write is pending) and its writer.
struct Slot<T> {
    cur: Cell<T>,
    next: Cell<T>,
    /// The process that wrote first (`NO_PROC` before), for [`WriterPolicy::OneWriter`];
    /// [`ANY_WRITER`] with [`WriterPolicy::ManyWriters`].
    writer: Cell<ProcId>,
}

/// [`Slot::writer`] of a [`WriterPolicy::ManyWriters`] vector: no process runs as it, so
/// every write takes the path that knows the policy.
const ANY_WRITER: ProcId = NO_PROC - 1;

struct VecInner<T> {
    h: SimHandle,
    name: String,
    slots: Box<[Slot<T>]>,
    /// Whether the update of the coming update phase is requested. The update visits every
    /// element (no bookkeeping per write: a vector written as a whole, as a register bank,
    /// costs least so; a large vector written an element at a time is better as separate
    /// signals).
    requested: Cell<bool>,
    /// Whether any event below exists (else an update only moves the values).
    listened: Cell<bool>,
    /// The elements' value-changed events, the table and each event made on first use.
    events: OnceCell<Box<[OnceCell<Event>]>>,
    /// Notified once after an update that changed any element.
    changed: OnceCell<Event>,
    policy: WriterPolicy,
}

impl<T: Copy + PartialEq + 'static> Update for VecInner<T> {
    fn update(&self, k: &Kernel) {
        self.requested.set(false);
        if !self.listened.get() {
            for s in &self.slots {
                s.cur.set(s.next.get());
            }
            return;
        }
        let events = self.events.get();
        let mut any = false;
        for (i, s) in self.slots.iter().enumerate() {
            let new = s.next.get();
            if s.cur.get() != new {
                s.cur.set(new);
                any = true;
                if let Some(e) = events.and_then(|ev| ev[i].get()) {
                    k.notify_delta(e.id);
                }
            }
        }
        if let (true, Some(e)) = (any, self.changed.get()) {
            k.notify_delta(e.id);
        }
    }
}

impl<T: Copy + PartialEq + 'static> SignalVec<T> {
    /// `n` signals, each with initial value `init`, named `NAME_i` (as `sc_vector` names
    /// its elements).
    pub fn new(h: &SimHandle, name: &str, n: usize, init: T) -> SignalVec<T> {
        Self::with_policy(h, name, n, init, WriterPolicy::OneWriter)
    }
    /// `n` signals with writer policy `policy` (each element's writers count apart).
    pub fn with_policy(
        h: &SimHandle,
        name: &str,
        n: usize,
        init: T,
        policy: WriterPolicy,
    ) -> SignalVec<T> {
        h.k.new_channel(name);
        let writer = match policy {
            WriterPolicy::OneWriter => NO_PROC,
            WriterPolicy::ManyWriters => ANY_WRITER,
        };
        SignalVec {
            inner: Rc::new(VecInner {
                h: h.clone(),
                name: name.to_string(),
                slots: (0..n)
                    .map(|_| Slot {
                        cur: Cell::new(init),
                        next: Cell::new(init),
                        writer: Cell::new(writer),
                    })
                    .collect(),
                requested: Cell::new(false),
                listened: Cell::new(false),
                events: OnceCell::new(),
                changed: OnceCell::new(),
                policy,
            }),
        }
    }
    /// The vector's name.
    pub fn name(&self) -> &str {
        &self.inner.name
    }
    /// The name of element `i` (`NAME_i`).
    pub fn element_name(&self, i: usize) -> String {
        format!("{}_{i}", self.inner.name)
    }
    /// The number of elements.
    pub fn len(&self) -> usize {
        self.inner.slots.len()
    }
    /// Whether the vector has no elements.
    pub fn is_empty(&self) -> bool {
        self.inner.slots.is_empty()
    }
    /// The writer policy.
    pub fn writer_policy(&self) -> WriterPolicy {
        self.inner.policy
    }
    /// The current value of element `i` (panics if `i` is out of range, as do the other
    /// element operations).
    #[inline(always)]
    pub fn read(&self, i: usize) -> T {
        self.inner.slots[i].cur.get()
    }
    /// The value the pending write of element `i` will apply (its current value if none).
    pub fn new_value(&self, i: usize) -> T {
        self.inner.slots[i].next.get()
    }
    /// Schedule `v` as element `i`'s new value (applied in the update phase).
    ///
    /// With [`WriterPolicy::OneWriter`] (the default), a write of an element by a second
    /// process stops the run, which returns [`SimError::MultipleDrivers`](crate::SimError)
    /// naming the element; writes from outside processes do not count.
    #[inline(always)]
    pub fn write(&self, i: usize, v: T) {
        let inner = &*self.inner;
        let s = &inner.slots[i];
        // Another writer than the one recorded (or no process ran as it yet): the checked
        // path, which ends the write (nothing is live across the call).
        if s.writer.get() != inner.h.k.current.get() {
            return self.write_checked(i, v);
        }
        self.write_values(s, v);
    }
    #[inline(always)]
    fn write_values(&self, s: &Slot<T>, v: T) {
        let inner = &*self.inner;
        s.next.set(v);
        if !inner.requested.get() {
            self.request_update();
        }
    }
    /// [`SignalVec::write`] by another process than the one recorded as element `i`'s
    /// writer, from outside processes or to a vector of [`WriterPolicy::ManyWriters`].
    #[inline(never)]
    fn write_checked(&self, i: usize, v: T) {
        if self.may_write(i) {
            self.write_values(&self.inner.slots[i], v);
        }
    }
    #[inline(never)]
    fn request_update(&self) {
        self.inner.requested.set(true);
        self.inner.h.k.request_update(self.inner.clone());
    }
    /// Whether the running process may write element `i`, another than its recorded
    /// writer (recording it as the writer if there was none).
    #[inline(never)]
    fn may_write(&self, i: usize) -> bool {
        let k = &self.inner.h.k;
        let p = k.current.get();
        let slot = &self.inner.slots[i];
        let w = slot.writer.get();
        if p == NO_PROC || w == ANY_WRITER {
            return true;
        }
        if w == NO_PROC {
            slot.writer.set(p);
            return true;
        }
        let who = |q| (k.proc_names.borrow().get(q).to_string(), k.is_method(q));
        k.fatal(SimError::MultipleDrivers {
            at: k.now(),
            signal: self.element_name(i),
            signal_kind: "sc_signal",
            first: who(w),
            second: who(p),
        });
        false
    }
    /// The value-changed event of element `i` (notified in the delta cycle after an update
    /// that changed its value).
    pub fn value_changed_event(&self, i: usize) -> &Event {
        let inner = &*self.inner;
        let events = inner
            .events
            .get_or_init(|| (0..inner.slots.len()).map(|_| OnceCell::new()).collect());
        events[i].get_or_init(|| {
            inner.listened.set(true);
            Event::new(&inner.h, &format!("{}.changed", self.element_name(i)))
        })
    }
    /// The vector's value-changed event: notified once in the delta cycle after an update
    /// that changed any element (a method sensitive to it is sensitive to every element).
    pub fn changed(&self) -> &Event {
        let inner = &*self.inner;
        inner.changed.get_or_init(|| {
            inner.listened.set(true);
            Event::new(&inner.h, &format!("{}.changed", inner.name))
        })
    }
}
