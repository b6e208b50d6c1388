//! `SignalVec` (sc_vector<sc_signal<T>>): evaluate-update per element, value-changed events
//! on change only, the writer policy per element, and the delta cycles of N separate
//! signals.

use std::cell::Cell;
use std::rc::Rc;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use tlm::{
    DeltaOrder, Event, Signal, SignalVec, SimError, SimHandle, SimTime, Simulation, WriterPolicy,
};

use crate::Log;

const SEED: u64 = 0x51c0_7ec5;

fn ns(n: u64) -> SimTime {
    SimTime::from_ns(n)
}

/// A write is visible only after the update phase; the last write of a phase wins; the
/// elements are apart.
#[test]
fn a_write_is_visible_after_the_update_phase() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let v = SignalVec::new(&h, "top.v", 3, 1u8);
    assert_eq!(
        (v.len(), v.name(), v.element_name(2)),
        (3, "top.v", "top.v_2".to_string())
    );
    let (vv, hh) = (v.clone(), h.clone());
    sim.spawn("top.p", async move {
        vv.write(0, 5);
        vv.write(0, 6);
        assert_eq!((vv.read(0), vv.new_value(0), vv.new_value(1)), (1, 6, 1));
        hh.wait(SimTime::ZERO).await;
        assert_eq!((vv.read(0), vv.read(1), vv.read(2)), (6, 1, 1));
        vv.write(2, 9);
        hh.wait(ns(1)).await;
        assert_eq!((vv.read(0), vv.read(2)), (6, 9));
    });
    sim.run().unwrap();
    // Writes from outside processes, between runs, apply in the next run's update phase.
    v.write(1, 4);
    assert_eq!(v.read(1), 1);
    sim.run().unwrap();
    assert_eq!(v.read(1), 4);
}

/// An element's value-changed event is notified only when its value changed; the vector's
/// once per delta cycle in which any element changed.
#[test]
fn value_changed_only_on_change() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let v = SignalVec::new(&h, "top.v", 4, 0u32);
    let log = Log::default();
    let (vv, l, hh) = (v.clone(), log.clone(), h.clone());
    h.process("top.m1")
        .sensitive(v.value_changed_event(1))
        .dont_initialize()
        .method(move || l.push(format!("{} m1 {}", hh.now(), vv.read(1))));
    let (vv, l, hh) = (v.clone(), log.clone(), h.clone());
    h.process("top.all")
        .sensitive(v.changed())
        .dont_initialize()
        .method(move || {
            let vals: Vec<u32> = (0..vv.len()).map(|i| vv.read(i)).collect();
            l.push(format!("{} all {vals:?}", hh.now()));
        });
    let (vv, hh) = (v.clone(), h.clone());
    sim.spawn("top.driver", async move {
        vv.write(1, 0); // the same value: nothing notified
        hh.wait(ns(1)).await;
        vv.write(1, 7);
        vv.write(2, 3); // two elements in one phase: the vector's event once
        hh.wait(ns(1)).await;
        vv.write(1, 7); // the same again
        vv.write(3, 0);
        hh.wait(ns(1)).await;
        vv.write(1, 8);
        vv.write(1, 7); // the last write wins, and it is the current value
        hh.wait(ns(1)).await;
        vv.write(3, 2);
    });
    sim.run().unwrap();
    assert_eq!(
        log.lines(),
        [
            "1 ns m1 7",
            "1 ns all [0, 7, 3, 0]",
            "4 ns all [0, 7, 3, 2]"
        ]
    );
}

/// Element events made during the run, with a write of the element pending, see its update.
#[test]
fn an_event_made_with_a_write_pending_sees_the_update() {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let v = SignalVec::new(&h, "top.v", 2, 0u8);
    let seen = Rc::new(Cell::new(false));
    let (vv, s) = (v.clone(), seen.clone());
    sim.spawn("top.p", async move {
        vv.write(0, 1);
        let e = vv.value_changed_event(0).clone();
        e.wait().await;
        s.set(vv.read(0) == 1);
    });
    sim.run().unwrap();
    assert!(seen.get());
}

fn drivers_error(policy: WriterPolicy, same_element: bool) -> Result<(), SimError> {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let v = SignalVec::with_policy(&h, "top.v", 4, 0u8, policy);
    assert_eq!(v.writer_policy(), policy);
    let clk = Event::new(&h, "top.tick");
    for (name, i, val) in [
        ("top.a", 3, 1),
        ("top.b", if same_element { 3 } else { 2 }, 2),
    ] {
        let vv = v.clone();
        h.process(name)
            .sensitive(&clk)
            .dont_initialize()
            .method(move || vv.write(i, val));
    }
    v.write(3, 9); // from outside processes: does not count
    clk.notify_after(ns(1));
    sim.run().map(|_| ())
}

/// One writer per element (the default): a second process writing the same element stops
/// the run naming the element; processes writing different elements are fine, and so is
/// any writer with `ManyWriters`.
#[test]
fn the_writer_policy_is_per_element() {
    assert!(drivers_error(WriterPolicy::OneWriter, false).is_ok());
    assert!(drivers_error(WriterPolicy::ManyWriters, true).is_ok());
    match drivers_error(WriterPolicy::OneWriter, true) {
        Err(SimError::MultipleDrivers {
            signal,
            signal_kind,
            first,
            second,
            ..
        }) => {
            assert_eq!((signal.as_str(), signal_kind), ("top.v_3", "sc_signal"));
            // Methods of one group run the last registered first.
            assert_eq!((first.0.as_str(), second.0.as_str()), ("top.b", "top.a"));
        }
        other => panic!("expected MultipleDrivers, got {other:?}"),
    }
}

/// N signals, as separate `Signal`s or one `SignalVec`.
trait Bank: Clone + 'static {
    fn make(h: &SimHandle, n: usize) -> Self;
    fn read(&self, i: usize) -> u8;
    fn write(&self, i: usize, v: u8);
    fn element_event(&self, i: usize) -> Event;
    /// The events a method sensitive to every element waits on.
    fn every_element(&self) -> Vec<Event>;
}

impl Bank for Vec<Signal<u8>> {
    fn make(h: &SimHandle, n: usize) -> Self {
        (0..n)
            .map(|i| Signal::new(h, &format!("top.v_{i}"), 0))
            .collect()
    }
    fn read(&self, i: usize) -> u8 {
        self[i].read()
    }
    fn write(&self, i: usize, v: u8) {
        self[i].write(v)
    }
    fn element_event(&self, i: usize) -> Event {
        self[i].changed().clone()
    }
    fn every_element(&self) -> Vec<Event> {
        self.iter().map(|s| s.changed().clone()).collect()
    }
}

impl Bank for SignalVec<u8> {
    fn make(h: &SimHandle, n: usize) -> Self {
        SignalVec::new(h, "top.v", n, 0)
    }
    fn read(&self, i: usize) -> u8 {
        SignalVec::read(self, i)
    }
    fn write(&self, i: usize, v: u8) {
        SignalVec::write(self, i, v)
    }
    fn element_event(&self, i: usize) -> Event {
        self.value_changed_event(i).clone()
    }
    fn every_element(&self) -> Vec<Event> {
        vec![self.changed().clone()]
    }
}

/// One writer thread's script: per step, the time to wait (0: a delta cycle) and its writes
/// (up to two, the last one wins).
type Script = Vec<(u64, Vec<u8>)>;

/// A random model over bank `B`: per element a writer thread following its script, a
/// method on the element's value-changed event, and methods sensitive to every element
/// and on a clock edge (reading neighbours as registers do); every observation, sorted.
fn run_model<B: Bank>(order: DeltaOrder, n: usize, scripts: &[Script]) -> Vec<String> {
    let mut sim = Simulation::with_order(order);
    let h = sim.handle();
    let bank = B::make(&h, n);
    let log = Log::default();
    let stamp = |h: &SimHandle| format!("{:>8} {:>4}", h.now().as_ps(), h.delta_count());
    for (i, script) in scripts.iter().enumerate() {
        let (b, l, hh, script) = (bank.clone(), log.clone(), h.clone(), script.clone());
        sim.spawn(&format!("top.w{i}"), async move {
            for (dt, writes) in script {
                hh.wait(ns(dt)).await;
                for v in writes {
                    b.write(i, v);
                    // Still the value of before the write.
                    l.push(format!("{} w{i} wrote {v} reads {}", stamp(&hh), b.read(i)));
                }
            }
        });
        let (b, l, hh) = (bank.clone(), log.clone(), h.clone());
        h.process(&format!("top.m{i}"))
            .sensitive(&bank.element_event(i))
            .dont_initialize()
            .method(move || l.push(format!("{} m{i} sees {}", stamp(&hh), b.read(i))));
    }
    let (b, l, hh) = (bank.clone(), log.clone(), h.clone());
    h.process("top.all")
        .sensitive_to(&bank.every_element())
        .dont_initialize()
        .method(move || {
            let vals: Vec<u8> = (0..n).map(|i| b.read(i)).collect();
            l.push(format!("{} all {vals:?}", stamp(&hh)));
        });
    let clk = tlm::ClockSignal::new(&h, "top.clk", ns(3));
    let rise = clk.posedge_event();
    for i in 0..n {
        let (b, l, hh) = (bank.clone(), log.clone(), h.clone());
        h.process(&format!("top.r{i}"))
            .sensitive(&rise)
            .dont_initialize()
            .method(move || {
                let d = b.read((i + n - 1) % n);
                l.push(format!("{} r{i} reads {d}", stamp(&hh)));
            });
    }
    sim.run_until(ns(40)).unwrap();
    let mut lines = log.lines();
    lines.push(format!(
        "final {:?}",
        (0..n).map(|i| bank.read(i)).collect::<Vec<_>>()
    ));
    lines.sort();
    lines
}

/// A model gives the same observations, delta cycle by delta cycle, with a `SignalVec` as
/// with a `Vec<Signal>`, in both delta orders.
#[test]
fn a_signal_vec_has_the_delta_cycles_of_separate_signals() {
    let mut rng = Pcg64::seed_from_u64(SEED);
    for case in 0..40 {
        let ctx = format!("seed {SEED:#x}, case {case}");
        let n = rng.random_range(1..6usize);
        let scripts: Vec<Script> = (0..n)
            .map(|_| {
                (0..rng.random_range(0..8usize))
                    .map(|_| {
                        let dt = if rng.random_bool(0.4) {
                            0
                        } else {
                            rng.random_range(1..5u64)
                        };
                        let writes = (0..rng.random_range(0..3usize))
                            .map(|_| rng.random_range(0..3u8))
                            .collect();
                        (dt, writes)
                    })
                    .collect()
            })
            .collect();
        for order in [DeltaOrder::AsMade, DeltaOrder::Reference] {
            let vec = run_model::<SignalVec<u8>>(order, n, &scripts);
            let separate = run_model::<Vec<Signal<u8>>>(order, n, &scripts);
            assert!(vec.len() > 1, "{ctx}: the model observed nothing");
            assert_eq!(vec, separate, "{ctx}, {order:?}: the observations differ");
        }
    }
}
