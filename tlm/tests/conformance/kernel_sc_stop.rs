//! Upstream `systemc/kernel/sc_stop`: stopping in the finish-delta and immediate modes.

use tlm::{ClockSignal, Event, SimTime, StopMode};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// Three threads sensitive to a clock's rising edge each print and stop.
fn three_stoppers(golden: &str, mode: StopMode) {
    check(golden, |sim, sc| {
        let h = sim.handle();
        let clock = ClockSignal::new(&h, "clock", NS);
        for name in ["able", "baker", "charlie"] {
            sc.line(format!("Creating {name}..."));
            let s = sc.clone();
            h.process(&format!("x.{name}"))
                .sensitive(&clock.posedge_event())
                .thread(async move {
                    loop {
                        s.h.wait_sensitive().await;
                        s.line(format!("{name}: {}", s.now()));
                        s.stop();
                    }
                });
        }
        h.set_stop_mode(mode);
        sc.start_for(sim, NS * 100);
    });
}

/// test01: with the immediate mode, only the first thread runs.
#[test]
fn test01() {
    three_stoppers(
        "systemc/kernel/sc_stop/test01/golden/test01.log",
        StopMode::Immediate,
    );
}

/// test02: the delta cycle completes; the second stop is reported.
#[test]
fn test02() {
    three_stoppers(
        "systemc/kernel/sc_stop/test02/golden/test02.log",
        StopMode::FinishDelta,
    );
}

/// test03: an immediate notification after the stop still runs its waiter.
#[test]
fn test03() {
    check(
        "systemc/kernel/sc_stop/test03/golden/test03.log",
        |sim, sc| {
            let h = sim.handle();
            let ev = Event::new(&h, "x.immediate_event");
            sc.line("Creating able...");
            let s = sc.clone();
            h.process("x.able").sensitive(&ev).thread(async move {
                s.h.wait_sensitive().await;
                s.line(format!("able: {}", s.now()));
            });
            sc.line("Creating baker...");
            let s = sc.clone();
            sim.spawn("x.baker", async move {
                s.line(format!("baker: {}: issuing sc_stop()", s.now()));
                s.stop();
                ev.notify();
            });
            sc.start_for(sim, NS * 100);
        },
    );
}
