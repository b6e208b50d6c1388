//! Upstream `systemc/1666-2011-compliance`: the features IEEE 1666-2011 added or changed.

use std::cell::Cell;
use std::rc::Rc;

use tlm::{Event, EventAndList, EventOrList, Signal, SimTime};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// event_list: threads waiting on or-lists of signal events, and-lists and or-lists built
/// in every way, a method with `next_trigger` on combined lists.
#[test]
fn event_list() {
    check(
        "systemc/1666-2011-compliance/event_list/golden/event_list.log",
        |sim, sc| {
            let h = sim.handle();
            let sigs: Vec<Signal<i32>> = (1..=3)
                .map(|i| Signal::new(&h, &format!("top.sig{i}"), 0))
                .collect();
            let show = {
                let sigs = sigs.clone();
                move || format!("{}{}{}", sigs[0].read(), sigs[1].read(), sigs[2].read())
            };
            // Mod::T1 waits on the list of all its ports' events, T2 on the first two.
            let mut all = EventOrList::new(sigs[0].changed());
            for s in &sigs[1..] {
                all |= s.changed();
            }
            assert_eq!(all.len(), 3);
            let (s, show1) = (sc.clone(), show.clone());
            sim.spawn("top.m.T1", async move {
                loop {
                    all.wait().await;
                    s.line(format!(
                        "M::T1 awoke with {} at {} on list",
                        show1(),
                        s.now()
                    ));
                }
            });
            let (s, show2, sg) = (sc.clone(), show.clone(), sigs.clone());
            sim.spawn("top.m.T2", async move {
                loop {
                    (sg[0].changed() | sg[1].changed()).wait().await;
                    s.line(format!(
                        "M::T2 awoke with {} at {} on list",
                        show2(),
                        s.now()
                    ));
                }
            });
            let ev = |n: &str| Event::new(&h, &format!("top.{n}"));
            let (e1, e2, e3, e4) = (ev("e1"), ev("e2"), ev("e3"), ev("e4"));
            let finished = Rc::new(Cell::new(false));
            let (s, fin) = (sc.clone(), finished.clone());
            sim.spawn("top.T", async move {
                let h = s.h.clone();
                let awoke = || s.line(format!("Awoke at {}", s.now()));
                for sg in &sigs {
                    sg.write(0);
                }
                for (i, v) in [(0, 1), (0, 2), (1, 1), (1, 2), (2, 1), (2, 2)] {
                    h.wait(NS * 10).await;
                    sigs[i].write(v);
                }
                let mut start = h.now();
                let mut since = |h: &tlm::SimHandle| {
                    let d = h.now() - start;
                    start = h.now();
                    d
                };
                e1.notify_after(NS * 10);
                e2.notify_after(NS * 20);
                let list1 = &e1 & &e2;
                assert_eq!(list1.len(), 2);
                list1.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 20);
                e1.notify_after(NS * 11);
                e2.notify_after(NS * 21);
                let mut list2 = EventAndList::new(&e1);
                list2 &= &e2;
                list2.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 21);
                e1.notify_after(NS * 14);
                e2.notify_after(NS * 24);
                let list3 = list2.clone() & EventAndList::new(&e2);
                assert_eq!(list3.len(), 2);
                list3.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 24);
                e1.notify_after(NS * 100);
                e2.notify_after(NS * 200);
                let list4 = list3.clone() & EventAndList::new(&e2);
                list4.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 200);
                e1.notify_after(NS * 101);
                e2.notify_after(NS * 202);
                let list5 = list3.clone() & &list4;
                assert_eq!(list5.len(), 2);
                list5.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 202);
                let list6 = EventAndList::from(&e1);
                e1.notify_after(NS * 500);
                list6.wait().await;
                assert_eq!(since(&h), NS * 500);
                e1.notify_after(NS * 1000);
                (&e1 | &e2 | &e3).wait().await;
                awoke();
                assert_eq!(since(&h), NS * 1000);
                e1.notify_after(NS * 1002);
                e2.notify_after(NS * 1001);
                e3.notify_after(NS * 1000);
                (&e1 & &e2 & &e3).wait().await;
                awoke();
                assert_eq!(since(&h), NS * 1002);
                e1.notify_after(NS * 2000);
                let mut list7 = &e1 | &e2;
                list7 |= &e3;
                list7 |= &e4;
                list7.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 2000);
                e1.notify_after(NS * 3000);
                let list7 = &e1 | (&e2 | &e3);
                list7.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 3000);
                let (mut l1, mut l2) = (EventAndList::from(&e1), EventAndList::from(&e2));
                e1.notify_after(SimTime::ZERO);
                l1.wait().await;
                e2.notify_after(SimTime::ZERO);
                l2.wait().await;
                std::mem::swap(&mut l1, &mut l2);
                e1.notify_after(SimTime::ZERO);
                l2.wait().await;
                e2.notify_after(SimTime::ZERO);
                l1.wait().await;
                fin.set(true);
            });
            let ev = |n: &str| Event::new(&h, &format!("top.{n}"));
            let v = [ev("v1"), ev("v2"), ev("v3"), ev("v4")];
            let (hh, count) = (h.clone(), Rc::new(Cell::new(0)));
            let c = count.clone();
            h.process("top.M").method(move || {
                let now = hh.now();
                match c.get() {
                    0 => {
                        assert_eq!(now, SimTime::ZERO);
                        let (l1, l2) = (&v[0] | &v[1], &v[2] | &v[3]);
                        v[1].notify_after(NS * 10);
                        hh.next_trigger(l1 | l2);
                    }
                    1 => {
                        assert_eq!(now, NS * 10);
                        let (l1, l2) = (&v[0] & &v[1], &v[2] & &v[3]);
                        for (i, e) in v.iter().enumerate() {
                            e.notify_after(NS * (i as u64 + 1));
                        }
                        hh.next_trigger(l1 & l2);
                    }
                    2 => {
                        assert_eq!(now, NS * 14);
                        let l1 = &v[0] & &v[1] & &v[1] & &v[0];
                        assert_eq!(l1.len(), 2);
                        v[0].notify_after(NS);
                        v[1].notify_after(NS * 2);
                        hh.next_trigger(l1);
                    }
                    3 => assert_eq!(now, NS * 16),
                    _ => {}
                }
                c.set(c.get() + 1);
            });
            sc.start(sim);
            assert!(finished.get() && count.get() == 4);
            sc.line("");
            sc.line("Success");
            sc.line("~T() called");
        },
    );
}

/// suspend_resume: a thread woken by a ticker while suspended runs on resume; while
/// disabled, the ticks are lost.
#[test]
fn suspend_resume() {
    check(
        "systemc/1666-2011-compliance/suspend_resume/golden/suspend_resume.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = Event::new(&h, "m.ev");
            let (e, hh) = (ev.clone(), h.clone());
            sim.spawn_daemon("m.ticker", async move {
                loop {
                    hh.wait(NS * 10).await;
                    e.notify();
                }
            });
            let s = sc.clone();
            let t = sim.spawn_daemon("m.target", async move {
                loop {
                    ev.wait().await;
                    s.line(format!("Target awoke at {}", s.now()));
                }
            });
            let s = sc.clone();
            sim.spawn("m.calling", async move {
                let h = s.h.clone();
                h.wait(NS * 15).await;
                h.suspend(t);
                h.wait(NS * 10).await;
                h.resume(t);
                h.wait(NS * 10).await;
                h.disable(t);
                h.wait(NS * 10).await;
                h.enable(t);
                h.wait(NS * 10).await;
                s.stop();
            });
            sc.start(sim);
            sc.line("");
            sc.line("Success");
        },
    );
}

/// disable_enable: an immediate notification before `disable` still runs its waiter;
/// notifications while disabled are lost; a reset runs a disabled thread.
#[test]
fn disable_enable() {
    check(
        "systemc/1666-2011-compliance/disable_enable/golden/disable_enable.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = Event::new(&h, "top.ev");
            let count = Rc::new(Cell::new(0));
            let flags = Rc::new(std::cell::RefCell::new([false; 6]));
            let (hh, e, c, f) = (h.clone(), ev.clone(), count.clone(), flags.clone());
            let t = h.process("top.target").resettable(move || {
                let (h, e, c, f) = (hh.clone(), e.clone(), c.clone(), f.clone());
                async move {
                    let at = |ns: u64| assert_eq!(h.now(), NS * ns, "count {}", c.get());
                    match c.get() {
                        0 => at(0),
                        5 => at(20),
                        6 => at(30),
                        n => panic!("target started with count {n}"),
                    }
                    f.borrow_mut()[[0, 0, 0, 0, 0, 4, 5][c.get() as usize]] = true;
                    loop {
                        e.wait().await;
                        match c.get() {
                            1 => at(0),
                            2 | 4 => at(10),
                            n => panic!("target woke with count {n}"),
                        }
                        f.borrow_mut()[[0, 1, 2, 0, 3][c.get() as usize]] = true;
                    }
                }
            });
            let (s, c) = (sc.clone(), count.clone());
            sim.spawn("top.control", async move {
                let h = s.h.clone();
                h.wait(SimTime::ZERO).await;
                c.set(1);
                ev.notify();
                h.wait(NS * 10).await;
                c.set(2);
                ev.notify();
                h.disable(t);
                h.wait(SimTime::ZERO).await;
                c.set(3);
                ev.notify();
                h.wait(SimTime::ZERO).await;
                c.set(4);
                h.enable(t);
                ev.notify();
                h.wait(NS * 10).await;
                c.set(5);
                h.disable(t);
                h.reset(t);
                h.wait(NS * 10).await;
                c.set(6);
                h.reset(t);
                h.wait(NS * 10).await;
                s.stop();
            });
            sc.start(sim);
            assert_eq!(*flags.borrow(), [true; 6]);
            sc.line("");
            sc.line("Success");
        },
    );
}

/// Prints when dropped with its future, as the upstream test's handlers print when the
/// kill or reset unwinds them, then runs `then` (more process control).
struct Unwind {
    sc: crate::harness::Sc,
    who: &'static str,
    then: Box<dyn Fn()>,
}

impl Drop for Unwind {
    fn drop(&mut self) {
        if !self.sc.finished.get() {
            self.sc
                .line(format!("sc_unwind_exception caught by {}", self.who));
            (self.then)();
        }
    }
}

/// kill_reset: killing and resetting threads whose unwinding kills and resets others.
#[test]
fn kill_reset() {
    check(
        "systemc/1666-2011-compliance/kill_reset/golden/kill_reset.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = Event::new(&h, "m.ev");
            let count = Rc::new(Cell::new(0));
            let ids: Rc<std::cell::RefCell<Vec<tlm::ProcessId>>> = Rc::default();
            // Indices in `ids`: ticker, target, victim, bystander, second, third.
            let id = |i: usize| {
                let ids = ids.clone();
                move || ids.borrow()[i]
            };
            let knocked = Rc::new(Cell::new(false));
            let unwind = |who: &'static str, then: Box<dyn Fn()>| Unwind {
                sc: sc.clone(),
                who,
                then,
            };
            let (hh, e) = (h.clone(), ev.clone());
            let victim = id(2);
            let g = unwind("ticker", {
                let hh = h.clone();
                Box::new(move || hh.kill(victim()))
            });
            let ticker = sim.spawn("m.ticker", async move {
                let _g = g;
                loop {
                    hh.wait(NS * 10).await;
                    e.notify();
                }
            });
            let (s, e, c, ticker_id) = (sc.clone(), ev.clone(), count.clone(), id(0));
            let target = h.process("m.target").resettable(move || {
                let (s, e, c, ticker_id) = (s.clone(), e.clone(), c.clone(), ticker_id.clone());
                let hh = s.h.clone();
                async move {
                    s.line(format!("Target called/reset at {}", s.now()));
                    c.set(0);
                    let c2 = c.clone();
                    let _g = Unwind {
                        sc: s.clone(),
                        who: "target",
                        then: Box::new(move || {
                            if c2.get() == 1 {
                                hh.kill(ticker_id());
                            }
                        }),
                    };
                    loop {
                        e.wait().await;
                        s.line(format!("Target awoke at {}", s.now()));
                        c.set(c.get() + 1);
                    }
                }
            });
            let hh = h.clone();
            let bystander = id(3);
            let g = unwind("victim", Box::new(move || hh.reset(bystander())));
            let hh = h.clone();
            let victim = sim.spawn("m.victim", async move {
                let _g = g;
                loop {
                    hh.wait(NS).await;
                }
            });
            let resettable_bystander = |name: &str, who: &'static str, then: Rc<dyn Fn()>| {
                let (s, e) = (sc.clone(), ev.clone());
                h.process(name).resettable(move || {
                    let (s, e, then) = (s.clone(), e.clone(), then.clone());
                    async move {
                        let _g = Unwind {
                            sc: s,
                            who,
                            then: Box::new(move || then()),
                        };
                        loop {
                            e.wait().await;
                        }
                    }
                })
            };
            let (hh, second) = (h.clone(), id(4));
            let b = resettable_bystander(
                "m.bystander",
                "bystander",
                Rc::new(move || hh.reset(second())),
            );
            let (hh, third) = (h.clone(), id(5));
            let b2 = resettable_bystander(
                "m.second_bystander",
                "second_bystander",
                Rc::new(move || hh.kill(third())),
            );
            let k = knocked.clone();
            let b3 = resettable_bystander(
                "m.third_bystander",
                "third_bystander",
                Rc::new(move || k.set(true)),
            );
            ids.borrow_mut().extend([ticker, target, victim, b, b2, b3]);
            let (s, c) = (sc.clone(), count.clone());
            sim.spawn("m.calling", async move {
                let h = s.h.clone();
                h.wait(NS * 15).await;
                assert_eq!(c.get(), 1);
                h.wait(NS * 10).await;
                assert_eq!(c.get(), 2);
                h.reset(target);
                h.wait(NS * 10).await;
                assert_eq!(c.get(), 1);
                h.kill(target);
                h.wait(SimTime::ZERO).await;
                for p in [target, ticker, victim, b3] {
                    assert!(h.is_done(p));
                }
                assert!(!h.is_done(b) && !h.is_done(b2));
                s.stop();
            });
            sc.start(sim);
            assert!(knocked.get());
            sc.line("");
            sc.line("Success");
        },
    );
}

/// stepwise_simulation: running delta by delta and to the next activity, with the
/// starvation policies and the pending-activity queries.
#[test]
fn stepwise_simulation() {
    check(
        "systemc/1666-2011-compliance/stepwise_simulation/golden/stepwise_simulation.log",
        |sim, sc| {
            let h = sim.handle();
            assert!(sim.time_to_pending_activity().is_none());
            let delay = NS * 10;
            let event = Event::new(&h, "event");
            let toggle = Signal::new(&h, "toggle", false);
            let ev = [Event::new(&h, "echo.ev_0"), Event::new(&h, "echo.ev_1")];
            let (s, self_trigger) = (sc.clone(), Cell::new(3));
            h.process("echo.do_print")
                .sensitive_to(&ev)
                .dont_initialize()
                .method(move || {
                    let h = &s.h;
                    s.line(format!(
                        "`{}' triggered at {} - delta: {}",
                        h.current_process().expect("a process"),
                        s.now(),
                        s.delta()
                    ));
                    self_trigger.set(self_trigger.get() - 1);
                    if self_trigger.get() > 1 {
                        h.next_trigger_after(SimTime::from_ps(delay.as_ps() / 2));
                    } else if self_trigger.get() == 1 {
                        h.next_trigger_after(SimTime::ZERO);
                    } else {
                        self_trigger.set(3);
                    }
                });
            for (i, e) in ev.iter().enumerate() {
                e.notify_after(delay * (i as u64 + 1));
            }
            assert_eq!(sim.time_to_pending_activity(), Some(delay));
            let mut first = true;
            let mut step = |sim: &mut tlm::Simulation, step: SimTime| {
                let delta = sc.delta();
                let start_delta = first && delta == 0 && step == SimTime::ZERO;
                first = false;
                let what = if step == SimTime::ZERO {
                    "delta".to_string()
                } else {
                    crate::harness::sc_time(step)
                };
                sc.line(format!(" ----- running for {what}"));
                let start = sc.h.now();
                if step > SimTime::ZERO {
                    let half = SimTime::from_ps(step.as_ps() / 2);
                    sc.print("   --- No-op start (warning) - ");
                    sc.start_checked(sim, half, true);
                    assert_eq!(sc.h.now(), start);
                    sc.start_checked(sim, half, false);
                    assert_eq!(sc.h.now(), start + half);
                    sc.start_checked(sim, half, false);
                } else {
                    sc.start_checked(sim, SimTime::ZERO, false);
                }
                assert_eq!(sc.h.now(), start + step);
                sc.line(format!(
                    "    -- stopped at - {} - delta: {}",
                    sc.now(),
                    sc.delta()
                ));
                let extra = u64::from(!start_delta && step == SimTime::ZERO);
                assert_eq!(sc.delta(), delta + extra);
            };
            step(sim, SimTime::ZERO);
            while let Some(dt) = sim.time_to_pending_activity() {
                step(sim, dt);
            }
            event.notify_after(SimTime::ZERO);
            assert!(sim.pending_activity_at_current_time());
            sc.start_checked(sim, SimTime::ZERO, false);
            assert!(sim.time_to_pending_activity().is_none());
            toggle.write(!toggle.read());
            assert!(sim.pending_activity_at_current_time());
            sc.start_checked(sim, SimTime::ZERO, false);
            assert!(sim.time_to_pending_activity().is_none());
            sc.line("Success");
        },
    );
}

/// immed_self_notif: a process is not made runnable by its own immediate notification
/// (a statically sensitive method gets a warning); yields by immediate notification keep
/// the delta count.
#[test]
fn immed_self_notif() {
    check(
        "systemc/1666-2011-compliance/immed_self_notif/golden/immed_self_notif.log",
        |sim, sc| {
            let s = sc.clone();
            sim.set_report_handler(move |r| match r {
                tlm::Report::SelfNotificationIgnored { process } => s.report(
                    &format!(
                        "Warning: (W536) immediate self-notification ignored as of IEEE \
                         1666-2011: {process}"
                    ),
                    true,
                ),
                other => panic!("unexpected report {other:?}"),
            });
            let h = sim.handle();
            let ev = |n: &str| Event::new(&h, &format!("top.{n}"));
            let (ev1, ev2, ev3, ev4, ev5, ev6, ev7) = (
                ev("ev1"),
                ev("ev2"),
                ev("ev3"),
                ev("ev4"),
                ev("ev5"),
                ev("ev6"),
                ev("ev7"),
            );
            let flags = Rc::new(std::cell::RefCell::new([false; 5]));
            let (hh, e) = (h.clone(), ev1.clone());
            h.process("top.T1").sensitive(&ev1).thread(async move {
                hh.wait(SimTime::ZERO).await;
                e.notify();
                assert_eq!(hh.delta_count(), 1);
                e.wait().await;
                panic!("T1 woke");
            });
            let (hh, e, f) = (h.clone(), ev1.clone(), flags.clone());
            h.process("top.T2").sensitive(&ev1).thread(async move {
                e.wait().await;
                assert_eq!(hh.delta_count(), 1);
                f.borrow_mut()[0] = true;
            });
            let (hh, e) = (h.clone(), ev2.clone());
            sim.spawn("top.T3", async move {
                hh.wait(SimTime::ZERO).await;
                e.notify();
                assert_eq!(hh.delta_count(), 1);
                e.wait().await;
                panic!("T3 woke");
            });
            let (hh, e3, e4) = (h.clone(), ev3.clone(), ev4.clone());
            h.process("top.T4").sensitive(&ev3).thread(async move {
                hh.wait(SimTime::ZERO).await;
                e3.notify();
                assert_eq!(hh.delta_count(), 1);
                e4.wait().await;
                panic!("T4 woke");
            });
            let (e, f) = (ev5.clone(), flags.clone());
            h.process("top.M1").sensitive(&ev5).method(move || {
                assert!(!f.borrow()[1]);
                e.notify();
                f.borrow_mut()[1] = true;
            });
            let (hh, e, f) = (h.clone(), ev6.clone(), flags.clone());
            h.process("top.M2").method(move || {
                assert!(!f.borrow()[2]);
                e.notify();
                hh.next_trigger(&e);
                f.borrow_mut()[2] = true;
            });
            let (hh, e, f) = (h.clone(), ev7.clone(), flags.clone());
            h.process("top.M3").method(move || {
                assert!(!f.borrow()[3]);
                hh.next_trigger(&e);
                e.notify();
                f.borrow_mut()[3] = true;
            });
            // yield(): hand over to a helper thread and back by immediate notifications.
            let (y1, y2) = (ev("yield_event_1"), ev("yield_event_2"));
            let yields = Rc::new(Cell::new(0));
            let first_yield = Rc::new(Cell::new(true));
            let yield_now = {
                let (h, y1, y2, yields, first_yield) = (
                    h.clone(),
                    y1.clone(),
                    y2.clone(),
                    yields.clone(),
                    first_yield.clone(),
                );
                move || {
                    let (h, y1, y2, yields, first_yield) = (
                        h.clone(),
                        y1.clone(),
                        y2.clone(),
                        yields.clone(),
                        first_yield.clone(),
                    );
                    async move {
                        yields.set(yields.get() + 1);
                        if first_yield.replace(false) {
                            let (y1, y2) = (y1.clone(), y2.clone());
                            h.spawn_daemon("top.yield_helper", async move {
                                y2.notify();
                                loop {
                                    y1.wait().await;
                                    y2.notify();
                                }
                            });
                        } else {
                            y1.notify();
                        }
                        y2.wait().await;
                    }
                }
            };
            let (hh, f, yn) = (h.clone(), flags.clone(), yield_now.clone());
            sim.spawn("top.yield_test", async move {
                let child = |n: u32| {
                    let yn = yn.clone();
                    hh.spawn(
                        &format!("top.yield_test_child_{n}"),
                        async move { yn().await },
                    );
                };
                assert_eq!(hh.delta_count(), 0);
                hh.wait(SimTime::ZERO).await;
                assert_eq!(hh.delta_count(), 1);
                yn().await;
                child(0);
                yn().await;
                child(1);
                yn().await;
                assert_eq!(hh.delta_count(), 1);
                hh.wait(SimTime::from_us(1_000)).await;
                let dc = hh.delta_count();
                yn().await;
                child(2);
                yn().await;
                child(3);
                yn().await;
                assert_eq!(hh.delta_count(), dc);
                f.borrow_mut()[4] = true;
            });
            sc.start(sim);
            assert_eq!(*flags.borrow(), [true; 5]);
            assert!(!first_yield.get());
            assert_eq!(yields.get(), 10);
            sc.line("");
            sc.line("Success");
        },
    );
}

/// sc_delta_count: the delta count through immediate, delta and timed notifications, a
/// disabled method, pauses resumed by notifications from outside, and runs of one delta.
#[test]
fn sc_delta_count() {
    check(
        "systemc/1666-2011-compliance/sc_delta_count/golden/sc_delta_count.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = |n: &str| Event::new(&h, &format!("top.{n}"));
            let (e, e2, e3) = (ev("ev"), ev("ev2"), ev("ev3"));
            let top_ev = e.clone();
            let sim_now = |h: &tlm::SimHandle| h.now();
            let count = Rc::new(Cell::new(0));
            let last_time = Rc::new(Cell::new(SimTime::ZERO));
            let reached_end = Rc::new(Cell::new(false));
            let (s, c) = (sc.clone(), count.clone());
            let m = h
                .process("top.M")
                .sensitive_to([&e, &e2, &e3])
                .dont_initialize()
                .method(move || {
                    let d = s.delta();
                    s.line(format!("M() awoke at {} @ {d}", s.now()));
                    let ok = match c.get() {
                        1 => d == 0,
                        2 => d == 1,
                        3 => d == 3,
                        5 => d == 5,
                        6 => d == 6,
                        8 => (8..=10).contains(&d),
                        n @ 9..=15 => d == n + 3,
                        _ => false,
                    };
                    assert!(ok, "M at count {} with delta count {d}", c.get());
                });
            let (s, c, last, end) = (
                sc.clone(),
                count.clone(),
                last_time.clone(),
                reached_end.clone(),
            );
            sim.spawn("top.T", async move {
                let h = s.h.clone();
                let expect = |n: u64| assert_eq!(h.delta_count(), n, "count {}", c.get());
                expect(0);
                c.set(1);
                e.notify();
                h.wait(SimTime::ZERO).await;
                expect(1);
                c.set(2);
                e.notify();
                h.wait(SimTime::ZERO).await;
                expect(2);
                c.set(3);
                e.notify_after(SimTime::ZERO);
                h.wait(SimTime::ZERO).await;
                expect(3);
                c.set(4);
                e.notify_after(NS);
                h.wait(SimTime::ZERO).await;
                expect(4);
                c.set(5);
                h.wait(NS).await;
                e.notify_after(NS);
                expect(5);
                c.set(6);
                h.wait(NS * 2).await;
                expect(7);
                c.set(7);
                h.disable(m);
                e.notify_after(NS);
                h.wait(NS * 2).await;
                expect(8);
                c.set(8);
                h.enable(m);
                e.notify();
                e2.notify_after(NS);
                e3.notify_after(NS * 2);
                h.wait(NS * 3).await;
                expect(11);
                for n in 9..=13 {
                    c.set(n);
                    last.set(h.now());
                    h.pause();
                    e.wait().await;
                    expect(n + 3);
                }
                c.set(14);
                e.wait().await;
                expect(17);
                c.set(15);
                e.wait().await;
                expect(18);
                last.set(h.now());
                end.set(true);
                s.stop();
            });
            let expect = |n: u64| assert_eq!(sc.delta(), n);
            let at_last = || assert_eq!(last_time.get(), sim_now(&h));
            sc.start_all_checked(sim);
            expect(12);
            top_ev.notify(); // wake from the 1st pause by an immediate notification
            sc.start_all_checked(sim);
            expect(13);
            assert!(sim.time_to_pending_activity().is_none());
            sc.start_checked(sim, SimTime::ZERO, false);
            expect(13);
            sc.start_checked(sim, SimTime::ZERO, false);
            expect(13);
            at_last();
            sc.start_checked(sim, NS, false);
            expect(13);
            assert_eq!(count.get(), 10);
            top_ev.notify_after(SimTime::ZERO); // 2nd pause, delta notification
            sc.start_checked(sim, NS, false);
            expect(14);
            at_last();
            top_ev.notify_after(NS); // 3rd pause, timed notification
            sc.start_checked(sim, NS * 2, false);
            expect(15);
            at_last();
            top_ev.notify_after(NS * 2); // beyond the next run
            assert!(!sim.pending_activity_at_current_time());
            assert!(sim.time_to_pending_activity().is_some());
            sc.start_checked(sim, NS, false);
            expect(15);
            sc.start_all_checked(sim);
            expect(16);
            at_last();
            top_ev.notify(); // 5th pause, immediate notification
            sc.start_checked(sim, SimTime::ZERO, false);
            expect(17);
            at_last();
            top_ev.notify_after(SimTime::ZERO); // 6th: the event is processed first
            sc.start_checked(sim, SimTime::ZERO, false);
            expect(17);
            at_last();
            sc.start_checked(sim, SimTime::ZERO, false); // now the thread runs
            expect(18);
            at_last();
            top_ev.notify_after(NS);
            sc.start_checked(sim, NS * 2, false);
            at_last();
            assert!(reached_end.get());
            sc.line("");
            sc.line("Success");
        },
    );
}

/// proc_ctrl_timeout: disabling, suspending, resetting and killing threads and methods
/// that wait on time-outs and and-lists.
#[test]
fn proc_ctrl_timeout() {
    check(
        "systemc/1666-2011-compliance/proc_ctrl_timeout/golden/proc_ctrl_timeout.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = |n: &str| Event::new(&h, &format!("top.{n}"));
            let (ev1, ev2, ev3, ev4) = (ev("ev1"), ev("ev2"), ev("ev3"), ev("ev4"));
            let count = Rc::new(Cell::new(0u32));
            let f = Rc::new(std::cell::RefCell::new([false; 23]));
            let at = |h: &tlm::SimHandle, ns: u64| assert_eq!(h.now(), NS * ns);
            let all = |e: &[&Event; 3]| EventAndList::new(e[0]) & e[1] & e[2];
            let ids: Rc<std::cell::RefCell<Vec<tlm::ProcessId>>> = Rc::default();
            let (hh, c, ff) = (h.clone(), count.clone(), f.clone());
            let t1 = sim.spawn("top.target1", async move {
                match c.get() {
                    0 => at(&hh, 0),
                    n => panic!("target1 started at count {n}"),
                }
                ff.borrow_mut()[1] = true;
                loop {
                    hh.wait(NS * 10).await;
                    match c.get() {
                        1 => at(&hh, 10),
                        n => panic!("target1 woke at count {n}"),
                    }
                    ff.borrow_mut()[5] = true;
                }
            });
            let (hh, c, ff) = (h.clone(), count.clone(), f.clone());
            let t2 = h.process("top.target2").method(move || {
                match c.get() {
                    0 => at(&hh, 0),
                    1 => at(&hh, 10),
                    n => panic!("target2 at count {n}"),
                }
                ff.borrow_mut()[if c.get() == 0 { 2 } else { 6 }] = true;
                hh.next_trigger_after(NS * 10);
            });
            let (hh, c, ff) = (h.clone(), count.clone(), f.clone());
            let (a, b, d) = (ev1.clone(), ev2.clone(), ev3.clone());
            let t3 = h.process("top.target3").resettable(move || {
                let (hh, c, ff, a, b, d) = (
                    hh.clone(),
                    c.clone(),
                    ff.clone(),
                    a.clone(),
                    b.clone(),
                    d.clone(),
                );
                async move {
                    match c.get() {
                        0 => at(&hh, 0),
                        8 => at(&hh, 320),
                        n => panic!("target3 started at count {n}"),
                    }
                    ff.borrow_mut()[if c.get() == 0 { 3 } else { 13 }] = true;
                    loop {
                        all(&[&a, &b, &d]).wait().await;
                        let i = match c.get() {
                            6 => (140, 9),
                            7 => (240, 11),
                            9 => (350, 15),
                            n => panic!("target3 woke at count {n}"),
                        };
                        at(&hh, i.0);
                        ff.borrow_mut()[i.1] = true;
                    }
                }
            });
            let (hh, c, ff) = (h.clone(), count.clone(), f.clone());
            let (a, b, d) = (ev1.clone(), ev2.clone(), ev3.clone());
            let t4 = h.process("top.target4").method(move || {
                let i = match c.get() {
                    0 => (0, 4),
                    6 => (140, 10),
                    7 => (240, 12),
                    9 => (330, 14),
                    n => panic!("target4 at count {n}"),
                };
                at(&hh, i.0);
                ff.borrow_mut()[i.1] = true;
                hh.next_trigger(all(&[&a, &b, &d]));
            });
            let (hh, c, ff) = (h.clone(), count.clone(), f.clone());
            let (a, b, d) = (ev1.clone(), ev2.clone(), ev3.clone());
            let t5 = h.process("top.target5").sensitive(&ev4).method(move || {
                let i = match c.get() {
                    9 => (400, Some(16)),
                    10 => (403, Some(17)),
                    11 => (410, Some(18)),
                    12 => (413, Some(19)),
                    14 => (424, None),
                    15 => (500, Some(20)),
                    16 => (510, Some(22)),
                    n => panic!("target5 at count {n}"),
                };
                at(&hh, i.0);
                if let Some(k) = i.1 {
                    ff.borrow_mut()[k] = true;
                }
                match c.get() {
                    n if n < 12 => hh.next_trigger(all(&[&a, &b, &d])),
                    12 => hh.next_trigger_timeout(NS * 11, &d),
                    _ => hh.next_trigger_static(),
                }
            });
            h.disable(t5);
            ids.borrow_mut().extend([t1, t2, t3, t4, t5]);
            let (s, c, ff) = (sc.clone(), count.clone(), f.clone());
            sim.spawn("top.calling", async move {
                let h = s.h.clone();
                let to = |ns: u64| NS * ns - h.now();
                h.wait(SimTime::ZERO).await;
                c.set(1);
                h.wait(NS * 15).await;
                c.set(2);
                h.disable(t1);
                ff.borrow_mut()[7] = true;
                h.disable(t2);
                ff.borrow_mut()[8] = true;
                h.wait(SimTime::ZERO).await;
                h.kill(t1);
                h.kill(t2);
                ev1.notify();
                h.wait(to(100)).await;
                c.set(6);
                h.disable(t3);
                h.disable(t4);
                h.wait(NS * 10).await;
                ev2.notify();
                h.wait(NS * 10).await;
                h.enable(t3);
                h.enable(t4);
                h.wait(NS * 10).await;
                ev3.notify();
                h.wait(NS * 10).await;
                ev2.notify();
                h.wait(to(200)).await;
                c.set(7);
                ev1.notify();
                h.wait(NS * 10).await;
                h.suspend(t3);
                h.suspend(t4);
                h.wait(NS * 10).await;
                ev2.notify();
                h.wait(NS * 10).await;
                h.resume(t3);
                h.resume(t4);
                h.wait(NS * 10).await;
                ev3.notify();
                h.wait(to(300)).await;
                c.set(8);
                ev1.notify();
                h.wait(NS * 10).await;
                ev2.notify();
                h.wait(NS * 10).await;
                h.reset(t3);
                h.yield_now().await; // SystemC's reset runs the target at once
                c.set(9);
                h.wait(NS * 10).await;
                ev3.notify();
                h.wait(NS * 10).await;
                ev1.notify();
                h.wait(NS * 10).await;
                ev2.notify();
                h.wait(to(400)).await;
                h.disable(t3);
                h.disable(t4);
                c.set(9);
                h.enable(t5);
                ev4.notify();
                h.wait(SimTime::ZERO).await;
                c.set(10);
                ev3.notify_after(NS * 3);
                ev2.notify_after(NS * 2);
                ev1.notify_after(NS);
                h.wait(NS * 10).await;
                c.set(11);
                h.reset(t5);
                h.yield_now().await;
                h.wait(SimTime::ZERO).await;
                c.set(12);
                ev3.notify_after(NS * 3);
                ev2.notify_after(NS * 2);
                ev1.notify_after(NS);
                h.wait(NS * 10).await;
                c.set(13);
                ev4.notify();
                h.wait(SimTime::ZERO).await;
                c.set(14);
                h.disable(t5);
                ff.borrow_mut()[21] = true;
                h.wait(to(500)).await;
                c.set(15);
                h.reset(t5);
                h.yield_now().await;
                h.wait(NS * 10).await;
                c.set(16);
                h.enable(t5);
                ev4.notify();
                h.wait(NS * 10).await;
                s.stop();
            });
            sc.start(sim);
            let flags = *f.borrow();
            let missing: Vec<usize> = (1..23).filter(|&i| !flags[i]).collect();
            assert!(missing.is_empty(), "flags not set: {missing:?}");
            sc.line("");
            sc.line("Success");
        },
    );
}
