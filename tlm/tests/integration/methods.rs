//! Method processes (SystemC `SC_METHOD`): plain calls run to completion, with static
//! sensitivity (events, a signal's change, a clock's edges), `next_trigger` (time, event,
//! lists, time-outs, back to static), `dont_initialize`, evaluate-update signal semantics and
//! their place among threads in an evaluation phase.

use std::cell::Cell;
use std::rc::Rc;

use tlm::{ClockSignal, Event, Signal, SimTime, Simulation};

use crate::Log;

fn ns(n: u64) -> SimTime {
    SimTime::from_ns(n)
}

/// Statically sensitive to an event, a signal's value change and a clock's rising and
/// falling edges: each method runs once at the start (unless `dont_initialize`), then once
/// per trigger.
#[test]
fn static_sensitivity_to_events_signal_changes_and_clock_edges() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let e = Event::new(&h, "top.e");
    let level = Signal::new(&h, "top.level", 0u32);
    let clk = ClockSignal::new(&h, "top.clk", ns(10));
    let (l, hh) = (log.clone(), h.clone());
    h.process("top.on_e")
        .sensitive(&e)
        .method(move || l.push(format!("on_e {}", hh.now())));
    let (l, hh, lv) = (log.clone(), h.clone(), level.clone());
    h.process("top.on_level")
        .sensitive(level.changed())
        .dont_initialize()
        .method(move || l.push(format!("on_level {} = {}", hh.now(), lv.read())));
    let (l, hh) = (log.clone(), h.clone());
    h.process("top.on_rise")
        .sensitive(&clk.posedge_event())
        .dont_initialize()
        .method(move || l.push(format!("rise {}", hh.now())));
    let (l, hh) = (log.clone(), h.clone());
    h.process("top.on_fall")
        .sensitive(&clk.negedge_event())
        .dont_initialize()
        .method(move || l.push(format!("fall {}", hh.now())));
    let (hh, lv) = (h.clone(), level.clone());
    sim.spawn("top.driver", async move {
        hh.wait(ns(3)).await;
        e.notify();
        lv.write(1);
        hh.wait(ns(4)).await;
        lv.write(1); // no change: no trigger
        hh.wait(ns(1)).await;
        lv.write(2);
    });
    sim.run_for(ns(16)).unwrap();
    assert_eq!(
        log.lines(),
        [
            "on_e 0 ps",
            "rise 0 ps",
            "on_e 3 ns",
            "on_level 3 ns = 1",
            "fall 5 ns",
            "on_level 8 ns = 2",
            "rise 10 ns",
            "fall 15 ns",
        ]
    );
}

/// `next_trigger`: after a time, on an event, on an or-list, on an and-list, on an event
/// with a time-out (and `timed_out`), and back to the static sensitivity; a later call in
/// the same activation replaces an earlier one.
#[test]
fn next_trigger_variants() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let tick = Event::new(&h, "top.tick");
    let (a, b) = (Event::new(&h, "top.a"), Event::new(&h, "top.b"));
    let step = Rc::new(Cell::new(0));
    let (l, hh, s) = (log.clone(), h.clone(), step.clone());
    let (ta, tb) = (a.clone(), b.clone());
    h.process("top.m").sensitive(&tick).method(move || {
        let n = s.get();
        s.set(n + 1);
        l.push(format!("{n} at {} timed_out={}", hh.now(), hh.timed_out()));
        match n {
            0 => hh.next_trigger_after(ns(5)),
            1 => {
                hh.next_trigger(&ta); // replaced by the next call
                hh.next_trigger(&tb);
            }
            2 => hh.next_trigger(&ta | &tb),
            3 => hh.next_trigger(&ta & &tb),
            4 => hh.next_trigger_timeout(ns(4), &ta),
            5 => hh.next_trigger_timeout(ns(100), &ta),
            6 => {
                hh.next_trigger_after(ns(1)); // undone: back to `tick`
                hh.next_trigger_static();
            }
            _ => {}
        }
    });
    let hh = h.clone();
    sim.spawn("top.driver", async move {
        hh.wait(ns(10)).await; // 10 ns: the method waits on b, not a
        a.notify();
        hh.wait(ns(1)).await; // 11 ns
        b.notify();
        hh.wait(ns(1)).await; // 12 ns: or-list
        a.notify();
        hh.wait(ns(1)).await; // 13 ns: and-list, a then b
        a.notify();
        hh.wait(ns(1)).await;
        b.notify(); // 14 ns
        hh.wait(ns(10)).await; // 24 ns: the 4 ns time-out came at 18 ns
        a.notify(); // ends the 100 ns time-out early
        hh.wait(ns(1)).await;
        tick.notify_after(ns(1)); // static again: 26 ns
    });
    sim.run().unwrap();
    assert_eq!(
        log.lines(),
        [
            "0 at 0 ps timed_out=false",
            "1 at 5 ns timed_out=false",
            "2 at 11 ns timed_out=false",
            "3 at 12 ns timed_out=false",
            "4 at 14 ns timed_out=false",
            "5 at 18 ns timed_out=true",
            "6 at 24 ns timed_out=false",
            "7 at 26 ns timed_out=false",
        ]
    );
}

/// `dont_initialize`: the method first runs on its first trigger; without it, it runs in
/// the initialization phase even with no sensitivity at all.
#[test]
fn dont_initialize_defers_the_first_run_to_the_first_trigger() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let e = Event::new(&h, "top.e");
    let (l, hh) = (log.clone(), h.clone());
    h.process("top.lazy")
        .sensitive(&e)
        .dont_initialize()
        .method(move || l.push(format!("lazy {}", hh.now())));
    let (l, hh) = (log.clone(), h.clone());
    h.process("top.eager")
        .method(move || l.push(format!("eager {}", hh.now())));
    e.notify_after(ns(2));
    sim.run().unwrap();
    assert_eq!(log.lines(), ["eager 0 ps", "lazy 2 ns"]);
}

/// In an evaluation phase the runnable methods run first, then the threads, then the
/// methods the threads made runnable (immediate notifications), in the order they became
/// runnable; a method's writes are seen after the update phase, by methods and threads
/// alike.
#[test]
fn methods_run_before_threads_and_again_after_them() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let go = Event::new(&h, "top.go");
    let now_ev = Event::new(&h, "top.now");
    let sig = Signal::new(&h, "top.sig", 0u32);
    for name in ["t0", "t1"] {
        let (l, g, s) = (log.clone(), go.clone(), sig.clone());
        sim.spawn(&format!("top.{name}"), async move {
            g.wait().await;
            l.push(format!("{name} sig={}", s.read()));
        });
    }
    let (l, s) = (log.clone(), sig.clone());
    h.process("top.m_go")
        .sensitive(&go)
        .dont_initialize()
        .method(move || {
            l.push(format!("m_go sig={}", s.read()));
            s.write(7);
            l.push(format!("m_go wrote, sig={}", s.read()));
        });
    let l = log.clone();
    h.process("top.m_now")
        .sensitive(&now_ev)
        .dont_initialize()
        .method(move || l.push("m_now"));
    let (l, g, n, s, hh) = (
        log.clone(),
        go.clone(),
        now_ev.clone(),
        sig.clone(),
        h.clone(),
    );
    sim.spawn("top.driver", async move {
        hh.wait(ns(1)).await;
        g.notify_delta();
        hh.wait(SimTime::ZERO).await; // the same delta cycle as the woken ones, after them
        l.push(format!("driver sig={}", s.read()));
        n.notify(); // m_now runs after this pass of threads
        l.push("driver notified");
        hh.wait(SimTime::ZERO).await;
        l.push(format!("driver next delta sig={}", s.read()));
    });
    sim.run().unwrap();
    assert_eq!(
        log.lines(),
        [
            "m_go sig=0",
            "m_go wrote, sig=0",
            "t0 sig=0",
            "t1 sig=0",
            "driver sig=0",
            "driver notified",
            "m_now",
            "driver next delta sig=7",
        ]
    );
}

/// A method whose `next_trigger` names an event that never triggers never runs again, and
/// the run ends without a deadlock (a method is never blocked); its static sensitivity no
/// longer triggers it either.
#[test]
fn a_method_that_never_triggers_again() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let runs = Rc::new(Cell::new(0));
    let tick = Event::new(&h, "top.tick");
    let never = Event::new(&h, "top.never");
    let (r, hh) = (runs.clone(), h.clone());
    h.process("top.once").sensitive(&tick).method(move || {
        r.set(r.get() + 1);
        hh.next_trigger(&never);
    });
    let (t, hh) = (tick.clone(), h.clone());
    sim.spawn("top.ticker", async move {
        for _ in 0..3 {
            hh.wait(ns(1)).await;
            t.notify();
        }
    });
    let stats = sim.run().unwrap();
    assert_eq!(runs.get(), 1);
    assert_eq!(stats.end_time, ns(3));
}

/// A ring of registers, each a method on a clock's rising edge reading its predecessor's
/// signal: every register reads the values of the previous edge (the benchmark's model at
/// a small size, checked against the same recurrence computed directly).
#[test]
fn a_ring_of_registers_reads_the_previous_edge() {
    const N: u64 = 5;
    const CYCLES: u64 = 7;
    let mut sim = Simulation::new();
    let h = sim.handle();
    let clk = ClockSignal::new(&h, "top.clk", ns(10));
    let regs: Vec<Signal<u64>> = (0..N)
        .map(|i| Signal::new(&h, &format!("top.r{i}"), 0))
        .collect();
    let edges = Rc::new(Cell::new(0));
    for i in 0..N {
        let (d, q) = (
            regs[((i + N - 1) % N) as usize].clone(),
            regs[i as usize].clone(),
        );
        let (e, hh) = (edges.clone(), h.clone());
        h.process(&format!("top.reg{i}"))
            .sensitive(&clk.posedge_event())
            .dont_initialize()
            .method(move || {
                q.write(d.read().wrapping_mul(2_654_435_761).wrapping_add(i + 1));
                if i == 0 {
                    e.set(e.get() + 1);
                    if e.get() == CYCLES {
                        hh.stop();
                    }
                }
            });
    }
    sim.run().unwrap();
    let mut want = vec![0u64; N as usize];
    for _ in 0..CYCLES {
        let prev = want.clone();
        for i in 0..N as usize {
            let d = prev[(i + N as usize - 1) % N as usize];
            want[i] = d.wrapping_mul(2_654_435_761).wrapping_add(i as u64 + 1);
        }
    }
    let got: Vec<u64> = regs.iter().map(Signal::read).collect();
    assert_eq!(got, want);
    assert_eq!((sim.now(), edges.get()), (ns(10 * (CYCLES - 1)), CYCLES));
}

/// A signal nobody is sensitive to still has evaluate-update semantics: the write is
/// pending (pending activity) until the update phase, `event()` is true in the delta cycle
/// right after a changing update only, and a process that asks for the value-changed event
/// later is triggered by later writes.
#[test]
fn a_signal_without_listeners_keeps_evaluate_update_semantics() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Log::default();
    let s = Signal::new(&h, "top.s", 0u8);
    let (l, s2, hh) = (log.clone(), s.clone(), h.clone());
    sim.spawn("top.w", async move {
        s2.write(1);
        l.push(format!(
            "written: {} pending={}",
            s2.read(),
            s2.is_write_pending()
        ));
        hh.wait(SimTime::ZERO).await;
        l.push(format!("next delta: {} event={}", s2.read(), s2.event()));
        hh.wait(SimTime::ZERO).await;
        l.push(format!("a delta later: event={}", s2.event()));
        s2.write(2);
        hh.wait(ns(1)).await;
        l.push(format!(
            "after a time step: {} event={}",
            s2.read(),
            s2.event()
        ));
        let (l2, s3) = (l.clone(), s2.clone());
        hh.process("top.listener")
            .sensitive(s2.changed())
            .dont_initialize()
            .method(move || l2.push(format!("listener {}", s3.read())));
        s2.write(3);
    });
    sim.run().unwrap();
    assert_eq!(
        log.lines(),
        [
            "written: 0 pending=true",
            "next delta: 1 event=true",
            "a delta later: event=false",
            "after a time step: 2 event=false",
            "listener 3",
        ]
    );
    // A write from outside is pending activity until a run's update phase applies it.
    let quiet = Signal::new(&h, "top.quiet", 0u8);
    assert!(!sim.pending_activity_at_current_time());
    quiet.write(5);
    assert!(sim.pending_activity_at_current_time());
    assert_eq!(quiet.read(), 0);
    sim.run().unwrap();
    assert!(!sim.pending_activity_at_current_time());
    assert_eq!(quiet.read(), 5);
}

/// The methods statically sensitive to one event alone form a group, triggered as one
/// block while none of them is scheduled, waits on a `next_trigger` or is disabled: the
/// same model with the group defeated (each method also sensitive to an event that never
/// triggers, so that every trigger takes the methods one by one) gives the same log, in
/// both delta orders, with members that notify their own event during the block, wait on
/// `next_trigger`, suspend, disable, reset and kill each other, and with runs cut by the
/// activation limit in the middle of a block.
#[test]
fn method_groups_behave_as_methods_one_by_one() {
    use std::cell::RefCell;
    use tlm::{DeltaOrder, Limits, ProcessId};

    fn model(grouped: bool, order: DeltaOrder, limit: Option<u64>) -> Vec<String> {
        let mut sim = Simulation::with_order(order);
        let h = sim.handle();
        let log = Log::default();
        let tick = Event::new(&h, "top.tick");
        let other = Event::new(&h, "top.other");
        let never = Event::new(&h, "top.never");
        let ids: Rc<RefCell<Vec<ProcessId>>> = Rc::default();
        for i in 0..6usize {
            let (l, hh, t, o, all) = (
                log.clone(),
                h.clone(),
                tick.clone(),
                other.clone(),
                ids.clone(),
            );
            let mut k = 0u32;
            let mut b = h.process(&format!("top.m{i}")).sensitive(&tick);
            if !grouped {
                b = b.sensitive(&never);
            }
            if i % 2 == 1 {
                b = b.dont_initialize();
            }
            let id = b.method(move || {
                k += 1;
                l.push(format!("m{i} #{k} at {} d{}", hh.now(), hh.delta_count()));
                let id = |j: usize| all.borrow()[j];
                match (i, k) {
                    (1, 2) | (1, 6) => t.notify(),
                    (2, 4) | (2, 7) => hh.next_trigger(&o),
                    (3, 3) => hh.disable(id(4)),
                    (3, 5) => hh.enable(id(4)),
                    (4, 2) => hh.reset(id(5)),
                    (0, 5) => hh.suspend(id(1)),
                    (0, 7) => hh.resume(id(1)),
                    (5, 9) => hh.kill(id(0)),
                    (5, 10) => t.notify_delta(),
                    _ => {}
                }
            });
            ids.borrow_mut().push(id);
        }
        let (l, hh, t, o) = (log.clone(), h.clone(), tick.clone(), other.clone());
        sim.spawn("top.driver", async move {
            for step in 0..10u32 {
                t.notify_delta();
                hh.wait(SimTime::ZERO).await;
                t.notify_after(ns(1));
                hh.wait(ns(1)).await;
                if step % 3 == 2 {
                    o.notify_delta();
                }
                hh.wait(SimTime::ZERO).await;
                l.push(format!("driver {step} at {}", hh.now()));
                t.notify();
            }
        });
        if let Some(n) = limit {
            sim.set_limits(Limits {
                max_time: None,
                max_events: Some(n),
            });
            while let Err(e) = sim.run() {
                log.push(format!("stopped: {e}"));
            }
        } else {
            sim.run().unwrap();
        }
        log.lines()
    }
    for order in [DeltaOrder::AsMade, DeltaOrder::Reference] {
        for limit in [None, Some(4), Some(7), Some(11)] {
            let grouped = model(true, order, limit);
            assert_eq!(grouped, model(false, order, limit), "{order:?} {limit:?}");
            assert!(grouped.len() > 40, "{grouped:?}");
        }
    }
}

/// A method created during the run joins the group of its event after the group's block
/// ran already (its call joins the group's table then): the log is that of the same model
/// with the group defeated, in both delta orders.
#[test]
fn a_method_created_during_the_run_joins_a_group_that_ran() {
    use tlm::DeltaOrder;

    fn model(grouped: bool, order: DeltaOrder) -> Vec<String> {
        let mut sim = Simulation::with_order(order);
        let h = sim.handle();
        let log = Log::default();
        let tick = Event::new(&h, "top.tick");
        let never = Event::new(&h, "top.never");
        let make = {
            let (h, log, tick, never) = (h.clone(), log.clone(), tick.clone(), never.clone());
            move |i: usize| {
                let mut b = h.process(&format!("top.m{i}")).sensitive(&tick);
                if !grouped {
                    b = b.sensitive(&never);
                }
                let (l, hh) = (log.clone(), h.clone());
                b.dont_initialize().method(move || {
                    l.push(format!("m{i} at {} d{}", hh.now(), hh.delta_count()));
                });
            }
        };
        for i in 0..3 {
            make(i);
        }
        let (l, hh, t) = (log.clone(), h.clone(), tick.clone());
        sim.spawn("top.driver", async move {
            for step in 0..6usize {
                t.notify_after(ns(1));
                hh.wait(ns(1)).await;
                hh.wait(SimTime::ZERO).await;
                l.push(format!("driver {step} at {}", hh.now()));
                if step % 2 == 1 {
                    make(3 + step / 2);
                }
            }
        });
        sim.run().unwrap();
        log.lines()
    }
    for order in [DeltaOrder::AsMade, DeltaOrder::Reference] {
        let grouped = model(true, order);
        assert_eq!(grouped, model(false, order), "{order:?}");
        assert!(grouped.iter().any(|l| l.starts_with("m4 ")), "{grouped:?}");
    }
}

/// A FIFO's data events made by a method in the evaluation phase that already wrote the FIFO
/// are notified for that phase's writes, as `sc_fifo`'s (which always exist) are: the method
/// waiting on `data_written_event` runs in the next delta cycle, not never. Both orders of
/// the writer and the method within the phase.
#[test]
fn fifo_events_made_after_a_write_in_the_same_phase_are_notified() {
    for method_first in [false, true] {
        let mut sim = Simulation::new();
        let h = sim.handle();
        let f = tlm::Fifo::<u32>::new(&h, "top.f", 2);
        let got = Rc::new(Cell::new(None));
        let writer = {
            let f = f.clone();
            move || {
                f.try_write(7).unwrap();
            }
        };
        let reader = {
            let (f, h, got) = (f.clone(), h.clone(), got.clone());
            move || match f.try_read() {
                Some(v) => got.set(Some((v, h.now(), h.delta_count()))),
                None => h.next_trigger(f.data_written_event()),
            }
        };
        if method_first {
            h.process("top.reader").method(reader);
            h.process("top.writer").method(writer);
        } else {
            h.process("top.writer").method(writer);
            h.process("top.reader").method(reader);
        }
        sim.run().unwrap();
        assert_eq!(
            got.get(),
            Some((7, SimTime::ZERO, 1)),
            "reader first: {method_first}"
        );
    }
}
