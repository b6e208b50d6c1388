//! The trace recorder: structured records (time, delta, hierarchical name, kind, value) from
//! probes, FIFO occupancy and transaction slices, and its sinks.
//!
//! Recording is off by default and costs one branch per probe update when off. Switch it on
//! and off at run time with [`SimHandle::set_recording`], for example to trace only some rays.
//!
//! Sinks, all deterministic (same records, same bytes): [`Recorder::to_text`] (for insta
//! snapshots), [`Recorder::write_vcd`] (waveforms: GTKWave, Surfer), [`Recorder::write_gtkw`]
//! (a GTKWave save file grouping signals per module), [`Recorder::write_fst`] (the same
//! waveforms in GTKWave's compressed FST format), [`Recorder::write_perfetto`]
//! (transactions as slices in Perfetto, in simulated time) and [`Recorder::emit_tracing`] /
//! [`SimHandle::set_tracing_bridge`] (`tracing` events). [`VcdStream`], [`FstStream`] and
//! [`PerfettoStream`] write the same VCD, FST and Perfetto bytes as the records are made: given to
//! [`SimHandle::stream_records`] (as [`RecordSink`]s), they keep a trace of any length out of
//! memory.

use std::cell::{Cell, RefCell};
use std::fmt::Write as _;
use std::io;
use std::rc::Rc;

mod fst_sink;
mod gtkw;
mod names;
mod perfetto;
mod vcd_sink;

pub use fst_sink::{FstStream, FST_BLOCK_SIZE, FST_STRING_WIDTH};
pub use perfetto::{PerfettoLayout, PerfettoStream};
pub use vcd_sink::{VcdStart, VcdStream};

use crate::kernel::{Kernel, SimHandle};
use crate::time::SimTime;

/// The kind of a probe (fixes its VCD variable type).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Signed 64-bit integer.
    Int,
    /// 64-bit float.
    Real,
    /// Text.
    Str,
    /// One bit.
    Bool,
}

/// A recorded value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Signed integer.
    Int(i64),
    /// Float.
    Real(f64),
    /// Text.
    Str(String),
    /// Bit.
    Bool(bool),
}

impl Value {
    /// The kind of this value.
    pub fn kind(&self) -> Kind {
        match self {
            Value::Int(_) => Kind::Int,
            Value::Real(_) => Kind::Real,
            Value::Str(_) => Kind::Str,
            Value::Bool(_) => Kind::Bool,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Int(v) => write!(f, "{v}"),
            Value::Real(v) => write!(f, "{v:?}"),
            Value::Str(s) => write!(f, "{s:?}"),
            Value::Bool(b) => write!(f, "{}", u8::from(*b)),
        }
    }
}

/// A declared probe: a named value that changes over time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ProbeInfo {
    /// Hierarchical name (`top.accel.cache.index`).
    pub name: String,
    /// Its kind.
    pub kind: Kind,
}

/// What a record says.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordKind {
    /// Probe `probe` (index into [`Recorder::probes`]) took `value`.
    Value {
        /// Probe index.
        probe: u32,
        /// New value.
        value: Value,
    },
    /// An async slice (a transaction, a ray) began on track `track` (index into
    /// [`Recorder::tracks`]).
    SliceBegin {
        /// Track index.
        track: u32,
        /// Slice name.
        name: String,
        /// Slice id, unique among open slices of the track.
        id: u64,
    },
    /// The slice `id` of track `track` ended.
    SliceEnd {
        /// Track index.
        track: u32,
        /// Slice id.
        id: u64,
    },
}

/// One record: when (time, delta cycle) and what.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Simulated time.
    pub time: SimTime,
    /// Delta-cycle count ([`SimHandle::delta`]) at that moment.
    pub delta: u64,
    /// What happened.
    pub kind: RecordKind,
}

/// All records of a simulation, with the probe and track tables they refer to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recorder {
    /// Declared probes, in declaration order.
    pub probes: Vec<ProbeInfo>,
    /// Declared slice tracks (hierarchical names), in declaration order.
    pub tracks: Vec<String>,
    /// Records in the order they were made (time order, delta order within a time).
    pub records: Vec<Record>,
}

impl Kind {
    /// Lower-case name used in the text form (`int`, `real`, `str`, `bool`).
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Int => "int",
            Kind::Real => "real",
            Kind::Str => "str",
            Kind::Bool => "bool",
        }
    }
}

impl Recorder {
    /// The stable text form (what snapshot tests compare): one line per record,
    /// `<time> d<delta> <name> <kind> <value>`, with `<kind>` one of `int`, `real`, `str`,
    /// `bool` (value as [`Value`]'s `Display`), `begin` (`#<id> "<slice name>"`) or `end`
    /// (`#<id>`).
    ///
    /// ```
    /// use tlm::trace::{Kind, Value};
    /// use tlm::Simulation;
    /// let sim = Simulation::new();
    /// let h = sim.handle();
    /// let p = h.probe("top.cache.index", Kind::Int);
    /// p.set(Value::Int(1)); // recording is off: not recorded
    /// h.set_recording(true);
    /// p.set(Value::Int(2));
    /// h.track("top.cache").begin("ray 7", 7);
    /// assert_eq!(
    ///     h.recorder().to_text(),
    ///     "0 ps d0 top.cache.index int 2\n0 ps d0 top.cache begin #7 \"ray 7\"\n"
    /// );
    /// ```
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for r in &self.records {
            let name = self.source_name(r);
            let _ = write!(s, "{} d{} {name} ", r.time, r.delta);
            let _ = match &r.kind {
                RecordKind::Value { value, .. } => {
                    writeln!(s, "{} {value}", value.kind().as_str())
                }
                RecordKind::SliceBegin { name, id, .. } => writeln!(s, "begin #{id} {name:?}"),
                RecordKind::SliceEnd { id, .. } => writeln!(s, "end #{id}"),
            };
        }
        s
    }

    /// Replay the records as `tracing` events (target `tlm::trace`, level TRACE), with
    /// fields `time_ps`, `delta`, `name`, `kind` and `value`.
    pub fn emit_tracing(&self) {
        for r in &self.records {
            emit(self, r);
        }
    }

    /// The hierarchical name that a record refers to.
    pub fn source_name(&self, r: &Record) -> &str {
        match &r.kind {
            RecordKind::Value { probe, .. } => &self.probes[*probe as usize].name,
            RecordKind::SliceBegin { track, .. } | RecordKind::SliceEnd { track, .. } => {
                &self.tracks[*track as usize]
            }
        }
    }
}

fn emit(rec: &Recorder, r: &Record) {
    let name = rec.source_name(r);
    let (kind, value) = match &r.kind {
        RecordKind::Value { value, .. } => (value.kind().as_str(), value.to_string()),
        RecordKind::SliceBegin { name, id, .. } => ("begin", format!("#{id} {name:?}")),
        RecordKind::SliceEnd { id, .. } => ("end", format!("#{id}")),
    };
    tracing::event!(
        target: "tlm::trace",
        tracing::Level::TRACE,
        time_ps = r.time.as_ps(),
        delta = r.delta,
        name,
        kind,
        value = value.as_str()
    );
}

/// Where records go as they are made, instead of the recorder's memory (see
/// [`SimHandle::stream_records`]): a VCD, FST or Perfetto file written as the simulation runs.
pub trait RecordSink {
    /// Takes one record (in time order).
    fn record(&mut self, r: &Record) -> io::Result<()>;
    /// Takes the end of the run: writes what is still pending and flushes.
    fn finish(self: Box<Self>) -> io::Result<()>;
}

impl<W: io::Write> RecordSink for VcdStream<W> {
    fn record(&mut self, r: &Record) -> io::Result<()> {
        VcdStream::record(self, r)
    }
    fn finish(self: Box<Self>) -> io::Result<()> {
        VcdStream::finish(*self)
    }
}

#[derive(Default)]
pub(crate) struct TraceState {
    on: Cell<bool>,
    /// Some FIFO has data events (they share the FIFOs' recording hook).
    fifo_events: Cell<bool>,
    /// Recording is on, some FIFO has data events or delta cycles run in
    /// [`DeltaOrder::Reference`](crate::DeltaOrder::Reference): FIFO operations take their
    /// hook.
    fifo_hook: Cell<bool>,
    /// Delta cycles run in `DeltaOrder::Reference` (for `fifo_hook`).
    reference: Cell<bool>,
    bridge: Cell<bool>,
    rec: RefCell<Recorder>,
    sinks: RefCell<Vec<Box<dyn RecordSink>>>,
    sink_error: RefCell<Option<io::Error>>,
}

impl TraceState {
    #[inline]
    pub(crate) fn is_on(&self) -> bool {
        self.on.get()
    }
    /// Whether FIFO operations call their (cold) hook: recording, data events.
    #[inline]
    pub(crate) fn fifo_hook(&self) -> bool {
        self.fifo_hook.get()
    }
    /// Delta cycles run in `DeltaOrder::Reference`: FIFO operations take the hook.
    pub(crate) fn set_reference(&self) {
        self.reference.set(true);
        self.fifo_hook.set(true);
    }
    /// A FIFO has data events: its operations take the hook from now on.
    pub(crate) fn enable_fifo_events(&self) {
        self.fifo_events.set(true);
        self.fifo_hook.set(true);
    }
    pub(crate) fn clear(&self) {
        self.rec.borrow_mut().records.clear();
    }
    fn push(&self, k: &Kernel, kind: RecordKind) {
        let record = Record {
            time: k.now(),
            delta: k.delta(),
            kind,
        };
        let mut sinks = self.sinks.borrow_mut();
        if !sinks.is_empty() {
            if self.bridge.get() {
                emit(&self.rec.borrow(), &record);
            }
            for sink in sinks.iter_mut() {
                if let Err(e) = sink.record(&record) {
                    // The first failure stops the streams; finish_streams reports it.
                    self.sink_error.borrow_mut().get_or_insert(e);
                }
            }
            if self.sink_error.borrow().is_some() {
                sinks.clear();
            }
            return;
        }
        let mut rec = self.rec.borrow_mut();
        rec.records.push(record);
        if self.bridge.get() {
            let r = rec.records.last().expect("just pushed");
            emit(&rec, r);
        }
    }
}

/// A probe: records its value when recording is on. Clones refer to the same probe.
#[derive(Clone)]
pub struct Probe {
    k: Rc<Kernel>,
    id: u32,
}

impl Probe {
    /// Record `value` now (if recording is on).
    #[inline]
    pub fn set(&self, value: Value) {
        if self.k.trace.is_on() {
            self.k.trace.push(
                &self.k,
                RecordKind::Value {
                    probe: self.id,
                    value,
                },
            );
        }
    }
    /// Whether recording is on (to skip computing a value that would not be recorded).
    #[inline]
    pub fn is_recording(&self) -> bool {
        self.k.trace.is_on()
    }
}

/// A track of async slices (one per module in the accelerator's Perfetto view).
#[derive(Clone)]
pub struct Track {
    k: Rc<Kernel>,
    id: u32,
}

impl Track {
    /// Begin slice `id` named `name` now (if recording is on).
    #[inline]
    pub fn begin(&self, name: &str, id: u64) {
        if self.k.trace.is_on() {
            self.k.trace.push(
                &self.k,
                RecordKind::SliceBegin {
                    track: self.id,
                    name: name.to_string(),
                    id,
                },
            );
        }
    }
    /// End slice `id` now (if recording is on).
    #[inline]
    pub fn end(&self, id: u64) {
        if self.k.trace.is_on() {
            self.k
                .trace
                .push(&self.k, RecordKind::SliceEnd { track: self.id, id });
        }
    }
}

impl SimHandle {
    /// Declare a probe with a hierarchical name.
    pub fn probe(&self, name: &str, kind: Kind) -> Probe {
        let mut rec = self.k.trace.rec.borrow_mut();
        let id = rec.probes.len() as u32;
        rec.probes.push(ProbeInfo {
            name: name.to_string(),
            kind,
        });
        Probe {
            k: self.k.clone(),
            id,
        }
    }
    /// Declare a slice track with a hierarchical name.
    pub fn track(&self, name: &str) -> Track {
        let mut rec = self.k.trace.rec.borrow_mut();
        let id = rec.tracks.len() as u32;
        rec.tracks.push(name.to_string());
        Track {
            k: self.k.clone(),
            id,
        }
    }
    /// Switch recording on or off (takes effect immediately).
    pub fn set_recording(&self, on: bool) {
        self.k.trace.on.set(on);
        self.k
            .trace
            .fifo_hook
            .set(on || self.k.trace.fifo_events.get() || self.k.trace.reference.get());
    }
    /// Also emit each record as a `tracing` event when it is made (see
    /// [`Recorder::emit_tracing`]); only records made while recording is on are emitted.
    pub fn set_tracing_bridge(&self, on: bool) {
        self.k.trace.bridge.set(on);
    }
    /// Whether recording is on.
    pub fn is_recording(&self) -> bool {
        self.k.trace.is_on()
    }
    /// A copy of everything recorded so far.
    pub fn recorder(&self) -> Recorder {
        self.k.trace.rec.borrow().clone()
    }
    /// The probe and track tables (no records): what a [`RecordSink`] names its variables by.
    pub fn trace_tables(&self) -> Recorder {
        let rec = self.k.trace.rec.borrow();
        Recorder {
            probes: rec.probes.clone(),
            tracks: rec.tracks.clone(),
            records: Vec::new(),
        }
    }
    /// Send every record made from now on (while recording is on) to `sink` as it is made,
    /// instead of keeping it: [`recorder`](Self::recorder) and
    /// [`take_recorder`](Self::take_recorder) then see none. Several sinks each get every
    /// record. End with [`finish_streams`](Self::finish_streams).
    ///
    /// ```
    /// use tlm::trace::{Kind, Value, VcdStart, VcdStream};
    /// use tlm::Simulation;
    /// let sim = Simulation::new();
    /// let h = sim.handle();
    /// let p = h.probe("top.cache.index", Kind::Int);
    /// let file = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    /// struct Shared(std::rc::Rc<std::cell::RefCell<Vec<u8>>>);
    /// impl std::io::Write for Shared {
    ///     fn write(&mut self, b: &[u8]) -> std::io::Result<usize> { self.0.borrow_mut().write(b) }
    ///     fn flush(&mut self) -> std::io::Result<()> { Ok(()) }
    /// }
    /// let vcd = VcdStream::new(&h.trace_tables(), Shared(file.clone()), VcdStart::Unknown).unwrap();
    /// h.stream_records(Box::new(vcd));
    /// h.set_recording(true);
    /// p.set(Value::Int(2));
    /// h.finish_streams().unwrap();
    /// assert!(h.recorder().records.is_empty());
    /// // The same bytes as the VCD of the records kept in memory.
    /// let sim2 = Simulation::new();
    /// let h2 = sim2.handle();
    /// let p2 = h2.probe("top.cache.index", Kind::Int);
    /// h2.set_recording(true);
    /// p2.set(Value::Int(2));
    /// assert_eq!(String::from_utf8(file.borrow().clone()).unwrap(), h2.recorder().to_vcd());
    /// ```
    pub fn stream_records(&self, sink: Box<dyn RecordSink>) {
        self.k.trace.sinks.borrow_mut().push(sink);
    }
    /// Finish and remove the sinks of [`stream_records`](Self::stream_records) (records are
    /// kept in memory again); the first error a sink met, if any.
    pub fn finish_streams(&self) -> io::Result<()> {
        let sinks = std::mem::take(&mut *self.k.trace.sinks.borrow_mut());
        let mut first = self.k.trace.sink_error.borrow_mut().take();
        for sink in sinks {
            if let Err(e) = sink.finish() {
                first.get_or_insert(e);
            }
        }
        first.map_or(Ok(()), Err)
    }
    /// Take the records made so far (the probe and track tables stay).
    pub fn take_recorder(&self) -> Recorder {
        let mut rec = self.k.trace.rec.borrow_mut();
        Recorder {
            probes: rec.probes.clone(),
            tracks: rec.tracks.clone(),
            records: std::mem::take(&mut rec.records),
        }
    }
}
