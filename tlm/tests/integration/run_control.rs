use tlm::{BlockedOn, Event, Fifo, Limit, Limits, SimError, SimTime, Simulation};

use crate::Log;

fn ns(n: u64) -> SimTime {
    SimTime::from_ns(n)
}

#[test]
fn deadlock_names_each_blocked_process_and_channel() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let a: Fifo<u32> = Fifo::new(&h, "top.a_to_b", 1);
    let b: Fifo<u32> = Fifo::new(&h, "top.b_to_a", 1);
    let never = Event::new(&h, "top.never");
    let (a1, b1, hh) = (a.clone(), b.clone(), h.clone());
    sim.spawn("top.ping", async move {
        hh.wait(ns(2)).await;
        let v = b1.read().await;
        a1.write(v).await;
    });
    let (a2, b2) = (a.clone(), b.clone());
    sim.spawn("top.pong", async move {
        let v = a2.read().await;
        b2.write(v).await;
    });
    let e = never.clone();
    sim.spawn_daemon("top.server", async move {
        e.wait().await;
    });
    let err = sim.run().unwrap_err();
    let SimError::Deadlock { at, blocked } = &err else {
        panic!("expected deadlock, got {err:?}");
    };
    assert_eq!(*at, ns(2));
    let names: Vec<_> = blocked
        .iter()
        .map(|b| (b.process.as_str(), b.waiting_on.as_str(), b.op, b.daemon))
        .collect();
    assert_eq!(
        names,
        [
            ("top.ping", "top.b_to_a", BlockedOn::Read, false),
            ("top.pong", "top.a_to_b", BlockedOn::Read, false),
            ("top.server", "top.never", BlockedOn::Event, true),
        ]
    );
    assert_eq!(
        err.to_string(),
        "deadlock at 2 ns: top.ping reading FIFO top.b_to_a; top.pong reading FIFO top.a_to_b; \
         top.server (daemon) waiting on event top.never"
    );
}

#[test]
fn blocked_writer_is_a_deadlock() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let f: Fifo<u32> = Fifo::new(&h, "top.full", 1);
    sim.spawn("top.w", async move {
        f.write(1).await;
        f.write(2).await;
    });
    match sim.run() {
        Err(SimError::Deadlock { blocked, .. }) => {
            assert_eq!(blocked.len(), 1);
            assert_eq!(blocked[0].op, BlockedOn::Write);
            assert_eq!(blocked[0].waiting_on, "top.full");
        }
        other => panic!("expected deadlock, got {other:?}"),
    }
}

#[test]
fn idle_daemons_are_not_a_deadlock_and_run_resumes_after_outside_writes() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let req: Fifo<u32> = Fifo::new(&h, "top.req", 4);
    let resp: Fifo<u32> = Fifo::new(&h, "top.resp", 4);
    let (rq, rs, hh) = (req.clone(), resp.clone(), h.clone());
    sim.spawn_daemon("top.server", async move {
        loop {
            let v = rq.read().await;
            hh.wait(ns(5)).await;
            rs.write(v * 10).await;
        }
    });
    assert_eq!(sim.run().unwrap().end_time, SimTime::ZERO);
    // Host writes from outside the simulation, then runs again.
    req.try_write(1).unwrap();
    req.try_write(2).unwrap();
    let stats = sim.run().unwrap();
    assert_eq!(stats.end_time, ns(10));
    assert_eq!(resp.try_read(), Some(10));
    assert_eq!(resp.try_read(), Some(20));
    // Spawn a host process for the next batch and run again.
    let (rq, rs, hh) = (req.clone(), resp.clone(), h.clone());
    let got = Log::default();
    let g = got.clone();
    sim.spawn("top.host1", async move {
        rq.write(3).await;
        let v = rs.read().await;
        g.push(format!("{v} at {}", hh.now()));
    });
    sim.run().unwrap();
    assert_eq!(got.lines(), ["30 at 15 ns"]);
    assert!(sim.blocked().iter().all(|b| b.daemon));
}

#[test]
fn run_until_stops_at_time_and_resumes() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let (hh, l) = (h.clone(), log.clone());
    sim.spawn("top.tick", async move {
        for _ in 0..5 {
            hh.wait(ns(10)).await;
            l.push(hh.now().to_string());
        }
    });
    let s = sim.run_until(ns(25)).unwrap();
    assert_eq!(s.end_time, ns(25));
    assert_eq!(log.lines(), ["10 ns", "20 ns"]);
    sim.run_until(ns(30)).unwrap();
    assert_eq!(log.lines(), ["10 ns", "20 ns", "30 ns"]);
    let s = sim.run().unwrap();
    assert_eq!(s.end_time, ns(50));
    // With nothing left, run_until still advances time.
    assert_eq!(sim.run_until(ns(70)).unwrap().end_time, ns(70));
}

#[test]
fn stop_ends_the_run_and_run_resumes() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let (hh, l) = (h.clone(), log.clone());
    sim.spawn("top.p", async move {
        for i in 0..4 {
            hh.wait(ns(1)).await;
            l.push(format!("{i}"));
            if i == 1 {
                hh.stop();
            }
        }
    });
    assert_eq!(sim.run().unwrap().end_time, ns(2));
    assert_eq!(log.lines(), ["0", "1"]);
    assert_eq!(sim.run().unwrap().end_time, ns(4));
    assert_eq!(log.lines(), ["0", "1", "2", "3"]);
}

#[test]
fn limits_are_errors() {
    let forever = |sim: &Simulation| {
        let h = sim.handle();
        sim.spawn("top.forever", async move {
            loop {
                h.wait(ns(1)).await;
            }
        });
    };
    let mut sim = Simulation::new();
    forever(&sim);
    sim.set_limits(Limits {
        max_time: Some(ns(100)),
        max_events: None,
    });
    assert_eq!(
        sim.run(),
        Err(SimError::LimitReached {
            at: ns(100),
            limit: Limit::MaxTime(ns(100)),
        })
    );
    let mut sim = Simulation::new();
    forever(&sim);
    sim.set_limits(Limits {
        max_time: None,
        max_events: Some(50),
    });
    let err = sim.run().unwrap_err();
    assert_eq!(err.to_string(), "limit of 50 activations reached at 50 ns");
    // Resumable: a second run gets a fresh budget.
    assert!(matches!(
        sim.run(),
        Err(SimError::LimitReached { at, .. }) if at == ns(100)
    ));
}

#[test]
fn processes_spawned_inside_processes_run() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let (hh, l) = (h.clone(), log.clone());
    sim.spawn("top.parent", async move {
        hh.wait(ns(1)).await;
        let (h2, l2) = (hh.clone(), l.clone());
        let child = hh.spawn("top.parent.child", async move {
            l2.push(format!("child at {}", h2.now()));
        });
        hh.wait(ns(1)).await;
        assert!(hh.is_done(child));
        assert_eq!(hh.process_name(child), "top.parent.child");
        l.push("parent done");
    });
    sim.run().unwrap();
    assert_eq!(log.lines(), ["child at 1 ns", "parent done"]);
}

/// The host pattern: values written from outside between runs, read by a process spawned
/// for the next run (the write becomes readable after that run's first update phase).
#[test]
fn outside_writes_reach_a_process_spawned_in_the_next_run() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let rays: Fifo<u32> = Fifo::new(&h, "top.host.rays", 4);
    let log = Log::default();
    for batch in 0..2u32 {
        rays.try_write(10 * batch).unwrap();
        rays.try_write(10 * batch + 1).unwrap();
        let (rx, hh, l) = (rays.clone(), h.clone(), log.clone());
        sim.spawn(&format!("top.host.batch{batch}"), async move {
            for _ in 0..2 {
                let v = rx.read().await;
                l.push(format!("{v} at {} d{}", hh.now(), hh.delta()));
                hh.wait(ns(1)).await;
            }
        });
        sim.run().unwrap();
    }
    assert_eq!(
        log.lines(),
        [
            "0 at 0 ps d1",
            "1 at 1 ns d2",
            "10 at 2 ns d4",
            "11 at 3 ns d5"
        ]
    );
}

/// The handle of a finished or killed dynamic process keeps naming that process: a finished
/// thread's slot goes to a later process, but the handle carries the slot's incarnation, so
/// control requests on an old handle never reach a process spawned later (and the name of a
/// process whose slot was taken is empty); a killed process keeps its slot and its name.
#[test]
fn handles_of_finished_and_killed_processes_never_alias_later_ones() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let (hh, l) = (h.clone(), log.clone());
    sim.spawn("top.parent", async move {
        let h2 = hh.clone();
        let done = hh.spawn("top.short", async move { h2.wait(ns(1)).await });
        let h2 = hh.clone();
        let killed = hh.spawn("top.long", async move { h2.wait(ns(100)).await });
        hh.wait(ns(2)).await;
        hh.kill(killed);
        hh.wait(ns(1)).await;
        assert!(hh.is_done(done) && hh.is_done(killed));
        let later: Vec<_> = (0..4)
            .map(|i| {
                let (h2, l2) = (hh.clone(), l.clone());
                hh.spawn(&format!("top.later{i}"), async move {
                    h2.wait(ns(5)).await;
                    l2.push(format!("later{i} at {}", h2.now()));
                })
            })
            .collect();
        for p in &later {
            assert!(*p != done && *p != killed);
        }
        // Requests on the old handles: nothing they could reach is running.
        hh.kill(done);
        hh.suspend(killed);
        hh.kill(killed);
        hh.disable(done);
        assert_eq!(hh.process_name(done), "");
        assert_eq!(hh.process_name(killed), "top.long");
        for p in later {
            hh.join(p).await;
        }
        l.push(format!("joined at {}", hh.now()));
    });
    sim.run().unwrap();
    assert_eq!(
        log.lines(),
        [
            "later0 at 8 ns",
            "later1 at 8 ns",
            "later2 at 8 ns",
            "later3 at 8 ns",
            "joined at 8 ns"
        ]
    );
}

/// Slots of finished threads are reused, and nothing the old process left wakes the new
/// one: a thread statically sensitive to an event ends, a later thread takes its slot, and
/// the event no longer reaches that slot; the old handle is done, its control requests and
/// join reach nothing.
#[test]
fn a_reused_slot_is_not_woken_by_what_its_last_process_left() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let tick = tlm::Event::new(&h, "top.tick");
    let (hh, l) = (h.clone(), log.clone());
    let old = h
        .process("top.old")
        .sensitive(&tick)
        .dont_initialize()
        .thread(async move {
            l.push(format!("old at {}", hh.now()));
        });
    let (hh, l, t) = (h.clone(), log.clone(), tick.clone());
    sim.spawn("top.main", async move {
        hh.wait(ns(1)).await;
        t.notify(); // `old` runs once and ends
        hh.wait(ns(1)).await;
        assert!(hh.is_done(old));
        // The new process waits on its own static sensitivity: were the slot still in
        // `tick`'s list, `tick` would wake it.
        let other = tlm::Event::new(&hh, "top.other");
        let (h2, l2) = (hh.clone(), l.clone());
        let new = hh
            .process("top.new")
            .sensitive(&other)
            .dont_initialize()
            .thread(async move {
                l2.push(format!("new at {}", h2.now()));
            });
        other.notify_after(ns(10));
        assert!(new != old);
        hh.wait(ns(1)).await;
        t.notify(); // reaches nobody
        hh.kill(old); // a stale handle: nothing happens
        hh.suspend(old);
        hh.join(old).await;
        assert!(hh.is_done(old) && !hh.is_done(new));
        assert_eq!(hh.process_name(old), "");
        assert_eq!(hh.process_name(new), "top.new");
        hh.join(new).await;
        l.push(format!("joined at {}", hh.now()));
    });
    sim.run().unwrap();
    assert_eq!(
        log.lines(),
        ["old at 1 ns", "new at 12 ns", "joined at 12 ns"]
    );
}
