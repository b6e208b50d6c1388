//! Process identities and bookkeeping: ids, what a process waits on, its flags and the name
//! arena.

use std::future::Future;
use std::pin::Pin;

use super::calls::{Call, GroupCalls, MethodCall};

/// A process's dense index into the kernel's tables (bodies, flags, names): a slot. Run
/// lists, the timed queue (whose words pack ids with event markers in 32 bits) and channels'
/// waiter lists wake processes by bare slot, with no generation check on the hot paths. A
/// thread that returns frees its slot for a later process, once nothing can wake it by slot
/// any more: it was running, so it is in no run list or queue, its event waits are stale by
/// their wait generation (which the slot keeps counting across its processes), and it leaves
/// the static sensitivity lists. A killed process keeps its slot (a channel may still hold
/// it as a waiter). The public [`ProcessId`](super::ProcessId) pairs the slot with the
/// slot's incarnation, so a handle to a process that ended is told apart from the slot's
/// later process. (A `slotmap::SlotMap` of the bodies would check a version on every
/// activation: storing the futures in one took 4.1 % more instructions on `pipeline
/// 1000000` and 4.9 % more on `clocks 100000 10`; the incarnation is checked only where a
/// handle enters the kernel.)
pub(crate) type ProcId = u32;
pub(crate) type EventId = u32;
pub(crate) type ChanId = u32;
pub(crate) const NO_PROC: ProcId = ProcId::MAX;

/// What a suspended process waits on (for deadlock reports).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum WaitOn {
    Nothing,
    Event(EventId),
    Read(ChanId),
    Write(ChanId),
}

pub(crate) type Task = Pin<Box<dyn Future<Output = ()>>>;

/// What the kernel runs for a process (as it is handed to the body table, [`Bodies`]).
pub(crate) enum Body {
    /// A thread: its future, polled on each activation.
    Thread(Task),
    /// A method: a plain call on each activation, run to completion.
    Method(Call),
    /// A finished or killed process (or the idle process): nothing to run.
    Finished,
}

/// The stand-in future of a finished process, of a method or of a suspended method in
/// [`Bodies::threads`] (zero-sized: no allocation; never ready).
pub(crate) fn finished() -> Task {
    Box::pin(std::future::pending())
}

/// The process bodies by slot: every process's future in `threads` (the one table a model
/// of threads alone reads: an activation is one indirect call, with no kind to test), and
/// the methods' calls in `methods`. A suspended thread's future is held by a gate whose own
/// future takes its place; a suspended method's call is held by its gate, and `held` marks
/// it (and a killed method). The calls of a method group's members move into the group's
/// own table ([`GroupCalls`]) when its block first runs, so that a block is a loop over
/// each run of unboxed closures of one type, called directly; `member` finds them there by
/// slot.
#[derive(Default)]
pub(crate) struct Bodies {
    pub(crate) threads: Vec<Task>,
    pub(crate) methods: Vec<Option<Call>>,
    pub(crate) held: Vec<bool>,
    /// By method group: its members' calls, in registration order.
    pub(crate) groups: Vec<GroupCalls>,
    /// By slot (as far as `methods`): the group and the place in it of a member whose call
    /// moved into [`Bodies::groups`] (`(NO_GROUP, 0)` if none).
    pub(crate) member: Vec<(u32, u32)>,
}

/// Method group `g` (`members`: its members in registration order, as far as they joined,
/// more than its table holds): the calls of the members not in its table yet move there
/// from `methods` (a held member's call is `None` in both).
#[cold]
#[inline(never)]
pub(crate) fn join_group_calls(
    groups: &mut Vec<GroupCalls>,
    methods: &mut [Option<Call>],
    member: &mut [(u32, u32)],
    g: u32,
    members: &[ProcId],
) {
    let gi = g as usize;
    if groups.len() <= gi {
        groups.resize_with(gi + 1, GroupCalls::default);
    }
    let table = &mut groups[gi];
    for &p in &members[table.len()..] {
        let at = u32::try_from(table.len()).expect("tlm: method group too large");
        table.push(p, methods[p as usize].take());
        member[p as usize] = (g, at);
    }
}

/// A method's call found by [`Bodies::method`]: boxed, or in its group's table.
pub(crate) enum MethodRef<'a> {
    Boxed(&'a mut dyn MethodCall),
    Member(&'a mut dyn FnMut()),
}

impl MethodRef<'_> {
    /// One activation.
    #[inline(always)]
    pub(crate) fn call(self) {
        match self {
            MethodRef::Boxed(f) => f.call(),
            MethodRef::Member(f) => f(),
        }
    }
}

/// The call of a member of a method group, if slot `i` is one (and its call is not held).
#[inline(always)]
fn member_call<'a>(
    member: &[(u32, u32)],
    groups: &'a mut [GroupCalls],
    i: usize,
) -> Option<MethodRef<'a>> {
    let &(g, at) = member.get(i)?;
    if g == NO_GROUP {
        return None;
    }
    groups[g as usize].call(at as usize).map(MethodRef::Member)
}

impl Bodies {
    pub(crate) fn len(&self) -> usize {
        self.threads.len()
    }
    /// Put `body` in slot `i` (a new slot when `i` is the number of slots). `methods` and
    /// `held` reach only as far as the last slot that held a method (a model of threads
    /// alone never grows them).
    #[inline]
    pub(crate) fn set(&mut self, i: ProcId, body: Body) {
        match body {
            Body::Thread(t) if i as usize == self.threads.len() && self.methods.is_empty() => {
                self.threads.push(t)
            }
            body => self.set_any(i, body),
        }
    }
    #[inline(never)]
    fn set_any(&mut self, i: ProcId, body: Body) {
        let (task, method) = match body {
            Body::Thread(t) => (t, None),
            Body::Method(f) => (finished(), Some(f)),
            Body::Finished => (finished(), None),
        };
        let i = i as usize;
        if i < self.threads.len() {
            let old = std::mem::replace(&mut self.threads[i], task);
            drop(old);
        } else {
            debug_assert_eq!(i, self.threads.len());
            self.threads.push(task);
        }
        if method.is_some() && self.methods.len() <= i {
            self.methods.resize_with(i + 1, || None);
            self.held.resize(i + 1, false);
            self.member.resize(i + 1, (NO_GROUP, 0));
        }
        if i < self.methods.len() {
            // (A group member keeps its slot: only threads that return free theirs.)
            debug_assert_eq!(self.member[i].0, NO_GROUP);
            let old = std::mem::replace(&mut self.methods[i], method);
            drop(old);
            self.held[i] = false;
        }
    }
    /// The call of method `i` (in its group's table if it moved there), unless held (or
    /// `i` is a thread).
    #[inline(always)]
    pub(crate) fn method(&mut self, i: usize) -> Option<MethodRef<'_>> {
        let Bodies {
            methods,
            member,
            groups,
            ..
        } = self;
        match methods.get_mut(i) {
            Some(Some(f)) => Some(MethodRef::Boxed(&mut **f)),
            Some(None) => member_call(member, groups, i),
            None => None,
        }
    }
    /// Take the call of method `i` out of wherever it is (to hold it).
    fn take_call(&mut self, i: usize) -> Option<Call> {
        if let Some(f) = self.methods.get_mut(i)?.take() {
            return Some(f);
        }
        let (g, at) = self.member[i];
        if g == NO_GROUP {
            return None;
        }
        self.groups[g as usize].take(at as usize)
    }
    /// Whether slot `i` is a method whose call is held (suspended or killed).
    #[inline(always)]
    pub(crate) fn is_held(&self, i: usize) -> bool {
        self.held.get(i).copied().unwrap_or(false)
    }
    /// Take method `i`'s call (to hold it); `None` for a thread.
    pub(crate) fn take_method(&mut self, i: usize) -> Option<Call> {
        let f = self.take_call(i)?;
        self.held[i] = true;
        Some(f)
    }
    /// Slot `i` (a method if `method`) was killed: a method's call is dropped and held
    /// from now on. Returns what is dropped.
    pub(crate) fn kill(&mut self, i: usize, method: bool) -> (Task, Option<Call>) {
        let task = std::mem::replace(&mut self.threads[i], finished());
        let mut call = None;
        if method {
            call = self.take_call(i);
            self.held[i] = true;
        }
        (task, call)
    }
}

#[derive(Clone, Copy)]
pub(crate) struct Meta {
    /// [`SCHEDULED`], [`DYNAMIC`] and [`DISABLED`]: what keeps a method's static
    /// sensitivity from making it runnable, tested at once.
    pub(crate) flags: u8,
    pub(crate) method: bool,
    pub(crate) done: bool,
    pub(crate) daemon: bool,
    /// Set when the process waits on an event; stale once it is woken (a woken process is
    /// in a run list or a queue, which [`Kernel::blocked`] excludes, or blocked on a FIFO,
    /// which the FIFO reports).
    pub(crate) waiting: WaitOn,
    /// Wait generation: an event wait registers `(process, gen)` with each event it waits
    /// on; the first trigger that finds the generation current wakes the process and moves
    /// it on, so that the other events of an or-list (and a time-out) skip the stale entry.
    pub(crate) gen: u32,
    /// The event whose trigger woke the process last (`NO_EVENT` if none).
    pub(crate) woke: EventId,
    /// Waiting on an and-list: the number of its events still to trigger (0: not).
    pub(crate) and_left: u32,
    /// The process's time-out event (`NO_EVENT` until created): it ends an and-list wait.
    pub(crate) timeout: EventId,
    /// The current wait has both events and a time-out (only then can it time out, in
    /// SystemC's `timed_out()` sense).
    pub(crate) events_and_timeout: bool,
    /// The last wake-up ended such a wait by its time-out (SystemC `timed_out()`).
    pub(crate) timed_out: bool,
    /// A thread waiting on its static sensitivity (`wait_sensitive`).
    pub(crate) static_waiting: bool,
    /// Synchronous reset is on: a resettable thread restarts when it resumes.
    pub(crate) sync_reset: bool,
    /// The method group the process belongs to ([`NO_GROUP`] if none; see
    /// [`Group`](super::scheduler::Group)).
    pub(crate) group: u32,
    /// Its place in the group (registration order).
    pub(crate) group_index: u32,
    /// The slot's incarnation: how many processes had the slot before this one.
    pub(crate) incarnation: u32,
}

/// No method group ([`Meta::group`]).
pub(crate) const NO_GROUP: u32 = u32::MAX;

/// [`Meta::flags`]: a method already in the run list of the coming evaluation phase.
pub(crate) const SCHEDULED: u8 = 1;
/// [`Meta::flags`]: a method's `next_trigger` is pending, so static sensitivity is ignored
/// until it fires.
pub(crate) const DYNAMIC: u8 = 2;
/// [`Meta::flags`]: disabled: its sensitivity does not trigger it (its waits stay
/// registered).
pub(crate) const DISABLED: u8 = 4;

impl Meta {
    #[inline(always)]
    fn set_flag(&mut self, flag: u8, on: bool) {
        if on {
            self.flags |= flag;
        } else {
            self.flags &= !flag;
        }
    }
    #[inline(always)]
    pub(crate) fn scheduled(&self) -> bool {
        self.flags & SCHEDULED != 0
    }
    #[inline(always)]
    pub(crate) fn set_scheduled(&mut self, on: bool) {
        self.set_flag(SCHEDULED, on);
    }
    #[inline(always)]
    pub(crate) fn set_dynamic(&mut self, on: bool) {
        self.set_flag(DYNAMIC, on);
    }
    #[inline(always)]
    pub(crate) fn disabled(&self) -> bool {
        self.flags & DISABLED != 0
    }
    #[inline(always)]
    pub(crate) fn set_disabled(&mut self, on: bool) {
        self.set_flag(DISABLED, on);
    }
}

/// No event (for [`Meta::woke`] and the lazily created per-process events).
pub(crate) const NO_EVENT: EventId = EventId::MAX;

/// Names in one string, a span per slot: no allocation per process. A reused slot's new
/// name is appended and the old text becomes garbage, which is dropped by compacting the
/// string once it outweighs the live names (memory stays within twice the live names).
#[derive(Default)]
pub(crate) struct NameArena {
    pub(crate) text: String,
    /// Start and end of each slot's name in `text`.
    pub(crate) spans: Vec<(usize, usize)>,
    /// Bytes of `text` no slot refers to.
    garbage: usize,
}

impl NameArena {
    /// Name slot `i` (a new slot when `i` is the number of slots).
    #[inline]
    pub(crate) fn set(&mut self, i: ProcId, name: &str) {
        let start = self.text.len();
        self.text.push_str(name);
        let span = (start, self.text.len());
        if i as usize == self.spans.len() {
            self.spans.push(span);
        } else {
            self.rename(i as usize, span);
        }
    }
    /// Slot `i` (reused) has the name at `span` now.
    #[inline(never)]
    fn rename(&mut self, i: usize, span: (usize, usize)) {
        if i < self.spans.len() {
            let (a, b) = std::mem::replace(&mut self.spans[i], span);
            self.garbage += b - a;
            if self.garbage > 4096 && self.garbage > self.text.len() / 2 {
                self.compact();
            }
        } else {
            self.spans.push(span);
        }
    }
    fn compact(&mut self) {
        let mut text = String::with_capacity(self.text.len() - self.garbage);
        for span in self.spans.iter_mut() {
            let start = text.len();
            text.push_str(&self.text[span.0..span.1]);
            *span = (start, text.len());
        }
        self.text = text;
        self.garbage = 0;
    }
    pub(crate) fn get(&self, i: ProcId) -> &str {
        let (a, b) = self.spans[i as usize];
        &self.text[a..b]
    }
}
