//! The timed queue with many distinct pending times (beyond its short sorted list): wake-ups
//! must come in (time, notification order), checked against an independent reference
//! (a binary heap of (time, sequence number)).

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::rc::Rc;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use tlm::{Event, SimTime, Simulation};

const SEED: u64 = 0x5eed_7113;

/// The delays of each step of each process, in ps, drawn from one generator seeded with
/// [`SEED`]: half of the processes draw from a few thousand values (many ties), the others
/// from a billion (nearly all distinct).
fn delays_ps(procs: u64, steps: u64) -> Vec<Vec<u64>> {
    let mut rng = Pcg64::seed_from_u64(SEED);
    (0..procs)
        .map(|p| {
            (0..steps)
                .map(|_| {
                    if p.is_multiple_of(2) {
                        rng.random_range(1..=2_000u64) * 1_000
                    } else {
                        rng.random_range(1..=1_000_000_000u64)
                    }
                })
                .collect()
        })
        .collect()
}

#[test]
fn many_distinct_times_wake_in_time_then_notification_order() {
    const PROCS: u64 = 3_000;
    const STEPS: u64 = 5;
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Rc::new(RefCell::new(Vec::new()));
    let delays = Rc::new(delays_ps(PROCS, STEPS));
    for p in 0..PROCS {
        let (h2, log, delays) = (h.clone(), log.clone(), delays.clone());
        sim.spawn(&format!("top.p{p}"), async move {
            for step in 0..STEPS {
                h2.wait(SimTime::from_ps(delays[p as usize][step as usize]))
                    .await;
                log.borrow_mut().push((h2.now().as_ps(), p));
            }
        });
    }
    sim.run().unwrap();

    // Reference: all processes start at time 0 in spawn order; each wake-up is ordered by
    // (time, sequence number of the wait that scheduled it).
    let mut heap = BinaryHeap::new();
    let mut seq = 0u64;
    for p in 0..PROCS {
        heap.push(Reverse((delays[p as usize][0], seq, p, 0u64)));
        seq += 1;
    }
    let mut expected = Vec::new();
    while let Some(Reverse((t, _, p, step))) = heap.pop() {
        expected.push((t, p));
        if step + 1 < STEPS {
            heap.push(Reverse((
                t + delays[p as usize][step as usize + 1],
                seq,
                p,
                step + 1,
            )));
            seq += 1;
        }
    }
    let got = log.borrow();
    assert_eq!(got.len(), expected.len(), "seed {SEED:#x}");
    if let Some(i) = (0..got.len()).find(|&i| got[i] != expected[i]) {
        panic!(
            "seed {SEED:#x}: wake-up {i} is {:?}, expected {:?}",
            got[i], expected[i]
        );
    }
}

#[test]
fn timed_events_among_many_distinct_times() {
    // Timed event notifications (one overridden by an earlier one, one cancelled) mixed with
    // a thousand distinct pending wake-ups.
    let mut sim = Simulation::new();
    let h = sim.handle();
    let log = Rc::new(RefCell::new(Vec::new()));
    let (e1, e2) = (Event::new(&h, "top.e1"), Event::new(&h, "top.e2"));
    // Odd processes of `delays_ps` draw from a billion values.
    let delays = delays_ps(2_000, 1);
    for p in 0..1_000u64 {
        let (h2, log) = (h.clone(), log.clone());
        let dt = SimTime::from_ps(delays[2 * p as usize + 1][0]);
        sim.spawn(&format!("top.p{p}"), async move {
            h2.wait(dt).await;
            log.borrow_mut().push(format!("{} p{p}", h2.now().as_ps()));
        });
    }
    for (name, ev) in [("w1", e1.clone()), ("w2", e2.clone())] {
        let (h2, log) = (h.clone(), log.clone());
        sim.spawn(&format!("top.{name}"), async move {
            ev.wait().await;
            log.borrow_mut()
                .push(format!("{} {name}", h2.now().as_ps()));
        });
    }
    e1.notify_after(SimTime::from_ps(900_000_000));
    e1.notify_after(SimTime::from_ps(300_000_000)); // earlier: overrides
    e2.notify_after(SimTime::from_ps(500_000_000));
    let h2 = h.clone();
    let e2c = e2.clone();
    sim.spawn("top.canceller", async move {
        h2.wait(SimTime::from_ps(400_000_000)).await;
        e2c.cancel();
        e2c.notify_after(SimTime::from_ps(200_000_000)); // fires at 600_000_000
    });
    sim.run().unwrap();
    let got = log.borrow();
    let times: Vec<u64> = got
        .iter()
        .map(|l| l.split(' ').next().unwrap().parse().unwrap())
        .collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "seed {SEED:#x}");
    assert!(got.contains(&"300000000 w1".to_string()), "{got:?}");
    assert!(got.contains(&"600000000 w2".to_string()), "{got:?}");
    assert_eq!(got.len(), 1_002);
}
