//! Upstream `systemc/kernel/sc_start`: running for a time, and for one delta cycle at a time
//! (`sc_start(SC_ZERO_TIME)`), with writes from outside the simulation in between.

use tlm::{ClockSignal, Signal, SimTime};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// The steps of sc_start_0/test1: run 1 ns, run one delta, or toggle the signal.
#[derive(Clone, Copy)]
enum Step {
    Run1,
    Run0,
    Tweak,
}

/// sc_start_0/test1: a method on a signal and a clocked thread, driven step by step.
#[test]
fn sc_start_0_test1() {
    use Step::*;
    check(
        "systemc/kernel/sc_start/sc_start_0/test1/golden/test1.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let tweak = Signal::new(&h, "tweak", false);
            let (s, t) = (sc.clone(), tweak.clone());
            h.process("x.comb")
                .sensitive(tweak.changed())
                .method(move || {
                    s.line(format!("  X::comb() - {}  {}", s.now(), u8::from(t.read())))
                });
            let (s, t) = (sc.clone(), tweak.clone());
            h.process("x.sync")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(async move {
                    loop {
                        s.h.wait_sensitive().await;
                        s.line(format!("  X::sync() - {}  {}", s.now(), u8::from(t.read())));
                    }
                });
            sc.line("Event         Start Parameters         End Parameters");
            sc.line("------------- ----------------         --------------");
            sc.line("");
            let steps = [
                Run1, Tweak, Run0, Run0, Run1, Run0, Run0, Tweak, Run0, Tweak, Run0, Run0, Run1,
                Run1, Run0, Tweak, Run0, Run0,
            ];
            let state =
                |sc: &crate::harness::Sc| format!("{}   {}", sc.now(), u8::from(tweak.read()));
            for step in steps {
                let descr = match step {
                    Run1 => "sc_start(1, SC_NS)",
                    Run0 => "sc_start(0, SC_NS)",
                    Tweak => "~tweak     ",
                };
                sc.line(format!("{descr} - {}", state(sc)));
                match step {
                    Run1 => sc.start_for(sim, NS),
                    Run0 => sc.start_for(sim, SimTime::ZERO),
                    Tweak => tweak.write(!tweak.read()),
                }
                sc.line(format!(
                    "                                        {}",
                    state(sc)
                ));
            }
            sc.line("Program completed");
        },
    );
}

/// sc_start_0/test2: a cascade of methods through three signals, run delta by delta while
/// activity is pending, one time step after another.
#[test]
fn sc_start_0_test2() {
    check(
        "systemc/kernel/sc_start/sc_start_0/test2/golden/test2.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let c: Vec<Signal<bool>> = (0..3)
                .map(|i| Signal::new(&h, &format!("dut.m_cascade{i}"), false))
                .collect();
            let (s, c0) = (sc.clone(), c[0].clone());
            h.process("dut.thread")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(async move {
                    loop {
                        s.line(format!("{} {} thread", s.now(), s.delta()));
                        c0.write(!c0.read());
                        s.h.wait_sensitive().await;
                    }
                });
            for i in 0..3 {
                let (s, inp, out) = (sc.clone(), c[i].clone(), c.get(i + 1).cloned());
                h.process(&format!("dut.cascade{i}_monitor"))
                    .sensitive(c[i].changed())
                    .dont_initialize()
                    .method(move || {
                        s.line(format!("{} {} cascade{i}", s.now(), s.delta()));
                        if let Some(o) = &out {
                            o.write(inp.read());
                        }
                    });
            }
            let settle = |sim: &mut tlm::Simulation| loop {
                sc.start_for(sim, SimTime::ZERO);
                if !sim.pending_activity_at_current_time() {
                    break;
                }
            };
            settle(sim);
            sc.line("");
            sc.start_for(sim, NS);
            settle(sim);
            sc.line("");
            sc.start_for(sim, NS);
            settle(sim);
            sc.line("Program completed");
        },
    );
}
