//! Kernel benchmark `clocks P K` (defaults 10000 and 100).
//!
//! The contract, the same for every kernel it is compared with: P processes; process p waits
//! (p mod 7) + 1 ns, K times, counting one activation and adding p to a shared sum after each
//! wait. Prints `end_ns=... activations=... sum=...` on stdout (for 10000 100:
//! `end_ns=700 activations=1000000 sum=4999500000`) and `wall_s=... elab_s=...` on stderr
//! (the simulation run, and the elaboration before it: creating the P processes).

use std::cell::Cell;
use std::rc::Rc;
use std::time::Instant;
use tlm::{SimTime, Simulation};

fn arg(i: usize, default: u64) -> u64 {
    match std::env::args().nth(i).map(|s| s.parse()) {
        None => default,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("usage: clocks [PROCESSES] [ACTIVATIONS]: {e}");
            std::process::exit(2);
        }
    }
}

fn main() {
    let (procs, k) = (arg(1, 10_000), arg(2, 100));
    let e0 = Instant::now();
    let mut sim = Simulation::new();
    let h = sim.handle();
    // Shared counters (the peer's globals): activations and the sum of process indices.
    let counters = Rc::new((Cell::new(0u64), Cell::new(0u64)));
    for p in 0..procs {
        let (h, c) = (h.clone(), counters.clone());
        sim.spawn(&format!("top.t{p}"), async move {
            let dt = SimTime::from_ns(p % 7 + 1);
            for _ in 0..k {
                h.wait(dt).await;
                c.0.set(c.0.get() + 1);
                c.1.set(c.1.get() + p);
            }
        });
    }
    let (total, sum) = (&counters.0, &counters.1);
    let t0 = Instant::now();
    let elab = (t0 - e0).as_secs_f64();
    if let Err(e) = sim.run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "end_ns={} activations={} sum={}",
        sim.now().as_ps() / 1_000,
        total.get(),
        sum.get()
    );
    eprintln!(
        "wall_s={wall:.4} activations_per_s={:.0} ns_per_activation={:.1} elab_s={elab:.4}",
        total.get() as f64 / wall,
        wall * 1e9 / total.get().max(1) as f64
    );
}
