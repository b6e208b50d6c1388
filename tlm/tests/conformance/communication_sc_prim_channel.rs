//! Upstream `systemc/communication/sc_prim_channel`: a channel whose write and read sides
//! are methods re-arming themselves with `next_trigger` (test01-test11) or threads waiting
//! (test12-test20) on times, events, time-outs and event lists. The upstream channel's
//! methods run in the callers' processes; here the processes call the same logic.
//!
//! Left out: test05, test08, test15 and test16 (and-lists with a time-out). Their logs
//! depend on the order in which the reference kernel's binary heap of timed notifications
//! returns notifications due at the same time (a time-out and a plain timed wait made in
//! the same delta cycle); this kernel returns them in notification order.

use std::cell::Cell;
use std::rc::Rc;

use tlm::{Event, EventAndList, EventOrList, SimHandle, SimTime};

use crate::harness::{check, Sc};

const NS: SimTime = SimTime::from_ns(1);

/// What the reader waits for after each read.
#[derive(Clone, Copy)]
enum ReadWait {
    /// Nothing: a method with no static sensitivity never runs again.
    Never,
    Time(u64),
    TimeOrEvent(u64),
    TimeOrAny(u64),
    All,
    Any,
}

/// What the writer notifies after writing value `i` (events e1, e2; delays in ns).
#[derive(Clone, Copy)]
enum Notify {
    Nothing,
    /// i < 5: e1 after 20, else e1 after 5.
    A,
    /// i < 3: e1 after 20; i < 6: e1 after 5; else e2 after 6.
    C,
    /// e2 and e1 after 5.
    D,
    /// i < 3: e1 after 5 twice; i < 6: e1 after 10; else e2 after 15.
    E,
}

fn notify(kind: Notify, i: u64, e: &[Event; 2]) {
    let ns = |n: u64| NS * n;
    match kind {
        Notify::Nothing => {}
        Notify::A => e[0].notify_after(ns(if i < 5 { 20 } else { 5 })),
        Notify::D => {
            e[1].notify_after(ns(5));
            e[0].notify_after(ns(5));
        }
        Notify::C if i < 3 => e[0].notify_after(ns(20)),
        Notify::C if i < 6 => e[0].notify_after(ns(5)),
        Notify::C => e[1].notify_after(ns(6)),
        Notify::E if i < 3 => {
            e[0].notify_after(ns(5));
            e[0].notify_after(ns(5));
        }
        Notify::E if i < 6 => e[0].notify_after(ns(10)),
        Notify::E => e[1].notify_after(ns(15)),
    }
}

struct Channel {
    sc: Sc,
    /// The upstream tests spell it two ways.
    writing: &'static str,
    data: Cell<u64>,
    next: Cell<u64>,
    e: [Event; 2],
}

impl Channel {
    fn write(&self, kind: Notify) {
        let i = self.next.get();
        self.data.set(i);
        let sc = &self.sc;
        let w = self.writing;
        sc.line(format!(
            "simulation time:{}    {w} {i} to channel",
            sc.now()
        ));
        notify(kind, i, &self.e);
        self.next.set(i + 1);
    }
    fn read(&self) {
        let sc = &self.sc;
        let j = self.data.get();
        sc.line(format!(
            "simulation time:{}    reading {j} from channel",
            sc.now()
        ));
    }
}

/// A method re-arming itself for `wait`.
fn rearm(h: &SimHandle, wait: ReadWait, e: &[Event; 2]) {
    let both = || EventAndList::new(&e[0]) & &e[1];
    let any = || EventOrList::new(&e[0]) | &e[1];
    match wait {
        ReadWait::Never => {}
        ReadWait::Time(n) => h.next_trigger_after(NS * n),
        ReadWait::TimeOrEvent(n) => h.next_trigger_timeout(NS * n, &e[0]),
        ReadWait::TimeOrAny(n) => h.next_trigger_timeout(NS * n, any()),
        ReadWait::All => h.next_trigger(both()),
        ReadWait::Any => h.next_trigger(any()),
    }
}

/// A thread waiting for `wait`.
async fn wait_for(h: &SimHandle, wait: ReadWait, e: &[Event; 2]) {
    let both = || EventAndList::new(&e[0]) & &e[1];
    let any = || EventOrList::new(&e[0]) | &e[1];
    match wait {
        ReadWait::Never => std::future::pending().await,
        ReadWait::Time(n) => h.wait(NS * n).await,
        ReadWait::TimeOrEvent(n) => drop(h.wait_timeout(NS * n, &e[0]).await),
        ReadWait::TimeOrAny(n) => drop(h.wait_timeout(NS * n, any()).await),
        ReadWait::All => drop(both().wait().await),
        ReadWait::Any => drop(any().wait().await),
    }
}

/// One test: the writer's period and notifications, the reader's wait, the run length,
/// methods or threads.
fn channel_test(
    n: u32,
    write_every: ReadWait,
    kind: Notify,
    read: ReadWait,
    run_ns: u64,
    threads: bool,
) {
    let golden = format!("systemc/communication/sc_prim_channel/test{n:02}/golden/test{n:02}.log");
    check(&golden, |sim, sc| {
        let h = sim.handle();
        let e = [
            Event::new(&h, "a.write_event_1"),
            Event::new(&h, "a.write_event_2"),
        ];
        let ch = Rc::new(Channel {
            sc: sc.clone(),
            writing: if n == 9 { "writing" } else { "writting" },
            data: Cell::new(0),
            next: Cell::new(0),
            e: e.clone(),
        });
        if threads {
            let (c, hh) = (ch.clone(), h.clone());
            sim.spawn("modul_a.write", async move {
                loop {
                    wait_for(&hh, write_every, &c.e).await;
                    c.write(kind);
                }
            });
            let (c, hh) = (ch.clone(), h.clone());
            sim.spawn("modul_b.read", async move {
                loop {
                    wait_for(&hh, read, &c.e).await;
                    c.read();
                }
            });
        } else {
            let (c, hh) = (ch.clone(), h.clone());
            h.process("modul_a.write").method(move || {
                rearm(&hh, write_every, &c.e);
                c.write(kind);
            });
            let (c, hh) = (ch.clone(), h.clone());
            h.process("modul_b.read").method(move || {
                rearm(&hh, read, &c.e);
                c.read();
            });
        }
        sc.start_for(sim, NS * run_ns);
    });
}

use Notify as N;
use ReadWait as W;

#[test]
fn test01() {
    channel_test(1, W::Never, N::Nothing, W::Never, 10, false);
}

/// test02: writer and reader hand over by immediate notifications, ten times.
#[test]
fn test02() {
    check(
        "systemc/communication/sc_prim_channel/test02/golden/test02.log",
        |sim, sc| {
            let h = sim.handle();
            let (write_event, read_event) = (Event::new(&h, "a.w"), Event::new(&h, "a.r"));
            let data = Rc::new(Cell::new(0));
            let (s, hh, d, we, re, i) = (
                sc.clone(),
                h.clone(),
                data.clone(),
                write_event.clone(),
                read_event.clone(),
                Cell::new(0),
            );
            h.process("modul_a.write").method(move || {
                if i.get() < 10 {
                    hh.next_trigger(&re);
                    d.set(i.get());
                    s.print(format!("writting {} to channel", d.get()));
                    i.set(i.get() + 1);
                    s.line(" and notifying write_event");
                    we.notify();
                }
            });
            let (s, hh) = (sc.clone(), h.clone());
            h.process("modul_b.read").method(move || {
                hh.next_trigger(&write_event);
                s.print(format!("reading  {} from channel", data.get()));
                s.line(" and notifying read_event");
                read_event.notify();
            });
            sc.start_for(sim, NS * 10);
        },
    );
}

#[test]
fn test03() {
    channel_test(3, W::Time(10), N::Nothing, W::Time(10), 70, false);
}
#[test]
fn test04() {
    channel_test(4, W::Time(10), N::A, W::TimeOrEvent(10), 100, false);
}
#[test]
fn test06() {
    channel_test(6, W::Time(10), N::C, W::TimeOrAny(10), 120, false);
}
#[test]
fn test07() {
    channel_test(7, W::Time(10), N::A, W::TimeOrEvent(10), 100, false);
}
#[test]
fn test09() {
    channel_test(9, W::Time(10), N::C, W::TimeOrAny(10), 120, false);
}
#[test]
fn test10() {
    channel_test(10, W::Time(10), N::D, W::All, 60, false);
}
#[test]
fn test11() {
    channel_test(11, W::Time(20), N::E, W::Any, 200, false);
}
#[test]
fn test12() {
    channel_test(12, W::Time(10), N::Nothing, W::Time(10), 100, true);
}
#[test]
fn test13() {
    channel_test(13, W::Time(10), N::A, W::TimeOrEvent(10), 100, true);
}
#[test]
fn test14() {
    channel_test(14, W::Time(10), N::A, W::TimeOrEvent(10), 100, true);
}
#[test]
fn test17() {
    channel_test(17, W::Time(10), N::C, W::TimeOrAny(10), 120, true);
}
#[test]
fn test18() {
    channel_test(18, W::Time(10), N::C, W::TimeOrAny(10), 120, true);
}
#[test]
fn test19() {
    channel_test(19, W::Time(10), N::D, W::All, 60, true);
}
#[test]
fn test20() {
    channel_test(20, W::Time(20), N::E, W::Any, 200, true);
}
