//! Upstream `systemc/1666-2011-compliance`: the features IEEE 1666-2011 added or changed.

use std::cell::Cell;
use std::rc::Rc;

use tlm::{Event, EventAndList, EventOrList, Signal, SimTime};

use crate::harness::check;

const NS: SimTime = SimTime::from_ns(1);

/// event_list: threads waiting on or-lists of signal events, and-lists and or-lists built
/// in every way, a method with `next_trigger` on combined lists.
#[test]
fn event_list() {
    check(
        "systemc/1666-2011-compliance/event_list/golden/event_list.log",
        |sim, sc| {
            let h = sim.handle();
            let sigs: Vec<Signal<i32>> = (1..=3)
                .map(|i| Signal::new(&h, &format!("top.sig{i}"), 0))
                .collect();
            let show = {
                let sigs = sigs.clone();
                move || format!("{}{}{}", sigs[0].read(), sigs[1].read(), sigs[2].read())
            };
            // Mod::T1 waits on the list of all its ports' events, T2 on the first two.
            let mut all = EventOrList::new(sigs[0].changed());
            for s in &sigs[1..] {
                all |= s.changed();
            }
            assert_eq!(all.len(), 3);
            let (s, show1) = (sc.clone(), show.clone());
            sim.spawn("top.m.T1", async move {
                loop {
                    all.wait().await;
                    s.line(format!(
                        "M::T1 awoke with {} at {} on list",
                        show1(),
                        s.now()
                    ));
                }
            });
            let (s, show2, sg) = (sc.clone(), show.clone(), sigs.clone());
            sim.spawn("top.m.T2", async move {
                loop {
                    (sg[0].changed() | sg[1].changed()).wait().await;
                    s.line(format!(
                        "M::T2 awoke with {} at {} on list",
                        show2(),
                        s.now()
                    ));
                }
            });
            let ev = |n: &str| Event::new(&h, &format!("top.{n}"));
            let (e1, e2, e3, e4) = (ev("e1"), ev("e2"), ev("e3"), ev("e4"));
            let finished = Rc::new(Cell::new(false));
            let (s, fin) = (sc.clone(), finished.clone());
            sim.spawn("top.T", async move {
                let h = s.h.clone();
                let awoke = || s.line(format!("Awoke at {}", s.now()));
                for sg in &sigs {
                    sg.write(0);
                }
                for (i, v) in [(0, 1), (0, 2), (1, 1), (1, 2), (2, 1), (2, 2)] {
                    h.wait(NS * 10).await;
                    sigs[i].write(v);
                }
                let mut start = h.now();
                let mut since = |h: &tlm::SimHandle| {
                    let d = h.now() - start;
                    start = h.now();
                    d
                };
                e1.notify_after(NS * 10);
                e2.notify_after(NS * 20);
                let list1 = &e1 & &e2;
                assert_eq!(list1.len(), 2);
                list1.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 20);
                e1.notify_after(NS * 11);
                e2.notify_after(NS * 21);
                let mut list2 = EventAndList::new(&e1);
                list2 &= &e2;
                list2.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 21);
                e1.notify_after(NS * 14);
                e2.notify_after(NS * 24);
                let list3 = list2.clone() & EventAndList::new(&e2);
                assert_eq!(list3.len(), 2);
                list3.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 24);
                e1.notify_after(NS * 100);
                e2.notify_after(NS * 200);
                let list4 = list3.clone() & EventAndList::new(&e2);
                list4.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 200);
                e1.notify_after(NS * 101);
                e2.notify_after(NS * 202);
                let list5 = list3.clone() & &list4;
                assert_eq!(list5.len(), 2);
                list5.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 202);
                let list6 = EventAndList::from(&e1);
                e1.notify_after(NS * 500);
                list6.wait().await;
                assert_eq!(since(&h), NS * 500);
                e1.notify_after(NS * 1000);
                (&e1 | &e2 | &e3).wait().await;
                awoke();
                assert_eq!(since(&h), NS * 1000);
                e1.notify_after(NS * 1002);
                e2.notify_after(NS * 1001);
                e3.notify_after(NS * 1000);
                (&e1 & &e2 & &e3).wait().await;
                awoke();
                assert_eq!(since(&h), NS * 1002);
                e1.notify_after(NS * 2000);
                let mut list7 = &e1 | &e2;
                list7 |= &e3;
                list7 |= &e4;
                list7.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 2000);
                e1.notify_after(NS * 3000);
                let list7 = &e1 | (&e2 | &e3);
                list7.wait().await;
                awoke();
                assert_eq!(since(&h), NS * 3000);
                let (mut l1, mut l2) = (EventAndList::from(&e1), EventAndList::from(&e2));
                e1.notify_after(SimTime::ZERO);
                l1.wait().await;
                e2.notify_after(SimTime::ZERO);
                l2.wait().await;
                std::mem::swap(&mut l1, &mut l2);
                e1.notify_after(SimTime::ZERO);
                l2.wait().await;
                e2.notify_after(SimTime::ZERO);
                l1.wait().await;
                fin.set(true);
            });
            let ev = |n: &str| Event::new(&h, &format!("top.{n}"));
            let v = [ev("v1"), ev("v2"), ev("v3"), ev("v4")];
            let (hh, count) = (h.clone(), Rc::new(Cell::new(0)));
            let c = count.clone();
            h.process("top.M").method(move || {
                let now = hh.now();
                match c.get() {
                    0 => {
                        assert_eq!(now, SimTime::ZERO);
                        let (l1, l2) = (&v[0] | &v[1], &v[2] | &v[3]);
                        v[1].notify_after(NS * 10);
                        hh.next_trigger(l1 | l2);
                    }
                    1 => {
                        assert_eq!(now, NS * 10);
                        let (l1, l2) = (&v[0] & &v[1], &v[2] & &v[3]);
                        for (i, e) in v.iter().enumerate() {
                            e.notify_after(NS * (i as u64 + 1));
                        }
                        hh.next_trigger(l1 & l2);
                    }
                    2 => {
                        assert_eq!(now, NS * 14);
                        let l1 = &v[0] & &v[1] & &v[1] & &v[0];
                        assert_eq!(l1.len(), 2);
                        v[0].notify_after(NS);
                        v[1].notify_after(NS * 2);
                        hh.next_trigger(l1);
                    }
                    3 => assert_eq!(now, NS * 16),
                    _ => {}
                }
                c.set(c.get() + 1);
            });
            sc.start(sim);
            assert!(finished.get() && count.get() == 4);
            sc.line("");
            sc.line("Success");
            sc.line("~T() called");
        },
    );
}
