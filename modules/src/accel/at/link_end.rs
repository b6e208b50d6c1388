//! A link end: an initiator socket (`top.host.link`, `top.accel.link`) bound to one
//! direction's target socket, through which a module sends its messages.

use tlm::tlm::InitiatorSocket;
use tlm::SimTime;

use crate::accel::link::transport;

use super::env::Env;

/// One end of the link, as the module that sends through it holds it.
#[derive(Clone)]
pub(crate) struct LinkEnd {
    /// The initiator socket.
    pub socket: InitiatorSocket<u32>,
}

impl LinkEnd {
    /// Send a message of `bits` now: its delivery time, or `None` if the transport failed.
    pub async fn send(&self, env: &Env, bits: u32) -> Option<SimTime> {
        transport(&env.h, &self.socket, bits, SimTime::ZERO).await
    }

    /// [`LinkEnd::send`] for the accelerator's answers: a failed transport is counted as a
    /// model error and the answer delivered now.
    pub async fn send_counted(&self, env: &Env, bits: u32) -> SimTime {
        match self.send(env, bits).await {
            Some(at) => at,
            None => {
                env.counts.mismatch();
                env.h.now()
            }
        }
    }
}
