//! `ShapeLoader` (`top.accel.loader`): takes shape messages from the link and converts each
//! to the datapath format, one cycle per shape, into the next ObjectCache slot.

use std::rc::Rc;

use tlm::Fifo;

use crate::accel::cache::ObjectCache;
use crate::accel::messages::Timed;
use crate::arith::counters::Counters;
use crate::datapath::Datapath;
use crate::geom::Shape;

use super::env::Env;

/// The ShapeLoader's ports.
pub(crate) struct ShapeLoader {
    /// Shape messages from the link (`top.accel.loader.rx`).
    pub rx: Fifo<Timed<(u32, Shape)>>,
    /// The cache it fills.
    pub cache: Rc<ObjectCache>,
    /// The conversion's format.
    pub dp: Datapath,
}

impl ShapeLoader {
    /// Spawn its process, `name`.
    pub fn spawn(self, env: &Rc<Env>, name: &str) {
        let env = env.clone();
        env.h.clone().spawn_daemon(name, async move {
            env.stall_if(&self.rx.name()).await;
            loop {
                let m = self.rx.read().await;
                let a = env.cycle_at_or_after(m.at);
                env.until(a + 1).await;
                let mut c = Counters::default();
                let s = self.dp.load_shape(&m.msg.1, &mut c);
                env.counts.add(c);
                if self.cache.load(m.msg.0, s).is_err() {
                    env.counts.load_errors.set(env.counts.load_errors.get() + 1);
                }
            }
        });
    }
}
