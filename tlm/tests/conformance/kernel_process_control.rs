//! Upstream `systemc/kernel/process_control`: kill, suspend, resume, disable, enable, reset
//! and synchronous reset of threads, by other processes and by themselves.

use std::cell::Cell;
use std::rc::Rc;

use tlm::{ClockSignal, Event, ProcessId, SimTime};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// test04: a clocked thread suspends and disables itself; a master resumes, enables,
/// turns synchronous reset on and off, and resets it.
#[test]
fn test04() {
    check(
        "systemc/kernel/process_control/test04/golden/test04.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let pos = clock.posedge_event();
            let slave_id = Rc::new(Cell::new(None::<ProcessId>));
            let (s, id) = (sc.clone(), slave_id.clone());
            let master = move || {
                let (s, id) = (s.clone(), id.clone());
                async move {
                    let h = s.h.clone();
                    let slave = id.get().expect("slave created");
                    let say =
                        |m: &str| s.line(format!("{}:master -                    {m}", s.now()));
                    loop {
                        h.wait_sensitive_n(3).await;
                        say("resuming slave");
                        h.resume(slave);
                        h.wait_sensitive_n(3).await;
                        say("enabling slave");
                        h.enable(slave);
                        h.wait_sensitive().await;
                        say("sync reset on slave");
                        h.sync_reset_on(slave);
                        h.wait_sensitive_n(3).await;
                        say("sync reset off slave");
                        h.sync_reset_off(slave);
                        h.wait_sensitive_n(3).await;
                        say("async reset on slave");
                        h.reset(slave);
                        h.wait_sensitive_n(20).await;
                        s.stop();
                    }
                }
            };
            h.process("dut.master")
                .sensitive(&pos)
                .dont_initialize()
                .resettable(master);
            let s = sc.clone();
            let slave = h
                .process("dut.slave")
                .sensitive(&pos)
                .dont_initialize()
                .resettable(move || {
                    let s = s.clone();
                    async move {
                        let h = s.h.clone();
                        let me = h.current_process_id().expect("in a process");
                        let say = |m: &str| s.line(format!("{}:slave - {m}", s.now()));
                        say("in reset");
                        loop {
                            h.wait_sensitive().await;
                            say("self-suspend...");
                            h.suspend_self().await;
                            say("... resumed");
                            h.wait_sensitive().await;
                            say("self-disable ...");
                            h.disable(me);
                            say("... executing ...");
                            h.wait_sensitive().await;
                            say("... enabled");
                            h.wait_sensitive_n(3).await;
                        }
                    }
                });
            slave_id.set(Some(slave));
            sc.start(sim);
            sc.line("Program completed");
        },
    );
}

/// test08: a thread suspended while its event fires, reset while suspended, resumed.
#[test]
fn test08() {
    check(
        "systemc/kernel/process_control/test08/golden/test08.log",
        |sim, sc| {
            let h = sim.handle();
            let event1 = Event::new(&h, "event1");
            let (s, e) = (sc.clone(), event1.clone());
            let t = h.process("dut.thread").resettable(move || {
                let (s, e) = (s.clone(), e.clone());
                async move {
                    s.line(format!("{} target: initializing", s.now()));
                    loop {
                        e.wait().await;
                        s.line(format!("{} target: awoke", s.now()));
                    }
                }
            });
            let s = sc.clone();
            sim.spawn("tb.tb_thread", async move {
                let h = s.h.clone();
                let say = |m: &str| s.line(format!("{} tb: {m}", s.now()));
                h.wait(NS * 10).await;
                say("firing event ");
                event1.notify();
                h.wait(NS * 10).await;
                say("suspending target ");
                h.suspend(t);
                h.wait(NS * 10).await;
                say("firing event while target suspended");
                event1.notify();
                h.wait(NS * 10).await;
                say("resetting target ");
                h.reset(t);
                h.wait(NS * 10).await;
                say("resuming target");
                h.resume(t);
                h.wait(NS * 10).await;
                say("10ns after resume");
                h.wait(NS * 10).await;
                say("firing event again");
                event1.notify();
                h.wait(NS * 10).await;
                say("stopping");
                s.stop();
            });
            sc.start(sim);
            sc.line("Program completed");
        },
    );
}

/// test09: killing a thread that waits on an event list.
#[test]
fn test09() {
    check(
        "systemc/kernel/process_control/test09/golden/sc_event_list_kill.log",
        |sim, sc| {
            let h = sim.handle();
            let none = Event::new(&h, "none");
            let t2 = Rc::new(Cell::new(None::<ProcessId>));
            let (s, t2h) = (sc.clone(), t2.clone());
            sim.spawn("top.thread_1", async move {
                s.info("thread_1", "waiting");
                s.h.wait(NS).await;
                s.info("thread_1", "killing other thread");
                s.h.kill(t2h.get().expect("created"));
                s.info("thread_1", "thread finished");
            });
            let s = sc.clone();
            let id = sim.spawn("top.thread_2", async move {
                let mut list = tlm::EventOrList::new(&none);
                list |= &none;
                s.info("thread_2", "waiting on sc_event_list");
                list.wait().await;
                s.info("thread_2", "this will never be printed");
            });
            t2.set(Some(id));
            sc.start(sim);
        },
    );
}

/// reset/method_self_reset: a clocked method that resets itself every third activation:
/// the reset ends the activation at once (the C++ unwinding; nothing after it runs) and
/// runs the method again right away.
#[test]
fn method_self_reset() {
    check(
        "systemc/kernel/process_control/reset/method_self_reset/golden/method_self_reset.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let trigger = Rc::new(Cell::new(0));
            let s = sc.clone();
            h.process("dut.method")
                .sensitive(&clock.posedge_event())
                .method(move || {
                    s.line("Entry ");
                    let t = trigger.get();
                    trigger.set(t + 1);
                    match t {
                        0 => {
                            s.line("Issuing self reset ");
                            let me = s.h.current_process_id().expect("in a process");
                            s.h.reset(me);
                            return;
                        }
                        1 => {}
                        _ => trigger.set(0),
                    }
                    s.line("Exit ");
                });
            sc.start_for(sim, NS * 3);
            sc.line("Program completed");
        },
    );
}

/// disable_enable/test1: a clocked thread, a clocked method and a thread each disable
/// themselves when they start; a stimulator enables them 10 ns apart, after which each
/// counts its activations to its end.
#[test]
fn disable_enable_test1() {
    check(
        "systemc/kernel/process_control/disable_enable/test1/golden/test1.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let stamp = |s: &crate::harness::Sc| format!("{}[{}]: ", s.now(), s.delta());
            // Whether each target is disabled (the C++ `m_state_*`).
            let (cthread_off, method_off, thread_off) = (
                Rc::new(Cell::new(false)),
                Rc::new(Cell::new(false)),
                Rc::new(Cell::new(false)),
            );
            let handles: Rc<Cell<Option<[ProcessId; 3]>>> = Rc::default();

            let (s, hs) = (sc.clone(), handles.clone());
            let (c, m, t) = (cthread_off.clone(), method_off.clone(), thread_off.clone());
            sim.spawn("top.stimulator0", async move {
                let h = s.h.clone();
                let [ct, me, th] = hs.get().expect("targets created");
                for (what, p, off) in [
                    ("target_cthread0", ct, &c),
                    ("target_method0", me, &m),
                    ("target_thread0", th, &t),
                ] {
                    h.wait(NS * 10).await;
                    s.line("");
                    s.line(format!("{}stimulator: enabling {what}", stamp(&s)));
                    s.line("");
                    off.set(false);
                    h.enable(p);
                }
                h.wait(NS * 1000).await;
                s.line("");
                s.line(format!("{}stimulator: terminating", stamp(&s)));
                s.stop();
            });

            let (s, off) = (sc.clone(), cthread_off.clone());
            let ct = h
                .process("top.target_cthread0")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(async move {
                    let h = s.h.clone();
                    let name = "target_cthread0";
                    s.line(format!("{}{name}: starting", stamp(&s)));
                    s.line(format!("{}{name}: issuing self disable", stamp(&s)));
                    off.set(true);
                    h.disable(h.current_process_id().expect("in a process"));
                    s.line(format!("{}{name}: after issuing self disable", stamp(&s)));
                    s.line("");
                    for _ in 0..100 {
                        h.wait_sensitive().await;
                        if off.get() {
                            s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                        }
                    }
                    s.line(format!("{}{name}: terminating", stamp(&s)));
                });

            let (s, off) = (sc.clone(), method_off.clone());
            let state = Cell::new(0);
            let me = h
                .process("top.target_method0")
                .sensitive(&clock.posedge_event())
                .method(move || {
                    let name = "target_method0";
                    match state.get() {
                        0 => {
                            s.line(format!("{}{name}: starting", stamp(&s)));
                            s.line(format!("{}{name}: issuing self disable", stamp(&s)));
                            off.set(true);
                            s.h.disable(s.h.current_process_id().expect("in a process"));
                            s.line(format!("{}{name}: after issuing self disable", stamp(&s)));
                            s.line("");
                        }
                        99 => s.line(format!("{}{name}: terminating", stamp(&s))),
                        _ => {
                            if off.get() {
                                s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                            }
                        }
                    }
                    state.set(state.get() + 1);
                });

            let (s, off) = (sc.clone(), thread_off.clone());
            let th = sim.spawn("top.target_thread0", async move {
                let h = s.h.clone();
                let name = "target_thread0";
                s.line(format!("{}{name}: starting", stamp(&s)));
                s.line(format!("{}{name}: issuing self disable", stamp(&s)));
                off.set(true);
                h.disable(h.current_process_id().expect("in a process"));
                s.line(format!("{}{name}: after issuing self disable", stamp(&s)));
                s.line("");
                h.wait(NS * 80).await;
                if off.get() {
                    s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                }
                s.line(format!("{}{name}: terminating", stamp(&s)));
            });
            handles.set(Some([ct, me, th]));
            sc.start(sim);
        },
    );
}

/// suspend_resume/test1: a clocked thread, a clocked method and a thread each suspend
/// themselves when they start; a stimulator resumes them 10 ns apart: the threads go on
/// from their suspension, the method (triggered meanwhile) runs at its resume.
#[test]
fn suspend_resume_test1() {
    check(
        "systemc/kernel/process_control/suspend_resume/test1/golden/test1.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let stamp = |s: &crate::harness::Sc| format!("{}[{}]: ", s.now(), s.delta());
            // Whether each target is suspended (the C++ `m_state_*`).
            let (cthread_off, method_off, thread_off) = (
                Rc::new(Cell::new(false)),
                Rc::new(Cell::new(false)),
                Rc::new(Cell::new(false)),
            );
            let handles: Rc<Cell<Option<[ProcessId; 3]>>> = Rc::default();

            let (s, hs) = (sc.clone(), handles.clone());
            let (c, m, t) = (cthread_off.clone(), method_off.clone(), thread_off.clone());
            sim.spawn("top.stimulator0", async move {
                let h = s.h.clone();
                let [ct, me, th] = hs.get().expect("targets created");
                for (what, p, off) in [
                    ("target_cthread0", ct, &c),
                    ("target_method0", me, &m),
                    ("target_thread0", th, &t),
                ] {
                    h.wait(NS * 10).await;
                    s.line("");
                    s.line(format!("{}stimulator: resuming {what}", stamp(&s)));
                    s.line("");
                    off.set(false);
                    h.resume(p);
                }
                h.wait(NS * 1000).await;
                s.line("");
                s.line(format!("{}stimulator: terminating", stamp(&s)));
                s.stop();
            });

            let (s, off) = (sc.clone(), cthread_off.clone());
            let ct = h
                .process("top.target_cthread0")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(async move {
                    let h = s.h.clone();
                    let name = "target_cthread0";
                    s.line(format!("{}{name}: starting", stamp(&s)));
                    s.line(format!("{}{name}: issuing self suspend", stamp(&s)));
                    s.line("");
                    off.set(true);
                    h.suspend_self().await;
                    s.line(format!("{}{name}: back from self suspend", stamp(&s)));
                    for _ in 0..100 {
                        if off.get() {
                            s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                        }
                        h.wait_sensitive().await;
                    }
                    s.line(format!("{}{name}: terminating", stamp(&s)));
                });

            let (s, off) = (sc.clone(), method_off.clone());
            let state = Cell::new(0);
            let me = h
                .process("top.target_method0")
                .sensitive(&clock.posedge_event())
                .method(move || {
                    let name = "target_method0";
                    match state.get() {
                        0 => {
                            s.line(format!("{}{name}: starting", stamp(&s)));
                            s.line(format!("{}{name}: issuing self suspend", stamp(&s)));
                            off.set(true);
                            s.h.suspend(s.h.current_process_id().expect("in a process"));
                            s.line(format!("{}{name}: after issuing self suspend", stamp(&s)));
                            s.line("");
                        }
                        99 => s.line(format!("{}{name}: terminating", stamp(&s))),
                        n => {
                            if n == 1 {
                                s.line(format!("{}{name}: back from self suspend", stamp(&s)));
                            }
                            if off.get() {
                                s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                            }
                        }
                    }
                    state.set(state.get() + 1);
                });

            let (s, off) = (sc.clone(), thread_off.clone());
            let th = sim.spawn("top.target_thread0", async move {
                let h = s.h.clone();
                let name = "target_thread0";
                s.line(format!("{}{name}: starting", stamp(&s)));
                s.line(format!("{}{name}: issuing self suspend", stamp(&s)));
                s.line("");
                off.set(true);
                h.suspend_self().await;
                s.line(format!("{}{name}: back from self suspend", stamp(&s)));
                h.wait(NS * 80).await;
                if off.get() {
                    s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                }
                s.line(format!("{}{name}: terminating", stamp(&s)));
            });
            handles.set(Some([ct, me, th]));
            sc.start(sim);
        },
    );
}

/// disable_enable/test2: a stimulator disables and enables a clocked thread, a clocked
/// method and a thread on the falling edge in turn, twice; the targets' states are signals.
#[test]
fn disable_enable_test2() {
    check(
        "systemc/kernel/process_control/disable_enable/test2/golden/test2.log",
        |sim, sc| {
            const DISABLED: i32 = 0;
            const NORMAL: i32 = 1;
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS * 2);
            let stamp = |s: &crate::harness::Sc| format!("{}[{}]: ", s.now(), s.delta());
            let state = |n: &str| tlm::Signal::new(&h, &format!("top.m_state_{n}"), NORMAL);
            let states = [state("cthread0"), state("method0"), state("thread0")];
            let handles: Rc<Cell<Option<[ProcessId; 3]>>> = Rc::default();

            let (s, hs, st) = (sc.clone(), handles.clone(), states.clone());
            sim.spawn("top.stimulator0", async move {
                let h = s.h.clone();
                let ps = hs.get().expect("targets created");
                let names = ["cthread0", "method0", "thread0"];
                h.wait(NS * 2).await;
                for (enable, i) in [false, true, false, true]
                    .into_iter()
                    .flat_map(|e| (0..3).map(move |i| (e, i)))
                {
                    s.line("");
                    let what = if enable { "enabling" } else { "disabling" };
                    s.line(format!(
                        "{}stimulator: {what} target_{}",
                        stamp(&s),
                        names[i]
                    ));
                    st[i].write(if enable { NORMAL } else { DISABLED });
                    if enable {
                        h.enable(ps[i]);
                    } else {
                        h.disable(ps[i]);
                    }
                    s.line("");
                    h.wait(NS * 3).await;
                }
                h.wait(NS * 1000).await;
                s.line("");
                s.line(format!("{}stimulator: terminating", stamp(&s)));
                s.stop();
            });

            let target_thread = |name: &'static str, st: tlm::Signal<i32>| {
                let s = sc.clone();
                async move {
                    s.line(format!("{}{name}: starting", stamp(&s)));
                    for _ in 0..10 {
                        s.h.wait_sensitive().await;
                        if st.read() == DISABLED {
                            s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                        } else {
                            s.line(format!("{}{name}: active", stamp(&s)));
                        }
                    }
                    s.line(format!("{}{name}: terminating", stamp(&s)));
                }
            };
            let ct = h
                .process("top.target_cthread0")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(target_thread("target_cthread0", states[0].clone()));

            let (s, st) = (sc.clone(), states[1].clone());
            let count = Cell::new(0);
            let me = h
                .process("top.target_method0")
                .sensitive(&clock.posedge_event())
                .method(move || {
                    let name = "target_method0";
                    match count.get() {
                        0 => s.line(format!("{}{name}: starting", stamp(&s))),
                        19 => s.line(format!("{}{name}: terminating", stamp(&s))),
                        n => {
                            if st.read() == DISABLED {
                                s.line(format!("{}{name}: ERROR should not see this", stamp(&s)));
                            } else if n < 18 {
                                s.line(format!("{}{name}: active", stamp(&s)));
                            }
                        }
                    }
                    count.set(count.get() + 1);
                });

            let th = h
                .process("top.target_thread0")
                .sensitive(&clock.negedge_event())
                .thread(target_thread("target_thread0", states[2].clone()));
            handles.set(Some([ct, me, th]));
            sc.start(sim);
        },
    );
}
