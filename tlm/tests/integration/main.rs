//! Integration tests of the tlm kernel, one module per behaviour.

mod channels;
mod events;
mod fst;
mod methods;
mod ordering;
mod run_control;
mod signal_vec;
mod timed_queue;
mod trace;
mod transport;

use std::cell::RefCell;
use std::rc::Rc;

/// A shared log of lines that processes append to.
#[derive(Clone, Default)]
pub struct Log(Rc<RefCell<Vec<String>>>);

impl Log {
    pub fn push(&self, s: impl Into<String>) {
        self.0.borrow_mut().push(s.into());
    }
    pub fn lines(&self) -> Vec<String> {
        self.0.borrow().clone()
    }
}
