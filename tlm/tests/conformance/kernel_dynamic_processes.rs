//! Upstream `systemc/kernel/dynamic_processes`: processes spawned during elaboration, by
//! other processes and between runs; joins and barriers.

use tlm::{Barrier, ClockSignal, JoinAll, SimHandle, SimTime};

use crate::harness::{check, Sc};

const NS: SimTime = SimTime::from_ns(1);

/// sc_barrier test01: three threads arriving at 0, 5 and 11 ns leave together.
#[test]
fn barrier_test01() {
    check(
        "systemc/kernel/dynamic_processes/sc_barrier/test01/golden/test01.log",
        |sim, sc| {
            let h = sim.handle();
            let _clock = ClockSignal::new(&h, "clock", NS);
            let b = Barrier::new(&h, "x.m_barrier", 3);
            for (name, delay) in [("a", Some(5)), ("b", Some(11)), ("c", None)] {
                let (s, b) = (sc.clone(), b.clone());
                sim.spawn(&format!("x.{name}"), async move {
                    if let Some(ns) = delay {
                        s.h.wait(NS * ns).await;
                    }
                    b.wait().await;
                    s.line(format!("{} - {name}", s.now()));
                });
            }
            sc.start_for(sim, NS * 1000);
            sc.line("Program completed");
        },
    );
}

/// A spawned process that waits for `n` rising edges and says so.
fn sync(h: &SimHandle, sc: &Sc, clk: &ClockSignal, n: u32) -> tlm::ProcessId {
    let (s, pos) = (sc.clone(), clk.posedge_event());
    h.spawn(&format!("x.sync_{n}"), async move {
        for _ in 0..n {
            pos.wait().await;
        }
        s.line(format!("{}: sync({n}) terminating", s.now()));
    })
}

const COUNTS: [u32; 7] = [3, 4, 5, 5, 7, 11, 21];

/// sc_join test01 and test02: a thread waits for seven spawned threads, spawned during
/// elaboration (test01) or by the waiting thread itself (test02, `SC_FORK`/`SC_JOIN`).
fn join_test(golden: &str, fork_in_thread: bool) {
    check(golden, |sim, sc| {
        let h = sim.handle();
        let clock = ClockSignal::new(&h, "clock", NS);
        let join = JoinAll::new(&h);
        if !fork_in_thread {
            for n in COUNTS {
                join.add(sync(&h, sc, &clock, n));
            }
        }
        let (s, j) = (sc.clone(), join.clone());
        sim.spawn("x.waiting", async move {
            if fork_in_thread {
                for n in COUNTS {
                    j.add(sync(&s.h, &s, &clock, n));
                }
            }
            j.wait().await;
            s.line(format!("{}: waiting waking", s.now()));
        });
        sc.start_for(sim, NS * 1000);
        sc.line("Program completed");
    });
}

#[test]
fn join_test01() {
    join_test(
        "systemc/kernel/dynamic_processes/sc_join/test01/golden/test01.log",
        false,
    );
}

#[test]
fn join_test02() {
    join_test(
        "systemc/kernel/dynamic_processes/sc_join/test02/golden/test02.log",
        true,
    );
}

/// sc_join test04: an asynchronous and a clocked wait for the same set.
#[test]
fn join_test04() {
    check(
        "systemc/kernel/dynamic_processes/sc_join/test04/golden/test04.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let join = JoinAll::new(&h);
            for n in COUNTS {
                join.add(sync(&h, sc, &clock, n));
            }
            let (s, j) = (sc.clone(), join.clone());
            h.process("x.cwaiting")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(async move {
                    j.wait_clocked().await;
                    s.line(format!("{}: clocked wait waking", s.now()));
                });
            let s = sc.clone();
            sim.spawn("x.waiting", async move {
                join.wait().await;
                s.line(format!("{}: asynchronous wait waking", s.now()));
            });
            sc.start_for(sim, NS * 1000);
            sc.line("Program completed");
        },
    );
}

/// sc_join test05: a clocked thread forks the set and joins it clocked (`SC_CJOIN`).
#[test]
fn join_test05() {
    check(
        "systemc/kernel/dynamic_processes/sc_join/test05/golden/test05.log",
        |sim, sc| {
            let h = sim.handle();
            let clock = ClockSignal::new(&h, "clock", NS);
            let (s, c) = (sc.clone(), clock.clone());
            h.process("x.cwaiting")
                .sensitive(&clock.posedge_event())
                .dont_initialize()
                .thread(async move {
                    let join = JoinAll::new(&s.h);
                    for n in COUNTS {
                        join.add(sync(&s.h, &s, &c, n));
                    }
                    join.wait_clocked().await;
                    s.line(format!("{}: clocked wait waking", s.now()));
                });
            sc.start_for(sim, NS * 1000);
            sc.line("Program completed");
        },
    );
}

/// test05: a thread spawned at the start of simulation.
#[test]
fn test05() {
    check(
        "systemc/kernel/dynamic_processes/test05/golden/test05.log",
        |sim, sc| {
            sc.line("spawn thetest");
            let s = sc.clone();
            sim.spawn("m1.thetest", async move {
                s.line("in thetest()");
                s.h.wait(NS * 10).await;
                s.stop();
            });
            sc.start(sim);
        },
    );
}

/// test06: a chain of threads, each spawning the next, started between two runs.
#[test]
fn test06() {
    check(
        "systemc/kernel/dynamic_processes/test06/golden/test06.log",
        |sim, sc| {
            sc.start_for(sim, NS * 10);
            fn stage(
                s: Sc,
                level: u32,
            ) -> std::pin::Pin<Box<dyn std::future::Future<Output = ()>>> {
                Box::pin(async move {
                    let h = s.h.clone();
                    if level < 3 {
                        let next = level + 1;
                        s.line(format!("{}:entering p{level}, spawning p{next}", s.now()));
                        h.spawn(&format!("p{next}"), stage(s.clone(), next));
                    } else {
                        s.line(format!("{}:entering p{level}", s.now()));
                    }
                    h.wait(NS * 10 * u64::from(level)).await;
                    s.line(format!("{}:exiting p{level}", s.now()));
                })
            }
            // p0 is a plain function called from sc_main: run it to its end now.
            let h = sim.handle();
            sc.line(format!("{}:entering p0, spawning p1", sc.now()));
            h.spawn("p1", stage(sc.clone(), 1));
            sc.line(format!("{}:exiting p0", sc.now()));
            sc.start_for(sim, NS * 50);
        },
    );
}
