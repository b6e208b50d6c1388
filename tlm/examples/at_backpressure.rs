//! Classic TLM-2.0 example: an approximately timed (AT) initiator with back-pressure.
//!
//! The initiator wants to issue a request every 2 ns. The target holds one transaction at a
//! time: it answers `BEGIN_REQ` with `END_REQ` only when it is free, so the initiator, which
//! may not send a new `BEGIN_REQ` before the previous `END_REQ`, is throttled. The target
//! answers after its latency with `BEGIN_RESP`; the initiator completes with `END_RESP`.
//! Both sides defer incoming phases to their own process through a payload event queue.
//!
//! `cargo run -p tlm --example at_backpressure`

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use tlm::tlm::{
    BackwardTransport, ForwardTransport, InitiatorSocket, PayloadEventQueue, Phase, SharedTxn,
    SyncStatus, TargetSocket, Transaction,
};
use tlm::{Event, SimHandle, SimTime, Simulation};

const REQUESTS: u64 = 4;
const ISSUE_INTERVAL: SimTime = SimTime::from_ns(2);
const TARGET_LATENCY: SimTime = SimTime::from_ns(20);
const ACCEPT_DELAY: SimTime = SimTime::from_ns(1);

type Log = Rc<RefCell<Vec<String>>>;

fn log(l: &Log, h: &SimHandle, who: &str, txn: &SharedTxn<u64>, what: &str) {
    l.borrow_mut().push(format!(
        "{:>6} {who} txn{} {what}",
        h.now().as_ps() / 1_000,
        txn.borrow().id
    ));
}

/// One side of the link (the target, or the initiator's backward path): logs each phase it
/// receives and queues it for that side's processes (the target serves one transaction at a
/// time).
struct Endpoint {
    who: &'static str,
    h: SimHandle,
    peq: PayloadEventQueue<(SharedTxn<u64>, Phase)>,
    log: Log,
}

impl Endpoint {
    fn new(h: &SimHandle, who: &'static str, peq_name: &str, log: &Log) -> Rc<Endpoint> {
        Rc::new(Endpoint {
            who,
            h: h.clone(),
            peq: PayloadEventQueue::new(h, peq_name),
            log: log.clone(),
        })
    }

    fn receive(&self, txn: &SharedTxn<u64>, phase: Phase, delay: SimTime) -> SyncStatus {
        log(&self.log, &self.h, self.who, txn, &format!("got {phase:?}"));
        self.peq.notify((txn.clone(), phase), delay);
        SyncStatus::Accepted
    }
}

impl ForwardTransport<u64> for Endpoint {
    fn nb_transport_fw(
        &self,
        txn: &SharedTxn<u64>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        self.receive(txn, *phase, *delay)
    }
}

impl BackwardTransport<u64> for Endpoint {
    fn nb_transport_bw(
        &self,
        txn: &SharedTxn<u64>,
        phase: &mut Phase,
        delay: &mut SimTime,
    ) -> SyncStatus {
        self.receive(txn, *phase, *delay)
    }
}

/// Run the example; the log lists every phase with its time.
fn run() -> (Vec<String>, SimTime) {
    let mut sim = Simulation::new();
    let h = sim.handle();
    let l: Log = Rc::default();
    let target = Endpoint::new(&h, "target ", "top.target.peq", &l);
    let initiator = Endpoint::new(&h, "initiator", "top.initiator.peq", &l);
    let tsock = TargetSocket::new_nb("top.target.socket", target.clone());
    let isock = InitiatorSocket::new_nb("top.initiator.socket", initiator.clone());
    isock.bind(&tsock);

    // Target process: serve one transaction at a time.
    let (t, ts, hh, ll) = (target.clone(), tsock.clone(), h.clone(), l.clone());
    sim.spawn_daemon("top.target", async move {
        let mut waiting: Vec<SharedTxn<u64>> = Vec::new();
        let mut busy = false;
        loop {
            let (txn, phase) = t.peq.get().await;
            match phase {
                Phase::BeginReq => waiting.push(txn),
                Phase::EndResp => busy = false,
                other => unreachable!("target got {other:?}"),
            }
            if !busy && !waiting.is_empty() {
                // Accept the oldest request now (END_REQ), answer after the latency.
                let txn = waiting.remove(0);
                busy = true;
                let mut delay = SimTime::ZERO;
                let _ = ts.nb_transport_bw(&txn, &mut Phase::EndReq, &mut delay);
                hh.wait(TARGET_LATENCY).await;
                txn.borrow_mut().payload *= 10;
                txn.borrow_mut().set_ok();
                log(&ll, &hh, "target ", &txn, "sends BeginResp");
                let _ = ts.nb_transport_bw(&txn, &mut Phase::BeginResp, &mut delay);
            }
        }
    });

    // Initiator: its response process signals END_REQ to the request process and
    // completes responses with END_RESP.
    let end_req = Event::new(&h, "top.initiator.end_req");
    let done = Rc::new(Cell::new(0u64));
    let (i, is, hh, ll, er, d) = (
        initiator.clone(),
        isock.clone(),
        h.clone(),
        l.clone(),
        end_req.clone(),
        done.clone(),
    );
    sim.spawn_daemon("top.initiator.response", async move {
        loop {
            let (txn, phase) = i.peq.get().await;
            match phase {
                Phase::EndReq => er.notify(),
                Phase::BeginResp => {
                    let mut delay = ACCEPT_DELAY;
                    log(&ll, &hh, "initiator", &txn, "sends EndResp");
                    let _ = is.nb_transport_fw(&txn, &mut Phase::EndResp, &mut delay);
                    d.set(d.get() + 1);
                }
                other => unreachable!("initiator got {other:?}"),
            }
        }
    });
    let (is, hh, ll) = (isock.clone(), h.clone(), l.clone());
    sim.spawn("top.initiator.request", async move {
        for id in 0..REQUESTS {
            let txn: SharedTxn<u64> = Rc::new(RefCell::new(Transaction::write(0, id).with_id(id)));
            log(&ll, &hh, "initiator", &txn, "sends BeginReq");
            let mut delay = SimTime::ZERO;
            let status = is
                .nb_transport_fw(&txn, &mut Phase::BeginReq, &mut delay)
                .expect("socket is bound");
            assert_eq!(status, SyncStatus::Accepted);
            // Back-pressure: no new BEGIN_REQ before this request's END_REQ.
            end_req.wait().await;
            hh.wait(ISSUE_INTERVAL).await;
        }
    });
    let stats = sim.run().expect("no deadlock");
    assert_eq!(done.get(), REQUESTS);
    let lines = l.borrow().clone();
    (lines, stats.end_time)
}

fn main() {
    let (lines, end) = run();
    for line in lines {
        println!("{line}");
    }
    println!("end={end}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_throttles_the_initiator() {
        let (lines, end) = run();
        let times = |suffix: &str| -> Vec<String> {
            lines
                .iter()
                .filter(|l| l.ends_with(suffix))
                .map(|l| l.split_whitespace().next().unwrap_or("").to_string())
                .collect()
        };
        // The target accepts (END_REQ) one request every TARGET_LATENCY + ACCEPT_DELAY
        // (END_RESP arrives 1 ns after BEGIN_RESP); the initiator, which would issue every
        // 2 ns, sends each next BEGIN_REQ only ISSUE_INTERVAL after the previous END_REQ.
        assert_eq!(times("got EndReq"), ["0", "21", "42", "63"]);
        assert_eq!(times("sends BeginReq"), ["0", "2", "23", "44"]);
        assert_eq!(end, SimTime::from_ns(4 * 21));
        assert_eq!(
            &lines[..10],
            [
                "     0 initiator txn0 sends BeginReq",
                "     0 target  txn0 got BeginReq",
                "     0 initiator txn0 got EndReq",
                "     2 initiator txn1 sends BeginReq",
                "     2 target  txn1 got BeginReq",
                "    20 target  txn0 sends BeginResp",
                "    20 initiator txn0 got BeginResp",
                "    20 initiator txn0 sends EndResp",
                "    20 target  txn0 got EndResp",
                "    21 initiator txn1 got EndReq",
            ]
        );
        assert_eq!(lines.len(), 4 * 7);
    }
}
