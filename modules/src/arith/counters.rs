//! The datapath's sticky exception flags, counted ([`Counters`]).

use std::fmt;
use std::ops::{Add, AddAssign};

use serde::Serialize;

/// Sticky exception counters (the datapath's status flags, counted). Add them up across tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
pub struct Counters {
    /// Results out of the format's range (fixed: saturated; float: ±inf).
    pub overflows: u64,
    /// Divisions of a non-zero value by zero.
    pub div_by_zero: u64,
    /// Invalid operations: NaN input, `0/0`, square root of a negative.
    pub invalid: u64,
}

impl Counters {
    /// Whether any exception was counted.
    pub fn any(&self) -> bool {
        self.overflows + self.div_by_zero + self.invalid > 0
    }
}

impl fmt::Display for Counters {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "overflows={} div_by_zero={} invalid={}",
            self.overflows, self.div_by_zero, self.invalid
        )
    }
}

impl Add for Counters {
    type Output = Counters;
    fn add(self, o: Counters) -> Counters {
        Counters {
            overflows: self.overflows + o.overflows,
            div_by_zero: self.div_by_zero + o.div_by_zero,
            invalid: self.invalid + o.invalid,
        }
    }
}

impl AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        *self = *self + o;
    }
}

impl std::iter::Sum for Counters {
    fn sum<I: Iterator<Item = Counters>>(iter: I) -> Counters {
        iter.fold(Counters::default(), Add::add)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_and_sum() {
        let c = Counters {
            overflows: 1,
            div_by_zero: 2,
            invalid: 3,
        };
        assert_eq!(c.to_string(), "overflows=1 div_by_zero=2 invalid=3");
        assert_eq!([c, c].into_iter().sum::<Counters>().invalid, 6);
    }
}
