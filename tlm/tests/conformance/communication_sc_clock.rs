//! Upstream `systemc/communication/sc_clock`: a clock's attributes, initial value and time.

use tlm::{ClockSignal, SimTime};

use crate::harness::{check, sc_time};

const NS: SimTime = SimTime::from_ns(1);

/// test03: `dump` of two clocks, one starting low, one high.
#[test]
fn test03() {
    check(
        "systemc/communication/sc_clock/test03/golden/test03.log",
        |sim, sc| {
            let h = sim.handle();
            for (name, first) in [("c1", true), ("c2", false)] {
                let c = ClockSignal::builder(&h, name)
                    .period(NS * 8)
                    .duty_cycle(0.1)
                    .start_time(NS * 2)
                    .posedge_first(first)
                    .build();
                let v = |b: bool| u8::from(b);
                sc.line(format!("     name = {}", c.name()));
                sc.line(format!("    value = {}", v(c.read())));
                sc.line(format!("new value = {}", v(c.signal().new_value())));
                sc.line("");
            }
        },
    );
}

/// test04: the time after two runs of 8 ns and 2 ns.
#[test]
fn test04() {
    check(
        "systemc/communication/sc_clock/test04/golden/test04.log",
        |sim, sc| {
            let h = sim.handle();
            let _c1 = ClockSignal::builder(&h, "c1")
                .period(NS * 8)
                .duty_cycle(0.1)
                .start_time(NS * 2)
                .build();
            sc.start_for(sim, NS * 8);
            sc.line(format!("current time is: {}", sc_time(h.now())));
            sc.start_for(sim, NS * 2);
            sc.line(format!("now, the current time is: {}", sc_time(h.now())));
        },
    );
}
