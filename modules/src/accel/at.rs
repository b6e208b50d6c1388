//! The `At` fidelity: every module a process on the kernel, connected by FIFOs; every stage
//! transfer and unit operation a timed transaction (contention on shared units and
//! back-pressure through full FIFOs emerge from the run).
//!
//! The link is two TLM target sockets, `top.link.down` and `top.link.up`, bound to the
//! host's (`top.host.link`) and the accelerator's (`top.accel.link`) initiator sockets: a
//! sender's `b_transport` serialises the message (one at a time per direction, at the link's
//! bandwidth) and annotates its delivery time; the receiver takes the message from its FIFO
//! (`top.accel.rx`, `top.accel.loader.rx`, `top.host.rx`) and waits until then.
//!
//! Each hardware module is a type whose fields are its ports (the FIFOs, sockets and register
//! files it reads and writes) with a `spawn` method for its processes; [`netlist::build`]
//! creates the channels and binds them, as an SC_MODULE hierarchy reads. Processes
//! (hierarchical names): `top.accel.loader` (`ShapeLoader`),
//! `top.accel` (`IntersectionAccelerator`: per ray, iterates the `ObjectCache` and feeds the
//! pipeline, one test per cycle, pushing each test's id into `top.accel.idfifo`),
//! `top.accel.pipe.s1` (stage 1, common to both paths: computes the datapath result once and
//! carries it), `top.accel.pipe[.<lane>].s2` .. `s5` (one lane for both paths, or one per
//! path; a test leaves from s5 or from the stage that decided its miss, into the completion
//! registers, notifying `top.accel.pipe.done`), `top.accel.collect` (takes the IdFifo's head
//! when its test is complete, keeps the least depth, answers after the ray's last object).

pub(crate) mod arbiter;
pub(crate) mod camera;
pub(crate) mod collector;
pub(crate) mod env;
pub(crate) mod host;
pub(crate) mod issue;
pub(crate) mod link_end;
pub(crate) mod netlist;
pub(crate) mod registers;
pub(crate) mod shape_loader;
pub(crate) mod stage;
pub(crate) mod tokens;
