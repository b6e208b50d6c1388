//! The programs the generators run: the `rtaccel` binary and the `psnr` example, built by cargo
//! from this workspace, and the runs they make (each remembered, so sections sharing a run pay
//! for it once).

use std::collections::HashMap;
use std::hash::Hash;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// An error message.
pub type Error = String;

/// Which cargo profile the tools are built with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// `--release` (what `cargo xtask docs` uses: the report sweep takes seconds).
    Release,
    /// The dev profile.
    Dev,
}

/// Builds `rtaccel` and the `psnr` example with cargo and returns their paths.
///
/// The dev profile takes the executables `cargo test --workspace` builds (its integration
/// tests' `rtaccel`, its compiled examples): a `cargo build -p testbenches` resolves the
/// dependencies' features without the dev-dependencies, so it would compile the workspace a
/// second time, which under `cargo test --workspace` (where the docs check runs) costs more
/// than the check itself. Inside that run the build is already done.
pub fn build(root: &Path, profile: Profile) -> Result<(PathBuf, PathBuf), Error> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root);
    match profile {
        Profile::Release => cmd.args([
            "build",
            "-q",
            "--release",
            "-p",
            "testbenches",
            "--bin",
            "rtaccel",
            "--example",
            "psnr",
            "--message-format=json",
        ]),
        Profile::Dev => cmd.args([
            "test",
            "-q",
            "--workspace",
            "--no-run",
            "--message-format=json",
        ]),
    };
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run cargo build: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo build of rtaccel and psnr failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let (mut rtaccel, mut psnr) = (None, None);
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        // Test harnesses of the same targets (`profile.test`) are not the programs.
        if msg["reason"] != "compiler-artifact" || msg["profile"]["test"] == true {
            continue;
        }
        let (Some(name), Some(exe)) = (msg["target"]["name"].as_str(), msg["executable"].as_str())
        else {
            continue;
        };
        match name {
            "rtaccel" => rtaccel = Some(PathBuf::from(exe)),
            "psnr" => psnr = Some(PathBuf::from(exe)),
            _ => {}
        }
    }
    match (rtaccel, psnr) {
        (Some(r), Some(p)) => Ok((r, p)),
        _ => Err("cargo build reported no rtaccel or psnr executable".to_string()),
    }
}

/// What a run printed.
#[derive(Clone, Debug)]
pub struct Run {
    /// Exit status (`None`: killed by a signal).
    pub status: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

/// Values computed once per key, by whichever thread asks first (the others wait for it).
struct Memo<K, V>(Mutex<HashMap<K, Arc<OnceLock<V>>>>);

impl<K: Eq + Hash, V: Clone> Memo<K, V> {
    fn new() -> Self {
        Memo(Mutex::new(HashMap::new()))
    }

    fn get(&self, key: K, make: impl FnOnce() -> V) -> V {
        let cell = {
            let mut map = match self.0.lock() {
                Ok(m) => m,
                Err(poisoned) => poisoned.into_inner(),
            };
            map.entry(key).or_default().clone()
        };
        cell.get_or_init(make).clone()
    }
}

/// The tools, the repository they run in, and the runs made so far. Shared by the generators,
/// which run on threads of their own.
pub struct Tools {
    /// Repository root: the working directory of every run, so scene paths are relative.
    pub root: PathBuf,
    /// The `rtaccel` binary.
    pub rtaccel: PathBuf,
    /// The `psnr` example.
    pub psnr: PathBuf,
    /// Scratch directory for the runs' output files.
    pub scratch: tempfile::TempDir,
    runs: Memo<Vec<String>, Result<Run, Error>>,
    renders: Memo<Vec<String>, Result<Result<Render, String>, Error>>,
    report: Memo<(), Result<PathBuf, Error>>,
    dirs: AtomicUsize,
}

/// One `rtaccel render`: its stats JSON, its summary and the image it wrote.
#[derive(Clone, Debug)]
pub struct Render {
    /// The `--stats` JSON.
    pub stats: serde_json::Value,
    /// The `--stats` file as written (keys in rtaccel's order).
    pub stats_text: String,
    /// What it printed on stdout.
    pub stdout: String,
    /// The `--out` PNG.
    pub png: PathBuf,
}

impl Tools {
    /// Tools at the given paths.
    pub fn new(root: &Path, rtaccel: PathBuf, psnr: PathBuf) -> Result<Self, Error> {
        Ok(Tools {
            root: root.to_path_buf(),
            rtaccel,
            psnr,
            scratch: tempfile::tempdir().map_err(|e| format!("temporary directory: {e}"))?,
            runs: Memo::new(),
            renders: Memo::new(),
            report: Memo::new(),
            dirs: AtomicUsize::new(0),
        })
    }

    /// `program ARGS` in `cwd` (not remembered).
    pub fn exec(&self, program: &Path, args: &[&str], cwd: &Path) -> Result<Run, Error> {
        // Plain text whatever the caller's environment: no colour (rtaccel's messages use
        // none when piped unless forced).
        let out = Command::new(program)
            .args(args)
            .current_dir(cwd)
            .env("NO_COLOR", "1")
            .env_remove("FORCE_COLOR")
            .env_remove("CLICOLOR_FORCE")
            .output()
            .map_err(|e| format!("cannot run {}: {e}", program.display()))?;
        Ok(Run {
            status: out.status.code(),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        })
    }

    /// `rtaccel ARGS` in the repository root (remembered).
    pub fn rtaccel(&self, args: &[&str]) -> Result<Run, Error> {
        let key: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        self.runs
            .get(key, || self.exec(&self.rtaccel, args, &self.root))
    }

    /// A fresh directory in the scratch directory.
    pub fn fresh_dir(&self, what: &str) -> Result<PathBuf, Error> {
        let n = self.dirs.fetch_add(1, Ordering::Relaxed);
        let dir = self.scratch.path().join(format!("{what}-{n}"));
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        Ok(dir)
    }

    /// `rtaccel ARGS` that must succeed: its stdout.
    pub fn rtaccel_ok(&self, args: &[&str]) -> Result<String, Error> {
        let r = self.rtaccel(args)?;
        if r.status != Some(0) {
            return Err(format!(
                "rtaccel {} exited with {:?}:\n{}",
                args.join(" "),
                r.status,
                r.stderr
            ));
        }
        Ok(r.stdout)
    }

    /// `rtaccel render SCENE OPTIONS` with its outputs in the scratch directory (remembered).
    /// `Err` holds rtaccel's error message when the render failed with exit status 2 (bad
    /// input, such as a preset that does not fit); other failures are errors of the task.
    pub fn render(&self, scene: &str, options: &[&str]) -> Result<Result<Render, String>, Error> {
        let key: Vec<String> = std::iter::once(scene)
            .chain(options.iter().copied())
            .map(String::from)
            .collect();
        self.renders.get(key, || self.render_once(scene, options))
    }

    fn render_once(&self, scene: &str, options: &[&str]) -> Result<Result<Render, String>, Error> {
        let dir = self.fresh_dir("render")?;
        let (png, err, stats) = (
            dir.join("out.png"),
            dir.join("err.png"),
            dir.join("stats.json"),
        );
        let mut args = vec!["render", scene];
        args.extend_from_slice(options);
        let (p, e, s) = (
            png.display().to_string(),
            err.display().to_string(),
            stats.display().to_string(),
        );
        args.extend_from_slice(&["--out", &p, "--error-map", &e, "--stats", &s]);
        let run = self.exec(&self.rtaccel, &args, &self.root)?;
        let result = match run.status {
            Some(0) => {
                let text = std::fs::read_to_string(&stats).map_err(|e| format!("{s}: {e}"))?;
                let stats = serde_json::from_str(&text).map_err(|e| format!("{s}: {e}"))?;
                Ok(Render {
                    stats,
                    stats_text: text,
                    stdout: run.stdout,
                    png,
                })
            }
            Some(2) => Err(run.stderr.trim().to_string()),
            other => {
                return Err(format!(
                    "rtaccel {} exited with {other:?}:\n{}",
                    args.join(" "),
                    run.stderr
                ))
            }
        };
        Ok(result)
    }

    /// `psnr A B`: (PSNR in dB, `None` for identical images; pixels differing).
    pub fn psnr(&self, a: &Path, b: &Path) -> Result<(Option<f64>, u64), Error> {
        let (a, b) = (a.display().to_string(), b.display().to_string());
        let r = self.exec(&self.psnr, &[&a, &b], &self.root)?;
        if r.status != Some(0) {
            return Err(format!("psnr {a} {b}: {}", r.stderr));
        }
        let field = |k: &str| {
            r.stdout
                .split_whitespace()
                .find_map(|w| w.strip_prefix(k))
                .ok_or_else(|| format!("psnr printed no {k}: {}", r.stdout))
        };
        let db = field("psnr_db=")?;
        let db = if db == "inf" {
            None
        } else {
            Some(db.parse().map_err(|_| format!("psnr_db={db}"))?)
        };
        let px = field("pixels_differing=")?;
        Ok((
            db,
            px.parse().map_err(|_| format!("pixels_differing={px}"))?,
        ))
    }

    /// The seed scene's `rtaccel report` at 320x240 (run once): its output directory.
    pub fn report_seed(&self) -> Result<PathBuf, Error> {
        self.report.get((), || {
            let dir = self.fresh_dir("report-seed")?;
            let d = dir.display().to_string();
            self.rtaccel_ok(&[
                "report",
                "scenes/seed.pov",
                "--size",
                "320x240",
                "--out",
                &d,
            ])?;
            Ok(dir)
        })
    }
}
