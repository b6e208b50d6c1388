//! [`Batch`]: the notifications of one future point (the next delta cycle, or one time).

use super::process::EventId;

/// Notifications for one future point (the next delta cycle, or one time), in notification
/// order: process ids, and event notifications encoded inline as two words
/// `[EVENT_MARK | event id, token]` (fired only if the token is still the event's current
/// one, so that overridden timed notifications are skipped). Tokens stay below
/// [`EVENT_MARK`] ([`next_token`]), so the batch also reads back from its end: a word is
/// the second of an event notification exactly when the word before it carries the mark.
/// A cancelled delta notification is removed by moving the batch's last entry into its
/// place (as the reference kernel removes it from its delta-event list); a process id
/// moved into the two words of an event notification is followed by [`FILL`].
#[derive(Default)]
pub(crate) struct Batch {
    pub(crate) words: Vec<u32>,
    pub(crate) has_events: bool,
}

/// High bit of a [`Batch`] word: an event notification follows (process ids stay below).
pub(crate) const EVENT_MARK: u32 = 1 << 31;

/// A [`Batch`] word that stands for nothing (the second word of a slot that held an event
/// notification and now holds a process id); process ids stay below it.
pub(crate) const FILL: u32 = EVENT_MARK - 1;

/// The event token after `t` (tokens wrap below [`EVENT_MARK`]).
#[inline]
pub(crate) fn next_token(t: u32) -> u32 {
    t.wrapping_add(1) & !EVENT_MARK
}

impl Batch {
    /// Add a notification of event `id` with its `token`; returns the index of its first
    /// word.
    #[inline]
    pub(crate) fn push_event(&mut self, id: EventId, token: u32) -> u32 {
        let at = self.words.len() as u32;
        self.words.push(EVENT_MARK | id);
        self.words.push(token);
        self.has_events = true;
        at
    }

    /// Remove the event notification whose first word is at `at` by moving the last entry
    /// into its place; returns the event whose notification moved there and its new index
    /// (`None` if none moved).
    pub(crate) fn swap_remove_event(&mut self, at: u32) -> Option<(EventId, u32)> {
        let w = &mut self.words;
        while w.last() == Some(&FILL) {
            w.pop();
        }
        let (i, n) = (at as usize, w.len());
        debug_assert!(i + 2 <= n && w[i] & EVENT_MARK != 0);
        if i + 2 == n {
            w.truncate(i);
            return None;
        }
        if w[n - 2] & EVENT_MARK != 0 {
            let (a, b) = (w[n - 2], w[n - 1]);
            w[i] = a;
            w[i + 1] = b;
            w.truncate(n - 2);
            Some((a & !EVENT_MARK, at))
        } else {
            w[i] = w[n - 1];
            w[i + 1] = FILL;
            w.truncate(n - 1);
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Entries of a batch read from its end, as the delta notification phase reads them.
    fn backwards(b: &Batch) -> Vec<(bool, u32)> {
        let w = &b.words;
        let mut out = Vec::new();
        let mut i = w.len();
        while i > 0 {
            i -= 1;
            if i > 0 && w[i - 1] & EVENT_MARK != 0 {
                i -= 1;
                out.push((true, w[i] & !EVENT_MARK));
            } else if w[i] != FILL {
                out.push((false, w[i]));
            }
        }
        out
    }

    #[test]
    fn swap_removal_moves_the_last_entry_into_the_cancelled_place() {
        let mut b = Batch::default();
        b.words.push(7);
        let e1 = b.push_event(1, EVENT_MARK - 2);
        let e2 = b.push_event(2, 5);
        b.words.push(9);
        // [7, e1, e2, 9]: cancelling e1 puts process 9 in its place.
        assert_eq!(b.swap_remove_event(e1), None);
        assert_eq!(backwards(&b), [(true, 2), (false, 9), (false, 7)]);
        // [7, 9, e2]: cancelling the last entry just drops it.
        assert_eq!(b.swap_remove_event(e2), None);
        assert_eq!(backwards(&b), [(false, 9), (false, 7)]);
        // Trailing fill words are dropped before the last entry is taken.
        let e3 = b.push_event(3, 0);
        b.push_event(4, 1);
        assert_eq!(b.swap_remove_event(e3), Some((4, e3)));
        assert_eq!(backwards(&b), [(true, 4), (false, 9), (false, 7)]);
        let mut c = Batch::default();
        let f1 = c.push_event(1, 0);
        c.words.push(3);
        let f2 = c.push_event(2, 0);
        c.words.push(4);
        // [f1, 3, f2, 4] -> [4 FILL, 3, f2] -> [4 FILL, 3].
        assert_eq!(c.swap_remove_event(f1), None);
        assert_eq!(c.swap_remove_event(f2), None);
        assert_eq!(backwards(&c), [(false, 3), (false, 4)]);
        // [g1, g2, 5] -> [g1, 5 FILL] -> (the fill dropped) [5 FILL].
        let mut d = Batch::default();
        let g1 = d.push_event(1, 0);
        let g2 = d.push_event(2, 0);
        d.words.push(5);
        assert_eq!(d.swap_remove_event(g2), None);
        assert_eq!(d.swap_remove_event(g1), None);
        assert_eq!(d.words, [5, FILL]);
        assert_eq!(backwards(&d), [(false, 5)]);
        assert_eq!(next_token(EVENT_MARK - 1), 0);
    }
}
