//! The ordering contract: evaluate -> update -> delta notification -> timed; in an
//! evaluation phase the runnable methods run first, then the runnable threads (each in the
//! order they became runnable), repeated while any is runnable; an event wakes its waiters
//! of one kind as the reference kernel does (the first, then the others from the last);
//! ties in time by notification order. In `DeltaOrder::AsMade` updates run in request order
//! and delta notifications trigger in the order they were made; in `DeltaOrder::Reference`
//! updates run the last requested first and delta notifications (the updates' included)
//! trigger from the last made to the first. The traces pin the exact order in each; two runs
//! must give byte-identical traces.

use std::cell::Cell;
use std::rc::Rc;

use tlm::trace::{Kind, Value};
use tlm::{DeltaOrder, Event, Fifo, Scope, Signal, SimTime, Simulation};

fn ns(n: u64) -> SimTime {
    SimTime::from_ns(n)
}

/// Processes racing on events, FIFOs, a signal and a method, in `order`; every activation
/// records `who` with its step number.
fn racing_model(order: DeltaOrder) -> String {
    let mut sim = Simulation::with_order(order);
    let h = sim.handle();
    let top = Scope::root("top");
    h.set_recording(true);
    let go = Event::new(&h, &top.name("go"));
    let f: Fifo<u32> = Fifo::new(&h, &top.name("f"), 1);
    let s = Signal::new(&h, &top.name("s"), 0u32);
    let who = h.probe(&top.name("who"), Kind::Str);
    let step = Rc::new(Cell::new(0i64));
    let mark = {
        let (who, step) = (who.clone(), step.clone());
        move |name: &str| {
            step.set(step.get() + 1);
            who.set(Value::Str(format!("{name}#{}", step.get())));
        }
    };
    for i in 0..3 {
        let (go, h2, m) = (go.clone(), h.clone(), mark.clone());
        sim.spawn(&top.child("waiter").name(&i.to_string()), async move {
            go.wait().await;
            m(&format!("waiter{i} woke"));
            h2.wait(ns(3 - i)).await;
            m(&format!("waiter{i} timed"));
        });
    }
    let (go2, h2, m, f2, s2) = (go.clone(), h.clone(), mark.clone(), f.clone(), s.clone());
    sim.spawn(&top.name("driver"), async move {
        m("driver start");
        go2.notify_delta();
        f2.write(1).await;
        s2.write(1);
        f2.write(2).await; // blocks until the reader frees the slot
        m("driver wrote 2");
        h2.wait(ns(1)).await;
        go2.notify();
        m("driver notified");
    });
    let (f3, m) = (f.clone(), mark.clone());
    sim.spawn_daemon(&top.name("reader"), async move {
        loop {
            let v = f3.read().await;
            m(&format!("reader got {v}"));
        }
    });
    let (s4, m) = (s.clone(), mark.clone());
    sim.method(&top.name("on_s"), [s.changed()], move || {
        m(&format!("method s={}", s4.read()))
    });
    sim.run().unwrap();
    h.recorder().to_text()
}

/// The reference order's trace is line for line what the same model prints with SystemC
/// 2.3: the reader woken by the FIFO's update and the method woken by the signal's update run
/// before the waiters of the event notified in the evaluation phase.
#[test]
fn ordering_is_pinned_and_repeatable() {
    for (order, name) in [
        (DeltaOrder::AsMade, "tlm_ordering_contract"),
        (DeltaOrder::Reference, "tlm_ordering_contract_reference"),
    ] {
        let a = racing_model(order);
        let b = racing_model(order);
        assert_eq!(
            a, b,
            "{order:?}: two runs of the same model must give identical traces"
        );
        insta::with_settings!({
            snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"),
            prepend_module_to_snapshot => false,
        }, {
            insta::assert_snapshot!(name, a);
        });
    }
}

/// In `DeltaOrder::Reference` delta notifications trigger from the last made to the first,
/// and a cancelled one (by `cancel` or by an immediate notification) is replaced in that
/// order by the last one made, as in the reference kernel; in `DeltaOrder::AsMade` they
/// trigger in the order made, a cancelled one skipped. The expected reference lines are what
/// the same model prints with SystemC 2.3 (four threads waiting in a loop on events e0-e3,
/// one thread in a `wait(SC_ZERO_TIME)`, and a driver making the notifications below).
#[test]
fn delta_notifications_trigger_last_first_and_cancellation_swaps_in_the_last() {
    let reference = [
        "1 e2", "1 e1", "1 e3", "1 zero", "--", "2 e1", "3 e2", "3 e3", "3 e0", "--", "5 e0",
        "5 e3", "5 e2",
    ];
    let as_made = [
        "1 zero", "1 e1", "1 e2", "1 e3", "--", "2 e1", "3 e0", "3 e2", "3 e3", "--", "5 e2",
        "5 e3", "5 e0",
    ];
    assert_eq!(delta_notification_log(DeltaOrder::Reference), reference);
    assert_eq!(delta_notification_log(DeltaOrder::AsMade), as_made);
}

/// The log of [`delta_notifications_trigger_last_first_and_cancellation_swaps_in_the_last`]'s
/// model in `order`.
fn delta_notification_log(order: DeltaOrder) -> Vec<String> {
    let mut sim = Simulation::with_order(order);
    let h = sim.handle();
    let log = Rc::new(std::cell::RefCell::new(Vec::<String>::new()));
    let e: Vec<Event> = (0..4)
        .map(|i| Event::new(&h, &format!("top.e{i}")))
        .collect();
    for (i, ev) in e.iter().enumerate() {
        let (ev, h2, log) = (ev.clone(), h.clone(), log.clone());
        sim.spawn_daemon(&format!("top.waiter{i}"), async move {
            loop {
                ev.wait().await;
                log.borrow_mut().push(format!("{} e{i}", h2.delta_count()));
            }
        });
    }
    let (h2, l2) = (h.clone(), log.clone());
    sim.spawn("top.zero", async move {
        h2.wait(SimTime::ZERO).await;
        l2.borrow_mut().push(format!("{} zero", h2.delta_count()));
    });
    let (h2, l2) = (h.clone(), log.clone());
    sim.spawn("top.driver", async move {
        for ev in &e {
            ev.notify_delta();
        }
        e[0].cancel();
        h2.wait(ns(1)).await;
        l2.borrow_mut().push("--".into());
        for ev in &e {
            ev.notify_delta();
        }
        e[1].notify();
        h2.wait(ns(1)).await;
        l2.borrow_mut().push("--".into());
        for ev in &e[..3] {
            ev.notify_delta();
        }
        e[0].cancel();
        e[3].notify_delta();
        e[1].cancel();
        e[0].notify_delta();
        h2.wait(ns(1)).await;
    });
    sim.run().unwrap();
    let log = log.borrow().clone();
    log
}
