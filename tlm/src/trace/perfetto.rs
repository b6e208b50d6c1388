//! Perfetto / Chrome trace-event JSON in simulated time.

use std::collections::BTreeMap;
use std::io::{self, Read, Seek, SeekFrom, Write};

use serde_json::{json, Value as Json};

use super::{Kind, ProbeInfo, Record, RecordKind, Recorder, Value};

/// Microseconds (the trace-event unit) from picoseconds.
fn us(ps: u64) -> f64 {
    ps as f64 / 1.0e6
}

/// The module a probe belongs to: its name without the last segment.
fn module_of(name: &str) -> &str {
    name.rsplit_once('.').map_or(name, |(m, _)| m)
}

/// A stage's `<module>.state` (text) or a unit's `<module>.busy` (bit).
fn is_state_probe(name: &str, kind: Kind) -> bool {
    matches!(
        (name.rsplit('.').next(), kind),
        (Some("state"), Kind::Str) | (Some("busy"), Kind::Bool)
    )
}

/// How [`Recorder::perfetto_json`] lays a trace out. [`Default`] is the layout of
/// [`Recorder::write_perfetto`].
pub struct PerfettoLayout<'a> {
    /// The one process's name.
    pub process_name: String,
    /// `None`: each slice track is a group of thread rows of complete slices (a slice goes on
    /// the first row free when it begins, so overlapping slices never mis-nest).
    /// `Some(category)`: slices are async events (`b`/`e`, a unique id each, the track's
    /// `id` in `args`) of the category `category(track name)`.
    pub async_category: Option<&'a dyn Fn(&str) -> &str>,
    /// Show the state probes (`<module>.state` text: slices named by the state, none while
    /// `idle` or `-`; `<module>.busy` bit: `busy` slices) as slices on one thread per
    /// module, modules with a `.state` first (outer before inner), then those with a `.busy`,
    /// by name within each; they are then not counters or instants.
    pub module_states: bool,
    /// Text probes (other than module states) as instant events (`true`) or left out.
    pub text_instants: bool,
    /// The counter name and argument key of an integer, real or bit probe, by probe name.
    pub counter: &'a dyn Fn(&str) -> (&str, &'static str),
}

impl Default for PerfettoLayout<'_> {
    fn default() -> Self {
        PerfettoLayout {
            process_name: "tlm simulation".to_string(),
            async_category: None,
            module_states: false,
            text_instants: true,
            counter: &|name| (name, "value"),
        }
    }
}

impl Recorder {
    /// Write Chrome trace-event JSON (opens in Perfetto and `chrome://tracing`) whose
    /// timestamps are simulated time, in the [`PerfettoLayout::default`] layout.
    ///
    /// Each slice track is shown as a group of rows named after the track: a slice goes on
    /// the first row of its track that is free when it begins, so overlapping slices (rays
    /// in flight) never mis-nest. Slices still open at the end are closed at the last record
    /// time with `"unfinished": true`. Int, Real and Bool probes become counters; Str probes
    /// become instant events.
    pub fn write_perfetto<W: Write>(&self, w: W) -> io::Result<()> {
        self.write_perfetto_with(w, &PerfettoLayout::default())
    }

    /// [`write_perfetto`](Self::write_perfetto) in the layout `layout`: the JSON of
    /// [`perfetto_json`](Self::perfetto_json), pretty-printed, and a newline.
    pub fn write_perfetto_with<W: Write>(
        &self,
        mut w: W,
        layout: &PerfettoLayout<'_>,
    ) -> io::Result<()> {
        serde_json::to_writer_pretty(&mut w, &self.perfetto_json(layout))?;
        writeln!(w)
    }

    /// [`write_perfetto`](Self::write_perfetto) into a string.
    pub fn to_perfetto(&self) -> String {
        let mut buf = Vec::new();
        self.write_perfetto(&mut buf)
            .expect("writing to a Vec<u8> cannot fail");
        String::from_utf8(buf).expect("serde_json emits UTF-8")
    }

    /// The trace-event document (`displayTimeUnit` ns, `traceEvents`) in the layout
    /// `layout`. Events: the process name, the module threads' names, the records' events
    /// (async slices, counters, instants) in record order, async slices still open at the
    /// end (closed at the last record time with `"unfinished": true`), the slice rows'
    /// names, then the complete slices.
    pub fn perfetto_json(&self, layout: &PerfettoLayout<'_>) -> Json {
        let mut events: Vec<Json> = Vec::new();
        let mut slices: Vec<Json> = Vec::new();
        let mut out = |part: Part, e: Json| -> io::Result<()> {
            match part {
                Part::Event => events.push(e),
                Part::Slice => slices.push(e),
            }
            Ok(())
        };
        let mut run = || -> io::Result<()> {
            let mut m = PerfettoMachine::new(self, layout, &mut out)?;
            for r in &self.records {
                m.record(r, layout, &mut out)?;
            }
            m.finish(layout, &mut out)
        };
        run().expect("collecting into vectors cannot fail");
        events.extend(slices);
        json!({"displayTimeUnit": "ns", "traceEvents": events})
    }

    /// Thread ids of the modules that have a state probe (see
    /// [`PerfettoLayout::module_states`]), from 1.
    fn module_threads(&self) -> BTreeMap<String, u64> {
        let mut order: Vec<(bool, usize, &str)> = Vec::new();
        for p in &self.probes {
            if is_state_probe(&p.name, p.kind) {
                let m = module_of(&p.name);
                if !order.iter().any(|&(_, _, n)| n == m) {
                    order.push((p.kind == Kind::Bool, m.matches('.').count(), m));
                }
            }
        }
        order.sort_unstable();
        order
            .into_iter()
            .enumerate()
            .map(|(i, (_, _, m))| (m.to_string(), i as u64 + 1))
            .collect()
    }
}

/// Where an event of the document goes: among the events in order, or among the complete
/// slices written after them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Event,
    Slice,
}

/// The document's events made as the records come (see [`Recorder::perfetto_json`]); holds
/// the open slices and states, never the records.
struct PerfettoMachine {
    probes: Vec<ProbeInfo>,
    tracks: Vec<String>,
    module_tids: BTreeMap<String, u64>,
    rows: SliceRows,
    /// Async slices: (track, model id) -> unique id.
    async_ids: BTreeMap<(u32, u64), u64>,
    next_id: u64,
    /// Open state slice per module thread: (name, begin ps).
    open_state: BTreeMap<u64, (String, u64)>,
    end_ps: u64,
}

type Out<'o> = dyn FnMut(Part, Json) -> io::Result<()> + 'o;

impl PerfettoMachine {
    /// Emits the process and module thread names of `tables`' probes (records not read).
    fn new(tables: &Recorder, layout: &PerfettoLayout<'_>, out: &mut Out<'_>) -> io::Result<Self> {
        out(
            Part::Event,
            json!({
                "ph": "M", "pid": 1, "name": "process_name", "args": {"name": layout.process_name}
            }),
        )?;
        let module_tids = if layout.module_states {
            tables.module_threads()
        } else {
            BTreeMap::new()
        };
        let mut by_tid: Vec<(u64, &str)> =
            module_tids.iter().map(|(m, t)| (*t, m.as_str())).collect();
        by_tid.sort_unstable();
        for (tid, m) in by_tid {
            out(Part::Event, thread_name(tid, m))?;
            out(Part::Event, thread_sort_index(tid))?;
        }
        let rows = SliceRows::new(tables.tracks.len(), module_tids.len() as u64 + 1);
        Ok(PerfettoMachine {
            probes: tables.probes.clone(),
            tracks: tables.tracks.clone(),
            module_tids,
            rows,
            async_ids: BTreeMap::new(),
            next_id: 1,
            open_state: BTreeMap::new(),
            end_ps: 0,
        })
    }

    fn record(
        &mut self,
        r: &Record,
        layout: &PerfettoLayout<'_>,
        out: &mut Out<'_>,
    ) -> io::Result<()> {
        let t = r.time.as_ps();
        self.end_ps = t;
        match (&r.kind, layout.async_category) {
            (RecordKind::SliceBegin { track, name, id }, Some(category)) => {
                let uid = self.next_id;
                self.next_id += 1;
                self.async_ids.insert((*track, *id), uid);
                let cat = category(&self.tracks[*track as usize]);
                out(
                    Part::Event,
                    json!({"ph": "b", "pid": 1, "cat": cat, "name": name,
                           "id": uid, "ts": us(t), "args": {"id": id}}),
                )?;
            }
            (RecordKind::SliceEnd { track, id }, Some(category)) => {
                if let Some(uid) = self.async_ids.remove(&(*track, *id)) {
                    let cat = category(&self.tracks[*track as usize]);
                    out(
                        Part::Event,
                        json!({"ph": "e", "pid": 1, "cat": cat, "id": uid, "ts": us(t)}),
                    )?;
                }
            }
            (RecordKind::SliceBegin { track, name, id }, None) => {
                self.rows.begin(*track, *id, name, t);
            }
            (RecordKind::SliceEnd { track, id }, None) => {
                if let Some(s) = self.rows.end(*track, *id, t, false) {
                    out(Part::Slice, s)?;
                }
            }
            (RecordKind::Value { probe, value }, _) => {
                let p = &self.probes[*probe as usize];
                let tid = self.module_tids.get(module_of(&p.name)).copied();
                if let (Some(tid), true) = (tid, is_state_probe(&p.name, p.kind)) {
                    let next = match value {
                        Value::Str(s) => (s != "idle" && s != "-").then(|| s.clone()),
                        Value::Bool(b) => b.then(|| "busy".to_string()),
                        _ => return Ok(()),
                    };
                    if let Some((name, begin)) = self.open_state.remove(&tid) {
                        if next.as_deref() == Some(name.as_str()) {
                            self.open_state.insert(tid, (name, begin));
                            return Ok(());
                        }
                        if let Some(s) = state_slice(tid, &name, begin, t) {
                            out(Part::Slice, s)?;
                        }
                    }
                    if let Some(n) = next {
                        self.open_state.insert(tid, (n, t));
                    }
                    return Ok(());
                }
                let v = match value {
                    Value::Int(n) => json!(n),
                    Value::Real(x) => json!(x),
                    Value::Bool(b) => json!(u8::from(*b)),
                    Value::Str(s) => {
                        if layout.text_instants {
                            out(
                                Part::Event,
                                json!({"ph": "i", "s": "p", "pid": 1, "name": p.name,
                                       "ts": us(t), "args": {"value": s}}),
                            )?;
                        }
                        return Ok(());
                    }
                };
                let (name, key) = (layout.counter)(&p.name);
                out(
                    Part::Event,
                    json!({"ph": "C", "pid": 1, "name": name, "ts": us(t), "args": {key: v}}),
                )?;
            }
        }
        Ok(())
    }

    /// Closes what is still open at the last record's time and names the slice rows.
    fn finish(mut self, layout: &PerfettoLayout<'_>, out: &mut Out<'_>) -> io::Result<()> {
        let end_ps = self.end_ps;
        for (tid, (name, begin)) in std::mem::take(&mut self.open_state) {
            if let Some(s) = state_slice(tid, &name, begin, end_ps) {
                out(Part::Slice, s)?;
            }
        }
        for s in self.rows.finish(end_ps) {
            out(Part::Slice, s)?;
        }
        if let Some(category) = layout.async_category {
            let mut still_open: Vec<((u32, u64), u64)> =
                std::mem::take(&mut self.async_ids).into_iter().collect();
            still_open.sort_by_key(|&(_, uid)| uid);
            for ((track, _), uid) in still_open {
                let cat = category(&self.tracks[track as usize]);
                out(
                    Part::Event,
                    json!({"ph": "e", "pid": 1, "cat": cat, "id": uid,
                           "ts": us(end_ps), "args": {"unfinished": true}}),
                )?;
            }
        }
        for (tid, track, row) in self.rows.threads() {
            let base = &self.tracks[track as usize];
            let name = if row == 0 {
                base.clone()
            } else {
                format!("{base} [{row}]")
            };
            out(Part::Event, thread_name(tid, &name))?;
            out(Part::Event, thread_sort_index(tid))?;
        }
        Ok(())
    }
}

/// The Perfetto document of [`Recorder::write_perfetto_with`], written as the records come:
/// the events go to the output at once, the complete slices (which the document lists after
/// the events) to `spool`, copied after them by [`PerfettoStream::finish`]. The bytes are
/// those of [`Recorder::write_perfetto_with`] on the same records.
pub struct PerfettoStream<W: Write, S: Read + Write + Seek> {
    out: W,
    spool: S,
    machine: PerfettoMachine,
}

/// Writes `e` as an element of the `traceEvents` array, as `serde_json`'s pretty printer
/// lays it out there (4 spaces deep), after a comma unless `first`.
fn write_element(w: &mut dyn Write, e: &Json, first: bool) -> io::Result<()> {
    let text = serde_json::to_string_pretty(e)?;
    w.write_all(if first { b"\n    " } else { b",\n    " })?;
    // serde_json escapes newlines inside strings: every newline here is between tokens.
    w.write_all(text.replace('\n', "\n    ").as_bytes())
}

impl<W: Write, S: Read + Write + Seek> PerfettoStream<W, S> {
    /// Starts the document of `tables`' probes and tracks (records not read) in `layout`.
    pub fn new(
        tables: &Recorder,
        layout: &PerfettoLayout<'_>,
        mut out: W,
        spool: S,
    ) -> io::Result<Self> {
        out.write_all(b"{\n  \"displayTimeUnit\": \"ns\",\n  \"traceEvents\": [")?;
        let mut first = true;
        let machine = PerfettoMachine::new(tables, layout, &mut |_, e| {
            write_element(&mut out, &e, std::mem::take(&mut first))
        })?;
        Ok(PerfettoStream {
            out,
            spool,
            machine,
        })
    }

    /// Adds one record (records come in time order), in `layout` (the one given to `new`).
    pub fn record(&mut self, r: &Record, layout: &PerfettoLayout<'_>) -> io::Result<()> {
        let (out, spool) = (&mut self.out, &mut self.spool);
        self.machine.record(r, layout, &mut |part, e| match part {
            Part::Event => write_element(out, &e, false),
            Part::Slice => write_element(spool, &e, false),
        })
    }

    /// Writes the end of the document and the spooled slices, and flushes.
    pub fn finish(self, layout: &PerfettoLayout<'_>) -> io::Result<()> {
        let PerfettoStream {
            mut out,
            mut spool,
            machine,
        } = self;
        machine.finish(layout, &mut |part, e| match part {
            Part::Event => write_element(&mut out, &e, false),
            Part::Slice => write_element(&mut spool, &e, false),
        })?;
        spool.flush()?;
        spool.seek(SeekFrom::Start(0))?;
        io::copy(&mut spool, &mut out)?;
        out.write_all(b"\n  ]\n}\n")?;
        out.flush()
    }
}

fn thread_name(tid: u64, name: &str) -> Json {
    json!({"ph": "M", "pid": 1, "tid": tid, "name": "thread_name", "args": {"name": name}})
}

fn thread_sort_index(tid: u64) -> Json {
    json!({"ph": "M", "pid": 1, "tid": tid, "name": "thread_sort_index",
           "args": {"sort_index": tid}})
}

/// A module's state slice, if it lasted.
fn state_slice(tid: u64, name: &str, begin: u64, end: u64) -> Option<Json> {
    (end > begin).then(|| {
        json!({"ph": "X", "pid": 1, "tid": tid, "name": name,
               "ts": us(begin), "dur": us(end - begin)})
    })
}

/// Slice tracks as groups of thread rows of complete slices.
struct SliceRows {
    /// rows[track][row]: whether the row holds an open slice.
    rows: Vec<Vec<bool>>,
    /// Thread id of each (track, row) used, given in order of first use.
    tids: BTreeMap<(u32, usize), u64>,
    next_tid: u64,
    /// Open slices: (track, id) -> (row, begin ps, name).
    open: BTreeMap<(u32, u64), (usize, u64, String)>,
}

impl SliceRows {
    fn new(tracks: usize, first_tid: u64) -> Self {
        SliceRows {
            rows: vec![Vec::new(); tracks],
            tids: BTreeMap::new(),
            next_tid: first_tid,
            open: BTreeMap::new(),
        }
    }

    fn tid(&mut self, track: u32, row: usize) -> u64 {
        *self.tids.entry((track, row)).or_insert_with(|| {
            let t = self.next_tid;
            self.next_tid += 1;
            t
        })
    }

    fn begin(&mut self, track: u32, id: u64, name: &str, t: u64) {
        let rs = &mut self.rows[track as usize];
        let row = match rs.iter().position(|busy| !busy) {
            Some(i) => i,
            None => {
                rs.push(false);
                rs.len() - 1
            }
        };
        rs[row] = true;
        self.tid(track, row);
        self.open.insert((track, id), (row, t, name.to_string()));
    }

    fn end(&mut self, track: u32, id: u64, t: u64, unfinished: bool) -> Option<Json> {
        let (row, begin, name) = self.open.remove(&(track, id))?;
        self.rows[track as usize][row] = false;
        let tid = self.tid(track, row);
        let mut args = json!({"id": id});
        if unfinished {
            args["unfinished"] = json!(true);
        }
        Some(json!({"ph": "X", "pid": 1, "tid": tid, "name": name,
                    "ts": us(begin), "dur": us(t - begin), "args": args}))
    }

    /// The slices still open, closed at `end_ps` as unfinished.
    fn finish(&mut self, end_ps: u64) -> Vec<Json> {
        let open: Vec<(u32, u64)> = self.open.keys().copied().collect();
        open.into_iter()
            .filter_map(|(track, id)| self.end(track, id, end_ps, true))
            .collect()
    }

    /// (thread id, track, row) of every row used, by track and row.
    fn threads(&self) -> Vec<(u64, u32, usize)> {
        self.tids
            .iter()
            .map(|(&(track, row), &tid)| (tid, track, row))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use super::*;
    use crate::trace::Kind;
    use crate::Simulation;

    /// Overlapping and unfinished slices, counters, text instants, module states.
    fn recorder() -> Recorder {
        let sim = Simulation::new();
        let h = sim.handle();
        let n = h.probe("top.fifo", Kind::Int);
        let x = h.probe("top.x", Kind::Real);
        let state = h.probe("top.stage.state", Kind::Str);
        let busy = h.probe("top.unit.busy", Kind::Bool);
        let note = h.probe("top.note", Kind::Str);
        let t = h.track("top.rays");
        h.set_recording(true);
        t.begin("ray 0", 0);
        t.begin("ray 1", 1);
        n.set(Value::Int(2));
        x.set(Value::Real(0.5));
        state.set(Value::Str("busy".into()));
        busy.set(Value::Bool(true));
        note.set(Value::Str("a \"quoted\"\nline".into()));
        t.end(0);
        t.begin("ray 2", 2);
        state.set(Value::Str("idle".into()));
        busy.set(Value::Bool(false));
        let mut rec = h.recorder();
        // Spread the records over time (the kernel did not advance).
        for (k, r) in rec.records.iter_mut().enumerate() {
            r.time = crate::time::SimTime::from_ps(1000 * k as u64);
        }
        rec
    }

    #[test]
    fn the_stream_writes_the_bytes_of_the_document() {
        let rec = recorder();
        fn async_cat(_: &str) -> &str {
            "ray"
        }
        for layout in [
            PerfettoLayout::default(),
            PerfettoLayout {
                process_name: "p".to_string(),
                async_category: Some(&async_cat),
                module_states: true,
                text_instants: false,
                counter: &|name| (name, "occupancy"),
            },
        ] {
            let mut whole = Vec::new();
            rec.write_perfetto_with(&mut whole, &layout).unwrap();
            let mut streamed = Vec::new();
            let mut s =
                PerfettoStream::new(&rec, &layout, &mut streamed, Cursor::new(Vec::new())).unwrap();
            for r in &rec.records {
                s.record(r, &layout).unwrap();
            }
            s.finish(&layout).unwrap();
            assert_eq!(
                String::from_utf8(streamed).unwrap(),
                String::from_utf8(whole).unwrap()
            );
        }
    }
}
