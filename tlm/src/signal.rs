//! [`Signal`]: a request-update signal (SystemC `sc_signal`).

use std::cell::{Cell, OnceCell, RefCell};
use std::rc::Rc;

use crate::event::Event;
use crate::kernel::{Kernel, ProcId, SimError, SimHandle, Update, NO_PROC};

/// Which processes may write a [`Signal`] (SystemC `sc_writer_policy`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WriterPolicy {
    /// One process writes it during the whole simulation (`SC_ONE_WRITER`, the default).
    #[default]
    OneWriter,
    /// Any process may write it (`SC_MANY_WRITERS`).
    ManyWriters,
}

/// A signal with request-update semantics: [`write`](Signal::write) takes effect in the
/// update phase, so every process reads the old value for the rest of the evaluation phase;
/// if the value changed, [`changed`](Signal::changed) is notified for the next delta cycle.
/// When several writes happen in one evaluation phase, the last one wins.
///
/// ```
/// use tlm::{Signal, SimTime, Simulation};
/// let mut sim = Simulation::new();
/// let h = sim.handle();
/// let s = Signal::new(&h, "top.valid", false);
/// let s2 = s.clone();
/// let h2 = h.clone();
/// sim.spawn("top.driver", async move {
///     s2.write(true);
///     assert!(!s2.read()); // still the old value in this evaluation phase
///     h2.wait(SimTime::ZERO).await;
///     assert!(s2.read());
/// });
/// sim.run().unwrap();
/// assert!(s.read());
/// ```
pub struct Signal<T> {
    inner: Rc<SignalInner<T>>,
}

impl<T> Clone for Signal<T> {
    fn clone(&self) -> Self {
        Signal {
            inner: self.inner.clone(),
        }
    }
}

struct SignalInner<T> {
    h: SimHandle,
    name: String,
    /// The value before the last write and the value it wrote: while the write's
    /// evaluation phase lasts (`written` is the current epoch) the value is the first and the
    /// second is pending; after its update phase, the value is the second. A write in a
    /// later phase moves the second into the first place. Reads and writes borrow them
    /// exclusively (the cheaper check) and no borrow outlives the operation; a `Clone` or
    /// `Drop` of `T` that reads the same signal panics.
    vals: RefCell<(T, T)>,
    /// The epoch ([`Kernel::epoch`]) of the last write (`u64::MAX` before any).
    written: Cell<u64>,
    /// The value-changed event, made on first use: until then no process can be sensitive
    /// to the signal, so a write requests no update (the values above apply it by
    /// themselves when the epoch moves on) and notifies nothing.
    changed: OnceCell<Event>,
    /// A buffer ([`Signal::new_buffer`]): every write notifies `changed`.
    buffer: bool,
    policy: WriterPolicy,
    /// The process that wrote first (`NO_PROC` before), for [`WriterPolicy::OneWriter`].
    writer: Cell<ProcId>,
    /// The process whose writes take the quiet path (no writer to check, no update to
    /// request): `writer` while no value-changed event exists, [`NO_QUIET`] from then on.
    quiet: Cell<ProcId>,
    /// Bool signals: the positive and negative edge events and the level test, made on
    /// first use.
    edges: RefCell<Option<Edges<T>>>,
}

struct Edges<T> {
    posedge: Event,
    negedge: Event,
    is_high: fn(&T) -> bool,
}

/// [`SignalInner::quiet`] once the value-changed event exists: no process is running as it
/// (process slots stay below 2^31 - 1).
const NO_QUIET: ProcId = NO_PROC - 1;

impl<T: PartialEq + 'static> Update for SignalInner<T> {
    fn update(&self, k: &Kernel) {
        let Some(changed) = self.changed.get() else {
            return;
        };
        let vals = self.vals.borrow();
        let differs = vals.0 != vals.1;
        if differs || self.buffer {
            k.notify_delta(changed.id);
            if let (true, Some(e)) = (differs, &*self.edges.borrow()) {
                let edge = if (e.is_high)(&vals.1) {
                    &e.posedge
                } else {
                    &e.negedge
                };
                k.notify_delta(edge.id);
            }
        }
    }
}

impl<T: Clone + PartialEq + 'static> Signal<T> {
    /// A signal with initial value `init`.
    pub fn new(h: &SimHandle, name: &str, init: T) -> Signal<T> {
        Self::with_kind(h, name, init, false, WriterPolicy::OneWriter)
    }
    /// A signal with writer policy `policy`.
    pub fn with_policy(h: &SimHandle, name: &str, init: T, policy: WriterPolicy) -> Signal<T> {
        Self::with_kind(h, name, init, false, policy)
    }
    /// A buffer (SystemC `sc_buffer`): like a signal, but every write notifies
    /// [`changed`](Signal::changed) in the next delta cycle, even with the same value.
    pub fn new_buffer(h: &SimHandle, name: &str, init: T) -> Signal<T> {
        Self::with_kind(h, name, init, true, WriterPolicy::OneWriter)
    }
    fn with_kind(
        h: &SimHandle,
        name: &str,
        init: T,
        buffer: bool,
        policy: WriterPolicy,
    ) -> Signal<T> {
        h.k.new_channel(name);
        Signal {
            inner: Rc::new(SignalInner {
                h: h.clone(),
                name: name.to_string(),
                vals: RefCell::new((init.clone(), init)),
                written: Cell::new(u64::MAX),
                changed: OnceCell::new(),
                buffer,
                policy,
                writer: Cell::new(NO_PROC),
                quiet: Cell::new(NO_PROC),
                edges: RefCell::new(None),
            }),
        }
    }
    /// The signal's name.
    pub fn name(&self) -> &str {
        &self.inner.name
    }
    /// Whether a write is pending (applied in the coming update phase).
    pub fn is_write_pending(&self) -> bool {
        self.inner.written.get() == self.inner.h.k.epoch()
    }
    /// The value the pending write will apply (the current value if none).
    pub fn new_value(&self) -> T {
        self.inner.vals.borrow().1.clone()
    }
    /// Whether the value changed in the update phase just before this delta cycle (SystemC
    /// `event()`: [`changed`](Signal::changed) triggered in the current delta cycle).
    pub fn event(&self) -> bool {
        let inner = &*self.inner;
        if let Some(e) = inner.changed.get() {
            return e.triggered();
        }
        // No event: the write's update phase was the last one, a delta cycle (not a time
        // step) followed it, and the value differs.
        let k = &inner.h.k;
        let epoch = k.epoch();
        inner.written.get().wrapping_add(1) == epoch && k.timed_epoch.get() != epoch && {
            let vals = inner.vals.borrow();
            vals.0 != vals.1
        }
    }
    /// Schedule `v` as the new value (applied in the update phase).
    ///
    /// With [`WriterPolicy::OneWriter`] (the default), a write by a second process stops
    /// the run, which returns [`SimError::MultipleDrivers`](crate::SimError); writes from
    /// outside processes do not count.
    #[inline(always)]
    pub fn write(&self, v: T) {
        let inner = &*self.inner;
        // The writer recorded is the running process (or no process writes and none wrote
        // yet) and nobody can listen: nothing to check, no update to request.
        if inner.quiet.get() != inner.h.k.current.get() {
            return self.write_checked(v);
        }
        self.write_quiet(v);
    }
    /// [`Signal::write`] by another process than the one recorded, from outside processes,
    /// to a signal of [`WriterPolicy::ManyWriters`] or to one with a value-changed event.
    #[inline(never)]
    fn write_checked(&self, v: T) {
        if self.inner.policy == WriterPolicy::OneWriter && !self.check_writer() {
            return;
        }
        self.write_unchecked(v);
    }
    /// The values of a write (see [`SignalInner::vals`]); returns the epoch if this is the
    /// first write of the evaluation phase.
    #[inline(always)]
    fn write_values(&self, v: T) -> Option<u64> {
        let inner = &*self.inner;
        let epoch = inner.h.k.epoch();
        // The epoch compare comes before the borrow, so that the borrow flag's store and
        // its release sit next to each other (the compiler folds them).
        let again = inner.written.get() == epoch;
        let mut vals = inner.vals.borrow_mut();
        if again {
            vals.1 = v;
            return None;
        }
        // The first write of this evaluation phase: the last write's value is current.
        let (old, new) = &mut *vals;
        *old = std::mem::replace(new, v);
        drop(vals);
        inner.written.set(epoch);
        Some(epoch)
    }
    /// A write nobody can listen to: it requests no update.
    #[inline(always)]
    fn write_quiet(&self, v: T) {
        if let Some(epoch) = self.write_values(v) {
            self.inner.h.k.quiet_write.set(epoch);
        }
    }
    #[inline(always)]
    fn write_unchecked(&self, v: T) {
        if let Some(epoch) = self.write_values(v) {
            if self.inner.changed.get().is_some() {
                self.request_update();
            } else {
                self.inner.h.k.quiet_write.set(epoch);
            }
        }
    }
    #[inline(never)]
    fn request_update(&self) {
        self.inner.h.k.request_update(self.inner.clone());
    }
    /// Whether the running process may write (recording it as the writer).
    fn check_writer(&self) -> bool {
        let k = &self.inner.h.k;
        let p = k.current.get();
        let w = self.inner.writer.get();
        if p == NO_PROC || w == p {
            return true;
        }
        self.check_new_writer(p, w)
    }
    #[cold]
    #[inline(never)]
    fn check_new_writer(&self, p: ProcId, w: ProcId) -> bool {
        let k = &self.inner.h.k;
        if w == NO_PROC {
            self.inner.writer.set(p);
            if self.inner.changed.get().is_none() {
                self.inner.quiet.set(p);
            }
            return true;
        }
        let who = |q| (k.proc_names.borrow().get(q).to_string(), k.is_method(q));
        k.fatal(SimError::MultipleDrivers {
            at: k.now(),
            signal: self.inner.name.clone(),
            signal_kind: self.kind(),
            first: who(w),
            second: who(p),
        });
        false
    }
    /// The channel kind, as SystemC names it (`sc_signal` or `sc_buffer`).
    pub fn kind(&self) -> &'static str {
        if self.inner.buffer {
            "sc_buffer"
        } else {
            "sc_signal"
        }
    }
    /// The writer policy.
    pub fn writer_policy(&self) -> WriterPolicy {
        self.inner.policy
    }
    /// The current value.
    #[inline(always)]
    pub fn read(&self) -> T {
        let inner = &*self.inner;
        let pending = inner.written.get() == inner.h.k.epoch();
        // No borrow of the values outlives a signal operation, so the exclusive borrow (a
        // compare with zero, cheaper than the shared one's count) never conflicts; taken
        // after the epoch compare, its flag's store and release fold away.
        let vals = inner.vals.borrow_mut();
        if pending {
            vals.0.clone()
        } else {
            vals.1.clone()
        }
    }
    /// The value-changed event (notified in the delta cycle after a changing update).
    pub fn changed(&self) -> &Event {
        self.inner.changed.get_or_init(|| {
            let inner = &self.inner;
            let e = Event::new(&inner.h, &format!("{}.changed", inner.name));
            // Someone can listen from now on: every write takes the checked path.
            inner.quiet.set(NO_QUIET);
            if inner.written.get() == inner.h.k.epoch() {
                // Written in this evaluation phase before anyone could listen: its update
                // notifies.
                inner.h.k.request_update(self.inner.clone());
            }
            e
        })
    }
}

impl Signal<bool> {
    fn edges(&self) -> (Event, Event) {
        // The update notifies the edges along with the value-changed event.
        self.changed();
        let mut e = self.inner.edges.borrow_mut();
        let e = e.get_or_insert_with(|| {
            let h = &self.inner.h;
            let name = &self.inner.name;
            Edges {
                posedge: Event::new(h, &format!("{name}.posedge")),
                negedge: Event::new(h, &format!("{name}.negedge")),
                is_high: |v| *v,
            }
        });
        (e.posedge.clone(), e.negedge.clone())
    }
    /// Notified in the delta cycle after an update from `false` to `true` (SystemC
    /// `posedge_event`).
    pub fn posedge_event(&self) -> Event {
        self.edges().0
    }
    /// Notified in the delta cycle after an update from `true` to `false` (SystemC
    /// `negedge_event`).
    pub fn negedge_event(&self) -> Event {
        self.edges().1
    }
    /// Whether the signal rose in the current delta cycle (SystemC `posedge()`).
    pub fn posedge(&self) -> bool {
        self.event() && self.read()
    }
    /// Whether the signal fell in the current delta cycle (SystemC `negedge()`).
    pub fn negedge(&self) -> bool {
        self.event() && !self.read()
    }
}
