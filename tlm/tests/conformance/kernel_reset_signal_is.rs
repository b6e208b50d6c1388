//! Upstream `systemc/kernel/reset_signal_is`: clocked threads with a synchronous reset
//! signal, driven by another clocked thread or between runs.

use tlm::{ClockSignal, Signal, SimTime};

use crate::harness::{check, Sc};

const NS: SimTime = SimTime::from_ns(1);

/// The clocked thread under reset: prints at each start, then every third edge.
fn add_cthread(sc: &Sc, clock: &ClockSignal, reset: &Signal<bool>) {
    let s = sc.clone();
    sc.h.process("dut.cthread")
        .sensitive(&clock.posedge_event())
        .dont_initialize()
        .reset_signal(reset, true)
        .resettable(move || {
            let s = s.clone();
            async move {
                s.line(format!("{}: initializing", s.now()));
                loop {
                    s.h.wait_sensitive_n(3).await;
                    s.line(format!("{}: waited 3", s.now()));
                }
            }
        });
}

/// test02 and test04: a second clocked thread drives the reset (through an in-out port in
/// test02, an output port in test04: the same channel).
fn driven_by_resetter(golden: &str) {
    check(golden, |sim, sc| {
        let h = sim.handle();
        let clock = ClockSignal::new(&h, "clock", NS);
        let reset = Signal::new(&h, "reset", false);
        add_cthread(sc, &clock, &reset);
        let s = sc.clone();
        h.process("dut.resetter")
            .sensitive(&clock.posedge_event())
            .dont_initialize()
            .thread(async move {
                let h = s.h.clone();
                for (level, edges) in [(false, 3), (true, 2), (false, 6), (true, 5)] {
                    reset.write(level);
                    h.wait_sensitive_n(edges).await;
                }
                s.stop();
            });
        sc.start(sim);
    });
}

#[test]
fn test02() {
    driven_by_resetter("systemc/kernel/reset_signal_is/test02/golden/test02.log");
}

#[test]
fn test04() {
    driven_by_resetter("systemc/kernel/reset_signal_is/test04/golden/test04.log");
}

/// test03: the reset is written between runs.
#[test]
fn test03() {
    check(
        "systemc/kernel/reset_signal_is/test03/golden/test03.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let reset = Signal::new(&h, "reset", false);
            add_cthread(sc, &clock, &reset);
            for (level, ns) in [(false, 3), (true, 2), (false, 6), (true, 5), (false, 5)] {
                reset.write(level);
                sc.start_for(sim, NS * ns);
            }
        },
    );
}
