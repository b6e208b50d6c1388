//! Upstream `systemc/communication/sc_mutex` and `sc_semaphore`: two processes contend for a
//! lock with blocking and non-blocking requests.

use std::future::Future;
use std::pin::Pin;

use tlm::{Mutex, Semaphore, SimTime};

use crate::harness::{check, Sc};

const NS: SimTime = SimTime::from_ns(1);

/// The lock both processes use: a mutex or a one-unit semaphore.
#[derive(Clone)]
enum Lock {
    Mutex(Mutex),
    Semaphore(Semaphore),
}

impl Lock {
    fn lock(&self) -> Pin<Box<dyn Future<Output = ()> + '_>> {
        match self {
            Lock::Mutex(m) => Box::pin(m.lock()),
            Lock::Semaphore(s) => Box::pin(s.wait()),
        }
    }
    fn try_lock(&self) -> bool {
        match self {
            Lock::Mutex(m) => m.try_lock(),
            Lock::Semaphore(s) => s.try_wait(),
        }
    }
    /// `unlock()` / `post()` returning 0: a semaphore's post always succeeds.
    fn unlock(&self) -> bool {
        match self {
            Lock::Mutex(m) => m.unlock(),
            Lock::Semaphore(s) => {
                s.post();
                true
            }
        }
    }
}

/// Process `name`: every cycle waits `first` ns, locks, holds `hold` ns, unlocks, waits
/// 3 ns, try-locks and unlocks.
async fn contender(sc: Sc, lock: Lock, name: &'static str, first: u64, hold: u64) {
    let h = sc.h.clone();
    let w = |m: &str| sc.line(format!("{} {name} - {m}", sc.now()));
    let ok = |b: bool, what: &str| format!("{what} {}", if b { "successful" } else { "failed" });
    loop {
        h.wait(NS * first).await;
        w("lock requested");
        lock.lock().await;
        w("lock obtained");
        h.wait(NS * hold).await;
        w(&ok(lock.unlock(), "unlock"));
        h.wait(NS * 3).await;
        w(&ok(lock.try_lock(), "trylock"));
        w(&ok(lock.unlock(), "unlock"));
    }
}

fn contention(golden: &str, lock: impl Fn(&tlm::SimHandle) -> Lock) {
    check(golden, |sim, sc| {
        let l = lock(&sim.handle());
        sim.spawn("a.proc_a", contender(sc.clone(), l.clone(), "proc_a", 1, 2));
        sim.spawn("b.proc_b", contender(sc.clone(), l, "proc_b", 2, 4));
        sc.start_for(sim, NS * 40);
    });
}

/// sc_mutex test01: a mutex inside the module.
#[test]
fn mutex_test01() {
    contention(
        "systemc/communication/sc_mutex/test01/golden/test01.log",
        |h| Lock::Mutex(Mutex::new(h, "a.mutex")),
    );
}

/// sc_mutex test02: the same, through ports bound to one mutex outside the modules.
#[test]
fn mutex_test02() {
    contention(
        "systemc/communication/sc_mutex/test02/golden/test02.log",
        |h| Lock::Mutex(Mutex::new(h, "mutex")),
    );
}

/// sc_semaphore test01: a semaphore of one unit.
#[test]
fn semaphore_test01() {
    contention(
        "systemc/communication/sc_semaphore/test01/golden/test01.log",
        |h| Lock::Semaphore(Semaphore::new(h, "a.semaphore", 1)),
    );
}

/// sc_semaphore test02: the same, through ports.
#[test]
fn semaphore_test02() {
    contention(
        "systemc/communication/sc_semaphore/test02/golden/test02.log",
        |h| Lock::Semaphore(Semaphore::new(h, "semaphore", 1)),
    );
}

/// sc_semaphore test04: the channel's kind.
#[test]
fn semaphore_test04() {
    check(
        "systemc/communication/sc_semaphore/test04/golden/test04.log",
        |sim, sc| {
            let s = Semaphore::new(&sim.handle(), "a.semaphore", 1);
            sc.line(s.kind());
            sc.start_for(sim, NS * 5);
        },
    );
}
