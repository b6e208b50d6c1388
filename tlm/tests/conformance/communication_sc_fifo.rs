//! Upstream `systemc/communication/sc_fifo`: blocking and non-blocking reads and writes,
//! the data-read and data-written events,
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

/// test04 and test05: blocking bursts, then non-blocking ones that wait for
/// `data_read_event` / `data_written_event` when the FIFO is full / empty: on the event
/// itself (test04) or on the static sensitivity to it (test05).
fn data_events(golden: &str, static_sensitivity: bool) {
    check(golden, |sim, sc| {
        let h = sim.handle();
        let fifo: Fifo<i32> = Fifo::new(&h, "fifo", 10);
        let info = |s: &crate::harness::Sc, who: &str, msg: &dyn std::fmt::Display| {
            s.line(format!("{},{}: {who}: {msg}", s.now(), s.delta()))
        };
        let (out, s) = (fifo.clone(), sc.clone());
        let mut writer = h.process("writer.main_action");
        if static_sensitivity {
            writer = writer.sensitive(&fifo.data_read_event());
        }
        writer.thread(async move {
            let h = s.h.clone();
            let read_event = out.data_read_event();
            let mut val = 0;
            loop {
                h.wait(NS * 10).await;
                info(&s, "writer", &"blocking write");
                for _ in 0..20 {
                    out.write(val).await;
                    val += 1;
                }
                h.wait(NS * 10).await;
                info(&s, "writer", &format!("{} free spaces", out.num_free()));
                info(&s, "writer", &"non-blocking write");
                for _ in 0..20 {
                    while out.try_write(val).is_err() {
                        val += 1;
                        info(&s, "writer", &"waiting");
                        if static_sensitivity {
                            h.wait_sensitive().await;
                        } else {
                            read_event.wait().await;
                        }
                        info(&s, "writer", &"data read event");
                    }
                    val += 1;
                }
            }
        });
        let (inp, s) = (fifo.clone(), sc.clone());
        let mut reader = h.process("reader.main_action");
        if static_sensitivity {
            reader = reader.sensitive(&fifo.data_written_event());
        }
        reader.thread(async move {
            let h = s.h.clone();
            let written_event = inp.data_written_event();
            loop {
                h.wait(NS * 10).await;
                info(&s, "reader", &"blocking read 1");
                for _ in 0..15 {
                    let v = inp.read().await;
                    info(&s, "reader", &v);
                }
                h.wait(NS * 10).await;
                info(
                    &s,
                    "reader",
                    &format!("{} available samples", inp.num_available()),
                );
                info(&s, "reader", &"blocking read 2");
                for _ in 0..15 {
                    let v = inp.read().await;
                    info(&s, "reader", &v);
                }
                h.wait(NS * 10).await;
                info(
                    &s,
                    "reader",
                    &format!("{} available samples", inp.num_available()),
                );
                info(&s, "reader", &"non-blocking read");
                for _ in 0..15 {
                    let v = loop {
                        if let Some(v) = inp.try_read() {
                            break v;
                        }
                        info(&s, "reader", &"waiting");
                        if static_sensitivity {
                            h.wait_sensitive().await;
                        } else {
                            written_event.wait().await;
                        }
                        info(&s, "reader", &"data written event");
                    };
                    info(&s, "reader", &v);
                }
            }
        });
        sc.start_for(sim, NS * 100);
    });
}

#[test]
fn test04() {
    data_events(
        "systemc/communication/sc_fifo/test04/golden/test04.log",
        false,
    );
}

#[test]
fn test05() {
    data_events(
        "systemc/communication/sc_fifo/test05/golden/test05.log",
        true,
    );
}

/// test06: a writer and a reader each bound to three FIFOs through one multi-port
/// (statically sensitive to all their data-read / data-written events), blocking bursts on
/// each in turn; the port's own calls (`num_available`) go to its first FIFO.
#[test]
fn test06() {
    check(
        "systemc/communication/sc_fifo/test06/golden/test06.log",
        |sim, sc| {
            let h = sim.handle();
            let fifos: Vec<Fifo<i32>> = ["fifo", "fifo1", "fifo2"]
                .iter()
                .map(|n| Fifo::new(&h, n, 10))
                .collect();
            let info =
                |s: &crate::harness::Sc, who: &str, iface: usize, msg: &dyn std::fmt::Display| {
                    s.line(format!("{},{}: {who}{iface}: {msg}", s.now(), s.delta()))
                };
            let read_events: Vec<tlm::Event> = fifos.iter().map(|f| f.data_read_event()).collect();
            let (out, s) = (fifos.clone(), sc.clone());
            h.process("writer.main_action")
                .sensitive_to(&read_events)
                .thread(async move {
                    let mut val = 0;
                    loop {
                        s.h.wait(NS * 10).await;
                        for (iface, f) in out.iter().enumerate() {
                            info(&s, "writer", iface, &"blocking write");
                            for _ in 0..20 {
                                f.write(val).await;
                                val += 1;
                            }
                        }
                    }
                });
            let written_events: Vec<tlm::Event> =
                fifos.iter().map(|f| f.data_written_event()).collect();
            let (inp, s) = (fifos.clone(), sc.clone());
            h.process("reader.main_action")
                .sensitive_to(&written_events)
                .thread(async move {
                    loop {
                        s.h.wait(NS * 10).await;
                        for (iface, f) in inp.iter().enumerate() {
                            info(&s, "reader", iface, &"blocking read 1");
                            for _ in 0..15 {
                                let v = f.read().await;
                                info(&s, "reader", iface, &v);
                            }
                        }
                        s.h.wait(NS * 10).await;
                        // The loop variable is past the last port here.
                        let iface = inp.len();
                        let avail = format!("{} available samples", inp[0].num_available());
                        info(&s, "reader", iface, &avail);
                        info(&s, "reader", iface, &"blocking read 2");
                        for (iface, f) in inp.iter().enumerate() {
                            for _ in 0..15 {
                                let v = f.read().await;
                                info(&s, "reader", iface, &v);
                            }
                        }
                    }
                });
            sc.start_for(sim, NS * 100);
        },
    );
}
