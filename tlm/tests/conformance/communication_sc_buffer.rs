//! Upstream `systemc/communication/sc_buffer` and `sc_event_queue`: a buffer notifies every
//! write, an event queue every notification.

use tlm::{ClockSignal, EventQueue, Signal, SimTime};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// sc_buffer test01: writing the same value on each clock edge still wakes the reader.
#[test]
fn buffer_test01() {
    check(
        "systemc/communication/sc_buffer/test01/golden/test01.log",
        |sim, sc| {
            let h = sim.handle();
            let clk = ClockSignal::new(&h, "clock", NS);
            let buf = Signal::new_buffer(&h, "buffer", 0i32);
            let (out, hh) = (buf.clone(), h.clone());
            h.process("a.main_action")
                .sensitive(&clk.posedge_event())
                .thread(async move {
                    loop {
                        hh.wait_sensitive().await;
                        out.write(3);
                    }
                });
            let (s, inp) = (sc.clone(), buf.clone());
            h.process("b.main_action")
                .sensitive(buf.changed())
                .method(move || s.line(format!("{} {}", s.now(), inp.read())));
            sc.start_for(sim, NS * 100);
        },
    );
}

/// sc_event_queue test01: notifications from two clocked senders and from outside the
/// simulation, each triggering the receiver once, and `cancel_all`.
#[test]
fn event_queue_test01() {
    check(
        "systemc/communication/sc_event_queue/test01/golden/test01.log",
        |sim, sc| {
            let h = sim.handle();
            let e = EventQueue::new(&h, "E");
            let s = sc.clone();
            h.process("Rec.P")
                .sensitive(e.event())
                .dont_initialize()
                .method(move || {
                    s.line(format!("{} delta {}: P awakes", s.now(), s.delta()));
                });
            let c1 = ClockSignal::new(&h, "C1", NS * 20);
            let c2 = ClockSignal::new(&h, "C2", NS * 40);
            let (s, hh) = (sc.clone(), h.clone());
            sim.spawn("xyz.P", async move {
                hh.wait(NS * 15).await;
                s.line(format!("{} delta {}: xyz awakes", s.now(), s.delta()));
            });
            for (name, clk) in [("S1.P", &c1), ("S2.P", &c2)] {
                let q = e.clone();
                h.process(name)
                    .sensitive(&clk.posedge_event())
                    .dont_initialize()
                    .method(move || {
                        for dt in [0, 0, 1, 1] {
                            q.notify_after(NS * dt);
                        }
                    });
            }
            sc.start_for(sim, NS * 10);
            for dt in [5, 3, 5, 8] {
                e.notify_after(NS * dt);
            }
            sc.start_for(sim, NS * 40);
            for dt in [3, 3, 4, 0] {
                e.notify_after(NS * dt);
            }
            e.cancel_all();
            sc.start_for(sim, NS * 40);
        },
    );
}
