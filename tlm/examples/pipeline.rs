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
//!
//! `pipeline TOKENS methods` makes the source, the stages and the sink method processes
//! (SC_METHOD) instead of threads: each a small state machine over the FIFOs' non-blocking
//! reads and writes, waiting with `next_trigger` on the FIFO's event or the hold time, run as
//! a plain call. The output is the same; `benches/systemc/pipeline.cpp` has the same variant.

use std::cell::Cell;
use std::rc::Rc;
use std::time::Instant;
use tlm::{DeltaOrder, Fifo, SimHandle, SimTime, Simulation};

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
    let (mut order, mut methods) = (DeltaOrder::AsMade, false);
    for a in std::env::args().skip(2) {
        match a.as_str() {
            "as-made" => order = DeltaOrder::AsMade,
            "reference" => order = DeltaOrder::Reference,
            "threads" => methods = false,
            "methods" => methods = true,
            other => {
                eprintln!(
                    "usage: pipeline [TOKENS] [as-made|reference] [threads|methods]: unknown \
                     option {other:?}"
                );
                std::process::exit(2);
            }
        }
    }
    let mut sim = Simulation::with_order(order);
    let h = sim.handle();
    let fifos: Vec<Fifo<u64>> = (0..=LAT_NS.len())
        .map(|k| Fifo::new(&h, &format!("top.fifo{k}"), 2))
        .collect();
    let checksum = Rc::new(Cell::new(0u64));
    if methods {
        method_processes(&h, &fifos, tokens, &checksum);
    } else {
        thread_processes(&mut sim, &h, &fifos, tokens, &checksum);
    }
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

/// The source, stages and sink as threads (SC_THREAD): blocking reads and writes.
fn thread_processes(
    sim: &mut Simulation,
    h: &SimHandle,
    fifos: &[Fifo<u64>],
    tokens: u64,
    checksum: &Rc<Cell<u64>>,
) {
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
    let sum = checksum.clone();
    sim.spawn("top.sink", async move {
        for _ in 0..tokens {
            sum.set(sum.get() + inp.read().await);
        }
        hk.stop();
    });
}

/// The same processes as methods (SC_METHOD): each activation does what the thread would
/// until it would block, then names what wakes it with `next_trigger`.
fn method_processes(h: &SimHandle, fifos: &[Fifo<u64>], tokens: u64, checksum: &Rc<Cell<u64>>) {
    // The source: write token `next`, then wait 1 ns; a full FIFO waits for a read.
    let (out, hs, mut next, mut wrote) = (fifos[0].clone(), h.clone(), 0u64, false);
    h.process("top.src").method(move || {
        if wrote {
            next += 1;
            wrote = false;
        }
        if next == tokens {
            return;
        }
        match out.try_write(next) {
            Ok(()) => {
                wrote = true;
                hs.next_trigger_after(SimTime::from_ns(1));
            }
            Err(_) => hs.next_trigger(out.data_read_event()),
        }
    });
    for (k, &lat) in LAT_NS.iter().enumerate() {
        let (inp, out, hk) = (fifos[k].clone(), fifos[k + 1].clone(), h.clone());
        let dt = SimTime::from_ns(lat);
        // The token held, once read.
        let mut held: Option<u64> = None;
        h.process(&format!("top.stage{k}")).method(move || loop {
            match held {
                None => match inp.try_read() {
                    Some(v) => {
                        held = Some(v);
                        hk.next_trigger_after(dt);
                        return;
                    }
                    None => return hk.next_trigger(inp.data_written_event()),
                },
                Some(v) => match out.try_write(v + 1) {
                    Ok(()) => held = None,
                    Err(_) => return hk.next_trigger(out.data_read_event()),
                },
            }
        });
    }
    let (inp, hk, sum, mut read) = (fifos[LAT_NS.len()].clone(), h.clone(), checksum.clone(), 0);
    h.process("top.sink").method(move || {
        while let Some(v) = inp.try_read() {
            sum.set(sum.get() + v);
            read += 1;
            if read == tokens {
                return hk.stop();
            }
        }
        hk.next_trigger(inp.data_written_event());
    });
}
