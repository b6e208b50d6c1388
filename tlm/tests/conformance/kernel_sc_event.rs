//! Upstream `systemc/kernel/sc_event`: immediate, delta and timed notification, cancel,
//! or-lists, and-lists and time-outs, seen by static and dynamic thread and method waiters.

use std::cell::Cell;
use std::rc::Rc;

use tlm::{Event, SimTime, Simulation, StopMode};

use crate::harness::{check, Sc};

const ZERO: SimTime = SimTime::ZERO;
const NS: SimTime = SimTime::from_ns(1);

/// test01: two threads ping-pong by immediate notification; the second stops at 20 with
/// the immediate stop mode.
#[test]
fn test01() {
    check(
        "systemc/kernel/sc_event/test01/golden/test01.log",
        |sim, sc| {
            let h = sim.handle();
            let (e_a, e_b) = (Event::new(&h, "a.e_a"), Event::new(&h, "a.e_b"));
            let n = Rc::new(Cell::new(0));
            let (ea, eb, n1, s) = (e_a.clone(), e_b.clone(), n.clone(), sc.clone());
            sim.spawn("a.thread_a", async move {
                s.h.wait(ZERO).await;
                loop {
                    n1.set(n1.get() + 1);
                    ea.notify();
                    eb.wait().await;
                    s.line("Triggered by event e_b");
                }
            });
            let (ea, eb, s) = (e_a.clone(), e_b.clone(), sc.clone());
            sim.spawn("a.thread_b", async move {
                loop {
                    ea.wait().await;
                    s.line(format!("{} {}", s.delta(), n.get()));
                    if n.get() == 20 {
                        s.line("Issuing sc_stop() ");
                        s.stop();
                    }
                    eb.notify();
                }
            });
            h.set_stop_mode(StopMode::Immediate);
            sc.start(sim);
        },
    );
}

/// test02: threads statically sensitive to a clock's rising edge; one waits on lists made
/// of an event and the clock's falling edge.
#[test]
fn test02() {
    check(
        "systemc/kernel/sc_event/test02/golden/test02.log",
        |sim, sc| {
            let h = sim.handle();
            let clk = tlm::ClockSignal::new(&h, "clock", NS);
            let sig = tlm::Signal::new(&h, "signal_0", 0i32);
            let pos = clk.posedge_event();
            let out = sig.clone();
            let hh = h.clone();
            h.process("src.main_action")
                .sensitive(&pos)
                .thread(async move {
                    let mut a = 0;
                    loop {
                        hh.wait_sensitive().await;
                        out.write(a);
                        a += 1;
                    }
                });
            let e = Event::new(&h, "snk.e");
            let (s, inp, ev) = (sc.clone(), sig.clone(), e.clone());
            h.process("snk.main_action")
                .sensitive(&pos)
                .thread(async move {
                    loop {
                        s.h.wait_sensitive().await;
                        s.line(format!("{} -- {}", s.delta(), inp.read()));
                        if inp.read() % 3 == 0 {
                            ev.notify();
                        }
                    }
                });
            let (s, inp, neg) = (sc.clone(), sig, clk.negedge_event());
            sim.spawn("snk.other_action", async move {
                let p = |tag: &str| s.line(format!("{} {tag} {}", s.delta(), inp.read()));
                loop {
                    e.wait().await;
                    p("AA");
                    (&e | &e).wait().await;
                    p("BB");
                    (&e & &e).wait().await;
                    p("CC");
                    (&e | &e | &e).wait().await;
                    p("DD");
                    (&e & &e & &e).wait().await;
                    p("EE");
                    (&e & &neg).wait().await;
                    p("FF");
                    (&e | &neg).wait().await;
                    p("GG");
                }
            });
            sc.start_for(sim, NS * 100);
        },
    );
}

/// `delta:time msg`, as the sc_event tests print.
fn write(sc: &Sc, msg: &str) {
    sc.line(format!("{}:{} {msg}", sc.delta(), sc.now()));
}

/// The sender shared by test04 to test09: every kind of notification and cancellation,
/// each followed by waits that let the receiver react.
async fn sender(sc: Sc, e: Event) {
    let h = sc.h.clone();
    let w = |m: &str| write(&sc, m);
    h.wait(ZERO).await;
    loop {
        sc.print("*** cancel()\n");
        e.notify();
        w("sender - immediate");
        h.wait(ZERO).await;
        e.notify();
        w("sender - immediate");
        e.cancel();
        w("sender - canceled");
        h.wait(ZERO).await;
        e.notify_after(ZERO);
        w("sender - delta");
        h.wait(ZERO).await;
        h.wait(ZERO).await;
        e.notify_after(ZERO);
        w("sender - delta");
        e.cancel();
        w("sender - canceled");
        h.wait(ZERO).await;
        h.wait(ZERO).await;
        e.notify_after(NS);
        w("sender - timed 1 ns");
        h.wait(NS).await;
        h.wait(ZERO).await;
        e.notify_after(NS);
        w("sender - timed 1 ns");
        e.cancel();
        w("sender - canceled");
        h.wait(NS).await;
        h.wait(ZERO).await;
        e.notify_after(NS * 2);
        w("sender - timed 2 ns");
        h.wait(NS).await;
        e.cancel();
        w("sender - canceled");
        h.wait(NS).await;
        h.wait(ZERO).await;
        sc.print("*** notify()\n");
        e.notify_after(ZERO);
        w("sender - delta");
        e.notify();
        w("sender - immediate");
        h.wait(ZERO).await;
        h.wait(ZERO).await;
        e.notify_after(NS);
        w("sender - timed 1 ns");
        e.notify();
        w("sender - immediate");
        h.wait(NS).await;
        h.wait(ZERO).await;
        e.notify_after(NS * 2);
        w("sender - timed 2 ns");
        h.wait(NS).await;
        e.notify();
        w("sender - immediate");
        h.wait(NS).await;
        h.wait(ZERO).await;
        sc.print("*** notify(t)\n");
        e.notify_after(ZERO);
        w("sender - delta");
        e.notify_after(NS);
        w("sender - timed 1 ns");
        h.wait(NS).await;
        h.wait(ZERO).await;
        e.notify_after(NS);
        w("sender - timed 1 ns");
        e.notify_after(ZERO);
        w("sender - delta");
        h.wait(NS).await;
        h.wait(ZERO).await;
        e.notify_after(NS * 2);
        w("sender - timed 2 ns");
        e.notify_after(NS);
        w("sender - timed 1 ns");
        h.wait(NS * 2).await;
        h.wait(ZERO).await;
        e.notify_after(NS);
        w("sender - timed 1 ns");
        e.notify_after(NS * 2);
        w("sender - timed 2 ns");
        h.wait(NS * 2).await;
        h.wait(ZERO).await;
        sc.stop();
        w("sender - stop");
        h.wait(ZERO).await;
    }
}

/// How a receiver of the sender's event waits.
#[derive(Clone, Copy)]
enum Receiver {
    /// A thread calling `wait(e)`.
    DynamicThread,
    /// A method calling `next_trigger(e)` (its first activation only arms it).
    DynamicMethod,
    /// A thread sensitive to `e` calling `wait()`.
    StaticThread,
    /// A method sensitive to `e` (its first activation prints nothing).
    StaticMethod,
}

fn add_receiver(sim: &mut Simulation, sc: &Sc, e: &Event, kind: Receiver, name: &str) {
    let h = sim.handle();
    let (s, ev, label) = (sc.clone(), e.clone(), name.to_string());
    let proc_name = format!("a.{name}");
    match kind {
        Receiver::DynamicThread => {
            sim.spawn(&proc_name, async move {
                loop {
                    ev.wait().await;
                    write(&s, &label);
                }
            });
        }
        Receiver::StaticThread => {
            h.process(&proc_name).sensitive(e).thread(async move {
                loop {
                    s.h.wait_sensitive().await;
                    write(&s, &label);
                }
            });
        }
        Receiver::DynamicMethod => {
            let first = Cell::new(true);
            h.process(&proc_name).method(move || {
                s.h.next_trigger(&ev);
                if first.replace(false) {
                    return;
                }
                write(&s, &label);
            });
        }
        Receiver::StaticMethod => {
            let first = Cell::new(true);
            h.process(&proc_name).sensitive(e).method(move || {
                if first.replace(false) {
                    return;
                }
                write(&s, &label);
            });
        }
    }
}

fn sender_and_receivers(golden: &str, receivers: &[(Receiver, &str)]) {
    check(golden, |sim, sc| {
        let e = Event::new(&sim.handle(), "a.e");
        sim.spawn("a.sender", sender(sc.clone(), e.clone()));
        for &(kind, name) in receivers {
            add_receiver(sim, sc, &e, kind, name);
        }
        sc.start(sim);
    });
}

/// test04: a thread waiting with `wait(e)`.
#[test]
fn test04() {
    sender_and_receivers(
        "systemc/kernel/sc_event/test04/golden/test04.log",
        &[(Receiver::DynamicThread, "receiver")],
    );
}

/// test05: a method re-arming itself with `next_trigger(e)`.
#[test]
fn test05() {
    sender_and_receivers(
        "systemc/kernel/sc_event/test05/golden/test05.log",
        &[(Receiver::DynamicMethod, "receiver")],
    );
}

/// test06: a thread statically sensitive to the event, waiting with `wait()`.
#[test]
fn test06() {
    sender_and_receivers(
        "systemc/kernel/sc_event/test06/golden/test06.log",
        &[(Receiver::StaticThread, "receiver")],
    );
}

/// test07: a method statically sensitive to the event.
#[test]
fn test07() {
    sender_and_receivers(
        "systemc/kernel/sc_event/test07/golden/test07.log",
        &[(Receiver::StaticMethod, "receiver")],
    );
}

/// test08: all four kinds of receivers at once (their order within a delta cycle).
#[test]
fn test08() {
    sender_and_receivers(
        "systemc/kernel/sc_event/test08/golden/test08.log",
        &[
            (Receiver::StaticMethod, "receiver_static_method"),
            (Receiver::DynamicMethod, "receiver_dynamic_method"),
            (Receiver::StaticThread, "receiver_static_thread"),
            (Receiver::DynamicThread, "receiver_dynamic_thread"),
        ],
    );
}

/// test09: as test04 (the upstream variant differs only in layout).
#[test]
fn test09() {
    sender_and_receivers(
        "systemc/kernel/sc_event/test09/golden/test09.log",
        &[(Receiver::DynamicThread, "receiver")],
    );
}

/// test10: `wait` on events, or-lists, and-lists, times and time-outs.
#[test]
fn test10() {
    check(
        "systemc/kernel/sc_event/test10/golden/test10.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = |n: &str| Event::new(&h, &format!("a.{n}"));
            let (e1, e2, e3, ack) = (ev("e1"), ev("e2"), ev("e3"), ev("e_ack"));
            let (s, a1, a2, a3, k) = (sc.clone(), e1.clone(), e2.clone(), e3.clone(), ack.clone());
            sim.spawn("a.sender", async move {
                let h = s.h.clone();
                h.wait(ZERO).await;
                let mut timed_out = false;
                loop {
                    a1.notify();
                    a2.notify_after(ZERO);
                    a3.notify_after(NS * 2);
                    s.deprecated("timed_out() function is deprecated");
                    write(
                        &s,
                        if timed_out {
                            "sender - timed out"
                        } else {
                            "sender"
                        },
                    );
                    timed_out = h.wait_timeout(NS * 3, &k).await;
                    a2.cancel();
                    a3.cancel();
                }
            });
            let (s, e1, e2, e3, ack) = (sc.clone(), e1, e2, e3, ack);
            sim.spawn("a.receiver", async move {
                let h = s.h.clone();
                let w = |m: &str| write(&s, m);
                let t1 = NS;
                loop {
                    s.print("*** wait(e)\n");
                    e1.wait().await;
                    w("receiver - e1");
                    ack.notify();
                    e2.wait().await;
                    w("receiver - e2");
                    ack.notify();
                    e3.wait().await;
                    w("receiver - e3");
                    ack.notify();
                    s.print("*** wait(or_list)\n");
                    (&e1 | &e1 | &e1).wait().await;
                    w("receiver - e1 | e1 | e1");
                    ack.notify();
                    (&e2 | &e2 | &e2).wait().await;
                    w("receiver - e2 | e2 | e2");
                    ack.notify();
                    (&e3 | &e3 | &e3).wait().await;
                    w("receiver - e3 | e3 | e3");
                    ack.notify();
                    (&e1 | &e2 | &e3).wait().await;
                    w("receiver - e1 | e2 | e3");
                    ack.notify();
                    (&e3 | &e2 | &e1).wait().await;
                    w("receiver - e3 | e2 | e1");
                    ack.notify();
                    s.print("*** wait(and_list)\n");
                    (&e1 & &e1 & &e1).wait().await;
                    w("receiver - e1 & e1 & e1");
                    ack.notify();
                    (&e2 & &e2 & &e2).wait().await;
                    w("receiver - e2 & e2 & e2");
                    ack.notify();
                    (&e3 & &e3 & &e3).wait().await;
                    w("receiver - e3 & e3 & e3");
                    ack.notify();
                    (&e1 & &e2 & &e3).wait().await;
                    w("receiver - e1 & e2 & e3");
                    ack.notify();
                    (&e3 & &e2 & &e1).wait().await;
                    w("receiver - e3 & e2 & e1");
                    s.print("*** wait(t)\n");
                    h.wait(ZERO).await;
                    w("receiver - 0 ns");
                    h.wait(NS).await;
                    w("receiver - 1 ns");
                    ack.notify();
                    s.print("*** wait(t,e)\n");
                    let to = h.wait_timeout(NS, &e1).await;
                    w(if to {
                        "receiver - 1 ns | e1 - timed out"
                    } else {
                        "receiver - 1 ns | e1"
                    });
                    ack.notify();
                    let to = h.wait_timeout(t1, &e2).await;
                    w(if to {
                        "receiver - 1 ns | e2 - timed out"
                    } else {
                        "receiver - 1 ns | e2"
                    });
                    ack.notify();
                    let to = h.wait_timeout(NS, &e3).await;
                    w(if to {
                        "receiver - 1 ns | e3 - timed out"
                    } else {
                        "receiver - 1 ns | e3"
                    });
                    ack.notify();
                    s.print("*** wait(t,or_list)\n");
                    let to = h.wait_timeout(t1, &e1 | &e2 | &e3).await;
                    w(if to {
                        "receiver - 1 ns | e1 | e2 | e3 - timed out"
                    } else {
                        "receiver - 1 ns | e1 | e2 | e3"
                    });
                    ack.notify();
                    s.print("*** wait(t,and_list)\n");
                    let to = h.wait_timeout(t1, &e1 & &e2 & &e3).await;
                    w(if to {
                        "receiver - 1 ns | e1 & e2 & e3 - timed out"
                    } else {
                        "receiver - 1 ns | e1 & e2 & e3"
                    });
                    s.stop();
                    w("receiver - stop");
                    h.wait(ZERO).await;
                }
            });
            sc.start(sim);
        },
    );
}

/// A `next_trigger` argument of test11 and test12.
#[derive(Clone, Copy)]
enum Trig {
    Or(&'static [usize]),
    And(&'static [usize]),
    After(SimTime),
    OrTimeout(SimTime, &'static [usize]),
    AndTimeout(SimTime, &'static [usize]),
}

impl Trig {
    fn arm(self, h: &tlm::SimHandle, e: &[Event; 3]) {
        let or = |ix: &[usize]| {
            let mut l = tlm::EventOrList::new(&e[ix[0]]);
            for &i in &ix[1..] {
                l |= &e[i];
            }
            l
        };
        let and = |ix: &[usize]| {
            let mut l = tlm::EventAndList::new(&e[ix[0]]);
            for &i in &ix[1..] {
                l &= &e[i];
            }
            l
        };
        match self {
            Trig::Or(ix) => h.next_trigger(or(ix)),
            Trig::And(ix) => h.next_trigger(and(ix)),
            Trig::After(dt) => h.next_trigger_after(dt),
            Trig::OrTimeout(dt, ix) => h.next_trigger_timeout(dt, or(ix)),
            Trig::AndTimeout(dt, ix) => h.next_trigger_timeout(dt, and(ix)),
        }
    }
}

/// The receiver's states in test11 and test12: the trigger it arms, the line it prints when
/// that trigger fires (with " - timed out" when it may time out), whether it then
/// acknowledges, and the section header printed before arming.
const RECEIVER: [(Trig, &str, bool, Option<&str>); 20] = [
    (Trig::Or(&[0]), "e1", true, Some("next_trigger(e)")),
    (Trig::Or(&[1]), "e2", true, None),
    (Trig::Or(&[2]), "e3", true, None),
    (
        Trig::Or(&[0, 0, 0]),
        "e1 | e1 | e1",
        true,
        Some("next_trigger(or_list)"),
    ),
    (Trig::Or(&[1, 1, 1]), "e2 | e2 | e2", true, None),
    (Trig::Or(&[2, 2, 2]), "e3 | e3 | e3", true, None),
    (Trig::Or(&[0, 1, 2]), "e1 | e2 | e3", true, None),
    (Trig::Or(&[2, 1, 0]), "e3 | e2 | e1", true, None),
    (
        Trig::And(&[0, 0, 0]),
        "e1 & e1 & e1",
        true,
        Some("next_trigger(and_list)"),
    ),
    (Trig::And(&[1, 1, 1]), "e2 & e2 & e2", true, None),
    (Trig::And(&[2, 2, 2]), "e3 & e3 & e3", true, None),
    (Trig::And(&[0, 1, 2]), "e1 & e2 & e3", true, None),
    (Trig::And(&[2, 1, 0]), "e3 & e2 & e1", false, None),
    (Trig::After(ZERO), "0 ns", false, Some("next_trigger(t)")),
    (Trig::After(NS), "1 ns", true, None),
    (
        Trig::OrTimeout(NS, &[0]),
        "1 ns | e1",
        true,
        Some("next_trigger(t,e)"),
    ),
    (Trig::OrTimeout(NS, &[1]), "1 ns | e2", true, None),
    (Trig::OrTimeout(NS, &[2]), "1 ns | e3", true, None),
    (
        Trig::OrTimeout(NS, &[0, 1, 2]),
        "1 ns | e1 | e2 | e3",
        true,
        Some("next_trigger(t,or_list)"),
    ),
    (
        Trig::AndTimeout(NS, &[0, 1, 2]),
        "1 ns | e1 & e2 & e3",
        false,
        Some("next_trigger(t,and_list)"),
    ),
];

/// test11 and test12: test10 with methods and `next_trigger`; with `override_first`, each
/// activation first arms the previous trigger again and then the one that counts.
fn next_trigger_test(golden: &str, override_first: bool) {
    check(golden, |sim, sc| {
        let h = sim.handle();
        let ev = |n: &str| Event::new(&h, &format!("a.{n}"));
        let e = [ev("e1"), ev("e2"), ev("e3")];
        let ack = ev("e_ack");
        let (s, es, k) = (sc.clone(), e.clone(), ack.clone());
        let first = Cell::new(true);
        h.process("a.sender").method(move || {
            let h = &s.h;
            if override_first {
                h.next_trigger_after(ZERO);
            }
            if first.replace(false) {
                if !override_first {
                    h.next_trigger_after(ZERO);
                }
                return;
            }
            es[1].cancel();
            es[2].cancel();
            es[0].notify();
            es[1].notify_after(ZERO);
            es[2].notify_after(NS * 2);
            s.deprecated("timed_out() function is deprecated");
            write(
                &s,
                if h.timed_out() {
                    "sender - timed out"
                } else {
                    "sender"
                },
            );
            h.next_trigger_timeout(NS * 3, &k);
        });
        let (s, state) = (sc.clone(), Cell::new(0usize));
        h.process("a.receiver").method(move || {
            let h = &s.h;
            let i = state.get();
            if i > 0 {
                let (_, label, ack_it, _) = RECEIVER[i - 1];
                let out = i >= 16 && h.timed_out();
                write(
                    &s,
                    &format!(
                        "receiver - {label}{}",
                        if out { " - timed out" } else { "" }
                    ),
                );
                if ack_it {
                    ack.notify();
                }
            }
            if override_first && i > 0 {
                RECEIVER[i - 1].0.arm(h, &e);
            }
            if i == RECEIVER.len() {
                s.stop();
                write(&s, "receiver - stop");
                h.next_trigger_after(ZERO);
            } else {
                let (trig, _, _, header) = RECEIVER[i];
                if let Some(header) = header {
                    s.print(format!("*** {header}\n"));
                }
                trig.arm(h, &e);
            }
            state.set(i + 1);
        });
        sc.start(sim);
    });
}

/// test11: `next_trigger` on events, lists, times and time-outs.
#[test]
fn test11() {
    next_trigger_test("systemc/kernel/sc_event/test11/golden/test11.log", false);
}

/// test12: as test11, each `next_trigger` overriding an earlier one in the same activation.
#[test]
fn test12() {
    next_trigger_test("systemc/kernel/sc_event/test12/golden/test12.log", true);
}
