//! Upstream `systemc/kernel/sc_sensitive` and `sc_simcontext/sc_delta_count`: static
//! sensitivity of clocked threads, `wait(n)`, and the delta count.

use std::cell::Cell;
use std::rc::Rc;

use tlm::{ClockSignal, Signal, SimTime};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// sc_sensitive test01: clocked threads on a clock and on a signal toggled by a third.
#[test]
fn sensitive_test01() {
    check(
        "systemc/kernel/sc_sensitive/test01/golden/test01.log",
        |sim, sc| {
            let h = sim.handle();
            let clk = ClockSignal::new(&h, "clk", NS * 10);
            let clk1 = ClockSignal::new(&h, "clk1", NS * 5);
            let channel = Signal::new(&h, "channel", false);
            // SC_CTHREAD: sensitive to the rising edge, first run at the first edge.
            for (name, edge, var) in [
                ("a.main_action1", clk.posedge_event(), "i"),
                ("a.main_action2", channel.posedge_event(), "j"),
            ] {
                let s = sc.clone();
                h.process(name)
                    .sensitive(&edge)
                    .dont_initialize()
                    .thread(async move {
                        let mut i = 0;
                        loop {
                            s.h.wait_sensitive().await;
                            s.line(format!("{var} = {i}"));
                            i += 1;
                        }
                    });
            }
            let (hh, out) = (h.clone(), channel.clone());
            h.process("b.main_action")
                .sensitive(&clk1.posedge_event())
                .dont_initialize()
                .thread(async move {
                    let mut j = true;
                    loop {
                        hh.wait_sensitive().await;
                        out.write(j);
                        j = !j;
                    }
                });
            sc.start_for(sim, NS * 100);
        },
    );
}

/// sc_sensitive test05: `wait(n)` counts rising edges of the static sensitivity.
#[test]
fn sensitive_test05() {
    check(
        "systemc/kernel/sc_sensitive/test05/golden/test05.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let s = sc.clone();
            h.process("tb.exec")
                .sensitive(&clock.posedge_event())
                .thread(async move {
                    loop {
                        for n in [2, 4, 1, 1000] {
                            s.h.wait_sensitive_n(n).await;
                            s.line(s.now());
                        }
                        s.stop();
                    }
                });
            sc.start_for(sim, NS * 2000);
        },
    );
}

/// sc_delta_count: a thread toggling a signal a method is sensitive to, across time steps.
#[test]
fn delta_count() {
    check(
        "systemc/kernel/sc_simcontext/sc_delta_count/golden/sc_delta_count.log",
        |sim, sc| {
            let h = sim.handle();
            let flipper = Signal::new(&h, "tb.m_flipper", false);
            let calls = Rc::new(Cell::new(0));
            let c = calls.clone();
            h.process("tb.method")
                .sensitive(flipper.changed())
                .method(move || c.set(c.get() + 1));
            let (s, f) = (sc.clone(), flipper.clone());
            sim.spawn("tb.thread", async move {
                f.write(!f.read());
                s.h.wait(NS * 2).await;
                s.line(s.delta());
                f.write(!f.read());
                s.h.wait(NS * 3).await;
                s.line(s.delta());
                s.stop();
            });
            sc.start(sim);
            sc.line(format!("Program completed after {}", sc.now()));
            assert_eq!(calls.get(), 3, "initial run and two changes");
        },
    );
}
