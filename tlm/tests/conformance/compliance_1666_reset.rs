//! Upstream `systemc/1666-2011-compliance`, the reset tests: `sync_reset` (`sync_reset_on`
//! and `sync_reset_off` on threads and a method, mixed with `reset`, `disable`, `enable`,
//! `suspend` and `resume`, and a method sensitive to a process's reset event),
//! `async_reset` (asynchronous and synchronous reset signals on clocked threads, a thread and
//! a method) `proc_ctrl` (reset and kill against suspend and disable) and `proc_ctrl_priority` (which
//! of suspend, disable, synchronous reset and reset wins).
//!
//! The C++ tests check with `sc_assert` and print only `Success`: each check here panics on
//! failure, and the flags the C++ `sc_main` asserts are compared at the end. A C++ `catch`
//! of the reset's unwinding is a guard dropped with the process's reset future; checks of
//! `sc_is_unwinding` have no counterpart (a reset here drops the future, nothing unwinds).

use std::cell::{Cell, RefCell};
use std::collections::BTreeSet;
use std::rc::Rc;

use tlm::{Event, ProcessId, Signal, SimTime};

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

/// A `switch (count)` of the async_reset test: for each count, the time in ns (or, with
/// `Delta`, the delta count) the process must run at, and the flag it sets.
#[derive(Clone, Copy)]
enum At {
    Ns(u64),
    Delta(u64),
}

fn expect(sc: &Sc, flags: &Flags, what: &str, table: &[(i32, At, u32)], count: i32) {
    let Some(&(_, at, f)) = table.iter().find(|(n, _, _)| *n == count) else {
        panic!("{what} with count {count} at {}", sc.now());
    };
    match at {
        At::Ns(ns) => flags.at(sc, what, count, ns, f),
        At::Delta(d) => {
            assert_eq!(sc.delta(), d, "{what} with count {count}: delta count");
            flags.0.borrow_mut().insert(f);
        }
    }
}

/// async_reset: clocked threads, a thread and a method with an asynchronous reset signal,
/// reset while disabled, clocked with the reset active, under `sync_reset_on`; then a
/// clocked thread and a thread (both disabled during elaboration) with three asynchronous
/// and three synchronous reset signals.
#[test]
fn async_reset() {
    use At::{Delta, Ns};
    check(
        "systemc/1666-2011-compliance/async_reset/golden/async_reset.log",
        |sim, sc| {
            let h = sim.handle();
            let sig = |n: &str| Signal::new(&h, &format!("top.{n}"), false);
            let (clk, areset) = (sig("clk"), sig("areset"));
            let (areset1, areset2, areset3) = (sig("areset1"), sig("areset2"), sig("areset3"));
            let (sreset1, sreset2, sreset3) = (sig("sreset1"), sig("sreset2"), sig("sreset3"));
            let count = Rc::new(Cell::new(0));
            let flags = Flags::new();
            let (ct, t, m, ct2, t2): (Handle, Handle, Handle, Handle, Handle) = Default::default();

            let (s, c) = (sc.clone(), count.clone());
            let (hc, k, ar) = (ct.clone(), clk.clone(), areset.clone());
            let (hct2, ht2) = (ct2.clone(), t2.clone());
            let (a1, a2, a3) = (areset1.clone(), areset2.clone(), areset3.clone());
            let (s1, s2, s3) = (sreset1.clone(), sreset2.clone(), sreset3.clone());
            let (ht, hm) = (t.clone(), m.clone());
            sim.spawn("top.ctrl", async move {
                let h = s.h.clone();
                let group = || [pid(&hc), pid(&ht), pid(&hm)];
                let (ct2, t2) = (pid(&hct2), pid(&ht2));
                let clock = || k.write(!k.read());
                let w1 = || h.wait(NS);
                let until = |ns: u64| h.wait(NS * ns - h.now());
                assert_eq!(s.delta(), 0);
                clock();
                h.wait(SimTime::ZERO).await;
                h.wait(SimTime::ZERO).await;
                c.set(1);
                clock();
                w1().await;
                c.set(2);
                clock();
                h.wait(NS * 10).await;
                c.set(3);
                clock();
                until(20).await;
                c.set(4);
                ar.write(true);
                w1().await;
                c.set(5);
                ar.write(false);
                w1().await;
                c.set(6);
                clock();
                until(30).await;
                c.set(7);
                ar.write(true);
                w1().await;
                c.set(8);
                clock(); // clocked while the asynchronous reset is active
                w1().await;
                c.set(9);
                clock();
                w1().await;
                c.set(10);
                ar.write(false);
                w1().await;
                c.set(11);
                ar.write(true);
                w1().await;
                c.set(12);
                ar.write(false);
                until(40).await;
                c.set(13);
                group().into_iter().for_each(|p| h.sync_reset_on(p));
                w1().await;
                c.set(14);
                clock();
                w1().await;
                c.set(15);
                group().into_iter().for_each(|p| h.sync_reset_off(p));
                until(50).await;
                c.set(16);
                group().into_iter().for_each(|p| h.disable(p));
                w1().await;
                c.set(17);
                clock();
                w1().await;
                c.set(18);
                group().into_iter().for_each(|p| h.sync_reset_on(p));
                clock();
                w1().await;
                c.set(19);
                group().into_iter().for_each(|p| h.enable(p));
                clock();
                w1().await;
                c.set(20);
                group().into_iter().for_each(|p| h.sync_reset_off(p));
                clock();
                until(60).await;
                c.set(21);
                group().into_iter().for_each(|p| h.disable(p));
                w1().await;
                c.set(22);
                ar.write(true);
                w1().await;
                c.set(23);
                clock();
                w1().await;
                c.set(24);
                ar.write(false);
                w1().await;
                c.set(25);
                clock();
                w1().await;
                c.set(26);
                ar.write(true);
                w1().await;
                c.set(27);
                group().into_iter().for_each(|p| h.enable(p));
                w1().await;
                c.set(28);
                clock();
                w1().await;
                c.set(29);
                ar.write(false);
                until(100).await;

                // Several reset signals.
                let clock2 = || async {
                    k.write(false);
                    h.wait(NS * 5).await;
                    k.write(true);
                    h.wait(NS * 5).await;
                };
                let both = |f: &dyn Fn(ProcessId)| {
                    f(ct2);
                    f(t2);
                };
                c.set(30);
                group().into_iter().for_each(|p| h.disable(p));
                both(&|p| h.enable(p));
                clock2().await;
                c.set(31);
                clock2().await;
                c.set(32);
                s1.write(true);
                clock2().await;
                c.set(33);
                s2.write(true);
                s3.write(true);
                clock2().await;
                c.set(34);
                s1.write(false);
                s2.write(false);
                clock2().await;
                c.set(35);
                s3.write(false);
                clock2().await;
                c.set(36);
                for a in [&a1, &a2, &a3] {
                    a.write(true);
                }
                h.wait(SimTime::ZERO).await;
                c.set(37);
                clock2().await;
                c.set(38);
                for r in [&s1, &s2, &s3] {
                    r.write(true);
                }
                both(&|p| h.sync_reset_on(p));
                clock2().await;
                c.set(39);
                for r in [&a1, &a2, &a3, &s1, &s2, &s3] {
                    r.write(false);
                }
                clock2().await;
                c.set(40);
                both(&|p| h.sync_reset_off(p));
                clock2().await;
                c.set(41);
                s2.write(true);
                both(&|p| h.sync_reset_on(p));
                clock2().await;
                c.set(42);
                a2.write(true);
                h.wait(SimTime::ZERO).await;
                c.set(43);
                clock2().await;
                c.set(44);
                s2.write(false);
                both(&|p| h.sync_reset_off(p));
                clock2().await;
                c.set(45);
                for r in [&a1, &a2, &a3, &s1, &s2, &s3] {
                    r.write(false);
                }
                clock2().await;
                c.set(46);
                both(&|p| h.reset(p));
                h.wait(SimTime::ZERO).await;
                c.set(47);
                clock2().await;
            });

            /// A resettable thread: `called` when it starts, `awoke` after each wait.
            type Table = &'static [(i32, At, u32)];
            let thread =
                |name: &'static str, called: Table, awoke: Table, wait_on: Option<Event>| {
                    let (s, c, f) = (sc.clone(), count.clone(), flags.clone());
                    move || {
                        let (s, c, f, wait_on) = (s.clone(), c.clone(), f.clone(), wait_on.clone());
                        async move {
                            expect(&s, &f, &format!("{name} called"), called, c.get());
                            loop {
                                match &wait_on {
                                    Some(e) => e.wait().await,
                                    None => s.h.wait_sensitive().await,
                                }
                                expect(&s, &f, &format!("{name} awoke"), awoke, c.get());
                            }
                        }
                    }
                };
            let ct_called: Table = &[
                (0, Delta(1), 1),
                (4, Ns(20), 2),
                (7, Ns(30), 3),
                (8, Ns(31), 4),
                (9, Ns(32), 5),
                (11, Ns(34), 6),
                (14, Ns(41), 7),
                (19, Ns(53), 8),
                (22, Ns(61), 9),
                (26, Ns(65), 11),
                (28, Ns(67), 12),
            ];
            let ct_awoke: Table = &[
                (1, Delta(3), 13),
                (2, Ns(1), 14),
                (3, Ns(11), 15),
                (6, Ns(22), 16),
                (20, Ns(54), 17),
            ];
            let p = h
                .process("top.CT")
                .sensitive(clk.changed())
                .dont_initialize()
                .async_reset_signal(&areset, true)
                .resettable(thread("CT", ct_called, ct_awoke, None));
            ct.set(Some(p));

            let t_called: Table = &[
                (0, Delta(0), 18),
                (4, Ns(20), 19),
                (7, Ns(30), 20),
                (8, Ns(31), 21),
                (9, Ns(32), 22),
                (11, Ns(34), 23),
                (14, Ns(41), 24),
                (19, Ns(53), 25),
                (22, Ns(61), 26),
                (26, Ns(65), 28),
                (28, Ns(67), 29),
            ];
            let t_awoke: Table = &[
                (0, Delta(1), 30),
                (1, Delta(3), 31),
                (2, Ns(1), 32),
                (3, Ns(11), 33),
                (6, Ns(22), 34),
                (20, Ns(54), 35),
            ];
            let p = h
                .process("top.T")
                .async_reset_signal(&areset, true)
                .resettable(thread("T", t_called, t_awoke, Some(clk.changed().clone())));
            t.set(Some(p));

            let m_table: Table = &[
                (0, Delta(1), 36),
                (1, Delta(3), 37),
                (2, Ns(1), 38),
                (3, Ns(11), 39),
                (4, Ns(20), 83),
                (6, Ns(22), 40),
                (7, Ns(30), 84),
                (8, Ns(31), 41),
                (9, Ns(32), 42),
                (11, Ns(34), 85),
                (14, Ns(41), 43),
                (19, Ns(53), 44),
                (20, Ns(54), 45),
                (22, Ns(61), 26),
                (26, Ns(65), 86),
                (28, Ns(67), 46),
            ];
            let (s, c, f) = (sc.clone(), count.clone(), flags.clone());
            let p = h
                .process("top.M")
                .sensitive(clk.changed())
                .dont_initialize()
                .async_reset_signal(&areset, true)
                .resettable_method(move || expect(&s, &f, "M", m_table, c.get()));
            m.set(Some(p));

            let posedge = clk.posedge_event();
            fn with_resets<'a>(
                mut b: tlm::ProcessBuilder<'a>,
                asynchronous: [&Signal<bool>; 3],
                synchronous: [&Signal<bool>; 3],
            ) -> tlm::ProcessBuilder<'a> {
                for r in asynchronous {
                    b = b.async_reset_signal(r, true);
                }
                for r in synchronous {
                    b = b.reset_signal(r, true);
                }
                b
            }
            let asynchronous = [&areset1, &areset2, &areset3];
            let synchronous = [&sreset1, &sreset2, &sreset3];
            let called = |base: u32| -> Vec<(i32, At, u32)> {
                [
                    (30, 105, 47),
                    (32, 125, 51),
                    (33, 135, 53),
                    (34, 145, 55),
                    (36, 160, 59),
                    (37, 165, 61),
                    (38, 175, 63),
                    (39, 185, 65),
                    (41, 205, 69),
                    (42, 210, 71),
                    (43, 215, 73),
                    (44, 225, 75),
                    (46, 240, 79),
                ]
                .map(|(n, ns, f)| (n, Ns(ns), f + base))
                .to_vec()
            };
            let awoke = |base: u32| -> Vec<(i32, At, u32)> {
                [
                    (31, 115, 49),
                    (35, 155, 57),
                    (40, 195, 67),
                    (45, 235, 77),
                    (47, 245, 81),
                ]
                .map(|(n, ns, f)| (n, Ns(ns), f + base))
                .to_vec()
            };
            let leak = |v: Vec<(i32, At, u32)>| -> Table { Vec::leak(v) };
            let p = with_resets(
                h.process("top.CT2").sensitive(&posedge).dont_initialize(),
                asynchronous,
                synchronous,
            )
            .resettable(thread("CT2", leak(called(0)), leak(awoke(0)), None));
            h.disable(p);
            ct2.set(Some(p));
            let p = with_resets(
                h.process("top.T2").sensitive(&posedge),
                asynchronous,
                synchronous,
            )
            .resettable(thread("T2", leak(called(1)), leak(awoke(1)), None));
            h.disable(p);
            t2.set(Some(p));

            sc.start(sim);
            let want: Vec<u32> = (1..=9).chain(11..=26).chain(28..=86).collect();
            assert_eq!(flags.set(), want, "flags set");
            sc.line("");
            sc.line("Success");
        },
    );
}

/// Records the count, the time and whether the process was killed (not reset) when dropped
/// while armed: the C++ `catch` of an unwinding, with `is_reset()`.
struct Unwound {
    sc: Sc,
    me: ProcessId,
    count: Rc<Cell<i32>>,
    log: Rc<RefCell<Vec<(i32, u64, bool)>>>,
    armed: bool,
}

impl Drop for Unwound {
    fn drop(&mut self) {
        if self.armed && !self.sc.finished.get() {
            let killed = self.sc.h.is_done(self.me);
            let ns = self.sc.h.now().as_ps() / 1000;
            self.log.borrow_mut().push((self.count.get(), ns, killed));
        }
    }
}

/// proc_ctrl: a thread waiting on a 10 ns event, reset while suspended and while disabled
/// (a reset runs it all the same), suspended while disabled, killed while suspended.
#[test]
fn proc_ctrl() {
    check(
        "systemc/1666-2011-compliance/proc_ctrl/golden/proc_ctrl.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = Event::new(&h, "top.ev");
            let count = Rc::new(Cell::new(0));
            let flags = Flags::new();
            let unwinds = Rc::new(RefCell::new(Vec::new()));
            let t1: Handle = Handle::default();

            let e = ev.clone();
            h.process("top.gen")
                .sensitive(&ev)
                .method(move || e.notify_after(NS * 10));

            let (s, c, t) = (sc.clone(), count.clone(), t1.clone());
            sim.spawn("top.ctrl", async move {
                let h = s.h.clone();
                let t1 = pid(&t);
                // SystemC's reset() runs the target before the caller goes on.
                let reset = || async {
                    h.reset(t1);
                    h.yield_now().await;
                };
                h.wait(SimTime::ZERO).await;
                c.set(1);
                h.wait(NS * 15).await;
                c.set(2);
                h.suspend(t1);
                h.wait(NS * 20).await;
                c.set(3);
                reset().await; // reset takes priority over suspend
                h.wait(NS * 20).await;
                c.set(4);
                reset().await;
                h.wait(NS * 20).await;
                c.set(5);
                h.resume(t1);
                h.wait(SimTime::ZERO).await;
                c.set(6);
                h.wait(NS * 10).await;
                c.set(7);
                h.wait(NS * 10).await;
                c.set(8);
                reset().await;
                c.set(9);
                h.wait(NS * 10).await;
                c.set(10);
                h.wait(NS * 10).await;
                c.set(11);
                h.disable(t1);
                h.wait(NS * 20).await;
                c.set(12);
                reset().await; // reset takes priority over enable
                c.set(13);
                h.wait(NS * 20).await;
                c.set(14);
                reset().await;
                c.set(15);
                h.wait(NS * 20).await;
                c.set(16);
                h.enable(t1);
                h.wait(SimTime::ZERO).await;
                c.set(17);
                h.wait(NS * 10).await;
                c.set(18);
                h.wait(NS * 10).await;
                c.set(19);
                h.disable(t1);
                h.wait(SimTime::ZERO).await;
                c.set(20);
                h.wait(NS * 20).await;
                c.set(21);
                h.suspend(t1);
                h.wait(NS * 20).await;
                c.set(22);
                h.enable(t1);
                h.wait(SimTime::ZERO).await;
                c.set(23);
                h.wait(NS * 20).await;
                c.set(24);
                h.resume(t1);
                h.wait(SimTime::ZERO).await;
                c.set(25);
                h.wait(NS * 10).await;
                c.set(26);
                h.wait(NS * 10).await;
                c.set(27);
                h.suspend(t1);
                c.set(28);
                h.wait(NS * 20).await;
                c.set(29);
                h.kill(t1); // kill takes priority over suspend
                h.wait(NS * 20).await;
                c.set(30);
                h.resume(t1);
                h.wait(NS * 20).await;
                c.set(31);
                s.stop();
            });

            let (s, c, f, e, log, me) = (
                sc.clone(),
                count.clone(),
                flags.clone(),
                ev.clone(),
                unwinds.clone(),
                t1.clone(),
            );
            let target = h.process("top.target").resettable(move || {
                let (s, c, f, e, log, me) = (
                    s.clone(),
                    c.clone(),
                    f.clone(),
                    e.clone(),
                    log.clone(),
                    me.clone(),
                );
                async move {
                    let started = |n, at, flag| f.at(&s, "target started", n, at, flag);
                    match c.get() {
                        0 => started(0, 0, 1),
                        3 => started(3, 35, 3),
                        4 => started(4, 55, 4),
                        8 => started(8, 95, 8),
                        12 => started(12, 135, 11),
                        14 => started(14, 155, 12),
                        n => panic!("target started with count {n} at {}", s.now()),
                    }
                    loop {
                        let mut unwind = Unwound {
                            sc: s.clone(),
                            me: pid(&me),
                            count: c.clone(),
                            log: log.clone(),
                            armed: true,
                        };
                        e.wait().await;
                        unwind.armed = false;
                        let awoke = |n, at, flag| f.at(&s, "target awoke", n, at, flag);
                        match c.get() {
                            1 => awoke(1, 10, 2),
                            5 => awoke(5, 75, 5),
                            6 => awoke(6, 80, 6),
                            7 => awoke(7, 90, 7),
                            9 => awoke(9, 100, 9),
                            10 => awoke(10, 110, 10),
                            17 => awoke(17, 180, 13),
                            18 => awoke(18, 190, 14),
                            24 => awoke(24, 255, 15),
                            25 => awoke(25, 260, 16),
                            26 => awoke(26, 270, 17),
                            n => panic!("target awoke with count {n} at {}", s.now()),
                        }
                    }
                }
            });
            t1.set(Some(target));

            sc.start(sim);
            // The unwindings: (count, ns, killed) and their flags.
            let want = [
                (3, 35, false, 18),
                (4, 55, false, 19),
                (8, 95, false, 20),
                (12, 135, false, 21),
                (14, 155, false, 22),
                (29, 295, true, 23),
            ];
            assert_eq!(
                *unwinds.borrow(),
                want.map(|(n, ns, k, _)| (n, ns, k)),
                "unwindings (count, ns, killed)"
            );
            for (n, _, killed, flag) in want {
                flags.0.borrow_mut().insert(flag);
                if n == 29 && killed {
                    flags.0.borrow_mut().insert(24);
                }
            }
            let want: Vec<u32> = (1..=24).collect();
            assert_eq!(flags.set(), want, "flags set");
            sc.line("");
            sc.line("Success");
        },
    );
}

/// proc_ctrl_priority: which of suspend, disable, synchronous reset and reset wins when
/// they are combined on a thread waiting on an event (and repeated requests change
/// nothing).
#[test]
fn proc_ctrl_priority() {
    check(
        "systemc/1666-2011-compliance/proc_ctrl_priority/golden/proc_ctrl_priority.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = Event::new(&h, "top.ev");
            let count = Rc::new(Cell::new(0));
            let flags = Flags::new();
            let t: Handle = Handle::default();

            let (s, c, th, e) = (sc.clone(), count.clone(), t.clone(), ev.clone());
            sim.spawn("top.calling", async move {
                let h = s.h.clone();
                let t = pid(&th);
                let set = |n| c.set(n);
                let ev5 = || e.notify_after(NS * 5);
                let w = |ns: u64| h.wait(NS * ns);
                let until = |ns: u64| h.wait(NS * ns - h.now());
                let reset = || async {
                    h.reset(t);
                    h.yield_now().await;
                };
                set(0);
                h.wait(SimTime::ZERO).await;
                set(1);
                ev5();
                w(10).await;
                set(2);
                ev5();
                h.disable(t);
                w(10).await;
                set(3);
                ev5();
                h.disable(t);
                h.disable(t);
                h.resume(t);
                h.resume(t);
                h.sync_reset_off(t);
                h.sync_reset_off(t);
                w(10).await;
                set(4);
                ev5();
                h.enable(t);
                w(10).await;
                set(5);
                ev5();
                h.enable(t);
                h.enable(t);
                h.sync_reset_off(t);
                h.sync_reset_off(t);
                w(10).await;
                set(6);
                ev5();
                reset().await;
                h.wait(SimTime::ZERO).await;
                set(7);
                until(100).await;
                set(8);
                ev5();
                h.disable(t);
                w(10).await;
                set(9);
                ev5();
                reset().await;
                w(10).await;
                set(10);
                ev5();
                reset().await;
                w(10).await;
                set(11);
                ev5();
                h.enable(t);
                until(200).await;
                set(12);
                ev5();
                h.suspend(t);
                w(10).await;
                set(13);
                h.suspend(t);
                h.suspend(t);
                h.enable(t);
                h.enable(t);
                h.sync_reset_off(t);
                h.sync_reset_off(t);
                w(10).await;
                set(14);
                h.resume(t);
                w(10).await;
                set(15);
                ev5();
                h.resume(t);
                h.resume(t);
                h.enable(t);
                h.enable(t);
                h.sync_reset_off(t);
                h.sync_reset_off(t);
                w(10).await;
                set(16);
                e.notify();
                h.resume(t);
                h.resume(t);
                h.disable(t);
                h.disable(t);
                h.enable(t);
                h.enable(t);
                h.suspend(t);
                w(10).await;
                set(17);
                h.suspend(t);
                h.suspend(t);
                h.enable(t);
                h.enable(t);
                h.sync_reset_off(t);
                h.sync_reset_off(t);
                w(10).await;
                set(18);
                h.resume(t);
                until(300).await;
                set(19);
                e.notify();
                ev5();
                h.disable(t);
                h.disable(t);
                w(5).await;
                h.disable(t);
                h.resume(t);
                h.resume(t);
                w(5).await;
                set(20);
                ev5();
                h.enable(t);
                h.enable(t);
                h.wait(SimTime::ZERO).await;
                set(21);
                w(10).await;
                set(22);
                ev5();
                h.suspend(t);
                w(10).await;
                set(23);
                reset().await;
                ev5();
                w(10).await;
                set(24);
                reset().await;
                ev5();
                w(10).await;
                set(25);
                h.resume(t);
                until(400).await;
                set(26);
                e.notify();
                reset().await;
                w(10).await;
                set(27);
                e.notify();
                h.suspend(t);
                w(10).await;
                set(28);
                reset().await;
                w(10).await;
                h.resume(t);
                until(500).await;
                set(29);
                h.sync_reset_on(t);
                h.sync_reset_on(t);
                w(10).await;
                set(30);
                e.notify();
                w(10).await;
                set(31);
                h.resume(t);
                h.resume(t);
                h.enable(t);
                h.enable(t);
                h.sync_reset_on(t);
                h.sync_reset_on(t);
                w(10).await;
                set(32);
                e.notify();
                w(10).await;
                set(33);
                e.notify();
                h.disable(t);
                w(10).await;
                set(34);
                e.notify();
                w(10).await;
                set(35);
                h.enable(t);
                e.notify();
                w(10).await;
                set(36);
                h.disable(t);
                h.disable(t);
                e.notify();
                e.notify();
                w(10).await;
                set(37);
                h.sync_reset_off(t);
                h.sync_reset_off(t);
                w(10).await;
                set(38);
                h.enable(t);
                w(10).await;
                set(39);
                e.notify();
                until(700).await;
                s.stop();
            });

            let (s, c, f, e) = (sc.clone(), count.clone(), flags.clone(), ev.clone());
            let target = h.process("top.target").resettable(move || {
                let (s, c, f, e) = (s.clone(), c.clone(), f.clone(), e.clone());
                async move {
                    let started = |n, at, flag| f.at(&s, "target started", n, at, flag);
                    match c.get() {
                        0 => started(0, 0, 1),
                        6 => started(6, 50, 5),
                        9 => started(9, 110, 7),
                        10 => started(10, 120, 8),
                        23 => started(23, 330, 15),
                        24 => started(24, 340, 16),
                        26 => started(26, 400, 18),
                        28 => started(28, 420, 19),
                        30 => started(30, 510, 20),
                        32 => started(32, 530, 21),
                        33 => started(33, 540, 22),
                        35 => started(35, 560, 23),
                        n => panic!("target started with count {n} at {}", s.now()),
                    }
                    loop {
                        e.wait().await;
                        let awoke = |n, at, flag| f.at(&s, "target awoke", n, at, flag);
                        match c.get() {
                            1 => awoke(1, 5, 2),
                            4 => awoke(4, 35, 3),
                            5 => awoke(5, 45, 4),
                            7 => awoke(7, 55, 6),
                            11 => awoke(11, 135, 9),
                            14 => awoke(14, 220, 10),
                            15 => awoke(15, 235, 11),
                            18 => awoke(18, 260, 12),
                            19 => awoke(19, 300, 13),
                            21 => awoke(21, 315, 14),
                            25 => awoke(25, 350, 17),
                            39 => awoke(39, 600, 24),
                            n => panic!("target awoke with count {n} at {}", s.now()),
                        }
                    }
                }
            });
            t.set(Some(target));

            sc.start(sim);
            let want: Vec<u32> = (1..=24).collect();
            assert_eq!(flags.set(), want, "flags set");
            sc.line("");
            sc.line("Success");
        },
    );
}
