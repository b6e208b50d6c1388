//! Process control (kill, reset, suspend, resume, disable, enable) and the immediate stop:
//! requests made by a running process are applied right after it suspends, before any other
//! process runs; requests made outside a run are applied at once.

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::future::Future;
use std::pin::Pin;
use std::rc::Rc;
use std::task::{Context, Poll};

use super::process::{Bodies, Body, ProcId, Task, NO_PROC};
use super::state::{Kernel, URGENT};
use super::time_queue::{NO_SECOND, SINGLE};

/// A process-control request.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Control {
    Kill,
    Reset,
    Suspend,
    Resume,
    Disable,
    Enable,
    /// The requesting thread runs again right after the processes the other requests
    /// made runnable.
    Yield,
}

/// A suspended process's state. Once a process is suspended, its body moves in here: a
/// thread's future is replaced by the gate's own ([`Gate`]), a method's call by
/// [`Bodies::held`]; the kernel runs the body only while the process is not suspended,
/// and otherwise records the wake-up.
#[derive(Default)]
pub(crate) struct GateState {
    pub(crate) inner: RefCell<Option<Body>>,
    pub(crate) suspended: Cell<bool>,
    /// Woken (or self-suspended) while held: runs when released.
    pub(crate) ready: Cell<bool>,
    /// Run the next activation even though held (the first run after a reset).
    pub(crate) run_once: Cell<bool>,
}

impl GateState {
    /// Whether the activation is held (recorded to run when released).
    fn holds(&self) -> bool {
        if self.suspended.get() && !self.run_once.replace(false) {
            self.ready.set(true);
            return true;
        }
        false
    }
}

/// The stand-in future of a gated thread: polls the thread's future unless it is held.
struct Gate(Rc<GateState>);

impl Future for Gate {
    type Output = ();
    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        let st = &*self.0;
        if st.holds() {
            return Poll::Pending;
        }
        match st.inner.borrow_mut().as_mut() {
            Some(Body::Thread(task)) => task.as_mut().poll(cx),
            _ => Poll::Pending,
        }
    }
}

impl Kernel {
    /// Run the activation of method `p` whose call is held ([`Bodies::held`]): by its
    /// gate unless the gate holds it; a killed method does nothing.
    #[cold]
    #[inline(never)]
    pub(crate) fn run_held_method(&self, p: ProcId) {
        let Some(st) = self.parked.borrow().get(&p).cloned() else {
            return;
        };
        if st.holds() {
            return;
        }
        let mut inner = st.inner.borrow_mut();
        if let Some(Body::Method(f)) = inner.as_mut() {
            self.method_started(p);
            f.call();
        }
    }
}

/// Gated processes by id.
pub(crate) type ParkedTable = BTreeMap<ProcId, Rc<GateState>>;

/// Builds a fresh future for a resettable process.
pub(crate) type Factory = Box<dyn Fn() -> Task>;

impl Kernel {
    /// Request control operation `op` on `p`.
    pub(crate) fn control(&self, p: super::ProcessId, op: Control) {
        // A process that ended and whose slot a later process took: nothing to do.
        let Some(p) = self.slot(p) else { return };
        if let Control::Disable | Control::Enable = op {
            // Only flags: effective at once.
            let mut s = self.sched.borrow_mut();
            if let Some(m) = s.meta.get_mut(p as usize) {
                m.set_disabled(op == Control::Disable);
                s.flags_set(p);
            }
            return;
        }
        self.controls.borrow_mut().push((p, op, self.current.get()));
        match self.tasks.try_borrow_mut() {
            // Outside a run: apply now.
            Ok(mut tasks) => {
                let mut none = Vec::new();
                self.apply_controls(&mut tasks, &mut none, 0);
            }
            Err(_) => self.urgent.set(URGENT),
        }
    }

    /// Whether `p` is suspended (or disabled, with `disabled`).
    pub(crate) fn is_parked(&self, p: ProcId, disabled: bool) -> bool {
        if disabled {
            return self.sched.borrow().meta[p as usize].disabled();
        }
        self.parked
            .borrow()
            .get(&p)
            .is_some_and(|x| x.suspended.get())
    }

    /// Whether synchronous reset is on for `p`.
    pub(crate) fn sync_reset_active(&self, p: ProcId) -> bool {
        self.sched.borrow().meta[p as usize].sync_reset
    }

    /// Register the factory that rebuilds `p`'s future on reset.
    pub(crate) fn set_factory(&self, p: ProcId, f: Factory) {
        let mut fs = self.factories.borrow_mut();
        let i = p as usize;
        if fs.len() <= i {
            fs.resize_with(i + 1, || None);
        }
        fs[i] = Some(f);
    }

    /// Apply the queued control requests (`cur[pos..]` is what is left of the current run
    /// list). Returns whether an immediate stop was requested.
    pub(crate) fn apply_controls(
        &self,
        tasks: &mut Bodies,
        cur: &mut Vec<ProcId>,
        pos: usize,
    ) -> bool {
        self.urgent.set(0);
        self.install_spawned(tasks);
        // Requests take processes one by one.
        self.expand_blocks(cur, pos);
        // Where the next process made runnable goes in `cur`.
        let mut ins = pos;
        loop {
            let ops = std::mem::take(&mut *self.controls.borrow_mut());
            if ops.is_empty() {
                break;
            }
            for (p, op, by) in ops {
                self.apply(tasks, cur, &mut ins, p, op, by);
            }
        }
        self.stop_now.replace(false)
    }

    fn apply(
        &self,
        tasks: &mut Bodies,
        cur: &mut Vec<ProcId>,
        ins: &mut usize,
        p: ProcId,
        op: Control,
        by: ProcId,
    ) {
        let pos = *ins;
        let i = p as usize;
        self.install_spawned(tasks);
        if i >= tasks.len() || self.sched.borrow().meta[i].done {
            return;
        }
        let gate = self.parked.borrow().get(&p).cloned();
        match op {
            Control::Kill => {
                self.parked.borrow_mut().remove(&p);
                self.forget_waits(p, cur, pos);
                let method = {
                    let mut s = self.sched.borrow_mut();
                    s.meta[i].done = true;
                    s.meta[i].method
                };
                let old = tasks.kill(i, method);
                drop(old);
                if let Some(g) = gate {
                    let inner = g.inner.borrow_mut().take();
                    drop(inner);
                }
                if let Some(te) = self.terminated_event_if_any(p) {
                    self.notify_immediate(te);
                }
            }
            Control::Reset if self.sched.borrow().meta[i].method => {
                // A method's reset clears its dynamic sensitivity and runs it now.
                self.forget_waits(p, cur, pos);
                self.make_runnable_now(cur, ins, p);
                self.notify_reset_event(p);
            }
            Control::Reset => {
                let fresh = match self.factories.borrow().get(i) {
                    Some(Some(f)) => f(),
                    _ => panic!("tlm: process {p} was not created resettable"),
                };
                self.forget_waits(p, cur, pos);
                match gate {
                    // Held: the fresh future runs once now, then is held again (a gate
                    // left from an earlier suspension that was resumed holds nothing).
                    Some(g) => {
                        let old = g.inner.borrow_mut().replace(Body::Thread(fresh));
                        drop(old);
                        g.ready.set(false);
                        g.run_once.set(g.suspended.get());
                    }
                    None => drop(std::mem::replace(&mut tasks.threads[i], fresh)),
                }
                self.make_runnable_now(cur, ins, p);
                self.notify_reset_event(p);
            }
            Control::Suspend => {
                let g = gate.unwrap_or_else(|| {
                    let g = Rc::new(GateState::default());
                    let body = match tasks.take_method(i) {
                        Some(f) => Body::Method(f),
                        None => {
                            let gate: Task = Box::pin(Gate(g.clone()));
                            Body::Thread(std::mem::replace(&mut tasks.threads[i], gate))
                        }
                    };
                    *g.inner.borrow_mut() = Some(body);
                    self.parked.borrow_mut().insert(p, g.clone());
                    g
                });
                g.suspended.set(true);
                if by == p && !self.sched.borrow().meta[i].method {
                    // A thread suspending itself runs on when resumed.
                    g.ready.set(true);
                }
            }
            Control::Resume => {
                let Some(g) = gate else { return };
                g.suspended.set(false);
                if g.ready.replace(false) {
                    // A method's held activation left it marked as scheduled (no further
                    // trigger queued it again): it runs now.
                    let mut sched = self.sched.borrow_mut();
                    if sched.meta[i].method {
                        sched.meta[i].set_scheduled(false);
                    }
                    drop(sched);
                    self.make_runnable_now(cur, ins, p);
                }
            }
            // Applied in `control`: a disabled process is not triggered by events; an
            // activation already due still runs, and enabling it does not make it runnable.
            Control::Disable | Control::Enable => {}
            Control::Yield => self.make_runnable_now(cur, ins, p),
        }
    }

    /// Invalidate every pending wake-up of `p`: its event waits (by moving its wait
    /// generation on) and the wake-ups queued by id (redirected to the idle process).
    fn forget_waits(&self, p: ProcId, cur: &mut [ProcId], pos: usize) {
        let idle = self.idle_process();
        for w in cur.iter_mut().skip(pos) {
            if *w == p {
                *w = idle;
            }
        }
        let mut guard = self.sched.borrow_mut();
        let s = &mut *guard;
        let m = &mut s.meta[p as usize];
        m.gen = m.gen.wrapping_add(1);
        m.set_dynamic(false);
        m.set_scheduled(false);
        m.static_waiting = false;
        let swap = |w: &mut u32| {
            if *w == p {
                *w = idle;
            }
        };
        s.runnable.iter_mut().for_each(swap);
        s.runnable_methods.iter_mut().for_each(swap);
        redirect_words(&mut s.next.words, p, idle);
        s.update_wakes.iter_mut().for_each(swap);
        for tag in s.timed.times.tags_mut() {
            if tag.is_inline() {
                if tag.a & !SINGLE == p {
                    tag.a = idle | SINGLE;
                }
                if tag.b != NO_SECOND && tag.b == p {
                    tag.b = idle;
                }
            } else {
                redirect_words(&mut s.timed.slab.batches[tag.a as usize].words, p, idle);
            }
        }
        drop(guard);
        if let Some(te) = self.aux.borrow().get(p as usize).and_then(|a| a.timeout) {
            self.cancel(te);
        }
    }

    /// A process that does nothing when run: stale wake-ups of a killed or reset process
    /// are redirected to it.
    fn idle_process(&self) -> ProcId {
        if let Some(p) = self.idle.get() {
            return p;
        }
        let p = self.add_process_with("tlm.idle", Body::Finished, true, true);
        self.sched.borrow_mut().meta[p as usize].done = true;
        self.idle.set(Some(p));
        p
    }

    /// `p` runs next in the current evaluation phase (right after the running process).
    fn make_runnable_now(&self, cur: &mut Vec<ProcId>, ins: &mut usize, p: ProcId) {
        let mut s = self.sched.borrow_mut();
        let m = &mut s.meta[p as usize];
        let method = m.method;
        if method {
            if m.scheduled() {
                return;
            }
            m.set_scheduled(true);
            s.flags_set(p);
        }
        if self.current.get() == NO_PROC && cur.is_empty() {
            if method {
                s.runnable_methods.push(p);
            } else {
                s.runnable.push(p);
            }
            self.attention.set(true);
        } else {
            let at = (*ins).min(cur.len());
            cur.insert(at, p);
            *ins = at + 1;
        }
    }

    /// Move the bodies of the processes created while `tasks` was borrowed into it.
    #[inline]
    pub(crate) fn install_spawned(&self, tasks: &mut Bodies) {
        if !self.has_spawned.replace(false) {
            return;
        }
        for (p, body) in self.spawned.borrow_mut().drain(..) {
            tasks.set(p, body);
        }
    }

    /// Stop the run right after the running process suspends (SystemC
    /// `SC_STOP_IMMEDIATE`).
    pub(crate) fn stop_immediately(&self) {
        self.stop_now.set(true);
        self.urgent.set(URGENT);
        self.stop.set(true);
        self.attention.set(true);
    }
}

/// Replace process id `p` by `idle` in batch words (event markers and their tokens kept).
fn redirect_words(words: &mut [u32], p: ProcId, idle: ProcId) {
    use super::batch::EVENT_MARK;
    let mut i = 0;
    while i < words.len() {
        if words[i] & EVENT_MARK != 0 {
            i += 2;
            continue;
        }
        if words[i] == p {
            words[i] = idle;
        }
        i += 1;
    }
}
