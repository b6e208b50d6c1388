//! Method calls: a method's closure as the kernel holds it ([`Call`]), and a method group's
//! table of its members' closures in runs of one closure type ([`GroupCalls`]), so that a
//! block calls each closure directly (a monomorphic, inlinable call) instead of through a
//! pointer.

use std::any::Any;
use std::cell::Cell;

use super::process::ProcId;

/// A method's closure, boxed with the knowledge of its type: it can move, unboxed, into a
/// method group's table ([`MethodCall::join`]).
pub(crate) trait MethodCall {
    /// One activation.
    fn call(&mut self);
    /// Move the closure into `table` as member `p`'s call (into the table's last run if it
    /// holds closures of the same type, else into a new run).
    fn join(self: Box<Self>, table: &mut GroupCalls, p: ProcId);
}

/// A method's call as the kernel holds it outside a group's table.
pub(crate) type Call = Box<dyn MethodCall>;

/// A method's closure `F` as a [`MethodCall`].
pub(crate) struct Closure<F>(pub(crate) F);

impl<F: FnMut() + 'static> MethodCall for Closure<F> {
    #[inline]
    fn call(&mut self) {
        (self.0)()
    }
    fn join(self: Box<Self>, table: &mut GroupCalls, p: ProcId) {
        let f = self.0;
        match table
            .runs
            .last_mut()
            .and_then(|r| r.as_any_mut().downcast_mut::<Run<F>>())
        {
            Some(run) => run.members.push((p, f)),
            None => table.push_run(Box::new(Run {
                members: vec![(p, f)],
            })),
        }
        table.len += 1;
    }
}

/// What a block's run needs of the kernel: the running process to set, the process-control
/// request to stop at, and the activation of a held member.
pub(crate) struct BlockCx<'a> {
    pub(crate) current: &'a Cell<ProcId>,
    /// 0, or above any count of members when a process-control request came.
    pub(crate) urgent: &'a Cell<usize>,
    /// Runs a member whose call is held (suspended or killed).
    pub(crate) held: &'a dyn Fn(ProcId),
}

/// Consecutive members of a group whose closures have one type ([`Run`]), or whose calls
/// are held ([`Held`]).
pub(crate) trait CallRun: Any {
    fn len(&self) -> usize;
    /// Member `at`'s process.
    fn proc(&self, at: usize) -> ProcId;
    /// Run the members from the last to the first until a process-control request comes;
    /// returns how many are left to run (the first ones).
    fn run(&mut self, cx: &BlockCx<'_>) -> usize;
    /// Member `at`'s call (`None` if held).
    fn call(&mut self, at: usize) -> Option<&mut dyn FnMut()>;
    /// Take member `at`'s call out (to hold it), with the members after it as a run of
    /// their own (this run keeps those before it); `None` if held.
    fn take(&mut self, at: usize) -> Option<(Call, Box<dyn CallRun>)>;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

/// A [`CallRun`] of closures of type `F`.
struct Run<F> {
    members: Vec<(ProcId, F)>,
}

impl<F: FnMut() + 'static> CallRun for Run<F> {
    fn len(&self) -> usize {
        self.members.len()
    }
    fn proc(&self, at: usize) -> ProcId {
        self.members[at].0
    }
    fn run(&mut self, cx: &BlockCx<'_>) -> usize {
        // One compare per call ends the loop at the run's start or at a process-control
        // request (`urgent` is then above any count).
        let mut rest = &mut self.members[..];
        while rest.len() > cx.urgent.get() {
            let Some(((p, f), front)) = std::mem::take(&mut rest).split_last_mut() else {
                break;
            };
            cx.current.set(*p);
            f();
            rest = front;
        }
        rest.len()
    }
    fn call(&mut self, at: usize) -> Option<&mut dyn FnMut()> {
        Some(&mut self.members[at].1)
    }
    fn take(&mut self, at: usize) -> Option<(Call, Box<dyn CallRun>)> {
        let mut tail = self.members.split_off(at);
        let (_, f) = tail.remove(0);
        Some((Box::new(Closure(f)), Box::new(Run { members: tail })))
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// A [`CallRun`] of members whose calls are held (suspended or killed methods): the only
/// way a member's call leaves the table.
struct Held {
    procs: Vec<ProcId>,
}

impl CallRun for Held {
    fn len(&self) -> usize {
        self.procs.len()
    }
    fn proc(&self, at: usize) -> ProcId {
        self.procs[at]
    }
    fn run(&mut self, cx: &BlockCx<'_>) -> usize {
        let mut rest = &self.procs[..];
        while rest.len() > cx.urgent.get() {
            let Some((&p, front)) = rest.split_last() else {
                break;
            };
            cx.current.set(p);
            (cx.held)(p);
            rest = front;
        }
        rest.len()
    }
    fn call(&mut self, _: usize) -> Option<&mut dyn FnMut()> {
        None
    }
    fn take(&mut self, _: usize) -> Option<(Call, Box<dyn CallRun>)> {
        None
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// The members of one method group with their calls, in registration order, in runs of one
/// closure type.
#[derive(Default)]
pub(crate) struct GroupCalls {
    runs: Vec<Box<dyn CallRun>>,
    /// The index of each run's first member.
    starts: Vec<u32>,
    /// The number of members.
    len: usize,
}

impl GroupCalls {
    pub(crate) fn len(&self) -> usize {
        self.len
    }
    fn push_run(&mut self, run: Box<dyn CallRun>) {
        self.starts
            .push(u32::try_from(self.len).expect("tlm: method group too large"));
        self.runs.push(run);
    }
    /// Add member `p` with its call (`None` if held).
    pub(crate) fn push(&mut self, p: ProcId, call: Option<Call>) {
        match call {
            Some(f) => f.join(self, p),
            None => {
                match self
                    .runs
                    .last_mut()
                    .and_then(|r| r.as_any_mut().downcast_mut::<Held>())
                {
                    Some(held) => held.procs.push(p),
                    None => self.push_run(Box::new(Held { procs: vec![p] })),
                }
                self.len += 1;
            }
        }
    }
    /// The run holding member `at` and the member's place in it.
    fn locate(&mut self, at: usize) -> (&mut dyn CallRun, usize) {
        let r = self.starts.partition_point(|&s| s as usize <= at) - 1;
        (&mut *self.runs[r], at - self.starts[r] as usize)
    }
    /// Member `at`'s call (`None` if held).
    pub(crate) fn call(&mut self, at: usize) -> Option<&mut dyn FnMut()> {
        let (run, i) = self.locate(at);
        run.call(i)
    }
    /// Take member `at`'s call out (to hold it): its run splits around it, the member
    /// going into a [`Held`] run of its own.
    pub(crate) fn take(&mut self, at: usize) -> Option<Call> {
        let r = self.starts.partition_point(|&s| s as usize <= at) - 1;
        let i = at - self.starts[r] as usize;
        let p = self.runs[r].proc(i);
        let (call, tail) = self.runs[r].take(i)?;
        self.runs.insert(r + 1, Box::new(Held { procs: vec![p] }));
        self.runs.insert(r + 2, tail);
        self.starts.clear();
        let mut start = 0u32;
        for run in &self.runs {
            self.starts.push(start);
            start += run.len() as u32;
        }
        Some(call)
    }
    /// Run every member, the last registered first, until a process-control request comes;
    /// returns how many are left to run (the first registered).
    #[inline]
    pub(crate) fn run(&mut self, cx: &BlockCx<'_>) -> usize {
        let mut r = self.runs.len();
        while r > 0 {
            r -= 1;
            let left = self.runs[r].run(cx);
            if left > 0 {
                return self.starts[r] as usize + left;
            }
        }
        0
    }
    /// The processes of members `..n`, in registration order.
    pub(crate) fn procs(&self, n: usize) -> Vec<ProcId> {
        let mut out = Vec::with_capacity(n);
        for run in &self.runs {
            for at in 0..run.len() {
                if out.len() == n {
                    return out;
                }
                out.push(run.proc(at));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    type Log = Rc<RefCell<Vec<ProcId>>>;

    fn a(log: &Log, p: ProcId) -> Call {
        let l = log.clone();
        Box::new(Closure(move || l.borrow_mut().push(p)))
    }
    fn b(log: &Log, p: ProcId) -> Call {
        let l = log.clone();
        Box::new(Closure(move || l.borrow_mut().push(p + 100)))
    }
    /// A member that makes a process-control request (sets `urgent`).
    fn stopper(log: &Log, p: ProcId, urgent: &Rc<Cell<usize>>) -> Call {
        let (l, u) = (log.clone(), urgent.clone());
        Box::new(Closure(move || {
            l.borrow_mut().push(p + 200);
            u.set(usize::MAX);
        }))
    }

    /// Runs the table: the calls made (held members as `1000 + p`) and the members left.
    fn run(t: &mut GroupCalls, log: &Log, urgent: &Cell<usize>) -> (Vec<ProcId>, usize) {
        log.borrow_mut().clear();
        let current = Cell::new(u32::MAX);
        let held = |p: ProcId| log.borrow_mut().push(p + 1000);
        let left = t.run(&BlockCx {
            current: &current,
            urgent,
            held: &held,
        });
        (log.borrow().clone(), left)
    }

    #[test]
    fn runs_of_one_type_run_from_the_last_member_and_split_around_a_held_one() {
        let log: Log = Rc::default();
        let urgent = Rc::new(Cell::new(0));
        let mut t = GroupCalls::default();
        t.push(0, Some(a(&log, 0)));
        t.push(1, Some(a(&log, 1)));
        t.push(2, Some(b(&log, 2)));
        t.push(3, None);
        t.push(4, None);
        t.push(5, Some(a(&log, 5)));
        // Runs: a a | b | held held | a.
        assert_eq!((t.runs.len(), t.len()), (4, 6));
        assert_eq!(t.procs(6), [0, 1, 2, 3, 4, 5]);
        assert_eq!(t.procs(2), [0, 1]);
        let all = run(&mut t, &log, &urgent);
        assert_eq!(all, (vec![5, 1004, 1003, 102, 1, 0], 0));
        // Holding member 1 splits the first run: a | held | (empty) | b | held held | a.
        assert!(t.take(1).is_some());
        assert!(t.take(1).is_none());
        assert!(t.call(1).is_none());
        assert!(t.call(0).is_some() && t.call(2).is_some());
        assert_eq!(t.procs(6), [0, 1, 2, 3, 4, 5]);
        let all = run(&mut t, &log, &urgent);
        assert_eq!(all, (vec![5, 1004, 1003, 102, 1001, 0], 0));
        // The last member of a run held: the run keeps the others.
        assert!(t.take(5).is_some());
        let all = run(&mut t, &log, &urgent);
        assert_eq!(all, (vec![1005, 1004, 1003, 102, 1001, 0], 0));
        // A member that makes a process-control request: the members before it are left.
        t.push(6, Some(b(&log, 6)));
        t.push(7, Some(stopper(&log, 7, &urgent)));
        t.push(8, Some(b(&log, 8)));
        assert_eq!(t.procs(9), [0, 1, 2, 3, 4, 5, 6, 7, 8]);
        assert_eq!(run(&mut t, &log, &urgent), (vec![108, 207], 7));
        // A request pending before the run: nothing runs, every member is left.
        assert_eq!(run(&mut t, &log, &urgent), (vec![], 9));
        urgent.set(0);
        let all = run(&mut t, &log, &urgent);
        assert_eq!(all.0, [108, 207]);
        urgent.set(0);
        // A taken call still runs (as the kernel runs a held method, by its gate).
        let mut f = t.take(7).expect("a call");
        f.call();
        assert_eq!(*log.borrow(), [108, 207, 207]);
        urgent.set(0);
        let all = run(&mut t, &log, &urgent);
        assert_eq!(
            all,
            (vec![108, 1007, 106, 1005, 1004, 1003, 102, 1001, 0], 0)
        );
    }
}
