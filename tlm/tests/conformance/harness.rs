//! The conformance harness: runs a ported test, captures what it prints, normalises the log
//! as the upstream regression script (`tests/scripts/verify.pl` of the SystemC reference
//! implementation) does, and compares it with the upstream golden log.
//!
//! The script runs a test with its output appended to a log that begins with the line
//! `SystemC Simulation`, appends `End of SystemC Simulation`, then strips the log:
//! 1. everything from the last line starting with `End of SystemC Simulation` on is dropped;
//! 2. everything before the first line starting with `SystemC Simulation` is dropped;
//! 3. each line starting with `In file: ` becomes `In file: <removed by verify.pl>`, and
//!    carriage returns are removed;
//!
//! and compares the result with the golden log by `diff -a -w`: line by line, ignoring all
//! white space within lines. [`check`] does exactly that; the golden logs are the upstream
//! files, unchanged, under this directory at their path in the upstream `tests/` folder.

use std::cell::{Cell, RefCell};
use std::fmt::Display;
use std::rc::Rc;

use tlm::{DeltaOrder, SimHandle, SimTime, Simulation};

/// SystemC's rendering of a time (`sc_time::to_string` with the default 1 ps resolution):
/// the value in the largest unit that keeps it whole, trailing zeros of an in-between power
/// of ten written out, `0 s` for zero.
pub fn sc_time(t: SimTime) -> String {
    const UNITS: [&str; 5] = ["s", "ms", "us", "ns", "ps"];
    let mut val = t.as_ps();
    if val == 0 {
        return "0 s".to_string();
    }
    let mut scale = 12u32; // log10 of 1 ps in yoctoseconds
    let mut tu = 4usize;
    while tu > 0 && val.is_multiple_of(10) {
        val /= 10;
        scale += 1;
        if scale.is_multiple_of(3) {
            tu -= 1;
        }
    }
    let zeros = "0".repeat((scale % 3) as usize);
    format!("{val}{zeros} {}", UNITS[tu])
}

/// The captured output of one test, and the SystemC-side state its processes share
/// (whether `sc_stop` was called). Clones share the same log.
#[derive(Clone)]
pub struct Sc {
    pub h: SimHandle,
    text: Rc<RefCell<String>>,
    stopped: Rc<Cell<bool>>,
    stop_warned: Rc<Cell<bool>>,
    /// Whether `start_checked` ran already.
    started: Rc<Cell<bool>>,
    /// Set by an error that ends the program: nothing is printed after it.
    aborted: Rc<Cell<bool>>,
    /// Set once the test body returned: the simulation's teardown prints nothing.
    pub finished: Rc<Cell<bool>>,
    deprecated: Rc<RefCell<Vec<String>>>,
}

impl Sc {
    /// Append `s` and a newline (`cout << s << endl`).
    pub fn line(&self, s: impl Display) {
        if self.aborted.get() {
            return;
        }
        let mut t = self.text.borrow_mut();
        t.push_str(&s.to_string());
        t.push('\n');
    }
    /// Append `s` as it is (`cout << s`).
    pub fn print(&self, s: impl Display) {
        if self.aborted.get() {
            return;
        }
        self.text.borrow_mut().push_str(&s.to_string());
    }
    /// `sc_time_stamp()` as SystemC prints it.
    pub fn now(&self) -> String {
        sc_time(self.h.now())
    }
    /// `sc_delta_count()`.
    pub fn delta(&self) -> u64 {
        self.h.delta_count()
    }
    /// `SC_REPORT_INFO(kind, msg)`.
    pub fn info(&self, kind: &str, msg: &str) {
        self.line("");
        self.line(format!("Info: {kind}: {msg}"));
    }
    /// SystemC's report on the first use of a deprecated feature (`I804`); the run's end
    /// then adds the report handler's closing note.
    pub fn deprecated(&self, what: &str) {
        let mut seen = self.deprecated.borrow_mut();
        if !seen.iter().any(|w| w == what) {
            seen.push(what.to_string());
            self.line("");
            self.line(format!("Info: (I804) /IEEE_Std_1666/deprecated: {what}"));
        }
    }
    /// `sc_stop()`: the kernel stops after the current delta cycle; the run reports it.
    pub fn stop(&self) {
        if self.stopped.replace(true) && !self.stop_warned.replace(true) {
            // SystemC warns once about repeated stops.
            self.report(
                "Warning: (W545) sc_stop has already been called",
                self.h.current_process().is_some(),
            );
        }
        self.h.stop();
    }
    /// A SystemC report: the message, the location line the regression script blanks out,
    /// and, from a process, the process and the time.
    pub fn report(&self, msg: &str, in_process: bool) {
        self.line("");
        self.line(msg);
        self.line("In file: <removed by verify.pl>");
        if in_process {
            let p = self.h.current_process().expect("in a process");
            self.line(format!("In process: {p} @ {}", self.now()));
        }
    }
    /// `sc_start(dt, policy)` with SystemC's warning when a run neither ran anything nor
    /// moved time (not for the first `sc_start(SC_ZERO_TIME)`, nor with channel updates or
    /// delta notifications pending).
    pub fn start_checked(&self, sim: &mut Simulation, dt: SimTime, exit_on_starvation: bool) {
        let first = !self.started.replace(true);
        let (d0, t0) = (self.h.delta_count(), self.h.now());
        let quiet = (first && d0 == 0 && dt == SimTime::ZERO && !exit_on_starvation)
            || sim.pending_delta_activity();
        let r = if exit_on_starvation {
            sim.run_for_exit_on_starvation(dt)
        } else {
            sim.run_for(dt)
        };
        self.ended(r.map(|_| ()));
        if !quiet && self.h.delta_count() == d0 && self.h.now() == t0 {
            self.report(
                "Warning: (W571) no activity or clock movement for sc_start() invocation",
                false,
            );
        }
    }
    /// `sc_start()` with the warning of [`start_checked`](Self::start_checked).
    pub fn start_all_checked(&self, sim: &mut Simulation) {
        let first = !self.started.replace(true);
        let (d0, t0) = (self.h.delta_count(), self.h.now());
        let quiet = (first && d0 == 0) || sim.pending_delta_activity();
        self.ended(sim.run().map(|_| ()));
        if !quiet && self.h.delta_count() == d0 && self.h.now() == t0 {
            self.report(
                "Warning: (W571) no activity or clock movement for sc_start() invocation",
                false,
            );
        }
    }
    /// `sc_stop()` from `sc_main` after the runs: SystemC reports the stop at once.
    pub fn stop_outside(&self) {
        self.line("");
        self.line("Info: /OSCI/SystemC: Simulation stopped by user.");
    }
    /// `sc_start()`: run until no activity is left or `sc_stop`; prints SystemC's report
    /// of a stop by the user when the run ends by `sc_stop`.
    pub fn start(&self, sim: &mut Simulation) {
        self.ended(sim.run().map(|_| ()));
    }
    /// `sc_start(t)`: run for `dt` more.
    pub fn start_for(&self, sim: &mut Simulation, dt: SimTime) {
        self.ended(sim.run_for(dt).map(|_| ()));
    }
    fn ended(&self, r: Result<(), tlm::SimError>) {
        match r {
            Ok(()) | Err(tlm::SimError::Deadlock { .. }) => {}
            Err(tlm::SimError::MultipleDrivers {
                at,
                signal,
                signal_kind,
                first,
                second,
            }) => {
                // SystemC's error report; the error ends the program.
                let kind = |m: bool| {
                    if m {
                        "sc_method_process"
                    } else {
                        "sc_thread_process"
                    }
                };
                self.line("");
                self.line("Error: (E115) sc_signal<T> cannot have more than one driver: ");
                self.line(format!(" signal `{signal}' ({signal_kind})"));
                self.line(format!(" first driver `{}' ({})", first.0, kind(first.1)));
                self.line(format!(
                    " second driver `{}' ({})",
                    second.0,
                    kind(second.1)
                ));
                self.line("In file: <removed by verify.pl>");
                self.line(format!("In process: {} @ {}", second.0, sc_time(at)));
                self.aborted.set(true);
                return;
            }
            Err(e) => panic!("run failed: {e}"),
        }
        if self.stopped.get() {
            self.line("");
            self.line("Info: /OSCI/SystemC: Simulation stopped by user.");
        }
    }
}

/// What SystemC's report handler prints at the end of a run that used deprecated features.
const DEPRECATION_NOTE: &str = "
Info: (I804) /IEEE_Std_1666/deprecated: You can turn off warnings about
             IEEE 1666 deprecated features by placing this method call
             as the first statement in your sc_main() function:

  sc_core::sc_report_handler::set_actions( \"/IEEE_Std_1666/deprecated\",
                                           sc_core::SC_DO_NOTHING );

";

/// The regression script's strip: keep the lines from the first `SystemC Simulation` line
/// to before the last `End of SystemC Simulation` line, blank out `In file:` locations and
/// drop carriage returns.
pub fn strip(log: &str) -> Vec<String> {
    let mut lines: Vec<&str> = log.split_inclusive('\n').collect();
    if let Some(end) = lines
        .iter()
        .rposition(|l| l.starts_with("End of SystemC Simulation"))
    {
        lines.truncate(end);
    }
    let start = lines
        .iter()
        .position(|l| l.starts_with("SystemC Simulation"))
        .unwrap_or(lines.len());
    lines[start..]
        .iter()
        .map(|l| {
            let l = l.replace('\r', "");
            if l.starts_with("In file: ") {
                "In file: <removed by verify.pl>\n".to_string()
            } else {
                l
            }
        })
        .collect()
}

/// A line as `diff -w` compares it: without any white space.
fn squeeze(l: &str) -> String {
    l.chars().filter(|c| !c.is_whitespace()).collect()
}

/// The ported tests whose log in [`DeltaOrder::AsMade`] differs from the golden log: the
/// reference implementation's order within a delta cycle shows in them (checked: their
/// as-made log must differ, so the list stays exact).
const AS_MADE_DIFFERS: &[&str] = &["tlm/multi_sockets/golden/multi_sockets.log"];

/// Run ported test `golden` (its golden log's path under the upstream `tests/` folder):
/// `body` builds and runs the model, printing through its [`Sc`]; the stripped log must
/// equal the golden log as `diff -a -w` compares them in [`DeltaOrder::Reference`], and in
/// [`DeltaOrder::AsMade`] too unless the test is in [`AS_MADE_DIFFERS`].
pub fn check(golden: &str, body: impl Fn(&mut Simulation, &Sc)) {
    let path = format!("{}/tests/conformance/{golden}", env!("CARGO_MANIFEST_DIR"));
    let want = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let want: Vec<&str> = want.split_inclusive('\n').collect();
    let got = run_log(DeltaOrder::Reference, &body);
    if let Some(i) = first_difference(&got, &want) {
        let show = |v: Option<&str>| {
            v.map_or("<end of log>".to_string(), |l| {
                format!("{:?}", l.trim_end())
            })
        };
        panic!(
            "{golden}: line {} differs\n  ours:   {}\n  golden: {}\n--- ours (stripped) ---\n{}--- golden ---\n{}",
            i + 1,
            show(got.get(i).map(String::as_str)),
            show(want.get(i).copied()),
            got.concat(),
            want.concat()
        );
    }
    let as_made = run_log(DeltaOrder::AsMade, &body);
    let differs = first_difference(&as_made, &want);
    if AS_MADE_DIFFERS.contains(&golden) {
        assert!(
            differs.is_some(),
            "{golden}: the as-made log equals the golden log; drop it from AS_MADE_DIFFERS"
        );
    } else if let Some(i) = differs {
        panic!(
            "{golden}: in DeltaOrder::AsMade line {} differs: {:?} against {:?}",
            i + 1,
            as_made.get(i),
            want.get(i)
        );
    }
}

/// The stripped log of `body` run in `order`.
fn run_log(order: DeltaOrder, body: &impl Fn(&mut Simulation, &Sc)) -> Vec<String> {
    let mut sim = Simulation::with_order(order);
    let sc = Sc {
        h: sim.handle(),
        text: Rc::default(),
        stopped: Rc::default(),
        stop_warned: Rc::default(),
        started: Rc::default(),
        finished: Rc::default(),
        aborted: Rc::default(),
        deprecated: Rc::default(),
    };
    sc.line("SystemC Simulation");
    body(&mut sim, &sc);
    sc.finished.set(true);
    sc.aborted.set(false);
    if !sc.deprecated.borrow().is_empty() {
        sc.print(DEPRECATION_NOTE);
    }
    sc.line("End of SystemC Simulation");
    drop(sim);
    let text = sc.text.borrow().clone();
    strip(&text)
}

/// The first line where `got` and `want` differ as `diff -w` compares them.
fn first_difference(got: &[String], want: &[&str]) -> Option<usize> {
    let n = got.len().max(want.len());
    (0..n).find(|&i| got.get(i).map(|l| squeeze(l)) != want.get(i).map(|l| squeeze(l)))
}

#[test]
fn sc_time_renders_like_systemc() {
    let f = |ps| sc_time(SimTime::from_ps(ps));
    assert_eq!(f(0), "0 s");
    assert_eq!(f(1_000), "1 ns");
    assert_eq!(f(1_500), "1500 ps");
    assert_eq!(f(10_000), "10 ns");
    assert_eq!(f(100_000_000), "100 us");
    assert_eq!(f(10_000_000_000_000), "10 s");
}

#[test]
fn strip_keeps_the_simulation_part_and_blanks_locations() {
    let log = "banner\nSystemC Simulation\nx\nIn file: a/b.cpp:12\r\nEnd of SystemC Simulation\n";
    assert_eq!(
        strip(log),
        [
            "SystemC Simulation\n",
            "x\n",
            "In file: <removed by verify.pl>\n"
        ]
    );
}
