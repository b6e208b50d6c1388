//! [`TimeQueue`]: pending timed notifications, one entry per distinct time.

use std::collections::{btree_map, BTreeMap};

use super::batch::Batch;
use super::process::{EventId, ProcId};
use crate::time::SimTime;

/// High bit of [`Tag::a`]: the entry holds its (one or two) process wake-ups inline.
pub(crate) const SINGLE: u32 = 1 << 31;
/// [`Tag::b`] of an inline entry with a single wake-up.
pub(crate) const NO_SECOND: u32 = u32::MAX;

/// The notifications of one [`TimeQueue`] time: up to two process wake-ups inline
/// (`a = p | SINGLE`, `b` = a second process or [`NO_SECOND`]; no batch needed), else
/// `a` is the index of a [`Batch`] in the [`Slab`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct Tag {
    pub(crate) a: u32,
    pub(crate) b: u32,
}

impl Tag {
    #[inline(always)]
    pub(crate) fn lone(p: ProcId) -> Tag {
        Tag {
            a: p | SINGLE,
            b: NO_SECOND,
        }
    }
    #[inline(always)]
    pub(crate) fn batch(b: u32) -> Tag {
        Tag { a: b, b: NO_SECOND }
    }
    #[inline(always)]
    pub(crate) fn is_inline(self) -> bool {
        self.a & SINGLE != 0
    }
}

/// At most this many pending times are kept in the sorted `near` list; the later ones move
/// to `far`.
pub(crate) const NEAR_MAX: usize = 32;
/// Up to this many near times, the lookup scans linearly; beyond, it bisects.
pub(crate) const LINEAR_SCAN_TIMES: usize = 8;

/// Timed queue: one entry per distinct pending time, holding its notifications in
/// notification order (which gives the "ties in time are broken by notification order"
/// rule with no sequence numbers and no per-entry heap sift). A time with one or two process
/// wake-ups stores them inline in its entry ([`Tag`]); more notifications go to a [`Batch`]
/// from a recycled slab, so a wait allocates nothing in the steady state.
#[derive(Default)]
pub(crate) struct TimeQueue {
    pub(crate) times: Times,
    pub(crate) slab: Slab,
}

/// The pending times. `near` holds the earliest (at most [`NEAR_MAX`]), latest first, so the
/// next time is popped from the end; models have few distinct pending times (one per latency
/// in flight), so a wait costs a short scan and a few moves. `far` holds the later times when
/// there are many, so that each operation stays O(log n) (invariant: every `far` time is
/// later than every `near` time; `near` is refilled from `far` only when the next time is
/// asked for and `near` is empty).
pub(crate) struct Times {
    pub(crate) near: Vec<(SimTime, Tag)>,
    pub(crate) far: BTreeMap<SimTime, Tag>,
    /// Times after this one go to `far`: `SimTime::MAX` when `far` is empty, else a time no
    /// earlier than any near time and earlier than every far time.
    pub(crate) split: SimTime,
}

impl Default for Times {
    fn default() -> Times {
        Times {
            near: Vec::new(),
            far: BTreeMap::new(),
            split: SimTime::MAX,
        }
    }
}

/// Recycled batches of the timed queue.
#[derive(Default)]
pub(crate) struct Slab {
    pub(crate) batches: Vec<Batch>,
    pub(crate) free: Vec<u32>,
}

impl Times {
    /// The tag of `time`'s entry if there is one; else insert an entry with tag `new`.
    #[inline(always)]
    pub(crate) fn entry(&mut self, time: SimTime, new: Tag) -> Option<&mut Tag> {
        let n = self.near.len();
        if time > self.split {
            return self.far_entry(time, new);
        }
        // `i`: the number of near times >= `time` (they come first).
        let mut i = n;
        if n <= LINEAR_SCAN_TIMES {
            // No bounds checks: the earlier times are skipped from the end.
            i -= self.near.iter().rev().take_while(|e| e.0 < time).count();
        } else {
            i = self.near.partition_point(|e| e.0 >= time);
        }
        // One comparison covers `i > 0` and the bounds check (`i == 0` wraps to `usize::MAX`).
        let j = i.wrapping_sub(1);
        if j < n && self.near[j].0 == time {
            return Some(&mut self.near[j].1);
        }
        self.near.push((time, new));
        if i < n {
            // Shift by hand: a handful of 16-byte moves beats a memmove call.
            let tail = &mut self.near[i..];
            for j in (1..tail.len()).rev() {
                tail[j] = tail[j - 1];
            }
            tail[0] = (time, new);
        }
        if n >= NEAR_MAX {
            self.spill();
        }
        None
    }

    #[cold]
    #[inline(never)]
    pub(crate) fn far_entry(&mut self, time: SimTime, new: Tag) -> Option<&mut Tag> {
        match self.far.entry(time) {
            btree_map::Entry::Occupied(e) => Some(e.into_mut()),
            btree_map::Entry::Vacant(e) => {
                e.insert(new);
                None
            }
        }
    }

    /// `near` is over-full: move its later half to `far`.
    #[cold]
    #[inline(never)]
    pub(crate) fn spill(&mut self) {
        let k = self.near.len() / 2;
        for (t, tag) in self.near.drain(..k) {
            self.far.insert(t, tag);
        }
        self.split = self.near[0].0;
    }

    /// The earliest pending time (refilling `near` from `far` when `near` ran empty).
    #[inline(always)]
    pub(crate) fn next_time(&mut self) -> Option<SimTime> {
        match self.near.last() {
            Some(e) => Some(e.0),
            None => self.next_far(),
        }
    }

    #[cold]
    #[inline(never)]
    pub(crate) fn next_far(&mut self) -> Option<SimTime> {
        if self.far.is_empty() {
            return None;
        }
        self.refill();
        self.near.last().map(|e| e.0)
    }

    /// Remove the earliest entry (the scheduler pops `near` after [`Times::next_time`]).
    #[cfg(test)]
    pub(crate) fn pop(&mut self) -> Option<(SimTime, Tag)> {
        self.next_time()?;
        self.near.pop()
    }

    /// `near` ran empty (and `far` is not): bring back the earliest half of its capacity
    /// from `far`.
    #[cold]
    #[inline(never)]
    pub(crate) fn refill(&mut self) {
        for _ in 0..NEAR_MAX / 2 {
            match self.far.pop_first() {
                Some(e) => self.near.push(e),
                None => break,
            }
        }
        self.near.reverse();
        self.split = if self.far.is_empty() {
            SimTime::MAX
        } else {
            self.near[0].0
        };
    }

    /// Every entry's tag, in no particular order, to rewrite.
    pub(crate) fn tags_mut(&mut self) -> impl Iterator<Item = &mut Tag> + '_ {
        self.near
            .iter_mut()
            .map(|e| &mut e.1)
            .chain(self.far.values_mut())
    }

    /// Every entry's tag, in no particular order.
    pub(crate) fn tags(&self) -> impl Iterator<Item = Tag> + '_ {
        self.near
            .iter()
            .map(|e| e.1)
            .chain(self.far.values().copied())
    }
}

impl Slab {
    #[inline(always)]
    pub(crate) fn new_batch(&mut self) -> u32 {
        match self.free.pop() {
            Some(b) => b,
            None => {
                let b = self.batches.len();
                // A batch index must leave `SINGLE` clear.
                assert!(
                    b < SINGLE as usize,
                    "tlm: too many pending times (limit 2^31)"
                );
                self.batches.push(Batch::default());
                b as u32
            }
        }
    }

    /// The batch of the entry with tag `tag`, made from its inline wake-ups if needed.
    #[inline]
    pub(crate) fn batch(&mut self, tag: &mut Tag) -> &mut Batch {
        if tag.is_inline() {
            let b = self.new_batch();
            let words = &mut self.batches[b as usize].words;
            words.push(tag.a & !SINGLE);
            if tag.b != NO_SECOND {
                words.push(tag.b);
            }
            *tag = Tag::batch(b);
        }
        &mut self.batches[tag.a as usize]
    }
}

impl TimeQueue {
    /// Wake process `p` at `time`, after every notification already made for `time`.
    #[inline(always)]
    pub(crate) fn push_proc(&mut self, time: SimTime, p: ProcId) {
        if let Some(tag) = self.times.entry(time, Tag::lone(p)) {
            if tag.is_inline() && tag.b == NO_SECOND {
                tag.b = p;
            } else {
                self.slab.batch(tag).words.push(p);
            }
        }
    }

    /// Notify event `e` (with its current `token`) at `time`.
    pub(crate) fn push_event(&mut self, time: SimTime, e: EventId, token: u32) {
        let b = self.slab.new_batch();
        match self.times.entry(time, Tag::batch(b)) {
            Some(tag) => {
                self.slab.free.push(b);
                self.slab.batch(tag).push_event(e, token);
            }
            None => {
                self.slab.batches[b as usize].push_event(e, token);
            }
        }
    }

    /// Every pending notification word (see [`Batch`]), lone wake-ups included.
    pub(crate) fn for_each_word(&self, mut f: impl FnMut(&[u32])) {
        for tag in self.times.tags() {
            if tag.is_inline() {
                f(&[tag.a & !SINGLE]);
                if tag.b != NO_SECOND {
                    f(&[tag.b]);
                }
            } else {
                f(&self.slab.batches[tag.a as usize].words);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// The timed queue with many distinct times: pops in time order, ties in push order,
    /// and the sorted list never exceeds its bound (so a push costs O(NEAR_MAX) moves plus
    /// O(log n) in the spill map, never O(n)).
    #[test]
    pub(crate) fn time_queue_stays_bounded_and_ordered_with_many_times() {
        const SEED: u64 = 0x7157_ab1e;
        let mut rng = Pcg64::seed_from_u64(SEED);
        let mut q = TimeQueue::default();
        let mut pushed = Vec::new();
        let n = 100_000u32;
        for p in 0..n {
            let t = SimTime::from_ps(rng.random_range(0..50_000));
            q.push_proc(t, p);
            pushed.push((t, p));
            assert!(q.times.near.len() <= NEAR_MAX, "seed {SEED:#x}");
        }
        // Reference: stable sort by time keeps push order among equal times.
        pushed.sort_by_key(|e| e.0);
        let mut got = Vec::new();
        while let Some((t, tag)) = q.times.pop() {
            assert!(q.times.near.len() <= NEAR_MAX, "seed {SEED:#x}");
            if tag.is_inline() {
                got.push((t, tag.a & !SINGLE));
                if tag.b != NO_SECOND {
                    got.push((t, tag.b));
                }
            } else {
                let b = &mut q.slab.batches[tag.a as usize];
                got.extend(b.words.drain(..).map(|p| (t, p)));
                q.slab.free.push(tag.a);
            }
        }
        assert_eq!(got.len(), pushed.len(), "seed {SEED:#x}");
        assert!(got == pushed, "seed {SEED:#x}: order differs");
        assert!(q.times.far.is_empty());
    }

    /// Interleaved pushes and pops around a moving "now" (the simulation pattern), with the
    /// pending times spread far beyond the sorted list's bound.
    #[test]
    pub(crate) fn time_queue_interleaved_pushes_and_pops() {
        let mut q = TimeQueue::default();
        let mut now = 0u64;
        const SEED: u64 = 12_345;
        let mut rng = Pcg64::seed_from_u64(SEED);
        let mut pending = std::collections::BTreeMap::<u64, Vec<u32>>::new();
        for round in 0..20_000u32 {
            let t = now + rng.random_range(1..=5_000);
            q.push_proc(SimTime::from_ps(t), round);
            pending.entry(t).or_default().push(round);
            if round % 3 == 0 {
                let (t, tag) = q.times.pop().unwrap();
                let (&et, _) = pending.iter().next().unwrap();
                assert_eq!(t.as_ps(), et, "seed {SEED}");
                let want = pending.remove(&et).unwrap();
                let got = if tag.is_inline() {
                    let mut v = vec![tag.a & !SINGLE];
                    if tag.b != NO_SECOND {
                        v.push(tag.b);
                    }
                    v
                } else {
                    let words = std::mem::take(&mut q.slab.batches[tag.a as usize].words);
                    q.slab.free.push(tag.a);
                    words
                };
                assert_eq!(got, want, "seed {SEED}");
                now = t.as_ps();
            }
        }
    }
}
