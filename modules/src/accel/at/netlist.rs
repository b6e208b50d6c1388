//! The `At` top level as a netlist: creates the channels (FIFOs, the IdFifo, the register
//! files, the link's sockets), instantiates each module with the channels bound to its ports
//! and spawns its processes, in the order that fixes the kernel's evaluation order (and so
//! the traces): per lane stages 2-5, then the ShapeLoader, the issue logic, stage 1 and the
//! collector.

use std::rc::Rc;

use tlm::{Event, Fifo, SimHandle};

use crate::accel::cache::{IdFifo, ObjectCache};
use crate::accel::link::Link;
use crate::accel::messages::{RayIn, Resp, Timed};
use crate::accel::microarch::{Micro, PATHS};
use crate::accel::mutant::Mutant;
use crate::accel::pipe::{Units, HOST_RX_DEPTH, PIPE_IN_DEPTH, RX_DEPTH};
use crate::datapath::Datapath;
use crate::geom::Shape;

use super::arbiter::Arbiter;
use super::camera::{CameraMsg, CameraUnit};
use super::collector::Collector;
use super::env::Env;
use super::host::Host;
use super::issue::Issue;
use super::link_end::LinkEnd;
use super::registers::{AccelProbes, RayRegisters, TestRegisters};
use super::shape_loader::ShapeLoader;
use super::stage::{Stage, Stage1};
use super::tokens::{TestIn, Tok};

/// What the elaboration keeps of a built netlist.
pub(crate) struct AtTop {
    pub env: Rc<Env>,
    pub cache: Rc<ObjectCache>,
    pub units: Rc<Units>,
    pub link: Link,
    /// The host's ports (it spawns batches and scene loads on them).
    pub host: Host,
    /// The camera unit's units (ray generation on the accelerator).
    pub camera_units: Option<Rc<Units>>,
    /// FIFOs (name, depth) and processes, in creation order.
    pub fifos: Vec<(String, usize)>,
    pub processes: Vec<String>,
}

/// Elaboration parameters of the netlist.
pub(crate) struct NetlistParams {
    pub period_ps: u64,
    pub dp: Datapath,
    pub micro: Micro,
    pub cache_capacity: usize,
    pub id_fifo_capacity: usize,
    pub link: Link,
    /// Fault injection: (unit, operations it completes before it hangs).
    pub stuck: Option<(u8, u64)>,
    /// Fault injection: the FIFO whose reader never reads it.
    pub stalled_fifo: Option<String>,
    /// Fault injection: a deliberate bug in stage 1 or the collector (`micro` and
    /// `id_fifo_capacity` carry the mutated timing and depth already).
    pub mutant: Option<Mutant>,
}

/// Create the channels, bind the modules and spawn their processes.
pub(crate) fn build(h: &SimHandle, p: NetlistParams) -> AtTop {
    let NetlistParams {
        period_ps,
        dp,
        micro,
        cache_capacity,
        id_fifo_capacity,
        link,
        stuck,
        stalled_fifo,
        mutant,
    } = p;
    let micro = Rc::new(micro);
    let camera_micro = micro.camera.clone();
    let unit_names: Vec<String> = micro.units.iter().map(|u| u.name.clone()).collect();
    let units = Rc::new(Units::new(&unit_names, Some(h), stuck));
    let hung = unit_names
        .iter()
        .map(|n| Event::new(h, &format!("{n}.done")))
        .collect();
    let (host_link, accel_link) = link.sockets(h);
    let cache = Rc::new(ObjectCache::new(cache_capacity, Some(h)));
    let stall = Event::new(h, "top.fault.stall");
    let env = Rc::new(Env::new(h, period_ps, stalled_fifo, stall, hung, mutant));
    let tests = Rc::new(TestRegisters::new(h, id_fifo_capacity));
    let probes = AccelProbes::new(h);
    let rays = Rc::new(RayRegisters::default());
    let accel_end = LinkEnd { socket: accel_link };
    let result_bits = link.sizes.result_bits;

    let mut fifos: Vec<(String, usize)> = Vec::new();
    let mut processes: Vec<String> = Vec::new();
    let mut fifo = |name: &str, cap: usize| {
        fifos.push((name.to_string(), cap));
        (name.to_string(), cap)
    };

    // Receive FIFOs of the link's two ports (the Sce-Mi input pipes) and the host's.
    let (n, c) = fifo("top.accel.rx", RX_DEPTH);
    let rays_rx: Fifo<Timed<(u64, RayIn)>> = Fifo::new(h, &n, c);
    let (n, c) = fifo("top.accel.loader.rx", RX_DEPTH);
    let shapes_rx: Fifo<Timed<(u32, Shape)>> = Fifo::new(h, &n, c);
    let (n, c) = fifo("top.host.rx", HOST_RX_DEPTH);
    let host_rx: Fifo<Timed<Resp>> = Fifo::new(h, &n, c);
    let (n, c) = fifo(IDFIFO, id_fifo_capacity);
    let idfifo = Rc::new(IdFifo::new(h, &n, c));
    let (n, c) = fifo("top.accel.pipe.in", PIPE_IN_DEPTH);
    let pipe_in: Fifo<TestIn> = Fifo::new(h, &n, c);

    // Lanes: one for both paths, or one per path in use; lane_of[path] = index into lanes.
    let lanes = micro.lanes();
    let mut lane_of = [0usize; PATHS];
    for (li, (paths, _)) in lanes.iter().enumerate() {
        for &p in paths {
            lane_of[p] = li;
        }
    }
    // Per lane: FIFOs into s2..s5, then the stages; a test leaves from s5, or from the stage
    // that decided it misses (the seed's figure 10: the paths branch on hit or miss), into
    // the completion registers.
    let arbiter = Rc::new(Arbiter::new(units.clone(), micro.clone()));
    let mut lane_inputs: Vec<Fifo<Tok>> = Vec::new();
    for (lane, (paths, lname)) in lanes.iter().enumerate() {
        let mut stage_fifos: Vec<Fifo<Tok>> = Vec::new();
        for s in 1..5 {
            let (n, c) = fifo(
                &format!("{lname}.s{}.in", s + 1),
                micro.stage_fifo_depth(paths, s - 1),
            );
            stage_fifos.push(Fifo::new(h, &n, c));
        }
        lane_inputs.push(stage_fifos[0].clone());
        for s in 1..5 {
            let name = format!("{lname}.s{}", s + 1);
            processes.push(name.clone());
            Stage {
                s,
                input: stage_fifos[s - 1].clone(),
                output: stage_fifos.get(s).cloned(),
                tests: tests.clone(),
                units: units.clone(),
                arbiter: arbiter.clone(),
                lane,
                micro: micro.clone(),
            }
            .spawn(&env, &name);
        }
    }

    processes.push("top.accel.loader".into());
    ShapeLoader {
        rx: shapes_rx.clone(),
        cache: cache.clone(),
        dp,
    }
    .spawn(&env, "top.accel.loader");
    processes.push("top.accel".into());
    Issue {
        rx: rays_rx.clone(),
        idfifo: idfifo.clone(),
        pipe_in: pipe_in.clone(),
        cache: cache.clone(),
        rays: rays.clone(),
        link: accel_end.clone(),
        answer: host_rx.clone(),
        result_bits,
        dp,
        probes: probes.clone(),
    }
    .spawn(&env, "top.accel");
    processes.push("top.accel.pipe.s1".into());
    Stage1 {
        input: pipe_in,
        lanes: lane_inputs,
        lane_of,
        rays,
        cache: cache.clone(),
        tests: tests.clone(),
        units: units.clone(),
        arbiter,
        micro,
        dp,
    }
    .spawn(&env, "top.accel.pipe.s1");
    processes.push("top.accel.collect".into());
    Collector {
        idfifo,
        tests,
        units: units.clone(),
        link: accel_end,
        answer: host_rx.clone(),
        result_bits,
        probes,
    }
    .spawn(&env, "top.accel.collect", IDFIFO);

    // The camera unit (ray generation on the accelerator), after every other process.
    let (camera_tx, camera_units) = match camera_micro {
        Some(cm) => {
            let (n, c) = fifo("top.accel.camera.rx", RX_DEPTH);
            let camera_rx: Fifo<Timed<CameraMsg>> = Fifo::new(h, &n, c);
            let names: Vec<String> = cm.units.iter().map(|u| u.name.clone()).collect();
            let cunits = Rc::new(Units::new(&names, None, None));
            processes.push("top.accel.camera".into());
            CameraUnit {
                rx: camera_rx.clone(),
                out: rays_rx.clone(),
                units: cunits.clone(),
                micro: cm,
                dp,
            }
            .spawn(&env, "top.accel.camera");
            (Some(camera_rx), Some(cunits))
        }
        None => (None, None),
    };

    let host = Host {
        link: LinkEnd { socket: host_link },
        rays_tx: rays_rx,
        shapes_tx: shapes_rx,
        camera_tx,
        rx: host_rx,
        sizes: link.sizes,
    };
    AtTop {
        env,
        cache,
        units,
        link,
        host,
        camera_units,
        fifos,
        processes,
    }
}

/// The IdFifo's name.
const IDFIFO: &str = "top.accel.idfifo";
