//! Kernel benchmark `pipeline TOKENS` (default 1,000,000).
//!
//! The contract, the same for every kernel it is compared with: a source writes tokens
//! 0..TOKENS into a chain of five bounded FIFOs of depth 2, one token per ns; stage k reads a
//! token, holds it LAT[k] ns (LAT = 1, 3, 5, 2, 1) and writes token + 1 into the next FIFO; a
//! sink reads all TOKENS tokens, sums them and stops the simulation. Prints
//! `end_ns=... checksum=...` on stdout (for 1,000,000 tokens:
//! `end_ns=5000007 checksum=500004500000`) and `wall_s=...` on stderr.
//!
//! `pipeline TOKENS reference` runs the same model in `DeltaOrder::Reference` (the reference
//! implementation's order within a delta cycle), to measure what that order costs.

use std::time::Instant;
use tlm::{DeltaOrder, Fifo, SimTime, Simulation};

const LAT_NS: [u64; 5] = [1, 3, 5, 2, 1];

fn main() {
    let tokens: u64 = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 1_000_000,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("usage: pipeline [TOKENS]: {e}");
            std::process::exit(2);
        }
    };
    let order = match std::env::args().nth(2).as_deref() {
        None | Some("as-made") => DeltaOrder::AsMade,
        Some("reference") => DeltaOrder::Reference,
        Some(other) => {
            eprintln!("usage: pipeline [TOKENS] [as-made|reference]: unknown order {other:?}");
            std::process::exit(2);
        }
    };
    let mut sim = Simulation::with_order(order);
    let h = sim.handle();
    let fifos: Vec<Fifo<u64>> = (0..=LAT_NS.len())
        .map(|k| Fifo::new(&h, &format!("top.fifo{k}"), 2))
        .collect();
    let (out, hs) = (fifos[0].clone(), h.clone());
    sim.spawn("top.src", async move {
        for i in 0..tokens {
            out.write(i).await;
            hs.wait(SimTime::from_ns(1)).await;
        }
    });
    for (k, &lat) in LAT_NS.iter().enumerate() {
        let (inp, out, hk) = (fifos[k].clone(), fifos[k + 1].clone(), h.clone());
        let dt = SimTime::from_ns(lat);
        sim.spawn_daemon(&format!("top.stage{k}"), async move {
            loop {
                let v = inp.read().await;
                hk.wait(dt).await;
                out.write(v + 1).await;
            }
        });
    }
    let (inp, hk) = (fifos[LAT_NS.len()].clone(), h.clone());
    let checksum = std::rc::Rc::new(std::cell::Cell::new(0u64));
    let sum = checksum.clone();
    sim.spawn("top.sink", async move {
        for _ in 0..tokens {
            sum.set(sum.get() + inp.read().await);
        }
        hk.stop();
    });
    let t0 = Instant::now();
    let stats = match sim.run() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    if std::env::var_os("TLM_STATS").is_some() {
        eprintln!("{stats:?}");
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "end_ns={} checksum={}",
        sim.now().as_ps() / 1_000,
        checksum.get()
    );
    eprintln!("wall_s={wall:.4} tokens_per_s={:.0}", tokens as f64 / wall);
}
