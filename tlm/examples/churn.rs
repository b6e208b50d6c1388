//! Kernel benchmark `churn N` (default 1,000,000): processes in bounded memory.
//!
//! A spawner creates N thread processes over the run, 64 per ns: each child waits 1 ns and
//! ends, so at most 64 are alive at once (the spawner waits 1 ns, then a delta cycle, so that
//! the children of the last ns have ended before it spawns the next ones). A finished
//! process's slot goes to a later one, so peak memory does not grow with N. Prints
//! `end_ns=... spawned=... max_alive=... checksum=...` on stdout (the checksum sums the
//! index of every child at its end; for 1,000,000:
//! `end_ns=15625 spawned=1000000 max_alive=64 checksum=499999500000`) and `wall_s=...` on
//! stderr.

use std::cell::Cell;
use std::rc::Rc;
use std::time::Instant;
use tlm::{SimTime, Simulation};

const ALIVE: u64 = 64;

fn main() {
    let n: u64 = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 1_000_000,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("usage: churn [N]: {e}");
            std::process::exit(2);
        }
    };
    let mut sim = Simulation::new();
    let h = sim.handle();
    // Alive now, the most alive at once, the sum of the ended children's indices.
    let counts = Rc::new((Cell::new(0u64), Cell::new(0u64), Cell::new(0u64)));
    let (hs, c) = (h.clone(), counts.clone());
    sim.spawn("top.spawner", async move {
        let mut spawned = 0;
        let mut name = String::new();
        while spawned < n {
            while c.0.get() < ALIVE && spawned < n {
                let (hc, cc, i) = (hs.clone(), c.clone(), spawned);
                name.clear();
                name.push_str("top.child");
                name.push_str(&(i % ALIVE).to_string());
                hs.spawn(&name, async move {
                    hc.wait(SimTime::from_ns(1)).await;
                    cc.0.set(cc.0.get() - 1);
                    cc.2.set(cc.2.get() + i);
                });
                spawned += 1;
                c.0.set(c.0.get() + 1);
                c.1.set(c.1.get().max(c.0.get()));
            }
            hs.wait(SimTime::from_ns(1)).await;
            hs.wait(SimTime::ZERO).await;
        }
    });
    let t0 = Instant::now();
    let stats = match sim.run() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let wall = t0.elapsed().as_secs_f64();
    if std::env::var_os("TLM_STATS").is_some() {
        eprintln!("{stats:?}");
    }
    println!(
        "end_ns={} spawned={n} max_alive={} checksum={}",
        sim.now().as_ps() / 1_000,
        counts.1.get(),
        counts.2.get()
    );
    eprintln!("wall_s={wall:.4} processes_per_s={:.0}", n as f64 / wall);
}
