//! Upstream `systemc/communication/sc_fifo`: blocking and non-blocking reads and writes,
//! the free and available counts, and the stored values.

use tlm::{Fifo, SimTime};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// test01: a writer of bursts of 20 and a reader of bursts of 15 through a FIFO of 10.
#[test]
fn test01() {
    check(
        "systemc/communication/sc_fifo/test01/golden/test01.log",
        |sim, sc| {
            let h = sim.handle();
            let _c = tlm::ClockSignal::new(&h, "clock", NS);
            let fifo: Fifo<i32> = Fifo::new(&h, "fifo", 10);
            let (out, hh) = (fifo.clone(), h.clone());
            sim.spawn("writer.main_action", async move {
                let mut val = 0;
                loop {
                    hh.wait(NS * 10).await;
                    for _ in 0..20 {
                        out.write(val).await;
                        val += 1;
                    }
                }
            });
            let (inp, s) = (fifo.clone(), sc.clone());
            sim.spawn("reader.main_action", async move {
                loop {
                    s.h.wait(NS * 10).await;
                    for _ in 0..15 {
                        s.line(inp.read().await);
                    }
                    s.line(format!("Available: {}", inp.num_available()));
                }
            });
            sc.start_for(sim, NS * 100);
        },
    );
}

/// test02: the stored values after writes from outside the simulation.
#[test]
fn test02() {
    check(
        "systemc/communication/sc_fifo/test02/golden/test02.log",
        |sim, sc| {
            let a: Fifo<i32> = Fifo::new(&sim.handle(), "fifo_0", 2);
            let show = |a: &Fifo<i32>| {
                sc.print("print\n");
                for v in a.contents() {
                    sc.line(v);
                }
                sc.print("dump\n");
                sc.line(format!("name = {}", a.name()));
                for (i, v) in a.contents().iter().enumerate() {
                    sc.line(format!("value[{i}] = {v}"));
                }
            };
            show(&a);
            sc.line("");
            a.try_write(123).expect("free space");
            show(&a);
            sc.line("");
            a.try_write(321).expect("free space");
            show(&a);
        },
    );
}

/// test03: blocking, then non-blocking transfers with polling every nanosecond.
#[test]
fn test03() {
    check(
        "systemc/communication/sc_fifo/test03/golden/test03.log",
        |sim, sc| {
            let h = sim.handle();
            let fifo: Fifo<i32> = Fifo::new(&h, "fifo", 10);
            let (out, s) = (fifo.clone(), sc.clone());
            sim.spawn("writer.main_action", async move {
                let h = s.h.clone();
                let mut val = 0;
                loop {
                    h.wait(NS * 10).await;
                    s.print("writer: blocking write\n");
                    for _ in 0..20 {
                        out.write(val).await;
                        val += 1;
                    }
                    h.wait(NS * 10).await;
                    s.print(format!("writer: {} free spaces\n", out.num_free()));
                    s.print("writer: non-blocking write\n");
                    for _ in 0..20 {
                        loop {
                            let v = val;
                            val += 1;
                            if out.try_write(v).is_ok() {
                                break;
                            }
                            s.print("writer: waiting\n");
                            h.wait(NS).await;
                        }
                    }
                }
            });
            let (inp, s) = (fifo.clone(), sc.clone());
            sim.spawn("reader.main_action", async move {
                let h = s.h.clone();
                loop {
                    h.wait(NS * 10).await;
                    s.print("reader: blocking read 1\n");
                    for _ in 0..15 {
                        s.line(inp.read().await);
                    }
                    h.wait(NS * 10).await;
                    s.print(format!(
                        "reader: {} available samples\n",
                        inp.num_available()
                    ));
                    s.print("reader: blocking read 2\n");
                    for _ in 0..15 {
                        s.line(inp.read().await);
                    }
                    h.wait(NS * 10).await;
                    s.print(format!(
                        "reader: {} available samples\n",
                        inp.num_available()
                    ));
                    s.print("reader: non-blocking read\n");
                    for _ in 0..15 {
                        let v = loop {
                            if let Some(v) = inp.try_read() {
                                break v;
                            }
                            s.print("reader: waiting\n");
                            h.wait(NS).await;
                        };
                        s.line(v);
                    }
                }
            });
            sc.start_for(sim, NS * 100);
        },
    );
}
