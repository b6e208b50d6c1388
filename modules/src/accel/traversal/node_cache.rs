//! The node cache: set-associative, LRU, in BRAM, with lines that remember when their data
//! arrives (a second miss on a line already requested waits for the first request's data
//! instead of asking memory again).

/// One line's tag and state.
#[derive(Clone, Copy, Debug)]
struct Way {
    line: u64,
    /// When its data is (or will be) in the cache, picoseconds.
    ready_ps: u64,
    /// Last use, for LRU.
    used: u64,
}

/// What a lookup found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Lookup {
    /// The line is present (its data ready at this time, picoseconds; in the past for a
    /// plain hit).
    Hit { ready_ps: u64 },
    /// Not present: a way was allocated (evicting `evicted`, the set's least recently used
    /// line, when the set was full); the caller fetches the line and calls
    /// [`NodeCache::filled`].
    Miss { evicted: Option<u64> },
}

/// The node cache's state and counts.
#[derive(Clone, Debug)]
pub(crate) struct NodeCache {
    sets: Vec<Vec<Way>>,
    ways: usize,
    clock: u64,
    pub hits: u64,
    pub misses: u64,
}

impl NodeCache {
    /// `bytes` of `line_bytes` lines in sets of `ways`.
    pub fn new(bytes: usize, line_bytes: usize, ways: usize) -> NodeCache {
        let sets = (bytes / line_bytes / ways).max(1);
        NodeCache {
            sets: vec![Vec::with_capacity(ways); sets],
            ways,
            clock: 0,
            hits: 0,
            misses: 0,
        }
    }

    /// Looks `line` up; a miss allocates it (evicting the set's least recently used way).
    pub fn lookup(&mut self, line: u64) -> Lookup {
        self.clock += 1;
        let n = self.sets.len() as u64;
        let set = &mut self.sets[(line % n) as usize];
        if let Some(w) = set.iter_mut().find(|w| w.line == line) {
            w.used = self.clock;
            self.hits += 1;
            return Lookup::Hit {
                ready_ps: w.ready_ps,
            };
        }
        self.misses += 1;
        let way = Way {
            line,
            ready_ps: u64::MAX,
            used: self.clock,
        };
        let mut evicted = None;
        if set.len() < self.ways {
            set.push(way);
        } else if let Some(lru) = set.iter_mut().min_by_key(|w| w.used) {
            evicted = Some(lru.line);
            *lru = way;
        }
        Lookup::Miss { evicted }
    }

    /// The fetched data of `line` arrives at `ready_ps`.
    pub fn filled(&mut self, line: u64, ready_ps: u64) {
        let n = self.sets.len() as u64;
        if let Some(w) = self.sets[(line % n) as usize]
            .iter_mut()
            .find(|w| w.line == line)
        {
            w.ready_ps = ready_ps;
        }
    }

    /// Hits over lookups (`None` before the first).
    pub fn hit_rate(&self) -> Option<f64> {
        let n = self.hits + self.misses;
        (n > 0).then(|| self.hits as f64 / n as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lru_evicts_the_least_recently_used_way() {
        // One set of two ways.
        let mut c = NodeCache::new(128, 64, 2);
        let miss = Lookup::Miss { evicted: None };
        assert_eq!(c.lookup(1), miss);
        c.filled(1, 10);
        assert_eq!(c.lookup(2), miss);
        c.filled(2, 20);
        assert_eq!(c.lookup(1), Lookup::Hit { ready_ps: 10 });
        // Evicts 2, the least recent.
        assert_eq!(c.lookup(3), Lookup::Miss { evicted: Some(2) });
        c.filled(3, 30);
        assert_eq!(c.lookup(1), Lookup::Hit { ready_ps: 10 });
        assert_eq!(c.lookup(2), Lookup::Miss { evicted: Some(3) });
        assert_eq!((c.hits, c.misses), (2, 4));
        assert_eq!(c.hit_rate(), Some(1.0 / 3.0));
    }

    #[test]
    fn a_pending_line_reports_when_it_arrives() {
        let mut c = NodeCache::new(4096, 64, 4);
        assert_eq!(c.lookup(7), Lookup::Miss { evicted: None });
        assert_eq!(c.lookup(7), Lookup::Hit { ready_ps: u64::MAX });
        c.filled(7, 500);
        assert_eq!(c.lookup(7), Lookup::Hit { ready_ps: 500 });
        // Lines map to sets by their low bits: 16 sets, 7 and 23 share one.
        assert_eq!(c.lookup(23), Lookup::Miss { evicted: None });
        assert_eq!(c.lookup(7), Lookup::Hit { ready_ps: 500 });
    }
}
