//! Deadlock reports: every process blocked on an event or a channel.

use super::batch::{EVENT_MARK, FILL};
use super::error::{Blocked, BlockedOn};
use super::process::{ProcId, WaitOn};
use super::state::Kernel;

impl Kernel {
    pub(crate) fn blocked(&self) -> Vec<Blocked> {
        let s = self.sched.borrow();
        let names = self.proc_names.borrow();
        let mut queued = vec![false; s.meta.len()];
        let mut mark = |ws: &[u32]| {
            let mut words = ws.iter();
            while let Some(&w) = words.next() {
                if w & EVENT_MARK == 0 {
                    if w != FILL {
                        queued[w as usize] = true;
                    }
                } else {
                    words.next();
                }
            }
        };
        mark(&s.runnable);
        mark(&s.runnable_methods);
        mark(&s.next.words);
        mark(&s.update_wakes);
        s.timed.for_each_word(mark);
        let mut waiting: Vec<WaitOn> = s.meta.iter().map(|m| m.waiting).collect();
        let mut on_channels = Vec::new();
        for ch in self.blocking_channels.borrow().iter() {
            if let Some(ch) = ch.upgrade() {
                ch.waiters(&mut on_channels);
            }
        }
        for (p, w) in on_channels {
            waiting[p as usize] = w;
        }
        s.meta
            .iter()
            .enumerate()
            .filter(|&(i, m)| !m.done && !m.method && !queued[i])
            .filter_map(|(i, m)| {
                let waiting = waiting[i];
                let (op, waiting_on) = match waiting {
                    WaitOn::Nothing => return None,
                    WaitOn::Event(e) => (BlockedOn::Event, self.event_name(e)),
                    WaitOn::Read(c) => (BlockedOn::Read, self.channel_name(c)),
                    WaitOn::Write(c) => (BlockedOn::Write, self.channel_name(c)),
                };
                if let WaitOn::Event(_) = waiting {
                    // Only a live wait counts (a woken process that then awaited something
                    // the kernel does not track is not reported).
                    let p = i as ProcId;
                    let live = m.static_waiting
                        || self
                            .events
                            .borrow()
                            .iter()
                            .any(|ev| ev.waiters.contains(&(p, m.gen)));
                    if !live {
                        return None;
                    }
                }
                Some(Blocked {
                    process: names.get(i as ProcId).to_string(),
                    waiting_on: waiting_on.to_string(),
                    op,
                    daemon: m.daemon,
                })
            })
            .collect()
    }
}
