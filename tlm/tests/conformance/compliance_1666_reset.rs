//! Upstream `systemc/1666-2011-compliance`, the reset tests: `sync_reset` (`sync_reset_on`
//! and `sync_reset_off` on threads and a method, mixed with `reset`, `disable`, `enable`,
//! `suspend` and `resume`, and a method sensitive to a process's reset event).
//!
//! The C++ tests check with `sc_assert` and print only `Success`: each check here panics on
//! failure, and the flags the C++ `sc_main` asserts are compared at the end. A C++ `catch`
//! of the reset's unwinding is a guard dropped with the process's reset future; checks of
//! `sc_is_unwinding` have no counterpart (a reset here drops the future, nothing unwinds).

use std::cell::{Cell, RefCell};
use std::collections::BTreeSet;
use std::rc::Rc;

use tlm::{Event, ProcessId, SimTime};

use crate::harness::{check, Sc};

const NS: SimTime = SimTime::from_ns(1);

/// The flags a test sets (its `f0`, `f1`, ...), and the checks.
#[derive(Clone)]
struct Flags(Rc<RefCell<BTreeSet<u32>>>);

impl Flags {
    fn new() -> Flags {
        Flags(Rc::default())
    }
    /// `sc_assert(sc_time_stamp() == at); f = 1;`
    fn at(&self, sc: &Sc, what: &str, count: i32, at_ns: u64, f: u32) {
        assert_eq!(
            sc.h.now(),
            NS * at_ns,
            "{what} with count {count} at {}",
            sc.now()
        );
        self.0.borrow_mut().insert(f);
    }
    fn set(&self) -> Vec<u32> {
        self.0.borrow().iter().copied().collect()
    }
}

/// A process handle filled in once the process exists.
type Handle = Rc<Cell<Option<ProcessId>>>;

fn pid(h: &Handle) -> ProcessId {
    h.get().expect("process created")
}

/// Records the count and time when dropped while armed: the C++ `catch` of an unwinding.
struct Unwind {
    sc: Sc,
    count: Rc<Cell<i32>>,
    log: Rc<RefCell<Vec<(i32, SimTime)>>>,
    armed: bool,
}

impl Drop for Unwind {
    fn drop(&mut self) {
        if self.armed && !self.sc.finished.get() {
            self.log
                .borrow_mut()
                .push((self.count.get(), self.sc.h.now()));
        }
    }
}

/// sync_reset: a thread under synchronous reset (target1, with a method on its reset
/// event), a thread reset synchronously while its timed wait is pending (target2), and a
/// method with synchronous reset on (target3).
#[test]
fn sync_reset() {
    check(
        "systemc/1666-2011-compliance/sync_reset/golden/sync_reset.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = Event::new(&h, "m.ev");
            let count = Rc::new(Cell::new(1));
            let flags = Flags::new();
            let unwinds = Rc::new(RefCell::new(Vec::new()));
            let (t1, t2, t3): (Handle, Handle, Handle) = Default::default();

            let (hh, e) = (h.clone(), ev.clone());
            sim.spawn("m.ticker", async move {
                loop {
                    hh.wait(NS * 10).await;
                    e.notify();
                }
            });

            let (s, c, t1c, t2c, t3c) = (
                sc.clone(),
                count.clone(),
                t1.clone(),
                t2.clone(),
                t3.clone(),
            );
            sim.spawn("m.calling", async move {
                let h = s.h.clone();
                let (t1, t2, t3) = (pid(&t1c), pid(&t2c), pid(&t3c));
                let set = |n| c.set(n);
                set(1);
                h.wait(NS * 15).await; // target1 runs at 10 ns
                set(2);
                h.sync_reset_on(t1); // target1 does not run at 15 ns
                h.wait(NS * 10).await; // reset at 20 ns
                set(3);
                h.wait(NS * 10).await; // reset again at 30 ns
                set(4);
                h.sync_reset_off(t1); // does not run at 35 ns
                h.wait(NS * 10).await; // runs at 40 ns
                set(5);
                h.sync_reset_off(t1); // twice
                h.wait(NS * 10).await; // runs at 50 ns
                set(6);
                h.sync_reset_on(t1);
                h.disable(t1);
                h.wait(NS * 10).await; // does not run at 60 ns
                set(7);
                h.enable(t1); // does not run at 65 ns
                h.wait(NS * 10).await; // reset at 70 ns
                set(8);
                h.disable(t1);
                h.wait(NS * 10).await; // does not run at 80 ns
                set(9);
                h.sync_reset_off(t1);
                h.wait(NS * 10).await; // still disabled at 90 ns
                set(10);
                h.enable(t1);
                h.wait(NS * 10).await; // runs at 100 ns
                set(11);
                h.suspend(t1);
                h.wait(NS * 10).await; // does not run at 110 ns
                set(12);
                h.wait(NS * 10).await; // still suspended at 120 ns
                set(13);
                h.resume(t1); // runs at 125 ns
                h.wait(NS).await;
                set(14);
                h.wait(NS * 9).await; // runs again at 130 ns
                set(15);
                h.sync_reset_on(t1);
                h.wait(NS * 10).await; // reset at 140 ns
                set(16);
                h.sync_reset_off(t1);
                h.wait(NS * 10).await; // runs at 150 ns
                set(17);
                h.sync_reset_off(t1);
                h.wait(NS * 10).await; // runs at 160 ns
                set(18);
                h.sync_reset_on(t1);
                h.wait(NS * 10).await; // reset at 170 ns
                set(19);
                h.reset(t1); // reset at 175 ns, before this thread goes on
                h.yield_now().await;
                h.wait(SimTime::ZERO).await;
                set(20);
                h.wait(NS).await;
                h.reset(t1); // reset at 176 ns
                h.yield_now().await;
                set(21);
                h.reset(t1); // reset again at 176 ns
                h.yield_now().await;
                h.wait(NS).await;
                set(22);
                h.wait(NS * 8).await; // reset at 180 ns
                set(23);
                h.wait(NS * 10).await; // reset at 190 ns
                set(24);
                h.sync_reset_off(t1);
                h.wait(NS * 10).await; // runs at 200 ns
                set(25);
                h.wait(NS * 10).await; // runs at 210 ns
                set(26);
                h.reset(t1);
                h.yield_now().await;
                h.wait(SimTime::ZERO).await; // reset at 215 ns
                h.disable(t1); // closed down
                h.wait(NS * 300 - h.now()).await;
                set(27);
                h.resume(t2);
                h.wait(SimTime::ZERO).await;
                set(28);
                h.wait(NS * 15).await;
                set(29);
                h.sync_reset_on(t2);
                h.wait(NS * 10).await;
                h.sync_reset_off(t2);
                h.suspend(t2);
                h.wait(NS * 405 - h.now()).await;
                set(30);
                h.resume(t3);
                h.wait(SimTime::ZERO).await;
                set(31);
                h.wait(NS * 10).await;
                set(32);
                h.sync_reset_on(t3);
                h.wait(NS * 10).await;
                s.stop();
            });

            let (s, c, f, e) = (sc.clone(), count.clone(), flags.clone(), ev.clone());
            let target1 = h.process("m.target1").resettable(move || {
                let (s, c, f, e) = (s.clone(), c.clone(), f.clone(), e.clone());
                async move {
                    let started = |n, at, flag| f.at(&s, "target1 started", n, at, flag);
                    match c.get() {
                        1 => started(1, 0, 0),
                        2 => started(2, 20, 1),
                        3 => started(3, 30, 2),
                        7 => started(7, 70, 3),
                        15 => started(15, 140, 4),
                        18 => started(18, 170, 5),
                        19 => started(19, 175, 6),
                        20 => started(20, 176, 7),
                        21 => started(21, 176, 8),
                        22 => started(22, 180, 9),
                        23 => started(23, 190, 10),
                        26 => started(26, 215, 11),
                        n => panic!("target1 started with count {n} at {}", s.now()),
                    }
                    loop {
                        e.wait().await;
                        let awoke = |n, at, flag| f.at(&s, "target1 awoke", n, at, flag);
                        match c.get() {
                            1 => awoke(1, 10, 12),
                            4 => awoke(4, 40, 13),
                            5 => awoke(5, 50, 14),
                            10 => awoke(10, 100, 15),
                            13 => awoke(13, 125, 16),
                            14 => awoke(14, 130, 17),
                            16 => awoke(16, 150, 18),
                            17 => awoke(17, 160, 19),
                            24 => awoke(24, 200, 20),
                            25 => awoke(25, 210, 21),
                            n => panic!("target1 awoke with count {n} at {}", s.now()),
                        }
                    }
                }
            });
            t1.set(Some(target1));

            let (s, c, f) = (sc.clone(), count.clone(), flags.clone());
            h.process("m.reset_handler")
                .sensitive(&h.reset_event(target1))
                .dont_initialize()
                .method(move || {
                    let reset = |n, at, flag| f.at(&s, "reset_handler", n, at, flag);
                    match c.get() {
                        2 => reset(2, 20, 22),
                        3 => reset(3, 30, 23),
                        7 => reset(7, 70, 24),
                        15 => reset(15, 140, 27),
                        18 => reset(18, 170, 28),
                        19 => reset(19, 175, 29),
                        21 => reset(21, 176, 31),
                        22 => reset(22, 180, 32),
                        23 => reset(23, 190, 33),
                        26 => reset(26, 215, 34),
                        n => panic!("reset_handler with count {n} at {}", s.now()),
                    }
                });

            let (s, c, f, log) = (sc.clone(), count.clone(), flags.clone(), unwinds.clone());
            let target2 = h.process("m.target2").resettable(move || {
                let (s, c, f, log) = (s.clone(), c.clone(), f.clone(), log.clone());
                async move {
                    let h = s.h.clone();
                    if s.delta() == 0 {
                        // The C++ test suspends it here (not possible during elaboration).
                        h.suspend_self().await;
                    }
                    match c.get() {
                        27 => f.at(&s, "target2 started", 27, 300, 35),
                        29 => f.at(&s, "target2 started", 29, 320, 37),
                        n => panic!("target2 started with count {n} at {}", s.now()),
                    }
                    loop {
                        let mut unwind = Unwind {
                            sc: s.clone(),
                            count: c.clone(),
                            log: log.clone(),
                            armed: true,
                        };
                        h.wait(NS * 10).await;
                        unwind.armed = false;
                        match c.get() {
                            28 => f.at(&s, "target2 awoke", 28, 310, 36),
                            n => panic!("target2 awoke with count {n} at {}", s.now()),
                        }
                    }
                }
            });
            t2.set(Some(target2));

            let (s, c, f, me) = (sc.clone(), count.clone(), flags.clone(), t3.clone());
            let target3 = h.process("m.target3").sensitive(&ev).method(move || {
                if s.delta() == 0 {
                    s.h.suspend(pid(&me));
                }
                match c.get() {
                    1 => assert_eq!(s.h.now(), SimTime::ZERO, "target3 with count 1"),
                    30 => f.at(&s, "target3", 30, 405, 39),
                    31 => f.at(&s, "target3", 31, 410, 40),
                    32 => f.at(&s, "target3", 32, 420, 41),
                    n => panic!("target3 with count {n} at {}", s.now()),
                }
            });
            t3.set(Some(target3));

            sc.start(sim);
            for u in unwinds.borrow().iter() {
                assert_eq!(*u, (29, NS * 320), "target2 reset (count, time)");
            }
            if !unwinds.borrow().is_empty() {
                flags.0.borrow_mut().insert(38);
            }
            let want: Vec<u32> = (0..=24).chain(27..=29).chain(31..=41).collect();
            assert_eq!(flags.set(), want, "flags set");
            sc.line("");
            sc.line("Success");
        },
    );
}
