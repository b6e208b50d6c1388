//! Deliberate bugs in the shared arithmetic (mutation testing): a mutation switched on for the
//! calling thread changes one operation of every [`Scalar`](crate::scalar::Scalar) format the
//! datapath uses on that thread, in the timed models and in the untimed golden model alike,
//! as a bug in a shared arithmetic library would. A scoreboard comparing the two cannot see
//! it; a reference that does its own arithmetic can. [`with_mutation`] scopes it.
//!
//! ```
//! use modules::arith::mutation::{with_mutation, ArithMutation};
//! use modules::datapath::Counters;
//! use modules::scalar::Scalar;
//! let two: f32 = 2.0;
//! let root = |c: &mut Counters| Scalar::sqrt(two, c);
//! let mut c = Counters::default();
//! let exact = root(&mut c);
//! let up = with_mutation(Some(ArithMutation::SqrtRoundsUp), || root(&mut c));
//! assert!(up > exact);
//! assert_eq!(root(&mut c), exact); // the mutation ended with the scope
//! ```

use std::cell::Cell;

/// A deliberate bug in the arithmetic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArithMutation {
    /// The square root rounds an inexact root up (one unit of the last place above the
    /// format's rule: the floor in fixed point, to nearest in floating point).
    SqrtRoundsUp,
}

thread_local! {
    static ACTIVE: Cell<Option<ArithMutation>> = const { Cell::new(None) };
}

/// Runs `f` with `mutation` in force on this thread (`None`: the arithmetic as designed);
/// the previous state is restored afterwards, also when `f` panics.
pub fn with_mutation<R>(mutation: Option<ArithMutation>, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<ArithMutation>);
    impl Drop for Restore {
        fn drop(&mut self) {
            ACTIVE.with(|a| a.set(self.0));
        }
    }
    let _restore = Restore(ACTIVE.with(|a| a.replace(mutation)));
    f()
}

/// The mutation in force on this thread.
#[inline]
pub fn active() -> Option<ArithMutation> {
    ACTIVE.with(Cell::get)
}
