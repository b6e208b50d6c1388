//! Kernel benchmark `registers N CYCLES` (defaults 1000 and 10000).
//!
//! The contract, the same for every kernel it is compared with: a ring of N registers, each a
//! method process statically sensitive to the rising edge of one 10 ns clock (not
//! initialized). Register i reads d, the signal of register i-1 (register 0 reads the last
//! one's), and writes `d * 2654435761 + i + 1` (u64, wrapping) to its own signal, element i
//! of one signal vector ([`SignalVec`], SystemC `sc_vector<sc_signal<uint64_t>>`); with
//! evaluate-update semantics every register reads the values of the previous edge. Register 0
//! counts the edges and stops the simulation at the CYCLES-th. Prints
//! `end_ns=... edges=... checksum=...` on stdout (the checksum is the wrapping sum of every
//! signal's final value; for 1000 10000:
//! `end_ns=99990 edges=10000 checksum=7941758598322007872`) and `wall_s=...` on stderr.

use std::cell::Cell;
use std::rc::Rc;
use std::time::Instant;
use tlm::{ClockSignal, SignalVec, SimTime, Simulation};

fn arg(i: usize, default: u64) -> u64 {
    match std::env::args().nth(i).map(|s| s.parse()) {
        None => default,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("usage: registers [N] [CYCLES]: {e}");
            std::process::exit(2);
        }
    }
}

fn main() {
    let (n, cycles) = (arg(1, 1000), arg(2, 10_000));
    if n == 0 {
        eprintln!("usage: registers [N] [CYCLES]: N must be at least 1");
        std::process::exit(2);
    }
    let mut sim = Simulation::new();
    let h = sim.handle();
    let clk = ClockSignal::new(&h, "top.clk", SimTime::from_ns(10));
    let rise = clk.posedge_event();
    // The registers' signals, one vector: register i's is element i (`top.q_i`).
    let q = SignalVec::new(&h, "top.q", n as usize, 0u64);
    let edges = Rc::new(Cell::new(0u64));
    for i in 0..n {
        let (d, me) = (((i + n - 1) % n) as usize, i as usize);
        let q = q.clone();
        let builder = h
            .process(&format!("top.r{i}"))
            .sensitive(&rise)
            .dont_initialize();
        if i == 0 {
            let (e, hh) = (edges.clone(), h.clone());
            builder.method(move || {
                q.write(me, q.read(d).wrapping_mul(2_654_435_761).wrapping_add(1));
                e.set(e.get() + 1);
                if e.get() == cycles {
                    hh.stop();
                }
            });
        } else {
            builder.method(move || {
                q.write(
                    me,
                    q.read(d).wrapping_mul(2_654_435_761).wrapping_add(i + 1),
                )
            });
        }
    }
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
    let checksum = (0..q.len()).fold(0u64, |s, i| s.wrapping_add(q.read(i)));
    println!(
        "end_ns={} edges={} checksum={checksum}",
        sim.now().as_ps() / 1_000,
        edges.get()
    );
    eprintln!(
        "wall_s={wall:.4} activations_per_s={:.0}",
        (n * edges.get()) as f64 / wall
    );
}
