//! Upstream `systemc/communication/sc_signal`: the writer policy and its check.
//!
//! check_writer test01-03 also bind `sc_logic`, resolved and `sc_lv` signals (data types this
//! crate does not model); the run stops at the first conflict, on the `int` signal, before
//! those are written twice, so they are left out of the ports.

use tlm::{ClockSignal, Signal, SimTime, WriterPolicy};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// Two methods, on the rising and the falling clock edge, both drive an `int` signal.
fn two_drivers(golden: &str, names: [&str; 3]) {
    check(golden, |sim, sc| {
        let h = sim.handle();
        let clk = ClockSignal::new(&h, "clock", NS);
        let sig_int = Signal::new(&h, names[0], 0i32);
        let sig_bool = Signal::new(&h, names[1], false);
        let buf_int = Signal::new_buffer(&h, names[2], 0i32);
        let (i, b, buf) = (sig_int.clone(), sig_bool.clone(), buf_int.clone());
        h.process("a.main_action1")
            .sensitive(&clk.posedge_event())
            .dont_initialize()
            .method(move || {
                i.write(42);
                b.write(true);
                buf.write(1);
            });
        h.process("a.main_action2")
            .sensitive(&clk.negedge_event())
            .dont_initialize()
            .method(move || {
                sig_int.write(0);
                sig_bool.write(false);
                buf_int.write(0);
            });
        sc.start_for(sim, NS * 20);
    });
}

#[test]
fn check_writer_test01() {
    two_drivers(
        "systemc/communication/sc_signal/check_writer/test01/golden/test01.log",
        ["signal_0", "signal_1", "buffer_0"],
    );
}

#[test]
fn check_writer_test02() {
    two_drivers(
        "systemc/communication/sc_signal/check_writer/test02/golden/test02.log",
        ["signal_0", "signal_1", "buffer_0"],
    );
}

#[test]
fn check_writer_test03() {
    two_drivers(
        "systemc/communication/sc_signal/check_writer/test03/golden/test03.log",
        ["sig_int", "sig_bool", "buf_int"],
    );
}

/// test13: writes from outside the simulation do not count as a second driver.
#[test]
fn check_writer_test13() {
    check(
        "systemc/communication/sc_signal/check_writer/test13/golden/test13.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let data = Signal::new(&h, "data", false);
            let d = data.clone();
            let hh = h.clone();
            h.process("dut.thread")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(async move {
                    d.write(false);
                    loop {
                        hh.wait_sensitive().await;
                    }
                });
            sc.start_for(sim, NS);
            data.write(true);
            sc.start_for(sim, NS);
            sc.line("Program completed");
        },
    );
}

/// test14: two threads write one signal at 1 ns and 10 ns.
#[test]
fn check_writer_test14() {
    check(
        "systemc/communication/sc_signal/check_writer/test14/golden/test14.log",
        |sim, sc| {
            let h = sim.handle();
            let sig = Signal::new(&h, "dut.sig", 0i32);
            for (name, ns, v) in [("dut.p1", 10, 1), ("dut.p2", 1, 0)] {
                let (s, hh) = (sig.clone(), h.clone());
                sim.spawn(name, async move {
                    hh.wait(NS * ns).await;
                    s.write(v);
                });
            }
            sc.start(sim);
            sc.line("Program completed");
        },
    );
}

/// writer_policy test01: one writer is the default policy.
#[test]
fn writer_policy_test01() {
    check(
        "systemc/communication/sc_signal/writer_policy/test01/golden/test01.log",
        |sim, _sc| {
            let sig = Signal::new(&sim.handle(), "signal_0", 0i32);
            assert_eq!(sig.writer_policy(), WriterPolicy::OneWriter);
        },
    );
}
