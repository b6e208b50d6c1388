//! [`Fifo`]: a bounded FIFO channel with `sc_fifo` semantics.

use std::cell::{Cell, OnceCell, RefCell};
use std::future::Future;
use std::pin::Pin;
use std::rc::{Rc, Weak};
use std::task::{Context, Poll};

use crate::event::Event;
use crate::kernel::Kernel;
use crate::kernel::{
    ChanId, EventId, ProcId, SimHandle, Update, WaitOn, Waiters, NO_PROC, UPDATE_KEY_SHIFT,
};
use crate::trace::{Kind, Probe, Value};

/// A bounded FIFO with `sc_fifo` semantics. Clones refer to the same channel.
///
/// A value written in one delta cycle becomes readable in the next one, and space freed by a
/// read becomes writable in the next one (request-update). Blocking [`read`](Fifo::read) /
/// [`write`](Fifo::write) suspend the process until data / space is there. As with
/// `sc_fifo`, the processes blocked on the FIFO are woken by its update: after an
/// evaluation phase with reads (writes) the update wakes the blocked writers (readers) with
/// a delta notification, so they run in the next delta cycle. The update takes its place in
/// the update phase from the phase's first read or write, as `sc_fifo`'s request does; a
/// FIFO joins the update list only when it has data events (otherwise it hands the kernel
/// the wake-ups of its update at the read or write), and wakes its peers directly, with no
/// intermediate event.
///
/// ```
/// use tlm::{Fifo, SimTime, Simulation};
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let f = Fifo::new(&h, "top.f", 2);
/// let (tx, rx) = (f.clone(), f.clone());
/// let h2 = h.clone();
/// sim.spawn("top.producer", async move {
///     for i in 0..4u32 {
///         tx.write(i).await;
///         h2.wait(SimTime::from_ns(1)).await;
///     }
/// });
/// sim.spawn("top.consumer", async move {
///     let mut sum = 0;
///     for _ in 0..4 {
///         sum += rx.read().await;
///     }
///     assert_eq!(sum, 6);
/// });
/// sim.run().unwrap();
/// assert!(f.is_empty());
/// ```
pub struct Fifo<T> {
    inner: Rc<FifoInner<T>>,
}

impl<T> Clone for Fifo<T> {
    fn clone(&self) -> Self {
        Fifo {
            inner: self.inner.clone(),
        }
    }
}

struct FifoInner<T> {
    h: SimHandle,
    id: ChanId,
    capacity: usize,
    /// Ring buffer: `len` values from `head` (wrapping); `tail` is the next free slot.
    slots: Box<[Cell<Option<T>>]>,
    head: Cell<usize>,
    tail: Cell<usize>,
    len: Cell<usize>,
    /// sc_fifo's request-update without an update list: values written in evaluation phase
    /// `w_epoch` ([`Kernel::epoch`]) are `w_count` of the stored ones and are not readable
    /// before a later phase; slots freed by the `r_count` reads of phase `r_epoch` are not
    /// writable before a later phase. A count whose epoch is past is zero.
    w_epoch: Cell<u64>,
    w_count: Cell<usize>,
    r_epoch: Cell<u64>,
    r_count: Cell<usize>,
    reader: Cell<ProcId>,
    more_readers: RefCell<Vec<ProcId>>,
    writer: Cell<ProcId>,
    more_writers: RefCell<Vec<ProcId>>,
    /// Whether `more_readers` or `more_writers` is non-empty.
    more_waiters: Cell<bool>,
    /// Whether a read or write wakes a blocked peer by the quick path of
    /// [`FifoInner::wake_peers`]: no data events and no more waiters.
    quick: Cell<bool>,
    /// `data_read_event` and `data_written_event`, once asked for.
    events: OnceCell<FifoEvents>,
    occupancy: Probe,
    /// The FIFO itself, to join the update list.
    me: Weak<FifoInner<T>>,
    /// The update request stamp of the current evaluation phase (taken at its first read
    /// or write, see [`Kernel::update_stamp`]).
    stamp: Cell<u64>,
    /// Whether the FIFO is in the update list.
    queued: Cell<bool>,
    /// Blocked readers (writers) woken by this phase's writes (reads), to order them.
    r_woken: Cell<u32>,
    w_woken: Cell<u32>,
}

/// Bits of a wake-up's place among the wake-ups of one kind in an update wake key.
const INDEX_BITS: u32 = UPDATE_KEY_SHIFT - 1;
const INDEX_MAX: u32 = (1 << INDEX_BITS) - 1;

/// A FIFO's `data_read_event` and `data_written_event`: a FIFO with them joins the update
/// list at each evaluation phase with reads or writes, and its update wakes its blocked
/// peers and notifies the events for the next delta cycle, as `sc_fifo::update` does after
/// a phase with reads (writes). A FIFO without them needs no update call: it hands the
/// wake-ups of its update to the kernel at the read or write ([`FifoInner::wake_peers`]).
struct FifoEvents {
    read: EventId,
    written: EventId,
}

impl<T: 'static> Update for FifoInner<T> {
    /// `sc_fifo::update`: after reads, wake the blocked writers and notify
    /// `data_read_event`; after writes, wake the blocked readers and notify
    /// `data_written_event` (each a delta notification, made in that order).
    fn update(&self, k: &Kernel) {
        self.queued.set(false);
        // The update phase counts as the next epoch.
        let phase = k.epoch() - 1;
        let events = self.events.get();
        // In `DeltaOrder::AsMade` the read or write woke the peers.
        let wakes = k.reference;
        if self.r_epoch.get() == phase {
            if wakes {
                self.wake(k, &self.writer, &self.more_writers, true);
            }
            if let Some(ev) = events {
                k.notify_delta(ev.read);
            }
        }
        if self.w_epoch.get() == phase {
            if wakes {
                self.wake(k, &self.reader, &self.more_readers, true);
            }
            if let Some(ev) = events {
                k.notify_delta(ev.written);
            }
        }
    }
}

impl<T> Waiters for FifoInner<T> {
    fn waiters(&self, out: &mut Vec<(ProcId, WaitOn)>) {
        let read = WaitOn::Read(self.id);
        let write = WaitOn::Write(self.id);
        let readers = std::iter::once(self.reader.get()).chain(self.more_readers.borrow().clone());
        out.extend(readers.filter(|&p| p != NO_PROC).map(|p| (p, read)));
        let writers = std::iter::once(self.writer.get()).chain(self.more_writers.borrow().clone());
        out.extend(writers.filter(|&p| p != NO_PROC).map(|p| (p, write)));
    }
}

impl<T: 'static> FifoInner<T> {
    /// The kernel and its current epoch, loaded once per operation (the `Cell` stores of an
    /// operation would otherwise make the compiler reload them).
    #[inline(always)]
    fn kernel(&self) -> (&Kernel, u64) {
        let k: &Kernel = &self.h.k;
        (k, k.epoch())
    }
    /// Values written in the current evaluation phase (not readable yet).
    #[inline(always)]
    fn written_now(&self, epoch: u64) -> usize {
        if self.w_epoch.get() == epoch {
            self.w_count.get()
        } else {
            0
        }
    }
    /// Values read in the current evaluation phase (their slots not writable yet).
    #[inline(always)]
    fn read_now(&self, epoch: u64) -> usize {
        if self.r_epoch.get() == epoch {
            self.r_count.get()
        } else {
            0
        }
    }
    /// Values readable in evaluation phase `epoch` (the current one).
    #[inline(always)]
    fn available(&self, epoch: u64) -> usize {
        self.len.get() - self.written_now(epoch)
    }
    /// Free slots writable in evaluation phase `epoch` (the current one).
    #[inline(always)]
    fn free(&self, epoch: u64) -> usize {
        self.capacity - self.len.get() - self.read_now(epoch)
    }
    /// After a read or write with the hook: record the occupancy, join the update list
    /// for the data events.
    #[inline(always)]
    fn hook(&self) {
        let k: &Kernel = &self.h.k;
        if k.trace.is_on() {
            self.occupancy.set(Value::Int(self.len.get() as i64));
        }
        if self.events.get().is_some() {
            self.enqueue(k);
        }
    }
    /// Join the update list (once per update phase), with the stamp of this phase's first
    /// read or write.
    #[inline(never)]
    fn enqueue(&self, k: &Kernel) {
        if !self.queued.replace(true) {
            let me: Rc<dyn Update> = self.me.upgrade().expect("a FIFO in use is alive");
            if k.reference {
                k.request_update_stamped(self.stamp.get(), me);
            } else {
                k.request_update(me);
            }
        }
    }
    /// After a read (`read`) or write with a blocked peer: its update wakes the blocked
    /// writers (readers). Without data events the wake-ups are handed to the kernel now,
    /// keyed to come out as the update would make them; with them, the FIFO joins the update
    /// list.
    #[inline(always)]
    fn wake_peers(&self, k: &Kernel, read: bool) {
        if k.reference {
            self.wake_in_reference_order(k, read);
        } else if read {
            self.wake(k, &self.writer, &self.more_writers, false);
        } else {
            self.wake(k, &self.reader, &self.more_readers, false);
        }
    }
    /// [`FifoInner::wake_peers`] in [`DeltaOrder::Reference`](crate::DeltaOrder::Reference)
    /// (out of line: the other order's operations stay small).
    #[inline(never)]
    fn wake_in_reference_order(&self, k: &Kernel, read: bool) {
        if !self.quick.get() {
            return self.wake_peers_slow(k, read);
        }
        let first = if read { &self.writer } else { &self.reader };
        let p = first.get();
        first.set(NO_PROC);
        // The first wake-up of its kind in this phase: a peer registers in `first` only
        // before the phase's first read (write), and the other wake-ups of the kind
        // (`block`) come after it.
        let n = if read { &self.w_woken } else { &self.r_woken };
        debug_assert_eq!(n.get(), 0);
        n.set(1);
        let key = (self.stamp.get() << UPDATE_KEY_SHIFT) | (u64::from(read) << INDEX_BITS);
        k.wake_in_update(key, p);
    }
    /// Whether the quick path of [`FifoInner::wake_peers`] applies.
    fn quick_now(&self) -> bool {
        self.events.get().is_none() && !self.more_waiters.get()
    }
    #[cold]
    #[inline(never)]
    fn wake_peers_slow(&self, k: &Kernel, read: bool) {
        if self.events.get().is_some() {
            return self.enqueue(k);
        }
        let (first, more) = if read {
            (&self.writer, &self.more_writers)
        } else {
            (&self.reader, &self.more_readers)
        };
        let p = first.get();
        first.set(NO_PROC);
        self.wake_in_update(k, p, !read);
        if self.more_waiters.get() {
            for q in more.borrow_mut().drain(..) {
                self.wake_in_update(k, q, !read);
            }
            self.more_waiters.set(
                !self.more_readers.borrow().is_empty() || !self.more_writers.borrow().is_empty(),
            );
            self.quick.set(self.quick_now());
        }
    }
    /// Hand the kernel the wake-up of blocked reader (`reader`) or writer `p` that this
    /// phase's update makes. Its key orders it as [`Update::update`] would: after the
    /// channels requested later (the stamp), readers before writers, and among one kind the
    /// first woken, then the others from the last (an event's waiter order).
    #[inline(always)]
    fn wake_in_update(&self, k: &Kernel, p: ProcId, reader: bool) {
        let n = if reader { &self.r_woken } else { &self.w_woken };
        let i = n.get();
        n.set(i + 1);
        let place = if i == 0 {
            0
        } else {
            INDEX_MAX - i.min(INDEX_MAX - 1)
        };
        let key = (self.stamp.get() << UPDATE_KEY_SHIFT)
            | (u64::from(!reader) << INDEX_BITS)
            | u64::from(place);
        k.wake_in_update(key, p);
    }
    /// Wake every process registered in `first` / `more` in the next delta cycle, as
    /// delta notifications made now: the first registered first, or (`reference`, for the
    /// delta notification phase that triggers the last made first) the others first, so
    /// that they run in the order the reference kernel wakes an event's waiters (the first
    /// registered, then the others from the last).
    #[inline(always)]
    fn wake(&self, k: &Kernel, first: &Cell<ProcId>, more: &RefCell<Vec<ProcId>>, reference: bool) {
        let p = first.get();
        if p != NO_PROC {
            first.set(NO_PROC);
            if !reference {
                k.wake_next_delta(p);
            }
            if self.more_waiters.get() {
                self.wake_more(more);
            }
            if reference {
                k.wake_next_delta(p);
            }
        }
    }
    #[cold]
    #[inline(never)]
    fn wake_more(&self, more: &RefCell<Vec<ProcId>>) {
        for q in more.borrow_mut().drain(..) {
            self.h.k.wake_next_delta(q);
        }
        self.more_waiters
            .set(!self.more_readers.borrow().is_empty() || !self.more_writers.borrow().is_empty());
        self.quick.set(self.quick_now());
    }
    /// Suspend the current process until the FIFO can be read (`read`) or written: it
    /// waits for the update after a phase with writes (reads).
    #[inline(always)]
    fn block(&self, k: &Kernel, epoch: u64, read: bool) {
        let p = k.current();
        let (pending_in_this_delta, first) = if read {
            (self.written_now(epoch), &self.reader)
        } else {
            (self.read_now(epoch), &self.writer)
        };
        if pending_in_this_delta > 0 && !k.reference {
            // Written (read) in this delta cycle: readable (writable) in the next one.
            k.wake_next_delta(p);
            return;
        }
        if pending_in_this_delta > 0 && self.events.get().is_none() {
            // Written (read) in this delta cycle: this phase's update wakes it.
            self.wake_in_update(k, p, read);
            return;
        }
        // Deadlock reports read the waiters back ([`Waiters`]).
        if first.get() == NO_PROC {
            first.set(p);
        } else {
            self.register_more(read, p);
        }
        if pending_in_this_delta > 0 {
            // Written (read) in this delta cycle: this phase's update wakes it.
            self.enqueue(k);
        }
    }
    #[cold]
    #[inline(never)]
    fn register_more(&self, read: bool, p: ProcId) {
        let more = if read {
            &self.more_readers
        } else {
            &self.more_writers
        };
        more.borrow_mut().push(p);
        self.more_waiters.set(true);
        self.quick.set(false);
    }
    /// Count one operation of evaluation phase `now` in (`epoch`, `count`).
    #[inline(always)]
    fn count(epoch: &Cell<u64>, count: &Cell<usize>, now: u64) {
        if epoch.get() == now {
            count.set(count.get() + 1);
        } else {
            epoch.set(now);
            count.set(1);
        }
    }
    /// The data-read (`read`) or data-written event, created on first use. Made in an
    /// evaluation phase that has already read or written the FIFO, the FIFO joins this
    /// phase's update list at once, so the events are notified for that phase as `sc_fifo`'s
    /// (which always exist) would be.
    fn event(&self, read: bool) -> Event {
        let mut made = false;
        let ev = self.events.get_or_init(|| {
            made = true;
            self.h.k.trace.enable_fifo_events();
            self.quick.set(false);
            let name = self.h.k.channel_name(self.id);
            FifoEvents {
                read: self.h.k.new_event(&format!("{name}.data_read_event")),
                written: self.h.k.new_event(&format!("{name}.data_written_event")),
            }
        });
        if made {
            let (k, epoch) = self.kernel();
            if self.r_epoch.get() == epoch || self.w_epoch.get() == epoch {
                self.enqueue(k);
            }
        }
        Event {
            h: self.h.clone(),
            id: if read { ev.read } else { ev.written },
        }
    }
    /// Pop a value; the caller checked `available(epoch) > 0` in this evaluation phase
    /// (`k` and `epoch` are loaded once per operation and passed down). Without the FIFO
    /// hook (no recording, no data events, [`DeltaOrder::AsMade`](crate::DeltaOrder)) a
    /// blocked writer is woken at once; otherwise the operation takes the general path.
    #[inline(always)]
    fn take(&self, k: &Kernel, epoch: u64) -> T {
        if k.trace.fifo_hook() {
            return self.take_hooked(k, epoch);
        }
        Self::count(&self.r_epoch, &self.r_count, epoch);
        let v = self.pop();
        self.wake(k, &self.writer, &self.more_writers, false);
        v
    }
    /// [`FifoInner::take`] with the hook: the update request stamp, the wake-up by the
    /// delta order, the recording and the data events.
    #[inline(never)]
    fn take_hooked(&self, k: &Kernel, epoch: u64) -> T {
        if self.r_epoch.get() != epoch {
            self.first_of_phase(k, self.w_epoch.get() != epoch);
        }
        Self::count(&self.r_epoch, &self.r_count, epoch);
        let v = self.pop();
        if self.writer.get() != NO_PROC {
            self.wake_peers(k, true);
        }
        self.hook();
        v
    }
    /// Push a value; the caller checked `free(epoch) > 0` in this evaluation phase (see
    /// [`FifoInner::take`]).
    #[inline(always)]
    fn put(&self, k: &Kernel, epoch: u64, v: T) {
        if k.trace.fifo_hook() {
            return self.put_hooked(k, epoch, v);
        }
        Self::count(&self.w_epoch, &self.w_count, epoch);
        self.push(v);
        self.wake(k, &self.reader, &self.more_readers, false);
    }
    /// [`FifoInner::put`] with the hook (see [`FifoInner::take_hooked`]).
    #[inline(never)]
    fn put_hooked(&self, k: &Kernel, epoch: u64, v: T) {
        if self.w_epoch.get() != epoch {
            self.first_of_phase(k, self.r_epoch.get() != epoch);
        }
        Self::count(&self.w_epoch, &self.w_count, epoch);
        self.push(v);
        if self.reader.get() != NO_PROC {
            self.wake_peers(k, false);
        }
        self.hook();
    }
    /// The first read (write) of an evaluation phase; `first` if it is the first access of
    /// either kind, where `sc_fifo` requests its update: in
    /// [`DeltaOrder::Reference`](crate::DeltaOrder::Reference) it takes the update request
    /// stamp.
    #[inline(always)]
    fn first_of_phase(&self, k: &Kernel, first: bool) {
        if first && k.reference {
            self.stamp.set(k.update_stamp());
            self.r_woken.set(0);
            self.w_woken.set(0);
        }
    }
    #[inline(always)]
    fn pop(&self) -> T {
        let h = self.head.get();
        let v = self.slots[h]
            .take()
            .expect("fifo: available > 0 implies a non-empty buffer");
        let h = h + 1;
        self.head.set(if h == self.slots.len() { 0 } else { h });
        self.len.set(self.len.get() - 1);
        v
    }
    #[inline(always)]
    fn push(&self, v: T) {
        let i = self.tail.get();
        self.slots[i].set(Some(v));
        let t = i + 1;
        self.tail.set(if t == self.slots.len() { 0 } else { t });
        self.len.set(self.len.get() + 1);
    }
}

impl<T: 'static> Fifo<T> {
    /// A FIFO holding at most `capacity` values. Panics if `capacity` is zero.
    pub fn new(h: &SimHandle, name: &str, capacity: usize) -> Fifo<T> {
        assert!(
            capacity > 0,
            "Fifo::new({name}): capacity must be at least 1"
        );
        let occupancy = h.probe(name, Kind::Int);
        let inner = Rc::new_cyclic(|me| FifoInner {
            h: h.clone(),
            id: h.k.new_channel(name),
            capacity,
            slots: (0..capacity).map(|_| Cell::new(None)).collect(),
            head: Cell::new(0),
            tail: Cell::new(0),
            len: Cell::new(0),
            w_epoch: Cell::new(u64::MAX),
            w_count: Cell::new(0),
            r_epoch: Cell::new(u64::MAX),
            r_count: Cell::new(0),
            reader: Cell::new(NO_PROC),
            more_readers: RefCell::default(),
            writer: Cell::new(NO_PROC),
            more_writers: RefCell::default(),
            more_waiters: Cell::new(false),
            quick: Cell::new(true),
            events: OnceCell::new(),
            occupancy,
            me: me.clone(),
            stamp: Cell::new(0),
            queued: Cell::new(false),
            r_woken: Cell::new(0),
            w_woken: Cell::new(0),
        });
        let weak: std::rc::Weak<dyn Waiters> = Rc::downgrade(&inner) as _;
        h.k.add_blocking_channel(weak);
        Fifo { inner }
    }
    /// The FIFO's hierarchical name.
    pub fn name(&self) -> String {
        self.inner.h.k.channel_name(self.inner.id).to_string()
    }
    /// The event notified in the delta cycle after one in which values were read (SystemC
    /// `sc_fifo::data_read_event`).
    ///
    /// ```
    /// use tlm::{Fifo, SimTime, Simulation};
    /// let mut sim = Simulation::new();
    /// let h = sim.handle();
    /// let f: Fifo<u8> = Fifo::new(&h, "top.f", 1);
    /// let (tx, hh) = (f.clone(), h.clone());
    /// sim.spawn("top.writer", async move {
    ///     tx.try_write(1).unwrap();
    ///     while tx.try_write(2).is_err() {
    ///         tx.data_read_event().wait().await; // space freed by a read
    ///     }
    ///     assert_eq!(hh.now(), SimTime::from_ns(5));
    /// });
    /// let (rx, hh) = (f.clone(), h.clone());
    /// sim.spawn("top.reader", async move {
    ///     hh.wait(SimTime::from_ns(5)).await;
    ///     assert_eq!((rx.read().await, rx.read().await), (1, 2));
    /// });
    /// sim.run().unwrap();
    /// ```
    pub fn data_read_event(&self) -> Event {
        self.inner.event(true)
    }
    /// The event notified in the delta cycle after one in which values were written
    /// (SystemC `sc_fifo::data_written_event`).
    pub fn data_written_event(&self) -> Event {
        self.inner.event(false)
    }
    /// Write `v`, waiting for free space if the FIFO is full.
    pub fn write(&self, v: T) -> FifoWrite<'_, T> {
        FifoWrite {
            f: &self.inner,
            v: Some(v),
        }
    }
    /// Read the oldest value, waiting for one if none is readable.
    pub fn read(&self) -> FifoRead<'_, T> {
        FifoRead { f: &self.inner }
    }
    /// Write without blocking; gives the value back if there is no free space.
    /// Usable from outside processes (the value is readable after the next update phase,
    /// that is, in the next run).
    pub fn try_write(&self, v: T) -> Result<(), T> {
        let (k, epoch) = self.inner.kernel();
        if self.inner.free(epoch) == 0 {
            return Err(v);
        }
        self.inner.put(k, epoch, v);
        Ok(())
    }
    /// Read without blocking, if a value is readable.
    pub fn try_read(&self) -> Option<T> {
        let (k, epoch) = self.inner.kernel();
        (self.inner.available(epoch) > 0).then(|| self.inner.take(k, epoch))
    }
    /// The stored values, oldest first (SystemC `sc_fifo::print`).
    pub fn contents(&self) -> Vec<T>
    where
        T: Clone,
    {
        let f = &self.inner;
        (0..f.len.get())
            .map(|i| {
                let slot = &f.slots[(f.head.get() + i) % f.slots.len()];
                let v = slot.take().expect("a stored value");
                slot.set(Some(v.clone()));
                v
            })
            .collect()
    }
    /// Values stored now (written and not yet read).
    pub fn len(&self) -> usize {
        self.inner.len.get()
    }
    /// Whether no value is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Whether `len() == capacity()`.
    pub fn is_full(&self) -> bool {
        self.len() == self.inner.capacity
    }
    /// Maximum number of stored values.
    pub fn capacity(&self) -> usize {
        self.inner.capacity
    }
    /// Values readable now (`sc_fifo::num_available`: excludes writes of this delta cycle).
    pub fn num_available(&self) -> usize {
        self.inner.available(self.inner.h.k.epoch())
    }
    /// Free slots writable now (`sc_fifo::num_free`: excludes reads of this delta cycle).
    pub fn num_free(&self) -> usize {
        self.inner.free(self.inner.h.k.epoch())
    }
}

/// Future returned by [`Fifo::read`].
#[must_use = "futures do nothing unless awaited"]
pub struct FifoRead<'a, T> {
    f: &'a FifoInner<T>,
}

impl<T: 'static> Future for FifoRead<'_, T> {
    type Output = T;
    #[inline(always)]
    fn poll(self: Pin<&mut Self>, _cx: &mut Context<'_>) -> Poll<T> {
        let f = self.f;
        let (k, epoch) = f.kernel();
        if f.available(epoch) > 0 {
            return Poll::Ready(f.take(k, epoch));
        }
        f.block(k, epoch, true);
        Poll::Pending
    }
}

/// Future returned by [`Fifo::write`].
#[must_use = "futures do nothing unless awaited"]
pub struct FifoWrite<'a, T> {
    f: &'a FifoInner<T>,
    v: Option<T>,
}

impl<T> Unpin for FifoWrite<'_, T> {}

impl<T: 'static> Future for FifoWrite<'_, T> {
    type Output = ();
    #[inline(always)]
    fn poll(mut self: Pin<&mut Self>, _cx: &mut Context<'_>) -> Poll<()> {
        let f = self.f;
        let (k, epoch) = f.kernel();
        if f.free(epoch) > 0 {
            let v = self.v.take().expect("FifoWrite polled after completion");
            f.put(k, epoch, v);
            return Poll::Ready(());
        }
        f.block(k, epoch, false);
        Poll::Pending
    }
}
